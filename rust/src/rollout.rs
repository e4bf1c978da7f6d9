//! Checked, batched execution of a model: steps, Jacobians and noisy rollouts of many
//! particles, in parallel over particles (rayon), writing into caller-owned output.
//!
//! A rollout of `N` particles for `T` steps writes `(N, T+1, nx)` row-major: particle
//! `i`'s trajectory is one contiguous block, starting with its initial state. At each step
//! a particle first draws its disturbance `e ~ N(0, R_e)` (if any), takes the model step
//! `x_t = F(x_{t-1}, u_t, e)`, then adds the additive noise `eps ~ N(0, R)` (if any).

use crate::batch::{self, for_each_row, for_each_row_multi, with_dual_scratch, with_scratch, work};
use crate::error::{check_finite, Error, Result};
use crate::integrate::Integrator;
use crate::jacobian::{jacobian_workspace_len, jacobians, Target};
use crate::lanes::{retype_mut, F64x8, LANES};
use crate::model::{step, step_lanes, workspace_len, Model};
use crate::noise::{lane_rng, particle_rng, Gaussian, ParticleRng};
use crate::scalar::Dual8;
use crate::simd_dispatch::{self, LaneKernel};
use crate::validate::{check_model_dt, check_result, check_rows};

pub use crate::batch::Rows;

/// Particles advanced together by one worker in [`rollout`].
const BLOCK: usize = work::ROLLOUT.chunk;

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

/// Noise values supplied by the caller instead of drawn (docs/conventions.md, "Disturbances
/// and noise"): per step, `T x dim` values shared by every particle or `N x T x dim`.
#[derive(Clone, Copy, Debug, Default)]
pub struct GivenNoise<'a> {
    /// Added to the state after each step (`dim = nx`), in place of a drawn additive noise.
    pub additive: Option<Rows<'a>>,
    /// The model's disturbance `e` at each step (`dim = ne`), in place of a drawn one.
    pub disturbance: Option<Rows<'a>>,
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
    rollout_given(model, integrator, args, &GivenNoise::default(), out)
}

/// Every check of [`rollout_given`], without the run: lengths, finite values, `dt`,
/// every row of `x0` and of `U` admissible for the model, noise dimensions, and an
/// output of `out_len` values.
pub fn check_rollout<M: Model>(
    model: &M,
    args: &RolloutArgs,
    given: &GivenNoise,
    out_len: usize,
) -> Result<()> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    let (n, t) = (args.n, args.steps);
    check_model_dt(model, args.dt)?;
    args.x0.check("x0", n, nx, || format!("({nx},)"))?;
    args.inputs
        .check("U", n, t * nu, || format!("({t}, {nu})"))?;
    check_rows("x0", args.x0.data(), nx, |r| model.check_state(r))?;
    check_rows("U", args.inputs.data(), nu, |r| model.check_input(r))?;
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
    for (rows, drawn, what, dim) in [
        (given.additive, args.additive.is_some(), "additive", nx),
        (
            given.disturbance,
            args.disturbance.is_some(),
            "disturbance",
            ne,
        ),
    ] {
        if let Some(r) = rows {
            if drawn {
                return Err(Error::invalid(
                    "noise",
                    format!("{what} noise given twice, as a distribution and as samples; give one"),
                ));
            }
            r.check(&format!("{what} samples"), n, t * dim, || {
                format!("({t}, {dim})")
            })?;
        }
    }
    let block = (t + 1) * nx;
    if Some(out_len) != n.checked_mul(block) {
        return Err(Error::shape(
            "out",
            format!("{n} x {block} values"),
            format!("{out_len} values"),
        ));
    }
    Ok(())
}

