//! Analytical derivatives of inverse and forward dynamics, fixed and floating base.
//!
//! `rnea_derivatives(q, v, a)` gives `dtau/dq`, `dtau/dv` and `dtau/da = M(q)`;
//! `aba_derivatives(q, v, tau)` gives `da/dq`, `da/dv` and `da/dtau = M(q)^-1`. The
//! derivative with respect to `q` is taken in the tangent space, as Pinocchio's
//! `computeRNEADerivatives` / `computeABADerivatives` define it: column `k` is
//! `d/de tau(q (+) e e_k)` at `e = 0`, with `(+)` the [`super::configuration::integrate`]
//! of the configuration manifold (on a free flyer, a motion in the base frame).
//!
//! The recursions are those of Carpentier & Mansard, "Analytical derivatives of rigid
//! body dynamics algorithms" (RSS 2018), §III (Algorithm 1), written in world
//! coordinates, where moving the configuration of joint `j` along its velocity column
//! `S_j` moves the whole subtree of `j` rigidly: a world-frame quantity `x` of a body of
//! that subtree varies as `dx/dq_j = S_j x x` (motions), `S_j x* x` (forces),
//! `S_j x* I - I S_j x` (inertias), plus what the joint velocities add. With `λ` the
//! parent, `v_0 = 0`, `a_0 = -g`, and `j ⪯ i` "`j` supports `i`" (the same joint included):
//!
//! 1. forward, every body `i` (world `^0M_i`, `S_i = ^0X_i S_i^local`):
//!    `v_i = v_λ + S_i qd_i`, `a_i = a_λ + S_i qdd_i + v_i x S_i qd_i`,
//!    `f_i = I_i a_i + v_i x* I_i v_i - f_ext_i`, and per velocity column
//!    `w_i = S_i x v_λ`, `Ψd_i = (v_i + v_λ) x S_i`, `Ψdd_i = S_i x a_λ - w_i x v_λ`.
//!    They are the derivatives of the body quantities:
//!    `dv_k/dq_j = S_j x v_k - w_j`, `da_k/dq_j = S_j x a_k - Ψdd_j - w_j x v_k`,
//!    `da_k/dqd_j = S_j x v_k + Ψd_j` for every `k` with `j ⪯ k`;
//! 2. backward, the subtree composites `I^c_i`, `F_i = sum f_k`, and the Coriolis factor
//!    `2 B_i = (v_i x*) I_i + (I_i v_i) x̄* - I_i (v_i x)` (Echeandia & Wensing 2021,
//!    as in [`super::coriolis`]), whose sum gives
//!    `dF_k/dqd_j = 2 B^c_k S_j + I^c_k Ψd_j` and
//!    `dF_k/dq_j = S_j x* F_k - I^c_k Ψdd_j - 2 B^c_k w_j` (`k` in the subtree of `j`);
//! 3. with `tau_k = S_k^T F_k` (and `dS_k/dq_j = S_j x S_k`, `(S_j x S_k)^T F =
//!    -S_k^T (S_j x* F)`), for `k` an ancestor of `j`:
//!    `dtau_k/dq_j = S_k^T (S_j x* F_j - I^c_j Ψdd_j - 2 B^c_j w_j)` (without the first
//!    term when `k` is `j`'s own joint), `dtau_k/dqd_j = S_k^T (2 B^c_j S_j + I^c_j Ψd_j)`,
//!    `M_kj = S_k^T I^c_j S_j` (the paper's `dtau/dqdd`, a by-product), and for `j` a
//!    strict ancestor of `k`: `dtau_k/dq_j = -(I^c_k S_k)^T Ψdd_j - (2 B^c_k^T S_k)^T w_j`,
//!    `dtau_k/dqd_j = (2 B^c_k^T S_k)^T S_j + (I^c_k S_k)^T Ψd_j`.
//!
//! Each pair of a velocity and one of its ancestors costs a few 6-D dot products: `O(n d)`
//! for `n` velocities and a tree of depth `d`. In world coordinates the body's `2 B_i` is
//! `[P_i 0; -[b_i]x 0]` with `b_i` twice the linear momentum and
//! `P_i = [w]x Ibar + ([w]x Ibar)^T - [n]x - (c v^T + v c^T) + 2 (c . v) 1` (`v_i = [w; v]`,
//! `I_i = (m, c = m com, Ibar)`, `n` the angular momentum about the origin), so the
//! composites are a 3x3 block and a 3-vector. The armature enters `M` only.
//!
//! The forward-dynamics derivatives follow from `tau(q, v, aba(q, v, tau)) = tau`
//! (Carpentier & Mansard 2018, §IV): at `a = aba(q, v, tau)`, `da/dq = -M^-1 dtau/dq`,
//! `da/dv = -M^-1 dtau/dv`, `da/dtau = M^-1`, with `M` from the pass above and `M^-1`
//! applied through its sparse `L^T D L` factor ([`super::ltdl`]).

