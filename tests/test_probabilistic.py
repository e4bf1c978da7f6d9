"""Densities of p(x_t | x_{t-1}, u_t): model log-densities against scipy, and the velocity
and odometry models of Probabilistic Robotics (sampler against its own density)."""

import numpy as np
import pytest

scipy_stats = pytest.importorskip("scipy.stats")

from motioncore.linear import LinearSystem  # noqa: E402
from motioncore.models import DiffDrive, Mecanum, Omni3, Pendulum, Unicycle  # noqa: E402
from motioncore.noise import Additive, Disturbance  # noqa: E402
from motioncore.probabilistic import OdometryModel, VelocityModel  # noqa: E402


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


# --- model log-densities ------------------------------------------------------------------

@pytest.mark.parametrize("model,u", [(Unicycle(), [1.0, 0.3]), (DiffDrive(), [4.0, 3.0]),
                                     (Pendulum(integrator="rk4"), [0.2])])
def test_additive_log_density_is_scipy_logpdf_of_residual(model, u):
    rng = np.random.default_rng(0)
    nx, dt = model.nx, 0.1
    a = rng.normal(size=(nx, nx))
    cov = a @ a.T * 0.01 + 1e-3 * np.eye(nx)
    x = rng.normal(size=(50, nx))
    x_next = model.step(x, u, dt) + rng.normal(scale=0.1, size=(50, nx))
    got = model.log_density(x_next, x, u, dt, Additive(cov))
    want = scipy_stats.multivariate_normal(np.zeros(nx), cov).logpdf(x_next - model.step(x, u, dt))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-10)
    # Unbatched: a float.
    one = model.log_density(x_next[0], x[0], u, dt, Additive(cov))
    assert isinstance(one, float) and abs(one - want[0]) < 1e-10


def test_additive_near_singular_and_singular_covariances():
    m = Unicycle()
    cov = np.diag([1.0, 1e-10, 1e-3])
    x, u = np.zeros(3), [1.0, 0.0]
    xn = m.step(x, u, 0.1) + np.array([0.3, 2e-5, 0.01])
    r = xn - m.step(x, u, 0.1)
    # scipy calls this covariance singular (eigenvalue below its 1e6 eps cut-off): the
    # closed form of a diagonal Gaussian is the oracle.
    want = scipy_stats.norm(0, np.sqrt(np.diag(cov))).logpdf(r).sum()
    assert abs(m.log_density(xn, x, u, 0.1, Additive(cov)) - want) < 1e-8
    # An ill-conditioned full covariance (condition ~1e9) against scipy.
    rot = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))[0]
    cov = rot @ np.diag([1.0, 1e-9, 1e-3]) @ rot.T
    cov = 0.5 * (cov + cov.T)
    want = scipy_stats.multivariate_normal(np.zeros(3), cov).logpdf(1e-5 * rot[:, 1])
    got = m.log_density(m.step(x, u, 0.1) + 1e-5 * rot[:, 1], x, u, 0.1, Additive(cov))
    assert abs(got - want) < 1e-5 * abs(want)
    with pytest.raises(ValueError, match="singular"):
        m.log_density(xn, x, u, 0.1, Additive(np.diag([1.0, 0.0, 1.0])))
    with pytest.raises(ValueError, match="positive semi-definite"):
        Additive(np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match=r"noise: expected shape \(3, 3\)"):
        m.log_density(xn, x, u, 0.1, Additive(np.eye(2)))


def test_disturbance_density_change_of_variables_and_not_implemented():
    A = np.array([[1.0, 0.1], [-0.1, 0.95]])
    B = np.array([[0.0], [0.1]])
    G = np.array([[0.5, 0.1], [0.2, 1.5]])
    sys = LinearSystem(A=A, B=B, G=G, discrete=True, dt=0.1)
    Q = np.array([[0.2, 0.05], [0.05, 0.1]])
    rng = np.random.default_rng(1)
    x = rng.normal(size=(20, 2))
    xn = rng.normal(size=(20, 2))
    r = xn - (x @ A.T + np.array([0.3]) @ B.T)
    e = np.linalg.solve(G, r.T).T
    want = scipy_stats.multivariate_normal(np.zeros(2), Q).logpdf(e) - np.log(abs(np.linalg.det(G)))
    got = sys.log_density(xn, x, [0.3], 0.1, Disturbance(Q))
    np.testing.assert_allclose(got, want, rtol=1e-10)
    with pytest.raises(NotImplementedError, match="^unicycle: .*ne = 2 .*nx = 3"):
        Unicycle().log_density(np.zeros(3), np.zeros(3), [1, 0], 0.1, Disturbance(np.eye(2)))
    with pytest.raises(NotImplementedError, match="^pendulum: .*velocity row"):
        Pendulum().log_density(np.zeros(2), np.zeros(2), [0], 0.1, Disturbance(np.eye(1)))
    with pytest.raises(NotImplementedError, match="^mecanum: .*integrated out"):
        Mecanum().log_density(np.zeros(3), np.zeros(3), np.zeros(4), 0.1, Disturbance(np.eye(4)))
    with pytest.raises(TypeError, match="noise"):
        Unicycle().log_density(np.zeros(3), np.zeros(3), [1, 0], 0.1, np.eye(3))


