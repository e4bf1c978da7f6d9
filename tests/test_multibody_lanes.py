"""Batched rnea / forward_dynamics / gravity / nonlinear_effects run 8 configurations per
vector (rust/src/multibody/batch.rs): every row of a batch must equal the single-row call to
1e-12 relative (the lanes' vector sin_cos is crate::fastmath's, the single call keeps
libm's; everything else is the same operations in the same order) on real robots (fixed
Panda and Talos, floating Solo12 and Talos), for full groups of 8, a remainder, the serial
(< 32 rows) and the parallel paths, shared rows, and external forces; a bad row in a batch
gives the single-row error.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import erd_path
from motioncore import Robot

ROBOTS = [
    ("panda", "panda_description/urdf/panda.urdf", False),
    ("talos", "talos_data/robots/talos_reduced.urdf", False),
    ("solo12", "solo_description/robots/solo12.urdf", True),
    ("talos_fb", "talos_data/robots/talos_reduced.urdf", True),
]


def same(a, b) -> bool:
    """Equal up to the lanes' rounding: 1e-12 relative to max(1, |b|)."""
    a, b = np.asarray(a), np.asarray(b)
    return bool(np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(b).max()))


def states(r, floating: bool, n: int, seed: int):
    rng = np.random.default_rng(seed)
    if floating:
        q = np.array([r.random_configuration(rng) for _ in range(n)])
    else:
        q = rng.uniform(-2.0, 2.0, size=(n, r.nq))
    v, a = rng.normal(size=(2, n, r.nv))
    return q, v, a


@pytest.mark.parametrize("name,sub,floating", ROBOTS, ids=[x[0] for x in ROBOTS])
@pytest.mark.parametrize("n", [5, 21, 45])
def test_batch_rows_are_the_single_rows(name, sub, floating, n):
    r = Robot.from_urdf(erd_path(sub), floating_base=floating)
    q, v, a = states(r, floating, n, seed=n)
    tau = r.rnea(q, v, a)
    acc = r.forward_dynamics(q, v, tau)
    g = r.gravity(q)
    nle = r.nonlinear_effects(q, v)
    shared = r.rnea(q, v[0], a)
    for k in range(n):
        assert same(tau[k], r.rnea(q[k], v[k], a[k])), k
        assert same(acc[k], r.forward_dynamics(q[k], v[k], tau[k])), k
        np.testing.assert_allclose(acc[k], a[k], rtol=1e-7, atol=1e-7)
        assert same(g[k], r.gravity(q[k])), k
        assert same(nle[k], r.nonlinear_effects(q[k], v[k])), k
        assert same(shared[k], r.rnea(q[k], v[0], a[k])), k


@pytest.mark.parametrize("name,sub,floating", ROBOTS, ids=[x[0] for x in ROBOTS])
def test_batch_external_forces(name, sub, floating):
    r = Robot.from_urdf(erd_path(sub), floating_base=floating)
    n = 13
    q, v, a = states(r, floating, n, seed=3)
    nbod = len(r.body_names)
    rng = np.random.default_rng(4)
    fe = rng.normal(size=(nbod, 6))
    tau = r.rnea(q, v, a, f_ext=fe)
    acc = r.forward_dynamics(q, v, tau, f_ext=fe)
    for k in range(n):
        assert same(tau[k], r.rnea(q[k], v[k], a[k], f_ext=fe)), k
        assert same(acc[k], r.forward_dynamics(q[k], v[k], tau[k], f_ext=fe)), k
    if not floating:  # a batch of forces, one per row
        fb = rng.normal(size=(n, nbod, 6))
        tau = r.rnea(q, v, a, f_ext=fb)
        for k in range(n):
            assert same(tau[k], r.rnea(q[k], v[k], a[k], f_ext=fb[k])), k


def test_bad_row_in_a_batch_is_the_single_row_error():
    r = Robot.from_urdf(erd_path("solo_description/robots/solo12.urdf"), floating_base=True)
    q, v, a = states(r, True, 19, seed=1)
    q[11, 3:7] = 0.0
    for f in (lambda: r.rnea(q, v, a), lambda: r.forward_dynamics(q, v, a),
              lambda: r.gravity(q)):
        with pytest.raises(ValueError, match="row 11 of the batch: .*non-zero norm"):
            f()
