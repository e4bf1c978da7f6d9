"""Noise models for rollouts.

- ``Additive(cov)``: additive Gaussian state noise, ``x_t = F(x_{t-1}, u_t) + eps``,
  ``eps ~ N(0, cov)``, ``cov`` of shape ``(nx, nx)`` (docs/theory/motion-models.md,
  "Where a disturbance enters").
- ``Disturbance(cov)``: Gaussian noise on the model's own disturbance ``e``,
  ``x_t = F(x_{t-1}, u_t, e_t)``, ``e_t ~ N(0, cov)``, ``cov`` of shape ``(ne, ne)`` — for
  the unicycle the speed/heading noise ``R = diag(R_v, R_theta)``.

Both accept full covariances (symmetric positive semi-definite; checked, with a clear
``ValueError`` otherwise). Give several to ``rollout`` as a list to combine them. Sampling
happens in Rust, seeded per particle, so results do not depend on the thread count.

Noise values of your own (pre-drawn, recorded, non-Gaussian) are given to ``rollout``
instead of a distribution, per step:

- ``AdditiveSamples(values)``: added to the state after each step, ``(T, nx)`` shared by
  every particle or ``(N, T, nx)`` per particle;
- ``DisturbanceSamples(values)``: the disturbance ``e_t`` of each step, ``(T, ne)`` or
  ``(N, T, ne)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import _core
from motioncore import errors as _errors
from motioncore.errors import ArgumentTypeError, InvalidArgumentError, NonFiniteError, ShapeError

_G = TypeVar("_G", bound="_Gaussian")


class _Gaussian:
    """A Gaussian ``N(0, cov)``: the covariance checked (square, finite, symmetric,
    positive semi-definite) and factored once, here, by the core (``_core.Gaussian``);
    rollouts and filters use that factor as it is."""

    __slots__ = ("cov", "gaussian")
    cov: NDArray[np.float64]
    gaussian: _core.Gaussian

    def __init__(self, cov: ArrayLike) -> None:
        name = f"{type(self).__name__}(cov)"
        c = np.array(_errors.real_array(name, cov), dtype=np.float64)
        if c.ndim == 1:
            raise InvalidArgumentError(
                f"{name}: expected a square covariance matrix, got shape {c.shape}; "
                f"use {type(self).__name__}.diag(variances) for a diagonal one"
            )
        g = _core.Gaussian(c, name)
        c.setflags(write=False)
        object.__setattr__(self, "cov", c)
        object.__setattr__(self, "gaussian", g)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    @classmethod
    def diag(cls: type[_G], variances: ArrayLike) -> _G:
        """From the diagonal of variances."""
        return cls(np.diag(_errors.real_array("variances", variances)))

    @property
    def dim(self) -> int:
        """Dimension of the noise."""
        return int(self.cov.shape[0])

    @property
    def factor(self) -> NDArray[np.float64]:
        """A factor ``S`` of the covariance, ``S S^T = cov`` (the Cholesky factor where
        ``cov`` is positive definite; otherwise from its eigendecomposition)."""
        return self.gaussian.factor

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.cov,))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(cov={self.cov.tolist()})"


class Additive(_Gaussian):
    """Additive Gaussian state noise ``N(0, cov)``, ``cov`` of shape ``(nx, nx)``."""

    __slots__ = ()


class Disturbance(_Gaussian):
    """Gaussian noise ``N(0, cov)`` on the model's disturbance ``e`` (``(ne, ne)``)."""

    __slots__ = ()


def _values(values: ArrayLike, name: str) -> NDArray[np.float64]:
    v = np.array(values, dtype=np.float64, order="C")  # a copy: the caller's array stays theirs
    if v.ndim not in (2, 3):
        raise ShapeError(f"{name}: expected shape (T, dim) or (N, T, dim), got {v.shape}")
    if not np.isfinite(v).all():
        raise NonFiniteError(f"{name}: expected finite values, got a NaN or inf")
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class AdditiveSamples:
    """Given additive state noise: ``values[k]`` (or ``values[i, k]`` for particle ``i``)
    is added to the state after step ``k``; shape ``(T, nx)`` or ``(N, T, nx)``."""

    values: NDArray[np.float64]

    def __init__(self, values: ArrayLike) -> None:
        object.__setattr__(self, "values", _values(values, "AdditiveSamples(values)"))

    def __repr__(self) -> str:
        return f"AdditiveSamples(shape={self.values.shape})"


@dataclass(frozen=True, eq=False)
class DisturbanceSamples:
    """Given disturbance: ``values[k]`` (or ``values[i, k]``) is the model's ``e`` at step
    ``k``; shape ``(T, ne)`` or ``(N, T, ne)``."""

    values: NDArray[np.float64]

    def __init__(self, values: ArrayLike) -> None:
        object.__setattr__(self, "values", _values(values, "DisturbanceSamples(values)"))

    def __repr__(self) -> str:
        return f"DisturbanceSamples(shape={self.values.shape})"


_Item = Additive | Disturbance | AdditiveSamples | DisturbanceSamples
Noise = _Item | Sequence[_Item] | None


def split_all(noise: Noise) -> tuple[_core.Gaussian | None, _core.Gaussian | None,
                                     NDArray[np.float64] | None, NDArray[np.float64] | None]:
    """``(additive Gaussian, disturbance Gaussian, additive samples, disturbance samples)``
    of a noise argument (each may be None; a kind given both ways is a ``ValueError``)."""
    if noise is None:
        return None, None, None, None
    kinds = (Additive, Disturbance, AdditiveSamples, DisturbanceSamples)
    items = [noise] if isinstance(noise, kinds) else list(noise)
    found: dict[type, Any] = {}
    for it in items:
        if not isinstance(it, kinds):
            raise ArgumentTypeError(
                "noise: expected Additive, Disturbance, AdditiveSamples, DisturbanceSamples, "
                f"a list of them or None, got {type(it).__name__}"
            )
        kind = next(k for k in kinds if isinstance(it, k))  # subclasses count as their base
        if kind in found:
            raise InvalidArgumentError(f"noise: more than one {kind.__name__} given")
        found[kind] = it.gaussian if isinstance(it, _Gaussian) else it.values
    for drawn, given in ((Additive, AdditiveSamples), (Disturbance, DisturbanceSamples)):
        if drawn in found and given in found:
            raise InvalidArgumentError(
                f"noise: both {drawn.__name__} and {given.__name__} given; give one")
    return (found.get(Additive), found.get(Disturbance), found.get(AdditiveSamples),
            found.get(DisturbanceSamples))


def split(noise: Noise) -> tuple[_core.Gaussian | None, _core.Gaussian | None]:
    """The additive and disturbance Gaussians of a noise argument (each may be None),
    where only distributions are accepted (given samples are for ``rollout``)."""
    add, dist, add_s, dist_s = split_all(noise)
    if add_s is not None or dist_s is not None:
        raise ArgumentTypeError("noise: AdditiveSamples / DisturbanceSamples are accepted by "
                        "MotionModel.rollout only; give Additive / Disturbance here")
    return add, dist
