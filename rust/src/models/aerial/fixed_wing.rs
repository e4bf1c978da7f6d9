//! Fixed-wing aircraft (docs/models/aerial.md#fixed-wing; forces and moments of Beard and
//! McLain, *Small Unmanned Aircraft: Theory and Practice*, Princeton 2012, ch. 4, with the
//! linear lift and drag coefficients of their eq. 4.12-4.13 style model).
//!
//! - state `[p (3, NED), v_B = (u, v, w) (3, body FRD), q (4, [x, y, z, w]), omega_B = (p,
//!   q, r) (3)]`: the body form with a unit quaternion (renormalized after every
//!   step);
//! - inputs `[delta_e, delta_a, delta_r, delta_t]`: elevator, aileron, rudder (rad) and
//!   throttle (0..1);
//! - disturbance `e = wind (3, NED, m/s)`: the air-relative velocity is
//!   `v_r = v_B - R^T wind = (u_r, v_r, w_r)`, airspeed `V_a = |v_r|`, angle of attack
//!   `alpha = atan2(w_r, u_r)`, sideslip `beta = atan2(v_r, sqrt(u_r^2 + w_r^2))`
//!   (`= asin(v_r / V_a)`), dynamic pressure `qbar = rho V_a^2 / 2`;
//! - lift `C_L = C_L0 + C_La alpha + C_Lq c q / (2 V_a) + C_Lde delta_e`, drag likewise
//!   with `C_D*`, rotated from the stability to the body axes:
//!   `f_x = qbar S (-C_D cos alpha + C_L sin alpha)`, `f_z = qbar S (-C_D sin alpha - C_L
//!   cos alpha)`; side force `f_y = qbar S (C_Y0 + C_Yb beta + C_Yp b p/(2V_a) + C_Yr b
//!   r/(2V_a) + C_Yda delta_a + C_Ydr delta_r)`; moments `l = qbar S b (C_l...)`, `m = qbar
//!   S c (C_m0 + C_ma alpha + C_mq c q/(2V_a) + C_mde delta_e)`, `n = qbar S b (C_n...)`;
//! - propeller (Beard and McLain eq. 4.18): thrust `rho S_prop C_prop ((k_motor
//!   delta_t)^2 - V_a^2) / 2` along body x and torque `-k_Tp (k_Omega delta_t)^2` about x;
//! - gravity `m g` along NED down; inertia `J = [[J_x, 0, -J_xz], [0, J_y, 0], [-J_xz, 0,
//!   J_z]]`.
//!
//! `check_state` rejects a unit-quaternion violation and a zero body velocity (the
//! aerodynamic model divides by `V_a`).

use super::*;
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// The names of the aerodynamic parameters, in the order of [`FixedWing::coef`].
pub const AERO_NAMES: [&str; 41] = [
    "rho",
    "S",
    "b",
    "c",
    "S_prop",
    "C_prop",
    "k_motor",
    "k_T_p",
    "k_Omega",
    "C_L_0",
    "C_L_alpha",
    "C_L_q",
    "C_L_delta_e",
    "C_D_0",
    "C_D_alpha",
    "C_D_q",
    "C_D_delta_e",
    "C_m_0",
    "C_m_alpha",
    "C_m_q",
    "C_m_delta_e",
    "C_Y_0",
    "C_Y_beta",
    "C_Y_p",
    "C_Y_r",
    "C_Y_delta_a",
    "C_Y_delta_r",
    "C_ell_0",
    "C_ell_beta",
    "C_ell_p",
    "C_ell_r",
    "C_ell_delta_a",
    "C_ell_delta_r",
    "C_n_0",
    "C_n_beta",
    "C_n_p",
    "C_n_r",
    "C_n_delta_a",
    "C_n_delta_r",
    "gravity",
    "J_xz",
];

/// A fixed-wing aircraft.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedWing {
    /// The airframe: mass, inertia and gravity, body form with a quaternion attitude.
    pub body: RigidBody,
    /// Aerodynamic parameters in the order of [`AERO_NAMES`].
    pub coef: [f64; 41],
}

impl FixedWing {
    /// `coef` in the order of [`AERO_NAMES`] (`J_xz` there builds the inertia with
    /// `j_x, j_y, j_z`).
    pub fn new(mass: f64, j_x: f64, j_y: f64, j_z: f64, coef: [f64; 41]) -> Result<Self> {
        crate::error::check_finite("fixed_wing parameters", &coef)?;
        for (i, n) in AERO_NAMES.iter().enumerate().take(7) {
            if i != 5 || coef[i] != 0.0 {
                crate::error::check_positive(n, coef[i])?;
            }
        }
        let jxz = coef[40];
        let inertia = [j_x, 0.0, -jxz, 0.0, j_y, 0.0, -jxz, 0.0, j_z];
        let body = RigidBody::new(mass, &inertia, Form::Body, Attitude::Quaternion, coef[39])?;
        Ok(Self { body, coef })
    }

