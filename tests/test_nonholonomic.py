"""The nonholonomic toolkit (docs/models/nonholonomic.md): identities, round trips, the
bicycle's matrices of Siciliano et al. 2009, §11.1–11.2, nonholonomy, PFL and the reduced
model against the multiplier form."""

import motioncore.models as mm
import numpy as np
import pytest
from motioncore import nonholonomic as nh

rng = np.random.default_rng(6)


def _q(n, N=1000, th=3.0, phi=1.2):
    q = rng.uniform(-5, 5, (N, n))
    q[:, 2] = rng.uniform(-th, th, N)
    if n == 4:
        q[:, 3] = rng.uniform(-phi, phi, N)
    return q


@pytest.mark.parametrize("sys", [nh.Unicycle(), nh.Bicycle(wheelbase=2.5, drive="front"),
                                 nh.Bicycle(wheelbase=2.5, drive="rear")])
def test_at_g_zero_and_qdot(sys):
    q = _q(sys.n)
    A, G = sys.A(q), sys.G(q)
    assert A.shape == (1000, sys.n, sys.k) and G.shape == (1000, sys.n, sys.m)
    assert np.abs(np.einsum("nik,nim->nkm", A, G)).max() < 1e-13
    u = rng.normal(size=(1000, 2))
    qd = sys.qdot(q, u)
    np.testing.assert_allclose(qd, np.einsum("nim,nm->ni", G, u), atol=1e-14)
    assert np.abs(np.einsum("nik,ni->nk", A, qd)).max() < 1e-12
    np.testing.assert_allclose(sys.G(q[3]), G[3])


def test_bicycle_matrices_in_closed_form():
    th, phi, wb = 0.4, -0.3, 2.0
    q = np.array([1.0, 2.0, th, phi])
    b = nh.Bicycle(wheelbase=wb, drive="front")
    np.testing.assert_allclose(b.A(q).T, [[np.sin(th), -np.cos(th), 0, 0],
                                          [np.sin(th + phi), -np.cos(th + phi),
                                           -wb * np.cos(phi), 0]], atol=1e-15)
    np.testing.assert_allclose(b.G(q)[:, 0], [np.cos(th) * np.cos(phi),
                                              np.sin(th) * np.cos(phi), np.sin(phi) / wb, 0],
                               atol=1e-15)
    r = nh.Bicycle(wheelbase=wb, drive="rear")
    np.testing.assert_allclose(r.G(q)[:, 0], [np.cos(th), np.sin(th), np.tan(phi) / wb, 0],
                               atol=1e-15)
    with pytest.raises(ValueError, match="phi"):
        r.G([0, 0, 0, np.pi / 2])


def test_null_space():
    A = nh.Bicycle(wheelbase=1.3).A([0.3, -0.2, 0.7, 0.4])
    ns = nh.null_space(A)
    assert ns.rank == 2 and ns.basis.shape == (4, 2)
    np.testing.assert_allclose(A.T @ ns.basis, 0, atol=1e-14)
    np.testing.assert_allclose(ns.basis.T @ ns.basis, np.eye(2), atol=1e-14)
    # scipy's null_space as an oracle for the subspace.
    from scipy.linalg import null_space as sp_null
    P = sp_null(A.T)
    np.testing.assert_allclose(P @ P.T, ns.basis @ ns.basis.T, atol=1e-13)
    bad = np.array([[1.0, 2.0], [1.0, 2.0], [0.0, 0.0]])
    ns = nh.null_space(bad)
    assert ns.rank == 1 and ns.basis.shape == (3, 2)
    with pytest.raises(ValueError, match="rank 1"):
        nh.null_space(bad, expect_rank=2)
    with pytest.raises(ValueError, match="finite"):
        nh.null_space([[np.nan], [1.0]])


