//! The quadrotor (docs/models/aerial.md#quadrotor; Mellinger & Kumar 2011): a mixed-form
//! quaternion rigid body driven by four rotors.
//!
//! - state `[p (3, NED), v (3, NED), q (4, [x, y, z, w], body FRD to NED), omega (3, body
//!   FRD)]`, plus the four rotor speeds `w_i` (rad/s) when `motor_lag > 0`;
//! - rotors at `r_i = L (cos a_i, sin a_i, 0)` (arm angle `a_i` from body x toward body y,
//!   `+` layout `a = (0, -90, 180, 90) deg`, `x` layout `(45, -45, -135, 135) deg`: the
//!   numbering of docs/models/aerial.md, rotor 1 front-right, 2 front-left, 3 back-left, 4 back-right
//!   for `x`), thrust along body `-z`: `T_i = k_f w_i^2`, drag torque `Q_i = k_m w_i^2`.
//!   `spin_i = +1` for a rotor turning clockwise seen from above (about body +z, down),
//!   whose reaction torque on the body is `-spin_i Q_i` about body z;
//! - forces: `F_I = R (sum_i (-T_i z + D_i) + D_B) + m g d` with the rotor drag
//!   `D_i = -k_d w_i (v_i,x, v_i,y, 0)` (the H-force in the rotor plane, opposite to the
//!   local airspeed `v_i = v_air,B + omega x r_i`) and the body drag
//!   `D_B = -c_D (.) |v_air,B| v_air,B` (componentwise `c_D = (c_x, c_y, c_z)`), `v_air,B =
//!   R^T (v - wind)`; moments `M_B = sum_i (-spin_i Q_i z + r_i x (-T_i z + D_i))`;
//! - inputs (`inputs`): `thrusts` `[T_1..T_4]` (N, default), `speeds` `[w_1..w_4]`
//!   (rad/s), or `wrench` `[T, M_x, M_y, M_z]` mapped to rotor thrusts by the inverse of
//!   the mixing matrix `A` (`[T, M] = A [T_1..T_4]`, rows `1`, `-r_i,y`, `r_i,x`,
//!   `-spin_i k_m / k_f`);
//! - motor lag (`motor_lag = tau > 0`): `w_i' = (w_cmd,i - w_i) / tau` with
//!   `w_cmd = u` (speeds) or `sqrt(T_cmd / k_f)` (thrusts, wrench);
//! - disturbance `e = wind (3, NED, m/s)`: enters through the drag terms only;
//! - no saturation inside the dynamics (it would hide it): the Python `saturate` method
//!   reports which commands exceed the rotor limits.

use super::*;
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// What the four inputs of a quadrotor are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadInputs {
    /// The four rotor thrusts `T_i` (N).
    Thrusts,
    /// The four rotor speeds `w_i` (rad/s), or their commands when `motor_lag > 0`.
    Speeds,
    /// Collective thrust and body moments `[T, M_x, M_y, M_z]` (N, N m), through
    /// [`Quadrotor::mixing_inv`].
    Wrench,
}

impl QuadInputs {
    /// From `"thrusts"`, `"speeds"` or `"wrench"`; any other name is an error.
    pub fn from_name(s: &str) -> Result<Self> {
        match s {
            "thrusts" => Ok(QuadInputs::Thrusts),
            "speeds" => Ok(QuadInputs::Speeds),
            "wrench" => Ok(QuadInputs::Wrench),
            _ => Err(Error::invalid(
                "inputs",
                format!("expected \"thrusts\", \"speeds\" or \"wrench\", got {s:?}"),
            )),
        }
    }
}

