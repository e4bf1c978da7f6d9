"""motioncore: robot motion models and rigid-body dynamics with a fast Rust core."""

from motioncore import _core
from motioncore import errors as errors
from motioncore import models as models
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


def simd_level() -> str:
    """The vector instructions the batched kernels use in this process: ``"avx512"``
    (x86-64-v4), ``"avx2"`` (x86-64-v3: AVX2 and FMA) or ``"scalar"`` (the baseline
    instructions: SSE2 on x86-64, and every CPU that is not x86-64).

    Chosen once per process as the widest the CPU supports; the environment variable
    ``MOTIONCORE_SIMD`` (``scalar``, ``avx2`` or ``avx512``), read once at the first
    batched call or call of this function, caps it, e.g. for benchmarks. ``"avx2"`` and
    ``"avx512"`` give the same bits (fused multiply-adds in ``sin_cos``, ``ln``,
    ``atan``); ``"scalar"`` gives the bits of single-row calls, and differs from them by
    rounding only (at most 1e-12 of the result's largest magnitude). An invalid
    ``MOTIONCORE_SIMD`` raises ``ValueError`` here (the kernels then use ``"scalar"``).
    """
    return _core.simd_level()


__all__ = ["DHRow", "Robot", "__version__", "discretize", "get_num_threads",
           "set_num_threads", "simd_level"]