/// [`rollout`] with noise values given by the caller ([`GivenNoise`]) for the additive
/// noise, the disturbance, or both (each either given or drawn, not both).
pub fn rollout_given<M: Model>(
    model: &M,
    integrator: Integrator,
    args: &RolloutArgs,
    given: &GivenNoise,
    out: &mut [f64],
) -> Result<()> {
    check_rollout(model, args, given, out.len())?;
    let (n, nx) = (args.n, model.nx());
    let block = (args.steps + 1) * nx;
    if n == 0 || nx == 0 {
        return Ok(());
    }
    if M::SIMD {
        rollout_lanes(model, integrator, args, given, out);
    } else {
        rollout_scalar(model, integrator, args, given, out);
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

/// The scalar kernel: blocks of [`BLOCK`] particles, step-major within a block.
fn rollout_scalar<M: Model>(
    model: &M,
    integrator: Integrator,
    args: &RolloutArgs,
    given: &GivenNoise,
    out: &mut [f64],
) {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    let (n, t) = (args.n, args.steps);
    let block = (t + 1) * nx;
    let dt = args.dt;
    let wlen = workspace_len(nx, nu);
    // Particles are advanced a block at a time, step-major within the block: the steps
    // of different particles are independent, so their (latency-bound) transcendental
    // functions and normal draws overlap in the pipeline instead of forming one long
    // dependency chain per particle.
    let run = |ws: &mut Vec<f64>, (b, chunk): (usize, &mut [f64])| {
        let np = chunk.len() / block;
        let first = b * BLOCK;
        let (wstep, rest) = ws.split_at_mut(wlen);
        let (e, z) = rest.split_at_mut(ne.max(1));
        let e = &mut e[..ne];
        let mut rngs: [ParticleRng; BLOCK] = std::array::from_fn(|p| {
            particle_rng(args.seed, args.first_particle + (first + p) as u64)
        });
        for p in 0..np {
            chunk[p * block..p * block + nx].copy_from_slice(args.x0.row(first + p, nx));
        }
        e.fill(0.0);
        for k in 0..t {
            for (p, rng) in rngs.iter_mut().enumerate().take(np) {
                let traj = &mut chunk[p * block..(p + 1) * block];
                let (prev, next) = traj[k * nx..(k + 2) * nx].split_at_mut(nx);
                let u = &args.inputs.row(first + p, t * nu)[k * nu..(k + 1) * nu];
                if let Some(g) = args.disturbance {
                    g.sample(rng, z, e);
                } else if let Some(r) = given.disturbance {
                    e.copy_from_slice(&r.row(first + p, t * ne)[k * ne..(k + 1) * ne]);
                }
                step(model, integrator, prev, u, e, dt, next, wstep);
                if let Some(g) = args.additive {
                    g.add_sample(rng, z, next);
                } else if let Some(r) = given.additive {
                    let add = &r.row(first + p, t * nx)[k * nx..(k + 1) * nx];
                    for (x, a) in next.iter_mut().zip(add) {
                        *x += a;
                    }
                }
            }
        }
    };
    let init = || vec![0.0; wlen + ne.max(1) + nx.max(ne).max(1)];
    groups(n, t, block, BLOCK, out, init, run);
}

/// Run `run(ws, (g, particles))` on each group `g` of `group` particles (trajectories of
/// `block` values) on the batch layer's driver ([`batch::for_each_group_of_steps`]), one
/// workspace per task.
fn groups<W>(
    n: usize,
    t: usize,
    block: usize,
    group: usize,
    out: &mut [f64],
    init: impl Fn() -> W + Sync,
    run: impl Fn(&mut W, (usize, &mut [f64])) + Sync + Send,
) {
    // Infallible: `out` holds the `n` trajectories (the callers' checks).
    let _ = batch::for_each_group_of_steps(
        &work::ROLLOUT,
        n,
        t + 1,
        out,
        block,
        group,
        init,
        |ws, k0, o| {
            run(ws, (k0 / group, o));
            Ok(())
        },
    );
}

/// The lane kernel for models with [`Model::SIMD`]: 8 particles at a time in
/// structure-of-arrays form, so the model equations, the normal draws (Box–Muller on 8
/// xoshiro256++ streams) and the noise arithmetic are vector instructions. Particle `i`
/// still draws from its own stream seeded by `(seed, i)`: results do not depend on the
/// grouping into lanes, chunks or threads.
fn rollout_lanes<M: Model>(
    model: &M,
    integrator: Integrator,
    args: &RolloutArgs,
    given: &GivenNoise,
    out: &mut [f64],
) {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    let (n, t) = (args.n, args.steps);
    let block = (t + 1) * nx;
    let wlen = workspace_len(nx, nu);
    let zero = F64x8::splat(0.0);
    let scratch = || vec![zero; wlen + 2 * nx + nu + ne + nx.max(ne).max(1)];
    // SIMD dispatch: each group of 8 particles runs with the CPU's widest vector
    // instructions (the kernel is inlined into `simd_dispatch::run_lanes`'s variants).
    let run = |ws: &mut Vec<F64x8>, (c, chunk): (usize, &mut [f64])| {
        simd_dispatch::run_lanes(LaneGroup {
            model,
            integrator,
            args,
            given,
            ws,
            first: c * LANES,
            chunk,
        })
    };
    groups(n, t, block, LANES, out, scratch, run);
}

/// One group of up to 8 particles of [`rollout_lanes`] (its lane kernel): `chunk` holds
/// the trajectories of particles `first ..`, `ws` the lane scratch.
struct LaneGroup<'a, M> {
    model: &'a M,
    integrator: Integrator,
    args: &'a RolloutArgs<'a>,
    given: &'a GivenNoise<'a>,
    ws: &'a mut [F64x8],
    first: usize,
    chunk: &'a mut [f64],
}

impl<M: Model> LaneKernel for LaneGroup<'_, M> {
    type Output = ();
    #[inline(always)]
    fn run<const F: bool>(self) {
        let LaneGroup {
            model,
            integrator,
            args,
            given,
            ws,
            first,
            chunk,
        } = self;
        let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
        let t = args.steps;
        let block = (t + 1) * nx;
        let wlen = workspace_len(nx, nu);
        let zero = F64x8::<F>::splat(0.0);
        let np = chunk.len() / block;
        let (wstep, rest) = retype_mut::<false, F>(ws).split_at_mut(wlen);
        let (xs, rest) = rest.split_at_mut(nx);
        let (xn, rest) = rest.split_at_mut(nx);
        let (us, rest) = rest.split_at_mut(nu);
        let (es, z) = rest.split_at_mut(ne);
        let mut rng = lane_rng(args.seed, args.first_particle + first as u64);
        // Lanes beyond the last particle repeat it (and are not written out).
        let last = np - 1;
        for (i, x) in xs.iter_mut().enumerate() {
            *x = F64x8::from_fn(
                #[inline(always)]
                |l| args.x0.row(first + l.min(last), nx)[i],
            );
        }
        for p in 0..np {
            chunk[p * block..p * block + nx].copy_from_slice(args.x0.row(first + p, nx));
        }
        es.fill(zero);
        for k in 0..t {
            match args.inputs {
                Rows::Shared(u) => {
                    for (j, v) in us.iter_mut().enumerate() {
                        *v = F64x8::splat(u[k * nu + j]);
                    }
                }
                Rows::PerRow(_) => {
                    for (j, v) in us.iter_mut().enumerate() {
                        *v = F64x8::from_fn(
                            #[inline(always)]
                            |l| args.inputs.row(first + l.min(last), t * nu)[k * nu + j],
                        );
                    }
                }
            }
            if let Some(g) = args.disturbance {
                g.sample_lanes(&mut rng, z, es);
            } else if let Some(r) = given.disturbance {
                for (j, v) in es.iter_mut().enumerate() {
                    *v = F64x8::from_fn(
                        #[inline(always)]
                        |l| r.row(first + l.min(last), t * ne)[k * ne + j],
                    );
                }
            }
            step_lanes(model, integrator, xs, us, es, args.dt, xn, wstep);
            if let Some(g) = args.additive {
                g.add_sample_lanes(&mut rng, z, xn);
            } else if let Some(r) = given.additive {
                for (i, v) in xn.iter_mut().enumerate() {
                    *v += F64x8::from_fn(
                        #[inline(always)]
                        |l| r.row(first + l.min(last), t * nx)[k * nx + i],
                    );
                }
            }
            for p in 0..np {
                let row = &mut chunk[p * block + (k + 1) * nx..p * block + (k + 2) * nx];
                for (i, r) in row.iter_mut().enumerate() {
                    *r = xn[i].0[p];
                }
            }
            xs.copy_from_slice(xn);
        }
    }
}

