//! Exact Jacobians of a model's discrete step by forward-mode dual numbers.
//!
//! The step `x_t = F(x, u, e)` is evaluated with [`Dual8`] scalars seeded along 8 of the
//! `nx + nu + ne` input directions at a time ("chunked" forward mode), so that
//! `F_x = dF/dx`, `F_u = dF/du` and `F_e = dF/de` are exact to rounding, from the same
//! code that computes the step. Finite differences are used only in tests, as an oracle.

use crate::integrate::Integrator;
use crate::model::{step, workspace_len, Model};
use crate::scalar::{Dual8, Real, CHUNK};
use nalgebra::Const;
use num_dual::Derivative;

/// Which function of `(x, u, e)` to differentiate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The discrete step `F(x, u, e)` over `dt` with an integrator.
    Step(Integrator),
    /// The continuous right-hand side `f(x, u, e)` (`dt` unused).
    Rhs,
}

/// Jacobians of `target` at `(x, u, e)`, written row-major into `fx` (`nx*nx`), `fu`
/// (`nx*nu`) and `fe` (`nx*ne`); the value itself goes to `value` (`nx`).
///
/// `dual_ws` is scratch space of [`jacobian_workspace_len`] dual numbers (reused between
/// calls to avoid allocation).
#[allow(clippy::too_many_arguments)]
pub fn jacobians<M: Model + ?Sized>(
    model: &M,
    target: Target,
    x: &[f64],
    u: &[f64],
    e: &[f64],
    dt: f64,
    value: &mut [f64],
    fx: &mut [f64],
    fu: &mut [f64],
    fe: &mut [f64],
    dual_ws: &mut [Dual8],
) {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    let ntot = nx + nu + ne;
    let (xd, rest) = dual_ws.split_at_mut(nx);
    let (ud, rest) = rest.split_at_mut(nu);
    let (ed, rest) = rest.split_at_mut(ne);
    let (outd, ws) = rest.split_at_mut(nx);
    let chunks = ntot.div_ceil(CHUNK).max(1);
    for c in 0..chunks {
        let lo = c * CHUNK;
        let seed = |v: f64, j: usize| -> Dual8 {
            if j >= lo && j < lo + CHUNK {
                Dual8::new(
                    v,
                    Derivative::derivative_generic(Const::<CHUNK>, Const::<1>, j - lo),
                )
            } else {
                Dual8::c(v)
            }
        };
        for i in 0..nx {
            xd[i] = seed(x[i], i);
        }
        for i in 0..nu {
            ud[i] = seed(u[i], nx + i);
        }
        for i in 0..ne {
            ed[i] = seed(e[i], nx + nu + i);
        }
        match target {
            Target::Step(integ) => step(model, integ, xd, ud, ed, Dual8::c(dt), outd, ws),
            Target::Rhs => crate::integrate::rhs(model, xd, ud, ed, outd),
        }
        for (r, o) in outd.iter().enumerate() {
            if c == 0 {
                value[r] = o.re;
            }
            let der = o.eps.unwrap_generic(Const::<CHUNK>, Const::<1>);
            for k in 0..CHUNK {
                let j = lo + k;
                if j >= ntot {
                    break;
                }
                let d = der[k];
                if j < nx {
                    fx[r * nx + j] = d;
                } else if j < nx + nu {
                    fu[r * nu + (j - nx)] = d;
                } else {
                    fe[r * ne + (j - nx - nu)] = d;
                }
            }
        }
    }
}

/// Dual scratch length for [`jacobians`].
pub fn jacobian_workspace_len(nx: usize, nu: usize, ne: usize) -> usize {
    2 * nx + nu + ne + workspace_len(nx, nu)
}

/// The next state and the exact Jacobians of one discrete step, as nalgebra matrices.
#[derive(Clone, Debug, PartialEq)]
pub struct StepJacobians {
    /// `x_t = F(x, u, e)`.
    pub x_next: nalgebra::DVector<f64>,
    /// `dF/dx`, `nx x nx`.
    pub fx: nalgebra::DMatrix<f64>,
    /// `dF/du`, `nx x nu`.
    pub fu: nalgebra::DMatrix<f64>,
    /// `dF/de`, `nx x ne`.
    pub fe: nalgebra::DMatrix<f64>,
}

/// Convenience form of [`jacobians`] for one step (allocates its results; checks sizes
/// and finiteness).
pub fn step_jacobians<M: Model + ?Sized>(
    model: &M,
    integrator: Integrator,
    x: &[f64],
    u: &[f64],
    e: &[f64],
    dt: f64,
) -> crate::error::Result<StepJacobians> {
    use crate::error::{check_finite, check_len};
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    check_len("x", x, nx)?;
    check_len("u", u, nu)?;
    check_len("e", e, ne)?;
    check_finite("x", x)?;
    check_finite("u", u)?;
    check_finite("e", e)?;
    check_finite("dt", &[dt])?;
    model.check_state(x)?;
    model.check_input(u)?;
    let mut value = vec![0.0; nx];
    let (mut fx, mut fu, mut fe) = (vec![0.0; nx * nx], vec![0.0; nx * nu], vec![0.0; nx * ne]);
    let mut ws = vec![Dual8::from(0.0); jacobian_workspace_len(nx, nu, ne)];
    jacobians(
        model,
        Target::Step(integrator),
        x,
        u,
        e,
        dt,
        &mut value,
        &mut fx,
        &mut fu,
        &mut fe,
        &mut ws,
    );
    Ok(StepJacobians {
        x_next: nalgebra::DVector::from_vec(value),
        fx: nalgebra::DMatrix::from_row_slice(nx, nx, &fx),
        fu: nalgebra::DMatrix::from_row_slice(nx, nu, &fu),
        fe: nalgebra::DMatrix::from_row_slice(nx, ne, &fe),
    })
}
