//! Floating-base tests: a free-flyer root joint through the one implementation of each
//! algorithm (identities, lane batches, the configuration manifold, bad input).

use super::aba::aba;
use super::batch::{aba_batch, rnea_batch};
use super::configuration::{difference, integrate};
use super::coriolis::coriolis_matrix;
use super::crba::crba;
use super::energy::kinetic_energy;
use super::rnea::rnea_unchecked;
use super::urdf::from_urdf_str_floating;
use super::{Data, Force, Model};
use nalgebra::Vector3;

#[allow(clippy::too_many_arguments)]
fn rnea_g(
    m: &Model,
    d: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    fe: Option<&[Force<f64>]>,
    grav: bool,
    tau: &mut [f64],
) -> crate::error::Result<()> {
    m.check_config("q", q)?;
    rnea_unchecked(m, d, q, v, a, fe, grav, tau);
    Ok(())
}

pub(super) const URDF: &str = r#"<robot name="q">
  <link name="base"><inertial><origin xyz="0.01 0.02 -0.03"/><mass value="3"/>
    <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
  <link name="deco"><inertial><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="fix" type="fixed"><parent link="base"/><child link="deco"/>
    <origin xyz="0.1 0 0" rpy="0 0.3 0"/></joint>
  <link name="a"><inertial><origin xyz="0 0 -0.1"/><mass value="1"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0.2 0.1 0" rpy="0.1 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="5"/></joint>
  <link name="b"><inertial><origin xyz="0 0 -0.1"/><mass value="0.7"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
  <joint name="jb" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 -0.2"/><axis xyz="0.3 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="5"/></joint>
  <link name="c"><inertial><origin xyz="0.05 0 0"/><mass value="0.4"/>
    <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/></inertial></link>
  <joint name="jc" type="continuous"><parent link="base"/><child link="c"/>
    <origin xyz="-0.2 0 0.05"/><axis xyz="1 0 0"/></joint>
</robot>"#;

pub(super) fn state(m: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.8];
    q.extend([0.4, -0.3, 1.1]);
    let n = (q[3..7].iter().map(|x| x * x).sum::<f64>()).sqrt();
    q[3..7].iter_mut().for_each(|x| *x /= n);
    let v: Vec<f64> = (0..m.nv()).map(|k| 0.3 * (k as f64) - 0.7).collect();
    let a: Vec<f64> = (0..m.nv()).map(|k| 0.5 - 0.2 * (k as f64)).collect();
    (q, v, a)
}

#[test]
fn rnea_crba_aba_are_consistent() {
    let m = from_urdf_str_floating(URDF).unwrap();
    assert_eq!((m.nq(), m.nv()), (10, 9));
    assert!((m.total_mass() - 5.6).abs() < 1e-12);
    let mut d = Data::new(&m);
    let (q, v, a) = state(&m);
    let nv = m.nv();
    let (mut t, mut t0, mut mm) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv * nv]);
    rnea_g(&m, &mut d, &q, &v, &a, None, true, &mut t).unwrap();
    rnea_g(&m, &mut d, &q, &v, &vec![0.0; nv], None, true, &mut t0).unwrap();
    crba(&m, &mut d, &q, &mut mm).unwrap();
    for r in 0..nv {
        let ma: f64 = (0..nv).map(|c| mm[r * nv + c] * a[c]).sum();
        assert!((t[r] - t0[r] - ma).abs() < 1e-12, "row {r}");
        for c in 0..nv {
            assert!((mm[r * nv + c] - mm[c * nv + r]).abs() < 1e-14);
        }
    }
    let mut acc = vec![0.0; nv];
    aba(&m, &mut d, &q, &v, &t, None, &mut acc).unwrap();
    for k in 0..nv {
        assert!((acc[k] - a[k]).abs() < 1e-11, "{k}: {} vs {}", acc[k], a[k]);
    }
    // kinetic energy is 1/2 v^T M v
    let ke = kinetic_energy(&m, &mut d, &q, &v).unwrap();
    let vmv: f64 = (0..nv)
        .map(|r| (0..nv).map(|c| v[r] * mm[r * nv + c] * v[c]).sum::<f64>())
        .sum();
    assert!((ke - 0.5 * vmv).abs() < 1e-12);
    // C v = nle - g
    let mut c = vec![0.0; nv * nv];
    coriolis_matrix(&m, &mut d, &q, &v, &mut c).unwrap();
    let mut g = vec![0.0; nv];
    let z = vec![0.0; nv];
    rnea_g(&m, &mut d, &q, &z, &z, None, true, &mut g).unwrap();
    for r in 0..nv {
        let cv: f64 = (0..nv).map(|k| c[r * nv + k] * v[k]).sum();
        assert!((cv - (t0[r] - g[r])).abs() < 1e-12);
    }
}

