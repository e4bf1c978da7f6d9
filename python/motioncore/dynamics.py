"""Rigid-body dynamics of robot arms, trees and floating-base robots.

:class:`Robot` is a kinematic tree (revolute, continuous, prismatic, fixed and free-flyer
joints) built from a URDF file or string, a standard DH table or a modified DH table, its
root fixed to the world or, with ``floating_base=True``, on a free-flying base; the
algorithms of Featherstone's *Rigid Body Dynamics Algorithms* (2008) run in Rust, one
implementation each for both kinds of base. Names and arguments are Pinocchio's:

===========================================  ===============================  ===============
method                                       what                             one / batch
===========================================  ===============================  ===============
``rnea(q, v, a)``                            inverse dynamics ``tau``         (nv,)/(N, nv)
``gravity(q)``                               generalized gravity ``g(q)``     (nv,)/(N, nv)
``nonlinear_effects(q, v)``                  ``C(q, v) v + g(q)``             (nv,)/(N, nv)
``coriolis_matrix(q, v)``                    ``C(q, v)``, ``Mdot - 2C`` skew  (nv, nv)/(N..)
``mass_matrix(q)``                           ``M(q)`` (CRBA)                  (nv, nv)/(N..)
``forward_dynamics(q, v, tau)``              ``a`` (ABA)                      (nv,)/(N, nv)
``forward_kinematics(q)``                    world-from-frame 4x4 poses       (F, 4, 4)/(N..)
``kinetic_energy(q, v)``                     ``1/2 v^T M v`` (J)              float/(N,)
``potential_energy(q)``                      ``-sum m_i g . c_i`` (J)         float/(N,)
``integrate(q, v, dt)``                      ``q (+) v dt`` on the manifold   (nq,)/(N, nq)
``difference(q0, q1)``                       ``q1 (-) q0``                    (nv,)/(N, nv)
``center_of_mass(q)``                        centre of mass (world)           (3,)/(N, 3)
``centroidal_momentum_matrix(q)``            ``A_G`` (Pinocchio's ``ccrba``)  (6, nv)/(N..)
``centroidal_momentum_rate(q, v, a)``        ``dh_G/dt``                      (6,)/(N, 6)
``rnea_derivatives(q, v, a)``                ``dtau/dq``, ``dtau/dv``, ``M``  3 x (nv, nv)
``forward_dynamics_derivatives(q, v, tau)``  ``da/dq``, ``da/dv``, ``M^-1``   3 x (nv, nv)
===========================================  ===============================  ===============

Conventions: SI units, radians, float64; world z up, gravity ``(0, 0, -9.81)`` by default
(:attr:`Robot.gravity_vector`, settable); ``q`` (``nq``), ``v``, ``a``, ``tau`` (``nv``) in
the order of :attr:`Robot.joint_names`. A floating base has Pinocchio's free-flyer
conventions: the joint ``root_joint`` first, ``q = [p, quaternion x y z w, joints]``
(``nq = n + 7``), ``v = [linear, angular base velocity in the base frame, joints]``
(``nv = n + 6``), ``tau`` with the 6 base entries (the wrench on the base, base frame)
first. Every argument is one configuration or a batch ``(N, len)`` (a batch releases the
GIL and runs in parallel; a companion argument of one row is shared by every row).
External forces ``f_ext`` are ``(n_bodies, 6)`` (or ``(N, n_bodies, 6)``), one
``[moment; force]`` row per moving body in the order of :attr:`Robot.body_names` (the base
first on a floating base), **expressed in that body's frame**, moment about its origin
(Pinocchio's ``fext``). Every array method writes into a preallocated ``out=`` array of
the result's shape when given. Continuous joints keep one coordinate (Pinocchio uses
cos/sin).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, cast

from motioncore import _core
from motioncore.errors import ArgumentTypeError, ShapeError, check_finite, real_array

__all__ = ["DHRow", "Robot"]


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
        raise ArgumentTypeError(f"rows[{k}]: expected a DHRow or a dict, got {type(row).__name__}")
    for key in ("com", "inertia", "qlim"):
        v = d.get(key)
        if v is not None and hasattr(v, "tolist"):
            d[key] = v.tolist()
    if isinstance(d.get("qlim"), list):
        d["qlim"] = tuple(d["qlim"])
    return d


def _rebuild_robot(cls: type, source: Any, kind: str, base: Any, tool: Any,
                   gravity: list[float], floating_base: bool = False,
                   allow_indefinite_inertia: bool | None = None) -> Robot:
    return cls(source, kind=kind, base=base, tool=tool, gravity=gravity,
               floating_base=floating_base, allow_indefinite_inertia=allow_indefinite_inertia)


class Robot(_core.Robot):
    """A kinematic tree with its rigid-body dynamics; see the module docstring.

    Build with :meth:`from_urdf`, :meth:`from_urdf_string`, :meth:`from_dh` or
    :meth:`from_mdh`. Attributes: ``name``, ``joint_names`` (order of ``q`` and ``v``),
    ``joint_types``, ``body_names`` (rows of ``f_ext``), ``frame_names`` (order of
    ``forward_kinematics``), ``floating_base``, ``base_name``, ``nq``, ``nv``, ``n_joints``,
    ``n_frames``, ``total_mass``, ``lower_limits``, ``upper_limits`` (per coordinate of
    ``q``), ``effort_limits`` (per velocity), ``gravity_vector`` (m/s^2, settable).
    """

    _spec: tuple[Any, str, Any, Any, bool, bool | None]

    def __new__(cls, source: Any, kind: str = "urdf", base: Any = None, tool: Any = None,
                gravity: Sequence[float] | None = None, floating_base: bool = False,
                allow_indefinite_inertia: bool | None = None) -> Robot:
        obj = cast(Robot, super().__new__(cls, source, kind, base, tool, gravity,
                                          floating_base, allow_indefinite_inertia))
        # What rebuilds it elsewhere (pickling, e.g. for motioncore.distributed): the URDF
        # text rather than a path, which may not exist on another machine.
        if kind == "urdf":
            with open(os.fspath(source), encoding="utf-8") as f:
                source, kind = f.read(), "urdf_string"
        obj._spec = (source, kind, base, tool, bool(floating_base), allow_indefinite_inertia)
        return obj

    def __eq__(self, other: object) -> bool:
        """Robots built from the same source, options and gravity are equal."""
        if not isinstance(other, Robot):
            return NotImplemented
        return (type(self) is type(other) and self._spec == other._spec
                and list(self.gravity_vector) == list(other.gravity_vector))

    def __hash__(self) -> int:
        return hash((type(self).__name__, self._spec[1], repr(self._spec[0])))

    def __reduce__(self) -> tuple[Any, ...]:
        source, kind, base, tool, floating, allow = self._spec
        return (_rebuild_robot, (type(self), source, kind, base, tool,
                                 list(self.gravity_vector), floating, allow))

    @classmethod
    def from_urdf(
        cls, path: str | os.PathLike[str], gravity: Sequence[float] | None = None,
        floating_base: bool = False, allow_indefinite_inertia: bool | None = None,
    ) -> Robot:
        """Load a URDF file (meshes, visuals and unknown elements ignored; fixed joints
        merged, their link frames kept). The root link is fixed to the world, or with
        ``floating_base=True`` carried by a free-flyer root joint (Pinocchio's conventions;
        the root link with every link fixed to it is the base, which must have mass). An
        inertia tensor that is not positive semi-definite is an error unless
        ``allow_indefinite_inertia=True`` (default ``None``: false), which uses it as
        written, as Pinocchio does. Only a regular file of at most 64 MiB is read."""
        return cls(os.fspath(path), kind="urdf", gravity=_g(gravity),
                   floating_base=floating_base, allow_indefinite_inertia=allow_indefinite_inertia)

    @classmethod
    def from_urdf_string(
        cls, text: str, gravity: Sequence[float] | None = None, floating_base: bool = False,
        allow_indefinite_inertia: bool | None = None,
    ) -> Robot:
        """Parse URDF text (as :meth:`from_urdf`)."""
        return cls(text, kind="urdf_string", gravity=_g(gravity), floating_base=floating_base,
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

    def neutral(self) -> Any:
        """The neutral configuration: joints 0 (a planar joint's ``x, y, theta`` too), a
        free flyer at the origin with the identity quaternion."""
        import numpy as np

        q = np.zeros(self.nq)
        for t, k in zip(self.joint_types, self.idx_qs, strict=True):
            if t == "free_flyer":
                q[k + 6] = 1.0
        return q

    def random_configuration(self, rng: Any = None) -> Any:
        """A random configuration: joints uniform within their limits (``[-pi, pi]`` where
        a limit is infinite, as for a planar joint's ``x, y, theta``); a free flyer at a
        position uniform in ``[-1, 1]^3`` with a uniformly random unit quaternion. ``rng``:
        a ``numpy.random.Generator`` or a seed."""
        import numpy as np

        g = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        q = np.empty(self.nq)
        lo = np.array(self.lower_limits, dtype=float)
        hi = np.array(self.upper_limits, dtype=float)
        lo = np.where(np.isfinite(lo), lo, -np.pi)
        hi = np.where(np.isfinite(hi), hi, np.pi)
        for t, k, n in zip(self.joint_types, self.idx_qs, self.nqs, strict=True):
            if t == "free_flyer":
                q[k:k + 3] = g.uniform(-1.0, 1.0, 3)
                quat = g.normal(size=4)
                q[k + 3:k + 7] = quat / np.linalg.norm(quat)
            else:
                q[k:k + n] = g.uniform(lo[k:k + n], hi[k:k + n])
        return q

    def centroidal_momentum(self, q: Any, v: Any) -> Any:
        """``h_G = A_G v`` (6,): ``[linear (kg m/s); angular (kg m^2/s)]`` momentum about
        the centre of mass, world axes (Pinocchio's ``computeCentroidalMomentum``)."""
        return self._centroidal_momentum(q, v)

    def rnea_derivatives(self, q: Any, v: Any, a: Any, f_ext: Any = None,
                         out: Any = None) -> tuple[Any, Any, Any]:
        """Exact derivatives of :meth:`rnea`: ``(dtau_dq, dtau_dv, dtau_da = M)``, each
        ``(nv, nv)`` (or ``(N, nv, nv)``), the ``q`` derivative in the tangent space
        (Pinocchio's ``computeRNEADerivatives``). ``f_ext``: external wrenches as
        :meth:`rnea` takes them (``(n_bodies, 6)`` ``[n; f]`` in each body's frame, or one
        set per row ``(N, n_bodies, 6)``); they move with their bodies, so they enter
        ``dtau_dq``. ``out``: a float64 array ``(3, nv, nv)`` (or ``(N, 3, nv, nv)``) the
        three are views of."""
        return _blocks(self._rnea_derivatives(q, v, a, f_ext, out=out))

    def forward_dynamics_derivatives(
        self, q: Any, v: Any, tau: Any, f_ext: Any = None, out: Any = None
    ) -> tuple[Any, Any, Any]:
        """Exact derivatives of :meth:`forward_dynamics`: ``(da_dq, da_dv, da_dtau =
        M^-1)``, each ``(nv, nv)`` (or ``(N, nv, nv)``), the ``q`` derivative in the tangent
        space (Pinocchio's ``computeABADerivatives``). ``f_ext`` and ``out`` as in
        :meth:`rnea_derivatives`."""
        return _blocks(self._aba_derivatives(q, v, tau, f_ext, out=out))

    def com_velocity(self, q: Any, v: Any) -> Any:
        """Velocity of the centre of mass (world, m/s)."""
        return self.centroidal_momentum(q, v)[..., :3] / self.total_mass

    def com_acceleration(self, q: Any, v: Any, a: Any) -> Any:
        """Acceleration of the centre of mass (world, m/s^2) for the generalized
        acceleration ``a``."""
        return self.centroidal_momentum_rate(q, v, a)[..., :3] / self.total_mass


def _blocks(d: Any) -> tuple[Any, Any, Any]:
    """The three ``(nv, nv)`` blocks of a ``(3, nv, nv)`` result (or ``(N, 3, nv, nv)``),
    as views (first-axis indexing: the cheapest view numpy makes)."""
    if d.ndim == 3:
        return d[0], d[1], d[2]
    return d[:, 0], d[:, 1], d[:, 2]


def _g(gravity: Sequence[float] | None) -> list[float] | None:
    if gravity is None:
        return None
    g = real_array("gravity", gravity)
    if g.shape != (3,):
        raise ShapeError(f"gravity: expected shape (3,), got {g.shape}")
    check_finite("gravity", g)
    return [float(x) for x in g]
