//! The discrete process-noise covariance of a continuous linear system driven by white
//! noise, by Van Loan's block exponential (C. F. Van Loan, "Computing integrals involving
//! the matrix exponential", IEEE Trans. Automatic Control 23(3), 1978).
//!
//! For `xdot = A x + G w` with `E[w(t) w(s)^T] = Qc δ(t - s)`, the sampled system
//! `x_t = Ad x_{t-1} + ε_t` has `ε_t ~ N(0, Qd)` with
//!
//! `Qd = ∫₀^dt e^{A s} G Qc Gᵀ e^{Aᵀ s} ds`.
//!
//! With `M = [[-A, G Qc Gᵀ], [0, Aᵀ]] dt` and `e^M = [[F₁₁, F₁₂], [0, F₂₂]]`:
//! `Ad = F₂₂ᵀ` and `Qd = F₂₂ᵀ F₁₂`, symmetrized as `(Qd + Qdᵀ) / 2`.

use super::discretize::check_dt;
use super::expm::{check_finite_matrix, check_square, expm_unchecked};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, SymmetricEigen};

/// Check that `q` is a symmetric positive semi-definite covariance (to rounding).
pub fn check_covariance(arg: &str, q: &DMatrix<f64>) -> Result<()> {
    check_square(arg, q)?;
    let n = q.nrows();
    let scale = q
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for i in 0..n {
        for j in 0..i {
            if (q[(i, j)] - q[(j, i)]).abs() > 1e-10 * scale {
                return Err(Error::invalid(
                    arg,
                    format!(
                        "expected a symmetric matrix, got [{i}, {j}] = {} != [{j}, {i}] = {}",
                        q[(i, j)],
                        q[(j, i)]
                    ),
                ));
            }
        }
    }
    if n > 0 {
        let eig = SymmetricEigen::new((q + q.transpose()) * 0.5);
        let min = eig.eigenvalues.min();
        if min < -1e-10 * scale {
            return Err(Error::invalid(
                arg,
                format!("expected a positive semi-definite matrix, got the eigenvalue {min}"),
            ));
        }
    }
    Ok(())
}

/// `(Ad, Qd)` of `xdot = A x + G w`, `w ~` white noise of intensity `Qc`, over `dt`.
/// `G = None` means the identity (the noise is `n`-dimensional).
pub fn van_loan(
    a: &DMatrix<f64>,
    g: Option<&DMatrix<f64>>,
    qc: &DMatrix<f64>,
    dt: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_square("A", a)?;
    let n = a.nrows();
    check_dt(dt)?;
    check_covariance("Q", qc)?;
    let gq = match g {
        Some(g) => {
            if g.nrows() != n || g.ncols() != qc.nrows() {
                return Err(Error::shape(
                    "G",
                    format!("shape ({n}, {}) (rows of A, size of Q)", qc.nrows()),
                    format!("shape ({}, {})", g.nrows(), g.ncols()),
                ));
            }
            check_finite_matrix("G", g)?;
            g * qc * g.transpose()
        }
        None => {
            if qc.nrows() != n {
                return Err(Error::shape(
                    "Q",
                    format!("shape ({n}, {n}) (the size of A, as G is the identity)"),
                    format!("shape ({}, {})", qc.nrows(), qc.ncols()),
                ));
            }
            qc.clone()
        }
    };
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(a * -dt));
    m.view_mut((0, n), (n, n)).copy_from(&(gq * dt));
    m.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * dt));
    let e = expm_unchecked(&m)?;
    let ad = e.view((n, n), (n, n)).transpose();
    let qd = &ad * e.view((0, n), (n, n));
    let qd = (&qd + qd.transpose()) * 0.5;
    Ok((ad, qd))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_closed_form() {
        // xdot = -k x + w: Qd = q (1 - e^{-2 k dt}) / (2 k).
        let (k, q, dt) = (0.7, 2.0, 0.3);
        let a = DMatrix::from_element(1, 1, -k);
        let qc = DMatrix::from_element(1, 1, q);
        let (ad, qd) = van_loan(&a, None, &qc, dt).unwrap();
        assert!((ad[(0, 0)] - (-k * dt).exp()).abs() < 1e-15);
        let want = q * (1.0 - (-2.0 * k * dt).exp()) / (2.0 * k);
        assert!((qd[(0, 0)] - want).abs() < 1e-14 * want);
    }

    #[test]
    fn double_integrator_closed_form() {
        // pdot = v, vdot = w: Qd = q [[dt^3/3, dt^2/2], [dt^2/2, dt]].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let g = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let qc = DMatrix::from_element(1, 1, 3.0);
        let dt = 0.2;
        let (_, qd) = van_loan(&a, Some(&g), &qc, dt).unwrap();
        let want =
            DMatrix::from_row_slice(2, 2, &[dt.powi(3) / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt])
                * 3.0;
        assert!((&qd - &want).norm() < 1e-14, "{qd}");
    }

    #[test]
    fn bad_covariances() {
        let a = DMatrix::from_element(2, 2, 0.0);
        let ns = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(van_loan(&a, None, &ns, 0.1).is_err());
        let neg = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert!(van_loan(&a, None, &neg, 0.1).is_err());
        let small = DMatrix::from_element(1, 1, 1.0);
        assert!(van_loan(&a, None, &small, 0.1).is_err());
    }
}
