"""Floating-base dynamics (docs/models/multibody.md, "Floating base"): a free-flyer root
joint with Pinocchio's conventions.

Oracle: Pinocchio (test extra) with ``JointModelFreeFlyer()`` on the Solo12, ANYmal C and
Talos (reduced) URDFs of example-robot-data; identities of the configuration manifold, of
the centroidal momentum, and of a robot thrown in zero gravity.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from conftest import INERTIAL, assert_dynamics_match_pin, erd_path, rel_err
from motioncore import Robot

TOL = 1e-9

URDFS = {
    "solo12": "solo_description/robots/solo12.urdf",
    "anymal_c": "anymal_c_simple_description/urdf/anymal.urdf",
    "talos_reduced": "talos_data/robots/talos_reduced.urdf",
}


class Pair:
    """Our robot and Pinocchio's model, with the index maps between the joint orders."""

    def __init__(self, name: str):
        self.pin = pin = pytest.importorskip("pinocchio")
        path = erd_path(URDFS[name])
        self.pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        self.pd = self.pm.createData()
        self.r = Robot.from_urdf(path, floating_base=True)
        names = list(self.pm.names)[2:]
        assert self.r.joint_names[0] == "root_joint"
        tree = self.r.joint_names[1:]  # the joints after the free-flyer root
        assert sorted(names) == sorted(tree)
        perm = np.array([tree.index(n) for n in names])
        self.iv = np.r_[0:6, 6 + perm]  # ours[iv] is in pin's order
        self.iq = np.r_[0:7, 7 + perm]

    def q_ours(self, qp):
        q = np.empty_like(qp)
        q[self.iq] = qp
        return q

    def v_ours(self, vp):
        v = np.empty_like(vp)
        v[self.iv] = vp
        return v

    def sample(self, seed: int):
        rng = np.random.default_rng(seed)
        q = self.pin.randomConfiguration(self.pm)
        q[:3] = rng.normal(size=3)
        v, a, tau = (rng.normal(size=self.pm.nv) for _ in range(3))
        return q, v, a, tau


@pytest.fixture(scope="module", params=list(URDFS))
def pair(request):
    return Pair(request.param)


def test_shapes_and_names(pair):
    r, pm = pair.r, pair.pm
    assert isinstance(r, Robot) and r.floating_base
    nj = r.n_joints - 1  # after the root
    assert r.joint_types[0] == "free_flyer" and r.base_name == r.body_names[0]
    assert (r.nq, r.nv) == (pm.nq, pm.nv) == (nj + 7, nj + 6)
    assert len(r.body_names) == nj + 1
    assert r.total_mass == pytest.approx(pair.pin.computeTotalMass(pm), rel=1e-12)


def test_dynamics_against_pinocchio(pair):
    pin, pm, pd, r = pair.pin, pair.pm, pair.pd, pair.r
    for seed in range(3):
        qp, vp, ap, taup = pair.sample(seed)
        q, v, a, tau = pair.q_ours(qp), pair.v_ours(vp), pair.v_ours(ap), pair.v_ours(taup)
        iv = pair.iv
        assert rel_err(r.rnea(q, v, a)[iv], pin.rnea(pm, pd, qp, vp, ap)) < TOL
        assert rel_err(r.gravity(q)[iv], pin.computeGeneralizedGravity(pm, pd, qp)) < TOL
        assert rel_err(r.nonlinear_effects(q, v)[iv],
                       pin.nonLinearEffects(pm, pd, qp, vp)) < TOL
        m_pin = pin.crba(pm, pd, qp)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        assert rel_err(r.mass_matrix(q)[np.ix_(iv, iv)], m_pin) < TOL
        assert rel_err(r.forward_dynamics(q, v, tau)[iv], pin.aba(pm, pd, qp, vp, taup)) < TOL
        assert r.kinetic_energy(q, v) == pytest.approx(
            pin.computeKineticEnergy(pm, pd, qp, vp), rel=TOL)
        assert r.potential_energy(q) == pytest.approx(
            pin.computePotentialEnergy(pm, pd, qp), rel=TOL, abs=1e-9)


