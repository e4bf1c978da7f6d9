"""Ground-vehicle dynamics and the legged rolling-polygon gait (docs/models/ground.md).

- :class:`DiffDriveDynamics`: differential drive with wheel forces (Siciliano et al. 2009, §11.4);
- :class:`KinematicSingleTrack`, :class:`SingleTrack`: CommonRoad's kinematic and dynamic
  single-track car in CommonRoad's state and input layout (``vehiclemodels``
  ``vehicle_dynamics_ks`` / ``vehicle_dynamics_st``), with its steering and acceleration
  constraints; presets ``"ford_escort"``, ``"bmw_320i"``, ``"vw_vanagon"`` (CommonRoad vehicle
  parameter sets 1, 2, 3);
- :class:`SingleTrackPacejka`: CommonRoad's single-track drift model (Pacejka tires, wheel
  speeds), ``vehicle_dynamics_std``;
- :class:`SkidSteer`: skid-steer / tracked vehicle with ICR-based slip kinematics;
- :class:`RollingPolygonGait`: the rolling-polygon approximation of a legged gait (McGeer 1990).

The classes are imported into :mod:`motioncore.models`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import config as _cfg
from motioncore.errors import ArgumentTypeError, InvalidArgumentError, NonFiniteError
from motioncore.models.base import MotionModel

__all__ = ["DiffDriveDynamics", "KinematicSingleTrack", "RollingPolygonGait", "SingleTrack",
           "SingleTrackPacejka", "SkidSteer"]


class _Params:
    """Read-only attribute access to the config's fields (``model.mass`` etc.)."""

    _config: _cfg.ModelConfig

    def __getattr__(self, name: str) -> Any:
        cfg = self.__dict__.get("_config")
        if name.startswith("_") or cfg is None or not hasattr(cfg, name):
            raise AttributeError(f"{type(self).__name__} has no attribute {name!r}")
        return getattr(cfg, name)


class DiffDriveDynamics(_Params, MotionModel):
    """Differential drive with wheel forces (docs/models/ground.md, "Differential drive with
    wheel forces"; the equations printed in course slides are corrected in
    docs/theory/errata.md, "Ground-vehicle dynamics").

    State ``[x, y, th, v, w]`` (axle-midpoint pose, forward speed, yaw rate), inputs
    ``[F_r, F_l]`` wheel forces (N), or ``[tau_r, tau_l]`` torques (N m) when
    ``wheel_radius`` is given; disturbance ``[e_F, e_M]`` (force and yaw moment). Newton–Euler
    in the body frame with the centre of mass ``com_offset = c`` ahead of the axle, track
    ``d`` and rolling resistance ``k`` per wheel::

        F = F_r + F_l - 2 k v + e_F,   M = (F_r - F_l) d/2 - k d^2 w / 2 + e_M
        vdot = c w^2 + F / m,          wdot = (M - m c v w) / (I + m c^2)
    """

    config_class = _cfg.DiffDriveDynamicsConfig


def _single_track_presets() -> dict[str, Path]:
    return _cfg.presets("single_track")


class KinematicSingleTrack(_Params, MotionModel):
    """CommonRoad's kinematic single-track model ("KS", reference point the rear axle).

    State ``[x, y, delta, v, psi]``, inputs ``[delta_dot, a_long]``, disturbance noise on
    both inputs. ``xdot = v cos psi``, ``ydot = v sin psi``, ``deltadot = delta_dot``,
    ``vdot = a_long``, ``psidot = v tan(delta) / l``, after CommonRoad's steering and
    acceleration constraints (``strict=True``: states and inputs beyond the limits raise).
    ``KinematicSingleTrack.preset(name)`` takes the wheelbase ``lf + lr`` and the limits of a
    single-track preset.
    """

    config_class = _cfg.KinematicSingleTrackConfig

    @classmethod
    def presets(cls) -> dict[str, Path]:
        """The car presets (shared with :class:`SingleTrack`)."""
        return _single_track_presets()

    @classmethod
    def preset(cls, name: str, *, strict: bool = False) -> Any:
        """A shipped car by name (``"ford_escort"``, ``"bmw_320i"``, ``"vw_vanagon"``)."""
        avail = cls.presets()
        if name not in avail:
            raise InvalidArgumentError(
                f"{cls.__name__}.preset: unknown preset {name!r}; available: {sorted(avail)}"
            )
        mf = _cfg.load_toml(avail[name])
        assert isinstance(mf.config, _cfg.SingleTrackConfig)
        cfg = _cfg.replace(mf.config.kinematic(), strict=strict)
        return cls(cfg, integrator=mf.integrator)