#[test]
fn lane_batches_match_the_single_rows() {
    // up to the rounding of the lanes' sin_cos (multibody/batch.rs)
    let eq = |a: &[f64], b: &[f64]| {
        let s = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * s)
    };
    let m = from_urdf_str_floating(URDF).unwrap();
    let mut d = Data::new(&m);
    let (q0, v0, a0) = state(&m);
    let (nq, nv) = (m.nq(), m.nv());
    // wrenches of row r (base first): distinct per row
    let wrench = |r: usize| -> Vec<Force<f64>> {
        (0..m.nb())
            .map(|k| {
                let (x, y) = (k as f64, r as f64);
                Force::new(
                    Vector3::new(0.1 * x, -0.2 + 0.01 * y, 0.3),
                    Vector3::new(1.0, x, -0.5 - 0.1 * y),
                )
            })
            .collect()
    };
    let flat = |fs: &[Force<f64>]| -> Vec<f64> {
        fs.iter()
            .flat_map(|f| f.n.iter().chain(f.f.iter()).copied().collect::<Vec<_>>())
            .collect()
    };
    let fe = wrench(0);
    let fe_flat = flat(&fe);
    for rows in [1usize, 8, 13, 45] {
        let (mut q, mut v, mut a) = (vec![], vec![], vec![]);
        for k in 0..rows {
            let s = 0.1 * k as f64;
            let mut qk = q0.clone();
            qk[3..].iter_mut().for_each(|x| *x += s);
            let n = qk[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            qk[3..7].iter_mut().for_each(|x| *x /= n);
            q.extend(qk);
            v.extend(v0.iter().map(|x| x - s));
            a.extend(a0.iter().map(|x| x * (1.0 + s)));
        }
        let mut tau = vec![0.0; rows * nv];
        let mut acc = vec![0.0; rows * nv];
        let mut one = vec![0.0; nv];
        let per_row: Vec<f64> = (0..rows).flat_map(|k| flat(&wrench(k))).collect();
        for (f_ext, grav) in [
            (None, true),
            (Some(&fe_flat[..]), true),
            (Some(&per_row[..]), true),
        ] {
            rnea_batch(&m, rows, &q, &v, &a, f_ext, &mut tau).unwrap();
            aba_batch(&m, rows, &q, &v, &tau, f_ext, &mut acc).unwrap();
            for k in 0..rows {
                let (qk, vk) = (&q[nq * k..nq * (k + 1)], &v[nv * k..nv * (k + 1)]);
                let ak = &a[nv * k..nv * (k + 1)];
                let fk = f_ext.map(|f| {
                    if f.len() == fe_flat.len() {
                        wrench(0)
                    } else {
                        wrench(k)
                    }
                });
                let fk = fk.as_deref();
                rnea_g(&m, &mut d, qk, vk, ak, fk, grav, &mut one).unwrap();
                assert!(eq(&tau[nv * k..nv * (k + 1)], &one), "rnea row {k}");
                let tk = &tau[nv * k..nv * (k + 1)];
                aba(&m, &mut d, qk, vk, tk, fk, &mut one).unwrap();
                assert!(eq(&acc[nv * k..nv * (k + 1)], &one), "aba row {k}");
                if grav {
                    for j in 0..nv {
                        assert!((one[j] - ak[j]).abs() < 1e-9, "row {k} {j}");
                    }
                }
            }
        }
        // a shared row, and a zero quaternion in one row: the single-row error
        rnea_batch(&m, rows, &q, &v[..nv], &a, None, &mut tau).unwrap();
        let k = rows - 1;
        rnea_g(
            &m,
            &mut d,
            &q[nq * k..],
            &v[..nv],
            &a[nv * k..],
            None,
            true,
            &mut one,
        )
        .unwrap();
        assert!(eq(&tau[nv * k..], &one));
        q[nq * k + 3..nq * k + 7].iter_mut().for_each(|x| *x = 0.0);
        let e = aba_batch(&m, rows, &q, &v, &tau, None, &mut acc).unwrap_err();
        assert!(e.to_string().contains("non-zero norm"), "{e}");
        assert!(
            e.to_string().contains(&format!("row {k} of the batch")),
            "{e}"
        );
        let e = rnea_batch(&m, rows, &q, &v, &a, None, &mut tau).unwrap_err();
        assert!(e.to_string().contains("non-zero norm"), "{e}");
        assert!(rnea_batch(&m, rows, &q[1..], &v, &a, None, &mut tau).is_err());
    }
}

