//! Single-track car with Pacejka magic-formula tires and wheel-speed states, in the layout
//! of CommonRoad's single-track drift model ("STD", `vehicle_dynamics_std` of
//! `commonroad-vehicle-models` 3.0; "CommonRoad: Vehicle Models (2020a)").
//!
//! - state `[x, y, delta, v, psi, psi_dot, beta, omega_f, omega_r]` (the [`SingleTrack`]
//!   state plus the front and rear wheel speeds, rad/s), inputs `[delta_dot, a_long]`,
//!   disturbance noise on both inputs (before the step);
//! - tire slip: `alpha_f = atan((v sin beta + l_f psi_dot) / (v cos beta)) - delta`,
//!   `alpha_r = atan((v sin beta - l_r psi_dot) / (v cos beta))`, longitudinal slips
//!   `s_i = 1 - R_w omega_i / max(u_wi, v_min)` with the wheel-centre speeds `u_wi`;
//! - tire forces: Pacejka's magic formula for pure longitudinal and lateral slip and the
//!   combined-slip weighting functions (Pacejka 2012, ch. 4.3.2; CommonRoad's tire
//!   parameter set, camber 0), with the axle loads of [`SingleTrack`];
//! - Newton–Euler in the body frame: `m vdot`, `I psi_ddot`, `m v (beta_dot + psi_dot)`
//!   from the wheel forces rotated by `delta - beta` (front) and `-beta` (rear), and
//!   `I_w omega_dot_i = -R_w F_xi + T_i` with drive/brake torques `m R_w a` split by
//!   `T_se` (engine) / `T_sb` (brake) to the front;
//! - blended with the kinematic model by `w = (tanh((v - 0.2) / 0.05) + 1) / 2` at low
//!   speed, exactly as CommonRoad (including its wheel-speed relaxation `(u_w / R_w -
//!   omega) / 0.02` in the kinematic part and its clamping of negative wheel speeds).
//!
//! [`SingleTrack`]: super::SingleTrack

use super::single_track::{tanh, LongitudinalLimits, SteeringLimits, GRAVITY};
use super::tire::MagicFormulaTire;
use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::{Arith, Real};

/// The Pacejka single-track ("drift") car.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleTrackPacejka {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Yaw inertia `I_z` (kg m^2).
    pub yaw_inertia: f64,
    /// Centre of mass to front axle `l_f` (m).
    pub lf: f64,
    /// Centre of mass to rear axle `l_r` (m).
    pub lr: f64,
    /// Height of the centre of mass `h` (m).
    pub h_cg: f64,
    /// Wheel radius `R_w` (m).
    pub wheel_radius: f64,
    /// Wheel spin inertia `I_y_w` (kg m^2).
    pub wheel_inertia: f64,
    /// Share of the brake torque on the front axle, `T_sb`.
    pub brake_split_front: f64,
    /// Share of the engine torque on the front axle, `T_se`.
    pub engine_split_front: f64,
    /// Steering limits (CommonRoad's constraints).
    pub steering: SteeringLimits,
    /// Longitudinal limits (CommonRoad's constraints).
    pub longitudinal: LongitudinalLimits,
    /// Tire coefficients.
    pub tire: MagicFormulaTire,
    /// Reject states/inputs beyond the limits instead of clipping.
    pub strict: bool,
}