class SingleTrack(_Params, MotionModel):
    """CommonRoad's single-track model ("ST", linear tires, reference point the centre of
    mass), with optional air drag and rolling resistance.

    State ``[x, y, delta, v, psi, psi_dot, beta]``, inputs ``[delta_dot, a_long]``,
    disturbance noise on both inputs. Lateral tire forces ``mu C_S F_z alpha`` with axle
    loads ``F_zf = m (g l_r - a h) / l``, ``F_zr = m (g l_f + a h) / l``; below
    ``|v| < 0.1`` m/s the kinematic model about the centre of mass, as CommonRoad. See
    ``rust/src/models/ground/single_track.rs`` for the equations.
    """

    config_class = _cfg.SingleTrackConfig

    @classmethod
    def preset(cls, name: str, *, strict: bool = False) -> Any:
        """A shipped car by name (``"ford_escort"``, ``"bmw_320i"``, ``"vw_vanagon"``)."""
        m = super().preset(name)
        if strict:
            return cls(_cfg.replace(m.config, strict=True), integrator=m.integrator)
        return m

    @property
    def understeer_gradient(self) -> float:
        """``K = m / l (l_r / C_f - l_f / C_r)`` (rad s^2/m), axle stiffnesses
        ``C_f = mu C_Sf m g l_r / l``, ``C_r = mu C_Sr m g l_f / l``; steady cornering at
        speed ``v`` on radius ``R`` needs ``delta = (l + K v^2) / R``."""
        c = self.config
        assert isinstance(c, _cfg.SingleTrackConfig)
        l_ = c.lf + c.lr
        cf = c.friction * c.cornering_stiffness_front * c.mass * 9.81 * c.lr / l_
        cr = c.friction * c.cornering_stiffness_rear * c.mass * 9.81 * c.lf / l_
        return c.mass / l_ * (c.lr / cf - c.lf / cr)


class SingleTrackPacejka(_Params, MotionModel):
    """CommonRoad's single-track drift model ("STD"): Pacejka magic-formula tires with
    combined slip and wheel-speed states.

    State ``[x, y, delta, v, psi, psi_dot, beta, omega_f, omega_r]``, inputs
    ``[delta_dot, a_long]``, disturbance noise on both inputs; blended with the kinematic
    model below about 0.2 m/s as CommonRoad. Presets: the cars of :class:`SingleTrack`
    (files ``*_pacejka.toml``). See ``rust/src/models/ground/single_track_pacejka.rs``.
    """

    config_class = _cfg.SingleTrackPacejkaConfig

    @classmethod
    def presets(cls) -> dict[str, Path]:
        """Car presets by car name."""
        return {k.removesuffix("_pacejka"): v for k, v in _cfg.presets(cls.config_class.kind)
                .items()}


class SkidSteer(_Params, MotionModel):
    """Skid-steer / tracked vehicle, ICR kinematics with slip (Martinez et al. 2005).

    State ``[x, y, th]``, inputs ``[w_r, w_l]`` (rad/s), disturbance noise on both.
    Track speeds ``v_i = r w_i (1 - s_i)``, track ICRs at ``y = +-chi d / 2``, vehicle ICR at
    ``x = icr_x``: ``w = (v_r - v_l) / (chi d)``, ``v_x = (v_r + v_l) / 2``,
    ``v_y = -icr_x w`` (body frame).
    """

    config_class = _cfg.SkidSteerConfig


