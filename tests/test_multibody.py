"""Rigid-body dynamics (docs/models/multibody.md; Featherstone 2008): identities on several
robots, closed forms, bad input.

Oracles (Pinocchio, Robotics Toolbox) live in test_multibody_oracles.py.
"""

from __future__ import annotations

import math
from pathlib import Path

import motioncore
import numpy as np
import pytest
from motioncore import DHRow, Robot

DATA = Path(__file__).parent / "data"
TWO_LINK = DATA / "two_link.urdf"


def chain_urdf(n: int, seed: int = 0, branch: bool = False) -> str:
    """A random n-joint URDF (revolute about random axes, some prismatic, fixed extras)."""
    rng = np.random.default_rng(seed)
    links = ['<link name="base"/>']
    joints = []
    for i in range(n):
        m = 0.5 + rng.random()
        d = 0.01 + 0.05 * rng.random(3)
        d = d + 0.3 * np.roll(d, 1)
        com = 0.2 * rng.standard_normal(3)
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}" '
            f'rpy="{rng.random()} {rng.random()} {rng.random()}"/><mass value="{m}"/>'
            f'<inertia ixx="{d[0]}" ixy="0" ixz="0" iyy="{d[1]}" iyz="0" izz="{d[2]}"/>'
            "</inertial></link>"
        )
        parent = "base" if i == 0 else f"l{(i - 1) // 2 if branch else i - 1}"
        kind = "prismatic" if i % 4 == 3 else ("continuous" if i % 4 == 1 else "revolute")
        ax = rng.standard_normal(3) if i % 3 else np.array([0.0, 0.0, 1.0])
        xyz = 0.3 * rng.standard_normal(3)
        rpy = rng.standard_normal(3)
        joints.append(
            f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>'
            f'<axis xyz="{ax[0]} {ax[1]} {ax[2]}"/>'
            '<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>'
        )
        if i % 5 == 2:
            links.append(
                f'<link name="x{i}"><inertial><mass value="0.3"/>'
                '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
                "</inertial></link>"
            )
            joints.append(
                f'<joint name="fx{i}" type="fixed"><parent link="l{i}"/><child link="x{i}"/>'
                '<origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/></joint>'
            )
    return '<robot name="chain">' + "".join(links) + "".join(joints) + "</robot>"


def puma_like_dh() -> list[DHRow]:
    """A Puma-560-like standard DH table (kinematics and rounded dynamics after Corke)."""
    p2 = math.pi / 2
    return [
        DHRow(alpha=p2, mass=0.0, inertia=[0, 0.35, 0]),
        DHRow(a=0.4318, mass=17.4, com=[-0.3638, 0.006, 0.2275], inertia=[0.13, 0.524, 0.539]),
        DHRow(
            a=0.0203,
            d=0.15005,
            alpha=-p2,
            mass=4.8,
            com=[-0.0203, -0.0141, 0.070],
            inertia=[0.066, 0.086, 0.0125],
        ),
        DHRow(d=0.4318, alpha=p2, mass=0.82, com=[0, 0.019, 0], inertia=[1.8e-3, 1.3e-3, 1.8e-3]),
        DHRow(alpha=-p2, mass=0.34, inertia=[0.3e-3, 0.4e-3, 0.3e-3]),
        DHRow(mass=0.09, com=[0, 0, 0.032], inertia=[0.15e-3, 0.15e-3, 0.04e-3]),
    ]


def robots() -> dict[str, Robot]:
    mdh = [
        DHRow(mass=1.0, com=[0.1, 0, 0], inertia=[0.01, 0.02, 0.02]),
        DHRow(a=0.3, alpha=-math.pi / 2, mass=0.8, com=[0.1, 0.05, 0], inertia=[0.01, 0.01, 0.01]),
        DHRow(
            joint="prismatic",
            a=0.2,
            theta=0.3,
            alpha=math.pi / 2,
            mass=0.5,
            inertia=[0.003, 0.003, 0.002],
        ),
        DHRow(a=0.1, alpha=0.4, d=0.2, mass=0.4, com=[0, 0, 0.05], inertia=[0.002, 0.002, 0.001]),
    ]
    return {
        "two_link": Robot.from_urdf(TWO_LINK),
        "chain12": Robot.from_urdf_string(chain_urdf(12, seed=1)),
        "tree9": Robot.from_urdf_string(chain_urdf(9, seed=2, branch=True)),
        "puma_dh": Robot.from_dh(puma_like_dh()),
        "mdh4": Robot.from_mdh(mdh, gravity=[0.3, -1.0, -9.0]),
    }


ROBOTS = robots()


def rel_close(a, b, tol=1e-9):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()) if b.size else 1.0)
    return float(np.abs(a - b).max()) <= tol * scale


