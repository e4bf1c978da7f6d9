"""Exact dynamics derivatives and frame kinematics, fixed and floating base.

Oracles: Pinocchio's ``computeRNEADerivatives`` / ``computeABADerivatives`` (1e-9) and
``computeFrameJacobian`` / ``getFrameVelocity`` / ``getFrameAcceleration`` /
``getFrameClassicalAcceleration`` (1e-12) on robots of example-robot-data (Panda, UR5,
Solo12 and Talos on a free flyer, ANYmal C on a free flyer), and central finite
differences on the configuration manifold (``q (+) h e_k`` by ``integrate``) to 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import erd_path, rel_err
from motioncore import Robot

ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", False),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False),
    "solo12": ("solo_description/robots/solo12.urdf", True),
    "anymal_c": ("anymal_c_simple_description/urdf/anymal.urdf", True),
    "talos_fb": ("talos_data/robots/talos_reduced.urdf", True),
}


class Pair:
    """Our robot and Pinocchio's model with the index maps between the joint orders."""

    def __init__(self, name: str):
        self.pin = pin = pytest.importorskip("pinocchio")
        sub, floating = ROBOTS[name]
        path = erd_path(sub)
        if floating:
            self.pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        else:
            self.pm = pin.buildModelFromUrdf(str(path))
        self.pd = self.pm.createData()
        self.r = r = Robot.from_urdf(path, floating_base=floating)
        assert (r.nq, r.nv) == (self.pm.nq, self.pm.nv)
        ours = r.joint_names[1:] if floating else r.joint_names
        names = list(self.pm.names)[2:] if floating else list(self.pm.names)[1:]
        assert sorted(names) == sorted(ours)
        perm = np.array([ours.index(n) for n in names], dtype=int)
        b = 6 if floating else 0
        self.iv = np.r_[np.arange(b), b + perm].astype(int)  # ours[iv] is in pin's order
        self.iq = np.r_[np.arange(b + (1 if floating else 0)), b + (1 if floating else 0) + perm]
        self.floating = floating

    def state(self, seed: int):
        """A random state in our order, and the same in Pinocchio's."""
        rng = np.random.default_rng(seed)
        r = self.r
        q = r.random_configuration(rng)
        if not self.floating:
            q = np.clip(q, -2.0, 2.0)
        v, a, tau = rng.normal(size=(3, r.nv))
        qp = q[self.iq]
        return (q, v, a, tau), (qp, v[self.iv], a[self.iv], tau[self.iv])


@pytest.fixture(scope="module", params=list(ROBOTS))
def pair(request):
    return Pair(request.param)


def test_rnea_derivatives_against_pinocchio(pair):
    pin, pm, pd, r, iv = pair.pin, pair.pm, pair.pd, pair.r, pair.iv
    for seed in range(2):
        (q, v, a, _), (qp, vp, ap, _) = pair.state(seed)
        dq, dv, m = r.rnea_derivatives(q, v, a)
        pq, pv, pa = pin.computeRNEADerivatives(pm, pd, qp, vp, ap)
        pa = np.triu(pa) + np.triu(pa, 1).T
        ix = np.ix_(iv, iv)
        assert rel_err(dq[ix], pq) < 1e-9
        assert rel_err(dv[ix], pv) < 1e-9
        assert rel_err(m[ix], pa) < 1e-9
        assert rel_err(m, r.mass_matrix(q)) < 1e-14


def test_forward_dynamics_derivatives_against_pinocchio(pair):
    pin, pm, pd, r, iv = pair.pin, pair.pm, pair.pd, pair.r, pair.iv
    (q, v, _, tau), (qp, vp, _, taup) = pair.state(5)
    dq, dv, minv = r.forward_dynamics_derivatives(q, v, tau)
    pq, pv, pm_inv = pin.computeABADerivatives(pm, pd, qp, vp, taup)
    pm_inv = np.triu(pm_inv) + np.triu(pm_inv, 1).T
    ix = np.ix_(iv, iv)
    assert rel_err(dq[ix], pq) < 1e-9
    assert rel_err(dv[ix], pv) < 1e-9
    assert rel_err(minv[ix], pm_inv) < 1e-9


