"""20,000,000 unicycle particle-steps (200,000 particles x 100 steps, additive noise) on a
2-worker LocalCluster vs one local call, in one run; reports the overhead per chunk.

    python benches/bench_distributed.py [--particles N] [--chunks 4 8 16]

On one machine the cluster cannot be faster than the local call (which already uses both
cores); the goal is that its overhead stays under 10 %, so that more machines are the only
way it gets faster. The result stays on the workers (a dask array); the timing includes
running every chunk, not gathering the 480 MB result to the client.
"""

from __future__ import annotations

import argparse
import time

import motioncore.distributed as md
import motioncore.models as mm
import numpy as np
from distributed import Client, LocalCluster, wait
from motioncore.noise import Additive


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=200_000)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--chunks", type=int, nargs="+", default=[2, 4, 8, 16])
    a = ap.parse_args()
    model = mm.Unicycle()
    U = np.tile([1.0, 0.3], (a.steps, 1))
    noise = Additive.diag([0.05, 0.05, 0.1])
    n, ps = a.particles, a.particles * a.steps
    model.rollout([0, 0, 0], U, 0.1, noise=noise, n=n, seed=1)
    t0 = time.perf_counter()
    model.rollout([0, 0, 0], U, 0.1, noise=noise, n=n, seed=1)
    t_local = time.perf_counter() - t0
    print(f"{ps:.1e} particle-steps; local call (2 threads): {t_local * 1e3:.1f} ms")
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        md.rollout(client, model, [0, 0, 0], U, 0.1, noise=noise, n=1000, seed=1,
                   chunk=500, progress=False)  # warm the workers up
        for k in a.chunks:
            chunk = -(-n // k)
            t0 = time.perf_counter()
            arr = md.rollout(client, model, [0, 0, 0], U, 0.1, noise=noise, n=n, seed=1,
                             chunk=chunk, progress=False)
            wait(arr)
            t = time.perf_counter() - t0
            over = (t - t_local) / t_local
            print(f"  {k:3d} chunks of {chunk:7d}: {t * 1e3:7.1f} ms, overhead "
                  f"{100 * over:+6.1f} % ({(t - t_local) / k * 1e3:+6.2f} ms per chunk)")
            del arr


if __name__ == "__main__":
    main()
