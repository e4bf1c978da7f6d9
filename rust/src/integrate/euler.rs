//! Explicit Euler: `x_t = x_{t-1} + f(x_{t-1}, u_t, e_t) dt`, the finite-difference
//! discretization of note 000 ("Linear AUV": derivatives replaced by finite differences,
//! right-hand side held at the previous values).

use crate::model::Model;
use crate::scalar::Real;

/// One explicit Euler step.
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
    let k = &mut scratch[..x.len()];
    model.rhs(x, u, e, k);
    for i in 0..x.len() {
        out[i] = x[i] + k[i] * dt;
    }
}
