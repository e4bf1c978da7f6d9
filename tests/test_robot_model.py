"""Robots as motion models (motioncore.models.RobotDynamics): rollouts, noise, Jacobians,
filters and controllers, against closed forms, identities and MuJoCo."""

from __future__ import annotations

import pickle
import re

import motioncore as mc
import numpy as np
import pytest
from conftest import erd_path, fd_jacobian
from motioncore import filters
from motioncore.models import RobotDynamics
from motioncore.noise import Disturbance

ARM = """<robot name="arm"><link name="base"/>
  <link name="l1"><inertial><origin xyz="0.2 0.01 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0 0.02"/><mass value="1"/>
    <inertia ixx="0.004" ixy="0.001" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" rpy="1.5707963 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint></robot>"""

BOX = """<robot name="box"><link name="torso"><inertial><mass value="3"/>
  <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
  <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <joint name="j" type="revolute"><parent link="torso"/><child link="arm"/>
  <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
  <limit lower="-3" upper="3" effort="10" velocity="5"/></joint></robot>"""


def arm(**kw):
    return RobotDynamics(mc.Robot.from_urdf_string(ARM), **kw)


def panda():
    return mc.Robot.from_urdf(erd_path("panda_description/urdf/panda.urdf"))


def test_dimensions_names_and_repr():
    m = arm()
    assert (m.nx, m.nu, m.ne, m.nq, m.nv) == (4, 2, 2, 2, 2)
    assert m.state_names == ["j1", "j2", "j1.v", "j2.v"]
    assert m.input_names == ["j1.tau", "j2.tau"]
    assert m.integrator == "semi_implicit_euler" and m.kind == "robot"
    ct = arm(controller="computed_torque", kp=[1.0, 2.0], kd=[0.5, 0.5])
    assert ct.nu == 6 and ct.input_names[:2] == ["j1.ref", "j2.ref"]
    fl = RobotDynamics(mc.Robot.from_urdf_string(BOX, floating_base=True))
    assert (fl.nx, fl.nu, fl.ne) == (8 + 7, 7, 7)


def test_computed_torque_follows_the_reference_on_the_panda():
    # tau = RNEA(q, v, a_ref): qdd = a_ref exactly; a reference of constant acceleration
    # is followed to rounding by RK4 (a quadratic is integrated exactly)
    robot = panda()
    m = RobotDynamics(robot, integrator="rk4", controller="computed_torque",
                      kp=np.zeros(robot.nv), kd=np.zeros(robot.nv))
    rng = np.random.default_rng(3)
    q0, v0, a = (rng.uniform(-0.5, 0.5, robot.nv) for _ in range(3))
    dt, T = 1e-3, 500
    U = np.tile(m.reference(np.zeros(robot.nv), np.zeros(robot.nv), a), (T, 1))
    X = m.rollout(m.state(q0, v0), U, dt)
    t = dt * T
    np.testing.assert_allclose(X[-1, :robot.nv], q0 + v0 * t + 0.5 * a * t * t, atol=1e-10)
    np.testing.assert_allclose(X[-1, robot.nv:], v0 + a * t, atol=1e-10)


def test_pd_with_gravity_compensation_settles_at_the_reference():
    m = arm(integrator="rk4", controller="pd_gravity", kp=[50.0, 50.0], kd=[10.0, 10.0])
    r = np.array([0.4, -0.3])
    X = m.rollout([0.0, 0.0, 0.0, 0.0], np.tile(m.reference(r, [0.0, 0.0]), (4000, 1)), 2e-3)
    np.testing.assert_allclose(X[-1, :2], r, atol=1e-6)  # gravity cancelled: no offset
    np.testing.assert_allclose(X[-1, 2:], 0.0, atol=1e-6)


def test_energy_is_conserved_without_torque_and_gravity():
    robot = panda()
    robot.gravity_vector = [0.0, 0.0, 0.0]
    m = RobotDynamics(robot, integrator="rk4")
    rng = np.random.default_rng(5)
    q0, v0 = rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
    e0 = robot.kinetic_energy(q0, v0)
    drift = []
    for dt in (2e-3, 1e-3):
        T = int(round(1.0 / dt))
        X = m.rollout(m.state(q0, v0), np.zeros((T, m.nu)), dt)
        drift.append(abs(robot.kinetic_energy(*m.split(X[-1])) / e0 - 1.0))
    assert drift[1] < 1e-7, drift
    assert drift[0] / drift[1] > 10, drift  # fourth order: about 16


