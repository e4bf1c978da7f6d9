"""Hostile input: every class of failure found by a hostile sweep, each example a
regression test. Nothing may crash the interpreter, let a Rust panic reach Python, hang,
or return a silent NaN; every error names the argument and is a class of
``motioncore.errors`` (also a ``ValueError``, ``TypeError``, ``MemoryError`` or
``RuntimeError``)."""

import os
import pickle
import subprocess
import sys
import textwrap

import motioncore.errors as me
import motioncore.models as mm
import motioncore.nonholonomic as nh
import numpy as np
import pytest
from motioncore import _core, cli, config, filters, plot
from motioncore.noise import Additive, Disturbance
from motioncore.probabilistic import OdometryModel, VelocityModel

# --- the exception hierarchy ----------------------------------------------------------


def test_hierarchy_keeps_the_builtin_classes():
    assert issubclass(me.InvalidArgumentError, ValueError)
    assert issubclass(me.ShapeError, me.InvalidArgumentError)
    assert issubclass(me.NonFiniteError, ValueError)
    assert issubclass(me.ArgumentTypeError, TypeError)
    assert issubclass(me.TooLargeError, MemoryError) and issubclass(me.TooLargeError, ValueError)
    assert issubclass(me.UnsupportedError, NotImplementedError)
    assert issubclass(me.InternalError, RuntimeError)
    for c in (me.InvalidArgumentError, me.ArgumentTypeError, me.TooLargeError,
              me.UnsupportedError, me.InternalError):
        assert issubclass(c, me.MotioncoreError) and issubclass(c, Exception)
    with pytest.raises(me.ShapeError, match=r"x: expected shape \(3,\) or \(N, 3\), got \(4,\)"):
        mm.Unicycle().step(np.zeros(4), [1, 0], 0.1)
    with pytest.raises(me.NonFiniteError, match="x: expected finite values"):
        mm.Unicycle().step([0, np.nan, 0], [1, 0], 0.1)


# --- 2. panics never cross into Python ------------------------------------------------


@pytest.mark.parametrize("path", ["guard", "detached"])
def test_a_panic_in_a_kernel_is_an_internal_error(path):
    with pytest.raises(me.InternalError, match="internal error, please report") as ei:
        _core._panic_for_tests(path)
    assert isinstance(ei.value, RuntimeError) and isinstance(ei.value, Exception)
    assert "deliberate panic" in str(ei.value)
    # the interpreter and the pool still work afterwards
    assert mm.Unicycle().step([0, 0, 0], [1, 0], 0.1).shape == (3,)


# --- 1/2. huge counts: a MemoryError naming the argument, before any allocation --------


def test_huge_rollout_is_a_memory_error_naming_n():
    m = mm.Unicycle()
    with pytest.raises(MemoryError, match=r"n: expected a size that fits in memory"):
        m.rollout([0, 0, 0], np.zeros((10, 2)), 0.1, n=10**12, seed=1)
    with pytest.raises(me.TooLargeError, match="n: "):
        m.rollout([0, 0, 0], np.zeros((10, 2)), 0.1, n=2**62, seed=1)
    with pytest.raises(me.TooLargeError, match="n: "):
        m.rollout([0, 0, 0], np.zeros((10, 2)), 0.1, n=2**63, seed=1, progress=True)


def test_counts_and_seeds_beyond_64_bits_name_the_argument():
    m = mm.Unicycle()
    with pytest.raises(ValueError, match=r"seed: expected an integer >= 0 and <= 1844674407"):
        m.rollout([0, 0, 0], np.zeros((3, 2)), 0.1, seed=2**64)
    with pytest.raises(ValueError, match="n: expected an integer"):
        m.rollout([0, 0, 0], np.zeros((3, 2)), 0.1, n=2**64, seed=1)
    vm = VelocityModel([0.1] * 6)
    with pytest.raises(ValueError, match="seed: "):
        vm.sample([0, 0, 0], [1, 0.1], 0.1, n=3, seed=2**64)
    with pytest.raises(ValueError, match="n: "):
        vm.sample([0, 0, 0], [1, 0.1], 0.1, n=2**64, seed=1)
    with pytest.raises(ValueError, match="seed: "):
        _core.pf_resample(np.log(np.full(4, 0.25)), "systematic", 2**64)
    with pytest.raises(ValueError, match="seed: "):
        filters.ParticleFilter(m, np.zeros((4, 3)), seed=2**64).predict([1, 0], 0.1)


