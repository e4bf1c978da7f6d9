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
//! The lanes run the same code as one configuration (the spatial algebra's own
//! always-inlined small products, [`super::spatial`]), so a lane does the operations of
//! the single-configuration `f64` path in the same order, and
//! [`Num::joint_sin_cos`] is [`crate::fastmath::sin_cos`] for one configuration and its
//! vector form [`crate::lanes::sin_cos`] (the same bits) on lanes: a lane equals its
//! single row bit for bit.

use crate::lanes::{sin_cos, F64x8};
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
        Real::sincos(self)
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

impl<const F: bool> Zero for F64x8<F> {
    #[inline(always)]
    fn zero() -> Self {
        F64x8::splat(0.0)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        let mut all = true;
        for v in self.0 {
            all &= v == 0.0;
        }
        all
    }
}

impl<const F: bool> One for F64x8<F> {
    #[inline(always)]
    fn one() -> Self {
        F64x8::splat(1.0)
    }
}

impl<const F: bool> Num for F64x8<F> {
    #[inline(always)]
    fn joint_sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
    #[inline(always)]
    fn positive(self) -> bool {
        // Plain loops (no closures: see `crate::simd_dispatch`); NaN is not positive.
        let mut all = true;
        for v in self.0 {
            all &= v > 0.0;
        }
        all
    }
    #[inline(always)]
    fn finite(self) -> bool {
        let mut all = true;
        for v in self.0 {
            all &= v.is_finite();
        }
        all
    }
}

/// A forward-mode dual number with [`crate::lanes::LANES`] derivative directions held in one [`F64x8`]:
/// `re + eps . e`. The multibody derivatives run the generic algorithms on it (8 columns
/// of a Jacobian per pass); the derivative part of every operation is one lane
/// operation. The value part is computed as the `f64` path computes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualLanes {
    /// The value.
    pub re: f64,
    /// The 8 directional derivatives.
    pub eps: F64x8,
}

impl DualLanes {
    /// The value `re` with derivative `1` in direction `k` (`None`: a constant).
    #[inline]
    pub fn seeded(re: f64, k: Option<usize>) -> Self {
        let mut eps = F64x8::splat(0.0);
        if let Some(k) = k {
            eps.0[k] = 1.0;
        }
        Self { re, eps }
    }
    #[inline(always)]
    fn chain(self, re: f64, d: f64) -> Self {
        Self {
            re,
            eps: self.eps * F64x8::splat(d),
        }
    }
}

mod dual_ops {
    use super::DualLanes;
    use crate::lanes::F64x8;
    use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

    impl Add for DualLanes {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Self {
                re: self.re + o.re,
                eps: self.eps + o.eps,
            }
        }
    }
    impl Sub for DualLanes {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Self {
                re: self.re - o.re,
                eps: self.eps - o.eps,
            }
        }
    }
    impl Mul for DualLanes {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Self {
                re: self.re * o.re,
                eps: self.eps * F64x8::splat(o.re) + o.eps * F64x8::splat(self.re),
            }
        }
    }
    impl Div for DualLanes {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            let re = self.re / o.re;
            Self {
                re,
                eps: (self.eps - o.eps * F64x8::splat(re)) * F64x8::splat(1.0 / o.re),
            }
        }
    }
    impl Neg for DualLanes {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self {
                re: -self.re,
                eps: -self.eps,
            }
        }
    }
    impl AddAssign for DualLanes {
        #[inline(always)]
        fn add_assign(&mut self, o: Self) {
            *self = *self + o;
        }
    }
    impl SubAssign for DualLanes {
        #[inline(always)]
        fn sub_assign(&mut self, o: Self) {
            *self = *self - o;
        }
    }
    impl MulAssign for DualLanes {
        #[inline(always)]
        fn mul_assign(&mut self, o: Self) {
            *self = *self * o;
        }
    }
    impl DivAssign for DualLanes {
        #[inline(always)]
        fn div_assign(&mut self, o: Self) {
            *self = *self / o;
        }
    }
}

impl Zero for DualLanes {
    #[inline(always)]
    fn zero() -> Self {
        Self::seeded(0.0, None)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.re == 0.0 && self.eps.is_zero()
    }
}

impl One for DualLanes {
    #[inline(always)]
    fn one() -> Self {
        Self::seeded(1.0, None)
    }
}

impl Arith for DualLanes {
    #[inline(always)]
    fn c(v: f64) -> Self {
        Self::seeded(v, None)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        self.joint_sin_cos()
    }
    #[inline(always)]
    fn tan(self) -> Self {
        let t = self.re.tan();
        self.chain(t, 1.0 + t * t)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        let d = x.re * x.re + self.re * self.re;
        Self {
            re: self.re.atan2(x.re),
            eps: (self.eps * F64x8::splat(x.re) - x.eps * F64x8::splat(self.re))
                * F64x8::splat(1.0 / d),
        }
    }
    #[inline(always)]
    fn atan(self) -> Self {
        self.chain(self.re.atan(), 1.0 / (1.0 + self.re * self.re))
    }
}

impl Num for DualLanes {
    #[inline(always)]
    fn joint_sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn positive(self) -> bool {
        self.re > 0.0
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.re.is_finite()
    }
}
