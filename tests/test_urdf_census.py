"""Census: every URDF that the installed example-robot-data ships, loaded in Pinocchio and in
motioncore on a fixed and on a floating base, compared at random configurations.

For each file and base that Pinocchio loads, motioncore either agrees with Pinocchio to 1e-9
relative on ``rnea``, the mass matrix, gravity and forward dynamics, or refuses with one of the
clear, expected errors (an indefinite inertia, which the error names the option for; the
option then loads the file and must agree too), or its forward dynamics are singular (a
massless subtree), which Pinocchio's mass matrix confirms. Joints are matched by name; a
continuous joint's angle is Pinocchio's ``(cos, sin)``. The tally prints with ``pytest -s``.
"""

from __future__ import annotations

import re
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from conftest import erd_robots, rel_err
from motioncore import Robot

TOL = 1e-9
CONFIGS = 2


def load(path: Path, floating: bool, **options):
    """The one place where the census builds a motioncore robot."""
    return Robot.from_urdf(path, floating_base=floating, **options)


def _pin_maps(pin, pm, r, floating: bool):
    """(our q index, our v index, Pinocchio's idx_q, nq, idx_v) of every movable joint."""
    first = 2 if floating else 1  # universe (and the free flyer)
    ours, iq, iv = {}, 0, 0
    for name, kind in zip(r.joint_names, r.joint_types, strict=True):
        ours[name] = (iq, iv)
        iq, iv = iq + (7 if kind == "free_flyer" else 1), iv + (6 if kind == "free_flyer" else 1)
    maps = []
    for jid in range(first, pm.njoints):
        j = pm.joints[jid]
        maps.append((*ours[pm.names[jid]], j.idx_q, j.nq, j.idx_v))
    return maps


def _sample(r, floating: bool, rng):
    lo = np.array(r.lower_limits, dtype=float)
    hi = np.array(r.upper_limits, dtype=float)
    lo = np.where(np.isfinite(lo), np.maximum(lo, -np.pi), -np.pi)
    hi = np.where(np.isfinite(hi), np.minimum(hi, np.pi), np.pi)
    q = rng.uniform(lo, hi)
    if floating:  # the free-flyer root first: a position and a unit quaternion
        quat = rng.normal(size=4)
        q[:7] = np.r_[rng.normal(size=3), quat / np.linalg.norm(quat)]
    v, a, tau = (rng.normal(size=r.nv) for _ in range(3))
    return q, v, a, tau


def _to_pin(pm, maps, q, floating: bool):
    """Pinocchio's configuration for ours, and iv with ours[iv] in Pinocchio's v order."""
    qp = np.empty(pm.nq)
    iv = np.empty(pm.nv, dtype=int)
    if floating:
        qp[:7] = q[:7]
        iv[:6] = np.arange(6)
    for oq, ov, idx_q, nq, idx_v in maps:
        th = q[oq]
        if nq == 2:
            qp[idx_q:idx_q + 2] = np.cos(th), np.sin(th)
        else:
            qp[idx_q] = th
        iv[idx_v] = ov
    return qp, iv


def _compare(pin, pm, r, floating: bool, seed: int) -> str:
    """'agreed' or 'fd singular' (asserting agreement where both compute)."""
    pd = pm.createData()
    maps = _pin_maps(pin, pm, r, floating)
    assert (len(maps) + floating, r.nv) == (r.n_joints, pm.nv)
    if pm.nv == 0:  # a single rigid body on a fixed base: nothing moves
        q = np.zeros(0)
        assert r.rnea(q, q, q).shape == r.mass_matrix(q).shape[:1] == (0,)
        return "agreed (no joints)"
    rng = np.random.default_rng(seed)
    outcome = "agreed"
    for _ in range(CONFIGS):
        q, v, a, tau = _sample(r, floating, rng)
        qp, iv = _to_pin(pm, maps, q, floating)
        vp, ap, taup = v[iv], a[iv], tau[iv]
        assert rel_err(r.rnea(q, v, a)[iv], pin.rnea(pm, pd, qp, vp, ap)) < TOL, "rnea"
        m_pin = pin.crba(pm, pd, qp)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        assert rel_err(r.mass_matrix(q)[np.ix_(iv, iv)], m_pin) < TOL, "mass matrix"
        assert rel_err(r.gravity(q)[iv], pin.computeGeneralizedGravity(pm, pd, qp)) < TOL
        try:
            qdd = r.forward_dynamics(q, v, tau)
        except ValueError as e:
            # a massless subtree: the message says which joint; Pinocchio's M is singular
            assert "singular" in str(e) and "joint" in str(e), str(e)
            ev = np.linalg.eigvalsh(m_pin)
            assert ev[0] <= 1e-12 * max(1.0, ev[-1]), ev
            outcome = "fd singular"
            continue
        assert rel_err(qdd[iv], pin.aba(pm, pd, qp, vp, taup)) < TOL, "forward dynamics"
    return outcome


def _census():
    pin = pytest.importorskip("pinocchio")
    root = erd_robots()
    files = sorted(root.rglob("*.urdf"))
    assert files, root
    tally: Counter[str] = Counter()
    which: dict[str, list[str]] = {}  # the files of every outcome but plain agreement
    failures: list[str] = []
    for k, path in enumerate(files):
        rel = path.relative_to(root)
        for floating in (False, True):
            base = "floating" if floating else "fixed"
            try:
                pm = (pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if floating
                      else pin.buildModelFromUrdf(str(path)))
            except Exception:  # noqa: BLE001 - Pinocchio's refusals are not ours to judge
                tally[f"{base}: Pinocchio refuses"] += 1
                which.setdefault(f"{base}: Pinocchio refuses", []).append(str(rel))
                continue
            tally[f"{base}: Pinocchio loads"] += 1
            try:
                try:
                    r = load(path, floating)
                    prefix = ""
                except ValueError as e:
                    msg = str(e)
                    if "allow_indefinite_inertia" not in msg:
                        raise
                    assert re.search(r'link ".+".*positive', msg), msg
                    prefix = "refused (indefinite inertia); with allow_indefinite_inertia: "
                    r = load(path, floating, allow_indefinite_inertia=True)
                key = f"{base}: {prefix}{_compare(pin, pm, r, floating, seed=k)}"
                tally[key] += 1
                if key != f"{base}: agreed":
                    which.setdefault(key, []).append(str(rel))
            except Exception as e:  # noqa: BLE001 - collected, reported together below
                failures.append(f"{rel} ({base}): {type(e).__name__}: {e}")
                tally[f"{base}: FAILED"] += 1
    return len(files), tally, which, failures


def test_every_example_robot_loads_and_agrees_with_pinocchio():
    t0 = time.perf_counter()
    n, tally, which, failures = _census()
    print(f"\nURDF census of example-robot-data: {n} files, {time.perf_counter() - t0:.1f} s")
    for key in sorted(tally):
        files = f"  ({', '.join(which[key])})" if key in which and tally[key] <= 4 else ""
        print(f"  {key}: {tally[key]}{files}")
    assert not failures, "\n".join(failures)
    for base in ("fixed", "floating"):
        agreed = sum(c for key, c in tally.items() if key.startswith(base) and "agreed" in key)
        assert agreed >= n // 2, tally  # the census compares, it does not only refuse
