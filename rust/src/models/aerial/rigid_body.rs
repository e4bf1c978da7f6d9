//! The 6-DOF rigid body with body force and moment inputs, in three standard forms
//! (docs/models/aerial.md#rigid-body; Beard & McLain 2012, ch. 3), with ZYX Euler-angle or
//! unit-quaternion attitude.
//!
//! State `[p (3), v (3), attitude (4 quaternion [x, y, z, w] or 3 Euler [phi, theta,
//! psi]), omega (3)]`, `p` in NED (m). Where `v` and `omega` are expressed depends on the
//! form:
//! - `inertial`: `v = v_I` (NED), `omega = omega_I` (NED):
//!   `p' = v_I`, `m v_I' = F_I + m g d`, `d/dt (J_I omega_I) = M_I`, i.e.
//!   `J_I omega_I' = M_I - omega_I x J_I omega_I` with `J_I = R J R^T` (the exact form of the
//!   often quoted `J_I omega_I' = M_I`; `J_I` varies with the attitude);
//! - `mixed`: `v = v_I` (NED), `omega = omega_B` (FRD): `p' = v_I`, `m v_I' = R F_B + m g d`,
//!   `J omega_B' + omega_B x J omega_B = M_B`;
//! - `body`: `v = v_B` (FRD), `omega = omega_B` (FRD): `p' = R v_B`,
//!   `m v_B' + omega_B x m v_B = F_B + R^T m g d`, Euler's equation as in `mixed`.
//!
//! Attitude: `q' = 1/2 q (x) (omega_B, 0)`, then renormalized after every discrete step
//! ([`Model::project`]); Euler angles: `Theta' = R_E(Theta) omega_B` (singular at
//! `cos theta = 0`; `check_state` rejects `|cos theta| < 1e-6`).
//!
//! Inputs `u = [F_B (3), M_B (3)]`: force (N) and moment (N m) in the body frame, the
//! total external wrench except gravity. Gravity `m g` along NED down with `g =
//! gravity` (default 0: a free body). Disturbance `e = [F_e (3), M_e (3)]`, a body-frame
//! wrench added to `u` inside the dynamics.

use super::*;
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// Where velocity and angular velocity are expressed (the three standard forms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// `v` and `omega` in the world (NED).
    Inertial,
    /// `v` in the world (NED), `omega` in the body (FRD).
    Mixed,
    /// `v` and `omega` in the body (FRD).
    Body,
}

impl Form {
    /// From `"inertial"`, `"mixed"` or `"body"`; any other name is an error.
    pub fn from_name(s: &str) -> Result<Self> {
        match s {
            "inertial" => Ok(Form::Inertial),
            "mixed" => Ok(Form::Mixed),
            "body" => Ok(Form::Body),
            _ => Err(Error::invalid(
                "form",
                format!("expected \"inertial\", \"mixed\" or \"body\", got {s:?}"),
            )),
        }
    }
}

/// Attitude parametrization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attitude {
    /// A unit quaternion `[x, y, z, w]` (Hamilton, scalar last), body to world.
    Quaternion,
    /// ZYX Euler angles `[phi, theta, psi]` (roll, pitch, yaw, rad).
    Euler,
}

impl Attitude {
    /// From `"quaternion"` or `"euler"`; any other name is an error.
    pub fn from_name(s: &str) -> Result<Self> {
        match s {
            "quaternion" => Ok(Attitude::Quaternion),
            "euler" => Ok(Attitude::Euler),
            _ => Err(Error::invalid(
                "attitude",
                format!("expected \"quaternion\" or \"euler\", got {s:?}"),
            )),
        }
    }
    /// Number of state entries of the attitude: 4 or 3.
    pub fn dim(self) -> usize {
        match self {
            Attitude::Quaternion => 4,
            Attitude::Euler => 3,
        }
    }
}

/// The 6-DOF rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Mass and inertia.
    pub props: MassProps,
    /// Where `v` and `omega` are expressed.
    pub form: Form,
    /// How the attitude is stored.
    pub attitude: Attitude,
    /// Gravitational acceleration `g` (m/s^2) along NED down; 0 for none.
    pub gravity: f64,
}

