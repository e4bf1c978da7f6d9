//! Adaptive Dormand–Prince 5(4) integration of whole trajectories (the method of
//! `ode45` and of `scipy.integrate.solve_ivp(method="RK45")`).
//!
//! - Seven-stage embedded pair with the FSAL property (six right-hand-side evaluations
//!   per step), fifth-order solution, fourth-order error estimate
//!   (Dormand and Prince 1980; Hairer, Nørsett and Wanner, *Solving ODEs I*, II.5).
//! - Error norm `err = rms(h Σ eᵢ kᵢ / (atol + rtol max(|y|, |y_new|)))`; a step is
//!   accepted when `err ≤ 1`.
//! - Step-size control: `h_new = h / fac` with `fac = err^{0.2 - 0.75 β} / err_old^β / 0.9`
//!   (safety 0.9), clamped so that `0.2 ≤ h_new / h ≤ 10`; after a rejection the step
//!   does not grow. `β = 0` (the default, [`Options::beta`]) is the classic controller
//!   (as scipy's RK45); `β = 0.04` is Hairer's PI controller of `DOPRI5`, smoother but
//!   not fewer steps on smooth problems.
//! - Initial step: Hairer's algorithm (`HINIT`, also scipy's `select_initial_step`).
//! - Dense output: the 4th-order continuous extension of Dormand and Prince (Hairer's
//!   `CONTD5`), evaluated at the requested output times, so output times do not
//!   constrain the steps.
//!
//! The inputs `u` are held constant over the whole span and the disturbance is zero;
//! the integration runs forward (`t_end > t_0`). Errors (never hangs or panics): bad
//! tolerances, a bad span, output times not strictly increasing or outside the span,
//! more than `max_steps` steps, a step size that underflows, a non-finite state, and
//! models given in discrete time.

use crate::error::{check_finite, check_len, Error, Result};
use crate::model::Model;

// The nodes c_i are not needed: the models are autonomous (f has no explicit t).
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;

/// Tolerances and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance (`>= 0`).
    pub rtol: f64,
    /// Absolute tolerance (`>= 0`; not both zero).
    pub atol: f64,
    /// Maximum number of steps (accepted and rejected) before giving up.
    pub max_steps: usize,
    /// Largest step (default: the whole span).
    pub max_step: f64,
    /// First step (default: chosen by Hairer's algorithm).
    pub first_step: Option<f64>,
    /// PI step-control weight `β` in `[0, 0.2)`: 0 (default) classic, 0.04 Hairer's.
    pub beta: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 100_000,
            max_step: f64::INFINITY,
            first_step: None,
            beta: 0.0,
        }
    }
}

impl Options {
    fn check(&self) -> Result<()> {
        for (name, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("expected a finite value >= 0, got {v}"),
                ));
            }
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return Err(Error::invalid("rtol", "rtol and atol cannot both be zero"));
        }
        if self.rtol > 0.0 && self.rtol < 100.0 * f64::EPSILON && self.atol == 0.0 {
            return Err(Error::invalid(
                "rtol",
                format!(
                    "expected >= 100 eps = {:e} (or an atol > 0), got {}",
                    100.0 * f64::EPSILON,
                    self.rtol
                ),
            ));
        }
        if !(0.0..0.2).contains(&self.beta) {
            return Err(Error::invalid(
                "beta",
                format!("expected a value in [0, 0.2), got {}", self.beta),
            ));
        }
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", "expected at least 1"));
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(Error::invalid(
                "max_step",
                format!("expected > 0, got {}", self.max_step),
            ));
        }
        if let Some(h) = self.first_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(Error::invalid(
                    "first_step",
                    format!("expected a finite value > 0, got {h}"),
                ));
            }
        }
        Ok(())
    }
}

/// Counts of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub n_steps: usize,
    /// Rejected steps.
    pub n_rejected: usize,
    /// Right-hand-side evaluations.
    pub n_rhs: usize,
}

/// A trajectory: times, states (`len(t) x nx`, row-major) and counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Solution {
    /// Output times.
    pub t: Vec<f64>,
    /// States at the output times, row-major.
    pub x: Vec<f64>,
    /// Counts.
    pub stats: Stats,
}

