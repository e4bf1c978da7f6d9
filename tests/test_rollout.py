"""Batched noisy rollouts: shapes, statistics against the covariance, reproducibility
whatever the thread count and chunking."""

import os
import subprocess
import sys

import motioncore.models as mm
import numpy as np
import pytest
from motioncore.noise import Additive, Disturbance
from scipy import stats


def test_shapes_and_initial_state(rng):
    m = mm.Unicycle()
    U = np.tile([1.0, 0.2], (7, 1))
    assert m.rollout([0, 0, 0], U, 0.1).shape == (8, 3)
    tr = m.rollout([1, 2, 3], U, 0.1, n=4)
    assert tr.shape == (4, 8, 3)
    np.testing.assert_array_equal(tr[:, 0], np.tile([1, 2, 3], (4, 1)))
    X0 = rng.normal(size=(6, 3))
    UU = rng.normal(size=(6, 7, 2))
    tr = m.rollout(X0, UU, 0.1)
    assert tr.shape == (6, 8, 3)
    np.testing.assert_array_equal(tr[:, 0], X0)
    # Per-particle inputs: each trajectory equals its own single rollout.
    for i in range(6):
        np.testing.assert_array_equal(tr[i], m.rollout(X0[i], UU[i], 0.1))
    # Without noise every particle follows step().
    x = X0[2]
    for k in range(7):
        x = m.step(x, UU[2, k], 0.1)
    np.testing.assert_array_equal(tr[2, -1], x)


def test_additive_one_step_statistics():
    cov = np.array([[0.05, 0.02, 0.0], [0.02, 0.04, -0.01], [0.0, -0.01, 0.1]])
    m = mm.Unicycle()
    n = 200_000
    x0, u = np.array([1.0, 2.0, 0.5]), np.array([1.0, 0.3])
    tr = m.rollout(x0, u[None], 0.1, noise=Additive(cov), n=n, seed=3)
    res = tr[:, 1] - m.step(x0, u, 0.1)
    se_mean = np.sqrt(np.diag(cov) / n)
    assert np.all(np.abs(res.mean(0)) < 4 * se_mean)
    C = np.cov(res.T)
    se_cov = np.sqrt((np.outer(np.diag(cov), np.diag(cov)) + cov**2) / n)
    assert np.all(np.abs(C - cov) < 4.5 * se_cov), (C, cov)
    # Each component is normal: Kolmogorov-Smirnov against N(0, C_ii).
    for i in range(3):
        p = stats.kstest(res[:20000, i] / np.sqrt(cov[i, i]), "norm").pvalue
        assert p > 1e-3


def test_disturbance_noise_is_the_speed_heading_noise():
    # One Euler step: x_1 = (v + e_v) cos(e_th) dt, th_1 = e_th + w dt from th = 0.
    R = np.diag([0.01, 0.05])
    n = 200_000
    tr = mm.Unicycle().rollout([0, 0, 0], [[1.0, 0.3]], 0.1, noise=Disturbance(R), n=n, seed=5)
    e_th = tr[:, 1, 2] - 0.03
    assert e_th.var() == pytest.approx(0.05, rel=0.02)
    e_v = tr[:, 1, 0] / (0.1 * np.cos(e_th)) - 1.0
    assert e_v.var() == pytest.approx(0.01, rel=0.02)
    assert abs(np.corrcoef(e_v, e_th)[0, 1]) < 0.01


def test_both_noises_and_seeds():
    m = mm.Unicycle()
    U = np.tile([1.0, 0.3], (20, 1))
    noise = [Additive.diag([0.01, 0.01, 0.02]), Disturbance.diag([0.001, 0.0005])]
    a = m.rollout([0, 0, 0], U, 0.1, noise=noise, n=100, seed=9)
    b = m.rollout([0, 0, 0], U, 0.1, noise=noise, n=100, seed=9)
    c = m.rollout([0, 0, 0], U, 0.1, noise=noise, n=100, seed=10)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # Chunked (progress) runs give the same numbers.
    d = m.rollout([0, 0, 0], U, 0.1, noise=noise, n=100, seed=9, progress=True)
    np.testing.assert_array_equal(a, d)