def test_exported():
    assert motioncore.Robot is Robot
    assert isinstance(ROBOTS["two_link"], motioncore._core.Robot)
    assert isinstance(ROBOTS["two_link"], Robot)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_identities(name):
    r = ROBOTS[name]
    n = r.nv
    rng = np.random.default_rng(42)
    for _ in range(4):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, n))
        tau = r.rnea(q, qd, qdd)
        assert tau.shape == (n,)
        assert rel_close(r.forward_dynamics(q, qd, tau), qdd, 1e-9)
        m = r.mass_matrix(q)
        assert m.shape == (n, n)
        assert np.allclose(m, m.T, rtol=0, atol=1e-12)
        np.linalg.cholesky(m)
        g = r.gravity(q)
        cols = np.array([r.rnea(q, np.zeros(n), e) - g for e in np.eye(n)]).T
        assert rel_close(cols, m, 1e-10)
        nle = r.nonlinear_effects(q, qd)
        assert rel_close(nle, r.rnea(q, qd, np.zeros(n)), 1e-13)
        assert rel_close(m @ qdd + nle, tau, 1e-10)
        c = r.coriolis_matrix(q, qd)
        assert rel_close(c @ qd, nle - g, 1e-10)
        h = 1e-6
        mdot = (r.mass_matrix(q + h * qd) - r.mass_matrix(q - h * qd)) / (2 * h)
        s = mdot - 2 * c
        assert np.abs(s + s.T).max() < 1e-6 * max(1.0, np.abs(mdot).max())
        # power balance d/dt (T + V) = qd . tau along the motion produced by tau
        acc = r.forward_dynamics(q, qd, tau)
        h = 1e-5

        def energy(sgn, q=q, qd=qd, acc=acc, h=h):
            qs = q + sgn * h * qd + 0.5 * h * h * acc
            qds = qd + sgn * h * acc
            return r.kinetic_energy(qs, qds) + r.potential_energy(qs)

        de = (energy(1) - energy(-1)) / (2 * h)
        assert abs(de - qd @ tau) < 1e-6 * max(1.0, abs(qd @ tau))
        assert math.isclose(r.kinetic_energy(q, qd), 0.5 * qd @ m @ qd, rel_tol=1e-12)


@pytest.mark.parametrize("name", ["chain12", "tree9"])
def test_batch_equals_rows_and_out(name):
    r = ROBOTS[name]
    n = r.nv
    rng = np.random.default_rng(3)
    N = 300
    q, qd, qdd = rng.standard_normal((3, N, n))
    tau = r.rnea(q, qd, qdd)
    assert tau.shape == (N, n)
    # rnea / aba / gravity / nle batches run 8 rows per vector (multibody/batch.rs): equal to
    # the single rows up to the rounding of the lanes' sin_cos (tests/test_multibody_lanes.py)
    def lane_eq(a, b):
        return np.allclose(a, b, rtol=1e-12, atol=1e-12)

    for k in (0, 17, N - 1):
        assert lane_eq(tau[k], r.rnea(q[k], qd[k], qdd[k]))
    assert rel_close(r.forward_dynamics(q, qd, tau), qdd, 1e-8)
    mm = r.mass_matrix(q)
    assert mm.shape == (N, n, n)
    assert np.array_equal(mm[5], r.mass_matrix(q[5]))
    assert lane_eq(r.gravity(q)[9], r.gravity(q[9]))
    assert lane_eq(r.nonlinear_effects(q, qd)[9], r.nonlinear_effects(q[9], qd[9]))
    assert np.array_equal(r.coriolis_matrix(q, qd)[9], r.coriolis_matrix(q[9], qd[9]))
    assert np.array_equal(r.forward_kinematics(q)[9], r.forward_kinematics(q[9]))
    ke = r.kinetic_energy(q, qd)
    assert ke.shape == (N,) and ke[4] == r.kinetic_energy(q[4], qd[4])
    assert r.potential_energy(q)[4] == r.potential_energy(q[4])
    # a (n,) companion is shared by every row
    assert lane_eq(r.rnea(q, qd[0], qdd[0])[3], r.rnea(q[3], qd[0], qdd[0]))
    # out=
    out = np.empty((N, n))
    res = r.rnea(q, qd, qdd, out=out)
    assert res is out and np.array_equal(out, tau)
    o1 = np.empty(n)
    assert r.forward_dynamics(q[0], qd[0], tau[0], out=o1) is o1
    with pytest.raises(ValueError, match="out"):
        r.rnea(q[0], qd[0], qdd[0], out=np.empty(n + 1))
    with pytest.raises(ValueError, match="out"):
        r.rnea(o1, qd[0], qdd[0], out=o1)


