"""A Puma 560 (``RobotDynamics.preset("puma560")``: standard DH kinematics and the link
dynamics of Armstrong, Khatib & Burdick 1986, with a 0.15 m tool) tracks a joint trajectory
by computed torque (``kp = 25``, ``kd = 10``, critically damped) under joint-torque noise,
1,000 particles in one rollout (RK4, dt = 2 ms, 2 s). Writes ``puma.png`` (the end-effector
cloud at four instants over the reference path, and the joint tracking error over time:
median and 5-95 % band) and ``puma.npz``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The files :func:`run` writes into its output folder.
FILES: tuple[str, ...] = ("puma.png", "puma.npz")


def reference(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth joint trajectory ``(q, v, a)`` of shape ``(len(t), 6)``: from rest to rest
    over 2 s (``q0 + amp (1 - cos(w t))``, ``w = pi / 2``)."""
    amp = np.array([0.5, 0.3, -0.4, 0.6, 0.4, 0.8])
    q0 = np.array([0.0, 0.6, -2.4, 0.0, 0.4, 0.0])
    w = np.pi / 2.0
    s, c = np.sin(w * t)[:, None], np.cos(w * t)[:, None]
    return q0 + amp * (1 - c), amp * w * s, amp * w * w * c


def run(outdir: Path, quick: bool = False) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motioncore import Robot
    from motioncore import config as cfg
    from motioncore.models import RobotDynamics
    from motioncore.noise import Disturbance

    outdir = Path(outdir)
    preset = cfg.load_toml(RobotDynamics.presets()["puma560"]).config.toml_params()
    # a 0.15 m tool along the last joint axis, so that the wrist's motion shows
    tool_pose = np.eye(4)
    tool_pose[2, 3] = 0.15
    robot = Robot.from_dh(preset["dh"], tool=tool_pose)
    model = RobotDynamics(robot, integrator="rk4", controller="computed_torque",
                          kp=[25.0] * 6, kd=[10.0] * 6)
    n = 200 if quick else 1000
    dt, steps = 2e-3, 1000
    t = np.arange(steps + 1) * dt
    qr, vr, ar = reference(t)
    U = model.reference(qr[:-1], vr[:-1], ar[:-1])
    # torque noise (N m), scaled to each joint's inertia (the wrist's is 1000x smaller)
    noise = Disturbance.diag(np.array([4.0, 4.0, 1.5, 0.002, 0.002, 0.0005]) ** 2)
    X = model.rollout(model.state(qr[0], vr[0]), U, dt, noise=noise, n=n, seed=560)
    err = np.linalg.norm(X[:, :, :6] - qr[None], axis=2)  # (N, T+1), rad
    tool = robot.frame_names.index("tool")
    ref_path = robot.forward_kinematics(qr[::10])[:, tool, :3, 3]
    snaps = [250, 500, 750, 1000]
    clouds = robot.forward_kinematics(X[:, snaps, :6].reshape(-1, 6))[:, tool, :3, 3]
    clouds = clouds.reshape(n, len(snaps), 3)

    fig = plt.figure(figsize=(12, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(*ref_path.T, "--", color="0.4", label="reference")
    for k, s in enumerate(snaps):
        ax.scatter(*clouds[:, k].T, s=2, alpha=0.4, label=f"t = {t[s]:.1f} s")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"Puma 560 end effector, {n} particles (computed torque)")
    ax.legend(loc="upper left", fontsize=8, markerscale=4)
    ax2 = fig.add_subplot(1, 2, 2)
    lo, med, hi = np.percentile(err, [5, 50, 95], axis=0)
    ax2.fill_between(t, lo * 1e3, hi * 1e3, alpha=0.3, label="5-95 %")
    ax2.plot(t, med * 1e3, label="median")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("|q - q_ref| (mrad)")
    ax2.set_title("joint tracking error under torque noise")
    ax2.legend()
    fig.tight_layout()
    png = outdir / FILES[0]
    fig.savefig(png, dpi=110)
    plt.close(fig)
    npz = outdir / FILES[1]
    np.savez_compressed(npz, t=t, q_ref=qr, error=err, end_effector=clouds,
                        snapshot_steps=np.array(snaps), reference_path=ref_path)
    return [png, npz]
