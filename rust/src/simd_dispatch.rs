//! Run-time choice of the vector instructions for the lane kernels.
//!
//! The crate is built for the baseline of its target (x86-64: SSE2), so that one wheel
//! runs on every machine. The lane kernels ([`crate::lanes`]) are then run through
//! [`run_lanes`], which calls them inside a function compiled with the widest instruction
//! set the running CPU has, chosen once per process:
//!
//! | level | instructions (x86-64 psABI level) | vector width for [`crate::lanes::F64x8`] | multiply-adds ([`crate::fastmath::mad`]) |
//! | --- | --- | --- | --- |
//! | `avx512` | x86-64-v4: AVX-512 F, CD, BW, DQ, VL and everything of `avx2` | one 512-bit register | fused (`vfmadd`, one rounding) |
//! | `avx2` | x86-64-v3: AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE | two 256-bit registers | fused (`vfmadd`, one rounding) |
//! | `scalar` | the target's baseline (x86-64: SSE2; every other architecture) | four 128-bit registers | a multiply and an add (two roundings) |
//!
//! The dispatched kernels: the lane rollouts of every model with `Model::SIMD`
//! ([`crate::rollout`], both noise forms), the lane dynamics of the robot models
//! ([`crate::multibody`]'s `RobotDynamics`), the chained-form maps and `G(q)` over rows
//! ([`crate::nonholonomic::batch`]), the velocity model's sampler and density
//! ([`crate::probabilistic`]), and the multibody batches (RNEA, ABA, gravity, nonlinear
//! effects and the dynamics derivatives), whose lanes run unfused at every level, so that
//! a lane equals its row computed over `f64` bit for bit.
//!
//! **Numbers.** The polynomial kernels of `sin_cos`, `ln` and `atan` evaluate `mad`, whose
//! fusion mode is part of the lane type ([`crate::lanes::F64x8`]`<FUSED>`): the AVX2 and
//! AVX-512 functions run the kernel's fused instantiation, the portable level its unfused
//! one. So `avx2` and `avx512` give the same bits; `scalar` gives the bits of the
//! single-row `f64` functions (they are unfused too); and the two differ by rounding,
//! at most 1e-12 relative (per kernel in `tests/test_simd.py` and in this file's tests).
//! Everything else is the same bits at every level: Rust never contracts `a * b + c` by
//! itself, and every other operation is IEEE-exact or the same libm call. In a build
//! whose *baseline* has FMA (`target-cpu=native` on such a CPU) `mad` fuses at every level.
//!
//! The environment variable `MOTIONCORE_SIMD` (`scalar`, `avx2` or `avx512`, read once)
//! caps the level, for tests and benchmarks; a level above the CPU's is lowered to the
//! CPU's.
//!
//! Why the standard library (`is_x86_feature_detected!` and `#[target_feature]`) rather
//! than a crate such as `multiversion` or `pulp`: the kernels are already written once,
//! generic over the lane type, and auto-vectorized by the compiler; all they need is to be
//! compiled a few times with different target features and picked at run time, which is
//! this file. `pulp` would mean rewriting them on its own SIMD types; `multiversion`
//! generates the same clones but neither an environment override nor a level to report,
//! and adds a build-time proc-macro dependency for ~50 lines of code.
//!
//! **How a kernel is dispatched.** A kernel is a value of a type implementing
//! [`LaneKernel`] (its inputs and outputs as fields), whose `run::<FUSED>` is generic
//! over the fusion mode of its lanes: [`run_lanes`] calls `run::<true>` inside the AVX2
//! and AVX-512 `#[target_feature]` functions and `run::<false>` at the portable level
//! (two instantiations, three compiled clones). LLVM applies a function's target
//! features only to the code compiled *into* that function: the kernel must be inlined
//! into the wrapper, or it runs with the baseline instructions. So `run` is
//! `#[inline(always)]`, and everything hot that the kernel calls is `#[inline(always)]`
//! as well (the lane type's operations, the models' equations, the integrators already
//! are):
//!
//! ```
//! use motioncore::lanes::{sin_cos, F64x8};
//! use motioncore::simd_dispatch::{run_lanes, LaneKernel};
//! struct SinCos(f64);
//! impl LaneKernel for SinCos {
//!     type Output = (f64, f64);
//!     #[inline(always)]
//!     fn run<const FUSED: bool>(self) -> (f64, f64) {
//!         let (s, c) = sin_cos(F64x8::<FUSED>::splat(self.0));
//!         (s.0[0], c.0[0])
//!     }
//! }
//! let (s, _c) = run_lanes(SinCos(0.5));
//! assert!((s - motioncore::fastmath::sin_cos(0.5).0).abs() <= 1e-16);
//! ```
//!
//! Parallel kernels call [`run_lanes`] inside each rayon task (per block of rows), not
//! around the parallel loop: the closures that rayon calls are separate functions.

