//! Inverse dynamics by the recursive Newton–Euler algorithm (RNEA).
//!
//! `tau = M(q) qdd + C(q, qd) qd + g(q) - sum_i J_i^T f_ext_i`, in Featherstone's spatial
//! form (Rigid Body Dynamics Algorithms, 2008, Table 5.1), which is the recursion of note
//! 002 ("Recursive Newton–Euler algorithm": a forward recursion of velocities and
//! accelerations from the base, a backward recursion of forces to the base) written on 6-D
//! vectors. Note 002's slide prints the acceleration propagation as
//! `w_i' = w_{i-1}' + z qdd + w_{i-1} + z qd`; the physically correct term is the cross
//! product `w_{i-1} x z qd` (see SPEC.md errata), which here is `v_i x S_i qd_i`.
//!
//! Gravity enters as a fictitious base acceleration `a_0 = -g` (Featherstone §5.3), so the
//! body accelerations in [`Data::a`] include it.
//!
//! External forces `f_ext[i]` act on body `i` and are given **in body `i` coordinates**,
//! moment about the body frame origin, `[n; f]` (as Pinocchio's `fext`). A force on a link
//! merged by a fixed joint is given on the body it was merged into.

use super::data::Data;
use super::model::Model;
use super::spatial::{Force, Motion};
use crate::error::Result;
use crate::scalar::Real;

/// Inverse dynamics: joint forces `tau` (N m or N) that produce `qdd` at `(q, qd)` under
/// gravity and the optional external body forces `f_ext` (one per body, body coordinates).
///
/// Allocates nothing. Errors only on wrong lengths or a workspace of another model.
pub fn rnea<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    f_ext: Option<&[Force<T>]>,
    tau: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_len("q", q)?;
    model.check_len("qd", qd)?;
    model.check_len("qdd", qdd)?;
    model.check_len("tau", tau)?;
    if let Some(fe) = f_ext {
        model.check_len("f_ext", fe)?;
    }
    rnea_unchecked(model, data, q, qd, qdd, f_ext, tau);
    Ok(())
}

/// [`rnea`] without the length checks (all slices of length `nb`).
#[inline]
pub(crate) fn rnea_unchecked<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    f_ext: Option<&[Force<T>]>,
    tau: &mut [T],
) {
    let nb = model.nb();
    let a0 = Motion::new(nalgebra::Vector3::zeros(), -model.gravity);
    // Forward pass (Table 5.1, lines 3-9): X_i, v_i = X_i v_λ + S_i qd_i,
    // a_i = X_i a_λ + S_i qdd_i + v_i x S_i qd_i, f_i = I_i a_i + v_i x* I_i v_i - f_ext_i.
    for i in 0..nb {
        let x = model.joint_placement(i, q[i]);
        data.li_m_i[i] = x;
        let s = model.motion_subspace(i);
        let vj = s.scale(qd[i]);
        let (v, a) = match model.parent[i] {
            Some(p) => {
                let v = x.act_inv_motion(&data.v[p]) + vj;
                let a = x.act_inv_motion(&data.a[p]) + s.scale(qdd[i]) + v.cross_motion(&vj);
                (v, a)
            }
            None => (vj, x.act_inv_motion(&a0) + s.scale(qdd[i])),
        };
        let inertia = &model.inertia[i];
        let mut f = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
        if let Some(fe) = f_ext {
            f -= fe[i];
        }
        data.v[i] = v;
        data.a[i] = a;
        data.f[i] = f;
    }
    // Backward pass (Table 5.1, lines 10-14): tau_i = S_i^T f_i, f_λ += X_i^T f_i.
    for i in (0..nb).rev() {
        tau[i] = model.project(i, &data.f[i]);
        if let Some(p) = model.parent[i] {
            let fp = data.li_m_i[i].act_force(&data.f[i]);
            data.f[p] += fp;
        }
    }
}

/// Generalized gravity `g(q)` = `rnea(q, 0, 0)` (N m or N).
pub fn gravity<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    tau: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_len("q", q)?;
    model.check_len("tau", tau)?;
    let z = std::mem::take(&mut data.zeros);
    rnea_unchecked(model, data, q, &z, &z, None, tau);
    data.zeros = z;
    Ok(())
}

/// Nonlinear effects `C(q, qd) qd + g(q)` = `rnea(q, qd, 0)` (N m or N).
pub fn nonlinear_effects<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
    tau: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_len("q", q)?;
    model.check_len("qd", qd)?;
    model.check_len("tau", tau)?;
    let z = std::mem::take(&mut data.zeros);
    rnea_unchecked(model, data, q, qd, &z, None, tau);
    data.zeros = z;
    Ok(())
}

/// [`rnea`] with the external forces as a flat row-major `(nb, 6)` slice `[n; f]` per body
/// (body coordinates), or `None`. Allocates nothing.
pub fn rnea_flat<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    f_ext: Option<&[T]>,
    tau: &mut [T],
) -> Result<()> {
    let Some(fe) = f_ext else {
        return rnea(model, data, q, qd, qdd, None, tau);
    };
    data.check(model)?;
    if fe.len() != 6 * model.nb() {
        return Err(crate::error::Error::shape(
            "f_ext",
            format!("{} values ({} bodies x 6)", 6 * model.nb(), model.nb()),
            format!("{} values", fe.len()),
        ));
    }
    let mut buf = std::mem::take(&mut data.fext);
    unpack_fext(fe, &mut buf);
    let res = rnea(model, data, q, qd, qdd, Some(&buf), tau);
    data.fext = buf;
    res
}

/// Unpack a flat `(nb, 6)` slice of `[n; f]` rows into forces.
pub fn unpack_fext<T: Real>(flat: &[T], out: &mut [Force<T>]) {
    for (k, f) in out.iter_mut().enumerate() {
        let r = &flat[6 * k..6 * k + 6];
        *f = Force::new(
            nalgebra::Vector3::new(r[0], r[1], r[2]),
            nalgebra::Vector3::new(r[3], r[4], r[5]),
        );
    }
}
