"""The linear models (docs/models/linear.md): :class:`LinearSystem`, continuous or discrete, and
the linear three-thruster :class:`AUV`. The tools that discretize and linearize (any model)
are in :mod:`motioncore.linear`."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from motioncore import config as _cfg
from motioncore.config import AUVConfig, LinearSystemConfig
from motioncore.errors import InvalidArgumentError
from motioncore.models.base import MotionModel

__all__ = ["AUV", "LinearSystem"]

Array = NDArray[np.float64]


class LinearSystem(MotionModel):
    """A linear system (docs/models/linear.md): continuous ``xdot = A x + B u + G e`` (``G``
    defaults to the identity; ``e`` is a continuous disturbance held over each step, like ``u``), or
    discrete ``x_t = A x_{t-1} + B u_t + G e_t`` with sample period ``dt``.

    Build with ``LinearSystem(A=..., B=..., G=None)`` (continuous),
    ``LinearSystem(A=Ad, B=Bd, discrete=True, dt=0.1)``, or
    ``LinearSystem(A=A, B=B, method="zoh", dt=0.1)`` (discretized when built; ``G`` is
    discretized with ``B``). A discrete system's ``step``/``rollout`` take one sample per
    step and require ``dt`` equal to its sample period.
    """

    config_class = LinearSystemConfig

    @property
    def is_discrete(self) -> bool:
        """Whether the model is in discrete time (given so, or discretized)."""
        c = self._config
        return bool(c.discrete or c.method is not None)  # type: ignore[attr-defined]

    @property
    def dt(self) -> float | None:
        """Sample period of a discrete system (None if continuous)."""
        return self._config.dt if self.is_discrete else None  # type: ignore[attr-defined]

    def _discrete_matrices(self) -> tuple[Array, Array, Array]:
        """``(A, B, G)`` (discretized if discrete), computed once per system; each access
        returns fresh copies, so changing one changes neither the system nor the next."""
        cached = self.__dict__.get("_matrices")
        if cached is None:
            cached = self._compute_matrices()
            self.__dict__["_matrices"] = cached
        return cached[0].copy(), cached[1].copy(), cached[2].copy()

    def _compute_matrices(self) -> tuple[Array, Array, Array]:
        # The core's matrices, as the exact Jacobians of its linear map: of the right-hand
        # side when continuous, of one sample's step when discrete.
        x, u = np.zeros(self.nx), np.zeros(self.nu)
        if self.is_discrete:
            return self.jacobians(x, u, self.dt)  # type: ignore[arg-type,return-value]
        return self.deriv_jacobians(x, u)  # type: ignore[return-value]

    @property
    def A(self) -> Array:
        """``A`` (``Ad`` if discrete)."""
        return self._discrete_matrices()[0]

    @property
    def B(self) -> Array:
        """``B`` (``Bd`` if discrete)."""
        return self._discrete_matrices()[1]

    @property
    def G(self) -> Array:
        """``G`` (``Gd`` if discrete)."""
        return self._discrete_matrices()[2]

    def discretized(self, dt: float, method: str = "zoh") -> LinearSystem:
        """This continuous system discretized over ``dt`` by ``method``."""
        if self.is_discrete:
            raise InvalidArgumentError("LinearSystem.discretized: the system is already discrete")
        cfg = _cfg.replace(self._config, dt=float(dt), method=method)
        return LinearSystem(cfg, integrator=self.integrator)  # type: ignore[return-value]

    # step, rollout, jacobians, log_density and the filters of a discrete system check
    # in the core that dt is its sample period.


class AUV(MotionModel):
    """The linear three-thruster AUV (docs/models/linear.md, "The linear AUV"; Fossen 2011,
    linear damping, no added mass).

    State ``[p_n, v_n, p_e, v_e, p_d, v_d]`` (NED, m and m/s), inputs ``[T_n, T_e, T_d]``
    (N), disturbance ``[e_n, e_e, e_d]``: forces inside the dynamics. Per axis
    ``p' = v``, ``m v' = -b v + T + e``. With the default Euler integrator a step is the
    finite-difference model; :meth:`discrete` gives the exact ZOH one.
    """

    config_class = AUVConfig

    @property
    def mass(self) -> float:
        """Mass ``m`` (kg)."""
        return self._config.mass  # type: ignore[attr-defined,no-any-return]

    @property
    def drag(self) -> tuple[float, float, float]:
        """Drag ``(b_n, b_e, b_d)`` (N s/m)."""
        c = self._config
        return (c.drag_n, c.drag_e, c.drag_d)  # type: ignore[attr-defined]

    @property
    def A(self) -> Array:
        """Continuous ``A`` (6 x 6), exact from the model's Jacobian."""
        return self.deriv_jacobians(np.zeros(6), np.zeros(3))[0]

    @property
    def B(self) -> Array:
        """Continuous ``B`` (6 x 3)."""
        return self.deriv_jacobians(np.zeros(6), np.zeros(3))[1]

    def linear_system(self) -> LinearSystem:
        """The continuous :class:`LinearSystem` ``(A, B, G = B)``."""
        b = self.B
        return LinearSystem(A=self.A, B=b, G=b)  # type: ignore[return-value]

    def discrete(self, dt: float, method: str = "zoh") -> LinearSystem:
        """The discrete :class:`LinearSystem` by ``method`` over ``dt`` (default ZOH)."""
        b = self.B
        return LinearSystem(A=self.A, B=b, G=b, dt=float(dt), method=method)  # type: ignore[return-value]