def test_holonomy():
    assert not nh.Unicycle().is_holonomic([0.1, 0.2, 0.3])
    for d in ("front", "rear"):
        h = nh.Bicycle(wheelbase=2.0, drive=d).is_holonomic([0.1, 0.2, 0.3, 0.2])
        assert not h.holonomic and h.rank == 4
    rail = nh.is_holonomic(lambda q: np.array([[1.0], [0.0], [0.0]]), [2.0, 0.0, 0.0])
    assert rail.holonomic and rail.rank == 1
    circle = nh.is_holonomic(lambda q: np.array([[-q[1], 0], [q[0], 0], [0, 1.0]]),
                             [0.6, 0.8, 0.1])
    assert circle.holonomic and circle.rank == 2


def test_chained_round_trips():
    uc, bc = nh.UnicycleChained(), nh.BicycleChained(wheelbase=2.7)
    for ch, q in ((uc, _q(3)), (bc, _q(4, th=1.4))):
        z = ch.to_chained(q)
        np.testing.assert_allclose(ch.from_chained(z), q, rtol=1e-12, atol=1e-12)
        u = rng.normal(size=(len(q), 2))
        v = ch.inputs_to_chained(q, u)
        np.testing.assert_allclose(ch.inputs_from_chained(z, v), u, rtol=1e-12, atol=1e-12)


def test_exercise_11_23_11_24_give_11_25():
    """d/dt T(q) along (11.13) with the inputs of (11.24) equals the chained field (11.25),
    by central differences at random points (and the same for the bicycle)."""
    h = 1e-6
    for ch, sys, q in ((nh.UnicycleChained(), nh.Unicycle(), _q(3, 200)),
                       (nh.BicycleChained(wheelbase=1.9), nh.Bicycle(wheelbase=1.9),
                        _q(4, 200, th=1.3, phi=1.1))):
        z = ch.to_chained(q)
        v = rng.normal(size=(len(q), 2))
        u = ch.inputs_from_chained(z, v)
        qd = sys.qdot(q, u)
        fd = (ch.to_chained(q + h * qd) - ch.to_chained(q - h * qd)) / (2 * h)
        zd = ch.chained_rhs(z, v)
        np.testing.assert_allclose(fd, zd, rtol=1e-6, atol=1e-6)
    # (11.25) in closed form for the unicycle.
    z = np.array([0.3, 1.2, -0.4])
    np.testing.assert_allclose(nh.UnicycleChained().chained_rhs(z, [0.5, 2.0]),
                               [0.5, 2.0, 1.2 * 0.5])


def test_chained_singularities_and_bad_input():
    bc = nh.BicycleChained(wheelbase=1.0)
    with pytest.raises(ValueError, match="th = ±pi/2"):
        bc.to_chained([0, 0, np.pi / 2, 0])
    with pytest.raises(ValueError, match="phi"):
        bc.inputs_to_chained([[0, 0, 0.1, 0.0], [0, 0, 0.1, -np.pi / 2]], [1.0, 0.0])
    with pytest.raises(ValueError, match=r"\(4,\) or \(N, 4\)"):
        bc.to_chained([0, 0, 0])
    with pytest.raises(ValueError, match="finite"):
        bc.to_chained([0, np.inf, 0, 0])
    with pytest.raises(ValueError, match="wheelbase"):
        nh.BicycleChained(wheelbase=-1)
    with pytest.raises(ValueError, match="drive"):
        nh.Bicycle(drive="middle")
    # finite inputs whose result overflows float64: an error naming the row, never inf/nan
    z = np.tile([0.1, 0.2, 0.3, 0.4], (10, 1))
    z[7, 2] = 1e200  # tan th: sqrt(1 + z3^2) overflows
    with pytest.raises(ValueError, match=r"z: row 7: the result overflows"):
        bc.inputs_from_chained(z, np.ones((10, 2)))
    with pytest.raises(ValueError, match=r"u: row 0: G\(q\) u overflows"):
        nh.Bicycle(wheelbase=1e-300, drive="front").qdot([0, 0, 0, 1.0], [1e300, 0.0])