impl RigidBody {
    /// From the mass (kg), the row-major inertia tensor (kg m^2), the form, the attitude
    /// parametrization and `g` (m/s^2).
    pub fn new(
        mass: f64,
        inertia: &[f64],
        form: Form,
        attitude: Attitude,
        gravity: f64,
    ) -> Result<Self> {
        crate::error::check_finite_scalar("gravity", gravity)?;
        Ok(Self {
            props: MassProps::new(mass, inertia)?,
            form,
            attitude,
            gravity,
        })
    }

    /// `R` (body to world) of the attitude stored at `x[6..]`.
    #[inline(always)]
    pub(crate) fn rot<T: Arith>(&self, x: &[T]) -> [[T; 3]; 3] {
        match self.attitude {
            Attitude::Quaternion => quat_to_rot([x[6], x[7], x[8], x[9]]),
            Attitude::Euler => euler_to_rot(x[6], x[7], x[8]),
        }
    }

    /// The rigid-body right-hand side for a body-frame wrench `(f, m)` (gravity added).
    #[inline(always)]
    pub(crate) fn dynamics<T: Arith>(&self, x: &[T], f: [T; 3], m: [T; 3], xdot: &mut [T]) {
        let na = self.attitude.dim();
        let r = self.rot(x);
        let v = [x[3], x[4], x[5]];
        let w_s = [x[6 + na], x[7 + na], x[8 + na]];
        let inv_m = T::c(1.0 / self.props.mass);
        let g = T::c(self.gravity);
        // Body angular velocity.
        let w_b = match self.form {
            Form::Inertial => mul_t(&r, w_s),
            _ => w_s,
        };
        // Translation.
        match self.form {
            Form::Inertial | Form::Mixed => {
                let fi = mul(&r, f);
                xdot[0] = v[0];
                xdot[1] = v[1];
                xdot[2] = v[2];
                xdot[3] = fi[0] * inv_m;
                xdot[4] = fi[1] * inv_m;
                xdot[5] = fi[2] * inv_m + g;
            }
            Form::Body => {
                let pd = mul(&r, v);
                xdot[0] = pd[0];
                xdot[1] = pd[1];
                xdot[2] = pd[2];
                let c = cross(w_b, v);
                // R^T (0, 0, g) is the third row of R.
                xdot[3] = f[0] * inv_m + r[2][0] * g - c[0];
                xdot[4] = f[1] * inv_m + r[2][1] * g - c[1];
                xdot[5] = f[2] * inv_m + r[2][2] * g - c[2];
            }
        }
        // Attitude.
        match self.attitude {
            Attitude::Quaternion => {
                let qd = quat_dot_body([x[6], x[7], x[8], x[9]], w_b);
                xdot[6..10].copy_from_slice(&qd);
            }
            Attitude::Euler => {
                let ed = euler_rates(x[6], x[7], w_b);
                xdot[6..9].copy_from_slice(&ed);
            }
        }
        // Rotation: omega_B' = J^-1 (M - w x J w); inertial form omega_I' = R omega_B'
        // (R' omega_B = R (omega_B x omega_B) = 0).
        let wd = self.props.omega_dot(w_b, m);
        let wd = match self.form {
            Form::Inertial => mul(&r, wd),
            _ => wd,
        };
        xdot[6 + na] = wd[0];
        xdot[7 + na] = wd[1];
        xdot[8 + na] = wd[2];
    }

    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let f = [u[0] + e[0], u[1] + e[1], u[2] + e[2]];
        let m = [u[3] + e[3], u[4] + e[4], u[5] + e[5]];
        self.dynamics(x, f, m, xdot);
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], _u: &mut [T], _e: &[T]) {}
    #[inline(always)]
    pub(crate) fn eq_project<T: Arith>(&self, x: &mut [T]) {
        if self.attitude == Attitude::Quaternion {
            normalize_quat(x, 6);
        }
    }

    pub(crate) fn check_attitude(&self, x: &[f64]) -> Result<()> {
        match self.attitude {
            Attitude::Quaternion => check_quat(x, 6),
            Attitude::Euler => check_pitch(x[7]),
        }
    }

    pub(crate) fn state_names_for(form: Form, attitude: Attitude) -> Vec<String> {
        let (v, w): (&[&str], &[&str]) = match form {
            Form::Inertial => (&["vn", "ve", "vd"], &["wn", "we", "wd"]),
            Form::Mixed => (&["vn", "ve", "vd"], &["p", "q", "r"]),
            Form::Body => (&["u", "v", "w"], &["p", "q", "r"]),
        };
        let a: &[&str] = match attitude {
            Attitude::Quaternion => &["qx", "qy", "qz", "qw"],
            Attitude::Euler => &["phi", "theta", "psi"],
        };
        let mut n = names(&["pn", "pe", "pd"]);
        n.extend(names(v));
        n.extend(names(a));
        n.extend(names(w));
        n
    }
}

