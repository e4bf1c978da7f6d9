"""A small dependency-free progress bar for long runs (written to stderr)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """``with ProgressBar(total, "label") as bar: bar.update(k)``."""

    def __init__(self, total: int, label: str = "", stream: TextIO | None = None,
                 width: int = 30) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.done = 0
        self.t0 = time.perf_counter()

    def update(self, k: int = 1) -> None:
        self.done = min(self.total, self.done + k)
        frac = self.done / self.total
        filled = int(round(frac * self.width))
        el = time.perf_counter() - self.t0
        self.stream.write(
            f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] "
            f"{100 * frac:5.1f}% {el:6.1f}s"
        )
        self.stream.flush()

    def __enter__(self) -> ProgressBar:
        self.update(0)
        return self

    def __exit__(self, *exc: object) -> None:
        self.stream.write("\n")
        self.stream.flush()
