"""URDF ``planar`` joints (docs/models/multibody.md): three degrees of freedom in the plane
normal to the joint's axis, ``q = [x, y, theta]``, ``v = [vx, vy, wz]`` in the child frame.

Oracles: Pinocchio's ``JointModelPlanar`` (test extra), whose coordinates are ``[x, y,
cos theta, sin theta]``; a free body in the plane, whose centre of mass moves on a straight
line at constant speed while it turns at a constant rate.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import INERTIAL, assert_dynamics_match_pin, rel_err
from motioncore import Robot
from motioncore.models import RobotDynamics

TOL = 1e-9

# A mobile base on the floor (planar root), an arm joint, a planar joint in a tilted plane
# (a tray sliding on the arm), a last revolute joint.
PLANAR_URDF = f"""<robot name="planar">
  <link name="floor"/>
  <link name="base">{INERTIAL.format(o="0.1 0 0.05", m=4.0)}</link>
  <link name="arm">{INERTIAL.format(o="0 0.05 0.1", m=0.7)}</link>
  <link name="tray">{INERTIAL.format(o="0.02 0.03 0.0", m=0.4)}</link>
  <link name="tip">{INERTIAL.format(o="0 0 0.05", m=0.2)}</link>
  <joint name="drive" type="planar"><parent link="floor"/><child link="base"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 0 0.3" rpy="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
  <joint name="slide" type="planar"><parent link="arm"/><child link="tray"/>
    <origin xyz="0 0 0.4" rpy="0.3 -0.2 0"/><axis xyz="0 0 1"/></joint>
  <joint name="wrist" type="revolute"><parent link="tray"/><child link="tip"/>
    <origin xyz="0 0 0.05"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
</robot>"""


def to_pin(r: Robot, q: np.ndarray) -> np.ndarray:
    """Our ``[x, y, theta]`` of each planar joint as Pinocchio's ``[x, y, cos, sin]``."""
    out = []
    for t, k, n in zip(r.joint_types, r.idx_qs, r.nqs, strict=True):
        if t == "planar":
            out += [q[k], q[k + 1], np.cos(q[k + 2]), np.sin(q[k + 2])]
        else:
            out += list(q[k:k + n])
    return np.array(out)


@pytest.mark.parametrize("floating", [False, True])
def test_planar_joints_against_pinocchio(floating):
    """rnea, mass matrix, gravity, forward dynamics, both derivatives, a frame Jacobian in
    the three references, integrate and difference agree with Pinocchio to 1e-9, on a
    fixed base and on a free-flyer base."""
    pin = pytest.importorskip("pinocchio")
    if floating:
        # a free-flying platform (the root link, with mass) carrying the planar base
        text = PLANAR_URDF.replace('<link name="floor"/>', '<link name="floor">'
                                   + INERTIAL.format(o="0 0 -0.1", m=10.0) + "</link>")
        pm = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
        r = Robot.from_urdf_string(text, floating_base=True)
    else:
        pm = pin.buildModelFromXML(PLANAR_URDF)
        r = Robot.from_urdf_string(PLANAR_URDF)
    pd = pm.createData()
    types = ["planar", "revolute", "planar", "revolute"]
    assert r.joint_types == (["free_flyer"] if floating else []) + types
    assert (r.nv, pm.nv) == (r.nv, r.nv) and r.nq == pm.nq - 2
    assert r.nqs == ([7] if floating else []) + [3, 1, 3, 1]
    assert r.nvs == ([6] if floating else []) + [3, 1, 3, 1]
    assert r.joint_names == list(pm.names)[1:]
    rng = np.random.default_rng(4)
    q = r.random_configuration(rng)
    v, a, tau = rng.normal(size=(3, r.nv))
    qp = to_pin(r, q)
    assert_dynamics_match_pin(pin, pm, pd, r, q, qp, v, a, tau, TOL)
    pin.computeJointJacobians(pm, pd, qp)
    pin.updateFramePlacements(pm, pd)
    fid = pm.getFrameId("tip")
    for ref, pref in [("world", pin.WORLD), ("local", pin.LOCAL),
                      ("local_world_aligned", pin.LOCAL_WORLD_ALIGNED)]:
        want = pin.getFrameJacobian(pm, pd, fid, pref)
        assert rel_err(r.frame_jacobian(q, "tip", ref), want) < 1e-12, ref
    dx = 0.3 * v
    q1 = r.integrate(q, dx)
    assert rel_err(to_pin(r, q1), pin.integrate(pm, qp, dx)) < TOL
    assert rel_err(r.difference(q, q1), dx) < TOL
    assert rel_err(r.difference(q, q1), pin.difference(pm, qp, to_pin(r, q1))) < TOL


