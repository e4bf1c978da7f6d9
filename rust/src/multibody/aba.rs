//! Forward dynamics by the articulated-body algorithm (ABA).
//!
//! `qdd = M(q)^{-1} (tau - C(q, qd) qd - g(q) + sum_i J_i^T f_ext_i)` in O(n), following
//! Featherstone, Rigid Body Dynamics Algorithms (2008), Table 7.1:
//! 1. forward: `v_i = X_i v_λ + S_i qd_i`, `c_i = v_i x S_i qd_i`, `I^A_i = I_i`,
//!    `p^A_i = v_i x* I_i v_i - f_ext_i`;
//! 2. backward: `U_i = I^A_i S_i`, `D_i = S_i^T U_i + armature_i`, `u_i = tau_i - S_i^T p^A_i`, and for
//!    the parent `I^A_λ += X_i^T (I^A_i - U_i U_i^T / D_i) X_i`,
//!    `p^A_λ += X_i^T (p^A_i + I^a_i c_i + U_i u_i / D_i)`;
//! 3. forward: `a'_i = X_i a_λ + c_i` (with `a_0 = -g`), `qdd_i = (u_i - U_i^T a'_i) / D_i`,
//!    `a_i = a'_i + S_i qdd_i`.
//!
//! A joint with several velocities (a free flyer) has `U_i` with one column per velocity
//! and the `6 x 6` (or smaller) `D_i` inverted by a Cholesky factorization (Table 7.1 in
//! its matrix form); for a free-flyer root this is the base step of the floating-base
//! ABA (RBDA §9.3).
//!
//! External forces as in [`super::rnea`]: body coordinates.

use super::data::Data;
use super::model::Model;
use super::num::Num;
use super::spatial::{dot3, neg3, ArtInertia, Force, Motion};
use crate::error::{Error, Result};
use nalgebra::Matrix6;

/// Forward dynamics: joint accelerations `a` (rad/s^2 or m/s^2) under `tau` at `(q, v)`.
/// Allocates nothing. Errors on wrong lengths, a free flyer's zero quaternion, or when a
/// joint's articulated inertia about its motion subspace is not positive definite (a
/// massless subtree), naming the joint.
pub fn aba<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    a: &mut [T],
) -> Result<()> {
    let n_fext = f_ext.map(<[_]>::len);
    super::rnea::check_dynamics(model, data, q, v, ("tau", tau), ("a", a), n_fext)?;
    aba_unchecked(model, data, q, v, tau, f_ext, a)
}

/// [`aba`] with the external forces as a flat `(nb, 6)` slice (see
/// [`super::rnea::rnea_flat`]).
pub fn aba_flat<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[T]>,
    a: &mut [T],
) -> Result<()> {
    super::rnea::with_fext(
        model,
        data,
        f_ext,
        #[inline(always)]
        |data, fe| aba(model, data, q, v, tau, fe, a),
    )
}

fn singular<T: Num>(model: &Model<T>, i: usize, d: impl std::fmt::Debug) -> Error {
    Error::Singular(format!(
        "joint {:?}: articulated inertia about the joint axis is {:?} (a massless subtree?)",
        model.joint_names[i], d
    ))
}