def test_external_forces_against_pinocchio(pair):
    pin, pm, pd, r = pair.pin, pair.pm, pair.pd, pair.r
    qp, vp, ap, taup = pair.sample(7)
    q, v, a, tau = pair.q_ours(qp), pair.v_ours(vp), pair.v_ours(ap), pair.v_ours(taup)
    rng = np.random.default_rng(3)
    fe = rng.normal(size=(len(r.body_names), 6))  # ours: [n; f], base first
    # pin: one force per joint, universe first, [f; n] in the joint frame
    names = list(pm.names)
    body_of_joint = {n: k for k, n in enumerate(r.joint_names)}  # root_joint: the base

    def pin_fext(fe):
        fext = [pin.Force.Zero()]
        for n in names[1:]:
            row = fe[body_of_joint[n]]
            fext.append(pin.Force(row[3:], row[:3]))
        return fext

    fext = pin_fext(fe)
    assert rel_err(r.rnea(q, v, a, f_ext=fe)[pair.iv], pin.rnea(pm, pd, qp, vp, ap, fext)) < TOL
    assert rel_err(r.forward_dynamics(q, v, tau, f_ext=fe)[pair.iv],
                   pin.aba(pm, pd, qp, vp, taup, fext)) < TOL
    # a batch: one set of wrenches per configuration (N, n_bodies, 6), or one shared set;
    # 11 rows: a full group of 8 lanes and a remainder
    rows = [pair.sample(20 + k) for k in range(11)]
    fes = rng.normal(size=(11, len(r.body_names), 6))
    Q = np.array([pair.q_ours(x[0]) for x in rows])
    V = np.array([pair.v_ours(x[1]) for x in rows])
    A = np.array([pair.v_ours(x[2]) for x in rows])
    T = np.array([pair.v_ours(x[3]) for x in rows])
    for f_ext, of_row in ((fes, lambda k: fes[k]), (fe, lambda k: fe)):
        tb = r.rnea(Q, V, A, f_ext=f_ext)
        ab = r.forward_dynamics(Q, V, T, f_ext=f_ext)
        for k, (qk, vk, ak, tk) in enumerate(rows):
            fk = pin_fext(of_row(k))
            assert rel_err(tb[k][pair.iv], pin.rnea(pm, pd, qk, vk, ak, fk)) < TOL
            assert rel_err(ab[k][pair.iv], pin.aba(pm, pd, qk, vk, tk, fk)) < TOL
    with pytest.raises(ValueError, match=r"f_ext.*\(11, "):
        r.rnea(Q, V, A, f_ext=fes[:5])
    with pytest.raises(ValueError, match="f_ext"):
        r.rnea(q, v, a, f_ext=fes)  # one configuration, many wrench sets


def test_configuration_manifold_against_pinocchio(pair):
    pin, pm, r = pair.pin, pair.pm, pair.r
    for seed in range(3):
        qp, vp, _, _ = pair.sample(seed)
        q1p, _, _, _ = pair.sample(seed + 10)
        q, v, q1 = pair.q_ours(qp), pair.v_ours(vp), pair.q_ours(q1p)
        assert rel_err(r.integrate(q, v, 0.7)[pair.iq], pin.integrate(pm, qp, 0.7 * vp)) < TOL
        assert rel_err(r.difference(q, q1)[pair.iv], pin.difference(pm, qp, q1p)) < TOL
        # identity difference(q, integrate(q, v, 1)) == v, and a unit quaternion
        qn = r.integrate(q, v, 1.0)
        assert np.linalg.norm(qn[3:7]) == pytest.approx(1.0, abs=1e-15)
        assert np.abs(r.difference(q, qn) - v).max() < 1e-12 * max(1, np.abs(v).max())
    n = r.neutral()
    assert rel_err(n[pair.iq], pin.neutral(pm)) == 0
    qr = r.random_configuration(5)
    assert np.linalg.norm(qr[3:7]) == pytest.approx(1.0)
    lo, hi = np.array(r.lower_limits)[7:], np.array(r.upper_limits)[7:]
    assert np.all((qr[7:] >= np.where(np.isfinite(lo), lo, -np.pi))
                  & (qr[7:] <= np.where(np.isfinite(hi), hi, np.pi)))


