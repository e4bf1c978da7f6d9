"""Typed model configurations: validated dataclasses, loaded from and saved to TOML.

A model file is a TOML table::

    model = "diff_drive"          # the model kind (see ``motioncore models``)
    integrator = "rk4"            # optional: euler (default), semi_implicit_euler, heun, rk4
    source = "..."                # optional: where the numbers come from

    [params]                      # the fields of the model's config dataclass
    wheel_radius = 0.033
    track = 0.160

Unknown keys are errors, never silently ignored.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import sys
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, ClassVar

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser as the package tomli (a dependency there only)
    import tomli as tomllib

import numpy as np

from motioncore import _core
from motioncore.errors import (
    ArgumentTypeError,
    InvalidArgumentError,
    MotioncoreError,
    ShapeError,
)

PRESET_DIR = Path(__file__).parent / "presets"

#: The core's parameter schema: ``{kind: {name: default or None}}``, read from the Rust
#: parameter structs (the one place of the defaults and the validity rules).
SCHEMA: dict[str, dict[str, Any]] = {k: _core.model_params(k) for k in _core.model_kinds()}


def _default(kind: str, name: str) -> Any:
    """The core's default of a parameter (lists as tuples, for frozen dataclasses)."""
    v = SCHEMA[kind][name]
    if isinstance(v, list):
        return tuple(v)
    return v


def _core_check(cfg: Any) -> None:
    """Check a config by building the core model from it: the core's rules, reported with
    the config's field (``"{Config}.{field}: expected ..., got ..."``)."""
    try:
        _core.Model(cfg.kind, cfg.params())
    except MotioncoreError as e:
        cls, msg = type(cfg).__name__, str(e)
        head, sep, rest = msg.partition(": ")
        names = {f.name for f in fields(cfg)}
        if sep and head == cfg.kind:
            text = f"{cls}: {rest}"
        elif sep and head in names:
            text = f"{cls}.{msg}"
        else:
            text = f"{cls}: {msg}"
        err = type(e)(text)
        if hasattr(e, "row"):
            err.row = e.row  # type: ignore[attr-defined]
        raise err from None


def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _check_type(owner: str, name: str, v: Any, annotation: str) -> None:
    """A field value of the annotated type: numbers are not booleans or strings, flags
    are booleans, names are strings (no silent coercion)."""
    base = {a.strip() for a in annotation.split("|")} - {"None"}
    if base == {"float"} and not _is_number(v):
        raise ArgumentTypeError(f"{owner}.{name}: expected a number, got {type(v).__name__} {v!r}")
    if base == {"bool"} and not isinstance(v, (bool, np.bool_)):
        raise ArgumentTypeError(f"{owner}.{name}: expected a bool, got {type(v).__name__} {v!r}")
    if base == {"str"} and not isinstance(v, str):
        raise ArgumentTypeError(f"{owner}.{name}: expected a string, got {type(v).__name__} {v!r}")
    if base and all(b.startswith("tuple") for b in base) and isinstance(v, (tuple, list)):
        flat: Any = v
        while isinstance(flat, (tuple, list)) and flat and isinstance(flat[0], (tuple, list)):
            flat = [x for r in flat for x in (r if isinstance(r, (tuple, list)) else [r])]
        if any(not _is_number(x) for x in flat):
            raise ArgumentTypeError(f"{owner}.{name}: expected a sequence of numbers, got {v!r}")


