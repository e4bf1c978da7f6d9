"""Monte Carlo beyond one machine: rollouts and dynamics batches on a Dask cluster.

A thin layer over ``dask.distributed`` (an optional extra: ``pip install .[distributed]``;
importing :mod:`motioncore` never needs it). A run of ``N`` particles is split into chunks
of consecutive particles; each chunk is one task on a worker with motioncore installed, and
seeds particle ``i`` from ``(seed, i)`` exactly as a local run does (the chunk passes its
first particle index to the core), so the result is **bit-identical** to
``model.rollout(...)`` on one machine, whatever the chunking and the number of workers.

The results stay on the workers: :func:`rollout` and :func:`map_batch` return a
``dask.array`` built from the chunks' futures; :func:`store` writes one to a ``.npy`` file or
a ``.npz`` archive (chunk by chunk, the client holding one chunk at a time) or to a Zarr store.

Scaling to a real cluster changes only the client::

    from dask.distributed import Client, LocalCluster
    client = Client(LocalCluster(n_workers=2, threads_per_worker=1))   # this machine
    # client = Client("tcp://scheduler-host:8786")                    # a real cluster
    traj = motioncore.distributed.rollout(client, model, x0, U, dt, noise=..., n=10**7,
                                          seed=1, chunk=250_000)
"""

from __future__ import annotations

import math
import secrets
import sys
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from motioncore import _core
from motioncore import noise as _noise
from motioncore.errors import InvalidArgumentError, ShapeError
from motioncore.progress import ProgressBar

__all__ = ["ChunkError", "map_batch", "rollout", "store"]


class ChunkError(RuntimeError):
    """A chunk failed on the cluster after its retries; names the chunk."""


def _import_dask() -> tuple[Any, Any]:
    try:
        import dask.array as da
        import distributed
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise ImportError(
            "motioncore.distributed needs dask.distributed: pip install 'motioncore[distributed]'"
        ) from e
    return da, distributed


def _worker_threads() -> None:
    """On a Dask worker, run batches on the worker's own threads only: several workers on
    one machine (a ``LocalCluster``) would otherwise each start one thread per core."""
    _, distributed = _import_dask()
    try:
        n = int(distributed.get_worker().state.nthreads)
    except (ValueError, AttributeError):  # not on a worker
        return
    if n > 0 and _core.get_num_threads() != n:
        _core.set_num_threads(n)


def _rollout_chunk(model: Any, x0: np.ndarray, U: np.ndarray, dt: float, add: Any, dist: Any,
                   n: int | None, seed: int, first: int, add_s: Any = None,
                   dist_s: Any = None) -> np.ndarray:
    _worker_threads()
    return model._rollout(x0, U, dt, add, dist, n, seed, first, None, add_s, dist_s)


def _bounds(total: int, chunk: int) -> list[tuple[int, int]]:
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk <= 0:
        raise InvalidArgumentError(f"chunk: expected a positive integer, got {chunk!r}")
    return [(a, min(a + chunk, total)) for a in range(0, total, chunk)] or [(0, 0)]


def _wait(distributed: Any, futures: list[Any], ranges: list[tuple[int, int]], what: str,
          progress: bool) -> None:
    index = {f.key: i for i, f in enumerate(futures)}
    bar = ProgressBar(len(futures), what, stream=sys.stderr) if progress else None
    try:
        for fut in distributed.as_completed(futures):
            i = index[fut.key]
            if fut.status == "error":
                a, b = ranges[i]
                exc = fut.exception()
                raise ChunkError(
                    f"{what}: chunk {i} (rows {a}..{b - 1}) failed after its retries: "
                    f"{type(exc).__name__}: {exc}"
                ) from exc
            if bar:
                bar.update(1)
    finally:
        if bar:
            bar.__exit__()


