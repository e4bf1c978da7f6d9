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

/// The arithmetic that model equations use: field operations, constants and a few
/// elementary functions. Implemented by every [`Real`] (`f64`, dual numbers) and by the
/// 8-lane [`crate::lanes::F64x8`], so that equations written once over `Arith` run on one
/// particle, on its derivatives, or on 8 particles at once.
pub trait Arith:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::AddAssign
    + std::ops::SubAssign
    + std::ops::MulAssign
{
    /// A constant.
    fn c(v: f64) -> Self;
    /// `(sin x, cos x)`.
    fn sincos(self) -> (Self, Self);
    /// `tan x`.
    fn tan(self) -> Self;
    /// `sqrt x`.
    fn sqrt(self) -> Self;
    /// `exp x`.
    fn exp(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    /// `atan x` (libm for `f64`; the vectorized [`crate::lanes::atan`] for `F64x8`, within
    /// about one ulp of libm).
    fn atan(self) -> Self;
    /// `sin x`.
    #[inline(always)]
    fn sin(self) -> Self {
        self.sincos().0
    }
    /// `cos x`.
    #[inline(always)]
    fn cos(self) -> Self {
        self.sincos().1
    }
}

impl<T: Real> Arith for T {
    #[inline(always)]
    fn c(v: f64) -> Self {
        <T as Real>::c(v)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        <T as Real>::sincos(self)
    }
    #[inline(always)]
    fn tan(self) -> Self {
        nalgebra::ComplexField::tan(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        nalgebra::ComplexField::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        nalgebra::ComplexField::exp(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        nalgebra::RealField::atan2(self, x)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        nalgebra::ComplexField::atan(self)
    }
}
