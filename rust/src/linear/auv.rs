//! The linear three-thruster AUV (docs/models/linear.md#the-linear-auv; linear damping in the
//! sense of Fossen 2011, no added mass), attitude held constant.
//!
//! - state `[p_n, v_n, p_e, v_e, p_d, v_d]` (m, m/s; NED), inputs `[T_n, T_e, T_d]` (N);
//! - continuous dynamics per axis `k ∈ {n, e, d}`: `p_k' = v_k`,
//!   `m v_k' = -b_k v_k + T_k + e_k`;
//! - disturbance `e = [e_n, e_e, e_d]`: force disturbances (N), inside the dynamics (held
//!   constant over a step);
//! - parameters: mass `m` (kg), linear drag `b_n, b_e, b_d` (N s/m).
//!
//! With explicit Euler the step is the finite-difference model
//! `p_t = p + v dt`, `v_t = v - (b/m) v dt + (T/m) dt`; [`Auv::linear_system`] gives the
//! `(A, B, G)` for exact (ZOH) discretization. The course example values are `m = 2`,
//! `b = 1`, `dt = 0.1` ([`Auv::example`]).

use super::system::LinearSystem;
use crate::error::{check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Real;
use nalgebra::DMatrix;

/// The linear AUV (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Auv {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Drag coefficients `[b_n, b_e, b_d]` (N s/m).
    pub drag: [f64; 3],
}

impl Auv {
    /// An AUV of mass `m` and drag per axis.
    pub fn new(mass: f64, drag: [f64; 3]) -> Result<Self> {
        check_positive("mass", mass)?;
        for (k, b) in ["drag_n", "drag_e", "drag_d"].iter().zip(drag) {
            if !(b.is_finite() && b >= 0.0) {
                return Err(Error::invalid(
                    *k,
                    format!("expected a finite value >= 0, got {b}"),
                ));
            }
        }
        Ok(Self { mass, drag })
    }

    /// The course example values (not a real vehicle): `m = 2`, `b = 1` on every axis.
    pub fn example() -> Self {
        Self {
            mass: 2.0,
            drag: [1.0; 3],
        }
    }

    /// `A` (6 x 6).
    pub fn a(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(6, 6);
        for k in 0..3 {
            a[(2 * k, 2 * k + 1)] = 1.0;
            a[(2 * k + 1, 2 * k + 1)] = -self.drag[k] / self.mass;
        }
        a
    }

    /// `B` (6 x 3), also `G` (the disturbance is a force like the thrust).
    pub fn b(&self) -> DMatrix<f64> {
        let mut b = DMatrix::zeros(6, 3);
        for k in 0..3 {
            b[(2 * k + 1, k)] = 1.0 / self.mass;
        }
        b
    }

    /// The continuous linear system `(A, B, G = B)`.
    pub fn linear_system(&self) -> LinearSystem {
        let b = self.b();
        LinearSystem::continuous(&self.a(), &b, Some(&b)).expect("valid by construction")
    }
}

impl Model for Auv {
    fn name(&self) -> &'static str {
        "auv"
    }
    fn nx(&self) -> usize {
        6
    }
    fn nu(&self) -> usize {
        3
    }
    fn ne(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        names(&["p_n", "v_n", "p_e", "v_e", "p_d", "v_d"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["T_n", "T_e", "T_d"])
    }
    fn disturbance_names(&self) -> Vec<String> {
        names(&["e_n", "e_e", "e_d"])
    }
    #[inline(always)]
    fn rhs<T: Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let inv_m = T::c(1.0 / self.mass);
        for k in 0..3 {
            let v = x[2 * k + 1];
            xdot[2 * k] = v;
            xdot[2 * k + 1] = (u[k] + e[k] - T::c(self.drag[k]) * v) * inv_m;
        }
    }
    fn velocity_states(&self) -> &[usize] {
        &[1, 3, 5]
    }
}

crate::models::params::param_set! {
    /// Parameters of [`Auv`]. Defaults: the course example values `m = 2` kg, `b = 1` N s/m
    /// on every axis (not a real vehicle; the `auv_example` preset).
    pub struct AuvParams {
        /// Mass `m` (kg).
        pub mass: f64 = 2.0,
        /// Linear drag along north (N s/m).
        pub drag_n: f64 = 1.0,
        /// Linear drag along east (N s/m).
        pub drag_e: f64 = 1.0,
        /// Linear drag along down (N s/m).
        pub drag_d: f64 = 1.0,
    }
}

impl crate::models::params::FromParams for Auv {
    type Params = AuvParams;
    fn from_params(p: &AuvParams) -> Result<Self> {
        Self::new(p.mass, [p.drag_n, p.drag_e, p.drag_d])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::linear::discretize::Method;
    use crate::model::{step, workspace_len};

    #[test]
    fn euler_step_is_the_notes_model() {
        let auv = Auv::example();
        let x = [1.0, 2.0, -1.0, 0.5, 0.0, -0.3];
        let u = [0.4, -1.0, 2.0];
        let mut out = [0.0; 6];
        let mut ws = vec![0.0; workspace_len(6, 3)];
        step(
            &auv,
            Integrator::Euler,
            &x,
            &u,
            &[0.0; 3],
            0.1,
            &mut out,
            &mut ws,
        );
        let d = auv.linear_system().discretized(0.1, Method::Euler).unwrap();
        let mut out2 = [0.0; 6];
        step(
            &d,
            Integrator::Euler,
            &x,
            &u,
            &[0.0; 3],
            0.1,
            &mut out2,
            &mut ws,
        );
        for k in 0..6 {
            assert!((out[k] - out2[k]).abs() < 1e-15);
        }
        let ad = d.a();
        assert!((ad[(1, 1)] - 0.95).abs() < 1e-15 && (ad[(0, 1)] - 0.1).abs() < 1e-15);
        assert!(Auv::new(0.0, [1.0; 3]).is_err());
        assert!(Auv::new(1.0, [1.0, -1.0, 1.0]).is_err());
    }
}