#[test]
fn integrate_difference_roundtrip() {
    use super::tests_derivatives::{planar_tree, random_state};
    let m = from_urdf_str_floating(URDF).unwrap();
    let planar = planar_tree();
    for (m, (q, v, _)) in [
        (m.clone(), state(&m)),
        (planar.clone(), random_state(&planar, 3)),
    ] {
        let mut q1 = vec![0.0; m.nq()];
        let mut dv = vec![0.0; m.nv()];
        for dt in [1.0, 1e-7, 0.0] {
            integrate(&m, &q, &v, dt, &mut q1).unwrap();
            difference(&m, &q, &q1, &mut dv).unwrap();
            for k in 0..m.nv() {
                assert!((dv[k] - dt * v[k]).abs() < 1e-13, "dt {dt} k {k}");
            }
        }
    }
}

/// A planar joint moves its body in the plane normal to its axis: the body's placement
/// relative to the joint's origin is the rotation about the axis by `theta` (nalgebra's
/// axis-angle rotation) and a translation normal to the axis of length `|(x, y)|`; its
/// velocity `[vx, vy, wz]` integrates by SE(2)'s exponential map: a constant twist turns
/// the body on a circle of radius `|(vx, vy)| / |wz|`.
#[test]
fn planar_joints_move_in_their_plane() {
    use super::tests_derivatives::planar_tree;
    use nalgebra::{Rotation3, Unit};
    let m = planar_tree();
    let i = 2; // the planar joint of a general normal
    let (iq, n) = (m.idx_q(i), *m.axis(i));
    assert_eq!((m.joint_types()[i].nq(), m.joint_types()[i].nv()), (3, 3));
    let mut q = vec![0.0; m.nq()];
    let o = *m.origin(i);
    for (x, y, th) in [(0.3, -0.7, 0.9), (-1.2, 0.4, -2.5), (0.0, 0.0, 3.0)] {
        q[iq..iq + 3].copy_from_slice(&[x, y, th]);
        let rel = o.inverse().mul(&m.joint_placement(i, &q));
        let want = Rotation3::from_axis_angle(&Unit::new_normalize(n), th);
        assert!(
            (rel.rot - want.matrix()).abs().max() < 1e-14,
            "rotation at {th}"
        );
        assert!(rel.pos.dot(&n).abs() < 1e-14);
        assert!((rel.pos.norm() - f64::hypot(x, y)).abs() < 1e-14);
    }
    // A constant twist for a quarter turn: a quarter of the circle of radius r about the
    // centre r (-sin theta0, cos theta0) from the start, in the plane's coordinates.
    let (vx, wz) = (0.8, std::f64::consts::FRAC_PI_2);
    let (x0, y0, th0) = (0.2, -0.1, 0.6);
    q[iq..iq + 3].copy_from_slice(&[x0, y0, th0]);
    let mut v = vec![0.0; m.nv()];
    v[m.idx_v(i)] = vx;
    v[m.idx_v(i) + 2] = wz;
    let mut q1 = vec![0.0; m.nq()];
    integrate(&m, &q, &v, 1.0, &mut q1).unwrap();
    let r = vx / wz;
    let (cx, cy) = (x0 - r * th0.sin(), y0 + r * th0.cos());
    let th1 = th0 + wz;
    let want = [cx + r * th1.sin(), cy - r * th1.cos(), th1];
    for k in 0..3 {
        assert!((q1[iq + k] - want[k]).abs() < 1e-14, "{k}: {q1:?} {want:?}");
    }
}