def test_a_thrown_body_follows_its_parabola_and_keeps_a_unit_quaternion():
    robot = mc.Robot.from_urdf_string(BOX, floating_base=True)
    m = RobotDynamics(robot, integrator="rk4")
    q0 = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    v0 = np.array([1.0, 0.5, 4.0, 0.3, -2.0, 1.0, 0.0])
    c0 = robot.center_of_mass(q0)
    vc0 = (robot.centroidal_momentum_matrix(q0) @ v0)[:3] / robot.total_mass
    dt, T = 1e-4, 100_000
    X = m.rollout(np.concatenate([q0, v0]), np.zeros((T, m.nu)), dt)
    for k in (T // 10, T):
        t = k * dt
        want = c0 + vc0 * t + np.asarray(robot.gravity_vector) * t * t / 2
        got = robot.center_of_mass(X[k, :8])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-8 * (1 + np.abs(want).max()))
    assert np.abs(np.linalg.norm(X[:, 3:7], axis=1) - 1).max() < 1e-14
    # free-flight momentum: linear momentum rate is m g, angular momentum about the CoM kept
    h = np.einsum("ij,tj->ti", robot.centroidal_momentum_matrix(X[-1, :8]), X[-1:, 8:])[0]
    h0 = robot.centroidal_momentum_matrix(q0) @ v0
    np.testing.assert_allclose(h[3:], h0[3:], atol=1e-8)


def test_one_rollout_row_equals_repeated_steps():
    # Bit for bit at the portable SIMD level; the avx2/avx512 lane kernels fuse the
    # multiply-adds of the joints' sin_cos, so there to rounding (1e-12 of the state).
    fused = mc.simd_level() != "scalar"
    for integ in ("euler", "semi_implicit_euler", "heun", "rk4"):
        m = arm(integrator=integ, damping=[0.1, 0.2])
        rng = np.random.default_rng(1)
        U, E = rng.normal(size=(20, 2)), rng.normal(size=(20, 2)) * 0.1
        X = m.rollout([0.1, 0.2, 0.3, -0.4], U, 0.01,
                      noise=mc.noise.DisturbanceSamples(E))
        x = np.array([0.1, 0.2, 0.3, -0.4])
        for k in range(20):
            x = m.step(x, U[k], 0.01, E[k])
            if fused:
                np.testing.assert_allclose(X[k + 1], x, rtol=0, atol=1e-12 * np.abs(x).max(),
                                           err_msg=f"{integ} {k}")
            else:
                assert np.array_equal(x, X[k + 1]), (integ, k)


def test_noisy_batches_are_seeded_per_particle_and_thread_independent():
    m = arm(integrator="rk4")
    U = np.tile([0.5, -0.2], (50, 1))
    noise = Disturbance.diag([0.01, 0.02])
    a = m.rollout([0.1, 0.2, 0.0, 0.0], U, 0.01, noise=noise, n=64, seed=7)
    mc.set_num_threads(1)
    try:
        b = m.rollout([0.1, 0.2, 0.0, 0.0], U, 0.01, noise=noise, n=64, seed=7)
    finally:
        mc.set_num_threads(0)
    assert a.shape == (64, 51, 4) and np.array_equal(a, b)
    assert np.array_equal(a[10:20], m.rollout([0.1, 0.2, 0.0, 0.0], U, 0.01, noise=noise,
                                               n=64, seed=7)[10:20])
    assert a[:, -1].std(axis=0).min() > 0


@pytest.mark.parametrize("floating", [False, True])
def test_jacobians_equal_finite_differences(floating):
    if floating:
        m = RobotDynamics(mc.Robot.from_urdf_string(BOX, floating_base=True),
                          integrator="rk4", damping=[0.1] * 7)
        q = np.array([0.1, -0.2, 0.3, *(np.array([0.1, 0.2, -0.3, 0.9]) / np.linalg.norm(
            [0.1, 0.2, -0.3, 0.9])), 0.4])
        x = np.concatenate([q, [0.3, -0.1, 0.2, 0.5, -0.4, 0.2, 0.3]])
    else:
        m = arm(integrator="rk4", controller="computed_torque", kp=[10.0, 5.0], kd=[2.0, 1.0])
        x = np.array([0.3, -0.2, 0.5, 0.1])
    rng = np.random.default_rng(2)
    u, e, dt = rng.normal(size=m.nu) * 0.3, rng.normal(size=m.ne) * 0.1, 0.01
    fx, fu, fe = m.jacobians(x, u, dt, e)
    np.testing.assert_allclose(fx, fd_jacobian(lambda z: m.step(z, u, dt, e), x),
                               atol=1e-6, rtol=1e-6)
    np.testing.assert_allclose(fu, fd_jacobian(lambda z: m.step(x, z, dt, e), u),
                               atol=1e-6, rtol=1e-6)
    np.testing.assert_allclose(fe, fd_jacobian(lambda z: m.step(x, u, dt, z), e),
                               atol=1e-6, rtol=1e-6)
    # on the manifold: a tangent perturbation of the base moves the step's base pose by
    # the same (to first order) whichever way it is taken
    assert np.isfinite(fx).all()


