//! The reusable workspace of the algorithms (Pinocchio's `Data`).
//!
//! Allocated once per model by [`Data::new`]; every algorithm then runs on it without
//! allocating (checked by `rust/tests/no_alloc.rs`). A `Data` is tied to the model it was
//! made for (same number of bodies and frames); it holds the results of the last call
//! (placements, velocities, forces), which later calls may read.

use super::ltdl::NO_PARENT;
use super::model::Model;
use super::num::Num;
use super::spatial::{ArtInertia, Force, Inertia, Motion, Se3};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Workspace for one model; see the module docs.
#[derive(Clone, Debug)]
pub struct Data<T: Num = f64> {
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
    /// `U_i = I^A_i S_i` (ABA), one column per velocity.
    pub u: Vec<Force<T>>,
    /// `1 / D_i = 1 / (S_i^T U_i)` (ABA), per velocity of the one-velocity joints.
    pub dinv: Vec<T>,
    /// `D_i^{-1}` of the joints with several velocities (ABA), one per body.
    pub dinv6: Vec<Matrix6<T>>,
    /// `u_i = tau_i - S_i^T p^A_i` (ABA), per velocity.
    pub uu: Vec<T>,
    /// Velocity-product accelerations `c_i = v_i x S_i qd_i` (ABA).
    pub c: Vec<Motion<T>>,
    /// A zero velocity-like vector (for `gravity` and `nonlinear_effects`).
    pub zeros: Vec<T>,
    /// The bodies supporting one body (kinematics of one frame).
    pub(crate) chain: Vec<usize>,
    /// A velocity-like scratch vector.
    pub tau: Vec<T>,
    /// External forces unpacked from a flat `(nb, 6)` array ([`super::rnea::rnea_flat`]).
    pub fext: Vec<Force<T>>,
    /// World-frame motion subspaces, their time derivatives (Coriolis, frame Jacobians),
    /// one per velocity.
    pub(crate) s_w: Vec<Vector6<T>>,
    pub(crate) sd_w: Vec<Vector6<T>>,
    /// World-frame composite inertias and Coriolis factors `B` (Coriolis).
    pub(crate) ic_w: Vec<Matrix6<T>>,
    pub(crate) bc_w: Vec<Matrix6<T>>,
}

impl<T: Num> Data<T> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model<T>) -> Self {
        let nb = model.nb();
        let nv = model.nv();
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
            u: vec![Force::zero(); nv],
            dinv: vec![T::zero(); nv],
            dinv6: vec![Matrix6::zeros(); nb],
            uu: vec![T::zero(); nv],
            c: vec![Motion::zero(); nb],
            zeros: vec![T::zero(); nv],
            chain: Vec::with_capacity(nb),
            tau: vec![T::zero(); nv],
            fext: vec![Force::zero(); nb],
            s_w: vec![Vector6::zeros(); nv],
            sd_w: vec![Vector6::zeros(); nv],
            ic_w: vec![Matrix6::zeros(); nb],
            bc_w: vec![Matrix6::zeros(); nb],
        }
    }

    /// Whether this workspace fits `model`.
    pub fn fits(&self, model: &Model<T>) -> bool {
        self.v.len() == model.nb()
            && self.u.len() == model.nv()
            && self.o_m_f.len() == model.frames().len()
    }

    /// Error if this workspace was made for another model.
    #[inline]
    pub(crate) fn check(&self, model: &Model<T>) -> crate::error::Result<()> {
        if !self.fits(model) {
            return Err(crate::error::Error::invalid(
                "data",
                format!(
                    "workspace made for {} bodies / {} velocities / {} frames, model has {} / {} / {}",
                    self.v.len(),
                    self.u.len(),
                    self.o_m_f.len(),
                    model.nb(),
                    model.nv(),
                    model.frames().len()
                ),
            ));
        }
        Ok(())
    }
}

