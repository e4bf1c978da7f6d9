//! Gaussian noise: validated covariances, their square-root factors, and seeded
//! per-particle random streams.
//!
//! Reproducibility does not depend on the thread count: particle `i` of a run with seed
//! `s` draws from its own generator, seeded from `(s, i)` alone ([`particle_rng`]), so
//! the same seed gives the same numbers whatever the scheduling and however a batch is
//! split into chunks (particle indices are global, see
//! [`crate::rollout::RolloutArgs::first_particle`]).

use crate::error::{Error, Result};
use crate::lanes::{F64x8, LaneRng};
use nalgebra::{DMatrix, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::OnceLock;

/// The generator of one particle.
pub type ParticleRng = Xoshiro256PlusPlus;

#[inline(always)]
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The 256-bit state of particle `index`'s generator in a run seeded with `seed`, built
/// by SplitMix64 from the pair `(seed, index)`.
#[inline]
pub fn particle_state(seed: u64, index: u64) -> [u64; 4] {
    let a = splitmix64(seed);
    let b = splitmix64(a ^ splitmix64(index.wrapping_add(0x6A09_E667_F3BC_C909)));
    [
        splitmix64(a.wrapping_add(1)),
        splitmix64(b.wrapping_add(2)),
        splitmix64(a ^ b.rotate_left(17)),
        splitmix64(b.wrapping_add(index).wrapping_add(3)) | 1,
    ]
}

/// The generator of particle `index` in a run seeded with `seed`: xoshiro256++ from
/// [`particle_state`].
#[inline]
pub fn particle_rng(seed: u64, index: u64) -> ParticleRng {
    let words = particle_state(seed, index);
    let mut bytes = [0u8; 32];
    for (k, w) in words.iter().enumerate() {
        bytes[8 * k..8 * k + 8].copy_from_slice(&w.to_le_bytes());
    }
    Xoshiro256PlusPlus::from_seed(bytes)
}

/// The generators of 8 consecutive particles `first..first+8`, side by side.
pub fn lane_rng(seed: u64, first: u64) -> LaneRng {
    LaneRng::from_states(std::array::from_fn(|l| {
        particle_state(seed, first + l as u64)
    }))
}

/// Layers of the ziggurat.
const ZIG_N: usize = 256;
/// Start of the tail, and the common area of the layers, for 256 layers
/// (Marsaglia and Tsang, "The ziggurat method for generating random variables",
/// J. Stat. Softw. 5(8), 2000).
const ZIG_R: f64 = 3.654_152_885_361_009;
const ZIG_V: f64 = 0.004_928_673_233_992_336;

/// Layer edges `x[i]` (decreasing, `x[1] = r`, `x[256] = 0`) and `f(x[i])`.
struct Ziggurat {
    x: [f64; ZIG_N + 1],
    f: [f64; ZIG_N + 1],
}

fn ziggurat() -> &'static Ziggurat {
    static Z: OnceLock<Ziggurat> = OnceLock::new();
    Z.get_or_init(|| {
        let f = |x: f64| (-0.5 * x * x).exp();
        let mut x = [0.0; ZIG_N + 1];
        x[0] = ZIG_V / f(ZIG_R);
        x[1] = ZIG_R;
        for i in 2..ZIG_N {
            x[i] = (-2.0 * (ZIG_V / x[i - 1] + f(x[i - 1])).ln()).sqrt();
        }
        x[ZIG_N] = 0.0;
        let mut fx = [0.0; ZIG_N + 1];
        for i in 0..=ZIG_N {
            fx[i] = f(x[i]);
        }
        Ziggurat { x, f: fx }
    })
}

#[inline(always)]
fn unit_open(bits: u64) -> f64 {
    // (0, 1]: 53 random bits, never 0 (for logarithms).
    ((bits >> 11) as f64 + 1.0) * (1.0 / 9_007_199_254_740_992.0)
}

/// One standard normal draw: the ziggurat of Marsaglia and Tsang with 256 layers, one
/// 64-bit draw in the common case (low 8 bits choose the layer, the top 53 the abscissa).
#[inline(always)]
pub fn std_normal(rng: &mut ParticleRng) -> f64 {
    let z = ziggurat();
    loop {
        let bits = rng.next_u64();
        let i = (bits & 0xff) as usize;
        let u = ((bits >> 11) as f64) * (2.0 / 9_007_199_254_740_992.0) - 1.0;
        let x = u * z.x[i];
        if x.abs() < z.x[i + 1] {
            return x;
        }
        if let Some(v) = std_normal_slow(rng, z, i, x, u) {
            return v;
        }
    }
}

#[cold]
#[inline(never)]
fn std_normal_slow(rng: &mut ParticleRng, z: &Ziggurat, i: usize, x: f64, u: f64) -> Option<f64> {
    if i == 0 {
        // The tail beyond r (Marsaglia 1964).
        loop {
            let a = -unit_open(rng.next_u64()).ln() / ZIG_R;
            let b = -unit_open(rng.next_u64()).ln();
            if 2.0 * b > a * a {
                return Some(if u < 0.0 { -(ZIG_R + a) } else { ZIG_R + a });
            }
        }
    }
    let y = z.f[i] + unit_open(rng.next_u64()) * (z.f[i + 1] - z.f[i]);
    if y < (-0.5 * x * x).exp() {
        Some(x)
    } else {
        None
    }
}

