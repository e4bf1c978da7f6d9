"""Rigid-body dynamics of robot arms and trees (SPEC section 5, note 002).

:class:`Robot` is a kinematic tree (revolute, continuous, prismatic and fixed joints) built
from a URDF file or string, a standard DH table or a modified DH table, with the algorithms
of Featherstone's *Rigid Body Dynamics Algorithms* (2008) running in Rust:

================================  ==========================================  ==================
method                            what                                        one / batch
================================  ==========================================  ==================
``rnea(q, qd, qdd)``              inverse dynamics ``tau`` (N m or N)         (n,) / (N, n)
``gravity(q)``                    generalized gravity ``g(q)``                (n,) / (N, n)
``nonlinear_effects(q, qd)``      ``C(q, qd) qd + g(q)``                      (n,) / (N, n)
``coriolis_matrix(q, qd)``        ``C(q, qd)``, ``Mdot - 2C`` skew-symmetric  (n, n) / (N, n, n)
``mass_matrix(q)``                ``M(q)`` (CRBA)                             (n, n) / (N, n, n)
``forward_dynamics(q, qd, tau)``  ``qdd`` (ABA)                               (n,) / (N, n)
``forward_kinematics(q)``         world-from-frame 4x4 poses                  (F, 4, 4) /
                                                                              (N, F, 4, 4)
``kinetic_energy(q, qd)``         ``1/2 qd^T M qd`` (J)                       float / (N,)
``potential_energy(q)``           ``-sum m_i g . c_i`` (J)                    float / (N,)
================================  ==========================================  ==================

Conventions: SI units, radians, float64; world z up, gravity ``(0, 0, -9.81)`` by default
(:attr:`Robot.gravity_vector`, settable); ``q``, ``qd``, ``qdd``, ``tau`` in the order of
:attr:`Robot.joint_names`. Every argument is one configuration ``(n,)`` or a batch ``(N, n)``
(a batch releases the GIL and runs in parallel; a companion argument of shape ``(n,)`` is
shared by every row). External forces ``f_ext`` are ``(n_bodies, 6)`` (or ``(N, n_bodies, 6)``),
one ``[moment; force]`` row per moving body in the order of :attr:`Robot.body_names`,
**expressed in that body's frame**, moment about its origin (Pinocchio's ``fext``). Results
can be written into a preallocated ``out=`` array of the right shape.

Floating base: ``Robot.from_urdf(path, floating_base=True)`` returns a :class:`FloatingRobot`
(the URDF root link, with every link fixed to it, becomes a free-flying base) with
Pinocchio's free-flyer conventions: ``q = [p, quaternion x y z w, joints]`` (``nq = n + 7``),
``v = [linear, angular base velocity in the base frame, joints]`` (``nv = n + 6``), ``tau``
with the 6 base entries first. The same algorithms (``rnea``, ``gravity``,
``nonlinear_effects``, ``coriolis_matrix``, ``mass_matrix``, ``forward_dynamics``,
``forward_kinematics``, energies), the configuration manifold (``integrate``,
``difference``, ``neutral``, ``random_configuration``) and centroidal quantities
(``total_mass``, ``center_of_mass``, ``com_velocity``, ``com_acceleration``,
``centroidal_momentum_matrix``, ``centroidal_momentum``, ``centroidal_momentum_rate``).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from motioncore import _core

__all__ = ["DHRow", "FloatingRobot", "Robot"]


@dataclass(frozen=True)
class DHRow:
    """One row of a DH or modified-DH table (SI units, radians).

    Standard DH: ``F_i = F_{i-1} Rz(theta) Tz(d) Tx(a) Rx(alpha)``. Modified DH (Craig):
    ``F_i = F_{i-1} Rx(alpha) Tx(a) Rz(theta) Tz(d)`` where the row holds ``a_{i-1}``,
    ``alpha_{i-1}``. A revolute row has ``theta = q + offset`` (``d`` constant), a prismatic
    row ``d = q + offset`` (``theta`` constant).

    The link dynamics are given in the link frame ``F_i``: ``mass`` (kg), ``com`` (m) and
    ``inertia`` (kg m^2) about the centre of mass, as a 3x3 matrix, 3 principal moments, or
    6 values ``[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`` (the Robotics Toolbox order).
    """

    joint: str = "revolute"
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    offset: float = 0.0
    mass: float = 0.0
    com: Sequence[float] = (0.0, 0.0, 0.0)
    inertia: Any = field(default_factory=lambda: [[0.0] * 3 for _ in range(3)])
    qlim: tuple[float, float] | None = None
    name: str | None = None


def _row_dict(row: DHRow | Mapping[str, Any], k: int) -> dict[str, Any]:
    if isinstance(row, DHRow):
        d = asdict(row)
    elif isinstance(row, Mapping):
        d = dict(row)
    else:
        raise TypeError(f"rows[{k}]: expected a DHRow or a dict, got {type(row).__name__}")
    for key in ("com", "inertia"):
        v = d.get(key)
        if v is not None and hasattr(v, "tolist"):
            d[key] = v.tolist()
    return d


def _rebuild_robot(cls: type, source: Any, kind: str, base: Any, tool: Any,
                   gravity: list[float], allow_indefinite_inertia: bool | None = None) -> Robot:
    return cls(source, kind=kind, base=base, tool=tool, gravity=gravity,
               allow_indefinite_inertia=allow_indefinite_inertia)


class Robot(_core.Robot):
    """A kinematic tree with its rigid-body dynamics; see the module docstring.

    Build with :meth:`from_urdf`, :meth:`from_urdf_string`, :meth:`from_dh` or
    :meth:`from_mdh`. Attributes: ``name``, ``joint_names`` (order of ``q``), ``joint_types``,
    ``body_names`` (rows of ``f_ext``), ``frame_names`` (order of ``forward_kinematics``),
    ``nq``, ``nv``, ``n_joints``, ``n_frames``, ``total_mass``, ``lower_limits``,
    ``upper_limits``, ``effort_limits``, ``gravity_vector`` (m/s^2, settable).
    """

    _spec: tuple[Any, str, Any, Any, bool | None]

    def __new__(cls, source: Any, kind: str = "urdf", base: Any = None, tool: Any = None,
                gravity: Sequence[float] | None = None,
                allow_indefinite_inertia: bool | None = None) -> Robot:
        obj = super().__new__(cls, source, kind, base, tool, gravity, allow_indefinite_inertia)
        # What rebuilds it elsewhere (pickling, e.g. for motioncore.distributed): the URDF
        # text rather than a path, which may not exist on another machine.
        if kind == "urdf":
            with open(os.fspath(source), encoding="utf-8") as f:
                source, kind = f.read(), "urdf_string"
        obj._spec = (source, kind, base, tool, allow_indefinite_inertia)
        return obj

    def __reduce__(self) -> tuple[Any, ...]:
        source, kind, base, tool, allow = self._spec
        return (_rebuild_robot, (type(self), source, kind, base, tool,
                                 list(self.gravity_vector), allow))

    @classmethod
    def from_urdf(
        cls, path: str | os.PathLike[str], gravity: Sequence[float] | None = None,
        floating_base: bool = False, allow_indefinite_inertia: bool | None = None,
    ) -> Any:
        """Load a URDF file (meshes, visuals and unknown elements ignored; fixed joints
        merged, their link frames kept). The root link is fixed to the world, or with
        ``floating_base=True`` a free-flying base: a :class:`FloatingRobot` (Pinocchio's
        free-flyer conventions). An inertia tensor that is not positive semi-definite is an
        error unless ``allow_indefinite_inertia=True`` (default ``None``: false), which uses
        it as written, as Pinocchio does. Only a regular file of at most 64 MiB is read."""
        if floating_base:
            return FloatingRobot(os.fspath(path), kind="urdf", gravity=_g(gravity),
                                 allow_indefinite_inertia=allow_indefinite_inertia)
        return cls(os.fspath(path), kind="urdf", gravity=_g(gravity),
                   allow_indefinite_inertia=allow_indefinite_inertia)

    @classmethod
    def from_urdf_string(
        cls, text: str, gravity: Sequence[float] | None = None, floating_base: bool = False,
        allow_indefinite_inertia: bool | None = None,
    ) -> Any:
        """Parse URDF text (as :meth:`from_urdf`; ``floating_base=True`` gives a
        :class:`FloatingRobot`)."""
        if floating_base:
            return FloatingRobot(text, kind="urdf_string", gravity=_g(gravity),
                                 allow_indefinite_inertia=allow_indefinite_inertia)
        return cls(text, kind="urdf_string", gravity=_g(gravity),
                   allow_indefinite_inertia=allow_indefinite_inertia)

    @classmethod
    def from_dh(
        cls,
        rows: Iterable[DHRow | Mapping[str, Any]],
        base: Any = None,
        tool: Any = None,
        gravity: Sequence[float] | None = None,
    ) -> Robot:
        """A serial chain from a standard DH table: ``rows`` of :class:`DHRow` or dicts
        with the same keys; ``base`` (world from frame 0) and ``tool`` (frame n to tool)
        4x4 transforms. Frames: ``base``, ``link1`` .. ``linkn``, ``tool``."""
        dicts = [_row_dict(r, k) for k, r in enumerate(rows)]
        return cls(dicts, kind="dh", base=base, tool=tool, gravity=_g(gravity))

    @classmethod
    def from_mdh(
        cls,
        rows: Iterable[DHRow | Mapping[str, Any]],
        base: Any = None,
        tool: Any = None,
        gravity: Sequence[float] | None = None,
    ) -> Robot:
        """A serial chain from a modified (Craig) DH table; as :meth:`from_dh`."""
        dicts = [_row_dict(r, k) for k, r in enumerate(rows)]
        return cls(dicts, kind="mdh", base=base, tool=tool, gravity=_g(gravity))


def _g(gravity: Sequence[float] | None) -> list[float] | None:
    if gravity is None:
        return None
    g = [float(x) for x in gravity]
    if len(g) != 3:
        raise ValueError(f"gravity: expected 3 values, got {len(g)}")
    return g


def _rebuild_floating(cls: type, text: str, gravity: list[float],
                      allow_indefinite_inertia: bool | None = None) -> FloatingRobot:
    return cls(text, kind="urdf_string", gravity=gravity,
               allow_indefinite_inertia=allow_indefinite_inertia)


class FloatingRobot(_core.FloatingRobot):
    """A kinematic tree on a free-flying base (``Robot.from_urdf(path, floating_base=True)``).

    Pinocchio's ``JointModelFreeFlyer`` conventions: ``q = [p (3), quaternion x y z w (4),
    joints]`` (``nq = n_joints + 7``), ``v = [linear, angular velocity of the base in the
    base frame, joint velocities]`` (``nv = n_joints + 6``); ``a`` and ``tau`` follow ``v``
    (the 6 base entries of ``tau`` are the wrench ``[force; moment]`` on the base, base
    frame; zero for an unactuated base). ``joint_names`` are the movable joints after the
    root; ``body_names`` (rows of ``f_ext``) start with the base; ``f_ext`` is ``(n_bodies, 6)``,
    shared by a batch, or ``(N, n_bodies, 6)``, one set per configuration. Every method takes one
    row or a batch ``(N, len)``, and every array-valued one writes into ``out=`` (a
    C-contiguous float64 array of the result's shape) when given. The base is the URDF root
    link with every link fixed to it; it must have mass. Continuous joints keep one
    coordinate (Pinocchio uses cos/sin).
    """

    _text: str
    _allow_indefinite_inertia: bool | None

    def __new__(cls, source: Any, kind: str = "urdf",
                gravity: Sequence[float] | None = None,
                allow_indefinite_inertia: bool | None = None) -> FloatingRobot:
        obj = super().__new__(cls, source, kind, gravity, allow_indefinite_inertia)
        if kind == "urdf":
            with open(os.fspath(source), encoding="utf-8") as f:
                source = f.read()
        obj._text = source
        obj._allow_indefinite_inertia = allow_indefinite_inertia
        return obj

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_floating, (type(self), self._text, list(self.gravity_vector),
                                    self._allow_indefinite_inertia))

    def neutral(self) -> Any:
        """The neutral configuration: base at the origin, identity quaternion, joints 0."""
        import numpy as np

        q = np.zeros(self.nq)
        q[6] = 1.0
        return q

    def random_configuration(self, rng: Any = None) -> Any:
        """A random configuration: base position uniform in ``[-1, 1]^3``, a uniformly
        random unit quaternion, joints uniform within their limits (``[-pi, pi]`` where a
        limit is infinite). ``rng``: a ``numpy.random.Generator`` or a seed."""
        import numpy as np

        g = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        q = np.empty(self.nq)
        q[:3] = g.uniform(-1.0, 1.0, 3)
        quat = g.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        lo = np.array(self.lower_limits, dtype=float)
        hi = np.array(self.upper_limits, dtype=float)
        lo = np.where(np.isfinite(lo), lo, -np.pi)
        hi = np.where(np.isfinite(hi), hi, np.pi)
        q[7:] = g.uniform(lo, hi)
        return q

    def centroidal_momentum(self, q: Any, v: Any) -> Any:
        """``h_G = A_G v`` (6,): ``[linear (kg m/s); angular (kg m^2/s)]`` momentum about
        the centre of mass, world axes (Pinocchio's ``computeCentroidalMomentum``)."""
        import numpy as np

        ag = self.centroidal_momentum_matrix(q)
        return np.einsum("...ij,...j->...i", ag, np.asarray(v, dtype=float))

    def com_velocity(self, q: Any, v: Any) -> Any:
        """Velocity of the centre of mass (world, m/s)."""
        return self.centroidal_momentum(q, v)[..., :3] / self.total_mass

    def com_acceleration(self, q: Any, v: Any, a: Any) -> Any:
        """Acceleration of the centre of mass (world, m/s^2) for the generalized
        acceleration ``a``."""
        return self.centroidal_momentum_rate(q, v, a)[..., :3] / self.total_mass