@pytest.mark.parametrize("n", [10**12, 2**61, 2**62 + 3])
def test_huge_samplers_and_resample(n):
    vm = VelocityModel([0.1] * 6)
    with pytest.raises(MemoryError, match="n: "):
        vm.sample([0, 0, 0], [1, 0.1], 0.1, n=n, seed=1)
    om = OdometryModel([0.1] * 4)
    with pytest.raises(MemoryError, match="n: "):
        om.sample([0, 0, 0], [0, 0, 0], [1, 0, 0], n=n, seed=1)
    pf = filters.ParticleFilter(mm.Unicycle(), np.zeros((8, 3)), seed=1)
    with pytest.raises(MemoryError, match="n: "):
        pf.resample(n=n)
    assert pf.n == 8  # unchanged


def test_zero_step_rollouts():
    for m in (mm.Bicycle(), mm.Unicycle(), mm.KinematicSingleTrack(strict=True)):
        x0 = np.zeros(m.nx)
        one = m.rollout(x0, np.zeros((0, m.nu)), 0.1)
        assert one.shape == (1, m.nx) and np.array_equal(one[0], x0)
        many = m.rollout(x0, np.zeros((0, m.nu)), 0.1, n=5, seed=1)
        assert many.shape == (5, 1, m.nx)
        assert m.rollout(x0, np.zeros((0, m.nu)), 0.1, n=5, seed=1, progress=True).shape == (
            5, 1, m.nx)


# --- 4. the same checks in every path -------------------------------------------------


def test_every_row_of_a_shared_input_sequence_is_checked():
    U = np.array([[1.0, 0.1], [1.0, 0.2], [1.0, np.pi / 2], [1.0, 0.0]])
    with pytest.raises(ValueError, match=r"U: row 2: .*delta must satisfy"):
        mm.Bicycle().rollout([0, 0, 0], U, 0.1)
    with pytest.raises(ValueError, match=r"U: row 2: "):
        mm.Bicycle().rollout([0, 0, 0], U, 0.1, n=4, seed=0)
    # per particle too
    Up = np.tile(U[:2], (3, 1, 1))
    Up[2, 1, 1] = np.pi / 2
    with pytest.raises(ValueError, match=r"U: row 5: "):
        mm.Bicycle().rollout(np.zeros((3, 3)), Up, 0.1)


def test_strict_single_track_models_refuse_every_row():
    for m in (mm.KinematicSingleTrack(strict=True), mm.SingleTrack(strict=True),
              mm.SingleTrackPacejka(strict=True)):
        U = np.zeros((5, m.nu))
        U[3, 0] = 10.0  # a steering rate far beyond the limits, in row 3
        with pytest.raises(ValueError, match="U: row 3: "):
            m.rollout(np.zeros(m.nx) + (np.eye(m.nx)[3] if m.nx > 3 else 0), U, 0.01)


@pytest.mark.parametrize("dt", [0.0, -1.0, np.nan, np.inf])
def test_step_and_jacobians_refuse_dt_like_rollout(dt):
    m = mm.Unicycle()
    for f in (lambda: m.step([0, 0, 0], [1, 0], dt),
              lambda: m.jacobians([0, 0, 0], [1, 0], dt),
              lambda: m.step(np.zeros((300, 3)), [1, 0], dt),
              lambda: m.rollout([0, 0, 0], np.zeros((2, 2)), dt),
              lambda: filters.ekf_predict(m, np.zeros(3), np.eye(3), [1, 0], dt, np.eye(2))):
        with pytest.raises(ValueError, match="dt: expected a finite value > 0"):
            f()


def test_progress_goes_through_the_same_checks():
    m = mm.Unicycle()
    U = np.zeros((4, 2))
    with pytest.raises(TypeError, match="out: expected a writeable C-contiguous float64"):
        m.rollout([0, 0, 0], U, 0.1, n=3, seed=1, out=np.zeros((3, 5, 3), dtype=np.int64),
                  progress=True)
    with pytest.raises(TypeError, match="out: "):
        m.rollout([0, 0, 0], U, 0.1, n=3, seed=1, out=np.zeros((3, 5, 3), dtype=np.int64))
    with pytest.raises(ValueError, match="n: x0 has 4 rows but n = 3"):
        m.rollout(np.zeros((4, 3)), U, 0.1, n=3, progress=True)
    with pytest.raises(ValueError, match="U: row 1: "):
        mm.Bicycle().rollout([0, 0, 0], [[1, 0], [1, np.pi / 2]], 0.1, n=2000, progress=True)
    out = np.empty((3000, 5, 3))
    a = m.rollout([0, 0, 0], U + 1, 0.1, Additive(np.eye(3) * 0.01), n=3000, seed=4, out=out,
                  progress=True)
    assert a is out
    np.testing.assert_array_equal(
        out, m.rollout([0, 0, 0], U + 1, 0.1, Additive(np.eye(3) * 0.01), n=3000, seed=4))


