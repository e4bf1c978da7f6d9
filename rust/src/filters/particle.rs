//! Particle-filter steps, batched: predict by sampling the model, weight update from
//! log-likelihoods, effective sample size, and systematic / stratified resampling.
//!
//! Weights are kept as normalized log-weights (`sum exp(logw) = 1`), so products of
//! many small likelihoods neither underflow nor overflow. A filter never degenerates
//! silently: an update whose weights are all zero (every log-likelihood `-inf`), or any
//! `NaN` / `+inf` log-likelihood, is an error naming the first bad particle.

use crate::error::{Error, Result};
use crate::integrate::Integrator;
use crate::model::Model;
use crate::noise::{particle_rng, Gaussian};
use crate::probabilistic::uniform;
use crate::rollout::{rollout, RolloutArgs, Rows};

/// Resampling schemes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resampling {
    /// One uniform offset `u ~ U[0, 1/N)`, positions `u + k/N` (lowest variance).
    Systematic,
    /// One uniform per stratum: positions `(k + u_k)/N`.
    Stratified,
}

impl Resampling {
    /// `"systematic"` or `"stratified"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "systematic" => Ok(Self::Systematic),
            "stratified" => Ok(Self::Stratified),
            _ => Err(Error::invalid(
                "method",
                format!("expected \"systematic\" or \"stratified\", got {name:?}"),
            )),
        }
    }
}

/// The seed of step `stream` of a run seeded with `seed` (SplitMix64 mixing), so that
/// successive predicts and resamplings draw fresh, reproducible numbers.
pub fn stream_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Predict: replace each of the `n` particles (`n x nx`, in place) by one draw of
/// `F(x_i, u, e) + eps`, `e ~ disturbance`, `eps ~ additive`. Particle `i` draws from
/// `particle_rng(seed, i)` (via [`rollout`]), independent of the thread count.
#[allow(clippy::too_many_arguments)]
pub fn predict<M: Model>(
    model: &M,
    integrator: Integrator,
    particles: &mut [f64],
    u: Rows,
    dt: f64,
    additive: Option<&Gaussian>,
    disturbance: Option<&Gaussian>,
    seed: u64,
) -> Result<()> {
    let nx = model.nx();
    if nx == 0 || !particles.len().is_multiple_of(nx) {
        return Err(Error::shape(
            "particles",
            format!("(N, {nx})"),
            format!("{} values", particles.len()),
        ));
    }
    let n = particles.len() / nx;
    // The input as a step names it (the rollout below would name it `U`).
    u.check_len("u", n, model.nu())?;
    crate::validate::check_rows("u", u.data(), model.nu(), |r| model.check_input(r))?;
    let mut out = vec![0.0; 2 * nx * n];
    let args = RolloutArgs {
        x0: Rows::PerRow(particles),
        inputs: u,
        n,
        steps: 1,
        dt,
        additive,
        disturbance,
        seed,
        first_particle: 0,
    };
    rollout(model, integrator, &args, &mut out)?;
    for (p, o) in particles.chunks_exact_mut(nx).zip(out.chunks_exact(2 * nx)) {
        p.copy_from_slice(&o[nx..]);
    }
    Ok(())
}

/// `logw += loglik`, then normalize; returns the effective sample size. Fails (leaving
/// `logw` unchanged) on a `NaN` or `+inf` log-likelihood or when every weight is zero.
pub fn update_log_weights(logw: &mut [f64], loglik: &[f64]) -> Result<f64> {
    if loglik.len() != logw.len() {
        return Err(Error::shape(
            "log_likelihood",
            format!("{} values (one per particle)", logw.len()),
            format!("{} values", loglik.len()),
        ));
    }
    if let Some((i, v)) = crate::validate::nan_or_pos_inf(loglik) {
        return Err(Error::invalid(
            "log_likelihood",
            format!("expected log-likelihoods in [-inf, inf), got {v} at particle {i}"),
        ));
    }
    let mut m = f64::NEG_INFINITY;
    for (w, l) in logw.iter().zip(loglik) {
        m = m.max(w + l);
    }
    if m == f64::NEG_INFINITY {
        return Err(Error::invalid(
            "log_likelihood",
            format!(
                "every particle has weight zero (all {} log-likelihoods are -inf where the \
                 weights were positive): the filter has degenerated; re-initialize it or \
                 widen the measurement model",
                logw.len()
            ),
        ));
    }
    let mut s = 0.0;
    for (w, l) in logw.iter().zip(loglik) {
        s += (w + l - m).exp();
    }
    let lse = m + s.ln();
    for (w, l) in logw.iter_mut().zip(loglik) {
        *w = *w + l - lse;
    }
    Ok(effective_sample_size(logw))
}

