//! The scalar that model equations are written over.
//!
//! Every model writes its equations once, generic over [`Real`]: a nalgebra
//! [`RealField`] that is `Copy`. Two kinds of scalar are used:
//! - `f64`, for simulation;
//! - forward-mode dual numbers ([`Dual8`], from `num-dual`), which carry 8 directional
//!   derivatives alongside the value, so that the exact Jacobians of a step come from
//!   the same code that computes the step (see [`crate::jacobian`]).

use nalgebra::RealField;
use num_dual::DualSVec64;

/// A dual number with 8 derivative directions: one forward pass yields 8 columns of a
/// Jacobian (the "chunk" of chunked forward-mode differentiation).
pub type Dual8 = DualSVec64<CHUNK>;

/// Number of derivative directions carried by [`Dual8`].
pub const CHUNK: usize = 8;

/// A real scalar for model equations: `f64` or a dual number.
pub trait Real: RealField + Copy {
    /// A constant (no derivative part).
    fn c(v: f64) -> Self;
    /// The value part (for `f64`, itself).
    fn re(&self) -> f64;
    /// `(sin x, cos x)`; for `f64` the fast version of [`crate::fastmath`].
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        self.sin_cos()
    }
}

impl Real for f64 {
    #[inline(always)]
    fn c(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        crate::fastmath::sin_cos(self)
    }
}

impl<const N: usize> Real for DualSVec64<N> {
    #[inline(always)]
    fn c(v: f64) -> Self {
        DualSVec64::from_re(v)
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        self.re
    }
}