def test_discrete_linear_system_checks_its_period_at_construction():
    from motioncore.linear import LinearSystem

    for dt in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="dt"):
            LinearSystem(A=[[1.0]], B=[[1.0]], discrete=True, dt=dt)
    with pytest.raises(ValueError, match="dt"):
        LinearSystem(A=[[1.0]], B=[[1.0]], discrete=True)
    # the period is checked in the core by every method that takes dt, not only step/rollout
    s = LinearSystem(A=[[0.9]], B=[[0.1]], discrete=True, dt=0.1)
    for f in (lambda: s.step([1.0], [0.0], 0.2), lambda: s.rollout([1.0], [[0.0]], 0.2),
              lambda: s.jacobians([1.0], [0.0], 0.2),
              lambda: s.log_density([1.0], [1.0], [0.0], 0.2, Additive([[0.1]])),
              lambda: filters.ekf_predict(s, np.ones(1), np.eye(1), [0.0], 0.2, np.eye(1))):
        with pytest.raises(ValueError, match="sample period 0.1, got dt = 0.2"):
            f()
    np.testing.assert_allclose(s.step([1.0], [1.0], 0.1), [1.0])


# --- 5. silent NaN/inf ------------------------------------------------------------------


def test_overflowing_results_raise_like_non_finite_inputs():
    m = mm.Unicycle()
    with pytest.raises(me.NonFiniteError, match="step: expected finite values"):
        m.step([1e308, 0, 0], [1e308, 0], 10.0)
    with pytest.raises(me.NonFiniteError, match="step: "):
        m.step(np.full((3000, 3), 1e308), [1e308, 0], 10.0)
    with pytest.raises(me.NonFiniteError, match="jacobians: "):
        m.jacobians([0, 0, 0], [1e308, 0], 1e10)
    with pytest.raises(me.NonFiniteError, match="deriv: "):
        mm.Pendulum().deriv([0, 0], [1e308], e=[1e308])
    p = mm.Pendulum()
    with pytest.raises(ValueError, match="_pred: expected finite values"):
        filters.ekf_predict(p, np.array([0.1, 0.0]), np.eye(2), [0.0], 1e300, np.eye(1))
    with pytest.raises(ValueError, match="expected finite values"):
        filters.ukf_predict(p, np.array([0.1, 0.0]), np.eye(2), [0.0], 1e300, np.eye(1))


def test_log_density_of_an_overflowing_step_is_an_error():
    with pytest.raises(me.NonFiniteError, match="log_density: expected finite values"):
        mm.Pendulum().log_density([1.7e-9, -7.4e-9], [-6.76e307, -6.37e307], [2.6e-9], 0.1,
                                  Additive(np.eye(2) * 0.01))
    m = mm.Unicycle()
    # far in the tail is a value: ln p = -inf (probability zero), not an error
    assert m.log_density([1e200, 0, 0], [0, 0, 0], [0, 0], 0.1, Additive(np.eye(3))) == -np.inf


def test_discretize_reports_an_overflowed_result():
    from motioncore.linear import discretize

    for method in ("euler", "tustin", "zoh", "foh"):
        with pytest.raises(ValueError, match="(Ad|Bd|A): "):
            discretize([[-6.064e149]], [[0.375]], 1e300, method=method)


