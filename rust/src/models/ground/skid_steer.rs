//! Skid-steer / tracked vehicle with slip (docs/models/ground.md, "Skid steer"), ICR-based
//! kinematics (J. L. Martinez, A. Mandow, J. Morales, S. Pedraza, A. Garcia-Cerezo,
//! "Approximating kinematics for tracked mobile robots", IJRR 24(10), 2005; A. Mandow et
//! al., "Experimental kinematics for wheeled skid-steer mobile robots", IROS 2007).
//!
//! - state `[x, y, th]`, inputs `[w_r, w_l]` (sprocket/wheel speeds, rad/s, right first
//!   as [`crate::models::DiffDrive`]);
//! - track speeds `v_r = r w_r (1 - s_r)`, `v_l = r w_l (1 - s_l)` with longitudinal slip
//!   ratios `s_r, s_l` in `[0, 1)`;
//! - the instantaneous centres of rotation of the left and right tracks lie at lateral
//!   positions `y_l = chi d / 2`, `y_r = -chi d / 2` (body frame, `y` to the left; `d` the
//!   track width, `chi >= 1` the ICR expansion factor), and the vehicle's ICR at
//!   longitudinal position `x_icr`. A rigid body with twist `(v_x, v_y, w)` has
//!   longitudinal velocity `v_x - w y` at lateral position `y`, so `v_x - w y_l = v_l`,
//!   `v_x - w y_r = v_r`, and its zero-velocity point at `x = x_icr` gives `v_y = -x_icr w`:
//!   `w = (v_r - v_l) / (y_l - y_r)`, `v_x = (v_r y_l - v_l y_r) / (y_l - y_r)`;
//! - `xdot = v_x cos th - v_y sin th`, `ydot = v_x sin th + v_y cos th`, `thdot = w`.
//!
//! With `chi = 1`, no slip and `x_icr = 0` this is the differential drive.
//! Disturbance `e = [e_r, e_l]`: noise on the wheel speeds, added before the step.

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// Skid-steer / tracked vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkidSteer {
    /// Wheel or sprocket radius `r` (m).
    pub wheel_radius: f64,
    /// Track width `d` (m), centre to centre.
    pub track: f64,
    /// ICR expansion factor `chi >= 1`.
    pub icr_expansion: f64,
    /// Longitudinal position of the vehicle's ICR `x_icr` (m).
    pub icr_x: f64,
    /// Longitudinal slip ratio `s_r` of the right track.
    pub slip_right: f64,
    /// Longitudinal slip ratio `s_l` of the left track.
    pub slip_left: f64,
}

impl SkidSteer {
    /// A checked model.
    pub fn new(
        wheel_radius: f64,
        track: f64,
        icr_expansion: f64,
        icr_x: f64,
        slip_right: f64,
        slip_left: f64,
    ) -> Result<Self> {
        check_positive("wheel_radius", wheel_radius)?;
        check_positive("track", track)?;
        if !(icr_expansion.is_finite() && icr_expansion >= 1.0) {
            return Err(Error::invalid(
                "icr_expansion",
                format!("expected a finite value >= 1, got {icr_expansion}"),
            ));
        }
        if !icr_x.is_finite() {
            return Err(Error::invalid(
                "icr_x",
                format!("expected a finite value, got {icr_x}"),
            ));
        }
        for (n, s) in [("slip_right", slip_right), ("slip_left", slip_left)] {
            if !(s.is_finite() && (0.0..1.0).contains(&s)) {
                return Err(Error::invalid(
                    n,
                    format!("expected a value in [0, 1), got {s}"),
                ));
            }
        }
        Ok(Self {
            wheel_radius,
            track,
            icr_expansion,
            icr_x,
            slip_right,
            slip_left,
        })
    }

    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let c = T::c;
        let vr = u[0] * c(self.wheel_radius * (1.0 - self.slip_right));
        let vl = u[1] * c(self.wheel_radius * (1.0 - self.slip_left));
        let yl = 0.5 * self.icr_expansion * self.track;
        let inv = 1.0 / (2.0 * yl);
        let w = (vr - vl) * c(inv);
        let vx = (vr + vl) * c(0.5);
        let vy = w * c(-self.icr_x);
        let (s, co) = x[2].sincos();
        xdot[0] = vx * co - vy * s;
        xdot[1] = vx * s + vy * co;
        xdot[2] = w;
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
}