#[test]
fn bad_input_is_an_error() {
    let m = from_urdf_str_floating(URDF).unwrap();
    let mut d = Data::new(&m);
    let (mut q, v, a) = state(&m);
    let mut t = vec![0.0; m.nv()];
    assert!(rnea_g(&m, &mut d, &q[..9], &v, &a, None, true, &mut t).is_err());
    q[3..7].iter_mut().for_each(|x| *x = 0.0);
    let e = rnea_g(&m, &mut d, &q, &v, &a, None, true, &mut t).unwrap_err();
    assert!(e.to_string().contains("non-zero norm"));
    q[3..7].copy_from_slice(&[0.0, 0.0, 0.0, 2.0]);
    let e = super::rnea::rnea(&m, &mut d, &q, &v, &a, None, &mut t).unwrap_err();
    let msg = "q: the base quaternion q[3:7] (x y z w) must be a unit quaternion";
    assert!(e.to_string().contains(msg), "{e}");
    let mut q1 = vec![0.0; m.nq()];
    assert!(integrate(&m, &q, &v, 0.1, &mut q1).is_err());
    let massless = URDF
        .replace(r#"<mass value="3"/>"#, r#"<mass value="0"/>"#)
        .replace(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#);
    let e = from_urdf_str_floating(&massless).unwrap_err();
    assert!(e.to_string().contains("root link with inertia"), "{e}");
}

/// Derivatives of rnea and aba against central differences on the manifold, fixed and
/// floating base (the floating one exercises the quaternion of the tangent map), and a
/// tree of planar joints (SE(2)'s exponential map).
#[test]
fn derivatives_match_finite_differences_on_the_manifold() {
    use super::derivatives::{aba_derivatives, rnea_derivatives, DerivativesData};
    use super::tests_derivatives::{planar_tree, random_state};
    let fixed = super::urdf::from_urdf_str(URDF).unwrap();
    let floating = from_urdf_str_floating(URDF).unwrap();
    let (q, v, a) = state(&floating);
    let planar = planar_tree();
    let cases = [
        (floating.clone(), (q.clone(), v.clone(), a.clone())),
        (fixed, (q[7..].to_vec(), v[6..].to_vec(), a[6..].to_vec())),
        (planar.clone(), random_state(&planar, 4)),
    ];
    for (m, (q, v, a)) in cases {
        let (nq, nv) = (m.nq(), m.nv());
        let mut ws = DerivativesData::new(&m);
        let mut d = Data::new(&m);
        let (mut dq, mut dv, mut mm) = (vec![0.0; nv * nv], vec![0.0; nv * nv], vec![0.0; nv * nv]);
        rnea_derivatives(&m, &mut ws, &q, &v, &a, &mut dq, &mut dv, &mut mm).unwrap();
        let tau_at = |d: &mut Data, q: &[f64], v: &[f64], a: &[f64]| {
            let mut t = vec![0.0; nv];
            rnea_g(&m, d, q, v, a, None, true, &mut t).unwrap();
            t
        };
        let h = 1e-6;
        let mut qp = vec![0.0; nq];
        let mut qm = vec![0.0; nq];
        for c in 0..nv {
            let mut e = vec![0.0; nv];
            e[c] = h;
            integrate(&m, &q, &e, 1.0, &mut qp).unwrap();
            integrate(&m, &q, &e, -1.0, &mut qm).unwrap();
            let (tp, tm) = (tau_at(&mut d, &qp, &v, &a), tau_at(&mut d, &qm, &v, &a));
            let mut vp = v.clone();
            let mut vm = v.clone();
            vp[c] += h;
            vm[c] -= h;
            let (sp, sm) = (tau_at(&mut d, &q, &vp, &a), tau_at(&mut d, &q, &vm, &a));
            for r in 0..nv {
                let fq = (tp[r] - tm[r]) / (2.0 * h);
                let fv = (sp[r] - sm[r]) / (2.0 * h);
                assert!(
                    (dq[r * nv + c] - fq).abs() < 1e-6 * (1.0 + fq.abs()),
                    "dq {r} {c}"
                );
                assert!(
                    (dv[r * nv + c] - fv).abs() < 1e-6 * (1.0 + fv.abs()),
                    "dv {r} {c}"
                );
            }
        }
        // aba: da/dtau M = 1 and da/dq = -M^-1 dtau/dq at a = aba(tau)
        let tau = tau_at(&mut d, &q, &v, &a);
        let (mut aq, mut av, mut minv) =
            (vec![0.0; nv * nv], vec![0.0; nv * nv], vec![0.0; nv * nv]);
        aba_derivatives(&m, &mut ws, &q, &v, &tau, &mut aq, &mut av, &mut minv).unwrap();
        for r in 0..nv {
            for c in 0..nv {
                let id: f64 = (0..nv).map(|k| minv[r * nv + k] * mm[k * nv + c]).sum();
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((id - want).abs() < 1e-9, "Minv M {r} {c}");
                let mq: f64 = (0..nv).map(|k| mm[r * nv + k] * aq[k * nv + c]).sum();
                assert!((mq + dq[r * nv + c]).abs() < 1e-8 * (1.0 + dq[r * nv + c].abs()));
            }
        }
    }
}
