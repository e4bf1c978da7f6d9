//! Differential-drive dynamics with wheel forces (docs/models/ground.md, "Differential
//! drive with wheel forces"; Siciliano et al. 2009, §11.4).
//!
//! - state `[x, y, th, v, w]`: pose of the axle midpoint and the body-frame velocities
//!   (forward speed `v` of the axle midpoint, yaw rate `w`); the wheels do not slip
//!   sideways, so the axle midpoint has no lateral velocity;
//! - inputs `[F_r, F_l]`: longitudinal wheel forces (N), right wheel first as
//!   [`crate::models::DiffDrive`]; with a `wheel_radius` the inputs are wheel torques
//!   `[tau_r, tau_l]` (N m) and `F = tau / r`;
//! - disturbance `e = [e_F, e_M]`: a force along the body x axis and a yaw moment, inside
//!   the dynamics;
//! - parameters: mass `m`, yaw inertia `I` about the centre of mass, track `d` (wheel to
//!   wheel), offset `c` of the centre of mass ahead of the axle, linear rolling resistance
//!   `k` (N s/m per wheel, force `-k v_wheel` on each wheel).
//!
//! Newton–Euler in the body frame (the equations of course slides have misplaced terms, see
//! docs/theory/errata.md#ground-vehicle-dynamics). The centre of mass at `c` ahead of the axle moves with `(v, c w)`; its
//! acceleration in the body frame is `(vdot - c w^2, c wdot + v w)`. With the lateral
//! constraint force `F_y` at the axle and `F = F_r + F_l - 2 k v + e_F`,
//! `M = (F_r - F_l - k d w) d/2 + e_M`:
//! `m (vdot - c w^2) = F`, `m (c wdot + v w) = F_y`, `I wdot = M - c F_y`, so
//! `vdot = c w^2 + F / m`, `wdot = (M - m c v w) / (I + m c^2)`;
//! `xdot = v cos th`, `ydot = v sin th`, `thdot = w`.

use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Arith;

/// Differential drive with mass, yaw inertia and wheel forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffDriveDynamics {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Yaw inertia about the centre of mass `I` (kg m^2).
    pub yaw_inertia: f64,
    /// Track `d` (m), wheel to wheel.
    pub track: f64,
    /// Offset `c` of the centre of mass ahead of the axle (m).
    pub com_offset: f64,
    /// Linear rolling resistance `k` per wheel (N s/m).
    pub rolling_resistance: f64,
    /// Wheel radius (m) when the inputs are torques, `None` for forces.
    pub wheel_radius: Option<f64>,
}

impl DiffDriveDynamics {
    /// A checked model.
    pub fn new(
        mass: f64,
        yaw_inertia: f64,
        track: f64,
        com_offset: f64,
        rolling_resistance: f64,
        wheel_radius: Option<f64>,
    ) -> Result<Self> {
        check_positive("mass", mass)?;
        check_positive("yaw_inertia", yaw_inertia)?;
        check_positive("track", track)?;
        if !com_offset.is_finite() {
            return Err(Error::invalid(
                "com_offset",
                format!("expected a finite value, got {com_offset}"),
            ));
        }
        if !(rolling_resistance.is_finite() && rolling_resistance >= 0.0) {
            return Err(Error::invalid(
                "rolling_resistance",
                format!("expected a finite value >= 0, got {rolling_resistance}"),
            ));
        }
        if let Some(r) = wheel_radius {
            check_positive("wheel_radius", r)?;
        }
        Ok(Self {
            mass,
            yaw_inertia,
            track,
            com_offset,
            rolling_resistance,
            wheel_radius,
        })
    }

