//! Eight particles at once: a plain `[f64; 8]` lane type whose element-wise loops the
//! compiler turns into SIMD instructions, and the vectorized functions the models and
//! the noise need (`sin_cos`, `ln`, `sqrt`, `atan`, `atan2`), plus eight xoshiro256++
//! streams side by side and Box–Muller normals on them.
//!
//! Model equations are written once, generic over [`Arith`]; the rollout kernel
//! evaluates them on [`F64x8`] for models that declare [`crate::Model::SIMD`], so the
//! arithmetic and the transcendental functions of 8 particles run in one set of vector
//! instructions. For the models' arithmetic and `sin_cos` the results are bitwise those of
//! the scalar `f64` code (same operations in the same order, no fused multiply-adds), as
//! the tests check. `atan` / `atan2` on lanes are this module's own (within 1 ulp of
//! libm, which the scalar `f64` path calls), so code that uses them (the nonholonomic
//! chained maps) agrees with its single rows to 4e-16 relative, not bitwise.
//!
//! The crate is compiled for the target's baseline; the kernels built on these lanes run
//! through [`crate::simd_dispatch::run_lanes`], which compiles them a second and third
//! time for AVX2+FMA and AVX-512 and picks the widest the CPU has. Every operation here
//! is `#[inline(always)]` so that it is compiled into those kernels. The lane type carries
//! the fusion mode of the polynomial kernels (`sin_cos`, `ln`, `atan`): [`F64x8`] (the
//! portable level, and the bitwise statements above) multiplies and adds,
//! [`F64x8Fused`] (the AVX2 and AVX-512 clones) fuses them, within 1e-12 relative of
//! the unfused results (measured: a few ulps).

use crate::scalar::Arith;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Lanes per vector.
pub const LANES: usize = 8;

/// Eight `f64` lanes. `FUSED` is the fusion mode of the polynomial kernels evaluated on
/// them ([`mad`]): `false` (the default, [`F64x8`] alone) multiplies and adds, bitwise the
/// single-row `f64` functions; `true` ([`F64x8Fused`], the lane type of the AVX2 and
/// AVX-512 clones of [`crate::simd_dispatch`]) fuses them into one rounding. The mode is
/// part of the type, so each dispatch clone is compiled with its own, and the branch on it
/// folds at compile time.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct F64x8<const FUSED: bool = false>(pub [f64; LANES]);

/// The lane type with fused multiply-adds (see [`F64x8`]).
pub type F64x8Fused = F64x8<true>;

impl<const F: bool> F64x8<F> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        F64x8([v; LANES])
    }
    /// The lanes `f(0), ..., f(7)`: a plain loop, inlined with `f` into the dispatch clone
    /// when `f` is an `#[inline(always)]` closure (`std::array::from_fn` is not: its
    /// internals stay out of line, compiled for the baseline).
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        let mut o = [0.0; LANES];
        for (l, v) in o.iter_mut().enumerate() {
            *v = f(l);
        }
        lane_op_end();
        F64x8(o)
    }
    /// Apply `f` lane by lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut o = self.0;
        for v in o.iter_mut() {
            *v = f(*v);
        }
        lane_op_end();
        F64x8(o)
    }
    /// `a b + c` lane by lane, in this type's fusion mode ([`mad`]).
    #[inline(always)]
    pub fn mad(a: Self, b: Self, c: Self) -> Self {
        let mut o = [0.0; LANES];
        for i in 0..LANES {
            o[i] = mad::<F>(a.0[i], b.0[i], c.0[i]);
        }
        lane_op_end();
        F64x8(o)
    }
}

/// The same lanes in another fusion mode: one layout, so a workspace allocated once
/// serves kernels of either mode.
#[inline(always)]
pub fn retype_mut<const F: bool, const G: bool>(s: &mut [F64x8<F>]) -> &mut [F64x8<G>] {
    // SAFETY: `F64x8<F>` and `F64x8<G>` are the same `repr(C)` struct of `[f64; 8]` (size,
    // alignment and validity do not depend on the const parameter).
    unsafe { std::slice::from_raw_parts_mut(s.as_mut_ptr().cast::<F64x8<G>>(), s.len()) }
}

