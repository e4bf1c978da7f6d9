"""A Crazyflie-class quadrotor (``Quadrotor.preset("crazyflie")`` with collective thrust and
body-moment inputs through the mixing matrix) flying a figure-of-eight at 1 m altitude
under a geometric SE(3) tracking controller (Lee, Leok and McClamroch 2010, NED form),
one ``step`` per 2 ms. Writes ``quadrotor.png`` (3-D path with the reference, roll /
pitch / yaw and the rotor thrusts over time, with the thrust limit) and ``quadrotor.npz``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The files :func:`run` writes into its output folder.
FILES: tuple[str, ...] = ("quadrotor.png", "quadrotor.npz")


def _reference(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # Figure-of-eight in the north-east plane at altitude 1 m (p_d = -1), period 8 s.
    w = 2 * np.pi / 8.0
    p = np.array([0.8 * np.sin(w * t), 0.4 * np.sin(2 * w * t), -1.0])
    v = np.array([0.8 * w * np.cos(w * t), 0.8 * w * np.cos(2 * w * t), 0.0])
    a = np.array([-0.8 * w**2 * np.sin(w * t), -1.6 * w**2 * np.sin(2 * w * t), 0.0])
    return p, v, a


def _controller(quad, x, t, g=9.81):
    from motioncore.models.aerial import rotation_from_quat

    pr, vr, ar = _reference(t)
    a_des = ar + 6.0 * (pr - x[:3]) + 4.0 * (vr - x[3:6])
    f = quad.mass * (a_des - np.array([0.0, 0.0, g]))  # = -T b3
    r = rotation_from_quat(x[6:10])
    thrust = -f @ r[:, 2]
    b3 = -f / np.linalg.norm(f)
    b2 = np.cross(b3, [1.0, 0.0, 0.0])
    b2 /= np.linalg.norm(b2)
    rd = np.column_stack([np.cross(b2, b3), b2, b3])
    e = 0.5 * (rd.T @ r - r.T @ rd)
    e_r = np.array([e[2, 1], e[0, 2], e[1, 0]])
    w = x[10:13]
    jm = quad.inertia
    m = jm @ (-400.0 * e_r - 40.0 * w) + np.cross(w, jm @ w)
    return np.concatenate([[thrust], m])


def run(outdir: Path, quick: bool) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motioncore import config as cfg
    from motioncore.models import Quadrotor
    from motioncore.models.aerial import euler_from_quat

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    base = Quadrotor.preset("crazyflie")
    quad = Quadrotor(cfg.replace(base.config, inputs="wrench"), integrator="rk4")
    dt = 0.002
    t_end = 4.0 if quick else 8.0
    steps = int(round(t_end / dt))
    x = quad.hover_state([0.0, 0.0, -1.0])
    xs, us, sats = [x], [], []
    for k in range(steps):
        u = _controller(quad, x, k * dt)
        u, flag = quad.saturate(u)
        us.append(quad.unmix(u))
        sats.append(flag)
        x = quad.step(x, u, dt)
        xs.append(x)
    xs_a = np.array(xs)
    t = np.arange(steps + 1) * dt
    ref = np.array([_reference(tk)[0] for tk in t])
    eul = np.degrees(euler_from_quat(xs_a[:, 6:10]))

    fig = plt.figure(figsize=(14, 5))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    ax.plot(ref[:, 1], ref[:, 0], -ref[:, 2], "--", color="0.6", label="reference")
    ax.plot(xs_a[:, 1], xs_a[:, 0], -xs_a[:, 2], color="tab:blue", label="quadrotor")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_zlabel("altitude -p_d (m)", labelpad=10)
    ax.set_zlim(0.9, 1.1)
    ax.set_title("Crazyflie figure-of-eight (SE(3) control)")
    ax.legend(loc="upper left", fontsize=8)
    ax2 = fig.add_subplot(1, 3, 2)
    for i, n in enumerate(("roll", "pitch", "yaw")):
        ax2.plot(t, eul[:, i], label=n)
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("angle (deg), ZYX")
    ax2.set_title("attitude")
    ax2.legend()
    ax3 = fig.add_subplot(1, 3, 3)
    ua = np.array(us)
    for i in range(4):
        ax3.plot(t[1:], ua[:, i] * 1e3, lw=0.8, label=f"T{i + 1}")
    tmax = quad.k_f * float(quad.config.rotor_speed_max) ** 2  # type: ignore[attr-defined]
    ax3.axhline(tmax * 1e3, color="k", ls=":", label="limit")
    ax3.set_xlabel("t (s)")
    ax3.set_ylabel("rotor thrust (mN)")
    ax3.set_title(f"rotor thrusts ({int(np.array(sats).any(axis=1).sum())} saturated steps)")
    ax3.legend(fontsize=8)
    fig.subplots_adjust(left=0.02, right=0.98, wspace=0.4, bottom=0.12)
    png = outdir / FILES[0]
    fig.savefig(png, dpi=110)
    plt.close(fig)
    npz = outdir / FILES[1]
    np.savez(npz, t=t, x=xs_a, thrusts=ua, reference=ref)
    return [png, npz]