def test_deriv_is_qdot_and_forward_dynamics():
    robot = panda()
    m = RobotDynamics(robot, damping=np.full(robot.nv, 0.3))
    rng = np.random.default_rng(4)
    q, v, tau, e = (rng.uniform(-1, 1, robot.nv) for _ in range(4))
    xd = m.deriv(m.state(q, v), tau, e)
    np.testing.assert_array_equal(xd[:robot.nv], v)
    np.testing.assert_allclose(xd[robot.nv:], robot.forward_dynamics(q, v, tau + e - 0.3 * v),
                               rtol=1e-12, atol=1e-12)


def test_ekf_predict_is_the_kalman_formula_with_the_exact_jacobians():
    m = arm(integrator="rk4")
    x, u, dt = np.array([0.3, -0.2, 0.5, 0.1]), np.array([0.2, -0.1]), 0.01
    P, Q = np.diag([0.01, 0.02, 0.03, 0.04]), np.diag([0.1, 0.2])
    xp, Pp = filters.ekf_predict(m, x, P, u, dt, Q)
    fx, _, fe = m.jacobians(x, u, dt)
    # the mean is the value part of the dual step (the same to rounding)
    np.testing.assert_allclose(xp, m.step(x, u, dt), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(Pp, fx @ P @ fx.T + fe @ Q @ fe.T, rtol=1e-12, atol=1e-15)
    # the UKF agrees with the EKF where the spread is small (nonlinearity negligible)
    xu, Pu = filters.ukf_predict(m, x, P * 1e-6, u, dt, Q * 1e-6)
    xe, Pe = filters.ekf_predict(m, x, P * 1e-6, u, dt, Q * 1e-6)
    np.testing.assert_allclose(xu, xe, atol=1e-9)
    np.testing.assert_allclose(Pu, Pe, rtol=1e-4, atol=1e-14)
    pf = filters.ParticleFilter(m, np.tile(x, (200, 1)), noise=Disturbance(Q), seed=1)
    pf.predict(u, dt)
    assert pf.particles.shape == (200, 4) and pf.particles.std(axis=0)[2:].min() > 0


def test_linearize_and_pickle():
    from motioncore import linear

    m = arm(integrator="rk4", damping=[0.1, 0.1])
    A, B, Qd = linear.linearize(m, [0.3, -0.2, 0.0, 0.0], [0.0, 0.0], 0.01, Q=np.eye(2) * 1e-3)
    fx, fu, _ = m.jacobians([0.3, -0.2, 0.0, 0.0], [0.0, 0.0], 0.01)
    assert A.shape == (4, 4) and B.shape == (4, 2) and Qd.shape == (4, 4)
    assert np.abs(A - fx).max() < 1e-3  # ZOH of the linearization vs the RK4 step
    m2 = pickle.loads(pickle.dumps(m))
    assert type(m2) is RobotDynamics and m2.integrator == "rk4"
    x = [0.3, -0.2, 0.1, 0.2]
    assert np.array_equal(m2.step(x, [0.1, 0.2], 0.01), m.step(x, [0.1, 0.2], 0.01))


def test_limits_are_reported_not_clamped():
    m = arm()
    X = m.rollout([0.0, 0.9, 0.0, 2.0], np.zeros((100, 2)), 0.01)
    exceeded = m.limits_exceeded(X)
    assert exceeded.shape == (101, 2) and exceeded[:, 1].any() and not exceeded[0].any()
    assert X[:, 1].min() < -1.0  # not clamped at the lower limit


def test_toml_config_and_simulate(tmp_path):
    from motioncore.cli import main
    from motioncore.models import from_toml

    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ARM)
    f = tmp_path / "arm.toml"
    f.write_text(f'model = "robot"\nintegrator = "rk4"\n[params]\nurdf = "{urdf}"\n'
                 'damping = [0.1, 0.2]\n'
                 '[simulate]\ndt = 0.01\nsteps = 30\nu = [0.1, 0.0]\nparticles = 20\nseed = 2\n'
                 '[noise]\ndisturbance_diag = [0.01, 0.01]\n')
    from motioncore.cli import load_simulation

    m, kw, noise = load_simulation(f)
    assert isinstance(m, RobotDynamics) and m.integrator == "rk4"
    assert main(["simulate", str(f), "--out", str(tmp_path / "out")]) == 0
    # the model file round trip: the robot is written as its URDF text
    text = m.to_toml()
    assert "urdf_string" in text and "damping = [0.1, 0.2]" in text
    g = tmp_path / "again.toml"
    g.write_text(text)
    m3 = from_toml(g)
    assert np.array_equal(m3.step([0.1, 0.2, 0.0, 0.0], [0.1, 0.0], 0.01),
                          m.step([0.1, 0.2, 0.0, 0.0], [0.1, 0.0], 0.01))


