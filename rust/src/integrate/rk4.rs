//! The classic fourth-order Runge–Kutta method:
//! `x_t = x + dt/6 (k1 + 2 k2 + 2 k3 + k4)`.

use super::Rhs;
use crate::scalar::Arith;

/// One RK4 step of `xdot = f(x)`.
#[inline(always)]
pub fn step<T: Arith, F: Rhs<T>>(mut f: F, x: &[T], dt: T, out: &mut [T], scratch: &mut [T]) {
    let n = x.len();
    let (k1, rest) = scratch.split_at_mut(n);
    let (k2, rest) = rest.split_at_mut(n);
    let (k3, rest) = rest.split_at_mut(n);
    let (k4, rest) = rest.split_at_mut(n);
    let xt = &mut rest[..n];
    let half = T::c(0.5) * dt;
    f.eval(x, k1);
    for i in 0..n {
        xt[i] = x[i] + k1[i] * half;
    }
    f.eval(xt, k2);
    for i in 0..n {
        xt[i] = x[i] + k2[i] * half;
    }
    f.eval(xt, k3);
    for i in 0..n {
        xt[i] = x[i] + k3[i] * dt;
    }
    f.eval(xt, k4);
    let sixth = dt / T::c(6.0);
    for i in 0..n {
        out[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * T::c(2.0) + k4[i]) * sixth;
    }
}
