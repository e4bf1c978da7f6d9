//! Omnidirectional robots with Swedish wheels (docs/models/planar.md, "Omnidirectional
//! robots"; Siegwart et al. 2011, §3.2; Lynch & Park 2017, §13.2): wheel speeds to body
//! twist and back.
//!
//! Both models: state `[x, y, th]`, body twist `(v_x, v_y, w)` in the body frame, and
//! `xdot = v_x cos th - v_y sin th`, `ydot = v_x sin th + v_y cos th`, `thdot = w`.
//! Disturbance: noise on each wheel speed, applied before the step.

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;
use nalgebra::{Matrix3, Vector3};

#[inline(always)]
fn body_to_world<T: Arith>(x: &[T], vx: T, vy: T, w: T, xdot: &mut [T]) {
    let (s, c) = x[2].sincos();
    xdot[0] = vx * c - vy * s;
    xdot[1] = vx * s + vy * c;
    xdot[2] = w;
}

/// Three omni wheels at angles `alpha_i` around the centre, at distance `R` (the base
/// radius), each driving perpendicular to its radius. Wheel `i` then turns at
/// `r w_i = -sin(alpha_i) v_x + cos(alpha_i) v_y + R w` (the `H(0)` matrix of Lynch and
/// Park, *Modern Robotics*, sec. 13.2, with `beta_i = alpha_i + pi/2`, `gamma_i = 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Omni3 {
    /// Wheel radius `r` (m).
    pub wheel_radius: f64,
    /// Distance `R` from the centre to each wheel (m).
    pub base_radius: f64,
    /// Wheel angles `alpha_i` from the body x axis (rad).
    pub wheel_angles: [f64; 3],
    /// Body twist from `r w`: the inverse of `H` (without the `1/r`).
    h_inv: Matrix3<f64>,
}

impl Omni3 {
    /// A 3-wheel omni robot; the default angles are `[pi/3, pi, -pi/3]`.
    pub fn new(wheel_radius: f64, base_radius: f64, wheel_angles: [f64; 3]) -> Result<Self> {
        check_positive("wheel_radius", wheel_radius)?;
        check_positive("base_radius", base_radius)?;
        let h = Self::h_matrix(base_radius, &wheel_angles);
        let h_inv = h.try_inverse().ok_or_else(|| {
            Error::invalid(
                "wheel_angles",
                format!("the wheel layout {wheel_angles:?} cannot produce every body twist (singular wheel matrix)"),
            )
        })?;
        if h_inv.iter().any(|v| !v.is_finite()) || (h.determinant().abs() < 1e-9 * base_radius) {
            return Err(Error::invalid(
                "wheel_angles",
                format!("the wheel layout {wheel_angles:?} is singular"),
            ));
        }
        Ok(Self {
            wheel_radius,
            base_radius,
            wheel_angles,
            h_inv,
        })
    }

    /// Default wheel angles `[pi/3, pi, -pi/3]` (one wheel at the back, two in front).
    pub const DEFAULT_ANGLES: [f64; 3] = [
        std::f64::consts::FRAC_PI_3,
        std::f64::consts::PI,
        -std::f64::consts::FRAC_PI_3,
    ];

    fn h_matrix(base_radius: f64, a: &[f64; 3]) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| match j {
            0 => -a[i].sin(),
            1 => a[i].cos(),
            _ => base_radius,
        })
    }

    /// Wheel speeds (rad/s) that produce the body twist `(v_x, v_y, w)`.
    pub fn wheel_speeds(&self, twist: [f64; 3]) -> [f64; 3] {
        let h = Self::h_matrix(self.base_radius, &self.wheel_angles);
        let w = h * Vector3::from(twist) / self.wheel_radius;
        [w[0], w[1], w[2]]
    }

    /// Body twist `(v_x, v_y, w)` from wheel speeds.
    #[inline(always)]
    pub fn body_twist<T: Arith>(&self, u: &[T]) -> [T; 3] {
        let r = T::c(self.wheel_radius);
        let mut out = [T::c(0.0); 3];
        for (i, o) in out.iter_mut().enumerate() {
            *o = (T::c(self.h_inv[(i, 0)]) * u[0]
                + T::c(self.h_inv[(i, 1)]) * u[1]
                + T::c(self.h_inv[(i, 2)]) * u[2])
                * r;
        }
        out
    }
}

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl Omni3 {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let [vx, vy, w] = self.body_twist(u);
        body_to_world(x, vx, vy, w, xdot);
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        for i in 0..3 {
            u[i] += e[i];
        }
    }
}