/// The checks of a batched call at `(x, u, e)`: `x` rows of `nx`, `u` and `e` shared or
/// per row, all finite, every row admissible for the model. Returns the number of rows.
fn check_batch<M: Model>(model: &M, x: &[f64], u: &Rows, e: Option<&Rows>) -> Result<usize> {
    let (nx, nu, ne) = (model.nx(), model.nu(), model.ne());
    if nx == 0 || !x.len().is_multiple_of(nx) {
        return Err(Error::shape(
            "x",
            format!("rows of length nx = {nx}"),
            format!("{} values", x.len()),
        ));
    }
    let n = x.len() / nx;
    check_finite("x", x)?;
    u.check_len("u", n, nu)?;
    if let Some(e) = e {
        e.check_len("e", n, ne)?;
    }
    check_rows("x", x, nx, |r| model.check_state(r))?;
    check_rows("u", u.data(), nu, |r| model.check_input(r))?;
    Ok(n)
}

/// A zero disturbance of `ne` values (`e = None`), allocated only when `ne > 64`.
fn zero_e(ne: usize) -> std::borrow::Cow<'static, [f64]> {
    static ZEROS: [f64; 64] = [0.0; 64];
    match ZEROS.get(..ne) {
        Some(z) => std::borrow::Cow::Borrowed(z),
        None => std::borrow::Cow::Owned(vec![0.0; ne]),
    }
}

