//! Forward dynamics by the articulated-body algorithm (ABA).
//!
//! `qdd = M(q)^{-1} (tau - C(q, qd) qd - g(q) + sum_i J_i^T f_ext_i)` in O(n), following
//! Featherstone, Rigid Body Dynamics Algorithms (2008), Table 7.1:
//! 1. forward: `v_i = X_i v_λ + S_i qd_i`, `c_i = v_i x S_i qd_i`, `I^A_i = I_i`,
//!    `p^A_i = v_i x* I_i v_i - f_ext_i`;
//! 2. backward: `U_i = I^A_i S_i`, `D_i = S_i^T U_i`, `u_i = tau_i - S_i^T p^A_i`, and for
//!    the parent `I^A_λ += X_i^T (I^A_i - U_i U_i^T / D_i) X_i`,
//!    `p^A_λ += X_i^T (p^A_i + I^a_i c_i + U_i u_i / D_i)`;
//! 3. forward: `a'_i = X_i a_λ + c_i` (with `a_0 = -g`), `qdd_i = (u_i - U_i^T a'_i) / D_i`,
//!    `a_i = a'_i + S_i qdd_i`.
//!
//! External forces as in [`super::rnea`]: body coordinates.

use super::data::Data;
use super::model::Model;
use super::spatial::{ArtInertia, Force, Motion};
use crate::error::{Error, Result};
use crate::scalar::Real;

/// Forward dynamics: joint accelerations `qdd` (rad/s^2 or m/s^2) under `tau` at
/// `(q, qd)`. Allocates nothing. Errors on wrong lengths or when a joint's articulated
/// inertia about its axis is not positive (a massless subtree), naming the joint.
pub fn aba<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    qdd: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_len("q", q)?;
    model.check_len("qd", qd)?;
    model.check_len("tau", tau)?;
    model.check_len("qdd", qdd)?;
    if let Some(fe) = f_ext {
        model.check_len("f_ext", fe)?;
    }
    aba_unchecked(model, data, q, qd, tau, f_ext, qdd)
}

#[inline]
pub(crate) fn aba_unchecked<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    qdd: &mut [T],
) -> Result<()> {
    let nb = model.nb();
    // Pass 1 (Table 7.1, lines 2-9).
    for i in 0..nb {
        let x = model.joint_placement(i, q[i]);
        data.li_m_i[i] = x;
        let vj = model.motion_subspace(i).scale(qd[i]);
        let (v, c) = match model.parent[i] {
            Some(p) => {
                let v = x.act_inv_motion(&data.v[p]) + vj;
                (v, v.cross_motion(&vj))
            }
            None => (vj, Motion::zero()),
        };
        let inertia = &model.inertia[i];
        let mut pa = v.cross_force(&inertia.mul_motion(&v));
        if let Some(fe) = f_ext {
            pa -= fe[i];
        }
        data.v[i] = v;
        data.c[i] = c;
        data.ia[i] = ArtInertia::from_rigid(inertia);
        data.pa[i] = pa;
    }
    // Pass 2 (Table 7.1, lines 10-19).
    for i in (0..nb).rev() {
        let s = model.motion_subspace(i);
        let u = data.ia[i].mul_motion(s);
        let d = model.project(i, &u);
        // NaN fails too
        if d.partial_cmp(&T::zero()) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::Singular(format!(
                "joint {:?}: articulated inertia about the joint axis is {} (a massless subtree?)",
                model.joint_names[i],
                d.re()
            )));
        }
        let dinv = T::one() / d;
        let uu = tau[i] - model.project(i, &data.pa[i]);
        data.u[i] = u;
        data.dinv[i] = dinv;
        data.uu[i] = uu;
        if let Some(p) = model.parent[i] {
            let ia = data.ia[i].sub_rank1(&u, dinv);
            let pa = data.pa[i] + ia.mul_motion(&data.c[i]) + u.scale(uu * dinv);
            let x = &data.li_m_i[i];
            let iap = ia.transformed(x);
            data.ia[p].add_assign(&iap);
            let pap = x.act_force(&pa);
            data.pa[p] += pap;
        }
    }
    // Pass 3 (Table 7.1, lines 20-24).
    let a0 = Motion::new(nalgebra::Vector3::zeros(), -model.gravity);
    for i in 0..nb {
        let x = &data.li_m_i[i];
        let ap = match model.parent[i] {
            Some(p) => x.act_inv_motion(&data.a[p]) + data.c[i],
            None => x.act_inv_motion(&a0),
        };
        let u = &data.u[i];
        let qddi = (data.uu[i] - (u.n.dot(&ap.w) + u.f.dot(&ap.v))) * data.dinv[i];
        qdd[i] = qddi;
        data.a[i] = ap + model.motion_subspace(i).scale(qddi);
    }
    Ok(())
}