def test_pfl_and_rollout():
    d = nh.BicycleDynamics(wheelbase=2.5, mass=1200.0, inertia=1800.0, steer_inertia=5.0)
    for _ in range(50):
        q = np.array([*rng.uniform(-3, 3, 3), rng.uniform(-1.2, 1.2)])
        v, a = rng.normal(size=2), rng.normal(size=2)
        tau = d.pfl(q, v, a)
        np.testing.assert_allclose(d.vdot(q, v, tau), a, atol=1e-10)
        np.testing.assert_allclose(d.pseudo_velocities(q, d.terms(q, v).G @ v), v, atol=1e-12)
    # A rollout under PFL with a = const: v is linear in time and qdot = G v along it.
    u = nh.UnicycleDynamics(mass=3.0, inertia=0.4)
    a = np.array([0.2, -0.1])
    x, dt = np.array([0.0, 0.0, 0.3, 1.0, 0.5]), 1e-3

    def f(x):
        return u.deriv(x, u.pfl(x[:3], x[3:], a))

    xs = [x]
    for _ in range(400):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs.append(x)
    xs = np.array(xs)
    np.testing.assert_allclose(xs[-1, 3:], [1.0, 0.5] + a * 0.4, atol=1e-12)
    qd = (xs[2:, :3] - xs[:-2, :3]) / (2 * dt)
    Gv = np.einsum("nim,nm->ni", nh.Unicycle().G(xs[1:-1, :3]), xs[1:-1, 3:])
    np.testing.assert_allclose(qd, Gv, atol=1e-6)


def test_reduced_vs_lagrange_multipliers():
    """The reduced model (11.33-11.34) of the unicycle with mass and inertia against a direct
    simulation of (11.28), both by scipy's RK45 at rtol 1e-10."""
    from scipy.integrate import solve_ivp

    u = nh.UnicycleDynamics(mass=2.0, inertia=0.3)
    tau = np.array([1.5, -0.3])
    q0, v0 = np.array([0.2, -0.5, 0.7]), np.array([0.5, 0.8])
    G0 = u.terms(q0, v0).G
    kw = dict(rtol=1e-10, atol=1e-12, t_eval=[0.0, 1.0, 2.0, 3.0])
    r = solve_ivp(lambda t, x: u.deriv(x, tau), (0, 3), np.r_[q0, v0], **kw)
    lag = solve_ivp(lambda t, x: np.r_[x[3:], u.lagrange_accel(x, tau)[0]], (0, 3),
                    np.r_[q0, G0 @ v0], **kw)
    np.testing.assert_allclose(r.y[:3], lag.y[:3], atol=1e-8)
    for k in range(4):
        np.testing.assert_allclose(u.pseudo_velocities(lag.y[:3, k], lag.y[3:, k]),
                                   r.y[3:, k], atol=1e-8)
    # Closed form: M = diag(m, I), m(q, v) = 0, so v grows linearly.
    np.testing.assert_allclose(r.y[3:, -1], v0 + tau / [2.0, 0.3] * 3.0, atol=1e-9)


def test_parking_demo(tmp_path):
    from motioncore.demos import parking

    r = parking.plan(steps=800)
    np.testing.assert_allclose(r["q"][-1], [0, 1.5, 0, 0], atol=1e-6)
    np.testing.assert_allclose(r["q_sim"][-1], r["q"][-1], atol=1e-5)
    assert np.abs(r["q"][:, 2]).max() > 0.05  # it had to manoeuvre
    files = parking.run(tmp_path, quick=True)
    assert all(f.exists() for f in files)


def test_dynamics_helpers_repr_and_pickle():
    import pickle

    d = nh.BicycleDynamics(wheelbase=2.5, mass=1200.0, inertia=1800.0, steer_inertia=5.0)
    assert repr(d) == ("BicycleDynamics(wheelbase=2.5, mass=1200.0, inertia=1800.0, "
                       "steer_inertia=5.0)")
    e = pickle.loads(pickle.dumps(d))
    assert e == d and e != nh.BicycleDynamics(wheelbase=2.0)
    q, v = np.array([0.1, 0.2, 0.3, 0.4]), np.array([1.0, -0.5])
    np.testing.assert_array_equal(e.pfl(q, v, [0.2, 0.1]), d.pfl(q, v, [0.2, 0.1]))
    assert mm.UnicycleDynamic(mass=2.0, inertia=0.3).dynamics() == nh.UnicycleDynamics(2.0, 0.3)