/// Check an output of `want` values.
fn check_out(out: &[f64], want: usize) -> Result<()> {
    if out.len() != want {
        return Err(Error::shape(
            "out",
            format!("{want} values"),
            format!("{} values", out.len()),
        ));
    }
    Ok(())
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
    check_model_dt(model, dt)?;
    let n = check_batch(model, x, &u, e.as_ref())?;
    check_out(out, n * nx)?;
    let zero = zero_e(ne);
    let zeros = &zero[..];
    let wlen = workspace_len(nx, nu);
    if n == 1 {
        // One row: no task, and a workspace of the calling thread (nothing allocated).
        let ei = e.as_ref().map_or(zeros, |e| e.row(0, ne));
        with_scratch(wlen, |ws| {
            step(model, integrator, x, u.row(0, nu), ei, dt, out, ws)
        });
        return check_result("step", out);
    }
    for_each_row(
        &work::STEP,
        n,
        out,
        nx,
        || vec![0.0; wlen],
        |ws, i, o| {
            let ei = e.as_ref().map_or(zeros, |e| e.row(i, ne));
            step(
                model,
                integrator,
                &x[i * nx..(i + 1) * nx],
                u.row(i, nu),
                ei,
                dt,
                o,
                ws,
            );
            Ok(())
        },
    )?;
    check_result("step", out)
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
    let n = check_batch(model, x, &u, e.as_ref())?;
    check_out(out, n * nx)?;
    let zero = zero_e(ne);
    let zeros = &zero[..];
    for_each_row(
        &work::STEP,
        n,
        out,
        nx,
        || (),
        |_, i, o| {
            let ei = e.as_ref().map_or(zeros, |e| e.row(i, ne));
            model.rhs(&x[i * nx..(i + 1) * nx], u.row(i, nu), ei, o);
            Ok(())
        },
    )?;
    check_result("deriv", out)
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
    if let Target::Step(_) = target {
        check_model_dt(model, dt)?;
    }
    let n = check_batch(model, x, &u, e.as_ref())?;
    check_out(fx, n * nx * nx)?;
    check_out(fu, n * nx * nu)?;
    check_out(fe, n * nx * ne)?;
    let zero = zero_e(ne);
    let zeros = &zero[..];
    let dlen = jacobian_workspace_len(nx, nu, ne);
    if n == 1 {
        // One row: no task, and workspaces of the calling thread (nothing allocated).
        let ei = e.as_ref().map_or(zeros, |e| e.row(0, ne));
        let mut val = [0.0; 16];
        let mut val_long = Vec::new();
        let val = if nx <= val.len() {
            &mut val[..nx]
        } else {
            val_long.resize(nx, 0.0);
            &mut val_long[..]
        };
        with_dual_scratch(dlen, |dws| {
            jacobians(model, target, x, u.row(0, nu), ei, dt, val, fx, fu, fe, dws)
        });
    } else {
        for_each_row_multi(
            &work::JACOBIAN,
            n,
            [&mut *fx, &mut *fu, &mut *fe],
            [nx * nx, nx * nu, nx * ne],
            || (vec![Dual8::from(0.0); dlen], vec![0.0; nx]),
            |(dws, val), i, [a, b, c]| {
                let ei = e.as_ref().map_or(zeros, |e| e.row(i, ne));
                jacobians(
                    model,
                    target,
                    &x[i * nx..(i + 1) * nx],
                    u.row(i, nu),
                    ei,
                    dt,
                    val,
                    a,
                    b,
                    c,
                    dws,
                );
                Ok(())
            },
        )?;
    }
    let what = match target {
        Target::Step(_) => "jacobians",
        Target::Rhs => "deriv_jacobians",
    };
    check_result(what, fx)?;
    check_result(what, fu)?;
    check_result(what, fe)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{Pendulum, Unicycle};

    fn args<'a>(
        x0: &'a [f64],
        u: &'a [f64],
        n: usize,
        t: usize,
        add: Option<&'a Gaussian>,
        dist: Option<&'a Gaussian>,
    ) -> RolloutArgs<'a> {
        RolloutArgs {
            x0: Rows::Shared(x0),
            inputs: Rows::Shared(u),
            n,
            steps: t,
            dt: 0.1,
            additive: add,
            disturbance: dist,
            seed: 42,
            first_particle: 0,
        }
    }

    /// The single-row calls keep their scratch between calls without zeroing it: filled
    /// with NaN (what an earlier call could leave), it changes no result of any
    /// integrator, for two models (each with its disturbances).
    #[test]
    fn single_rows_read_nothing_an_earlier_call_left_in_the_scratch() {
        use crate::scalar::Dual8;
        fn run<M: Model>(m: &M, x: &[f64], u: &[f64]) -> Vec<f64> {
            let (nx, nu, ne) = (m.nx(), m.nu(), m.ne());
            let mut got = vec![];
            for (_, integ) in Integrator::ALL {
                let mut o = vec![0.0; nx];
                step_batch(m, integ, x, Rows::Shared(u), None, 0.1, &mut o).unwrap();
                let (mut a, mut b, mut c) =
                    (vec![0.0; nx * nx], vec![0.0; nx * nu], vec![0.0; nx * ne]);
                for t in [Target::Step(integ), Target::Rhs] {
                    jacobians_batch(m, t, x, Rows::Shared(u), None, 0.1, &mut a, &mut b, &mut c)
                        .unwrap();
                    got.extend(a.iter().chain(&b).chain(&c));
                }
                got.extend(o);
            }
            got
        }
        let poison = || {
            batch::with_scratch(4096, |w| w.fill(f64::NAN));
            batch::with_dual_scratch(4096, |w| w.fill(Dual8::from(f64::NAN)));
        };
        let (uni, pen) = (Unicycle, Pendulum::new(1.2, 0.8, 9.81, 0.1).unwrap());
        let (xu, uu, xp, up) = ([0.1, -0.2, 0.3], [1.0, 0.4], [0.7, -0.1], [0.3]);
        let fresh = (run(&uni, &xu, &uu), run(&pen, &xp, &up));
        assert!(fresh.0.iter().chain(&fresh.1).all(|v| v.is_finite()));
        poison();
        let a = run(&uni, &xu, &uu);
        poison();
        let b = run(&pen, &xp, &up);
        assert_eq!((a, b), fresh);
    }

    #[test]
    fn same_numbers_for_any_thread_count_and_chunking() {
        let (n, t) = (5000, 20);
        let u: Vec<f64> = (0..t).flat_map(|k| [1.0, 0.1 * k as f64]).collect();
        let add =
            Gaussian::new("a", &[0.05, 0.01, 0.0, 0.01, 0.05, 0.0, 0.0, 0.0, 0.1], 3).unwrap();
        let dist = Gaussian::new("d", &[0.001, 0.0, 0.0, 0.0005], 2).unwrap();
        let a = args(&[0.0, 0.0, 0.0], &u, n, t, Some(&add), Some(&dist));
        let mut one = vec![0.0; n * (t + 1) * 3];
        let mut two = vec![0.0; n * (t + 1) * 3];
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| rollout(&Unicycle, Integrator::Rk4, &a, &mut one))
            .unwrap();
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| rollout(&Unicycle, Integrator::Rk4, &a, &mut two))
            .unwrap();
        assert_eq!(one, two);
        // Split into chunks of uneven size: the same numbers again.
        let block = (t + 1) * 3;
        let mut start = 0;
        for len in [7, 993, 1000, 3000] {
            let mut part = vec![0.0; len * block];
            let mut b = a;
            b.n = len;
            b.first_particle = start as u64;
            rollout(&Unicycle, Integrator::Rk4, &b, &mut part).unwrap();
            assert_eq!(&part[..], &one[start * block..(start + len) * block]);
            start += len;
        }
        // Another seed gives other numbers.
        let mut other = vec![0.0; n * block];
        let mut c = a;
        c.seed = 43;
        rollout(&Unicycle, Integrator::Rk4, &c, &mut other).unwrap();
        assert_ne!(one, other);
    }

    #[test]
    fn one_step_noise_statistics() {
        // x_1 = F(x_0, u) + eps: sample mean and covariance of eps within confidence bounds.
        let n = 200_000;
        let cov = [0.05, 0.02, 0.0, 0.02, 0.04, -0.01, 0.0, -0.01, 0.1];
        let add = Gaussian::new("a", &cov, 3).unwrap();
        let x0 = [1.0, 2.0, 0.5];
        let u = [1.0, 0.3];
        let a = args(&x0, &u, n, 1, Some(&add), None);
        let mut out = vec![0.0; n * 2 * 3];
        rollout(&Unicycle, Integrator::Euler, &a, &mut out).unwrap();
        let mean_f = [
            1.0 + 0.1 * 0.5f64.cos(),
            2.0 + 0.1 * 0.5f64.sin(),
            0.5 + 0.03,
        ];
        let res: Vec<[f64; 3]> = out
            .chunks(6)
            .map(|c| [c[3] - mean_f[0], c[4] - mean_f[1], c[5] - mean_f[2]])
            .collect();
        for i in 0..3 {
            let m = res.iter().map(|r| r[i]).sum::<f64>() / n as f64;
            let se = (cov[4 * i] / n as f64).sqrt();
            assert!(m.abs() < 4.0 * se, "mean {i}: {m} (se {se})");
            for j in 0..3 {
                let c = res.iter().map(|r| r[i] * r[j]).sum::<f64>() / n as f64;
                // se of a sample covariance: sqrt((C_ii C_jj + C_ij^2) / n)
                let se = ((cov[4 * i] * cov[4 * j] + cov[3 * i + j].powi(2)) / n as f64).sqrt();
                assert!(
                    (c - cov[3 * i + j]).abs() < 4.5 * se,
                    "cov {i}{j}: {c} vs {}",
                    cov[3 * i + j]
                );
            }
        }
        // Standard normal tails: the fraction beyond 2 sigma is 4.55 %.
        let beyond = res
            .iter()
            .filter(|r| r[2].abs() > 2.0 * 0.1f64.sqrt())
            .count() as f64
            / n as f64;
        assert!((beyond - 0.0455).abs() < 0.003, "{beyond}");
    }

    #[test]
    fn disturbance_noise_enters_the_model() {
        // The pendulum's torque disturbance: one Euler step from rest at th = 0 gives
        // thd_1 = e dt / (m l^2), so Var(thd_1) = R (dt / (m l^2))^2.
        let m = Pendulum::new(2.0, 0.5, 9.81, 0.0).unwrap();
        let n = 100_000;
        let dist = Gaussian::new("d", &[0.3], 1).unwrap();
        let a = RolloutArgs {
            dt: 0.01,
            ..args(&[0.0, 0.0], &[0.0], n, 1, None, Some(&dist))
        };
        let mut out = vec![0.0; n * 2 * 2];
        rollout(&m, Integrator::Euler, &a, &mut out).unwrap();
        let var = out.chunks(4).map(|c| c[3] * c[3]).sum::<f64>() / n as f64;
        let want = 0.3 * (0.01f64 / 0.5).powi(2);
        assert!((var / want - 1.0).abs() < 0.02, "{var} vs {want}");
        assert!(out.chunks(4).all(|c| c[2] == 0.0));
    }

    #[test]
    fn given_noise_is_used_as_given() {
        // The unicycle with Euler, step by step by hand: x_{k+1} = f(x_k, u, e_k) + w_k
        // with the caller's e_k (speed and heading disturbance) and w_k (additive).
        let m = Unicycle;
        let (n, t) = (37, 5);
        let u = [1.0, 0.3];
        let us: Vec<f64> = (0..t).flat_map(|_| u).collect();
        let w: Vec<f64> = (0..n * t * 3)
            .map(|i| ((i * 7919) % 101) as f64 * 1e-3 - 0.05)
            .collect();
        let e: Vec<f64> = (0..t * 2).map(|i| (i as f64 - 4.0) * 0.01).collect();
        let a = args(&[0.1, -0.2, 0.3], &us, n, t, None, None);
        let given = GivenNoise {
            additive: Some(Rows::PerRow(&w)),
            disturbance: Some(Rows::Shared(&e)),
        };
        let mut out = vec![0.0; n * (t + 1) * 3];
        rollout_given(&m, Integrator::Euler, &a, &given, &mut out).unwrap();
        let mut ws = vec![0.0; workspace_len(3, 2)];
        for p in 0..n {
            let mut x = [0.1, -0.2, 0.3];
            for k in 0..t {
                let mut next = [0.0; 3];
                step(
                    &m,
                    Integrator::Euler,
                    &x,
                    &u,
                    &e[2 * k..2 * k + 2],
                    0.1,
                    &mut next,
                    &mut ws,
                );
                for i in 0..3 {
                    next[i] += w[(p * t + k) * 3 + i];
                }
                x = next;
                crate::testing::assert_rows(
                    &out[(p * (t + 1) + k + 1) * 3..][..3],
                    &x[..],
                    &format!("particle {p} step {k}"),
                );
            }
        }
        // The scalar kernel (models with branches) uses the given values the same way.
        let mut scalar = vec![0.0; out.len()];
        rollout_scalar(&m, Integrator::Euler, &a, &given, &mut scalar);
        crate::testing::assert_rows(&out, &scalar, "the scalar kernel");
        // Given and drawn for the same noise, or the wrong shape: errors.
        let add = Gaussian::new("a", &[0.1, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.1], 3).unwrap();
        let both = args(&[0.0; 3], &us, n, t, Some(&add), None);
        let err = rollout_given(&m, Integrator::Euler, &both, &given, &mut out).unwrap_err();
        assert!(
            err.to_string().contains("additive noise given twice"),
            "{err}"
        );
        let short = GivenNoise {
            additive: Some(Rows::Shared(&w[..3])),
            disturbance: None,
        };
        let err = rollout_given(&m, Integrator::Euler, &a, &short, &mut out).unwrap_err();
        assert!(err.to_string().contains("additive samples"), "{err}");
    }

    #[test]
    fn bad_input_is_reported() {
        let u = [1.0, 0.0, 1.0, 0.0];
        let mut out = vec![0.0; 3 * 3];
        let ok = args(&[0.0, 0.0, 0.0], &u, 1, 2, None, None);
        assert!(rollout(&Unicycle, Integrator::Euler, &ok, &mut out).is_ok());
        let e = rollout(
            &Unicycle,
            Integrator::Euler,
            &RolloutArgs { dt: 0.0, ..ok },
            &mut out,
        )
        .unwrap_err();
        assert!(e.to_string().contains("dt"), "{e}");
        let e = rollout(
            &Unicycle,
            Integrator::Euler,
            &args(&[0.0, f64::NAN, 0.0], &u, 1, 2, None, None),
            &mut out,
        )
        .unwrap_err();
        assert!(e.to_string().contains("x0"), "{e}");
        let e = rollout(
            &Unicycle,
            Integrator::Euler,
            &args(&[0.0, 0.0], &u, 1, 2, None, None),
            &mut out,
        )
        .unwrap_err();
        assert!(e.to_string().contains("x0"), "{e}");
        let g = Gaussian::new("noise", &[1.0, 0.0, 0.0, 1.0], 2).unwrap();
        let e = rollout(
            &Unicycle,
            Integrator::Euler,
            &args(&[0.0; 3], &u, 1, 2, Some(&g), None),
            &mut out,
        )
        .unwrap_err();
        assert!(e.to_string().contains("noise"), "{e}");
        assert!(Gaussian::new("c", &[1.0, 2.0, 0.0, 1.0], 2)
            .unwrap_err()
            .to_string()
            .contains("symmetric"));
        assert!(Gaussian::new("c", &[1.0, 2.0, 2.0, 1.0], 2)
            .unwrap_err()
            .to_string()
            .contains("semi-definite"));
        assert!(Gaussian::new("c", &[-1.0], 1).is_err());
        // Positive semi-definite (singular) covariances are accepted and reproduced.
        let g = Gaussian::new("c", &[1.0, 1.0, 1.0, 1.0], 2).unwrap();
        let f = g.factor();
        assert!(
            (f[0] * f[0] + f[1] * f[1] - 1.0).abs() < 1e-12
                && (f[0] * f[2] + f[1] * f[3] - 1.0).abs() < 1e-12
        );
        // A trajectory that diverges is reported, not returned silently.
        let big = [1e308, 0.0, 1e308, 0.0];
        let e = rollout(
            &Unicycle,
            Integrator::Euler,
            &RolloutArgs {
                dt: 1e10,
                ..args(&[0.0; 3], &big, 1, 2, None, None)
            },
            &mut out,
        )
        .unwrap_err();
        assert!(e.to_string().contains("non-finite"), "{e}");
    }
}

