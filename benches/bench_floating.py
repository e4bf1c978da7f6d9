"""motioncore vs Pinocchio from Python, floating base (free flyer): per call and batched.

Run (venv with motioncore built by `maturin develop --release`, plus the test extras):

    python benches/bench_floating.py            # Solo12 (12 joints) and Talos reduced (32)
    python benches/bench_floating.py --quick    # fewer repeats

Per call: median over `repeat` blocks of `number` calls each, one configuration per call,
both libraries in the same process on the same inputs (Pinocchio's model built with
`pin.JointModelFreeFlyer()`). Batch: N = 10,000 configurations in one motioncore call
(parallel, GIL released) vs a Python loop over `pin.rnea`/`pin.aba`.
"""

from __future__ import annotations

import argparse
import os
import platform
from pathlib import Path

import motioncore
import numpy as np
from _harness import erd_path, once_ms, per_call_us

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None


def bench(label: str, path: Path, number: int, repeat: int, nbatch: int) -> None:
    robot = motioncore.Robot.from_urdf(path, floating_base=True)
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if pin else None
    pd = pm.createData() if pm is not None else None
    rng = np.random.default_rng(0)
    q = robot.random_configuration(rng)
    v, a = rng.normal(size=(2, robot.nv))
    tau = robot.rnea(q, v, a)
    if pm is not None:  # the same state in Pinocchio's joint order
        names = list(pm.names)[2:]
        tree = robot.joint_names[1:]  # after the free-flyer root
        perm = np.array([tree.index(n) for n in names])
        iq, iv = np.r_[0:7, 7 + perm], np.r_[0:6, 6 + perm]
        qp, vp, ap, taup = q[iq], v[iv], a[iv], tau[iv]
    print(f"\n## {label}: {robot.n_joints - 1} joints + free flyer (nq {robot.nq}, nv {robot.nv})")
    print(f"{'call':<26}{'motioncore us':>15}{'pin us':>10}{'pin/mc':>9}")
    frame = robot.frame_names[-1]
    fid = pm.getFrameId(frame) if pm is not None else None
    rows = [
        ("rnea", robot.rnea, (q, v, a), "rnea", lambda: (qp, vp, ap)),
        ("forward_dynamics / aba", robot.forward_dynamics, (q, v, tau), "aba",
         lambda: (qp, vp, taup)),
        ("mass_matrix / crba", robot.mass_matrix, (q,), "crba", lambda: (qp,)),
        ("gravity", robot.gravity, (q,), "computeGeneralizedGravity", lambda: (qp,)),
        ("centroidal matrix / ccrba", robot.centroidal_momentum_matrix, (q,), "ccrba",
         lambda: (qp, vp)),
        ("rnea_derivatives", robot.rnea_derivatives, (q, v, a), "computeRNEADerivatives",
         lambda: (qp, vp, ap)),
        ("fd derivatives / aba", robot.forward_dynamics_derivatives, (q, v, tau),
         "computeABADerivatives", lambda: (qp, vp, taup)),
        ("frame_jacobian", lambda x: robot.frame_jacobian(x, frame), (q,),
         "computeFrameJacobian", lambda: (qp, fid, pin.LOCAL)),
    ]
    for name, f, args, pname, pargs in rows:
        mc_us = per_call_us(f, args, number, repeat)
        if pm is not None:
            pf = getattr(pin, pname)
            pin_us = per_call_us(lambda *x, pf=pf: pf(pm, pd, *x), pargs(), number, repeat)
            print(f"{name:<26}{mc_us:>15.3f}{pin_us:>10.3f}{pin_us / mc_us:>9.2f}")
        else:
            print(f"{name:<26}{mc_us:>15.3f}{'-':>10}{'-':>9}")
    mc_int = per_call_us(robot.integrate, (q, v, 0.01), number, repeat)
    if pm is not None:
        pin_int = per_call_us(lambda x, y: pin.integrate(pm, x, y), (qp, 0.01 * vp), number,
                              repeat)
        print(f"{'integrate':<26}{mc_int:>15.3f}{pin_int:>10.3f}{pin_int / mc_int:>9.2f}")
    # batch
    Q = np.array([robot.random_configuration(rng) for _ in range(nbatch)])
    V, A = rng.normal(size=(2, nbatch, robot.nv))
    mc_ms = once_ms(lambda: robot.rnea(Q, V, A))
    T = robot.rnea(Q, V, A)
    mc_aba_ms = once_ms(lambda: robot.forward_dynamics(Q, V, T))
    print(f"\nbatch of {nbatch}:")
    if pm is not None:
        Qp, Vp, Ap, Tp = Q[:, iq], V[:, iv], A[:, iv], T[:, iv]

        def loop_rnea():
            for k in range(nbatch):
                pin.rnea(pm, pd, Qp[k], Vp[k], Ap[k])

        def loop_aba():
            for k in range(nbatch):
                pin.aba(pm, pd, Qp[k], Vp[k], Tp[k])

        pin_ms = once_ms(loop_rnea, repeat=3)
        pin_aba_ms = once_ms(loop_aba, repeat=3)
        print(f"  rnea: motioncore {mc_ms:.2f} ms, Python loop over pin {pin_ms:.2f} ms, "
              f"ratio {pin_ms / mc_ms:.1f}x")
        print(f"  aba:  motioncore {mc_aba_ms:.2f} ms, Python loop over pin {pin_aba_ms:.2f} ms,"
              f" ratio {pin_aba_ms / mc_aba_ms:.1f}x")
        nd = min(nbatch, 1000)
        # a median of 21 calls: one of 5 could land in a slow minute of a shared machine
        mc_d = once_ms(lambda: robot.rnea_derivatives(Q[:nd], V[:nd], A[:nd]), repeat=21)
        mc_fd = once_ms(
            lambda: robot.forward_dynamics_derivatives(Q[:nd], V[:nd], T[:nd]), repeat=21
        )

        def loop_d():
            for k in range(nd):
                pin.computeRNEADerivatives(pm, pd, Qp[k], Vp[k], Ap[k])

        def loop_fd():
            for k in range(nd):
                pin.computeABADerivatives(pm, pd, Qp[k], Vp[k], Tp[k])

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
    for label, sub in [
        ("Solo12 (example-robot-data)", "solo_description/robots/solo12.urdf"),
        ("Talos reduced (example-robot-data)", "talos_data/robots/talos_reduced.urdf"),
    ]:
        p = erd_path(sub)
        if p is not None:
            bench(label, p, number, repeat, a.batch)


if __name__ == "__main__":
    main()
