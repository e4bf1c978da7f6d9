//! Checked, batched execution of a model: steps, Jacobians and noisy rollouts of many
//! particles, in parallel over particles (rayon), writing into caller-owned output.
//!
//! A rollout of `N` particles for `T` steps writes `(N, T+1, nx)` row-major: particle
//! `i`'s trajectory is one contiguous block, starting with its initial state. At each step
//! a particle first draws its disturbance `e ~ N(0, R_e)` (if any), takes the model step
//! `x_t = F(x_{t-1}, u_t, e)`, then adds the additive noise `eps ~ N(0, R)` (if any).

use crate::error::{check_finite, check_positive, Error, Result};
use crate::integrate::Integrator;
use crate::jacobian::{jacobian_workspace_len, jacobians, Target};
use crate::model::{step, workspace_len, Model};
use crate::noise::{particle_rng, Gaussian};
use crate::scalar::Dual8;
use rayon::prelude::*;

/// Below this many rows, batched calls run on the calling thread.
const PAR_MIN: usize = 2048;

/// An array that is either one row shared by every particle, or one row per particle.
#[derive(Clone, Copy, Debug)]
pub enum Rows<'a> {
    /// The same row (or block) for every particle.
    Shared(&'a [f64]),
    /// `N` rows (or blocks), particle-major.
    PerParticle(&'a [f64]),
}

impl<'a> Rows<'a> {
    #[inline(always)]
    fn row(&self, i: usize, len: usize) -> &'a [f64] {
        match *self {
            Rows::Shared(s) => &s[..len],
            Rows::PerParticle(s) => &s[i * len..(i + 1) * len],
        }
    }
    fn data(&self) -> &'a [f64] {
        match *self {
            Rows::Shared(s) | Rows::PerParticle(s) => s,
        }
    }
    fn check(&self, arg: &str, n: usize, len: usize, what: &str) -> Result<()> {
        let (want, expected) = match self {
            Rows::Shared(_) => (len, what.to_string()),
            Rows::PerParticle(_) => (n * len, format!("{n} x {what}")),
        };
        if self.data().len() != want {
            return Err(Error::shape(
                arg,
                format!("{expected} ({want} values)"),
                format!("{} values", self.data().len()),
            ));
        }
        check_finite(arg, self.data())
    }
}

fn check_rows_with<F: Fn(&[f64]) -> Result<()>>(
    rows: &Rows,
    n: usize,
    len: usize,
    f: F,
) -> Result<()> {
    if len == 0 {
        return Ok(());
    }
    match rows {
        Rows::Shared(s) => f(s),
        Rows::PerParticle(s) => s.chunks_exact(len).take(n).try_for_each(f),
    }
}

/// The arguments of [`rollout`].
#[derive(Clone, Copy, Debug)]
pub struct RolloutArgs<'a> {
    /// Initial states: one `(nx)` row or `N` rows.
    pub x0: Rows<'a>,
    /// Inputs: one `(T, nu)` block shared by every particle, or `N` such blocks.
    pub inputs: Rows<'a>,
    /// Number of particles `N`.
    pub n: usize,
    /// Number of steps `T`.
    pub steps: usize,
    /// Step `dt > 0` (s).
    pub dt: f64,
    /// Additive state noise `N(0, R)`, `nx`-dimensional.
    pub additive: Option<&'a Gaussian>,
    /// Disturbance noise on the model's `e`, `ne`-dimensional.
    pub disturbance: Option<&'a Gaussian>,
    /// Seed of the run.
    pub seed: u64,
    /// Global index of the first particle (for runs split into chunks: the chunk that
    /// starts at particle `k` passes `k` and gets the same numbers as the whole run).
    pub first_particle: u64,
}