def _pin_fext(pair, fe):
    """Our wrenches (one ``[n; f]`` row per body, body frame) as Pinocchio's (one
    ``Force(f, n)`` per joint, universe first; body k is the child of joint k)."""
    pin, r = pair.pin, pair.r
    body_of_joint = {n: k for k, n in enumerate(r.joint_names)}
    out = [pin.Force.Zero()]
    for n in list(pair.pm.names)[1:]:
        row = fe[body_of_joint[n]]
        out.append(pin.Force(row[3:], row[:3]))
    return out


def test_derivatives_with_external_forces(pair):
    """With wrenches on every body: Pinocchio's overloads of computeRNEADerivatives /
    computeABADerivatives taking ``fext`` (1e-9), central differences on the manifold
    (1e-6), and batch rows (one set per row, or one shared set) equal to single calls."""
    pin, pm, pd, r, iv = pair.pin, pair.pm, pair.pd, pair.r, pair.iv
    ix = np.ix_(iv, iv)
    (q, v, a, tau), (qp, vp, ap, taup) = pair.state(11)
    fe = np.random.default_rng(4).normal(size=(len(r.body_names), 6))
    fext = _pin_fext(pair, fe)
    dq, dv, m = r.rnea_derivatives(q, v, a, f_ext=fe)
    pq, pv, _ = pin.computeRNEADerivatives(pm, pd, qp, vp, ap, fext)
    assert rel_err(dq[ix], pq) < 1e-9 and rel_err(dv[ix], pv) < 1e-9
    assert rel_err(m, r.mass_matrix(q)) < 1e-14
    assert rel_err(dq, r.rnea_derivatives(q, v, a)[0]) > 1e-6  # the wrenches count
    fq, fv, minv = r.forward_dynamics_derivatives(q, v, tau, f_ext=fe)
    pq, pv, _ = pin.computeABADerivatives(pm, pd, qp, vp, taup, fext)
    assert rel_err(fq[ix], pq) < 1e-9 and rel_err(fv[ix], pv) < 1e-9
    h = 1e-6
    eye = np.eye(r.nv) * h
    qs = np.tile(q, (r.nv, 1))
    qplus, qminus = r.integrate(qs, eye), r.integrate(qs, -eye)
    num = (r.rnea(qplus, v, a, f_ext=fe) - r.rnea(qminus, v, a, f_ext=fe)).T / (2 * h)
    assert rel_err(dq, num) < 1e-6
    num = (r.forward_dynamics(qplus, v, tau, f_ext=fe)
           - r.forward_dynamics(qminus, v, tau, f_ext=fe)).T / (2 * h)
    assert rel_err(fq, num) < 1e-6
    states = [pair.state(30 + k)[0] for k in range(3)]
    Q, V, A, T = (np.array([s[j] for s in states]) for j in range(4))
    fes = np.random.default_rng(5).normal(size=(3, len(r.body_names), 6))
    for f, row in ((fes, lambda k: fes[k]), (fe, lambda k: fe)):
        bq, bv, bm = r.rnea_derivatives(Q, V, A, f_ext=f)
        cq, cv, cm = r.forward_dynamics_derivatives(Q, V, T, f_ext=f)
        for k in range(3):
            one = r.rnea_derivatives(Q[k], V[k], A[k], f_ext=row(k))
            assert np.array_equal(bq[k], one[0]) and np.array_equal(bv[k], one[1])
            one = r.forward_dynamics_derivatives(Q[k], V[k], T[k], f_ext=row(k))
            assert np.array_equal(cq[k], one[0]) and np.array_equal(cv[k], one[1])
    with pytest.raises(ValueError, match=r"^f_ext: expected shape"):
        r.rnea_derivatives(q, v, a, f_ext=fe[:-1])
    with pytest.raises(ValueError, match=r"^f_ext: expected shape"):
        r.forward_dynamics_derivatives(q, v, tau, f_ext=fes)  # one state, many sets
    with pytest.raises(ValueError, match=r"^f_ext: expected finite"):
        r.rnea_derivatives(q, v, a, f_ext=np.full_like(fe, np.nan))


