"""Hostile input on every method of Robot and on the robot motion model (RobotDynamics).

Every bad argument must be refused with a motioncore error naming the argument, what was
expected and what came (wrong lengths, dtypes, NaN/inf, unknown frames, ``out=`` of the
wrong kind, a non-unit base quaternion, a huge batch); finite inputs whose result
overflows (velocities of 1e200, a DH inertia of 5e-324) are reported like a non-finite
input, never returned as inf/NaN; an internal panic is an ``InternalError``.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from motioncore import DHRow, Robot, errors
from motioncore.models import RobotDynamics

DATA = Path(__file__).parent / "data"

FLOATING_URDF = """<robot name="hopper">
<link name="trunk"><inertial><mass value="3.0"/>
<inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.07"/></inertial></link>
<link name="thigh"><inertial><origin xyz="0 0 -0.1"/><mass value="0.7"/>
<inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial></link>
<link name="shank"><inertial><origin xyz="0 0 -0.1"/><mass value="0.3"/>
<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0005"/></inertial></link>
<link name="foot"/>
<joint name="hip" type="revolute"><parent link="trunk"/><child link="thigh"/>
<origin xyz="0.1 0 -0.05"/><axis xyz="0 1 0"/>
<limit lower="-2" upper="2" effort="20" velocity="10"/></joint>
<joint name="knee" type="revolute"><parent link="thigh"/><child link="shank"/>
<origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
<limit lower="-2.5" upper="0" effort="20" velocity="10"/></joint>
<joint name="ankle" type="fixed"><parent link="shank"/><child link="foot"/>
<origin xyz="0 0 -0.2"/></joint>
</robot>"""


def dh3() -> list[DHRow]:
    return [
        DHRow(alpha=math.pi / 2, mass=1.0, com=[0, 0.1, 0], inertia=[0.01, 0.02, 0.02]),
        DHRow(a=0.4, mass=2.0, com=[-0.2, 0, 0], inertia=[0.01, 0.1, 0.1]),
        DHRow(joint="prismatic", alpha=-math.pi / 2, mass=0.5, inertia=[1e-3, 1e-3, 1e-3]),
    ]


ROBOTS = {
    "dh3": lambda: Robot.from_dh(dh3()),
    "two_link_urdf": lambda: Robot.from_urdf(DATA / "two_link.urdf"),
    "floating": lambda: Robot.from_urdf_string(FLOATING_URDF, floating_base=True),
}


@pytest.fixture(scope="module", params=list(ROBOTS))
def robot(request):
    return ROBOTS[request.param]()


def _frame(r):
    return r.frame_names[-1]


# method -> (argument names, call). The kinds of the arguments: "q*" of length nq, the
# others nv.
METHODS = {
    "rnea": (("q", "v", "a"), lambda r, q, v, a: r.rnea(q, v, a)),
    "gravity": (("q",), lambda r, q: r.gravity(q)),
    "nonlinear_effects": (("q", "v"), lambda r, q, v: r.nonlinear_effects(q, v)),
    "coriolis_matrix": (("q", "v"), lambda r, q, v: r.coriolis_matrix(q, v)),
    "mass_matrix": (("q",), lambda r, q: r.mass_matrix(q)),
    "forward_dynamics": (("q", "v", "tau"), lambda r, q, v, t: r.forward_dynamics(q, v, t)),
    "forward_kinematics": (("q",), lambda r, q: r.forward_kinematics(q)),
    "kinetic_energy": (("q", "v"), lambda r, q, v: r.kinetic_energy(q, v)),
    "potential_energy": (("q",), lambda r, q: r.potential_energy(q)),
    "integrate": (("q", "v"), lambda r, q, v: r.integrate(q, v, 0.1)),
    "difference": (("q0", "q1"), lambda r, q0, q1: r.difference(q0, q1)),
    "center_of_mass": (("q",), lambda r, q: r.center_of_mass(q)),
    "centroidal_momentum_matrix": (("q",), lambda r, q: r.centroidal_momentum_matrix(q)),
    "centroidal_momentum": (("q", "v"), lambda r, q, v: r.centroidal_momentum(q, v)),
    "centroidal_momentum_rate": (("q", "v", "a"),
                                 lambda r, q, v, a: r.centroidal_momentum_rate(q, v, a)),
    "com_velocity": (("q", "v"), lambda r, q, v: r.com_velocity(q, v)),
    "com_acceleration": (("q", "v", "a"), lambda r, q, v, a: r.com_acceleration(q, v, a)),
    "rnea_derivatives": (("q", "v", "a"), lambda r, q, v, a: r.rnea_derivatives(q, v, a)),
    "forward_dynamics_derivatives": (
        ("q", "v", "tau"), lambda r, q, v, t: r.forward_dynamics_derivatives(q, v, t)),
    "frame_jacobian": (("q",), lambda r, q: r.frame_jacobian(q, _frame(r), "world")),
    "frame_velocity": (("q", "v"), lambda r, q, v: r.frame_velocity(q, v, _frame(r))),
    "frame_acceleration": (("q", "v", "a"),
                           lambda r, q, v, a: r.frame_acceleration(q, v, a, _frame(r))),
}

# methods with an ``out=`` argument (the public name and the core call that takes it)
OUT_METHODS = [m for m in METHODS if m not in ("centroidal_momentum", "com_velocity",
                                               "com_acceleration")]


def _good(r, names, seed=0, batch=None):
    rng = np.random.default_rng(seed)
    lead = () if batch is None else (batch,)
    args = []
    for n in names:
        if n.startswith("q"):
            q = np.array([r.random_configuration(rng) for _ in range(batch or 1)])
            args.append(q[0] if batch is None else q)
        else:
            args.append(rng.uniform(-1, 1, lead + (r.nv,)))
    return args


def _finite(res) -> bool:
    if isinstance(res, tuple):
        return all(_finite(x) for x in res)
    return bool(np.all(np.isfinite(np.asarray(res, dtype=float))))


@pytest.mark.parametrize("method", list(METHODS))
def test_good_input_is_finite(robot, method):
    names, call = METHODS[method]
    for batch in (None, 3):
        assert _finite(call(robot, *_good(robot, names, batch=batch)))


@pytest.mark.parametrize("method", list(METHODS))
def test_wrong_lengths_name_the_argument(robot, method):
    names, call = METHODS[method]
    good = _good(robot, names)
    for k, n in enumerate(names):
        for bad in (good[k][:-1], np.append(good[k], 0.0), np.zeros((2, 2, len(good[k]))),
                    np.float64(0.5), np.zeros((0,))):
            args = list(good)
            args[k] = bad
            with pytest.raises(errors.ShapeError, match=rf"^{n}: expected shape .*, got "):
                call(robot, *args)


@pytest.mark.parametrize("method", list(METHODS))
def test_non_finite_and_bad_dtypes_name_the_argument(robot, method):
    names, call = METHODS[method]
    good = _good(robot, names)
    for k, n in enumerate(names):
        for x in (np.nan, np.inf, -np.inf):
            args = list(good)
            args[k] = good[k].copy()
            args[k][-1] = x
            with pytest.raises(errors.NonFiniteError,
                               match=rf"(?i)^{n}: expected finite values, got {x}"):
                call(robot, *args)
        for bad in (good[k] + 1j, good[k].astype(str), [str(x) for x in good[k]], {"a": 1}):
            args = list(good)
            args[k] = bad
            with pytest.raises(errors.ArgumentTypeError, match=rf"^{n}: expected .*, got "):
                call(robot, *args)


@pytest.mark.parametrize("method", list(METHODS))
def test_huge_velocities_overflow_into_an_error_not_inf(robot, method):
    names, call = METHODS[method]
    if "v" not in names:
        pytest.skip("no velocity argument")
    args = _good(robot, names)
    args[names.index("v")] = np.full(robot.nv, 1e200)
    try:
        res = call(robot, *args)
    except errors.NonFiniteError as e:
        assert "from finite inputs" in str(e) and "expected finite values, got" in str(e)
    else:
        assert _finite(res), f"{method}: {res}"


def test_rnea_reports_the_overflow_of_1e200_velocities(robot):
    q = robot.neutral()
    v = np.full(robot.nv, 1e200)
    with pytest.raises(errors.NonFiniteError, match=r"^rnea: expected finite values, got "
                                                    r".*from finite inputs"):
        robot.rnea(q, v, np.zeros(robot.nv))
    with pytest.raises(errors.NonFiniteError, match="^rnea: .*from finite inputs"):
        robot.rnea(np.tile(q, (4, 1)), np.tile(v, (4, 1)), np.zeros(robot.nv))
    # the error is a ValueError, as a non-finite input is
    with pytest.raises(ValueError):
        robot.nonlinear_effects(q, v)


@pytest.mark.parametrize("method", ["rnea", "nonlinear_effects", "forward_dynamics",
                                    "rnea_derivatives", "forward_dynamics_derivatives"])
def test_a_batch_names_an_overflow_as_its_single_row_does(robot, method):
    # the lane batches check their own result, block by block: the same error, named
    # after the method, and for the first bad value of the batch
    q, v = robot.neutral(), np.full(robot.nv, 1e200)
    x = np.zeros(robot.nv)
    call = getattr(robot, method)
    args = (q, v) if method == "nonlinear_effects" else (q, v, x)
    try:
        call(*args)
    except errors.NonFiniteError as e:
        single = str(e)
    else:
        pytest.skip("no overflow in one row")
    batch = [np.stack([a * 0 + (a if k == 5 else 0) for k in range(9)]) for a in args]
    batch[0] = np.tile(q, (9, 1))
    with pytest.raises(errors.NonFiniteError) as e:
        call(*batch)
    assert str(e.value).split(":")[0] == single.split(":")[0]
    assert "from finite inputs" in str(e.value)
    per = robot.nv * (1 if "derivatives" not in method else 3 * robot.nv)
    index = int(str(e.value).split("flat index ")[1].split()[0])
    assert 5 * per <= index < 6 * per, str(e.value)


@pytest.mark.parametrize("method", list(METHODS))
def test_non_unit_base_quaternion(method):
    r = ROBOTS["floating"]()
    names, call = METHODS[method]
    for k, n in enumerate(names):
        if not n.startswith("q"):
            continue
        for quat in ([0.0, 0.0, 0.0, 2.0], [0.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.5, 0.6]):
            args = _good(r, names)
            args[k] = args[k].copy()
            args[k][3:7] = quat
            with pytest.raises(errors.InvalidArgumentError,
                               match=rf"^{n}: .*base quaternion {n}\[3:7\]"):
                call(r, *args)


@pytest.mark.parametrize("method", ["frame_jacobian", "frame_velocity", "frame_acceleration"])
def test_unknown_frames(robot, method):
    q, v = robot.neutral(), np.zeros(robot.nv)
    f = {"frame_jacobian": lambda fr: robot.frame_jacobian(q, fr),
         "frame_velocity": lambda fr: robot.frame_velocity(q, v, fr),
         "frame_acceleration": lambda fr: robot.frame_acceleration(q, v, v, fr)}[method]
    with pytest.raises(errors.InvalidArgumentError,
                       match=r'^frame: expected a name of frame_names .*got the unknown name "x"'):
        f("x")
    for k in (-1, robot.n_frames, 2**70):
        with pytest.raises((errors.InvalidArgumentError, errors.ArgumentTypeError),
                           match=r"^frame: expected "):
            f(k)
    for bad in (True, 1.5, None, [0]):
        with pytest.raises(errors.ArgumentTypeError,
                           match=r"^frame: expected a frame name \(str\) or an index \(int\), "
                                 r"got "):
            f(bad)
    with pytest.raises(errors.InvalidArgumentError, match=r"^reference: "):
        robot.frame_jacobian(q, 0, "nowhere")


@pytest.mark.parametrize("method", OUT_METHODS)
def test_bad_out(robot, method):
    names, _ = METHODS[method]
    core = {"rnea_derivatives": "_rnea_derivatives",
            "forward_dynamics_derivatives": "_aba_derivatives"}.get(method, method)
    extra = {"frame_jacobian": (_frame(robot), "world"), "frame_velocity": (_frame(robot),),
             "frame_acceleration": (_frame(robot),), "integrate": (0.1,)}.get(method, ())
    args = _good(robot, names, batch=2)

    def call(out):
        return getattr(robot, core)(*args, *extra, out=out)

    ref = call(None)
    out = np.zeros_like(ref)
    assert call(out) is not None and np.array_equal(out, ref)
    with pytest.raises(errors.ShapeError, match=r"^out: expected shape .*, got "):
        call(np.zeros(ref.shape + (1,)))
    with pytest.raises(errors.ArgumentTypeError, match=r"^out: expected a float64 numpy array"):
        call(np.zeros(ref.shape, dtype=np.float32))
    with pytest.raises(errors.ArgumentTypeError, match=r"^out: expected a float64 numpy array"):
        call(ref.tolist())
    big = np.zeros(ref.shape[:-1] + (2 * ref.shape[-1],))
    with pytest.raises(errors.InvalidArgumentError, match=r"^out: expected a C-contiguous"):
        call(big[..., ::2])
    ro = np.zeros_like(ref)
    ro.setflags(write=False)
    with pytest.raises(errors.InvalidArgumentError, match=r"^out: .*not writeable"):
        call(ro)


def test_a_huge_batch_is_a_too_large_error_naming_the_argument(robot):
    for method in METHODS:
        names, call = METHODS[method]
        args = _good(robot, names)
        for k, n in enumerate(names):
            a = list(args)
            # a broadcast view (no memory) of 2**40 rows: its contiguous copy cannot exist
            a[k] = np.broadcast_to(args[k], (2**40, len(args[k])))
            match = rf"^{n}: expected a size that fits in memory, got .*\(1099511627776,"
            with pytest.raises(errors.TooLargeError, match=match):
                call(robot, *a)


def test_an_output_that_cannot_be_allocated_is_a_memory_error():
    # A batch whose input fits and whose output (frames x 4 x 4 per row) does not: in a
    # child process under a 1.5 GiB address-space cap, a TooLargeError (a MemoryError)
    # naming q, not an abort.
    code = textwrap.dedent(f"""
        import resource, numpy as np
        from motioncore import Robot, errors
        r = Robot.from_urdf({str(DATA / "two_link.urdf")!r})
        q = np.zeros((4_000_000, r.nq))  # 64 MB; the poses need 4e6 x {{nf}} x 128 B
        resource.setrlimit(resource.RLIMIT_AS, (1536 << 20, 1536 << 20))
        try:
            r.forward_kinematics(q)
        except errors.TooLargeError as e:
            assert isinstance(e, MemoryError), type(e)
            print("refused:", e)
        else:
            print("allocated")
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    if "allocated" in p.stdout:
        pytest.skip("the output fitted under the cap on this machine")
    assert p.stdout.startswith("refused: q: expected a size that fits in memory, got an array "
                               "of shape (4000000, "), p.stdout


