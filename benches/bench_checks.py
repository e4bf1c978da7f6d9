"""The cost of a call from Python: one `Unicycle.step`, one `jacobians`, one right-hand side
of the kinematic single-track car ("KS"), each against the cheapest thing a Python call on
numpy arrays can do, `np.add(x, x)` on the same 3-element state, timed in the same run
(ratios printed; best of 7 blocks, interleaved so that a burst of load hits every figure);
then a rollout of 10,000 particles x 100 steps and a `step` on 100,000 rows. Run it with two
builds (e.g. main's and a branch's) in the same shell to compare."""

import timeit

import motioncore
import motioncore.models as mm
import motioncore.models.ground as mg
import numpy as np


def best(f, n):
    return min(timeit.repeat(f, number=n, repeat=7)) / n


def main() -> None:
    m = mm.Unicycle()
    ks = mg.KinematicSingleTrack()
    x, u = np.zeros(3), np.array([1.0, 0.1])
    xk, uk = np.array([0.0, 0.0, 0.0, 5.0, 0.0]), np.array([0.0, 0.5])
    U = np.tile(u, (100, 1))
    X = np.zeros((100_000, 3))
    print(motioncore.__file__)
    calls = {
        "np.add(x, x)": lambda: np.add(x, x),
        "Unicycle.step": lambda: m.step(x, u, 0.1),
        "Unicycle.jacobians": lambda: m.jacobians(x, u, 0.1),
        "KS deriv": lambda: ks.deriv(xk, uk),
    }
    ns = {k: float("inf") for k in calls}
    for _ in range(7):
        for k, f in calls.items():
            ns[k] = min(ns[k], min(timeit.repeat(f, number=20000, repeat=1)) / 20000 * 1e9)
    base = ns["np.add(x, x)"]
    for k, v in ns.items():
        print(f"{k:20s} {v:8.0f} ns  {v / base:5.2f}x np.add")
    print(f"rollout 1e4x100 {best(lambda: m.rollout(x, U, 0.1, n=10000, seed=1), 5) * 1e3:6.2f} ms")
    print(f"step 1e5 rows {best(lambda: m.step(X, u, 0.1), 5) * 1e3:8.3f} ms")


if __name__ == "__main__":
    main()
