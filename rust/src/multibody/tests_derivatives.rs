//! The analytical dynamics derivatives against an independent oracle: forward-mode dual
//! numbers ([`DualLanes`], 8 directions per pass) run through the one generic RNEA and
//! ABA, exact to rounding. The configuration is moved along the tangent directions to
//! first order (all a first derivative sees): `q + dq` on a one-coordinate joint,
//! `p + R dv` and `quat (x) [dw / 2; 1]` on a free flyer, `[x; y] + R(theta) [dvx; dvy]`,
//! `theta + dw` on a planar joint: the differential of `integrate`.

use super::aba::aba_unchecked;
use super::crba::crba;
use super::derivatives::{
    aba_derivatives, aba_derivatives_ext, aba_derivatives_flat, rnea_derivatives,
    rnea_derivatives_ext, rnea_derivatives_flat, DerivativesData,
};
use super::model::free_flyer_pose;
use super::num::{DualLanes, Num};
use super::rnea::rnea_unchecked;
use super::spatial::{rpy, Force, Se3};
use super::tests::{random_tree, Rng};
use super::tests_floating::{state, URDF};
use super::urdf::{from_urdf_str, from_urdf_str_floating};
use super::{Data, JointType, Limits, Model, ModelBuilder};
use crate::lanes::LANES;
use nalgebra::Vector3;

type D8 = DualLanes;

