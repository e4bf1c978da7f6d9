"""Smoke test of an installed motioncore (CI; not collected by pytest).

    python .ci/smoke.py OUT.npz [--compare REF.npz] [--level LEVEL] [--no-demo]
                                [--urdf ARM.urdf] [--urdf-to FILE]

Imports the package, runs a noisy unicycle rollout (additive and disturbance noise: the
8-lane kernels with their normal draws), a batch of the quadrotor (RK4 on lanes), a Panda
RNEA + ABA batch (example-robot-data's URDF when installed, else tests/data/two_link.urdf
next to this script's checkout; --urdf names another, --urdf-to writes the path of the one
used to FILE), and `motioncore demo --quick`; checks each against an
oracle (closed-form Euler steps, ABA(RNEA(qdd)) = qdd) and saves the arrays to OUT.npz.
With --compare, every array must equal REF.npz's bit for bit (the arm's arrays when both
runs used the same arm) when both runs used the same kind of SIMD level (a fused one,
avx2 or avx512, or the unfused scalar one; under an emulator or from the sdist too);
between a fused and the scalar level, the arrays of FUSED_TOL must differ (the fused
multiply-adds are in use) by at most their relative tolerance, and the others be
bitwise equal. With --level, `motioncore.simd_level()` must be LEVEL. Run under
`qemu-x86_64 -cpu Westmere` by .ci/run, where an AVX instruction outside
the dispatched kernels would stop the process with SIGILL.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

# The levels whose kernels fuse the multiply-adds of sin_cos, ln and atan.
FUSED = {"avx2", "avx512"}
# Between a fused level and the scalar one: the largest relative difference per array,
# element by element (the noisy rollouts: sin_cos of the model, ln and sin_cos of the
# normal draws). The quadrotor and the multibody batches give the same bits.
FUSED_TOL = {"rollout_additive": 1e-12, "rollout_disturbance": 1e-12}


def panda_urdf() -> tuple[Path, bool]:
    try:
        from importlib import metadata

        dist = metadata.distribution("example-robot-data")
        p = Path(str(dist.locate_file(
            "cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf")))
        if p.exists():
            return p, True
    except Exception:  # noqa: BLE001 - any failure: fall back to the small arm
        pass
    return Path(__file__).resolve().parents[1] / "tests" / "data" / "two_link.urdf", False


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--compare")
    ap.add_argument("--level")
    ap.add_argument("--no-demo", action="store_true")
    ap.add_argument("--urdf")
    ap.add_argument("--urdf-to")
    a = ap.parse_args()

    import motioncore as mc
    import motioncore.models as mm
    from motioncore.noise import Additive, Disturbance

    level = mc.simd_level()
    print(f"motioncore {mc.__version__} from {Path(mc.__file__).parent}, SIMD level {level}")
    if a.level and level != a.level:
        print(f"smoke: expected SIMD level {a.level}, got {level}", file=sys.stderr)
        return 1
    res: dict[str, np.ndarray] = {"level": np.array(level)}

    # Noiseless rollout against the closed-form Euler steps of the unicycle.
    robot = mm.Unicycle()
    n, steps, dt = 1003, 40, 0.1  # 1003: a remainder group of lanes too
    u = np.tile([1.0, 0.3], (steps, 1))
    x0 = np.zeros(3)
    det = robot.rollout(x0, u, dt, n=n, seed=1)
    ref = np.zeros((steps + 1, 3))
    for k in range(steps):
        x, y, th = ref[k]
        ref[k + 1] = [x + np.cos(th) * dt, y + np.sin(th) * dt, th + 0.3 * dt]
    err = np.abs(det - ref).max()
    assert err < 1e-12, f"noiseless rollout differs from closed-form Euler by {err:e}"
    # Noisy rollouts, both noise forms: finite, seeded, spread as expected.
    add = robot.rollout(x0, u, dt, noise=Additive.diag([0.05, 0.05, 0.1]), n=n, seed=7)
    dist = robot.rollout(x0, u, dt, noise=Disturbance.diag([0.001, 0.0005]), n=n, seed=7)
    for name, arr in (("additive", add), ("disturbance", dist)):
        assert arr.shape == (n, steps + 1, 3) and np.isfinite(arr).all(), name
        res[f"rollout_{name}"] = arr
    # One step of additive noise: the heading spread is sqrt(0.1) after the first step.
    sd = add[:, 1, 2].std()
    assert abs(sd - np.sqrt(0.1)) < 0.05, f"additive heading spread {sd}"

    # Quadrotor hover on lanes (RK4): stays at hover.
    quad = mm.Quadrotor.preset("crazyflie")
    qx = np.tile(quad.hover_state(), (17, 1))
    traj = quad.rollout(qx, np.tile(quad.hover_input(), (50, 1)), 0.002)
    assert np.abs(traj[:, -1] - traj[:, 0]).max() < 1e-9, "quadrotor left hover"
    res["quadrotor"] = traj

    # Multibody batch: ABA(RNEA(qdd)) = qdd.
    path, is_panda = (Path(a.urdf), "panda" in Path(a.urdf).name) if a.urdf else panda_urdf()
    if a.urdf_to:
        Path(a.urdf_to).write_text(str(path))
    arm = mc.Robot.from_urdf(str(path))
    rng = np.random.default_rng(3)
    rows = 203
    q = rng.uniform(-1, 1, (rows, arm.nq))
    qd = rng.uniform(-1, 1, (rows, arm.nv))
    qdd = rng.uniform(-1, 1, (rows, arm.nv))
    tau = arm.rnea(q, qd, qdd)
    back = arm.forward_dynamics(q, qd, tau)
    err = np.abs(back - qdd).max()
    assert err < 1e-8, f"ABA(RNEA(qdd)) differs from qdd by {err:e}"
    which = "panda" if is_panda else "two_link"
    res[f"rnea_{which}"], res[f"aba_{which}"] = tau, back
    print(f"rollouts, quadrotor, {'Panda' if is_panda else 'two-link'} rnea/aba: ok")

    if not a.no_demo:
        from motioncore.cli import main as cli

        with tempfile.TemporaryDirectory() as d:
            assert cli(["demo", "--quick", "--out", d]) == 0
            made = sorted(p.name for p in Path(d).iterdir())
            assert any(m.endswith(".png") for m in made) and any(
                m.endswith(".npz") for m in made), made
        print(f"motioncore demo --quick: ok ({len(made)} files)")

    np.savez(a.out, **res)
    if a.compare:
        ref = np.load(a.compare)
        # The arm's arrays are compared when both runs used the same arm.
        common = [k for k in res if k in ref.files and k != "level"]
        other = str(ref["level"])
        mixed = (level in FUSED) != (other in FUSED)
        for k in common:
            v, w = res[k], ref[k]
            same = np.array_equal(v.view(np.uint64), w.view(np.uint64))
            if not (mixed and k in FUSED_TOL):
                if not same:
                    d = np.abs(v - w).max()
                    print(f"smoke: {k} differs from {a.compare} (max {d:e})", file=sys.stderr)
                    return 1
                continue
            # Relative to the array's largest magnitude: trajectories pass through zero,
            # where an element's own relative difference says nothing about rounding.
            rel = float(np.abs(v - w).max() / max(np.abs(w).max(), 1e-300))
            if same or rel > FUSED_TOL[k]:
                print(f"smoke: {k} at {level} vs {other} ({a.compare}): relative difference "
                      f"{rel:e}, expected nonzero (fused vs unfused) and at most "
                      f"{FUSED_TOL[k]:e}", file=sys.stderr)
                return 1
            print(f"{k}: {level} vs {other} within {rel:.1e} relative (at most "
                  f"{FUSED_TOL[k]:.0e})")
        print(f"equal to {a.compare} ({other}): {', '.join(common)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