def test_derivatives_are_finite_differences_on_the_manifold(pair):
    r = pair.r
    (q, v, a, tau), _ = pair.state(3)
    h = 1e-6
    dq, dv, _ = r.rnea_derivatives(q, v, a)
    fq, fv, _ = r.forward_dynamics_derivatives(q, v, tau)
    eye = np.eye(r.nv) * h
    qs = np.tile(q, (r.nv, 1))  # one row per direction
    qp, qm = r.integrate(qs, eye), r.integrate(qs, -eye)
    num_q = (r.rnea(qp, v, a) - r.rnea(qm, v, a)).T / (2 * h)
    num_v = (r.rnea(qs, v + eye, a) - r.rnea(qs, v - eye, a)).T / (2 * h)
    assert rel_err(dq, num_q) < 1e-6
    assert rel_err(dv, num_v) < 1e-6
    num_q = (r.forward_dynamics(qp, v, tau) - r.forward_dynamics(qm, v, tau)).T / (2 * h)
    num_v = (r.forward_dynamics(qs, v + eye, tau) - r.forward_dynamics(qs, v - eye, tau)).T / (
        2 * h)
    assert rel_err(fq, num_q) < 1e-6
    assert rel_err(fv, num_v) < 1e-6


def test_derivative_batches_are_the_single_rows():
    r = Pair("solo12").r
    rng = np.random.default_rng(2)
    n = 11  # a group of 8 rows on the vector lanes and a tail of 3
    q = np.array([r.random_configuration(rng) for _ in range(n)])
    v, a = rng.normal(size=(2, n, r.nv))
    dq, dv, m = r.rnea_derivatives(q, v, a)
    fq, fv, mi = r.forward_dynamics_derivatives(q, v[0], a)  # a shared row of v
    out = np.empty((n, 3, r.nv, r.nv))
    res = r.rnea_derivatives(q, v, a, out=out)
    assert all(np.shares_memory(x, out) for x in res)
    for k in range(n):
        one = r.rnea_derivatives(q[k], v[k], a[k])
        assert all(np.array_equal(x[k], y) for x, y in zip((dq, dv, m), one, strict=True))
        one = r.forward_dynamics_derivatives(q[k], v[0], a[k])
        assert all(np.array_equal(x[k], y) for x, y in zip((fq, fv, mi), one, strict=True))
        assert np.array_equal(out[k, 0], dq[k])


REFS = ("local", "world", "local_world_aligned")


