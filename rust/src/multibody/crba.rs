//! The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm (CRBA).
//!
//! Featherstone, Rigid Body Dynamics Algorithms (2008), Table 6.2: a forward pass for the
//! joint placements, then a backward pass accumulating the composite inertias
//! `I^c_λ += X_i^T I^c_i X_i` and filling column `i` from `F = I^c_i S_i`, carried up the
//! chain of ancestors `j` of `i` by `F = X_j^T F`, `M_ij = M_ji = S_j^T F`.
//! `M` is the matrix of note 002's `tau = M(q) qdd + C(q, qd) qd + g(q)`.

use super::data::Data;
use super::model::Model;
use crate::error::Result;
use crate::scalar::Real;

/// The mass matrix `M(q)` (kg m^2, kg m or kg) into `m`, row-major `nv x nv`, both
/// triangles filled. Allocates nothing.
pub fn crba<T: Real>(model: &Model<T>, data: &mut Data<T>, q: &[T], m: &mut [T]) -> Result<()> {
    data.check(model)?;
    model.check_len("q", q)?;
    let nb = model.nb();
    if m.len() != nb * nb {
        return Err(crate::error::Error::shape(
            "M",
            format!("length {}", nb * nb),
            format!("length {}", m.len()),
        ));
    }
    crba_unchecked(model, data, q, m);
    Ok(())
}

#[inline]
pub(crate) fn crba_unchecked<T: Real>(model: &Model<T>, data: &mut Data<T>, q: &[T], m: &mut [T]) {
    let nb = model.nb();
    // Forward pass: joint placements; composite inertias start as the body inertias.
    for i in 0..nb {
        data.li_m_i[i] = model.joint_placement(i, q[i]);
        data.ycrb[i] = model.inertia[i];
    }
    m.iter_mut().for_each(|x| *x = T::zero());
    // Backward pass (Table 6.2, lines 5-16).
    for i in (0..nb).rev() {
        let mut f = data.ycrb[i].mul_motion(model.motion_subspace(i));
        m[i * nb + i] = model.project(i, &f);
        let mut j = i;
        while let Some(p) = model.parent[j] {
            f = data.li_m_i[j].act_force(&f);
            j = p;
            let mij = model.project(j, &f);
            m[i * nb + j] = mij;
            m[j * nb + i] = mij;
        }
        if let Some(p) = model.parent[i] {
            let y = data.ycrb[i].transformed(&data.li_m_i[i]);
            data.ycrb[p] = data.ycrb[p].add(&y);
        }
    }
}
