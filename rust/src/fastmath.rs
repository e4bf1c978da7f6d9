//! A fast `sin_cos` for `f64`, accurate to about one ulp.
//!
//! Simulation hot loops are bound by `sin_cos` of headings (libm's takes ~12 ns here).
//! This version reduces the argument by `pi/2` in three parts (Cody and Waite), then
//! evaluates the Taylor series of `sin` (to `r^15`) and `cos` (to `r^16`) on
//! `|r| <= pi/4`, where their truncation errors are below `1e-16` and `3e-18`; it is
//! branch-free apart from the range check, so several calls overlap in the pipeline.
//! Outside `|x| < 1e5` (and for non-finite input) it falls back to the standard library.
//! Measured error against libm: below `4e-16` absolute over `|x| < 1e5` (tested).

/// Constants of the argument reduction, shared with [`crate::lanes`].
pub(crate) mod consts {
    /// `pi/2` split in three parts; the first two have trailing zero bits, so `k * P1` and
    /// `k * P2` are exact for `|k| < 2^20`.
    pub const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    pub const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
    pub const P3: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
}
use consts::*;

/// `1/n!` for the series.
const S3: f64 = -1.0 / 6.0;
const S5: f64 = 1.0 / 120.0;
const S7: f64 = -1.0 / 5040.0;
const S9: f64 = 1.0 / 362_880.0;
const S11: f64 = -1.0 / 39_916_800.0;
const S13: f64 = 1.0 / 6_227_020_800.0;
const S15: f64 = -1.0 / 1_307_674_368_000.0;
const C2: f64 = -0.5;
const C4: f64 = 1.0 / 24.0;
const C6: f64 = -1.0 / 720.0;
const C8: f64 = 1.0 / 40_320.0;
const C10: f64 = -1.0 / 3_628_800.0;
const C12: f64 = 1.0 / 479_001_600.0;
const C14: f64 = -1.0 / 87_178_291_200.0;
const C16: f64 = 1.0 / 20_922_789_888_000.0;

/// `(sin x, cos x)`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= 1e5 || x.is_nan() {
        return x.sin_cos();
    }
    let (k, q) = quadrant(x);
    let r = ((x - k * P1) - k * P2) - k * P3;
    let (s, c) = kernel::<false>(r);
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `1.5 * 2^52`: for `|y| < 2^51`, `(y + ROUND) - ROUND` is `y` rounded to the nearest
/// integer, ties to even (the sum's unit in the last place is 1), and the low bits of
/// the sum's representation are that integer modulo a power of two.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// `k = round_ties_even(x 2/pi)` and the quadrant `k mod 4` (in `0..4`), for `|x| < 1e5`
/// (other `x` give some values, unused: the callers redo them). The same `k` as
/// `f64::round_ties_even`, signed zeros included, but plain additions: at the portable
/// level `round_ties_even` is a call into libm (no rounding instruction before SSE4.1).
#[inline(always)]
pub(crate) fn quadrant(x: f64) -> (f64, u64) {
    let y = x * std::f64::consts::FRAC_2_PI;
    let big = y + ROUND;
    let k = (big - ROUND).copysign(y);
    (k, big.to_bits() & 3)
}

/// The two series on the reduced argument `|r| <= pi/4`, in fusion mode `F` ([`mad`]).
#[inline(always)]
pub(crate) fn kernel<const F: bool>(r: f64) -> (f64, f64) {
    let r2 = r * r;
    let ps = mad::<F>(r2, S15, S13);
    let ps = mad::<F>(r2, ps, S11);
    let ps = mad::<F>(r2, ps, S9);
    let ps = mad::<F>(r2, ps, S7);
    let ps = mad::<F>(r2, ps, S5);
    let ps = mad::<F>(r2, ps, S3);
    let s = mad::<F>(r * r2, ps, r);
    let pc = mad::<F>(r2, C16, C14);
    let pc = mad::<F>(r2, pc, C12);
    let pc = mad::<F>(r2, pc, C10);
    let pc = mad::<F>(r2, pc, C8);
    let pc = mad::<F>(r2, pc, C6);
    let pc = mad::<F>(r2, pc, C4);
    let pc = mad::<F>(r2, pc, C2);
    let c = mad::<F>(r2, pc, 1.0);
    (s, c)
}

/// `a b + c` in fusion mode `FUSED`: one fused multiply-add (one rounding) when `FUSED`
/// or when the build's baseline has FMA, else a multiply and an add (two roundings).
///
/// `FUSED` is a constant, so the branch folds at compile time. The lane kernels take it
/// from their lane type ([`crate::lanes::F64x8`]`<FUSED>`): [`crate::simd_dispatch`]
/// runs them fused inside its AVX2 and AVX-512 functions, where `mul_add` is one
/// instruction, and unfused at the portable level, where `mul_add` would be a libm call;
/// the single-row functions ([`sin_cos`]) are unfused, so the portable level equals them
/// bitwise. In a build whose baseline has FMA every mode fuses.
#[inline(always)]
pub fn mad<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED || cfg!(target_feature = "fma") {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_libm() {
        let mut worst: f64 = 0.0;
        let mut x = -1e5;
        while x < 1e5 {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            x += 0.37;
        }
        for i in 0..200_000 {
            let x = -7.0 + 14.0 * (i as f64) / 200_000.0;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst < 4e-16, "worst error {worst:e}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert!(sin_cos(f64::INFINITY).1.is_nan());
        let (s, c) = sin_cos(1e7);
        assert_eq!((s, c), 1e7f64.sin_cos());
    }
}
