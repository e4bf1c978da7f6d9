"""motioncore: robot motion models and rigid-body dynamics with a fast Rust core."""

from motioncore import _core
from motioncore.dynamics import DHRow, Robot

__version__: str = _core.__version__

__all__ = ["DHRow", "Robot", "__version__"]
