"""Results of at least 32 MiB reuse the memory of earlier ones (rust/src/python/buffers.rs):
the values are always the call's own, a buffer still seen by an array or a view is never
handed out again, and the pool keeps at most two buffers."""

from pathlib import Path

import numpy as np
from motioncore import Robot, _core
from motioncore.models import Unicycle

MIB = 1 << 20
DATA = Path(__file__).parent / "data"


def _address(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


def _chunked(f, n: int, *args: np.ndarray) -> np.ndarray:
    """`f` on slices of 100,000 rows (results far below 32 MiB: not pooled)."""
    k = 100_000
    return np.concatenate([f(*(a[i:i + k] for a in args)) for i in range(0, n, k)])


def test_a_large_result_is_a_plain_array_whose_memory_comes_back():
    m = Unicycle()
    n = 32 * MIB // (8 * 3) + 1000  # a (n, 3) result just above 32 MiB
    rng = np.random.default_rng(0)
    x1, x2 = rng.normal(size=(2, n, 3))
    u = rng.normal(size=(n, 2))
    want1 = _chunked(lambda x, u: m.step(x, u, 0.1), n, x1, u)
    want2 = _chunked(lambda x, u: m.step(x, u, 0.1), n, x2, u)

    a = m.step(x1, u, 0.1)
    assert a.dtype == np.float64 and a.shape == (n, 3)
    assert a.flags.c_contiguous and a.flags.writeable and not a.flags.owndata
    np.testing.assert_array_equal(a, want1)
    a[0, 0] = 7.0  # writeable from Python
    assert a[0, 0] == 7.0

    # a view keeps the buffer: the next result of the same shape gets other memory
    view = a[::2]
    del a
    b = m.step(x2, u, 0.1)
    assert not np.shares_memory(b, view)
    np.testing.assert_array_equal(b, want2)
    assert view[0, 0] == 7.0
    np.testing.assert_array_equal(view[1:], want1[::2][1:])

    # once the last array of it is gone, its memory serves the next result
    where = _address(b)
    del b
    kept, kept_bytes = _core._result_pool()
    assert 1 <= kept <= 2 and kept_bytes <= 256 * MIB
    c = m.step(x1, u, 0.1)
    assert _address(c) == where
    np.testing.assert_array_equal(c, want1)  # the call's own values, not the old ones
    del view, c
    kept, kept_bytes = _core._result_pool()
    assert kept <= 2 and kept_bytes <= 256 * MIB


def test_small_results_are_not_pooled():
    before = _core._result_pool()
    m = Unicycle()
    x = np.zeros((1000, 3))
    r = m.step(x, np.ones((1000, 2)), 0.1)
    assert r.flags.owndata
    del r
    assert _core._result_pool() == before


def test_pooled_dynamics_derivatives_equal_their_out_call():
    robot = Robot.from_urdf(DATA / "two_link.urdf")
    n = 32 * MIB // (8 * 3 * robot.nv * robot.nv) + 100  # (n, 3, nv, nv) above 32 MiB
    rng = np.random.default_rng(1)
    q, v, a = rng.uniform(-1, 1, size=(3, n, robot.nv))
    out = np.empty((n, 3, robot.nv, robot.nv))
    for _ in range(2):  # the second time on the first one's memory
        dq, dv, m = robot.rnea_derivatives(q, v, a)
        assert not dq.base.flags.owndata
        robot.rnea_derivatives(q, v, a, out=out)
        np.testing.assert_array_equal(dq, out[:, 0])
        np.testing.assert_array_equal(dv, out[:, 1])
        np.testing.assert_array_equal(m, out[:, 2])
        del dq, dv, m
        q = q[::-1].copy()


def test_threads_never_share_a_pooled_buffer():
    # batches release the GIL: results made at once by several threads each get their own
    # memory, and each holds its own call's values
    from concurrent.futures import ThreadPoolExecutor

    m = Unicycle()
    n = 32 * MIB // (8 * 3) + 500
    rng = np.random.default_rng(2)
    xs = rng.normal(size=(4, n, 3))
    u = rng.normal(size=(n, 2))
    want = [_chunked(lambda x, u: m.step(x, u, 0.05), n, x, u) for x in xs]

    def run(k: int) -> bool:
        ok = True
        for _ in range(3):
            r = m.step(xs[k], u, 0.05)
            ok &= bool(np.array_equal(r, want[k]))
            del r
        return ok

    with ThreadPoolExecutor(4) as ex:
        assert all(ex.map(run, range(4)))
    kept, kept_bytes = _core._result_pool()
    assert kept <= 2 and kept_bytes <= 256 * MIB
