//! The URDF reader: the XML of a robot description to [`UrdfRobot`], the part of the
//! URDF that rigid-body dynamics needs (the URDF format: <https://wiki.ros.org/urdf/XML>).
//!
//! Read: `<robot name>`; each `<link name>` with its first `<inertial>` (`<origin xyz rpy>`,
//! `<mass value>`, `<inertia ixx ixy ixz iyy iyz izz>`); each `<joint name type>` with
//! `<origin>`, `<parent link>`, `<child link>`, `<axis xyz>` and `<limit lower upper effort
//! velocity>`. From URDF 1.1 on (`<robot version="1.1">`) an `<origin>` may give its
//! rotation as `quat_xyzw` instead of `rpy`. Every other element (visuals, collisions,
//! materials, textures, transmissions, `<gazebo>`, `<mimic>`, `<dynamics>`, unknown tags) and
//! all text are skipped unread, so that they can never stop a load.
//!
//! The XML is tokenized by the pull parser of `quick-xml`, which expands no entity beyond
//! the five predefined ones and character references and never reads external resources.
//! The reader keeps only the path from the root to the current element (bounded by
//! [`ReadLimits::max_depth`]), so it runs in linear time and constant stack whatever the
//! nesting; hostile input meets the [`ReadLimits`] (size, depth, element count) and a DTD
//! that declares entities is refused.

use super::spatial::{rpy, Se3};
use crate::error::{Error, Result};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::io::Read;
use std::path::Path;

/// Bounds on what the reader accepts (hostile or broken files meet them, real robot
/// descriptions stay far below).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadLimits {
    /// Largest file or text, in bytes.
    pub max_bytes: usize,
    /// Deepest element nesting (`<robot>` is depth 1).
    pub max_depth: usize,
    /// Most elements in the whole document.
    pub max_elements: usize,
}

impl ReadLimits {
    /// The limits of [`read_urdf_file`] and [`parse_urdf`] unless told otherwise: 64 MiB,
    /// depth 256, 4 million elements (a 100,000-link chain is about 30 MB and 1 million
    /// elements; the deepest URDF of example-robot-data is about 6 levels deep).
    pub const DEFAULT: Self = Self {
        max_bytes: 64 << 20,
        max_depth: 256,
        max_elements: 4_000_000,
    };
}

impl Default for ReadLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A rigid transform as URDF writes it (`<origin>`), already composed.
pub type Pose = Se3<f64>;

/// The parts of a URDF that dynamics needs, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfRobot {
    /// `<robot name>`.
    pub name: String,
    /// `<link>` elements.
    pub links: Vec<UrdfLink>,
    /// `<joint>` elements.
    pub joints: Vec<UrdfJoint>,
}

/// A `<link>`.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfLink {
    /// `name`.
    pub name: String,
    /// The first `<inertial>`; `None`: massless.
    pub inertial: Option<UrdfInertial>,
}

/// An `<inertial>`: mass, the centre-of-mass frame in the link frame, and the inertia
/// tensor about the centre of mass in that frame.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfInertial {
    /// `<origin>` (identity when absent).
    pub origin: Pose,
    /// `<mass value>` (kg).
    pub mass: f64,
    /// `<inertia>` as `[ixx, ixy, ixz, iyy, iyz, izz]` (kg m^2).
    pub inertia: [f64; 6],
}

/// The `type` of a `<joint>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UrdfJointType {
    /// `revolute`.
    Revolute,
    /// `continuous`.
    Continuous,
    /// `prismatic`.
    Prismatic,
    /// `fixed`.
    Fixed,
    /// `floating`.
    Floating,
    /// `planar`.
    Planar,
    /// `spherical` (not in the URDF specification; some tools write it).
    Spherical,
}

impl UrdfJointType {
    /// The word of the `type` attribute.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
            Self::Floating => "floating",
            Self::Planar => "planar",
            Self::Spherical => "spherical",
        }
    }
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "revolute" => Self::Revolute,
            "continuous" => Self::Continuous,
            "prismatic" => Self::Prismatic,
            "fixed" => Self::Fixed,
            "floating" => Self::Floating,
            "planar" => Self::Planar,
            "spherical" => Self::Spherical,
            _ => return None,
        })
    }
}

/// A `<limit>` (absent attributes: `lower = upper = effort = 0`, as urdfdom reads them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UrdfLimit {
    /// `lower` (rad or m).
    pub lower: f64,
    /// `upper` (rad or m).
    pub upper: f64,
    /// `effort` (N m or N).
    pub effort: f64,
    /// `velocity` (rad/s or m/s; required).
    pub velocity: f64,
}

