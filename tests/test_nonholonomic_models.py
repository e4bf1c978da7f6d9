"""The reduced nonholonomic models as MotionModels (rollout) and user systems from Python
callables (docs/models/nonholonomic.md, "Constrained dynamics")."""

import motioncore.models as mm
import numpy as np
import pytest
from motioncore import nonholonomic as nh
from motioncore.config import BicycleDynamicConfig, UnicycleDynamicConfig
from motioncore.models import MODELS


def rk4(f, x0, U, dt):
    xs = [np.asarray(x0, float)]
    for u in U:
        x = xs[-1]
        k1 = f(x, u)
        k2 = f(x + dt / 2 * k1, u)
        k3 = f(x + dt / 2 * k2, u)
        k4 = f(x + dt * k3, u)
        xs.append(x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
    return np.array(xs)


def test_kinds_configs_and_classes():
    import motioncore

    kinds = motioncore._core.model_kinds()
    for kind, cls in (("unicycle_dynamic", mm.UnicycleDynamic),
                      ("bicycle_dynamic", mm.BicycleDynamic)):
        assert kind in kinds and MODELS[kind] is cls
    m = mm.BicycleDynamic(wheelbase=2.0, mass=3.0, inertia=0.4, steer_inertia=0.02)
    assert m.config == BicycleDynamicConfig(2.0, 3.0, 0.4, 0.02)
    assert (m.wheelbase, m.mass, m.inertia, m.steer_inertia) == (2.0, 3.0, 0.4, 0.02)
    assert m.nx == 6 and m.nu == 2
    assert list(m.state_names) == ["x", "y", "th", "phi", "v", "w"]
    u = mm.UnicycleDynamic(UnicycleDynamicConfig(mass=2.0, inertia=0.5))
    assert u.nx == 5 and list(u.input_names) == ["force", "torque"]
    with pytest.raises(ValueError, match="mass"):
        mm.UnicycleDynamic(mass=-1.0)
    with pytest.raises(ValueError, match="steer_inertia"):
        BicycleDynamicConfig(steer_inertia=0.0)


def test_unicycle_rollout_matches_closed_form_and_rust_terms():
    """Constant force, no torque: ``v = v0 + F/m t``, ``th = th0 + w0 t``, and
    ``x = x0 + [(v0 + a s) sin(th)/w0 + a cos(th)/w0^2]_0^t`` (and the like for ``y``).
    The RK4 rollout (dt = 0.01) matches it to 1e-9 and equals, to 1e-12, RK4 in numpy on
    the reduced terms evaluated in Rust (``UnicycleDynamics.deriv``)."""
    mass, inertia, force = 2.0, 0.5, 0.6
    model = mm.UnicycleDynamic(mass=mass, inertia=inertia, integrator="rk4")
    x0 = np.array([0.3, -0.2, 0.4, 1.1, 0.7])
    dt, T = 0.01, 200
    U = np.tile([force, 0.0], (T, 1))
    traj = model.rollout(x0, U, dt)
    assert traj.shape == (T + 1, 5)
    t = dt * np.arange(T + 1)
    a, v0, w0, th0 = force / mass, x0[3], x0[4], x0[2]
    th = th0 + w0 * t

    def prim(s, th_s, f, g):
        return (v0 + a * s) * f(th_s) / w0 + a * g(th_s) / w0**2

    x = x0[0] + prim(t, th, np.sin, np.cos) - prim(0, th0, np.sin, np.cos)
    y = x0[1] + prim(t, th, lambda z: -np.cos(z), np.sin) - prim(0, th0, lambda z: -np.cos(z),
                                                                    np.sin)
    want = np.column_stack([x, y, th, v0 + a * t, np.full_like(t, w0)])
    np.testing.assert_allclose(traj, want, atol=1e-9)
    ref = rk4(nh.UnicycleDynamics(mass, inertia).deriv, x0, U, dt)
    np.testing.assert_allclose(traj, ref, rtol=1e-12, atol=1e-12)
    # Many particles at once give the same trajectory each.
    many = model.rollout(np.tile(x0, (3, 1)), U, dt)
    np.testing.assert_allclose(many[2], traj, rtol=0, atol=1e-15)


def test_bicycle_rollout_matches_rust_terms_and_constraints():
    dyn = nh.BicycleDynamics(wheelbase=1.5, mass=2.0, inertia=0.3, steer_inertia=0.05)
    model = mm.BicycleDynamic(wheelbase=1.5, mass=2.0, inertia=0.3, steer_inertia=0.05,
                              integrator="rk4")
    x0 = np.array([0.0, 0.5, 0.2, 0.1, 1.0, 0.2])
    dt, T = 0.005, 300
    tt = dt * np.arange(T)
    U = np.column_stack([0.5 * np.cos(tt), 0.02 * np.sin(3 * tt)])
    traj = model.rollout(x0, U, dt)
    ref = rk4(dyn.deriv, x0, U, dt)
    np.testing.assert_allclose(traj, ref, rtol=1e-11, atol=1e-11)
    # The rolling constraints A^T qdot = 0 hold along the rollout (qdot = G v).
    for x in traj[::50]:
        t = dyn.terms(x[:4], x[4:])
        np.testing.assert_allclose(t.A.T @ (t.G @ x[4:]), 0, atol=1e-13)
    with pytest.raises(ValueError, match="phi"):
        model.rollout([0, 0, 0, np.pi / 2, 1, 0], U[:3], dt)


def _unicycle_callables(mass, inertia):
    def G(q):
        return [[np.cos(q[2]), 0], [np.sin(q[2]), 0], [0, 1]]

    return dict(B=lambda q: np.diag([mass, mass, inertia]), nvec=lambda q, qd: np.zeros(3),
                S=G, G=G)


def _bicycle_callables(wb, mass, inertia, steer):
    def G(q):
        return [[np.cos(q[2]), 0], [np.sin(q[2]), 0], [np.tan(q[3]) / wb, 0], [0, 1]]

    def S(q):
        return [[np.cos(q[2]), 0], [np.sin(q[2]), 0], [0, 0], [0, 1]]

    def Gdot_v(q, v):
        thd = np.tan(q[3]) / wb * v[0]
        return np.array([-np.sin(q[2]) * thd * v[0], np.cos(q[2]) * thd * v[0],
                         v[1] / (np.cos(q[3]) ** 2 * wb) * v[0], 0])

    return dict(B=lambda q: np.diag([mass, mass, inertia, steer]),
                nvec=lambda q, qd: np.zeros(4), S=S, G=G), Gdot_v


def test_user_dynamics_equals_built_in_unicycle_and_bicycle():
    rng = np.random.default_rng(4)
    uni = nh.UserDynamics(3, 2, **_unicycle_callables(2.0, 0.5))
    ref = nh.UnicycleDynamics(2.0, 0.5)
    cb, gdot = _bicycle_callables(1.7, 3.0, 0.4, 0.05)
    bike_fd = nh.UserDynamics(4, 2, **cb)
    bike = nh.UserDynamics(4, 2, **cb, Gdot_v=gdot)
    bref = nh.BicycleDynamics(1.7, 3.0, 0.4, 0.05)
    for _ in range(20):
        q = rng.uniform(-1.2, 1.2, 3)
        v, a, tau = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
        t, r = uni.terms(q, v), ref.terms(q, v)
        for k in (0, 2, 3, 4, 5):  # M, G^T S, B, S, G
            np.testing.assert_allclose(t[k], r[k], rtol=1e-12, atol=1e-14)
        # m(q, v) = 0 here; the finite-difference Gdot v leaves ~1e-12.
        np.testing.assert_allclose(t.m, r.m, atol=1e-10)
        np.testing.assert_allclose(t.A.T @ t.G, 0, atol=1e-14)
        np.testing.assert_allclose(uni.vdot(q, v, tau), ref.vdot(q, v, tau), rtol=1e-10,
                                   atol=1e-10)
        tau_pfl = uni.pfl(q, v, a)
        np.testing.assert_allclose(tau_pfl, ref.pfl(q, v, a), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(uni.vdot(q, v, tau_pfl), a, rtol=1e-10, atol=1e-12)
        qd = uni.G(q) @ v
        np.testing.assert_allclose(uni.pseudo_velocities(q, qd), v, rtol=1e-12)
        np.testing.assert_allclose(uni.pseudo_velocities(q, qd),
                                   ref.pseudo_velocities(q, qd), rtol=1e-12)
        x = np.concatenate([q, v])
        np.testing.assert_allclose(uni.deriv(x, tau), ref.deriv(x, tau), rtol=1e-10,
                                   atol=1e-10)
        # The bicycle has m(q, v) != 0 (Gdot v): exact with Gdot_v, finite differences
        # otherwise.
        q4 = np.append(rng.uniform(-2, 2, 3), rng.uniform(-1.1, 1.1))
        tb, rb = bike.terms(q4, v), bref.terms(q4, v)
        for got, want in zip(tb[:6], rb[:6], strict=True):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(bike_fd.terms(q4, v).m, rb.m, rtol=1e-7, atol=1e-8)
        tau_b = bike.pfl(q4, v, a)
        np.testing.assert_allclose(tau_b, bref.pfl(q4, v, a), rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(bike.vdot(q4, v, tau_b), a, rtol=1e-10, atol=1e-12)


def test_user_dynamics_bad_input():
    cb = _unicycle_callables(1.0, 1.0)
    with pytest.raises(ValueError, match="n: expected a positive integer"):
        nh.UserDynamics(0, 2, **cb)
    with pytest.raises(TypeError, match="B: expected a callable"):
        nh.UserDynamics(3, 2, **{**cb, "B": 1.0})
    bad = nh.UserDynamics(3, 2, **{**cb, "B": lambda q: np.eye(2)})
    with pytest.raises(ValueError, match=r"B\(q\): expected shape \(3, 3\), got \(2, 2\)"):
        bad.terms([0, 0, 0], [1, 0])
    with pytest.raises(ValueError, match=r"q: expected shape \(3,\)"):
        nh.UserDynamics(3, 2, **cb).terms([0, 0], [1, 0])
    with pytest.raises(ValueError, match="finite"):
        nh.UserDynamics(3, 2, **cb).terms([0, np.nan, 0], [1, 0])
    # An actuator that cannot turn: G^T S singular, PFL refuses.
    nots = nh.UserDynamics(3, 2, **{**cb, "S": lambda q: [[np.cos(q[2]), 0],
                                                          [np.sin(q[2]), 0], [0, 0]]})
    with pytest.raises(ValueError, match="singular"):
        nots.pfl([0, 0, 0.3], [1, 0], [0, 0])


def test_reduced_model_jacobians_match_finite_differences():
    m = mm.BicycleDynamic(wheelbase=1.5, integrator="rk4")
    x, u, dt = np.array([0.1, 0.2, 0.3, 0.2, 1.0, 0.1]), np.array([0.5, 0.1]), 0.01
    F, Gu, _ = m.jacobians(x, u, dt)
    h = 1e-6
    Ffd = np.column_stack([(m.step(x + h * e, u, dt) - m.step(x - h * e, u, dt)) / (2 * h)
                           for e in np.eye(6)])
    Gfd = np.column_stack([(m.step(x, u + h * e, dt) - m.step(x, u - h * e, dt)) / (2 * h)
                           for e in np.eye(2)])
    np.testing.assert_allclose(F, Ffd, atol=1e-8)
    np.testing.assert_allclose(Gu, Gfd, atol=1e-8)
