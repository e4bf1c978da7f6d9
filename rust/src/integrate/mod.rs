//! Fixed-step integrators of `xdot = f(x, u, e)` over one step, with `u` and `e` held
//! constant over the step (zero-order hold).
//!
//! Each lives in its own file: [`euler`], [`semi_implicit`], [`heun`], [`rk4`].

pub mod dopri5;
pub mod euler;
pub mod heun;
pub mod rk4;
pub mod semi_implicit;

use crate::error::{Error, Result};
use crate::lanes::F64x8;
use crate::model::Model;
use crate::scalar::{Arith, Real};

/// A right-hand side `xdot = f(x)` as the integrators see it (inputs and disturbance
/// already bound). Closures are right-hand sides; [`ModelRhs`] is the model's own, a
/// struct whose `eval` is always inlined, so that the integrator, the model and its
/// vector lanes compile into one loop body.
pub trait Rhs<T> {
    /// Write `f(x)` into `xdot`.
    fn eval(&mut self, x: &[T], xdot: &mut [T]);
    /// Write at least the entries of `f(x)` that are not velocity states into `xdot`
    /// (semi-implicit Euler's second evaluation); default: all of [`Rhs::eval`].
    #[inline(always)]
    fn eval_positions(&mut self, x: &[T], xdot: &mut [T]) {
        self.eval(x, xdot)
    }
}

impl<T, F: FnMut(&[T], &mut [T])> Rhs<T> for F {
    #[inline(always)]
    fn eval(&mut self, x: &[T], xdot: &mut [T]) {
        self(x, xdot)
    }
}

/// A model's right-hand side at fixed `u` and `e`, in any scalar of the equations.
pub struct ModelRhs<'a, M: ?Sized, T> {
    /// The model.
    pub model: &'a M,
    /// Inputs held over the step.
    pub u: &'a [T],
    /// Disturbance held over the step.
    pub e: &'a [T],
}

impl<M: Model + ?Sized, T: Real> Rhs<T> for ModelRhs<'_, M, T> {
    #[inline(always)]
    fn eval(&mut self, x: &[T], xdot: &mut [T]) {
        rhs(self.model, x, self.u, self.e, xdot)
    }
    #[inline(always)]
    fn eval_positions(&mut self, x: &[T], xdot: &mut [T]) {
        rhs_positions(self.model, x, self.u, self.e, xdot)
    }
}

/// `model.rhs(x, u, e, xdot)` as an ordinary function of its own for each model and scalar
/// (`f64`, duals), which the optimizer inlines where it is small and calls where it is not.
///
/// The models write their equations `#[inline(always)]`, because the lane kernels need
/// them compiled *into* the dispatched clones ([`crate::simd_dispatch`]); the scalar and
/// dual paths, which need no such thing, go through here, so that an integrator with four
/// stages (and the Jacobians, which step in dual numbers) holds one copy of a large
/// right-hand side, not one per stage (smaller code; the release compile time was not
/// measurably shorter for it).
#[inline]
pub fn rhs<M: Model + ?Sized, T: Real>(model: &M, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
    model.rhs(x, u, e, xdot)
}

/// [`Model::rhs_positions`] as an ordinary function, for the reason given at [`rhs`].
#[inline]
pub fn rhs_positions<M: Model + ?Sized, T: Real>(
    model: &M,
    x: &[T],
    u: &[T],
    e: &[T],
    xdot: &mut [T],
) {
    model.rhs_positions(x, u, e, xdot)
}

/// The lane version of [`ModelRhs`] (8 particles at once).
pub struct LaneRhs<'a, M: ?Sized, const F: bool = false> {
    /// The model.
    pub model: &'a M,
    /// Inputs held over the step.
    pub u: &'a [F64x8<F>],
    /// Disturbance held over the step.
    pub e: &'a [F64x8<F>],
}

impl<M: Model + ?Sized, const F: bool> Rhs<F64x8<F>> for LaneRhs<'_, M, F> {
    #[inline(always)]
    fn eval(&mut self, x: &[F64x8<F>], xdot: &mut [F64x8<F>]) {
        self.model.rhs_lanes(x, self.u, self.e, xdot)
    }
    #[inline(always)]
    fn eval_positions(&mut self, x: &[F64x8<F>], xdot: &mut [F64x8<F>]) {
        self.model.rhs_positions_lanes(x, self.u, self.e, xdot)
    }
}

/// A fixed-step integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Integrator {
    /// Explicit Euler, the finite-difference form (right-hand side at the previous
    /// values): `x_t = x_{t-1} + f(x_{t-1}, u_t) dt` (docs/conventions.md, "Integrators").
    #[default]
    Euler,
    /// Semi-implicit (symplectic) Euler: velocity states first, then the others from
    /// the updated velocities. Equal to [`Integrator::Euler`] for kinematic models.
    SemiImplicitEuler,
    /// Heun's method (explicit trapezoid), second order.
    Heun,
    /// The classic fourth-order Runge–Kutta method.
    Rk4,
}

impl Integrator {
    /// Scratch vectors of length `nx` that the most demanding method needs.
    pub const SCRATCH: usize = 5;

    /// Every method, with its name.
    pub const ALL: [(&'static str, Integrator); 4] = [
        ("euler", Integrator::Euler),
        ("semi_implicit_euler", Integrator::SemiImplicitEuler),
        ("heun", Integrator::Heun),
        ("rk4", Integrator::Rk4),
    ];

    /// Parse a method name (`"euler"`, `"semi_implicit_euler"`, `"heun"`, `"rk4"`).
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, i)| *i)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|(n, _)| *n).collect();
                Error::invalid(
                    "integrator",
                    format!("expected one of {names:?}, got {name:?}"),
                )
            })
    }

    /// The method's name.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(_, i)| *i == self).unwrap().0
    }

    /// Integrate one step of a model from `x` into `out`; `scratch` holds at least
    /// `SCRATCH * nx` elements.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn integrate<M: Model + ?Sized, T: Real>(
        self,
        model: &M,
        x: &[T],
        u: &[T],
        e: &[T],
        dt: T,
        out: &mut [T],
        scratch: &mut [T],
    ) {
        let f = ModelRhs { model, u, e };
        self.integrate_with(f, model.velocity_states(), x, dt, out, scratch);
    }

    /// Integrate one step of `xdot = f(x)` (`f` writes `xdot` into its second argument),
    /// for any scalar of the model equations (`f64`, duals, 8 lanes); `vel` lists the
    /// velocity states (for semi-implicit Euler).
    #[inline(always)]
    pub fn integrate_with<T: Arith, F: Rhs<T>>(
        self,
        f: F,
        vel: &[usize],
        x: &[T],
        dt: T,
        out: &mut [T],
        scratch: &mut [T],
    ) {
        match self {
            Integrator::Euler => euler::step(f, x, dt, out, scratch),
            Integrator::SemiImplicitEuler => semi_implicit::step(f, vel, x, dt, out, scratch),
            Integrator::Heun => heun::step(f, x, dt, out, scratch),
            Integrator::Rk4 => rk4::step(f, x, dt, out, scratch),
        }
    }
}
