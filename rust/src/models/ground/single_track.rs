//! Single-track (bicycle) car models in the state and input layout of the CommonRoad
//! vehicle models (M. Althoff, M. Koschi, S. Manzinger, "CommonRoad: Composable
//! benchmarks for motion planning on roads", IV 2017; "CommonRoad: Vehicle Models",
//! documentation of `commonroad-vehicle-models`, version 2020a), so that states and
//! inputs move unchanged between the two libraries.
//!
//! - [`KinematicSingleTrack`] (CommonRoad "KS", reference point the rear axle): state
//!   `[x, y, delta, v, psi]`, inputs `[delta_dot, a_long]`;
//!   `xdot = v cos psi`, `ydot = v sin psi`, `deltadot = delta_dot`, `vdot = a_long`,
//!   `psidot = v tan(delta) / l`, `l = l_f + l_r`.
//! - [`SingleTrack`] (CommonRoad "ST", reference point the centre of mass): state
//!   `[x, y, delta, v, psi, psi_dot, beta]`, same inputs. Linear tires with normalized
//!   cornering stiffness `C_S` (1/rad) and friction `mu`; the axle loads include the
//!   longitudinal load transfer `m a h / l`. Newton–Euler in the body frame with lateral
//!   tire forces `F_f = mu C_Sf F_zf alpha_f`, `F_r = mu C_Sr F_zr alpha_r`,
//!   `alpha_f = delta - beta - l_f psi_dot / v`, `alpha_r = -beta + l_r psi_dot / v`,
//!   `F_zf = m (g l_r - a h) / l`, `F_zr = m (g l_f + a h) / l`, gives
//!   `I psi_ddot = l_f F_f - l_r F_r` and `m v (beta_dot + psi_dot) = F_f + F_r`, which
//!   is CommonRoad's eq. (with small-angle tire forces). Course slides print the
//!   rear-axle forces outside `1/m` and `J = 1/((a+b)^2/4 m)`
//!   (docs/theory/errata.md#ground-vehicle-dynamics): here the forces are all inside `1/m` and the
//!   inertia is a parameter (`m ((a+b)/2)^2` is a usual approximation when unknown).
//!   Below `|v| < 0.1` m/s the model switches, as CommonRoad does, to the kinematic
//!   model about the centre of mass with `beta = atan(tan(delta) l_r / l)` (its
//!   derivatives give `beta_dot` and `psi_ddot`).
//!
//! Both apply CommonRoad's input constraints inside the right-hand side: the steering
//! rate is clipped to `[v_delta_min, v_delta_max]` and set to zero at the steering
//! limits `[delta_min, delta_max]`; the acceleration is clipped to `[-a_max, a_lim]`
//! with `a_lim = a_max v_switch / v` above `v_switch`, and zero at the speed limits.
//! With `strict = true` a state whose steering angle lies beyond its limits, or an input
//! outside its bounds, is an error instead.
//!
//! Optional resistance forces of the car (default 0, so that the CommonRoad equations
//! hold exactly): air drag `k_air v |v|` (`k_air = rho c_d A / 2`, kg/m) and rolling
//! resistance `c_rr m g tanh(v / 0.01)`, subtracted from `m vdot`.
//!
//! Disturbance `e = [e_delta_dot, e_a]`: noise on both inputs, added before the step
//! (and before the constraints).

use crate::error::{check_positive, Error, Result};
use crate::lanes::{F64x8, LANES};
use crate::model::Model;
use crate::models::names;
use crate::scalar::{Arith, Real};

/// Gravity used by CommonRoad's single-track model (m/s^2).
pub const GRAVITY: f64 = 9.81;
/// Speed below which [`SingleTrack`] uses the kinematic model (m/s), as CommonRoad.
pub const KINEMATIC_SWITCH: f64 = 0.1;

/// Steering limits (CommonRoad `p.steering`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteeringLimits {
    /// Minimum steering angle (rad).
    pub min: f64,
    /// Maximum steering angle (rad).
    pub max: f64,
    /// Minimum steering rate (rad/s).
    pub v_min: f64,
    /// Maximum steering rate (rad/s).
    pub v_max: f64,
}

