"""The notes' rolling-polygon gait (note 000, "Legged motion"): leg length = step length
= 1, 0.5 steps per second. The hip moves on arcs of radius ``l`` about each stance foot;
the legs at the change of stance are the sides of a rolling polygon (here a hexagon,
``n = pi / alpha = 6``) whose inscribed circle, of radius the hip height ``h = l cos(alpha)``,
is drawn in red. Writes ``gait.png`` and ``gait.npz`` (times, hip path, feet, numbers).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def run(outdir: Path, quick: bool) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motioncore.models import RollingPolygonGait

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    g = RollingPolygonGait(leg_length=1.0, step_length=1.0, steps_per_second=0.5)
    t_end = 8.0 if quick else 12.0
    t = np.linspace(0.0, t_end, 200 if quick else 1201)
    hip = g.hip_trajectory(t)
    steps = int(round(t_end * g.steps_per_second))
    feet = (np.arange(steps) + 0.5) * g.step_length

    fig, ax = plt.subplots(figsize=(10, 3.8))
    ax.plot(hip[:, 0], hip[:, 1], "-", color="tab:blue", lw=2, label="hip path (arcs about feet)")
    ax.plot(feet, np.zeros_like(feet), "^", color="k", label="stance feet")
    # Legs at the change of stance, and the polygon they sweep about the middle foot.
    k = steps // 2
    foot = feet[k]
    alpha, l_ = g.leg_angle, g.leg_length
    for s in (-1, 1):
        ax.plot([foot, foot + s * l_ * math.sin(alpha)], [0, l_ * math.cos(alpha)], "-",
                color="0.4", lw=1.5)
    centre = (foot, 0.0)
    ang = np.pi / 2 + alpha + 2 * alpha * np.arange(round(g.sides) + 1)
    poly = np.stack([centre[0] + l_ * np.cos(ang), l_ * np.sin(ang)], 1)
    ax.plot(poly[:, 0], poly[:, 1] - 0 * poly[:, 1], ":", color="0.5", lw=1,
            label=f"rolling polygon, n = pi/alpha = {g.sides:.0f} sides")
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(foot + g.hip_height * np.cos(th), g.hip_height * np.sin(th), "-", color="red",
            lw=1.2, label=f"hip height h = l cos(alpha) = {g.hip_height:.3f} m")
    ax.axhline(g.hip_height, color="red", lw=0.6, ls="--")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_ylim(-1.1, 1.4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("height (m)")
    ax.set_title(
        f"Rolling-polygon gait: l = d = 1 m, m = 0.5 steps/s, alpha = "
        f"{math.degrees(alpha):.0f} deg, speed m d = {g.speed} m/s"
    )
    ax.legend(loc="lower right", fontsize=8, ncol=2)
    fig.tight_layout()
    png = outdir / "gait.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    npz = outdir / "gait.npz"
    np.savez(npz, t=t, hip=hip, feet=feet, leg_angle=alpha, sides=g.sides,
             hip_height=g.hip_height, speed=g.speed)
    return [png, npz]
