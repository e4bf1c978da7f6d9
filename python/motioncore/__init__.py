"""motioncore: robot motion models and rigid-body dynamics with a fast Rust core."""

from motioncore import _core
from motioncore import models as _models  # noqa: F401  (before linear, which subclasses it)
from motioncore.dynamics import DHRow, FloatingRobot, Robot
from motioncore.linear import discretize

__version__: str = _core.__version__

__all__ = ["DHRow", "FloatingRobot", "Robot", "__version__", "discretize"]
