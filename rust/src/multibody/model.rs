//! The kinematic-tree model: immutable after construction (Pinocchio's `Model`).
//!
//! Bodies are numbered `0..nb` in topological order (a parent always has a smaller index
//! than its children); body `i` is moved by joint `i`, so `q[i]`, `qd[i]`, `tau[i]`
//! belong to joint `i` and [`Model::joint_names`] gives that order. Every moving joint has
//! one degree of freedom (revolute, continuous or prismatic), so `nq == nv == nb`.
//!
//! Fixed joints are merged into their parent body (their inertia is added to the parent's,
//! expressed in the parent body frame), and their frames stay queryable as [`Frame`]s.
//! The root of the tree is fixed to the world; bodies rigidly attached to the world do not
//! enter the dynamics.
//!
//! Joint `i` places body `i` in its parent by `parent_M_i(q) = origin_i * joint_i(q)`,
//! with `joint_i(q)` a rotation about (revolute) or translation along (prismatic) the unit
//! axis `axis_i`, given in body `i` coordinates (as the URDF `<axis>`). Featherstone's
//! `^iX_λ(i) = X_J(q) X_T` (RBDA 2008, eq. 4.x, Table 4.1) is the Plücker form of the
//! inverse of this transform.

use super::spatial::{axis_rotation, Force, Inertia, Motion, Se3};
use crate::error::{Error, Result};
use crate::scalar::Real;
use nalgebra::{Matrix3, Vector3};

/// The type of a moving joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis, unlimited.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointType {
    /// `"revolute"`, `"continuous"` or `"prismatic"`.
    pub fn name(&self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
        }
    }
}

/// How the joint rotation/translation is evaluated (a fast path for coordinate axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AxisKind {
    X,
    Y,
    Z,
    General,
}

/// Joint limits (SI units; infinite when absent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Maximal effort (N m or N).
    pub effort: f64,
    /// Maximal speed (rad/s or m/s).
    pub velocity: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            effort: f64::INFINITY,
            velocity: f64::INFINITY,
        }
    }
}

/// A named frame rigidly attached to a body (or to the world when `body` is `None`).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame<T: Real = f64> {
    /// Name (URDF link name, DH `link{i}`, `base`, `tool`).
    pub name: String,
    /// The body it is attached to; `None` for the world (fixed base).
    pub body: Option<usize>,
    /// Its pose in the body frame (`body_M_frame`).
    pub placement: Se3<T>,
}

/// An immutable kinematic tree with its inertial parameters.
#[derive(Clone, Debug)]
pub struct Model<T: Real = f64> {
    /// Model name (URDF robot name or `"dh"`).
    pub name: String,
    pub(crate) parent: Vec<Option<usize>>,
    pub(crate) kind: Vec<JointType>,
    pub(crate) axis_kind: Vec<AxisKind>,
    pub(crate) axis: Vec<Vector3<T>>,
    /// Motion subspace `S_i` of each joint in body coordinates (Featherstone Table 4.1).
    pub(crate) s: Vec<Motion<T>>,
    pub(crate) origin: Vec<Se3<T>>,
    pub(crate) inertia: Vec<Inertia<T>>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) body_names: Vec<String>,
    pub(crate) limits: Vec<Limits>,
    pub(crate) frames: Vec<Frame<T>>,
    /// Gravity acceleration in world coordinates (m/s^2); default `(0, 0, -9.81)`.
    pub gravity: Vector3<T>,
}

/// Default gravity (world z up).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

