"""Property tests (hypothesis) over the public entry points: shapes, dtypes, magnitudes
and NaN placement. The property: a result that is finite where its inputs are, or a clear
exception (a ``ValueError``, ``TypeError`` or ``MemoryError`` subclass naming the
argument), never a panic, a crash or a silent NaN. Example counts are bounded so that
the whole file runs in well under two minutes."""

import warnings

import motioncore.errors as me
import motioncore.models as mm
import motioncore.nonholonomic as nh
import numpy as np
import pytest
from motioncore import _core, filters
from motioncore.linear import LinearSystem, discretize
from motioncore.noise import Additive, Disturbance
from motioncore.probabilistic import OdometryModel, VelocityModel

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

MAGNITUDES = [0.0, 5e-324, 1e-300, 1e-8, 0.3, 1.0, -2.5, 1e3, 1e150, -1e200, 1e308]
BAD = [np.nan, np.inf, -np.inf]
DTYPES = [np.float64, np.float64, np.float64, np.float32, np.int64, np.bool_, np.complex128]

MODELS = [
    mm.Unicycle(), mm.DiffDrive(), mm.Bicycle(), mm.BicycleSteered(drive="front"), mm.Omni3(),
    mm.Mecanum(), mm.Pendulum(), mm.Pendulum(integrator="rk4"),
    LinearSystem(A=[[0.0, 1.0], [-1.0, -0.1]], B=[[0.0], [1.0]]),
    LinearSystem(A=[[1.0]], B=[[0.1]], discrete=True, dt=0.1), mm.AUV(), mm.Quadrotor(),
    mm.FixedWing(), mm.RigidBody(), mm.DiffDriveDynamics(), mm.KinematicSingleTrack(),
    mm.KinematicSingleTrack(strict=True), mm.SingleTrack(), mm.SkidSteer(),
    mm.SingleTrackPacejka(), mm.UnicycleDynamic(), mm.BicycleDynamic(),
]


@st.composite
def arrays(draw, shape, allow_bad=True):
    """An array of `shape` (or a nearby wrong one), of a drawn dtype, of drawn magnitudes,
    with NaN/inf at drawn places."""
    shape = tuple(shape)
    mode = draw(st.sampled_from(["ok"] * 6 + ["short", "long", "extra", "scalar"]))
    if mode == "short" and shape and shape[-1] > 0:
        shape = shape[:-1] + (shape[-1] - 1,)
    elif mode == "long":
        shape = shape[:-1] + (shape[-1] + 1,) if shape else (1,)
    elif mode == "extra":
        shape = (2,) + shape
    elif mode == "scalar":
        shape = ()
    size = int(np.prod(shape)) if shape else 1
    scale = draw(st.sampled_from(MAGNITUDES[:7] * 3 + MAGNITUDES[7:]))
    vals = np.array(draw(st.lists(st.floats(-1, 1), min_size=size, max_size=size)),
                    dtype=np.float64) * scale
    if allow_bad and size and draw(st.integers(0, 5)) == 0:
        k = draw(st.integers(0, size - 1))
        vals[k] = draw(st.sampled_from(BAD))
    a = vals.reshape(shape)
    dtype = draw(st.sampled_from(DTYPES))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = a.astype(dtype) if dtype is not np.complex128 else a + 1j
    return a


def finite(x, log=False):
    """Finite values; with `log`, log-values where -inf (probability zero) is a value."""
    if isinstance(x, tuple):
        return all(finite(v, log) for v in x)
    if isinstance(x, (float, int, np.floating, np.ndarray)):
        x = np.asarray(x, dtype=np.float64)
        return bool(np.all(np.isfinite(x) | (log & (x == -np.inf))))
    return True


def inputs_finite(*args, log=False):
    """Whether every input is real and finite (`log`: log-values, where -inf is a value)."""
    for a in args:
        if isinstance(a, np.ndarray):
            if a.dtype.kind == "c":
                return False
            v = a.astype(np.float64)
            if not np.all(np.isfinite(v) | (log & (v == -np.inf))):
                return False
        elif isinstance(a, float) and not np.isfinite(a):
            return False
    return True