/// The quadrotor.
#[derive(Clone, Debug, PartialEq)]
pub struct Quadrotor {
    /// Mass and inertia.
    pub props: MassProps,
    /// Gravitational acceleration `g` (m/s^2), along NED down.
    pub gravity: f64,
    /// Rotor positions `(x, y)` in body FRD (m), `L (cos a_i, sin a_i)`.
    pub rotors: [[f64; 2]; 4],
    /// Spin of each rotor: `+1` clockwise seen from above, `-1` counter-clockwise.
    pub spin: [f64; 4],
    /// Thrust coefficient `k_f`: `T_i = k_f w_i^2` (N s^2).
    pub k_f: f64,
    /// Drag-torque coefficient `k_m`: `Q_i = k_m w_i^2` (N m s^2).
    pub k_m: f64,
    /// Rotor drag coefficient `k_d`: `D_i = -k_d w_i (v_i,x, v_i,y, 0)` (N s^2/m).
    pub rotor_drag: f64,
    /// Quadratic body drag `c_D` per body axis: `D_B = -c_D (.) |v_air| v_air` (N s^2/m^2).
    pub body_drag: [f64; 3],
    /// What the four inputs are.
    pub inputs: QuadInputs,
    /// Motor time constant `tau` (s); `0` for none, else the rotor speeds are states.
    pub motor_lag: f64,
    /// Row-major `4 x 4` mixing matrix: `[T, M_x, M_y, M_z] = mixing [T_1..T_4]`.
    pub mixing: [[f64; 4]; 4],
    /// Its inverse (zeros when the layout makes it singular and the inputs are not a
    /// wrench).
    pub mixing_inv: [[f64; 4]; 4],
}

