//! The one scalar the multibody algorithms are written over.
//!
//! [`Num`] is [`Arith`] (the model equations' arithmetic) plus what nalgebra's small
//! fixed-size matrices need (`Scalar`, `Zero`, `One`, closed operations), and two
//! predicates that tell a failing value apart without branching on it lane by lane:
//! [`Num::positive`] and [`Num::finite`] hold when they hold for every lane (for a dual
//! number, for its value). It is implemented by every [`Real`] (`f64`, the dual numbers of
//! [`crate::scalar`], which carry exact derivatives through the same code) and by the 8-lane
//! [`F64x8`] of [`crate::lanes`], which runs 8 configurations per vector. Every algorithm
//! of this module is written once over `Num`.
//!
//! The lanes run nalgebra's own code for the small products, so a lane does the
//! operations of the single-configuration `f64` path in the same order; the only
//! difference is [`Num::joint_sin_cos`], nalgebra's (libm) `sin_cos` for one
//! configuration and the vector [`crate::lanes::sin_cos`] (within 4e-16 of libm) on
//! lanes, so a lane agrees with its single row to rounding.

use crate::lanes::{sin_cos, F64x8, LANES};
use crate::scalar::{Arith, Real};
use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign};
use num_traits::{One, Zero};

/// A scalar of the multibody algorithms: `f64`, dual numbers or 8 lanes; see the module
/// docs.
pub trait Num:
    Arith
    + nalgebra::Scalar
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Send
    + Sync
{
    /// `(sin x, cos x)` of a joint angle.
    fn joint_sin_cos(self) -> (Self, Self);
    /// Whether the value is `> 0` (every lane; NaN is not).
    fn positive(self) -> bool;
    /// Whether the value is finite (every lane).
    fn finite(self) -> bool;
}

impl<T: Real + Send + Sync> Num for T {
    #[inline(always)]
    fn joint_sin_cos(self) -> (Self, Self) {
        self.sin_cos()
    }
    #[inline(always)]
    fn positive(self) -> bool {
        self.re() > 0.0
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.re().is_finite()
    }
}

impl Zero for F64x8 {
    #[inline(always)]
    fn zero() -> Self {
        F64x8::splat(0.0)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl One for F64x8 {
    #[inline(always)]
    fn one() -> Self {
        F64x8::splat(1.0)
    }
}

impl Num for F64x8 {
    #[inline(always)]
    fn joint_sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
    #[inline(always)]
    fn positive(self) -> bool {
        (0..LANES).all(|l| self.0[l] > 0.0)
    }
    #[inline(always)]
    fn finite(self) -> bool {
        (0..LANES).all(|l| self.0[l].is_finite())
    }
}