/// `q (+) dx` to first order in `dx` (see the module docs): `out` has `nq` entries.
fn perturb<T: Num>(model: &Model<T>, q: &[T], dx: &[T], out: &mut [T]) {
    for i in 0..model.nb() {
        let (iq, iv) = (model.idx_q(i), model.idx_v(i));
        match model.joint_types()[i] {
            JointType::FreeFlyer => {
                let pose = free_flyer_pose(&q[iq..iq + 7]);
                let p = pose.pos + pose.rot * Vector3::new(dx[iv], dx[iv + 1], dx[iv + 2]);
                out[iq..iq + 3].copy_from_slice(p.as_slice());
                let h = T::c(0.5);
                let (bx, by, bz) = (dx[iv + 3] * h, dx[iv + 4] * h, dx[iv + 5] * h);
                let (ax, ay, az, aw) = (q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                // [a] (x) [b; 1]
                out[iq + 3] = aw * bx + ax + ay * bz - az * by;
                out[iq + 4] = aw * by - ax * bz + ay + az * bx;
                out[iq + 5] = aw * bz + ax * by - ay * bx + az;
                out[iq + 6] = aw - ax * bx - ay * by - az * bz;
            }
            JointType::Planar => {
                let (s, c) = (q[iq + 2].sin(), q[iq + 2].cos());
                out[iq] = q[iq] + c * dx[iv] - s * dx[iv + 1];
                out[iq + 1] = q[iq + 1] + s * dx[iv] + c * dx[iv + 1];
                out[iq + 2] = q[iq + 2] + dx[iv + 2];
            }
            _ => out[iq] = q[iq] + dx[iv],
        }
    }
}

/// The Jacobians `(d/dq, d/dv)` (row-major `nv x nv`) of `rnea(q, v, x)` (`aba: false`)
/// or `aba(q, v, x)` (`aba: true`) with the external forces `fe`, by dual numbers.
fn dual_jacobians(
    model: &Model,
    q: &[f64],
    v: &[f64],
    x: &[f64],
    fe: Option<&[Force<f64>]>,
    aba: bool,
) -> (Vec<f64>, Vec<f64>) {
    let (nq, nv) = (model.nq(), model.nv());
    let md: Model<D8> = model.cast();
    let mut dd = Data::new(&md);
    let c = |y: f64| D8::seeded(y, None);
    let qc: Vec<D8> = q.iter().map(|&y| c(y)).collect();
    let xs: Vec<D8> = x.iter().map(|&y| c(y)).collect();
    let fed: Option<Vec<Force<D8>>> = fe.map(|f| {
        f.iter()
            .map(|f| Force::new(f.n.map(c), f.f.map(c)))
            .collect()
    });
    let (mut qd, mut vd, mut dx, mut out) = (
        vec![c(0.0); nq],
        vec![c(0.0); nv],
        vec![c(0.0); nv],
        vec![c(0.0); nv],
    );
    let (mut jq, mut jv) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    for c0 in (0..2 * nv).step_by(LANES) {
        let lane = |col: usize| (col >= c0 && col < c0 + LANES).then(|| col - c0);
        for j in 0..nv {
            dx[j] = D8::seeded(0.0, lane(j));
            vd[j] = D8::seeded(v[j], lane(nv + j));
        }
        perturb(&md, &qc, &dx, &mut qd);
        if aba {
            aba_unchecked(&md, &mut dd, &qd, &vd, &xs, fed.as_deref(), &mut out).unwrap();
        } else {
            rnea_unchecked(&md, &mut dd, &qd, &vd, &xs, fed.as_deref(), true, &mut out);
        }
        for k in 0..LANES.min(2 * nv - c0) {
            let col = c0 + k;
            let (dst, cc) = if col < nv {
                (&mut jq, col)
            } else {
                (&mut jv, col - nv)
            };
            for r in 0..nv {
                dst[r * nv + cc] = out[r].eps.0[k];
            }
        }
    }
    (jq, jv)
}

/// A random placement (`rpy` angles in `[-1, 1)`, offset within 0.4 per axis).
fn random_origin(r: &mut Rng) -> Se3<f64> {
    Se3::new(rpy(r.f(), r.f(), r.f()), r.v3() * 0.4)
}

/// Add a joint of `kind` with a random origin, inertia and axis (drawn in that order).
fn add_random_joint(
    b: &mut ModelBuilder,
    r: &mut Rng,
    name: &str,
    kind: JointType,
    parent: Option<usize>,
) {
    let (o, i, ax) = (random_origin(r), r.inertia(), r.v3());
    let body = format!("b{}", b.nb());
    match kind {
        JointType::Planar => b.add_planar(name, &body, parent, o, ax, i),
        _ => b.add_joint(name, &body, kind, parent, o, ax, i, Limits::default()),
    }
    .unwrap();
}

/// A tree with a free flyer in the middle (a URDF `floating` joint under a link), and a
/// revolute joint after it.
fn inner_free_flyer() -> Model {
    let mut r = Rng(5);
    let mut b = ModelBuilder::new("inner");
    add_random_joint(&mut b, &mut r, "j0", JointType::Revolute, None);
    let (o1, i1) = (random_origin(&mut r), r.inertia());
    b.add_free_flyer("ff", "b1", Some(0), o1, i1).unwrap();
    add_random_joint(&mut b, &mut r, "j2", JointType::Prismatic, Some(1));
    add_random_joint(&mut b, &mut r, "j3", JointType::Continuous, Some(1));
    b.build()
}

/// A planar base (normal `e_z`, as a mobile robot's) carrying a revolute joint and a
/// second planar joint of a general normal, with a prismatic joint after it.
pub(super) fn planar_tree() -> Model {
    let mut r = Rng(11);
    let mut b = ModelBuilder::new("planar");
    let i0 = r.inertia();
    b.add_planar("base", "b0", None, Se3::identity(), Vector3::z(), i0)
        .unwrap();
    add_random_joint(&mut b, &mut r, "j1", JointType::Revolute, Some(0));
    add_random_joint(&mut b, &mut r, "p2", JointType::Planar, Some(1));
    add_random_joint(&mut b, &mut r, "j3", JointType::Prismatic, Some(2));
    b.build()
}

/// The test robots: branching fixed-base trees (one with armature, one with another
/// gravity), the same tree on a free flyer, a free flyer inside a tree, the floating
/// test robot of `tests_floating` on a fixed and a floating base.
fn robots() -> Vec<Model> {
    let mut a = random_tree(1);
    let arm: Vec<f64> = (0..a.nv()).map(|k| 0.05 * k as f64).collect();
    a.set_armature(&arm).unwrap();
    let mut b = random_tree(2);
    b.set_gravity(Vector3::new(1.0, -2.0, -9.0));
    let mut r = Rng(9);
    let ff = random_tree(3).with_free_flyer(r.inertia(), "base").unwrap();
    vec![
        a,
        b,
        ff,
        inner_free_flyer(),
        planar_tree(),
        planar_tree().with_free_flyer(r.inertia(), "base").unwrap(),
        from_urdf_str(URDF).unwrap(),
        from_urdf_str_floating(URDF).unwrap(),
    ]
}

/// A state of `m` (quaternions normalized), reproducible from `seed`.
pub(super) fn random_state(m: &Model, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut r = Rng(seed);
    let mut q = r.vec(m.nq());
    for i in 0..m.nb() {
        if m.joint_types()[i] == JointType::FreeFlyer {
            let iq = m.idx_q(i);
            let n = q[iq + 3..iq + 7].iter().map(|x| x * x).sum::<f64>().sqrt();
            q[iq + 3..iq + 7].iter_mut().for_each(|x| *x /= n);
        }
    }
    let v = r.vec(m.nv()).iter().map(|x| 2.0 * x).collect();
    let a = r.vec(m.nv()).iter().map(|x| 3.0 * x).collect();
    (q, v, a)
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * (1.0 + w.abs()),
            "{what}[{k}]: analytical {g}, oracle {w}"
        );
    }
}