impl Quadrotor {
    /// `arm_angles` in rad; `motor_lag = 0` for none.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mass: f64,
        inertia: &[f64],
        arm_length: f64,
        arm_angles: [f64; 4],
        spin: [f64; 4],
        k_f: f64,
        k_m: f64,
        rotor_drag: f64,
        body_drag: [f64; 3],
        inputs: QuadInputs,
        motor_lag: f64,
        gravity: f64,
    ) -> Result<Self> {
        let props = MassProps::new(mass, inertia)?;
        crate::error::check_positive("arm_length", arm_length)?;
        crate::error::check_positive("k_f", k_f)?;
        crate::error::check_finite("arm_angles", &arm_angles)?;
        crate::error::check_finite_scalar("gravity", gravity)?;
        for (n, v) in [
            ("k_m", k_m),
            ("rotor_drag", rotor_drag),
            ("motor_lag", motor_lag),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    n,
                    format!("expected a finite value >= 0, got {v}"),
                ));
            }
        }
        for v in body_drag {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    "body_drag",
                    format!("expected 3 finite values >= 0, got {body_drag:?}"),
                ));
            }
        }
        if spin.iter().any(|s| *s != 1.0 && *s != -1.0) {
            return Err(Error::invalid(
                "spin",
                format!("expected four values +1 or -1, got {spin:?}"),
            ));
        }
        let rotors = arm_angles.map(|a| [arm_length * a.cos(), arm_length * a.sin()]);
        let mut mixing = [[0.0; 4]; 4];
        for i in 0..4 {
            mixing[0][i] = 1.0;
            mixing[1][i] = -rotors[i][1];
            mixing[2][i] = rotors[i][0];
            mixing[3][i] = -spin[i] * k_m / k_f;
        }
        let a = nalgebra::Matrix4::from_fn(|i, j| mixing[i][j]);
        let inv = a.try_inverse();
        if inputs == QuadInputs::Wrench && inv.is_none() {
            return Err(Error::Singular(format!(
                "inputs=\"wrench\": the mixing matrix {mixing:?} of this rotor layout is not \
                 invertible (rotor positions, spins and k_m/k_f)"
            )));
        }
        let inv = inv.unwrap_or_else(nalgebra::Matrix4::zeros);
        let mut mixing_inv = [[0.0; 4]; 4];
        for (i, row) in mixing_inv.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = inv[(i, j)];
            }
        }
        Ok(Self {
            props,
            gravity,
            rotors,
            spin,
            k_f,
            k_m,
            rotor_drag,
            body_drag,
            inputs,
            motor_lag,
            mixing,
            mixing_inv,
        })
    }

    /// `x` (`+`) or `+` layout arm angles (rad), numbered as docs/models/aerial.md.
    pub fn layout_angles(name: &str) -> Result<[f64; 4]> {
        let d = std::f64::consts::PI / 180.0;
        match name {
            "x" => Ok([45.0 * d, -45.0 * d, -135.0 * d, 135.0 * d]),
            "+" => Ok([0.0, -90.0 * d, 180.0 * d, 90.0 * d]),
            _ => Err(Error::invalid(
                "layout",
                format!("expected \"x\" or \"+\", got {name:?}"),
            )),
        }
    }

    fn lag(&self) -> bool {
        self.motor_lag > 0.0
    }

    /// Rotor thrusts from the wrench input.
    #[inline(always)]
    fn unmix<T: Arith>(&self, u: &[T]) -> [T; 4] {
        let m = &self.mixing_inv;
        let mut t = [T::c(0.0); 4];
        for (t, m) in t.iter_mut().zip(m) {
            *t = T::c(m[0]) * u[0] + T::c(m[1]) * u[1] + T::c(m[2]) * u[2] + T::c(m[3]) * u[3];
        }
        t
    }

    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let kf = T::c(self.k_f);
        let need_speed = self.rotor_drag != 0.0;
        // Rotor thrusts and (when needed) speeds.
        let (thrust, speed): ([T; 4], [T; 4]) = if self.lag() {
            let w = [x[13], x[14], x[15], x[16]];
            let cmd: [T; 4] = match self.inputs {
                QuadInputs::Speeds => [u[0], u[1], u[2], u[3]],
                QuadInputs::Thrusts => speeds(kf, [u[0], u[1], u[2], u[3]]),
                QuadInputs::Wrench => speeds(kf, self.unmix(u)),
            };
            let it = T::c(1.0 / self.motor_lag);
            for i in 0..4 {
                xdot[13 + i] = (cmd[i] - w[i]) * it;
            }
            (thrusts(kf, w), w)
        } else {
            let t: [T; 4] = match self.inputs {
                QuadInputs::Speeds => thrusts(kf, [u[0], u[1], u[2], u[3]]),
                QuadInputs::Thrusts => [u[0], u[1], u[2], u[3]],
                QuadInputs::Wrench => self.unmix(u),
            };
            let s = match self.inputs {
                QuadInputs::Speeds => [u[0], u[1], u[2], u[3]],
                _ if need_speed => speeds(kf, t),
                _ => t,
            };
            (t, s)
        };
        let q = [x[6], x[7], x[8], x[9]];
        let r = quat_to_rot(q);
        let w = [x[10], x[11], x[12]];
        let zero = T::c(0.0);
        let mut f = [zero, zero, zero];
        let mut m = [zero, zero, zero];
        let km_kf = self.k_m / self.k_f;
        for i in 0..4 {
            let (rx, ry) = (T::c(self.rotors[i][0]), T::c(self.rotors[i][1]));
            // Thrust -T z at r_i: force (0, 0, -T), moment r x (0, 0, -T) = (-ry T, rx T, 0).
            f[2] -= thrust[i];
            m[0] -= ry * thrust[i];
            m[1] += rx * thrust[i];
            m[2] -= T::c(self.spin[i] * km_kf) * thrust[i];
        }
        let drag = need_speed || self.body_drag.iter().any(|c| *c != 0.0);
        if drag {
            let dv = [x[3] - e[0], x[4] - e[1], x[5] - e[2]];
            let va = mul_t(&r, dv);
            if need_speed {
                let kd = T::c(self.rotor_drag);
                for i in 0..4 {
                    let (rx, ry) = (T::c(self.rotors[i][0]), T::c(self.rotors[i][1]));
                    // v_i = v_air + omega x r_i, r_i = (rx, ry, 0).
                    let vx = va[0] - w[2] * ry;
                    let vy = va[1] + w[2] * rx;
                    let (dx, dy) = (-kd * speed[i] * vx, -kd * speed[i] * vy);
                    f[0] += dx;
                    f[1] += dy;
                    // r_i x (dx, dy, 0) = (0, 0, rx dy - ry dx).
                    m[2] += rx * dy - ry * dx;
                }
            }
            if self.body_drag.iter().any(|c| *c != 0.0) {
                // |v| smoothed by 1e-12 m^2/s^2 so that its derivative exists at rest.
                let s = (va[0] * va[0] + va[1] * va[1] + va[2] * va[2] + T::c(1e-12)).sqrt();
                for k in 0..3 {
                    f[k] -= T::c(self.body_drag[k]) * s * va[k];
                }
            }
        }
        let fi = mul(&r, f);
        let inv_m = T::c(1.0 / self.props.mass);
        xdot[0] = x[3];
        xdot[1] = x[4];
        xdot[2] = x[5];
        xdot[3] = fi[0] * inv_m;
        xdot[4] = fi[1] * inv_m;
        xdot[5] = fi[2] * inv_m + T::c(self.gravity);
        let qd = quat_dot_body(q, w);
        xdot[6..10].copy_from_slice(&qd);
        let wd = self.props.omega_dot(w, m);
        xdot[10..13].copy_from_slice(&wd);
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], _u: &mut [T], _e: &[T]) {}
    #[inline(always)]
    pub(crate) fn eq_project<T: Arith>(&self, x: &mut [T]) {
        normalize_quat(x, 6);
    }

    /// Hover rotor speed `sqrt(m g / (4 k_f))`.
    pub fn hover_speed(&self) -> f64 {
        (self.props.mass * self.gravity / (4.0 * self.k_f)).sqrt()
    }
}