/// `D^{-1}` of the symmetric `n x n` leading block of `d` (Cholesky); `None` when it is not
/// positive definite (every lane).
fn inverse_spd<T: Num>(d: &Matrix6<T>, n: usize) -> Option<Matrix6<T>> {
    let mut l = Matrix6::<T>::zeros();
    for j in 0..n {
        let mut s = d[(j, j)];
        for k in 0..j {
            s -= l[(j, k)] * l[(j, k)];
        }
        if !(s.positive() && s.finite()) {
            return None;
        }
        let ljj = s.sqrt();
        l[(j, j)] = ljj;
        for i in j + 1..n {
            let mut s = d[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    // columns of L^{-T} L^{-1}: solve L L^T x = e_c
    let mut inv = Matrix6::<T>::zeros();
    for c in 0..n {
        let mut y = [T::zero(); 6];
        for i in 0..n {
            let mut s = if i == c { T::one() } else { T::zero() };
            for k in 0..i {
                s -= l[(i, k)] * y[k];
            }
            y[i] = s / l[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = y[i];
            for k in i + 1..n {
                s -= l[(k, i)] * y[k];
            }
            y[i] = s / l[(i, i)];
        }
        for i in 0..n {
            inv[(i, c)] = y[i];
        }
    }
    Some(inv)
}

/// [`aba`] without the checks.
#[inline]
pub(crate) fn aba_unchecked<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    qdd: &mut [T],
) -> Result<()> {
    aba_kernel(model, data, q, v, tau, f_ext, qdd)
}

/// [`aba_unchecked`], always inlined: the robot's lane dynamics compile it into their
/// SIMD-dispatch clones (everything it calls is inlined too).
#[inline(always)]
pub(crate) fn aba_kernel<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    qdd: &mut [T],
) -> Result<()> {
    let nb = model.nb();
    // Pass 1 (Table 7.1, lines 2-9).
    for i in 0..nb {
        let x = model.joint_placement(i, q);
        data.li_m_i[i] = x;
        let vj = model.joint_motion(i, v);
        let (vi, c) = match model.parent[i] {
            Some(p) => {
                let vi = x.act_inv_motion(&data.v[p]) + vj;
                (vi, vi.cross_motion(&vj))
            }
            None => (vj, Motion::zero()),
        };
        let inertia = &model.inertia[i];
        let mut pa = vi.cross_force(&inertia.mul_motion(&vi));
        if let Some(fe) = f_ext {
            pa -= fe[i];
        }
        data.v[i] = vi;
        data.c[i] = c;
        data.ia[i] = ArtInertia::from_rigid(inertia);
        data.pa[i] = pa;
    }
    // Pass 2 (Table 7.1, lines 10-19).
    for i in (0..nb).rev() {
        let iv = model.idx_v[i];
        let ni = model.nv_joint(i);
        let (ia, pa) = if ni == 1 {
            let u = data.ia[i].mul_motion(model.motion_subspace(iv));
            let d = model.dof_project(iv, &u) + model.armature[iv];
            // NaN fails too
            if !d.positive() {
                return Err(singular(model, i, d));
            }
            let dinv = T::one() / d;
            let uu = tau[iv] - model.dof_project(iv, &data.pa[i]);
            data.u[iv] = u;
            data.dinv[iv] = dinv;
            data.uu[iv] = uu;
            if model.parent[i].is_none() {
                continue;
            }
            let ia = data.ia[i].sub_rank1(&u, dinv);
            let pa = data.pa[i] + ia.mul_motion(&data.c[i]) + u.scale(uu * dinv);
            (ia, pa)
        } else {
            let mut d = Matrix6::<T>::zeros();
            for k in 0..ni {
                let u = data.ia[i].mul_motion(model.motion_subspace(iv + k));
                for r in 0..ni {
                    d[(r, k)] = model.dof_project(iv + r, &u);
                }
                d[(k, k)] += model.armature[iv + k];
                data.u[iv + k] = u;
                data.uu[iv + k] = tau[iv + k] - model.dof_project(iv + k, &data.pa[i]);
            }
            let Some(dinv) = inverse_spd(&d, ni) else {
                return Err(singular(model, i, d));
            };
            data.dinv6[i] = dinv;
            if model.parent[i].is_none() {
                continue;
            }
            // I^a = I^A - U D^-1 U^T, p^a = p^A + I^a c + U D^-1 u
            let mut ia = data.ia[i];
            let mut pa = data.pa[i];
            for k in 0..ni {
                let mut w = Force::zero();
                let mut du = T::zero();
                for l in 0..ni {
                    w += data.u[iv + l].scale(dinv[(k, l)]);
                    du += dinv[(k, l)] * data.uu[iv + l];
                }
                ia = ia.sub_outer(&data.u[iv + k], &w);
                pa += data.u[iv + k].scale(du);
            }
            let pa = pa + ia.mul_motion(&data.c[i]);
            (ia, pa)
        };
        let p = model.parent[i].expect("roots skipped above");
        let x = &data.li_m_i[i];
        let iap = ia.transformed(x);
        data.ia[p].add_assign(&iap);
        let pap = x.act_force(&pa);
        data.pa[p] += pap;
    }
    // Pass 3 (Table 7.1, lines 20-24).
    let a0 = Motion::new(nalgebra::Vector3::zeros(), neg3(&model.gravity));
    for i in 0..nb {
        let x = &data.li_m_i[i];
        let ap = match model.parent[i] {
            Some(p) => x.act_inv_motion(&data.a[p]) + data.c[i],
            None => x.act_inv_motion(&a0),
        };
        let iv = model.idx_v[i];
        let ni = model.nv_joint(i);
        if ni == 1 {
            let u = &data.u[iv];
            let qddi = (data.uu[iv] - (dot3(&u.n, &ap.w) + dot3(&u.f, &ap.v))) * data.dinv[iv];
            qdd[iv] = qddi;
            data.a[i] = ap + model.motion_subspace(iv).scale(qddi);
        } else {
            let mut r = [T::zero(); 6];
            for k in 0..ni {
                let u = &data.u[iv + k];
                r[k] = data.uu[iv + k] - (dot3(&u.n, &ap.w) + dot3(&u.f, &ap.v));
            }
            let dinv = &data.dinv6[i];
            for k in 0..ni {
                let mut s = T::zero();
                for l in 0..ni {
                    s += dinv[(k, l)] * r[l];
                }
                qdd[iv + k] = s;
            }
            data.a[i] = ap + model.joint_motion(i, qdd);
        }
    }
    Ok(())
}
