"""Bad input gets a clear exception naming the argument, never a crash or a wrong number."""

import motioncore.models as mm
import numpy as np
import pytest
from motioncore import config
from motioncore.noise import Additive, Disturbance


def test_wrong_shapes():
    m = mm.Unicycle()
    with pytest.raises(ValueError, match=r"x: expected shape \(3,\) or \(N, 3\), got \(4,\)"):
        m.step(np.zeros(4), [1, 0], 0.1)
    with pytest.raises(ValueError, match="u: expected shape"):
        m.step(np.zeros(3), [1, 0, 0], 0.1)
    with pytest.raises(ValueError, match="u: expected shape"):
        m.step(np.zeros((5, 3)), np.zeros((4, 2)), 0.1)
    with pytest.raises(ValueError, match="e: expected shape"):
        m.step(np.zeros(3), [1, 0], 0.1, e=[0.0])
    with pytest.raises(ValueError, match="x0: expected shape"):
        m.rollout(np.zeros(2), np.zeros((5, 2)), 0.1)
    with pytest.raises(ValueError, match="U: expected shape"):
        m.rollout(np.zeros(3), np.zeros((5, 3)), 0.1)
    with pytest.raises(ValueError, match="U: expected shape"):
        m.rollout(np.zeros((4, 3)), np.zeros((3, 5, 2)), 0.1)
    with pytest.raises(ValueError, match="n: x0 has 4 rows but n = 3"):
        m.rollout(np.zeros((4, 3)), np.zeros((5, 2)), 0.1, n=3)
    with pytest.raises(TypeError, match="x: expected an array of float64"):
        m.step("abc", [1, 0], 0.1)


def test_non_finite_and_non_positive():
    m = mm.Unicycle()
    with pytest.raises(ValueError, match="x: expected finite values"):
        m.step([0, np.nan, 0], [1, 0], 0.1)
    with pytest.raises(ValueError, match="u: expected finite values"):
        m.step([0, 0, 0], [np.inf, 0], 0.1)
    with pytest.raises(ValueError, match="dt: expected a finite value > 0"):
        m.rollout([0, 0, 0], np.zeros((3, 2)), 0.0)
    with pytest.raises(ValueError, match="dt: expected a finite value > 0"):
        m.rollout([0, 0, 0], np.zeros((3, 2)), -1.0)
    with pytest.raises(ValueError, match="x0: expected finite values"):
        m.rollout([0, 0, np.nan], np.zeros((3, 2)), 0.1)
    with pytest.raises(ValueError, match="wheelbase: expected a finite value > 0"):
        mm.Bicycle(wheelbase=0.0)
    with pytest.raises(ValueError, match="wheel_radius"):
        mm.DiffDrive(wheel_radius=-0.1)
    with pytest.raises(ValueError, match="mass"):
        mm.Pendulum(mass=float("nan"))
    with pytest.raises(TypeError, match="wheelbase: expected a number"):
        mm.Bicycle(wheelbase="long")
    with pytest.raises(ValueError, match="seed"):
        m.rollout([0, 0, 0], np.zeros((3, 2)), 0.1, seed=-1)


def test_singular_configurations():
    with pytest.raises(ValueError, match="delta must satisfy"):
        mm.Bicycle().step([0, 0, 0], [1.0, np.pi / 2], 0.1)
    with pytest.raises(ValueError, match="phi must satisfy"):
        mm.BicycleSteered(drive="rear").step([0, 0, 0, np.pi / 2], [1.0, 0.0], 0.1)
    with pytest.raises(ValueError, match="wheel_angles"):
        mm.Omni3(wheel_angles=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="drive"):
        mm.BicycleSteered(drive="all")
    # A diverging rollout is reported, not returned.
    with pytest.raises(ValueError, match="became non-finite"):
        mm.Pendulum().rollout([1.0, 0.0], np.full((50, 1), 1e306), 1e3)


def test_covariances():
    with pytest.raises(ValueError, match="symmetric"):
        Additive([[1.0, 0.5], [0.0, 1.0]])
    with pytest.raises(ValueError, match="positive semi-definite"):
        Additive([[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="positive semi-definite"):
        Disturbance.diag([0.1, -0.1])
    with pytest.raises(ValueError, match="expected finite values"):
        Additive.diag([np.nan, 1.0])
    with pytest.raises(ValueError, match=r"expected shape \(d, d\)"):
        Additive(np.ones((2, 3)))
    with pytest.raises(ValueError, match="square covariance"):
        Additive([1.0, 2.0])
    # Singular (semi-definite) covariances are fine.
    Additive([[1.0, 1.0], [1.0, 1.0]])
    msg = r"additive covariance must be \(3, 3\) for this model \(nx = 3\), got \(2, 2\)"
    with pytest.raises(ValueError, match=msg):
        mm.Unicycle().rollout([0, 0, 0], np.zeros((2, 2)), 0.1, noise=Additive.diag([1, 1]))
    with pytest.raises(ValueError, match=r"disturbance covariance must be \(2, 2\)"):
        mm.Unicycle().rollout([0, 0, 0], np.zeros((2, 2)), 0.1, noise=Disturbance.diag([1]))
    with pytest.raises(TypeError, match="noise: expected Additive"):
        mm.Unicycle().rollout([0, 0, 0], np.zeros((2, 2)), 0.1, noise="lots")


def test_unknown_parameters_and_integrators():
    with pytest.raises(ValueError, match="unknown parameter"):
        mm.Bicycle(wheel_base=2.0)
    with pytest.raises(ValueError, match="integrator: expected one of"):
        mm.Unicycle(integrator="rk45x")
    with pytest.raises(ValueError, match="give either half_track"):
        mm.DiffDrive(track=0.3, half_track=0.15)
    with pytest.raises(ValueError, match="unknown preset"):
        mm.DiffDrive.preset("nope")
    with pytest.raises(ValueError, match="unknown key"):
        config.parse_model_table({"model": "unicycle", "colour": "red"})
    with pytest.raises(ValueError, match="model: expected one of"):
        config.parse_model_table({"model": "hovercraft"})
