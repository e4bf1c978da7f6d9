"""A hostile sweep over the public entry points: wrong shapes and dtypes, NaN/inf, extreme
magnitudes, huge counts, degenerate parameters.

Every batch of calls runs in a child process with a memory cap (``resource.setrlimit``
on the address space) and a time limit. The parent counts, over all calls:

- ``crash``: the child died (a signal, an abort) during a call;
- ``panic``: a Rust panic reached Python (pyo3's ``PanicException``, or our
  ``InternalError``, which means a guarded panic: a bug all the same);
- ``hang``: the batch ran past its time limit during a call;
- ``nonfinite``: a call returned a non-finite value from finite inputs without an error;
- ``unclear``: an exception outside ``ValueError`` / ``TypeError`` / ``MemoryError`` /
  ``NotImplementedError``, or one without a message;
- ``ok`` (finite result) and ``refused`` (a clear exception).

``--seed k`` draws another set of inputs (batch ``b`` uses the seed ``1000 + 100000 k + b``).

A crashed or hung batch is resumed after the call at fault, so one bad call costs one
count. Run: ``python benches/hostile_sweep.py [--calls 12000] [--batch 400]``; the
counts are printed as a table (copied into benches/RESULTS.md).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

MEM_CAP = 3 << 30  # bytes of address space per child
BATCH_TIMEOUT = 120.0  # seconds per batch

MAGS = [0.0, 5e-324, 1e-300, 1e-8, 0.3, 1.0, -2.5, 1e3, 1e150, -1e200, 1e308]
BAD = [np.nan, np.inf, -np.inf]


def _models():
    import motioncore.models as mm
    from motioncore.linear import LinearSystem

    return [
        mm.Unicycle(), mm.DiffDrive(), mm.Bicycle(), mm.BicycleSteered(drive="front"),
        mm.Omni3(), mm.Mecanum(), mm.Pendulum(), mm.Pendulum(integrator="rk4"),
        LinearSystem(A=[[0.0, 1.0], [-1.0, -0.1]], B=[[0.0], [1.0]]),
        LinearSystem(A=[[1.0]], B=[[0.1]], discrete=True, dt=0.1), mm.AUV(), mm.Quadrotor(),
        mm.FixedWing(), mm.RigidBody(), mm.DiffDriveDynamics(), mm.KinematicSingleTrack(),
        mm.KinematicSingleTrack(strict=True), mm.SingleTrack(), mm.SkidSteer(),
        mm.SingleTrackPacejka(), mm.UnicycleDynamic(), mm.BicycleDynamic(),
        mm.Unicycle(integrator="heun"), mm.Bicycle(integrator="rk4"),
    ]


HOPPER = """<robot name="hopper">
<link name="trunk"><inertial><mass value="3.0"/>
<inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.07"/></inertial></link>
<link name="thigh"><inertial><origin xyz="0 0 -0.1"/><mass value="0.7"/>
<inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial></link>
<link name="shank"><inertial><origin xyz="0 0 -0.1"/><mass value="0.3"/>
<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0005"/></inertial></link>
<joint name="hip" type="revolute"><parent link="trunk"/><child link="thigh"/>
<origin xyz="0.1 0 -0.05"/><axis xyz="0 1 0"/></joint>
<joint name="knee" type="revolute"><parent link="thigh"/><child link="shank"/>
<origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/></joint>
</robot>"""


def _robots():
    """Robots: a DH arm, a URDF arm, a floating base, and DH links of subnormal inertia."""
    from math import pi
    from pathlib import Path

    from motioncore import DHRow, Robot

    arm = [DHRow(alpha=pi / 2, mass=1.0, com=[0, 0.1, 0], inertia=[0.01, 0.02, 0.02]),
           DHRow(a=0.4, mass=2.0, com=[-0.2, 0, 0], inertia=[0.01, 0.1, 0.1]),
           DHRow(joint="prismatic", alpha=-pi / 2, mass=0.5, inertia=[1e-3] * 3)]
    tiny = [DHRow(alpha=pi / 2, mass=5e-324, inertia=[5e-324] * 3),
            DHRow(a=0.4, mass=1.0, com=[-0.2, 0, 0], inertia=[5e-324] * 3)]
    urdf = Path(__file__).resolve().parent.parent / "tests" / "data" / "two_link.urdf"
    return [Robot.from_dh(arm), Robot.from_urdf(urdf),
            Robot.from_urdf_string(HOPPER, floating_base=True), Robot.from_dh(tiny),
            Robot.from_mdh(arm, gravity=[0.0, 1e300, 0.0])]


# Robot methods: (name, argument kinds; "q" has nq values, "v" nv, "f" a frame, "d" a
# step, "e" external forces)
ROBOT_METHODS = [
    ("rnea", "qvve"), ("gravity", "q"), ("nonlinear_effects", "qv"), ("coriolis_matrix", "qv"),
    ("mass_matrix", "q"), ("forward_dynamics", "qvve"), ("forward_kinematics", "q"),
    ("kinetic_energy", "qv"), ("potential_energy", "q"), ("integrate", "qvd"),
    ("difference", "qq"), ("center_of_mass", "q"), ("centroidal_momentum_matrix", "q"),
    ("centroidal_momentum", "qv"), ("centroidal_momentum_rate", "qvv"),
    ("com_velocity", "qv"), ("com_acceleration", "qvv"), ("rnea_derivatives", "qvv"),
    ("forward_dynamics_derivatives", "qvv"), ("frame_jacobian", "qf"),
    ("frame_velocity", "qvf"), ("frame_acceleration", "qvvf"),
]
OUT_FREE = {"centroidal_momentum", "com_velocity", "com_acceleration"}


class Gen:
    """Hostile arrays from a seeded generator."""

    def __init__(self, seed: int) -> None:
        self.r = np.random.default_rng(seed)

    def choice(self, xs):
        return xs[int(self.r.integers(len(xs)))]

    def arr(self, shape, bad=True):
        shape = tuple(shape)
        mode = self.choice(["ok"] * 12 + ["short", "long", "extra", "scalar", "empty"])
        if mode == "short" and shape and shape[-1] > 0:
            shape = shape[:-1] + (shape[-1] - 1,)
        elif mode == "long":
            shape = shape[:-1] + (shape[-1] + 1,) if shape else (1,)
        elif mode == "extra":
            shape = (2,) + shape
        elif mode == "scalar":
            shape = ()
        elif mode == "empty":
            shape = (0,) + shape[1:] if shape else (0,)
        a = self.r.uniform(-1, 1, size=shape) * self.choice(MAGS[:7] * 3 + MAGS[7:])
        if bad and a.size and self.r.integers(8) == 0:
            a.flat[int(self.r.integers(a.size))] = self.choice(BAD)
        kind = self.choice(["f"] * 14 + ["f32", "i", "b", "c", "list", "str"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if kind == "f32":
                return a.astype(np.float32)
            if kind == "i":
                return a.astype(np.int64) if np.all(np.isfinite(a)) else a
            if kind == "b":
                return a.astype(bool)
            if kind == "c":
                return a + 1j
            if kind == "list":
                return a.tolist()
            if kind == "str":
                return a.astype(str)
        return a

    def dt(self):
        return self.choice([0.1, 0.01, 1e-9, 1.0, 1e300, 0.0, -0.1, np.nan, np.inf, 5e-324])

    def count(self):
        return self.choice([None, 0, 1, 5, 10**12, 2**61, 2**63, 2**64, -1])

    def seed(self):
        return self.choice([0, 1, 12345, 2**63, 2**64 - 1, 2**64, -1])


def calls(gen: Gen):
    """An endless stream of `(entry name, thunk, inputs)`."""
    import motioncore.nonholonomic as nh
    from motioncore import _core, filters
    from motioncore.linear import LinearSystem, discretize
    from motioncore.noise import Additive, Disturbance
    from motioncore.probabilistic import OdometryModel, VelocityModel

    models = _models()
    robots = _robots()
    from motioncore.models import RobotDynamics

    dyn = [RobotDynamics(robots[0]),
           RobotDynamics(robots[0], controller="pd_gravity",
                         kp=[10.0] * robots[0].nv, kd=[1.0] * robots[0].nv),
           RobotDynamics(robots[1], controller="computed_torque",
                         kp=[5.0] * robots[1].nv, kd=[1.0] * robots[1].nv),
           RobotDynamics(robots[2]), RobotDynamics(robots[0], damping=[0.1] * robots[0].nv,
                         armature=[0.01] * robots[0].nv, integrator="rk4"),
           RobotDynamics(robots[3])]
    while True:
        m = gen.choice(models)
        k = int(gen.r.integers(36))
        if k >= 24:
            if k < 33:
                yield robot_call(gen, gen.choice(robots))
            else:
                yield dynamics_call(gen, gen.choice(dyn))
            continue
        nx, nu, ne = m.nx, m.nu, m.ne
        if k < 4:
            x = gen.arr(gen.choice([(), (), (3,), (300,)]) + (nx,))
            u, dt = gen.arr((nu,)), gen.dt()
            f = gen.choice([lambda: m.step(x, u, dt), lambda: m.deriv(x, u),
                            lambda: m.jacobians(x, u, dt), lambda: m.deriv_jacobians(x, u)])
            yield f"{m.kind}.step/deriv/jacobians", f, (x, u, dt)
        elif k < 8:
            x0, U = gen.arr((nx,)), gen.arr((int(gen.r.integers(0, 5)), nu))
            dt, n, seed, prog = gen.dt(), gen.count(), gen.seed(), bool(gen.r.integers(2))
            yield (f"{m.kind}.rollout",
                   lambda: m.rollout(x0, U, dt, n=n, seed=seed, progress=prog), (x0, U, dt))
        elif k == 8:
            c = gen.arr((nx, nx))
            yield ("rollout(noise)", lambda: m.rollout(np.zeros(nx), np.zeros((2, nu)), 0.1,
                                                       Additive(c), n=3, seed=1), (c,))
        elif k == 9 and ne:
            c = gen.arr((ne, ne))
            yield ("rollout(disturbance)", lambda: m.rollout(
                np.zeros(nx), np.zeros((2, nu)), 0.1, Disturbance(c), n=3, seed=1), (c,))
        elif k == 10:
            xn, x, u = gen.arr((nx,)), gen.arr((nx,)), gen.arr((nu,))
            yield ("log_density", lambda: m.log_density(xn, x, u, 0.1,
                                                        Additive(np.eye(nx) * 0.01)), (xn, x, u))
        elif k == 11:
            c = gen.arr((3, 3))
            yield "Gaussian", lambda: _core.Gaussian(c).factor, (c,)
        elif k == 12:
            mm_ = gen.choice(models[:8])
            x, u, dt = gen.arr((mm_.nx,)), gen.arr((mm_.nu,)), gen.dt()
            P = gen.choice([np.eye(mm_.nx), gen.arr((mm_.nx, mm_.nx))])
            Q = np.eye(mm_.ne) * 0.01
            f = gen.choice([filters.ekf_predict, filters.ukf_predict])
            yield "ekf/ukf_predict", lambda: f(mm_, x, P, u, dt, Q), (x, u, dt, P)
        elif k == 13:
            p, u = gen.arr((6, nx)), gen.arr((nu,))
            yield ("pf_predict", lambda: _core.pf_predict(m, p, u, 0.1, np.eye(nx) * 0.01,
                                                          None, 1), (p, u))
        elif k == 14:
            lw, n, s = gen.arr((6,)), gen.count(), gen.seed()
            f = gen.choice([lambda: _core.pf_ess(lw),
                            lambda: _core.pf_resample(lw, "stratified", s, n),
                            lambda: _core.pf_update(np.log(np.full(6, 1 / 6)), lw)])
            yield "pf_ess/resample/update", f, (lw,)
        elif k == 15:
            pf = filters.ParticleFilter(m, np.zeros((4, nx)), seed=1)
            n = gen.count()
            yield "ParticleFilter.resample", lambda: pf.resample(n=n), ()
        elif k == 16:
            al = gen.choice([[0.1] * 6, [0.0] * 6, [1e300] * 6, [5e-324] * 6])
            vm = VelocityModel(al)
            x, xn, u, dt, n = gen.arr((3,)), gen.arr((3,)), gen.arr((2,)), gen.dt(), gen.count()
            f = gen.choice([lambda: vm.sample(x, u, dt, n=n, seed=1),
                            lambda: vm.density(xn, x, u, dt),
                            lambda: vm.density(xn, x, u, dt, control_only=True)])
            yield "VelocityModel", f, (x, xn, u, dt)
        elif k == 17:
            al = gen.choice([[0.1] * 4, [0.0] * 4, [1e300] * 4])
            om = OdometryModel(al)
            x, xn, a, b, n = (gen.arr((3,)), gen.arr((3,)), gen.arr((3,)), gen.arr((3,)),
                              gen.count())
            f = gen.choice([lambda: om.sample(x, a, b, n=n, seed=2),
                            lambda: om.density(xn, x, a, b), lambda: OdometryModel.decompose(a, b)])
            yield "OdometryModel", f, (x, xn, a, b)
        elif k == 18:
            n = int(gen.r.integers(1, 4))
            A, B, dt = gen.arr((n, n)), gen.arr((n, 1)), gen.dt()
            meth = gen.choice(["zoh", "euler", "foh", "tustin"])
            f = gen.choice([lambda: discretize(A, B, dt, method=meth),
                            lambda: LinearSystem(A=np.asarray(A).tolist(),
                                                 B=np.asarray(B).tolist(), discrete=True,
                                                 dt=float(np.real(dt)))])
            yield "linear", f, (A, B, dt)
        elif k == 19:
            s = gen.choice([nh.Unicycle(), nh.Bicycle(), nh.Bicycle(drive="front")])
            q, u = gen.arr(gen.choice([(), (3,)]) + (s.n,)), gen.arr((s.m,))
            f = gen.choice([lambda: s.A(q), lambda: s.G(q), lambda: s.qdot(q, u),
                            lambda: nh.null_space(q)])
            yield "nonholonomic kinematics", f, (q, u)
        elif k == 20:
            ch = gen.choice([nh.UnicycleChained(), nh.BicycleChained()])
            z, v = gen.arr((ch.n,)), gen.arr((2,))
            f = gen.choice([lambda: ch.from_chained(z), lambda: ch.to_chained(z),
                            lambda: ch.chained_rhs(z, v), lambda: ch.inputs_from_chained(z, v)])
            yield "chained", f, (z, v)
        elif k == 21:
            d = gen.choice([nh.UnicycleDynamics(), nh.BicycleDynamics()])
            q, v, qd = gen.arr((d.n,)), gen.arr((d.m,)), gen.arr((d.n,))
            f = gen.choice([lambda: d.terms(q, v), lambda: d.vdot(q, v, v),
                            lambda: d.pfl(q, v, v), lambda: d.pseudo_velocities(q, qd)])
            yield "reduced dynamics", f, (q, v, qd)
        elif k == 22:
            q = gen.arr((3,))
            yield ("is_holonomic", lambda: nh.Unicycle().is_holonomic(q), (q,))
        else:
            import motioncore.models as mm

            val = gen.choice([0.0, -1.0, np.nan, np.inf, 1e308, 5e-324, "1", True, None, 1.5])
            cls = gen.choice([mm.Bicycle, mm.Pendulum, mm.DiffDrive])
            key = {mm.Bicycle: "wheelbase", mm.Pendulum: "length",
                   mm.DiffDrive: "wheel_radius"}[cls]
            yield ("constructor", lambda: cls(**{key: val}).step(
                np.zeros(3 if cls is not mm.Pendulum else 2),
                np.ones(2 if cls is not mm.Pendulum else 1), 0.1), ())


def _config(gen: Gen, r, batch):
    """A configuration argument: valid (random, unit quaternions) or hostile."""
    if gen.r.integers(2):
        q = np.array([r.random_configuration(gen.r) for _ in range(batch or 1)])
        q = q[0] if batch is None else q
        if gen.r.integers(6) == 0:  # a non-unit or zero base quaternion
            q = np.array(q)
            q[..., 3:7] *= gen.choice([0.0, 2.0, 1.0 + 1e-3, 5e-324, 1e200])
        return q
    return gen.arr((() if batch is None else (batch,)) + (r.nq,))


def robot_call(gen: Gen, r):
    """One call of a Robot method with hostile arguments: `(name, thunk, inputs)`."""
    name, kinds = gen.choice(ROBOT_METHODS)
    batch = gen.choice([None, None, None, 1, 3, 64])
    args, kw = [], {}
    for c in kinds:
        if c == "q":
            args.append(_config(gen, r, batch))
        elif c == "v":
            v = gen.arr((() if batch is None else (batch,)) + (r.nv,))
            if gen.r.integers(8) == 0:
                v = np.full(r.nv, gen.choice([1e200, -1e200, 1e154, 1e308]))
            args.append(v)
        elif c == "f":
            args.append(gen.choice(r.frame_names + [0, r.n_frames - 1, r.n_frames, -1, 2**70,
                                                    "nope", "", True, 1.5, None, b"base"]))
        elif c == "d":
            args.append(gen.dt())
        elif c == "e" and gen.r.integers(3) == 0:
            kw["f_ext"] = gen.arr((len(r.body_names), 6))
    if gen.r.integers(10) == 0:  # a huge batch: a broadcast view of 2**40 rows
        k = int(gen.r.integers(len(args)))
        if isinstance(args[k], np.ndarray) and args[k].ndim == 1 and args[k].size:
            args[k] = np.broadcast_to(args[k], (2**40, args[k].size))
    if name not in OUT_FREE and gen.r.integers(6) == 0:
        kw["out"] = gen.choice([np.zeros(3), np.zeros((batch or 1, r.nv)), np.zeros(r.nv),
                                np.zeros(r.nv, dtype=np.float32), np.zeros((2, 2 * r.nv))[:, ::2],
                                [0.0] * r.nv, np.zeros((batch or 1, 3, r.nv, r.nv)), np.zeros(())])
    f = getattr(r, name)
    return f"Robot.{name}", (lambda: f(*args, **kw)), tuple(args) + tuple(kw.values())


def dynamics_call(gen: Gen, m):
    """One call of the robot motion model (RobotDynamics) with hostile arguments."""
    r = m.robot
    k = int(gen.r.integers(5))
    batch = gen.choice([None, None, 3])
    lead = () if batch is None else (batch,)
    q = _config(gen, r, batch) if gen.r.integers(2) else None
    if isinstance(q, np.ndarray) and q.dtype == np.float64 and q.shape == lead + (r.nq,):
        v = gen.r.uniform(-1, 1, lead + (r.nv,)) * gen.choice(MAGS)
        x = np.concatenate([q, v], axis=-1)
    else:
        x = gen.arr(lead + (m.nx,))
    u, dt = gen.arr((m.nu,)), gen.dt()
    if k == 0:
        return f"RobotDynamics[{m.controller}].step", (lambda: m.step(x, u, dt)), (x, u, dt)
    if k == 1:
        return f"RobotDynamics[{m.controller}].deriv", (lambda: m.deriv(x, u)), (x, u)
    if k == 2:
        return (f"RobotDynamics[{m.controller}].jacobians", (lambda: m.jacobians(x, u, dt)),
                (x, u, dt))
    x0 = x[0] if batch is not None and np.ndim(x) > 1 and len(x) else x
    U = gen.arr((int(gen.r.integers(0, 5)), m.nu))
    n, seed = gen.choice([None, None, 4, 10**12, 2**64, -1]), gen.seed()
    if k == 3:
        return (f"RobotDynamics[{m.controller}].rollout",
                (lambda: m.rollout(x0, U, dt, n=n, seed=seed)), (x0, U, dt))
    c = gen.arr((r.nv, r.nv))
    from motioncore.noise import Disturbance

    return ("RobotDynamics.rollout(disturbance)",
            (lambda: m.rollout(x0, U, 0.01, Disturbance(c), n=3, seed=1)), (x0, U, c))


def _finite_inputs(args) -> bool:
    for a in args:
        try:
            arr = np.asarray(a)
        except Exception:
            return False
        if arr.dtype.kind in "cUSO":
            return False
        if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
            return False
    return True


LOG_VALUED = {"log_density", "pf_ess/resample/update"}
"""Entries whose results are log-values: -inf (probability zero) is a value there."""


def _finite(r, log=False) -> bool:
    if isinstance(r, tuple):
        return all(_finite(v, log) for v in r)
    if isinstance(r, (float, np.floating, np.ndarray)):
        r = np.asarray(r, dtype=np.float64)
        return bool(np.all(np.isfinite(r) | (log & (r == -np.inf))))
    return True


def child(batch: int, start: int, count: int, progress: str) -> None:
    """Run calls `start..count` of batch `batch`; print the counts as JSON."""
    import motioncore.errors as me

    counts = dict.fromkeys(["ok", "refused", "panic", "nonfinite", "unclear"], 0)
    examples: dict[str, list[str]] = {}
    gen = calls(Gen(1000 + batch))
    with open(progress, "w") as pf:
        for i in range(count):
            name, f, args = next(gen)
            if i < start:
                continue
            # the call in progress and the counts of the calls before it (read by the
            # parent if this process dies or hangs)
            pf.seek(0)
            pf.truncate()
            pf.write(f"{i} {name}\n{json.dumps(counts)}\n")
            pf.flush()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    r = f()
            except me.InternalError as e:
                counts["panic"] += 1
                examples.setdefault("panic", []).append(f"{name}: {e}")
            except (ValueError, TypeError, MemoryError, NotImplementedError) as e:
                key = "refused" if str(e) else "unclear"
                counts[key] += 1
                if key == "unclear":
                    examples.setdefault(key, []).append(f"{name}: {type(e).__name__}")
            except Exception as e:
                counts["unclear"] += 1
                examples.setdefault("unclear", []).append(f"{name}: {type(e).__name__}: {e}")
            except BaseException as e:  # pyo3's PanicException derives from BaseException
                if type(e).__name__ == "PanicException":
                    counts["panic"] += 1
                    examples.setdefault("panic", []).append(f"{name}: {e}")
                else:
                    raise
            else:
                if _finite_inputs(args) and not _finite(r, name in LOG_VALUED):
                    counts["nonfinite"] += 1
                    with np.printoptions(threshold=8, precision=3):
                        examples.setdefault("nonfinite", []).append(
                            f"{name}: {args!r}"[:400])
                else:
                    counts["ok"] += 1
    print(json.dumps({"counts": counts, "examples": {k: v[:5] for k, v in examples.items()}}))


def _limit() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (MEM_CAP, MEM_CAP))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=12000)
    p.add_argument("--batch", type=int, default=400)
    p.add_argument("--seed", type=int, default=0, help="offset of the batches' seeds")
    p.add_argument("--child", nargs=4, metavar=("BATCH", "START", "COUNT", "PROGRESS"))
    a = p.parse_args()
    if a.child:
        b, s, c, prog = a.child
        child(int(b), int(s), int(c), prog)
        return 0
    total = dict.fromkeys(["ok", "refused", "crash", "panic", "hang", "nonfinite", "unclear"], 0)
    examples: dict[str, list[str]] = {}
    t0 = time.perf_counter()
    nb = -(-a.calls // a.batch)
    env = dict(os.environ, RAYON_NUM_THREADS="2")
    for b in range(nb):
        start = 0
        while start < a.batch:
            with tempfile.NamedTemporaryFile("r", suffix=".progress") as prog:
                cmd = [sys.executable, __file__, "--child", str(a.seed * 100_000 + b),
                       str(start), str(a.batch), prog.name]
                try:
                    r = subprocess.run(cmd, capture_output=True, text=True, env=env,
                                       timeout=BATCH_TIMEOUT, preexec_fn=_limit)
                    hung = False
                except subprocess.TimeoutExpired:
                    r, hung = None, True
                if r is not None and r.returncode == 0:
                    out = json.loads(r.stdout.strip().splitlines()[-1])
                    for k, v in out["counts"].items():
                        total[k] += v
                    for k, v in out["examples"].items():
                        examples.setdefault(k, []).extend(v)
                    break
                # a crash or a hang: blame the call in progress, resume after it
                prog.seek(0)
                lines = prog.read().strip().splitlines()
                line = lines[0] if lines else ""
                at = int(line.split()[0]) if line else start
                if len(lines) > 1:
                    for k, v in json.loads(lines[1]).items():
                        total[k] += v
                what = "hang" if hung else "crash"
                total[what] += 1
                detail = "" if r is None else f" (exit {r.returncode}: {r.stderr[-300:]!r})"
                examples.setdefault(what, []).append(f"batch {b} call {at} {line}{detail}")
                start = at + 1
        print(f"batch {b + 1}/{nb}: {total}", file=sys.stderr, flush=True)
    calls_run = sum(total.values())
    print(f"\nhostile sweep: {calls_run} calls in {nb} child processes "
          f"(memory cap {MEM_CAP >> 30} GiB, {BATCH_TIMEOUT:.0f} s per batch), "
          f"{time.perf_counter() - t0:.0f} s")
    print("| outcome | calls |\n|---|---|")
    for k in ["crash", "panic", "hang", "nonfinite", "unclear", "refused", "ok"]:
        print(f"| {k} | {total[k]} |")
    for k, v in examples.items():
        print(f"\n{k} examples:")
        for e in v[:10]:
            print(f"  {e}")
    bad = sum(total[k] for k in ["crash", "panic", "hang", "nonfinite", "unclear"])
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
