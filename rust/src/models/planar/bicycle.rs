//! The kinematic bicycle with speed and steering-angle inputs, on the rear axle.
//!
//! - state `[x, y, th]` of the rear-axle centre, inputs `[v, delta]`: rear-wheel speed
//!   (m/s) and front steering angle (rad), `|delta| < pi/2`;
//! - about the instantaneous centre of rotation (`w = v / R`, `tan delta = L / R`;
//!   Siciliano et al. 2009, §11.2.2):
//!   `xdot = v cos th`, `ydot = v sin th`, `thdot = v tan(delta) / L`;
//! - disturbance `e = [e_v, e_delta]`: noise on speed and steering angle, applied before
//!   the step.
//!
//! Car-like and tricycle robots are kinematically this bicycle (Siciliano et al. 2009,
//! §11.2; docs/models/planar.md, "Bicycle, car-like and tricycle").

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// Kinematic bicycle with wheelbase `L`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bicycle {
    /// Wheelbase `L`, rear axle to front axle (m).
    pub wheelbase: f64,
}

/// A car-like (Ackermann) robot, kinematically a bicycle.
pub type CarLike = Bicycle;
/// A tricycle robot (steered, driven front wheel), kinematically a bicycle.
pub type Tricycle = Bicycle;

impl Bicycle {
    /// A bicycle of wheelbase `L > 0`.
    pub fn new(wheelbase: f64) -> Result<Self> {
        check_positive("wheelbase", wheelbase)?;
        Ok(Self { wheelbase })
    }
}

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl Bicycle {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let (s, c) = x[2].sincos();
        xdot[0] = u[0] * c;
        xdot[1] = u[0] * s;
        xdot[2] = u[0] * u[1].tan() / T::c(self.wheelbase);
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
}

impl Model for Bicycle {
    fn name(&self) -> &'static str {
        "bicycle"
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
        names(&["v", "delta"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_v", "e_delta"])
    }

    fn check_input(&self, u: &[f64]) -> Result<()> {
        if u[1].abs() >= 0.5 * std::f64::consts::PI - 1e-9 {
            return Err(Error::invalid(
                "u",
                format!(
                    "steering angle delta must satisfy |delta| < pi/2 (tan delta is singular), got {}",
                    u[1]
                ),
            ));
        }
        Ok(())
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

crate::models::params::param_set! {
    /// Parameters of [`Bicycle`]. Default wheelbase 2.5 m, the scale of a passenger car
    /// (the `passenger_car` preset has 2.637 m).
    pub struct BicycleParams {
        /// Wheelbase `L` (m).
        pub wheelbase: f64 = 2.5,
    }
}

impl crate::models::params::FromParams for Bicycle {
    type Params = BicycleParams;
    fn from_params(p: &BicycleParams) -> Result<Self> {
        Self::new(p.wheelbase)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    #[test]
    fn circle_of_radius_l_over_tan_delta() {
        let m = Bicycle::new(2.5).unwrap();
        let (v, delta, t) = (3.0, 0.2, 2.0);
        let x = simulate(
            &m,
            Integrator::Rk4,
            &[0.0, 0.0, 0.0],
            &[v, delta],
            t / 200.0,
            200,
        );
        let r = 2.5 / delta.tan();
        let th = v * t / r;
        assert!((x[2] - th).abs() < 1e-12);
        assert!((x[0] - r * th.sin()).abs() < 1e-9);
        assert!((x[1] - r * (1.0 - th.cos())).abs() < 1e-9);
        assert!(m.check_input(&[1.0, 1.6]).is_err());
        assert!(Bicycle::new(0.0).is_err());
    }

    #[test]
    fn jacobians() {
        let m = Bicycle::new(1.7).unwrap();
        let mut r = Lcg(3);
        for _ in 0..20 {
            check_jacobians(
                &m,
                &r.vec(3, -3.0, 3.0),
                &[r.uniform(-3.0, 3.0), r.uniform(-0.6, 0.6)],
                &r.vec(2, -0.1, 0.1),
                0.1,
                1e-6,
            );
        }
    }
}