    /// The parameter called `name` (see [`AERO_NAMES`]).
    pub fn get(&self, name: &str) -> f64 {
        self.coef[AERO_NAMES.iter().position(|n| *n == name).unwrap()]
    }

    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let k = &self.coef;
        let c = |i: usize| T::c(k[i]);
        let r = quat_to_rot([x[6], x[7], x[8], x[9]]);
        let wb = mul_t(&r, [e[0], e[1], e[2]]);
        let (ur, vr, wr) = (x[3] - wb[0], x[4] - wb[1], x[5] - wb[2]);
        let (p, q, rr) = (x[10], x[11], x[12]);
        let uw = (ur * ur + wr * wr).sqrt();
        let va2 = ur * ur + vr * vr + wr * wr;
        let va = va2.sqrt();
        let alpha = wr.atan2(ur);
        let beta = vr.atan2(uw);
        let (sa, ca) = alpha.sincos();
        let (de, da, dr, dt) = (u[0], u[1], u[2], u[3]);
        let half = T::c(0.5);
        let qbar_s = half * c(0) * va2 * c(1);
        let (bspan, chord) = (c(2), c(3));
        let cq = chord * q / (T::c(2.0) * va);
        let bp = bspan * p / (T::c(2.0) * va);
        let br = bspan * rr / (T::c(2.0) * va);
        let cl = c(9) + c(10) * alpha + c(11) * cq + c(12) * de;
        let cd = c(13) + c(14) * alpha + c(15) * cq + c(16) * de;
        let cm = c(17) + c(18) * alpha + c(19) * cq + c(20) * de;
        let cy = c(21) + c(22) * beta + c(23) * bp + c(24) * br + c(25) * da + c(26) * dr;
        let cell = c(27) + c(28) * beta + c(29) * bp + c(30) * br + c(31) * da + c(32) * dr;
        let cn = c(33) + c(34) * beta + c(35) * bp + c(36) * br + c(37) * da + c(38) * dr;
        let km = c(6) * dt;
        let thrust = half * c(0) * c(4) * c(5) * (km * km - va2);
        let kom = c(8) * dt;
        let fx = qbar_s * (-cd * ca + cl * sa) + thrust;
        let fy = qbar_s * cy;
        let fz = qbar_s * (-cd * sa - cl * ca);
        let l = qbar_s * bspan * cell - c(7) * kom * kom;
        let m = qbar_s * chord * cm;
        let n = qbar_s * bspan * cn;
        self.body.dynamics(x, [fx, fy, fz], [l, m, n], xdot);
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], _u: &mut [T], _e: &[T]) {}
    #[inline(always)]
    pub(crate) fn eq_project<T: Arith>(&self, x: &mut [T]) {
        normalize_quat(x, 6);
    }
}

impl Model for FixedWing {
    fn name(&self) -> &'static str {
        "fixed_wing"
    }
    fn nx(&self) -> usize {
        13
    }
    fn nu(&self) -> usize {
        4
    }
    fn ne(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        RigidBody::state_names_for(Form::Body, Attitude::Quaternion)
    }
    fn input_names(&self) -> Vec<String> {
        names(&["delta_e", "delta_a", "delta_r", "delta_t"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["wind_n", "wind_e", "wind_d"])
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        check_quat(x, 6)?;
        if x[3] * x[3] + x[4] * x[4] + x[5] * x[5] == 0.0 {
            return Err(Error::invalid(
                "x",
                "the body velocity (u, v, w) = x[3..6] must be nonzero: the aerodynamic \
                 model divides by the airspeed",
            ));
        }
        Ok(())
    }
    crate::simd_equations!(eq_rhs, eq_perturb, eq_project);
}

/// Parameters of [`FixedWing`]: mass, `J_x, J_y, J_z` and the coefficients named by
/// [`AERO_NAMES`]. Defaults: the Aerosonde UAV (Beard and McLain 2012, appendix E, and the
/// book's supplement `aerosonde_parameters`), read from the shipped `aerosonde` preset.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedWingParams {
    /// Mass (kg).
    pub mass: f64,
    /// Roll inertia `J_x` (kg m^2).
    pub j_x: f64,
    /// Pitch inertia `J_y` (kg m^2).
    pub j_y: f64,
    /// Yaw inertia `J_z` (kg m^2).
    pub j_z: f64,
    /// The coefficients in the order of [`AERO_NAMES`].
    pub coef: [f64; 41],
}