use super::aba::aba_kernel;
pub use super::data::DerivativesData;
use super::ltdl;
use super::model::Model;
use super::num::Num;
use super::rnea::{check_fext, unpack_fext};
use super::spatial::{
    add3, cross3, cross_cols, dot3, em, m3, mat_add, mat_sub, mat_tr, mat_tr_vec, mat_vec, neg3,
    outer3, scale3, skew, Force, Motion,
};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// `dtau/dq`, `dtau/dv` (row-major `nv x nv`, the tangent space for `q`) and the mass
/// matrix `M` at `(q, v, a)`. Allocates nothing on a prepared workspace.
#[allow(clippy::too_many_arguments)]
pub fn rnea_derivatives<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    dtau_dq: &mut [T],
    dtau_dv: &mut [T],
    m: &mut [T],
) -> Result<()> {
    rnea_derivatives_ext(model, ws, q, v, a, None, dtau_dq, dtau_dv, m)
}

/// [`rnea_derivatives`] with external forces `f_ext` on the bodies (one per body, body
/// coordinates, as [`super::rnea::rnea`] takes them; Pinocchio's overload of
/// `computeRNEADerivatives` with `fext`): the forces move with their bodies.
#[allow(clippy::too_many_arguments)]
pub fn rnea_derivatives_ext<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[Force<T>]>,
    dtau_dq: &mut [T],
    dtau_dv: &mut [T],
    m: &mut [T],
) -> Result<()> {
    ws.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    model.check_v("a", a)?;
    if let Some(fe) = f_ext {
        check_fext(model, fe.len())?;
    }
    let nv = model.nv();
    model.check_rows_nv("dtau_dq", nv, dtau_dq)?;
    model.check_rows_nv("dtau_dv", nv, dtau_dv)?;
    model.check_rows_nv("M", nv, m)?;
    rnea_derivatives_kernel(model, ws, q, v, a, f_ext, Zero::All, dtau_dq, dtau_dv, m);
    Ok(())
}

/// [`rnea_derivatives_ext`] with the external forces as a flat row-major `(nb, 6)` slice
/// `[n; f]` per body (body coordinates), or `None`.
#[allow(clippy::too_many_arguments)]
pub fn rnea_derivatives_flat<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[T]>,
    dtau_dq: &mut [T],
    dtau_dv: &mut [T],
    m: &mut [T],
) -> Result<()> {
    with_fext(model, ws, f_ext, |ws, fe| {
        rnea_derivatives_ext(model, ws, q, v, a, fe, dtau_dq, dtau_dv, m)
    })
}