def test_a_panic_in_a_multibody_kernel_is_an_internal_error(robot):
    q = robot.neutral()
    for arg in (q, np.tile(q, (64, 1))):  # on the calling thread; on the worker threads
        with pytest.raises(errors.InternalError,
                           match="^internal error, please report: deliberate panic in a "
                                 "multibody kernel"):
            robot._panic_for_tests(arg)
    # the robot still works after the panic (its workspace and locks are usable)
    assert np.all(np.isfinite(robot.rnea(q, np.zeros(robot.nv), np.zeros(robot.nv))))
    assert np.all(np.isfinite(robot.rnea(np.tile(q, (8, 1)), np.zeros(robot.nv),
                                         np.zeros(robot.nv))))


def test_fext_and_gravity(robot):
    q, z = robot.neutral(), np.zeros(robot.nv)
    nb = len(robot.body_names)
    with pytest.raises(errors.ShapeError, match=r"^f_ext: expected shape "):
        robot.rnea(q, z, z, f_ext=np.zeros((nb + 1, 6)))
    bad = np.zeros((nb, 6))
    bad[0, 0] = np.nan
    with pytest.raises(errors.NonFiniteError, match=r"^f_ext: expected finite values"):
        robot.forward_dynamics(q, z, z, f_ext=bad)
    with pytest.raises(errors.ArgumentTypeError, match=r"^f_ext: "):
        robot.rnea(q, z, z, f_ext=np.zeros((nb, 6)) + 1j)
    with pytest.raises(errors.InvalidArgumentError, match="gravity_vector: expected 3 finite"):
        robot.gravity_vector = [0.0, 0.0, np.inf]
    with pytest.raises(errors.ShapeError, match=r"^gravity: expected shape \(3,\)"):
        Robot.from_dh(dh3(), gravity=[0, 0])
    with pytest.raises(errors.NonFiniteError, match="^gravity: expected finite"):
        Robot.from_dh(dh3(), gravity=[0, 0, np.nan])
    with pytest.raises(errors.NonFiniteError, match=r"^dt: expected finite values, got NaN"):
        robot.integrate(q, z, np.nan)