impl SingleTrackPacejka {
    /// A checked model.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mass: f64,
        yaw_inertia: f64,
        lf: f64,
        lr: f64,
        h_cg: f64,
        wheel_radius: f64,
        wheel_inertia: f64,
        brake_split_front: f64,
        engine_split_front: f64,
        steering: SteeringLimits,
        longitudinal: LongitudinalLimits,
        tire: MagicFormulaTire,
        strict: bool,
    ) -> Result<Self> {
        check_positive("mass", mass)?;
        check_positive("yaw_inertia", yaw_inertia)?;
        check_positive("lf", lf)?;
        check_positive("lr", lr)?;
        check_positive("wheel_radius", wheel_radius)?;
        check_positive("wheel_inertia", wheel_inertia)?;
        if !(h_cg.is_finite() && h_cg >= 0.0) {
            return Err(Error::invalid(
                "h_cg",
                format!("expected a finite value >= 0, got {h_cg}"),
            ));
        }
        for (n, v) in [
            ("brake_split_front", brake_split_front),
            ("engine_split_front", engine_split_front),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::invalid(
                    n,
                    format!("expected a value in [0, 1], got {v}"),
                ));
            }
        }
        Ok(Self {
            mass,
            yaw_inertia,
            lf,
            lr,
            h_cg,
            wheel_radius,
            wheel_inertia,
            brake_split_front,
            engine_split_front,
            steering,
            longitudinal,
            tire,
            strict,
        })
    }

    /// CommonRoad car `name` with its wheel data and tire set: the shipped preset
    /// `{name}_pacejka`.
    pub fn commonroad(name: &str) -> Result<Self> {
        let name = super::single_track::COMMONROAD_CARS
            .iter()
            .find(|c| **c == name)
            .ok_or_else(|| Error::invalid("name", format!("unknown CommonRoad car {name:?}")))?;
        crate::models::presets::model("single_track_pacejka", &format!("{name}_pacejka"))
    }
}

#[inline]
fn atan<T: Arith>(v: T) -> T {
    v.atan2(T::c(1.0))
}

#[inline]
fn max0<T: Real>(v: T) -> T {
    if v.re() > 0.0 {
        v
    } else {
        T::c(0.0)
    }
}