def test_planar_joint_coordinates_and_names():
    """The layout of ``q`` and ``v``: ``idx_qs``, ``nqs``, neutral and random
    configurations, the motion model's state names; limits do not apply."""
    r = Robot.from_urdf_string(PLANAR_URDF)
    assert (r.nq, r.nv) == (8, 8)
    assert r.idx_qs == r.idx_vs == [0, 3, 4, 7]
    assert np.array_equal(r.neutral(), np.zeros(8))
    q = r.random_configuration(1)
    assert np.all(np.abs(q) <= np.pi)
    lo, hi = np.asarray(r.lower_limits), np.asarray(r.upper_limits)
    assert np.isinf(lo[:3]).all() and np.isinf(hi[4:7]).all() and np.isfinite(lo[3])
    names = RobotDynamics(r).state_names
    assert names[:4] == ["drive.x", "drive.y", "drive.theta", "shoulder"]
    assert names[8:11] == ["drive.vx", "drive.vy", "drive.wz"]
    # a joint-space controller's q_ref - q is not a velocity error on a planar joint
    with pytest.raises(ValueError, match=r'one-coordinate joints.*planar joint "drive"'):
        RobotDynamics(r, controller="pd_gravity", kp=[1.0] * 8, kd=[1.0] * 8)


FREE_BODY = """<robot name="puck"><link name="table"/>
  <link name="puck"><inertial><origin xyz="0.2 -0.1 0.05" rpy="0.3 0.1 0"/>
    <mass value="1.5"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
  </inertial></link>
  <joint name="slide" type="planar"><parent link="table"/><child link="puck"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.5"/><axis xyz="0 0 1"/></joint></robot>"""


def test_a_free_puck_slides_straight_and_turns_at_a_constant_rate():
    """A body on a frictionless table (no force in the plane, gravity normal to it): its
    centre of mass moves on a straight line at constant speed and its angle grows
    linearly, though its joint frame (off the centre of mass) swings around it; RK4 over
    2,000 steps through the motion model's tangent map."""
    r = Robot.from_urdf_string(FREE_BODY)
    m = RobotDynamics(r, integrator="rk4")
    q0 = np.array([0.3, -0.2, 0.7])
    v0 = np.array([0.8, -0.4, 2.0])
    dt, steps = 1e-3, 2000
    X = m.rollout(np.r_[q0, v0], np.zeros((steps, m.nu)), dt)
    c0 = r.center_of_mass(q0)
    vc = (r.centroidal_momentum_matrix(q0) @ v0)[:3] / r.total_mass
    for k in (steps // 4, steps):
        t = k * dt
        np.testing.assert_allclose(r.center_of_mass(X[k, :3]), c0 + vc * t, atol=1e-9)
        assert abs(X[k, 2] - (q0[2] + v0[2] * t)) < 1e-9
    # the joint frame does not move straight: its speed in the plane changes
    speed = np.linalg.norm(np.diff(X[:, :2], axis=0), axis=1) / dt
    assert speed.max() - speed.min() > 0.1


def test_a_planar_joint_with_another_normal_moves_in_its_plane():
    """The URDF axis of a planar joint is the plane's normal: with the normal along x,
    the body moves in the y-z plane of its joint frame and turns about x."""
    text = FREE_BODY.replace('<axis xyz="0 0 1"/>', '<axis xyz="1 0 0"/>')
    r = Robot.from_urdf_string(text)
    q = np.array([0.4, -0.3, 0.9])
    k = r.frame_names.index("puck")
    f0, f1 = r.forward_kinematics(np.zeros(3))[k], r.forward_kinematics(q)[k]
    rel = np.linalg.inv(f0) @ f1
    assert abs(rel[0, 3]) < 1e-14 and abs(np.hypot(rel[1, 3], rel[2, 3]) - 0.5) < 1e-14
    c, s = np.cos(0.9), np.sin(0.9)
    np.testing.assert_allclose(rel[:3, :3], [[1, 0, 0], [0, c, -s], [0, s, c]], atol=1e-14)