    #[inline(always)]
    pub(crate) fn eq_rhs<T: Arith>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let c = T::c;
        let inv_r = c(1.0 / self.wheel_radius.unwrap_or(1.0));
        let (fr, fl) = (u[0] * inv_r, u[1] * inv_r);
        let (v, w) = (x[3], x[4]);
        let k = self.rolling_resistance;
        let d = self.track;
        let f = fr + fl - c(2.0 * k) * v + e[0];
        let mz = (fr - fl) * c(0.5 * d) - c(0.5 * k * d * d) * w + e[1];
        let (s, co) = x[2].sincos();
        let cm = self.com_offset;
        xdot[0] = v * co;
        xdot[1] = v * s;
        xdot[2] = w;
        xdot[3] = c(cm) * w * w + f * c(1.0 / self.mass);
        xdot[4] =
            (mz - c(self.mass * cm) * v * w) * c(1.0 / (self.yaw_inertia + self.mass * cm * cm));
    }
    #[inline(always)]
    pub(crate) fn eq_perturb<T: Arith>(&self, _x: &mut [T], _u: &mut [T], _e: &[T]) {}
}

impl Model for DiffDriveDynamics {
    fn name(&self) -> &'static str {
        "diff_drive_dynamics"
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
        names(&["x", "y", "th", "v", "w"])
    }
    fn input_names(&self) -> Vec<String> {
        if self.wheel_radius.is_some() {
            names(&["tau_r", "tau_l"])
        } else {
            names(&["F_r", "F_l"])
        }
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_F", "e_M"])
    }
    fn velocity_states(&self) -> &[usize] {
        &[3, 4]
    }
    crate::simd_equations!(eq_rhs, eq_perturb);
}

crate::models::params::param_set! {
    /// Parameters of [`DiffDriveDynamics`]. Defaults: a 1 kg robot of yaw inertia
    /// 0.01 kg m^2 on the TurtleBot3 Burger's 0.16 m track, centre of mass on the axle, no
    /// rolling resistance, force inputs.
    pub struct DiffDriveDynamicsParams {
        /// Mass (kg).
        pub mass: f64 = 1.0,
        /// Yaw inertia about the centre of mass (kg m^2).
        pub yaw_inertia: f64 = 0.01,
        /// Track (m).
        pub track: f64 = 0.16,
        /// Centre-of-mass offset ahead of the axle (m).
        pub com_offset: f64 = 0.0,
        /// Linear rolling resistance per wheel (N s/m).
        pub rolling_resistance: f64 = 0.0,
        /// Wheel radius (m): the inputs are then wheel torques.
        pub wheel_radius: Option<f64> = None,
    }
}