impl Model for SingleTrackPacejka {
    fn name(&self) -> &'static str {
        "single_track_pacejka"
    }
    fn nx(&self) -> usize {
        9
    }
    fn nu(&self) -> usize {
        2
    }
    fn ne(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&[
            "x", "y", "delta", "v", "psi", "psi_dot", "beta", "omega_f", "omega_r",
        ])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["delta_dot", "a_long"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_delta_dot", "e_a"])
    }
    fn rhs<T: Real>(&self, x: &[T], u: &[T], _e: &[T], f: &mut [T]) {
        let c = T::c;
        let (lf, lr, lwb) = (c(self.lf), c(self.lr), c(self.lf + self.lr));
        let m = c(self.mass);
        let rw = c(self.wheel_radius);
        let (v_s, v_b) = (0.2, 0.05);
        let v_min = v_s / 2.0;
        let u0 = self.steering.apply(x[2], u[0]);
        let u1 = self.longitudinal.apply(x[3], u[1]);
        let moving = x[3].re() > v_min;
        let (sb, cb) = Arith::sincos(x[6]);
        let (sd, cd) = Arith::sincos(x[2]);
        let (alpha_f, alpha_r) = if moving {
            (
                atan((x[3] * sb + x[5] * lf) / (x[3] * cb)) - x[2],
                atan((x[3] * sb - x[5] * lr) / (x[3] * cb)),
            )
        } else {
            (c(0.0), c(0.0))
        };
        let g = c(GRAVITY);
        let h = c(self.h_cg);
        let f_zf = m * (-u1 * h + g * lr) / (lr + lf);
        let f_zr = m * (u1 * h + g * lf) / (lr + lf);
        let u_wf = max0(x[3] * cb * cd + (x[3] * sb + lf * x[5]) * sd);
        let u_wr = max0(x[3] * cb);
        let floor = |w: T| if c(v_min).re() > w.re() { c(v_min) } else { w };
        let s_f = c(1.0) - rw * x[7] / floor(u_wf);
        let s_r = c(1.0) - rw * x[8] / floor(u_wr);
        let t = &self.tire;
        let f0_xf = t.longitudinal(s_f, f_zf);
        let f0_xr = t.longitudinal(s_r, f_zr);
        let (f0_yf, mu_yf) = t.lateral(alpha_f, f_zf);
        let (f0_yr, mu_yr) = t.lateral(alpha_r, f_zr);
        let f_xf = t.longitudinal_combined(s_f, alpha_f, f0_xf);
        let f_xr = t.longitudinal_combined(s_r, alpha_r, f0_xr);
        let f_yf = t.lateral_combined(s_f, alpha_f, mu_yf, f_zf, f0_yf);
        let f_yr = t.lateral_combined(s_r, alpha_r, mu_yr, f_zr, f0_yr);
        let (t_b, t_e) = if u1.re() > 0.0 {
            (c(0.0), m * rw * u1)
        } else {
            (m * rw * u1, c(0.0))
        };
        let (sdb, cdb) = Arith::sincos(x[2] - x[6]);
        let d_v = c(1.0) / m * (-f_yf * sdb + f_yr * sb + f_xr * cb + f_xf * cdb);
        let dd_psi = c(1.0 / self.yaw_inertia) * (f_yf * cd * lf - f_yr * lr + f_xf * sd * lf);
        let d_beta = if moving {
            -x[5] + c(1.0) / (m * x[3]) * (f_yf * cdb + f_yr * cb - f_xr * sb + f_xf * sdb)
        } else {
            c(0.0)
        };
        let iw = c(1.0 / self.wheel_inertia);
        let (tsb, tse) = (c(self.brake_split_front), c(self.engine_split_front));
        let d_omega_f = if x[7].re() >= 0.0 {
            iw * (-rw * f_xf + tsb * t_b + tse * t_e)
        } else {
            c(0.0)
        };
        let d_omega_r = if x[8].re() >= 0.0 {
            iw * (-rw * f_xr + (c(1.0) - tsb) * t_b + (c(1.0) - tse) * t_e)
        } else {
            c(0.0)
        };
        let (om_f, om_r) = (max0(x[7]), max0(x[8]));
        // Kinematic single-track about the centre of mass.
        let tan_d = Arith::tan(x[2]);
        let beta_ks = atan(tan_d * lr / lwb);
        let f_ks4 = x[3] * Arith::cos(beta_ks) * tan_d / lwb;
        let t2 = tan_d * tan_d * lr / lwb;
        let d_beta_ks = (lr * u0) / (lwb * (cd * cd) * (c(1.0) + t2 * t2));
        let dd_psi_ks = c(1.0) / lwb
            * (u1 * cb * tan_d - x[3] * sb * d_beta_ks * tan_d + x[3] * cb * u0 / (cd * cd));
        let d_omega_f_ks = c(1.0 / 0.02) * (u_wf / rw - om_f);
        let d_omega_r_ks = c(1.0 / 0.02) * (u_wr / rw - om_r);
        let w_std = c(0.5) * (tanh((x[3] - c(v_s)) / c(v_b)) + c(1.0));
        let w_ks = c(1.0) - w_std;
        let (s, co) = Arith::sincos(x[6] + x[4]);
        f[0] = x[3] * co;
        f[1] = x[3] * s;
        f[2] = u0;
        f[3] = w_std * d_v + w_ks * u1;
        f[4] = w_std * x[5] + w_ks * f_ks4;
        f[5] = w_std * dd_psi + w_ks * dd_psi_ks;
        f[6] = w_std * d_beta + w_ks * d_beta_ks;
        f[7] = w_std * d_omega_f + w_ks * d_omega_f_ks;
        f[8] = w_std * d_omega_r + w_ks * d_omega_r_ks;
    }
    fn perturb<T: Real>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        if self.strict && (x[2] < self.steering.min || x[2] > self.steering.max) {
            return Err(Error::invalid(
                "x[2] (delta)",
                format!(
                    "strict mode: expected the steering angle delta = x[2] in [{}, {}], got {}",
                    self.steering.min, self.steering.max, x[2]
                ),
            ));
        }
        Ok(())
    }
    fn check_input(&self, u: &[f64]) -> Result<()> {
        if self.strict && (u[0] < self.steering.v_min || u[0] > self.steering.v_max) {
            return Err(Error::invalid(
                "u[0] (delta_dot)",
                format!(
                    "strict mode: expected the steering rate delta_dot = u[0] in [{}, {}], got {}",
                    self.steering.v_min, self.steering.v_max, u[0]
                ),
            ));
        }
        if self.strict && u[1].abs() > self.longitudinal.a_max {
            return Err(Error::invalid(
                "u[1] (a_long)",
                format!(
                    "strict mode: expected the acceleration a_long = u[1] within +-{}, got {}",
                    self.longitudinal.a_max, u[1]
                ),
            ));
        }
        Ok(())
    }
}

/// A number of CommonRoad's vehicle 1 (Ford Escort), from the shipped `ford_escort_pacejka`
/// preset.
fn escort(key: &str) -> f64 {
    crate::models::presets::number("ford_escort_pacejka", key)
}