/// Workspace of the analytical dynamics derivatives ([`super::derivatives`]): world-frame
/// kinematics of the last call, per body and per velocity, the composite quantities of the
/// backward pass, the sparse factor of the mass matrix and the forward-dynamics scratch.
/// Allocated once per model by [`DerivativesData::new`].
#[derive(Clone, Debug)]
pub struct DerivativesData<T: Num = f64> {
    /// `world_M_i` of each body.
    pub o_m_i: Vec<Se3<T>>,
    /// Spatial velocity of each body, world coordinates.
    pub v: Vec<Motion<T>>,
    /// Spatial acceleration of each body, world coordinates (gravity as a base
    /// acceleration `-g`).
    pub a: Vec<Motion<T>>,
    /// Composite spatial inertia of the subtree of each body, world coordinates.
    pub ic: Vec<Inertia<T>>,
    /// Angular block `P` of the composite Coriolis factor `2 B` (world coordinates).
    pub bp: Vec<Matrix3<T>>,
    /// Vector `b` of the composite Coriolis factor `2 B = [P 0; -[b]x 0]`: twice the
    /// subtree's linear momentum (world coordinates).
    pub bq: Vec<Vector3<T>>,
    /// Composite spatial force of the subtree of each body (after the backward pass: the
    /// force transmitted by its joint), world coordinates.
    pub f: Vec<Force<T>>,
    /// World-frame motion subspace, one column per velocity.
    pub s: Vec<Motion<T>>,
    /// `(v_i + v_λ) x S`, one per velocity (the velocity derivative of the bias
    /// acceleration).
    pub psi_d: Vec<Motion<T>>,
    /// `S x v_λ`, one per velocity.
    pub s_x_vp: Vec<Motion<T>>,
    /// `S x a_λ - (S x v_λ) x v_λ`, one per velocity.
    pub psi_dd: Vec<Motion<T>>,
    /// The velocity preceding each velocity in the tree (`NO_PARENT` for the root's
    /// first): the sparsity of the mass matrix's factor.
    pub dof_parent: Vec<usize>,
    /// The largest velocity index in the subtree of each velocity.
    pub dof_last: Vec<usize>,
    /// The `L^T D L` factor of the mass matrix, row-major `nv x nv` (strict lower triangle
    /// `L`, diagonal `D`).
    pub fac: Vec<T>,
    /// The workspace of the forward dynamics run by the forward-dynamics derivatives.
    pub data: Data<T>,
    /// The joint accelerations of the forward-dynamics derivatives.
    pub qdd: Vec<T>,
    /// External forces unpacked from a flat `(nb, 6)` array.
    pub fext: Vec<Force<T>>,
}

impl<T: Num> DerivativesData<T> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model<T>) -> Self {
        let (nb, nv) = (model.nb(), model.nv());
        let (mut dof_parent, mut dof_last) = (vec![NO_PARENT; nv], vec![0; nv]);
        dof_tree(model, &mut dof_parent, &mut dof_last);
        let m = Motion::zero();
        Self {
            o_m_i: vec![Se3::identity(); nb],
            v: vec![m; nb],
            a: vec![m; nb],
            ic: vec![Inertia::zero(); nb],
            bp: vec![Matrix3::zeros(); nb],
            bq: vec![Vector3::zeros(); nb],
            f: vec![Force::zero(); nb],
            s: vec![m; nv],
            psi_d: vec![m; nv],
            s_x_vp: vec![m; nv],
            psi_dd: vec![m; nv],
            dof_parent,
            dof_last,
            fac: vec![T::zero(); nv * nv],
            data: Data::new(model),
            qdd: vec![T::zero(); nv],
            fext: vec![Force::zero(); nb],
        }
    }

    /// Whether this workspace fits `model`.
    pub fn fits(&self, model: &Model<T>) -> bool {
        self.v.len() == model.nb() && self.s.len() == model.nv() && self.data.fits(model)
    }

    /// Make this workspace one for `model` if it fits its sizes ([`Self::fits`]): the
    /// tree's velocity parents are `model`'s (a workspace reused for another model of the
    /// same sizes). `false` (and nothing changed) if it does not fit.
    pub fn refit(&mut self, model: &Model<T>) -> bool {
        if !self.fits(model) {
            return false;
        }
        dof_tree(model, &mut self.dof_parent, &mut self.dof_last);
        true
    }

    /// Error if this workspace was made for another model.
    #[inline]
    pub(crate) fn check(&self, model: &Model<T>) -> crate::error::Result<()> {
        if !self.fits(model) {
            return Err(crate::error::Error::invalid(
                "data",
                format!(
                    "derivatives workspace made for {} bodies / {} velocities, model has {} / {}",
                    self.v.len(),
                    self.s.len(),
                    model.nb(),
                    model.nv()
                ),
            ));
        }
        Ok(())
    }
}

/// The velocity parent of each velocity (the preceding velocity of its joint, or the last
/// velocity of the parent joint; [`NO_PARENT`] at the root) and the largest velocity index
/// of each velocity's subtree, into slices of `nv` values.
fn dof_tree<T: Num>(model: &Model<T>, dof_parent: &mut [usize], dof_last: &mut [usize]) {
    for i in 0..model.nb() {
        let iv = model.idx_v(i);
        dof_parent[iv] = model
            .parent(i)
            .map_or(NO_PARENT, |p| model.idx_v(p) + model.nv_joint(p) - 1);
        for k in iv + 1..iv + model.nv_joint(i) {
            dof_parent[k] = k - 1;
        }
    }
    super::ltdl::subtree_last(dof_parent, dof_last);
}