/// Check a span and output times.
pub fn check_times(t_span: (f64, f64), t_eval: Option<&[f64]>) -> Result<()> {
    let (t0, t1) = t_span;
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(Error::invalid(
            "t_span",
            format!("expected finite (t0, t1) with t1 > t0, got ({t0}, {t1})"),
        ));
    }
    if let Some(te) = t_eval {
        check_finite("t_eval", te)?;
        if let Some(i) = (1..te.len()).find(|&i| te[i] <= te[i - 1]) {
            return Err(Error::invalid(
                "t_eval",
                format!(
                    "expected strictly increasing times, got t_eval[{}] = {} after t_eval[{}] = {}",
                    i,
                    te[i],
                    i - 1,
                    te[i - 1]
                ),
            ));
        }
        if let (Some(&a), Some(&b)) = (te.first(), te.last()) {
            if a < t0 || b > t1 {
                return Err(Error::invalid(
                    "t_eval",
                    format!("expected times within t_span = ({t0}, {t1}), got [{a}, {b}]"),
                ));
            }
        }
    }
    Ok(())
}

/// Scratch of one integration in one allocation: the stages `k1..k7`, `y`, `y_new`, a
/// stage state, the 5 dense-output coefficients (each `nx`), and the zero disturbance.
struct Work {
    buf: Vec<f64>,
}

impl Work {
    fn new(nx: usize, ne: usize) -> Self {
        Self {
            buf: vec![0.0; 15 * nx + ne],
        }
    }
}

#[inline]
fn rms_scaled(v: impl Iterator<Item = (f64, f64)>, n: usize) -> f64 {
    let s: f64 = v.map(|(a, sc)| (a / sc) * (a / sc)).sum();
    (s / n.max(1) as f64).sqrt()
}

/// Integrate one trajectory of `model` from `x0` over `t_span` with inputs `u` held
/// constant. Without `t_eval`, the output is the state at every accepted step (and at
/// `t0`); with `t_eval`, at those times only (dense output).
pub fn solve<M: Model + ?Sized>(
    model: &M,
    x0: &[f64],
    u: &[f64],
    t_span: (f64, f64),
    t_eval: Option<&[f64]>,
    opts: &Options,
) -> Result<Solution> {
    let (nx, nu) = (model.nx(), model.nu());
    opts.check()?;
    check_times(t_span, t_eval)?;
    check_len("x0", x0, nx)?;
    check_len("u", u, nu)?;
    check_finite("x0", x0)?;
    check_finite("u", u)?;
    model.check_state(x0)?;
    model.check_input(u)?;
    if crate::linear::linearize::is_discrete(model) {
        return Err(Error::invalid(
            "model",
            format!(
                "{} is given in discrete time; adaptive integration needs a continuous model",
                model.name()
            ),
        ));
    }
    let mut sol = Solution::default();
    let mut w = Work::new(nx, model.ne());
    integrate(model, x0, u, t_span, t_eval, opts, &mut w, &mut sol)?;
    Ok(sol)
}

