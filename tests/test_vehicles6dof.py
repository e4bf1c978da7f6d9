"""6-DOF vehicles: rigid body, quadrotor (RotorPy oracle), fixed wing (docs/models/aerial.md)."""

from __future__ import annotations

import numpy as np
import pytest
from motioncore.linear import integrate_adaptive
from motioncore.models import FixedWing, Quadrotor, RigidBody
from motioncore.models.aerial import euler_from_quat, quat_from_euler

J = [[2.0, 0.1, -0.05], [0.1, 3.0, 0.2], [-0.05, 0.2, 4.0]]


def test_presets_and_attributes():
    cf = Quadrotor.preset("crazyflie")
    assert cf.mass == 0.03 and cf.inertia.shape == (3, 3) and cf.nx == 13 and cf.nu == 4
    hb = Quadrotor.preset("hummingbird")
    assert 0.5 <= hb.mass <= 1.5
    fw = FixedWing.preset("aerosonde")
    assert fw.mass == 13.5 and fw.inertia[0, 2] == -0.1204
    rb = RigidBody(mass=2.0, inertia=J)
    np.testing.assert_array_equal(rb.inertia, np.array(J))
    assert rb.state_names[:10] == ["pn", "pe", "pd", "vn", "ve", "vd", "qx", "qy", "qz", "qw"]
    assert RigidBody(mass=1.0, form="body", attitude="euler").nx == 12


def _energy_momentum(rb, x):
    # mixed form: omega in body, world momentum R J omega
    x = np.atleast_2d(x)
    q = x[:, 6:10]
    w = x[:, 10:13]
    jm = rb.inertia
    e = 0.5 * np.einsum("ni,ij,nj->n", w, jm, w)
    from scipy.spatial.transform import Rotation

    h = np.einsum("nij,nj->ni", Rotation.from_quat(q).as_matrix(), w @ jm.T)
    return e, h


def test_torque_free_energy_momentum_rk4_and_rk45():
    rb = RigidBody(mass=1.0, inertia=J, integrator="rk4")
    x0 = np.concatenate([np.zeros(6), quat_from_euler(0.3, -0.2, 1.0), [1.0, -2.0, 0.5]])
    xs = rb.rollout(x0, np.zeros((5000, 6)), 2e-3)
    e, h = _energy_momentum(rb, xs)
    # RK4, dt = 2 ms over 10 s: relative drift below 1e-8.
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8
    assert np.max(np.abs(h - h[0])) < 1e-8 * np.linalg.norm(h[0])
    res = integrate_adaptive(rb, x0, np.zeros(6), (0.0, 10.0), np.linspace(0, 10, 11),
                             rtol=1e-10, atol=1e-12)
    e, h = _energy_momentum(rb, res.x)
    # RK45 (rtol 1e-10, atol 1e-12): relative drift below 1e-7.
    assert np.max(np.abs(e / e[0] - 1)) < 1e-7
    assert np.max(np.abs(h - h[0])) < 1e-7 * np.linalg.norm(h[0])


def test_intermediate_axis_instability():
    rb = RigidBody(mass=1.0, inertia=np.diag([1.0, 2.0, 3.0]), integrator="rk4")
    out = {}
    for axis in range(3):
        w = np.full(3, 1e-4)
        w[axis] = 2.0
        x0 = np.concatenate([np.zeros(6), [0, 0, 0, 1.0], w])
        xs = rb.rollout(x0, np.zeros((10000, 6)), 2e-3)
        others = [k for k in range(3) if k != axis]
        out[axis] = np.abs(xs[:, 10 + np.array(others)]).max()
    assert out[0] < 1e-3 and out[2] < 1e-3 and out[1] > 1.0, out