@dataclass(frozen=True)
class ModelConfig:
    """Base of the model configs. ``kind`` names the model in the core."""

    kind: ClassVar[str] = ""

    def __post_init__(self) -> None:
        _core_check(self)

    def params(self) -> dict[str, Any]:
        """The parameters as passed to the core (``None`` fields left out)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None:
                continue
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def toml_params(self) -> dict[str, Any]:
        """The parameters as written to a model file (default: :meth:`params`)."""
        return self.params()

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ModelConfig:
        """Build from a dict of fields; unknown keys raise ``ValueError``."""
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise InvalidArgumentError(
                f"{cls.__name__}: unknown parameter(s) {sorted(unknown)}; "
                f"expected some of {sorted(known)}"
            )
        # None means "not given": the documented default is used and reported.
        kw = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items() if v is not None}
        types = {f.name: str(f.type) for f in fields(cls)}
        for k, v in kw.items():
            _check_type(cls.__name__, k, v, types[k])
        return cls(**kw)


@dataclass(frozen=True)
class UnicycleConfig(ModelConfig):
    """The unicycle has no parameters."""

    kind: ClassVar[str] = "unicycle"


@dataclass(frozen=True)
class DiffDriveConfig(ModelConfig):
    """Differential drive: wheel radius ``r`` and either ``half_track`` ``l`` or ``track``
    ``d = 2 l`` (the same model, docs/theory/errata.md, "Two smaller points"). Defaults:
    TurtleBot3 Burger (r = 0.033 m, d = 0.160 m)."""

    kind: ClassVar[str] = "diff_drive"
    wheel_radius: float = 0.033
    half_track: float | None = None
    track: float | None = None

    def __post_init__(self) -> None:
        _core_check(self)
        if self.half_track is None and self.track is None:
            # the core's track when neither is given
            object.__setattr__(self, "track", _core.DIFF_DRIVE_DEFAULT_TRACK)

    @property
    def effective_half_track(self) -> float:
        """Half-track ``l`` whichever way it was given."""
        if self.half_track is not None:
            return self.half_track
        assert self.track is not None
        return 0.5 * self.track


@dataclass(frozen=True)
class BicycleConfig(ModelConfig):
    """Kinematic bicycle on the rear axle: wheelbase ``L`` (m)."""

    kind: ClassVar[str] = "bicycle"
    wheelbase: float = 2.5


@dataclass(frozen=True)
class BicycleSteeredConfig(ModelConfig):
    """Bicycle with steering state: wheelbase ``l`` (m) and ``drive`` "front" or "rear"."""

    kind: ClassVar[str] = "bicycle_steered"
    wheelbase: float = 2.5
    drive: str = "rear"


@dataclass(frozen=True)
class Omni3Config(ModelConfig):
    """Three omni wheels at ``wheel_angles`` (rad from body x) on a circle of
    ``base_radius`` (m), wheel radius ``wheel_radius`` (m)."""

    kind: ClassVar[str] = "omni3"
    wheel_radius: float = 0.05
    base_radius: float = 0.2
    wheel_angles: tuple[float, float, float] = _default("omni3", "wheel_angles")

    def __post_init__(self) -> None:
        _floats(self, "wheel_angles")
        _core_check(self)


@dataclass(frozen=True)
class MecanumConfig(ModelConfig):
    """Four mecanum wheels: radius, half wheelbase ``a`` and half track ``b`` (m)."""

    kind: ClassVar[str] = "mecanum"
    wheel_radius: float = 0.05
    half_wheelbase: float = 0.2
    half_track: float = 0.2


@dataclass(frozen=True)
class PendulumConfig(ModelConfig):
    """Pendulum ``m l^2 thdd + m g l sin th = T + e`` (docs/models/planar.md), optional damping."""

    kind: ClassVar[str] = "pendulum"
    mass: float = 1.0
    length: float = 1.0
    gravity: float = 9.81
    damping: float = 0.0


def _matrix(obj: Any) -> Any:
    """A matrix field as a tuple of tuples of floats (a frozen, hashable value); anything
    that is not a 2-D array of numbers is left as it is, for the core to refuse by name."""
    import numpy as np

    try:
        a = np.asarray(obj, dtype=np.float64)
    except (TypeError, ValueError):
        return obj
    if a.ndim != 2:
        return obj
    return tuple(tuple(float(v) for v in row) for row in a)


@dataclass(frozen=True)
class LinearSystemConfig(ModelConfig):
    """A linear system (docs/theory/motion-models.md, "Linear and nonlinear"): continuous
    ``xdot = A x + B u + G e``, or discrete ``x_t = A x_{t-1} + B u_t + G e_t``.

    ``G`` defaults to the identity; with neither ``A`` nor ``B``, the one-state integrator
    ``xdot = u``. ``discrete = True``: ``A, B, G`` are discrete with sample period ``dt``.
    ``method`` (``"zoh"``, ``"euler"``, ...): the continuous ``(A, B, G)`` is discretized
    over ``dt`` when the model is built. The rules are the core's
    (``LinearSystemParams``).
    """

    kind: ClassVar[str] = "linear_system"
    A: tuple[tuple[float, ...], ...] | None = _default("linear_system", "A")
    B: tuple[tuple[float, ...], ...] | None = _default("linear_system", "B")
    G: tuple[tuple[float, ...], ...] | None = _default("linear_system", "G")
    dt: float | None = _default("linear_system", "dt")
    discrete: bool = _default("linear_system", "discrete")
    method: str | None = _default("linear_system", "method")

    def __post_init__(self) -> None:
        for name in ("A", "B", "G"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _matrix(v))
        super().__post_init__()

    def params(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None or (f.name == "discrete" and v is False):
                continue
            out[f.name] = [list(r) for r in v] if f.name in ("A", "B", "G") else v
        return out


@dataclass(frozen=True)
class AUVConfig(ModelConfig):
    """The linear three-thruster AUV (docs/models/linear.md, "The linear AUV"; Fossen 2011,
    linear damping, no added mass): mass ``m`` (kg) and linear drag per axis ``drag_n,
    drag_e, drag_d`` (N s/m). Defaults: the course example values ``m = 2``, ``b = 1``."""

    kind: ClassVar[str] = "auv"
    mass: float = 2.0
    drag_n: float = 1.0
    drag_e: float = 1.0
    drag_d: float = 1.0


# --- 6-DOF vehicles (rigid body, quadrotor, fixed wing) ---


def _inertia(v: Any, name: str) -> tuple[tuple[float, float, float], ...]:
    """A 3x3 inertia (nested or flat 9) as nested tuples of floats (conversion only: the
    core checks the values)."""
    import numpy as np

    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name}: expected a 3x3 matrix of numbers, got {v!r}") from None
    if a.shape == (9,):
        a = a.reshape(3, 3)
    if a.shape != (3, 3):
        raise ShapeError(f"{name}: expected a 3x3 matrix, got shape {a.shape}")
    return tuple(tuple(float(x) for x in row) for row in a)  # type: ignore[return-value, misc]


def _floats(obj: Any, name: str) -> None:
    """A sequence field as a tuple of floats (conversion only: the core checks it)."""
    v = getattr(obj, name)
    if v is None:
        return
    try:
        t = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise ArgumentTypeError(
            f"{type(obj).__name__}.{name}: expected a sequence of numbers, got {v!r}") from None
    object.__setattr__(obj, name, t)


def _flat_params(cfg: ModelConfig) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in fields(cfg):
        v = getattr(cfg, f.name)
        if v is None:
            continue
        if f.name == "inertia":
            v = [x for row in v for x in row]
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


@dataclass(frozen=True)
class RigidBodyConfig(ModelConfig):
    """6-DOF rigid body: ``mass`` (kg), 3x3 ``inertia`` (kg m^2, body FRD, symmetric
    positive definite, products allowed), ``form`` ("inertial", "mixed", "body"),
    ``attitude`` ("quaternion", "euler") and ``gravity`` (m/s^2 along NED down, default
    0: the input wrench is the total external one)."""

    kind: ClassVar[str] = "rigid_body"
    mass: float = 1.0
    inertia: Any = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    form: str = "mixed"
    attitude: str = "quaternion"
    gravity: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", _inertia(self.inertia, "RigidBodyConfig.inertia"))
        _core_check(self)

    def params(self) -> dict[str, Any]:
        return _flat_params(self)


@dataclass(frozen=True)
class QuadrotorConfig(ModelConfig):
    """Quadrotor (see :class:`motioncore.models.Quadrotor`). Defaults: the Crazyflie 2.0
    parameters of RotorPy (``crazyflie`` preset) without drag."""

    kind: ClassVar[str] = "quadrotor"
    mass: float = _default("quadrotor", "mass")
    inertia: Any = _default("quadrotor", "inertia")
    arm_length: float = _default("quadrotor", "arm_length")
    layout: str = "x"
    arm_angles: tuple[float, float, float, float] | None = None
    spin: tuple[float, float, float, float] = (-1.0, 1.0, -1.0, 1.0)
    k_f: float = _default("quadrotor", "k_f")
    k_m: float = _default("quadrotor", "k_m")
    rotor_drag: float = 0.0
    body_drag: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inputs: str = "thrusts"
    motor_lag: float = 0.0
    rotor_speed_min: float = 0.0
    rotor_speed_max: float | None = None
    gravity: float = _default("quadrotor", "gravity")

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", _inertia(self.inertia, "QuadrotorConfig.inertia"))
        for n in ("arm_angles", "spin", "body_drag"):
            _floats(self, n)
        _core_check(self)

    def params(self) -> dict[str, Any]:
        return _flat_params(self)


#: Aerosonde parameters (Beard and McLain 2012, appendix E; their supplement's
#: ``aerosonde_parameters``), the defaults of :class:`FixedWingConfig`: the ``aerosonde``
#: preset, as the core reads it.
AEROSONDE: dict[str, float] = dict(SCHEMA["fixed_wing"])


@dataclass(frozen=True)
class FixedWingConfig(ModelConfig):
    """Fixed-wing aircraft: mass (kg), ``J_x, J_y, J_z, J_xz`` (kg m^2), air density
    ``rho``, wing area ``S``, span ``b``, chord ``c``, propeller ``S_prop, C_prop,
    k_motor, k_T_p, k_Omega`` and the stability and control derivatives ``C_L_*``,
    ``C_D_*``, ``C_m_*``, ``C_Y_*``, ``C_ell_*``, ``C_n_*`` (per rad) of Beard and McLain
    (2012) ch. 4. Defaults: the Aerosonde (:data:`AEROSONDE`)."""

    kind: ClassVar[str] = "fixed_wing"
    mass: float = AEROSONDE["mass"]
    J_x: float = AEROSONDE["J_x"]
    J_y: float = AEROSONDE["J_y"]
    J_z: float = AEROSONDE["J_z"]
    J_xz: float = AEROSONDE["J_xz"]
    rho: float = AEROSONDE["rho"]
    S: float = AEROSONDE["S"]
    b: float = AEROSONDE["b"]
    c: float = AEROSONDE["c"]
    S_prop: float = AEROSONDE["S_prop"]
    C_prop: float = AEROSONDE["C_prop"]
    k_motor: float = AEROSONDE["k_motor"]
    k_T_p: float = AEROSONDE["k_T_p"]
    k_Omega: float = AEROSONDE["k_Omega"]
    C_L_0: float = AEROSONDE["C_L_0"]
    C_L_alpha: float = AEROSONDE["C_L_alpha"]
    C_L_q: float = AEROSONDE["C_L_q"]
    C_L_delta_e: float = AEROSONDE["C_L_delta_e"]
    C_D_0: float = AEROSONDE["C_D_0"]
    C_D_alpha: float = AEROSONDE["C_D_alpha"]
    C_D_q: float = AEROSONDE["C_D_q"]
    C_D_delta_e: float = AEROSONDE["C_D_delta_e"]
    C_m_0: float = AEROSONDE["C_m_0"]
    C_m_alpha: float = AEROSONDE["C_m_alpha"]
    C_m_q: float = AEROSONDE["C_m_q"]
    C_m_delta_e: float = AEROSONDE["C_m_delta_e"]
    C_Y_0: float = AEROSONDE["C_Y_0"]
    C_Y_beta: float = AEROSONDE["C_Y_beta"]
    C_Y_p: float = AEROSONDE["C_Y_p"]
    C_Y_r: float = AEROSONDE["C_Y_r"]
    C_Y_delta_a: float = AEROSONDE["C_Y_delta_a"]
    C_Y_delta_r: float = AEROSONDE["C_Y_delta_r"]
    C_ell_0: float = AEROSONDE["C_ell_0"]
    C_ell_beta: float = AEROSONDE["C_ell_beta"]
    C_ell_p: float = AEROSONDE["C_ell_p"]
    C_ell_r: float = AEROSONDE["C_ell_r"]
    C_ell_delta_a: float = AEROSONDE["C_ell_delta_a"]
    C_ell_delta_r: float = AEROSONDE["C_ell_delta_r"]
    C_n_0: float = AEROSONDE["C_n_0"]
    C_n_beta: float = AEROSONDE["C_n_beta"]
    C_n_p: float = AEROSONDE["C_n_p"]
    C_n_r: float = AEROSONDE["C_n_r"]
    C_n_delta_a: float = AEROSONDE["C_n_delta_a"]
    C_n_delta_r: float = AEROSONDE["C_n_delta_r"]
    gravity: float = AEROSONDE["gravity"]

# --- ground vehicles (docs/models/ground.md) ------------------------------------------


@dataclass(frozen=True)
class DiffDriveDynamicsConfig(ModelConfig):
    """Differential drive with wheel forces (docs/models/ground.md): mass (kg), yaw inertia
    about the centre of mass (kg m^2), track (m), centre-of-mass offset ahead of the axle (m),
    linear rolling resistance per wheel (N s/m), and an optional wheel radius (m) that makes the
    inputs wheel torques."""

    kind: ClassVar[str] = "diff_drive_dynamics"
    mass: float = 1.0
    yaw_inertia: float = 0.01
    track: float = 0.16
    com_offset: float = 0.0
    rolling_resistance: float = 0.0
    wheel_radius: float | None = None


@dataclass(frozen=True)
class KinematicSingleTrackConfig(ModelConfig):
    """CommonRoad's kinematic single-track model: wheelbase (m) and CommonRoad's steering
    and longitudinal limits (rad, rad/s, m/s, m/s^2); ``strict`` rejects states and inputs
    beyond the limits instead of clipping. Defaults: CommonRoad vehicle 1 (Ford Escort)."""

    kind: ClassVar[str] = "kinematic_single_track"
    wheelbase: float = _default("kinematic_single_track", "wheelbase")
    steering_min: float = _default("kinematic_single_track", "steering_min")
    steering_max: float = _default("kinematic_single_track", "steering_max")
    steering_rate_min: float = _default("kinematic_single_track", "steering_rate_min")
    steering_rate_max: float = _default("kinematic_single_track", "steering_rate_max")
    speed_min: float = _default("kinematic_single_track", "speed_min")
    speed_max: float = _default("kinematic_single_track", "speed_max")
    speed_switch: float = _default("kinematic_single_track", "speed_switch")
    acceleration_max: float = _default("kinematic_single_track", "acceleration_max")
    strict: bool = False


@dataclass(frozen=True)
class SingleTrackConfig(ModelConfig):
    """CommonRoad's single-track model with linear tires: mass (kg), yaw inertia (kg m^2),
    centre of mass to front/rear axle ``lf``/``lr`` (m), centre-of-mass height (m),
    friction ``mu``, normalized cornering stiffness front/rear (1/rad), CommonRoad's limits,
    optional air drag ``k_air = rho c_d A / 2`` (kg/m) and rolling resistance ``c_rr``.
    Defaults: CommonRoad vehicle 1 (Ford Escort)."""

    kind: ClassVar[str] = "single_track"
    mass: float = _default("single_track", "mass")
    yaw_inertia: float = _default("single_track", "yaw_inertia")
    lf: float = _default("single_track", "lf")
    lr: float = _default("single_track", "lr")
    h_cg: float = _default("single_track", "h_cg")
    friction: float = _default("single_track", "friction")
    cornering_stiffness_front: float = _default("single_track", "cornering_stiffness_front")
    cornering_stiffness_rear: float = _default("single_track", "cornering_stiffness_rear")
    steering_min: float = _default("single_track", "steering_min")
    steering_max: float = _default("single_track", "steering_max")
    steering_rate_min: float = _default("single_track", "steering_rate_min")
    steering_rate_max: float = _default("single_track", "steering_rate_max")
    speed_min: float = _default("single_track", "speed_min")
    speed_max: float = _default("single_track", "speed_max")
    speed_switch: float = _default("single_track", "speed_switch")
    acceleration_max: float = _default("single_track", "acceleration_max")
    air_drag: float = 0.0
    rolling_resistance: float = 0.0
    strict: bool = False

    def kinematic(self) -> KinematicSingleTrackConfig:
        """The kinematic single-track config of the same car (wheelbase ``lf + lr``)."""
        keep = {f.name for f in fields(KinematicSingleTrackConfig)}
        d = {k: v for k, v in self.params().items() if k in keep}
        return KinematicSingleTrackConfig(wheelbase=self.lf + self.lr, **d)


@dataclass(frozen=True)
class SkidSteerConfig(ModelConfig):
    """Skid-steer / tracked vehicle, ICR kinematics: wheel (sprocket) radius and track
    width (m), ICR expansion factor ``chi >= 1``, longitudinal ICR position (m), and
    longitudinal slip ratios of the right and left tracks in ``[0, 1)``."""

    kind: ClassVar[str] = "skid_steer"
    wheel_radius: float = 0.1
    track: float = 0.5
    icr_expansion: float = 1.0
    icr_x: float = 0.0
    slip_right: float = 0.0
    slip_left: float = 0.0


@dataclass(frozen=True)
class SingleTrackPacejkaConfig(ModelConfig):
    """CommonRoad's single-track drift model: Pacejka magic-formula tires (CommonRoad's
    tire parameter set) and wheel-speed states. Car data as :class:`SingleTrackConfig`
    plus wheel radius (m), wheel spin inertia (kg m^2) and the front shares of the brake
    and engine torques. Defaults: CommonRoad vehicle 1 (Ford Escort)."""

    kind: ClassVar[str] = "single_track_pacejka"
    mass: float = _default("single_track_pacejka", "mass")
    yaw_inertia: float = _default("single_track_pacejka", "yaw_inertia")
    lf: float = _default("single_track_pacejka", "lf")
    lr: float = _default("single_track_pacejka", "lr")
    h_cg: float = _default("single_track_pacejka", "h_cg")
    wheel_radius: float = _default("single_track_pacejka", "wheel_radius")
    wheel_inertia: float = _default("single_track_pacejka", "wheel_inertia")
    brake_split_front: float = _default("single_track_pacejka", "brake_split_front")
    engine_split_front: float = _default("single_track_pacejka", "engine_split_front")
    steering_min: float = _default("single_track_pacejka", "steering_min")
    steering_max: float = _default("single_track_pacejka", "steering_max")
    steering_rate_min: float = _default("single_track_pacejka", "steering_rate_min")
    steering_rate_max: float = _default("single_track_pacejka", "steering_rate_max")
    speed_min: float = _default("single_track_pacejka", "speed_min")
    speed_max: float = _default("single_track_pacejka", "speed_max")
    speed_switch: float = _default("single_track_pacejka", "speed_switch")
    acceleration_max: float = _default("single_track_pacejka", "acceleration_max")
    strict: bool = False


_GROUND_CONFIGS = (DiffDriveDynamicsConfig, KinematicSingleTrackConfig, SingleTrackConfig,
                   SkidSteerConfig, SingleTrackPacejkaConfig)
# --- end ground vehicles -------------------------------------------------------------


# --- nonholonomic reduced dynamics (docs/models/nonholonomic.md) ------------------------
@dataclass(frozen=True)
class UnicycleDynamicConfig(ModelConfig):
    """The unicycle with mass and yaw inertia as a reduced model (Siciliano et al. 2009, §11.4):
    state ``[x, y, th, v, w]``, inputs ``[force, torque]``; ``M = diag(m, I)``."""

    kind: ClassVar[str] = "unicycle_dynamic"
    mass: float = 1.0
    inertia: float = 0.1


@dataclass(frozen=True)
class BicycleDynamicConfig(ModelConfig):
    """The rear-wheel-drive bicycle with mass, yaw and steering inertia as a reduced model:
    state ``[x, y, th, phi, v, w]``, inputs ``[force, steer_torque]``."""

    kind: ClassVar[str] = "bicycle_dynamic"
    wheelbase: float = 1.0
    mass: float = 1.0
    inertia: float = 0.1
    steer_inertia: float = 0.01


_NONHOLONOMIC_CONFIGS = (UnicycleDynamicConfig, BicycleDynamicConfig)
# --- end nonholonomic --------------------------------------------------------------------


_ROBOT_SOURCES = ("urdf", "urdf_string", "dh", "mdh")


@dataclass(frozen=True)
class RobotDynamicsConfig(ModelConfig):
    """A robot as a motion model (:class:`motioncore.models.RobotDynamics`): ``robot`` (a
    :class:`motioncore.Robot`), joint viscous ``damping`` and rotor inertia ``armature``
    (added to the mass matrix's diagonal; one value >= 0 per velocity each, none by default),
    ``controller`` (``"torque"``: the inputs are the joint torques;
    ``"pd_gravity"``: PD with gravity compensation, inputs ``[q_ref, v_ref]``;
    ``"computed_torque"``: inputs ``[q_ref, v_ref, a_ref]``) and its gains ``kp``, ``kd``
    (one per velocity). The lengths and ranges are checked by the core.

    In a model file the robot is given by one of ``urdf`` (a path, relative to the working
    folder), ``urdf_string``, ``dh`` or ``mdh`` (tables of DH rows, keys as
    :class:`motioncore.DHRow`), with optional ``floating_base`` (URDF only), ``base``,
    ``tool`` (4x4, DH only) and ``gravity``.
    """

    kind: ClassVar[str] = "robot"
    robot: Any = None
    damping: tuple[float, ...] | None = None
    armature: tuple[float, ...] | None = None
    controller: str = "torque"
    kp: tuple[float, ...] | None = None
    kd: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        from motioncore.dynamics import Robot

        if not isinstance(self.robot, Robot):
            raise ArgumentTypeError(f"RobotDynamicsConfig.robot: expected a motioncore.Robot, got "
                            f"{type(self.robot).__name__}")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ModelConfig:
        """Build from a dict of fields, the robot either as ``robot`` or as its source
        (see the class docstring)."""
        d = dict(d)
        given = [k for k in _ROBOT_SOURCES if k in d]
        spec = {k: d.pop(k) for k in ("floating_base", "allow_indefinite_inertia", "base",
                                      "tool", "gravity") if k in d}
        if given:
            if "robot" in d or len(given) > 1:
                got = sorted(given + ["robot"] * ("robot" in d))
                raise InvalidArgumentError(
                    "RobotDynamicsConfig: give the robot once: robot or one of "
                                 f"{list(_ROBOT_SOURCES)}, got {got}")
            from motioncore.dynamics import Robot

            k = given[0]
            src, g = d.pop(k), spec.get("gravity")
            if k in ("dh", "mdh"):
                build = Robot.from_dh if k == "dh" else Robot.from_mdh
                d["robot"] = build(src, base=spec.get("base"), tool=spec.get("tool"), gravity=g)
            else:
                d["robot"] = Robot(src, kind=k, gravity=g,
                                   floating_base=bool(spec.get("floating_base", False)),
                                   allow_indefinite_inertia=spec.get("allow_indefinite_inertia"))
        elif spec:
            raise InvalidArgumentError(
                f"RobotDynamicsConfig: {sorted(spec)} need a robot source, one of "
                             f"{list(_ROBOT_SOURCES)}")
        return super().from_dict(d)

    def toml_params(self) -> dict[str, Any]:
        """The robot as its source (``urdf_string`` or ``dh`` / ``mdh`` rows)."""
        out = self.params()
        robot = out.pop("robot")
        source, kind, base, tool, floating, allow = robot._spec
        out[kind] = source
        if floating:
            out["floating_base"] = True
        if allow is not None:
            out["allow_indefinite_inertia"] = allow
        for k, v in (("base", base), ("tool", tool)):
            if v is not None:
                out[k] = [list(map(float, r)) for r in v]
        out["gravity"] = [float(g) for g in robot.gravity_vector]
        return out


CONFIGS: dict[str, type[ModelConfig]] = {
    c.kind: c
    for c in (
        UnicycleConfig,
        DiffDriveConfig,
        BicycleConfig,
        BicycleSteeredConfig,
        Omni3Config,
        MecanumConfig,
        PendulumConfig,
        LinearSystemConfig,
        AUVConfig,
        RigidBodyConfig,
        QuadrotorConfig,
        FixedWingConfig,
        *_GROUND_CONFIGS,
        *_NONHOLONOMIC_CONFIGS,
        RobotDynamicsConfig,
    )
}


@dataclass(frozen=True)
class ModelFile:
    """A model file: the config, the integrator and where the numbers come from."""

    config: ModelConfig
    integrator: str = "euler"
    source: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


_TOP_KEYS = {"model", "integrator", "source", "params"}


def parse_model_table(d: dict[str, Any], where: str = "config", extra_keys=()) -> ModelFile:
    """Parse a model table (as from TOML). ``extra_keys`` are other allowed top keys."""
    unknown = set(d) - _TOP_KEYS - set(extra_keys)
    if unknown:
        raise InvalidArgumentError(
            f"{where}: unknown key(s) {sorted(unknown)}; expected some of "
            f"{sorted(_TOP_KEYS | set(extra_keys))}"
        )
    kind = d.get("model")
    if kind not in CONFIGS:
        raise InvalidArgumentError(
            f"{where}: model: expected one of {sorted(CONFIGS)}, got {kind!r}")
    params = d.get("params", {})
    if not isinstance(params, dict):
        raise InvalidArgumentError(f"{where}: params must be a table")
    cfg = CONFIGS[kind].from_dict(params)
    integrator = d.get("integrator", "euler")
    if not isinstance(integrator, str):
        raise ArgumentTypeError(f"{where}: integrator: expected a string, got {integrator!r}")
    if "source" in d and not isinstance(d["source"], str):
        raise ArgumentTypeError(f"{where}: source: expected a string, got {d['source']!r}")
    extra = {k: d[k] for k in extra_keys if k in d}
    return ModelFile(cfg, integrator, str(d.get("source", "")), extra)


MAX_FILE_BYTES = 1 << 20
"""Largest model or simulation file read (1 MiB): a longer one is refused, unread."""


def read_toml(path: str | Path) -> dict[str, Any]:
    """The table of a TOML file, read safely: only a regular file (not a directory, a FIFO
    or a device such as ``/dev/zero``) of at most :data:`MAX_FILE_BYTES` bytes."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise FileNotFoundError(f"{p}: no such file") from None
    except OSError as e:
        raise InvalidArgumentError(
            f"{p}: expected a readable regular file, got an error: {e}") from None
    import stat

    if not stat.S_ISREG(st.st_mode):
        what = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise InvalidArgumentError(f"{p}: expected a regular TOML file, got {what}")
    if st.st_size > MAX_FILE_BYTES:
        raise InvalidArgumentError(
            f"{p}: expected a file of at most {MAX_FILE_BYTES} bytes, got {st.st_size} bytes")
    with p.open("rb") as f:
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise InvalidArgumentError(
            f"{p}: expected a file of at most {MAX_FILE_BYTES} bytes, got more")
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise InvalidArgumentError(
            f"{p}: expected UTF-8 text, got undecodable bytes ({e})") from None
    except (tomllib.TOMLDecodeError, RecursionError) as e:
        raise InvalidArgumentError(f"{p}: malformed TOML: {e}") from None


def load_toml(path: str | Path, extra_keys=()) -> ModelFile:
    """Load a model file (read by :func:`read_toml`)."""
    return parse_model_table(read_toml(path), str(Path(path)), extra_keys)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            raise InvalidArgumentError(f"cannot write non-finite value {v} to TOML")
        return repr(v)
    if isinstance(v, str):  # a TOML basic string: JSON's escapes are TOML's
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()
                               if x is not None) + "}"
    raise ArgumentTypeError(f"cannot write {type(v).__name__} to TOML")


def dump_toml(mf: ModelFile) -> str:
    """The TOML text of a model file (the inverse of ``load_toml``)."""
    lines = [f"model = {_toml_value(mf.config.kind)}", f"integrator = {_toml_value(mf.integrator)}"]
    if mf.source:
        lines.append(f"source = {_toml_value(mf.source)}")
    lines.append("")
    lines.append("[params]")
    for k, v in mf.config.toml_params().items():
        lines.append(f"{k} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


def save_toml(mf: ModelFile, path: str | Path) -> None:
    """Write a model file."""
    Path(path).write_text(dump_toml(mf))


def presets(kind: str | None = None) -> dict[str, Path]:
    """The shipped preset files (name -> path), optionally only of one model kind."""
    out = {}
    for p in sorted(PRESET_DIR.glob("*.toml")):
        if kind is None or load_toml(p).config.kind == kind:
            out[p.stem] = p
    return out


def replace(cfg: ModelConfig, **changes: Any) -> ModelConfig:
    """A copy of ``cfg`` with some fields changed (validated again)."""
    return dataclasses.replace(cfg, **changes)
