"""Parallel parking of the rear-wheel-drive bicycle planned in chained form
(docs/theory/chained-forms.md; Murray & Sastry 1993; Siciliano et al. 2009, §11.3).

The car starts at ``q0 = [0, 0, 0, 0]`` and must end at ``[0, d, 0, 0]``: displaced sideways
by ``d``, a pose it cannot reach directly (``ydot = v sin th`` is zero at ``th = 0``). In
chained coordinates ``z = [x, sec^3 th tan phi / l, tan th, y]`` the manoeuvre is the
sinusoidal steering of Murray and Sastry: ``v1 = a sin(w t)``, ``v2 = b cos(2 w t)`` over one
period ``T = 2 pi / w``, which brings ``z1, z2, z3`` back to zero and moves ``z4 = y`` by an
amount linear in ``b`` (so ``b`` is scaled to reach ``d``). The chained trajectory is mapped
back with ``from_chained``, and the bicycle itself is integrated (RK4) with the mapped inputs
``u = inputs_from_chained(z, v)`` to show that the car follows it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motioncore.nonholonomic import Bicycle, BicycleChained

#: The files :func:`run` writes into its output folder.
FILES: tuple[str, ...] = ("parking.png", "parking.npz")


def _rk4(f, x0, t):  # type: ignore[no-untyped-def]
    xs = np.empty((len(t), len(x0)))
    xs[0] = x0
    for k in range(len(t) - 1):
        h, tk, x = t[k + 1] - t[k], t[k], xs[k]
        k1 = f(tk, x)
        k2 = f(tk + h / 2, x + h / 2 * k1)
        k3 = f(tk + h / 2, x + h / 2 * k2)
        k4 = f(tk + h, x + h * k3)
        xs[k + 1] = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return xs


def plan(d: float = 1.5, wheelbase: float = 2.5, a: float = 2.0, period: float = 8.0,
         steps: int = 2000) -> dict[str, np.ndarray]:
    """The manoeuvre: times, chained states, mapped configurations, inputs and the bicycle
    simulated with the mapped inputs."""
    ch = BicycleChained(wheelbase=wheelbase)
    car = Bicycle(wheelbase=wheelbase, drive="rear")
    w = 2 * np.pi / period
    t = np.linspace(0.0, period, steps + 1)

    def v_of(tt: float, b: float) -> np.ndarray:
        return np.array([a * np.sin(w * tt), b * np.cos(2 * w * tt)])

    def zrhs(b: float):  # type: ignore[no-untyped-def]
        return lambda tt, z: ch.chained_rhs(z, v_of(tt, b))

    z_unit = _rk4(zrhs(1.0), np.zeros(4), t)
    b = d / z_unit[-1, 3]
    z = _rk4(zrhs(b), np.zeros(4), t)
    q = ch.from_chained(z)
    v = np.array([v_of(tt, b) for tt in t])
    u = ch.inputs_from_chained(z, v)

    def qrhs(tt: float, qq: np.ndarray) -> np.ndarray:
        zz = ch.to_chained(qq)
        return car.qdot(qq, ch.inputs_from_chained(zz, v_of(tt, b)))

    q_sim = _rk4(qrhs, np.zeros(4), t)
    return {"t": t, "z": z, "q": q, "v": v, "u": u, "q_sim": q_sim, "b": np.array(b)}


def run(outdir: Path, quick: bool = False) -> list[Path]:
    """Write ``parking.png`` and ``parking.npz``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    r = plan(steps=400 if quick else 2000)
    q, t = r["q"], r["t"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    ax.plot(q[:, 0], q[:, 1], label="planned (from chained form)")
    ax.plot(r["q_sim"][:, 0], r["q_sim"][:, 1], "--", label="bicycle with mapped inputs")
    for k in np.linspace(0, len(t) - 1, 12).astype(int):
        ax.arrow(q[k, 0], q[k, 1], 0.4 * np.cos(q[k, 2]), 0.4 * np.sin(q[k, 2]),
                 head_width=0.08, color="k", alpha=0.5)
    ax.plot([0, 0], [0, q[-1, 1]], "o", color="C3", label="start / goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Parallel parking: sideways displacement {q[-1, 1]:.3f} m")
    ax.legend(fontsize=8)
    ax2.plot(t, r["u"][:, 0], label="v (m/s)")
    ax2.plot(t, r["u"][:, 1], label="w steering rate (rad/s)")
    ax2.plot(t, q[:, 3], label="phi (rad)")
    ax2.plot(t, q[:, 2], label="th (rad)")
    ax2.set_xlabel("t (s)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    png = outdir / FILES[0]
    fig.savefig(png, dpi=110)
    plt.close(fig)
    npz = outdir / FILES[1]
    np.savez(npz, **r)  # type: ignore[arg-type]  # numpy's stub reads **r as allow_pickle
    return [png, npz]
