//! The kinematic-tree model: immutable after construction (Pinocchio's `Model`).
//!
//! Bodies are numbered `0..nb` in topological order (a parent always has a smaller index
//! than its children); body `i` is moved by joint `i`. Each joint is one of the joint
//! models of [`JointType`] (Pinocchio's `JointModel*`): revolute, continuous and
//! prismatic joints have one coordinate, a free-flyer joint (a free-floating base, or a
//! URDF `floating` joint) has `nq = 7` coordinates (position, quaternion `x y z w`) and
//! `nv = 6` velocities (linear, angular, both in the child body frame), a planar joint
//! (URDF `planar`: motion in the plane normal to its axis) has `nq = nv = 3`: the position
//! `x, y` in the plane and the angle `theta` about the normal, and the velocities `vx, vy,
//! wz` in the child body frame (Pinocchio's `JointModelPlanar`, with the angle as one
//! coordinate where Pinocchio keeps `cos, sin`, as for continuous joints). Joint `i` owns
//! `q[idx_q(i) .. idx_q(i) + nq_i]` and `v[idx_v(i) .. idx_v(i) + nv_i]` (likewise `a`,
//! `tau`), in the order of [`Model::joint_names`].
//!
//! Fixed joints are merged into their parent body (their inertia is added to the parent's,
//! expressed in the parent body frame), and their frames stay queryable as [`Frame`]s.
//! Bodies rigidly attached to the world do not enter the dynamics.
//!
//! Joint `i` places body `i` in its parent by `parent_M_i(q) = origin_i * joint_i(q)`,
//! with `joint_i(q)` a rotation about (revolute) or translation along (prismatic) the unit
//! axis `axis_i`, given in body `i` coordinates (as the URDF `<axis>`), the pose
//! `(R(quaternion), p)` of a free flyer, or the pose `(R(axis_i, theta), x e1 + y e2)` of a
//! planar joint, `e1, e2` the in-plane directions of [`ModelBuilder::add_planar`]. Featherstone's `^iX_λ(i) = X_J(q) X_T` (RBDA
//! 2008, Table 4.1) is the Plücker form of the inverse of this transform; the motion
//! subspace `S_i` (Table 4.1) has one column per velocity of the joint.

use super::num::Num;
use super::spatial::{
    add3, axis_rotation, dot3, em, ev, m3, mat_mul, mat_vec, scale3, sub3, v3, Force, Inertia,
    Motion, Se3,
};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// The type of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis, unlimited (one coordinate: the angle).
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// Six degrees of freedom: `q = [p; quaternion x y z w]`, `v = [linear; angular]` in
    /// the child frame (Pinocchio's `JointModelFreeFlyer`).
    FreeFlyer,
    /// Three degrees of freedom in the plane normal to the axis: `q = [x, y, theta]`,
    /// `v = [vx, vy, wz]` in the child frame (Pinocchio's `JointModelPlanar`).
    Planar,
}

