"""motioncore.distributed on a LocalCluster of 2 worker processes started (and stopped)
by the tests: the same numbers as one machine, bit for bit."""

import os
import pickle
import signal
import time
from pathlib import Path

import motioncore as mc
import motioncore.models as mm
import numpy as np
import pytest
from motioncore.noise import Additive, AdditiveSamples, Disturbance, DisturbanceSamples

distributed = pytest.importorskip("distributed")
md = pytest.importorskip("motioncore.distributed")

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_rollout_is_bit_identical_for_any_chunking(client):
    model = mm.Unicycle(integrator="rk4")
    U = np.tile([1.0, 0.3], (40, 1))
    noise = [Additive.diag([0.01, 0.01, 0.02]), Disturbance.diag([0.001, 0.05])]
    local = model.rollout([0, 0, 0], U, 0.1, noise=noise, n=5000, seed=42)
    for chunk in (5000, 1000, 777, 64):
        arr = md.rollout(client, model, [0, 0, 0], U, 0.1, noise=noise, n=5000, seed=42,
                         chunk=chunk, progress=False)
        assert arr.shape == (5000, 41, 3)
        np.testing.assert_array_equal(arr.compute(), local)
    # Per-particle initial states and inputs are split with the particles.
    rng = np.random.default_rng(0)
    X0 = rng.normal(size=(300, 3))
    UU = rng.normal(size=(300, 10, 2))
    local = model.rollout(X0, UU, 0.1, noise=noise, seed=7)
    arr = md.rollout(client, model, X0, UU, 0.1, noise=noise, seed=7, chunk=70, progress=False)
    np.testing.assert_array_equal(arr.compute(), local)


def test_rollout_with_given_noise_values(client):
    # Per-particle given disturbances are split with the particles; shared ones travel
    # whole; drawn additive noise is seeded as usual.
    model = mm.Unicycle()
    rng = np.random.default_rng(3)
    n, t = 1000, 15
    U = np.tile([1.0, 0.3], (t, 1))
    given = DisturbanceSamples(0.1 * rng.normal(size=(n, t, 2)))
    noise = [Additive.diag([0.01, 0.01, 0.02]), given]
    local = model.rollout([0, 0, 0], U, 0.1, noise=noise, n=n, seed=5)
    arr = md.rollout(client, model, [0, 0, 0], U, 0.1, noise=noise, n=n, seed=5, chunk=333,
                     progress=False)
    np.testing.assert_array_equal(arr.compute(), local)
    shared = AdditiveSamples(0.01 * rng.normal(size=(t, 3)))
    arr = md.rollout(client, model, [0, 0, 0], U, 0.1, noise=shared, n=n, chunk=250,
                     progress=False)
    np.testing.assert_array_equal(arr.compute(),
                                  model.rollout([0, 0, 0], U, 0.1, noise=shared, n=n))
    with pytest.raises(ValueError, match="disturbance_samples: expected 1000 particles"):
        md.rollout(client, model, [0, 0, 0], U, 0.1, n=n, chunk=250, progress=False,
                   noise=DisturbanceSamples(np.zeros((999, t, 2))))


def test_workers_run_batches_on_their_own_threads(client):
    # Two 1-thread workers on this machine: each limits motioncore's batches to 1 thread
    # (not one per core each, which would run 4 threads on 2 cores).
    if (os.cpu_count() or 1) < 2:
        pytest.skip("one core: rayon's default is 1 thread already, nothing to limit")
    model = mm.Unicycle()
    workers = list(client.scheduler_info()["workers"])
    assert len(workers) == 2
    # one chunk pinned to each worker (a task's first batch sets the worker's pool)
    futs = [client.submit(md._rollout_chunk, model, np.zeros(3), np.zeros((3, 2)), 0.1, None,
                          None, 16, 1, 16 * k, workers=[w], pure=False)
            for k, w in enumerate(workers)]
    client.gather(futs)
    per_worker = client.run(mc.get_num_threads)
    assert set(per_worker) == set(workers)
    assert set(per_worker.values()) == {1}, per_worker


def test_dynamics_batch_equals_local_batch(client):
    robot = mc.Robot.from_urdf(DATA / "two_link.urdf")
    rng = np.random.default_rng(1)
    Q, QD, QDD = (rng.normal(size=(2500, robot.nv)) for _ in range(3))
    # Chunks that are not multiples of the 8-row vector groups: still the same bits.
    for chunk in (600, 777):
        arr = md.map_batch(client, robot, "rnea", Q, QD, QDD, chunk=chunk, progress=False)
        np.testing.assert_array_equal(arr.compute(), robot.rnea(Q, QD, QDD))
    fd = md.map_batch(client, robot, "forward_dynamics", Q, QD, QDD, chunk=333, progress=False)
    np.testing.assert_array_equal(fd.compute(), robot.forward_dynamics(Q, QD, QDD))
    M = md.map_batch(client, robot, "mass_matrix", Q, chunk=1000, progress=False).compute()
    np.testing.assert_array_equal(M, robot.mass_matrix(Q))
    # external wrenches: one set per row travels as a batch array (split with the rows),
    # one shared set as a keyword (sent whole to every chunk)
    F = rng.normal(size=(2500, len(robot.body_names), 6))
    arr = md.map_batch(client, robot, "rnea", Q, QD, QDD, F, chunk=777, progress=False)
    np.testing.assert_array_equal(arr.compute(), robot.rnea(Q, QD, QDD, F))
    arr = md.map_batch(client, robot, "rnea", Q, QD, QDD, f_ext=F[0], chunk=777,
                       progress=False)
    np.testing.assert_array_equal(arr.compute(), robot.rnea(Q, QD, QDD, f_ext=F[0]))


