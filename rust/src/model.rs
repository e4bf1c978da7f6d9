//! The model contract.
//!
//! A motion model (docs/theory/motion-models.md): a state `x`, inputs `u` and disturbances
//! `e`, with continuous dynamics `xdot = f(x, u, e)` and a discrete step
//! `x_t = F(x_{t-1}, u_t, e_t)` obtained from `f` by an [`Integrator`].
//!
//! The disturbance of a model enters in one or both of two ways, documented per model:
//! - **continuously**, inside `f` (a torque disturbance on the pendulum, wind on a
//!   vehicle): [`Model::rhs`] reads `e` and the integrator holds it constant over the step;
//! - **before the step**, as the nonlinear disturbances of the two-wheeled robot
//!   (noise on speed and on heading): [`Model::perturb`] changes a copy of `(x, u)`, and the
//!   step is then integrated from the perturbed values.
//!
//! The equations are written once, generic over the scalar [`Real`], so the exact
//! Jacobians of the discrete step come from dual numbers ([`crate::jacobian`]).

use crate::error::Result;
use crate::integrate::Integrator;
use crate::lanes::{F64x8, LANES};
use crate::scalar::Real;

/// A motion model. Implementors write [`Model::rhs`] (and, where they have one,
/// [`Model::perturb`]) once, generic over the scalar.
pub trait Model: Send + Sync {
    /// Short name, e.g. `"unicycle"`.
    fn name(&self) -> &'static str;
    /// State dimension `nx`.
    fn nx(&self) -> usize;
    /// Input dimension `nu`.
    fn nu(&self) -> usize;
    /// Disturbance dimension `ne`.
    fn ne(&self) -> usize;
    /// Names of the state components, in order.
    fn state_names(&self) -> Vec<String>;
    /// Names of the input components, in order.
    fn input_names(&self) -> Vec<String>;
    /// Names of the disturbance components, in order.
    fn disturbance_names(&self) -> Vec<String>;

    /// Continuous right-hand side `xdot = f(x, u, e)`.
    fn rhs<T: Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]);

    /// The derivatives of the states that are not [`Model::velocity_states`] (the other
    /// entries of `xdot` may be left as they are): what semi-implicit Euler's second
    /// evaluation needs. Default: the whole [`Model::rhs`]; a model whose velocity
    /// derivatives are costly (a robot's forward dynamics) computes only the rest.
    #[inline(always)]
    fn rhs_positions<T: Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        self.rhs(x, u, e, xdot)
    }

    /// Disturbance applied to copies of the state and input before the step is
    /// integrated (default: none).
    #[inline(always)]
    fn perturb<T: Real>(&self, _x: &mut [T], _u: &mut [T], _e: &[T]) {}

    /// Indices of the states that are velocities of other states, updated first by
    /// semi-implicit Euler (default: none, which makes it explicit Euler).
    fn velocity_states(&self) -> &[usize] {
        &[]
    }

    /// A model given directly in discrete time computes its step here and returns
    /// `true`; the integrator is then not used. Default: `false` (continuous model).
    #[inline(always)]
    fn discrete_step<T: Real>(&self, _x: &[T], _u: &[T], _e: &[T], _dt: T, _out: &mut [T]) -> bool {
        false
    }

    /// Reject states where the model is singular or undefined (finite values and the
    /// length are checked by the caller). Default: every finite state is admissible.
    fn check_state(&self, _x: &[f64]) -> Result<()> {
        Ok(())
    }

    /// Reject inputs where the model is singular or undefined. Default: none.
    fn check_input(&self, _u: &[f64]) -> Result<()> {
        Ok(())
    }

    /// Reject a step `dt` (already finite and `> 0`) that the model cannot take, e.g. a
    /// discrete system's step of another length than its sample period. Default: any.
    fn check_dt(&self, _dt: f64) -> Result<()> {
        Ok(())
    }

    /// The model's equations are branch-free and written once over
    /// [`crate::scalar::Arith`], so rollouts evaluate them on 8 particles at a time
    /// ([`Model::rhs_lanes`], [`Model::perturb_lanes`]; see [`simd_equations`]).
    const SIMD: bool = false;

    /// The model has a [`Model::project`] step (default: `false`, no projection).
    const PROJECT: bool = false;

    /// Projection applied to the state at the end of every discrete step, e.g. the
    /// renormalization of a unit quaternion (called only when [`Model::PROJECT`]).
    #[inline(always)]
    fn project<T: Real>(&self, _x: &mut [T]) {}

    /// [`Model::project`] on 8 particles at once (default: lane by lane in `f64`).
    fn project_lanes<const F: bool>(&self, x: &mut [F64x8<F>]) {
        let mut xl = vec![0.0; x.len()];
        for l in 0..LANES {
            lane(x, l, &mut xl);
            self.project(&mut xl);
            for (d, v) in x.iter_mut().zip(&xl) {
                d.0[l] = *v;
            }
        }
    }

    /// [`Model::rhs`] on 8 particles at once. The default evaluates lane by lane in
    /// `f64`; models with `SIMD = true` override it with the same equations on lanes.
    fn rhs_lanes<const F: bool>(
        &self,
        x: &[F64x8<F>],
        u: &[F64x8<F>],
        e: &[F64x8<F>],
        xdot: &mut [F64x8<F>],
    ) {
        let (mut xl, mut ul, mut el) = (vec![0.0; x.len()], vec![0.0; u.len()], vec![0.0; e.len()]);
        let mut o = vec![0.0; x.len()];
        for l in 0..LANES {
            lane(x, l, &mut xl);
            lane(u, l, &mut ul);
            lane(e, l, &mut el);
            self.rhs(&xl, &ul, &el, &mut o);
            for (d, v) in xdot.iter_mut().zip(&o) {
                d.0[l] = *v;
            }
        }
    }

    /// [`Model::rhs_positions`] on 8 particles at once (default: [`Model::rhs_lanes`]).
    #[inline(always)]
    fn rhs_positions_lanes<const F: bool>(
        &self,
        x: &[F64x8<F>],
        u: &[F64x8<F>],
        e: &[F64x8<F>],
        xdot: &mut [F64x8<F>],
    ) {
        self.rhs_lanes(x, u, e, xdot)
    }

    /// [`Model::perturb`] on 8 particles at once (default: lane by lane in `f64`).
    fn perturb_lanes<const F: bool>(&self, x: &mut [F64x8<F>], u: &mut [F64x8<F>], e: &[F64x8<F>]) {
        let (mut xl, mut ul, mut el) = (vec![0.0; x.len()], vec![0.0; u.len()], vec![0.0; e.len()]);
        for l in 0..LANES {
            lane(x, l, &mut xl);
            lane(u, l, &mut ul);
            lane(e, l, &mut el);
            self.perturb(&mut xl, &mut ul, &el);
            for (d, v) in x.iter_mut().zip(&xl) {
                d.0[l] = *v;
            }
            for (d, v) in u.iter_mut().zip(&ul) {
                d.0[l] = *v;
            }
        }
    }
}