def _pos(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
        raise ArgumentTypeError(
            f"RollingPolygonGait: {name}: expected a number, got {type(v).__name__}")
    v = float(v)
    if not (math.isfinite(v) and v > 0):
        raise InvalidArgumentError(
            f"RollingPolygonGait: {name}: expected a finite value > 0, got {v}")
    return v


class RollingPolygonGait:
    """The rolling-polygon approximation of a legged gait (docs/models/ground.md,
    "Rolling-polygon gait"; McGeer 1990 for the rimless wheel).

    With leg length ``l``, step length ``d`` and ``m`` steps per second:
    leg angle ``alpha = asin((d/2) / l)``, polygon sides ``n = pi / alpha``, hip height
    ``h = l cos(alpha)``, forward speed ``m d`` (the "h = m d dt" printed in course slides is
    the distance ``m d dt`` covered in ``dt``: docs/theory/errata.md, "Ground-vehicle
    dynamics"). The hip moves on arcs of radius ``l`` about
    each stance foot: in step ``k`` (``k <= m t < k + 1``) the foot is at
    ``x_k = (k + 1/2) d`` and the leg turns at a constant rate from ``-alpha`` to ``+alpha``.

    Not a :class:`~motioncore.models.MotionModel`: the hip path is a function of time with
    no input, so it has no state to step; :meth:`hip_trajectory` evaluates it.
    """

    def __init__(self, leg_length: float, step_length: float, steps_per_second: float) -> None:
        self.leg_length = _pos("leg_length", leg_length)
        self.step_length = _pos("step_length", step_length)
        self.steps_per_second = _pos("steps_per_second", steps_per_second)
        if self.step_length > 2 * self.leg_length:
            raise InvalidArgumentError(
                "RollingPolygonGait: step_length: expected at most 2 * leg_length = "
                f"{2 * self.leg_length}, got {self.step_length}"
            )

    @property
    def leg_angle(self) -> float:
        """``alpha = asin((d/2) / l)`` (rad)."""
        return math.asin(0.5 * self.step_length / self.leg_length)

    @property
    def sides(self) -> float:
        """Polygon sides ``n = pi / alpha``."""
        return math.pi / self.leg_angle

    @property
    def hip_height(self) -> float:
        """Hip height at the change of stance ``h = l cos(alpha)`` (m)."""
        return self.leg_length * math.cos(self.leg_angle)

    @property
    def speed(self) -> float:
        """Forward speed ``m d`` (m/s)."""
        return self.steps_per_second * self.step_length

    @property
    def step_period(self) -> float:
        """Duration of a step ``1 / m`` (s)."""
        return 1.0 / self.steps_per_second

    def distance(self, dt: float) -> float:
        """Distance covered in ``dt`` seconds, ``m d dt``."""
        return self.speed * dt

    def foot_positions(self, t: ArrayLike) -> NDArray[np.float64]:
        """Horizontal position of the stance foot at times ``t``."""
        ta = np.asarray(t, dtype=np.float64)
        k = np.floor(ta * self.steps_per_second)
        return (k + 0.5) * self.step_length

    def hip_trajectory(self, t: ArrayLike) -> NDArray[np.float64]:
        """Hip position ``[x, z]`` at times ``t`` (``(..., 2)``), starting at ``x = 0``."""
        ta = np.asarray(t, dtype=np.float64)
        if not np.all(np.isfinite(ta)):
            raise NonFiniteError("RollingPolygonGait.hip_trajectory: t: expected finite values")
        s = ta * self.steps_per_second
        phase = s - np.floor(s)
        th = self.leg_angle * (2.0 * phase - 1.0)
        x = self.foot_positions(ta) + self.leg_length * np.sin(th)
        z = self.leg_length * np.cos(th)
        return np.stack([x, z], axis=-1)

    def __repr__(self) -> str:
        return (f"RollingPolygonGait(leg_length={self.leg_length}, "
                f"step_length={self.step_length}, steps_per_second={self.steps_per_second})")
