"""The planar models (docs/models/planar.md): wheeled robots on the plane (Siciliano et al.
2009, §11.2) and the pendulum."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import config as _cfg
from motioncore.models.base import MotionModel

__all__ = ["Bicycle", "BicycleSteered", "CarLike", "DiffDrive", "Mecanum", "Omni3", "Pendulum",
           "SynchroDrive", "Tricycle", "Unicycle"]


class Unicycle(MotionModel):
    """Unicycle / two-wheeled robot (Siciliano et al. 2009, §11.2; docs/models/planar.md).

    State ``[x, y, th]``, inputs ``[v, w]`` (m/s, rad/s), disturbance ``[e_v, e_th]``: the
    nonlinear speed and heading disturbances (docs/theory/motion-models.md, "Where a
    disturbance enters"), applied before the step, so that with
    Euler ``x_t = x + (v + e_v) cos(th + e_th) dt``, ``y_t = y + (v + e_v) sin(th + e_th) dt``,
    ``th_t = th + e_th + w dt``.
    """

    config_class = _cfg.UnicycleConfig


class SynchroDrive(Unicycle):
    """Synchro-drive robot: kinematically the unicycle (Siciliano et al. 2009, §11.2)."""


class DiffDrive(MotionModel):
    """Differential drive from wheel speeds (Siciliano et al. 2009, §11.2; docs/models/planar.md).

    State ``[x, y, th]``, inputs ``[w_r, w_l]`` (rad/s, right wheel first), disturbance
    noise on both wheel speeds. ``v = r (w_r + w_l) / 2``, ``w = r (w_r - w_l) / d``, with
    ``d = 2 l``: give ``half_track=l`` or ``track=d`` (docs/theory/errata.md,
    "Two smaller points").
    """

    config_class = _cfg.DiffDriveConfig

    @property
    def wheel_radius(self) -> float:
        """Wheel radius ``r`` (m)."""
        return self._config.wheel_radius  # type: ignore[attr-defined,no-any-return]

    @property
    def half_track(self) -> float:
        """Half-track ``l`` (m), wheel to centre."""
        return self._config.effective_half_track  # type: ignore[attr-defined,no-any-return]

    @property
    def track(self) -> float:
        """Track ``d = 2 l`` (m)."""
        return 2.0 * self.half_track

    def body_twist(self, w: ArrayLike) -> NDArray[np.float64]:
        """``[v, omega]`` from wheel speeds ``[w_r, w_l]`` (``(..., 2)``)."""
        w = np.asarray(w, dtype=np.float64)
        r, d = self.wheel_radius, self.track
        return np.stack([r * (w[..., 0] + w[..., 1]) / 2, r * (w[..., 0] - w[..., 1]) / d], -1)

    def wheel_speeds(self, twist: ArrayLike) -> NDArray[np.float64]:
        """``[w_r, w_l]`` from ``[v, omega]`` (``(..., 2)``)."""
        t = np.asarray(twist, dtype=np.float64)
        r, l_ = self.wheel_radius, self.half_track
        return np.stack([(t[..., 0] + t[..., 1] * l_) / r, (t[..., 0] - t[..., 1] * l_) / r], -1)


class Bicycle(MotionModel):
    """Kinematic bicycle on the rear axle (docs/models/planar.md): state ``[x, y, th]``, inputs
    ``[v, delta]``, ``thdot = v tan(delta) / L``; disturbance noise on ``v`` and ``delta``.
    """

    config_class = _cfg.BicycleConfig

    @property
    def wheelbase(self) -> float:
        """Wheelbase ``L`` (m)."""
        return self._config.wheelbase  # type: ignore[attr-defined,no-any-return]


class CarLike(Bicycle):
    """Car-like (Ackermann) robot: kinematically the bicycle (Siciliano et al. 2009, §11.2)."""


class Tricycle(Bicycle):
    """Tricycle robot: kinematically the bicycle (Siciliano et al. 2009, §11.2)."""


class BicycleSteered(MotionModel):
    """Bicycle with steering state, front- or rear-wheel drive (Siciliano et al. 2009, §11.2).

    State ``[x, y, th, phi]``, inputs ``[v, w_s]`` (driving speed, steering rate).
    """

    config_class = _cfg.BicycleSteeredConfig

    @property
    def wheelbase(self) -> float:
        """Wheelbase ``l`` (m)."""
        return self._config.wheelbase  # type: ignore[attr-defined,no-any-return]

    @property
    def drive(self) -> str:
        """``"front"`` or ``"rear"``."""
        return self._config.drive  # type: ignore[attr-defined,no-any-return]


class Omni3(MotionModel):
    """Three-wheel omnidirectional robot: state ``[x, y, th]``, inputs the wheel speeds.

    Wheel ``i`` at angle ``alpha_i`` on a circle of radius ``R``, driving perpendicular to
    its radius: ``r w_i = -sin(alpha_i) v_x + cos(alpha_i) v_y + R omega`` (body twist).
    """

    config_class = _cfg.Omni3Config

    @property
    def wheel_radius(self) -> float:
        """Wheel radius (m)."""
        return self._config.wheel_radius  # type: ignore[attr-defined,no-any-return]

    @property
    def base_radius(self) -> float:
        """Centre-to-wheel distance ``R`` (m)."""
        return self._config.base_radius  # type: ignore[attr-defined,no-any-return]

    @property
    def wheel_angles(self) -> tuple[float, float, float]:
        """Wheel angles ``alpha_i`` (rad)."""
        return self._config.wheel_angles  # type: ignore[attr-defined,no-any-return]

    def _h(self) -> NDArray[np.float64]:
        a = np.asarray(self.wheel_angles)
        return np.stack([-np.sin(a), np.cos(a), np.full(3, self.base_radius)], 1)

    def wheel_speeds(self, twist: ArrayLike) -> NDArray[np.float64]:
        """Wheel speeds from body twists ``[v_x, v_y, omega]`` (``(..., 3)``)."""
        return np.asarray(twist, dtype=np.float64) @ self._h().T / self.wheel_radius

    def body_twist(self, w: ArrayLike) -> NDArray[np.float64]:
        """Body twists ``[v_x, v_y, omega]`` from wheel speeds (``(..., 3)``)."""
        hinv = np.linalg.inv(self._h())
        return np.asarray(w, dtype=np.float64) @ hinv.T * self.wheel_radius


class Mecanum(MotionModel):
    """Four-wheel mecanum robot, wheels ``[fl, fr, rl, rr]``: state ``[x, y, th]``.

    ``w_fl = (v_x - v_y - (a+b) omega)/r``, ``w_fr = (v_x + v_y + (a+b) omega)/r``,
    ``w_rl = (v_x + v_y - (a+b) omega)/r``, ``w_rr = (v_x - v_y + (a+b) omega)/r``.
    """

    config_class = _cfg.MecanumConfig

    @property
    def wheel_radius(self) -> float:
        """Wheel radius (m)."""
        return self._config.wheel_radius  # type: ignore[attr-defined,no-any-return]

    @property
    def half_wheelbase(self) -> float:
        """Half wheelbase ``a`` (m)."""
        return self._config.half_wheelbase  # type: ignore[attr-defined,no-any-return]

    @property
    def half_track(self) -> float:
        """Half track ``b`` (m)."""
        return self._config.half_track  # type: ignore[attr-defined,no-any-return]

    def _j(self) -> NDArray[np.float64]:
        k = self.half_wheelbase + self.half_track
        return np.array([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]]) / self.wheel_radius

    def wheel_speeds(self, twist: ArrayLike) -> NDArray[np.float64]:
        """Wheel speeds ``[fl, fr, rl, rr]`` from body twists (``(..., 3)``)."""
        return np.asarray(twist, dtype=np.float64) @ self._j().T

    def body_twist(self, w: ArrayLike) -> NDArray[np.float64]:
        """Body twists (least squares) from wheel speeds (``(..., 4)``)."""
        return np.asarray(w, dtype=np.float64) @ np.linalg.pinv(self._j()).T


class Pendulum(MotionModel):
    """Pendulum ``m l^2 thdd + m g l sin th = T + e`` (docs/models/planar.md): state ``[th, thd]``,
    input ``[T]``, disturbance a torque ``e`` inside the dynamics."""

    config_class = _cfg.PendulumConfig

    @property
    def mass(self) -> float:
        """Mass ``m`` (kg)."""
        return self._config.mass  # type: ignore[attr-defined,no-any-return]

    @property
    def length(self) -> float:
        """Length ``l`` (m)."""
        return self._config.length  # type: ignore[attr-defined,no-any-return]

    @property
    def gravity(self) -> float:
        """Gravity ``g`` (m/s^2)."""
        return self._config.gravity  # type: ignore[attr-defined,no-any-return]

    @property
    def damping(self) -> float:
        """Viscous damping ``b`` (N m s/rad)."""
        return self._config.damping  # type: ignore[attr-defined,no-any-return]