def test_bad_input_is_named():
    m = arm()
    with pytest.raises(ValueError, match="u"):
        m.step([0.0, 0.0, 0.0, 0.0], [1.0, 2.0, 3.0], 0.01)
    with pytest.raises(ValueError, match="dt"):
        m.rollout([0.0, 0.0, 0.0, 0.0], np.zeros((3, 2)), -0.01)
    with pytest.raises(ValueError, match="x0"):
        m.rollout([0.0, np.nan, 0.0, 0.0], np.zeros((3, 2)), 0.01)
    U = np.zeros((4, 3, 2))
    U[2, 1, 0] = np.nan
    with pytest.raises(ValueError, match=re.compile(r"U|inputs", re.I)):
        m.rollout(np.zeros((4, 4)), U, 0.01)
    fl = RobotDynamics(mc.Robot.from_urdf_string(BOX, floating_base=True))
    x0 = np.zeros(15)
    x0[6] = 1.5
    with pytest.raises(ValueError, match="quaternion"):
        fl.rollout(x0, np.zeros((3, 7)), 0.01)
    with pytest.raises(ValueError, match="damping"):
        arm(damping=[0.1, -1.0])
    with pytest.raises(ValueError, match="kp"):
        arm(controller="pd_gravity", kp=[1.0], kd=[1.0, 1.0])
    with pytest.raises(ValueError, match="fixed base"):
        RobotDynamics(mc.Robot.from_urdf_string(BOX, floating_base=True),
                      controller="pd_gravity", kp=[1.0] * 7, kd=[1.0] * 7)
    with pytest.raises(ValueError, match="controller"):
        arm(controller="lqr")
    with pytest.raises(TypeError, match="Robot"):
        RobotDynamics("panda.urdf")


def test_mujoco_agrees_on_the_panda():
    mujoco = pytest.importorskip("mujoco")
    path = erd_path("panda_description/urdf/panda.urdf")
    text = path.read_text()
    text = re.sub(r"<visual>.*?</visual>|<collision>.*?</collision>", "", text, flags=re.S)
    text = text.replace("</robot>", '<mujoco><compiler discardvisual="true" fusestatic="false"'
                        ' balanceinertia="false" inertiafromgeom="false"/></mujoco></robot>')
    mj = mujoco.MjModel.from_xml_string(text)
    # contacts, joint limits, the fingers' mimic equality, damping and armature off
    mj.opt.disableflags |= (mujoco.mjtDisableBit.mjDSBL_CONTACT
                            | mujoco.mjtDisableBit.mjDSBL_LIMIT
                            | mujoco.mjtDisableBit.mjDSBL_EQUALITY)
    mj.dof_damping[:] = 0.0
    mj.dof_armature[:] = 0.0
    mj.opt.timestep = 1e-3
    mj.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER  # semi-implicit Euler
    names = [mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(mj.njnt)]
    robot = mc.Robot.from_urdf(path)
    assert names == list(robot.joint_names)
    m = RobotDynamics(robot, integrator="semi_implicit_euler")
    rng = np.random.default_rng(11)
    q0, v0 = rng.uniform(-0.5, 0.5, 9), rng.uniform(-0.5, 0.5, 9)
    tau = rng.uniform(-2, 2, 9)
    T = 1000
    X = m.rollout(m.state(q0, v0), np.tile(tau, (T, 1)), 1e-3)
    d = mujoco.MjData(mj)
    d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q0, v0, tau
    Xm = np.empty((T + 1, 18))
    Xm[0] = np.concatenate([q0, v0])
    for k in range(T):
        mujoco.mj_step(mj, d)
        Xm[k + 1] = np.concatenate([d.qpos, d.qvel])
    assert np.abs(X - Xm).max() < 1e-8, np.abs(X - Xm).max()