/// Run `f(ws, f_ext)` with a flat `(nb, 6)` `f_ext` unpacked into the workspace.
fn with_fext<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    f_ext: Option<&[T]>,
    f: impl FnOnce(&mut DerivativesData<T>, Option<&[Force<T>]>) -> Result<()>,
) -> Result<()> {
    let Some(fe) = f_ext else {
        return f(ws, None);
    };
    ws.check(model)?;
    if fe.len() != 6 * model.nb() {
        return Err(Error::shape(
            "f_ext",
            format!("{} values ({} bodies x 6)", 6 * model.nb(), model.nb()),
            format!("{} values", fe.len()),
        ));
    }
    let mut buf = std::mem::take(&mut ws.fext);
    unpack_fext(fe, &mut buf);
    let res = f(ws, Some(&buf));
    ws.fext = buf;
    res
}

/// Which blocks of its result [`rnea_derivatives_kernel`] makes zero before it writes the
/// tree's entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Zero {
    /// None (a buffer zero off the tree already, e.g. one only this kernel writes).
    None,
    /// `dtau/dq` and `dtau/dv`, not `M` (whose tree entries are all that is read after).
    Derivatives,
    /// All three.
    All,
}

/// `2 B x` for the factor `2 B = [p 0; -[b]x 0]` (see the module docs): a pure moment.
#[inline(always)]
fn b2_mul<T: Num>(p: &Matrix3<T>, b: &Vector3<T>, x: &Motion<T>) -> Force<T> {
    Force::new(mat_vec(p, &x.w), cross3(&x.w, b))
}

/// `2 B^T x` for the factor `2 B = [p 0; -[b]x 0]`: `[p^T x_w + b x x_v; 0]` (only its
/// moment is returned).
#[inline(always)]
fn b2t_mul<T: Num>(p: &Matrix3<T>, b: &Vector3<T>, x: &Motion<T>) -> Vector3<T> {
    add3(&mat_tr_vec(p, &x.w), &cross3(b, &x.v))
}

