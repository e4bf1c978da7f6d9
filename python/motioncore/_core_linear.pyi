# Stubs of the issue-3 additions to motioncore._core (to be merged into _core.pyi).
# Module-level functions, and two methods added to the class Model.

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

def expm(A: ArrayLike) -> NDArray[np.float64]: ...
def discretize(
    A: ArrayLike,
    B: ArrayLike,
    dt: float,
    method: str = "zoh",
    C: ArrayLike | None = None,
    D: ArrayLike | None = None,
    prewarp: float | None = None,
) -> tuple[NDArray[np.float64], ...]: ...
def van_loan(
    A: ArrayLike, Q: ArrayLike, dt: float, G: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

class Model:
    # ... existing members of _core.Model ...
    def _linearize(
        self,
        x: ArrayLike,
        u: ArrayLike,
        dt: float,
        method: str = "zoh",
        q: ArrayLike | None = None,
    ) -> tuple[
        NDArray[np.float64],  # A
        NDArray[np.float64],  # B
        NDArray[np.float64],  # G
        NDArray[np.float64],  # f0, (nx, 1)
        NDArray[np.float64],  # Ad
        NDArray[np.float64],  # Bd
        NDArray[np.float64],  # fd, (nx, 1)
        NDArray[np.float64] | None,  # Qd
    ]: ...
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
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], Any, Any, Any]: ...