/// [`retype_mut`] of a shared slice.
#[inline(always)]
pub fn retype<const F: bool, const G: bool>(s: &[F64x8<F>]) -> &[F64x8<G>] {
    // SAFETY: as in `retype_mut`.
    unsafe { std::slice::from_raw_parts(s.as_ptr().cast::<F64x8<G>>(), s.len()) }
}

/// An empty statement the loop vectorizer cannot widen, ending every lane operation.
///
/// A loop over a slice of lanes (`for i in 0..n { y[i] = x[i] + k[i] * h }`) is one
/// loop once the 8-lane loops inside are unrolled; with AVX-512 enabled, LLVM's loop
/// vectorizer then vectorizes it *across* `i`, loading lane `l` of 8 consecutive
/// elements with a gather (8 gathers per operand), where the lanes are already the
/// vector: measured, the quadrotor's RK4 batch in the AVX-512 clone took 1.5 times the
/// AVX2 clone's time. (A `target-cpu` that prefers no gathers avoids it; the portable
/// build's baseline does not.) The loop vectorizer leaves loops with an inline-assembly
/// statement alone; the statement is empty (no instruction) and touches neither memory
/// nor flags, so the lanes' own vector instructions are unchanged.
#[inline(always)]
fn lane_op_end() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: an empty statement: no instruction, no memory, registers or flags touched.
    unsafe {
        std::arch::asm!("", options(nomem, nostack, preserves_flags));
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $atr:ident, $af:ident, $op:tt) => {
        impl<const F: bool> $tr for F64x8<F> {
            type Output = F64x8<F>;
            #[inline(always)]
            fn $f(self, r: F64x8<F>) -> F64x8<F> {
                let mut o = [0.0; LANES];
                for i in 0..LANES {
                    o[i] = self.0[i] $op r.0[i];
                }
                lane_op_end();
                F64x8(o)
            }
        }
        impl<const F: bool> $atr for F64x8<F> {
            #[inline(always)]
            fn $af(&mut self, r: F64x8<F>) {
                for i in 0..LANES {
                    self.0[i] = self.0[i] $op r.0[i];
                }
                lane_op_end();
            }
        }
    };
}
binop!(Add, add, AddAssign, add_assign, +);
binop!(Sub, sub, SubAssign, sub_assign, -);
binop!(Mul, mul, MulAssign, mul_assign, *);
binop!(Div, div, DivAssign, div_assign, /);

impl<const F: bool> Neg for F64x8<F> {
    type Output = F64x8<F>;
    #[inline(always)]
    fn neg(self) -> F64x8<F> {
        let mut o = self.0;
        for v in o.iter_mut() {
            *v = -*v;
        }
        lane_op_end();
        F64x8(o)
    }
}

// The same constants and operation order as `crate::fastmath::sin_cos`, lane by lane.
use crate::fastmath::consts::*;
use crate::fastmath::mad;

/// `(sin x, cos x)` lane by lane, bitwise equal to [`crate::fastmath::sin_cos`] when
/// unfused (`F = false`), within 1e-16 absolute of it when fused (tested).
///
/// Written as straight-line lane loops of float operations and selects, which the
/// compiler vectorizes; lanes outside `|x| < 1e5` are then redone by the scalar function.
#[inline(always)]
pub fn sin_cos<const F: bool>(x: F64x8<F>) -> (F64x8<F>, F64x8<F>) {
    let mut s = [0.0; LANES];
    let mut c = [0.0; LANES];
    for i in 0..LANES {
        let xi = x.0[i];
        let (k, q) = crate::fastmath::quadrant(xi);
        let r = ((xi - k * P1) - k * P2) - k * P3;
        let (si, ci) = crate::fastmath::kernel::<F>(r);
        let odd = q == 1 || q == 3;
        let a = if odd { ci } else { si };
        let b = if odd { si } else { ci };
        s[i] = if q >= 2 { -a } else { a };
        c[i] = if q == 1 || q == 2 { -b } else { b };
    }
    let mut big = false;
    for v in x.0 {
        big |= v.abs() >= 1e5 || v.is_nan();
    }
    if big {
        for i in 0..LANES {
            if x.0[i].abs() >= 1e5 || x.0[i].is_nan() {
                (s[i], c[i]) = crate::fastmath::sin_cos(x.0[i]);
            }
        }
    }
    (F64x8(s), F64x8(c))
}

