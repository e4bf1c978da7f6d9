"""Figures and data written by ``motioncore demo``.

Each demo is a module of this package with a function ``run(outdir: Path, quick: bool) ->
list[Path]`` that writes its files into ``outdir`` and returns their paths. ``DEMOS`` lists
them in the order ``motioncore demo`` runs them; to add one, write the module and add its
name here.
"""

DEMOS: list[str] = ["two_wheeled", "auv", "quadrotor", "gait", "parking", "puma"]
