//! Identity and closed-form tests of the multibody algorithms (no Python).

use super::aba::aba;
use super::coriolis::coriolis_matrix;
use super::crba::crba;
use super::dh::{from_dh, DhConvention, DhRow};
use super::energy::{kinetic_energy, potential_energy};
use super::kinematics::{forward_kinematics, frame_poses};
use super::rnea::{gravity, nonlinear_effects, rnea, rnea_flat};
use super::spatial::{rpy, Force, Inertia, Se3};
use super::urdf::from_urdf_str;
use super::*;
use crate::error::Error;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const TWO_LINK: &str = include_str!("../../../tests/data/two_link.urdf");

pub(super) struct Rng(pub(super) u64);
impl Rng {
    pub(super) fn f(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
    pub(super) fn v3(&mut self) -> Vector3<f64> {
        Vector3::new(self.f(), self.f(), self.f())
    }
    pub(super) fn vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.f()).collect()
    }
    pub(super) fn inertia(&mut self) -> Inertia<f64> {
        let m = 0.5 + self.f().abs() * 3.0;
        let r = rpy(self.f(), self.f(), self.f());
        let d = Vector3::new(
            0.1 + self.f().abs(),
            0.1 + self.f().abs(),
            0.1 + self.f().abs(),
        );
        let d = Vector3::new(d.x + d.y * 0.3, d.y + d.z * 0.3, d.z + d.x * 0.3) * 0.1;
        Inertia::from_com(
            m,
            self.v3() * 0.3,
            r * Matrix3::from_diagonal(&d) * r.transpose(),
        )
    }
}

/// A branching tree with general axes, prismatic joints and merged fixed bodies.
pub(super) fn random_tree(seed: u64) -> Model {
    let parents: [Option<usize>; 8] = [
        None,
        Some(0),
        Some(1),
        Some(1),
        Some(3),
        Some(0),
        Some(5),
        Some(2),
    ];
    tree_of(seed, &parents)
}

/// A tree of revolute, continuous and prismatic joints with random axes, placements and
/// inertias, joint `i` on the body of `parents[i]` (at least five joints: joint 4 carries
/// a fixed body and a frame).
pub(super) fn tree_of(seed: u64, parents: &[Option<usize>]) -> Model {
    let mut r = Rng(seed);
    let mut b = ModelBuilder::new("random");
    for (i, p) in parents.iter().enumerate() {
        let kind = match i % 3 {
            0 => JointType::Revolute,
            1 => JointType::Continuous,
            _ => JointType::Prismatic,
        };
        let axis = if i == 1 { Vector3::z() } else { r.v3() };
        let origin = Se3::new(rpy(r.f(), r.f(), r.f()), r.v3() * 0.5);
        let inertia = r.inertia();
        b.add_joint(
            &format!("j{i}"),
            &format!("b{i}"),
            kind,
            *p,
            origin,
            axis,
            inertia,
            Limits::default(),
        )
        .unwrap();
        if i == 4 {
            let pl = Se3::new(rpy(r.f(), r.f(), r.f()), r.v3());
            let extra = r.inertia();
            b.attach_inertia(Some(4), &pl, &extra);
            b.add_frame("fixed_on_b4", Some(4), pl);
        }
    }
    b.build()
}

fn two_link() -> Model {
    let mut m = from_urdf_str(TWO_LINK).unwrap();
    m.set_gravity(Vector3::new(0.0, -9.81, 0.0));
    m
}

fn models() -> Vec<Model> {
    vec![
        random_tree(1),
        random_tree(2),
        two_link(),
        from_urdf_str(TWO_LINK).unwrap(),
    ]
}

fn mass(m: &Model, d: &mut Data, q: &[f64]) -> DMatrix<f64> {
    let n = m.nb();
    let mut out = vec![0.0; n * n];
    crba(m, d, q, &mut out).unwrap();
    DMatrix::from_row_slice(n, n, &out)
}

fn coriolis(m: &Model, d: &mut Data, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    let n = m.nb();
    let mut out = vec![0.0; n * n];
    coriolis_matrix(m, d, q, qd, &mut out).unwrap();
    DMatrix::from_row_slice(n, n, &out)
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
}