/// [`rnea_derivatives_ext`] without the checks (see the module docs for the passes),
/// always inlined in release builds: the lane batches ([`super::batch`]) compile it into their
/// SIMD-dispatch clones. The passes write the entries `(r, c)` and `(c, r)` of the three
/// blocks for every velocity `c` and every `r` of its own joint or of an ancestor joint
/// (the tree's sparsity), and only those: the other entries of the blocks that `zero`
/// does not name are left as they are (zero in a buffer that only this kernel writes).
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rnea_derivatives_kernel<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[Force<T>]>,
    zero: Zero,
    dq: &mut [T],
    dv: &mut [T],
    m: &mut [T],
) {
    let (nb, nv) = (model.nb(), model.nv());
    let two = T::c(2.0);
    let a0 = Motion::new(Vector3::zeros(), neg3(&model.gravity));
    // 1. Forward pass: world-frame kinematics, body forces, per-column terms, 2 B_i.
    for i in 0..nb {
        let x = model.joint_placement(i, q);
        let (o, vp, ap) = match model.parent[i] {
            Some(p) => (ws.o_m_i[p].mul(&x), ws.v[p], ws.a[p]),
            None => (x, Motion::zero(), a0),
        };
        let vj = o.act_motion(&model.joint_motion(i, v));
        let vi = vp + vj;
        let ai = ap + o.act_motion(&model.joint_motion(i, a)) + vi.cross_motion(&vj);
        let vsum = vi + vp;
        let iv = model.idx_v[i];
        for k in iv..iv + model.nv_joint(i) {
            let s = o.act_motion(model.motion_subspace(k));
            let w = s.cross_motion(&vp);
            ws.psi_d[k] = vsum.cross_motion(&s);
            ws.psi_dd[k] = s.cross_motion(&ap) - w.cross_motion(&vp);
            ws.s_x_vp[k] = w;
            ws.s[k] = s;
        }
        let iw = model.inertia[i].transformed(&o);
        let h = iw.mul_motion(&vi);
        let mut f = iw.mul_motion(&ai) + vi.cross_force(&h);
        if let Some(fe) = f_ext {
            f -= o.act_force(&fe[i]);
        }
        // 2 B_i = [P 0; -[b]x 0], b = 2 (linear momentum)
        // (the products of `spatial`, not nalgebra's operators: see `crate::simd_dispatch`)
        let (w, c) = (&vi.w, &iw.h);
        let wi = cross_cols(w, &iw.ibar);
        let cv = outer3(c, &vi.v);
        let p = mat_sub(&mat_sub(&mat_add(&wi, &mat_tr(&wi)), &skew(&h.n)), &cv);
        let mut p = em(&mat_sub(&p, &mat_tr(&cv)));
        let d = dot3(c, &vi.v) * two;
        for (k, col) in p.iter_mut().enumerate() {
            col[k] += d;
        }
        ws.bp[i] = m3(p);
        ws.bq[i] = scale3(&h.f, two);
        ws.ic[i] = iw;
        ws.f[i] = f;
        ws.o_m_i[i] = o;
        ws.v[i] = vi;
        ws.a[i] = ai;
    }
    let blocks: [&mut [T]; 3] = [&mut *dq, &mut *dv, &mut *m];
    let zeroed = match zero {
        Zero::None => 0,
        Zero::Derivatives => 2,
        Zero::All => 3,
    };
    for x in blocks.into_iter().take(zeroed) {
        for e in x.iter_mut() {
            *e = T::zero();
        }
    }
    // 2-3. Backward pass: the composites of body i are complete when i is reached.
    for i in (0..nb).rev() {
        let (ic, bp, bq, fi) = (ws.ic[i], ws.bp[i], ws.bq[i], ws.f[i]);
        let iv = model.idx_v[i];
        let ni = model.nv_joint(i);
        for c in iv..iv + ni {
            let s = ws.s[c];
            // column c against the rows of its own joint and of the ancestors
            // (minus the common term of dF/dq_c, then with S_c x* F_i)
            let c1 = ic.mul_motion(&ws.psi_dd[c]) + b2_mul(&bp, &bq, &ws.s_x_vp[c]);
            let cd = b2_mul(&bp, &bq, &s) + ic.mul_motion(&ws.psi_d[c]);
            let c2 = s.cross_force(&fi) - c1;
            // row c against the columns of the ancestors
            let is = ic.mul_motion(&s);
            let u = b2t_mul(&bp, &bq, &s);
            for r in iv..iv + ni {
                let sr = &ws.s[r];
                dq[r * nv + c] = -sr.dot(&c1);
                dv[r * nv + c] = sr.dot(&cd);
                m[r * nv + c] = sr.dot(&is);
            }
            let mut j = i;
            while let Some(p) = model.parent[j] {
                j = p;
                let jv = model.idx_v[j];
                for r in jv..jv + model.nv_joint(j) {
                    let sr = &ws.s[r];
                    dq[r * nv + c] = sr.dot(&c2);
                    dv[r * nv + c] = sr.dot(&cd);
                    let mrc = sr.dot(&is);
                    m[r * nv + c] = mrc;
                    m[c * nv + r] = mrc;
                    dq[c * nv + r] = -(ws.psi_dd[r].dot(&is) + dot3(&ws.s_x_vp[r].w, &u));
                    dv[c * nv + r] = dot3(&sr.w, &u) + ws.psi_d[r].dot(&is);
                }
            }
        }
        if let Some(p) = model.parent[i] {
            ws.ic[p] = ws.ic[p].add(&ic);
            ws.bp[p] = mat_add(&ws.bp[p], &bp);
            ws.bq[p] = add3(&ws.bq[p], &bq);
            ws.f[p] += fi;
        }
    }
    // The rotors' inertia (armature) on the diagonal of M.
    for k in 0..nv {
        m[k * nv + k] += model.armature[k];
    }
}