/// Rotor thrusts `k_f w^2` of rotor speeds `w` (plain loops, not closures, so that the
/// SIMD-dispatch clones inline them).
#[inline(always)]
fn thrusts<T: Arith>(kf: T, w: [T; 4]) -> [T; 4] {
    let mut t = w;
    for t in t.iter_mut() {
        *t = kf * *t * *t;
    }
    t
}

/// Rotor speeds `sqrt(T / k_f)` of thrusts `T`.
#[inline(always)]
fn speeds<T: Arith>(kf: T, t: [T; 4]) -> [T; 4] {
    let mut w = t;
    for w in w.iter_mut() {
        *w = (*w / kf).sqrt();
    }
    w
}

impl Model for Quadrotor {
    fn name(&self) -> &'static str {
        "quadrotor"
    }
    fn nx(&self) -> usize {
        if self.lag() {
            17
        } else {
            13
        }
    }
    fn nu(&self) -> usize {
        4
    }
    fn ne(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        let mut n = RigidBody::state_names_for(Form::Mixed, Attitude::Quaternion);
        if self.lag() {
            n.extend(names(&["w1", "w2", "w3", "w4"]));
        }
        n
    }
    fn input_names(&self) -> Vec<String> {
        names(match self.inputs {
            QuadInputs::Thrusts => &["T1", "T2", "T3", "T4"],
            QuadInputs::Speeds => &["w1", "w2", "w3", "w4"],
            QuadInputs::Wrench => &["T", "Mx", "My", "Mz"],
        })
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["wind_n", "wind_e", "wind_d"])
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        check_quat(x, 6)
    }
    fn check_input(&self, u: &[f64]) -> Result<()> {
        let sqrt_needed = (self.lag() && self.inputs != QuadInputs::Speeds)
            || (!self.lag() && self.rotor_drag != 0.0 && self.inputs != QuadInputs::Speeds);
        if sqrt_needed {
            let t = match self.inputs {
                QuadInputs::Wrench => self.unmix(u),
                _ => [u[0], u[1], u[2], u[3]],
            };
            if t.iter().any(|v| *v < 0.0) {
                return Err(Error::invalid(
                    "u",
                    format!(
                        "rotor thrusts {t:?} must be >= 0 with motor lag or rotor drag (the \
                         rotor speed is sqrt(T / k_f))"
                    ),
                ));
            }
        }
        Ok(())
    }
    crate::simd_equations!(eq_rhs, eq_perturb, eq_project);
}