#[test]
fn aba_inverts_rnea_and_mass_matrix_matches_rnea_columns() {
    for (k, m) in models().iter().enumerate() {
        let n = m.nb();
        let mut d = Data::new(m);
        let mut r = Rng(100 + k as u64);
        for _ in 0..5 {
            let (q, qd, qdd) = (r.vec(n), r.vec(n), r.vec(n));
            let mut tau = vec![0.0; n];
            rnea(m, &mut d, &q, &qd, &qdd, None, &mut tau).unwrap();
            let mut qdd2 = vec![0.0; n];
            aba(m, &mut d, &q, &qd, &tau, None, &mut qdd2).unwrap();
            assert!(close(&qdd2, &qdd, 1e-10), "model {k}: {qdd2:?} vs {qdd:?}");
            // M symmetric PD and = columns of rnea(q, 0, e_j) - g(q)
            let mm = mass(m, &mut d, &q);
            assert!((&mm - mm.transpose()).abs().max() < 1e-12);
            assert!(mm.clone().cholesky().is_some(), "M not PD");
            let mut g = vec![0.0; n];
            gravity(m, &mut d, &q, &mut g).unwrap();
            for j in 0..n {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                let mut col = vec![0.0; n];
                rnea(m, &mut d, &q, &vec![0.0; n], &e, None, &mut col).unwrap();
                for i in 0..n {
                    assert!((col[i] - g[i] - mm[(i, j)]).abs() < 1e-10);
                }
            }
            // tau = M qdd + nle
            let mut nle = vec![0.0; n];
            nonlinear_effects(m, &mut d, &q, &qd, &mut nle).unwrap();
            let mut t0 = vec![0.0; n];
            rnea(m, &mut d, &q, &qd, &vec![0.0; n], None, &mut t0).unwrap();
            assert!(close(&nle, &t0, 1e-14));
            let lhs = &mm * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&nle);
            assert!(close(lhs.as_slice(), &tau, 1e-10));
        }
    }
}

#[test]
fn coriolis_matrix_factorizes_nle_and_mdot_minus_2c_is_skew() {
    for (k, m) in models().iter().enumerate() {
        let n = m.nb();
        let mut d = Data::new(m);
        let mut r = Rng(200 + k as u64);
        for _ in 0..3 {
            let (q, qd) = (r.vec(n), r.vec(n));
            let c = coriolis(m, &mut d, &q, &qd);
            let mut nle = vec![0.0; n];
            nonlinear_effects(m, &mut d, &q, &qd, &mut nle).unwrap();
            let mut g = vec![0.0; n];
            gravity(m, &mut d, &q, &mut g).unwrap();
            let cqd = &c * DVector::from_column_slice(&qd);
            let want: Vec<f64> = nle.iter().zip(&g).map(|(a, b)| a - b).collect();
            assert!(close(cqd.as_slice(), &want, 1e-10), "model {k}");
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
            let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
            let mdot = (mass(m, &mut d, &qp) - mass(m, &mut d, &qm)) / (2.0 * h);
            let s = &mdot - &c * 2.0;
            let skew = (&s + s.transpose()).abs().max();
            assert!(skew < 1e-7 * (1.0 + mdot.abs().max()), "model {k}: {skew}");
        }
    }
}

#[test]
fn power_balance() {
    for (k, m) in models().iter().enumerate() {
        let n = m.nb();
        let mut d = Data::new(m);
        let mut r = Rng(300 + k as u64);
        let (q, qd, tau) = (r.vec(n), r.vec(n), r.vec(n));
        let mut qdd = vec![0.0; n];
        aba(m, &mut d, &q, &qd, &tau, None, &mut qdd).unwrap();
        let h = 1e-5;
        let mut energy = |s: f64| {
            let qs: Vec<f64> = (0..n)
                .map(|i| q[i] + s * h * qd[i] + 0.5 * h * h * qdd[i])
                .collect();
            let qds: Vec<f64> = (0..n).map(|i| qd[i] + s * h * qdd[i]).collect();
            kinetic_energy(m, &mut d, &qs, &qds).unwrap()
                + potential_energy(m, &mut d, &qs).unwrap()
        };
        let de = (energy(1.0) - energy(-1.0)) / (2.0 * h);
        let p: f64 = qd.iter().zip(&tau).map(|(a, b)| a * b).sum();
        assert!(
            (de - p).abs() < 1e-6 * (1.0 + p.abs()),
            "model {k}: {de} vs {p}"
        );
        // T = 1/2 qd^T M qd
        let mm = mass(m, &mut d, &q);
        let v = DVector::from_column_slice(&qd);
        let t = 0.5 * v.dot(&(&mm * &v));
        assert!((kinetic_energy(m, &mut d, &q, &qd).unwrap() - t).abs() < 1e-12 * (1.0 + t));
    }
}