def test_pendulum_closed_form():
    m, length, iyy = 1.3, 0.7, 0.05
    urdf = f"""<robot name="pendulum"><link name="base"/>
      <link name="rod"><inertial><origin xyz="{length} 0 0"/><mass value="{m}"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{iyy}"/></inertial></link>
      <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/>
      <axis xyz="0 1 0"/></joint></robot>"""
    r = Robot.from_urdf_string(urdf)
    for q, qd, qdd in [(0.3, -1.0, 2.0), (-2.0, 0.5, -0.7)]:
        tau = r.rnea([q], [qd], [qdd])[0]
        # rotation about +y lowers the rod for q > 0: V = -m g l sin q
        assert math.isclose(
            tau, (iyy + m * length**2) * qdd - m * 9.81 * length * math.cos(q), rel_tol=1e-12
        )
        assert math.isclose(
            r.potential_energy([q]), -m * 9.81 * length * math.sin(q), rel_tol=1e-12
        )
    r.gravity_vector = [0.0, 0.0, -1.62]
    assert r.gravity_vector == [0.0, 0.0, -1.62]
    assert math.isclose(r.gravity([0.0])[0], -m * 1.62 * length, rel_tol=1e-12)


def two_link_closed(q, qd, qdd, g=9.81):
    m1, m2, l1, lc1, lc2, i1, i2 = 2.0, 1.5, 1.0, 0.5, 0.4, 0.2, 0.1
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    m11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i1 + i2
    m12 = m2 * (lc2**2 + l1 * lc2 * c2) + i2
    m22 = m2 * lc2**2 + i2
    h = -m2 * l1 * lc2 * s2
    g1 = (m1 * lc1 + m2 * l1) * g * math.cos(q[0]) + m2 * lc2 * g * math.cos(q[0] + q[1])
    g2 = m2 * lc2 * g * math.cos(q[0] + q[1])
    return np.array(
        [
            m11 * qdd[0] + m12 * qdd[1] + h * (2 * qd[0] * qd[1] + qd[1] ** 2) + g1,
            m12 * qdd[0] + m22 * qdd[1] - h * qd[0] ** 2 + g2,
        ]
    )


def test_two_link_closed_form_urdf_and_dh():
    urdf = Robot.from_urdf(TWO_LINK, gravity=[0, -9.81, 0])
    dh = Robot.from_dh(
        [
            {"a": 1.0, "mass": 2.0, "com": [-0.5, 0, 0], "inertia": [0.01, 0.19, 0.2]},
            {"a": 0.8, "mass": 1.5, "com": [-0.4, 0, 0], "inertia": [0.005, 0.095, 0.1]},
        ],
        gravity=[0, -9.81, 0],
    )
    assert urdf.joint_names == ["shoulder", "elbow"]
    assert dh.joint_names == ["q1", "q2"]
    assert dh.frame_names == ["base", "link1", "link2", "tool"]
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, qd, qdd = rng.standard_normal((3, 2))
        want = two_link_closed(q, qd, qdd)
        assert rel_close(urdf.rnea(q, qd, qdd), want, 1e-12)
        assert rel_close(dh.rnea(q, qd, qdd), want, 1e-12)
        tip = [
            math.cos(q[0]) + 0.8 * math.cos(q[0] + q[1]),
            math.sin(q[0]) + 0.8 * math.sin(q[0] + q[1]),
            0.0,
        ]
        for r in (urdf, dh):
            poses = r.forward_kinematics(q)
            assert poses.shape == (4, 4, 4)
            assert rel_close(poses[r.frame_names.index("tool"), :3, 3], tip, 1e-12)
            assert np.array_equal(poses[:, 3], np.tile([0, 0, 0, 1.0], (4, 1)))


def test_external_force():
    r = Robot.from_urdf(TWO_LINK, gravity=[0, -9.81, 0])
    q = np.array([0.4, 0.0])
    z = np.zeros(2)
    # 3 N along world y at link2's origin (the elbow), given in link2's frame
    f = np.zeros((2, 6))
    f[1, 3:] = 3.0 * np.array([math.sin(q.sum()), math.cos(q.sum()), 0.0])
    d = r.rnea(q, z, z, f_ext=f) - r.rnea(q, z, z)
    assert rel_close(d, [-3.0 * math.cos(q[0]), 0.0], 1e-12)
    assert rel_close(r.forward_dynamics(q, z, r.rnea(q, z, z, f_ext=f), f_ext=f), z, 1e-9)
    batch = r.rnea(np.tile(q, (40, 1)), z, z, f_ext=f)
    assert rel_close(batch[-1], r.rnea(q, z, z, f_ext=f), 1e-14)
    with pytest.raises(ValueError, match="f_ext"):
        r.rnea(q, z, z, f_ext=np.zeros((3, 6)))