impl JointType {
    /// `"revolute"`, `"continuous"`, `"prismatic"`, `"free_flyer"` or `"planar"`.
    pub fn name(&self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::FreeFlyer => "free_flyer",
            JointType::Planar => "planar",
        }
    }
    /// Number of configuration coordinates.
    pub fn nq(&self) -> usize {
        match self {
            JointType::FreeFlyer => 7,
            JointType::Planar => 3,
            _ => 1,
        }
    }
    /// Number of velocities.
    pub fn nv(&self) -> usize {
        match self {
            JointType::FreeFlyer => 6,
            JointType::Planar => 3,
            _ => 1,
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
pub struct Frame<T: Num = f64> {
    /// Name (URDF link name, DH `link{i}`, `base`, `tool`).
    pub name: String,
    /// The body it is attached to; `None` for the world.
    pub body: Option<usize>,
    /// Its pose in the body frame (`body_M_frame`).
    pub placement: Se3<T>,
}

/// An immutable kinematic tree with its inertial parameters.
#[derive(Clone, Debug)]
pub struct Model<T: Num = f64> {
    /// Model name (URDF robot name or `"dh"`).
    pub name: String,
    pub(crate) parent: Vec<Option<usize>>,
    pub(crate) kind: Vec<JointType>,
    pub(crate) axis_kind: Vec<AxisKind>,
    pub(crate) axis: Vec<Vector3<T>>,
    /// Columns of the motion subspaces in body coordinates, one per velocity (index `v`).
    pub(crate) s: Vec<Motion<T>>,
    /// The joint owning each velocity.
    pub(crate) dof_joint: Vec<usize>,
    pub(crate) idx_q: Vec<usize>,
    pub(crate) idx_v: Vec<usize>,
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    pub(crate) origin: Vec<Se3<T>>,
    pub(crate) inertia: Vec<Inertia<T>>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) body_names: Vec<String>,
    pub(crate) limits: Vec<Limits>,
    pub(crate) frames: Vec<Frame<T>>,
    /// Rotor inertia reflected through each joint's transmission, one per velocity
    /// (kg m^2 or kg; zero by default): added to the diagonal of the mass matrix, so that
    /// `tau = (M(q) + diag(armature)) a + h(q, v)` (Pinocchio's `Model::armature`).
    pub(crate) armature: Vec<T>,
    /// Gravity acceleration in world coordinates (m/s^2); default `(0, 0, -9.81)`.
    pub gravity: Vector3<T>,
}

/// Default gravity (world z up).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

impl<T: Num> Model<T> {
    /// The armature, one value per velocity (see the field's docs; zero by default).
    pub fn armature(&self) -> &[T] {
        &self.armature
    }

    /// Number of moving bodies (= joints).
    #[inline]
    pub fn nb(&self) -> usize {
        self.parent.len()
    }
    /// Dimension of `q`.
    #[inline]
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Dimension of `v`, `a`, `tau`.
    #[inline]
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Parent body of body `i` (`None`: the world).
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.parent[i]
    }
    /// First coordinate of joint `i` in `q`.
    #[inline]
    pub fn idx_q(&self, i: usize) -> usize {
        self.idx_q[i]
    }
    /// First velocity of joint `i` in `v`.
    #[inline]
    pub fn idx_v(&self, i: usize) -> usize {
        self.idx_v[i]
    }
    /// Number of velocities of joint `i`.
    #[inline(always)]
    pub fn nv_joint(&self, i: usize) -> usize {
        self.kind[i].nv()
    }
    /// Whether the root joint is a free flyer (a floating base).
    pub fn is_floating(&self) -> bool {
        self.kind.first() == Some(&JointType::FreeFlyer)
    }
    /// Joint names, in the order of `q` and `v`.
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
    /// Joint limits, one per joint.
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
    /// Joint axis of joint `i` (unit, body coordinates; the plane's normal for a planar
    /// joint; zero for a free flyer).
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

    /// `parent_M_i(q)`: the placement of body `i` in its parent, reading joint `i`'s
    /// coordinates of the full configuration `q` (a free flyer's quaternion is normalized).
    #[inline(always)]
    pub fn joint_placement(&self, i: usize, q: &[T]) -> Se3<T> {
        let o = &self.origin[i];
        let iq = self.idx_q[i];
        match self.kind[i] {
            JointType::Prismatic => Se3::new(
                o.rot,
                add3(&o.pos, &mat_vec(&o.rot, &scale3(&self.axis[i], q[iq]))),
            ),
            JointType::FreeFlyer => o.mul(&free_flyer_pose(&q[iq..iq + 7])),
            JointType::Planar => {
                let (s, c) = q[iq + 2].joint_sin_cos();
                let e = &self.s[self.idx_v[i]..];
                let p = add3(&scale3(&e[0].v, q[iq]), &scale3(&e[1].v, q[iq + 1]));
                Se3::new(self.rotated(i, s, c), add3(&o.pos, &mat_vec(&o.rot, &p)))
            }
            _ => {
                let (s, c) = q[iq].joint_sin_cos();
                Se3::new(self.rotated(i, s, c), o.pos)
            }
        }
    }

    /// `origin_i.rot R(axis_i, theta)` from `(sin theta, cos theta)`, with the fast paths
    /// of the coordinate axes.
    #[inline(always)]
    fn rotated(&self, i: usize, s: T, c: T) -> Matrix3<T> {
        let r = &self.origin[i].rot;
        let [c0, c1, c2] = em(r);
        // `a c + b s` and `a c - b s` of columns.
        #[inline(always)]
        fn lin<T: Num>(a: &[T; 3], b: &[T; 3], c: T, s: T, plus: bool) -> [T; 3] {
            let (ac, bs) = (scale3(&v3(*a), c), scale3(&v3(*b), s));
            ev(&if plus { add3(&ac, &bs) } else { sub3(&ac, &bs) })
        }
        match self.axis_kind[i] {
            AxisKind::Z => m3([lin(&c0, &c1, c, s, true), lin(&c1, &c0, c, s, false), c2]),
            AxisKind::X => m3([c0, lin(&c1, &c2, c, s, true), lin(&c2, &c1, c, s, false)]),
            // `c0 s + c2 c`, as the sum `c2 c + c0 s` (the same bits).
            AxisKind::Y => m3([lin(&c0, &c2, c, s, false), c1, lin(&c2, &c0, c, s, true)]),
            AxisKind::General => mat_mul(r, &axis_rotation(&self.axis[i], s, c)),
        }
    }

    /// Column `k` (a velocity index) of the motion subspaces (a unit twist in the body
    /// coordinates of the joint owning it).
    #[inline(always)]
    pub fn motion_subspace(&self, k: usize) -> &Motion<T> {
        &self.s[k]
    }

    /// `S_i x_i`: the joint motion of joint `i` for the velocity-like vector `x` (all
    /// velocities; joint `i`'s entries are read).
    #[inline(always)]
    pub fn joint_motion(&self, i: usize, x: &[T]) -> Motion<T> {
        let iv = self.idx_v[i];
        match self.kind[i] {
            JointType::FreeFlyer => Motion::new(
                Vector3::new(x[iv + 3], x[iv + 4], x[iv + 5]),
                Vector3::new(x[iv], x[iv + 1], x[iv + 2]),
            ),
            JointType::Planar => Motion::new(
                scale3(&self.axis[i], x[iv + 2]),
                add3(
                    &scale3(&self.s[iv].v, x[iv]),
                    &scale3(&self.s[iv + 1].v, x[iv + 1]),
                ),
            ),
            _ => self.s[iv].scale(x[iv]),
        }
    }

    /// `S_k^T f` for the velocity `k`: the joint-space projection of a body force.
    #[inline(always)]
    pub(crate) fn dof_project(&self, k: usize, f: &Force<T>) -> T {
        let i = self.dof_joint[k];
        match self.kind[i] {
            JointType::Prismatic => dot3(&self.axis[i], &f.f),
            JointType::FreeFlyer => {
                let j = k - self.idx_v[i];
                if j < 3 {
                    f.f[j]
                } else {
                    f.n[j - 3]
                }
            }
            JointType::Planar if k - self.idx_v[i] < 2 => dot3(&self.s[k].v, &f.f),
            _ => dot3(&self.axis[i], &f.n),
        }
    }

    /// `S_i^T f` into `out[idx_v(i) ..]` (the joint's entries of a `tau`-like vector).
    #[inline(always)]
    pub(crate) fn project(&self, i: usize, f: &Force<T>, out: &mut [T]) {
        let iv = self.idx_v[i];
        match self.kind[i] {
            JointType::Prismatic => out[iv] = dot3(&self.axis[i], &f.f),
            JointType::FreeFlyer => {
                out[iv..iv + 3].copy_from_slice(f.f.as_slice());
                out[iv + 3..iv + 6].copy_from_slice(f.n.as_slice());
            }
            JointType::Planar => {
                out[iv] = dot3(&self.s[iv].v, &f.f);
                out[iv + 1] = dot3(&self.s[iv + 1].v, &f.f);
                out[iv + 2] = dot3(&self.axis[i], &f.n);
            }
            _ => out[iv] = dot3(&self.axis[i], &f.n),
        }
    }

    /// Check that `q` has length `nq` (argument `name`).
    #[inline]
    pub(crate) fn check_q<U>(&self, name: &str, q: &[U]) -> Result<()> {
        if q.len() != self.nq {
            return Err(Error::shape(
                name,
                self.layout("nq", self.nq),
                format!("length {}", q.len()),
            ));
        }
        Ok(())
    }

    /// Check that `v` has length `nv` (argument `name`).
    #[inline]
    pub(crate) fn check_v<U>(&self, name: &str, v: &[U]) -> Result<()> {
        if v.len() != self.nv {
            return Err(Error::shape(
                name,
                self.layout("nv", self.nv),
                format!("length {}", v.len()),
            ));
        }
        Ok(())
    }

    /// Check that the row-major matrix `m` (argument `name`) has `rows x nv` values.
    #[inline]
    pub(crate) fn check_rows_nv<U>(&self, name: &str, rows: usize, m: &[U]) -> Result<()> {
        if m.len() != rows * self.nv {
            return Err(Error::shape(
                name,
                format!("length {} ({rows} x nv = {})", rows * self.nv, self.nv),
                format!("length {}", m.len()),
            ));
        }
        Ok(())
    }

    /// What a vector of length `n` holds: the joints with their sizes.
    fn layout(&self, what: &str, n: usize) -> String {
        if self.is_floating() {
            let (b, rest) = if what == "nq" {
                ("7 base coordinates [x y z qx qy qz qw]", self.nq - 7)
            } else {
                ("6 base velocities [v; w]", self.nv - 6)
            };
            format!("length {n} ({what} = {b} + {rest} joints)")
        } else if self.kind.iter().all(|k| k.nv() == 1) {
            format!("length {n} (one per joint: {:?})", self.joint_names)
        } else {
            format!("length {n} ({what} of the joints {:?})", self.joint_names)
        }
    }

    /// Check the configuration `q` (argument `name`): length `nq`, and every free flyer's
    /// quaternion a unit one ([`check_quaternion`]).
    #[inline]
    pub(crate) fn check_config(&self, name: &str, q: &[T]) -> Result<()> {
        self.check_q(name, q)?;
        for i in 0..self.nb() {
            if self.kind[i] == JointType::FreeFlyer {
                let iq = self.idx_q[i];
                check_quaternion(self, i, name, &q[iq + 3..iq + 7])?;
            }
        }
        Ok(())
    }

    /// Set the gravity vector (world coordinates, m/s^2).
    pub fn set_gravity(&mut self, g: Vector3<T>) {
        self.gravity = g;
    }
}