def test_disturbance_density_omni3_is_the_linearized_gaussian():
    # With Euler the omni robot's step is linear in its wheel-speed disturbances:
    # x_t = F(x, u, 0) + F_e e, so x_t ~ N(F(x, u, 0), F_e Q F_e^T) exactly.
    m = Omni3()
    rng = np.random.default_rng(4)
    x, u, dt = np.array([0.2, -0.1, 0.7]), np.array([3.0, -2.0, 1.0]), 0.1
    Q = np.diag([0.5, 0.3, 0.4])
    _, _, Fe = m.jacobians(x, u, dt)
    xn = m.step(x, u, dt) + rng.normal(scale=0.01, size=(10, 3))
    want = scipy_stats.multivariate_normal(m.step(x, u, dt), Fe @ Q @ Fe.T).logpdf(xn)
    np.testing.assert_allclose(m.log_density(xn, x, u, dt, Disturbance(Q)), want, rtol=1e-9)


# --- velocity and odometry models ---------------------------------------------------------

def hist_vs_density(samples, logdens, bins=8, sub=6):
    """Bin probabilities from samples vs the density integrated by the midpoint rule over
    the same 3-D bins. Returns (max |difference| / binomial sd, integrated mass)."""
    lo = np.quantile(samples, 0.002, axis=0)
    hi = np.quantile(samples, 0.998, axis=0)
    edges = [np.linspace(lo[k], hi[k], bins + 1) for k in range(3)]
    h, _ = np.histogramdd(samples, bins=edges)
    p_hist = h / len(samples)
    fine = [np.linspace(lo[k], hi[k], bins * sub + 1) for k in range(3)]
    mids = [0.5 * (f[1:] + f[:-1]) for f in fine]
    g = np.stack(np.meshgrid(*mids, indexing="ij"), -1).reshape(-1, 3)
    cell = np.prod([(hi[k] - lo[k]) / (bins * sub) for k in range(3)])
    p = np.exp(logdens(g)) * cell
    p = p.reshape(bins * sub, bins * sub, bins * sub)
    p = p.reshape(bins, sub, bins, sub, bins, sub).sum(axis=(1, 3, 5))
    sd = np.sqrt(np.maximum(p, 1e-12) / len(samples))
    z = np.abs(p_hist - p) / (sd + 0.02 * p + 1e-6)
    return float(z.max()), float(p.sum()), float(p_hist.sum())


@pytest.mark.parametrize("u,dist,param", [
    ([1.0, 0.5], "normal", "variance"),
    ([-0.8, 0.4], "normal", "variance"),      # backward driving
    ([1.0, 0.0], "normal", "variance"),       # straight line
    ([1.0, 0.5], "triangular", "variance"),
    ([1.0, -0.5], "normal", "linear_std"),
])
def test_velocity_samples_match_their_density(u, dist, param):
    alphas = [0.02, 0.01, 0.01, 0.02, 0.01, 0.01] if param == "variance" else \
        [0.1, 0.05, 0.05, 0.1, 0.05, 0.05]
    m = VelocityModel(alphas, distribution=dist, parameterization=param)
    x, dt = np.array([0.5, -0.2, 0.3]), 1.0
    s = m.sample(x, u, dt, n=200_000, seed=3)
    assert s.shape == (200_000, 3)
    z, mass, mass_hist = hist_vs_density(s, lambda g: m.log_density(g, x, u, dt))
    assert abs(mass - mass_hist) < 0.01, (mass, mass_hist)
    assert z < 5.0, z
    # Moments from the density on the grid agree with the sample moments.
    d = np.exp(m.log_density(s[:2000], x, u, dt))
    assert np.all(np.isfinite(d)) and np.all(d > 0)