impl<T: Real> Model<T> {
    /// Number of moving bodies (= joints = `nq` = `nv`).
    #[inline]
    pub fn nb(&self) -> usize {
        self.parent.len()
    }
    /// Dimension of `q`.
    #[inline]
    pub fn nq(&self) -> usize {
        self.nb()
    }
    /// Dimension of `qd`, `qdd`, `tau`.
    #[inline]
    pub fn nv(&self) -> usize {
        self.nb()
    }
    /// Parent body of body `i` (`None`: the world).
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.parent[i]
    }
    /// Joint names, in the order of `q`, `qd`, `tau`.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    /// Names of the moving bodies (the child link of each joint).
    pub fn body_names(&self) -> &[String] {
        &self.body_names
    }
    /// Joint types, in the order of `q`.
    pub fn joint_types(&self) -> &[JointType] {
        &self.kind
    }
    /// Joint limits, in the order of `q`.
    pub fn limits(&self) -> &[Limits] {
        &self.limits
    }
    /// Every frame (one per URDF link, DH link frames, base and tool).
    pub fn frames(&self) -> &[Frame<T>] {
        &self.frames
    }
    /// Names of the frames, in the order of `forward_kinematics`.
    pub fn frame_names(&self) -> Vec<String> {
        self.frames.iter().map(|f| f.name.clone()).collect()
    }
    /// Index of the frame called `name`.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }
    /// Spatial inertia of body `i` in its frame (merged fixed children included).
    pub fn inertia(&self, i: usize) -> &Inertia<T> {
        &self.inertia[i]
    }
    /// Joint axis of joint `i` (unit, body coordinates).
    pub fn axis(&self, i: usize) -> &Vector3<T> {
        &self.axis[i]
    }
    /// Constant placement of joint `i` in its parent body (`q = 0`).
    pub fn origin(&self, i: usize) -> &Se3<T> {
        &self.origin[i]
    }
    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> T {
        self.inertia.iter().fold(T::zero(), |acc, i| acc + i.mass)
    }

    /// `parent_M_i(q_i)`: the placement of body `i` in its parent at joint position `qi`.
    #[inline(always)]
    pub fn joint_placement(&self, i: usize, qi: T) -> Se3<T> {
        let o = &self.origin[i];
        match self.kind[i] {
            JointType::Prismatic => Se3::new(o.rot, o.pos + o.rot * (self.axis[i] * qi)),
            _ => {
                let (s, c) = qi.sin_cos();
                let r = &o.rot;
                let rot = match self.axis_kind[i] {
                    AxisKind::Z => {
                        let (c0, c1) = (r.column(0), r.column(1));
                        Matrix3::from_columns(&[
                            c0 * c + c1 * s,
                            c1 * c - c0 * s,
                            r.column(2).clone_owned(),
                        ])
                    }
                    AxisKind::X => {
                        let (c1, c2) = (r.column(1), r.column(2));
                        Matrix3::from_columns(&[
                            r.column(0).clone_owned(),
                            c1 * c + c2 * s,
                            c2 * c - c1 * s,
                        ])
                    }
                    AxisKind::Y => {
                        let (c0, c2) = (r.column(0), r.column(2));
                        Matrix3::from_columns(&[
                            c0 * c - c2 * s,
                            r.column(1).clone_owned(),
                            c0 * s + c2 * c,
                        ])
                    }
                    AxisKind::General => r * axis_rotation(&self.axis[i], s, c),
                };
                Se3::new(rot, o.pos)
            }
        }
    }

    /// The motion subspace `S_i` (a unit twist in body coordinates).
    #[inline(always)]
    pub fn motion_subspace(&self, i: usize) -> &Motion<T> {
        &self.s[i]
    }

    /// `S_i^T f`: the joint-space projection of a body force.
    #[inline(always)]
    pub(crate) fn project(&self, i: usize, f: &Force<T>) -> T {
        match self.kind[i] {
            JointType::Prismatic => self.axis[i].dot(&f.f),
            _ => self.axis[i].dot(&f.n),
        }
    }

    /// Check that `v` has length `nv` (argument `name`).
    #[inline]
    pub(crate) fn check_len<U>(&self, name: &str, v: &[U]) -> Result<()> {
        if v.len() != self.nb() {
            return Err(Error::shape(
                name,
                format!(
                    "length {} (one per joint: {:?})",
                    self.nb(),
                    self.joint_names
                ),
                format!("length {}", v.len()),
            ));
        }
        Ok(())
    }

    /// Set the gravity vector (world coordinates, m/s^2).
    pub fn set_gravity(&mut self, g: Vector3<T>) {
        self.gravity = g;
    }

    /// The same model over another scalar (e.g. dual numbers).
    pub fn cast<U: Real>(&self) -> Model<U> {
        let c = |v: &Vector3<T>| v.map(|x| U::c(x.re()));
        Model {
            name: self.name.clone(),
            parent: self.parent.clone(),
            kind: self.kind.clone(),
            axis_kind: self.axis_kind.clone(),
            axis: self.axis.iter().map(c).collect(),
            s: self
                .s
                .iter()
                .map(|m| Motion::new(c(&m.w), c(&m.v)))
                .collect(),
            origin: self.origin.iter().map(|o| o.cast()).collect(),
            inertia: self.inertia.iter().map(|i| i.cast()).collect(),
            joint_names: self.joint_names.clone(),
            body_names: self.body_names.clone(),
            limits: self.limits.clone(),
            frames: self
                .frames
                .iter()
                .map(|f| Frame {
                    name: f.name.clone(),
                    body: f.body,
                    placement: f.placement.cast(),
                })
                .collect(),
            gravity: c(&self.gravity),
        }
    }
}

