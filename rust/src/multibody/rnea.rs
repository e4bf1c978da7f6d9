//! Inverse dynamics by the recursive Newton–Euler algorithm (RNEA).
//!
//! `tau = M(q) qdd + C(q, qd) qd + g(q) - sum_i J_i^T f_ext_i`, in Featherstone's spatial
//! form (Rigid Body Dynamics Algorithms, 2008, Table 5.1), which is the recursion of
//! Siciliano et al. (2009, §7.5: a forward recursion of velocities and accelerations from
//! the base, a backward recursion of forces to the base) written on 6-D vectors; see
//! docs/models/multibody.md. Course slides print the acceleration propagation as
//! `w_i' = w_{i-1}' + z qdd + w_{i-1} + z qd`; the physically correct term is the cross
//! product `w_{i-1} x z qd` (docs/theory/errata.md#the-rnea-acceleration-term), which here
//! is `v_i x S_i qd_i`.
//!
//! Gravity enters as a fictitious base acceleration `a_0 = -g` (Featherstone §5.3), so the
//! body accelerations in [`Data::a`] include it.
//!
//! External forces `f_ext[i]` act on body `i` and are given **in body `i` coordinates**,
//! moment about the body frame origin, `[n; f]` (as Pinocchio's `fext`). A force on a link
//! merged by a fixed joint is given on the body it was merged into.

use super::data::Data;
use super::model::Model;
use super::num::Num;
use super::spatial::{neg3, Force, Motion};
use crate::error::Result;

/// Inverse dynamics: joint forces `tau` (N m or N) that produce the accelerations `a` at
/// `(q, v)` under gravity and the optional external body forces `f_ext` (one per body,
/// body coordinates). Fixed or floating base: `q` has `nq` entries, `v`, `a`, `tau` `nv`.
///
/// Allocates nothing. Errors only on wrong lengths, a free flyer's zero quaternion or a
/// workspace of another model.
pub fn rnea<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[Force<T>]>,
    tau: &mut [T],
) -> Result<()> {
    check_dynamics(
        model,
        data,
        q,
        v,
        ("a", a),
        ("tau", tau),
        f_ext.map(<[_]>::len),
    )?;
    rnea_unchecked(model, data, q, v, a, f_ext, true, tau);
    Ok(())
}

/// The checks of [`rnea`] and [`super::aba::aba`]: `data` is `model`'s workspace, `q` a
/// configuration, `v`, the input `x` (`a` or `tau`) and the output `out` have `nv` values,
/// and `f_ext`, when given (`n_fext` forces), one force per body.
pub(crate) fn check_dynamics<T: Num>(
    model: &Model<T>,
    data: &Data<T>,
    q: &[T],
    v: &[T],
    (x_name, x): (&str, &[T]),
    (out_name, out): (&str, &[T]),
    n_fext: Option<usize>,
) -> Result<()> {
    data.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    model.check_v(x_name, x)?;
    model.check_v(out_name, out)?;
    if let Some(n) = n_fext {
        check_fext(model, n)?;
    }
    Ok(())
}

/// `f_ext` has one force per body.
pub(crate) fn check_fext<T: Num>(model: &Model<T>, n: usize) -> Result<()> {
    if n != model.nb() {
        return Err(crate::error::Error::shape(
            "f_ext",
            format!("{} bodies {:?}", model.nb(), model.body_names()),
            format!("{n}"),
        ));
    }
    Ok(())
}

/// [`rnea`] without the checks; `gravity: false` leaves gravity out.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rnea_unchecked<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[Force<T>]>,
    gravity: bool,
    tau: &mut [T],
) {
    rnea_kernel(model, data, q, v, a, f_ext, gravity, tau)
}