fn body_forces(m: &Model, seed: u64) -> Vec<Force<f64>> {
    let mut r = Rng(seed);
    (0..m.nb())
        .map(|_| Force::new(r.v3() * 2.0, r.v3() * 5.0))
        .collect()
}

#[test]
fn rnea_derivatives_equal_dual_numbers() {
    for (n, m) in robots().into_iter().enumerate() {
        let nv = m.nv();
        let mut ws = DerivativesData::new(&m);
        let mut d = Data::new(&m);
        for seed in [1, 2] {
            let (q, v, a) = random_state(&m, 100 * n as u64 + seed);
            let (mut dq, mut dv, mut mm) =
                (vec![0.0; nv * nv], vec![0.0; nv * nv], vec![0.0; nv * nv]);
            rnea_derivatives(&m, &mut ws, &q, &v, &a, &mut dq, &mut dv, &mut mm).unwrap();
            let (jq, jv) = dual_jacobians(&m, &q, &v, &a, None, false);
            let what = format!("robot {n} ({}), seed {seed}", m.name);
            assert_close(&format!("dtau/dq {what}"), &dq, &jq, 1e-10);
            assert_close(&format!("dtau/dv {what}"), &dv, &jv, 1e-10);
            let mut mc = vec![0.0; nv * nv];
            crba(&m, &mut d, &q, &mut mc).unwrap();
            assert_close(&format!("M {what}"), &mm, &mc, 1e-12);
            // with external forces, as structs and flat
            let fe = body_forces(&m, seed);
            rnea_derivatives_ext(
                &m,
                &mut ws,
                &q,
                &v,
                &a,
                Some(&fe),
                &mut dq,
                &mut dv,
                &mut mm,
            )
            .unwrap();
            let (jq, jv) = dual_jacobians(&m, &q, &v, &a, Some(&fe), false);
            assert_close(&format!("dtau/dq f_ext {what}"), &dq, &jq, 1e-10);
            assert_close(&format!("dtau/dv f_ext {what}"), &dv, &jv, 1e-10);
            let flat: Vec<f64> = fe
                .iter()
                .flat_map(|f| f.to_vector().as_slice().to_vec())
                .collect();
            let (mut dq2, mut dv2) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
            rnea_derivatives_flat(
                &m,
                &mut ws,
                &q,
                &v,
                &a,
                Some(&flat),
                &mut dq2,
                &mut dv2,
                &mut mm,
            )
            .unwrap();
            assert_eq!((&dq2, &dv2), (&dq, &dv));
        }
    }
}