def check(f, *args, log=False):
    """Call `f(*args)`: a finite result for finite inputs, or a clear exception; `log`:
    the result is a log-density or log-weight (-inf allowed)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = f(*args)
    except (ValueError, TypeError, MemoryError, NotImplementedError) as e:
        assert not isinstance(e, me.InternalError), e
        assert str(e), "an exception without a message"
        return None
    if not inputs_finite(*args, log=log):
        # a non-finite or complex input must never be accepted silently
        raise AssertionError(f"accepted non-finite/complex input: {args!r} -> {r!r}")
    assert finite(r, log), f"non-finite result {r!r} from finite inputs {args!r}"
    return r


@SETTINGS
@given(st.data())
def test_model_step_deriv_jacobians(data):
    m = data.draw(st.sampled_from(MODELS))
    batch = data.draw(st.sampled_from([(), (), (3,)]))
    x = data.draw(arrays(batch + (m.nx,)))
    u = data.draw(arrays((m.nu,)))
    dt = data.draw(st.sampled_from([0.1, 0.01, 1e-9, 1.0, 1e300, 0.0, -0.1, np.nan]))
    check(m.step, x, u, dt)
    check(m.deriv, x, u)
    check(m.jacobians, x, u, dt)
    check(m.deriv_jacobians, x, u)
    if m.ne:
        e = data.draw(arrays((m.ne,)))
        check(lambda a, b, c: m.step(a, b, 0.1, c), x, u, e)


@SETTINGS
@given(st.data())
def test_model_rollout(data):
    m = data.draw(st.sampled_from(MODELS))
    t = data.draw(st.integers(0, 4))
    x0 = data.draw(arrays((m.nx,)))
    U = data.draw(arrays((t, m.nu)))
    dt = data.draw(st.sampled_from([0.1, 0.01, 1e6, 0.0, np.inf]))
    n = data.draw(st.sampled_from([None, 0, 1, 7, 10**13, 2**63]))
    seed = data.draw(st.sampled_from([0, 1, 2**64 - 1, 2**64, -1]))
    progress = data.draw(st.booleans())

    def run(x0, U, dt):
        return m.rollout(x0, U, dt, n=n, seed=seed, progress=progress)

    check(run, x0, U, dt)


@SETTINGS
@given(st.data())
def test_noise_and_log_density(data):
    m = data.draw(st.sampled_from(MODELS[:8]))
    cov = data.draw(arrays((m.nx, m.nx)))
    check(lambda c: _core.Gaussian(c).factor, cov)
    x = data.draw(arrays((m.nx,)))
    u = data.draw(arrays((m.nu,)))
    xn = data.draw(arrays((m.nx,)))
    good = np.eye(m.nx) * 0.01
    check(lambda a, b, c: m.log_density(a, b, c, 0.1, Additive(good)), xn, x, u, log=True)
    check(lambda c: m.rollout(np.zeros(m.nx), np.zeros((2, m.nu)), 0.1, Additive(c), n=2,
                              seed=1), cov)
    if m.ne:
        q = data.draw(arrays((m.ne, m.ne)))
        check(lambda c: m.rollout(np.zeros(m.nx), np.zeros((2, m.nu)), 0.1, Disturbance(c),
                                  n=2, seed=1), q)


@SETTINGS
@given(st.data())
def test_filters(data):
    m = data.draw(st.sampled_from([mm.Unicycle(), mm.Pendulum(), mm.Omni3(), mm.Bicycle()]))
    x = data.draw(arrays((m.nx,)))
    P = data.draw(st.sampled_from([np.eye(m.nx), np.eye(m.nx) * 1e300]))
    Pbad = data.draw(arrays((m.nx, m.nx)))
    u = data.draw(arrays((m.nu,)))
    Q = np.eye(m.ne) * 0.01
    dt = data.draw(st.sampled_from([0.1, 1e300, 0.0, np.nan]))
    for f in (filters.ekf_predict, filters.ukf_predict):
        check(lambda a, b, c, d: f(m, a, b, c, d, Q), x, P, u, dt)
        check(lambda b: f(m, np.zeros(m.nx), b, np.zeros(m.nu), 0.1, Q), Pbad)
    parts = data.draw(arrays((5, m.nx)))
    check(lambda p, uu: _core.pf_predict(m, p, uu, 0.1, np.eye(m.nx) * 0.01, None, 1), parts, u)
    lw = data.draw(arrays((5,)))
    check(_core.pf_ess, lw, log=True)
    n = data.draw(st.sampled_from([None, 0, 3, 10**13, 2**61, 2**64]))
    check(lambda w: _core.pf_resample(w, "systematic", 1, n), lw, log=True)
    ll = data.draw(arrays((5,)))
    w0 = np.log(np.full(5, 0.2))
    check(lambda a: _core.pf_update(w0.copy(), a), ll, log=True)


@SETTINGS
@given(st.data())
def test_probabilistic(data):
    alphas = data.draw(st.sampled_from([[0.1] * 6, [0.0] * 6, [1e300] * 6, [5e-324] * 6]))
    vm = VelocityModel(alphas)
    x, xn = data.draw(arrays((3,))), data.draw(arrays((3,)))
    u = data.draw(arrays((2,)))
    dt = data.draw(st.sampled_from([0.1, 1e-300, 1e300, 0.0, np.nan]))
    n = data.draw(st.sampled_from([None, 0, 4, 10**13, 2**62]))
    check(lambda a, b, c: vm.sample(a, b, c, n=n, seed=1), x, u, dt)
    check(lambda a, b, c, d: vm.density(a, b, c, d), xn, x, u, dt, log=True)
    check(lambda a, b, c, d: vm.density(a, b, c, d, control_only=True), xn, x, u, dt, log=True)
    om = OdometryModel(alphas[:4])
    p0, p1 = data.draw(arrays((3,))), data.draw(arrays((3,)))
    check(OdometryModel.decompose, p0, p1)
    check(lambda a, b, c: om.sample(a, b, c, n=n, seed=2), x, p0, p1)
    check(lambda a, b, c, d: om.density(a, b, c, d), xn, x, p0, p1, log=True)


@SETTINGS
@given(st.data())
def test_linear(data):
    n = data.draw(st.integers(1, 3))
    A = data.draw(arrays((n, n)))
    B = data.draw(arrays((n, 1)))
    dt = data.draw(st.sampled_from([0.1, 1e-9, 10.0, 0.0, -1.0, np.nan]))
    method = data.draw(st.sampled_from(["zoh", "euler", "foh", "tustin"]))
    check(lambda a, b, d: discretize(a, b, d, method=method), A, B, dt)
    check(lambda a, b: LinearSystem(A=a.tolist() if a.ndim == 2 else a,
                                    B=b.tolist() if b.ndim == 2 else b), A, B)


@SETTINGS
@given(st.data())
def test_nonholonomic(data):
    sys_ = data.draw(st.sampled_from([nh.Unicycle(), nh.Bicycle(), nh.Bicycle(drive="front")]))
    q = data.draw(arrays((sys_.n,)))
    u = data.draw(arrays((sys_.m,)))
    check(sys_.A, q)
    check(sys_.G, q)
    check(sys_.qdot, q, u)
    check(lambda a: nh.null_space(a), data.draw(arrays((3, 2))))
    ch = data.draw(st.sampled_from([nh.UnicycleChained(), nh.BicycleChained()]))
    z = data.draw(arrays((ch.n,)))
    v = data.draw(arrays((2,)))
    check(ch.from_chained, z)
    check(ch.chained_rhs, z, v)
    check(ch.inputs_from_chained, z, v)
    d = data.draw(st.sampled_from([nh.UnicycleDynamics(), nh.BicycleDynamics()]))
    qq = data.draw(arrays((d.n,)))
    vv = data.draw(arrays((d.m,)))
    check(d.terms, qq, vv)
    check(d.vdot, qq, vv, vv)
    check(d.pfl, qq, vv, vv)
    check(d.pseudo_velocities, qq, data.draw(arrays((d.n,))))


def _robots():
    import math
    from pathlib import Path

    from motioncore import DHRow, Robot

    arm = [DHRow(alpha=math.pi / 2, mass=1.0, com=[0, 0.1, 0], inertia=[0.01, 0.02, 0.02]),
           DHRow(a=0.4, mass=2.0, com=[-0.2, 0, 0], inertia=[0.01, 0.1, 0.1]),
           DHRow(joint="prismatic", alpha=-math.pi / 2, mass=0.5, inertia=[1e-3] * 3)]
    tiny = [DHRow(alpha=math.pi / 2, mass=5e-324, inertia=[5e-324] * 3),
            DHRow(a=0.4, mass=1.0, com=[-0.2, 0, 0], inertia=[5e-324] * 3)]
    two = Path(__file__).parent / "data" / "two_link.urdf"
    # on a floating base the root link must have a mass: the same arm with a 2 kg base
    text = two.read_text()
    body = ('<link name="base"><inertial><mass value="2"/>'
            '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    floating = text.replace('<link name="base"/>', body)
    assert floating != text
    return [Robot.from_dh(arm), Robot.from_dh(tiny), Robot.from_urdf(two),
            Robot.from_urdf_string(floating, floating_base=True)]


ROBOTS = _robots()
# Robot methods by their arguments: "q" (nq values), "v" (nv)
ROBOT_METHODS = {
    "q": ["gravity", "mass_matrix", "forward_kinematics", "potential_energy",
          "center_of_mass", "centroidal_momentum_matrix"],
    "qv": ["nonlinear_effects", "coriolis_matrix", "kinetic_energy", "centroidal_momentum",
           "com_velocity"],
    "qvv": ["rnea", "forward_dynamics", "centroidal_momentum_rate", "com_acceleration",
            "rnea_derivatives", "forward_dynamics_derivatives"],
}


@SETTINGS
@given(st.data())
def test_robot_methods(data):
    r = data.draw(st.sampled_from(ROBOTS))
    batch = data.draw(st.sampled_from([(), (), (3,)]))
    if data.draw(st.booleans()):  # a valid configuration (unit base quaternion)
        q = np.array([r.random_configuration(k) for k in range(max(batch, default=1))])
        q = q.reshape(batch + (r.nq,))
    else:
        q = data.draw(arrays(batch + (r.nq,)))
    v, a = data.draw(arrays(batch + (r.nv,))), data.draw(arrays((r.nv,)))
    for kinds, names in ROBOT_METHODS.items():
        for name in names:
            f = getattr(r, name)
            check(f, *[q, v, a][: len(kinds)])
    check(lambda q, v: r.integrate(q, v, 0.1), q, v)
    check(r.difference, q, q)
    frame = data.draw(st.sampled_from(r.frame_names + [0, r.n_frames, "nope"]))
    check(lambda q: r.frame_jacobian(q, frame), q)
    check(lambda q, v: r.frame_velocity(q, v, frame), q, v)
    check(lambda q, v, a: r.frame_acceleration(q, v, a, frame), q, v, a)


@SETTINGS
@given(st.data())
def test_robot_dynamics(data):
    r = data.draw(st.sampled_from(ROBOTS))
    gains = {"kp": [5.0] * r.nv, "kd": [1.0] * r.nv}
    kw = data.draw(st.sampled_from([{}, {"controller": "pd_gravity", **gains},
                                    {"controller": "computed_torque", **gains}]))
    if r.floating_base:
        kw = {}
    m = mm.RobotDynamics(r, **kw)
    if data.draw(st.booleans()):  # a valid configuration, velocities of a drawn magnitude
        scale = data.draw(st.sampled_from(MAGNITUDES))
        x = m.state(r.random_configuration(1), np.linspace(-1.0, 1.0, r.nv) * scale)
    else:
        x = data.draw(arrays((m.nx,)))
    u = data.draw(arrays((m.nu,)))
    dt = data.draw(st.sampled_from([0.01, 1e-9, 1.0, 1e300, 0.0, -0.1, np.nan]))
    check(m.step, x, u, dt)
    check(m.deriv, x, u)
    check(m.jacobians, x, u, dt)
    U = data.draw(arrays((data.draw(st.integers(0, 3)), m.nu)))
    check(lambda x0, U: m.rollout(x0, U, 0.01), x, U)


def test_all_issue_examples_are_also_regressions():
    # The examples of the hostile sweep, in one place (see tests/test_hardening.py for
    # each class): none may panic or return a silent non-finite value.
    m = mm.Unicycle()
    for f in (lambda: m.rollout([0, 0, 0], np.zeros((3, 2)), 0.1, n=10**12, seed=1),
              lambda: filters.ParticleFilter(m, np.zeros((4, 3)), seed=1).resample(n=10**12),
              lambda: mm.Bicycle().rollout([0, 0, 0], [[1, 0], [1, 0], [1, np.pi / 2]], 0.1),
              lambda: m.step([0, 0, 0], [1, 0], -1.0),
              lambda: m.step([1e308, 0, 0], [1e308, 0], 1.0),
              lambda: filters.ekf_predict(mm.Pendulum(), np.array([0.1, 0.0]), np.eye(2),
                                          [0.0], 1e300, np.eye(1)),
              lambda: m.step(np.array([0, 0, 1j]), [1, 0], 0.1),
              lambda: mm.FixedWing().trim(25, max_iter=0)):
        with pytest.raises((ValueError, TypeError, MemoryError)):
            f()