/// Longitudinal limits (CommonRoad `p.longitudinal`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LongitudinalLimits {
    /// Minimum speed (m/s).
    pub v_min: f64,
    /// Maximum speed (m/s).
    pub v_max: f64,
    /// Speed above which the engine power limits the acceleration (m/s).
    pub v_switch: f64,
    /// Maximum absolute acceleration (m/s^2).
    pub a_max: f64,
}

impl SteeringLimits {
    /// Checked limits: `min < max`, `v_min < v_max`, all finite.
    pub fn new(min: f64, max: f64, v_min: f64, v_max: f64) -> Result<Self> {
        for (n, v) in [
            ("steering_min", min),
            ("steering_max", max),
            ("steering_rate_min", v_min),
            ("steering_rate_max", v_max),
        ] {
            if !v.is_finite() {
                return Err(Error::invalid(
                    n,
                    format!("expected a finite value, got {v}"),
                ));
            }
        }
        if min >= max {
            return Err(Error::invalid(
                "steering_max",
                format!("expected steering_max > steering_min = {min}, got {max}"),
            ));
        }
        if v_min >= v_max {
            return Err(Error::invalid(
                "steering_rate_max",
                format!("expected steering_rate_max > steering_rate_min = {v_min}, got {v_max}"),
            ));
        }
        Ok(Self {
            min,
            max,
            v_min,
            v_max,
        })
    }

    /// CommonRoad's `steering_constraints(delta, delta_dot)`.
    #[inline]
    pub fn apply<T: Real>(&self, delta: T, rate: T) -> T {
        let (d, r) = (delta.re(), rate.re());
        if (d <= self.min && r <= 0.0) || (d >= self.max && r >= 0.0) {
            T::c(0.0)
        } else if r <= self.v_min {
            T::c(self.v_min)
        } else if r >= self.v_max {
            T::c(self.v_max)
        } else {
            rate
        }
    }

    fn check_state(&self, delta: f64) -> Result<()> {
        if delta < self.min || delta > self.max {
            return Err(Error::invalid(
                "x[2] (delta)",
                format!(
                    "strict mode: expected the steering angle delta = x[2] in [{}, {}], got {delta}",
                    self.min, self.max
                ),
            ));
        }
        Ok(())
    }

    fn check_input(&self, rate: f64) -> Result<()> {
        if rate < self.v_min || rate > self.v_max {
            return Err(Error::invalid(
                "u[0] (delta_dot)",
                format!(
                    "strict mode: expected the steering rate delta_dot = u[0] in [{}, {}], got {rate}",
                    self.v_min, self.v_max
                ),
            ));
        }
        Ok(())
    }
}

impl LongitudinalLimits {
    /// Checked limits: `v_min < v_max`, `v_switch > 0`, `a_max > 0`.
    pub fn new(v_min: f64, v_max: f64, v_switch: f64, a_max: f64) -> Result<Self> {
        for (n, v) in [("speed_min", v_min), ("speed_max", v_max)] {
            if !v.is_finite() {
                return Err(Error::invalid(
                    n,
                    format!("expected a finite value, got {v}"),
                ));
            }
        }
        if v_min >= v_max {
            return Err(Error::invalid(
                "speed_max",
                format!("expected speed_max > speed_min = {v_min}, got {v_max}"),
            ));
        }
        check_positive("speed_switch", v_switch)?;
        check_positive("acceleration_max", a_max)?;
        Ok(Self {
            v_min,
            v_max,
            v_switch,
            a_max,
        })
    }

    /// CommonRoad's `acceleration_constraints(v, a)`.
    #[inline]
    pub fn apply<T: Real>(&self, v: T, a: T) -> T {
        let (vr, ar) = (v.re(), a.re());
        let pos_limit_is_v = vr > self.v_switch;
        let pos_limit = if pos_limit_is_v {
            self.a_max * self.v_switch / vr
        } else {
            self.a_max
        };
        if (vr <= self.v_min && ar <= 0.0) || (vr >= self.v_max && ar >= 0.0) {
            T::c(0.0)
        } else if ar <= -self.a_max {
            T::c(-self.a_max)
        } else if ar >= pos_limit {
            if pos_limit_is_v {
                T::c(self.a_max * self.v_switch) / v
            } else {
                T::c(self.a_max)
            }
        } else {
            a
        }
    }

