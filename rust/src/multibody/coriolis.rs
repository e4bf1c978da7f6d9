//! The Coriolis matrix `C(q, qd)` with `C qd` the velocity-product torques and
//! `Mdot - 2 C` skew-symmetric.
//!
//! Spatial factorization (Echeandia & Wensing 2021, "Numerical methods to compute the
//! Coriolis matrix and Christoffel symbols for rigid-body systems"; it is the one Pinocchio
//! implements): in world coordinates, with body Jacobians `J_i` (columns `S_j` of the
//! joints supporting body `i`) and `Jdot_i` (columns `v_j x S_j`),
//! `C = sum_i J_i^T (B_i J_i + I_i Jdot_i)`, where
//! `B_i = 1/2 ((v_i x*) I_i + (I_i v_i) x̄* - I_i (v_i x))`. Since
//! `B_i + B_i^T = d/dt I_i`, `Mdot - 2C = sum_i (Jdot_i^T I_i J_i - J_i^T I_i Jdot_i)
//! + J_i^T (B_i^T - B_i) J_i` is skew-symmetric, and `B_i v_i = v_i x* I_i v_i` gives
//! `C qd = rnea(q, qd, 0) - g(q)`.
//!
//! Computed with composite world-frame `I` and `B` accumulated from the leaves, then
//! `C_kj = S_k^T (B^c_j S_j + I^c_j Sdot_j)` and `C_jk = S_j^T (B^c_j S_k + I^c_j Sdot_k)`
//! for each joint `j` and each ancestor `k` of `j`: `O(n d)` for depth `d`. Not a hot path
//! (dense 6x6 arithmetic), but it allocates nothing.

use super::data::Data;
use super::kinematics::body_poses;
use super::model::Model;
use super::num::Num;
use super::spatial::{Force, Motion};
use crate::error::Result;

/// The Coriolis matrix into `c`, row-major `nv x nv`.
pub fn coriolis_matrix<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    c: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    let (nb, nv) = (model.nb(), model.nv());
    model.check_rows_nv("C", nv, c)?;
    body_poses(model, data, q);
    let half = T::c(0.5);
    // Forward pass: body velocities, world-frame S, Sdot (per velocity), I, B (per body).
    for i in 0..nb {
        let x = &data.li_m_i[i];
        let vj = model.joint_motion(i, v);
        let vi = match model.parent[i] {
            Some(p) => x.act_inv_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.v[i] = vi;
        let o = &data.o_m_i[i];
        let vw: Motion<T> = o.act_motion(&vi);
        let iv = model.idx_v[i];
        for k in iv..iv + model.nv_joint(i) {
            let sw = o.act_motion(model.motion_subspace(k));
            data.s_w[k] = sw.to_vector();
            data.sd_w[k] = vw.cross_motion(&sw).to_vector();
        }
        let iw = model.inertia[i].transformed(o);
        let im = iw.to_matrix();
        let hv: Force<T> = iw.mul_motion(&vw);
        let crm = vw.cross_matrix();
        let crf = -crm.transpose();
        data.bc_w[i] = (crf * im + hv.cross_bar_matrix() - im * crm) * half;
        data.ic_w[i] = im;
    }
    // Backward pass: composite I and B.
    for i in (0..nb).rev() {
        if let Some(p) = model.parent[i] {
            let (ic, bc) = (data.ic_w[i], data.bc_w[i]);
            data.ic_w[p] += ic;
            data.bc_w[p] += bc;
        }
    }
    c.iter_mut().for_each(|x| *x = T::zero());
    for j in 0..nb {
        let (ic, bc) = (&data.ic_w[j], &data.bc_w[j]);
        let jv = model.idx_v[j];
        let nj = model.nv_joint(j);
        for a in jv..jv + nj {
            let sa = &data.s_w[a];
            let col = bc * sa + ic * data.sd_w[a];
            for b in jv..jv + nj {
                c[b * nv + a] = data.s_w[b].dot(&col);
            }
            let mut k = j;
            while let Some(p) = model.parent[k] {
                k = p;
                let kv = model.idx_v[k];
                for b in kv..kv + model.nv_joint(k) {
                    let sb = &data.s_w[b];
                    c[b * nv + a] = sb.dot(&col);
                    c[a * nv + b] = sa.dot(&(bc * sb + ic * data.sd_w[b]));
                }
            }
        }
    }
    Ok(())
}
