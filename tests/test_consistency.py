"""Every entry that takes a step `dt`, a state and an input rejects the same bad value with
the same exception class and the same message (after the argument's name, which is the
entry's own: `x` for `step`, `x0` for `rollout`, ...): `step`, `rollout`, `jacobians`,
`deriv`, `log_density`, the EKF and UKF predictions and the particle filter."""

import math

import motioncore.errors as me
import motioncore.filters as mf
import motioncore.models as mm
import motioncore.noise as mn
import numpy as np
import pytest

X = np.zeros(3)
U = np.array([1.0, 0.1])
P = np.eye(3) * 0.1
COV = np.eye(3) * 0.01  # an additive state noise: (nx, nx)
Q = np.eye(2) * 0.01  # the disturbance covariance of the filters: (ne, ne)


def entries(m):
    """`name -> call(x, u, dt)` for the entries that take all three, and the name each
    gives the state and the input in its messages."""
    pf = mf.ParticleFilter(m, np.zeros((8, 3)), mn.Additive(COV), seed=1)

    def pf_predict(x, u, dt):
        pf2 = mf.ParticleFilter(m, np.tile(x, (8, 1)), mn.Additive(COV), seed=1)
        pf2.predict(u, dt)

    return {
        "step": (lambda x, u, dt: m.step(x, u, dt), "x", "u"),
        "rollout": (lambda x, u, dt: m.rollout(x, np.tile(u, (4, 1)), dt), "x0", "U"),
        "jacobians": (lambda x, u, dt: m.jacobians(x, u, dt), "x", "u"),
        "log_density": (lambda x, u, dt: m.log_density(X, x, u, dt, mn.Additive(COV)), "x", "u"),
        "ekf_predict": (lambda x, u, dt: mf.ekf_predict(m, x, P, u, dt, Q), "x", "u"),
        "ukf_predict": (lambda x, u, dt: mf.ukf_predict(m, x, P, u, dt, Q), "x", "u"),
        "pf.predict": (lambda x, u, dt: (pf, pf_predict(x, u, dt)), "particles", "u"),
    }


def failure(call):
    with pytest.raises(ValueError) as info:
        call()
    return type(info.value), str(info.value)


def after_name(msg, name):
    assert msg.startswith(f"{name}: "), msg
    return msg[len(name) + 2:]


@pytest.mark.parametrize("dt", [-1.0, 0.0, math.nan, math.inf])
def test_the_same_bad_dt_is_the_same_error_everywhere(dt):
    m = mm.Unicycle()
    seen = {name: failure(lambda c=c: c(X, U, dt)) for name, (c, _, _) in entries(m).items()}
    first = seen["step"]
    assert first[1].startswith("dt: expected a finite value > 0"), first
    assert issubclass(first[0], me.InvalidArgumentError)
    for name, got in seen.items():
        assert got == first, (name, got, first)


def test_the_same_nan_is_the_same_error_everywhere():
    m = mm.Unicycle()
    bad_x, bad_u = np.array([0.0, math.nan, 0.0]), np.array([math.nan, 0.0])
    for which in ("x", "u"):
        seen = {}
        for name, (c, xn, un) in entries(m).items():
            if which == "x" and name == "pf.predict":
                continue  # the particles are set at construction, checked there
            cls, msg = failure(lambda c=c: c(bad_x, U, 0.1) if which == "x" else c(X, bad_u, 0.1))
            seen[name] = (cls, after_name(msg, xn if which == "x" else un))
        first = seen["step"]
        assert first[1].startswith("expected finite values, got NaN"), first
        assert issubclass(first[0], me.NonFiniteError)
        for name, got in seen.items():
            assert got[0] is first[0], (which, name, got, first)
            assert got[1].split(" at ")[0] == first[1].split(" at ")[0], (which, name, got, first)


def test_a_bad_shape_names_the_argument_and_the_shape_everywhere():
    m = mm.Unicycle()
    for name, (c, xn, un) in entries(m).items():
        for args, arg in (((np.zeros(4), U), xn), ((X, np.zeros(3)), un)):
            if name == "pf.predict" and arg == xn:
                continue
            cls, msg = failure(lambda c=c, a=args: c(*a, 0.1))
            assert issubclass(cls, me.ShapeError), (name, cls, msg)
            assert msg.startswith(f"{arg}: expected shape ("), (name, msg)
            # the rollout takes the input as a (T, nu) sequence: (4, 3) here
            got = "(4," if arg == xn else "(4, 3)" if name == "rollout" else "(3,"
            assert f", got {got}" in msg, (name, msg)


def test_deriv_checks_like_step():
    m = mm.Unicycle()
    for x, u in ((np.array([0.0, math.nan, 0.0]), U), (X, np.array([math.nan, 0.0]))):
        a, b = failure(lambda: m.deriv(x, u)), failure(lambda: m.step(x, u, 0.1))
        assert a == b
    a, b = failure(lambda: m.deriv(np.zeros(4), U)), failure(lambda: m.step(np.zeros(4), U, 0.1))
    assert a == b


def test_batched_errors_name_the_row():
    m = mm.Unicycle()
    xs = np.zeros((5, 3))
    xs[3, 1] = math.nan
    msg = "x: expected finite values, got NaN at flat index 10"
    with pytest.raises(me.NonFiniteError, match=msg):
        m.step(xs, U, 0.1)


def test_a_bad_row_is_named_in_the_message_and_on_the_error():
    U = np.array([[1.0, 0.1], [1.0, 0.2], [1.0, np.pi / 2], [1.0, 0.0]])
    for call in (lambda: mm.Bicycle().rollout([0, 0, 0], U, 0.1),
                 lambda: mm.Bicycle().step(np.zeros((4, 3)), U, 0.1)):
        with pytest.raises(me.InvalidArgumentError, match=r"^U: row 2: |^u: row 2: ") as info:
            call()
        assert info.value.row == 2
    with pytest.raises(me.InvalidArgumentError) as info:
        mm.Bicycle().step(np.zeros(3), [1.0, 0.1], -1.0)
    assert not hasattr(info.value, "row")


def test_the_filters_check_an_input_like_step():
    """An input the model does not admit (a steering beyond the bicycle's limit) is the
    same error from the filters' predictions as from `step`."""
    m = mm.Bicycle()
    nx, ne = len(m.state_names), len(m.disturbance_names)
    x, u = np.zeros(nx), np.array([1.0, np.pi / 2])
    want = failure(lambda: m.step(x, u, 0.1))
    assert want[1].startswith("u: "), want
    for call in (lambda: mf.ekf_predict(m, x, np.eye(nx), u, 0.1, np.eye(ne)),
                 lambda: mf.ukf_predict(m, x, np.eye(nx), u, 0.1, np.eye(ne))):
        assert failure(call) == want
