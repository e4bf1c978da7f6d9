//! Log-densities `ln p(x_t | x_{t-1}, u_t)` of the catalogue's models.
//!
//! **Additive Gaussian noise** `x_t = F(x_{t-1}, u_t, 0) + eps`, `eps ~ N(0, R)`:
//! `ln p = ln N(x_t - F(x_{t-1}, u_t, 0); 0, R)`, evaluated with the Cholesky factor
//! `R = L L^T` (a triangular solve, never an inverse; `ln det R = 2 sum ln L_ii`), which
//! is accurate for ill-conditioned `R`. A covariance whose Cholesky pivots fall below
//! [`PIVOT_FLOOR`] times its largest diagonal element is *singular* for this purpose
//! (the noise lives on a subspace and has no density on `R^nx`) and is reported as
//! [`Error::Singular`] instead of producing meaningless huge numbers. The residual is
//! taken component-wise, without angle wrapping (the additive model is a Gaussian on
//! `R^nx`).
//!
//! **Disturbance noise** `x_t = F(x_{t-1}, u_t, e)`, `e ~ N(0, Q)`: the density of `x_t`
//! exists only where `e -> F(x, u, e)` is a bijection onto a neighbourhood, which needs
//! `ne == nx` and a non-singular `F_e`. Then `e` is recovered by Newton's method on
//! `F(x, u, e) = x_t` (exact Jacobians from [`crate::jacobian`]) and
//! `ln p = ln N(e; 0, Q) - ln |det F_e|` (change of variables). For `ne < nx` (the
//! unicycle's `[e_v, e_th]` drives three states; the pendulum's torque enters only the
//! velocity row, so with explicit Euler the angle row is deterministic) the distribution
//! of `x_t` is concentrated on a lower-dimensional set and has no density on `R^nx`; for
//! `ne > nx` (the mecanum's four wheel disturbances for three states) the density exists
//! but needs `ne - nx` dimensions integrated out, which is not implemented. Both are
//! [`Error::Unsupported`] naming the model. Supported: e.g. the omnidirectional robot
//! (three wheel disturbances, three states) and linear systems with a square `G`.

use crate::batch::Rows;
use crate::batch::{self, work};
use crate::error::{check_finite, Error, Result};
use crate::integrate::Integrator;
use crate::jacobian::{jacobian_workspace_len, jacobians, Target};
use crate::model::{step, workspace_len, Model};
use crate::noise::Gaussian;
use crate::scalar::Dual8;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Relative floor on the squared Cholesky pivots: below `PIVOT_FLOOR * max_i C_ii` the
/// covariance counts as singular (condition number beyond ~1e14).
pub const PIVOT_FLOOR: f64 = 1e-14;

/// A Gaussian `N(0, C)` prepared for density evaluation (Cholesky factor, log
/// normalizer).
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianDensity {
    dim: usize,
    /// Row-major lower-triangular `L`, `L L^T = C`.
    l: Vec<f64>,
    /// `d/2 ln(2 pi) + 1/2 ln det C`.
    log_norm: f64,
}