def test_three_forms_same_trajectory():
    from scipy.spatial.transform import Rotation

    q = quat_from_euler(0.2, 0.3, -0.4)
    r = Rotation.from_quat(q).as_matrix()
    vi, wb = np.array([1.0, -0.5, 0.2]), np.array([0.4, -0.3, 0.8])
    U = np.tile([0.3, -0.2, -12.0, 0.05, -0.02, 0.01], (500, 1))
    ends = []
    for form in ("inertial", "mixed", "body"):
        rb = RigidBody(mass=1.5, inertia=J, form=form, gravity=9.81, integrator="rk4")
        v = r.T @ vi if form == "body" else vi
        w = r @ wb if form == "inertial" else wb
        xe = rb.rollout(np.concatenate([np.zeros(3), v, q, w]), U, 2e-3)[-1]
        re = Rotation.from_quat(xe[6:10]).as_matrix()
        v_i = re @ xe[3:6] if form == "body" else xe[3:6]
        w_b = re.T @ xe[10:13] if form == "inertial" else xe[10:13]
        ends.append(np.concatenate([xe[:3], v_i, re.ravel(), w_b]))
    np.testing.assert_allclose(ends[1], ends[0], atol=1e-9)
    np.testing.assert_allclose(ends[2], ends[0], atol=1e-9)


def test_quaternion_unit_over_1e5_steps():
    rb = RigidBody(mass=1.0, inertia=J, integrator="euler")
    x0 = np.concatenate([np.zeros(6), [0, 0, 0, 1.0], [3.0, -5.0, 7.0]])
    xs = rb.rollout(x0, np.tile([0, 0, 0, 0.1, 0, -0.1], (100_000, 1)), 1e-3)
    assert np.max(np.abs(np.linalg.norm(xs[:, 6:10], axis=1) - 1)) < 1e-12


def test_hover_holds_position():
    for name in ("crazyflie", "hummingbird"):
        cf = Quadrotor.preset(name)
        w = np.sqrt(cf.mass * 9.81 / (4 * cf.k_f))
        assert cf.hover_speed == pytest.approx(w)
        qs = Quadrotor(cf.config.__class__(**{**cf.config.__dict__, "inputs": "speeds"}),
                       integrator="rk4")
        xs = qs.rollout(qs.hover_state([1.0, 2.0, -3.0]), np.full((2500, 4), w), 2e-3)
        np.testing.assert_allclose(xs[-1, :3], [1.0, 2.0, -3.0], atol=1e-9)
        np.testing.assert_allclose(xs[-1, 3:6], 0.0, atol=1e-9)


def test_mixing_round_trip_and_saturation():
    for layout in ("x", "+"):
        q = Quadrotor(layout=layout, rotor_speed_max=2500.0)
        a, ai = q.mixing_matrix, q.mixing_inverse
        np.testing.assert_allclose(a @ ai, np.eye(4), atol=1e-12)
        t = np.array([0.07, 0.08, 0.06, 0.075])
        np.testing.assert_allclose(q.unmix(q.mix(t)), t, atol=1e-15)
    q = Quadrotor(arm_angles=[0.3, 1.9, 3.5, 5.0], rotor_speed_max=2500.0)
    np.testing.assert_allclose(q.mixing_matrix @ q.mixing_inverse, np.eye(4), atol=1e-10)
    tmax = q.k_f * 2500.0**2
    us, flag = q.saturate([0.05, tmax + 0.01, -0.01, 0.1])
    np.testing.assert_allclose(us, [0.05, tmax, 0.0, 0.1])
    assert flag.tolist() == [False, True, True, False]
    with pytest.raises(ValueError, match="finite"):
        Quadrotor(inputs="speeds").saturate([1.0, np.nan, 1.0, 1.0])