#[test]
fn pendulum_closed_form() {
    // a rod of mass m, centre of mass at l along x, rotating about y, gravity -z
    let (m, l, iyy) = (1.3, 0.7, 0.05);
    let mut b = ModelBuilder::new("pendulum");
    let inertia = Inertia::from_com(
        m,
        Vector3::new(l, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.01, iyy, iyy)),
    );
    b.add_joint(
        "j",
        "rod",
        JointType::Continuous,
        None,
        Se3::identity(),
        Vector3::y(),
        inertia,
        Limits::default(),
    )
    .unwrap();
    let model = b.build();
    let mut d = Data::new(&model);
    for &(q, qd, qdd) in &[(0.3, -1.0, 2.0), (-2.0, 0.5, -0.7), (1.2, 3.0, 0.0)] {
        let mut tau = [0.0];
        rnea(&model, &mut d, &[q], &[qd], &[qdd], None, &mut tau).unwrap();
        // z of the com = -l sin q, V = -m g l sin q, tau = (I + m l^2) qdd - m g l cos q
        let want = (iyy + m * l * l) * qdd - m * 9.81 * l * f64::cos(q);
        assert!((tau[0] - want).abs() < 1e-12, "{} vs {want}", tau[0]);
        let v = potential_energy(&model, &mut d, &[q]).unwrap();
        assert!((v + m * 9.81 * l * q.sin()).abs() < 1e-12);
    }
}

/// Closed form of the planar 2R arm (Spong, Hutchinson, Vidyasagar, §7.4), gravity -y.
fn two_link_closed(q: &[f64], qd: &[f64], qdd: &[f64]) -> [f64; 2] {
    let (m1, m2, l1, lc1, lc2, i1, i2, g) = (2.0, 1.5, 1.0, 0.5, 0.4, 0.2, 0.1, 9.81);
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
    let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    let m22 = m2 * lc2 * lc2 + i2;
    let h = -m2 * l1 * lc2 * s2;
    let g1 = (m1 * lc1 + m2 * l1) * g * q[0].cos() + m2 * lc2 * g * (q[0] + q[1]).cos();
    let g2 = m2 * lc2 * g * (q[0] + q[1]).cos();
    [
        m11 * qdd[0] + m12 * qdd[1] + h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + g1,
        m12 * qdd[0] + m22 * qdd[1] - h * qd[0] * qd[0] + g2,
    ]
}

fn two_link_dh(conv: DhConvention) -> Model {
    let link = |a: f64, mass: f64, com: f64, izz: f64, iyy: f64, ixx: f64| DhRow {
        a,
        mass,
        com: [com, 0.0, 0.0],
        inertia: [[ixx, 0.0, 0.0], [0.0, iyy, 0.0], [0.0, 0.0, izz]],
        ..DhRow::default()
    };
    let rows = match conv {
        // frames at the link ends: the centre of mass is behind the frame
        DhConvention::Standard => vec![
            link(1.0, 2.0, -0.5, 0.2, 0.19, 0.01),
            link(0.8, 1.5, -0.4, 0.1, 0.095, 0.005),
        ],
        // frames at the joints: a_{i-1} is the previous link's length
        DhConvention::Modified => vec![
            link(0.0, 2.0, 0.5, 0.2, 0.19, 0.01),
            link(1.0, 1.5, 0.4, 0.1, 0.095, 0.005),
        ],
    };
    let tool = match conv {
        DhConvention::Standard => Se3::identity(),
        DhConvention::Modified => Se3::translation(Vector3::new(0.8, 0.0, 0.0)),
    };
    let mut m = from_dh(&rows, conv, Se3::identity(), tool).unwrap();
    m.set_gravity(Vector3::new(0.0, -9.81, 0.0));
    m
}