impl GaussianDensity {
    /// From a row-major `dim x dim` symmetric positive-definite covariance (validated as
    /// [`Gaussian::new`]; singular ones are an [`Error::Singular`] naming `arg`).
    pub fn new(arg: &str, cov: &[f64], dim: usize) -> Result<Self> {
        Gaussian::new(arg, cov, dim)?;
        let maxd = (0..dim).fold(0.0f64, |m, i| m.max(cov[i * dim + i]));
        let singular = || {
            Error::Singular(format!(
                "{arg}: the covariance is singular (or numerically so: a Cholesky pivot is \
                 below {PIVOT_FLOOR:e} x its largest variance), so N(0, C) has no density \
                 on R^{dim}; give a positive-definite covariance"
            ))
        };
        if dim > 0 && maxd <= 0.0 {
            return Err(singular());
        }
        let c = DMatrix::from_row_slice(dim, dim, cov);
        let ch = c.cholesky().ok_or_else(singular)?;
        let lm = ch.l();
        let mut l = vec![0.0; dim * dim];
        let mut half_logdet = 0.0;
        for i in 0..dim {
            let p = lm[(i, i)];
            if p.is_nan() || p * p <= PIVOT_FLOOR * maxd {
                return Err(singular());
            }
            half_logdet += p.ln();
            for j in 0..=i {
                l[i * dim + j] = lm[(i, j)];
            }
        }
        Ok(Self {
            dim,
            l,
            log_norm: 0.5 * dim as f64 * (2.0 * PI).ln() + half_logdet,
        })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// `ln N(r; 0, C)`; `z` (length `dim`) is scratch.
    #[inline]
    pub fn log_pdf(&self, r: &[f64], z: &mut [f64]) -> f64 {
        let d = self.dim;
        let mut q = 0.0;
        for i in 0..d {
            let row = &self.l[i * d..i * d + i];
            let mut s = r[i];
            for j in 0..i {
                s -= row[j] * z[j];
            }
            let zi = s / self.l[i * d + i];
            z[i] = zi;
            q += zi * zi;
        }
        -0.5 * q - self.log_norm
    }
}

fn check_common<M: Model>(
    model: &M,
    x_next: &Rows,
    x: &Rows,
    u: &Rows,
    n: usize,
    dt: f64,
    out: &[f64],
) -> Result<()> {
    let (nx, nu) = (model.nx(), model.nu());
    crate::validate::check_model_dt(model, dt)?;
    x_next.check_len("x_next", n, nx)?;
    x.check_len("x", n, nx)?;
    u.check_len("u", n, nu)?;
    if out.len() != n {
        return Err(Error::shape(
            "out",
            format!("{n} values"),
            format!("{}", out.len()),
        ));
    }
    Ok(())
}

/// `out[i] = ln N(x_next_i - F(x_i, u_i, 0); 0, R)` for `n` particles (each of
/// `x_next`, `x`, `u` shared or per particle).
#[allow(clippy::too_many_arguments)]
pub fn log_density_additive<M: Model>(
    model: &M,
    integrator: Integrator,
    x_next: Rows,
    x: Rows,
    u: Rows,
    n: usize,
    dt: f64,
    noise: &GaussianDensity,
    out: &mut [f64],
) -> Result<()> {
    check_common(model, &x_next, &x, &u, n, dt, out)?;
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    if noise.dim() != nx {
        return Err(Error::shape(
            "noise",
            format!("an additive covariance of dimension nx = {nx}"),
            format!("dimension {}", noise.dim()),
        ));
    }
    let e = vec![0.0; ne];
    let wlen = workspace_len(nx, nu);
    let init = || vec![0.0; wlen + 2 * nx];
    let run = |ws: &mut Vec<f64>, (i, o): (usize, &mut f64)| {
        let (w, rest) = ws.split_at_mut(wlen);
        let (f, z) = rest.split_at_mut(nx);
        step(model, integrator, x.row(i, nx), u.row(i, nu), &e, dt, f, w);
        for (fi, xn) in f.iter_mut().zip(x_next.row(i, nx)) {
            *fi = xn - *fi;
        }
        *o = noise.log_pdf(f, z);
    };
    batch::for_each_row(&work::SAMPLE, n, out, 1, init, |ws, i, o| {
        run(ws, (i, &mut o[0]));
        Ok(())
    })?;
    crate::validate::check_log_result("log_density", out)
}

/// Newton iterations for recovering `e` from `x_t`.
const NEWTON_MAX: usize = 50;

/// `out[i] = ln p(x_next_i | x_i, u_i)` under disturbance noise `e ~ N(0, Q)`, by the
/// change of variables (see the module docs). Needs `ne == nx`; otherwise
/// [`Error::Unsupported`] naming the model. A state that no disturbance reaches (Newton
/// does not converge, or `F_e` is singular there) gets `-inf` when `F_e` is non-singular
/// elsewhere; a singular `F_e` at the recovered `e` is an [`Error::Singular`].
#[allow(clippy::too_many_arguments)]
pub fn log_density_disturbance<M: Model>(
    model: &M,
    integrator: Integrator,
    x_next: Rows,
    x: Rows,
    u: Rows,
    n: usize,
    dt: f64,
    noise: &GaussianDensity,
    out: &mut [f64],
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    if ne != nx {
        let why = match model.name() {
            "pendulum" => " (its torque disturbance enters only the velocity row, so the angle \
                           row of x_t is not spread by e)"
                .to_string(),
            _ => String::new(),
        };
        let what = if ne < nx {
            format!("x_t lies on a lower-dimensional set and has no density on R^{nx}")
        } else {
            format!(
                "the map is not injective, and the density would need {} disturbance \
                 dimension(s) integrated out, which is not implemented",
                ne - nx
            )
        };
        return Err(Error::Unsupported(format!(
            "{}: the density of x_t under disturbance noise needs e -> F(x, u, e) to be \
             invertible, but the model has ne = {ne} disturbances for nx = {nx} states{why}: \
             {what}. Use additive noise (motioncore.noise.Additive) for a density",
            model.name()
        )));
    }
    check_common(model, &x_next, &x, &u, n, dt, out)?;
    if noise.dim() != ne {
        return Err(Error::shape(
            "noise",
            format!("a disturbance covariance of dimension ne = {ne}"),
            format!("dimension {}", noise.dim()),
        ));
    }
    let name = model.name();
    let djl = jacobian_workspace_len(nx, nu, ne);
    let init = || {
        (
            vec![Dual8::from(0.0); djl],
            vec![0.0; 2 * nx + nx * nx + nx * nu + nx * ne + ne],
        )
    };
    let run = |ws: &mut (Vec<Dual8>, Vec<f64>), (i, o): (usize, &mut f64)| -> Result<()> {
        let (dws, fws) = ws;
        let (f, rest) = fws.split_at_mut(nx);
        let (z, rest) = rest.split_at_mut(nx);
        let (fx, rest) = rest.split_at_mut(nx * nx);
        let (fu, rest) = rest.split_at_mut(nx * nu);
        let (fe, e) = rest.split_at_mut(nx * ne);
        let (xi, ui, xn) = (x.row(i, nx), u.row(i, nu), x_next.row(i, nx));
        e.fill(0.0);
        let mut logdet = f64::NAN;
        let mut converged = false;
        for _ in 0..NEWTON_MAX {
            jacobians(
                model,
                Target::Step(integrator),
                xi,
                ui,
                e,
                dt,
                f,
                fx,
                fu,
                fe,
                dws,
            );
            let j = DMatrix::from_row_slice(nx, ne, fe);
            let lu = j.lu();
            let det = lu.determinant();
            if !(det.is_finite() && det != 0.0) {
                return Err(Error::Singular(format!(
                    "{name}: dF/de is singular at particle {i}, so the change of variables \
                     e -> x_t is not invertible there"
                )));
            }
            logdet = det.abs().ln();
            let r = nalgebra::DVector::from_iterator(nx, f.iter().zip(xn).map(|(a, b)| a - b));
            let scale = 1.0 + xn.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let res = r.amax();
            if res <= 1e-13 * scale {
                converged = true;
                break;
            }
            let Some(de) = lu.solve(&r) else {
                return Err(Error::Singular(format!("{name}: dF/de is singular")));
            };
            for (ek, d) in e.iter_mut().zip(de.iter()) {
                *ek -= d;
            }
            if !e.iter().all(|v| v.is_finite()) {
                break;
            }
        }
        *o = if converged {
            noise.log_pdf(e, z) - logdet
        } else {
            f64::NEG_INFINITY
        };
        Ok(())
    };
    batch::for_each_row(&work::NEWTON_DENSITY, n, out, 1, init, |ws, i, o| {
        run(ws, (i, &mut o[0]))
    })?;
    crate::validate::check_log_result("log_density", out)
}

/// A covariance with its density, checked for `dim`.
pub fn density_of(arg: &str, cov: &[f64], dim: usize) -> Result<GaussianDensity> {
    check_finite(arg, cov)?;
    GaussianDensity::new(arg, cov, dim)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::LinearSystem;
    use crate::models::Unicycle;

    #[test]
    fn gaussian_log_pdf_closed_form() {
        let c = [2.0, 0.3, 0.3, 0.5];
        let g = GaussianDensity::new("c", &c, 2).unwrap();
        let r = [0.4, -0.7];
        let det: f64 = 2.0 * 0.5 - 0.09;
        let inv = [0.5 / det, -0.3 / det, -0.3 / det, 2.0 / det];
        let q = r[0] * (inv[0] * r[0] + inv[1] * r[1]) + r[1] * (inv[2] * r[0] + inv[3] * r[1]);
        let want = -0.5 * q - (2.0 * PI).ln() - 0.5 * det.ln();
        let mut z = [0.0; 2];
        assert!((g.log_pdf(&r, &mut z) - want).abs() < 1e-14);
        // Ill-conditioned but regular: still exact.
        let c = [1.0, 0.0, 0.0, 1e-12];
        let g = GaussianDensity::new("c", &c, 2).unwrap();
        let want = -0.5 * (0.25 + 1e-14 / 1e-12) - (2.0 * PI).ln() - 0.5 * 1e-12f64.ln();
        assert!((g.log_pdf(&[0.5, 1e-7], &mut z) - want).abs() < 1e-12);
        // Singular: reported.
        let e = GaussianDensity::new("c", &[1.0, 1.0, 1.0, 1.0], 2).unwrap_err();
        assert!(matches!(e, Error::Singular(_)), "{e}");
    }

    #[test]
    fn additive_unicycle_and_unsupported_disturbance() {
        let g = GaussianDensity::new("R", &[0.01, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.03], 3)
            .unwrap();
        let x = [0.0, 0.0, 0.5];
        let u = [1.0, 0.2];
        let xn = [0.1, 0.06, 0.53];
        let mut out = [0.0];
        let integ = Integrator::Euler;
        log_density_additive(
            &Unicycle,
            integ,
            Rows::Shared(&xn),
            Rows::Shared(&x),
            Rows::Shared(&u),
            1,
            0.1,
            &g,
            &mut out,
        )
        .unwrap();
        let f = [0.1 * 0.5f64.cos(), 0.1 * 0.5f64.sin(), 0.52];
        let r: Vec<f64> = (0..3).map(|i| xn[i] - f[i]).collect();
        let want = -0.5 * (r[0] * r[0] / 0.01 + r[1] * r[1] / 0.02 + r[2] * r[2] / 0.03)
            - 1.5 * (2.0 * PI).ln()
            - 0.5 * (0.01f64 * 0.02 * 0.03).ln();
        assert!((out[0] - want).abs() < 1e-12);
        let q = GaussianDensity::new("Q", &[0.01, 0.0, 0.0, 0.01], 2).unwrap();
        let e = log_density_disturbance(
            &Unicycle,
            integ,
            Rows::Shared(&xn),
            Rows::Shared(&x),
            Rows::Shared(&u),
            1,
            0.1,
            &q,
            &mut out,
        )
        .unwrap_err();
        assert!(
            matches!(e, Error::Unsupported(ref m) if m.starts_with("unicycle")),
            "{e}"
        );
    }

    #[test]
    fn disturbance_linear_change_of_variables() {
        // x_t = A x + B u + G e (discrete), G invertible: ln N(G^-1 r; Q) - ln|det G|.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 0.9]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 0.1]);
        let gm = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.0, 1.5]);
        let sys = LinearSystem::new(&a, &b, Some(&gm), crate::linear::Time::Discrete { dt: 0.1 })
            .unwrap();
        let q = GaussianDensity::new("Q", &[0.3, 0.1, 0.1, 0.2], 2).unwrap();
        let (x, u, xn) = ([0.2, -0.1], [0.5], [0.3, 0.2]);
        let mut out = [0.0];
        log_density_disturbance(
            &sys,
            Integrator::Euler,
            Rows::Shared(&xn),
            Rows::Shared(&x),
            Rows::Shared(&u),
            1,
            0.1,
            &q,
            &mut out,
        )
        .unwrap();
        let f =
            &a * nalgebra::DVector::from_row_slice(&x) + &b * nalgebra::DVector::from_row_slice(&u);
        let r = nalgebra::DVector::from_row_slice(&xn) - f;
        let e = gm.clone().lu().solve(&r).unwrap();
        let mut z = [0.0; 2];
        let want = q.log_pdf(e.as_slice(), &mut z) - gm.determinant().abs().ln();
        assert!((out[0] - want).abs() < 1e-12, "{} vs {want}", out[0]);
    }
}