#[cfg(test)]
mod lane_tests {
    use super::*;
    use crate::models::{BicycleSteered, Drive, Mecanum, Omni3, Pendulum, Unicycle};
    use rand::Rng;

    fn noiseless_matches_steps<M: Model>(m: &M, x0: &[f64], u: &[f64], integ: Integrator) {
        let (n, t, nx) = (13, 30, m.nx());
        let inputs: Vec<f64> = (0..n * t)
            .flat_map(|k| u.iter().map(move |v| v * (1.0 + 0.01 * (k % 7) as f64)))
            .collect();
        let x0s: Vec<f64> = (0..n)
            .flat_map(|p| x0.iter().map(move |v| v + 0.1 * p as f64))
            .collect();
        let args = RolloutArgs {
            x0: Rows::PerRow(&x0s),
            inputs: Rows::PerRow(&inputs),
            n,
            steps: t,
            dt: 0.05,
            additive: None,
            disturbance: None,
            seed: 0,
            first_particle: 0,
        };
        let mut out = vec![0.0; n * (t + 1) * nx];
        rollout(m, integ, &args, &mut out).unwrap();
        let e = vec![0.0; m.ne()];
        for p in 0..n {
            let mut x = x0s[p * nx..(p + 1) * nx].to_vec();
            for k in 0..t {
                let uk = &inputs[(p * t + k) * m.nu()..(p * t + k + 1) * m.nu()];
                x = crate::testing::step_f64(m, integ, &x, uk, &e, 0.05);
                let got = &out[(p * (t + 1) + k + 1) * nx..(p * (t + 1) + k + 2) * nx];
                let what = format!("{} {integ:?} particle {p} step {k}", m.name());
                crate::testing::assert_rows(got, &x, &what);
            }
        }
    }