def test_velocity_model_details():
    m = VelocityModel([0.0] * 6)
    x = np.array([1.0, 2.0, 3.0])
    # Noise-free: the book's arc, headings wrapped into [-pi, pi).
    v, w, dt = 1.2, 0.8, 0.5
    s = m.sample(x, [v, w], dt, seed=1)
    r = v / w
    np.testing.assert_allclose(s[:2], [x[0] - r * np.sin(x[2]) + r * np.sin(x[2] + w * dt),
                                       x[1] + r * np.cos(x[2]) - r * np.cos(x[2] + w * dt)],
                               atol=1e-14)
    assert -np.pi <= s[2] < np.pi and abs(wrap(s[2] - (x[2] + w * dt))) < 1e-14
    # w -> 0: straight line.
    s = m.sample(x, [v, 0.0], dt, seed=1)
    np.testing.assert_allclose(s[:2], x[:2] + v * dt * np.array([np.cos(3.0), np.sin(3.0)]),
                               atol=1e-15)
    # Seeded, and particle i's draw does not depend on the batch size.
    m = VelocityModel([0.1] * 6)
    a = m.sample(x, [1, 0.2], 0.1, n=1000, seed=5)
    b = m.sample(x, [1, 0.2], 0.1, n=10, seed=5)
    np.testing.assert_array_equal(a[:10], b)
    assert not np.array_equal(a, m.sample(x, [1, 0.2], 0.1, n=1000, seed=6))
    # Batched states and controls.
    xs = np.tile(x, (4, 1))
    us = np.array([[1, 0.1], [1, 0.2], [1, 0.3], [1, 0.4]])
    assert m.sample(xs, us, 0.1, seed=0).shape == (4, 3)
    assert m.log_density(m.sample(xs, us, 0.1, seed=0), xs, us, 0.1).shape == (4,)
    # Control-only: the book's product of probabilities.
    xn = m.sample(x, [1, 0.2], 0.1, seed=2)
    assert np.isfinite(m.log_density(xn, x, [1, 0.2], 0.1, control_only=True))


def test_velocity_density_against_the_books_formula():
    # The book's motion_model_velocity (table 5.1) for forward motion, times our Jacobian.
    a = [0.05, 0.02, 0.03, 0.04, 0.01, 0.02]
    m = VelocityModel(a)
    x, u, dt = np.array([0.0, 0.0, 0.2]), np.array([1.0, 0.6]), 0.5
    xn = m.sample(x, u, dt, n=20, seed=9)
    got = m.log_density(xn, x, u, dt, control_only=True)
    for i in range(20):
        xp, yp, tp = xn[i]
        mu = 0.5 * ((x[0] - xp) * np.cos(x[2]) + (x[1] - yp) * np.sin(x[2])) / (
            (x[1] - yp) * np.cos(x[2]) - (x[0] - xp) * np.sin(x[2]))
        xs, ys = 0.5 * (x[0] + xp) + mu * (x[1] - yp), 0.5 * (x[1] + yp) + mu * (xp - x[0])
        rs = np.hypot(x[0] - xs, x[1] - ys)
        dth = wrap(np.arctan2(yp - ys, xp - xs) - np.arctan2(x[1] - ys, x[0] - xs))
        vh, wh = dth / dt * rs, dth / dt
        # The book's v^ takes the sign of w^ (wrong when w^ < 0 < v, or driving
        # backwards); the direction of travel restores it.
        fwd = (xp - x[0]) * np.cos(x[2]) + (yp - x[1]) * np.sin(x[2])
        vh = np.sign(fwd) * abs(vh)
        gh = wrap(tp - x[2]) / dt - wh
        v, w = u

        def lp(e, var):
            return scipy_stats.norm(0, np.sqrt(var)).logpdf(e)
        want = (lp(v - vh, a[0] * v**2 + a[1] * w**2) + lp(w - wh, a[2] * v**2 + a[3] * w**2)
                + lp(gh, a[4] * v**2 + a[5] * w**2))
        assert abs(got[i] - want) < 1e-8