impl Model for Omni3 {
    fn name(&self) -> &'static str {
        "omni3"
    }
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        3
    }
    fn ne(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "th"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["w_1", "w_2", "w_3"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_1", "e_2", "e_3"])
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

/// Four mecanum wheels with 45-degree rollers in the X arrangement, wheel order
/// `[front-left, front-right, rear-left, rear-right]`, wheel centres at `(±a, ±b)`
/// (half wheelbase `a`, half track `b`). Inverse kinematics (Taheri, Qiao and Ghaeminezhad,
/// "Kinematic model of a four mecanum wheeled mobile robot", IJCA 113(3), 2015):
/// `w_fl = (v_x - v_y - (a+b) w)/r`, `w_fr = (v_x + v_y + (a+b) w)/r`,
/// `w_rl = (v_x + v_y - (a+b) w)/r`, `w_rr = (v_x - v_y + (a+b) w)/r`;
/// the forward map is its least-squares inverse:
/// `v_x = r/4 (w_fl + w_fr + w_rl + w_rr)`, `v_y = r/4 (-w_fl + w_fr + w_rl - w_rr)`,
/// `w = r / (4 (a+b)) (-w_fl + w_fr - w_rl + w_rr)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mecanum {
    /// Wheel radius `r` (m).
    pub wheel_radius: f64,
    /// Half the distance between front and rear axles `a` (m).
    pub half_wheelbase: f64,
    /// Half the distance between left and right wheels `b` (m).
    pub half_track: f64,
}

impl Mecanum {
    /// A mecanum robot.
    pub fn new(wheel_radius: f64, half_wheelbase: f64, half_track: f64) -> Result<Self> {
        check_positive("wheel_radius", wheel_radius)?;
        check_positive("half_wheelbase", half_wheelbase)?;
        check_positive("half_track", half_track)?;
        Ok(Self {
            wheel_radius,
            half_wheelbase,
            half_track,
        })
    }

    /// Wheel speeds `[fl, fr, rl, rr]` (rad/s) for the body twist `(v_x, v_y, w)`.
    pub fn wheel_speeds(&self, twist: [f64; 3]) -> [f64; 4] {
        let [vx, vy, w] = twist;
        let k = self.half_wheelbase + self.half_track;
        let r = self.wheel_radius;
        [
            (vx - vy - k * w) / r,
            (vx + vy + k * w) / r,
            (vx + vy - k * w) / r,
            (vx - vy + k * w) / r,
        ]
    }

    /// Body twist `(v_x, v_y, w)` from wheel speeds `[fl, fr, rl, rr]`.
    #[inline(always)]
    pub fn body_twist<T: Arith>(&self, u: &[T]) -> [T; 3] {
        let q = T::c(0.25 * self.wheel_radius);
        let k = T::c(self.half_wheelbase + self.half_track);
        [
            (u[0] + u[1] + u[2] + u[3]) * q,
            (-u[0] + u[1] + u[2] - u[3]) * q,
            (-u[0] + u[1] - u[2] + u[3]) * q / k,
        ]
    }
}

/// The equations, written once over [`Arith`] (used for `f64`, duals and 8 lanes).
impl Mecanum {
    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let [vx, vy, w] = self.body_twist(u);
        body_to_world(x, vx, vy, w, xdot);
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        for i in 0..4 {
            u[i] += e[i];
        }
    }
}

