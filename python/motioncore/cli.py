"""The ``motioncore`` command line.

- ``motioncore demo [--out DIR] [--quick]``: the notes' experiments on built-in defaults,
  written as PNG figures and ``.npz`` data into ``DIR`` (default ``./motioncore-demo``);
- ``motioncore models``: the models with their states, inputs and disturbances;
- ``motioncore --version``: the version;
- ``motioncore simulate CONFIG.toml [--out DIR]``: run a simulation file (see
  ``examples/unicycle_noisy.toml``): a model file with ``[simulate]`` and ``[noise]`` tables.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from motioncore import config as _cfg


def _demo(args: argparse.Namespace) -> int:
    from motioncore.demos import DEMOS

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"motioncore demo: writing into {out.resolve()}")
    for name in DEMOS:
        t0 = time.perf_counter()
        mod = importlib.import_module(f"motioncore.demos.{name}")
        files = mod.run(out, quick=args.quick)
        print(f"  {name}: {len(files)} files in {time.perf_counter() - t0:.1f} s")
        for f in files:
            print(f"    {f}")
        missing = [f for f in mod.FILES if not (out / f).is_file()]
        if missing:
            print(f"motioncore demo: error: {name} did not write {missing}", file=sys.stderr)
            return 1
    return 0


def _models(args: argparse.Namespace) -> int:
    from motioncore.models import MODELS

    for kind, cls in MODELS.items():
        m = cls()
        print(f"{kind:18s} {cls.__name__}")
        print(f"  state       {m.state_names}")
        print(f"  inputs      {m.input_names}")
        print(f"  disturbance {m.disturbance_names}")
        params = m.config.params()
        if params:
            print(f"  parameters  {params}")
        presets = cls.presets()
        if presets:
            print(f"  presets     {sorted(presets)}")
    return 0


_SIM_KEYS = {"dt", "steps", "x0", "u", "inputs", "particles", "seed"}
_NOISE_KEYS = {"additive", "additive_diag", "disturbance", "disturbance_diag"}


def _table(d: dict[str, Any], name: str, keys: set[str]) -> dict[str, Any]:
    t = d.get(name, {})
    if not isinstance(t, dict):
        raise ValueError(f"[{name}] must be a table")
    unknown = set(t) - keys
    if unknown:
        raise ValueError(f"[{name}]: unknown key(s) {sorted(unknown)}; expected some of "
                         f"{sorted(keys)}")
    return t


def load_simulation(path: str | Path) -> tuple[Any, dict[str, Any], Any]:
    """Parse a simulation file into ``(model, rollout kwargs, noise)``."""
    from motioncore.models import from_config
    from motioncore.noise import Additive, Disturbance

    mf = _cfg.load_toml(path, extra_keys=("simulate", "noise"))
    model = from_config(mf.config, integrator=mf.integrator)
    sim = _table(mf.extra, "simulate", _SIM_KEYS)
    nz = _table(mf.extra, "noise", _NOISE_KEYS)
    dt = float(sim.get("dt", 0.1))
    steps = int(sim.get("steps", 100))
    x0 = np.asarray(sim.get("x0", np.zeros(model.nx)), dtype=float)
    if "inputs" in sim and "u" in sim:
        raise ValueError("[simulate]: give u (constant) or inputs (per step), not both")
    if "inputs" in sim:
        U = np.asarray(sim["inputs"], dtype=float)
    else:
        u = np.asarray(sim.get("u", np.zeros(model.nu)), dtype=float)
        U = np.tile(u, (steps, 1))
    noise = []
    if "additive" in nz or "additive_diag" in nz:
        noise.append(Additive(nz["additive"]) if "additive" in nz
                     else Additive.diag(nz["additive_diag"]))
    if "disturbance" in nz or "disturbance_diag" in nz:
        noise.append(Disturbance(nz["disturbance"]) if "disturbance" in nz
                     else Disturbance.diag(nz["disturbance_diag"]))
    kw = {"x0": x0, "U": U, "dt": dt, "n": int(sim.get("particles", 1)),
          "seed": int(sim.get("seed", 0))}
    return model, kw, noise or None


def _simulate(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motioncore import plot

    path = Path(args.config)
    model, kw, noise = load_simulation(path)
    out = Path(args.out or f"simulate-{path.stem}")
    out.mkdir(parents=True, exist_ok=True)
    traj = model.rollout(noise=noise, progress=True, **kw)
    t = np.arange(traj.shape[1]) * kw["dt"]
    npz = out / f"{path.stem}.npz"
    np.savez_compressed(npz, t=t, trajectories=traj, U=kw["U"],
                        state_names=np.array(model.state_names))
    fig, ax = plt.subplots(figsize=(6, 5))
    if model.state_names[:2] == ["x", "y"]:
        plot.particles(traj, ax, title=f"{model.kind}: {kw['n']} particles")
    else:
        plot.timeseries(t, traj.mean(0), model.state_names, ax, title=f"{model.kind}: mean")
    png = out / f"{path.stem}.png"
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    print(f"wrote {npz} and {png}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``motioncore`` command."""
    from motioncore import __version__

    p = argparse.ArgumentParser(prog="motioncore", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"motioncore {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("demo", help="the notes' experiments on built-in defaults")
    d.add_argument("--out", default="motioncore-demo", help="output folder")
    d.add_argument("--quick", action="store_true", help="fewer particles (for tests)")
    d.set_defaults(func=_demo)
    m = sub.add_parser("models", help="list the models")
    m.set_defaults(func=_models)
    s = sub.add_parser("simulate", help="run a simulation file")
    s.add_argument("config", help="simulation TOML file")
    s.add_argument("--out", default=None, help="output folder (default simulate-<name>)")
    s.set_defaults(func=_simulate)
    args = p.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, TypeError, FileNotFoundError) as e:
        print(f"motioncore {args.cmd}: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `motioncore models | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