crate::models::params::param_set! {
    /// Parameters of [`SingleTrackPacejka`] (CommonRoad's tire set is fixed). Defaults:
    /// CommonRoad vehicle 1 (Ford Escort; Althoff, "CommonRoad: Vehicle Models (2020a)"),
    /// read from the shipped `ford_escort_pacejka` preset.
    pub struct SingleTrackPacejkaParams {
        /// Mass (kg).
        pub mass: f64 = escort("mass"),
        /// Yaw inertia (kg m^2).
        pub yaw_inertia: f64 = escort("yaw_inertia"),
        /// Centre of mass to the front axle (m).
        pub lf: f64 = escort("lf"),
        /// Centre of mass to the rear axle (m).
        pub lr: f64 = escort("lr"),
        /// Centre-of-mass height (m).
        pub h_cg: f64 = escort("h_cg"),
        /// Wheel radius (m).
        pub wheel_radius: f64 = escort("wheel_radius"),
        /// Wheel spin inertia (kg m^2).
        pub wheel_inertia: f64 = escort("wheel_inertia"),
        /// Front share of the brake torque, in `[0, 1]`.
        pub brake_split_front: f64 = escort("brake_split_front"),
        /// Front share of the engine torque, in `[0, 1]`.
        pub engine_split_front: f64 = escort("engine_split_front"),
        /// Lowest steering angle (rad).
        pub steering_min: f64 = escort("steering_min"),
        /// Highest steering angle (rad).
        pub steering_max: f64 = escort("steering_max"),
        /// Lowest steering rate (rad/s).
        pub steering_rate_min: f64 = escort("steering_rate_min"),
        /// Highest steering rate (rad/s).
        pub steering_rate_max: f64 = escort("steering_rate_max"),
        /// Lowest speed (m/s).
        pub speed_min: f64 = escort("speed_min"),
        /// Highest speed (m/s).
        pub speed_max: f64 = escort("speed_max"),
        /// Speed above which the engine power limits the acceleration (m/s).
        pub speed_switch: f64 = escort("speed_switch"),
        /// Highest acceleration (m/s^2).
        pub acceleration_max: f64 = escort("acceleration_max"),
        /// Reject states and inputs beyond the limits instead of clipping.
        pub strict: bool = false,
    }
}

impl crate::models::params::FromParams for SingleTrackPacejka {
    type Params = SingleTrackPacejkaParams;
    fn from_params(p: &SingleTrackPacejkaParams) -> Result<Self> {
        let (st, lo) = super::single_track::limits_of!(p);
        Self::new(
            p.mass,
            p.yaw_inertia,
            p.lf,
            p.lr,
            p.h_cg,
            p.wheel_radius,
            p.wheel_inertia,
            p.brake_split_front,
            p.engine_split_front,
            st,
            lo,
            MagicFormulaTire::COMMONROAD,
            p.strict,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    #[test]
    fn straight_rolling_and_jacobians() {
        let m = SingleTrackPacejka::commonroad("bmw_320i").unwrap();
        // Free rolling straight ahead: wheels at v / R_w, no slip, no force; speed stays.
        let v = 15.0;
        let w = v / 0.344;
        let x0 = [0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, w, w];
        let x = simulate(&m, Integrator::Rk4, &x0, &[0.0, 0.0], 0.001, 1000);
        // The tire's horizontal shift p_hx1 gives a small rolling force: v changes little.
        assert!((x[3] - v).abs() < 0.5, "{}", x[3]);
        assert!(x[1].abs() < 0.1 && (x[0] - v).abs() < 0.5, "{x:?}");
        assert!(SingleTrackPacejka::commonroad("trabant").is_err());
        let mut r = Lcg(5);
        for _ in 0..10 {
            let mut x = r.vec(9, -0.3, 0.3);
            x[3] = r.uniform(2.0, 20.0);
            x[7] = x[3] / 0.344 * r.uniform(0.9, 1.1);
            x[8] = x[3] / 0.344 * r.uniform(0.9, 1.1);
            check_jacobians(&m, &x, &r.vec(2, -0.3, 2.0), &[0.0, 0.0], 1e-3, 1e-5);
        }
    }
}
