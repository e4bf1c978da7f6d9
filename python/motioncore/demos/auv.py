"""The linear AUV run (docs/models/linear.md, "The linear AUV"), with the course example
values ``m = 2``, ``b = 1``, ``t = 10 s``, ``dt = 0.1``, thrust ``u = [sin t, cos t]`` in the
north–east plane, discretized by Euler (finite differences) and by zero-order hold (exact
for thrust held over each step). Writes ``auv.png`` (both paths and the velocity error) and
``auv.npz`` (times, inputs, both trajectories, matrices).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The files :func:`run` writes into its output folder.
FILES: tuple[str, ...] = ("auv.png", "auv.npz")


def run(outdir: Path, quick: bool) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motioncore.models import AUV

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    auv = AUV.preset("auv_example")
    dt, t_end = 0.1, 10.0
    steps = int(round(t_end / dt))
    t = np.arange(steps + 1) * dt
    # x_t = A x_{t-1} + B u_t: the step to t_k uses u(t_k).
    U = np.zeros((steps, 3))
    U[:, 0] = np.sin(t[1:])
    U[:, 1] = np.cos(t[1:])
    x0 = np.zeros(6)
    euler = auv.discrete(dt, "euler")
    zoh = auv.discrete(dt, "zoh")
    xe = euler.rollout(x0, U, dt, seed=0)
    xz = zoh.rollout(x0, U, dt, seed=0)

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.8))
    ax.plot(xe[:, 2], xe[:, 0], "-", color="tab:orange", label="Euler  (I + A dt, B dt)")
    ax.plot(xz[:, 2], xz[:, 0], "--", color="tab:blue", label="ZOH  (exp(A dt))")
    ax.plot([0], [0], "ko", ms=4)
    ax.set_xlabel("east p_e (m)")
    ax.set_ylabel("north p_n (m)")
    ax.set_title("Linear AUV, u = [sin t, cos t], dt = 0.1 s, t = 10 s")
    ax.axis("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax2.plot(t, np.hypot(xe[:, 0] - xz[:, 0], xe[:, 2] - xz[:, 2]), "k-",
             label="position (m)")
    ax2.plot(t, np.hypot(xe[:, 1] - xz[:, 1], xe[:, 3] - xz[:, 3]), "-",
             color="0.55", label="velocity (m/s)")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("|Euler - ZOH|")
    ax2.set_title("Difference of the two discretizations")
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="best")
    fig.tight_layout()
    png = outdir / FILES[0]
    fig.savefig(png, dpi=80 if quick else 120)
    plt.close(fig)

    npz = outdir / FILES[1]
    np.savez(
        npz, t=t, U=U, x_euler=xe, x_zoh=xz, Ad_euler=euler.A, Bd_euler=euler.B,
        Ad_zoh=zoh.A, Bd_zoh=zoh.B, dt=dt, mass=auv.mass, drag=np.asarray(auv.drag),
    )
    return [png, npz]
