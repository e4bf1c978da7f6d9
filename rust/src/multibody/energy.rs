//! Kinetic and potential energy.
//!
//! `T = 1/2 qd^T M(q) qd = 1/2 sum_i v_i . I_i v_i` (Featherstone 2008, eq. 2.x) and
//! `V = - sum_i m_i g . c_i` with `c_i` the world position of body `i`'s centre of mass
//! (Pinocchio's convention: `V = 0` at the world origin height). With these,
//! `d/dt (T + V) = qd . tau` for the motion produced by `tau` (a test).

use super::data::Data;
use super::kinematics::body_poses;
use super::model::Model;
use crate::error::Result;
use crate::scalar::Real;

/// Kinetic energy `T(q, qd)` (J).
pub fn kinetic_energy<T: Real>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    qd: &[T],
) -> Result<T> {
    data.check(model)?;
    model.check_len("q", q)?;
    model.check_len("qd", qd)?;
    let mut e = T::zero();
    for i in 0..model.nb() {
        let x = model.joint_placement(i, q[i]);
        data.li_m_i[i] = x;
        let vj = model.motion_subspace(i).scale(qd[i]);
        let v = match model.parent[i] {
            Some(p) => x.act_inv_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.v[i] = v;
        e += v.dot(&model.inertia[i].mul_motion(&v));
    }
    Ok(e * T::c(0.5))
}

/// Potential energy `V(q) = - sum_i m_i g . c_i` (J).
pub fn potential_energy<T: Real>(model: &Model<T>, data: &mut Data<T>, q: &[T]) -> Result<T> {
    data.check(model)?;
    model.check_len("q", q)?;
    body_poses(model, data, q);
    let mut mc = nalgebra::Vector3::zeros();
    for i in 0..model.nb() {
        let x = &data.o_m_i[i];
        let inertia = &model.inertia[i];
        mc += x.rot * inertia.h + x.pos * inertia.mass;
    }
    Ok(-model.gravity.dot(&mc))
}
