"""The base class of the models, :class:`MotionModel`, and the machinery every model shares
(construction from a config, a model file or a preset, pickling, batched rollouts); the model
families subclass it, and :mod:`motioncore.models` gathers them into the catalogue.
"""

from __future__ import annotations

import secrets
import sys
from pathlib import Path
from typing import Any, ClassVar, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import _core
from motioncore import config as _cfg
from motioncore import noise as _noise
from motioncore.errors import ArgumentTypeError, InvalidArgumentError

__all__ = ["MotionModel"]


def _rebuild(cls: type[MotionModel], cfg: _cfg.ModelConfig, integrator: str) -> MotionModel:
    return cls.from_config(cfg, integrator=integrator)


class MotionModel(_core.Model):
    """Base class of the models (the methods are listed in :mod:`motioncore.models`)."""

    config_class: ClassVar[type[_cfg.ModelConfig]] = _cfg.ModelConfig
    #: Whether the model needs constructor arguments (a robot) rather than defaults.
    needs_arguments: ClassVar[bool] = False
    _config: _cfg.ModelConfig

    def __new__(cls, config: _cfg.ModelConfig | None = None, /, *, integrator: str = "euler",
                **params: Any) -> MotionModel:
        if config is None:
            config = cls.config_class.from_dict(params)
        elif params:
            raise ArgumentTypeError(
                f"{cls.__name__}: give a config or keyword parameters, not both")
        if not isinstance(config, cls.config_class):
            raise ArgumentTypeError(
                f"{cls.__name__}: expected a {cls.config_class.__name__}, "
                f"got {type(config).__name__}"
            )
        obj = cast(MotionModel, super().__new__(cls, config.kind, config.params(), integrator))
        obj._config = config
        return obj

    @property
    def config(self) -> _cfg.ModelConfig:
        """The model's validated configuration."""
        return self._config

    @classmethod
    def from_config(cls, config: _cfg.ModelConfig, *, integrator: str = "euler") -> Any:
        """Build from a config dataclass."""
        return cls(config, integrator=integrator)

    @classmethod
    def from_toml(cls, path: str | Path) -> Any:
        """Build from a model file (see :mod:`motioncore.config`)."""
        mf = _cfg.load_toml(path)
        if mf.config.kind != cls.config_class.kind:
            raise InvalidArgumentError(
                f"{path}: is a {mf.config.kind!r} model, not {cls.config_class.kind!r}"
            )
        return cls(mf.config, integrator=mf.integrator)

    @classmethod
    def preset(cls, name: str) -> Any:
        """A shipped preset by name (``presets()`` lists them)."""
        avail = cls.presets()
        if name not in avail:
            raise InvalidArgumentError(
                f"{cls.__name__}.preset: unknown preset {name!r}; available: {sorted(avail)}"
            )
        return cls.from_toml(avail[name])

    @classmethod
    def presets(cls) -> dict[str, Path]:
        """Names and files of this model's presets."""
        return _cfg.presets(cls.config_class.kind)

    def with_integrator(self, integrator: str) -> Any:
        """The same model with another integrator."""
        return type(self)(self._config, integrator=integrator)

    def to_toml(self, path: str | Path | None = None) -> str:
        """The model file text; also written to ``path`` if given."""
        text = _cfg.dump_toml(_cfg.ModelFile(self._config, self.integrator))
        if path is not None:
            Path(path).write_text(text)
        return text

    def rollout(
        self,
        x0: ArrayLike,
        U: ArrayLike,
        dt: float,
        noise: _noise.Noise = None,
        n: int | None = None,
        seed: int | None = None,
        *,
        progress: bool = False,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Propagate particles for ``T`` steps in one Rust call (parallel, GIL released).

        - ``x0``: ``(nx,)`` (with ``n`` particles, or one trajectory if ``n`` is None) or
          ``(N, nx)``;
        - ``U``: ``(T, nu)`` shared by every particle, or ``(N, T, nu)`` per particle;
        - ``noise``: ``Additive``, ``Disturbance``, a list of both, or None; noise values of
          your own as ``AdditiveSamples`` / ``DisturbanceSamples`` (``(T, dim)`` shared or
          ``(N, T, dim)`` per particle) in place of either;
        - ``seed``: the run's seed (random if None); particle ``i`` draws from its own
          stream seeded by ``(seed, i)``, so results do not depend on the thread count;
        - ``progress``: show a progress bar on stderr (the run is then split into chunks,
          which gives the same numbers);
        - ``out``: an existing C-contiguous float64 array of the result's shape to write into
          (no allocation; it is returned).

        Returns ``(N, T+1, nx)`` (or ``(T+1, nx)``), starting with ``x0``.
        """
        add, dist, add_s, dist_s = _noise.split_all(noise)
        if seed is None:
            seed = secrets.randbits(63)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InvalidArgumentError(f"seed: expected a non-negative integer, got {seed!r}")
        if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer))
                              or n < 0):
            raise InvalidArgumentError(f"n: expected a non-negative integer, got {n!r}")
        if not progress:
            return self._rollout(x0, U, dt, add, dist, n, int(seed), 0, out, add_s, dist_s)
        return _chunked_rollout(self, x0, U, dt, add, dist, n, int(seed), add_s, dist_s, out)

    def log_density(self, x_next: ArrayLike, x: ArrayLike, u: ArrayLike, dt: float,
                    noise: _noise.Additive | _noise.Disturbance) -> Any:
        """``ln p(x_next | x, u)`` of one step (a float, or ``(N,)`` for batched rows).

        - ``Additive(R)``: ``ln N(x_next - F(x, u, 0); 0, R)`` (Cholesky; a singular ``R``
          is a ``ValueError``);
        - ``Disturbance(Q)``: by the change of variables ``e -> F(x, u, e)``, supported
          where it is invertible (``ne == nx``: a linear system with square ``G``, the
          omni robot); otherwise ``NotImplementedError`` naming the model (the unicycle's 2
          disturbances or the pendulum's torque do not spread all ``nx`` states; the
          mecanum's 4 would need one integrated out).
        """
        if isinstance(noise, _noise.Additive):
            return _core.model_log_density(self, x_next, x, u, dt, noise.cov, None)
        if isinstance(noise, _noise.Disturbance):
            return _core.model_log_density(self, x_next, x, u, dt, None, noise.cov)
        raise ArgumentTypeError(
            f"noise: expected motioncore.noise.Additive or Disturbance, got {type(noise).__name__}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self._config, self.integrator))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._config!r}, integrator={self.integrator!r})"


def _chunked_rollout(model: MotionModel, x0: ArrayLike, U: ArrayLike, dt: float, add: Any,
                     dist: Any, n: int | None, seed: int, add_s: Any = None,
                     dist_s: Any = None, out: Any = None) -> NDArray[np.float64]:
    """The run of ``rollout(progress=True)``: the core checks every argument and the
    output once for the whole run (a dry run), then fills the output chunk by chunk."""
    from motioncore.progress import ProgressBar

    res = model._rollout(x0, U, dt, add, dist, n, seed, 0, out, add_s, dist_s, dry_run=True)
    x0a = np.ascontiguousarray(x0, dtype=np.float64)
    Ua = np.ascontiguousarray(U, dtype=np.float64)
    if res.ndim == 2:
        return model._rollout(x0a, Ua, dt, add, dist, None, seed, 0, res, add_s, dist_s)
    total = res.shape[0]
    chunks = max(1, min(50, total // 1000))
    bounds = np.linspace(0, total, chunks + 1).astype(int)
    with ProgressBar(total, "rollout", stream=sys.stderr) as bar:
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            xs = x0a[a:b] if x0a.ndim == 2 else x0a
            us = Ua[a:b] if Ua.ndim == 3 else Ua
            nn = None if x0a.ndim == 2 else int(b - a)
            sa, sd = (s if s is None or np.ndim(s) == 2 else np.asarray(s)[a:b]
                      for s in (add_s, dist_s))
            model._rollout(xs, us, dt, add, dist, nn, seed, int(a), res[a:b], sa, sd)
            bar.update(int(b - a))
    return res