    fn check_input(&self, a: f64) -> Result<()> {
        if a.abs() > self.a_max {
            return Err(Error::invalid(
                "u[1] (a_long)",
                format!(
                    "strict mode: expected the acceleration a_long = u[1] within +-{}, got {a}",
                    self.a_max
                ),
            ));
        }
        Ok(())
    }
}

/// CommonRoad's kinematic single-track model ("KS"), reference point the rear axle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicSingleTrack {
    /// Wheelbase `l = l_f + l_r` (m).
    pub wheelbase: f64,
    /// Steering limits.
    pub steering: SteeringLimits,
    /// Longitudinal limits.
    pub longitudinal: LongitudinalLimits,
    /// Reject states/inputs beyond the limits instead of clipping.
    pub strict: bool,
}

impl KinematicSingleTrack {
    /// A checked model.
    pub fn new(
        wheelbase: f64,
        steering: SteeringLimits,
        longitudinal: LongitudinalLimits,
        strict: bool,
    ) -> Result<Self> {
        check_positive("wheelbase", wheelbase)?;
        Ok(Self {
            wheelbase,
            steering,
            longitudinal,
            strict,
        })
    }
}

/// `tanh z` that stays finite for duals at large `|z|` (`(1 - t) / (1 + t)`,
/// `t = exp(-2 |z|)`).
#[inline]
pub(crate) fn tanh<T: Real>(z: T) -> T {
    if z.re() >= 0.0 {
        let t = Arith::exp(z * T::c(-2.0));
        (T::c(1.0) - t) / (T::c(1.0) + t)
    } else {
        let t = Arith::exp(z * T::c(2.0));
        (t - T::c(1.0)) / (T::c(1.0) + t)
    }
}

#[inline]
fn atan<T: Arith>(v: T) -> T {
    v.atan2(T::c(1.0))
}

impl Model for KinematicSingleTrack {
    fn name(&self) -> &'static str {
        "kinematic_single_track"
    }
    fn nx(&self) -> usize {
        5
    }
    fn nu(&self) -> usize {
        2
    }
    fn ne(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "delta", "v", "psi"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["delta_dot", "a_long"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_delta_dot", "e_a"])
    }
    fn rhs<T: Real>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let u0 = self.steering.apply(x[2], u[0]);
        let u1 = self.longitudinal.apply(x[3], u[1]);
        let (s, c) = Arith::sincos(x[4]);
        xdot[0] = x[3] * c;
        xdot[1] = x[3] * s;
        xdot[2] = u0;
        xdot[3] = u1;
        xdot[4] = x[3] / T::c(self.wheelbase) * Arith::tan(x[2]);
    }
    fn perturb<T: Real>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        if self.strict {
            self.steering.check_state(x[2])?;
        }
        Ok(())
    }
    fn check_input(&self, u: &[f64]) -> Result<()> {
        if self.strict {
            self.steering.check_input(u[0])?;
            self.longitudinal.check_input(u[1])?;
        }
        Ok(())
    }
}

/// CommonRoad's single-track model ("ST") with linear tires, reference point the
/// centre of mass, plus optional air and rolling resistance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleTrack {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Yaw inertia about the centre of mass `I_z` (kg m^2).
    pub yaw_inertia: f64,
    /// Centre of mass to front axle `l_f` (CommonRoad `a`, m).
    pub lf: f64,
    /// Centre of mass to rear axle `l_r` (CommonRoad `b`, m).
    pub lr: f64,
    /// Height of the centre of mass `h` (m).
    pub h_cg: f64,
    /// Friction coefficient `mu`.
    pub friction: f64,
    /// Normalized cornering stiffness of the front tires `C_Sf` (1/rad).
    pub cs_front: f64,
    /// Normalized cornering stiffness of the rear tires `C_Sr` (1/rad).
    pub cs_rear: f64,
    /// Steering limits.
    pub steering: SteeringLimits,
    /// Longitudinal limits.
    pub longitudinal: LongitudinalLimits,
    /// Air-drag coefficient `k_air = rho c_d A / 2` (kg/m).
    pub air_drag: f64,
    /// Rolling-resistance coefficient `c_rr`.
    pub rolling_resistance: f64,
    /// Reject states/inputs beyond the limits instead of clipping.
    pub strict: bool,
}