def test_nan_in_the_reduced_helpers_decompose_chained_and_ess():
    d = nh.UnicycleDynamics()
    with pytest.raises(ValueError, match="q: expected finite"):
        d.terms([0, np.nan, 0], [1, 0])
    with pytest.raises(ValueError, match="tau: expected finite"):
        d.vdot([0, 0, 0], [1, 0], [np.nan, 0])
    with pytest.raises(ValueError, match="tau: expected finite"):
        d.deriv([0, 0, 0, 1, 0], [0, np.inf])
    with pytest.raises(ValueError, match="qdot: expected finite"):
        d.pseudo_velocities([0, 0, 0], [np.nan, 0, 0])
    with pytest.raises(ValueError, match="a: expected finite"):
        d.pfl([0, 0, 0], [1, 0], [np.nan, 0])
    with pytest.raises(ValueError, match="pfl: expected finite values"):
        nh.UnicycleDynamics().pfl(np.zeros((2, 3)), np.full((2, 2), -6e199),
                                  np.full((2, 2), -6e199))
    with pytest.raises(ValueError, match="pfl: expected finite values"):
        nh.UnicycleDynamics().pfl(np.zeros(3), [-6e199, 7e199], [-6e199, 7e199])
    with pytest.raises(ValueError, match="odom_now: expected finite"):
        OdometryModel.decompose([0, 0, 0], [np.nan, 0, 0])
    with pytest.raises(ValueError, match="odom_prev: expected finite"):
        OdometryModel.decompose(np.full((4, 3), np.inf), [0, 0, 0])
    with pytest.raises(ValueError, match="z: expected finite"):
        nh.UnicycleChained().chained_rhs([0, np.nan, 0], [1, 0])
    with pytest.raises(ValueError, match="v: expected finite"):
        nh.BicycleChained().chained_rhs([0, 0, 0, 0], [np.nan, 0])
    with pytest.raises(ValueError, match="log_weights: expected finite"):
        _core.pf_ess(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="log_weights: "):
        _core.pf_ess(np.full(3, -np.inf))
    assert _core.pf_ess(np.log(np.full(4, 0.25))) == pytest.approx(4.0)


def test_densities_at_degenerate_points_are_defined_or_errors():
    x = np.zeros(3)
    for alphas in ([0.0] * 6, [0.1] * 6):
        vm = VelocityModel(alphas)
        for xn, u in ((x, [0.0, 0.0]), ([0.1, 0, 0], [1.0, 0.0]), (x, [1.0, 0.0])):
            for co in (False, True):
                try:
                    v = vm.density(xn, x, u, 0.1, control_only=co)
                except ValueError as e:
                    assert "x_next: " in str(e)
                else:
                    assert not np.isnan(v) and v != np.inf
    for alphas in ([0.0] * 4, [0.1] * 4):
        om = OdometryModel(alphas)
        for xn, now in ((x, x), ([1, 0, 0], [1, 0, 0]), (x, [1, 0, 0])):
            for co in (False, True):
                try:
                    v = om.density(xn, x, x, now, control_only=co)
                except ValueError as e:
                    assert "x_next: " in str(e)
                else:
                    assert not np.isnan(v) and v != np.inf


def test_a_density_beyond_float64_is_an_error_its_log_is_finite():
    om = OdometryModel([0.1] * 4)
    x, xn = [5e-324, -5e-324, 5e-324], [0.0, 0.0, -5e-324]
    prev, now = [0.125, -0.292, -0.196], [1.195, -1.98, 0.993]
    assert np.isfinite(om.log_density(xn, x, prev, now))
    with pytest.raises(me.NonFiniteError, match="density: expected finite values"):
        om.density(xn, x, prev, now)


# --- 6. wrong answers -------------------------------------------------------------------


def test_is_holonomic_needs_g_finite_at_the_probe_points():
    def g(q):
        # finite at q = 0, not beside it
        if np.any(q != 0):
            return np.full((3, 2), np.inf)
        return np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])

    with pytest.raises(ValueError, match=r"G\(q\): expected finite values"):
        nh.is_holonomic(g, np.zeros(3))
    assert not nh.Unicycle().is_holonomic([0.0, 0.0, 0.3])


def test_bicycle_wheelbase_none_is_the_documented_default():
    b = mm.Bicycle(wheelbase=None)
    default = config.BicycleConfig().wheelbase
    assert b.wheelbase == default == mm.Bicycle().wheelbase
    np.testing.assert_array_equal(b.step([0, 0, 0], [1, 0.3], 0.1),
                                  mm.Bicycle().step([0, 0, 0], [1, 0.3], 0.1))
    # the closed form with the documented L
    assert b.step([0, 0, 0], [1, 0.3], 0.1)[2] == pytest.approx(0.1 * np.tan(0.3) / default)


# --- 7. no silent coercion ---------------------------------------------------------------