def rollout(client: Any, model: Any, x0: ArrayLike, U: ArrayLike, dt: float,
            noise: _noise.Noise = None, n: int | None = None, seed: int | None = None,
            chunk: int = 100_000, *, retries: int = 2, progress: bool = True,
            wait: bool = True) -> Any:
    """``model.rollout(x0, U, dt, noise, n, seed)`` on the cluster of ``client``.

    Arguments as :meth:`motioncore.models.base.MotionModel.rollout`; ``chunk`` particles per
    task; a task whose worker dies is retried (``retries`` times) on another worker; with
    ``progress`` a progress bar is shown while the tasks run; with ``wait`` the call
    returns when every chunk is done (raising :class:`ChunkError` naming a chunk that
    failed). Returns a ``dask.array`` of shape ``(N, T+1, nx)`` whose chunks live on the
    workers (``.compute()`` gathers it; :func:`store` writes it without gathering).
    """
    da, distributed = _import_dask()
    add, dist, add_s, dist_s = _noise.split_all(noise)
    if seed is None:
        seed = secrets.randbits(63)
    x0a = np.ascontiguousarray(x0, dtype=np.float64)
    Ua = np.ascontiguousarray(U, dtype=np.float64)
    if x0a.ndim == 2:
        if n is not None and n != x0a.shape[0]:
            raise InvalidArgumentError(f"n: x0 has {x0a.shape[0]} rows but n = {n}")
        total = x0a.shape[0]
    elif x0a.ndim == 1:
        if n is None:
            raise InvalidArgumentError("n: give the number of particles for a single x0")
        total = int(n)
    else:
        raise ShapeError(f"x0: expected shape (nx,) or (N, nx), got {x0a.shape}")
    if Ua.ndim not in (2, 3):
        raise ShapeError(f"U: expected shape (T, nu) or (N, T, nu), got {Ua.shape}")
    if Ua.ndim == 3 and Ua.shape[0] != total:
        raise ShapeError(f"U: expected shape (T, {model.nu}) shared by every particle, or "
                         f"({total}, T, {model.nu}) per particle, got {Ua.shape}")
    for name, g in (("additive_samples", add_s), ("disturbance_samples", dist_s)):
        if g is not None and g.ndim == 3 and g.shape[0] != total:
            raise InvalidArgumentError(f"{name}: expected {total} particles (N, T, dim), got shape "
                             f"{g.shape}")

    def rows(g: Any, a: int, b: int) -> Any:  # given noise values of particles a..b-1
        return g if g is None or g.ndim == 2 else g[a:b]

    # Check the arguments locally on a single particle before sending anything.
    model._rollout(x0a if x0a.ndim == 1 else x0a[0], Ua if Ua.ndim == 2 else Ua[0], dt,
                   add, dist, None, int(seed), 0, None,
                   *(g if g is None or g.ndim == 2 else g[0] for g in (add_s, dist_s)))
    steps = Ua.shape[-2]
    ranges = _bounds(total, chunk)
    # The model, noise and shared arrays travel inside each task (they are small): a task
    # then depends on nothing else, so a chunk lost with its worker can always be rerun.
    tag = uuid.uuid4().hex[:12]
    k = len(ranges)
    # One client.map call: every task reaches the scheduler in one message (separate
    # submits are batched by the client's comm 10 ms apart, which staggers the chunks).
    futures = client.map(
        _rollout_chunk, [model] * k,
        [x0a if x0a.ndim == 1 else x0a[a:b] for a, b in ranges],
        [Ua if Ua.ndim == 2 else Ua[a:b] for a, b in ranges],
        [dt] * k, [add] * k, [dist] * k,
        [(b - a) if x0a.ndim == 1 else None for a, b in ranges],
        [int(seed)] * k, [a for a, _ in ranges],
        [rows(add_s, a, b) for a, b in ranges], [rows(dist_s, a, b) for a, b in ranges],
        key=[f"motioncore-rollout-{tag}-{i}" for i in range(k)], retries=retries, pure=False)
    if wait:
        _wait(distributed, futures, ranges, "rollout", progress)
    nx = model.nx
    parts = [da.from_delayed(f, shape=(b - a, steps + 1, nx), dtype=np.float64)
             for f, (a, b) in zip(futures, ranges, strict=True)]
    return da.concatenate(parts, axis=0)


def _batch_chunk(obj: Any, method: str, arrays: Sequence[np.ndarray], kwargs: dict) -> Any:
    _worker_threads()
    return getattr(obj, method)(*arrays, **kwargs)