use std::sync::OnceLock;

/// A set of vector instructions the lane kernels can be compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// The target's baseline instructions (x86-64: SSE2), on every architecture.
    Scalar,
    /// x86-64-v3: AVX2 and FMA (with AVX, BMI1/2, F16C, LZCNT, MOVBE).
    Avx2,
    /// x86-64-v4: AVX-512 F, CD, BW, DQ and VL on top of [`Level::Avx2`].
    Avx512,
}

impl Level {
    /// Every level, narrowest first.
    pub const ALL: [Level; 3] = [Level::Scalar, Level::Avx2, Level::Avx512];

    /// The name used by `MOTIONCORE_SIMD` and reported by `motioncore.simd_level()`.
    pub fn name(self) -> &'static str {
        match self {
            Level::Scalar => "scalar",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// The level of a name (`scalar`, `avx2`, `avx512`, any case, surrounding blanks
    /// ignored).
    pub fn parse(s: &str) -> Option<Level> {
        let s = s.trim();
        Level::ALL
            .into_iter()
            .find(|l| l.name().eq_ignore_ascii_case(s))
    }
}

/// The environment variable that caps the level.
pub const ENV: &str = "MOTIONCORE_SIMD";

/// The widest level the running CPU supports (detected once).
pub fn detected() -> Level {
    static DETECTED: OnceLock<Level> = OnceLock::new();
    *DETECTED.get_or_init(detect)
}

fn detect() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        let v3 = has!("avx")
            && has!("avx2")
            && has!("fma")
            && has!("bmi1")
            && has!("bmi2")
            && has!("f16c")
            && has!("lzcnt")
            && has!("movbe");
        let v4 = v3
            && has!("avx512f")
            && has!("avx512cd")
            && has!("avx512bw")
            && has!("avx512dq")
            && has!("avx512vl");
        if v4 {
            return Level::Avx512;
        }
        if v3 {
            return Level::Avx2;
        }
    }
    Level::Scalar
}

/// The level `MOTIONCORE_SIMD` asks for given what the CPU has: `Ok(detected)` when it
/// is unset or empty, the lower of the two when it names a level, an error naming the
/// variable, the accepted values and the value found otherwise.
pub fn requested(value: Option<&str>, detected: Level) -> Result<Level, String> {
    match value.map(str::trim) {
        None | Some("") => Ok(detected),
        Some(v) => match Level::parse(v) {
            Some(l) => Ok(l.min(detected)),
            None => Err(format!(
                "{ENV}: expected one of \"scalar\", \"avx2\", \"avx512\" (or unset), got {v:?}"
            )),
        },
    }
}

static LEVEL: OnceLock<Result<Level, String>> = OnceLock::new();

/// The level of this process and the error of an invalid `MOTIONCORE_SIMD`, if any,
/// decided at the first call.
pub fn configured() -> &'static Result<Level, String> {
    LEVEL.get_or_init(|| {
        let v = std::env::var(ENV).ok();
        requested(v.as_deref(), detected())
    })
}

/// The level the lane kernels run at in this process. An invalid `MOTIONCORE_SIMD` gives
/// [`Level::Scalar`] (the Python binding's `simd_level()` raises its error).
#[inline]
pub fn level() -> Level {
    match configured() {
        Ok(l) => *l,
        Err(_) => Level::Scalar,
    }
}

/// A lane kernel, generic over the fusion mode of its lane type
/// ([`crate::lanes::F64x8`]`<FUSED>`), run by [`run_lanes`]. `run` must be
/// `#[inline(always)]`, and so must everything hot that it calls (see the module
/// documentation).
pub trait LaneKernel {
    /// What the kernel returns.
    type Output;
    /// The kernel on lanes of fusion mode `FUSED`.
    fn run<const FUSED: bool>(self) -> Self::Output;
}