impl crate::models::params::FromParams for DiffDriveDynamics {
    type Params = DiffDriveDynamicsParams;
    fn from_params(p: &DiffDriveDynamicsParams) -> Result<Self> {
        Self::new(
            p.mass,
            p.yaw_inertia,
            p.track,
            p.com_offset,
            p.rolling_resistance,
            p.wheel_radius,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::models::Unicycle;
    use crate::testing::{check_jacobians, simulate, step_f64, Lcg};

    #[test]
    fn closed_form_acceleration_and_yaw() {
        let m = DiffDriveDynamics::new(10.0, 0.5, 0.4, 0.0, 0.0, None).unwrap();
        let mut f = [0.0; 5];
        m.rhs(&[0.0, 0.0, 0.3, 1.0, 0.2], &[3.0, 1.0], &[0.0, 0.0], &mut f);
        assert!((f[3] - 4.0 / 10.0).abs() < 1e-15);
        assert!((f[4] - (3.0 - 1.0) * 0.2 / 0.5).abs() < 1e-15);
        // Constant forces from rest: v = F t / m, w = M t / I, th = M t^2 / (2 I).
        let t = 2.0;
        let x = simulate(&m, Integrator::Rk4, &[0.0; 5], &[3.0, 1.0], t / 200.0, 200);
        assert!((x[3] - 0.4 * t).abs() < 1e-12);
        assert!((x[4] - 0.8 * t).abs() < 1e-12);
        assert!((x[2] - 0.8 * t * t / 2.0).abs() < 1e-12);
        // Rolling resistance: v = (F / 2k) (1 - exp(-2 k t / m)) towards the terminal speed.
        let m = DiffDriveDynamics::new(10.0, 0.5, 0.4, 0.0, 2.0, None).unwrap();
        let x = simulate(&m, Integrator::Rk4, &[0.0; 5], &[4.0, 4.0], 0.01, 300);
        let want = 2.0 * (1.0 - (-0.4 * 3.0f64).exp());
        assert!((x[3] - want).abs() < 1e-10 && x[4].abs() < 1e-15);
        // Torques: F = tau / r.
        let m = DiffDriveDynamics::new(10.0, 0.5, 0.4, 0.0, 0.0, Some(0.1)).unwrap();
        m.rhs(&[0.0; 5], &[0.3, 0.1], &[0.0, 0.0], &mut f);
        assert!((f[3] - 0.4).abs() < 1e-15 && (f[4] - 0.8).abs() < 1e-15);
        // Offset centre of mass: steady turn needs centripetal c w^2 along x and the
        // yaw coupling m c v w.
        let m = DiffDriveDynamics::new(10.0, 0.5, 0.4, 0.1, 0.0, None).unwrap();
        m.rhs(&[0.0, 0.0, 0.0, 2.0, 1.0], &[0.0, 0.0], &[0.0, 0.0], &mut f);
        assert!((f[3] - 0.1).abs() < 1e-15);
        assert!((f[4] + 10.0 * 0.1 * 2.0 / (0.5 + 10.0 * 0.01)).abs() < 1e-14);
        assert!(DiffDriveDynamics::new(0.0, 0.5, 0.4, 0.0, 0.0, None).is_err());
        assert!(DiffDriveDynamics::new(1.0, -0.5, 0.4, 0.0, 0.0, None).is_err());
        assert!(DiffDriveDynamics::new(1.0, 0.5, 0.4, 0.0, 0.0, Some(0.0)).is_err());
    }

    #[test]
    fn reduces_to_kinematic_when_forces_track_a_speed() {
        // Stiff speed-tracking forces F = K (v_cmd - v): the pose follows the unicycle.
        let m = DiffDriveDynamics::new(5.0, 0.2, 0.3, 0.05, 0.5, None).unwrap();
        let (vc, wc) = (0.8, 0.6);
        let gain = 2000.0;
        let dt = 1e-4;
        let mut x = vec![0.0, 0.0, 0.0, vc, wc];
        let mut xu = vec![0.0, 0.0, 0.0];
        for _ in 0..20_000 {
            let (v, w) = (x[3], x[4]);
            // Force on the body: m a_cmd with a_cmd = gain (cmd - actual), split to wheels.
            let fx = m.mass * gain * (vc - v) + 2.0 * 0.5 * v - m.mass * 0.05 * w * w;
            let mz = (m.yaw_inertia + m.mass * 0.0025) * gain * (wc - w)
                + 0.5 * 0.5 * 0.09 * w
                + m.mass * 0.05 * v * w;
            let fr = 0.5 * fx + mz / 0.3;
            let fl = 0.5 * fx - mz / 0.3;
            x = step_f64(&m, Integrator::Rk4, &x, &[fr, fl], &[0.0, 0.0], dt);
            xu = step_f64(&Unicycle, Integrator::Rk4, &xu, &[vc, wc], &[0.0, 0.0], dt);
        }
        for i in 0..3 {
            assert!((x[i] - xu[i]).abs() < 1e-9, "{i}: {} vs {}", x[i], xu[i]);
        }
    }

    #[test]
    fn jacobians() {
        let m = DiffDriveDynamics::new(5.0, 0.2, 0.3, 0.05, 0.5, Some(0.05)).unwrap();
        let mut r = Lcg(3);
        for _ in 0..20 {
            check_jacobians(
                &m,
                &r.vec(5, -2.0, 2.0),
                &r.vec(2, -1.0, 1.0),
                &r.vec(2, -0.5, 0.5),
                0.05,
                1e-6,
            );
        }
    }
}