def map_batch(client: Any, obj: Any, method: str, *arrays: ArrayLike, chunk: int = 10_000,
              retries: int = 2, progress: bool = True, **kwargs: Any) -> Any:
    """``getattr(obj, method)(*arrays, **kwargs)`` on a batch of rows, split into chunks
    of ``chunk`` rows run as tasks on the cluster: e.g.
    ``map_batch(client, robot, "rnea", Q, QD, QDD)`` for a dynamics batch. Every array has
    the same number of rows ``N`` (first axis) and is split with the rows; keyword
    arguments go whole to every chunk (so a shared ``f_ext=`` is a keyword, and one set of
    wrenches per row, ``(N, n_bodies, 6)``, is a positional array). The result is a
    ``dask.array`` with the chunks' results concatenated along the first axis, equal to
    the local batch call.
    """
    da, distributed = _import_dask()
    arrs = [np.ascontiguousarray(a, dtype=np.float64) for a in arrays]
    if not arrs:
        raise InvalidArgumentError("map_batch: give at least one batch array")
    total = arrs[0].shape[0]
    for k, a in enumerate(arrs):
        if a.ndim < 2 or a.shape[0] != total:
            raise ShapeError(f"arrays[{k}]: expected {total} rows (N, ...), got shape {a.shape}")
    probe = getattr(obj, method)(*[a[:1] for a in arrs], **kwargs)
    ranges = _bounds(total, chunk)
    tag = uuid.uuid4().hex[:12]
    k = len(ranges)
    futures = client.map(_batch_chunk, [obj] * k, [method] * k,
                         [[a[lo:hi] for a in arrs] for lo, hi in ranges], [kwargs] * k,
                         key=[f"motioncore-{method}-{tag}-{i}" for i in range(k)],
                         retries=retries, pure=False)
    _wait(distributed, futures, ranges, method, progress)
    tail = np.shape(probe)[1:]
    parts = [da.from_delayed(f, shape=(hi - lo, *tail), dtype=np.asarray(probe).dtype)
             for f, (lo, hi) in zip(futures, ranges, strict=True)]
    return da.concatenate(parts, axis=0)


def store(arr: Any, path: str | Path) -> Path:
    """Write a (distributed) array to ``path``: a ``.zarr`` store (needs ``zarr``), a ``.npy``
    file or a ``.npz`` archive (one member, ``arr_0``, as :func:`numpy.savez` writes). The
    ``.npy`` and ``.npz`` files are written one chunk at a time, so the client never holds
    the whole array; ``np.load`` reads them back."""
    p = Path(path)
    if p.suffix == ".zarr":
        arr.to_zarr(str(p), overwrite=True)
        return p
    if p.suffix == ".npy":
        out = np.lib.format.open_memmap(p, mode="w+", dtype=arr.dtype, shape=arr.shape)
        start = 0
        for b in _blocks(arr):
            out[start:start + b.shape[0]] = b
            start += b.shape[0]
        out.flush()
        del out
        return p
    if p.suffix == ".npz":
        import zipfile

        header = {"descr": np.lib.format.dtype_to_descr(np.dtype(arr.dtype)),
                  "fortran_order": False, "shape": tuple(int(d) for d in arr.shape)}
        with zipfile.ZipFile(p, "w", allowZip64=True) as zf, \
                zf.open("arr_0.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_2_0(f, header)
            for b in _blocks(arr):
                f.write(np.ascontiguousarray(b, dtype=arr.dtype).tobytes())
        return p
    raise InvalidArgumentError(
        f"path: expected a .npy or .npz file or a .zarr store, got {p.name!r}")


def _blocks(arr: Any) -> Any:
    """The blocks of a dask array along its first axis, gathered one at a time (a numpy
    array is one block)."""
    if isinstance(arr, np.ndarray):
        yield arr
        return
    for block in arr.blocks:
        yield np.asarray(block.compute())


def chunks_for(total: int, workers: int, per_worker: int = 4) -> int:
    """A chunk size that gives each worker ``per_worker`` tasks."""
    return max(1, math.ceil(total / max(1, workers * per_worker)))