/// Natural logarithm of positive normal numbers, lane by lane (relative error below 5e-16,
/// tested): `x = 2^k m`, `m` in `[sqrt(1/2), sqrt(2))`, `ln m = 2 atanh((m-1)/(m+1))`.
#[inline(always)]
pub fn ln<const F: bool>(x: F64x8<F>) -> F64x8<F> {
    let mut o = [0.0; LANES];
    for i in 0..LANES {
        let bits = x.0[i].to_bits();
        let mut k = ((bits >> 52) & 0x7ff) as i64 - 1023;
        let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
        let hi = m > std::f64::consts::SQRT_2;
        m = if hi { 0.5 * m } else { m };
        k += hi as i64;
        let t = (m - 1.0) / (m + 1.0);
        let t2 = t * t;
        let mut p = 1.0 / 21.0;
        for c in [19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0] {
            p = mad::<F>(t2, p, 1.0 / c);
        }
        let lnm = mad::<F>(2.0 * t * t2, p, 2.0 * t);
        o[i] = k as f64 * LN2_HI + (lnm + k as f64 * LN2_LO);
    }
    F64x8(o)
}

/// `tan(3 pi / 8)`: above it `atan x = pi/2 - atan(1/x)`.
const T3P8: f64 = 2.414_213_562_373_095;
/// `pi/2 - fl(pi/2)`, the bits of `pi/2` (and, halved, of `pi/4`) beyond the double.
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
/// Numerator and denominator of the rational minimax approximation of
/// `(atan t - t) / t^3` in `t^2` on `|t| <= 0.66` (Cephes `atan.c`, S. L. Moshier).
const AP: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136e2,
    -6.485_021_904_942_025e1,
];
const AQ: [f64; 5] = [
    2.485_846_490_142_306e1,
    1.650_270_098_316_988e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// `atan x` of one lane, in fusion mode `F` ([`mad`]): `|x|` is reduced to `|t| <= 0.66` by
/// `atan x = pi/4 + atan((x-1)/(x+1))` (`0.66 < x <= tan(3pi/8)`) or `atan x = pi/2 - atan(1/x)` (above), with one division
/// either way, then the rational approximation. Branch-free (selects), so lane loops of it
/// vectorize. Within 1 ulp of glibc's correctly rounded `atan` (tested); `atan(±0) = ±0`,
/// `atan(±inf) = ±pi/2`, NaN stays NaN.
#[inline(always)]
pub fn atan_f64<const F: bool>(x: f64) -> f64 {
    let a = x.abs();
    let big = a > T3P8;
    let mid = a > 0.66;
    let num = if big {
        -1.0
    } else if mid {
        a - 1.0
    } else {
        a
    };
    let den = if big {
        a
    } else if mid {
        a + 1.0
    } else {
        1.0
    };
    let (y0, lo) = if big {
        (std::f64::consts::FRAC_PI_2, PIO2_LO)
    } else if mid {
        (std::f64::consts::FRAC_PI_4, 0.5 * PIO2_LO)
    } else {
        (0.0, 0.0)
    };
    let t = num / den;
    let z = t * t;
    let mut p = AP[0];
    for c in &AP[1..] {
        p = mad::<F>(p, z, *c);
    }
    let mut q = z + AQ[0];
    for c in &AQ[1..] {
        q = mad::<F>(q, z, *c);
    }
    let r = mad::<F>(t * z, p / q, t);
    (y0 + (r + lo)).copysign(x)
}

/// `atan2(y, x)` of one lane, branch-free: `t = min(|x|,|y|) / max(|x|,|y|)` in `[0, 1]`,
/// then `atan t` reflected into the right octant with `pi/2` and `pi` carried in two parts.
/// IEEE special cases as `f64::atan2`: signed zeros (`atan2(±0, -0) = ±pi`), infinities
/// (`atan2(±inf, -inf) = ±3pi/4`), NaN in gives NaN out.
#[inline(always)]
pub fn atan2_f64<const F: bool>(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (n, d) = if swap { (ax, ay) } else { (ay, ax) };
    let both_inf = n == f64::INFINITY && d == f64::INFINITY;
    let t = if both_inf {
        1.0
    } else if n == 0.0 {
        0.0
    } else {
        n / d
    };
    let r = atan_f64::<F>(t);
    let r = if swap {
        (std::f64::consts::FRAC_PI_2 - r) + PIO2_LO
    } else {
        r
    };
    let r = if x.is_sign_negative() {
        (std::f64::consts::PI - r) + 2.0 * PIO2_LO
    } else {
        r
    };
    let r = r.copysign(y);
    if x.is_nan() || y.is_nan() {
        x + y
    } else {
        r
    }
}

/// `atan x` lane by lane: bitwise [`atan_f64`] (of the same mode) on every lane.
#[inline(always)]
pub fn atan<const F: bool>(x: F64x8<F>) -> F64x8<F> {
    x.map(atan_f64::<F>)
}

/// `atan2(y, x)` lane by lane ([`atan2_f64`]).
#[inline(always)]
pub fn atan2<const F: bool>(y: F64x8<F>, x: F64x8<F>) -> F64x8<F> {
    let mut o = [0.0; LANES];
    for i in 0..LANES {
        o[i] = atan2_f64::<F>(y.0[i], x.0[i]);
    }
    F64x8(o)
}

/// `ln 2` in two parts: `LN2_HI` has trailing zero bits, so `k * LN2_HI` is exact.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

impl<const F: bool> Arith for F64x8<F> {
    #[inline(always)]
    fn c(v: f64) -> Self {
        F64x8::splat(v)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        sin_cos(self)
    }
    #[inline(always)]
    fn tan(self) -> Self {
        // libm lane by lane: bitwise the scalar `tan` (it is rarely on a hot path).
        self.map(f64::tan)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        self.map(f64::exp)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        atan(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        // libm lane by lane, so that the models using it stay bitwise equal to their scalar
        // code; the vectorized version is [`atan2`].
        let mut o = [0.0; LANES];
        for i in 0..LANES {
            o[i] = self.0[i].atan2(x.0[i]);
        }
        F64x8(o)
    }
}

/// Eight xoshiro256++ generators in structure-of-arrays form, one per lane.
#[derive(Clone, Debug)]
pub struct LaneRng {
    s: [[u64; LANES]; 4],
    spare: Option<[f64; LANES]>,
}

impl LaneRng {
    /// From the 256-bit states of 8 scalar generators (see [`crate::noise::particle_rng`]).
    pub fn from_states(states: [[u64; 4]; LANES]) -> Self {
        let mut s = [[0u64; LANES]; 4];
        for (l, st) in states.iter().enumerate() {
            for w in 0..4 {
                s[w][l] = st[w];
            }
        }
        LaneRng { s, spare: None }
    }

    /// The next 64-bit draw of every lane (xoshiro256++, Blackman and Vigna 2018).
    #[inline(always)]
    pub fn next_u64(&mut self) -> [u64; LANES] {
        let mut out = [0u64; LANES];
        for l in 0..LANES {
            let [s0, s1, s2, s3] = [self.s[0][l], self.s[1][l], self.s[2][l], self.s[3][l]];
            out[l] = (s0.wrapping_add(s3)).rotate_left(23).wrapping_add(s0);
            let t = s1 << 17;
            let s2 = s2 ^ s0;
            let s3 = s3 ^ s1;
            let s1 = s1 ^ s2;
            let s0 = s0 ^ s3;
            let s2 = s2 ^ t;
            let s3 = s3.rotate_left(45);
            self.s[0][l] = s0;
            self.s[1][l] = s1;
            self.s[2][l] = s2;
            self.s[3][l] = s3;
        }
        out
    }

    /// Uniforms in `(0, 1]` (53 bits).
    #[inline(always)]
    fn unit<const F: bool>(&mut self) -> F64x8<F> {
        let b = self.next_u64();
        let mut o = [0.0; LANES];
        for l in 0..LANES {
            o[l] = ((b[l] >> 11) as f64 + 1.0) * (1.0 / 9_007_199_254_740_992.0);
        }
        F64x8(o)
    }

    /// One standard normal per lane, by the Box–Muller transform: each pair of uniforms
    /// gives two normals; the second is kept for the next call. Every lane draws the same
    /// number of uniforms, so each lane's stream depends on its particle alone.
    #[inline(always)]
    pub fn normal<const F: bool>(&mut self) -> F64x8<F> {
        if let Some(z) = self.spare.take() {
            return F64x8(z);
        }
        let u1 = self.unit::<F>();
        let u2 = self.unit::<F>();
        let r = (ln(u1) * F64x8::splat(-2.0)).map(f64::sqrt);
        let (s, c) = sin_cos(u2 * F64x8::splat(std::f64::consts::TAU));
        self.spare = Some((r * s).0);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_scalar_functions() {
        let xs: Vec<f64> = (0..4000).map(|i| -1e4 + 5.123 * i as f64).collect();
        for ch in xs.chunks_exact(LANES) {
            let v = F64x8::<false>(ch.try_into().unwrap());
            let (s, c) = sin_cos(v);
            for i in 0..LANES {
                assert_eq!((s.0[i], c.0[i]), crate::fastmath::sin_cos(ch[i]));
            }
        }
        let mut worst: f64 = 0.0;
        for i in 1..20000 {
            let x = (i as f64 / 20000.0).powi(3) * 1e3 + 1e-300;
            let l = ln(F64x8::<false>::splat(x)).0[0];
            worst = worst.max(((l - x.ln()) / x.ln().abs().max(1e-300)).abs());
        }
        assert!(worst < 5e-16, "ln error {worst:e}");
        assert_eq!(ln(F64x8::<false>::splat(1.0)).0[0], 0.0);
    }

    /// Distance in ulps between `got` and `want` (0 for NaN/NaN; a sign mismatch, zeros
    /// included, counts as infinitely far), and the relative difference.
    fn ulps(got: f64, want: f64) -> (u64, f64) {
        if got.is_nan() && want.is_nan() {
            return (0, 0.0);
        }
        if got.is_nan() || want.is_nan() || got.is_sign_negative() != want.is_sign_negative() {
            return (u64::MAX, f64::INFINITY);
        }
        let d = got.abs().to_bits().abs_diff(want.abs().to_bits());
        let rel = if want == 0.0 {
            0.0
        } else {
            ((got - want) / want).abs()
        };
        (d, rel)
    }

    /// The vectorized `atan` and `atan2` against libm on 4 million points each:
    /// log-uniform magnitudes over `1e-300..1e300`, uniform ones around the reduction
    /// boundaries (`0.66`, `tan(3pi/8)`, `1`) and quadrant boundaries (`y = ±x`, the axes),
    /// signed zeros, infinities and NaN. glibc's `atan` is correctly rounded; ours is within
    /// 1 ulp of it for `atan` (relative difference below 2.3e-16: one ulp is 1.1e-16 to
    /// 2.2e-16 of the value), and so is `atan2` (measured; its argument `min/max` is itself
    /// rounded). Special values match exactly (signs of zeros included). Both fusion modes.
    #[test]
    fn atan_and_atan2_match_libm() {
        let mut rng = crate::testing::Lcg(77);
        let mut xs: Vec<f64> = Vec::new();
        for _ in 0..2_000_000 {
            let sign = if rng.uniform(0.0, 1.0) < 0.5 {
                -1.0
            } else {
                1.0
            };
            xs.push(sign * 10f64.powf(rng.uniform(-300.0, 300.0)));
            xs.push(rng.uniform(-4.0, 4.0));
        }
        for b in [0.66, T3P8, 1.0, 0.0] {
            let mut v = b;
            let mut w = b;
            for _ in 0..1000 {
                v = f64::from_bits(v.to_bits() + 1);
                w = if w > 0.0 {
                    f64::from_bits(w.to_bits() - 1)
                } else {
                    -v
                };
                xs.extend([v, w, -v, -w]);
            }
        }
        xs.extend([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5e-324,
            -5e-324,
        ]);
        xs.extend([f64::MAX, f64::MIN_POSITIVE, 1e-8, 1e8]);
        while !xs.len().is_multiple_of(LANES) {
            xs.push(0.5);
        }
        let (mut worst, mut worst_rel, mut off) = (0u64, 0f64, 0usize);
        for ch in xs.chunks_exact(LANES) {
            // Both fusion modes (the fused one's `mul_add` is libm's `fma` here).
            let a = atan(F64x8::<false>(ch.try_into().unwrap()));
            let af = atan(F64x8::<true>(ch.try_into().unwrap()));
            for (i, fused) in (0..LANES).flat_map(|i| [(i, false), (i, true)]) {
                let (a, s) = if fused {
                    (af.0[i], atan_f64::<true>(ch[i]))
                } else {
                    (a.0[i], atan_f64::<false>(ch[i]))
                };
                assert!(a.to_bits() == s.to_bits() || (s.is_nan() && a.is_nan()));
                let a = F64x8::<false>::splat(a);
                let (d, e) = ulps(a.0[i], ch[i].atan());
                assert!(
                    d <= 1,
                    "atan({:e}) = {:e}, libm {:e}",
                    ch[i],
                    a.0[i],
                    ch[i].atan()
                );
                worst = worst.max(d);
                worst_rel = worst_rel.max(e);
                off += (d > 0) as usize;
            }
        }
        assert!(worst_rel < 2.3e-16);
        eprintln!(
            "atan: worst {worst} ulp, relative {worst_rel:e}; {off} of {} points differ from libm",
            xs.len()
        );
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5e-324,
        ];
        let mut pairs: Vec<(f64, f64)> = Vec::new();
        for &y in &specials {
            for &x in &specials {
                pairs.push((y, x));
            }
        }
        for k in 0..2_000_000 {
            let x = xs[2 * k] * if k % 3 == 0 { 1.0 } else { 1e-3 };
            let y = xs[2 * k + 1] * 10f64.powf(rng.uniform(-10.0, 10.0));
            pairs.push((y, x));
            // Quadrant boundaries: y = ±x (to a few ulps), and the axes.
            let d = f64::from_bits(y.abs().to_bits().wrapping_add(k as u64 % 5)) - y.abs();
            pairs.push((y, y + d));
            pairs.push((y, -y));
            pairs.push((0.0, x));
            pairs.push((y, -0.0));
        }
        while !pairs.len().is_multiple_of(LANES) {
            pairs.push((1.0, 2.0));
        }
        let (mut worst, mut worst_rel, mut off) = (0u64, 0f64, 0usize);
        for ch in pairs.chunks_exact(LANES) {
            let y = F64x8::<false>(std::array::from_fn(|i| ch[i].0));
            let x = F64x8(std::array::from_fn(|i| ch[i].1));
            let a0 = atan2(y, x);
            let a1 = atan2(F64x8::<true>(y.0), F64x8(x.0));
            for (i, a) in (0..LANES).flat_map(|i| [(i, a0), (i, F64x8(a1.0))]) {
                let want = ch[i].0.atan2(ch[i].1);
                let (d, e) = ulps(a.0[i], want);
                assert!(
                    d <= 1,
                    "atan2({:e}, {:e}) = {:e}, libm {want:e}",
                    ch[i].0,
                    ch[i].1,
                    a.0[i]
                );
                worst = worst.max(d);
                worst_rel = worst_rel.max(e);
                off += (d > 0) as usize;
            }
        }
        assert!(worst_rel < 2.3e-16);
        eprintln!(
            "atan2: worst {worst} ulp, relative {worst_rel:e}; {off} of {} points differ from libm",
            pairs.len()
        );
    }

    #[test]
    fn box_muller_normals() {
        let states = std::array::from_fn(|l| {
            let mut s = [0u64; 4];
            for w in 0..4 {
                s[w] = 0x9E37_79B9_7F4A_7C15u64.wrapping_mul((l * 4 + w + 1) as u64);
            }
            s
        });
        let mut r = LaneRng::from_states(states);
        let n = 200_000;
        let (mut m1, mut m2, mut m4, mut tail) = (0.0, 0.0, 0.0, 0usize);
        for _ in 0..n {
            for z in r.normal::<false>().0 {
                m1 += z;
                m2 += z * z;
                m4 += z * z * z * z;
                tail += (z.abs() > 3.0) as usize;
            }
        }
        let k = (n * LANES) as f64;
        assert!((m1 / k).abs() < 4.0 / k.sqrt());
        assert!((m2 / k - 1.0).abs() < 4.0 * (2.0 / k).sqrt());
        assert!((m4 / k - 3.0).abs() < 4.0 * (96.0 / k).sqrt());
        assert!((tail as f64 / k - 0.0026998).abs() < 4.0 * (0.0027 / k).sqrt());
    }
}
