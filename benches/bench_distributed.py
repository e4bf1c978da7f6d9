"""20,000,000 unicycle particle-steps (200,000 particles x 100 steps, additive noise) on a
2-worker LocalCluster vs one local call, in one run; reports the overhead per chunk.

    python benches/bench_distributed.py [--particles N] [--chunks 4 8 16] [--repeat 5]

On one machine the cluster cannot be faster than the local call (which already uses both
cores); the goal is that its overhead stays under 10 %, so that more machines are the only
way it gets faster. The result stays on the workers (a dask array); the timing includes
running every chunk, not gathering the 480 MB result to the client.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import motioncore.distributed as md
import motioncore.models as mm
import numpy as np
from distributed import Client, LocalCluster, get_task_stream, wait
from motioncore.noise import Additive


def timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def best_of(k: int, f) -> float:
    """The shortest of ``k`` wall-clock runs of ``f()`` (the machine is shared: the minimum
    is the run least disturbed by other processes, for both sides alike)."""
    return min(timed(f) for _ in range(k))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=200_000)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--chunks", type=int, nargs="+", default=[2, 4, 8, 16])
    ap.add_argument("--repeat", type=int, default=5, help="runs per case; the best is kept")
    a = ap.parse_args()
    model = mm.Unicycle()
    U = np.tile([1.0, 0.3], (a.steps, 1))
    noise = Additive.diag([0.05, 0.05, 0.1])
    n, ps = a.particles, a.particles * a.steps

    def local() -> Any:
        return model.rollout([0, 0, 0], U, 0.1, noise=noise, n=n, seed=1)

    local()
    t_local = best_of(a.repeat, local)
    print(f"{ps:.1e} particle-steps; local call (2 threads): {t_local * 1e3:.1f} ms "
          f"(best of {a.repeat})")
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        md.rollout(client, model, [0, 0, 0], U, 0.1, noise=noise, n=1000, seed=1,
                   chunk=500, progress=False)  # warm the workers up
        for k in a.chunks:
            chunk = -(-n // k)

            def run() -> Any:
                arr = md.rollout(client, model, [0, 0, 0], U, 0.1, noise=noise, n=n, seed=1,
                                 chunk=chunk, progress=False)
                wait(arr)
                return arr

            # The same protocol on both sides: one untimed run of the full size first
            # (it also lets the workers' memory grow to the size of their results), then
            # local and cluster runs in alternation, so that both see the same state of
            # the machine (on this VM the cost of touching fresh memory drifts by 2x from
            # minute to minute; a best-of taken minutes apart compares two machines).
            del_arr = run()
            del del_arr
            time.sleep(0.05)
            runs, locals_, pairs = [], [], []
            for _ in range(a.repeat):
                tl = timed(local)
                with get_task_stream(client) as ts:
                    t0 = time.perf_counter()
                    arr = run()
                    td = time.perf_counter() - t0
                    runs.append((td, ts.data))
                # Release the result outside the timed region, and let that message go
                # out (the client batches its messages to the scheduler 10 ms apart).
                del arr
                time.sleep(0.05)
                locals_.append(tl)
                pairs.append((td - tl) / tl)
            t, tasks = min(runs, key=lambda r: r[0])
            # In the best run: the busiest worker's time inside its tasks (the rollouts
            # themselves); the rest of the wall-clock time is scheduling and messaging.
            busy: dict[str, float] = {}
            for task in tasks:
                busy[task["worker"]] = busy.get(task["worker"], 0.0) + sum(
                    ss["stop"] - ss["start"] for ss in task["startstops"]
                    if ss["action"] == "compute")
            work = max(busy.values())
            tl = min(locals_)
            over = (t - tl) / tl
            print(f"  {k:3d} chunks of {chunk:7d}: {t * 1e3:7.1f} ms vs local {tl * 1e3:6.1f} "
                  f"ms (best of {a.repeat} each), overhead {100 * over:+6.1f} % "
                  f"({(t - tl) / k * 1e3:+6.2f} ms per chunk), median of the {a.repeat} "
                  f"pairs {100 * statistics.median(pairs):+6.1f} %; busiest worker "
                  f"computing {work * 1e3:6.1f} ms, scheduling {(t - work) * 1e3:5.1f} ms")


if __name__ == "__main__":
    main()
