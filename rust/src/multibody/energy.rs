//! Kinetic and potential energy.
//!
//! `T = 1/2 qd^T M(q) qd = 1/2 sum_i v_i . I_i v_i` (Featherstone 2008, eq. 2.x) and
//! `V = - sum_i m_i g . c_i` with `c_i` the world position of body `i`'s centre of mass
//! (Pinocchio's convention: `V = 0` at the world origin height). With these,
//! `d/dt (T + V) = qd . tau` for the motion produced by `tau` (a test).

use super::data::Data;
use super::kinematics::{body_poses, mass_moment};
use super::model::Model;
use super::num::Num;
use crate::error::Result;

/// Kinetic energy `T(q, v)` (J).
pub fn kinetic_energy<T: Num>(model: &Model<T>, data: &mut Data<T>, q: &[T], v: &[T]) -> Result<T> {
    data.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    let mut e = T::zero();
    for i in 0..model.nb() {
        let x = model.joint_placement(i, q);
        data.li_m_i[i] = x;
        let vj = model.joint_motion(i, v);
        let vi = match model.parent[i] {
            Some(p) => x.act_inv_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.v[i] = vi;
        e += vi.dot(&model.inertia[i].mul_motion(&vi));
    }
    Ok(e * T::c(0.5))
}

/// Potential energy `V(q) = - sum_i m_i g . c_i` (J).
pub fn potential_energy<T: Num>(model: &Model<T>, data: &mut Data<T>, q: &[T]) -> Result<T> {
    data.check(model)?;
    model.check_config("q", q)?;
    body_poses(model, data, q);
    Ok(-model.gravity.dot(&mass_moment(model, data)))
}