def test_null_space_batch():
    import scipy.linalg

    rng = np.random.default_rng(11)
    A = rng.normal(size=(37, 5, 2))  # a user's A(q) on 37 configurations
    ns = nh.null_space(A, expect_rank=2)
    assert ns.basis.shape == (37, 5, 3) and ns.rank == 2
    assert ns.tol.shape == (37,) and ns.singular_values.shape == (37, 2)
    for j in range(37):
        one = nh.null_space(A[j])
        np.testing.assert_array_equal(ns.basis[j], one.basis)  # the same SVD per matrix
        assert ns.tol[j] == one.tol
        np.testing.assert_allclose(A[j].T @ ns.basis[j], 0, atol=1e-14)
        # spans scipy's null space: the projectors agree
        z = scipy.linalg.null_space(A[j].T)
        np.testing.assert_allclose(ns.basis[j] @ ns.basis[j].T, z @ z.T, atol=1e-13)
    # one rank-deficient matrix: the ranks differ, the error names it
    B = A.copy()
    B[23, :, 1] = 2 * B[23, :, 0]
    with pytest.raises(ValueError, match=r"different numerical ranks: matrix 0 has rank 2, "
                                         r"matrix 23 rank 1"):
        nh.null_space(B)
    with pytest.raises(ValueError, match=r"finite.*in matrix 4"):
        nh.null_space(np.where(np.arange(37)[:, None, None] == 4, np.nan, A))
    with pytest.raises(ValueError, match=r"expected 3"):
        nh.null_space(A, expect_rank=3)
    for shape in ((3, 0, 2), (3, 2, 0)):  # an empty dimension: a ValueError, not a panic
        with pytest.raises(ValueError, match=r"A: expected shape \(N, n, k\) with n, k >= 1"):
            nh.null_space(np.zeros(shape))


def test_pfl_and_pseudo_velocities_batched():
    rng = np.random.default_rng(5)
    d = nh.BicycleDynamics(wheelbase=2.5, mass=1200.0, inertia=1800.0, steer_inertia=5.0)
    N = 29
    Q = np.column_stack([rng.uniform(-3, 3, (N, 3)), rng.uniform(-1.2, 1.2, N)])
    V, A = rng.normal(size=(N, 2)), rng.normal(size=(N, 2))
    T = d.pfl(Q, V, A)
    assert T.shape == (N, 2)
    for k in range(N):
        np.testing.assert_array_equal(T[k], d.pfl(Q[k], V[k], A[k]))  # the same code per row
        np.testing.assert_allclose(d.vdot(Q[k], V[k], T[k]), A[k], atol=1e-10)
    np.testing.assert_array_equal(d.pfl(Q, V, A[0]), np.array([d.pfl(Q[k], V[k], A[0])
                                                             for k in range(N)]))
    QD = np.einsum("nij,nj->ni", nh.Bicycle(wheelbase=2.5).G(Q), V)  # qdot = G v
    np.testing.assert_allclose(d.pseudo_velocities(Q, QD), V, atol=1e-12)
    Q[17, 3] = np.pi / 2  # steering at its singularity in one row
    with pytest.raises(ValueError, match=r"row 17"):
        d.pfl(Q, V, A)
    with pytest.raises(ValueError, match=r"v: expected shape \(2,\) or \(29, 2\)"):
        d.pfl(Q, V[:5], A)
    u = nh.UnicycleDynamics(mass=3.0, inertia=0.4)
    Qu = rng.normal(size=(8, 3))
    np.testing.assert_array_equal(u.pfl(Qu, [1.0, 0.5], [0.2, -0.1])[3],
                                  u.pfl(Qu[3], [1.0, 0.5], [0.2, -0.1]))
