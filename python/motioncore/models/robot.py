"""A robot (:class:`motioncore.Robot`) as a motion model (docs/models/multibody.md)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import config as _cfg
from motioncore import errors as _errors
from motioncore.errors import InvalidArgumentError, ShapeError
from motioncore.models.base import MotionModel

__all__ = ["RobotDynamics"]


class RobotDynamics(MotionModel):
    """A robot (:class:`motioncore.Robot`) as a motion model: ``RobotDynamics(robot,
    integrator="semi_implicit_euler", damping=None, armature=None, controller="torque",
    kp=None, kd=None)``.

    State ``x = [q, v]`` (``nq + nv``); disturbance ``e``: a joint-torque noise (``nv``);
    ``qdot = v`` (for a free-flying base ``pdot = R v_lin``, ``quatdot = quat (w, 0) / 2``,
    the quaternion renormalized after every step) and ``vdot = ABA(q, v, tau + e - D v)``
    with the joint viscous ``damping`` ``D`` and the rotors' inertia ``armature`` on the mass
    matrix's diagonal. The inputs depend on ``controller``:

    - ``"torque"``: ``u = tau`` (``nv``). On a free-flying base the first six entries are
      the wrench ``[force; moment]`` on the base in base coordinates: zero for an
      unactuated base, a push otherwise;
    - ``"pd_gravity"``: ``u = [q_ref, v_ref]``, ``tau = kp (q_ref - q) + kd (v_ref - v) +
      g(q)``;
    - ``"computed_torque"``: ``u = [q_ref, v_ref, a_ref]``, ``tau = RNEA(q, v, a_ref +
      kd (v_ref - v) + kp (q_ref - q)) + D v``.

    The controllers run inside the core at every integrator stage (no Python in the loop
    of a rollout) and need a fixed base. The robot is copied: later changes to its gravity
    do not reach the model. Position limits are not enforced by the dynamics;
    :meth:`limits_exceeded` reports them.
    """

    config_class = _cfg.RobotDynamicsConfig
    needs_arguments: ClassVar[bool] = True

    def __new__(cls, robot: Any = None, /, *, integrator: str = "semi_implicit_euler",
                **params: Any) -> RobotDynamics:
        if isinstance(robot, _cfg.RobotDynamicsConfig):
            return super().__new__(cls, robot, integrator=integrator, **params)  # type: ignore[return-value]
        return super().__new__(cls, None, integrator=integrator, robot=robot,  # type: ignore[return-value]
                               **params)

    @property
    def robot(self) -> Any:
        """The robot (:class:`motioncore.Robot`)."""
        return self._config.robot  # type: ignore[attr-defined]

    @property
    def nq(self) -> int:
        """Configuration dimension."""
        return int(self.robot.nq)

    @property
    def nv(self) -> int:
        """Velocity dimension."""
        return int(self.robot.nv)

    @property
    def controller(self) -> str:
        """``"torque"``, ``"pd_gravity"`` or ``"computed_torque"``."""
        return str(self._config.controller)  # type: ignore[attr-defined]

    def state(self, q: ArrayLike, v: ArrayLike | None = None) -> NDArray[np.float64]:
        """``x = [q, v]`` (``v`` zero if None); batches ``(..., nq)`` and ``(..., nv)``."""
        qa = _errors.real_rows("q", q, self.nq, "nq")
        if v is None:
            va = np.zeros(qa.shape[:-1] + (self.nv,))
        else:
            va = _errors.real_rows("v", v, self.nv, "nv")
            if va.shape[:-1] != qa.shape[:-1]:
                raise ShapeError(f"v: expected shape {qa.shape[:-1] + (self.nv,)} (the rows "
                                 f"of q), got {va.shape}")
        return np.concatenate([qa, va], axis=-1)

    def split(self, x: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(q, v)`` of states ``(..., nx)`` (views)."""
        xa = _errors.real_rows("x", x, self.nx, "nx")
        return xa[..., : self.nq], xa[..., self.nq:]

    def reference(self, q: ArrayLike, v: ArrayLike, a: ArrayLike | None = None
                  ) -> NDArray[np.float64]:
        """The input rows of a controller from a joint trajectory: ``[q, v]`` (PD) or
        ``[q, v, a]`` (computed torque), each ``(T, nv)``."""
        names = ["q", "v"] if self.controller == "pd_gravity" else ["q", "v", "a"]
        parts = [q, v] if self.controller == "pd_gravity" else [q, v, a]
        if self.controller == "torque":
            raise InvalidArgumentError(
                "reference: expected a controller with a reference (pd_gravity or "
                "computed_torque), got the 'torque' controller (its inputs are the torques)")
        for n, p in zip(names, parts, strict=True):
            if p is None:
                raise InvalidArgumentError(f"{n}: expected an array (nv,) or (T, nv) for the "
                                           f"{self.controller!r} controller, got None")
        rows = [_errors.real_rows(n, p, self.nv, "nv") for n, p in zip(names, parts, strict=True)]
        for n, r in zip(names[1:], rows[1:], strict=True):
            if r.shape != rows[0].shape:
                raise ShapeError(f"{n}: expected shape {rows[0].shape} (that of q), "
                                 f"got {r.shape}")
        return np.ascontiguousarray(np.concatenate(rows, axis=-1))

    def limits_exceeded(self, x: ArrayLike) -> NDArray[np.bool_]:
        """Where states ``(..., nx)`` put a joint outside its position limits: a boolean
        array ``(..., nq)`` (the dynamics do not clamp; this reports)."""
        q, _ = self.split(x)
        lo, hi = np.asarray(self.robot.lower_limits), np.asarray(self.robot.upper_limits)
        return (q < lo) | (q > hi)