def test_complex_and_string_arrays_are_type_errors_naming_the_argument():
    m = mm.Unicycle()
    with pytest.raises(me.ArgumentTypeError, match=r"x: expected an array of float64.*complex"):
        m.step(np.array([0, 0, 1j]), [1, 0], 0.1)
    with pytest.raises(TypeError, match="u: "):
        m.step([0, 0, 0], [1 + 2j, 0], 0.1)
    with pytest.raises(TypeError, match="U: "):
        m.rollout([0, 0, 0], np.zeros((3, 2), complex), 0.1)
    with pytest.raises(TypeError, match="x: "):
        m.step(np.array(["0.1", "0", "0"]), [1, 0], 0.1)
    with pytest.raises(TypeError, match="Q: "):
        filters.ekf_predict(m, np.zeros(3), np.eye(3), [1, 0], 0.1, np.eye(2) * 1j)
    with pytest.raises(TypeError, match=r"Additive\(cov\): expected an array of float64"):
        m.rollout([0, 0, 0], np.zeros((3, 2)), 0.1, Additive(np.eye(3) + 0j), seed=1)


@pytest.mark.parametrize("bad", [True, np.bool_(True), 0.1 + 0j, np.complex64(0.1), "0.1", None])
def test_real_arguments_are_not_coerced(bad):
    """A bool, a complex number or a string where a real number is due is a TypeError that
    names the argument, in every method that takes it (a float conversion would turn True
    into 1.0 and drop an imaginary part)."""
    m = mm.Unicycle()
    calls = [
        lambda: m.step([0, 0, 0], [1, 0], bad),
        lambda: m.jacobians([0, 0, 0], [1, 0], bad),
        lambda: m.rollout([0, 0, 0], np.zeros((3, 2)), bad),
        lambda: filters.ekf_predict(m, np.zeros(3), np.eye(3), [1, 0], bad, np.eye(2)),
    ]
    for call in calls:
        with pytest.raises(TypeError, match="dt"):
            call()
    # the same values as real numbers are accepted
    assert np.isfinite(m.step([0, 0, 0], [1, 0], np.float32(0.1))).all()
    assert np.isfinite(m.step([0, 0, 0], [1, 0], 1)).all()


@pytest.mark.parametrize("shape", [(5_000, 1), (3, 5_000, 1)])
def test_a_null_space_too_large_for_a_dense_svd_is_refused(shape):
    """The null space of an n x k constraint matrix costs a dense n x n SVD (n^3 time, 8 n^2
    bytes, the output of a batch (count, n, n - rank)): an n far beyond a configuration
    dimension is refused before anything is allocated, not a hang or an abort."""
    a = np.zeros(shape)
    with pytest.raises(me.TooLargeError, match=r"A: .*5000 rows.*at most 1024"):
        nh.null_space(a)


def _sim(tmp_path, body):
    p = tmp_path / "sim.toml"
    p.write_text("model = 'unicycle'\n" + textwrap.dedent(body))
    return p


@pytest.mark.parametrize("body,err,msg", [
    ("[simulate]\nsteps = 20.9\n", TypeError, "steps: expected an integer"),
    ("[simulate]\nsteps = true\n", TypeError, "steps: expected an integer"),
    ("[simulate]\nseed = true\n", TypeError, "seed: expected an integer"),
    ("[simulate]\nseed = -1\n", ValueError, "seed: expected an integer in"),
    ("[simulate]\nparticles = 2.0\n", TypeError, "particles: expected an integer"),
    ("[simulate]\ndt = \"0.1\"\n", TypeError, "dt: expected a number"),
    ("[simulate]\ndt = true\n", TypeError, "dt: expected a number"),
    ("[simulate]\nu = [\"1\", 0]\n", TypeError, "u: expected a list of numbers"),
    ("[simulate]\nsteps = 100000000000\n", ValueError, "steps: expected an integer in"),
    ("[simulate]\nsteps = 10000000\nparticles = 100000\n", ValueError,
     "expected a run whose trajectories fit"),
    ("[noise]\nadditive = [[1,0,0],[0,1,0],[0,0,1]]\nadditive_diag = [1, 1, 1]\n", ValueError,
     "give additive .* or additive_diag"),
    ("[noise]\ndisturbance = [[1,0],[0,1]]\ndisturbance_diag = [1, 1]\n", ValueError,
     "give disturbance .* or disturbance_diag"),
    ("integrator = 3\n", TypeError, "integrator: expected a string"),
    ("[params]\n", None, None),
])
def test_simulation_files_are_not_coerced(tmp_path, body, err, msg):
    p = _sim(tmp_path, body)
    if err is None:
        cli.load_simulation(p)
        return
    with pytest.raises(err, match=msg):
        cli.load_simulation(p)
    assert cli.main(["simulate", str(p), "--out", str(tmp_path / "o")]) == 2