/// A zero-mean Gaussian `N(0, C)`, stored as a factor `S` with `S S^T = C`.
#[derive(Clone, Debug, PartialEq)]
pub struct Gaussian {
    dim: usize,
    /// Row-major `dim x dim` factor (lower triangular when `C` is positive definite).
    factor: Vec<f64>,
    /// `C` is diagonal: the factor is the diagonal of standard deviations.
    diagonal: bool,
    cov: Vec<f64>,
}

impl Gaussian {
    /// From a row-major `dim x dim` covariance that is symmetric positive semi-definite.
    ///
    /// The factor is the Cholesky factor where `C` is positive definite, else
    /// `V diag(sqrt(lambda))` from the symmetric eigendecomposition (so singular
    /// covariances, e.g. noise on some states only, are accepted).
    pub fn new(arg: &str, cov: &[f64], dim: usize) -> Result<Self> {
        if cov.len() != dim * dim {
            return Err(Error::shape(
                arg,
                format!("a {dim}x{dim} covariance ({} values)", dim * dim),
                format!("{} values", cov.len()),
            ));
        }
        crate::error::check_finite(arg, cov)?;
        let scale = cov.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        for i in 0..dim {
            for j in 0..i {
                let (a, b) = (cov[i * dim + j], cov[j * dim + i]);
                if (a - b).abs() > 1e-10 * scale {
                    return Err(Error::invalid(
                        arg,
                        format!("covariance must be symmetric, but C[{i},{j}] = {a} != C[{j},{i}] = {b}"),
                    ));
                }
            }
        }
        let c = DMatrix::from_row_slice(dim, dim, cov);
        let diagonal = (0..dim).all(|i| (0..dim).all(|j| i == j || cov[i * dim + j] == 0.0));
        let mut factor = vec![0.0; dim * dim];
        if diagonal {
            for i in 0..dim {
                let v = cov[i * dim + i];
                if v < 0.0 {
                    return Err(Error::invalid(
                        arg,
                        format!(
                            "covariance must be positive semi-definite, but C[{i},{i}] = {v} < 0"
                        ),
                    ));
                }
                factor[i * dim + i] = v.sqrt();
            }
        } else if let Some(ch) = c.clone().cholesky() {
            let l = ch.l();
            for i in 0..dim {
                for j in 0..dim {
                    factor[i * dim + j] = l[(i, j)];
                }
            }
        } else {
            let eig = SymmetricEigen::new(c);
            let min = eig.eigenvalues.min();
            if min < -1e-10 * scale {
                return Err(Error::invalid(
                    arg,
                    format!("covariance must be positive semi-definite, but it has the eigenvalue {min}"),
                ));
            }
            for i in 0..dim {
                for j in 0..dim {
                    factor[i * dim + j] =
                        eig.eigenvectors[(i, j)] * eig.eigenvalues[j].max(0.0).sqrt();
                }
            }
        }
        Ok(Self {
            dim,
            factor,
            diagonal,
            cov: cov.to_vec(),
        })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The covariance, row-major.
    pub fn cov(&self) -> &[f64] {
        &self.cov
    }

    /// The factor `S` (`S S^T = C`), row-major.
    pub fn factor(&self) -> &[f64] {
        &self.factor
    }

    /// Add one draw of `N(0, C)` to `out` (length `dim`), using `z` (length `dim`) as
    /// scratch for the standard normals.
    #[inline(always)]
    pub fn add_sample(&self, rng: &mut ParticleRng, z: &mut [f64], out: &mut [f64]) {
        let d = self.dim;
        if self.diagonal {
            for i in 0..d {
                out[i] += self.factor[i * d + i] * std_normal(rng);
            }
            return;
        }
        for zi in z.iter_mut().take(d) {
            *zi = std_normal(rng);
        }
        for i in 0..d {
            let row = &self.factor[i * d..(i + 1) * d];
            let mut acc = 0.0;
            for j in 0..d {
                acc += row[j] * z[j];
            }
            out[i] += acc;
        }
    }

    /// Add one draw of `N(0, C)` to each of 8 lanes of `out` (length `dim`), with `z`
    /// (length `dim`) as scratch.
    #[inline(always)]
    pub fn add_sample_lanes<const F: bool>(
        &self,
        rng: &mut LaneRng,
        z: &mut [F64x8<F>],
        out: &mut [F64x8<F>],
    ) {
        let d = self.dim;
        if self.diagonal {
            for i in 0..d {
                out[i] += F64x8::splat(self.factor[i * d + i]) * rng.normal();
            }
            return;
        }
        for zi in z.iter_mut().take(d) {
            *zi = rng.normal();
        }
        for i in 0..d {
            let mut acc = F64x8::splat(0.0);
            for j in 0..d {
                acc += F64x8::splat(self.factor[i * d + j]) * z[j];
            }
            out[i] += acc;
        }
    }

    /// Write one draw of `N(0, C)` into each of 8 lanes of `out`.
    #[inline(always)]
    pub fn sample_lanes<const F: bool>(
        &self,
        rng: &mut LaneRng,
        z: &mut [F64x8<F>],
        out: &mut [F64x8<F>],
    ) {
        for o in out.iter_mut().take(self.dim) {
            *o = F64x8::splat(0.0);
        }
        self.add_sample_lanes(rng, z, out);
    }

    /// Write one draw of `N(0, C)` into `out`.
    #[inline(always)]
    pub fn sample(&self, rng: &mut ParticleRng, z: &mut [f64], out: &mut [f64]) {
        for o in out.iter_mut().take(self.dim) {
            *o = 0.0;
        }
        self.add_sample(rng, z, out);
    }
}