def test_rotor_increments_x_layout_numbering():
    # docs/models/aerial.md, "Quadrotor": 1 front-right, 2 front-left, 3 back-left, 4 back-right.
    q = Quadrotor(integrator="rk4")
    t, d = q.hover_thrust, 0.02 * q.hover_thrust

    def final_euler(u):
        xs = q.rollout(q.hover_state(), np.tile(u, (200, 1)), 1e-3)
        return euler_from_quat(xs[-1, 6:10]), xs[-1]

    e, _ = final_euler([t - d, t + d, t + d, t - d])  # left rotors up: roll right
    assert e[0] > 1e-3 and abs(e[1]) < 1e-9
    e, _ = final_euler([t - d, t - d, t + d, t + d])  # back rotors up: pitch forward
    assert e[1] < -1e-3 and abs(e[0]) < 1e-9
    e, _ = final_euler([t + d, t - d, t + d, t - d])  # CCW pair up: yaw clockwise
    assert e[2] > 1e-4 and abs(e[0]) < 1e-9 and abs(e[1]) < 1e-9
    _, x = final_euler([t + d] * 4)  # all up: climb (p_d decreases)
    assert x[2] < -1e-4


def test_rollout_lanes_match_steps_and_wind_drag():
    q = Quadrotor.preset("hummingbird")
    rng = np.random.default_rng(0)
    x0 = np.tile(q.hover_state(), (19, 1))
    x0[:, 3:6] = rng.normal(size=(19, 3))
    U = np.tile(np.full(4, q.hover_thrust) * 1.01, (30, 1))
    xs = q.rollout(x0, U, 0.01)  # 19 particles: two 8-lane blocks and a scalar tail
    x, xw = x0.copy(), x0.copy()
    for k in range(30):
        x = q.step(x, U[k], 0.01)
        xw = q.step(xw, U[k], 0.01, e=[2.0, 0.0, 0.0])
    np.testing.assert_allclose(xs[:, -1], x, rtol=1e-13, atol=1e-13)
    # wind changes the motion through the drag terms (and only through them)
    assert np.abs(xw - x).max() > 1e-4
    nodrag = Quadrotor(q.config.__class__(**{**q.config.__dict__, "rotor_drag": 0.0,
                                              "body_drag": (0.0, 0.0, 0.0)}))
    np.testing.assert_allclose(nodrag.step(x0, U[0], 0.01, e=[2.0, 0.0, 0.0]),
                               nodrag.step(x0, U[0], 0.01))


def test_jacobians_finite_differences():
    for m, x, u in [
        (Quadrotor.preset("hummingbird"), None, None),
        (FixedWing(), None, None),
    ]:
        if isinstance(m, FixedWing):
            x, u = m.trim(25.0)
            x = x + 0.01
            x[6:10] /= np.linalg.norm(x[6:10])
        else:
            x = m.hover_state()
            x[3:6] = [1.0, -0.5, 0.3]
            x[10:13] = [0.2, -0.1, 0.3]
            u = np.array([1.3, 1.2, 1.25, 1.22])
        fx, fu, fe = m.jacobians(x, u, 0.01, e=[1.0, 0.5, 0.0])
        h = 2e-7  # below the 1e-6 quaternion-norm tolerance of check_state
        for j in range(m.nx):
            dx = np.zeros(m.nx)
            dx[j] = h
            fd = (m.step(x + dx, u, 0.01, e=[1.0, 0.5, 0.0])
                  - m.step(x - dx, u, 0.01, e=[1.0, 0.5, 0.0])) / (2 * h)
            np.testing.assert_allclose(fx[:, j], fd, atol=1e-4 * (1 + np.abs(fd).max()))


def test_fixed_wing_trim_holds_altitude_and_airspeed():
    fw = FixedWing.preset("aerosonde")
    x, u = fw.trim(25.0, altitude=100.0)
    alpha = fw.air_data(x)[1]
    assert 0.0 < alpha < 0.2 and 0.0 < u[3] < 1.0 and -0.5 < u[0] < 0.5
    xs = fw.rollout(x, np.tile(u, (2000, 1)), 0.01)  # 20 s, RK4
    va, _, beta = fw.air_data(xs)
    assert np.max(np.abs(-xs[:, 2] - 100.0)) < 1e-6
    assert np.max(np.abs(va - 25.0)) < 1e-8 and np.max(np.abs(beta)) < 1e-12
    np.testing.assert_allclose(xs[-1, 0], 25.0 * 20.0, rtol=1e-9)


