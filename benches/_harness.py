"""Timing helpers shared by the Python benchmarks (not a benchmark itself)."""

from __future__ import annotations

import statistics
import time
from importlib import metadata
from pathlib import Path


def erd_path(sub: str) -> Path | None:
    """A robot file of the installed ``example-robot-data`` (a test extra), or None."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        return None
    p = Path(str(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{sub}")))
    return p if p.exists() else None


def per_call_us(f, args, number: int, repeat: int) -> float:
    """Microseconds per call of ``f(*args)``: the median over ``repeat`` blocks of
    ``number`` calls each, after a warm-up of ``number / 10`` calls."""
    for _ in range(number // 10 + 1):
        f(*args)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f(*args)
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times) * 1e6


def once_ms(f, repeat: int = 5) -> float:
    """Milliseconds of one call of ``f()``: the median of ``repeat`` runs after one
    untimed run."""
    f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3
