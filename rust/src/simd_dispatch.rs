//! Run-time choice of the vector instructions for the lane kernels.
//!
//! The crate is built for the baseline of its target (x86-64: SSE2), so that one wheel
//! runs on every machine. The lane kernels ([`crate::lanes`]) are then run through [`run`],
//! which calls them inside a function compiled with the widest instruction set the running
//! CPU has, chosen once per process:
//!
//! | level | instructions (x86-64 psABI level) | vector width for [`crate::lanes::F64x8`] |
//! | --- | --- | --- |
//! | `avx512` | x86-64-v4: AVX-512 F, CD, BW, DQ, VL and everything of `avx2` | one 512-bit register |
//! | `avx2` | x86-64-v3: AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE | two 256-bit registers |
//! | `scalar` | the target's baseline (x86-64: SSE2; every other architecture) | four 128-bit registers |
//!
//! The dispatched kernels: the lane rollouts of every model with `Model::SIMD`
//! ([`crate::rollout`], both noise forms), the fixed- and floating-base RNEA and ABA
//! batches ([`crate::multibody`]), the chained-form maps and `G(q)` over rows
//! ([`crate::nonholonomic::batch`]), and the velocity model's sampler and density
//! ([`crate::probabilistic`]). Each gives the same bits at every level (per kernel in
//! `tests/test_simd.py`, and for the lane functions in this file's tests).
//!
//! The environment variable `MOTIONCORE_SIMD` (`scalar`, `avx2` or `avx512`, read once)
//! caps the level, for tests and benchmarks; a level above the CPU's is lowered to the
//! CPU's. Results are the same bits at every level: the kernels contain no fused
//! multiply-adds unless the source asks for one ([`crate::fastmath`]'s `mad` fuses only in
//! builds whose *baseline* has FMA, i.e. not in a portable build), Rust never contracts
//! `a * b + c` by itself, and every other operation is IEEE-exact or the same libm call
//! at every level.
//!
//! Why the standard library (`is_x86_feature_detected!` and `#[target_feature]`) rather
//! than a crate such as `multiversion` or `pulp`: the kernels are already written once,
//! generic over the lane type, and auto-vectorized by the compiler; all they need is to be
//! compiled a few times with different target features and picked at run time, which is
//! this file. `pulp` would mean rewriting them on its own SIMD types; `multiversion`
//! generates the same clones but neither an environment override nor a level to report,
//! and adds a build-time proc-macro dependency for ~50 lines of code.
//!
//! **How a kernel is dispatched.** LLVM applies a function's target features only to the
//! code compiled *into* that function: a kernel must be inlined into the `#[target_feature]`
//! wrapper, or it runs with the baseline instructions. So a call site passes the kernel as
//! an `#[inline(always)]` closure, and everything hot that the kernel calls is
//! `#[inline(always)]` as well (the lane type's operations, the models' equations, the
//! integrators already are):
//!
//! ```
//! use motioncore::lanes::{sin_cos, F64x8};
//! let x = F64x8::splat(0.5);
//! let (s, _c) = motioncore::simd_dispatch::run(
//!     #[inline(always)]
//!     || sin_cos(x),
//! );
//! assert_eq!(s.0[0], motioncore::fastmath::sin_cos(0.5).0);
//! ```
//!
//! Parallel kernels call [`run`] inside each rayon task (per block of rows), not around the
//! parallel loop: the closures that rayon calls are separate functions.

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

/// Run `f` compiled for the process's [`level`]. `f` must be an `#[inline(always)]`
/// closure whose hot callees are `#[inline(always)]` too (see the module documentation).
#[inline(always)]
pub fn run<R>(f: impl FnOnce() -> R) -> R {
    run_at(level(), f)
}

/// Run `f` compiled for `level`, lowered to [`detected`] (for tests comparing levels).
#[inline(always)]
pub fn run_at<R>(level: Level, f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        match level.min(detected()) {
            // SAFETY: the CPU has the instructions of every level up to `detected()`.
            Level::Avx512 => unsafe { x86::avx512(f) },
            Level::Avx2 => unsafe { x86::avx2(f) },
            Level::Scalar => f(),
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = level;
        f()
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    /// `f` inlined into a function compiled for x86-64-v4.
    ///
    /// # Safety
    /// The CPU must have the features enabled here.
    #[target_feature(
        enable = "avx,avx2,fma,bmi1,bmi2,f16c,lzcnt,movbe,avx512f,avx512cd,avx512bw,avx512dq,avx512vl"
    )]
    pub(super) unsafe fn avx512<R>(f: impl FnOnce() -> R) -> R {
        f()
    }

    /// `f` inlined into a function compiled for x86-64-v3.
    ///
    /// # Safety
    /// The CPU must have the features enabled here.
    #[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,f16c,lzcnt,movbe")]
    pub(super) unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
        f()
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

    /// The lane functions and a lane step of a model give the same bits at every level
    /// this CPU has as at the portable one (levels above the CPU's run as the CPU's).
    #[test]
    fn same_bits_at_every_level() {
        use crate::lanes::{atan, atan2, ln, sin_cos, F64x8};
        use crate::model::{step_lanes, workspace_len, Model};
        use crate::scalar::Arith;
        use crate::Integrator;
        let mut rng = crate::testing::Lcg(5);
        let xs: Vec<F64x8> = (0..2048)
            .map(|_| F64x8(std::array::from_fn(|_| rng.uniform(-60.0, 60.0))))
            .collect();
        let m = crate::models::Unicycle;
        let eval = |l: Level| -> Vec<u64> {
            run_at(
                l,
                #[inline(always)]
                || {
                    let mut o = Vec::new();
                    let mut lr = crate::noise::lane_rng(9, 0);
                    let mut ws = vec![F64x8::splat(0.0); workspace_len(m.nx(), m.nu())];
                    for &x in &xs {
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
                        for v in vals {
                            o.extend(v.0.iter().map(|f| f.to_bits()));
                        }
                    }
                    o
                },
            )
        };
        let base = eval(Level::Scalar);
        for l in [Level::Avx2, Level::Avx512] {
            assert!(eval(l) == base, "{l:?} differs from the portable level");
        }
    }
}
