"""Type stubs of the compiled core ``motioncore._core`` (kept true by ``mypy.stubtest``)."""

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import disjoint_base

__version__: str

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
        additive: ArrayLike | None = None,
        disturbance: ArrayLike | None = None,
        n: int | None = None,
        seed: int = 0,
        first_particle: int = 0,
        out: _F | None = None,
    ) -> _F: ...

def model_kinds() -> list[str]: ...
def gaussian_factor(cov: ArrayLike, name: str = "cov") -> _F: ...
