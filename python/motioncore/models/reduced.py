"""The built-in reduced nonholonomic models (docs/models/nonholonomic.md, "Constrained
dynamics"; Siciliano et al. 2009, §11.4) as motion models, kinds ``unicycle_dynamic`` and
``bicycle_dynamic``: ``model.rollout(...)``, ``step`` and the Jacobians work on them. The
constrained-dynamics helpers with the same equations (reduced terms, partial feedback
linearization, pseudo-velocities) are in :mod:`motioncore.nonholonomic`."""

from __future__ import annotations

from motioncore import config as _cfg
from motioncore.models.base import MotionModel
from motioncore.nonholonomic import BicycleDynamics, UnicycleDynamics

__all__ = ["BicycleDynamic", "UnicycleDynamic"]


class UnicycleDynamic(MotionModel):
    """The state-space reduced model (11.33-11.34) of the unicycle with mass and yaw inertia:
    state ``[x, y, th, v, w]``, inputs ``[force, torque]``; usable in ``rollout``. The same
    equations as :class:`~motioncore.nonholonomic.UnicycleDynamics` (which also gives PFL
    and pseudo-velocities)."""

    config_class = _cfg.UnicycleDynamicConfig

    @property
    def mass(self) -> float:
        """Mass ``m`` (kg)."""
        return self._config.mass  # type: ignore[attr-defined,no-any-return]

    @property
    def inertia(self) -> float:
        """Yaw inertia ``I`` (kg m^2)."""
        return self._config.inertia  # type: ignore[attr-defined,no-any-return]

    def dynamics(self) -> UnicycleDynamics:
        """The constrained-dynamics helper with the same parameters."""
        return UnicycleDynamics(self.mass, self.inertia)


class BicycleDynamic(MotionModel):
    """The state-space reduced model of the rear-wheel-drive bicycle with mass, yaw and
    steering inertia: state ``[x, y, th, phi, v, w]``, inputs ``[force, steer_torque]``;
    usable in ``rollout``. Singular at ``phi = ±pi/2`` (a clear error)."""

    config_class = _cfg.BicycleDynamicConfig

    @property
    def wheelbase(self) -> float:
        """Wheelbase ``l`` (m)."""
        return self._config.wheelbase  # type: ignore[attr-defined,no-any-return]

    @property
    def mass(self) -> float:
        """Mass ``m`` (kg)."""
        return self._config.mass  # type: ignore[attr-defined,no-any-return]

    @property
    def inertia(self) -> float:
        """Yaw inertia ``I`` (kg m^2)."""
        return self._config.inertia  # type: ignore[attr-defined,no-any-return]

    @property
    def steer_inertia(self) -> float:
        """Steering inertia ``J`` (kg m^2)."""
        return self._config.steer_inertia  # type: ignore[attr-defined,no-any-return]

    def dynamics(self) -> BicycleDynamics:
        """The constrained-dynamics helper with the same parameters."""
        return BicycleDynamics(self.wheelbase, self.mass, self.inertia, self.steer_inertia)