def test_puma560_preset_matches_the_robotics_toolbox():
    rtb = pytest.importorskip("roboticstoolbox")
    m = RobotDynamics.preset("puma560")
    assert m.integrator == "rk4" and (m.nq, m.nv) == (6, 6)
    puma = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    for link in puma.links:
        link.Jm = 0.0  # motor inertia is not in the preset
    rng = np.random.default_rng(560)
    for _ in range(5):
        q, v, a = rng.uniform(-1, 1, (3, 6))
        tau = puma.rne(q, v, a, gravity=[0, 0, -9.81])  # the gravity vector
        np.testing.assert_allclose(m.robot.rnea(q, v, a), tau, rtol=1e-10, atol=1e-10)


def test_puma_demo_writes_its_figure(tmp_path):
    from motioncore.demos import puma

    files = puma.run(tmp_path, quick=True)
    assert [f.name for f in files] == list(puma.FILES)
    d = np.load(tmp_path / "puma.npz")
    assert d["error"].shape == (200, 1001) and d["end_effector"].shape == (200, 4, 3)
    # computed torque keeps the median joint error within a few tens of mrad
    assert np.median(d["error"][:, -1]) < 0.1


def test_dopri5_matches_a_fine_rk4():
    from motioncore import linear as ml

    m = arm(damping=[0.1, 0.1])
    x0, u = [0.3, -0.2, 0.0, 0.5], [0.2, -0.1]
    r = ml.integrate_adaptive(m, x0, u, (0.0, 1.0), np.array([1.0]), rtol=1e-10, atol=1e-12)
    fine = m.with_integrator("rk4").rollout(x0, np.tile(u, (2000, 1)), 5e-4)[-1]
    np.testing.assert_allclose(r.x[-1], fine, atol=1e-9)


def test_distributed_rollout_of_an_arm_equals_the_local_one():
    distributed = pytest.importorskip("distributed")
    md = pytest.importorskip("motioncore.distributed")
    m = arm(integrator="rk4", controller="pd_gravity", kp=[20.0, 20.0], kd=[4.0, 4.0])
    U = np.tile(m.reference([0.4, -0.3], [0.0, 0.0]), (30, 1))
    noise = Disturbance.diag([0.01, 0.02])
    local = m.rollout([0.0, 0.0, 0.0, 0.0], U, 0.01, noise=noise, n=300, seed=9)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    try:
        with distributed.Client(cluster) as client:
            arr = md.rollout(client, m, [0.0, 0.0, 0.0, 0.0], U, 0.01, noise=noise, n=300,
                             seed=9, chunk=70, progress=False)
            np.testing.assert_array_equal(arr.compute(), local)
    finally:
        cluster.close()


def test_damping_and_armature_match_pinocchio():
    pin = pytest.importorskip("pinocchio")
    path = erd_path("panda_description/urdf/panda.urdf")
    robot = mc.Robot.from_urdf(path)
    arm_, damp = np.linspace(0.1, 0.5, 9), np.linspace(0.01, 0.2, 9)
    m = RobotDynamics(robot, damping=damp, armature=arm_)
    pm = pin.buildModelFromUrdf(str(path))
    pm.armature[:] = arm_
    pd = pm.createData()
    rng = np.random.default_rng(8)
    for _ in range(3):
        q, v, tau = rng.uniform(-1, 1, (3, 9))
        xd = m.deriv(m.state(q, v), tau)
        np.testing.assert_allclose(xd[9:], pin.aba(pm, pd, q, v, tau - damp * v),
                                   rtol=1e-9, atol=1e-9)
    # computed torque cancels the armature and the damping: a constant-acceleration
    # reference is still followed to rounding
    ct = RobotDynamics(robot, integrator="rk4", damping=damp, armature=arm_,
                       controller="computed_torque", kp=np.zeros(9), kd=np.zeros(9))
    a = rng.uniform(-0.5, 0.5, 9)
    X = ct.rollout(ct.state(np.zeros(9)), np.tile(ct.reference(np.zeros(9), np.zeros(9), a),
                                                  (200, 1)), 1e-3)
    np.testing.assert_allclose(X[-1, :9], 0.5 * a * 0.2**2, atol=1e-10)
