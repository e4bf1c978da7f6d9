//! The pendulum (docs/models/planar.md, "Pendulum"): `m l^2 thdd + m g l sin th = T + e`.
//!
//! - state `[th, thd]` (rad, rad/s; `th = 0` hanging down), input `[T]` (N m);
//! - disturbance `e = [e_T]`: a torque disturbance inside the dynamics (held constant
//!   over a step);
//! - `thdd = (T + e - b thd) / (m l^2) - (g / l) sin th`, with an optional viscous
//!   damping `b >= 0` (0 by default).

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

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
            return Err(Error::invalid(
                "gravity",
                format!("expected a finite value, got {gravity}"),
            ));
        }
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(Error::invalid(
                "damping",
                format!("expected a finite value >= 0, got {damping}"),
            ));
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

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl Pendulum {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let ml2 = T::c(self.mass * self.length * self.length);
        xdot[0] = x[1];
        xdot[1] = (u[0] + e[0] - T::c(self.damping) * x[1]) / ml2
            - T::c(self.gravity / self.length) * x[0].sin();
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], _u: &mut [T], _e: &[T]) {}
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

    fn velocity_states(&self) -> &[usize] {
        &[1]
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

crate::models::params::param_set! {
    /// Parameters of [`Pendulum`]. Defaults: 1 kg on 1 m under `g = 9.81` m/s^2, no damping.
    pub struct PendulumParams {
        /// Mass `m` (kg).
        pub mass: f64 = 1.0,
        /// Length `l` (m).
        pub length: f64 = 1.0,
        /// Gravity `g` (m/s^2).
        pub gravity: f64 = 9.81,
        /// Viscous damping `b >= 0` (N m s/rad).
        pub damping: f64 = 0.0,
    }
}

impl crate::models::params::FromParams for Pendulum {
    type Params = PendulumParams;
    fn from_params(p: &PendulumParams) -> Result<Self> {
        Self::new(p.mass, p.length, p.gravity, p.damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    #[test]
    fn small_angle_period_and_energy() {
        let m = Pendulum::new(2.0, 0.5, 9.81, 0.0).unwrap();
        let wn = (9.81f64 / 0.5).sqrt();
        let t = 2.0;
        let th0 = 1e-4;
        let x = simulate(&m, Integrator::Rk4, &[th0, 0.0], &[0.0], t / 2000.0, 2000);
        assert!((x[0] - th0 * (wn * t).cos()).abs() < 1e-9 * th0 * 1e4);
        // Large swing: RK4 conserves energy to high order, semi-implicit Euler bounds it.
        let x0 = [2.0, 0.0];
        let e0 = m.energy(&x0);
        let x = simulate(&m, Integrator::Rk4, &x0, &[0.0], 1e-3, 5000);
        assert!((m.energy(&x) - e0).abs() < 1e-8 * e0);
        let x = simulate(&m, Integrator::SemiImplicitEuler, &x0, &[0.0], 1e-3, 5000);
        assert!((m.energy(&x) - e0).abs() < 1e-2 * e0);
        // Static torque balance: T = m g l sin(th) holds the pendulum.
        let th: f64 = 0.4;
        let torque = 2.0 * 9.81 * 0.5 * th.sin();
        let x = simulate(&m, Integrator::Rk4, &[th, 0.0], &[torque], 0.01, 100);
        assert!((x[0] - th).abs() < 1e-12 && x[1].abs() < 1e-12);
        assert!(Pendulum::new(-1.0, 1.0, 9.81, 0.0).is_err());
        assert!(Pendulum::new(1.0, 1.0, 9.81, -0.1).is_err());
    }

    #[test]
    fn integrator_orders() {
        // Error ratio on halving dt: ~2 (Euler), ~4 (Heun), ~16 (RK4).
        let m = Pendulum::new(1.0, 1.0, 9.81, 0.3).unwrap();
        let x0 = [1.0, 0.0];
        let reference = simulate(&m, Integrator::Rk4, &x0, &[0.2], 1e-4, 10000);
        for (integ, order) in [
            (Integrator::Euler, 1.0),
            (Integrator::Heun, 2.0),
            (Integrator::Rk4, 4.0),
        ] {
            let err = |n: usize| {
                let x = simulate(&m, integ, &x0, &[0.2], 1.0 / n as f64, n);
                ((x[0] - reference[0]).powi(2) + (x[1] - reference[1]).powi(2)).sqrt()
            };
            let ratio = err(50) / err(100);
            let want = 2f64.powf(order);
            assert!(
                ratio > 0.8 * want && ratio < 1.25 * want,
                "{integ:?}: ratio {ratio}, want {want}"
            );
        }
    }

    #[test]
    fn jacobians() {
        let m = Pendulum::new(1.5, 0.8, 9.81, 0.1).unwrap();
        let mut r = Lcg(6);
        for _ in 0..20 {
            check_jacobians(
                &m,
                &r.vec(2, -3.0, 3.0),
                &r.vec(1, -2.0, 2.0),
                &r.vec(1, -0.5, 0.5),
                0.05,
                1e-6,
            );
        }
    }
}
