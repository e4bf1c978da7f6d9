"""Oracles for the rigid-body dynamics: Pinocchio on the Panda, UR5 and Talos URDFs of
example-robot-data, and the Robotics Toolbox's DH Puma560 and modified-DH Panda.

Both oracles are test extras (pyproject.toml `[project.optional-dependencies] test`); the
tests skip only where they are not installed.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import erd_path, rel_err
from motioncore import Robot

TOL = 1e-9


URDFS = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "talos_reduced": "talos_data/robots/talos_reduced.urdf",
}


@pytest.fixture(scope="module", params=list(URDFS))
def pair(request):
    pin = pytest.importorskip("pinocchio")
    path = erd_path(URDFS[request.param])
    pm = pin.buildModelFromUrdf(str(path))
    r = Robot.from_urdf(path)
    assert pm.nq == pm.nv == r.nv
    pin_names = list(pm.names)[1:]
    assert sorted(pin_names) == sorted(r.joint_names)
    perm = np.array([r.joint_names.index(n) for n in pin_names])  # ours -> pin's order
    return request.param, pin, pm, pm.createData(), r, perm


def test_panda_has_nine_joints():
    r = Robot.from_urdf(erd_path(URDFS["panda"]))
    assert r.nv == 9
    assert r.joint_names[-2:] == ["panda_finger_joint1", "panda_finger_joint2"]
    assert r.joint_types[-1] == "prismatic"


def test_against_pinocchio(pair):
    name, pin, pm, pd, r, p = pair
    n = r.nv
    rng = np.random.default_rng(7)
    lo = np.maximum(np.array(r.lower_limits), -2.0)
    hi = np.minimum(np.array(r.upper_limits), 2.0)
    for _ in range(5):
        q = rng.uniform(lo, hi)
        qd, qdd = rng.uniform(-1, 1, (2, n))
        qp, qdp, qddp = q[p], qd[p], qdd[p]
        tau = r.rnea(q, qd, qdd)
        assert rel_err(tau[p], pin.rnea(pm, pd, qp, qdp, qddp)) < TOL, name
        m = pin.crba(pm, pd, qp)
        m = np.triu(m) + np.triu(m, 1).T
        assert rel_err(r.mass_matrix(q)[np.ix_(p, p)], m) < TOL, name
        assert rel_err(r.forward_dynamics(q, qd, tau)[p], pin.aba(pm, pd, qp, qdp, tau[p])) < TOL
        assert rel_err(r.gravity(q)[p], pin.computeGeneralizedGravity(pm, pd, qp)) < TOL
        assert rel_err(r.nonlinear_effects(q, qd)[p], pin.nonLinearEffects(pm, pd, qp, qdp)) < TOL
        c = pin.computeCoriolisMatrix(pm, pd, qp, qdp)
        assert rel_err(r.coriolis_matrix(q, qd)[np.ix_(p, p)], c) < TOL
        ke = pin.computeKineticEnergy(pm, pd, qp, qdp)
        assert abs(r.kinetic_energy(q, qd) - ke) < TOL * max(1.0, abs(ke))
        pe = pin.computePotentialEnergy(pm, pd, qp)
        assert abs(r.potential_energy(q) - pe) < TOL * max(1.0, abs(pe))


def test_frames_against_pinocchio(pair):
    name, pin, pm, pd, r, p = pair
    q = np.random.default_rng(1).uniform(-1, 1, r.nv)
    pin.framesForwardKinematics(pm, pd, q[p])
    poses = r.forward_kinematics(q)
    assert poses.shape == (r.n_frames, 4, 4)
    checked = 0
    for k, fname in enumerate(r.frame_names):
        if pm.existFrame(fname):
            want = pd.oMf[pm.getFrameId(fname)].homogeneous
            assert rel_err(poses[k], want) < TOL, fname
            checked += 1
    assert checked == r.n_frames


def test_external_forces_against_pinocchio(pair):
    name, pin, pm, pd, r, p = pair
    n = r.nv
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-1, 1, (3, n))
    f = rng.standard_normal((n, 6))  # [moment; force] per body, body frame
    fext = [pin.Force.Zero()] + [pin.Force(f[i, 3:], f[i, :3]) for i in p]  # pin: (linear, angular)
    want = pin.rnea(pm, pd, q[p], qd[p], qdd[p], fext)
    assert rel_err(r.rnea(q, qd, qdd, f_ext=f)[p], want) < TOL
    tau = r.rnea(q, qd, qdd, f_ext=f)
    assert rel_err(r.forward_dynamics(q, qd, tau, f_ext=f), qdd) < TOL


def test_batch_against_pinocchio(pair):
    name, pin, pm, pd, r, p = pair
    n = r.nv
    rng = np.random.default_rng(11)
    q, qd, qdd = rng.uniform(-1, 1, (3, 64, n))
    tau = r.rnea(q, qd, qdd)
    for k in (0, 33, 63):
        assert rel_err(tau[k][p], pin.rnea(pm, pd, q[k][p], qd[k][p], qdd[k][p])) < TOL


def rtb_robot(name: str):
    rtb = pytest.importorskip("roboticstoolbox")
    robot = getattr(rtb.models.DH, name)()
    # compare the rigid-body dynamics only: no friction, no motor (armature) inertia
    robot = robot.nofriction(coulomb=True, viscous=True)
    for link in robot.links:
        link.Jm = 0.0
    rows = [
        dict(
            joint="revolute" if link.isrevolute else "prismatic",
            a=link.a,
            alpha=link.alpha,
            d=link.d,
            theta=link.theta,
            offset=link.offset,
            mass=link.m,
            com=list(link.r),
            inertia=np.asarray(link.I).tolist(),
        )
        for link in robot.links
    ]
    ctor = Robot.from_mdh if robot.mdh else Robot.from_dh
    return robot, ctor(rows, base=robot.base.A, tool=robot.tool.A)


@pytest.mark.parametrize("name,mdh", [("Puma560", False), ("Panda", True)])
def test_against_robotics_toolbox(name, mdh):
    robot, r = rtb_robot(name)
    assert bool(robot.mdh) == mdh
    # roboticstoolbox-python's `gravity` is the gravitational acceleration vector,
    # (0, 0, -9.81) by default, the same sign as ours (the MATLAB toolbox of old used
    # +9.81 for the same pull); pass it explicitly so a change of default shows up here.
    g = np.array([0.0, 0.0, -9.81])
    robot.gravity = g
    assert r.gravity_vector == list(g)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, robot.n))
        assert rel_err(r.rnea(q, qd, qdd), robot.rne(q, qd, qdd)) < TOL, name
        assert rel_err(r.gravity(q), robot.rne(q, 0 * q, 0 * q)) < TOL
        assert rel_err(r.mass_matrix(q), robot.inertia(q)) < TOL
        tool = r.forward_kinematics(q)[r.frame_names.index("tool")]
        assert rel_err(tool, robot.fkine(q).A) < TOL
