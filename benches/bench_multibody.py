"""motioncore vs Pinocchio from Python: per call and batched rigid-body dynamics.

Run (venv with motioncore built by `maturin develop --release`, plus the test extras):

    python benches/bench_multibody.py            # Panda (9 joints) and Talos reduced (32)
    python benches/bench_multibody.py --quick    # fewer repeats

Per call: median over `repeat` blocks of `number` calls each, one configuration per call,
both libraries in the same process on the same inputs. Batch: N = 10,000 configurations in
one motioncore call (parallel, GIL released) vs a Python loop over `pin.rnea`/`pin.aba`
and over `pin.computeRNEADerivatives` / `pin.computeABADerivatives` (N = 1,000 for those).
"""

from __future__ import annotations

import argparse
import os
import platform

import motioncore
import numpy as np
from _harness import erd_path, once_ms, per_call_us

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None


def chain_urdf(n: int) -> str:
    """A 32-joint chain, used when Talos is not installed."""
    links = ['<link name="base"/>']
    joints = []
    for i in range(n):
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="0.05 0.01 0.1"/><mass value="1.0"/>'
            '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>'
        )
        parent = "base" if i == 0 else f"l{i - 1}"
        axis = ["1 0 0", "0 1 0", "0 0 1"][i % 3]
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.2" rpy="0.1 0 0"/><axis xyz="{axis}"/>'
            '<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>'
        )
    return '<robot name="chain32">' + "".join(links) + "".join(joints) + "</robot>"


def bench(label: str, robot: motioncore.Robot, pm, number: int, repeat: int, nbatch: int):
    n = robot.nv
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-1, 1, (3, n))
    pd = pm.createData() if pm is not None else None
    tau = robot.rnea(q, qd, qdd)
    print(f"\n## {label}: {n} joints")
    print(f"{'call':<22}{'motioncore us':>15}{'pin us':>10}{'pin/mc':>9}")
    frame = robot.frame_names[-1]
    fid = pm.getFrameId(frame) if pm is not None and pm.existFrame(frame) else None
    rows = [
        ("rnea", robot.rnea, (q, qd, qdd), "rnea", (q, qd, qdd)),
        ("mass_matrix / crba", robot.mass_matrix, (q,), "crba", (q,)),
        ("forward_dynamics / aba", robot.forward_dynamics, (q, qd, tau), "aba", (q, qd, tau)),
        ("gravity", robot.gravity, (q,), "computeGeneralizedGravity", (q,)),
        ("rnea_derivatives", robot.rnea_derivatives, (q, qd, qdd), "computeRNEADerivatives",
         (q, qd, qdd)),
        ("fd derivatives / aba", robot.forward_dynamics_derivatives, (q, qd, tau),
         "computeABADerivatives", (q, qd, tau)),
        ("frame_jacobian", lambda x: robot.frame_jacobian(x, frame), (q,),
         "computeFrameJacobian", (q, fid, pin.LOCAL) if pin else ()),
    ]
    for name, f, args, pname, pargs in rows:
        mc_us = per_call_us(f, args, number, repeat)
        if pm is not None and (pname != "computeFrameJacobian" or fid is not None):
            pf = getattr(pin, pname)
            pin_us = per_call_us(lambda *a, pf=pf: pf(pm, pd, *a), pargs, number, repeat)
            print(f"{name:<22}{mc_us:>15.3f}{pin_us:>10.3f}{pin_us / mc_us:>9.2f}")
        else:
            print(f"{name:<22}{mc_us:>15.3f}{'-':>10}{'-':>9}")
    # batch
    Q, QD, QDD = rng.uniform(-1, 1, (3, nbatch, n))
    out = np.empty((nbatch, n))
    mc_ms = once_ms(lambda: robot.rnea(Q, QD, QDD, out=out))
    mc_aba_ms = once_ms(lambda: robot.forward_dynamics(Q, QD, out, out=np.empty((nbatch, n))))
    print(f"\nbatch of {nbatch}:")
    if pm is not None:

        def loop_rnea():
            for k in range(nbatch):
                pin.rnea(pm, pd, Q[k], QD[k], QDD[k])

        def loop_aba():
            for k in range(nbatch):
                pin.aba(pm, pd, Q[k], QD[k], out[k])

        pin_ms = once_ms(loop_rnea, repeat=3)
        pin_aba_ms = once_ms(loop_aba, repeat=3)
        print(
            f"  rnea: motioncore {mc_ms:.2f} ms, Python loop over pin {pin_ms:.2f} ms, "
            f"ratio {pin_ms / mc_ms:.1f}x"
        )
        print(
            f"  aba:  motioncore {mc_aba_ms:.2f} ms, Python loop over pin {pin_aba_ms:.2f} ms, "
            f"ratio {pin_aba_ms / mc_aba_ms:.1f}x"
        )
        nd = min(nbatch, 1000)
        # a median of 21 calls: one of 5 could land in a slow minute of a shared machine
        mc_d = once_ms(lambda: robot.rnea_derivatives(Q[:nd], QD[:nd], QDD[:nd]), repeat=21)
        mc_fd = once_ms(
            lambda: robot.forward_dynamics_derivatives(Q[:nd], QD[:nd], out[:nd]), repeat=21
        )

        def loop_d():
            for k in range(nd):
                pin.computeRNEADerivatives(pm, pd, Q[k], QD[k], QDD[k])

        def loop_fd():
            for k in range(nd):
                pin.computeABADerivatives(pm, pd, Q[k], QD[k], out[k])

        pin_d, pin_fd = once_ms(loop_d, repeat=3), once_ms(loop_fd, repeat=3)
        print(f"  rnea_derivatives ({nd}): motioncore {mc_d:.2f} ms, Python loop over pin "
              f"{pin_d:.2f} ms, ratio {pin_d / mc_d:.1f}x")
        print(f"  aba derivatives ({nd}):  motioncore {mc_fd:.2f} ms, Python loop over pin "
              f"{pin_fd:.2f} ms, ratio {pin_fd / mc_fd:.1f}x")
    else:
        print(f"  rnea: motioncore {mc_ms:.2f} ms; aba {mc_aba_ms:.2f} ms (pin not installed)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--batch", type=int, default=10_000)
    a = ap.parse_args()
    number, repeat = (500, 7) if a.quick else (5000, 21)
    print(
        f"motioncore {motioncore.__version__}, pin {pin.__version__ if pin else '-'}, "
        f"numpy {np.__version__}, python {platform.python_version()}, "
        f"{os.cpu_count()} cpus"
    )
    panda = erd_path("panda_description/urdf/panda.urdf")
    talos = erd_path("talos_data/robots/talos_reduced.urdf")
    if panda is not None:
        bench(
            "Panda (example-robot-data, fingers included)",
            motioncore.Robot.from_urdf(panda),
            pin.buildModelFromUrdf(str(panda)) if pin else None,
            number,
            repeat,
            a.batch,
        )
    if talos is not None:
        bench(
            "Talos reduced (example-robot-data, fixed base)",
            motioncore.Robot.from_urdf(talos),
            pin.buildModelFromUrdf(str(talos)) if pin else None,
            number,
            repeat,
            a.batch,
        )
    else:
        text = chain_urdf(32)
        bench(
            "32-joint chain",
            motioncore.Robot.from_urdf_string(text),
            pin.buildModelFromXML(text) if pin else None,
            number,
            repeat,
            a.batch,
        )


if __name__ == "__main__":
    main()