def test_bad_input_shapes_and_values():
    r = ROBOTS["two_link"]
    with pytest.raises(ValueError, match=r"q: expected shape \(2,\) or \(N, 2\), got \(3,\)"):
        r.rnea([0, 0, 0], [0, 0], [0, 0])
    with pytest.raises(ValueError, match="v: expected shape"):
        r.rnea([0, 0], [0, 0, 0], [0, 0])
    with pytest.raises(ValueError, match="a: expected shape"):
        r.rnea(np.zeros((5, 2)), np.zeros((5, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="q: expected finite"):
        r.mass_matrix([0.0, float("nan")])
    with pytest.raises(ValueError, match="tau: expected finite"):
        r.forward_dynamics([0, 0], [0, 0], [0, float("inf")])
    with pytest.raises(TypeError, match="q"):
        r.gravity("abc")
    with pytest.raises(ValueError, match="gravity"):
        r.gravity_vector = [0, 0, float("nan")]
    with pytest.raises(ValueError, match='rows\\[1\\]: expected keys among .*the unknown key "b"'):
        Robot.from_dh([{"a": 1.0}, {"b": 2.0}])
    with pytest.raises(ValueError, match="mass"):
        Robot.from_dh([{"a": 1.0, "mass": -1.0}])
    with pytest.raises(ValueError, match="path"):
        Robot.from_urdf(DATA / "does_not_exist.urdf")


def _urdf(joints: str, extra_links: str = "") -> str:
    return (
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
        + extra_links
        + joints
        + "</robot>"
    )


def _j(name, parent, child, kind="revolute"):
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )


def test_bad_urdf_names_the_culprit():
    with pytest.raises(ValueError, match=r'joint "j3".*link "b"'):
        Robot.from_urdf_string(_urdf(_j("j1", "a", "b") + _j("j2", "b", "c") + _j("j3", "c", "b")))
    with pytest.raises(ValueError, match="cycle"):
        Robot.from_urdf_string(_urdf(_j("j1", "b", "c") + _j("j2", "c", "b") + _j("j0", "a", "a")))
    with pytest.raises(ValueError, match=r'joint "j2".*parent link "nope" does not exist'):
        Robot.from_urdf_string(_urdf(_j("j1", "a", "b") + _j("j2", "nope", "c")))
    neg = (
        '<link name="d"><inertial><mass value="-2"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
    )
    with pytest.raises(ValueError, match=r'link "d".*mass'):
        Robot.from_urdf_string(
            _urdf(_j("j1", "a", "b") + _j("j2", "b", "c") + _j("j3", "c", "d"), neg)
        )
    npd = (
        '<link name="d"><inertial><mass value="2"/>'
        '<inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
    )
    with pytest.raises(ValueError, match=r'link "d".*positive'):
        Robot.from_urdf_string(
            _urdf(_j("j1", "a", "b") + _j("j2", "b", "c") + _j("j3", "c", "d"), npd)
        )
    with pytest.raises(ValueError, match=r'joint "free".*Floating'):
        Robot.from_urdf_string(_urdf(_j("free", "a", "b", "spherical") + _j("j2", "b", "c")))
    with pytest.raises(ValueError, match="malformed"):
        Robot.from_urdf_string("<robot name='x'><link")
    with pytest.raises(ValueError, match="several root"):
        Robot.from_urdf_string(_urdf(_j("j1", "a", "b")))


def test_attributes():
    r = Robot.from_urdf(TWO_LINK)
    assert (r.nq, r.nv, r.n_joints, r.n_frames) == (2, 2, 2, 4)
    assert r.joint_types == ["revolute", "revolute"]
    assert r.body_names == ["link1", "link2"]
    assert r.frame_names == ["base", "link1", "link2", "tool"]
    assert r.gravity_vector == [0.0, 0.0, -9.81]
    assert r.lower_limits == [-2.9, -2.5] and r.effort_limits == [100.0, 50.0]
    assert math.isclose(r.total_mass, 3.5)
    assert r.name == "two_link"
    assert "two_link" in repr(r)


def test_threads_batches_and_gravity_setter_do_not_deadlock():
    import threading

    r = Robot.from_urdf_string(chain_urdf(12, seed=1))
    rng = np.random.default_rng(0)
    q = rng.standard_normal((20_000, r.nv))
    results = []

    def worker():
        for _ in range(3):
            results.append(r.rnea(q, q, q))

    t = threading.Thread(target=worker)
    t.start()
    for k in range(200):
        r.gravity_vector = [0.0, 0.0, -9.81 - 1e-3 * (k % 2)]
        r.rnea(q[0], q[0], q[0])
    t.join(timeout=60)
    assert not t.is_alive()
    assert len(results) == 3 and results[0].shape == q.shape