def test_model_files_are_not_coerced(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text("model = 'bicycle'\n[params]\nwheelbase = \"2.5\"\n")
    with pytest.raises(TypeError, match="wheelbase: expected a number"):
        config.load_toml(p)
    p.write_text("model = 'kinematic_single_track'\n[params]\nstrict = 1\n")
    with pytest.raises(TypeError, match="strict: expected a bool"):
        config.load_toml(p)


def test_hostile_simulation_files(tmp_path):
    with pytest.raises(ValueError, match="expected a regular TOML file, got a directory"):
        cli.load_simulation(tmp_path)
    big = tmp_path / "big.toml"
    big.write_text("model = 'unicycle'\n#" + "x" * (config.MAX_FILE_BYTES + 10) + "\n")
    with pytest.raises(ValueError, match="at most"):
        cli.load_simulation(big)
    with pytest.raises(ValueError, match="regular"):
        config.load_toml("/dev/zero")
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="not a regular file"):
        cli.load_simulation(fifo)  # must not block
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"model = '\xff\xfe'\n")
    with pytest.raises(ValueError, match="UTF-8"):
        cli.load_simulation(bad)
    deep = tmp_path / "deep.toml"
    deep.write_text("x = " + "[" * 50000 + "]" * 50000 + "\n")
    with pytest.raises(ValueError):
        cli.load_simulation(deep)


# --- 8. wrong exception types --------------------------------------------------------------


def test_trim_with_no_iterations_is_a_value_error():
    with pytest.raises(ValueError, match="max_iter: expected an integer >= 1"):
        mm.FixedWing().trim(25, max_iter=0)
    with pytest.raises(ValueError, match="max_iter"):
        mm.FixedWing().trim(25, max_iter=-3)


def _run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "motioncore", *args], capture_output=True,
                          text=True, timeout=120, cwd=cwd)


def test_simulate_prints_one_line_errors(tmp_path):
    good = _sim(tmp_path, "[simulate]\nsteps = 5\nu = [1.0, 0.1]\n")
    afile = tmp_path / "afile"
    afile.write_text("x")
    absurd = tmp_path / "absurd.toml"
    absurd.write_text("model = 'unicycle'\n[simulate]\nsteps = 1000000000000\n")
    for args in (["simulate", str(tmp_path)], ["simulate", str(good), "--out", str(afile)],
                 ["simulate", str(absurd)]):
        r = _run_cli(*args, cwd=tmp_path)
        assert r.returncode == 2, r.stderr
        assert "Traceback" not in r.stderr
        assert r.stderr.startswith("motioncore simulate: error: ")
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_plotting_a_million_steps_is_thinned_and_fast():
    import time

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    traj = np.cumsum(np.random.default_rng(0).normal(size=(3, 1_000_001, 3)), axis=1)
    t0 = time.perf_counter()
    fig, ax = plt.subplots()
    plot.particles(traj, ax)
    plot.timeseries(np.arange(traj.shape[1]), traj[0], ["x", "y", "th"])
    assert time.perf_counter() - t0 < 30
    assert all(len(line.get_xdata()) <= plot.MAX_POINTS + 1 for line in ax.lines)
    assert len(ax.collections) <= plot.MAX_CLOUDS + 1
    plt.close("all")


# --- 9. pickling ------------------------------------------------------------------------------


def test_velocity_and_odometry_models_pickle():
    for m in (VelocityModel([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], "triangular", "linear_std"),
              OdometryModel([0.1, 0.2, 0.3, 0.4])):
        r = pickle.loads(pickle.dumps(m))
        assert r == m and type(r) is type(m) and repr(r) == repr(m)
        assert (r.alphas, r.distribution, r.parameterization) == (
            m.alphas, m.distribution, m.parameterization)
    vm = VelocityModel([0.1] * 6)
    r = pickle.loads(pickle.dumps(vm))
    np.testing.assert_array_equal(r.sample([0, 0, 0], [1, 0.1], 0.1, n=5, seed=3),
                                  vm.sample([0, 0, 0], [1, 0.1], 0.1, n=5, seed=3))
    assert VelocityModel([0.1] * 6) != VelocityModel([0.2] * 6)


def test_disturbance_noise_of_other_models_still_works():
    # a guard against over-eager checks: ordinary calls are unchanged
    m = mm.Unicycle()
    tr = m.rollout([0, 0, 0], np.ones((5, 2)), 0.1, Disturbance(np.eye(2) * 1e-3), n=4, seed=2)
    assert tr.shape == (4, 6, 3) and np.all(np.isfinite(tr))