def test_same_numbers_with_one_and_two_threads(tmp_path):
    code = (
        "import numpy as np, motioncore.models as mm\n"
        "from motioncore.noise import Additive, Disturbance\n"
        "tr = mm.Unicycle(integrator='rk4').rollout([0, 0, 0], np.tile([1, 0.3], (50, 1)), 0.1,"
        " noise=[Additive.diag([.05, .05, .1]), Disturbance.diag([.001, .05])], n=20000,"
        " seed=11)\n"
        "np.save(r'{out}', tr)\n"
    )
    outs = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}.npy"
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        subprocess.run([sys.executable, "-c", code.format(out=out)], check=True, env=env)
        outs.append(np.load(out))
    np.testing.assert_array_equal(outs[0], outs[1])


def test_pickle_round_trip():
    import pickle

    for m in (mm.Unicycle(integrator="rk4"), mm.DiffDrive(track=0.4),
              mm.BicycleSteered(drive="front"), mm.Pendulum(mass=2.0)):
        m2 = pickle.loads(pickle.dumps(m))
        assert type(m2) is type(m) and m2.config == m.config and m2.integrator == m.integrator
        x = np.zeros(m.nx) + 0.1
        u = np.ones(m.nu) * 0.2
        np.testing.assert_array_equal(m.step(x, u, 0.1), m2.step(x, u, 0.1))


def test_out_argument_and_edge_sizes():
    m = mm.Unicycle()
    U = np.tile([1.0, 0.3], (5, 1))
    ref = m.rollout([0, 0, 0], U, 0.1, noise=Additive.diag([0.1, 0.1, 0.1]), n=7, seed=2)
    out = np.empty((7, 6, 3))
    res = m.rollout([0, 0, 0], U, 0.1, noise=Additive.diag([0.1, 0.1, 0.1]), n=7, seed=2,
                    out=out)
    assert res is out
    np.testing.assert_array_equal(out, ref)
    with pytest.raises(ValueError, match=r"out: expected .* shape \(7, 6, 3\)"):
        m.rollout([0, 0, 0], U, 0.1, n=7, out=np.empty((7, 5, 3)))
    ro = np.empty((7, 6, 3))
    ro.setflags(write=False)
    with pytest.raises(ValueError, match="out: the array is read-only"):
        m.rollout([0, 0, 0], U, 0.1, n=7, out=ro)
    # No steps: the initial states only; no particles: an empty batch.
    assert m.rollout([1, 2, 3], np.zeros((0, 2)), 0.1, n=2).tolist() == [[[1, 2, 3]]] * 2
    assert m.rollout([1, 2, 3], U, 0.1, n=0).shape == (0, 6, 3)


def test_a_noise_holds_its_one_factor():
    """Additive / Disturbance factor their covariance once, in the core, and rollouts use
    that factor: S S^T = cov (to rounding; the lower-triangular Cholesky factor for a
    positive-definite cov, checked against numpy's), a rollout with the noise object equals
    one with the bare covariance factored again by the core, bit for bit, and a pickled
    noise gives the same numbers."""
    import pickle

    from motioncore import _core

    cov = np.array([[0.05, 0.01, 0.0], [0.01, 0.05, 0.0], [0.0, 0.0, 0.1]])
    a = Additive(cov)
    assert isinstance(a.gaussian, _core.Gaussian) and a.gaussian.dim == 3
    s = a.factor
    np.testing.assert_allclose(s @ s.T, cov, rtol=0, atol=1e-16)
    np.testing.assert_allclose(s, np.linalg.cholesky(cov), rtol=0, atol=1e-16)
    singular = Disturbance(np.diag([0.01, 0.0]))  # noise on one input only
    np.testing.assert_allclose(singular.factor @ singular.factor.T, singular.cov, atol=1e-18)
    m = mm.Unicycle()
    x0, U = np.zeros(3), np.tile([1.0, 0.3], (20, 1))
    with_object = m.rollout(x0, U, 0.1, [a, singular], n=64, seed=7)
    with_arrays = m._rollout(x0, U, 0.1, cov, singular.cov, 64, 7)
    assert np.array_equal(with_object, with_arrays)
    b = pickle.loads(pickle.dumps(a))
    assert isinstance(b, Additive) and np.array_equal(b.cov, cov) and b is not a
    assert np.array_equal(m.rollout(x0, U, 0.1, b, n=64, seed=7),
                          m.rollout(x0, U, 0.1, a, n=64, seed=7))
    g = pickle.loads(pickle.dumps(a.gaussian))
    assert np.array_equal(g.factor, a.factor)
    with pytest.raises(AttributeError):
        a.cov = np.eye(3)
    with pytest.raises(ValueError, match=r"additive covariance must be \(3, 3\) for this "
                       r"model \(nx = 3\), got \(2, 2\)"):
        m.rollout(x0, U, 0.1, Additive(np.eye(2)), n=2, seed=1)
