"""Noise models for rollouts.

- ``Additive(cov)``: additive Gaussian state noise, ``x_t = F(x_{t-1}, u_t) + eps``,
  ``eps ~ N(0, cov)``, ``cov`` of shape ``(nx, nx)`` (note 000, "additive Gaussian
  disturbances").
- ``Disturbance(cov)``: Gaussian noise on the model's own disturbance ``e``,
  ``x_t = F(x_{t-1}, u_t, e_t)``, ``e_t ~ N(0, cov)``, ``cov`` of shape ``(ne, ne)`` — for
  the unicycle the notes' speed/heading noise ``R = diag(R_v, R_theta)``.

Both accept full covariances (symmetric positive semi-definite; checked, with a clear
``ValueError`` otherwise). Give several to ``rollout`` as a list to combine them. Sampling
happens in Rust, seeded per particle, so results do not depend on the thread count.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import _core


def _cov(cov: ArrayLike, name: str) -> NDArray[np.float64]:
    c = np.array(cov, dtype=np.float64)
    if c.ndim == 1:
        raise ValueError(
            f"{name}: expected a square covariance matrix, got shape {c.shape}; "
            f"use {name.split('(')[0]}.diag(variances) for a diagonal one"
        )
    _core.gaussian_factor(c, name)  # validates: square, finite, symmetric, PSD
    c.setflags(write=False)
    return c


@dataclass(frozen=True, eq=False)
class Additive:
    """Additive Gaussian state noise ``N(0, cov)``, ``cov`` of shape ``(nx, nx)``."""

    cov: NDArray[np.float64]

    def __init__(self, cov: ArrayLike) -> None:
        object.__setattr__(self, "cov", _cov(cov, "Additive(cov)"))

    @classmethod
    def diag(cls, variances: ArrayLike) -> Additive:
        """From the diagonal of variances."""
        return cls(np.diag(np.asarray(variances, dtype=np.float64)))

    @property
    def dim(self) -> int:
        """Dimension of the noise."""
        return int(self.cov.shape[0])

    def __repr__(self) -> str:
        return f"Additive(cov={self.cov.tolist()})"


@dataclass(frozen=True, eq=False)
class Disturbance:
    """Gaussian noise ``N(0, cov)`` on the model's disturbance ``e`` (``(ne, ne)``)."""

    cov: NDArray[np.float64]

    def __init__(self, cov: ArrayLike) -> None:
        object.__setattr__(self, "cov", _cov(cov, "Disturbance(cov)"))

    @classmethod
    def diag(cls, variances: ArrayLike) -> Disturbance:
        """From the diagonal of variances."""
        return cls(np.diag(np.asarray(variances, dtype=np.float64)))

    @property
    def dim(self) -> int:
        """Dimension of the noise."""
        return int(self.cov.shape[0])

    def __repr__(self) -> str:
        return f"Disturbance(cov={self.cov.tolist()})"


Noise = Additive | Disturbance | Sequence[Additive | Disturbance] | None


def split(noise: Noise) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
    """The additive and disturbance covariances of a noise argument (each may be None)."""
    if noise is None:
        return None, None
    items = [noise] if isinstance(noise, (Additive, Disturbance)) else list(noise)
    add = dist = None
    for it in items:
        if isinstance(it, Additive):
            if add is not None:
                raise ValueError("noise: more than one Additive given")
            add = it.cov
        elif isinstance(it, Disturbance):
            if dist is not None:
                raise ValueError("noise: more than one Disturbance given")
            dist = it.cov
        else:
            raise TypeError(
                f"noise: expected Additive, Disturbance, a list of them or None, "
                f"got {type(it).__name__}"
            )
    return add, dist