impl Default for FixedWingParams {
    fn default() -> Self {
        let n = |k: &str| crate::models::presets::number("aerosonde", k);
        Self {
            mass: n("mass"),
            j_x: n("J_x"),
            j_y: n("J_y"),
            j_z: n("J_z"),
            coef: AERO_NAMES.map(n),
        }
    }
}

impl crate::models::params::ParamSet for FixedWingParams {
    fn fields(&mut self) -> Vec<(&'static str, crate::models::params::Field<'_>)> {
        use crate::models::params::Field;
        let mut v = vec![
            ("mass", Field::Num(&mut self.mass)),
            ("J_x", Field::Num(&mut self.j_x)),
            ("J_y", Field::Num(&mut self.j_y)),
            ("J_z", Field::Num(&mut self.j_z)),
        ];
        // In the documentation's order: J_xz with the inertias, gravity last.
        let mut c: Vec<(&'static str, Field<'_>)> = AERO_NAMES
            .iter()
            .zip(self.coef.iter_mut())
            .map(|(n, c)| (*n, Field::Num(c)))
            .collect();
        let j_xz = c.pop().expect("J_xz is the last coefficient");
        let gravity = c.pop().expect("gravity comes before J_xz");
        v.push(j_xz);
        v.extend(c);
        v.push(gravity);
        v
    }
}

impl crate::models::params::FromParams for FixedWing {
    type Params = FixedWingParams;
    fn from_params(p: &FixedWingParams) -> Result<Self> {
        Self::new(p.mass, p.j_x, p.j_y, p.j_z, p.coef)
    }
}

impl FixedWing {
    /// The Aerosonde UAV (the defaults, [`FixedWingParams::default`]).
    pub fn aerosonde() -> Self {
        use crate::models::params::FromParams;
        Self::from_params(&FixedWingParams::default()).expect("the aerosonde preset is valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, Lcg};

    fn aerosonde() -> FixedWing {
        FixedWing::aerosonde()
    }

    #[test]
    fn forces_at_a_known_point() {
        // Level, alpha = 0, Va = 25, no inputs: only C_L0 lift, C_D0 drag, C_m0 moment,
        // the propeller's -V_a^2 term and gravity.
        let fw = aerosonde();
        let x = [
            0.0, 0.0, 0.0, 25.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        ];
        let mut xd = [0.0; 13];
        fw.rhs(&x, &[0.0; 4], &[0.0; 3], &mut xd);
        let qbar_s = 0.5 * 1.2682 * 625.0 * 0.55;
        let thrust = 0.5 * 1.2682 * 0.2027 * 1.0 * (-625.0);
        assert!((xd[3] - (-0.03 * qbar_s + thrust) / 13.5).abs() < 1e-12);
        assert!((xd[5] - (-0.28 * qbar_s / 13.5 + 9.81)).abs() < 1e-12);
        assert!((xd[0] - 25.0).abs() < 1e-12);
        // m = qbar S c C_m0 about y; with J_xz, omega_dot = J^-1 M.
        let m = qbar_s * 0.18994 * -0.02338;
        assert!((xd[11] - m / 1.135).abs() < 1e-12);
    }

    #[test]
    fn jacobians() {
        let fw = aerosonde();
        let mut r = Lcg(11);
        for _ in 0..5 {
            let mut x = r.vec(13, -0.5, 0.5);
            x[3] += 25.0;
            let n = x[6..10].iter().map(|v| v * v).sum::<f64>().sqrt();
            for k in 6..10 {
                x[k] /= n;
            }
            let u = [
                r.uniform(-0.2, 0.2),
                r.uniform(-0.2, 0.2),
                r.uniform(-0.2, 0.2),
                r.uniform(0.2, 0.8),
            ];
            check_jacobians(&fw, &x, &u, &r.vec(3, -2.0, 2.0), 0.01, 1e-5);
        }
        let _ = Integrator::Rk4;
    }

    #[test]
    fn bad_input() {
        let fw = aerosonde();
        let mut x = [0.0; 13];
        x[9] = 1.0;
        assert!(fw.check_state(&x).is_err());
        assert!(FixedWing::new(0.0, 0.8, 1.1, 1.7, FixedWingParams::default().coef).is_err());
        // J_xz so large that J is not positive definite.
        let mut c = FixedWingParams::default().coef;
        c[40] = 2.0;
        assert!(FixedWing::new(13.5, 0.8244, 1.135, 1.759, c).is_err());
    }
}
