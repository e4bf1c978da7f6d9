//! The reusable workspace of the algorithms (Pinocchio's `Data`).
//!
//! Allocated once per model by [`Data::new`]; every algorithm then runs on it without
//! allocating (checked by `rust/tests/no_alloc.rs`). A `Data` is tied to the model it was
//! made for (same number of bodies and frames); it holds the results of the last call
//! (placements, velocities, forces), which later calls may read.

use super::model::Model;
use super::spatial::{ArtInertia, Force, Inertia, Motion, Se3};
use crate::scalar::Real;
use nalgebra::{Matrix6, Vector6};

/// Workspace for one model; see the module docs.
#[derive(Clone, Debug)]
pub struct Data<T: Real = f64> {
    /// `parent_M_i` at the last `q` (the joint placement of each body in its parent).
    pub li_m_i: Vec<Se3<T>>,
    /// `world_M_i`: the pose of each body (filled by kinematics, energy and Coriolis).
    pub o_m_i: Vec<Se3<T>>,
    /// `world_M_frame` of each frame (filled by forward kinematics).
    pub o_m_f: Vec<Se3<T>>,
    /// Spatial velocity of each body, body coordinates.
    pub v: Vec<Motion<T>>,
    /// Spatial acceleration of each body, body coordinates (gravity included as a base
    /// acceleration `-g` in RNEA and ABA).
    pub a: Vec<Motion<T>>,
    /// Spatial force transmitted by each joint, body coordinates (RNEA).
    pub f: Vec<Force<T>>,
    /// Composite rigid-body inertias (CRBA).
    pub ycrb: Vec<Inertia<T>>,
    /// Articulated-body inertias (ABA).
    pub ia: Vec<ArtInertia<T>>,
    /// Articulated bias forces (ABA).
    pub pa: Vec<Force<T>>,
    /// `U_i = I^A_i S_i` (ABA).
    pub u: Vec<Force<T>>,
    /// `1 / D_i = 1 / (S_i^T U_i)` (ABA).
    pub dinv: Vec<T>,
    /// `u_i = tau_i - S_i^T p^A_i` (ABA).
    pub uu: Vec<T>,
    /// Velocity-product accelerations `c_i = v_i x S_i qd_i` (ABA).
    pub c: Vec<Motion<T>>,
    /// A zero joint vector (for `gravity` and `nonlinear_effects`).
    pub zeros: Vec<T>,
    /// External forces unpacked from a flat `(nb, 6)` array ([`super::rnea::rnea_flat`]).
    pub fext: Vec<Force<T>>,
    /// World-frame motion subspaces, their time derivatives (Coriolis).
    pub(crate) s_w: Vec<Vector6<T>>,
    pub(crate) sd_w: Vec<Vector6<T>>,
    /// World-frame composite inertias and Coriolis factors `B` (Coriolis).
    pub(crate) ic_w: Vec<Matrix6<T>>,
    pub(crate) bc_w: Vec<Matrix6<T>>,
}

impl<T: Real> Data<T> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model<T>) -> Self {
        let nb = model.nb();
        let nf = model.frames().len();
        Self {
            li_m_i: vec![Se3::identity(); nb],
            o_m_i: vec![Se3::identity(); nb],
            o_m_f: vec![Se3::identity(); nf],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            ycrb: vec![Inertia::zero(); nb],
            ia: vec![ArtInertia::from_rigid(&Inertia::zero()); nb],
            pa: vec![Force::zero(); nb],
            u: vec![Force::zero(); nb],
            dinv: vec![T::zero(); nb],
            uu: vec![T::zero(); nb],
            c: vec![Motion::zero(); nb],
            zeros: vec![T::zero(); nb],
            fext: vec![Force::zero(); nb],
            s_w: vec![Vector6::zeros(); nb],
            sd_w: vec![Vector6::zeros(); nb],
            ic_w: vec![Matrix6::zeros(); nb],
            bc_w: vec![Matrix6::zeros(); nb],
        }
    }

    /// Whether this workspace fits `model`.
    pub fn fits(&self, model: &Model<T>) -> bool {
        self.v.len() == model.nb() && self.o_m_f.len() == model.frames().len()
    }

    /// Error if this workspace was made for another model.
    #[inline]
    pub(crate) fn check(&self, model: &Model<T>) -> crate::error::Result<()> {
        if !self.fits(model) {
            return Err(crate::error::Error::invalid(
                "data",
                format!(
                    "workspace made for {} bodies / {} frames, model has {} / {}",
                    self.v.len(),
                    self.o_m_f.len(),
                    model.nb(),
                    model.frames().len()
                ),
            ));
        }
        Ok(())
    }
}
