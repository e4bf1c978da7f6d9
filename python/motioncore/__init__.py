"""motioncore: robot motion models and rigid-body dynamics with a fast Rust core."""

from motioncore import _core
from motioncore.dynamics import DHRow, Robot  # noqa: F401

__version__: str = _core.__version__

__all__ = ["__version__"]