#[test]
fn aba_derivatives_equal_dual_numbers() {
    for (n, m) in robots().into_iter().enumerate() {
        let nv = m.nv();
        let mut ws = DerivativesData::new(&m);
        let mut d = Data::new(&m);
        let (q, v, tau) = random_state(&m, 7 + n as u64);
        let (mut aq, mut av, mut mi) = (vec![0.0; nv * nv], vec![0.0; nv * nv], vec![0.0; nv * nv]);
        aba_derivatives(&m, &mut ws, &q, &v, &tau, &mut aq, &mut av, &mut mi).unwrap();
        let (jq, jv) = dual_jacobians(&m, &q, &v, &tau, None, true);
        let what = format!("robot {n} ({})", m.name);
        assert_close(&format!("da/dq {what}"), &aq, &jq, 1e-10);
        assert_close(&format!("da/dv {what}"), &av, &jv, 1e-10);
        // M^-1 M = 1
        let mut mm = vec![0.0; nv * nv];
        crba(&m, &mut d, &q, &mut mm).unwrap();
        for r in 0..nv {
            for c in 0..nv {
                let id: f64 = (0..nv).map(|k| mi[r * nv + k] * mm[k * nv + c]).sum();
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((id - want).abs() < 1e-10, "Minv M {what} {r} {c}: {id}");
            }
        }
        let fe = body_forces(&m, 3);
        aba_derivatives_ext(
            &m,
            &mut ws,
            &q,
            &v,
            &tau,
            Some(&fe),
            &mut aq,
            &mut av,
            &mut mi,
        )
        .unwrap();
        let (jq, jv) = dual_jacobians(&m, &q, &v, &tau, Some(&fe), true);
        assert_close(&format!("da/dq f_ext {what}"), &aq, &jq, 1e-10);
        assert_close(&format!("da/dv f_ext {what}"), &av, &jv, 1e-10);
        let flat: Vec<f64> = fe
            .iter()
            .flat_map(|f| f.to_vector().as_slice().to_vec())
            .collect();
        let (mut aq2, mut av2) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
        aba_derivatives_flat(
            &m,
            &mut ws,
            &q,
            &v,
            &tau,
            Some(&flat),
            &mut aq2,
            &mut av2,
            &mut mi,
        )
        .unwrap();
        assert_eq!((&aq2, &av2), (&aq, &av));
    }
}

#[test]
fn derivatives_errors_name_the_argument() {
    let m = from_urdf_str_floating(URDF).unwrap();
    let (q, v, a) = state(&m);
    let nv = m.nv();
    let mut ws = DerivativesData::new(&m);
    let (mut dq, mut dv, mut mm) = (vec![0.0; nv * nv], vec![0.0; nv * nv], vec![0.0; nv * nv]);
    let e = rnea_derivatives(&m, &mut ws, &q[1..], &v, &a, &mut dq, &mut dv, &mut mm);
    assert!(e.unwrap_err().to_string().contains("q"));
    let e = rnea_derivatives(&m, &mut ws, &q, &v, &a, &mut dq[1..], &mut dv, &mut mm);
    assert!(e.unwrap_err().to_string().contains("dtau_dq"));
    let e = aba_derivatives(&m, &mut ws, &q, &v, &a[1..], &mut dq, &mut dv, &mut mm);
    assert!(e.unwrap_err().to_string().contains("tau"));
    let fe = vec![Force::zero(); m.nb() - 1];
    let e = rnea_derivatives_ext(
        &m,
        &mut ws,
        &q,
        &v,
        &a,
        Some(&fe),
        &mut dq,
        &mut dv,
        &mut mm,
    );
    assert!(e.unwrap_err().to_string().contains("f_ext"));
    let e = aba_derivatives_flat(
        &m,
        &mut ws,
        &q,
        &v,
        &a,
        Some(&[0.0; 5]),
        &mut dq,
        &mut dv,
        &mut mm,
    );
    assert!(e.unwrap_err().to_string().contains("f_ext"));
    // a workspace of another model
    let other = from_urdf_str(URDF).unwrap();
    let mut wo = DerivativesData::new(&other);
    let e = rnea_derivatives(&m, &mut wo, &q, &v, &a, &mut dq, &mut dv, &mut mm);
    assert!(e.unwrap_err().to_string().contains("data"));
}

