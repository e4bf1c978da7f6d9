"""EKF/UKF predict against the Kalman formula and Monte Carlo; particle-filter steps."""

import numpy as np
import pytest
from motioncore.filters import (
    DegeneracyWarning,
    FilterDegeneracyError,
    ParticleFilter,
    ekf_predict,
    ukf_predict,
)
from motioncore.linear import LinearSystem
from motioncore.models import Pendulum, Unicycle
from motioncore.noise import Additive, Disturbance

A = np.array([[1.0, 0.1, 0.0], [-0.2, 0.9, 0.1], [0.0, 0.05, 0.97]])
B = np.array([[0.0], [0.1], [0.02]])
G = np.array([[0.05, 0.0], [1.0, 0.1], [0.0, 0.3]])
P = np.array([[0.5, 0.1, 0.0], [0.1, 0.3, 0.05], [0.0, 0.05, 0.2]])
Q = np.array([[0.04, 0.01], [0.01, 0.02]])


def test_ekf_predict_linear_is_the_kalman_formula():
    sys = LinearSystem(A=A, B=B, G=G, discrete=True, dt=0.1)
    x, u = np.array([1.0, -1.0, 0.5]), np.array([2.0])
    xp, Pp = ekf_predict(sys, x, P, u, 0.1, Q)
    np.testing.assert_allclose(xp, A @ x + B @ u, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(Pp, A @ P @ A.T + G @ Q @ G.T, rtol=1e-14, atol=1e-16)
    xu, Pu = ukf_predict(sys, x, P, u, 0.1, Q)
    np.testing.assert_allclose(xu, A @ x + B @ u, atol=1e-12)
    np.testing.assert_allclose(Pu, A @ P @ A.T + G @ Q @ G.T, rtol=1e-10, atol=1e-14)
    xu, Pu = ukf_predict(sys, x, P, u, 0.1, Q, alpha=1e-3)
    np.testing.assert_allclose(Pu, A @ P @ A.T + G @ Q @ G.T, rtol=1e-6, atol=1e-9)


def test_ekf_and_ukf_unicycle_match_monte_carlo_covariance():
    m = Unicycle()
    x, u, dt = np.array([1.0, 2.0, 0.6]), np.array([1.5, 0.4]), 0.1
    Pu = np.diag([1e-4, 2e-4, 1e-4])
    Qu = np.diag([1e-4, 4e-4])
    xp, Pp = ekf_predict(m, x, Pu, u, dt, Qu)
    rng = np.random.default_rng(0)
    parts = rng.multivariate_normal(x, Pu, size=100_000)
    pf = ParticleFilter(m, parts, noise=Disturbance(Qu), seed=4)
    pf.predict(u, dt)
    C = np.cov(pf.particles.T)
    # First order: agreement to Monte Carlo error (~sqrt(2/N) ~ 0.5%) plus O(sigma^2).
    np.testing.assert_allclose(Pp, C, rtol=0.03, atol=0.03 * np.diag(C).max())
    np.testing.assert_allclose(xp, pf.particles.mean(0), atol=3e-4)
    xu, Pk = ukf_predict(m, x, Pu, u, dt, Qu)
    np.testing.assert_allclose(Pk, C, rtol=0.03, atol=0.03 * np.diag(C).max())


def test_ekf_bad_input():
    m = Unicycle()
    x, u = np.zeros(3), np.array([1.0, 0.0])
    with pytest.raises(ValueError, match="Q: .*positive semi-definite"):
        ekf_predict(m, x, np.eye(3), u, 0.1, np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(ValueError, match="P: .*symmetric"):
        ekf_predict(m, x, np.array([[1.0, 0.5, 0], [0, 1, 0], [0, 0, 1]]), u, 0.1, np.eye(2))
    with pytest.raises(ValueError, match=r"Q: expected shape \(2, 2\)"):
        ekf_predict(m, x, np.eye(3), u, 0.1, np.eye(3))
    with pytest.raises(ValueError, match="dt"):
        ekf_predict(m, x, np.eye(3), u, 0.0, np.eye(2))
    with pytest.raises(ValueError, match="kappa"):
        ukf_predict(m, x, np.eye(3), u, 0.1, np.eye(2), kappa=-6.0)


def test_particle_filter_update_resample_estimate():
    m = Unicycle()
    rng = np.random.default_rng(2)
    parts = rng.normal(size=(50_000, 3))
    pf = ParticleFilter(m, parts, noise=Additive(np.eye(3) * 1e-4), seed=1)
    z = np.array([0.5, -0.3])

    def loglik(p):
        return -0.5 * np.sum((p[:, :2] - z) ** 2, axis=1) / 0.5**2

    ess = pf.update(loglik)
    w = np.exp(loglik(parts))
    w /= w.sum()
    assert abs(ess - 1 / np.sum(w**2)) < 1e-6 * ess
    assert abs(pf.ess() - ess) < 1e-6 * ess
    mean, cov = pf.estimate()
    np.testing.assert_allclose(mean, w @ parts, atol=1e-12)
    # Posterior of N(0,1) prior with N(z, 0.25) likelihood: mean 0.8 z.
    np.testing.assert_allclose(mean[:2], 0.8 * z, atol=0.02)
    for method in ["systematic", "stratified"]:
        q = ParticleFilter(m, parts, seed=7)
        q.update(loglik)
        wmean, wcov = q.estimate()
        idx = q.resample(method)
        assert idx.shape == (50_000,) and q.ess() == pytest.approx(50_000)
        # Within Monte Carlo error of the weighted mean.
        se = np.sqrt(np.diag(wcov) / ess)
        assert np.all(np.abs(q.particles.mean(0) - wmean) < 4 * se), (method, se)
    pf.predict([1.0, 0.0], 0.1)
    assert pf.particles.shape == (50_000, 3)


def test_particle_filter_seeded_and_degeneracy():
    m = Pendulum()
    p0 = np.zeros((100, 2))
    a = ParticleFilter(m, p0, noise=Disturbance([[0.1]]), seed=3)
    b = ParticleFilter(m, p0, noise=Disturbance([[0.1]]), seed=3)
    a.predict([0.0], 0.1)
    b.predict([0.0], 0.1)
    np.testing.assert_array_equal(a.particles, b.particles)
    a.predict([0.0], 0.1)
    assert not np.array_equal(a.particles, b.particles)
    with pytest.raises(FilterDegeneracyError, match="every particle has weight zero"):
        a.update(np.full(100, -np.inf))
    with pytest.raises(ValueError, match="NaN at particle 3|nan at particle 3"):
        a.update(np.where(np.arange(100) == 3, np.nan, 0.0))
    with pytest.raises(ValueError, match="log_likelihood: expected 100 values"):
        a.update(np.zeros(99))
    # The weights are untouched by a failed update.
    assert a.ess() == pytest.approx(100)
    ll = np.full(100, -1e6)
    ll[0] = 0.0
    with pytest.warns(DegeneracyWarning, match="effective sample size collapsed"):
        a.update(ll)
    assert a.degenerate
    a.resample()
    assert not a.degenerate and np.all(a.particles == a.particles[0])
    with pytest.raises(ValueError, match="method"):
        a.resample("multinomial-ish")
    with pytest.raises(ValueError, match=r"particles: expected shape \(N, 2\)"):
        ParticleFilter(m, np.zeros((5, 3)))


def test_beacon_localization_example(tmp_path):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "beacon_localization.py"
    spec = importlib.util.spec_from_file_location("beacon_localization", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "beacons.png"
    res = mod.run(particles=300, steps=60, seed=1, out=out)
    assert out.stat().st_size > 10_000
    assert res["rmse_pf"] < 0.3 and res["rmse_ekf"] < 0.3, res