impl Model for Mecanum {
    fn name(&self) -> &'static str {
        "mecanum"
    }
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        4
    }
    fn ne(&self) -> usize {
        4
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "th"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["w_fl", "w_fr", "w_rl", "w_rr"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_fl", "e_fr", "e_rl", "e_rr"])
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

crate::models::params::param_set! {
    /// Parameters of [`Omni3`]. Defaults: a small robot, wheel radius 0.05 m on a circle
    /// of 0.2 m, wheels at [`Omni3::DEFAULT_ANGLES`].
    pub struct Omni3Params {
        /// Wheel radius `r` (m).
        pub wheel_radius: f64 = 0.05,
        /// Distance `R` from the centre to each wheel (m).
        pub base_radius: f64 = 0.2,
        /// Wheel angles `alpha_i` from the body x axis (rad).
        pub wheel_angles: Vec<f64> = Omni3::DEFAULT_ANGLES.to_vec(),
    }
}

impl crate::models::params::FromParams for Omni3 {
    type Params = Omni3Params;
    fn from_params(p: &Omni3Params) -> Result<Self> {
        let a: [f64; 3] = p.wheel_angles.as_slice().try_into().map_err(|_| {
            Error::invalid(
                "wheel_angles",
                format!("expected 3 angles, got {}", p.wheel_angles.len()),
            )
        })?;
        crate::error::check_finite("wheel_angles", &a)?;
        Self::new(p.wheel_radius, p.base_radius, a)
    }
}

crate::models::params::param_set! {
    /// Parameters of [`Mecanum`]. Defaults: a small robot, wheel radius 0.05 m, half
    /// wheelbase and half track 0.2 m (the `kuka_youbot` preset is a real one).
    pub struct MecanumParams {
        /// Wheel radius `r` (m).
        pub wheel_radius: f64 = 0.05,
        /// Half the distance between front and rear axles `a` (m).
        pub half_wheelbase: f64 = 0.2,
        /// Half the distance between left and right wheels `b` (m).
        pub half_track: f64 = 0.2,
    }
}

impl crate::models::params::FromParams for Mecanum {
    type Params = MecanumParams;
    fn from_params(p: &MecanumParams) -> Result<Self> {
        Self::new(p.wheel_radius, p.half_wheelbase, p.half_track)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    #[test]
    fn omni3_round_trip_and_translation() {
        let m = Omni3::new(0.05, 0.2, Omni3::DEFAULT_ANGLES).unwrap();
        let twist = [0.3, -0.4, 0.7];
        let w = m.wheel_speeds(twist);
        let back = m.body_twist(&w);
        for i in 0..3 {
            assert!((back[i] - twist[i]).abs() < 1e-12);
        }
        // Pure sideways translation at th = 0: no rotation, y moves.
        let w = m.wheel_speeds([0.0, 0.5, 0.0]);
        let x = simulate(&m, Integrator::Rk4, &[0.0, 0.0, 0.0], &w, 0.01, 200);
        assert!(x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12 && x[2].abs() < 1e-12);
        assert!(Omni3::new(0.05, 0.2, [0.0, 0.0, 0.0]).is_err());
    }

    #[test]
    fn mecanum_round_trip_and_directions() {
        let m = Mecanum::new(0.05, 0.2, 0.15).unwrap();
        let twist = [0.3, -0.4, 0.7];
        let w = m.wheel_speeds(twist);
        let back = m.body_twist(&w);
        for i in 0..3 {
            assert!((back[i] - twist[i]).abs() < 1e-12);
        }
        // Sideways (left): front-left and rear-right spin backwards.
        let w = m.wheel_speeds([0.0, 1.0, 0.0]);
        assert!(w[0] < 0.0 && w[1] > 0.0 && w[2] > 0.0 && w[3] < 0.0);
        // Turning left in place: left wheels backwards, right forwards.
        let w = m.wheel_speeds([0.0, 0.0, 1.0]);
        assert!(w[0] < 0.0 && w[1] > 0.0 && w[2] < 0.0 && w[3] > 0.0);
        // Rotated body: a body-x twist moves along the heading.
        let w = m.wheel_speeds([1.0, 0.0, 0.0]);
        let x = simulate(&m, Integrator::Euler, &[0.0, 0.0, 0.5], &w, 0.1, 10);
        assert!((x[0] - 0.5f64.cos()).abs() < 1e-12 && (x[1] - 0.5f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn jacobians() {
        let mut r = Lcg(5);
        let o = Omni3::new(0.05, 0.2, Omni3::DEFAULT_ANGLES).unwrap();
        let m = Mecanum::new(0.05, 0.2, 0.15).unwrap();
        for _ in 0..10 {
            check_jacobians(
                &o,
                &r.vec(3, -3.0, 3.0),
                &r.vec(3, -5.0, 5.0),
                &r.vec(3, -0.2, 0.2),
                0.1,
                1e-6,
            );
            check_jacobians(
                &m,
                &r.vec(3, -3.0, 3.0),
                &r.vec(4, -5.0, 5.0),
                &r.vec(4, -0.2, 0.2),
                0.1,
                1e-6,
            );
        }
    }
}