/// Largest `|x^2 + y^2 + z^2 + w^2 - 1|` of a quaternion taken as a unit one.
pub const QUATERNION_TOLERANCE: f64 = 1e-6;

/// The quaternion `x` (`x y z w`) of free-flyer joint `i`, in the argument `name`, is a unit
/// one: `|x|^2` within [`QUATERNION_TOLERANCE`] of 1 (every lane); the error names the
/// argument and shows the values.
pub(crate) fn check_quaternion<T: Num>(
    model: &Model<T>,
    i: usize,
    name: &str,
    x: &[T],
) -> Result<()> {
    let n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    let e = n2 - T::one();
    if (T::c(QUATERNION_TOLERANCE * QUATERNION_TOLERANCE) - e * e).positive() {
        return Ok(());
    }
    let iq = model.idx_q[i] + 3;
    let what = if i == 0 && model.is_floating() {
        format!("the base quaternion {name}[3:7]")
    } else {
        format!(
            "the quaternion {name}[{iq}:{}] of joint {:?}",
            iq + 4,
            model.joint_names[i]
        )
    };
    let zero = !(n2 - T::c(1e-24)).positive() || !n2.finite();
    Err(Error::invalid(
        name,
        if zero {
            format!("{what} (x y z w) must have a non-zero norm, got {x:?} (norm^2 {n2:?})")
        } else {
            format!(
                "{what} (x y z w) must be a unit quaternion (|q|^2 within {QUATERNION_TOLERANCE:e} of 1), got {x:?} (norm^2 {n2:?})"
            )
        },
    ))
}

