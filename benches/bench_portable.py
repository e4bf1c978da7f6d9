"""The portable wheel's run-time SIMD dispatch against a build for this CPU.

    python benches/bench_portable.py --native PYTHON [--rounds 3] [--quick]

Times, in one run, each workload from (a) this interpreter's motioncore (the portable
wheel) with automatic dispatch, (b) the same with ``MOTIONCORE_SIMD=scalar`` (the portable
fallback), (c) ``PYTHON``'s motioncore, an environment with a ``target-cpu=native`` build
made for this comparison only, e.g.::

    RUSTFLAGS="-C target-cpu=native -C target-feature=-prefer-256-bit" \\
        CARGO_TARGET_DIR=target/native maturin build --release --out /tmp/native-dist
    python -m venv /tmp/venv-native && /tmp/venv-native/bin/pip install /tmp/native-dist/*.whl

Each configuration runs in its own process (the SIMD level is chosen once per process);
the processes take turns, ``--rounds`` times, and each figure is the best over rounds of
the median of a few calls (after one untimed call), so that a busy machine slows all three
alike. Workloads: the noisy unicycle rollout (1e6 particles x 100 steps, additive and
speed/heading noise, into a preallocated output), batched Panda RNEA and ABA (10,000
rows), 10,000 quadrotors x 1,000 RK4 steps (10 calls of 100 steps) and 100,000
single-track cars x 200 RK4 steps (10 calls of 20 steps).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

WORKLOADS = [
    "unicycle additive 1e6 x 100",
    "unicycle speed/heading 1e6 x 100",
    "Panda rnea 10,000 rows",
    "Panda aba 10,000 rows",
    "quadrotor 10,000 x 1,000 RK4",
    "single-track 100,000 x 200 RK4",
]


def worker(quick: bool) -> None:
    import motioncore as mc
    import motioncore.models as mm
    import numpy as np
    from _harness import erd_path, once_ms
    from bench_vehicles6dof import batch_case
    from motioncore.noise import Additive, Disturbance

    # A build from before the run-time dispatch has no simd_level().
    level = getattr(mc, "simd_level", lambda: "compile-time")()
    res: dict[str, float] = {"level": level}  # type: ignore[dict-item]
    rng = np.random.default_rng(0)
    scale = 10 if quick else 1

    n, t, dt = 1_000_000 // scale, 100, 0.1
    uni = mm.Unicycle()
    U = np.tile([1.0, 0.3], (t, 1))
    out = np.zeros((n, t + 1, 3))
    for name, noise in (("unicycle additive 1e6 x 100", Additive.diag([0.05, 0.05, 0.1])),
                        ("unicycle speed/heading 1e6 x 100",
                         Disturbance.diag([0.001, 0.0005]))):
        res[name] = once_ms(lambda: uni.rollout(np.zeros(3), U, dt, noise=noise, n=n, seed=1,
                                                out=out), 3)
    out = np.empty(0)  # frees the 2.4 GB

    panda = erd_path("panda_description/urdf/panda.urdf")
    if panda is not None:
        robot = mc.Robot.from_urdf(str(panda))
        rows = 10_000
        Q, QD, QDD = rng.uniform(-1, 1, (3, rows, robot.nv))
        tau = np.empty((rows, robot.nv))
        qdd = np.empty((rows, robot.nv))
        res["Panda rnea 10,000 rows"] = once_ms(lambda: robot.rnea(Q, QD, QDD, out=tau), 21)
        res["Panda aba 10,000 rows"] = once_ms(
            lambda: robot.forward_dynamics(Q, QD, tau, out=qdd), 21)

    _, _, _, quad_run = batch_case(n=10_000 // scale)
    res["quadrotor 10,000 x 1,000 RK4"] = once_ms(quad_run, 3)

    st = mm.SingleTrack.preset("bmw_320i")
    nc, steps, block = 100_000 // scale, 200, 20
    x0 = np.zeros((nc, 7))
    x0[:, 2] = rng.uniform(-0.05, 0.05, nc)
    x0[:, 3] = rng.uniform(5.0, 30.0, nc)
    Ub = np.tile([0.02, 0.5], (block, 1))
    sout = np.empty((nc, block + 1, 7))

    def cars() -> None:
        x = x0
        for _ in range(steps // block):
            st.rollout(x, Ub, 0.01, seed=0, out=sout)
            x = sout[:, -1].copy()

    res["single-track 100,000 x 200 RK4"] = once_ms(cars, 3)
    print(json.dumps(res))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--native", required=True, help="python of a target-cpu=native build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="a tenth of the particles")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        worker(a.quick)
        return
    configs = {
        "(a) portable, auto": (sys.executable, {}),
        "(b) portable, scalar": (sys.executable, {"MOTIONCORE_SIMD": "scalar"}),
        "(c) target-cpu=native": (a.native, {}),
    }
    best_s: dict[str, dict[str, float]] = {c: {} for c in configs}
    levels: dict[str, str] = {}
    for r in range(a.rounds):
        for c, (py, extra) in configs.items():
            env = dict(os.environ)
            env.pop("MOTIONCORE_SIMD", None)
            env.update(extra)
            args = [py, __file__, "--native", a.native, "--worker"] + (["--quick"] * a.quick)
            p = subprocess.run(args, env=env, capture_output=True, text=True, check=True,
                               cwd=str(Path(__file__).resolve().parent))
            got = json.loads(p.stdout.strip().splitlines()[-1])
            levels[c] = got.pop("level")
            for k, v in got.items():
                best_s[c][k] = min(v, best_s[c].get(k, float("inf")))
            print(f"round {r + 1}: {c} done", file=sys.stderr)
    names = list(configs)
    print(f"load average at the end: {os.getloadavg()[0]:.1f}; levels: "
          + ", ".join(f"{c}: {levels[c]}" for c in names))
    print("| workload | " + " | ".join(names) + " | (a) / (c) | (b) / (a) |")
    print("| --- |" + " --- |" * (len(names) + 2))
    for w in WORKLOADS:
        if w not in best_s[names[0]]:
            continue
        t = [best_s[c][w] for c in names]
        print(f"| {w} | " + " | ".join(f"{v:.1f} ms" for v in t)
              + f" | {t[0] / t[2]:.2f} | {t[1] / t[0]:.2f} |")


if __name__ == "__main__":
    main()
