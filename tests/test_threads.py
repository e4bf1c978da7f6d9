"""motioncore.set_num_threads: the size of the pool batched calls run on; results do not
depend on it."""

import motioncore as mc
import motioncore.models as mm
import numpy as np
import pytest
from motioncore.noise import Additive


@pytest.fixture
def restore_threads():
    yield
    mc.set_num_threads(0)


def test_thread_count_is_set_and_results_do_not_change(restore_threads):
    model = mm.Unicycle()
    U = np.tile([1.0, 0.3], (20, 1))
    noise = Additive.diag([0.05, 0.05, 0.1])
    default = mc.get_num_threads()
    assert default >= 1
    ref = model.rollout([0, 0, 0], U, 0.1, noise=noise, n=3000, seed=3)
    for n in (1, 3):
        mc.set_num_threads(n)
        assert mc.get_num_threads() == n
        np.testing.assert_array_equal(
            model.rollout([0, 0, 0], U, 0.1, noise=noise, n=3000, seed=3), ref)
    mc.set_num_threads(0)
    assert mc.get_num_threads() == default


def test_bad_thread_count(restore_threads):
    with pytest.raises(ValueError, match="n: expected an integer >= 0"):
        mc.set_num_threads(-1)
    with pytest.raises(TypeError):
        mc.set_num_threads("two")