impl Model for RigidBody {
    fn name(&self) -> &'static str {
        "rigid_body"
    }
    fn nx(&self) -> usize {
        9 + self.attitude.dim()
    }
    fn nu(&self) -> usize {
        6
    }
    fn ne(&self) -> usize {
        6
    }
    fn state_names(&self) -> Vec<String> {
        Self::state_names_for(self.form, self.attitude)
    }
    fn input_names(&self) -> Vec<String> {
        names(&["Fx", "Fy", "Fz", "Mx", "My", "Mz"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_Fx", "e_Fy", "e_Fz", "e_Mx", "e_My", "e_Mz"])
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        self.check_attitude(x)
    }
    crate::simd_equations!(eq_rhs, eq_perturb, eq_project);
}

crate::models::params::param_set! {
    /// Parameters of [`RigidBody`]. Defaults: unit mass and inertia, the mixed form, a
    /// quaternion attitude, no gravity (the input wrench is the total external one).
    pub struct RigidBodyParams {
        /// Mass (kg).
        pub mass: f64 = 1.0,
        /// Row-major 3x3 inertia about the centre of mass, body FRD (kg m^2).
        pub inertia: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        /// `"inertial"`, `"mixed"` or `"body"`.
        pub form: String = String::from("mixed"),
        /// `"quaternion"` or `"euler"`.
        pub attitude: String = String::from("quaternion"),
        /// Gravity `g` (m/s^2) along NED down; 0 for none.
        pub gravity: f64 = 0.0,
    }
}

impl crate::models::params::FromParams for RigidBody {
    type Params = RigidBodyParams;
    fn from_params(p: &RigidBodyParams) -> Result<Self> {
        Self::new(
            p.mass,
            &p.inertia,
            Form::from_name(&p.form)?,
            Attitude::from_name(&p.attitude)?,
            p.gravity,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::dopri5::{solve, Options};
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    const J: [f64; 9] = [2.0, 0.1, -0.05, 0.1, 3.0, 0.2, -0.05, 0.2, 4.0];

    fn body(form: Form, att: Attitude) -> RigidBody {
        RigidBody::new(1.5, &J, form, att, 9.81).unwrap()
    }

    fn quat_from_euler(phi: f64, th: f64, psi: f64) -> [f64; 4] {
        let (sf, cf) = (0.5 * phi).sin_cos();
        let (st, ct) = (0.5 * th).sin_cos();
        let (sp, cp) = (0.5 * psi).sin_cos();
        [
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
            cf * ct * cp + sf * st * sp,
        ]
    }

    /// Kinetic energy and world angular momentum of a mixed-form quaternion state.
    fn energy_momentum(b: &RigidBody, x: &[f64]) -> (f64, [f64; 3]) {
        let r = b.rot(x);
        let w = [x[10], x[11], x[12]];
        let h = cmul(&b.props.inertia, w);
        let e = 0.5 * (w[0] * h[0] + w[1] * h[1] + w[2] * h[2]);
        (e, mul(&r, h))
    }

    #[test]
    fn torque_free_conserves_energy_and_momentum() {
        let b = RigidBody::new(1.0, &J, Form::Mixed, Attitude::Quaternion, 0.0).unwrap();
        let q = quat_from_euler(0.3, -0.2, 1.0);
        let x0 = [
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, q[0], q[1], q[2], q[3], 1.0, -2.0, 0.5,
        ];
        let (e0, h0) = energy_momentum(&b, &x0);
        // RK4, dt = 1e-3, 10 s: relative drift < 1e-9.
        let x = simulate(&b, Integrator::Rk4, &x0, &[0.0; 6], 1e-3, 10_000);
        let (e1, h1) = energy_momentum(&b, &x);
        assert!(((e1 - e0) / e0).abs() < 1e-9, "RK4 energy {e0} -> {e1}");
        let hn = (h0.iter().map(|v| v * v).sum::<f64>()).sqrt();
        for k in 0..3 {
            assert!(
                (h1[k] - h0[k]).abs() < 1e-9 * hn,
                "RK4 momentum {h0:?} -> {h1:?}"
            );
        }
        // Adaptive RK45 with rtol = 1e-10, atol = 1e-12: relative drift < 1e-7.
        let opts = Options {
            rtol: 1e-10,
            atol: 1e-12,
            ..Options::default()
        };
        let sol = solve(&b, &x0, &[0.0; 6], (0.0, 10.0), None, &opts).unwrap();
        let xe = &sol.x[sol.x.len() - 13..];
        let (e2, h2) = energy_momentum(&b, xe);
        assert!(((e2 - e0) / e0).abs() < 1e-7, "RK45 energy {e0} -> {e2}");
        for k in 0..3 {
            assert!(
                (h2[k] - h0[k]).abs() < 1e-7 * hn,
                "RK45 momentum {h0:?} -> {h2:?}"
            );
        }
    }

    #[test]
    fn intermediate_axis_instability() {
        let j = [1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0];
        let b = RigidBody::new(1.0, &j, Form::Mixed, Attitude::Quaternion, 0.0).unwrap();
        let spin = |axis: usize| {
            let mut x0 = [0.0; 13];
            x0[9] = 1.0;
            x0[10 + axis] = 2.0;
            for k in 0..3 {
                if k != axis {
                    x0[10 + k] = 1e-4;
                }
            }
            let mut worst: f64 = 0.0;
            let mut x = x0.to_vec();
            for _ in 0..20 {
                x = simulate(&b, Integrator::Rk4, &x, &[0.0; 6], 1e-3, 1000);
                for k in 0..3 {
                    if k != axis {
                        worst = worst.max(x[10 + k].abs());
                    }
                }
            }
            worst
        };
        // Spin about the minor and major axes stays close; about the intermediate
        // axis the small perturbation grows to order one (the tennis-racket flip).
        assert!(spin(0) < 1e-3, "{}", spin(0));
        assert!(spin(2) < 1e-3, "{}", spin(2));
        assert!(spin(1) > 1.0, "{}", spin(1));
    }

    #[test]
    fn three_forms_and_attitudes_agree() {
        let q = quat_from_euler(0.2, 0.3, -0.4);
        let (phi, th, psi) = (0.2, 0.3, -0.4);
        let wb = [0.4, -0.3, 0.8];
        let vi = [1.0, -0.5, 0.2];
        let u = [0.3, -0.2, -12.0, 0.05, -0.02, 0.01];
        let mixed_q = body(Form::Mixed, Attitude::Quaternion);
        let r = mixed_q.rot(&[0., 0., 0., 0., 0., 0., q[0], q[1], q[2], q[3]]);
        let vb = mul_t(&r, vi);
        let wi = mul(&r, wb);
        let runs: Vec<(RigidBody, Vec<f64>)> = vec![
            (mixed_q.clone(), [&[0.0; 3][..], &vi, &q, &wb].concat()),
            (
                body(Form::Inertial, Attitude::Quaternion),
                [&[0.0; 3][..], &vi, &q, &wi].concat(),
            ),
            (
                body(Form::Body, Attitude::Quaternion),
                [&[0.0; 3][..], &vb, &q, &wb].concat(),
            ),
            (
                body(Form::Mixed, Attitude::Euler),
                [&[0.0; 3][..], &vi, &[phi, th, psi], &wb].concat(),
            ),
            (
                body(Form::Inertial, Attitude::Euler),
                [&[0.0; 3][..], &vi, &[phi, th, psi], &wi].concat(),
            ),
            (
                body(Form::Body, Attitude::Euler),
                [&[0.0; 3][..], &vb, &[phi, th, psi], &wb].concat(),
            ),
        ];
        type Ends = (Vec<f64>, [[f64; 3]; 3], [f64; 3], [f64; 3]);
        let mut reference: Option<Ends> = None;
        for (b, x0) in runs {
            let x = simulate(&b, Integrator::Rk4, &x0, &u, 1e-3, 2000);
            let r = b.rot(&x);
            let na = b.attitude.dim();
            let v = [x[3], x[4], x[5]];
            let w = [x[6 + na], x[7 + na], x[8 + na]];
            let v_i = if b.form == Form::Body { mul(&r, v) } else { v };
            let w_b = if b.form == Form::Inertial {
                mul_t(&r, w)
            } else {
                w
            };
            match &reference {
                None => reference = Some((x[..3].to_vec(), r, v_i, w_b)),
                Some((p0, r0, v0, w0)) => {
                    for k in 0..3 {
                        assert!(
                            (x[k] - p0[k]).abs() < 1e-8,
                            "{:?} {:?} p",
                            b.form,
                            b.attitude
                        );
                        assert!(
                            (v_i[k] - v0[k]).abs() < 1e-8,
                            "{:?} {:?} v",
                            b.form,
                            b.attitude
                        );
                        assert!(
                            (w_b[k] - w0[k]).abs() < 1e-8,
                            "{:?} {:?} w",
                            b.form,
                            b.attitude
                        );
                        for l in 0..3 {
                            assert!((r[k][l] - r0[k][l]).abs() < 1e-8);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn quaternion_stays_unit_over_1e5_steps() {
        let b = body(Form::Body, Attitude::Quaternion);
        let mut x = vec![
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 3.0, -5.0, 7.0,
        ];
        for integ in [Integrator::Euler, Integrator::Rk4] {
            x = simulate(
                &b,
                integ,
                &x,
                &[0.0, 0.0, 0.0, 0.1, 0.0, -0.1],
                1e-3,
                100_000,
            );
            let n = x[6..10].iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-12, "{integ:?}: |q| = {n}");
        }
    }

    #[test]
    fn free_fall_closed_form() {
        let b = body(Form::Body, Attitude::Euler);
        let x0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.3, 0.2, 0.1, 0.0, 0.0, 0.0];
        let x = simulate(&b, Integrator::Rk4, &x0, &[0.0; 6], 0.01, 100);
        let r = b.rot(&x);
        let vi = mul(&r, [x[3], x[4], x[5]]);
        let r0 = b.rot(&x0);
        let v0 = mul(&r0, [1.0, 0.0, 0.0]);
        for k in 0..3 {
            let pe = v0[k] + if k == 2 { 9.81 } else { 0.0 };
            assert!((vi[k] - pe).abs() < 1e-10, "v {k}");
        }
        assert!((x[2] - (v0[2] + 0.5 * 9.81)).abs() < 1e-10);
    }

    #[test]
    fn jacobians() {
        let mut r = Lcg(7);
        for form in [Form::Inertial, Form::Mixed, Form::Body] {
            for att in [Attitude::Quaternion, Attitude::Euler] {
                let b = body(form, att);
                for _ in 0..3 {
                    let mut x = r.vec(b.nx(), -1.0, 1.0);
                    if att == Attitude::Quaternion {
                        let n = x[6..10].iter().map(|v| v * v).sum::<f64>().sqrt();
                        for k in 6..10 {
                            x[k] /= n;
                        }
                    }
                    check_jacobians(
                        &b,
                        &x,
                        &r.vec(6, -2.0, 2.0),
                        &r.vec(6, -0.5, 0.5),
                        0.01,
                        1e-6,
                    );
                }
            }
        }
    }

    #[test]
    fn bad_input() {
        assert!(RigidBody::new(0.0, &J, Form::Mixed, Attitude::Quaternion, 0.0).is_err());
        assert!(RigidBody::new(-1.0, &J, Form::Mixed, Attitude::Quaternion, 0.0).is_err());
        let asym = [1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert!(RigidBody::new(1.0, &asym, Form::Mixed, Attitude::Quaternion, 0.0).is_err());
        let indef = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0];
        assert!(RigidBody::new(1.0, &indef, Form::Mixed, Attitude::Quaternion, 0.0).is_err());
        let b = body(Form::Mixed, Attitude::Quaternion);
        let mut x = [0.0; 13];
        assert!(b.check_state(&x).is_err());
        x[9] = 1.1;
        assert!(b.check_state(&x).is_err());
        x[9] = 1.0 + 1e-8;
        assert!(b.check_state(&x).is_ok());
        let e = body(Form::Mixed, Attitude::Euler);
        let mut xe = [0.0; 12];
        xe[7] = std::f64::consts::FRAC_PI_2;
        assert!(e.check_state(&xe).is_err());
    }
}
