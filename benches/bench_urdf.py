"""Loading URDF files: motioncore vs Pinocchio from Python, on every URDF of example-robot-data.

Run (venv with motioncore built by `maturin develop --release`, plus the test extras):

    python benches/bench_urdf.py

Both libraries load the same files from disk in the same process: `Robot.from_urdf(path)`
(read, parse, check, build the tree) vs `pin.buildModelFromUrdf(path)`. Files either library
refuses are left out of both sums. Then the largest file alone, median of 20 loads.
"""

from __future__ import annotations

import statistics
import time

import motioncore
from _harness import erd_path

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None


def _ms(f, path, repeat: int) -> float:
    f(path)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f(path)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main() -> None:
    root = erd_path("")
    if root is None or pin is None:
        print("needs example-robot-data and pinocchio")
        return
    ours = motioncore.Robot.from_urdf

    def theirs(p):
        return pin.buildModelFromUrdf(str(p))

    files = []
    for p in sorted(root.rglob("*.urdf")):
        try:
            ours(p, allow_indefinite_inertia=True)
            theirs(p)
        except Exception:  # noqa: BLE001 - a refusal leaves the file out of the sums
            continue
        files.append(p)
    t_ours = sum(_ms(lambda q: ours(q, allow_indefinite_inertia=True), p, 5) for p in files)
    t_pin = sum(_ms(theirs, p, 5) for p in files)
    print(f"{len(files)} files, each the median of 5 loads, summed:")
    print(f"  motioncore {t_ours:8.2f} ms   pinocchio {t_pin:8.2f} ms   "
          f"ratio {t_pin / t_ours:.1f}x")
    big = max(files, key=lambda p: p.stat().st_size)
    a = _ms(lambda q: ours(q, allow_indefinite_inertia=True), big, 20)
    b = _ms(theirs, big, 20)
    print(f"largest: {big.relative_to(root)} ({big.stat().st_size} bytes), median of 20:")
    print(f"  motioncore {a:8.2f} ms   pinocchio {b:8.2f} ms   ratio {b / a:.1f}x")


if __name__ == "__main__":
    main()