#[test]
fn two_link_closed_form_urdf_dh_mdh() {
    let mut r = Rng(5);
    for m in [
        two_link(),
        two_link_dh(DhConvention::Standard),
        two_link_dh(DhConvention::Modified),
    ] {
        let mut d = Data::new(&m);
        for _ in 0..5 {
            let (q, qd, qdd) = (r.vec(2), r.vec(2), r.vec(2));
            let mut tau = [0.0; 2];
            rnea(&m, &mut d, &q, &qd, &qdd, None, &mut tau).unwrap();
            let want = two_link_closed(&q, &qd, &qdd);
            assert!(close(&tau, &want, 1e-12), "{}: {tau:?} vs {want:?}", m.name);
            // the tool frame sits at the tip
            let k = m.frame_index("tool").unwrap();
            forward_kinematics(&m, &mut d, &q).unwrap();
            let p = d.o_m_f[k].pos;
            let tip = [
                q[0].cos() + 0.8 * (q[0] + q[1]).cos(),
                q[0].sin() + 0.8 * (q[0] + q[1]).sin(),
                0.0,
            ];
            assert!(
                close(p.as_slice(), &tip, 1e-12),
                "{}: {p:?} vs {tip:?}",
                m.name
            );
        }
    }
}

#[test]
fn frames_and_names() {
    let m = from_urdf_str(TWO_LINK).unwrap();
    assert_eq!(m.joint_names(), ["shoulder", "elbow"]);
    assert_eq!(m.body_names(), ["link1", "link2"]);
    assert_eq!(m.frame_names(), ["base", "link1", "link2", "tool"]);
    assert_eq!(m.limits()[0].upper, 2.9);
    let mut d = Data::new(&m);
    let mut out = vec![0.0; 16 * 4];
    frame_poses(&m, &mut d, &[0.0, 0.0], &mut out).unwrap();
    assert_eq!(&out[48..52], &[1.0, 0.0, 0.0, 1.8]);
    assert_eq!(&out[60..64], &[0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn external_forces_enter_as_jacobian_transpose() {
    // a force on the last body changes tau by -J^T f: check with the two-link arm: a force
    // F_y at link2's frame origin (the elbow) in world y gives tau = -(l1 cos q1) F_y, 0
    let m = two_link();
    let mut d = Data::new(&m);
    let q = [0.4, 0.0];
    let mut t0 = [0.0; 2];
    rnea(&m, &mut d, &q, &[0.0; 2], &[0.0; 2], None, &mut t0).unwrap();
    // world y expressed in link2 coordinates (link2 rotated by q1 + q2 about z)
    let a = q[0] + q[1];
    let fy = Vector3::new(a.sin(), a.cos(), 0.0) * 3.0;
    let fe = [Force::zero(), Force::new(Vector3::zeros(), fy)];
    let mut t1 = [0.0; 2];
    rnea(&m, &mut d, &q, &[0.0; 2], &[0.0; 2], Some(&fe), &mut t1).unwrap();
    assert!((t1[0] - t0[0] + 3.0 * q[0].cos()).abs() < 1e-12);
    assert!((t1[1] - t0[1]).abs() < 1e-12);
    let flat = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, fy.x, fy.y, fy.z,
    ];
    let mut t2 = [0.0; 2];
    rnea_flat(&m, &mut d, &q, &[0.0; 2], &[0.0; 2], Some(&flat), &mut t2).unwrap();
    assert_eq!(t1, t2);
    // and ABA agrees
    let mut qdd = [0.0; 2];
    aba(&m, &mut d, &q, &[0.0; 2], &t1, Some(&fe), &mut qdd).unwrap();
    assert!(qdd.iter().all(|x| x.abs() < 1e-10));
}

#[test]
fn generic_over_dual_numbers() {
    use crate::scalar::{Dual8, Real};
    let m = random_tree(3);
    let md = m.cast::<Dual8>();
    let n = m.nb();
    let mut d = Data::new(&md);
    let mut r = Rng(9);
    let (q, qd, qdd) = (r.vec(n), r.vec(n), r.vec(n));
    // d tau / d qdd = M: seed the 8 directions on qdd
    let qdd_d: Vec<Dual8> = (0..n)
        .map(|i| {
            let mut x = Dual8::from_re(qdd[i]);
            x.eps = num_dual::Derivative::derivative_generic(
                nalgebra::Const::<8>,
                nalgebra::Const::<1>,
                i,
            );
            x
        })
        .collect();
    let c = |v: &[f64]| v.iter().map(|&x| Dual8::c(x)).collect::<Vec<_>>();
    let mut tau = vec![Dual8::c(0.0); n];
    rnea(&md, &mut d, &c(&q), &c(&qd), &qdd_d, None, &mut tau).unwrap();
    let mut d64 = Data::new(&m);
    let mm = mass(&m, &mut d64, &q);
    for i in 0..n {
        for j in 0..n {
            let dij = tau[i]
                .eps
                .unwrap_generic(nalgebra::Const::<8>, nalgebra::Const::<1>)[j];
            assert!((dij - mm[(i, j)]).abs() < 1e-10);
        }
    }
}

#[test]
fn urdf_errors_name_the_culprit() {
    let base = |joints: &str, links: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{links}{joints}</robot>"#
        )
    };
    let j = |name: &str, p: &str, c: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{p}"/><child link="{c}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        )
    };
    let err = |s: String| from_urdf_str(&s).unwrap_err().to_string();
    let e = err(base(
        &(j("j1", "a", "b") + &j("j2", "b", "c") + &j("j3", "c", "b")),
        "",
    ));
    assert!(e.contains("j3") && e.contains("\"b\""), "{e}");
    let e = err(base(&(j("j1", "a", "b") + &j("j2", "zz", "c")), ""));
    assert!(
        e.contains("j2") && e.contains("zz") && e.contains("does not exist"),
        "{e}"
    );
    let e = err(base(&(j("j1", "b", "c") + &j("j2", "c", "b")), ""));
    assert!(e.contains("cycle") || e.contains("already"), "{e}");
    let links = r#"<link name="d"><inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#;
    let e = err(base(
        &(j("j1", "a", "b") + &j("j2", "b", "c") + &j("j3", "c", "d")),
        links,
    ));
    assert!(e.contains("\"d\"") && e.contains("mass"), "{e}");
    let links = r#"<link name="d"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="-1" iyz="0" izz="1"/></inertial></link>"#;
    let e = err(base(
        &(j("j1", "a", "b") + &j("j2", "b", "c") + &j("j3", "c", "d")),
        links,
    ));
    assert!(e.contains("\"d\"") && e.contains("positive"), "{e}");
    // (`floating` and `planar` joints load; `spherical` is refused, naming the joint)
    let fl = r#"<joint name="free" type="spherical"><parent link="a"/><child link="b"/></joint>"#;
    let e = from_urdf_str(&base(&(fl.to_string() + &j("j2", "b", "c")), "")).unwrap_err();
    assert!(
        matches!(e, Error::Unsupported(_)) && e.to_string().contains("free"),
        "{e}"
    );
    assert!(from_urdf_str("<robot name='x'><link").is_err());
}