def test_bad_input():
    with pytest.raises(ValueError, match="mass"):
        RigidBody(mass=0.0, inertia=J)
    with pytest.raises(ValueError, match="mass"):
        Quadrotor(mass=-1.0)
    with pytest.raises(ValueError, match="symmetric"):
        RigidBody(mass=1.0, inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="positive definite"):
        RigidBody(mass=1.0, inertia=np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="3x3"):
        Quadrotor(inertia=[1.0, 2.0])
    with pytest.raises(ValueError, match="positive definite"):
        FixedWing(J_xz=2.0)
    rb = RigidBody(mass=1.0, inertia=J)
    with pytest.raises(ValueError, match="unit"):
        rb.step(np.zeros(13), np.zeros(6), 0.01)
    x = np.zeros(13)
    x[9] = 1.1
    with pytest.raises(ValueError, match="unit"):
        rb.rollout(x, np.zeros((3, 6)), 0.01)
    x[9] = 1 + 1e-8  # small drift tolerated
    rb.step(x, np.zeros(6), 0.01)
    re = RigidBody(mass=1.0, inertia=J, attitude="euler")
    with pytest.raises(ValueError, match="singularity"):
        re.step(np.array([0, 0, 0, 0, 0, 0, 0, np.pi / 2, 0, 0, 0, 0.0]), np.zeros(6), 0.01)
    q = Quadrotor(inputs="speeds")
    with pytest.raises(ValueError, match="finite"):
        q.step(q.hover_state(), [1.0, np.inf, 1.0, 1.0], 0.01)
    with pytest.raises(ValueError, match="finite"):
        q.rollout(q.hover_state(), np.full((3, 4), np.nan), 0.01)
    with pytest.raises(ValueError, match="layout"):
        Quadrotor(layout="h")
    with pytest.raises(ValueError, match="spin"):
        Quadrotor(spin=(1, 1, 1, 2))


def _rotorpy_params():
    from rotorpy.vehicles.crazyflie_params import quad_params

    p = dict(quad_params)
    for k in ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap"):
        p[k] = 0.0
    p["motor_noise_std"] = 0.0
    return p