/// The derivative batches (8 rows per vector, a tail group of fewer): each row equals its
/// single call bit for bit, with a shared `v` row, and without, with a shared and with
/// per-row external forces; a row with a zero quaternion is the single call's error, with
/// the row named.
#[test]
fn batch_rows_equal_single_calls() {
    use super::batch::{aba_derivatives_batch, rnea_derivatives_batch};
    use super::derivatives::{aba_derivatives_flat, rnea_derivatives_flat};
    for m in robots() {
        let (nq, nv, nb) = (m.nq(), m.nv(), m.nb());
        let n = 19;
        let (mut q, mut v, mut x) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let (qk, vk, xk) = random_state(&m, 1000 + k as u64);
            q.extend(qk);
            v.extend(vk);
            x.extend(xk);
        }
        let flat = |f: Vec<Force<f64>>| -> Vec<f64> {
            f.iter()
                .flat_map(|f| f.n.iter().chain(f.f.iter()).copied())
                .collect()
        };
        let shared = flat(body_forces(&m, 5));
        let per_row: Vec<f64> = (0..n)
            .flat_map(|k| flat(body_forces(&m, 50 + k as u64)))
            .collect();
        let per = 3 * nv * nv;
        let mut ws = DerivativesData::new(&m);
        let mut one = vec![0.0; per];
        for aba in [false, true] {
            for (vs, fe) in [
                (&v[..nv], None),
                (&v[..], Some(&shared[..])),
                (&v[..], Some(&per_row[..])),
            ] {
                let mut out = vec![0.0; n * per];
                if aba {
                    aba_derivatives_batch(&m, n, &q, vs, &x, fe, &mut out).unwrap();
                } else {
                    rnea_derivatives_batch(&m, n, &q, vs, &x, fe, &mut out).unwrap();
                }
                for k in 0..n {
                    let (d0, rest) = one.split_at_mut(nv * nv);
                    let (d1, d2) = rest.split_at_mut(nv * nv);
                    let qk = &q[k * nq..(k + 1) * nq];
                    let vk = if vs.len() == nv {
                        vs
                    } else {
                        &vs[k * nv..(k + 1) * nv]
                    };
                    let xk = &x[k * nv..(k + 1) * nv];
                    let fk = fe.map(|f| {
                        if f.len() == 6 * nb {
                            f
                        } else {
                            &f[6 * nb * k..6 * nb * (k + 1)]
                        }
                    });
                    let f = if aba {
                        aba_derivatives_flat
                    } else {
                        rnea_derivatives_flat
                    };
                    f(&m, &mut ws, qk, vk, xk, fk, d0, d1, d2).unwrap();
                    assert_eq!(&out[k * per..(k + 1) * per], &one[..], "row {k}, aba {aba}");
                }
            }
        }
        if let Some(i) = (0..nb).find(|&i| m.joint_types()[i] == JointType::FreeFlyer) {
            let mut bad = q.clone();
            let iq = 12 * nq + m.idx_q(i);
            bad[iq + 3..iq + 7].iter_mut().for_each(|e| *e = 0.0);
            let mut out = vec![0.0; n * per];
            let e = aba_derivatives_batch(&m, n, &bad, &v, &x, None, &mut out).unwrap_err();
            let e = e.to_string();
            assert!(e.contains("row 12") && e.contains("non-zero norm"), "{e}");
            let e = rnea_derivatives_batch(&m, n, &bad, &v, &x, None, &mut out).unwrap_err();
            assert!(e.to_string().contains("row 12"), "{e}");
        }
    }
}