/// `da/dq`, `da/dv` (row-major `nv x nv`, the tangent space for `q`) and `M^-1` at
/// `(q, v, tau)`. Errors as forward dynamics does (naming a singular joint). Allocates
/// nothing on a prepared workspace.
#[allow(clippy::too_many_arguments)]
pub fn aba_derivatives<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    da_dq: &mut [T],
    da_dv: &mut [T],
    minv: &mut [T],
) -> Result<()> {
    aba_derivatives_ext(model, ws, q, v, tau, None, da_dq, da_dv, minv)
}

/// [`aba_derivatives`] with external forces `f_ext` on the bodies (one per body, body
/// coordinates; Pinocchio's overload of `computeABADerivatives` with `fext`).
#[allow(clippy::too_many_arguments)]
pub fn aba_derivatives_ext<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    da_dq: &mut [T],
    da_dv: &mut [T],
    minv: &mut [T],
) -> Result<()> {
    ws.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    model.check_v("tau", tau)?;
    if let Some(fe) = f_ext {
        check_fext(model, fe.len())?;
    }
    let nv = model.nv();
    model.check_rows_nv("da_dq", nv, da_dq)?;
    model.check_rows_nv("da_dv", nv, da_dv)?;
    model.check_rows_nv("Minv", nv, minv)?;
    aba_derivatives_kernel(model, ws, q, v, tau, f_ext, da_dq, da_dv, minv)
}

/// [`aba_derivatives_ext`] without the checks of the arguments' shapes, always inlined in
/// release builds (see [`rnea_derivatives_kernel`]).
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn aba_derivatives_kernel<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    da_dq: &mut [T],
    da_dv: &mut [T],
    minv: &mut [T],
) -> Result<()> {
    let nv = model.nv();
    let (mut qdd, mut fac) = (std::mem::take(&mut ws.qdd), std::mem::take(&mut ws.fac));
    let r = aba_kernel(model, &mut ws.data, q, v, tau, f_ext, &mut qdd);
    if r.is_ok() {
        // dtau/dq, dtau/dv at a = aba(q, v, tau) (zero off the tree, as the solves
        // need), M into the factor's buffer (its tree entries, all the factor reads)
        rnea_derivatives_kernel(
            model,
            ws,
            q,
            v,
            &qdd,
            f_ext,
            Zero::Derivatives,
            da_dq,
            da_dv,
            &mut fac,
        );
    }
    ws.qdd = qdd;
    // No closures here (see `crate::simd_dispatch`): matches and plain loops.
    let r = match r {
        Ok(()) => match ltdl::factor(&ws.dof_parent, &mut fac, nv) {
            Ok(()) => Ok(()),
            Err(k) => Err(singular_pivot(model, k)),
        },
        Err(e) => Err(e),
    };
    if r.is_ok() {
        let (parent, last) = (&ws.dof_parent, &ws.dof_last);
        for x in [&mut *da_dq, &mut *da_dv] {
            ltdl::solve_neg_branches(parent, last, &fac, nv, x);
        }
        ltdl::inverse(parent, last, &fac, nv, minv);
    }
    ws.fac = fac;
    r
}

/// The error of a mass matrix whose `L^T D L` pivot of velocity `k` is not positive.
#[cold]
#[inline(never)]
fn singular_pivot<T: Num>(model: &Model<T>, k: usize) -> Error {
    let i = model.dof_joint[k];
    Error::Singular(format!(
        "joint {:?}: the mass matrix is not positive definite (pivot of velocity {k})",
        model.joint_names()[i]
    ))
}

/// [`aba_derivatives_ext`] with the external forces as a flat row-major `(nb, 6)` slice
/// `[n; f]` per body (body coordinates), or `None`.
#[allow(clippy::too_many_arguments)]
pub fn aba_derivatives_flat<T: Num>(
    model: &Model<T>,
    ws: &mut DerivativesData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[T]>,
    da_dq: &mut [T],
    da_dv: &mut [T],
    minv: &mut [T],
) -> Result<()> {
    with_fext(model, ws, f_ext, |ws, fe| {
        aba_derivatives_ext(model, ws, q, v, tau, fe, da_dq, da_dv, minv)
    })
}
