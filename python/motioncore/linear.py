"""Linear systems and exact discretization (docs/models/linear.md and
docs/theory/discretization.md).

- :func:`expm`: the matrix exponential (Padé approximation with scaling and squaring,
  Al-Mohy and Higham 2009), in Rust;
- :func:`discretize`: ``(A, B[, C, D])`` of ``xdot = A x + B u`` to
  ``x_t = Ad x_{t-1} + Bd u_t`` with step ``dt`` by ``"euler"`` (``I + A dt``, ``B dt``: the
  finite-difference model), ``"backward_euler"``, ``"zoh"``, ``"foh"``, ``"tustin"``
  (bilinear; optional ``prewarp`` frequency in rad/s). The formulas are those of
  ``scipy.signal.cont2discrete`` (aliases ``"forward_diff"``, ``"backward_diff"``,
  ``"bilinear"`` are accepted);
- :func:`process_noise`: the discrete covariance ``Qd = ∫₀^dt e^{As} G Q Gᵀ e^{Aᵀs} ds`` of
  continuous white noise of intensity ``Q`` (Van Loan);
- :func:`linearize`: any model of the catalogue at ``(x, u)``: exact continuous Jacobians,
  then ``(Ad, Bd[, Qd])``;
- :func:`integrate_adaptive`: adaptive Dormand–Prince 5(4) (RK45) of whole trajectories
  with ``rtol``/``atol``, dense output at ``t_eval``, batched over initial states;
- the models :class:`~motioncore.models.linear.LinearSystem` and
  :class:`~motioncore.models.linear.AUV`, defined in :mod:`motioncore.models.linear` and
  importable from here too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import _core
from motioncore.config import AUVConfig, LinearSystemConfig
from motioncore.errors import ArgumentTypeError, InvalidArgumentError
from motioncore.models.linear import AUV, LinearSystem

__all__ = [
    "AUV",
    "AUVConfig",
    "AdaptiveResult",
    "LinearSystem",
    "LinearSystemConfig",
    "discretize",
    "expm",
    "integrate_adaptive",
    "linearize",
    "process_noise",
]

Array = NDArray[np.float64]


def _number(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ArgumentTypeError(f"{name}: expected a number, got {type(v).__name__}")
    return float(v)


def expm(A: ArrayLike) -> Array:
    """``e^A`` of a square matrix (ValueError on non-square or non-finite input)."""
    return _core.expm(A)


def discretize(
    A: ArrayLike,
    B: ArrayLike,
    dt: float,
    method: str = "zoh",
    C: ArrayLike | None = None,
    D: ArrayLike | None = None,
    prewarp: float | None = None,
) -> tuple[Array, ...]:
    """Discretize ``xdot = A x + B u`` (``y = C x + D u``) with step ``dt``.

    Returns ``(Ad, Bd)``, or ``(Ad, Bd, Cd, Dd)`` when ``C`` is given (``D`` defaults to
    zero). ``method``: ``"zoh"`` (default, exact for inputs held over the step),
    ``"foh"`` (triangle hold), ``"tustin"`` (bilinear, optional ``prewarp`` in rad/s,
    ``0 < prewarp < pi/dt``), ``"euler"`` (``I + A dt``, ``B dt``), ``"backward_euler"``.
    """
    return _core.discretize(A, B, _number("dt", dt), method, C, D, prewarp)


def process_noise(
    A: ArrayLike, Q: ArrayLike, dt: float, G: ArrayLike | None = None
) -> Array:
    """``Qd = ∫₀^dt e^{As} G Q Gᵀ e^{Aᵀs} ds`` (Van Loan's block exponential).

    ``Q`` is the intensity of continuous white noise ``w`` in ``xdot = A x + G w``
    (``G`` defaults to the identity); ``Qd`` is the covariance of the noise of the sampled
    system ``x_t = e^{A dt} x_{t-1} + ε_t``.
    """
    return _core.van_loan(A, Q, _number("dt", dt), G)[1]


def linearize(
    model: _core.Model,
    x: ArrayLike,
    u: ArrayLike,
    dt: float,
    method: str = "zoh",
    Q: ArrayLike | None = None,
    *,
    full: bool = False,
) -> Any:
    """Linearize ``model`` at ``(x, u)`` (``e = 0``), then discretize over ``dt``.

    ``A = df/dx``, ``B = df/du``, ``G = df/de`` are exact (dual numbers); for models whose
    disturbance enters before the step (the unicycle's speed and heading noise), ``G`` is
    ``d f(perturb(x, u, e)) / de``. Returns ``(Ad, Bd)``, or ``(Ad, Bd, Qd)`` when the
    continuous noise intensity ``Q`` (``(ne, ne)``) of ``e`` is given: Van Loan's ``Qd``
    (for ``method="euler"`` its first-order form ``G Q Gᵀ dt``). With ``full=True``, a
    dict with ``A, B, G, f0, Ad, Bd, fd, Qd`` (``f0 = f(x, u, 0)`` and its discretized
    ``fd``: away from an equilibrium ``x_t ≈ x + Ad δx + Bd δu + fd``).
    """
    a, b, g, f0, ad, bd, fd, qd = model._linearize(x, u, _number("dt", dt), method, Q)
    if full:
        return {"A": a, "B": b, "G": g, "f0": f0[:, 0], "Ad": ad, "Bd": bd, "fd": fd[:, 0],
                "Qd": qd}
    return (ad, bd) if Q is None else (ad, bd, qd)


@dataclass(slots=True)
class AdaptiveResult:
    """Result of :func:`integrate_adaptive`.

    ``t``: ``(T,)``; ``x``: ``(T, nx)`` or ``(N, T, nx)``; ``n_steps``, ``n_rejected``,
    ``n_rhs``: ints, or ``(N,)`` arrays for a batch.
    """

    t: Array
    x: Array
    n_steps: Any
    n_rejected: Any
    n_rhs: Any


def integrate_adaptive(
    model: _core.Model,
    x0: ArrayLike,
    u: ArrayLike,
    t_span: tuple[float, float],
    t_eval: ArrayLike | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    *,
    max_steps: int = 100_000,
    max_step: float | None = None,
    first_step: float | None = None,
) -> AdaptiveResult:
    """Integrate ``xdot = f(x, u, 0)`` over ``t_span = (t0, t1)`` (``t1 > t0``) with
    adaptive Dormand–Prince 5(4) (the method of ``solve_ivp(method="RK45")``), the input
    ``u`` held constant, in one Rust call.

    - ``x0``: ``(nx,)``, or ``(N, nx)`` for a batch (in parallel; ``t_eval`` required,
      ``u`` then ``(nu,)`` or ``(N, nu)``);
    - ``t_eval``: output times (strictly increasing, within ``t_span``), by dense output;
      without it the output is at every accepted step;
    - errors (``ValueError``): bad tolerances, spans or ``t_eval``, more than
      ``max_steps`` steps, a step size that underflows, a diverging solution.
    """
    try:
        t0, t1 = t_span
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"t_span: expected a pair (t0, t1), got {t_span!r}") from None
    if max_steps < 1:
        raise InvalidArgumentError(f"max_steps: expected an integer >= 1, got {max_steps!r}")
    # Scalars are type-checked by the core (a TypeError naming the argument).
    t, x, ns, nr, nf = model._solve_adaptive(
        x0, u, (t0, t1), t_eval, rtol, atol, max_steps, max_step, first_step
    )
    if isinstance(ns, list):
        ns, nr, nf = (np.asarray(v, dtype=np.int64) for v in (ns, nr, nf))
    return AdaptiveResult(t, x, ns, nr, nf)