#[test]
fn wrong_lengths_are_errors() {
    let m = two_link();
    let mut d = Data::new(&m);
    let mut tau = [0.0; 2];
    let e = rnea(&m, &mut d, &[0.0; 3], &[0.0; 2], &[0.0; 2], None, &mut tau).unwrap_err();
    assert!(e.to_string().starts_with("q: expected length 2"), "{e}");
    let mut other = Data::new(&random_tree(1));
    assert!(rnea(&m, &mut other, &[0.0; 2], &[0.0; 2], &[0.0; 2], None, &mut tau).is_err());
}

#[test]
fn batch_matches_single() {
    let m = random_tree(4);
    let n = m.nb();
    let rows = 100;
    let mut r = Rng(77);
    let (q, qd, qdd) = (r.vec(rows * n), r.vec(rows * n), r.vec(rows * n));
    let mut tau = vec![0.0; rows * n];
    batch::rnea_batch(&m, rows, &q, &qd, &qdd, None, &mut tau).unwrap();
    let mut qdd2 = vec![0.0; rows * n];
    batch::aba_batch(&m, rows, &q, &qd, &tau, None, &mut qdd2).unwrap();
    assert!(close(&qdd2, &qdd, 1e-9));
    let mut mm = vec![0.0; rows * n * n];
    batch::mass_matrix_batch(&m, rows, &q, &mut mm).unwrap();
    let mut d = Data::new(&m);
    let m7 = mass(&m, &mut d, &q[7 * n..8 * n]);
    assert!(close(
        &mm[7 * n * n..8 * n * n],
        m7.transpose().as_slice(),
        1e-14
    ));
    // a shared row broadcasts
    let mut g = vec![0.0; rows * n];
    batch::gravity_batch(&m, rows, &q[..n], &mut g).unwrap();
    assert_eq!(&g[..n], &g[(rows - 1) * n..]);
    assert!(batch::rnea_batch(&m, rows, &q[..n + 1], &qd, &qdd, None, &mut tau).is_err());
}

