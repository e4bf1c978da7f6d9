//! The unscented Kalman filter predict step, augmented with the disturbance.
//!
//! The augmented state `z = [x; e]` (`n = nx + ne`) has mean `[x; 0]` and covariance
//! `blockdiag(P, Q)`. With the scaled unscented transform (Julier 2002; Wan and van der
//! Merwe, "The unscented Kalman filter for nonlinear estimation", 2000):
//! `lambda = alpha^2 (n + kappa) - n`, sigma points `z_0 = mean`,
//! `z_{+-i} = mean +- sqrt(n + lambda) S_i` (`S S^T = blockdiag(P, Q)`, `S_i` its columns),
//! weights `Wm_0 = lambda / (n + lambda)`, `Wc_0 = Wm_0 + 1 - alpha^2 + beta`,
//! `W_i = 1 / (2 (n + lambda))`. Each point goes through the step `F(x_i, u, e_i)`;
//! `x^- = sum Wm_i F_i`, `P^- = sum Wc_i (F_i - x^-)(F_i - x^-)^T`.
//!
//! Defaults: `alpha = 1`, `beta = 2`, `kappa = 0` (so `lambda = 0` and every weight is
//! non-negative; `beta = 2` is optimal for Gaussian priors). Smaller `alpha` (e.g.
//! `1e-3`, Wan–van der Merwe) tightens the points around the mean at the price of a
//! negative `Wc_0`. Headings are averaged as real numbers (no wrapping): keep the spread
//! of angles well below `pi`.

use crate::error::{Error, Result};
use crate::filters::check_cov;
use crate::integrate::Integrator;
use crate::model::{step, workspace_len, Model};

/// The scaling parameters of the unscented transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UkfParams {
    /// Spread of the sigma points (`0 < alpha <= 1`).
    pub alpha: f64,
    /// Prior knowledge of the distribution (2 for Gaussians).
    pub beta: f64,
    /// Secondary scaling (`n + kappa > 0`).
    pub kappa: f64,
}

impl Default for UkfParams {
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 2.0,
            kappa: 0.0,
        }
    }
}

/// One UKF predict: writes `x_pred` (`nx`) and `p_pred` (`nx x nx`).
#[allow(clippy::too_many_arguments)]
pub fn ukf_predict<M: Model + ?Sized>(
    model: &M,
    integrator: Integrator,
    x: &[f64],
    p: &[f64],
    u: &[f64],
    dt: f64,
    q: &[f64],
    params: UkfParams,
    x_pred: &mut [f64],
    p_pred: &mut [f64],
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    crate::validate::check_step_row(model, x, u, dt)?;
    if p.len() != nx * nx {
        return Err(Error::shape(
            "P",
            format!("({nx}, {nx})"),
            format!("{} values", p.len()),
        ));
    }
    if q.len() != ne * ne {
        return Err(Error::shape(
            "Q",
            format!("({ne}, {ne})"),
            format!("{} values", q.len()),
        ));
    }
    let n = nx + ne;
    let UkfParams { alpha, beta, kappa } = params;
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(Error::invalid(
            "alpha",
            format!("expected a finite value > 0, got {alpha}"),
        ));
    }
    if !beta.is_finite() {
        return Err(Error::invalid(
            "beta",
            format!("expected a finite value, got {beta}"),
        ));
    }
    let lambda = alpha * alpha * (n as f64 + kappa) - n as f64;
    if !(kappa.is_finite() && n as f64 + lambda > 0.0) {
        return Err(Error::invalid(
            "kappa",
            format!("expected n + kappa > 0 (n = nx + ne = {n}), got kappa = {kappa}"),
        ));
    }
    let sp = check_cov("P", p, nx)?;
    let sq = check_cov("Q", q, ne)?;
    model.check_state(x)?;
    model.check_input(u)?;
    let scale = (n as f64 + lambda).sqrt();
    let wm0 = lambda / (n as f64 + lambda);
    let wc0 = wm0 + 1.0 - alpha * alpha + beta;
    let wi = 0.5 / (n as f64 + lambda);
    let npts = 2 * n + 1;
    let mut ys = vec![0.0; npts * nx];
    let mut xi = vec![0.0; nx];
    let mut ei = vec![0.0; ne];
    let mut ws = vec![0.0; workspace_len(nx, nu)];
    let (fp, fq) = (sp.factor(), sq.factor());
    for k in 0..npts {
        xi.copy_from_slice(x);
        ei.fill(0.0);
        if k > 0 {
            let (col, sign) = ((k - 1) % n, if k <= n { scale } else { -scale });
            if col < nx {
                for r in 0..nx {
                    xi[r] += sign * fp[r * nx + col];
                }
            } else {
                let c = col - nx;
                for r in 0..ne {
                    ei[r] += sign * fq[r * ne + c];
                }
            }
        }
        step(
            model,
            integrator,
            &xi,
            u,
            &ei,
            dt,
            &mut ys[k * nx..(k + 1) * nx],
            &mut ws,
        );
    }
    crate::validate::check_result("sigma points", &ys)?;
    for r in 0..nx {
        let mut s = wm0 * ys[r];
        for k in 1..npts {
            s += wi * ys[k * nx + r];
        }
        x_pred[r] = s;
    }
    p_pred.fill(0.0);
    for k in 0..npts {
        let w = if k == 0 { wc0 } else { wi };
        let y = &ys[k * nx..(k + 1) * nx];
        for i in 0..nx {
            let di = y[i] - x_pred[i];
            for j in 0..=i {
                p_pred[i * nx + j] += w * di * (y[j] - x_pred[j]);
            }
        }
    }
    for i in 0..nx {
        for j in 0..i {
            p_pred[j * nx + i] = p_pred[i * nx + j];
        }
    }
    crate::validate::check_result("x_pred", x_pred)?;
    crate::validate::check_result("P_pred", p_pred)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::{LinearSystem, Time};
    use nalgebra::DMatrix;

    #[test]
    fn linear_model_is_the_kalman_formula() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, -0.2, 0.9]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 0.1]);
        let g = DMatrix::from_row_slice(2, 1, &[0.05, 1.0]);
        let sys = LinearSystem::new(&a, &b, Some(&g), Time::Discrete { dt: 0.1 }).unwrap();
        let p = DMatrix::from_row_slice(2, 2, &[0.5, 0.1, 0.1, 0.3]);
        let q = DMatrix::from_row_slice(1, 1, &[0.04]);
        for params in [
            UkfParams::default(),
            UkfParams {
                alpha: 1e-3,
                beta: 2.0,
                kappa: 0.0,
            },
        ] {
            let (mut xp, mut pp) = ([0.0; 2], [0.0; 4]);
            ukf_predict(
                &sys,
                Integrator::Euler,
                &[1.0, -1.0],
                p.as_slice(),
                &[2.0],
                0.1,
                q.as_slice(),
                params,
                &mut xp,
                &mut pp,
            )
            .unwrap();
            let want = &a * &p * a.transpose() + &g * &q * g.transpose();
            for i in 0..2 {
                for j in 0..2 {
                    assert!((pp[i * 2 + j] - want[(i, j)]).abs() < 1e-9, "{pp:?} {want}");
                }
            }
            assert!((xp[0] - 0.9).abs() < 1e-9);
        }
    }
}