def test_failed_chunk_is_named(client):
    robot = mc.Robot.from_urdf(DATA / "two_link.urdf")
    Q = np.zeros((300, robot.nv))
    Q[250, 0] = np.nan  # in the third chunk of 100
    with pytest.raises(md.ChunkError, match=r"chunk 2 \(rows 200\.\.299\)"):
        md.map_batch(client, robot, "gravity", Q, chunk=100, retries=0, progress=False)


def test_killed_worker_is_retried_with_the_same_result(client):
    model = mm.Pendulum(integrator="rk4")
    U = np.zeros((4000, 1))
    noise = Disturbance.diag([0.1])
    local = model.rollout([0.5, 0.0], U, 1e-3, noise=noise, n=4000, seed=3)
    arr = md.rollout(client, model, [0.5, 0.0], U, 1e-3, noise=noise, n=4000, seed=3,
                     chunk=250, progress=False, wait=False, retries=3)
    time.sleep(0.3)
    pids = [w.pid for w in client.cluster.workers.values()]
    os.kill(pids[0], signal.SIGKILL)
    np.testing.assert_array_equal(arr.compute(), local)


def test_store_without_gathering(client, tmp_path):
    model = mm.Unicycle()
    U = np.tile([1.0, 0.3], (5, 1))
    arr = md.rollout(client, model, [0, 0, 0], U, 0.1, noise=Additive.diag([0.1] * 3), n=1000,
                     seed=1, chunk=300, progress=False)
    import dask.array as da

    # the client gathers one chunk at a time: record every compute store makes
    gathered = []
    real = da.Array.compute

    def spy(self, **kw):
        gathered.append(self.shape[0])
        return real(self, **kw)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(da.Array, "compute", spy)
        p = md.store(arr, tmp_path / "traj.npy")
        pz = md.store(arr, tmp_path / "traj.npz")
    assert gathered == [300, 300, 300, 100] * 2
    np.testing.assert_array_equal(np.load(p), arr.compute())
    with np.load(pz) as z:
        assert list(z.keys()) == ["arr_0"]
        np.testing.assert_array_equal(z["arr_0"], arr.compute())
    pytest.importorskip("zarr")
    z = md.store(arr, tmp_path / "traj.zarr")
    np.testing.assert_array_equal(da.from_zarr(str(z)).compute(), arr.compute())
    with pytest.raises(ValueError, match="path: expected"):
        md.store(arr, tmp_path / "traj.csv")


def test_models_noise_and_robots_pickle():
    from motioncore.models import MODELS

    for cls in MODELS.values():
        # a RobotDynamics needs its robot
        m = cls(mc.Robot.from_urdf(DATA / "two_link.urdf")) if cls.needs_arguments else cls()
        m2 = pickle.loads(pickle.dumps(m))
        assert type(m2) is type(m) and m2.config == m.config
    for nz in (Additive.diag([1.0, 2.0]), Disturbance([[1.0, 0.5], [0.5, 1.0]])):
        n2 = pickle.loads(pickle.dumps(nz))
        assert type(n2) is type(nz)
        np.testing.assert_array_equal(n2.cov, nz.cov)
    robot = mc.Robot.from_urdf(DATA / "two_link.urdf", gravity=[0, 0, -1.62])
    r2 = pickle.loads(pickle.dumps(robot))
    assert r2.joint_names == robot.joint_names and r2.gravity_vector == robot.gravity_vector
    q = np.array([0.1, 0.2])
    np.testing.assert_array_equal(r2.rnea(q, q, q), robot.rnea(q, q, q))


def test_bad_arguments(client):
    model = mm.Unicycle()
    with pytest.raises(ValueError, match="chunk"):
        md.rollout(client, model, [0, 0, 0], np.zeros((2, 2)), 0.1, n=10, chunk=0)
    with pytest.raises(ValueError, match="n: give the number"):
        md.rollout(client, model, [0, 0, 0], np.zeros((2, 2)), 0.1)
    with pytest.raises(ValueError, match="U: expected shape"):
        md.rollout(client, model, [0, 0, 0], np.zeros((2, 3)), 0.1, n=10)
    # per-particle inputs for another number of particles: refused on the client, as the
    # local rollout refuses them (more rows were silently ignored, fewer failed on workers)
    for rows in (9, 11):
        with pytest.raises(ValueError, match=r"U: expected .* \(10, T, 2\) per particle"):
            md.rollout(client, model, [0, 0, 0], np.zeros((rows, 2, 2)), 0.1, n=10, chunk=4)


def test_importing_motioncore_needs_no_dask():
    import subprocess
    import sys

    code = "import sys, motioncore, motioncore.models; assert 'dask' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_example_runs():
    import importlib.util

    path = Path(__file__).parents[1] / "examples" / "distributed_rollout.py"
    spec = importlib.util.spec_from_file_location("distributed_rollout", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = mod.main(None, n=2000)
    assert np.load(out).shape == (2000, 101, 3)


def test_progress_bar_while_tasks_run(client, capsys):
    model = mm.Unicycle()
    arr = md.rollout(client, model, [0, 0, 0], np.tile([1.0, 0.3], (5, 1)), 0.1, n=400,
                     seed=1, chunk=100, progress=True)
    err = capsys.readouterr().err
    assert "rollout [" in err and "100.0%" in err
    assert arr.shape == (400, 6, 3)
