"""Type stubs of the compiled core ``motioncore._core`` (kept true by ``mypy.stubtest``)."""

import os
from collections.abc import Sequence
from typing import Any, final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import disjoint_base

__version__: str

def set_num_threads(n: int) -> None: ...
def get_num_threads() -> int: ...
def simd_level() -> str: ...

_F = NDArray[np.float64]

@disjoint_base
class Model:
    """A motion model of the catalogue (base class of ``motioncore.models``)."""

    def __new__(
        cls, kind: str, params: dict[str, Any] | None = None, integrator: str = "euler"
    ) -> Model: ...
    @property
    def kind(self) -> str: ...
    @property
    def nx(self) -> int: ...
    @property
    def nu(self) -> int: ...
    @property
    def ne(self) -> int: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def input_names(self) -> list[str]: ...
    @property
    def disturbance_names(self) -> list[str]: ...
    @property
    def integrator(self) -> str: ...
    def step(self, x: ArrayLike, u: ArrayLike, dt: float, e: ArrayLike | None = None) -> _F: ...
    def deriv(self, x: ArrayLike, u: ArrayLike, e: ArrayLike | None = None) -> _F: ...
    def jacobians(
        self, x: ArrayLike, u: ArrayLike, dt: float, e: ArrayLike | None = None
    ) -> tuple[_F, _F, _F]: ...
    def deriv_jacobians(
        self, x: ArrayLike, u: ArrayLike, e: ArrayLike | None = None
    ) -> tuple[_F, _F, _F]: ...
    def _rollout(
        self,
        x0: ArrayLike,
        inputs: ArrayLike,
        dt: float,
        additive: Gaussian | ArrayLike | None = None,
        disturbance: Gaussian | ArrayLike | None = None,
        n: int | None = None,
        seed: int | None = None,
        first_particle: int | None = None,
        out: _F | None = None,
        additive_samples: ArrayLike | None = None,
        disturbance_samples: ArrayLike | None = None,
        dry_run: bool = False,
    ) -> _F: ...

    def _linearize(
        self,
        x: ArrayLike,
        u: ArrayLike,
        dt: float,
        method: str = "zoh",
        q: ArrayLike | None = None,
    ) -> tuple[_F, _F, _F, _F, _F, _F, _F, _F | None]: ...
    def _solve_adaptive(
        self,
        x0: ArrayLike,
        u: ArrayLike,
        t_span: tuple[float, float],
        t_eval: ArrayLike | None = None,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_steps: int = 100000,
        max_step: float | None = None,
        first_step: float | None = None,
    ) -> tuple[_F, _F, Any, Any, Any]: ...

def model_kinds() -> list[str]: ...
@final
class Gaussian:
    """A zero-mean Gaussian whose covariance is checked and factored once."""

    def __new__(cls, cov: ArrayLike, name: str = "cov") -> Gaussian: ...
    @property
    def dim(self) -> int: ...
    @property
    def cov(self) -> _F: ...
    @property
    def factor(self) -> _F: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

def model_params(kind: str) -> dict[str, float | bool | str | list[float] | None]: ...

DIFF_DRIVE_DEFAULT_TRACK: float
def model_preset(name: str) -> dict[str, float | bool | str | list[float]]: ...
def expm(A: ArrayLike) -> _F: ...
def discretize(
    A: ArrayLike,
    B: ArrayLike,
    dt: float,
    method: str = "zoh",
    C: ArrayLike | None = None,
    D: ArrayLike | None = None,
    prewarp: float | None = None,
) -> tuple[_F, ...]: ...
def van_loan(
    A: ArrayLike, Q: ArrayLike, dt: float, G: ArrayLike | None = None
) -> tuple[_F, _F]: ...

