//! The kinematic bicycle with the steering angle as a state (Siciliano et al. 2009, §11.2.2;
//! docs/models/planar.md, "Bicycle with steering state").
//!
//! - state `q = [x, y, th, phi]`: rear-wheel contact point, heading, steering angle;
//! - inputs `[v, w_s]`: driving speed and steering rate;
//! - front-wheel drive (Siciliano et al. 2009, eq. 11.18), `v` the front-wheel speed:
//!   `xdot = v cos th cos phi`, `ydot = v sin th cos phi`, `thdot = v sin(phi) / l`,
//!   `phidot = w_s`;
//! - rear-wheel drive (Siciliano et al. 2009, eq. 11.19), `v` the rear-wheel speed:
//!   `xdot = v cos th`, `ydot = v sin th`, `thdot = v tan(phi) / l`, `phidot = w_s`
//!   (singular at `phi = ±pi/2`);
//! - disturbance `e = [e_v, e_w]`: noise on the two inputs, applied before the step.

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// Which wheel drives the bicycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// Front-wheel drive (11.18).
    Front,
    /// Rear-wheel drive (11.19).
    Rear,
}

impl Drive {
    /// Parse `"front"` or `"rear"`.
    pub fn from_name(s: &str) -> Result<Self> {
        match s {
            "front" => Ok(Drive::Front),
            "rear" => Ok(Drive::Rear),
            _ => Err(Error::invalid(
                "drive",
                format!("expected \"front\" or \"rear\", got {s:?}"),
            )),
        }
    }
    /// `"front"` or `"rear"`.
    pub fn name(self) -> &'static str {
        match self {
            Drive::Front => "front",
            Drive::Rear => "rear",
        }
    }
}

/// Bicycle with steering state, wheelbase `l`, front- or rear-wheel drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BicycleSteered {
    /// Wheelbase `l` (m).
    pub wheelbase: f64,
    /// Driven wheel.
    pub drive: Drive,
}

impl BicycleSteered {
    /// A bicycle of wheelbase `l > 0` with the given drive.
    pub fn new(wheelbase: f64, drive: Drive) -> Result<Self> {
        check_positive("wheelbase", wheelbase)?;
        Ok(Self { wheelbase, drive })
    }
}

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl BicycleSteered {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let (s, c) = x[2].sincos();
        let l = T::c(self.wheelbase);
        match self.drive {
            Drive::Front => {
                let (sp, cp) = x[3].sincos();
                xdot[0] = u[0] * c * cp;
                xdot[1] = u[0] * s * cp;
                xdot[2] = u[0] * sp / l;
            }
            Drive::Rear => {
                xdot[0] = u[0] * c;
                xdot[1] = u[0] * s;
                xdot[2] = u[0] * x[3].tan() / l;
            }
        }
        xdot[3] = u[1];
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
}

impl Model for BicycleSteered {
    fn name(&self) -> &'static str {
        "bicycle_steered"
    }
    fn nx(&self) -> usize {
        4
    }
    fn nu(&self) -> usize {
        2
    }
    fn ne(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "th", "phi"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["v", "w_s"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_v", "e_w"])
    }

    fn check_state(&self, x: &[f64]) -> Result<()> {
        if self.drive == Drive::Rear && x[3].abs() >= 0.5 * std::f64::consts::PI - 1e-9 {
            return Err(Error::invalid(
                "x",
                format!(
                    "rear-wheel-drive bicycle: steering angle phi must satisfy |phi| < pi/2 (tan phi is singular), got {}",
                    x[3]
                ),
            ));
        }
        Ok(())
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

crate::models::params::param_set! {
    /// Parameters of [`BicycleSteered`]. Defaults: wheelbase 2.5 m (as [`super::bicycle::BicycleParams`]),
    /// rear-wheel drive.
    pub struct BicycleSteeredParams {
        /// Wheelbase `l` (m).
        pub wheelbase: f64 = 2.5,
        /// `"front"` or `"rear"` (the driven wheel).
        pub drive: String = String::from("rear"),
    }
}

impl crate::models::params::FromParams for BicycleSteered {
    type Params = BicycleSteeredParams;
    fn from_params(p: &BicycleSteeredParams) -> Result<Self> {
        Self::new(p.wheelbase, Drive::from_name(&p.drive)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    #[test]
    fn fixed_steering_circles() {
        // With w_s = 0 the steering stays put and the rear wheel turns on a circle:
        // rear drive radius l / tan(phi) at speed v; front drive: rear speed v cos(phi),
        // turn rate v sin(phi) / l, so the same radius.
        let (l, phi, v, t) = (2.0, 0.3, 1.5, 3.0);
        for drive in [Drive::Front, Drive::Rear] {
            let m = BicycleSteered::new(l, drive).unwrap();
            let x = simulate(
                &m,
                Integrator::Rk4,
                &[0.0, 0.0, 0.0, phi],
                &[v, 0.0],
                t / 300.0,
                300,
            );
            let rate = match drive {
                Drive::Front => v * phi.sin() / l,
                Drive::Rear => v * phi.tan() / l,
            };
            let r = l / phi.tan();
            assert!((x[2] - rate * t).abs() < 1e-12);
            assert!((x[0] - r * x[2].sin()).abs() < 1e-9);
            assert!((x[1] - r * (1.0 - x[2].cos())).abs() < 1e-9);
            assert_eq!(x[3], phi);
        }
        let m = BicycleSteered::new(l, Drive::Rear).unwrap();
        assert!(m
            .check_state(&[0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2])
            .is_err());
        assert!(BicycleSteered::new(l, Drive::Front)
            .unwrap()
            .check_state(&[0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2])
            .is_ok());
        assert!(Drive::from_name("all").is_err());
    }

    #[test]
    fn jacobians() {
        let mut r = Lcg(4);
        for drive in [Drive::Front, Drive::Rear] {
            let m = BicycleSteered::new(1.3, drive).unwrap();
            for _ in 0..10 {
                let mut x = r.vec(4, -3.0, 3.0);
                x[3] = r.uniform(-1.0, 1.0);
                check_jacobians(
                    &m,
                    &x,
                    &r.vec(2, -2.0, 2.0),
                    &r.vec(2, -0.1, 0.1),
                    0.05,
                    1e-6,
                );
            }
        }
    }
}
