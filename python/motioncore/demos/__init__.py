"""Figures and data written by ``motioncore demo``.

Each demo is a module of this package with a tuple ``FILES`` of the file names it writes
and a function ``run(outdir: Path, quick: bool) -> list[Path]`` that writes them into
``outdir`` and returns their paths. ``DEMOS`` lists the modules in the order
``motioncore demo`` runs them; to add one, write the module and add its name here.
"""

from __future__ import annotations

import importlib

DEMOS: list[str] = ["two_wheeled", "auv", "quadrotor", "gait", "parking"]


def expected_files() -> list[str]:
    """Every file name ``motioncore demo`` promises to write, in the order it writes them."""
    return [f for name in DEMOS for f in importlib.import_module(f"{__name__}.{name}").FILES]