impl Model for SkidSteer {
    fn name(&self) -> &'static str {
        "skid_steer"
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
    /// Parameters of [`SkidSteer`]. Defaults: wheel radius 0.1 m, track 0.5 m, the ideal
    /// differential drive (ICR expansion 1, ICR on the axle, no slip).
    pub struct SkidSteerParams {
        /// Wheel (sprocket) radius (m).
        pub wheel_radius: f64 = 0.1,
        /// Track width (m).
        pub track: f64 = 0.5,
        /// ICR expansion factor `chi >= 1`.
        pub icr_expansion: f64 = 1.0,
        /// Longitudinal ICR position (m).
        pub icr_x: f64 = 0.0,
        /// Longitudinal slip ratio of the right track, in `[0, 1)`.
        pub slip_right: f64 = 0.0,
        /// Longitudinal slip ratio of the left track, in `[0, 1)`.
        pub slip_left: f64 = 0.0,
    }
}

impl crate::models::params::FromParams for SkidSteer {
    type Params = SkidSteerParams;
    fn from_params(p: &SkidSteerParams) -> Result<Self> {
        Self::new(
            p.wheel_radius,
            p.track,
            p.icr_expansion,
            p.icr_x,
            p.slip_right,
            p.slip_left,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::DiffDrive;
    use crate::testing::{check_jacobians, Lcg};

    #[test]
    fn icr_kinematics() {
        // No slip, chi = 1, x_icr = 0: the differential drive.
        let s = SkidSteer::new(0.1, 0.5, 1.0, 0.0, 0.0, 0.0).unwrap();
        let d = DiffDrive::with_track(0.1, 0.5).unwrap();
        let (x, u) = ([0.3, -0.2, 0.7], [4.0, 2.5]);
        let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
        s.rhs(&x, &u, &[0.0, 0.0], &mut a);
        d.rhs(&x, &u, &[0.0, 0.0], &mut b);
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-15);
        }
        // Slip and expansion: the body's velocity at the ICR points y_l, y_r equals the
        // track speeds, and the point (x_icr, v_x / w) is at rest.
        let s = SkidSteer::new(0.1, 0.5, 1.4, 0.08, 0.1, 0.05).unwrap();
        let mut f = [0.0; 3];
        s.rhs(&[0.0, 0.0, 0.0], &u, &[0.0, 0.0], &mut f);
        let (vx, vy, w) = (f[0], f[1], f[2]);
        let (yl, yr) = (0.7 * 0.5, -0.7 * 0.5);
        assert!((vx - w * yl - 0.1 * 2.5 * 0.95).abs() < 1e-15);
        assert!((vx - w * yr - 0.1 * 4.0 * 0.9).abs() < 1e-15);
        let (px, py) = (0.08, vx / w);
        assert!((vx - w * py).abs() < 1e-15 && (vy + w * px).abs() < 1e-15);
        assert!(SkidSteer::new(0.1, 0.5, 0.9, 0.0, 0.0, 0.0).is_err());
        assert!(SkidSteer::new(0.1, 0.5, 1.0, 0.0, 1.0, 0.0).is_err());
        assert!(SkidSteer::new(0.1, -0.5, 1.0, 0.0, 0.0, 0.0).is_err());
    }

    #[test]
    fn jacobians() {
        let s = SkidSteer::new(0.1, 0.5, 1.3, 0.05, 0.1, 0.05).unwrap();
        let mut r = Lcg(9);
        for _ in 0..20 {
            check_jacobians(
                &s,
                &r.vec(3, -3.0, 3.0),
                &r.vec(2, -5.0, 5.0),
                &r.vec(2, -0.5, 0.5),
                0.1,
                1e-6,
            );
        }
    }
}