def test_rotorpy_oracle_2s():
    pytest.importorskip("rotorpy")
    from rotorpy.vehicles.multirotor import Multirotor

    p = _rotorpy_params()
    # RotorPy: world z-up, body FLU (x forward, y left, z up). NED/FRD is the rotation by
    # pi about x: P = diag(1, -1, -1) on world and body vectors, q -> (qx, -qy, -qz, qw).
    pos = np.array([p["rotor_pos"][f"r{i}"] for i in range(1, 5)]) * [1, -1, -1]
    ours = Quadrotor(
        mass=p["mass"], inertia=np.diag([p["Ixx"], p["Iyy"], p["Izz"]]),
        arm_length=float(np.linalg.norm(pos[0])),
        arm_angles=tuple(np.arctan2(pos[:, 1], pos[:, 0])),
        spin=tuple(float(s) for s in p["rotor_directions"]),  # RotorPy M_z,FLU = dir k_m w^2
        k_f=p["k_eta"], k_m=p["k_m"], inputs="speeds", motor_lag=p["tau_m"], gravity=9.81,
        integrator="rk4",
    )
    dt, steps = 0.01, 200
    t = np.arange(steps) * dt
    w0 = 1788.53
    cmd = np.stack([w0 + 40 * np.sin(3 * t), w0 + 30 * np.cos(2 * t),
                    w0 - 35 * np.sin(2.5 * t), w0 + 20 * np.sin(4 * t + 1)], axis=1)
    veh = Multirotor(p, control_abstraction="cmd_motor_speeds", aero=False,
                     integrator_kwargs={"method": "RK45", "rtol": 1e-11, "atol": 1e-12})
    q0 = np.array([0.02, -0.01, 0.05, 1.0])
    q0 /= np.linalg.norm(q0)
    state = {"x": np.array([0.1, 0.2, 1.0]), "v": np.array([0.3, -0.2, 0.1]), "q": q0,
             "w": np.array([0.1, -0.2, 0.3]), "wind": np.zeros(3),
             "rotor_speeds": np.full(4, w0)}
    P = np.array([1.0, -1.0, -1.0])
    x0 = np.concatenate([state["x"] * P, state["v"] * P, q0 * [1, -1, -1, 1], state["w"] * P,
                         state["rotor_speeds"]])
    ref = [x0]
    for k in range(steps):
        state = veh.step(state, {"cmd_motor_speeds": cmd[k]}, dt)
        ref.append(np.concatenate([state["x"] * P, state["v"] * P, state["q"] * [1, -1, -1, 1],
                                   state["w"] * P, state["rotor_speeds"]]))
    ref = np.array(ref)
    sub = 5  # RK4 at 2 ms, commands held over RotorPy's 10 ms steps
    xs = ours.rollout(x0, np.repeat(cmd, sub, axis=0), dt / sub)[::sub]
    # The commands make the vehicle tumble and travel metres in 2 s.
    assert np.abs(ref[-1, :3] - ref[0, :3]).max() > 0.5
    np.testing.assert_allclose(xs[:, :3], ref[:, :3], atol=1e-6)
    np.testing.assert_allclose(xs[:, 3:6], ref[:, 3:6], atol=1e-6)
    sign = np.sign(np.sum(xs[:, 6:10] * ref[:, 6:10], axis=1))[:, None]
    np.testing.assert_allclose(xs[:, 6:10], sign * ref[:, 6:10], atol=1e-7)
    np.testing.assert_allclose(xs[:, 10:13], ref[:, 10:13], atol=1e-6)
    np.testing.assert_allclose(xs[:, 13:], ref[:, 13:], rtol=1e-9)


def test_noisy_rollout_and_toml_round_trip(tmp_path):
    from motioncore.noise import Disturbance

    q = Quadrotor.preset("hummingbird")
    x0 = q.hover_state()
    U = np.tile(q.hover_input(), (50, 1))
    wind = Disturbance(np.eye(3) * 4.0)
    a = q.rollout(x0, U, 0.01, noise=wind, n=20, seed=3)
    b = q.rollout(x0, U, 0.01, noise=wind, n=20, seed=3)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (20, 51, 13) and np.abs(a[:, -1, :3]).max() > 1e-4  # gusts push it
    np.testing.assert_allclose(np.linalg.norm(a[..., 6:10], axis=-1), 1.0, atol=1e-12)
    for m in (q, FixedWing.preset("aerosonde"), RigidBody(mass=2.0, inertia=J, form="body")):
        p = tmp_path / f"{m.kind}.toml"
        m.to_toml(p)
        m2 = type(m).from_toml(p)
        assert m2.config == m.config


def test_rotation_from_quat_matches_scipy():
    from motioncore.models.aerial import rotation_from_quat
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(7)
    q = rng.normal(size=(50, 4))
    r = rotation_from_quat(q * 3.0)  # normalized first
    assert r.shape == (50, 3, 3)
    assert np.allclose(r, Rotation.from_quat(q).as_matrix(), atol=1e-14)
    assert np.allclose(rotation_from_quat(q[0]), Rotation.from_quat(q[0]).as_matrix(), atol=1e-14)
    for bad in ([0.0, 0.0, 0.0, 0.0], [np.nan, 0, 0, 1], [0.0, 0.0, 1.0]):
        with pytest.raises(ValueError, match="q: expected"):
            rotation_from_quat(bad)