#[test]
fn lane_batches_match_the_single_rows() {
    // 8 rows per vector (multibody/batch.rs): full groups, a remainder, the serial and the
    // parallel paths, shared rows, external forces; equal to the single rows bit for bit
    // (the same operations in the same order, and the same sin_cos on lanes and rows).
    let eq = |a: &[f64], b: &[f64], what: &str| assert_eq!(a, b, "{what}");
    for m in models() {
        let n = m.nb();
        let mut d = Data::new(&m);
        for rows in [1usize, 8, 13, 45] {
            let mut r = Rng(5 + rows as u64);
            let (q, qd, qdd) = (r.vec(rows * n), r.vec(rows * n), r.vec(rows * n));
            let fe = r.vec(rows * 6 * n);
            let mut tau = vec![0.0; rows * n];
            let mut one = vec![0.0; n];
            for f_ext in [None, Some(&fe[..])] {
                batch::rnea_batch(&m, rows, &q, &qd, &qdd, f_ext, &mut tau).unwrap();
                for k in 0..rows {
                    let fk = f_ext.map(|f| &f[6 * n * k..6 * n * (k + 1)]);
                    let (qk, qdk) = (&q[n * k..n * (k + 1)], &qd[n * k..n * (k + 1)]);
                    rnea_flat(&m, &mut d, qk, qdk, &qdd[n * k..n * (k + 1)], fk, &mut one).unwrap();
                    eq(&tau[n * k..n * (k + 1)], &one, "rnea");
                }
                let mut acc = vec![0.0; rows * n];
                batch::aba_batch(&m, rows, &q, &qd, &tau, f_ext, &mut acc).unwrap();
                let mut buf = vec![Force::zero(); n];
                for k in 0..rows {
                    let fk = f_ext.map(|f| {
                        rnea::unpack_fext(&f[6 * n * k..6 * n * (k + 1)], &mut buf);
                        &buf[..]
                    });
                    let (qk, qdk) = (&q[n * k..n * (k + 1)], &qd[n * k..n * (k + 1)]);
                    aba(&m, &mut d, qk, qdk, &tau[n * k..n * (k + 1)], fk, &mut one).unwrap();
                    eq(&acc[n * k..n * (k + 1)], &one, "aba");
                    assert!(close(&one, &qdd[n * k..n * (k + 1)], 1e-9));
                }
            }
            // shared rows and the zero-velocity forms
            batch::rnea_batch(&m, rows, &q, &qd[..n], &qdd, None, &mut tau).unwrap();
            let k = rows - 1;
            rnea(
                &m,
                &mut d,
                &q[n * k..],
                &qd[..n],
                &qdd[n * k..],
                None,
                &mut one,
            )
            .unwrap();
            eq(&tau[n * k..], &one, "shared rows, gravity, nle");
            batch::gravity_batch(&m, rows, &q, &mut tau).unwrap();
            gravity(&m, &mut d, &q[n * k..], &mut one).unwrap();
            eq(&tau[n * k..], &one, "shared rows, gravity, nle");
            batch::nonlinear_effects_batch(&m, rows, &q, &qd, &mut tau).unwrap();
            nonlinear_effects(&m, &mut d, &q[n * k..], &qd[n * k..], &mut one).unwrap();
            eq(&tau[n * k..], &one, "shared rows, gravity, nle");
        }
    }
}

