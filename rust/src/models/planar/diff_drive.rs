//! Differential drive from wheel speeds.
//!
//! - state `[x, y, th]`, inputs `[w_r, w_l]`: right and left wheel angular speeds (rad/s);
//! - body velocities, in both conventions in use, which agree when `d = 2 l`
//!   (docs/theory/errata.md#two-smaller-points):
//!   - half-track `l` (wheel to centre):
//!     `v = r (w_1 + w_2) / 2`, `w = r (w_1 - w_2) / (2 l)`, with wheel 1 the one whose
//!     forward spin turns the robot counter-clockwise, i.e. the right wheel;
//!   - track `d` (distance between the wheels), right wheel first (Siciliano et al. 2009,
//!     eq. 11.14):
//!     `v = r (w_R + w_L) / 2`, `w = r (w_R - w_L) / d`;
//! - then the unicycle: `xdot = v cos th`, `ydot = v sin th`, `thdot = w`;
//! - disturbance `e = [e_r, e_l]`: noise on the wheel speeds, applied before the step.

use crate::error::{check_positive, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// Differential-drive robot with wheel radius `r` and half-track `l` (track `d = 2 l`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffDrive {
    /// Wheel radius `r` (m).
    pub wheel_radius: f64,
    /// Half-track `l`: distance from each wheel to the centre (m).
    pub half_track: f64,
}

impl DiffDrive {
    /// From wheel radius and half-track `l`.
    pub fn with_half_track(wheel_radius: f64, half_track: f64) -> Result<Self> {
        check_positive("wheel_radius", wheel_radius)?;
        check_positive("half_track", half_track)?;
        Ok(Self {
            wheel_radius,
            half_track,
        })
    }

    /// From wheel radius and track `d`, the distance between the wheels.
    pub fn with_track(wheel_radius: f64, track: f64) -> Result<Self> {
        check_positive("track", track)?;
        Self::with_half_track(wheel_radius, 0.5 * track)
    }

    /// Track `d = 2 l` (m).
    pub fn track(&self) -> f64 {
        2.0 * self.half_track
    }

    /// Body speed and turn rate `(v, w)` from wheel speeds `(w_r, w_l)` (eq. 11.14).
    #[inline(always)]
    pub fn body_twist<T: Arith>(&self, w_r: T, w_l: T) -> (T, T) {
        let r = T::c(self.wheel_radius);
        let v = r * (w_r + w_l) * T::c(0.5);
        let w = r * (w_r - w_l) / T::c(2.0 * self.half_track);
        (v, w)
    }

    /// Wheel speeds `(w_r, w_l)` that produce body speed `v` and turn rate `w`.
    pub fn wheel_speeds(&self, v: f64, w: f64) -> (f64, f64) {
        let r = self.wheel_radius;
        let l = self.half_track;
        ((v + w * l) / r, (v - w * l) / r)
    }
}

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl DiffDrive {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let (v, w) = self.body_twist(u[0], u[1]);
        let (s, c) = x[2].sincos();
        xdot[0] = v * c;
        xdot[1] = v * s;
        xdot[2] = w;
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
}

impl Model for DiffDrive {
    fn name(&self) -> &'static str {
        "diff_drive"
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
        names(&["w_r", "w_l"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_r", "e_l"])
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

crate::models::params::param_set! {
    /// Parameters of [`DiffDrive`]: give `half_track` or `track`, not both. Defaults: the
    /// ROBOTIS TurtleBot3 Burger (wheel radius 0.033 m, wheel separation 0.160 m; ROBOTIS
    /// e-Manual specifications, the `turtlebot3_burger` preset).
    pub struct DiffDriveParams {
        /// Wheel radius `r` (m).
        pub wheel_radius: f64 = 0.033,
        /// Half-track `l` (m), wheel to centre.
        pub half_track: Option<f64> = None,
        /// Track `d = 2 l` (m); neither given: [`DiffDriveParams::DEFAULT_TRACK`].
        pub track: Option<f64> = None,
    }
}

impl DiffDriveParams {
    /// The track when neither `half_track` nor `track` is given: the TurtleBot3 Burger's
    /// 0.160 m.
    pub const DEFAULT_TRACK: f64 = 0.160;
}

impl crate::models::params::FromParams for DiffDrive {
    type Params = DiffDriveParams;
    fn from_params(p: &DiffDriveParams) -> Result<Self> {
        match (p.half_track, p.track) {
            (Some(_), Some(_)) => Err(crate::error::Error::invalid(
                "track",
                "give either half_track (l, wheel to centre) or track (d = 2 l), not both",
            )),
            (Some(l), None) => Self::with_half_track(p.wheel_radius, l),
            (None, d) => {
                Self::with_track(p.wheel_radius, d.unwrap_or(DiffDriveParams::DEFAULT_TRACK))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    #[test]
    fn conventions_agree_and_wheels_round_trip() {
        let a = DiffDrive::with_half_track(0.1, 0.25).unwrap();
        let b = DiffDrive::with_track(0.1, 0.5).unwrap();
        assert_eq!(a, b);
        // 000: w = r (w1 - w2) / (2 l); 001: w = r (w_R - w_L) / d.
        let (v, w) = a.body_twist(3.0, 1.0);
        assert!((v - 0.1 * 4.0 / 2.0).abs() < 1e-15);
        assert!((w - 0.1 * 2.0 / 0.5).abs() < 1e-15);
        let (wr, wl) = a.wheel_speeds(v, w);
        assert!((wr - 3.0).abs() < 1e-12 && (wl - 1.0).abs() < 1e-12);
        assert!(DiffDrive::with_track(0.1, -1.0).is_err());
        assert!(DiffDrive::with_half_track(0.0, 1.0).is_err());
    }

    #[test]
    fn pure_rotation_and_arc() {
        let m = DiffDrive::with_track(0.05, 0.4).unwrap();
        // Opposite wheel speeds: pure rotation in place at w = 2 r w_r / d.
        let x = simulate(
            &m,
            Integrator::Rk4,
            &[0.3, 0.2, 0.0],
            &[2.0, -2.0],
            0.01,
            100,
        );
        assert!((x[0] - 0.3).abs() < 1e-15 && (x[1] - 0.2).abs() < 1e-15);
        assert!((x[2] - 2.0 * 0.05 * 2.0 / 0.4).abs() < 1e-12);
        // The left wheel still: an arc about it of radius d/2 for the centre.
        let x = simulate(
            &m,
            Integrator::Rk4,
            &[0.0, 0.0, 0.0],
            &[4.0, 0.0],
            0.001,
            1000,
        );
        let (v, w) = m.body_twist(4.0, 0.0);
        let r = v / w;
        assert!((r - 0.2).abs() < 1e-12);
        assert!((x[0] - r * x[2].sin()).abs() < 1e-10);
        assert!((x[1] - r * (1.0 - x[2].cos())).abs() < 1e-10);
    }

    #[test]
    fn jacobians() {
        let m = DiffDrive::with_half_track(0.07, 0.2).unwrap();
        let mut r = Lcg(2);
        for _ in 0..20 {
            check_jacobians(
                &m,
                &r.vec(3, -3.0, 3.0),
                &r.vec(2, -5.0, 5.0),
                &r.vec(2, -0.2, 0.2),
                0.1,
                1e-6,
            );
        }
    }
}