crate::models::params::param_set! {
    /// Parameters of [`Quadrotor`]. Defaults: the Bitcraze Crazyflie 2.0 of RotorPy
    /// (`crazyflie_params.py`, rotor coefficients after Foerster 2015; the `crazyflie`
    /// preset, whose numbers are read here) without rotor drag and speed limits.
    pub struct QuadrotorParams {
        /// Mass (kg).
        pub mass: f64 = super::super::presets::number("crazyflie", "mass"),
        /// Row-major 3x3 inertia about the centre of mass, body FRD (kg m^2).
        pub inertia: [f64; 9] = super::super::presets::numbers("crazyflie", "inertia"),
        /// Arm length `L` (m).
        pub arm_length: f64 = super::super::presets::number("crazyflie", "arm_length"),
        /// `"x"` or `"+"`: the arm angles when `arm_angles` is not given.
        pub layout: String = String::from("x"),
        /// Four arm angles (rad), overriding `layout`.
        pub arm_angles: Option<Vec<f64>> = None,
        /// Spin of each rotor, `+1` or `-1`.
        pub spin: [f64; 4] = [-1.0, 1.0, -1.0, 1.0],
        /// Thrust coefficient `k_f` (N s^2).
        pub k_f: f64 = super::super::presets::number("crazyflie", "k_f"),
        /// Drag-torque coefficient `k_m` (N m s^2).
        pub k_m: f64 = super::super::presets::number("crazyflie", "k_m"),
        /// Rotor drag coefficient `k_d` (N s^2/m).
        pub rotor_drag: f64 = 0.0,
        /// Quadratic body drag per body axis (N s^2/m^2).
        pub body_drag: [f64; 3] = [0.0; 3],
        /// `"thrusts"`, `"speeds"` or `"wrench"`.
        pub inputs: String = String::from("thrusts"),
        /// Motor time constant (s); 0 for none.
        pub motor_lag: f64 = 0.0,
        /// Lowest rotor speed (rad/s), used by `saturate` (not by the dynamics).
        pub rotor_speed_min: f64 = 0.0,
        /// Highest rotor speed (rad/s), used by `saturate`; none by default.
        pub rotor_speed_max: Option<f64> = None,
        /// Gravity `g` (m/s^2).
        pub gravity: f64 = super::super::presets::number("crazyflie", "gravity"),
    }
}

