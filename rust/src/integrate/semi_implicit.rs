//! Semi-implicit (symplectic) Euler.
//!
//! The states listed by [`crate::Model::velocity_states`] are advanced first,
//! `v_t = v_{t-1} + f_v(x_{t-1}) dt`; the others are then advanced from the right-hand
//! side evaluated with the updated velocities, `q_t = q_{t-1} + f_q(q_{t-1}, v_t) dt`.
//! For a model without velocity states this is explicit Euler.

use super::Rhs;
use crate::scalar::Arith;

/// One semi-implicit Euler step of `xdot = f(x)` with velocity states `vel`.
#[inline(always)]
pub fn step<T: Arith, F: Rhs<T>>(
    mut f: F,
    vel: &[usize],
    x: &[T],
    dt: T,
    out: &mut [T],
    scratch: &mut [T],
) {
    let n = x.len();
    let (k, rest) = scratch.split_at_mut(n);
    let x1 = &mut rest[..n];
    f.eval(x, k);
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
    f.eval_positions(x1, k);
    for i in 0..n {
        out[i] = if vel.contains(&i) {
            x1[i]
        } else {
            x[i] + k[i] * dt
        };
    }
}
