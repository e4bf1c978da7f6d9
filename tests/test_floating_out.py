"""``out=`` on the floating-base methods: the result is written into the caller's array
(the same numbers as a fresh result), with clear errors for a wrong shape, dtype or an
array that is also an input."""

from pathlib import Path

import numpy as np
import pytest
from motioncore import Robot

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    # The 2-link arm of the tests on a 3 kg base that flies free.
    text = (DATA / "two_link.urdf").read_text().replace(
        '<link name="base"/>',
        '<link name="base"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="3.0"/>'
        '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>')
    path = tmp_path_factory.mktemp("urdf") / "floating_arm.urdf"
    path.write_text(text)
    return Robot.from_urdf(path, floating_base=True)


def batch(robot, n=13, seed=0):
    rng = np.random.default_rng(seed)
    q = np.stack([robot.random_configuration(rng) for _ in range(n)])
    v, a = rng.normal(size=(n, robot.nv)), rng.normal(size=(n, robot.nv))
    return q, v, a


@pytest.mark.parametrize("rows", [None, 13])
def test_out_equals_fresh_results(robot, rows):
    q, v, a = batch(robot)
    if rows is None:
        q, v, a = q[0], v[0], a[0]
    calls = {
        "rnea": (q, v, a), "gravity": (q,), "nonlinear_effects": (q, v),
        "coriolis_matrix": (q, v), "mass_matrix": (q,), "forward_dynamics": (q, v, a),
        "forward_kinematics": (q,), "difference": (q, q), "center_of_mass": (q,),
        "centroidal_momentum_matrix": (q,), "centroidal_momentum_rate": (q, v, a),
    }
    for name, args in calls.items():
        fresh = getattr(robot, name)(*args)
        out = np.full_like(fresh, np.nan)
        got = getattr(robot, name)(*args, out=out)
        assert got is out, name
        np.testing.assert_array_equal(out, fresh, err_msg=name)
    fresh = robot.integrate(q, v, 0.1)
    out = np.empty_like(fresh)
    assert robot.integrate(q, v, 0.1, out=out) is out
    np.testing.assert_array_equal(out, fresh)


def test_bad_out(robot):
    q, v, a = batch(robot)
    with pytest.raises(ValueError, match="out: expected"):
        robot.rnea(q, v, a, out=np.empty((12, robot.nv)))
    with pytest.raises(TypeError, match="out: expected a float64 numpy array"):
        robot.rnea(q, v, a, out=np.empty((13, robot.nv), dtype=np.float32))
    with pytest.raises(ValueError, match="out: the array is not writeable or aliases"):
        robot.rnea(q, v, a, out=a)