def test_dh_tables():
    with pytest.raises(errors.ArgumentTypeError, match=r"^rows\[0\]: mass: expected a real "
                                                       r"number, got bool"):
        Robot.from_dh([{"mass": True}])
    with pytest.raises(errors.ArgumentTypeError, match=r"^rows\[0\]: a: expected a real number, "
                                                       r"got str"):
        Robot.from_dh([{"a": "1"}])
    with pytest.raises(errors.ArgumentTypeError, match=r"^rows\[0\]: joint: expected a str"):
        Robot.from_dh([{"joint": 3}])
    with pytest.raises(errors.ArgumentTypeError, match=r"^rows\[1\]: expected a DHRow or a dict"):
        Robot.from_dh([{"a": 1.0}, 5])
    with pytest.raises(errors.InvalidArgumentError, match=r"^base: expected a rigid transform"):
        Robot.from_dh(dh3(), base=np.diag([2.0, 1, 1, 1]))
    with pytest.raises(errors.InvalidArgumentError, match=r"^base: expected None for a URDF"):
        Robot(str(DATA / "two_link.urdf"), kind="urdf", base=np.eye(4))
    for key in ("a", "alpha", "d", "theta", "offset", "mass"):
        with pytest.raises(ValueError, match=rf"{key}"):
            Robot.from_dh([{key: math.nan}])


