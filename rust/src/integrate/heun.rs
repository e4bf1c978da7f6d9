//! Heun's method (explicit trapezoid rule), second order:
//! `k1 = f(x)`, `k2 = f(x + k1 dt)`, `x_t = x + (k1 + k2) dt / 2`.

use super::Rhs;
use crate::scalar::Arith;

/// One Heun step of `xdot = f(x)`.
#[inline(always)]
pub fn step<T: Arith, F: Rhs<T>>(mut f: F, x: &[T], dt: T, out: &mut [T], scratch: &mut [T]) {
    let n = x.len();
    let (k1, rest) = scratch.split_at_mut(n);
    let (k2, rest) = rest.split_at_mut(n);
    let xt = &mut rest[..n];
    f.eval(x, k1);
    for i in 0..n {
        xt[i] = x[i] + k1[i] * dt;
    }
    f.eval(xt, k2);
    let half = T::c(0.5) * dt;
    for i in 0..n {
        out[i] = x[i] + (k1[i] + k2[i]) * half;
    }
}
