"""Robot rollouts: 1,000 Panda trajectories of 1,000 steps (dt = 1 ms) under constant random
joint torques, gravity on; motioncore's RobotDynamics rollout (semi-implicit Euler, and RK4
beside it) vs MuJoCo's own multithreaded `mujoco.rollout` on the same model (semi-implicit
Euler, its default integrator; contacts, limits, the fingers' mimic equality, damping and
armature off) vs a Python loop over `pin.aba` with semi-implicit Euler (100 trajectories,
scaled). All in one run, on the same torques; prints steps per second and the ratios.

    python benches/bench_robot_model.py            # N = 1000, T = 1000
    python benches/bench_robot_model.py --quick    # N = 100, T = 200
"""

from __future__ import annotations

import argparse
import os
import re

import motioncore as mc
import numpy as np
from _harness import erd_path, once_ms
from motioncore.models import RobotDynamics


def mujoco_model(path):
    import mujoco

    text = re.sub(r"<visual>.*?</visual>|<collision>.*?</collision>", "", path.read_text(),
                  flags=re.S)
    text = text.replace("</robot>", '<mujoco><compiler discardvisual="true" '
                        'fusestatic="false" balanceinertia="false" inertiafromgeom="false"/>'
                        "</mujoco></robot>")
    m = mujoco.MjModel.from_xml_string(text)
    m.opt.disableflags |= (mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_LIMIT
                           | mujoco.mjtDisableBit.mjDSBL_EQUALITY)
    m.dof_damping[:] = 0.0
    m.dof_armature[:] = 0.0
    m.opt.timestep = 1e-3
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    return m


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    n, steps, repeat = (100, 200, 2) if args.quick else (1000, 1000, 3)
    path = erd_path("panda_description/urdf/panda.urdf")
    if path is None:
        raise SystemExit("needs example-robot-data (a test extra)")
    robot = mc.Robot.from_urdf(path)
    rng = np.random.default_rng(0)
    q0 = rng.uniform(-0.5, 0.5, (n, robot.nv))
    v0 = np.zeros((n, robot.nv))
    tau = rng.uniform(-2, 2, (n, robot.nv))
    x0 = np.concatenate([q0, v0], axis=1)
    U = np.ascontiguousarray(np.repeat(tau[:, None, :], steps, axis=1))  # (N, T, nv)
    total = n * steps
    print(f"Panda, N = {n} rollouts x T = {steps} steps, dt = 1 ms, threads = "
          f"{mc.get_num_threads()} ({os.cpu_count()} cores)")
    rows = {}
    for integ in ("semi_implicit_euler", "rk4"):
        model = RobotDynamics(robot, integrator=integ)
        out = np.empty((n, steps + 1, 2 * robot.nv))
        t = once_ms(lambda: model.rollout(x0, U, 1e-3, out=out), repeat) / 1e3  # noqa: B023
        rows[f"motioncore {integ}"] = total / t
    try:
        import mujoco
        from mujoco import rollout as mjr

        mj = mujoco_model(path)
        nthread = mc.get_num_threads()
        datas = [mujoco.MjData(mj) for _ in range(nthread)]
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        nstate = mujoco.mj_stateSize(mj, spec)
        init = np.zeros((n, nstate))
        d = datas[0]
        for i in range(n):
            d.qpos[:], d.qvel[:] = q0[i], v0[i]
            mujoco.mj_getState(mj, d, init[i], spec)
        ctrl_spec = mujoco.mjtState.mjSTATE_QFRC_APPLIED
        state = np.empty((n, steps, nstate))
        t = once_ms(lambda: mjr.rollout(mj, datas, init, U, control_spec=ctrl_spec,
                                        state=state, persistent_pool=True), repeat) / 1e3
        rows[f"mujoco.rollout ({nthread} threads)"] = total / t
        # the same numbers? (MuJoCo's state starts after the first step)
        X = RobotDynamics(robot).rollout(x0[:4], U[:4], 1e-3)
        qpos = state[:4, :, 1:1 + robot.nv]
        print(f"  max |q_motioncore - q_mujoco| over 4 trajectories: "
              f"{np.abs(X[:, 1:, :robot.nv] - qpos).max():.1e}")
    except ImportError:
        print("  (mujoco not installed)")
    try:
        import pinocchio as pin

        pm = pin.buildModelFromUrdf(str(path))
        pdd = pm.createData()
        m_loop = max(1, n // 10)

        def loop() -> None:
            for i in range(m_loop):
                q, v, ti = q0[i].copy(), v0[i].copy(), tau[i]
                for _ in range(steps):
                    a = pin.aba(pm, pdd, q, v, ti)
                    v = v + 1e-3 * a
                    q = q + 1e-3 * v

        rows["Python loop over pin.aba"] = m_loop * steps / (once_ms(loop, 1) / 1e3)
    except ImportError:
        print("  (pinocchio not installed)")
    base = rows["motioncore semi_implicit_euler"]
    print(f"  {'':38s} {'steps/s':>12s} {'us/step':>9s} {'motioncore SIE is':>20s}")
    for k, v in rows.items():
        print(f"  {k:38s} {v:12.3e} {1e6 / v:9.3f} {base / v:17.1f}x")


if __name__ == "__main__":
    main()