/// Roll out `args.n` particles for `args.steps` steps into `out` (`N (T+1) nx` values).
///
/// Fails, before any work, on wrong lengths, non-finite values, `dt <= 0`, noise of the
/// wrong dimension, or a state or input that the model rejects; and after the run if a
/// trajectory became non-finite (naming the first such particle).
pub fn rollout<M: Model>(
    model: &M,
    integrator: Integrator,
    args: &RolloutArgs,
    out: &mut [f64],
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    let (n, t) = (args.n, args.steps);
    check_positive("dt", args.dt)?;
    args.x0.check("x0", n, nx, &format!("({nx},)"))?;
    args.inputs
        .check("U", n, t * nu, &format!("({t}, {nu})"))?;
    check_rows_with(&args.x0, n, nx, |r| model.check_state(r).map_err(|e| rename(e, "x0")))?;
    check_rows_with(&args.inputs, n * t, nu, |r| {
        model.check_input(r).map_err(|e| rename(e, "U"))
    })?;
    if let Some(g) = args.additive {
        if g.dim() != nx {
            return Err(Error::shape(
                "noise",
                format!("additive noise of dimension nx = {nx}"),
                format!("dimension {}", g.dim()),
            ));
        }
    }
    if let Some(g) = args.disturbance {
        if g.dim() != ne {
            return Err(Error::shape(
                "noise",
                format!("disturbance noise of dimension ne = {ne}"),
                format!("dimension {}", g.dim()),
            ));
        }
    }
    let block = (t + 1) * nx;
    if out.len() != n * block {
        return Err(Error::shape(
            "out",
            format!("{} values", n * block),
            format!("{} values", out.len()),
        ));
    }
    if n == 0 || nx == 0 {
        return Ok(());
    }
    let dt = args.dt;
    let wlen = workspace_len(nx, nu);
    let run = |ws: &mut Vec<f64>, (i, traj): (usize, &mut [f64])| {
        let x0 = args.x0.row(i, nx);
        let useq = args.inputs.row(i, t * nu);
        traj[..nx].copy_from_slice(x0);
        let (wstep, rest) = ws.split_at_mut(wlen);
        let (e, z) = rest.split_at_mut(ne.max(1));
        let noisy = args.additive.is_some() || args.disturbance.is_some();
        let mut rng = particle_rng(args.seed, args.first_particle + i as u64);
        for k in 0..t {
            let (prev, next) = traj[k * nx..(k + 2) * nx].split_at_mut(nx);
            let u = &useq[k * nu..(k + 1) * nu];
            let e = &mut e[..ne];
            match args.disturbance {
                Some(g) if noisy => g.sample(&mut rng, z, e),
                _ => e.fill(0.0),
            }
            step(model, integrator, prev, u, e, dt, next, wstep);
            if let Some(g) = args.additive {
                g.add_sample(&mut rng, z, next);
            }
        }
    };
    let init = || vec![0.0; wlen + ne.max(1) + nx.max(ne).max(1)];
    if n < PAR_MIN / (t + 1).max(1) {
        let mut ws = init();
        out.chunks_mut(block).enumerate().for_each(|p| run(&mut ws, p));
    } else {
        out.par_chunks_mut(block)
            .enumerate()
            .with_min_len(64)
            .for_each_init(init, run);
    }
    if let Some(i) = out
        .chunks(block)
        .position(|traj| !traj[block - nx..].iter().all(|v| v.is_finite()))
    {
        return Err(Error::NonFinite {
            arg: "rollout".into(),
            got: format!(
                "the trajectory of particle {} became non-finite (the model diverged or reached a singularity; try a smaller dt)",
                args.first_particle + i as u64
            ),
        });
    }
    Ok(())
}

fn rename(e: Error, arg: &str) -> Error {
    match e {
        Error::Invalid { msg, .. } => Error::invalid(arg, msg),
        other => other,
    }
}

/// One step for a batch: `x` is `N` rows of `nx`, `u` and `e` shared or per row;
/// writes `N nx` values into `out`. `e = None` means zero disturbance.
pub fn step_batch<M: Model>(
    model: &M,
    integrator: Integrator,
    x: &[f64],
    u: Rows,
    e: Option<Rows>,
    dt: f64,
    out: &mut [f64],
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    check_finite("dt", &[dt])?;
    if nx == 0 || x.len() % nx != 0 {
        return Err(Error::shape(
            "x",
            format!("rows of length nx = {nx}"),
            format!("{} values", x.len()),
        ));
    }
    let n = x.len() / nx;
    check_finite("x", x)?;
    u.check("u", n, nu, &format!("({nu},)"))?;
    if let Some(e) = &e {
        e.check("e", n, ne, &format!("({ne},)"))?;
    }
    x.chunks_exact(nx)
        .try_for_each(|r| model.check_state(r).map_err(|er| rename(er, "x")))?;
    check_rows_with(&u, n, nu, |r| model.check_input(r).map_err(|er| rename(er, "u")))?;
    if out.len() != n * nx {
        return Err(Error::shape("out", format!("{} values", n * nx), format!("{}", out.len())));
    }
    let zeros = vec![0.0; ne];
    let wlen = workspace_len(nx, nu);
    let run = |ws: &mut Vec<f64>, (i, o): (usize, &mut [f64])| {
        let ei = e.as_ref().map_or(&zeros[..], |e| e.row(i, ne));
        step(model, integrator, &x[i * nx..(i + 1) * nx], u.row(i, nu), ei, dt, o, ws);
    };
    if n < PAR_MIN {
        let mut ws = vec![0.0; wlen];
        out.chunks_mut(nx).enumerate().for_each(|p| run(&mut ws, p));
    } else {
        out.par_chunks_mut(nx)
            .enumerate()
            .with_min_len(256)
            .for_each_init(|| vec![0.0; wlen], run);
    }
    Ok(())
}

