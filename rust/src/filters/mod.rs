//! Filter steps built on the model contract: the extended Kalman filter predict
//! ([`ekf`]), the unscented predict ([`ukf`]) and the particle filter's predict, weight
//! update, effective sample size and resampling ([`particle`]).

pub mod ekf;
pub mod particle;
pub mod ukf;

use crate::error::{Error, Result};
use crate::noise::Gaussian;

pub use ekf::ekf_predict;
pub use particle::{effective_sample_size, resample, update_log_weights, Resampling};
pub use ukf::{ukf_predict, UkfParams};

/// Check a covariance argument: `d x d`, finite, symmetric, positive semi-definite.
pub(crate) fn check_cov(arg: &str, c: &[f64], d: usize) -> Result<Gaussian> {
    Gaussian::new(arg, c, d).map_err(|e| match e {
        Error::Invalid { arg, msg } => Error::invalid(arg, msg),
        other => other,
    })
}
