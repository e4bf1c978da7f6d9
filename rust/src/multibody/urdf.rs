//! Kinematic trees from URDF (parsed by the `urdf-rs` crate).
//!
//! Read: links' `<inertial>` (mass, origin xyz/rpy of the centre-of-mass frame, inertia
//! tensor in that frame), joints' `<origin>` (xyz, rpy = `Rz(yaw) Ry(pitch) Rx(roll)`),
//! `<axis>` (normalized; default x), `<limit>`, types `revolute`, `continuous`,
//! `prismatic`, `fixed`. Ignored: visuals, collisions, meshes, materials, transmissions,
//! `<mimic>` (a mimic joint stays an independent joint, as in Pinocchio's default),
//! `<dynamics>` (damping/friction). A link without `<inertial>` is massless.
//!
//! The root link (the only link that is no joint's child) is fixed to the world. Joints
//! are numbered depth-first from the root, children in file order. Fixed joints are
//! merged into their parent body; every link keeps a frame of its own name.
//!
//! Errors (all [`Error::Invalid`] or [`Error::Unsupported`], naming the joint or link):
//! malformed XML, `floating`/`planar`/`spherical` joints, a joint whose parent or child
//! link does not exist, a link that is the child of two joints, a cycle, several roots,
//! negative or non-finite mass, an inertia tensor that is not symmetric positive
//! semi-definite, a zero axis.

use super::model::{check_inertial, JointType, Limits, Model, ModelBuilder};
use super::spatial::{rpy, Inertia, Se3};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

fn pose(p: &urdf_rs::Pose) -> Se3<f64> {
    let r = p.rpy.0;
    Se3::new(rpy(r[0], r[1], r[2]), Vector3::from(p.xyz.0))
}

/// A model from a URDF file.
pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model<f64>> {
    let p = path.as_ref();
    let text = std::fs::read_to_string(p).map_err(|e| {
        Error::invalid(
            "path",
            format!("cannot read URDF file {}: {e}", p.display()),
        )
    })?;
    from_urdf_str(&text)
}

/// A model from URDF text.
pub fn from_urdf_str(text: &str) -> Result<Model<f64>> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| Error::invalid("urdf", format!("malformed URDF: {e}")))?;
    from_urdf_robot(&robot)
}

/// A model from a parsed `urdf_rs::Robot`.
pub fn from_urdf_robot(robot: &urdf_rs::Robot) -> Result<Model<f64>> {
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
        match j.joint_type {
            urdf_rs::JointType::Floating
            | urdf_rs::JointType::Planar
            | urdf_rs::JointType::Spherical => {
                return Err(Error::Unsupported(format!(
                    "{what}: joint type {:?} (supported: revolute, continuous, prismatic, fixed)",
                    j.joint_type
                )))
            }
            _ => {}
        }
        let p = *link_idx.get(j.parent.link.as_str()).ok_or_else(|| {
            Error::invalid(
                &what,
                format!("parent link {:?} does not exist", j.parent.link),
            )
        })?;
        let c = *link_idx.get(j.child.link.as_str()).ok_or_else(|| {
            Error::invalid(
                &what,
                format!("child link {:?} does not exist", j.child.link),
            )
        })?;
        if p == c {
            return Err(Error::invalid(
                &what,
                format!("cycle: link {:?} is its own parent", j.parent.link),
            ));
        }
        if let Some(other) = parent_joint[c] {
            return Err(Error::invalid(
                &what,
                format!(
                    "link {:?} is already the child of joint {:?}: a link has one parent (a cycle or a closed chain)",
                    j.child.link, robot.joints[other].name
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
        let i = &l.inertial;
        let t = &i.inertia;
        let ic = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        let o = pose(&i.origin);
        check_inertial(&format!("link {:?}", l.name), i.mass.value, &o.pos, &ic)?;
    }
    let link_inertia = |l: usize| -> Inertia<f64> {
        let i = &robot.links[l].inertial;
        let t = &i.inertia;
        let ic = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        Inertia::from_com(i.mass.value, Vector3::zeros(), ic).transformed(&pose(&i.origin))
    };

    let mut b = ModelBuilder::new(&robot.name);
    // where each link's frame is: (body, placement in body)
    let mut at: Vec<Option<(Option<usize>, Se3<f64>)>> = vec![None; robot.links.len()];
    at[root] = Some((None, Se3::identity()));
    b.add_frame(&robot.links[root].name, None, Se3::identity());
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(k) = stack.pop() {
        let j = &robot.joints[k];
        let what = format!("joint {:?}", j.name);
        let p = link_idx[j.parent.link.as_str()];
        let c = link_idx[j.child.link.as_str()];
        let (pbody, pplace) = at[p].expect("parent visited before child");
        let origin = pplace.mul(&pose(&j.origin));
        if origin
            .rot
            .iter()
            .chain(origin.pos.iter())
            .any(|x| !x.is_finite())
        {
            return Err(Error::invalid(&what, "origin must be finite"));
        }
        let here = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                b.attach_inertia(pbody, &origin, &link_inertia(c));
                (pbody, origin)
            }
            ref t => {
                let kind = match t {
                    urdf_rs::JointType::Revolute => JointType::Revolute,
                    urdf_rs::JointType::Continuous => JointType::Continuous,
                    _ => JointType::Prismatic,
                };
                let lim = &j.limit;
                let limits = if kind == JointType::Continuous {
                    Limits {
                        effort: lim.effort,
                        velocity: lim.velocity,
                        ..Limits::default()
                    }
                } else {
                    Limits {
                        lower: lim.lower,
                        upper: lim.upper,
                        effort: lim.effort,
                        velocity: lim.velocity,
                    }
                };
                let body = b.add_joint(
                    &j.name,
                    &robot.links[c].name,
                    kind,
                    pbody,
                    origin,
                    Vector3::from(j.axis.xyz.0),
                    link_inertia(c),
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

/// A floating-base model from URDF text: the root link becomes a free-flying base (a
/// free-flyer root joint `root_joint`, see [`Model::with_free_flyer`]); every link fixed
/// to the root is merged into the base. Error if the merged base has no mass.
pub fn from_urdf_str_floating(text: &str) -> Result<Model<f64>> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| Error::invalid("urdf", format!("malformed URDF: {e}")))?;
    let tree = from_urdf_robot(&robot)?;
    let mut base = Inertia::zero();
    let mut base_name = String::new();
    for f in tree.frames() {
        if f.body.is_some() {
            continue;
        }
        if base_name.is_empty() {
            base_name = f.name.clone();
        }
        if let Some(l) = robot.links.iter().find(|l| l.name == f.name) {
            let i = &l.inertial;
            let t = &i.inertia;
            let ic = Matrix3::new(
                t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
            );
            let li =
                Inertia::from_com(i.mass.value, Vector3::zeros(), ic).transformed(&pose(&i.origin));
            base = base.add(&li.transformed(&f.placement));
        }
    }
    tree.with_free_flyer(base, &base_name)
}