/// The lane workspaces that the pool's threads keep between batches serve a later batch
/// of another model of the same sizes and another tree: after a batch of a branched tree,
/// the forward-dynamics derivatives of a chain (whose mass matrix factor has no zeros)
/// equal its single calls; after those (which write every entry of the result buffer),
/// the RNEA derivatives of the branched tree (which write only the entries of its
/// sparsity) equal its single calls; RNEA and ABA too; serially (8 rows) and on the pool
/// (4,000 rows).
#[test]
fn kept_lane_workspaces_serve_another_tree_of_the_same_sizes() {
    use super::batch::{aba_batch, aba_derivatives_batch, rnea_batch, rnea_derivatives_batch};
    use super::derivatives::{aba_derivatives_flat, rnea_derivatives_flat};
    use super::tests::tree_of;
    let branched = tree_of(
        3,
        &[None, Some(0), Some(0), Some(1), Some(1), Some(2), Some(2)],
    );
    let chain = tree_of(
        4,
        &[None, Some(0), Some(1), Some(2), Some(3), Some(4), Some(5)],
    );
    let (nq, nv) = (chain.nq(), chain.nv());
    assert_eq!(
        (branched.nq(), branched.nv(), branched.nb()),
        (nq, nv, chain.nb())
    );
    assert_eq!(branched.frames().len(), chain.frames().len());
    let per = 3 * nv * nv;
    // 8 rows run on this thread: its workspace is made once, then kept
    {
        use super::batch::LANE_WS_MADE;
        let (q, v, x) = random_state(&chain, 1);
        let (q, v, x) = (q.repeat(8), v.repeat(8), x.repeat(8));
        let mut out = vec![0.0; 8 * per];
        rnea_derivatives_batch(&chain, 8, &q, &v, &x, None, &mut out).unwrap();
        let made = LANE_WS_MADE.with(|c| c.get());
        for _ in 0..3 {
            rnea_derivatives_batch(&chain, 8, &q, &v, &x, None, &mut out).unwrap();
            aba_derivatives_batch(&branched, 8, &q, &v, &x, None, &mut out).unwrap();
        }
        let again = LANE_WS_MADE.with(|c| c.get()) - made;
        assert!(
            again == 0,
            "{again} lane workspaces made again on this thread"
        );
    }
    for n in [8, 4000] {
        let (mut q, mut v, mut x) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let (qk, vk, xk) = random_state(&chain, 7000 + k as u64);
            q.extend(qk);
            v.extend(vk);
            x.extend(xk);
        }
        let (mut out_c, mut out_b) = (vec![0.0; n * per], vec![0.0; n * per]);
        aba_derivatives_batch(&branched, n, &q, &v, &x, None, &mut out_b).unwrap();
        aba_derivatives_batch(&chain, n, &q, &v, &x, None, &mut out_c).unwrap();
        rnea_derivatives_batch(&branched, n, &q, &v, &x, None, &mut out_b).unwrap();
        let (mut tau, mut acc) = (vec![0.0; n * nv], vec![0.0; n * nv]);
        rnea_batch(&branched, n, &q, &v, &x, None, &mut tau).unwrap();
        rnea_batch(&chain, n, &q, &v, &x, None, &mut tau).unwrap();
        aba_batch(&branched, n, &q, &v, &x, None, &mut acc).unwrap();
        aba_batch(&chain, n, &q, &v, &x, None, &mut acc).unwrap();
        let (mut wc, mut wb) = (
            DerivativesData::new(&chain),
            DerivativesData::new(&branched),
        );
        let mut d = Data::new(&chain);
        let (mut one, mut t1, mut a1) = (vec![0.0; per], vec![0.0; nv], vec![0.0; nv]);
        for k in (0..n).step_by(7) {
            let (qk, vk, xk) = (
                &q[k * nq..(k + 1) * nq],
                &v[k * nv..(k + 1) * nv],
                &x[k * nv..(k + 1) * nv],
            );
            let rows = |o: &[f64]| o[k * per..(k + 1) * per].to_vec();
            let (d0, rest) = one.split_at_mut(nv * nv);
            let (d1, d2) = rest.split_at_mut(nv * nv);
            aba_derivatives_flat(&chain, &mut wc, qk, vk, xk, None, d0, d1, d2).unwrap();
            assert_eq!(rows(&out_c), one, "aba derivatives, row {k} of {n}");
            let (d0, rest) = one.split_at_mut(nv * nv);
            let (d1, d2) = rest.split_at_mut(nv * nv);
            rnea_derivatives_flat(&branched, &mut wb, qk, vk, xk, None, d0, d1, d2).unwrap();
            assert_eq!(rows(&out_b), one, "rnea derivatives, row {k} of {n}");
            super::rnea::rnea(&chain, &mut d, qk, vk, xk, None, &mut t1).unwrap();
            assert_eq!(&tau[k * nv..(k + 1) * nv], &t1[..], "rnea row {k} of {n}");
            super::aba::aba(&chain, &mut d, qk, vk, xk, None, &mut a1).unwrap();
            assert_eq!(&acc[k * nv..(k + 1) * nv], &a1[..], "aba row {k} of {n}");
        }
    }
}