@pytest.mark.parametrize("tiny", [5e-324, 1e-310])
def test_a_subnormal_dh_inertia_is_finite_or_an_error(tiny):
    """A link of (sub)normal inertia and mass: every method gives a finite result or a
    clear error (the mass matrix is then singular in float64), never inf/NaN."""
    rows = [DHRow(alpha=math.pi / 2, mass=tiny, inertia=[tiny, tiny, tiny]),
            DHRow(a=0.4, mass=tiny, com=[-0.2, 0, 0], inertia=[tiny] * 3)]
    try:
        r = Robot.from_dh(rows)
    except ValueError as e:
        assert str(e).startswith("rows[")
        return
    for method, (names, call) in METHODS.items():
        for batch in (None, 4):
            try:
                res = call(r, *_good(r, names, seed=3, batch=batch))
            except (errors.NonFiniteError, errors.SingularError) as e:
                assert "from finite inputs" in str(e) or str(e).startswith("singular"), e
            else:
                assert _finite(res), f"{method}: {res}"


def test_property_sweep_finite_or_clear_error(robot):
    """Random magnitudes from 5e-324 to 1e300 in every argument of every method: a finite
    result or a motioncore error, never inf/NaN, a panic or another exception."""
    rng = np.random.default_rng(7)
    mags = [0.0, 5e-324, 1e-300, 1e-3, 1.0, 1e3, 1e100, 1e200, 1e300]
    for _ in range(4):
        for method, (names, call) in METHODS.items():
            args = _good(robot, names, seed=int(rng.integers(1 << 30)),
                         batch=[None, 2][int(rng.integers(2))])
            for k, n in enumerate(names):
                if not n.startswith("q"):
                    args[k] = args[k] * mags[int(rng.integers(len(mags)))]
            try:
                res = call(robot, *args)
            except errors.MotioncoreError as e:
                assert not isinstance(e, errors.InternalError), e
                assert str(e)
            else:
                assert _finite(res), f"{method}: {args}"


