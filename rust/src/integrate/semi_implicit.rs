//! Semi-implicit (symplectic) Euler.
//!
//! The states listed by [`Model::velocity_states`] are advanced first,
//! `v_t = v_{t-1} + f_v(x_{t-1}) dt`; the others are then advanced from the right-hand
//! side evaluated with the updated velocities, `q_t = q_{t-1} + f_q(q_{t-1}, v_t) dt`.
//! For a model without velocity states this is explicit Euler.

use crate::model::Model;
use crate::scalar::Real;

/// One semi-implicit Euler step.
#[inline]
pub fn step<M: Model + ?Sized, T: Real>(
    model: &M,
    x: &[T],
    u: &[T],
    e: &[T],
    dt: T,
    out: &mut [T],
    scratch: &mut [T],
) {
    let n = x.len();
    let (k, rest) = scratch.split_at_mut(n);
    let x1 = &mut rest[..n];
    model.rhs(x, u, e, k);
    let vel = model.velocity_states();
    if vel.is_empty() {
        for i in 0..n {
            out[i] = x[i] + k[i] * dt;
        }
        return;
    }
    x1.copy_from_slice(x);
    for &i in vel {
        x1[i] = x[i] + k[i] * dt;
    }
    model.rhs(x1, u, e, k);
    for i in 0..n {
        out[i] = if vel.contains(&i) {
            x1[i]
        } else {
            x[i] + k[i] * dt
        };
    }
}