@disjoint_base
class Robot:
    def __new__(
        cls,
        source: str | os.PathLike[str] | list[dict[str, Any]],
        kind: str = "urdf",
        base: ArrayLike | None = None,
        tool: ArrayLike | None = None,
        gravity: Sequence[float] | None = None,
        floating_base: bool = False,
        allow_indefinite_inertia: bool | None = None,
    ) -> Robot: ...
    @classmethod
    def from_urdf(
        cls,
        path: str | os.PathLike[str],
        gravity: Sequence[float] | None = None,
        floating_base: bool = False,
        allow_indefinite_inertia: bool | None = None,
    ) -> Robot: ...
    @classmethod
    def from_urdf_string(
        cls,
        text: str,
        gravity: Sequence[float] | None = None,
        floating_base: bool = False,
        allow_indefinite_inertia: bool | None = None,
    ) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_types(self) -> list[str]: ...
    @property
    def idx_qs(self) -> list[int]: ...
    @property
    def idx_vs(self) -> list[int]: ...
    @property
    def nqs(self) -> list[int]: ...
    @property
    def nvs(self) -> list[int]: ...
    @property
    def body_names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]: ...
    @property
    def floating_base(self) -> bool: ...
    @property
    def base_name(self) -> str | None: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def n_joints(self) -> int: ...
    @property
    def n_frames(self) -> int: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def lower_limits(self) -> list[float]: ...
    @property
    def upper_limits(self) -> list[float]: ...
    @property
    def effort_limits(self) -> list[float]: ...
    @property
    def gravity_vector(self) -> list[float]: ...
    @gravity_vector.setter
    def gravity_vector(self, g: Sequence[float]) -> None: ...
    def rnea(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, f_ext: ArrayLike | None = None,
        out: _F | None = None,
    ) -> NDArray[np.float64]: ...
    def gravity(self, q: ArrayLike, out: _F | None = None) -> NDArray[np.float64]: ...
    def nonlinear_effects(
        self, q: ArrayLike, v: ArrayLike, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def coriolis_matrix(
        self, q: ArrayLike, v: ArrayLike, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def mass_matrix(self, q: ArrayLike, out: _F | None = None) -> NDArray[np.float64]: ...
    def forward_dynamics(
        self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, f_ext: ArrayLike | None = None,
        out: _F | None = None,
    ) -> NDArray[np.float64]: ...
    def forward_kinematics(self, q: ArrayLike, out: _F | None = None) -> NDArray[np.float64]: ...
    def kinetic_energy(
        self, q: ArrayLike, v: ArrayLike, out: _F | None = None
    ) -> float | NDArray[np.float64]: ...
    def potential_energy(
        self, q: ArrayLike, out: _F | None = None
    ) -> float | NDArray[np.float64]: ...
    def integrate(
        self, q: ArrayLike, v: ArrayLike, dt: float = 1.0, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def difference(
        self, q0: ArrayLike, q1: ArrayLike, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def center_of_mass(self, q: ArrayLike, out: _F | None = None) -> NDArray[np.float64]: ...
    def centroidal_momentum_matrix(
        self, q: ArrayLike, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def centroidal_momentum_rate(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def _centroidal_momentum(
        self, q: ArrayLike, v: ArrayLike, out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def _rnea_derivatives(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, f_ext: ArrayLike | None = None,
        out: _F | None = None,
    ) -> NDArray[np.float64]: ...
    def _aba_derivatives(
        self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, f_ext: ArrayLike | None = None,
        out: _F | None = None,
    ) -> NDArray[np.float64]: ...
    def frame_jacobian(
        self, q: ArrayLike, frame: str | int, reference: str = "local", out: _F | None = None
    ) -> NDArray[np.float64]: ...
    def frame_velocity(
        self, q: ArrayLike, v: ArrayLike, frame: str | int, reference: str = "local",
        out: _F | None = None,
    ) -> NDArray[np.float64]: ...
    def frame_acceleration(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, frame: str | int,
        reference: str = "local", classical: bool = False, out: _F | None = None,
    ) -> NDArray[np.float64]: ...

# --- probabilistic motion models and filter steps ---

@disjoint_base
class VelocityModel:
    def __new__(
        cls, alphas: Sequence[float], distribution: str = "normal",
        parameterization: str = "variance",
    ) -> VelocityModel: ...
    @property
    def alphas(self) -> list[float]: ...
    @property
    def distribution(self) -> str: ...
    @property
    def parameterization(self) -> str: ...
    def _sample(
        self, x: ArrayLike, u: ArrayLike, dt: float, n: int | None = None,
        seed: int | None = None
    ) -> _F: ...
    def log_density(
        self, x_next: ArrayLike, x: ArrayLike, u: ArrayLike, dt: float,
        control_only: bool = False,
    ) -> Any: ...

@disjoint_base
class OdometryModel:
    def __new__(
        cls, alphas: Sequence[float], distribution: str = "normal",
        parameterization: str = "variance",
    ) -> OdometryModel: ...
    @property
    def alphas(self) -> list[float]: ...
    @property
    def distribution(self) -> str: ...
    @property
    def parameterization(self) -> str: ...
    @staticmethod
    def decompose(odom_prev: ArrayLike, odom_now: ArrayLike) -> _F: ...
    def _sample(
        self, x: ArrayLike, odom_prev: ArrayLike, odom_now: ArrayLike, n: int | None = None,
        seed: int | None = None,
    ) -> _F: ...
    def log_density(
        self, x_next: ArrayLike, x: ArrayLike, odom_prev: ArrayLike, odom_now: ArrayLike,
        control_only: bool = False,
    ) -> Any: ...

def model_log_density(
    model: Model, x_next: ArrayLike, x: ArrayLike, u: ArrayLike, dt: float,
    additive: ArrayLike | None = None, disturbance: ArrayLike | None = None,
) -> Any: ...
def ekf_predict(
    model: Model, x: ArrayLike, P: ArrayLike, u: ArrayLike, dt: float, Q: ArrayLike
) -> tuple[_F, _F]: ...
def ukf_predict(
    model: Model, x: ArrayLike, P: ArrayLike, u: ArrayLike, dt: float, Q: ArrayLike,
    alpha: float = 1.0, beta: float = 2.0, kappa: float = 0.0,
) -> tuple[_F, _F]: ...
def pf_predict(
    model: Model, particles: ArrayLike, u: ArrayLike, dt: float,
    additive: Gaussian | ArrayLike | None = None,
    disturbance: Gaussian | ArrayLike | None = None,
    seed: int | None = None,
) -> _F: ...
def pf_update(log_weights: _F, log_likelihood: ArrayLike) -> float: ...
def pf_ess(log_weights: ArrayLike) -> float: ...
def pf_resample(
    log_weights: ArrayLike, method: str = "systematic", seed: int | None = None,
    n: int | None = None,
) -> NDArray[np.int64]: ...
def stream_seed(seed: int, stream: int) -> int: ...

# --- nonholonomic toolkit ---
def _nh_matrix(kind: str, wheelbase: float, drive: str, which: str, q: ArrayLike) -> _F: ...
def _nh_qdot(kind: str, wheelbase: float, drive: str, q: ArrayLike, u: ArrayLike) -> _F: ...
def _nh_null_space(
    a: ArrayLike, tol: float | None = None
) -> tuple[_F, int, float, list[float]]: ...
def _nh_null_space_batch(
    a: ArrayLike, tol: float | None = None
) -> tuple[_F, int, _F, _F]: ...
def _nh_is_holonomic(
    fields: Any, q: Sequence[float], m: int, rtol: float | None = None
) -> tuple[bool, int, int, int, list[float]]: ...
def _nh_chained(
    kind: str, wheelbase: float, op: str, a: ArrayLike, b: ArrayLike | None = None
) -> _F: ...
def _nh_reduced_batch(
    kind: str, params: Sequence[float], op: str, q: ArrayLike, y: ArrayLike,
    a: ArrayLike | None = None,
) -> _F: ...
def _nh_reduced(
    kind: str,
    params: Sequence[float],
    op: str,
    x: Sequence[float],
    y: Sequence[float],
    a: Sequence[float] | None = None,
) -> Any: ...