# --- RobotDynamics ----------------------------------------------------------------------

def _dyn(controller="torque", floating=False):
    r = ROBOTS["floating" if floating else "dh3"]()
    kw = {} if controller == "torque" else {"kp": [10.0] * r.nv, "kd": [2.0] * r.nv}
    return RobotDynamics(r, controller=controller, **kw)


CONTROLLERS = ["torque", "pd_gravity", "computed_torque"]


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_robot_dynamics_bad_input(controller):
    m = _dyn(controller)
    x, u = np.zeros(m.nx), np.zeros(m.nu)
    for f in (lambda x, u: m.step(x, u, 0.01), lambda x, u: m.deriv(x, u),
              lambda x, u: m.jacobians(x, u, 0.01),
              lambda x, u: m.rollout(x, np.tile(u, (3, 1)), 0.01)):
        assert _finite(f(x, u))
        with pytest.raises(errors.ShapeError, match="^x0?: expected"):
            f(x[:-1], u)
        with pytest.raises(errors.ShapeError, match="^(u|U): expected"):
            f(x, np.append(u, 0.0))
        bad = x.copy()
        bad[0] = np.nan
        with pytest.raises(errors.NonFiniteError, match="^x0?: expected finite"):
            f(bad, u)
        with pytest.raises(errors.ArgumentTypeError, match="^x0?: expected"):
            f(x + 1j, u)
    for dt in (0.0, -0.1, np.nan, np.inf):
        for f in (lambda: m.step(x, u, dt), lambda: m.jacobians(x, u, dt),
                  lambda: m.rollout(x, np.tile(u, (3, 1)), dt)):
            with pytest.raises(errors.InvalidArgumentError, match="^dt: expected"):
                f()
    U = np.tile(u, (4, 1))
    U[2, 0] = np.inf  # a later row of a shared input sequence
    with pytest.raises(errors.NonFiniteError, match="^U: expected finite"):
        m.rollout(x, U, 0.01)
    for n in (10**12, 2**62):
        with pytest.raises(errors.TooLargeError, match="^n: expected a size that fits"):
            m.rollout(x, np.tile(u, (3, 1)), 0.01, n=n)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_robot_dynamics_overflow_is_an_error(controller):
    m = _dyn(controller)
    x = np.zeros(m.nx)
    x[m.nq:] = 1e200  # velocities of 1e200: the dynamics overflow float64
    u = np.zeros(m.nu)
    for f in (lambda: m.step(x, u, 0.01), lambda: m.deriv(x, u),
              lambda: m.jacobians(x, u, 0.01), lambda: m.rollout(x, np.tile(u, (3, 1)), 0.01)):
        with pytest.raises(errors.NonFiniteError, match="from finite inputs|became non-finite"):
            f()