/// Right-hand side `f(x, u, e)` for a batch, like [`step_batch`].
pub fn rhs_batch<M: Model>(
    model: &M,
    x: &[f64],
    u: Rows,
    e: Option<Rows>,
    out: &mut [f64],
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    if nx == 0 || x.len() % nx != 0 {
        return Err(Error::shape(
            "x",
            format!("rows of length nx = {nx}"),
            format!("{} values", x.len()),
        ));
    }
    let n = x.len() / nx;
    check_finite("x", x)?;
    u.check("u", n, nu, &format!("({nu},)"))?;
    if let Some(e) = &e {
        e.check("e", n, ne, &format!("({ne},)"))?;
    }
    x.chunks_exact(nx)
        .try_for_each(|r| model.check_state(r).map_err(|er| rename(er, "x")))?;
    check_rows_with(&u, n, nu, |r| model.check_input(r).map_err(|er| rename(er, "u")))?;
    let zeros = vec![0.0; ne];
    let body = |(i, o): (usize, &mut [f64])| {
        let ei = e.as_ref().map_or(&zeros[..], |e| e.row(i, ne));
        model.rhs(&x[i * nx..(i + 1) * nx], u.row(i, nu), ei, o);
    };
    if n < PAR_MIN {
        out.chunks_mut(nx).enumerate().for_each(body);
    } else {
        out.par_chunks_mut(nx).enumerate().for_each(body);
    }
    Ok(())
}

/// Jacobians of the step (or of the right-hand side) for a batch of `N` rows, written
/// row-major into `fx` (`N nx nx`), `fu` (`N nx nu`), `fe` (`N nx ne`).
#[allow(clippy::too_many_arguments)]
pub fn jacobians_batch<M: Model>(
    model: &M,
    target: Target,
    x: &[f64],
    u: Rows,
    e: Option<Rows>,
    dt: f64,
    fx: &mut [f64],
    fu: &mut [f64],
    fe: &mut [f64],
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    check_finite("dt", &[dt])?;
    if nx == 0 || x.len() % nx != 0 {
        return Err(Error::shape(
            "x",
            format!("rows of length nx = {nx}"),
            format!("{} values", x.len()),
        ));
    }
    let n = x.len() / nx;
    check_finite("x", x)?;
    u.check("u", n, nu, &format!("({nu},)"))?;
    if let Some(e) = &e {
        e.check("e", n, ne, &format!("({ne},)"))?;
    }
    x.chunks_exact(nx)
        .try_for_each(|r| model.check_state(r).map_err(|er| rename(er, "x")))?;
    check_rows_with(&u, n, nu, |r| model.check_input(r).map_err(|er| rename(er, "u")))?;
    let zeros = vec![0.0; ne];
    let dlen = jacobian_workspace_len(nx, nu, ne);
    let init = || (vec![Dual8::from(0.0); dlen], vec![0.0; nx]);
    let run = |ws: &mut (Vec<Dual8>, Vec<f64>), (i, ((a, b), c)): (usize, ((&mut [f64], &mut [f64]), &mut [f64]))| {
        let ei = e.as_ref().map_or(&zeros[..], |e| e.row(i, ne));
        let (dws, val) = ws;
        jacobians(model, target, &x[i * nx..(i + 1) * nx], u.row(i, nu), ei, dt, val, a, b, c, dws);
    };
    // Zero-width blocks (nu = 0 or ne = 0) still need one (empty) slot per row.
    let mut dummy_u = vec![0.0; if nu == 0 { n } else { 0 }];
    let mut dummy_e = vec![0.0; if ne == 0 { n } else { 0 }];
    let fu_chunks: Vec<&mut [f64]> = if nu == 0 {
        dummy_u.chunks_mut(1).map(|c| &mut c[..0]).collect()
    } else {
        fu.chunks_mut(nx * nu).collect()
    };
    let fe_chunks: Vec<&mut [f64]> = if ne == 0 {
        dummy_e.chunks_mut(1).map(|c| &mut c[..0]).collect()
    } else {
        fe.chunks_mut(nx * ne).collect()
    };
    if fx.len() != n * nx * nx || fu_chunks.len() != n || fe_chunks.len() != n {
        return Err(Error::shape("out", "Jacobian buffers of N rows", "other lengths"));
    }
    let items = fx.chunks_mut(nx * nx).zip(fu_chunks).zip(fe_chunks);
    if n < PAR_MIN / 8 {
        let mut ws = init();
        items.enumerate().for_each(|p| run(&mut ws, p));
    } else {
        items
            .collect::<Vec<_>>()
            .into_par_iter()
            .enumerate()
            .for_each_init(init, run);
    }
    Ok(())
}