    #[test]
    fn lane_kernel_is_the_scalar_step() {
        for (_, integ) in Integrator::ALL {
            noiseless_matches_steps(&Unicycle, &[0.1, 0.2, 0.3], &[1.0, 0.4], integ);
            noiseless_matches_steps(
                &Pendulum::new(1.0, 0.5, 9.81, 0.1).unwrap(),
                &[0.5, 0.0],
                &[0.2],
                integ,
            );
            noiseless_matches_steps(
                &BicycleSteered::new(2.0, Drive::Front).unwrap(),
                &[0.0, 0.0, 0.2, 0.1],
                &[1.0, 0.1],
                integ,
            );
            noiseless_matches_steps(
                &Omni3::new(0.05, 0.2, Omni3::DEFAULT_ANGLES).unwrap(),
                &[0.0, 0.0, 0.2],
                &[1.0, 2.0, 3.0],
                integ,
            );
            noiseless_matches_steps(
                &Mecanum::new(0.05, 0.2, 0.1).unwrap(),
                &[0.0, 0.0, 0.2],
                &[1.0, 2.0, 3.0, 4.0],
                integ,
            );
        }
    }

    #[test]
    fn lane_streams_are_the_particle_streams() {
        let mut lanes = lane_rng(77, 1000);
        let mut scalar: Vec<ParticleRng> = (0..LANES)
            .map(|l| particle_rng(77, 1000 + l as u64))
            .collect();
        for _ in 0..100 {
            let v = lanes.next_u64();
            for l in 0..LANES {
                assert_eq!(v[l], scalar[l].next_u64());
            }
        }
    }
}
