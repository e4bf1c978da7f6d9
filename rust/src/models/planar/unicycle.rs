//! The unicycle, or two-wheeled robot with speed and turn-rate inputs.
//!
//! - state `[x, y, th]`, inputs `[v, w]` (speed m/s, turn rate rad/s);
//! - continuous model (note 001, eq. 11.13): `xdot = v cos th`, `ydot = v sin th`,
//!   `thdot = w`;
//! - disturbance `e = [e_v, e_th]`: the notes' nonlinear disturbances (note 000,
//!   "Two-wheeled robot with nonlinear disturbances"), applied before the step: the speed
//!   becomes `v + e_v` and the heading `th + e_th`. With explicit Euler the step is then
//!   exactly the notes' model
//!   `x_t = x + (v + e_v) cos(th + e_th) dt`, `y_t = y + (v + e_v) sin(th + e_th) dt`,
//!   `th_t = (th + e_th) + w dt`.
//!
//! Additive noise `x_t = g(x, u) + eps` (note 000, "additive Gaussian disturbances") is
//! the rollout's additive noise, not part of the model.

use crate::model::Model;
use crate::models::names;
use crate::scalar::Real;

/// The unicycle (also the kinematics of differential-drive and synchro-drive robots).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Unicycle;

/// A synchro-drive robot is kinematically a unicycle (note 001, "Unicycle").
pub type SynchroDrive = Unicycle;

impl Model for Unicycle {
    fn name(&self) -> &'static str {
        "unicycle"
    }
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        2
    }
    fn ne(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "th"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["v", "w"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_v", "e_th"])
    }
    #[inline(always)]
    fn rhs<T: Real>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let (s, c) = x[2].sin_cos();
        xdot[0] = u[0] * c;
        xdot[1] = u[0] * s;
        xdot[2] = u[1];
    }
    #[inline(always)]
    fn perturb<T: Real>(&self, x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        x[2] += e[1];
    }
}
