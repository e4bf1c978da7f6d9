"""The nonholonomic toolkit (docs/models/nonholonomic.md; Siciliano et al. 2009, §11.1–11.4).

- :class:`Unicycle`, :class:`Bicycle`: Pfaffian constraints ``A(q)`` with ``A^T(q) qdot = 0``
  (§11.1), input fields ``G(q)`` (§11.2) and ``qdot = G(q) u``,
  each batched over ``(N, n)``;
- :func:`null_space`: an orthonormal basis of the null space of ``A^T`` by SVD, with the rank
  and the tolerance that decided it;
- :func:`is_holonomic`: the Lie-bracket rank test (a distribution is integrable iff it is
  involutive);
- :class:`UnicycleChained`, :class:`BicycleChained`: the chained forms (§11.3) with
  state and input maps both ways (a ``ValueError`` at ``th = ±pi/2`` / ``phi = ±pi/2``);
- :class:`UnicycleDynamics`, :class:`BicycleDynamics`: constrained dynamics (§11.4),
  the reduced terms, partial feedback linearization, pseudo-velocities and the direct
  Lagrange-multiplier form;
- :class:`UserDynamics`: the same for a user system given as Python callables
  ``B(q), n(q, qdot), S(q), G(q)`` (numpy, one configuration at a time).

The built-in reduced models (§11.4) as motion models, kinds ``unicycle_dynamic`` /
``bicycle_dynamic`` (``rollout``, ``step``, the Jacobians), are
:class:`~motioncore.models.reduced.UnicycleDynamic` and
:class:`~motioncore.models.reduced.BicycleDynamic` in :mod:`motioncore.models.reduced`.

The batched chained maps and ``G(q)`` run 8 rows per SIMD vector on all cores, with the
finiteness and singularity checks in the same pass; an error names the first bad row.

Erratum (docs/theory/errata.md, "The bicycle's chained-form input map"): the input map
printed in course slides drops a ``tan th`` and inverts an ``l``; we use
``w = -(3/l) v1 sec th tan th sin^2 phi + l v2 cos^3 th cos^2 phi`` (from differentiating
the state map; checked in the tests).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import _core
from motioncore import errors as _errors
from motioncore.errors import ArgumentTypeError, InvalidArgumentError, NonFiniteError, ShapeError

Array = NDArray[np.float64]

__all__ = [
    "Unicycle", "Bicycle", "null_space", "NullSpace", "is_holonomic", "Holonomy",
    "UnicycleChained", "BicycleChained", "UnicycleDynamics", "BicycleDynamics",
    "UserDynamics",
]


def _positive(name: str, v: Any) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name}: expected a number, got {type(v).__name__}") from None
    if not (np.isfinite(f) and f > 0):
        raise InvalidArgumentError(f"{name}: expected a finite value > 0, got {v}")
    return f


def _pair(a: ArrayLike, b: ArrayLike, na: str = "q", nb: str = "u") -> tuple[Array, Array]:
    """Broadcast two ``(len,)``/``(N, len)`` arguments to the same rows."""
    a = _errors.real_array(na, a)
    b = _errors.real_array(nb, b)
    if a.ndim == 2 and b.ndim == 1:
        b = np.ascontiguousarray(np.broadcast_to(b, (a.shape[0], b.shape[0])))
    elif a.ndim == 1 and b.ndim == 2:
        a = np.ascontiguousarray(np.broadcast_to(a, (b.shape[0], a.shape[0])))
    return a, b


class _Kinematic:
    _kind = ""
    _l = 1.0
    _drive = "rear"
    n = 0
    k = 0

    @property
    def m(self) -> int:
        """Number of inputs ``m = n - k``."""
        return self.n - self.k

    def A(self, q: ArrayLike) -> Array:
        """Constraint matrix ``A(q)``, ``(n, k)`` or ``(N, n, k)``; ``A^T(q) qdot = 0``."""
        return _core._nh_matrix(self._kind, self._l, self._drive, "A", q)

    def G(self, q: ArrayLike) -> Array:
        """Input fields ``G(q)``, ``(n, m)`` or ``(N, n, m)``, with ``A^T G = 0``."""
        return _core._nh_matrix(self._kind, self._l, self._drive, "G", q)

    def qdot(self, q: ArrayLike, u: ArrayLike) -> Array:
        """The kinematic model ``qdot = G(q) u`` (11.10)."""
        q, u = _pair(q, u)
        return _core._nh_qdot(self._kind, self._l, self._drive, q, u)

    def is_holonomic(self, q: ArrayLike, rtol: float | None = None) -> Holonomy:
        """The Lie-bracket rank test of :func:`is_holonomic` for these fields at ``q``."""
        return is_holonomic(self.G, q, rtol=rtol)


class Unicycle(_Kinematic):
    """The unicycle, ``q = [x, y, th]``, ``u = [v, w]`` (11.12, 11.13)."""

    _kind = "unicycle"
    n, k = 3, 1

    def __repr__(self) -> str:
        return "Unicycle()"


class Bicycle(_Kinematic):
    """The bicycle, ``q = [x, y, th, phi]`` (rear contact point, heading, steering angle),
    ``u = [v, w]``: front-wheel drive (11.18) or rear-wheel drive (11.19, singular at
    ``phi = ±pi/2``)."""

    _kind = "bicycle"
    n, k = 4, 2

    def __init__(self, wheelbase: float = 1.0, drive: str = "rear") -> None:
        self._l = _positive("wheelbase", wheelbase)
        if drive not in ("front", "rear"):
            raise InvalidArgumentError(f'drive: expected "front" or "rear", got {drive!r}')
        self._drive = drive

    @property
    def wheelbase(self) -> float:
        return self._l

    @property
    def drive(self) -> str:
        return self._drive

    def __repr__(self) -> str:
        return f"Bicycle(wheelbase={self._l}, drive={self._drive!r})"


class NullSpace(NamedTuple):
    """A null-space basis with the numbers that decided it (for a batch: ``basis``
    ``(N, n, n - rank)``, ``tol`` ``(N,)``, ``singular_values`` ``(N, min(n, k))``)."""

    basis: Array
    rank: int
    tol: Any
    singular_values: Array


def null_space(A: ArrayLike, tol: float | None = None, *, expect_rank: int | None = None
               ) -> NullSpace:
    """Orthonormal basis ``G`` (``(n, n - rank)``) of the null space of ``A^T`` for an
    ``(n, k)`` constraint matrix ``A`` (so ``A^T G = 0``), by a full SVD. Singular values
    ``<= tol`` count as zero (default ``max(n, k) * eps * sigma_max``, per matrix).

    A batch ``(N, n, k)`` (e.g. a user's ``A(q)`` on ``N`` configurations) runs in
    parallel in the core and gives bases ``(N, n, n - rank)``; its matrices must share one
    numerical rank (a ``ValueError`` names the first that does not).

    ``expect_rank``: if given (e.g. ``k`` for constraints assumed independent, as
    Siciliano et al. 2009, §11.1, do), a different numerical rank raises a ``ValueError``
    that reports it.
    """
    arr = _errors.real_array("A", A)
    if arr.ndim == 3:
        basis, rank, t, sv = _core._nh_null_space_batch(arr, tol)
        if expect_rank is not None and rank != expect_rank and len(arr):
            raise InvalidArgumentError(
                f"A: rank-deficient constraint matrices: numerical rank {rank}, expected "
                f"{expect_rank} (matrix 0: singular values {list(sv[0])}, tol {t[0]:.3g}); "
                "the constraints are not linearly independent"
            )
        return NullSpace(basis, int(rank), t, sv)
    if arr.ndim != 2:
        raise ShapeError(f"A: expected shape (n, k) or (N, n, k), got {arr.shape}")
    basis1, rank1, tol1, sv1 = _core._nh_null_space(arr, tol)
    if expect_rank is not None and rank1 != expect_rank:
        raise InvalidArgumentError(
            f"A: rank-deficient constraint matrix: numerical rank {rank1}, expected "
            f"{expect_rank} (singular values {list(sv1)}, tol {tol1:.3g}); the constraints are "
            "not linearly independent"
        )
    return NullSpace(basis1, int(rank1), float(tol1), np.asarray(sv1))


class Holonomy(NamedTuple):
    """The outcome of :func:`is_holonomic`."""

    holonomic: bool
    rank: int
    m: int
    n: int
    singular_values: Array

    def __bool__(self) -> bool:
        return self.holonomic


def is_holonomic(G: Callable[[Array], ArrayLike], q: ArrayLike, rtol: float | None = None
                 ) -> Holonomy:
    """Are the constraints whose admissible velocities are spanned by the columns of
    ``G(q)`` (an ``(n, m)`` array) holonomic at ``q``? Computes the rank of the Lie-bracket
    closure ``{g_i, [g_i, g_j], [g_i, [g_j, g_k]], ...}`` at ``q`` (central differences
    along the fields): rank ``m`` (involutive) means integrable, rank ``n`` completely
    nonholonomic. ``rtol`` (default 1e-5) is the relative singular-value threshold."""
    qa = np.asarray(q, dtype=np.float64)
    if qa.ndim != 1:
        raise ShapeError(f"q: expected shape (n,), got {qa.shape}")
    g0 = np.asarray(G(qa), dtype=np.float64)
    if g0.ndim == 1:
        g0 = g0[:, None]
    if g0.ndim != 2 or g0.shape[0] != qa.shape[0]:
        raise ShapeError(f"G(q): expected shape ({qa.shape[0]}, m), got {g0.shape}")
    m = g0.shape[1]
    h, r, mm, n, sv = _core._nh_is_holonomic(
        lambda x: np.asarray(G(x), dtype=np.float64).reshape(-1), list(qa), m, rtol)
    return Holonomy(bool(h), int(r), int(mm), int(n), np.asarray(sv))


class _Chained:
    _kind = ""
    _l = 1.0
    n = 0

    def to_chained(self, q: ArrayLike) -> Array:
        """``z = T(q)``, ``(n,)`` or ``(N, n)``."""
        return _core._nh_chained(self._kind, self._l, "to", q)

    def from_chained(self, z: ArrayLike) -> Array:
        """``q = T^{-1}(z)``."""
        return _core._nh_chained(self._kind, self._l, "from", z)

    def inputs_to_chained(self, q: ArrayLike, u: ArrayLike) -> Array:
        """Chained inputs ``v`` from the model inputs ``u`` at ``q``."""
        q, u = _pair(q, u)
        return _core._nh_chained(self._kind, self._l, "inputs_to", q, u)

    def inputs_from_chained(self, z: ArrayLike, v: ArrayLike) -> Array:
        """Model inputs ``u`` from the chained inputs ``v`` at ``z``."""
        z, v = _pair(z, v, "z", "v")
        return _core._nh_chained(self._kind, self._l, "inputs_from", z, v)

    def chained_rhs(self, z: ArrayLike, v: ArrayLike) -> Array:
        """The chained system (11.20): ``z1' = v1, z2' = v2, z_k' = z_{k-1} v1``."""
        z, v = _pair(z, v, "z", "v")
        _errors.check_finite("z", z)
        _errors.check_finite("v", v)
        if z.shape[-1:] != (self.n,) or v.shape[-1:] != (2,) or z.shape[:-1] != v.shape[:-1]:
            raise _errors.ShapeError(f"z, v: expected shapes ({self.n},) and (2,) or (N, {self.n}) "
                                     f"and (N, 2), got {z.shape} and {v.shape}")
        out = np.empty_like(z)
        out[..., 0] = v[..., 0]
        out[..., 1] = v[..., 1]
        out[..., 2:] = z[..., 1:-1] * v[..., :1]
        _errors.check_finite("chained_rhs", out, result=True)
        return out


class UnicycleChained(_Chained):
    """Unicycle to (2, 3) chained form (11.23–11.25): ``z = [th, x cos th + y sin th,
    x sin th - y cos th]``, ``v = v2 + z3 v1``, ``w = v1``."""

    _kind = "unicycle"
    n = 3

    def __repr__(self) -> str:
        return "UnicycleChained()"


class BicycleChained(_Chained):
    """Rear-wheel-drive bicycle (11.19) to (2, 4) chained form: ``z = [x, sec^3 th tan phi / l,
    tan th, y]``; singular at ``th = ±pi/2`` and ``phi = ±pi/2`` (a ``ValueError``); the
    inverse returns ``th, phi`` in ``(-pi/2, pi/2)``."""

    _kind = "bicycle"
    n = 4

    def __init__(self, wheelbase: float = 1.0) -> None:
        self._l = _positive("wheelbase", wheelbase)

    @property
    def wheelbase(self) -> float:
        return self._l

    def __repr__(self) -> str:
        return f"BicycleChained(wheelbase={self._l})"


class ReducedTerms(NamedTuple):
    """The reduced model's terms at ``(q, v)`` (11.32): ``M vdot + m = G^T S tau``."""

    M: Array
    m: Array
    GtS: Array
    B: Array
    S: Array
    G: Array
    A: Array


class _Dynamics:
    _kind = ""
    _names: tuple[str, ...] = ()
    _params: list[float] = []
    n = 0
    m = 2

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in zip(self._names, self._params, strict=True))
        return f"{type(self).__name__}({args})"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._params == self._params  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self).__name__, *self._params))

    def terms(self, q: ArrayLike, v: ArrayLike) -> ReducedTerms:
        """``M(q)``, ``m(q, v)``, ``G^T S`` and ``B, S, G, A`` at ``(q, v)``."""
        return ReducedTerms(*_core._nh_reduced(self._kind, self._params, "terms",
                                               _vec(q), _vec(v)))

    def vdot(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> Array:
        """(11.34): ``vdot = M^{-1} (G^T S tau - m)``."""
        t = self.terms(q, v)
        tau = _errors.real_array("tau", tau)
        _errors.check_finite("tau", tau)
        return np.linalg.solve(t.M, t.GtS @ tau - t.m)

    def deriv(self, x: ArrayLike, tau: ArrayLike) -> Array:
        """State-space reduced model (11.33–11.34), ``x = [q, v]``."""
        xa = np.asarray(x, dtype=np.float64)
        if xa.shape != (self.n + self.m,):
            raise ShapeError(f"x: expected shape ({self.n + self.m},), got {xa.shape}")
        q, v = xa[: self.n], xa[self.n:]
        t = self.terms(q, v)
        tau = _errors.real_array("tau", tau)
        _errors.check_finite("tau", tau)
        return np.concatenate([t.G @ v, np.linalg.solve(t.M, t.GtS @ tau - t.m)])

    def pfl(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> Array:
        """Partial feedback linearization (11.35): ``tau = (G^T S)^{-1} (M a + m)``, which
        leaves ``vdot = a``. A ``ValueError`` when ``G^T S`` is singular. A batch: ``q``
        ``(N, n)`` with ``v``, ``a`` ``(N, m)`` or one shared row gives ``(N, m)``, computed
        in parallel in the core."""
        if np.ndim(q) == 2:
            return _core._nh_reduced_batch(self._kind, self._params, "pfl", q, v, a)
        return _core._nh_reduced(self._kind, self._params, "pfl", _vec(q), _vec(v), _vec(a))

    def pseudo_velocities(self, q: ArrayLike, qdot: ArrayLike) -> Array:
        """(11.38): ``v = (G^T G)^{-1} G^T qdot``; a batch ``q`` ``(N, n)`` with ``qdot``
        ``(N, n)`` (or one shared row) gives ``(N, m)``."""
        if np.ndim(q) == 2:
            return _core._nh_reduced_batch(self._kind, self._params, "pseudo", q, qdot)
        return _core._nh_reduced(self._kind, self._params, "pseudo", _vec(q), _vec(qdot))

    def lagrange_accel(self, x: ArrayLike, tau: ArrayLike) -> tuple[Array, Array]:
        """The multiplier form (11.28) at ``x = [q, qdot]``: ``(qddot, lambda)``."""
        return _core._nh_reduced(self._kind, self._params, "lagrange", _vec(x), _vec(tau))


def _vec(a: ArrayLike) -> list[float]:
    arr = _errors.real_array("argument", a)
    if arr.ndim != 1:
        raise InvalidArgumentError(f"expected a 1-D vector, got shape {arr.shape}")
    return [float(x) for x in arr]


class UnicycleDynamics(_Dynamics):
    """The unicycle with mass and yaw inertia (docs/models/nonholonomic.md, "Constrained
    dynamics"): ``B = diag(m, m, I)``, inputs a driving force along the heading and a yaw
    torque."""

    _kind = "unicycle"
    _names = ("mass", "inertia")
    n = 3

    def __init__(self, mass: float = 1.0, inertia: float = 0.1) -> None:
        self._params = [_positive("mass", mass), _positive("inertia", inertia)]


class BicycleDynamics(_Dynamics):
    """The rear-wheel-drive bicycle with mass, yaw and steering inertia: ``B = diag(m, m, I,
    J)``, inputs a driving force at the rear wheel and a steering torque."""

    _kind = "bicycle"
    _names = ("wheelbase", "mass", "inertia", "steer_inertia")
    n = 4

    def __init__(self, wheelbase: float = 1.0, mass: float = 1.0, inertia: float = 0.1,
                 steer_inertia: float = 0.01) -> None:
        self._params = [_positive("wheelbase", wheelbase), _positive("mass", mass),
                        _positive("inertia", inertia),
                        _positive("steer_inertia", steer_inertia)]


class UserDynamics:
    """Constrained dynamics (11.26–11.38) of a user system given as Python callables.

    ``B(q)`` the ``(n, n)`` inertia matrix, ``nvec(q, qdot)`` the ``(n,)`` vector ``n(q, qdot)``
    of (11.28), ``S(q)`` the ``(n, m)`` input matrix, ``G(q)`` the ``(n, m)`` input fields
    (``A^T G = 0``); each returns anything ``numpy.asarray`` accepts. Optional:
    ``Gdot_v(q, v)`` (``Gdot v`` along ``qdot = G v``; default: central differences of ``G``
    along ``qdot``, relative error about 1e-10) and ``A(q)`` (default: an orthonormal basis of
    the null space of ``G^T``, by :func:`null_space`). Evaluated with numpy, one
    configuration at a time; the methods of :class:`UnicycleDynamics` but the multiplier form
    ``lagrange_accel``: the reduced terms, the state-space model, partial feedback
    linearization and pseudo-velocities.
    """

    def __init__(self, n: int, m: int, B: Callable[[Array], ArrayLike],
                 nvec: Callable[[Array, Array], ArrayLike], S: Callable[[Array], ArrayLike],
                 G: Callable[[Array], ArrayLike], *,
                 Gdot_v: Callable[[Array, Array], ArrayLike] | None = None,
                 A: Callable[[Array], ArrayLike] | None = None) -> None:
        for name, v in (("n", n), ("m", m)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise InvalidArgumentError(f"{name}: expected a positive integer, got {v!r}")
        if m > n:
            raise InvalidArgumentError(f"m: expected m <= n = {n}, got {m}")
        for name, f in (("B", B), ("nvec", nvec), ("S", S), ("G", G), ("Gdot_v", Gdot_v),
                        ("A", A)):
            if f is not None and not callable(f):
                raise ArgumentTypeError(f"{name}: expected a callable, got {type(f).__name__}")
        self.n, self.m = int(n), int(m)
        self._B, self._nvec, self._S, self._G = B, nvec, S, G
        self._Gdot_v, self._A = Gdot_v, A

    def _q(self, q: ArrayLike, name: str = "q", length: int | None = None) -> Array:
        length = self.n if length is None else length
        a = np.asarray(q, dtype=np.float64)
        if a.shape != (length,):
            raise ShapeError(f"{name}: expected shape ({length},), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise NonFiniteError(f"{name}: expected finite values, got {a}")
        return a

    def _call(self, name: str, f: Callable[..., ArrayLike], shape: tuple[int, ...],
              *args: Array) -> Array:
        r = np.asarray(f(*args), dtype=np.float64)
        if r.shape != shape:
            raise ShapeError(f"{name}: expected shape {shape}, got {r.shape}")
        if not np.all(np.isfinite(r)):
            raise NonFiniteError(f"{name}: expected finite values, got {r}")
        return r

    def G(self, q: ArrayLike) -> Array:
        """``G(q)``, ``(n, m)``."""
        return self._call("G(q)", self._G, (self.n, self.m), self._q(q))

    def gdot_v(self, q: ArrayLike, v: ArrayLike) -> Array:
        """``Gdot(q) v`` along ``qdot = G(q) v``."""
        qa, va = self._q(q), self._q(v, "v", self.m)
        if self._Gdot_v is not None:
            return self._call("Gdot_v(q, v)", self._Gdot_v, (self.n,), qa, va)
        qd = self.G(qa) @ va
        speed = float(np.linalg.norm(qd))
        if speed == 0.0:
            return np.zeros(self.n)
        h = 1e-5 * (1.0 + float(np.linalg.norm(qa))) / speed
        return (self.G(qa + h * qd) - self.G(qa - h * qd)) @ va / (2 * h)

    def terms(self, q: ArrayLike, v: ArrayLike) -> ReducedTerms:
        """``M(q)``, ``m(q, v)``, ``G^T S`` and ``B, S, G, A`` at ``(q, v)`` (11.32)."""
        qa, va = self._q(q), self._q(v, "v", self.m)
        n, m = self.n, self.m
        B = self._call("B(q)", self._B, (n, n), qa)
        S = self._call("S(q)", self._S, (n, m), qa)
        G = self.G(qa)
        nv = self._call("nvec(q, qdot)", self._nvec, (n,), qa, G @ va)
        if self._A is not None:
            A = self._call("A(q)", self._A, (n, n - m), qa)
        else:
            A = null_space(G).basis
        Mm = G.T @ B @ G
        mv = G.T @ (B @ self.gdot_v(qa, va)) + G.T @ nv
        return ReducedTerms(Mm, mv, G.T @ S, B, S, G, A)

    def vdot(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> Array:
        """(11.34): ``vdot = M^{-1} (G^T S tau - m)``."""
        t = self.terms(q, v)
        return np.asarray(np.linalg.solve(t.M, t.GtS @ self._q(tau, "tau", self.m) - t.m),
                          dtype=np.float64)

    def deriv(self, x: ArrayLike, tau: ArrayLike) -> Array:
        """State-space reduced model (11.33–11.34), ``x = [q, v]``."""
        xa = self._q(x, "x", self.n + self.m)
        q, v = xa[: self.n], xa[self.n:]
        t = self.terms(q, v)
        vd = np.linalg.solve(t.M, t.GtS @ self._q(tau, "tau", self.m) - t.m)
        return np.concatenate([t.G @ v, vd])

    def pfl(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> Array:
        """Partial feedback linearization (11.35): ``tau = (G^T S)^{-1} (M a + m)``, which
        leaves ``vdot = a``. A ``ValueError`` when ``G^T S`` is singular."""
        t = self.terms(q, v)
        aa = self._q(a, "a", self.m)
        sv = np.linalg.svd(t.GtS, compute_uv=False)
        if not sv[-1] > 1e-12 * sv[0]:
            raise InvalidArgumentError(
                f"singular: G^T(q) S(q) is singular at q = {list(np.asarray(q, float))} "
                f"(singular values {list(sv)}); partial feedback linearization (11.35) needs "
                "det(G^T S) != 0")
        return np.asarray(np.linalg.solve(t.GtS, t.M @ aa + t.m), dtype=np.float64)

    def pseudo_velocities(self, q: ArrayLike, qdot: ArrayLike) -> Array:
        """(11.38): ``v = (G^T G)^{-1} G^T qdot`` (least squares)."""
        G = self.G(q)
        qd = self._q(qdot, "qdot")
        return np.asarray(np.linalg.solve(G.T @ G, G.T @ qd), dtype=np.float64)

    def __repr__(self) -> str:
        return f"UserDynamics(n={self.n}, m={self.m})"