def test_centroidal_against_pinocchio(pair):
    pin, pm, pd, r = pair.pin, pair.pm, pair.pd, pair.r
    qp, vp, ap, _ = pair.sample(2)
    q, v, a = pair.q_ours(qp), pair.v_ours(vp), pair.v_ours(ap)
    ag = pin.ccrba(pm, pd, qp, vp)
    assert rel_err(r.centroidal_momentum_matrix(q)[:, pair.iv], ag) < TOL
    h = pin.computeCentroidalMomentum(pm, pd, qp, vp)
    assert rel_err(r.centroidal_momentum(q, v), h.vector) < TOL
    pin.centerOfMass(pm, pd, qp, vp, ap)
    assert rel_err(r.center_of_mass(q), pd.com[0]) < TOL
    assert rel_err(r.com_velocity(q, v), pd.vcom[0]) < TOL
    assert rel_err(r.com_acceleration(q, v, a), pd.acom[0]) < TOL
    dh = pin.computeCentroidalMomentumTimeVariation(pm, pd, qp, vp, ap)
    assert rel_err(r.centroidal_momentum_rate(q, v, a), pd.dhg.vector) < TOL
    assert dh is not None


def test_frames_against_pinocchio(pair):
    pin, pm, pd, r = pair.pin, pair.pm, pair.pd, pair.r
    qp, _, _, _ = pair.sample(4)
    pin.framesForwardKinematics(pm, pd, qp)
    poses = r.forward_kinematics(pair.q_ours(qp))
    checked = 0
    for k, name in enumerate(r.frame_names):
        if pm.existFrame(name, pin.BODY):
            fid = pm.getFrameId(name, pin.BODY)
            assert rel_err(poses[k], pd.oMf[fid].homogeneous) < TOL
            checked += 1
    assert checked >= r.n_joints - 1


