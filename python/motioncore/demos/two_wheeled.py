"""Two-wheeled robot experiments (docs/models/planar.md, "Unicycle";
docs/theory/motion-models.md).

Particle clouds of the unicycle under

- additive Gaussian disturbances, ``R = diag(0.05, 0.05, 0.1)``;
- the nonlinear speed/heading disturbances, ``R = diag(R_v, R_theta)`` =
  ``diag(0.001, 0.0005)`` (accurate steering and velocity control),
  ``diag(0.001, 0.05)`` (poor steering), ``diag(0.01, 0.0005)`` (poor velocity control).

The robot starts at the origin facing +x and drives at ``v = 1 m/s`` turning at
``w = 0.3 rad/s`` for 10 s (``dt = 0.1``), with explicit Euler (the finite-difference form).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motioncore.models import Unicycle
from motioncore.noise import Additive, Disturbance

CASES: list[tuple[str, str, Additive | Disturbance]] = [
    ("additive", "additive noise, R = diag(0.05, 0.05, 0.1)", Additive.diag([0.05, 0.05, 0.1])),
    ("nonlinear_accurate", "speed/heading noise, R = diag(0.001, 0.0005)",
     Disturbance.diag([0.001, 0.0005])),
    ("nonlinear_poor_steering", "poor steering, R = diag(0.001, 0.05)",
     Disturbance.diag([0.001, 0.05])),
    ("nonlinear_poor_velocity", "poor velocity control, R = diag(0.01, 0.0005)",
     Disturbance.diag([0.01, 0.0005])),
]

#: The files :func:`run` writes into its output folder (one figure per case, then the data).
FILES: tuple[str, ...] = (*(f"two_wheeled_{c[0]}.png" for c in CASES), "two_wheeled.npz")


def run(outdir: Path, quick: bool = False) -> list[Path]:
    """Write one PNG per case and ``two_wheeled.npz`` with the trajectories."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motioncore import plot

    model = Unicycle()
    n = 300 if quick else 2000
    steps, dt = 100, 0.1
    U = np.tile([1.0, 0.3], (steps, 1))
    data: dict[str, np.ndarray] = {"t": np.arange(steps + 1) * dt, "U": U}
    files = []
    for i, (name, title, noise) in enumerate(CASES):
        traj = model.rollout([0.0, 0.0, 0.0], U, dt, noise=noise, n=n, seed=1000 + i)
        data[name] = traj
        fig, ax = plt.subplots(figsize=(6, 5))
        plot.particles(traj, ax, every=20, title=f"Two-wheeled robot: {title}")
        path = outdir / FILES[i]
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    npz = outdir / FILES[-1]
    np.savez_compressed(npz, **data)  # type: ignore[arg-type]  # numpy's stub: allow_pickle
    files.append(npz)
    return files
