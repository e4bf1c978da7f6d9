"""The model catalogue.

Every model has a state ``x`` (``(nx,)``), inputs ``u`` (``(nu,)``) and a disturbance ``e``
(``(ne,)``), with the methods

- ``step(x, u, dt, e=None)``: the discrete step ``x_t = F(x_{t-1}, u_t, e_t)`` with the
  model's integrator; ``x`` of shape ``(nx,)`` or ``(N, nx)``;
- ``deriv(x, u, e=None)``: the continuous right-hand side ``xdot = f(x, u, e)``;
- ``jacobians(x, u, dt, e=None)`` -> ``(F_x, F_u, F_e)``: exact Jacobians of the step
  (forward-mode dual numbers in Rust), and ``deriv_jacobians(x, u, e=None)`` -> ``(A, B, G)``
  of the right-hand side;
- ``rollout(x0, U, dt, noise=None, n=None, seed=None)``: ``N`` particles for ``T`` steps in
  one Rust call -> ``(N, T+1, nx)`` (``(T+1, nx)`` for a single ``x0`` without ``n``).

Models are built from keyword parameters (validated by a config dataclass of
:mod:`motioncore.config`), from a config, a TOML file or a named preset, and choose their
integrator: ``"euler"`` (the finite-difference form, default), ``"semi_implicit_euler"``,
``"heun"``, ``"rk4"``.

The package imports downwards: :mod:`motioncore.models.base` holds :class:`MotionModel`;
each family module subclasses it (:mod:`~motioncore.models.planar`,
:mod:`~motioncore.models.linear`, :mod:`~motioncore.models.aerial`,
:mod:`~motioncore.models.ground`, :mod:`~motioncore.models.reduced`,
:mod:`~motioncore.models.robot`); this module imports the families, registers their kinds in
:data:`MODELS` and re-exports every class, so ``motioncore.models.Unicycle`` and the like are
the classes of the family modules.
"""

from __future__ import annotations

from pathlib import Path

from motioncore import config as _cfg
from motioncore.models.aerial import FixedWing, Quadrotor, RigidBody
from motioncore.models.base import MotionModel
from motioncore.models.ground import (
    DiffDriveDynamics,
    KinematicSingleTrack,
    RollingPolygonGait,
    SingleTrack,
    SingleTrackPacejka,
    SkidSteer,
)
from motioncore.models.linear import AUV, LinearSystem
from motioncore.models.planar import (
    Bicycle,
    BicycleSteered,
    CarLike,
    DiffDrive,
    Mecanum,
    Omni3,
    Pendulum,
    SynchroDrive,
    Tricycle,
    Unicycle,
)
from motioncore.models.reduced import BicycleDynamic, UnicycleDynamic
from motioncore.models.robot import RobotDynamics

__all__ = [
    "AUV", "Bicycle", "BicycleDynamic", "BicycleSteered", "CarLike", "DiffDrive",
    "DiffDriveDynamics", "FixedWing", "KinematicSingleTrack", "LinearSystem", "MODELS",
    "Mecanum", "MotionModel", "Omni3", "Pendulum", "Quadrotor", "RigidBody", "RobotDynamics",
    "RollingPolygonGait", "SingleTrack", "SingleTrackPacejka", "SkidSteer", "SynchroDrive",
    "Tricycle", "Unicycle", "UnicycleDynamic", "from_config", "from_toml",
]

MODELS: dict[str, type[MotionModel]] = {
    "unicycle": Unicycle,
    "diff_drive": DiffDrive,
    "bicycle": Bicycle,
    "bicycle_steered": BicycleSteered,
    "omni3": Omni3,
    "mecanum": Mecanum,
    "pendulum": Pendulum,
    "linear_system": LinearSystem,
    "auv": AUV,
    "rigid_body": RigidBody,
    "quadrotor": Quadrotor,
    "fixed_wing": FixedWing,
    "diff_drive_dynamics": DiffDriveDynamics,
    "kinematic_single_track": KinematicSingleTrack,
    "single_track": SingleTrack,
    "skid_steer": SkidSteer,
    "single_track_pacejka": SingleTrackPacejka,
    "unicycle_dynamic": UnicycleDynamic,
    "bicycle_dynamic": BicycleDynamic,
    "robot": RobotDynamics,
}
"""Model kind -> class (aliases such as ``CarLike`` map to the same kinds)."""


def from_config(config: _cfg.ModelConfig, *, integrator: str = "euler") -> MotionModel:
    """The model of a config, whatever its kind."""
    return MODELS[config.kind](config, integrator=integrator)


def from_toml(path: str | Path) -> MotionModel:
    """The model of a model file, whatever its kind."""
    mf = _cfg.load_toml(path)
    return from_config(mf.config, integrator=mf.integrator)