impl SingleTrack {
    /// A checked model.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mass: f64,
        yaw_inertia: f64,
        lf: f64,
        lr: f64,
        h_cg: f64,
        friction: f64,
        cs_front: f64,
        cs_rear: f64,
        steering: SteeringLimits,
        longitudinal: LongitudinalLimits,
        air_drag: f64,
        rolling_resistance: f64,
        strict: bool,
    ) -> Result<Self> {
        check_positive("mass", mass)?;
        check_positive("yaw_inertia", yaw_inertia)?;
        check_positive("lf", lf)?;
        check_positive("lr", lr)?;
        check_positive("friction", friction)?;
        check_positive("cornering_stiffness_front", cs_front)?;
        check_positive("cornering_stiffness_rear", cs_rear)?;
        for (n, v) in [
            ("h_cg", h_cg),
            ("air_drag", air_drag),
            ("rolling_resistance", rolling_resistance),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    n,
                    format!("expected a finite value >= 0, got {v}"),
                ));
            }
        }
        Ok(Self {
            mass,
            yaw_inertia,
            lf,
            lr,
            h_cg,
            friction,
            cs_front,
            cs_rear,
            steering,
            longitudinal,
            air_drag,
            rolling_resistance,
            strict,
        })
    }

    /// The dynamic branch (`|v| >= 0.1`) of CommonRoad's single-track model after the
    /// input constraints (`u0`, `u1`), branch-free: used for one state and for 8 lanes.
    #[inline(always)]
    fn dynamic<T: Arith>(&self, x: &[T], u0: T, u1: T, f: &mut [T]) {
        let c = T::c;
        let lf = c(self.lf);
        let lr = c(self.lr);
        let g = c(GRAVITY);
        let h = c(self.h_cg);
        let csf = c(self.cs_front);
        let csr = c(self.cs_rear);
        let (s, co) = (x[6] + x[4]).sincos();
        f[0] = x[3] * co;
        f[1] = x[3] * s;
        f[2] = u0;
        f[3] = u1;
        f[4] = x[5];
        let front = g * lr - u1 * h;
        let rear = g * lf + u1 * h;
        // CommonRoad's expressions with the constant factors folded and one division by
        // v: mu m / (v I l) = k1 / v, mu / (v^2 l) = k2 / v^2 (equal to rounding).
        let l = self.lf + self.lr;
        let k1 = c(self.friction * self.mass / (self.yaw_inertia * l));
        let k2 = c(self.friction / l);
        let inv_v = c(1.0) / x[3];
        f[5] = -k1 * inv_v * (lf * lf * csf * front + lr * lr * csr * rear) * x[5]
            + k1 * (lr * csr * rear - lf * csf * front) * x[6]
            + k1 * lf * csf * front * x[2];
        f[6] = (k2 * inv_v * inv_v * (csr * rear * lr - csf * front * lf) - c(1.0)) * x[5]
            - k2 * inv_v * (csr * rear + csf * front) * x[6]
            + k2 * inv_v * (csf * front) * x[2];
    }

    /// Understeer gradient `K = m / l (l_r / C_f - l_f / C_r)` (rad s^2/m) of the linear
    /// tires at zero acceleration, with axle cornering stiffnesses
    /// `C_f = mu C_Sf m g l_r / l`, `C_r = mu C_Sr m g l_f / l` (N/rad): steady-state
    /// cornering at speed `v` and radius `R` needs `delta = l / R + K v^2 / R`.
    pub fn understeer_gradient(&self) -> f64 {
        let l = self.lf + self.lr;
        let m = self.mass;
        let cf = self.friction * self.cs_front * m * GRAVITY * self.lr / l;
        let cr = self.friction * self.cs_rear * m * GRAVITY * self.lf / l;
        m / l * (self.lr / cf - self.lf / cr)
    }

    /// Resistance deceleration `(k_air v |v| + c_rr m g tanh(v / 0.01)) / m`.
    #[inline]
    fn resistance<T: Real>(&self, v: T) -> T {
        let mut r = T::c(0.0);
        if self.air_drag != 0.0 {
            let av = if v.re() < 0.0 { -v } else { v };
            r += T::c(self.air_drag / self.mass) * v * av;
        }
        if self.rolling_resistance != 0.0 {
            r += T::c(self.rolling_resistance * GRAVITY) * tanh(v * T::c(100.0));
        }
        r
    }
}