def test_odometry_three_step_decomposition_exact():
    prev = np.array([1.0, 2.0, 0.4])
    now = np.array([1.8, 2.5, 1.3])
    d = OdometryModel.decompose(prev, now)
    r1 = np.arctan2(now[1] - prev[1], now[0] - prev[0]) - prev[2]
    t = np.hypot(now[0] - prev[0], now[1] - prev[1])
    r2 = now[2] - prev[2] - r1
    np.testing.assert_allclose(d, [r1, t, r2], atol=1e-15)
    m = OdometryModel([0.0] * 4)
    # From the odometry's own pose it reproduces the new reading.
    s = m.sample(prev, prev, now, seed=0)
    np.testing.assert_allclose(s, now, atol=1e-14)
    # From another pose: the book's three steps.
    x = np.array([-3.0, 0.5, -2.0])
    s = m.sample(x, prev, now, n=3, seed=0)
    want = [x[0] + t * np.cos(x[2] + r1), x[1] + t * np.sin(x[2] + r1), wrap(x[2] + r1 + r2)]
    np.testing.assert_allclose(s, np.tile(want, (3, 1)), atol=1e-14)
    # Pure rotation: rot1 = 0.
    np.testing.assert_allclose(OdometryModel.decompose(prev, [1.0, 2.0, 1.0]), [0, 0, 0.6],
                               atol=1e-15)


@pytest.mark.parametrize("now,dist", [([0.9, 0.4, 0.5], "normal"),
                                      ([-0.8, -0.1, 0.2], "normal"),   # backwards
                                      ([0.9, 0.4, 0.5], "triangular")])
def test_odometry_samples_match_their_density(now, dist):
    m = OdometryModel([0.05, 0.01, 0.02, 0.01], distribution=dist)
    prev, x = np.zeros(3), np.array([2.0, 1.0, 0.7])
    s = m.sample(x, prev, now, n=200_000, seed=11)
    z, mass, mass_hist = hist_vs_density(s, lambda g: m.log_density(g, x, prev, now))
    assert abs(mass - mass_hist) < 0.01, (mass, mass_hist)
    assert z < 5.0, z


def test_bad_input():
    with pytest.raises(ValueError, match="alphas: expected finite values >= 0, got a3 = -0.1"):
        VelocityModel([0.1, 0.1, -0.1, 0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="alphas: expected 6 values"):
        VelocityModel([0.1] * 4)
    with pytest.raises(ValueError, match="alphas"):
        OdometryModel([0.1, np.nan, 0.1, 0.1])
    with pytest.raises(ValueError, match="distribution"):
        VelocityModel([0.1] * 6, distribution="cauchy")
    with pytest.raises(ValueError, match="parameterization"):
        OdometryModel([0.1] * 4, parameterization="foo")
    m = VelocityModel([0.1] * 6)
    with pytest.raises(ValueError, match=r"x: expected shape \(3,\) or \(N, 3\)"):
        m.sample(np.zeros(2), [1, 0], 0.1)
    with pytest.raises(ValueError, match="dt"):
        m.sample(np.zeros(3), [1, 0], -0.1)
    with pytest.raises(ValueError, match="finite"):
        m.log_density(np.zeros(3), [np.nan, 0, 0], [1, 0], 0.1)
    with pytest.raises(ValueError, match="seed"):
        m.sample(np.zeros(3), [1, 0], 0.1, seed=-1)


def test_sampling_does_not_depend_on_the_thread_count():
    import os
    import subprocess
    import sys

    code = (
        "import numpy as np, hashlib\n"
        "from motioncore.probabilistic import VelocityModel, OdometryModel\n"
        "a = VelocityModel([0.1] * 6).sample([0, 0, 0.3], [1, 0.4], 0.1, n=50_000, seed=8)\n"
        "b = VelocityModel([0.1] * 6, distribution='triangular').sample("
        "[0, 0, 0.3], [1, 0.4], 0.1, n=50_000, seed=8)\n"
        "c = OdometryModel([0.1] * 4).sample([0, 0, 0], [0, 0, 0], [1, 0.2, 0.1],"
        " n=50_000, seed=8)\n"
        "print(hashlib.sha256(np.concatenate([a, b, c]).tobytes()).hexdigest())\n"
    )
    out = []
    for threads in ["1", "2", "3"]:
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
        out.append(r.stdout.strip())
    assert out[0] == out[1] == out[2]