/// Run `k` compiled for the process's [`level`]: fused at `avx2` and `avx512`, unfused at
/// `scalar`.
#[inline(always)]
pub fn run_lanes<K: LaneKernel>(k: K) -> K::Output {
    run_lanes_at(level(), k)
}

/// Run `k` compiled for `level`, lowered to [`detected`] (for tests comparing levels).
#[inline(always)]
pub fn run_lanes_at<K: LaneKernel>(level: Level, k: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    {
        match level.min(detected()) {
            // SAFETY: the CPU has the instructions of every level up to `detected()`.
            Level::Avx512 => unsafe { x86::avx512(k) },
            Level::Avx2 => unsafe { x86::avx2(k) },
            Level::Scalar => k.run::<false>(),
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = level;
        k.run::<false>()
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::LaneKernel;

    /// `k`, fused, inlined into a function compiled for x86-64-v4.
    ///
    /// # Safety
    /// The CPU must have the features enabled here.
    #[target_feature(
        enable = "avx,avx2,fma,bmi1,bmi2,f16c,lzcnt,movbe,avx512f,avx512cd,avx512bw,avx512dq,avx512vl"
    )]
    pub(super) unsafe fn avx512<K: LaneKernel>(k: K) -> K::Output {
        k.run::<true>()
    }

    /// `k`, fused, inlined into a function compiled for x86-64-v3.
    ///
    /// # Safety
    /// The CPU must have the features enabled here.
    #[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,f16c,lzcnt,movbe")]
    pub(super) unsafe fn avx2<K: LaneKernel>(k: K) -> K::Output {
        k.run::<true>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_environment() {
        for l in Level::ALL {
            assert_eq!(Level::parse(l.name()), Some(l));
        }
        assert_eq!(Level::parse(" AVX2 "), Some(Level::Avx2));
        assert_eq!(Level::parse("sse"), None);
        assert_eq!(requested(None, Level::Avx2), Ok(Level::Avx2));
        assert_eq!(requested(Some(" "), Level::Avx512), Ok(Level::Avx512));
        assert_eq!(requested(Some("scalar"), Level::Avx512), Ok(Level::Scalar));
        // A cap above the CPU's level is the CPU's level.
        assert_eq!(requested(Some("avx512"), Level::Avx2), Ok(Level::Avx2));
        let e = requested(Some("fast"), Level::Avx2).unwrap_err();
        assert!(e.contains("MOTIONCORE_SIMD") && e.contains("\"fast\"") && e.contains("avx512"));
        assert!(level() <= detected());
    }

    /// `mad` of `(1 + 2^-30)(1 - 2^-30) - 1 = -2^-60` on lanes, as a kernel: one
    /// rounding gives `-2^-60`, two give `0` (the product rounds to 1).
    struct MadProbe(f64);

    impl LaneKernel for MadProbe {
        type Output = [f64; 2];
        #[inline(always)]
        fn run<const F: bool>(self) -> [f64; 2] {
            use crate::lanes::F64x8;
            let e = std::hint::black_box(self.0);
            let l = F64x8::<F>::mad(
                F64x8::splat(1.0 + e),
                F64x8::splat(1.0 - e),
                F64x8::splat(-1.0),
            );
            [l.0[3], crate::fastmath::mad::<F>(1.0 + e, 1.0 - e, -1.0)]
        }
    }

    #[test]
    fn mad_rounds_once_fused_twice_portable() {
        let e = 2f64.powi(-30);
        let once = -(2f64.powi(-60));
        // A build whose baseline has FMA fuses at every level.
        let portable = if cfg!(target_feature = "fma") {
            once
        } else {
            0.0
        };
        assert_eq!(run_lanes_at(Level::Scalar, MadProbe(e)), [portable; 2]);
        assert_eq!(crate::fastmath::mad::<true>(1.0 + e, 1.0 - e, -1.0), once);
        for l in [Level::Avx2, Level::Avx512] {
            if l <= detected() {
                assert_eq!(run_lanes_at(l, MadProbe(e)), [once; 2], "{l:?}");
            }
        }
    }

    /// The lane functions and a lane step of a model, in lanes of the mode `F`: per
    /// function, the bits of every value.
    struct Probe<'a>(&'a [crate::lanes::F64x8]);

    /// The functions of [`Probe`] and whether their values involve `mad` (here or in their
    /// arguments: `sin_cos` feeds the division and the unicycle step).
    const PROBED: [(&str, bool); 11] = [
        ("sin", true),
        ("cos", true),
        ("ln", true),
        ("atan", true),
        ("atan2", true),
        ("division", true),
        ("sqrt", false),
        ("normal", true),
        ("unicycle rk4 x", true),
        ("unicycle rk4 y", true),
        ("unicycle rk4 th", true),
    ];

    impl LaneKernel for Probe<'_> {
        type Output = Vec<Vec<f64>>;
        #[inline(always)]
        fn run<const F: bool>(self) -> Vec<Vec<f64>> {
            use crate::lanes::{atan, atan2, ln, retype, sin_cos, F64x8};
            use crate::model::{step_lanes, workspace_len, Model};
            use crate::scalar::Arith;
            use crate::Integrator;
            let m = crate::models::Unicycle;
            let mut o = vec![Vec::new(); PROBED.len()];
            let mut lr = crate::noise::lane_rng(9, 0);
            let mut ws = vec![F64x8::<F>::splat(0.0); workspace_len(m.nx(), m.nu())];
            for &x in retype::<false, F>(self.0) {
                let (s, c) = sin_cos(x);
                let pos = x.map(f64::abs) + F64x8::splat(1e-3);
                let mut next = [F64x8::splat(0.0); 3];
                step_lanes(
                    &m,
                    Integrator::Rk4,
                    &[x, s, c],
                    &[c, s],
                    &[s, c],
                    0.1,
                    &mut next,
                    &mut ws,
                );
                let vals = [
                    s,
                    c,
                    ln(pos),
                    atan(x),
                    atan2(x, s),
                    x / (c + F64x8::splat(2.0)),
                    Arith::sqrt(pos),
                    lr.normal(),
                    next[0],
                    next[1],
                    next[2],
                ];
                for (v, o) in vals.iter().zip(&mut o) {
                    o.extend(v.0);
                }
            }
            o
        }
    }

    /// The AVX2 and AVX-512 clones give the same bits; the portable level gives the bits
    /// of the single-row `f64` functions (for `sin_cos`, and the unfused lane functions
    /// equal their rows: `crate::lanes` tests); fused and portable agree to 1e-12
    /// relative, and differ (by rounding) in every function that evaluates `mad`.
    #[test]
    fn levels_agree() {
        use crate::lanes::F64x8;
        let mut rng = crate::testing::Lcg(5);
        let xs: Vec<F64x8> = (0..2048)
            .map(|_| F64x8(std::array::from_fn(|_| rng.uniform(-60.0, 60.0))))
            .collect();
        let base = run_lanes_at(Level::Scalar, Probe(&xs));
        for (x, (s, c)) in xs
            .iter()
            .flat_map(|x| x.0)
            .zip(base[0].iter().zip(&base[1]))
        {
            assert_eq!((*s, *c), crate::fastmath::sin_cos(x));
        }
        if detected() < Level::Avx2 {
            return;
        }
        let fused = run_lanes_at(Level::Avx2, Probe(&xs));
        assert!(
            run_lanes_at(Level::Avx512, Probe(&xs)) == fused,
            "avx512 != avx2"
        );
        for (((name, has_mad), f), b) in PROBED.iter().zip(&fused).zip(&base) {
            let (mut worst, mut differ) = (0.0f64, 0usize);
            for (f, b) in f.iter().zip(b) {
                let d = (f - b).abs();
                worst = worst.max(if d == 0.0 { 0.0 } else { d / b.abs() });
                differ += (f.to_bits() != b.to_bits()) as usize;
            }
            assert!(worst <= 1e-12, "{name}: fused vs portable {worst:e}");
            if cfg!(target_feature = "fma") || !has_mad {
                assert_eq!(differ, 0, "{name}");
            } else {
                assert!(
                    differ > 0,
                    "{name}: the fused clone gives the portable bits"
                );
            }
        }
    }
}
