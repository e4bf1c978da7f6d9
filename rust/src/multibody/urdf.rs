//! Kinematic trees from URDF (read by [`super::urdf_reader`]).
//!
//! Read: links' `<inertial>` (mass, origin xyz/rpy of the centre-of-mass frame, inertia
//! tensor in that frame), joints' `<origin>` (xyz, rpy = `Rz(yaw) Ry(pitch) Rx(roll)`),
//! `<axis>` (normalized; default x), `<limit>`, types `revolute`, `continuous`,
//! `prismatic`, `fixed`. Ignored: visuals, collisions, meshes, materials, textures,
//! transmissions, unknown elements, `<mimic>` (a mimic joint stays an independent joint,
//! as in Pinocchio's default), `<dynamics>` (damping/friction). A link without
//! `<inertial>` is massless.
//!
//! The root link (the only link that is no joint's child) is fixed to the world. Joints
//! are numbered depth-first from the root, children in file order. Fixed joints are
//! merged into their parent body; every link keeps a frame of its own name.
//!
//! Errors (all [`Error::Invalid`] or [`Error::Unsupported`], naming the joint or link):
//! malformed XML, a file or text beyond the [`ReadLimits`], `floating`/`planar`/`spherical`
//! joints, a joint whose parent or child link does not exist, a link that is the child of
//! two joints, a cycle, several roots, negative or non-finite mass, non-finite numbers,
//! a zero axis, and an inertia tensor that is not symmetric positive semi-definite unless
//! [`UrdfOptions::allow_indefinite_inertia`] accepts it (as Pinocchio does, which takes
//! the tensor as written).

use super::model::{
    check_inertia_psd, check_inertial_finite, JointType, Limits, Model, ModelBuilder,
};
use super::spatial::{Inertia, Se3};
pub use super::urdf_reader::{
    parse_urdf, read_urdf_file, ReadLimits, UrdfInertial, UrdfJoint, UrdfJointType, UrdfLimit,
    UrdfLink, UrdfRobot,
};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// The name of [`UrdfOptions::allow_indefinite_inertia`] wherever users set it (the keyword
/// of the Python loaders) and wherever a message points to it.
pub const ALLOW_INDEFINITE_INERTIA: &str = "allow_indefinite_inertia";

/// How the URDF loaders read and check a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UrdfOptions {
    /// Accept a link inertia tensor that is not positive semi-definite (rounding in an
    /// exported file, e.g. an eigenvalue of -3.5e-8, or a wrong tensor), using it as
    /// written as Pinocchio does. Default `false`: such a tensor is an error naming the
    /// link and this option.
    pub allow_indefinite_inertia: bool,
    /// Bounds on the file or text (see [`ReadLimits::DEFAULT`]).
    pub limits: ReadLimits,
}

impl UrdfOptions {
    /// The defaults of every loader.
    pub const DEFAULT: Self = Self {
        allow_indefinite_inertia: false,
        limits: ReadLimits::DEFAULT,
    };
}

impl Default for UrdfOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A model from a URDF file (default [`UrdfOptions`]).
pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model<f64>> {
    from_urdf_file_with(path, &UrdfOptions::DEFAULT)
}

/// A model from a URDF file; only a regular file within the limits is read (see
/// [`read_urdf_file`]).
pub fn from_urdf_file_with(path: impl AsRef<Path>, opts: &UrdfOptions) -> Result<Model<f64>> {
    from_urdf_str_with(&read_urdf_file(path.as_ref(), &opts.limits)?, opts)
}

/// A model from URDF text (default [`UrdfOptions`]).
pub fn from_urdf_str(text: &str) -> Result<Model<f64>> {
    from_urdf_str_with(text, &UrdfOptions::DEFAULT)
}

/// A model from URDF text.
pub fn from_urdf_str_with(text: &str, opts: &UrdfOptions) -> Result<Model<f64>> {
    from_urdf_robot(&parse_urdf(text, &opts.limits)?, opts)
}