/// The pose `(R(quaternion), p)` of free-flyer coordinates `[p; x y z w]` (the quaternion
/// normalized; nalgebra's `UnitQuaternion::to_rotation_matrix` formula).
#[inline(always)]
pub(crate) fn free_flyer_pose<T: Num>(q: &[T]) -> Se3<T> {
    let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
    let (i, j, k, w) = (q[3] / n, q[4] / n, q[5] / n, q[6] / n);
    let two = T::c(2.0);
    let (ww, ii, jj, kk) = (w * w, i * i, j * j, k * k);
    let (ij, wk, wj, ik, jk, wi) = (
        i * j * two,
        w * k * two,
        w * j * two,
        i * k * two,
        j * k * two,
        w * i * two,
    );
    let rot = Matrix3::new(
        ww + ii - jj - kk,
        ij - wk,
        wj + ik,
        wk + ij,
        ww - ii + jj - kk,
        jk - wi,
        ik - wj,
        wi + jk,
        ww - ii - jj + kk,
    );
    Se3::new(rot, Vector3::new(q[0], q[1], q[2]))
}

impl Model<f64> {
    /// The same model over another scalar (dual numbers, lanes).
    pub fn cast<U: Num>(&self) -> Model<U> {
        let c = |v: &Vector3<f64>| v.map(U::c);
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
            dof_joint: self.dof_joint.clone(),
            idx_q: self.idx_q.clone(),
            idx_v: self.idx_v.clone(),
            nq: self.nq,
            nv: self.nv,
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
            armature: self.armature.iter().map(|a| U::c(*a)).collect(),
            gravity: c(&self.gravity),
        }
    }

    /// Set the armature (one value `>= 0` per velocity; see [`Model::armature`]).
    pub fn set_armature(&mut self, armature: &[f64]) -> Result<()> {
        if armature.len() != self.nv {
            return Err(Error::shape(
                "armature",
                format!("{} values (one per velocity)", self.nv),
                format!("{} values", armature.len()),
            ));
        }
        if let Some((k, a)) = armature
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && **a >= 0.0))
        {
            return Err(Error::invalid(
                "armature",
                format!("expected finite values >= 0, got {a} at index {k}"),
            ));
        }
        self.armature.copy_from_slice(armature);
        Ok(())
    }

    /// This tree on a free-flying base: a free-flyer root joint `root_joint` moving a new
    /// body 0 called `base_name` of inertia `base_inertia` (the root link with every link
    /// fixed to it); the bodies and frames fixed to the world are carried by the base.
    /// Error if the base is massless.
    pub fn with_free_flyer(
        &self,
        base_inertia: Inertia<f64>,
        base_name: &str,
    ) -> Result<Model<f64>> {
        if base_inertia.mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::invalid(
                format!("link {base_name:?}"),
                format!(
                    "a floating base needs a root link with inertia (mass > 0), got mass {}",
                    base_inertia.mass
                ),
            ));
        }
        let mut b = ModelBuilder::new(&self.name);
        b.gravity(self.gravity);
        b.add_free_flyer("root_joint", base_name, None, Se3::identity(), base_inertia)?;
        for i in 0..self.nb() {
            let p = Some(self.parent[i].map_or(0, |p| p + 1));
            if self.kind[i] == JointType::FreeFlyer {
                b.add_free_flyer(
                    &self.joint_names[i],
                    &self.body_names[i],
                    p,
                    self.origin[i],
                    self.inertia[i],
                )?;
            } else if self.kind[i] == JointType::Planar {
                b.add_planar(
                    &self.joint_names[i],
                    &self.body_names[i],
                    p,
                    self.origin[i],
                    self.axis[i],
                    self.inertia[i],
                )?;
            } else {
                b.add_joint(
                    &self.joint_names[i],
                    &self.body_names[i],
                    self.kind[i],
                    p,
                    self.origin[i],
                    self.axis[i],
                    self.inertia[i],
                    self.limits[i],
                )?;
            }
        }
        for f in &self.frames {
            b.add_frame(&f.name, Some(f.body.map_or(0, |x| x + 1)), f.placement);
        }
        Ok(b.build())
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
                dof_joint: vec![],
                idx_q: vec![],
                idx_v: vec![],
                nq: 0,
                nv: 0,
                origin: vec![],
                inertia: vec![],
                joint_names: vec![],
                body_names: vec![],
                limits: vec![],
                frames: vec![],
                armature: vec![],
                gravity: Vector3::from(DEFAULT_GRAVITY),
            },
            names: std::collections::HashSet::new(),
        }
    }

    /// Number of moving bodies so far.
    pub fn nb(&self) -> usize {
        self.m.nb()
    }

    /// A new joint's name is unique and its parent exists.
    fn check_new(&self, what: &str, name: &str, parent: Option<usize>) -> Result<()> {
        if self.names.contains(name) {
            return Err(Error::invalid(
                what,
                format!("duplicate joint name {name:?}"),
            ));
        }
        if let Some(p) = parent {
            if p >= self.nb() {
                return Err(Error::invalid(
                    what,
                    format!("parent body {p} does not exist yet"),
                ));
            }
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
        let (axis, ak) = self.check_axis_joint(&what, joint_name, parent, &origin, &axis)?;
        let s = match kind {
            JointType::Prismatic => Motion::new(Vector3::zeros(), axis),
            JointType::FreeFlyer | JointType::Planar => {
                return Err(Error::invalid(
                    &what,
                    format!("a {} joint is added by add_{}", kind.name(), kind.name()),
                ))
            }
            _ => Motion::new(axis, Vector3::zeros()),
        };
        self.push(
            joint_name,
            body_name,
            kind,
            ak,
            parent,
            origin,
            axis,
            &[s],
            inertia,
            limits,
        )
    }

    /// A new joint with an axis: its name unique, its parent existing, its origin finite,
    /// its axis finite and non-zero. Returns the unit axis and its fast path.
    fn check_axis_joint(
        &self,
        what: &str,
        joint_name: &str,
        parent: Option<usize>,
        origin: &Se3<f64>,
        axis: &Vector3<f64>,
    ) -> Result<(Vector3<f64>, AxisKind)> {
        self.check_new(what, joint_name, parent)?;
        let n = axis.norm();
        if !n.is_finite() || n < 1e-12 {
            return Err(Error::invalid(
                what,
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
            return Err(Error::invalid(what, "origin must be finite"));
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
        Ok((axis, ak))
    }

    /// Add a moving body `body_name` with a planar joint `joint_name` (URDF `planar`) under
    /// `parent` (`None`: the world), placed by `origin`: motion in the plane normal to
    /// `axis` (body coordinates, normalized here), 3 coordinates `[x, y, theta]` and 3
    /// velocities `[vx, vy, wz]` in the body frame. The in-plane directions are `e1 = R
    /// e_x`, `e2 = R e_y` with `R` the smallest rotation taking `e_z` to the axis (the
    /// half-turn about `e_x` for `-e_z`): for the axis `e_z`, `x, y` are the coordinates
    /// along `e_x, e_y`, as in Pinocchio's `JointModelPlanar`. Returns the body index.
    pub fn add_planar(
        &mut self,
        joint_name: &str,
        body_name: &str,
        parent: Option<usize>,
        origin: Se3<f64>,
        axis: Vector3<f64>,
        inertia: Inertia<f64>,
    ) -> Result<usize> {
        let what = format!("joint {joint_name:?}");
        let (n, ak) = self.check_axis_joint(&what, joint_name, parent, &origin, &axis)?;
        // R = I + [k]x + [k]x^2 / (1 + c), k = e_z x n, c = n_z (Rodrigues' formula for
        // the rotation taking e_z to n); R e_x and R e_y are its first two columns.
        let (e1, e2) = if n.z < -1.0 + 1e-12 {
            (Vector3::x(), -Vector3::y())
        } else {
            let f = 1.0 / (1.0 + n.z);
            (
                Vector3::new(1.0 - n.x * n.x * f, -n.x * n.y * f, -n.x),
                Vector3::new(-n.x * n.y * f, 1.0 - n.y * n.y * f, -n.y),
            )
        };
        let s = [
            Motion::new(Vector3::zeros(), e1),
            Motion::new(Vector3::zeros(), e2),
            Motion::new(n, Vector3::zeros()),
        ];
        self.push(
            joint_name,
            body_name,
            JointType::Planar,
            ak,
            parent,
            origin,
            n,
            &s,
            inertia,
            Limits::default(),
        )
    }

    /// Add a moving body `body_name` with a free-flyer joint `joint_name` (7 coordinates
    /// `[p; quaternion x y z w]`, 6 velocities `[linear; angular]` in the body frame)
    /// under `parent` (`None`: the world), placed by `origin`. Returns the body index.
    pub fn add_free_flyer(
        &mut self,
        joint_name: &str,
        body_name: &str,
        parent: Option<usize>,
        origin: Se3<f64>,
        inertia: Inertia<f64>,
    ) -> Result<usize> {
        let what = format!("joint {joint_name:?}");
        self.check_new(&what, joint_name, parent)?;
        let e = |k: usize| {
            let mut x = Vector3::zeros();
            x[k % 3] = 1.0;
            if k < 3 {
                Motion::new(Vector3::zeros(), x)
            } else {
                Motion::new(x, Vector3::zeros())
            }
        };
        let s: Vec<Motion<f64>> = (0..6).map(e).collect();
        self.push(
            joint_name,
            body_name,
            JointType::FreeFlyer,
            AxisKind::General,
            parent,
            origin,
            Vector3::zeros(),
            &s,
            inertia,
            Limits::default(),
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        joint_name: &str,
        body_name: &str,
        kind: JointType,
        ak: AxisKind,
        parent: Option<usize>,
        origin: Se3<f64>,
        axis: Vector3<f64>,
        s: &[Motion<f64>],
        inertia: Inertia<f64>,
        limits: Limits,
    ) -> Result<usize> {
        let m = &mut self.m;
        let i = m.nb();
        m.parent.push(parent);
        m.kind.push(kind);
        m.axis_kind.push(ak);
        m.axis.push(axis);
        m.idx_q.push(m.nq);
        m.idx_v.push(m.nv);
        m.nq += kind.nq();
        m.nv += kind.nv();
        for c in s {
            m.s.push(*c);
            m.dof_joint.push(i);
        }
        m.origin.push(origin);
        m.inertia.push(inertia);
        m.joint_names.push(joint_name.to_string());
        self.names.insert(joint_name.to_string());
        m.body_names.push(body_name.to_string());
        m.limits.push(limits);
        Ok(i)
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
    pub fn build(mut self) -> Model<f64> {
        self.m.armature = vec![0.0; self.m.nv];
        self.m
    }
}