#[allow(clippy::too_many_arguments)]
fn integrate<M: Model + ?Sized>(
    model: &M,
    x0: &[f64],
    u: &[f64],
    t_span: (f64, f64),
    t_eval: Option<&[f64]>,
    opts: &Options,
    w: &mut Work,
    sol: &mut Solution,
) -> Result<()> {
    let nx = model.nx();
    let (t0, t1) = t_span;
    let (rtol, atol) = (opts.rtol, opts.atol);
    let hmax = opts.max_step.min(t1 - t0);
    let mut stats = Stats::default();
    sol.t.clear();
    sol.x.clear();
    if let Some(te) = t_eval {
        sol.t.reserve(te.len());
        sol.x.reserve(te.len() * nx);
    }
    let (vecs, e) = w.buf.split_at_mut(15 * nx);
    let e: &[f64] = e;
    let (mut k1, r) = vecs.split_at_mut(nx);
    let (k2, r) = r.split_at_mut(nx);
    let (k3, r) = r.split_at_mut(nx);
    let (k4, r) = r.split_at_mut(nx);
    let (k5, r) = r.split_at_mut(nx);
    let (k6, r) = r.split_at_mut(nx);
    let (mut k7, r) = r.split_at_mut(nx);
    let (mut y, r) = r.split_at_mut(nx);
    let (mut ynew, r) = r.split_at_mut(nx);
    let (yt, r) = r.split_at_mut(nx);
    let (r0, r) = r.split_at_mut(nx);
    let (r1, r) = r.split_at_mut(nx);
    let (r2, r) = r.split_at_mut(nx);
    let (r3, r4) = r.split_at_mut(nx);
    let rc = [r0, r1, r2, r3, r4];
    y.copy_from_slice(x0);
    let f = |x: &[f64], out: &mut [f64], st: &mut Stats| {
        super::rhs(model, x, u, e, out);
        st.n_rhs += 1;
    };
    f(y, k1, &mut stats);
    let mut next_eval = 0usize;
    match t_eval {
        None => {
            sol.t.push(t0);
            sol.x.extend_from_slice(y);
        }
        Some(te) => {
            while next_eval < te.len() && te[next_eval] <= t0 {
                sol.t.push(te[next_eval]);
                sol.x.extend_from_slice(y);
                next_eval += 1;
            }
        }
    }
    // Initial step (Hairer's HINIT).
    let mut h = match opts.first_step {
        Some(h) => h.min(hmax),
        None => {
            let sk = |i: usize, yv: f64| atol + rtol * yv.abs().max(x0[i].abs());
            let d0 = rms_scaled((0..nx).map(|i| (y[i], sk(i, y[i]))), nx);
            let d1 = rms_scaled((0..nx).map(|i| (k1[i], sk(i, y[i]))), nx);
            let h0 = if d0 < 1e-5 || d1 < 1e-5 {
                1e-6
            } else {
                0.01 * d0 / d1
            };
            let h0 = h0.min(hmax);
            for i in 0..nx {
                yt[i] = y[i] + h0 * k1[i];
            }
            f(yt, k2, &mut stats);
            let d2 = rms_scaled((0..nx).map(|i| (k2[i] - k1[i], sk(i, y[i]))), nx) / h0;
            let dm = d1.max(d2);
            let h1 = if dm <= 1e-15 {
                (h0 * 1e-3).max(1e-6)
            } else {
                (0.01 / dm).powf(0.2)
            };
            (100.0 * h0).min(h1).min(hmax)
        }
    };
    let mut t = t0;
    let mut err_old: f64 = 1e-4;
    let mut rejected = false;
    let beta = opts.beta;
    let expo = 0.2 - beta * 0.75;
    loop {
        if stats.n_steps + stats.n_rejected >= opts.max_steps {
            return Err(Error::invalid(
                "max_steps",
                format!(
                    "{} steps taken without reaching t = {t1} (at t = {t}, step {h:e}); raise max_steps or loosen rtol/atol",
                    opts.max_steps
                ),
            ));
        }
        if h < 10.0 * f64::EPSILON * t.abs().max(1e-300) || !h.is_finite() {
            return Err(Error::invalid(
                "rtol",
                format!("the step size became too small ({h:e}) at t = {t}; the problem may be stiff or singular"),
            ));
        }
        let last = t + 1.01 * h >= t1;
        if last {
            h = t1 - t;
        }
        for i in 0..nx {
            yt[i] = y[i] + h * A21 * k1[i];
        }
        f(yt, k2, &mut stats);
        for i in 0..nx {
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        f(yt, k3, &mut stats);
        for i in 0..nx {
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        f(yt, k4, &mut stats);
        for i in 0..nx {
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        f(yt, k5, &mut stats);
        for i in 0..nx {
            yt[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        f(yt, k6, &mut stats);
        for i in 0..nx {
            ynew[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        f(ynew, k7, &mut stats);
        let mut s = 0.0;
        for i in 0..nx {
            let ei =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = atol + rtol * y[i].abs().max(ynew[i].abs());
            s += (ei / sc) * (ei / sc);
        }
        let mut err = (s / nx.max(1) as f64).sqrt();
        if !err.is_finite() {
            err = f64::INFINITY;
        }
        if err <= 1.0 {
            stats.n_steps += 1;
            let t_new = if last { t1 } else { t + h };
            let emit_dense =
                t_eval.is_some_and(|te| next_eval < te.len() && te[next_eval] <= t_new);
            if emit_dense {
                for i in 0..nx {
                    let dy = ynew[i] - y[i];
                    let bspl = h * k1[i] - dy;
                    rc[0][i] = y[i];
                    rc[1][i] = dy;
                    rc[2][i] = bspl;
                    rc[3][i] = dy - h * k7[i] - bspl;
                    rc[4][i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
                let te = t_eval.unwrap();
                while next_eval < te.len() && te[next_eval] <= t_new {
                    let tt = te[next_eval];
                    let th = ((tt - t) / h).clamp(0.0, 1.0);
                    let th1 = 1.0 - th;
                    sol.t.push(tt);
                    let [r0, r1, r2, r3, r4] = &rc;
                    sol.x.extend((0..nx).map(|i| {
                        r0[i] + th * (r1[i] + th1 * (r2[i] + th * (r3[i] + th1 * r4[i])))
                    }));
                    if M::PROJECT {
                        let len = sol.x.len();
                        model.project(&mut sol.x[len - nx..]);
                    }
                    next_eval += 1;
                }
            }
            std::mem::swap(&mut y, &mut ynew);
            std::mem::swap(&mut k1, &mut k7);
            if M::PROJECT {
                // Back onto the manifold (unit quaternion) after every accepted step, as
                // the fixed-step integrators do; the first stage of the next step is the
                // derivative there.
                model.project(y);
                f(y, k1, &mut stats);
            }
            t = t_new;
            if t_eval.is_none() {
                sol.t.push(t);
                sol.x.extend_from_slice(y);
            }
            if !y.iter().all(|v| v.is_finite()) {
                return Err(Error::NonFinite {
                    arg: "x".into(),
                    got: format!("a non-finite state at t = {t} (the solution diverged)"),
                });
            }
            if last {
                break;
            }
            let fac = (err.powf(expo) / err_old.powf(beta) / SAFETY)
                .clamp(1.0 / MAX_FACTOR, 1.0 / MIN_FACTOR);
            let mut h_new = (h / fac).min(hmax);
            if rejected {
                h_new = h_new.min(h);
            }
            err_old = err.max(1e-4);
            rejected = false;
            h = h_new;
        } else {
            stats.n_rejected += 1;
            rejected = true;
            let fac = (err.powf(expo) / SAFETY).min(1.0 / MIN_FACTOR);
            h /= fac;
        }
    }
    sol.stats = stats;
    Ok(())
}

/// Integrate `N` trajectories (rows of `x0`, `N x nx`) in parallel, all with the output
/// times `t_eval`, into `out` (`N x len(t_eval) x nx`, row-major); `u` is one input row
/// shared by all (`nu` values) or one per trajectory (`N nu` values). Returns the counts
/// of each trajectory.
pub fn solve_batch<M: Model + ?Sized>(
    model: &M,
    x0: &[f64],
    u: &[f64],
    t_span: (f64, f64),
    t_eval: &[f64],
    opts: &Options,
    out: &mut [f64],
) -> Result<Vec<Stats>> {
    let (nx, nu) = (model.nx(), model.nu());
    opts.check()?;
    check_times(t_span, Some(t_eval))?;
    if nx == 0 || !x0.len().is_multiple_of(nx) {
        return Err(Error::shape(
            "x0",
            format!("rows of length nx = {nx}"),
            format!("{} values", x0.len()),
        ));
    }
    let n = x0.len() / nx;
    check_finite("x0", x0)?;
    let per_row_u = u.len() == n * nu && n != 1 && nu > 0;
    if !(u.len() == nu || per_row_u) {
        return Err(Error::shape(
            "u",
            format!("({nu},) or ({n}, {nu})"),
            format!("{} values", u.len()),
        ));
    }
    check_finite("u", u)?;
    let ne_ = t_eval.len();
    if out.len() != n * ne_ * nx {
        return Err(Error::shape(
            "out",
            format!("{} values", n * ne_ * nx),
            format!("{}", out.len()),
        ));
    }
    for i in 0..n {
        model.check_state(&x0[i * nx..(i + 1) * nx])?;
    }
    if crate::linear::linearize::is_discrete(model) {
        return Err(Error::invalid(
            "model",
            format!(
                "{} is given in discrete time; adaptive integration needs a continuous model",
                model.name()
            ),
        ));
    }
    let urow = |i: usize| {
        if per_row_u {
            &u[i * nu..(i + 1) * nu]
        } else {
            u
        }
    };
    for i in 0..n {
        model.check_input(urow(i))?;
    }
    let block = (ne_ * nx).max(1);
    let mut stats = vec![Stats::default(); n];
    let run = |(w, sol): &mut (Work, Solution),
               (i, (o, st)): (usize, (&mut [f64], &mut Stats))|
     -> Result<()> {
        integrate(
            model,
            &x0[i * nx..(i + 1) * nx],
            urow(i),
            t_span,
            Some(t_eval),
            opts,
            w,
            sol,
        )
        .map_err(|e| match e {
            Error::Invalid { arg, msg } => Error::invalid(arg, format!("trajectory {i}: {msg}")),
            Error::NonFinite { arg, got } => Error::NonFinite {
                arg,
                got: format!("trajectory {i}: {got}"),
            },
            other => other,
        })?;
        o.copy_from_slice(&sol.x[..o.len()]);
        *st = sol.stats;
        Ok(())
    };
    let init = || (Work::new(nx, model.ne()), Solution::default());
    if ne_ == 0 {
        return Ok(stats);
    }
    // Tasks of consecutive trajectories, one workspace each, on the batch layer's
    // parallel loop (serially below 4 trajectories).
    let task = if n < 4 {
        n.max(1)
    } else {
        n.div_ceil(4 * rayon::current_num_threads())
    };
    let tasks: Vec<(&mut [f64], &mut [Stats])> = out
        .chunks_mut(task * block)
        .zip(stats.chunks_mut(task))
        .collect();
    let run_task = |b: usize, (o, st): (&mut [f64], &mut [Stats])| -> Result<()> {
        let mut ws = init();
        for (j, p) in o.chunks_mut(block).zip(st.iter_mut()).enumerate() {
            run(&mut ws, (b * task + j, p))?;
        }
        Ok(())
    };
    if n < 4 {
        for (b, t) in tasks.into_iter().enumerate() {
            run_task(b, t)?;
        }
    } else {
        crate::batch::par_items(tasks, &run_task)?;
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::{Auv, LinearSystem};
    use nalgebra::DMatrix;

    fn oscillator() -> LinearSystem {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        LinearSystem::continuous(&a, &b, None).unwrap()
    }

    #[test]
    fn quaternion_stays_unit_over_a_long_tumble() {
        use crate::models::aerial::rigid_body::{Attitude, Form, RigidBody};
        // A torque-free asymmetric body spinning near its intermediate axis, 200 s at a
        // loose tolerance: without projection the quaternion norm drifts (by about 1e-4).
        let body = RigidBody::new(
            1.0,
            &[1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0],
            Form::Body,
            Attitude::Quaternion,
            0.0,
        )
        .unwrap();
        let mut x0 = vec![0.0; 13];
        x0[9] = 1.0;
        x0[10] = 0.1;
        x0[11] = 5.0;
        x0[12] = 0.1;
        let opts = Options {
            rtol: 1e-2,
            atol: 1e-4,
            ..Options::default()
        };
        let t_eval: Vec<f64> = (0..=400).map(|k| 0.5 * k as f64).collect();
        for te in [None, Some(&t_eval[..])] {
            let sol = solve(&body, &x0, &[0.0; 6], (0.0, 200.0), te, &opts).unwrap();
            for row in sol.x.chunks_exact(13) {
                let n2: f64 = row[6..10].iter().map(|q| q * q).sum();
                assert!((n2.sqrt() - 1.0).abs() < 1e-14, "norm {}", n2.sqrt());
            }
        }
    }

    #[test]
    fn harmonic_oscillator_dense_output() {
        let sys = oscillator();
        let te: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        for &(rtol, atol) in &[(1e-3, 1e-6), (1e-6, 1e-9), (1e-10, 1e-12)] {
            let opts = Options {
                rtol,
                atol,
                ..Default::default()
            };
            let s = solve(&sys, &[1.0, 0.0], &[0.0], (0.0, 10.0), Some(&te), &opts).unwrap();
            assert_eq!(s.t.len(), te.len());
            let maxerr = te
                .iter()
                .enumerate()
                .map(|(k, t)| {
                    (s.x[2 * k] - t.cos())
                        .abs()
                        .max((s.x[2 * k + 1] + t.sin()).abs())
                })
                .fold(0.0, f64::max);
            assert!(maxerr < 50.0 * rtol.max(atol), "rtol {rtol}: {maxerr}");
            assert_eq!(
                s.stats.n_rhs,
                6 * (s.stats.n_steps + s.stats.n_rejected) + 2
            );
        }
    }

    #[test]
    fn auv_constant_thrust_and_steps() {
        let auv = Auv::example();
        let opts = Options {
            rtol: 1e-8,
            atol: 1e-10,
            ..Default::default()
        };
        let s = solve(&auv, &[0.0; 6], &[1.0, 0.0, -2.0], (0.0, 10.0), None, &opts).unwrap();
        let x = &s.x[s.x.len() - 6..];
        // v = (T/b)(1 - e^{-k t}), p = (T/b)(t - (1 - e^{-k t})/k), k = b/m.
        let (k, t) = (0.5f64, 10.0f64);
        let p = |tt: f64| tt * (t - (1.0 - (-k * t).exp()) / k);
        assert!(
            (x[0] - p(1.0)).abs() < 1e-6 && (x[4] - p(-2.0)).abs() < 1e-6,
            "{x:?}"
        );
        assert!((*s.t.last().unwrap() - 10.0).abs() == 0.0);
        assert_eq!(s.t.len(), s.stats.n_steps + 1);
    }

    #[test]
    fn batch_and_errors() {
        let sys = oscillator();
        let te = [0.0, 1.0, 2.0];
        let x0 = [1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.5, 0.5];
        let mut out = vec![0.0; 4 * 3 * 2];
        let st = solve_batch(
            &sys,
            &x0,
            &[0.0],
            (0.0, 2.0),
            &te,
            &Options::default(),
            &mut out,
        )
        .unwrap();
        assert_eq!(st.len(), 4);
        let single = solve(
            &sys,
            &x0[4..6],
            &[0.0],
            (0.0, 2.0),
            Some(&te),
            &Options::default(),
        )
        .unwrap();
        assert_eq!(&out[12..18], &single.x[..]);
        let o = Options::default();
        assert!(solve(&sys, &[1.0, 0.0], &[0.0], (0.0, 1.0), Some(&[0.5, 0.2]), &o).is_err());
        assert!(solve(&sys, &[1.0, 0.0], &[0.0], (1.0, 1.0), None, &o).is_err());
        assert!(solve(&sys, &[1.0, 0.0], &[0.0], (0.0, 1.0), Some(&[2.0]), &o).is_err());
        let bad = Options { rtol: -1.0, ..o };
        assert!(solve(&sys, &[1.0, 0.0], &[0.0], (0.0, 1.0), None, &bad).is_err());
        let few = Options { max_steps: 3, ..o };
        let e = solve(&sys, &[1.0, 0.0], &[0.0], (0.0, 100.0), None, &few).unwrap_err();
        assert!(e.to_string().contains("max_steps"), "{e}");
        let d = sys.discretized(0.1, crate::linear::Method::Zoh).unwrap();
        assert!(solve(&d, &[1.0, 0.0], &[0.0], (0.0, 1.0), None, &o).is_err());
    }
}