/// Check a rigid body's mass and rotational inertia about its centre of mass: mass finite
/// and `>= 0`, inertia finite, symmetric and positive semi-definite (zero is allowed for
/// massless links and point masses). The triangle inequality of principal moments is not
/// enforced (real URDFs often violate it slightly; Pinocchio accepts them too). `what`
/// names the link in the error.
pub fn check_inertial(
    what: &str,
    mass: f64,
    com: &Vector3<f64>,
    i_com: &Matrix3<f64>,
) -> Result<()> {
    check_inertial_finite(what, mass, com, i_com)?;
    check_inertia_psd(what, i_com, "")
}

/// The checks of [`check_inertial`] but positive semi-definiteness: finite, mass `>= 0`,
/// symmetric tensor.
pub fn check_inertial_finite(
    what: &str,
    mass: f64,
    com: &Vector3<f64>,
    i_com: &Matrix3<f64>,
) -> Result<()> {
    if !mass.is_finite() || mass < 0.0 {
        return Err(Error::invalid(
            what,
            format!("mass must be finite and >= 0, got {mass}"),
        ));
    }
    if com.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(
            what,
            format!("centre of mass must be finite, got {:?}", com.as_slice()),
        ));
    }
    if i_com.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(what, "inertia tensor must be finite"));
    }
    let scale = i_com.abs().max().max(1e-300);
    if (i_com - i_com.transpose()).abs().max() > 1e-9 * scale {
        return Err(Error::invalid(what, "inertia tensor must be symmetric"));
    }
    Ok(())
}

/// Error (ending with `hint`) unless the symmetric `i_com` is positive semi-definite up
/// to rounding (smallest eigenvalue `>= -1e-12` of the largest entry, or of 1).
pub fn check_inertia_psd(what: &str, i_com: &Matrix3<f64>, hint: &str) -> Result<()> {
    let scale = i_com.abs().max().max(1e-300);
    let ev = i_com.symmetric_eigenvalues();
    let min = ev.min();
    if min < -1e-12 * scale.max(1.0) {
        return Err(Error::invalid(
            what,
            format!(
                "inertia tensor must be positive (semi-)definite, got eigenvalues {:?}{hint}",
                ev.as_slice()
            ),
        ));
    }
    Ok(())
}

/// Builds a [`Model`] body by body, in topological order (used by the DH and URDF
/// loaders; usable directly).
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    m: Model<f64>,
    /// The joint names so far, for the duplicate check in constant time per joint.
    names: std::collections::HashSet<String>,
}