/// [`rnea_unchecked`], always inlined: the robot's lane dynamics compile it into their
/// SIMD-dispatch clones (everything it calls is inlined too).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rnea_kernel<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[Force<T>]>,
    gravity: bool,
    tau: &mut [T],
) {
    let nb = model.nb();
    let g = if gravity {
        neg3(&model.gravity)
    } else {
        nalgebra::Vector3::zeros()
    };
    let a0 = Motion::new(nalgebra::Vector3::zeros(), g);
    // Forward pass (Table 5.1, lines 3-9): X_i, v_i = X_i v_λ + S_i qd_i,
    // a_i = X_i a_λ + S_i qdd_i + v_i x S_i qd_i, f_i = I_i a_i + v_i x* I_i v_i - f_ext_i.
    for i in 0..nb {
        let x = model.joint_placement(i, q);
        data.li_m_i[i] = x;
        let vj = model.joint_motion(i, v);
        let aj = model.joint_motion(i, a);
        let (vi, ai) = match model.parent[i] {
            Some(p) => {
                let vi = x.act_inv_motion(&data.v[p]) + vj;
                let ai = x.act_inv_motion(&data.a[p]) + aj + vi.cross_motion(&vj);
                (vi, ai)
            }
            None => (vj, x.act_inv_motion(&a0) + aj),
        };
        let inertia = &model.inertia[i];
        let mut f = inertia.mul_motion(&ai) + vi.cross_force(&inertia.mul_motion(&vi));
        if let Some(fe) = f_ext {
            f -= fe[i];
        }
        data.v[i] = vi;
        data.a[i] = ai;
        data.f[i] = f;
    }
    // Backward pass (Table 5.1, lines 10-14): tau_i = S_i^T f_i, f_λ += X_i^T f_i.
    for i in (0..nb).rev() {
        model.project(i, &data.f[i], tau);
        if let Some(p) = model.parent[i] {
            let fp = data.li_m_i[i].act_force(&data.f[i]);
            data.f[p] += fp;
        }
    }
    // The rotors' inertia (armature) on the joint accelerations.
    for (t, (r, ak)) in tau.iter_mut().zip(model.armature.iter().zip(a)) {
        *t += *r * *ak;
    }
}

/// Generalized gravity `g(q)` = `rnea(q, 0, 0)` (N m or N).
pub fn gravity<T: Num>(model: &Model<T>, data: &mut Data<T>, q: &[T], tau: &mut [T]) -> Result<()> {
    data.check(model)?;
    model.check_config("q", q)?;
    model.check_v("tau", tau)?;
    let z = std::mem::take(&mut data.zeros);
    rnea_unchecked(model, data, q, &z, &z, None, true, tau);
    data.zeros = z;
    Ok(())
}

/// Nonlinear effects `C(q, v) v + g(q)` = `rnea(q, v, 0)` (N m or N).
pub fn nonlinear_effects<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    model.check_v("tau", tau)?;
    let z = std::mem::take(&mut data.zeros);
    rnea_unchecked(model, data, q, v, &z, None, true, tau);
    data.zeros = z;
    Ok(())
}

/// [`rnea`] with the external forces as a flat row-major `(nb, 6)` slice `[n; f]` per body
/// (body coordinates), or `None`. Allocates nothing.
pub fn rnea_flat<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[T]>,
    tau: &mut [T],
) -> Result<()> {
    with_fext(
        model,
        data,
        f_ext,
        #[inline(always)]
        |data, fe| rnea(model, data, q, v, a, fe, tau),
    )
}

/// Run `f(data, f_ext)` with a flat `(nb, 6)` `f_ext` unpacked into the workspace.
pub(crate) fn with_fext<T: Num, R>(
    model: &Model<T>,
    data: &mut Data<T>,
    f_ext: Option<&[T]>,
    f: impl FnOnce(&mut Data<T>, Option<&[Force<T>]>) -> Result<R>,
) -> Result<R> {
    let Some(fe) = f_ext else {
        return f(data, None);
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
    let res = f(data, Some(&buf));
    data.fext = buf;
    res
}

/// Unpack a flat `(nb, 6)` slice of `[n; f]` rows into forces.
pub fn unpack_fext<T: Num>(flat: &[T], out: &mut [Force<T>]) {
    for (k, f) in out.iter_mut().enumerate() {
        let r = &flat[6 * k..6 * k + 6];
        *f = Force::new(
            nalgebra::Vector3::new(r[0], r[1], r[2]),
            nalgebra::Vector3::new(r[3], r[4], r[5]),
        );
    }
}