/// A `<joint>`.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfJoint {
    /// `name`.
    pub name: String,
    /// `type`.
    pub kind: UrdfJointType,
    /// `<origin>`: the joint frame in the parent link frame (identity when absent).
    pub origin: Pose,
    /// `<parent link>`.
    pub parent: String,
    /// `<child link>`.
    pub child: String,
    /// `<axis xyz>` as written (default `1 0 0`).
    pub axis: [f64; 3],
    /// `<limit>`, if present.
    pub limit: Option<UrdfLimit>,
}

/// The text of the URDF file at `path`, read only if it is a regular file (a FIFO,
/// device or directory is refused before it is opened, so `/dev/zero` or a pipe never
/// blocks or floods) of at most `limits.max_bytes` bytes of UTF-8.
pub fn read_urdf_file(path: &Path, limits: &ReadLimits) -> Result<String> {
    let cannot = |why: String| {
        Error::invalid(
            "path",
            format!("cannot read URDF file {}: {why}", path.display()),
        )
    };
    let check = |meta: &std::fs::Metadata| -> Result<()> {
        if !meta.is_file() {
            let what = if meta.is_dir() {
                "a directory"
            } else {
                "not a regular file (a device, FIFO or socket)"
            };
            return Err(cannot(format!("it is {what}; expected a regular file")));
        }
        if meta.len() > limits.max_bytes as u64 {
            return Err(cannot(format!(
                "its size of {} bytes exceeds the limit of {} bytes",
                meta.len(),
                limits.max_bytes
            )));
        }
        Ok(())
    };
    // Follows symbolic links; the check comes before `open`, which would block on a FIFO.
    check(&std::fs::metadata(path).map_err(|e| cannot(e.to_string()))?)?;
    let file = std::fs::File::open(path).map_err(|e| cannot(e.to_string()))?;
    // The same check on what was opened, should the path have changed in between.
    check(&file.metadata().map_err(|e| cannot(e.to_string()))?)?;
    let mut bytes = Vec::new();
    file.take(limits.max_bytes as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| cannot(e.to_string()))?;
    if bytes.len() > limits.max_bytes {
        return Err(cannot(format!(
            "it grew beyond the limit of {} bytes while being read",
            limits.max_bytes
        )));
    }
    String::from_utf8(bytes).map_err(|e| cannot(format!("it is not UTF-8 text ({e})")))
}

/// What the element at some depth is, for the reader's path from the root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ctx {
    Robot,
    Link(usize),
    Inertial(usize),
    Joint(usize),
    Skipped,
}

/// A link's inertial while it is being read.
#[derive(Default)]
struct InertialParts {
    origin: Option<Pose>,
    mass: Option<f64>,
    inertia: Option<[f64; 6]>,
}

/// A joint while it is being read.
struct JointParts {
    name: String,
    kind: UrdfJointType,
    origin: Option<Pose>,
    parent: Option<String>,
    child: Option<String>,
    axis: Option<[f64; 3]>,
    limit: Option<UrdfLimit>,
}

struct Parser<'a> {
    text: &'a str,
    reader: Reader<&'a [u8]>,
    version_1_1: bool,
    name: Option<String>,
    links: Vec<UrdfLink>,
    inertial: Vec<InertialParts>,
    inertial_done: Vec<bool>,
    joints: Vec<JointParts>,
}

/// Parse URDF text into [`UrdfRobot`] (no model checks yet: those are
/// [`super::urdf::from_urdf_robot`]'s). Errors name the element and attribute at fault.
pub fn parse_urdf(text: &str, limits: &ReadLimits) -> Result<UrdfRobot> {
    if text.len() > limits.max_bytes {
        return Err(Error::invalid(
            "urdf",
            format!(
                "the text of {} bytes exceeds the limit of {} bytes",
                text.len(),
                limits.max_bytes
            ),
        ));
    }
    let mut reader = Reader::from_str(text);
    let cfg = reader.config_mut();
    cfg.check_end_names = true;
    cfg.allow_unmatched_ends = false;
    cfg.allow_dangling_amp = false;
    Parser {
        text,
        reader,
        version_1_1: false,
        name: None,
        links: vec![],
        inertial: vec![],
        inertial_done: vec![],
        joints: vec![],
    }
    .run(limits)
}

fn malformed(msg: impl std::fmt::Display) -> Error {
    Error::invalid("urdf", format!("malformed URDF: {msg}"))
}