/// The spatial inertia of a link in its own frame (zero without `<inertial>`).
fn link_inertia(l: &UrdfLink) -> Inertia<f64> {
    match &l.inertial {
        None => Inertia::zero(),
        Some(i) => {
            Inertia::from_com(i.mass, Vector3::zeros(), inertia_matrix(i)).transformed(&i.origin)
        }
    }
}

fn inertia_matrix(i: &UrdfInertial) -> Matrix3<f64> {
    let [xx, xy, xz, yy, yz, zz] = i.inertia;
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// A model from a read [`UrdfRobot`]: the one place where a URDF becomes a [`Model`].
pub fn from_urdf_robot(robot: &UrdfRobot, opts: &UrdfOptions) -> Result<Model<f64>> {
    let mut link_idx: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_idx.insert(l.name.as_str(), k).is_some() {
            return Err(Error::invalid(
                format!("link {:?}", l.name),
                "duplicate link name",
            ));
        }
    }
    if robot.links.is_empty() {
        return Err(Error::invalid("urdf", "the robot has no links"));
    }
    // parent joint of each link; children joints of each link (file order)
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![vec![]; robot.links.len()];
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    for (k, j) in robot.joints.iter().enumerate() {
        let what = format!("joint {:?}", j.name);
        if joint_names.insert(j.name.as_str(), k).is_some() {
            return Err(Error::invalid(&what, "duplicate joint name"));
        }
        if j.kind == UrdfJointType::Spherical {
            return Err(Error::Unsupported(format!(
                "{what}: joint type {:?} is not supported (supported: revolute, continuous, \
                 prismatic, floating, planar, fixed). Floating base: the floating-base \
                 loaders (Python: floating_base=True) make the root link free-flying",
                j.kind.as_str()
            )));
        }
        let p = *link_idx.get(j.parent.as_str()).ok_or_else(|| {
            Error::invalid(&what, format!("parent link {:?} does not exist", j.parent))
        })?;
        let c = *link_idx.get(j.child.as_str()).ok_or_else(|| {
            Error::invalid(&what, format!("child link {:?} does not exist", j.child))
        })?;
        if p == c {
            return Err(Error::invalid(
                &what,
                format!("cycle: link {:?} is its own parent", j.parent),
            ));
        }
        if let Some(other) = parent_joint[c] {
            return Err(Error::invalid(
                &what,
                format!(
                    "link {:?} is already the child of joint {:?}: a link has one parent (a cycle or a closed chain)",
                    j.child, robot.joints[other].name
                ),
            ));
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            let j = &robot.joints[0];
            return Err(Error::invalid(
                format!("joint {:?}", j.name),
                "cycle: every link is some joint's child, so there is no root link",
            ));
        }
        many => {
            return Err(Error::invalid(
                "urdf",
                format!(
                "several root links (links that are no joint's child): {:?}; a URDF is one tree",
                many.iter()
                    .map(|&l| robot.links[l].name.as_str())
                    .collect::<Vec<_>>()
            ),
            ))
        }
    };
    // inertial checks
    for l in &robot.links {
        let Some(i) = &l.inertial else { continue };
        let what = format!("link {:?}", l.name);
        let ic = inertia_matrix(i);
        check_inertial_finite(&what, i.mass, &i.origin.pos, &ic)?;
        if !opts.allow_indefinite_inertia {
            check_inertia_psd(
                &what,
                &ic,
                &format!(
                    "; the option {ALLOW_INDEFINITE_INERTIA} (default false) accepts it as written, as Pinocchio does"
                ),
            )?;
        }
    }

    let mut b = ModelBuilder::new(&robot.name);
    // where each link's frame is: (body, placement in body)
    let mut at: Vec<Option<(Option<usize>, Se3<f64>)>> = vec![None; robot.links.len()];
    at[root] = Some((None, Se3::identity()));
    b.add_frame(&robot.links[root].name, None, Se3::identity());
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(k) = stack.pop() {
        let j = &robot.joints[k];
        let what = format!("joint {:?}", j.name);
        let p = link_idx[j.parent.as_str()];
        let c = link_idx[j.child.as_str()];
        let (pbody, pplace) = at[p].expect("parent visited before child");
        let origin = pplace.mul(&j.origin);
        if origin
            .rot
            .iter()
            .chain(origin.pos.iter())
            .any(|x| !x.is_finite())
        {
            return Err(Error::invalid(&what, "origin must be finite"));
        }
        let here = match j.kind {
            UrdfJointType::Fixed => {
                b.attach_inertia(pbody, &origin, &link_inertia(&robot.links[c]));
                (pbody, origin)
            }
            // Six degrees of freedom anywhere in the tree, as Pinocchio's URDF reader maps
            // it (`JointModelFreeFlyer`); limits do not apply.
            UrdfJointType::Floating => {
                let body = b.add_free_flyer(
                    &j.name,
                    &robot.links[c].name,
                    pbody,
                    origin,
                    link_inertia(&robot.links[c]),
                )?;
                (Some(body), Se3::identity())
            }
            // Motion in the plane normal to the <axis> (the URDF's meaning of the axis of a
            // planar joint; Pinocchio's reader takes the normal e_z whatever the axis, so
            // the two agree for the axis e_z); no position limits.
            UrdfJointType::Planar => {
                let body = b.add_planar(
                    &j.name,
                    &robot.links[c].name,
                    pbody,
                    origin,
                    Vector3::from(j.axis),
                    link_inertia(&robot.links[c]),
                )?;
                (Some(body), Se3::identity())
            }
            t => {
                let kind = match t {
                    UrdfJointType::Revolute => JointType::Revolute,
                    UrdfJointType::Continuous => JointType::Continuous,
                    _ => JointType::Prismatic,
                };
                // no <limit>: unbounded; a continuous joint has no position limits
                let limits = match (&j.limit, kind) {
                    (None, _) => Limits::default(),
                    (Some(lim), JointType::Continuous) => Limits {
                        effort: lim.effort,
                        velocity: lim.velocity,
                        ..Limits::default()
                    },
                    (Some(lim), _) => Limits {
                        lower: lim.lower,
                        upper: lim.upper,
                        effort: lim.effort,
                        velocity: lim.velocity,
                    },
                };
                let body = b.add_joint(
                    &j.name,
                    &robot.links[c].name,
                    kind,
                    pbody,
                    origin,
                    Vector3::from(j.axis),
                    link_inertia(&robot.links[c]),
                    limits,
                )?;
                (Some(body), Se3::identity())
            }
        };
        at[c] = Some(here);
        b.add_frame(&robot.links[c].name, here.0, here.1);
        stack.extend(children[c].iter().rev().copied());
    }
    if let Some(l) = (0..robot.links.len()).find(|&l| at[l].is_none()) {
        let j = parent_joint[l]
            .map(|k| robot.joints[k].name.as_str())
            .unwrap_or("?");
        return Err(Error::invalid(
            format!("joint {j:?}"),
            format!(
                "cycle: link {:?} is not reachable from the root link {:?}",
                robot.links[l].name, robot.links[root].name
            ),
        ));
    }
    Ok(b.build())
}

/// A floating-base model from URDF text (default [`UrdfOptions`]): the root link becomes
/// a free-flying base (a free-flyer root joint `root_joint`, see
/// [`Model::with_free_flyer`]); every link fixed to the root is merged into the base.
/// Error if the merged base has no mass.
pub fn from_urdf_str_floating(text: &str) -> Result<Model<f64>> {
    from_urdf_str_floating_with(text, &UrdfOptions::DEFAULT)
}

/// A floating-base model from URDF text, as [`from_urdf_str_floating`].
pub fn from_urdf_str_floating_with(text: &str, opts: &UrdfOptions) -> Result<Model<f64>> {
    let robot = parse_urdf(text, &opts.limits)?;
    let tree = from_urdf_robot(&robot, opts)?;
    let link_idx: HashMap<&str, &UrdfLink> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut base = Inertia::zero();
    let mut base_name = String::new();
    for f in tree.frames() {
        if f.body.is_some() {
            continue;
        }
        if base_name.is_empty() {
            base_name = f.name.clone();
        }
        if let Some(l) = link_idx.get(f.name.as_str()) {
            base = base.add(&link_inertia(l).transformed(&f.placement));
        }
    }
    tree.with_free_flyer(base, &base_name)
}