impl ModelBuilder {
    /// An empty tree called `name`, gravity `(0, 0, -9.81)`.
    pub fn new(name: &str) -> Self {
        Self {
            m: Model {
                name: name.to_string(),
                parent: vec![],
                kind: vec![],
                axis_kind: vec![],
                axis: vec![],
                s: vec![],
                origin: vec![],
                inertia: vec![],
                joint_names: vec![],
                body_names: vec![],
                limits: vec![],
                frames: vec![],
                gravity: Vector3::from(DEFAULT_GRAVITY),
            },
            names: std::collections::HashSet::new(),
        }
    }

    /// Number of moving bodies so far.
    pub fn nb(&self) -> usize {
        self.m.nb()
    }

    fn check_name(&self, what: &str, name: &str) -> Result<()> {
        if self.names.contains(name) {
            return Err(Error::invalid(
                what,
                format!("duplicate joint name {name:?}"),
            ));
        }
        Ok(())
    }

    /// Add a moving body `body_name` with joint `joint_name` of type `kind` under `parent`
    /// (`None`: the world), placed by `origin` (in the parent body frame) and moving about
    /// or along `axis` (body coordinates, normalized here). `inertia` is the body's spatial
    /// inertia in its own frame. Returns the new body index.
    #[allow(clippy::too_many_arguments)]
    pub fn add_joint(
        &mut self,
        joint_name: &str,
        body_name: &str,
        kind: JointType,
        parent: Option<usize>,
        origin: Se3<f64>,
        axis: Vector3<f64>,
        inertia: Inertia<f64>,
        limits: Limits,
    ) -> Result<usize> {
        let what = format!("joint {joint_name:?}");
        self.check_name(&what, joint_name)?;
        if let Some(p) = parent {
            if p >= self.nb() {
                return Err(Error::invalid(
                    &what,
                    format!("parent body {p} does not exist yet"),
                ));
            }
        }
        let n = axis.norm();
        if !n.is_finite() || n < 1e-12 {
            return Err(Error::invalid(
                &what,
                format!(
                    "axis must be a finite non-zero vector, got {:?}",
                    axis.as_slice()
                ),
            ));
        }
        if origin
            .rot
            .iter()
            .chain(origin.pos.iter())
            .any(|x| !x.is_finite())
        {
            return Err(Error::invalid(&what, "origin must be finite"));
        }
        let axis = axis / n;
        let ak = if axis == Vector3::z() {
            AxisKind::Z
        } else if axis == Vector3::x() {
            AxisKind::X
        } else if axis == Vector3::y() {
            AxisKind::Y
        } else {
            AxisKind::General
        };
        let s = match kind {
            JointType::Prismatic => Motion::new(Vector3::zeros(), axis),
            _ => Motion::new(axis, Vector3::zeros()),
        };
        self.names.insert(joint_name.to_string());
        let m = &mut self.m;
        m.parent.push(parent);
        m.kind.push(kind);
        m.axis_kind.push(ak);
        m.axis.push(axis);
        m.s.push(s);
        m.origin.push(origin);
        m.inertia.push(inertia);
        m.joint_names.push(joint_name.to_string());
        m.body_names.push(body_name.to_string());
        m.limits.push(limits);
        Ok(m.nb() - 1)
    }

    /// Rigidly attach `inertia` (given in a frame placed at `placement` in `body`) to
    /// `body` (a merged fixed joint). Attachments to the world are ignored by the dynamics.
    pub fn attach_inertia(
        &mut self,
        body: Option<usize>,
        placement: &Se3<f64>,
        inertia: &Inertia<f64>,
    ) {
        if let Some(b) = body {
            let add = inertia.transformed(placement);
            self.m.inertia[b] = self.m.inertia[b].add(&add);
        }
    }

    /// Add a named frame on `body` (`None`: the world) at `placement`.
    pub fn add_frame(&mut self, name: &str, body: Option<usize>, placement: Se3<f64>) {
        self.m.frames.push(Frame {
            name: name.to_string(),
            body,
            placement,
        });
    }

    /// Set the gravity vector.
    pub fn gravity(&mut self, g: Vector3<f64>) -> &mut Self {
        self.m.gravity = g;
        self
    }

    /// The finished model.
    pub fn build(self) -> Model<f64> {
        self.m
    }
}
