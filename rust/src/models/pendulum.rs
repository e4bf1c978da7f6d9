//! The pendulum of note 000 ("Motion modeling"): `m l^2 thdd + m g l sin th = T + e`.
//!
//! - state `[th, thd]` (rad, rad/s; `th = 0` hanging down), input `[T]` (N m);
//! - disturbance `e = [e_T]`: a torque disturbance inside the dynamics (held constant
//!   over a step);
//! - `thdd = (T + e - b thd) / (m l^2) - (g / l) sin th`, with an optional viscous
//!   damping `b >= 0` (0 in the notes).

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Real;

/// A point-mass pendulum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pendulum {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Length `l` (m).
    pub length: f64,
    /// Gravity `g` (m/s^2).
    pub gravity: f64,
    /// Viscous damping `b` (N m s/rad).
    pub damping: f64,
}

impl Pendulum {
    /// A pendulum with mass, length, gravity and damping.
    pub fn new(mass: f64, length: f64, gravity: f64, damping: f64) -> Result<Self> {
        check_positive("mass", mass)?;
        check_positive("length", length)?;
        if !gravity.is_finite() {
            return Err(Error::invalid("gravity", format!("expected a finite value, got {gravity}")));
        }
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(Error::invalid("damping", format!("expected a finite value >= 0, got {damping}")));
        }
        Ok(Self {
            mass,
            length,
            gravity,
            damping,
        })
    }

    /// Total energy `m l^2 thd^2 / 2 + m g l (1 - cos th)`.
    pub fn energy(&self, x: &[f64]) -> f64 {
        let (m, l, g) = (self.mass, self.length, self.gravity);
        0.5 * m * l * l * x[1] * x[1] + m * g * l * (1.0 - x[0].cos())
    }
}

impl Model for Pendulum {
    fn name(&self) -> &'static str {
        "pendulum"
    }
    fn nx(&self) -> usize {
        2
    }
    fn nu(&self) -> usize {
        1
    }
    fn ne(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        names(&["th", "thd"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["T"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_T"])
    }
    #[inline(always)]
    fn rhs<T: Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let ml2 = T::c(self.mass * self.length * self.length);
        xdot[0] = x[1];
        xdot[1] = (u[0] + e[0] - T::c(self.damping) * x[1]) / ml2
            - T::c(self.gravity / self.length) * x[0].sin();
    }
    fn velocity_states(&self) -> &[usize] {
        &[1]
    }
}