/// `1 / sum w_i^2` of normalized log-weights.
pub fn effective_sample_size(logw: &[f64]) -> f64 {
    let s: f64 = logw.iter().map(|w| (2.0 * w).exp()).sum();
    1.0 / s
}

/// [`effective_sample_size`] of log-weights from a caller, checked: no `NaN` or `+inf`
/// (a `-inf` is a particle of weight zero), at least one positive weight.
pub fn effective_sample_size_checked(logw: &[f64]) -> Result<f64> {
    check_log_weights("log_weights", logw)?;
    let ess = effective_sample_size(logw);
    if !ess.is_finite() {
        return Err(Error::invalid(
            "log_weights",
            format!(
                "expected log-weights with a positive total weight, got {} weights of zero",
                logw.len()
            ),
        ));
    }
    Ok(ess)
}

fn check_log_weights(arg: &str, logw: &[f64]) -> Result<()> {
    if let Some((i, v)) = crate::validate::nan_or_pos_inf(logw) {
        return Err(Error::invalid(
            arg,
            format!("expected finite log-weights, got {v} at particle {i}"),
        ));
    }
    Ok(())
}

/// [`resample`] into a new vector of `n` indices (default: as many as weights), allocated
/// fallibly: a huge `n` is an [`Error::TooLarge`] naming `n`, before any work.
pub fn resample_n(
    logw: &[f64],
    method: Resampling,
    seed: u64,
    n: Option<usize>,
) -> Result<Vec<usize>> {
    let mut idx = crate::validate::try_vec("n", n.unwrap_or(logw.len()), 0usize)?;
    resample(logw, method, seed, &mut idx)?;
    Ok(idx)
}

/// Resample `idx.len()` indices from the normalized log-weights `logw`.
pub fn resample(logw: &[f64], method: Resampling, seed: u64, idx: &mut [usize]) -> Result<()> {
    let n = logw.len();
    if n == 0 {
        return Err(Error::invalid("weights", "no particles"));
    }
    check_log_weights("weights", logw)?;
    let total: f64 = logw.iter().map(|w| w.exp()).sum();
    if !(total > 0.0 && total.is_finite()) {
        return Err(Error::invalid(
            "weights",
            format!("the weights sum to {total}; expected a positive sum"),
        ));
    }
    let m = idx.len();
    let mut rng = particle_rng(seed, 0);
    let u0 = uniform(&mut rng);
    let mut j = 0usize;
    let mut c = logw[0].exp() / total;
    for (k, out) in idx.iter_mut().enumerate() {
        let u = match method {
            Resampling::Systematic => (k as f64 + u0) / m as f64,
            Resampling::Stratified => {
                let mut r = particle_rng(seed, k as u64 + 1);
                (k as f64 + uniform(&mut r)) / m as f64
            }
        };
        while u >= c && j + 1 < n {
            j += 1;
            c += logw[j].exp() / total;
        }
        *out = j;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn update_and_degeneracy() {
        let mut lw = vec![-(4f64).ln(); 4];
        let ess = update_log_weights(&mut lw, &[0.0, 0.0, 0.0, 0.0]).unwrap();
        assert!((ess - 4.0).abs() < 1e-12);
        let ess = update_log_weights(
            &mut lw,
            &[0.0, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
        )
        .unwrap();
        assert!((ess - 1.0).abs() < 1e-12);
        assert!(update_log_weights(&mut lw, &[f64::NEG_INFINITY; 4]).is_err());
        assert!(update_log_weights(&mut lw, &[0.0, f64::NAN, 0.0, 0.0]).is_err());
    }

    #[test]
    fn resampling_counts_follow_weights() {
        let w = [0.1f64, 0.2, 0.3, 0.4];
        let lw: Vec<f64> = w.iter().map(|v| v.ln()).collect();
        for method in [Resampling::Systematic, Resampling::Stratified] {
            let mut idx = vec![0; 1000];
            resample(&lw, method, 7, &mut idx).unwrap();
            for (k, wk) in w.iter().enumerate() {
                let c = idx.iter().filter(|&&i| i == k).count() as f64 / 1000.0;
                assert!(
                    (c - wk).abs()
                        < 0.002
                            + if method == Resampling::Stratified {
                                0.03
                            } else {
                                0.0
                            },
                    "{method:?} {k} {c}"
                );
            }
        }
    }
}