def test_batches_match_single_rows():
    p = Pair("solo12")
    r = p.r
    rng = np.random.default_rng(0)
    n = 40
    q = np.array([r.random_configuration(rng) for _ in range(n)])
    v, a = rng.normal(size=(n, r.nv)), rng.normal(size=(n, r.nv))
    tau = rng.normal(size=r.nv)  # shared row
    for k in (0, 17, 39):
        # 8 rows per vector (multibody/batch.rs): up to the lanes' sin_cos rounding
        np.testing.assert_allclose(r.rnea(q, v, a)[k], r.rnea(q[k], v[k], a[k]),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(r.forward_dynamics(q, v, tau)[k],
                                   r.forward_dynamics(q[k], v[k], tau), rtol=1e-12, atol=1e-12)
        assert np.array_equal(r.mass_matrix(q)[k], r.mass_matrix(q[k]))
        assert np.array_equal(r.integrate(q, v, 0.1)[k], r.integrate(q[k], v[k], 0.1))
        assert np.array_equal(r.difference(q, q[::-1])[k], r.difference(q[k], q[n - 1 - k]))
        assert np.array_equal(r.forward_kinematics(q)[k], r.forward_kinematics(q[k]))
        assert r.kinetic_energy(q, v)[k] == r.kinetic_energy(q[k], v[k])
        assert r.potential_energy(q)[k] == r.potential_energy(q[k])
        assert np.array_equal(r.centroidal_momentum_matrix(q)[k],
                              r.centroidal_momentum_matrix(q[k]))


def _world_momentum(r, q, v):
    """Spatial momentum about the world origin, world axes, [linear; angular]."""
    h = r.centroidal_momentum(q, v)
    c = r.center_of_mass(q)
    return np.r_[h[:3], h[3:] + np.cross(c, h[:3])]


def _rot(q):
    x, y, z, w = q[3:7]
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@pytest.mark.parametrize("name", ["solo12", "talos_reduced"])
def test_base_rows_are_momentum_rate_minus_gravity(name):
    """The 6 base rows of rnea(q, v, a) (the wrench on the base, base frame) equal
    d/dt of the total spatial momentum minus the gravity wrench; d/dt by central
    differences along q(t) = q (+) (t v + t^2/2 a), v(t) = v + t a (error O(t^2))."""
    r = Pair(name).r
    rng = np.random.default_rng(1)
    q = r.random_configuration(rng)
    v, a = rng.normal(size=r.nv), rng.normal(size=r.nv)
    eps = 1e-4

    def h_at(t):
        return _world_momentum(r, r.integrate(q, t * v + 0.5 * t * t * a, 1.0), v + t * a)

    dh = (h_at(eps) - h_at(-eps)) / (2 * eps)
    tau = r.rnea(q, v, a)
    rot, p = _rot(q), q[:3]
    f = rot @ tau[:3]
    wrench = np.r_[f, rot @ tau[3:6] + np.cross(p, f)]
    mg = r.total_mass * np.array(r.gravity_vector)
    c = r.center_of_mass(q)
    gravity_wrench = np.r_[mg, np.cross(c, mg)]
    assert rel_err(wrench, dh - gravity_wrench) < 1e-6


def test_thrown_robot_keeps_momentum():
    """No gravity, no torques: RK4 on the manifold (stage velocities combined in the base
    tangent space without the dexp correction, so globally second order in the base
    rotation), 300 steps of 1 ms. The centroidal momentum is conserved and the centre of
    mass moves on a straight line at h_lin / m: bound 1e-7 relative (measured 1.1e-8 on
    the momentum)."""
    r = Pair("solo12").r
    r.gravity_vector = [0.0, 0.0, 0.0]
    rng = np.random.default_rng(2)
    q = r.random_configuration(rng)
    v = rng.normal(size=r.nv)
    zero = np.zeros(r.nv)
    h0 = r.centroidal_momentum(q, v)
    c0 = r.center_of_mass(q)
    dt, steps = 1e-3, 300

    def fd(q, v):
        return r.forward_dynamics(q, v, zero)

    for _ in range(steps):
        k1v, k1a = v, fd(q, v)
        k2v = v + 0.5 * dt * k1a
        k2a = fd(r.integrate(q, k1v, 0.5 * dt), k2v)
        k3v = v + 0.5 * dt * k2a
        k3a = fd(r.integrate(q, k2v, 0.5 * dt), k3v)
        k4v = v + dt * k3a
        k4a = fd(r.integrate(q, k3v, dt), k4v)
        q = r.integrate(q, (k1v + 2 * k2v + 2 * k3v + k4v) / 6, dt)
        v = v + dt * (k1a + 2 * k2a + 2 * k3a + k4a) / 6
    h1 = r.centroidal_momentum(q, v)
    assert rel_err(h1, h0) < 1e-7
    c_line = c0 + steps * dt * h0[:3] / r.total_mass
    assert np.abs(r.center_of_mass(q) - c_line).max() < 1e-7


def test_energies_and_mass_matrix_agree():
    r = Pair("solo12").r
    rng = np.random.default_rng(4)
    q = r.random_configuration(rng)
    v = rng.normal(size=r.nv)
    assert r.kinetic_energy(q, v) == pytest.approx(0.5 * v @ r.mass_matrix(q) @ v, rel=1e-12)


BAD_ROOT = """<robot name="b"><link name="root"/>
<link name="arm"><inertial><mass value="1"/>
<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="j" type="revolute"><parent link="root"/><child link="arm"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


def test_bad_input(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text(BAD_ROOT)
    with pytest.raises(ValueError, match="root link with inertia"):
        Robot.from_urdf(p, floating_base=True)
    Robot.from_urdf(p)  # fine with a fixed base
    r = Pair("solo12").r
    q = r.neutral()
    v = np.zeros(r.nv)
    q0 = q.copy()
    q0[3:7] = 0.0
    for f in (lambda: r.rnea(q0, v, v), lambda: r.mass_matrix(q0),
              lambda: r.forward_dynamics(q0, v, v), lambda: r.integrate(q0, v, 1.0),
              lambda: r.difference(q, q0)):
        with pytest.raises(ValueError, match="non-zero norm"):
            f()
    with pytest.raises(ValueError, match="q"):
        r.rnea(q[:-1], v, v)
    with pytest.raises(ValueError, match="v"):
        r.rnea(q, v[:-1], v)
    with pytest.raises(ValueError, match="f_ext"):
        r.rnea(q, v, v, f_ext=np.zeros((3, 6)))
    qn = q.copy()
    qn[0] = np.nan
    with pytest.raises(ValueError):
        r.gravity(qn)


def test_pickle_and_fixed_base_unchanged():
    p = Pair("solo12")
    r2 = pickle.loads(pickle.dumps(p.r))
    q = p.r.random_configuration(0)
    assert np.array_equal(r2.gravity(q), p.r.gravity(q))
    fixed = Robot.from_urdf(erd_path(URDFS["solo12"]))
    assert fixed.nq == fixed.nv == 12
    # the same robot from URDF text
    r3 = Robot.from_urdf_string(erd_path(URDFS["solo12"]).read_text(), floating_base=True)
    assert type(r3) is type(p.r) and r3.nq == 19
    assert np.array_equal(r3.gravity(q), p.r.gravity(q))


def test_coriolis_matrix(pair):
    """C v = nle - g; Mdot - 2C skew (Mdot by central differences along q (+) t v);
    against Pinocchio's computeCoriolisMatrix (the same factorization)."""
    pin, pm, pd, r = pair.pin, pair.pm, pair.pd, pair.r
    qp, vp, _, _ = pair.sample(6)
    q, v = pair.q_ours(qp), pair.v_ours(vp)
    c = r.coriolis_matrix(q, v)
    assert rel_err(c @ v, r.nonlinear_effects(q, v) - r.gravity(q)) < TOL
    eps = 1e-6
    mdot = (r.mass_matrix(r.integrate(q, v, eps)) - r.mass_matrix(r.integrate(q, v, -eps))) / (
        2 * eps)
    s = mdot - 2 * c
    assert np.abs(s + s.T).max() < 1e-6 * max(1.0, np.abs(mdot).max())
    c_pin = pin.computeCoriolisMatrix(pm, pd, qp, vp)
    assert rel_err(c[np.ix_(pair.iv, pair.iv)], c_pin) < TOL
    assert np.array_equal(r.coriolis_matrix(np.stack([q, q]), v)[1], c)


FLOATING_JOINT_URDF = f"""<robot name="held">
  <link name="a"/>
  <link name="b">{INERTIAL.format(o="0.1 0 0.05", m=1.5)}</link>
  <link name="c">{INERTIAL.format(o="0 0.05 0.1", m=0.7)}</link>
  <link name="d">{INERTIAL.format(o="0.02 0.03 0.2", m=0.4)}</link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
  <joint name="free" type="floating"><parent link="b"/><child link="c"/>
    <origin xyz="0.4 0.1 0" rpy="0.3 0 0"/></joint>
  <joint name="j3" type="revolute"><parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.25"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
</robot>"""


def test_a_floating_joint_inside_the_tree_against_pinocchio():
    """A URDF ``floating`` joint below a revolute one (an object held by an arm) is a
    free flyer where it stands, as Pinocchio's URDF reader makes it: nq = 9, nv = 8;
    rnea, mass matrix, forward dynamics, both derivatives and integrate agree with
    Pinocchio to 1e-9, and a non-unit quaternion of that joint is refused, naming it."""
    pin = pytest.importorskip("pinocchio")
    pm = pin.buildModelFromXML(FLOATING_JOINT_URDF)
    pd = pm.createData()
    r = Robot.from_urdf_string(FLOATING_JOINT_URDF)
    assert (r.nq, r.nv) == (pm.nq, pm.nv) == (9, 8)
    assert r.joint_names == list(pm.names)[1:]
    assert r.joint_types == ["revolute", "free_flyer", "revolute"]
    rng = np.random.default_rng(2)
    quat = rng.normal(size=4)
    q = np.r_[0.3, rng.normal(size=3), quat / np.linalg.norm(quat), -0.7]
    v, a, tau = rng.normal(size=(3, r.nv))
    assert_dynamics_match_pin(pin, pm, pd, r, q, q, v, a, tau, TOL)
    assert rel_err(r.integrate(q, 0.1 * v), pin.integrate(pm, q, 0.1 * v)) < TOL
    bad = q.copy()
    bad[4:8] *= 2.0
    with pytest.raises(ValueError, match=r"free"):
        r.rnea(bad, v, a)