def test_frame_kinematics_against_pinocchio(pair):
    pin, pm, pd, r, iv = pair.pin, pair.pm, pair.pd, pair.r, pair.iv
    (q, v, a, _), (qp, vp, ap, _) = pair.state(8)
    pin.forwardKinematics(pm, pd, qp, vp, ap)
    pin.computeJointJacobians(pm, pd, qp)
    pin.updateFramePlacements(pm, pd)
    rf = {"local": pin.LOCAL, "world": pin.WORLD, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED}
    names = [f for f in r.frame_names if pm.existFrame(f, pin.BODY)]
    assert len(names) >= r.n_joints - 1
    for name in names[:: max(1, len(names) // 6)] + [names[-1]]:
        fid = pm.getFrameId(name, pin.BODY)
        for ref in REFS:
            j = r.frame_jacobian(q, name, ref)
            jp = pin.getFrameJacobian(pm, pd, fid, rf[ref])
            assert rel_err(j[:, iv], jp) < 1e-12, (name, ref)
            vel = r.frame_velocity(q, v, name, ref)
            assert rel_err(vel, pin.getFrameVelocity(pm, pd, fid, rf[ref]).vector) < 1e-12
            assert rel_err(vel, j @ v) < 1e-12
            acc = r.frame_acceleration(q, v, a, name, ref)
            assert rel_err(acc, pin.getFrameAcceleration(pm, pd, fid, rf[ref]).vector) < 1e-12
            acc = r.frame_acceleration(q, v, a, name, ref, classical=True)
            want = pin.getFrameClassicalAcceleration(pm, pd, fid, rf[ref]).vector
            assert rel_err(acc, want) < 1e-12


def test_dj_dt_v_is_the_acceleration_at_zero(pair):
    """d/dt (J v) = J a + dJ/dt v: the frame acceleration at a = 0 is the dJ/dt v term,
    checked by central differences of J along q (+) t v."""
    r = pair.r
    (q, v, a, _), _ = pair.state(9)
    name = r.frame_names[-1]
    h = 1e-6
    for ref in ("local", "world"):
        jdot = (r.frame_jacobian(r.integrate(q, v, h), name, ref)
                - r.frame_jacobian(r.integrate(q, v, -h), name, ref)) / (2 * h)
        bias = r.frame_acceleration(q, v, np.zeros(r.nv), name, ref)
        assert rel_err(bias, jdot @ v) < 1e-6
        full = r.frame_acceleration(q, v, a, name, ref)
        assert rel_err(full, bias + r.frame_jacobian(q, name, ref) @ a) < 1e-12


def test_frame_batches_and_bad_input():
    r = Pair("panda").r
    rng = np.random.default_rng(4)
    q = rng.uniform(-1, 1, (9, r.nq))
    v = rng.normal(size=r.nv)
    name = "panda_hand"
    j = r.frame_jacobian(q, name, "world")
    assert j.shape == (9, 6, r.nv)
    k = r.frame_names.index(name)
    for i in (0, 8):
        assert np.array_equal(j[i], r.frame_jacobian(q[i], k, "world"))
        assert np.array_equal(r.frame_velocity(q, v, name)[i], r.frame_velocity(q[i], v, name))
    with pytest.raises(ValueError, match='frame: expected a name of frame_names .* "nope"'):
        r.frame_jacobian(q[0], "nope")
    with pytest.raises(ValueError, match="frame: expected an index in \\[0, .*got 999"):
        r.frame_jacobian(q[0], 999)
    with pytest.raises(TypeError, match="frame"):
        r.frame_jacobian(q[0], 1.5)
    with pytest.raises(ValueError, match="reference"):
        r.frame_jacobian(q[0], name, "base")
    with pytest.raises(ValueError, match="q"):
        r.rnea_derivatives(q[0, :-1], v, v)
    with pytest.raises(ValueError, match="a: expected finite"):
        r.rnea_derivatives(q[0], v, np.full(r.nv, np.nan))
    with pytest.raises(ValueError, match="out"):
        r.rnea_derivatives(q[0], v, v, out=np.empty((3, r.nv, r.nv + 1)))
    fb = Pair("solo12").r
    qf = fb.neutral()
    qf[3:7] = [0.0, 0.0, 0.0, 2.0]
    z = np.zeros(fb.nv)
    for f in (lambda: fb.rnea(qf, z, z), lambda: fb.frame_jacobian(qf, 0),
              lambda: fb.integrate(qf, z), lambda: fb.rnea_derivatives(qf, z, z)):
        with pytest.raises(ValueError, match=r"q: the base quaternion q\[3:7\].*unit quaternion"):
            f()


SINGULAR = """<robot name="s"><link name="base"/>
<link name="arm"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>
<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<link name="finger"/><link name="tip"/>
<joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
<axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
<joint name="knuckle" type="revolute"><parent link="arm"/><child link="finger"/>
<origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
</joint>
<joint name="tipj" type="fixed"><parent link="finger"/><child link="tip"/></joint>
</robot>"""


def test_massless_subtree_forward_dynamics_names_the_joint():
    """A massless subtree (joint "knuckle" moves nothing with mass): rnea, the mass matrix
    and gravity still work (M singular, g from the arm); forward dynamics and its
    derivatives say which joint is singular, for one row and in a batch."""
    r = Robot.from_urdf_string(SINGULAR)
    q, v = np.array([0.3, 0.2]), np.array([0.1, -0.2])
    m = r.mass_matrix(q)
    assert m[1, 1] == 0.0 and m[0, 0] == pytest.approx(1.0 * 0.3**2 + 0.01)
    assert r.gravity(q)[1] == 0.0
    tau = r.rnea(q, v, np.zeros(2))
    assert np.isfinite(tau).all()
    with pytest.raises(ValueError, match='joint "knuckle".*articulated inertia'):
        r.forward_dynamics(q, v, tau)
    with pytest.raises(ValueError, match='row 0 of the batch: joint "knuckle"'):
        r.forward_dynamics(np.tile(q, (5, 1)), v, tau)
    with pytest.raises(ValueError, match='joint "knuckle"'):
        r.forward_dynamics_derivatives(q, v, tau)
    with pytest.raises(ValueError, match='row 0 of the batch: joint "knuckle"'):
        r.forward_dynamics_derivatives(np.tile(q, (9, 1)), v, tau)
    dq, dv, mm = r.rnea_derivatives(q, v, np.zeros(2))
    assert np.array_equal(mm, m)
