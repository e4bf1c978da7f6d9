//! The extended Kalman filter predict step.
//!
//! `x^- = F(x, u, 0)`, `P^- = F_x P F_x^T + F_e Q F_e^T`, with `F_x = dF/dx` and
//! `F_e = L = dF/de` the exact Jacobians of the model's discrete step (dual numbers,
//! [`crate::jacobian`]) at `(x, u, e = 0)`, and `Q` the covariance of the disturbance `e`
//! over the step (for a discretized continuous white noise of intensity `Q_c`, use
//! [`crate::linear::van_loan()`] or `Q = Q_c / dt` for a disturbance held over the step).
//! For a linear model this is exactly the Kalman filter's `A P A^T + G Q G^T`.

use crate::error::{Error, Result};
use crate::filters::check_cov;
use crate::integrate::Integrator;
use crate::jacobian::{jacobian_workspace_len, jacobians, Target};
use crate::model::Model;
use crate::scalar::Dual8;

/// One EKF predict: writes `x_pred` (`nx`) and `p_pred` (`nx x nx`, row-major).
#[allow(clippy::too_many_arguments)]
pub fn ekf_predict<M: Model + ?Sized>(
    model: &M,
    integrator: Integrator,
    x: &[f64],
    p: &[f64],
    u: &[f64],
    dt: f64,
    q: &[f64],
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
            format!("({ne}, {ne}) (the covariance of the model's disturbance e, ne = {ne})"),
            format!("{} values", q.len()),
        ));
    }
    check_cov("P", p, nx)?;
    check_cov("Q", q, ne)?;
    model.check_state(x)?;
    model.check_input(u)?;
    let mut buf = vec![0.0; ne + nx * nx + nx * nu + nx * ne + nx * nx.max(ne)];
    let (e, rest) = buf.split_at_mut(ne);
    let (fx, rest) = rest.split_at_mut(nx * nx);
    let (fu, rest) = rest.split_at_mut(nx * nu);
    let (fe, tmp) = rest.split_at_mut(nx * ne);
    let mut dws = vec![Dual8::from(0.0); jacobian_workspace_len(nx, nu, ne)];
    jacobians(
        model,
        Target::Step(integrator),
        x,
        u,
        e,
        dt,
        x_pred,
        fx,
        fu,
        fe,
        &mut dws,
    );
    crate::validate::check_result("x_pred", x_pred)?;
    // P^- = Fx P Fx^T + Fe Q Fe^T, by rows: tmp = Fx P, then tmp Fx^T.
    sandwich(fx, p, nx, nx, tmp, p_pred, false);
    sandwich(fe, q, nx, ne, tmp, p_pred, true);
    // Exact symmetry.
    for i in 0..nx {
        for j in 0..i {
            let s = 0.5 * (p_pred[i * nx + j] + p_pred[j * nx + i]);
            p_pred[i * nx + j] = s;
            p_pred[j * nx + i] = s;
        }
    }
    crate::validate::check_result("x_pred", x_pred)?;
    crate::validate::check_result("P_pred", p_pred)
}

/// `out (+)= A C A^T` for `A` (`r x c`) and `C` (`c x c`); `tmp` holds `r x c`.
pub(crate) fn sandwich(
    a: &[f64],
    c: &[f64],
    r: usize,
    k: usize,
    tmp: &mut [f64],
    out: &mut [f64],
    add: bool,
) {
    for i in 0..r {
        for j in 0..k {
            let mut s = 0.0;
            for l in 0..k {
                s += a[i * k + l] * c[l * k + j];
            }
            tmp[i * k + j] = s;
        }
    }
    for i in 0..r {
        for j in 0..r {
            let mut s = 0.0;
            for l in 0..k {
                s += tmp[i * k + l] * a[j * k + l];
            }
            if add {
                out[i * r + j] += s;
            } else {
                out[i * r + j] = s;
            }
        }
    }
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
        let (x, u) = ([1.0, -1.0], [2.0]);
        let (mut xp, mut pp) = ([0.0; 2], [0.0; 4]);
        ekf_predict(
            &sys,
            Integrator::Euler,
            &x,
            p.transpose().as_slice(),
            &u,
            0.1,
            q.as_slice(),
            &mut xp,
            &mut pp,
        )
        .unwrap();
        let want = &a * &p * a.transpose() + &g * &q * g.transpose();
        for i in 0..2 {
            for j in 0..2 {
                assert!((pp[i * 2 + j] - want[(i, j)]).abs() < 1e-15);
            }
        }
        assert!((xp[0] - (1.0 - 0.1)).abs() < 1e-15);
    }
}