def test_robot_dynamics_floating_base():
    m = _dyn("torque", floating=True)
    x = m.state(m.robot.neutral())
    u = np.zeros(m.nu)
    assert _finite(m.step(x, u, 0.01))
    bad = x.copy()
    bad[3:7] = [0.0, 0.0, 0.0, 3.0]
    for f in (lambda: m.step(bad, u, 0.01), lambda: m.deriv(bad, u),
              lambda: m.rollout(bad, np.tile(u, (2, 1)), 0.01)):
        with pytest.raises(errors.InvalidArgumentError, match=r"quaternion"):
            f()
    with pytest.raises(errors.ShapeError, match=r"^q: expected shape"):
        m.state(np.zeros(3))
    with pytest.raises(errors.ShapeError, match=r"^v: expected shape"):
        m.state(m.robot.neutral(), np.zeros(2))
    with pytest.raises(errors.ShapeError, match=r"^x: expected shape"):
        m.split(np.zeros(3))
    with pytest.raises(errors.ArgumentTypeError, match=r"^q: expected"):
        m.state(m.robot.neutral() + 1j)


def test_robot_dynamics_reference():
    m = _dyn("pd_gravity")
    T = np.zeros((5, m.nv))
    assert m.reference(T, T).shape == (5, 2 * m.nv)
    with pytest.raises(errors.ShapeError, match=r"^v: expected shape"):
        m.reference(T, T[:3])
    with pytest.raises(errors.NonFiniteError, match=r"^q: expected finite"):
        m.reference(T + np.nan, T)
    c = _dyn("computed_torque")
    with pytest.raises(errors.InvalidArgumentError, match=r"^a: expected an array"):
        c.reference(T, T)
    with pytest.raises(errors.InvalidArgumentError, match=r"^reference: expected a controller"):
        _dyn("torque").reference(T, T)