fn lane<const F: bool>(v: &[F64x8<F>], l: usize, out: &mut [f64]) {
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.0[l];
    }
}

/// Implements [`Model::rhs`], [`Model::perturb`], their lane versions and `SIMD = true`
/// from two methods of the model written once over [`crate::scalar::Arith`]:
/// `fn $rhs<T: Arith>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T])` and
/// `fn $perturb<T: Arith>(&self, x: &mut [T], u: &mut [T], e: &[T])`.
/// Use it inside the `impl Model for ...` block.
#[macro_export]
macro_rules! simd_equations {
    ($rhs:ident, $perturb:ident, $project:ident) => {
        $crate::simd_equations!($rhs, $perturb);
        const PROJECT: bool = true;
        #[inline(always)]
        fn project<T: $crate::scalar::Real>(&self, x: &mut [T]) {
            self.$project(x)
        }
        #[inline(always)]
        fn project_lanes<const F: bool>(&self, x: &mut [$crate::lanes::F64x8<F>]) {
            self.$project(x)
        }
    };
    ($rhs:ident, $perturb:ident) => {
        const SIMD: bool = true;
        #[inline(always)]
        fn rhs<T: $crate::scalar::Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
            self.$rhs(x, u, e, xdot)
        }
        #[inline(always)]
        fn perturb<T: $crate::scalar::Real>(&self, x: &mut [T], u: &mut [T], e: &[T]) {
            self.$perturb(x, u, e)
        }
        #[inline(always)]
        fn rhs_lanes<const F: bool>(
            &self,
            x: &[$crate::lanes::F64x8<F>],
            u: &[$crate::lanes::F64x8<F>],
            e: &[$crate::lanes::F64x8<F>],
            xdot: &mut [$crate::lanes::F64x8<F>],
        ) {
            self.$rhs(x, u, e, xdot)
        }
        #[inline(always)]
        fn perturb_lanes<const F: bool>(
            &self,
            x: &mut [$crate::lanes::F64x8<F>],
            u: &mut [$crate::lanes::F64x8<F>],
            e: &[$crate::lanes::F64x8<F>],
        ) {
            self.$perturb(x, u, e)
        }
    };
}
pub use simd_equations;

/// Length of the scratch space that [`step`] needs for a model with `nx` states and
/// `nu` inputs.
pub fn workspace_len(nx: usize, nu: usize) -> usize {
    nx + nu + Integrator::SCRATCH * nx
}

/// One discrete step `out = F(x, u, e)` of `model` with `integrator` over `dt`.
///
/// `ws` is scratch space of at least [`workspace_len`] elements; nothing is allocated.
/// Sizes are the caller's responsibility (the checked entry points are in
/// [`crate::rollout`]).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn step<M: Model + ?Sized, T: Real>(
    model: &M,
    integrator: Integrator,
    x: &[T],
    u: &[T],
    e: &[T],
    dt: T,
    out: &mut [T],
    ws: &mut [T],
) {
    let nx = model.nx();
    let nu = model.nu();
    let (xp, rest) = ws.split_at_mut(nx);
    let (up, scratch) = rest.split_at_mut(nu);
    xp.copy_from_slice(x);
    up.copy_from_slice(u);
    model.perturb(xp, up, e);
    if model.discrete_step(xp, up, e, dt, out) {
        return;
    }
    integrator.integrate(model, xp, up, e, dt, out, scratch);
    if M::PROJECT {
        model.project(out);
    }
}

/// [`step`] on 8 particles at once (the lane version of the model's equations), in the
/// lanes' fusion mode `F`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn step_lanes<M: Model + ?Sized, const F: bool>(
    model: &M,
    integrator: Integrator,
    x: &[F64x8<F>],
    u: &[F64x8<F>],
    e: &[F64x8<F>],
    dt: f64,
    out: &mut [F64x8<F>],
    ws: &mut [F64x8<F>],
) {
    let nx = model.nx();
    let nu = model.nu();
    let (xp, rest) = ws.split_at_mut(nx);
    let (up, scratch) = rest.split_at_mut(nu);
    xp.copy_from_slice(x);
    up.copy_from_slice(u);
    model.perturb_lanes(xp, up, e);
    let f = crate::integrate::LaneRhs { model, u: up, e };
    integrator.integrate_with(
        f,
        model.velocity_states(),
        xp,
        F64x8::splat(dt),
        out,
        scratch,
    );
    if M::PROJECT {
        model.project_lanes(out);
    }
}