impl<'a> Parser<'a> {
    /// 1-based line of byte offset `pos` (for error messages only: linear in `pos`).
    fn line(&self, pos: u64) -> usize {
        line_of(self.text, pos)
    }

    fn run(mut self, limits: &ReadLimits) -> Result<UrdfRobot> {
        let mut path: Vec<Ctx> = Vec::new();
        let mut elements = 0usize;
        let mut root_done = false;
        loop {
            let ev = match self.reader.read_event() {
                Ok(ev) => ev,
                Err(e) => {
                    let at = self.line(self.reader.error_position());
                    return Err(malformed(format!("{e} (line {at})")));
                }
            };
            let (start, empty) = match ev {
                Event::Start(s) => (s, false),
                Event::Empty(s) => (s, true),
                Event::End(_) => {
                    path.pop();
                    if path.is_empty() {
                        root_done = true;
                    }
                    continue;
                }
                Event::DocType(d) => {
                    let d = d.decode().map_err(malformed)?;
                    if d.contains("<!ENTITY") {
                        return Err(Error::invalid(
                            "urdf",
                            "entity declarations (<!ENTITY ...> in the DOCTYPE) are refused: a URDF needs none",
                        ));
                    }
                    continue;
                }
                Event::GeneralRef(r) => {
                    let known = r.is_char_ref()
                        || r.decode().ok().is_some_and(|n| {
                            quick_xml::escape::resolve_predefined_entity(&n).is_some()
                        });
                    if !known {
                        return Err(Error::invalid(
                            "urdf",
                            format!(
                                "unknown entity &{}; (line {}): only the predefined XML entities are read",
                                String::from_utf8_lossy(&r),
                                self.line(self.reader.buffer_position())
                            ),
                        ));
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            elements += 1;
            if elements > limits.max_elements {
                return Err(Error::invalid(
                    "urdf",
                    format!(
                        "more than the limit of {} elements (line {})",
                        limits.max_elements,
                        self.line(self.reader.buffer_position())
                    ),
                ));
            }
            if path.len() + 1 > limits.max_depth {
                return Err(Error::invalid(
                    "urdf",
                    format!(
                        "elements nested {} deep exceed the depth limit of {} (line {})",
                        path.len() + 1,
                        limits.max_depth,
                        self.line(self.reader.buffer_position())
                    ),
                ));
            }
            if root_done {
                return Err(malformed(format!(
                    "an element after the root <robot> closed (line {})",
                    self.line(self.reader.buffer_position())
                )));
            }
            let ctx = self.element(path.last().copied(), &start)?;
            if !empty {
                path.push(ctx);
            } else if path.is_empty() {
                root_done = true;
            }
        }
        if !path.is_empty() {
            return Err(malformed(format!(
                "the document ends inside {} unclosed element(s)",
                path.len()
            )));
        }
        let name = self.name.ok_or_else(|| malformed("no <robot> element"))?;
        let mut links = self.links;
        for (k, parts) in self.inertial.into_iter().enumerate() {
            if !self.inertial_done[k] {
                continue;
            }
            let what = format!("link {:?}: <inertial>", links[k].name);
            links[k].inertial = Some(UrdfInertial {
                origin: parts.origin.unwrap_or_else(Se3::identity),
                mass: present(parts.mass, &what, "<mass value=...>")?,
                inertia: present(parts.inertia, &what, "<inertia ixx=... izz=...>")?,
            });
        }
        let joints = self
            .joints
            .into_iter()
            .map(|j| {
                let what = format!("joint {:?}", j.name);
                Ok(UrdfJoint {
                    parent: present(j.parent, &what, "<parent link=...>")?,
                    child: present(j.child, &what, "<child link=...>")?,
                    name: j.name,
                    kind: j.kind,
                    origin: j.origin.unwrap_or_else(Se3::identity),
                    axis: j.axis.unwrap_or([1.0, 0.0, 0.0]),
                    limit: j.limit,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(UrdfRobot {
            name,
            links,
            joints,
        })
    }

    /// Read one start (or empty) element under `parent`; what it is on the path.
    fn element(&mut self, parent: Option<Ctx>, e: &BytesStart<'_>) -> Result<Ctx> {
        let tag = e.name();
        let tag = tag.as_ref();
        // Attributes are read only of the elements that count (skipped ones stay unread).
        let (text, pos) = (self.text, self.reader.buffer_position());
        let attrs = || Attrs::read(e, || line_of(text, pos));
        Ok(match parent {
            None => {
                let attrs = attrs()?;
                if tag != b"robot" {
                    return Err(malformed(format!(
                        "the root element must be <robot>, got <{}>",
                        String::from_utf8_lossy(tag)
                    )));
                }
                self.name = Some(attrs.req("<robot>", "name")?.to_string());
                self.version_1_1 = attrs.get("version").is_some_and(|v| {
                    let mut it = v.trim().splitn(2, '.');
                    let major: u32 = it.next().and_then(|s| s.parse().ok()).unwrap_or(1);
                    let minor: u32 = it.next().and_then(|s| s.parse().ok()).unwrap_or(0);
                    (major, minor) >= (1, 1)
                });
                Ctx::Robot
            }
            Some(Ctx::Robot) => match tag {
                b"link" => {
                    let attrs = attrs()?;
                    let name = attrs.req("<link>", "name")?.to_string();
                    self.links.push(UrdfLink {
                        name,
                        inertial: None,
                    });
                    self.inertial.push(InertialParts::default());
                    self.inertial_done.push(false);
                    Ctx::Link(self.links.len() - 1)
                }
                b"joint" => {
                    let attrs = attrs()?;
                    let name = attrs.req("<joint>", "name")?.to_string();
                    let what = format!("joint {name:?}");
                    let t = attrs.req(&what, "type")?;
                    let kind = UrdfJointType::parse(t).ok_or_else(|| {
                        Error::invalid(
                            &what,
                            format!(
                                "unknown joint type {t:?} (URDF knows revolute, continuous, prismatic, fixed, floating, planar)"
                            ),
                        )
                    })?;
                    self.joints.push(JointParts {
                        name,
                        kind,
                        origin: None,
                        parent: None,
                        child: None,
                        axis: None,
                        limit: None,
                    });
                    Ctx::Joint(self.joints.len() - 1)
                }
                _ => Ctx::Skipped,
            },
            Some(Ctx::Link(k)) => {
                // The first <inertial> counts (as in urdfdom); later ones are skipped.
                if tag == b"inertial" && !self.inertial_done[k] {
                    self.inertial_done[k] = true;
                    Ctx::Inertial(k)
                } else {
                    Ctx::Skipped
                }
            }
            Some(Ctx::Inertial(k)) => {
                let what = format!("link {:?}: <inertial>", self.links[k].name);
                let p = &mut self.inertial[k];
                match tag {
                    b"origin" if p.origin.is_none() => {
                        p.origin = Some(origin(&attrs()?, &what, self.version_1_1)?)
                    }
                    b"mass" if p.mass.is_none() => {
                        p.mass = Some(attrs()?.num(&format!("{what} <mass>"), "value")?)
                    }
                    b"inertia" if p.inertia.is_none() => {
                        let w = format!("{what} <inertia>");
                        let attrs = attrs()?;
                        let mut i = [0.0; 6];
                        for (v, key) in i.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"])
                        {
                            *v = attrs.num(&w, key)?;
                        }
                        p.inertia = Some(i);
                    }
                    _ => {}
                }
                Ctx::Skipped
            }
            Some(Ctx::Joint(k)) => {
                let v11 = self.version_1_1;
                let j = &mut self.joints[k];
                let what = format!("joint {:?}", j.name);
                match tag {
                    b"origin" if j.origin.is_none() => {
                        j.origin = Some(origin(&attrs()?, &what, v11)?)
                    }
                    b"parent" if j.parent.is_none() => {
                        j.parent = Some(
                            attrs()?
                                .req(&format!("{what} <parent>"), "link")?
                                .to_string(),
                        )
                    }
                    b"child" if j.child.is_none() => {
                        j.child = Some(
                            attrs()?
                                .req(&format!("{what} <child>"), "link")?
                                .to_string(),
                        )
                    }
                    b"axis" if j.axis.is_none() => {
                        let attrs = attrs()?;
                        j.axis = Some(match attrs.get("xyz") {
                            Some(_) => attrs.vec3(&format!("{what} <axis>"), "xyz")?,
                            None => [1.0, 0.0, 0.0],
                        })
                    }
                    b"limit" if j.limit.is_none() => {
                        let w = format!("{what} <limit>");
                        let attrs = attrs()?;
                        let opt = |key: &str| -> Result<f64> {
                            Ok(match attrs.get(key) {
                                Some(_) => attrs.num(&w, key)?,
                                None => 0.0,
                            })
                        };
                        j.limit = Some(UrdfLimit {
                            lower: opt("lower")?,
                            upper: opt("upper")?,
                            effort: opt("effort")?,
                            velocity: attrs.num(&w, "velocity")?,
                        });
                    }
                    _ => {}
                }
                Ctx::Skipped
            }
            Some(Ctx::Skipped) => Ctx::Skipped,
        })
    }
}

/// An `<origin xyz rpy>` (or `quat_xyzw` from URDF 1.1 on) as a transform.
fn origin(attrs: &Attrs, what: &str, version_1_1: bool) -> Result<Pose> {
    let w = format!("{what} <origin>");
    let xyz = match attrs.get("xyz") {
        Some(_) => attrs.vec3(&w, "xyz")?,
        None => [0.0; 3],
    };
    let quat = if version_1_1 {
        attrs.get("quat_xyzw")
    } else {
        None
    };
    let rot = match (quat, attrs.get("rpy")) {
        (Some(_), Some(_)) => {
            return Err(Error::invalid(
                &w,
                "both rpy and quat_xyzw are given; use one",
            ))
        }
        (Some(q), None) => {
            let v = numbers(&w, "quat_xyzw", q)?;
            let [x, y, z, qw] = <[f64; 4]>::try_from(v.as_slice()).map_err(|_| {
                Error::invalid(&w, format!("quat_xyzw: expected 4 numbers, got {q:?}"))
            })?;
            let q = Quaternion::new(qw, x, y, z);
            if q.norm() == 0.0 {
                return Err(Error::invalid(
                    &w,
                    "quat_xyzw: expected a non-zero quaternion, got 0 0 0 0",
                ));
            }
            UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .into_inner()
        }
        (None, Some(_)) => {
            let [r, p, y] = attrs.vec3(&w, "rpy")?;
            rpy(r, p, y)
        }
        (None, None) => nalgebra::Matrix3::identity(),
    };
    Ok(Se3::new(rot, Vector3::from(xyz)))
}

/// The element `tag` that `what` requires.
fn present<T>(v: Option<T>, what: &str, tag: &str) -> Result<T> {
    v.ok_or_else(|| Error::invalid(what, format!("missing {tag}")))
}

/// 1-based line of byte offset `pos` in `text`.
fn line_of(text: &str, pos: u64) -> usize {
    let pos = (pos as usize).min(text.len());
    1 + text.as_bytes()[..pos]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// Space-separated finite numbers of attribute `key` (value `s`) of `what`.
fn numbers(what: &str, key: &str, s: &str) -> Result<Vec<f64>> {
    s.split_ascii_whitespace()
        .map(|t| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(Error::invalid(
                what,
                format!("{key}: expected finite numbers, got {s:?}"),
            )),
        })
        .collect()
}

/// The attributes of one element, unescaped.
struct Attrs {
    kv: Vec<(String, String)>,
}

impl Attrs {
    /// `line`: where the element is, for an error message.
    fn read(e: &BytesStart<'_>, line: impl Fn() -> usize) -> Result<Self> {
        let mut kv = Vec::new();
        let mut keys = std::collections::HashSet::new();
        // quick-xml's own duplicate check compares each key with all before it (quadratic
        // in the attribute count); a hash set does it in linear time.
        for a in e.attributes().with_checks(false) {
            let a = a.map_err(|err| malformed(format!("{err} (line {})", line())))?;
            let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            if !keys.insert(key.clone()) {
                return Err(malformed(format!(
                    "attribute {key} given twice (line {})",
                    line()
                )));
            }
            let value = a.unescape_value().map_err(|err| {
                Error::invalid(
                    "urdf",
                    format!(
                        "attribute {key} (line {}): {err}: only the predefined XML entities are read",
                        line()
                    ),
                )
            })?;
            kv.push((key, value.into_owned()));
        }
        Ok(Self { kv })
    }
    fn get(&self, key: &str) -> Option<&str> {
        self.kv
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    fn req(&self, what: &str, key: &str) -> Result<&str> {
        self.get(key)
            .ok_or_else(|| Error::invalid(what, format!("missing attribute {key}")))
    }
    fn num(&self, what: &str, key: &str) -> Result<f64> {
        let s = self.req(what, key)?;
        match numbers(what, key, s)?.as_slice() {
            [x] => Ok(*x),
            _ => Err(Error::invalid(
                what,
                format!("{key}: expected one number, got {s:?}"),
            )),
        }
    }
    fn vec3(&self, what: &str, key: &str) -> Result<[f64; 3]> {
        let s = self.req(what, key)?;
        <[f64; 3]>::try_from(numbers(what, key, s)?.as_slice())
            .map_err(|_| Error::invalid(what, format!("{key}: expected 3 numbers, got {s:?}")))
    }
}