#[test]
fn lane_batch_errors_are_the_single_row_errors() {
    // a massless leaf: its articulated inertia about the axis is zero in every row
    let mut b = ModelBuilder::new("m");
    let i = Inertia::from_com(1.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::identity() * 0.01);
    let origin = Se3::identity();
    b.add_joint(
        "a",
        "A",
        JointType::Revolute,
        None,
        origin,
        Vector3::z(),
        i,
        Limits::default(),
    )
    .unwrap();
    b.add_joint(
        "b",
        "B",
        JointType::Revolute,
        Some(0),
        origin,
        Vector3::x(),
        Inertia::zero(),
        Limits::default(),
    )
    .unwrap();
    let m = b.build();
    let rows = 11;
    let mut acc = vec![0.0; rows * 2];
    let z = vec![0.0; rows * 2];
    let e = batch::aba_batch(&m, rows, &z, &z, &z, None, &mut acc).unwrap_err();
    let mut d = Data::new(&m);
    let e1 = aba(&m, &mut d, &z[..2], &z[..2], &z[..2], None, &mut acc[..2]).unwrap_err();
    assert_eq!(
        e.to_string(),
        e1.to_string()
            .replace("singular: ", "singular: row 0 of the batch: ")
    );
    assert!(e.to_string().contains("joint \"b\""), "{e}");
}

/// A lane batch checks its result: an overflow (finite inputs, velocities of 1e200 in one
/// row) is the error that a check of the whole result reports, named after the
/// algorithm, with the flat index of the first value that is not finite; the rows before
/// it are the single calls'.
#[test]
fn lane_batches_report_an_overflowing_result() {
    use crate::validate::check_result;
    let m = random_tree(7);
    let (nq, nv) = (m.nq(), m.nv());
    let rows = 21;
    let mut r = Rng(9);
    let q = r.vec(rows * nq);
    let mut v = r.vec(rows * nv);
    let a = r.vec(rows * nv);
    v[13 * nv..14 * nv].iter_mut().for_each(|x| *x = 1e200);
    let mut d = Data::new(&m);
    let mut want = vec![0.0; rows * nv];
    for k in 0..rows {
        let s = |x: &[f64], n: usize| x[k * n..(k + 1) * n].to_vec();
        rnea(
            &m,
            &mut d,
            &s(&q, nq),
            &s(&v, nv),
            &s(&a, nv),
            None,
            &mut want[k * nv..(k + 1) * nv],
        )
        .unwrap();
    }
    let expected = check_result("rnea", &want).unwrap_err().to_string();
    assert!(
        expected.contains(&format!("flat index {}", 13 * nv)),
        "{expected}"
    );
    let mut tau = vec![0.0; rows * nv];
    let e = batch::rnea_batch(&m, rows, &q, &v, &a, None, &mut tau).unwrap_err();
    assert_eq!(e.to_string(), expected);
    assert_eq!(&tau[..13 * nv], &want[..13 * nv]);
    let mut out = vec![0.0; rows * 3 * nv * nv];
    let e = batch::rnea_derivatives_batch(&m, rows, &q, &v, &a, None, &mut out).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("rnea_derivatives: expected finite values, got "),
        "{e}"
    );
    let e = batch::aba_derivatives_batch(&m, rows, &q, &v, &a, None, &mut out).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("aba_derivatives: expected finite values, got "),
        "{e}"
    );
    let e = batch::aba_batch(&m, rows, &q, &v, &a, None, &mut tau).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("forward_dynamics: expected finite values"),
        "{e}"
    );
    let e = batch::nonlinear_effects_batch(&m, rows, &q, &v, &mut tau).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("nonlinear_effects: expected finite values"),
        "{e}"
    );
}
