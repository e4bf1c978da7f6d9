"""motioncore: robot motion models and rigid-body dynamics with a fast Rust core."""

from motioncore import _core
from motioncore import errors as errors
from motioncore import models as _models  # noqa: F401  (before linear, which subclasses it)
from motioncore.dynamics import DHRow, Robot
from motioncore.linear import discretize

__version__: str = _core.__version__


def set_num_threads(n: int) -> None:
    """Run every later batched call (rollouts, dynamics batches, samplers) on ``n``
    threads; ``0`` restores the default, one thread per core (or ``RAYON_NUM_THREADS``).

    A process that shares the machine, e.g. one of several Dask workers, should use only
    its own share (:mod:`motioncore.distributed` does this on its workers). Results do not
    depend on the number of threads.
    """
    _core.set_num_threads(n)


def get_num_threads() -> int:
    """The number of threads batched calls run on."""
    return _core.get_num_threads()


__all__ = ["DHRow", "Robot", "__version__", "discretize", "get_num_threads",
           "set_num_threads"]
