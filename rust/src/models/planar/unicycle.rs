//! The unicycle, or two-wheeled robot with speed and turn-rate inputs.
//!
//! - state `[x, y, th]`, inputs `[v, w]` (speed m/s, turn rate rad/s);
//! - continuous model (Siciliano et al. 2009, eq. 11.13): `xdot = v cos th`, `ydot = v sin th`,
//!   `thdot = w`;
//! - disturbance `e = [e_v, e_th]`: nonlinear disturbances on speed and heading
//!   (docs/theory/motion-models.md#where-a-disturbance-enters), applied before the step: the
//!   speed becomes `v + e_v` and the heading `th + e_th`. With explicit Euler the step is
//!   then exactly
//!   `x_t = x + (v + e_v) cos(th + e_th) dt`, `y_t = y + (v + e_v) sin(th + e_th) dt`,
//!   `th_t = (th + e_th) + w dt`.
//!
//! Additive noise `x_t = g(x, u) + eps` (additive Gaussian disturbances) is
//! the rollout's additive noise, not part of the model.

use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// The unicycle (also the kinematics of differential-drive and synchro-drive robots).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Unicycle;

/// A synchro-drive robot is kinematically a unicycle (Siciliano et al. 2009, §11.2).
pub type SynchroDrive = Unicycle;

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl Unicycle {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let (s, c) = x[2].sincos();
        xdot[0] = u[0] * c;
        xdot[1] = u[0] * s;
        xdot[2] = u[1];
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        x[2] += e[1];
    }
}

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
    crate::simd_equations!(eq_rhs, eq_perturb);
}

impl crate::models::params::FromParams for Unicycle {
    type Params = crate::models::params::NoParams;
    fn from_params(_: &Self::Params) -> crate::error::Result<Self> {
        Ok(Unicycle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, step_f64, Lcg};

    #[test]
    fn straight_line_and_arc() {
        let m = Unicycle;
        // Straight line along th = 0.3: exact for every integrator.
        let x = simulate(&m, Integrator::Rk4, &[1.0, 2.0, 0.3], &[2.0, 0.0], 0.1, 50);
        assert!((x[0] - (1.0 + 10.0 * 0.3f64.cos())).abs() < 1e-12);
        assert!((x[1] - (2.0 + 10.0 * 0.3f64.sin())).abs() < 1e-12);
        // Constant-curvature arc: radius v/w about the centre (0, v/w).
        let (v, w, t) = (1.0, 0.5, 4.0);
        let x = simulate(
            &m,
            Integrator::Rk4,
            &[0.0, 0.0, 0.0],
            &[v, w],
            t / 400.0,
            400,
        );
        let r = v / w;
        assert!((x[0] - r * (w * t).sin()).abs() < 1e-10);
        assert!((x[1] - r * (1.0 - (w * t).cos())).abs() < 1e-10);
        assert!((x[2] - w * t).abs() < 1e-12);
        // Pure rotation.
        let x = simulate(
            &m,
            Integrator::Euler,
            &[1.0, 1.0, 0.0],
            &[0.0, 1.0],
            0.01,
            100,
        );
        assert_eq!(&x[..2], &[1.0, 1.0]);
        assert!((x[2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn nonlinear_disturbance_form() {
        // Euler with e = [e_v, e_th] is exactly the documented equation.
        let (x, u, e, dt) = ([0.5, -1.0, 0.7], [1.2, 0.4], [0.1, -0.05], 0.1);
        let out = step_f64(&Unicycle, Integrator::Euler, &x, &u, &e, dt);
        let th = x[2] + e[1];
        assert!((out[0] - (x[0] + (u[0] + e[0]) * th.cos() * dt)).abs() < 1e-15);
        assert!((out[1] - (x[1] + (u[0] + e[0]) * th.sin() * dt)).abs() < 1e-15);
        assert!((out[2] - (th + u[1] * dt)).abs() < 1e-15);
    }

    #[test]
    fn jacobians() {
        let mut r = Lcg(1);
        for _ in 0..20 {
            check_jacobians(
                &Unicycle,
                &r.vec(3, -3.0, 3.0),
                &r.vec(2, -2.0, 2.0),
                &r.vec(2, -0.2, 0.2),
                0.1,
                1e-6,
            );
        }
    }
}