impl crate::models::params::FromParams for Quadrotor {
    type Params = QuadrotorParams;
    fn from_params(p: &QuadrotorParams) -> Result<Self> {
        let layout = Self::layout_angles(&p.layout)?;
        let angles = match &p.arm_angles {
            None => layout,
            Some(v) => v.as_slice().try_into().map_err(|_| {
                Error::invalid(
                    "arm_angles",
                    format!("expected 4 angles (rad), got {}", v.len()),
                )
            })?,
        };
        if !(p.rotor_speed_min.is_finite() && p.rotor_speed_min >= 0.0) {
            return Err(Error::invalid(
                "rotor_speed_min",
                format!("expected a finite value >= 0, got {}", p.rotor_speed_min),
            ));
        }
        if let Some(w) = p.rotor_speed_max {
            crate::error::check_positive("rotor_speed_max", w)?;
            if w <= p.rotor_speed_min {
                return Err(Error::invalid(
                    "rotor_speed_max",
                    format!(
                        "expected a value > rotor_speed_min = {}, got {w}",
                        p.rotor_speed_min
                    ),
                ));
            }
        }
        Self::new(
            p.mass,
            &p.inertia,
            p.arm_length,
            angles,
            p.spin,
            p.k_f,
            p.k_m,
            p.rotor_drag,
            p.body_drag,
            QuadInputs::from_name(&p.inputs)?,
            p.motor_lag,
            p.gravity,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    const J: [f64; 9] = [1.43e-5, 0.0, 0.0, 0.0, 1.43e-5, 0.0, 0.0, 0.0, 2.89e-5];

    fn cf(inputs: QuadInputs, lag: f64, drag: bool) -> Quadrotor {
        Quadrotor::new(
            0.03,
            &J,
            0.043,
            Quadrotor::layout_angles("x").unwrap(),
            [-1.0, 1.0, -1.0, 1.0],
            2.3e-8,
            7.8e-10,
            if drag { 1.025e-6 } else { 0.0 },
            if drag { [0.01, 0.01, 0.02] } else { [0.0; 3] },
            inputs,
            lag,
            9.81,
        )
        .unwrap()
    }

    fn hover_state(lag: Option<f64>) -> Vec<f64> {
        let mut x = vec![0.0; 13];
        x[9] = 1.0;
        if let Some(w) = lag {
            x.extend([w; 4]);
        }
        x
    }

    #[test]
    fn hover_holds_position() {
        let q = cf(QuadInputs::Speeds, 0.0, true);
        let w = q.hover_speed();
        assert!((w - (0.03 * 9.81 / (4.0 * 2.3e-8f64)).sqrt()).abs() < 1e-9);
        let x = simulate(
            &q,
            Integrator::Rk4,
            &hover_state(None),
            &[w; 4],
            0.002,
            5000,
        );
        for v in &x[..6] {
            assert!(v.abs() < 1e-9, "{x:?}");
        }
        let ql = cf(QuadInputs::Thrusts, 0.05, false);
        let t = 0.03 * 9.81 / 4.0;
        let x = simulate(
            &ql,
            Integrator::Rk4,
            &hover_state(Some(w)),
            &[t; 4],
            0.002,
            5000,
        );
        for v in &x[..6] {
            assert!(v.abs() < 1e-9, "{x:?}");
        }
    }

    #[test]
    fn mixing_round_trip() {
        for layout in ["x", "+"] {
            let q = Quadrotor::new(
                1.0,
                &[0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.02],
                0.2,
                Quadrotor::layout_angles(layout).unwrap(),
                [-1.0, 1.0, -1.0, 1.0],
                1e-5,
                2e-7,
                0.0,
                [0.0; 3],
                QuadInputs::Wrench,
                0.0,
                9.81,
            )
            .unwrap();
            let a = nalgebra::Matrix4::from_fn(|i, j| q.mixing[i][j]);
            let b = nalgebra::Matrix4::from_fn(|i, j| q.mixing_inv[i][j]);
            assert!((a * b - nalgebra::Matrix4::identity()).abs().max() < 1e-12);
            // Wrench inputs give the same motion as the unmixed thrusts.
            let qt = Quadrotor {
                inputs: QuadInputs::Thrusts,
                ..q.clone()
            };
            let wrench = [12.0, 0.05, -0.03, 0.01];
            let th = q.unmix(&wrench);
            let x0 = hover_state(None);
            let a1 = simulate(&q, Integrator::Rk4, &x0, &wrench, 0.01, 50);
            let a2 = simulate(&qt, Integrator::Rk4, &x0, &th, 0.01, 50);
            for k in 0..13 {
                assert!((a1[k] - a2[k]).abs() < 1e-12);
            }
        }
    }

    fn euler_of(x: &[f64]) -> [f64; 3] {
        let r = quat_to_rot([x[6], x[7], x[8], x[9]]);
        [
            r[2][1].atan2(r[2][2]),
            -r[2][0].asin(),
            r[1][0].atan2(r[0][0]),
        ]
    }

    #[test]
    fn rotor_increments_roll_pitch_yaw_x_layout() {
        // Numbering of docs/models/aerial.md: 1 front-right, 2 front-left, 3 back-left, 4 back-right.
        let q = cf(QuadInputs::Thrusts, 0.0, false);
        let t = 0.03 * 9.81 / 4.0;
        let d = 0.02 * t;
        let x0 = hover_state(None);
        let run = |u: [f64; 4]| {
            let x = simulate(&q, Integrator::Rk4, &x0, &u, 0.001, 200);
            (euler_of(&x), x)
        };
        // Roll right (positive roll in FRD): speed up 2, 3 (left), slow 1, 4 (right).
        let (e, x) = run([t - d, t + d, t + d, t - d]);
        assert!(
            e[0] > 1e-3 && e[1].abs() < 1e-9 && e[2].abs() < 1e-9,
            "{e:?}"
        );
        assert!(x[1] > 0.0, "tilted thrust pushes it right (east): {x:?}");
        // Pitch forward (nose down, negative pitch): speed up 3, 4 (back), slow 1, 2.
        let (e, x) = run([t - d, t - d, t + d, t + d]);
        assert!(
            e[1] < -1e-3 && e[0].abs() < 1e-9 && e[2].abs() < 1e-9,
            "{e:?}"
        );
        assert!(x[0] > 0.0, "forward push: {x:?}");
        // Yaw clockwise seen from above (positive yaw): speed up the pair whose reaction
        // torque is clockwise, the counter-clockwise-spinning diagonal 1, 3 (spin -1).
        let (e, _) = run([t + d, t - d, t + d, t - d]);
        assert!(
            e[2] > 1e-4 && e[0].abs() < 1e-9 && e[1].abs() < 1e-9,
            "{e:?}"
        );
        // Altitude: all up climbs (d decreases), all down descends.
        let (_, x) = run([t + d; 4]);
        assert!(x[2] < -1e-4);
        let (_, x) = run([t - d; 4]);
        assert!(x[2] > 1e-4);
    }

    #[test]
    fn jacobians() {
        let mut r = Lcg(3);
        for (inputs, lag) in [
            (QuadInputs::Thrusts, 0.0),
            (QuadInputs::Speeds, 0.0),
            (QuadInputs::Wrench, 0.0),
            (QuadInputs::Speeds, 0.05),
            (QuadInputs::Thrusts, 0.05),
        ] {
            let q = cf(inputs, lag, true);
            for _ in 0..3 {
                let mut x = r.vec(13, -1.0, 1.0);
                let n = x[6..10].iter().map(|v| v * v).sum::<f64>().sqrt();
                for k in 6..10 {
                    x[k] /= n;
                }
                if lag > 0.0 {
                    x.extend(r.vec(4, 1500.0, 2000.0));
                }
                let u = match inputs {
                    QuadInputs::Thrusts => r.vec(4, 0.05, 0.1),
                    QuadInputs::Speeds => r.vec(4, 1500.0, 2000.0),
                    QuadInputs::Wrench => vec![0.3, 1e-4, -1e-4, 1e-5],
                };
                check_jacobians(&q, &x, &u, &r.vec(3, -2.0, 2.0), 0.002, 1e-5);
            }
        }
    }

    #[test]
    fn bad_input() {
        let mut x = hover_state(None);
        let q = cf(QuadInputs::Thrusts, 0.0, false);
        x[9] = 0.0;
        assert!(q.check_state(&x).is_err());
        let ql = cf(QuadInputs::Thrusts, 0.05, false);
        assert!(ql.check_input(&[0.1, -0.1, 0.1, 0.1]).is_err());
        assert!(Quadrotor::new(
            0.0,
            &J,
            0.043,
            [0.0; 4],
            [1.0; 4],
            1.0,
            0.0,
            0.0,
            [0.0; 3],
            QuadInputs::Thrusts,
            0.0,
            9.81
        )
        .is_err());
        assert!(Quadrotor::new(
            1.0,
            &J,
            0.043,
            [0.0; 4],
            [2.0; 4],
            1.0,
            0.0,
            0.0,
            [0.0; 3],
            QuadInputs::Thrusts,
            0.0,
            9.81
        )
        .is_err());
    }
}