impl Model for SingleTrack {
    fn name(&self) -> &'static str {
        "single_track"
    }
    fn nx(&self) -> usize {
        7
    }
    fn nu(&self) -> usize {
        2
    }
    fn ne(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "delta", "v", "psi", "psi_dot", "beta"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["delta_dot", "a_long"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_delta_dot", "e_a"])
    }
    /// Rollouts run 8 cars at a time: the constraints lane by lane, then the dynamic
    /// branch on vectors when every lane is above the kinematic switch and there are no
    /// resistance terms; otherwise lane by lane.
    const SIMD: bool = true;
    // Always inlined: compiled into the dispatched rollout kernel (`crate::simd_dispatch`).
    #[inline(always)]
    fn rhs_lanes<const F: bool>(
        &self,
        x: &[F64x8<F>],
        u: &[F64x8<F>],
        e: &[F64x8<F>],
        f: &mut [F64x8<F>],
    ) {
        let all_dynamic = x[3].0.iter().all(|v| v.abs() >= KINEMATIC_SWITCH);
        if all_dynamic && self.air_drag == 0.0 && self.rolling_resistance == 0.0 {
            let (mut u0, mut u1) = (F64x8::<F>::splat(0.0), F64x8::<F>::splat(0.0));
            for l in 0..LANES {
                u0.0[l] = self.steering.apply(x[2].0[l], u[0].0[l]);
                u1.0[l] = self.longitudinal.apply(x[3].0[l], u[1].0[l]);
            }
            self.dynamic(x, u0, u1, f);
            return;
        }
        let (mut xl, mut ul, mut fl) = ([0.0; 7], [0.0; 2], [0.0; 7]);
        for l in 0..LANES {
            for i in 0..7 {
                xl[i] = x[i].0[l];
            }
            ul[0] = u[0].0[l];
            ul[1] = u[1].0[l];
            self.rhs(&xl, &ul, &[e[0].0[l], e[1].0[l]], &mut fl);
            for i in 0..7 {
                f[i].0[l] = fl[i];
            }
        }
    }
    #[inline(always)]
    fn perturb_lanes<const F: bool>(
        &self,
        _x: &mut [F64x8<F>],
        u: &mut [F64x8<F>],
        e: &[F64x8<F>],
    ) {
        u[0] += e[0];
        u[1] += e[1];
    }
    fn rhs<T: Real>(&self, x: &[T], u: &[T], _e: &[T], f: &mut [T]) {
        let c = T::c;
        let u0 = self.steering.apply(x[2], u[0]);
        let u1 = self.longitudinal.apply(x[3], u[1]);
        let lr = c(self.lr);
        let lwb = c(self.lf + self.lr);
        if x[3].re().abs() < KINEMATIC_SWITCH {
            // Kinematic model about the centre of mass (CommonRoad vehicle_dynamics_ks_cog).
            let tan_d = Arith::tan(x[2]);
            let beta = atan(tan_d * lr / lwb);
            let (sb, cb) = Arith::sincos(beta + x[4]);
            let cos_beta = Arith::cos(beta);
            f[0] = x[3] * cb;
            f[1] = x[3] * sb;
            f[2] = u0;
            f[3] = u1;
            f[4] = x[3] * cos_beta * tan_d / lwb;
            let cd = Arith::cos(x[2]);
            let t2 = tan_d * tan_d * lr / lwb;
            let d_beta = (lr * u0) / (lwb * (cd * cd) * (c(1.0) + t2 * t2));
            let (s6, c6) = Arith::sincos(x[6]);
            let dd_psi = c(1.0) / lwb
                * (u1 * c6 * tan_d - x[3] * s6 * d_beta * tan_d + x[3] * c6 * u0 / (cd * cd));
            f[5] = dd_psi;
            f[6] = d_beta;
        } else {
            self.dynamic(x, u0, u1, f);
        }
        if self.air_drag != 0.0 || self.rolling_resistance != 0.0 {
            f[3] -= self.resistance(x[3]);
        }
    }
    fn perturb<T: Real>(&self, _x: &mut [T], u: &mut [T], e: &[T]) {
        u[0] += e[0];
        u[1] += e[1];
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        if self.strict {
            self.steering.check_state(x[2])?;
        }
        Ok(())
    }
    fn check_input(&self, u: &[f64]) -> Result<()> {
        if self.strict {
            self.steering.check_input(u[0])?;
            self.longitudinal.check_input(u[1])?;
        }
        Ok(())
    }
}

