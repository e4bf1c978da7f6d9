"""The cost of the input and result checks, from Python: one `Unicycle.step`, one
`jacobians`, a rollout of 10,000 particles x 100 steps and a `step` on 100,000 rows (best of
7). Run it with two builds (e.g. main's and a branch's) in the same shell to compare."""

import timeit

import motioncore
import motioncore.models as mm
import numpy as np


def best(f, n):
    return min(timeit.repeat(f, number=n, repeat=7)) / n


def main() -> None:
    m = mm.Unicycle()
    x, u = np.zeros(3), np.array([1.0, 0.1])
    U = np.tile(u, (100, 1))
    X = np.zeros((100_000, 3))
    print(motioncore.__file__)
    print(f"step          {best(lambda: m.step(x, u, 0.1), 20000) * 1e9:8.0f} ns")
    print(f"jacobians     {best(lambda: m.jacobians(x, u, 0.1), 20000) * 1e9:8.0f} ns")
    print(f"rollout 1e4x100 {best(lambda: m.rollout(x, U, 0.1, n=10000, seed=1), 5) * 1e3:6.2f} ms")
    print(f"step 1e5 rows {best(lambda: m.step(X, u, 0.1), 5) * 1e3:8.3f} ms")


if __name__ == "__main__":
    main()