/// CommonRoad's cars 1-3, by the names of their shipped presets.
pub const COMMONROAD_CARS: [&str; 3] = ["ford_escort", "bmw_320i", "vw_vanagon"];

fn commonroad_name(name: &str) -> Result<&str> {
    COMMONROAD_CARS
        .iter()
        .find(|c| **c == name)
        .copied()
        .ok_or_else(|| Error::invalid("name", format!("unknown CommonRoad car {name:?}")))
}

impl SingleTrack {
    /// One of CommonRoad's cars by name (`"ford_escort"`, `"bmw_320i"`, `"vw_vanagon"`):
    /// CommonRoad's parameter sets 1-3 (commonroad-vehicle-models 3.0,
    /// `parameters_vehicle1/2/3`), read from the shipped presets of these names.
    pub fn commonroad(name: &str) -> Result<Self> {
        crate::models::presets::model("single_track", commonroad_name(name)?)
    }
}

impl KinematicSingleTrack {
    /// One of CommonRoad's cars by name.
    pub fn commonroad(name: &str) -> Result<Self> {
        let s = SingleTrack::commonroad(name)?;
        Self::new(s.lf + s.lr, s.steering, s.longitudinal, false)
    }
}

/// A number of CommonRoad's vehicle 1 (Ford Escort), from the shipped `ford_escort` preset.
fn escort(key: &str) -> f64 {
    crate::models::presets::number("ford_escort", key)
}

/// The limits of a parameter set (the same eight fields in each single-track model).
macro_rules! limits_of {
    ($p:expr) => {
        (
            SteeringLimits::new(
                $p.steering_min,
                $p.steering_max,
                $p.steering_rate_min,
                $p.steering_rate_max,
            )?,
            LongitudinalLimits::new(
                $p.speed_min,
                $p.speed_max,
                $p.speed_switch,
                $p.acceleration_max,
            )?,
        )
    };
}
pub(crate) use limits_of;

crate::models::params::param_set! {
    /// Parameters of [`KinematicSingleTrack`]. Defaults: CommonRoad vehicle 1 (Ford Escort;
    /// Althoff, "CommonRoad: Vehicle Models (2020a)"), wheelbase `l_f + l_r`, read from the
    /// shipped `ford_escort` preset.
    pub struct KinematicSingleTrackParams {
        /// Wheelbase (m).
        pub wheelbase: f64 = escort("lf") + escort("lr"),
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

impl crate::models::params::FromParams for KinematicSingleTrack {
    type Params = KinematicSingleTrackParams;
    fn from_params(p: &KinematicSingleTrackParams) -> Result<Self> {
        let (st, lo) = limits_of!(p);
        Self::new(p.wheelbase, st, lo, p.strict)
    }
}

crate::models::params::param_set! {
    /// Parameters of [`SingleTrack`]. Defaults: CommonRoad vehicle 1 (Ford Escort; Althoff,
    /// "CommonRoad: Vehicle Models (2020a)", commonroad-vehicle-models 3.0
    /// `parameters_vehicle1`), read from the shipped `ford_escort` preset; no air drag or
    /// rolling resistance.
    pub struct SingleTrackParams {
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
        /// Friction coefficient `mu = p_dy1`.
        pub friction: f64 = escort("friction"),
        /// Normalized cornering stiffness of the front tires (1/rad).
        pub cornering_stiffness_front: f64 = escort("cornering_stiffness_front"),
        /// Normalized cornering stiffness of the rear tires (1/rad).
        pub cornering_stiffness_rear: f64 = escort("cornering_stiffness_rear"),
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
        /// Air-drag coefficient `k_air = rho c_d A / 2` (kg/m).
        pub air_drag: f64 = 0.0,
        /// Rolling-resistance coefficient `c_rr`.
        pub rolling_resistance: f64 = 0.0,
        /// Reject states and inputs beyond the limits instead of clipping.
        pub strict: bool = false,
    }
}

impl crate::models::params::FromParams for SingleTrack {
    type Params = SingleTrackParams;
    fn from_params(p: &SingleTrackParams) -> Result<Self> {
        let (st, lo) = limits_of!(p);
        Self::new(
            p.mass,
            p.yaw_inertia,
            p.lf,
            p.lr,
            p.h_cg,
            p.friction,
            p.cornering_stiffness_front,
            p.cornering_stiffness_rear,
            st,
            lo,
            p.air_drag,
            p.rolling_resistance,
            p.strict,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::testing::{check_jacobians, simulate, Lcg};

    fn rhs<M: Model>(m: &M, x: &[f64], u: &[f64]) -> Vec<f64> {
        let mut f = vec![0.0; m.nx()];
        m.rhs(x, u, &vec![0.0; m.ne()], &mut f);
        f
    }

    #[test]
    fn constraints_as_commonroad() {
        let s = SteeringLimits::new(-0.9, 0.9, -0.4, 0.4).unwrap();
        assert_eq!(s.apply(0.95, 0.1), 0.0);
        assert_eq!(s.apply(0.95, -0.1), -0.1);
        assert_eq!(s.apply(-0.9, -0.1), 0.0);
        assert_eq!(s.apply(0.0, 1.0), 0.4);
        assert_eq!(s.apply(0.0, -1.0), -0.4);
        let l = LongitudinalLimits::new(-13.9, 45.8, 4.755, 11.5).unwrap();
        assert_eq!(l.apply(10.0, 20.0), 11.5 * 4.755 / 10.0);
        assert_eq!(l.apply(1.0, 20.0), 11.5);
        assert_eq!(l.apply(1.0, -20.0), -11.5);
        assert_eq!(l.apply(46.0, 1.0), 0.0);
        assert_eq!(l.apply(-14.0, -1.0), 0.0);
        assert_eq!(l.apply(3.0, 2.0), 2.0);
        assert!(SteeringLimits::new(1.0, -1.0, -0.4, 0.4).is_err());
        assert!(LongitudinalLimits::new(0.0, 1.0, 1.0, -1.0).is_err());
    }

    #[test]
    fn steady_state_cornering_understeer_gradient() {
        // Hold a constant steering angle at constant speed: the linear-tire model settles
        // on the radius R = v / psi_dot with delta = l / R + K v^2 / R (closed form).
        for (name, rear_factor) in [
            ("ford_escort", 1.0),
            ("bmw_320i", 1.0),
            ("vw_vanagon", 1.0),
            ("ford_escort", 1.4),
            ("bmw_320i", 0.8),
        ] {
            let mut m = SingleTrack::commonroad(name).unwrap();
            // CommonRoad's cars are neutral (equal C_S front and rear): vary the rear too.
            m.cs_rear *= rear_factor;
            let k = m.understeer_gradient();
            let l = m.lf + m.lr;
            let (v, delta) = (15.0, 0.02);
            let x0 = [0.0, 0.0, delta, v, 0.0, 0.0, 0.0];
            let x = simulate(&m, Integrator::Rk4, &x0, &[0.0, 0.0], 1e-3, 20_000);
            let r = x[3] / x[5];
            let want = l / r + k * v * v / r;
            assert!(
                (delta - want).abs() < 1e-9,
                "{name}: delta {delta} vs closed form {want}"
            );
            // Steady yaw rate: psi_dot = v delta / (l + K v^2).
            assert!((x[5] - v * delta / (l + k * v * v)).abs() < 1e-10);
        }
    }

    #[test]
    fn low_speed_switch_and_kinematic() {
        let m = SingleTrack::commonroad("bmw_320i").unwrap();
        let ks = KinematicSingleTrack::commonroad("bmw_320i").unwrap();
        let f = rhs(&ks, &[0.0, 0.0, 0.1, 5.0, 0.3], &[0.0, 0.0]);
        assert!((f[4] - 5.0 * 0.1f64.tan() / ks.wheelbase).abs() < 1e-15);
        // At low speed the ST model moves the centre of mass along psi + beta_kin.
        let d: f64 = 0.2;
        let beta = (d.tan() * m.lr / (m.lf + m.lr)).atan();
        let f = rhs(&m, &[0.0, 0.0, d, 0.05, 0.0, 0.0, beta], &[0.0, 0.0]);
        assert!((f[0] - 0.05 * beta.cos()).abs() < 1e-15);
        assert!((f[1] - 0.05 * beta.sin()).abs() < 1e-15);
        assert_eq!(f[6], 0.0);
    }

    #[test]
    fn resistance_terms() {
        let mut m = SingleTrack::commonroad("ford_escort").unwrap();
        m.air_drag = 0.4;
        m.rolling_resistance = 0.015;
        let f = rhs(&m, &[0.0, 0.0, 0.0, 20.0, 0.0, 0.0, 0.0], &[0.0, 0.0]);
        let want = -(0.4 * 400.0 / m.mass + 0.015 * GRAVITY * (2000.0f64).tanh());
        assert!((f[3] - want).abs() < 1e-14);
    }

    #[test]
    fn strict_mode() {
        let mut m = SingleTrack::commonroad("ford_escort").unwrap();
        assert!(m.check_state(&[0.0, 0.0, 1.0, 5.0, 0.0, 0.0, 0.0]).is_ok());
        m.strict = true;
        assert!(m.check_state(&[0.0, 0.0, 1.0, 5.0, 0.0, 0.0, 0.0]).is_err());
        assert!(m.check_input(&[0.5, 0.0]).is_err());
        assert!(m.check_input(&[0.1, 12.0]).is_err());
        assert!(m.check_input(&[0.1, 1.0]).is_ok());
        let mut k = KinematicSingleTrack::commonroad("vw_vanagon").unwrap();
        k.strict = true;
        assert!(k.check_state(&[0.0, 0.0, -1.1, 5.0, 0.0]).is_err());
        assert!(SingleTrack::commonroad("trabant").is_err());
        let s = m.steering;
        let l = m.longitudinal;
        assert!(
            SingleTrack::new(-1.0, 1.0, 1.0, 1.0, 0.5, 1.0, 20.0, 20.0, s, l, 0.0, 0.0, false)
                .is_err()
        );
        assert!(
            SingleTrack::new(1.0, 1.0, 1.0, 1.0, 0.5, 1.0, 0.0, 20.0, s, l, 0.0, 0.0, false)
                .is_err()
        );
        assert!(KinematicSingleTrack::new(0.0, s, l, false).is_err());
    }

    #[test]
    fn lanes_match_scalar() {
        let m = SingleTrack::commonroad("vw_vanagon").unwrap();
        let mut r = Lcg(4);
        for mixed in [false, true] {
            let mut xs = vec![r.vec(7, -0.5, 0.5); LANES];
            let mut us = [[0.0; 2]; LANES];
            for (l, x) in xs.iter_mut().enumerate() {
                *x = r.vec(7, -0.9, 0.9);
                x[3] = r.uniform(-10.0, 40.0);
                if mixed && l == 3 {
                    x[3] = 0.05;
                }
                us[l] = [r.uniform(-0.6, 0.6), r.uniform(-14.0, 14.0)];
            }
            let xl: Vec<F64x8> = (0..7)
                .map(|i| F64x8(std::array::from_fn(|l| xs[l][i])))
                .collect();
            let ul: Vec<F64x8> = (0..2)
                .map(|i| F64x8(std::array::from_fn(|l| us[l][i])))
                .collect();
            let el = [F64x8::splat(0.0); 2];
            let mut fl = [F64x8::splat(0.0); 7];
            m.rhs_lanes(&xl, &ul, &el, &mut fl);
            for l in 0..LANES {
                let f = rhs(&m, &xs[l], &us[l]);
                for i in 0..7 {
                    assert!(
                        (fl[i].0[l] - f[i]).abs() <= 1e-14 * (1.0 + f[i].abs()),
                        "lane {l} component {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn jacobians() {
        let m = SingleTrack::commonroad("bmw_320i").unwrap();
        let k = KinematicSingleTrack::commonroad("bmw_320i").unwrap();
        let mut r = Lcg(11);
        for _ in 0..20 {
            let mut x = r.vec(7, -0.5, 0.5);
            x[3] = r.uniform(1.0, 20.0);
            let u = r.vec(2, -0.3, 3.0);
            check_jacobians(&m, &x, &u, &[0.0, 0.0], 0.01, 1e-5);
            check_jacobians(&k, &x[..5], &u, &[0.0, 0.0], 0.01, 1e-5);
            // Low-speed branch (away from the switch).
            x[3] = r.uniform(-0.05, 0.05);
            check_jacobians(&m, &x, &u, &[0.0, 0.0], 1e-4, 1e-5);
        }
    }
}
