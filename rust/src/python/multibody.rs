//! `_core.Robot`: a kinematic tree (URDF, DH, modified DH), fixed or on a free-flying
//! base, with its dynamics algorithms.
//!
//! Thin layer: arrays in, errors out. The model sits behind an `RwLock` (only `gravity`
//! ever changes) and a preallocated workspace behind a `Mutex`, so that a single
//! configuration runs without allocating in Rust and without releasing the GIL (both
//! would cost more than the algorithm); batches `(N, len)` release the GIL and run in
//! parallel with one workspace per worker thread (`multibody::batch`). Arguments are one
//! row `(len,)` or a batch `(N, len)` (`len` = `nq` for configurations, `nv` for
//! velocities, accelerations and torques); a `(len,)` companion is shared by the batch.

use super::convert::{
    detached, f64_array, fext_arg, guard, out_array, output, shape_err, to_py, type_msg_err,
    urdf_options, urdf_text, value_err, write, RowArgs,
};
use crate::error::{check_finite, Result};
use crate::multibody::batch::Workspace;
use crate::multibody::dh::{from_dh, DhConvention, DhRow};
use crate::multibody::{
    aba, batch, centroidal, configuration, coriolis, crba, derivatives, energy, frames, kinematics,
    rnea, urdf, JointType, Model, Se3,
};
use crate::validate;
use nalgebra::{Matrix3, Matrix4, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use std::sync::{Mutex, MutexGuard, RwLock, RwLockReadGuard};

/// A robot (kinematic tree) with its rigid-body dynamics; see `motioncore.Robot`.
#[pyclass(name = "Robot", module = "motioncore._core", subclass, frozen)]
pub struct PyRobot {
    model: RwLock<Model>,
    data: Mutex<Workspace>,
    /// The tree's sizes, which never change (read without the lock).
    sizes: Sizes,
}

/// `(nq, nv, number of bodies, on a free-flying base)` of a tree.
#[derive(Clone, Copy)]
struct Sizes {
    nq: usize,
    nv: usize,
    nb: usize,
    floating: bool,
}

/// The workspace: the shared one if free, else a fresh one (another thread holds it).
enum Ws<'a> {
    Shared(MutexGuard<'a, Workspace>),
    Own(Box<Workspace>),
}
impl std::ops::Deref for Ws<'_> {
    type Target = Workspace;
    fn deref(&self) -> &Workspace {
        match self {
            Ws::Shared(g) => g,
            Ws::Own(d) => d,
        }
    }
}
impl std::ops::DerefMut for Ws<'_> {
    fn deref_mut(&mut self) -> &mut Workspace {
        match self {
            Ws::Shared(g) => &mut *g,
            Ws::Own(d) => &mut *d,
        }
    }
}

/// A number of a DH row: a `bool`, a string or a complex value is a type error naming
/// the row and the key (no coercion).
fn f64_of(d: &Bound<'_, PyDict>, key: &str, row: usize) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => {
            let refuse = || {
                type_msg_err(format!(
                    "rows[{row}]: {key}: expected a real number, got {}",
                    v.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            };
            if v.is_instance_of::<pyo3::types::PyBool>() {
                return Err(refuse());
            }
            v.extract::<f64>().map(Some).map_err(|_| refuse())
        }
        _ => Ok(None),
    }
}

/// A string of a DH row (`joint`, `name`), naming the row and the key.
fn str_of(v: &Bound<'_, PyAny>, key: &str, row: usize) -> PyResult<String> {
    v.extract::<String>().map_err(|_| {
        type_msg_err(format!(
            "rows[{row}]: {key}: expected a str, got {}",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })
}

const DH_KEYS: &[&str] = &[
    "joint", "a", "alpha", "d", "theta", "offset", "mass", "com", "inertia", "qlim", "name",
];

/// One DH row from a dict with keys `DH_KEYS`.
fn dh_row(d: &Bound<'_, PyDict>, k: usize) -> PyResult<DhRow> {
    for key in d.keys() {
        let key = str_of(&key, "key", k)?;
        if !DH_KEYS.contains(&key.as_str()) {
            return Err(value_err(format!(
                "rows[{k}]: expected keys among {DH_KEYS:?}, got the unknown key {key:?}"
            )));
        }
    }
    let joint = match d.get_item("joint")? {
        None => JointType::Revolute,
        Some(v) if v.is_none() => JointType::Revolute,
        Some(v) => match str_of(&v, "joint", k)?.as_str() {
            "revolute" | "R" | "continuous" => JointType::Revolute,
            "prismatic" | "P" => JointType::Prismatic,
            other => {
                return Err(value_err(format!(
                    "rows[{k}]: joint: expected 'revolute' or 'prismatic', got {other:?}"
                )))
            }
        },
    };
    let mut r = DhRow {
        joint,
        ..DhRow::default()
    };
    r.a = f64_of(d, "a", k)?.unwrap_or(0.0);
    r.alpha = f64_of(d, "alpha", k)?.unwrap_or(0.0);
    r.d = f64_of(d, "d", k)?.unwrap_or(0.0);
    r.theta = f64_of(d, "theta", k)?.unwrap_or(0.0);
    r.offset = f64_of(d, "offset", k)?.unwrap_or(0.0);
    r.mass = f64_of(d, "mass", k)?.unwrap_or(0.0);
    if let Some(v) = d.get_item("com")?.filter(|v| !v.is_none()) {
        let c: Vec<f64> = v
            .extract()
            .map_err(|_| type_msg_err(format!("rows[{k}]: com: expected 3 numbers")))?;
        if c.len() != 3 {
            return Err(value_err(format!(
                "rows[{k}]: com: expected 3 numbers, got {}",
                c.len()
            )));
        }
        r.com = [c[0], c[1], c[2]];
    }
    if let Some(v) = d.get_item("inertia")?.filter(|v| !v.is_none()) {
        let flat: Vec<f64> = match v.extract::<Vec<Vec<f64>>>() {
            Ok(m) if m.len() == 3 && m.iter().all(|r| r.len() == 3) => m.concat(),
            Ok(_) => {
                return Err(value_err(format!("rows[{k}]: inertia: expected a 3x3 matrix")))
            }
            Err(_) => v.extract::<Vec<f64>>().map_err(|_| {
                type_msg_err(format!(
                    "rows[{k}]: inertia: expected a 3x3 matrix, 3 principal moments or 6 values [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]"
                ))
            })?,
        };
        r.inertia = match flat.len() {
            9 => [
                [flat[0], flat[1], flat[2]],
                [flat[3], flat[4], flat[5]],
                [flat[6], flat[7], flat[8]],
            ],
            3 => [
                [flat[0], 0.0, 0.0],
                [0.0, flat[1], 0.0],
                [0.0, 0.0, flat[2]],
            ],
            6 => [
                [flat[0], flat[3], flat[5]],
                [flat[3], flat[1], flat[4]],
                [flat[5], flat[4], flat[2]],
            ],
            n => {
                return Err(value_err(format!(
                    "rows[{k}]: inertia: expected 9, 3 or 6 values, got {n}"
                )))
            }
        };
    }
    if let Some(v) = d.get_item("qlim")?.filter(|v| !v.is_none()) {
        // any sequence of two numbers (a tuple, a list, an array)
        let l: Vec<f64> = v
            .extract()
            .map_err(|_| type_msg_err(format!("rows[{k}]: qlim: expected (lower, upper)")))?;
        let [lo, hi] = l[..] else {
            return Err(value_err(format!(
                "rows[{k}]: qlim: expected (lower, upper), got {} values",
                l.len()
            )));
        };
        r.limits = Some((lo, hi));
    }
    if let Some(v) = d.get_item("name")?.filter(|v| !v.is_none()) {
        r.name = Some(str_of(&v, "name", k)?);
    }
    Ok(r)
}

/// A 4x4 homogeneous transform argument (None: identity).
fn transform(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Se3<f64>> {
    let Some(o) = obj.filter(|o| !o.is_none()) else {
        return Ok(Se3::identity());
    };
    let a = f64_array(o.py(), o, name)?;
    if a.shape() != [4, 4] {
        return Err(shape_err(name, "(4, 4)", a.shape()));
    }
    let s = a.as_slice()?;
    check_finite(name, s).map_err(to_py)?;
    let m = Matrix4::from_row_slice(s);
    let rot: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    if (rot.transpose() * rot - Matrix3::identity()).abs().max() > 1e-9 || rot.determinant() < 0.0 {
        return Err(value_err(format!(
            "{name}: expected a rigid transform (the upper-left 3x3 block orthonormal with determinant +1), got a rotation block with |R^T R - I| = {:.3e} and det {:.6}",
            (rot.transpose() * rot - Matrix3::identity()).abs().max(),
            rot.determinant()
        )));
    }
    Ok(Se3::new(rot, Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)])))
}

fn gravity_arg(g: Option<[f64; 3]>) -> PyResult<Option<Vector3<f64>>> {
    match g {
        None => Ok(None),
        Some(g) if g.iter().all(|x| x.is_finite()) => Ok(Some(Vector3::from(g))),
        Some(g) => Err(value_err(format!(
            "gravity: expected 3 finite values, got {g:?}"
        ))),
    }
}

impl PyRobot {
    fn from_model(model: Model) -> Self {
        let data = Workspace::new(&model);
        let sizes = Sizes {
            nq: model.nq(),
            nv: model.nv(),
            nb: model.nb(),
            floating: model.is_floating(),
        };
        Self {
            model: RwLock::new(model),
            data: Mutex::new(data),
            sizes,
        }
    }
    fn model(&self) -> RwLockReadGuard<'_, Model> {
        self.model.read().unwrap_or_else(|e| e.into_inner())
    }
    /// A copy of the tree (for `motioncore.models.RobotDynamics`).
    pub(super) fn tree(&self) -> Model {
        self.model().clone()
    }
    fn ws(&self, model: &Model) -> Ws<'_> {
        match self.data.try_lock() {
            Ok(g) => Ws::Shared(g),
            Err(std::sync::TryLockError::Poisoned(p)) => Ws::Shared(p.into_inner()),
            Err(_) => Ws::Own(Box::new(Workspace::new(model))),
        }
    }
    fn dims(&self) -> (usize, usize) {
        (self.sizes.nq, self.sizes.nv)
    }

    /// The one driver of every array method: `args` are `(name, object, row length)`;
    /// `tail` is the shape of one result row. One row runs `single` on the shared
    /// workspace with the GIL held; a batch releases the GIL and runs `batched` (one of
    /// the lane batches of [`batch`], which check their own result, named `what` too),
    /// or `single` on every row in parallel ([`batch::map_rows`]) when `batched` is
    /// `None`.
    ///
    /// The same checks for every method: the arguments by [`RowArgs::parse`]; a new
    /// result allocated by [`out_array`] (its size checked first, a huge batch is a
    /// `TooLargeError` naming the first argument), a given `out` by [`output`]; a
    /// result that is not finite (from finite inputs, so it overflowed) is an error
    /// naming `what` ([`crate::batch::check_result`]); a panic is an `InternalError`.
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &self,
        py: Python<'py>,
        what: &str,
        args: &[(&str, &Bound<'py, PyAny>, usize)],
        tail: &[usize],
        out: Option<&Bound<'py, PyAny>>,
        single: &Single<'_>,
        batched: Option<&Batched<'_>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let parsed = RowArgs::parse(py, args)?;
            let (sl, k) = parsed.slices()?;
            let slices = &sl[..k];
            let rows = parsed.rows;
            let per: usize = tail.iter().product();
            let mut spec: [(&str, usize); 4] = [("", 0); 4];
            for (j, a) in args.iter().enumerate() {
                spec[j] = (a.0, a.2);
            }
            let (shape, dims) = parsed.out_shape(tail);
            let shape = &shape[..dims];
            let (arr, given) = match out.filter(|o| !o.is_none()) {
                None => (out_array(py, shape, args[0].0)?, false),
                Some(o) => output(py, Some(o), shape)?,
            };
            write(&arr, given, &parsed, |o| {
                match (rows, batched) {
                    (None, _) => {
                        let m = self.model();
                        let mut ws = self.ws(&m);
                        single(&m, &mut ws, slices, o).map_err(to_py)?
                    }
                    // the lane batches check their result block by block themselves
                    (Some(n), Some(b)) => {
                        return detached(py, || b(&self.model(), n, slices, o));
                    }
                    (Some(n), None) => detached(py, || {
                        let m = self.model();
                        let mut ins: [(&str, &[f64], usize); 4] = [("", &[], 0); 4];
                        for (j, s) in slices.iter().enumerate() {
                            ins[j] = (spec[j].0, s, spec[j].1);
                        }
                        batch::map_rows(&m, n, &ins[..slices.len()], o, per.max(1), |d, rs, oo| {
                            single(&m, d, rs, oo)
                        })
                    })?,
                }
                crate::batch::check_result(what, o).map_err(to_py)
            })?;
            Ok(arr)
        })
    }

    /// `f_ext` checked against `q`: `(n_bodies, 6)` or `(N, n_bodies, 6)`.
    fn fext<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<PyReadonlyArrayDyn<'py, f64>>> {
        let z = &self.sizes;
        let what = if z.floating {
            "body_names, base first"
        } else {
            "body_names"
        };
        fext_arg(py, f_ext, q, z.nq, z.nb, what)
    }

    /// `f_ext` checked by [`Self::fext`] and seen as rows of `6 nb` values (`(6 nb,)`
    /// shared, or `(N, 6 nb)` one set per row), a further row argument of [`Self::run`]
    /// (the derivatives take `f_ext` so).
    fn fext_rows<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(a) = self.fext(py, q, f_ext)? else {
            return Ok(None);
        };
        let len = 6 * self.sizes.nb;
        let shape: &[usize] = match a.shape() {
            [r, _, _] => &[*r, len],
            _ => &[len],
        };
        Ok(Some(
            a.as_untyped().call_method1("reshape", (shape.to_vec(),))?,
        ))
    }

    /// The one driver of the two derivative calls: `kernel(q, v, a_or_tau, f_ext)`
    /// writes the three `nv x nv` blocks of a `(3, nv, nv)` result row, `batched` a batch
    /// of them.
    #[allow(clippy::too_many_arguments)]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        what: &str,
        args: [(&str, &Bound<'py, PyAny>); 3],
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        kernel: batch::DerivativesRow,
        batched: DerivativesBatch,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            let fe = self.fext_rows(py, args[0].1, f_ext)?;
            let rows = self.with_fext_row(
                [
                    (args[0].0, args[0].1, nq),
                    (args[1].0, args[1].1, nv),
                    (args[2].0, args[2].1, nv),
                ],
                &fe,
            );
            self.run(
                py,
                what,
                &rows.0[..rows.1],
                &[3, nv, nv],
                out,
                &|m, w, s, o| {
                    let (d0, rest) = o.split_at_mut(nv * nv);
                    let (d1, d2) = rest.split_at_mut(nv * nv);
                    kernel(
                        m,
                        w.derivatives(m),
                        s[0],
                        s[1],
                        s[2],
                        s.get(3).copied(),
                        d0,
                        d1,
                        d2,
                    )
                },
                Some(&|m, n, s, o| batched(m, n, s[0], s[1], s[2], s.get(3).copied(), o)),
            )
        })
    }

    /// `args` with the row argument `f_ext` of [`Self::fext_rows`] after them when given:
    /// `(arguments, how many)`.
    fn with_fext_row<'a, 'py>(
        &self,
        args: [RowArg<'a, 'py>; 3],
        fe: &'a Option<Bound<'py, PyAny>>,
    ) -> ([RowArg<'a, 'py>; 4], usize) {
        let len = 6 * self.sizes.nb;
        match fe {
            Some(f) => ([args[0], args[1], args[2], ("f_ext", f, len)], 4),
            None => ([args[0], args[1], args[2], args[2]], 3),
        }
    }
}

/// [`batch::rnea_derivatives_batch`] / [`batch::aba_derivatives_batch`].
type DerivativesBatch =
    fn(&Model, usize, &[f64], &[f64], &[f64], Option<&[f64]>, &mut [f64]) -> Result<()>;
/// A row argument of [`PyRobot::run`]: `(name, object, row length)`.
type RowArg<'a, 'py> = (&'a str, &'a Bound<'py, PyAny>, usize);
/// One configuration: `(model, workspace, argument rows, result row)`.
type Single<'a> = dyn Fn(&Model, &mut Workspace, &[&[f64]], &mut [f64]) -> Result<()> + Sync + 'a;
/// A batch: `(model, N, arguments, results)`.
type Batched<'a> = dyn Fn(&Model, usize, &[&[f64]], &mut [f64]) -> Result<()> + Sync + 'a;

fn scalar_or_array(py: Python<'_>, a: Bound<'_, PyArrayDyn<f64>>) -> PyResult<Py<PyAny>> {
    if a.ndim() == 0 {
        let v: f64 = a.readonly().as_slice()?[0];
        Ok(v.into_pyobject(py)?.into_any().unbind())
    } else {
        Ok(a.into_any().unbind())
    }
}

#[pymethods]
impl PyRobot {
    /// Build from `source` of kind `"urdf"` (a path), `"urdf_string"` (URDF text), `"dh"`
    /// or `"mdh"` (a list of row dicts). `base` and `tool` (4x4) apply to DH tables;
    /// `gravity` (3,) overrides the default `(0, 0, -9.81)`; `floating_base` puts a URDF
    /// tree on a free-flyer root joint.
    #[new]
    #[pyo3(signature = (source, kind="urdf", base=None, tool=None, gravity=None, floating_base=false, allow_indefinite_inertia=None))]
    fn new(
        source: &Bound<'_, PyAny>,
        kind: &str,
        base: Option<&Bound<'_, PyAny>>,
        tool: Option<&Bound<'_, PyAny>>,
        gravity: Option<[f64; 3]>,
        floating_base: bool,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Self> {
        guard(|| {
            let g = gravity_arg(gravity)?;
            let py = source.py();
            let mut model = match kind {
                "urdf" | "urdf_string" => {
                    for (name, t) in [("base", base), ("tool", tool)] {
                        if t.is_some_and(|t| !t.is_none()) {
                            return Err(value_err(format!(
                            "{name}: expected None for a URDF source (base and tool transforms are for DH tables), got a transform"
                        )));
                        }
                    }
                    let opts = urdf_options(allow_indefinite_inertia);
                    let text = urdf_text(source, kind, &opts)?;
                    if floating_base {
                        py.detach(|| urdf::from_urdf_str_floating_with(&text, &opts))
                    } else {
                        py.detach(|| urdf::from_urdf_str_with(&text, &opts))
                    }
                    .map_err(to_py)?
                }
                "dh" | "mdh" => {
                    if floating_base {
                        return Err(value_err(
                        "floating_base: expected False for a DH table (a floating base is for URDF models), got True",
                    ));
                    }
                    if allow_indefinite_inertia.is_some() {
                        return Err(value_err(format!(
                        "{}: expected None for a DH table (the option is for URDF sources), got {:?}",
                        urdf::ALLOW_INDEFINITE_INERTIA,
                        allow_indefinite_inertia
                    )));
                    }
                    let list: Vec<Bound<'_, PyAny>> = source.extract().map_err(|_| {
                        type_msg_err(format!(
                            "rows: expected a list of dicts (or DHRows), got {}",
                            source
                                .get_type()
                                .name()
                                .map(|n| n.to_string())
                                .unwrap_or_default()
                        ))
                    })?;
                    let mut rows = Vec::with_capacity(list.len());
                    for (k, r) in list.iter().enumerate() {
                        let d = r.cast::<PyDict>().map_err(|_| {
                            type_msg_err(format!(
                                "rows[{k}]: expected a dict (or a DHRow), got {}",
                                r.get_type()
                                    .name()
                                    .map(|n| n.to_string())
                                    .unwrap_or_default()
                            ))
                        })?;
                        rows.push(dh_row(d, k)?);
                    }
                    let conv = if kind == "dh" {
                        DhConvention::Standard
                    } else {
                        DhConvention::Modified
                    };
                    from_dh(
                        &rows,
                        conv,
                        transform(base, "base")?,
                        transform(tool, "tool")?,
                    )
                    .map_err(to_py)?
                }
                other => {
                    return Err(value_err(format!(
                        "kind: expected 'urdf', 'urdf_string', 'dh' or 'mdh', got {other:?}"
                    )))
                }
            };
            if let Some(g) = g {
                model.set_gravity(g);
            }
            Ok(Self::from_model(model))
        })
    }

    /// Load a URDF file.
    #[classmethod]
    #[pyo3(signature = (path, gravity=None, floating_base=false, allow_indefinite_inertia=None))]
    fn from_urdf<'py>(
        cls: &Bound<'py, PyType>,
        path: &Bound<'py, PyAny>,
        gravity: Option<[f64; 3]>,
        floating_base: bool,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let kw = PyDict::new(cls.py());
            kw.set_item("kind", "urdf")?;
            kw.set_item("gravity", gravity)?;
            kw.set_item("floating_base", floating_base)?;
            kw.set_item(urdf::ALLOW_INDEFINITE_INERTIA, allow_indefinite_inertia)?;
            cls.call((path,), Some(&kw))
        })
    }

    /// Parse URDF text.
    #[classmethod]
    #[pyo3(signature = (text, gravity=None, floating_base=false, allow_indefinite_inertia=None))]
    fn from_urdf_string<'py>(
        cls: &Bound<'py, PyType>,
        text: &Bound<'py, PyAny>,
        gravity: Option<[f64; 3]>,
        floating_base: bool,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let kw = PyDict::new(cls.py());
            kw.set_item("kind", "urdf_string")?;
            kw.set_item("gravity", gravity)?;
            kw.set_item("floating_base", floating_base)?;
            kw.set_item(urdf::ALLOW_INDEFINITE_INERTIA, allow_indefinite_inertia)?;
            cls.call((text,), Some(&kw))
        })
    }

    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.model().name.clone()
    }
    /// Joint names, in the order of `q` and `v` (`root_joint` first on a floating base).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model().joint_names().to_vec()
    }
    /// `"revolute"`, `"continuous"`, `"prismatic"`, `"free_flyer"` or `"planar"` per joint.
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.model()
            .joint_types()
            .iter()
            .map(|k| k.name())
            .collect()
    }
    /// The first coordinate of each joint in `q` (Pinocchio's `Model.idx_qs`).
    #[getter]
    fn idx_qs(&self) -> Vec<usize> {
        let m = self.model();
        (0..m.nb()).map(|i| m.idx_q(i)).collect()
    }
    /// The first velocity of each joint in `v` (Pinocchio's `Model.idx_vs`).
    #[getter]
    fn idx_vs(&self) -> Vec<usize> {
        let m = self.model();
        (0..m.nb()).map(|i| m.idx_v(i)).collect()
    }
    /// The number of coordinates of each joint (Pinocchio's `Model.nqs`).
    #[getter]
    fn nqs(&self) -> Vec<usize> {
        self.model().joint_types().iter().map(|k| k.nq()).collect()
    }
    /// The number of velocities of each joint (Pinocchio's `Model.nvs`).
    #[getter]
    fn nvs(&self) -> Vec<usize> {
        self.model().joint_types().iter().map(|k| k.nv()).collect()
    }
    /// Moving bodies (the child link of each joint; the base first on a floating base):
    /// the rows of `f_ext`.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model().body_names().to_vec()
    }
    /// Frames, in the order of `forward_kinematics`.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model().frame_names()
    }
    /// Whether the root joint is a free flyer.
    #[getter]
    fn floating_base(&self) -> bool {
        self.sizes.floating
    }
    /// Name of the base link (the free-flyer body), or `None` on a fixed base.
    #[getter]
    fn base_name(&self) -> Option<String> {
        let m = self.model();
        m.is_floating().then(|| m.body_names()[0].clone())
    }
    /// Dimension of `q`.
    #[getter]
    fn nq(&self) -> usize {
        self.sizes.nq
    }
    /// Dimension of `v`, `a`, `tau`.
    #[getter]
    fn nv(&self) -> usize {
        self.sizes.nv
    }
    /// Number of joints (the free-flyer root included).
    #[getter]
    fn n_joints(&self) -> usize {
        self.sizes.nb
    }
    /// Number of frames.
    #[getter]
    fn n_frames(&self) -> usize {
        self.model().frames().len()
    }
    /// Total mass of the moving bodies (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model().total_mass()
    }
    /// Lower position limits, one per coordinate of `q` (`-inf` where unlimited).
    #[getter]
    fn lower_limits(&self) -> Vec<f64> {
        self.per_q(|l| l.lower)
    }
    /// Upper position limits, one per coordinate of `q` (`inf` where unlimited).
    #[getter]
    fn upper_limits(&self) -> Vec<f64> {
        self.per_q(|l| l.upper)
    }
    /// Effort limits, one per velocity (`inf` where unlimited).
    #[getter]
    fn effort_limits(&self) -> Vec<f64> {
        let m = self.model();
        let mut v = vec![f64::INFINITY; m.nv()];
        for (i, l) in m.limits().iter().enumerate() {
            if m.nv_joint(i) == 1 {
                v[m.idx_v(i)] = l.effort;
            }
        }
        v
    }
    /// Gravity (world, m/s^2).
    #[getter]
    fn gravity_vector(&self) -> [f64; 3] {
        self.model().gravity.into()
    }
    #[setter]
    fn set_gravity_vector(&self, py: Python<'_>, g: [f64; 3]) -> PyResult<()> {
        guard(|| {
            if g.iter().any(|x| !x.is_finite()) {
                return Err(value_err(format!(
                    "gravity_vector: expected 3 finite values, got {g:?}"
                )));
            }
            // A running batch holds the read lock: wait for it (the write lock) with the GIL
            // released.
            py.detach(|| {
                self.model
                    .write()
                    .unwrap_or_else(|e| e.into_inner())
                    .set_gravity(Vector3::from(g))
            });
            Ok(())
        })
    }

    /// Inverse dynamics (RNEA): `tau = M(q) a + C(q, v) v + g(q) - sum_i J_i^T f_ext_i`.
    ///
    /// `q` `(nq,)` or `(N, nq)`, `v`, `a` `(nv,)` or `(N, nv)` (a single-row companion is
    /// shared by the batch). `f_ext`: `(n_bodies, 6)` or `(N, n_bodies, 6)`, rows
    /// `[moment; force]` (N m; N) per body of `body_names`, in that body's frame. Returns
    /// `tau` `(nv,)` or `(N, nv)`, written into `out` if given.
    #[pyo3(signature = (q, v, a, f_ext=None, out=None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let fe = self.fext(py, q, f_ext)?;
            let fs = fe.as_ref().map(|a| a.as_slice()).transpose()?;
            let (nq, nv) = self.dims();
            self.run(
                py,
                "rnea",
                &[("q", q, nq), ("v", v, nv), ("a", a, nv)],
                &[nv],
                out,
                &|m, d, s, o| rnea::rnea_flat(m, &mut d.data, s[0], s[1], s[2], fs, o),
                Some(&|m, r, s, o| batch::rnea_batch(m, r, s[0], s[1], s[2], fs, o)),
            )
        })
    }

    /// Generalized gravity `g(q)` = `rnea(q, 0, 0)`: `(nv,)` or `(N, nv)`.
    #[pyo3(signature = (q, out=None))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "gravity",
                &[("q", q, nq)],
                &[nv],
                out,
                &|m, d, s, o| rnea::gravity(m, &mut d.data, s[0], o),
                Some(&|m, r, s, o| batch::gravity_batch(m, r, s[0], o)),
            )
        })
    }

    /// Nonlinear effects `C(q, v) v + g(q)` = `rnea(q, v, 0)`: `(nv,)` or `(N, nv)`.
    #[pyo3(signature = (q, v, out=None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "nonlinear_effects",
                &[("q", q, nq), ("v", v, nv)],
                &[nv],
                out,
                &|m, d, s, o| rnea::nonlinear_effects(m, &mut d.data, s[0], s[1], o),
                Some(&|m, r, s, o| batch::nonlinear_effects_batch(m, r, s[0], s[1], o)),
            )
        })
    }

    /// The Coriolis matrix `C(q, v)` with `Mdot - 2C` skew-symmetric: `(nv, nv)` or
    /// `(N, nv, nv)`.
    #[pyo3(signature = (q, v, out=None))]
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "coriolis_matrix",
                &[("q", q, nq), ("v", v, nv)],
                &[nv, nv],
                out,
                &|m, d, s, o| coriolis::coriolis_matrix(m, &mut d.data, s[0], s[1], o),
                None,
            )
        })
    }

    /// The joint-space mass matrix `M(q)` by CRBA, both triangles filled: `(nv, nv)` or
    /// `(N, nv, nv)`.
    #[pyo3(signature = (q, out=None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "mass_matrix",
                &[("q", q, nq)],
                &[nv, nv],
                out,
                &|m, d, s, o| crba::crba(m, &mut d.data, s[0], o),
                None,
            )
        })
    }

    /// Forward dynamics (ABA): `a = M^-1 (tau - C v - g + sum J^T f_ext)`, `(nv,)` or
    /// `(N, nv)`; arguments as in `rnea`.
    #[pyo3(signature = (q, v, tau, f_ext=None, out=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let fe = self.fext(py, q, f_ext)?;
            let fs = fe.as_ref().map(|a| a.as_slice()).transpose()?;
            let (nq, nv) = self.dims();
            self.run(
                py,
                "forward_dynamics",
                &[("q", q, nq), ("v", v, nv), ("tau", tau, nv)],
                &[nv],
                out,
                &|m, d, s, o| aba::aba_flat(m, &mut d.data, s[0], s[1], s[2], fs, o),
                Some(&|m, r, s, o| batch::aba_batch(m, r, s[0], s[1], s[2], fs, o)),
            )
        })
    }

    /// World poses of every frame in the order of `frame_names`: homogeneous
    /// world-from-frame transforms (m), `(n_frames, 4, 4)` or `(N, n_frames, 4, 4)`.
    #[pyo3(signature = (q, out=None))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let nq = self.dims().0;
            let nf = self.model().frames().len();
            self.run(
                py,
                "forward_kinematics",
                &[("q", q, nq)],
                &[nf, 4, 4],
                out,
                &|m, d, s, o| kinematics::frame_poses(m, &mut d.data, s[0], o),
                None,
            )
        })
    }

    /// Kinetic energy `1/2 v^T M v` (J): a float, or `(N,)` for a batch.
    #[pyo3(signature = (q, v, out=None))]
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        guard(|| {
            let (nq, nv) = self.dims();
            let a = self.run(
                py,
                "kinetic_energy",
                &[("q", q, nq), ("v", v, nv)],
                &[],
                out,
                &|m, d, s, o| {
                    o[0] = energy::kinetic_energy(m, &mut d.data, s[0], s[1])?;
                    Ok(())
                },
                None,
            )?;
            scalar_or_array(py, a)
        })
    }

    /// Potential energy `-sum m g . c` (J): a float, or `(N,)` for a batch.
    #[pyo3(signature = (q, out=None))]
    fn potential_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        guard(|| {
            let nq = self.dims().0;
            let a = self.run(
                py,
                "potential_energy",
                &[("q", q, nq)],
                &[],
                out,
                &|m, d, s, o| {
                    o[0] = energy::potential_energy(m, &mut d.data, s[0])?;
                    Ok(())
                },
                None,
            )?;
            scalar_or_array(py, a)
        })
    }

    /// `q (+) v dt` `(nq,)`: joint by joint, the exponential map on a free flyer
    /// (quaternion kept unit).
    #[pyo3(signature = (q, v, dt=1.0, out=None))]
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            validate::check_finite_scalar("dt", dt).map_err(to_py)?;
            let (nq, nv) = self.dims();
            self.run(
                py,
                "integrate",
                &[("q", q, nq), ("v", v, nv)],
                &[nq],
                out,
                &|m, _d, s, o| configuration::integrate(m, s[0], s[1], dt, o),
                None,
            )
        })
    }

    /// `q1 (-) q0` `(nv,)`: the `v` with `integrate(q0, v, 1) == q1`.
    #[pyo3(signature = (q0, q1, out=None))]
    fn difference<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        q1: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "difference",
                &[("q0", q0, nq), ("q1", q1, nq)],
                &[nv],
                out,
                &|m, _d, s, o| configuration::difference(m, s[0], s[1], o),
                None,
            )
        })
    }

    /// Centre of mass of the moving bodies (world, m), `(3,)` or `(N, 3)`.
    #[pyo3(signature = (q, out=None))]
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let nq = self.dims().0;
            self.run(
                py,
                "center_of_mass",
                &[("q", q, nq)],
                &[3],
                out,
                &|m, d, s, o| {
                    let c = centroidal::center_of_mass(m, &mut d.data, s[0])?;
                    o.copy_from_slice(c.as_slice());
                    Ok(())
                },
                None,
            )
        })
    }

    /// Centroidal momentum matrix `A_G` `(6, nv)`: `h_G = A_G v`, rows `[linear; angular]`
    /// about the centre of mass, world axes (Pinocchio's `ccrba`).
    #[pyo3(signature = (q, out=None))]
    fn centroidal_momentum_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "centroidal_momentum_matrix",
                &[("q", q, nq)],
                &[6, nv],
                out,
                &|m, d, s, o| {
                    centroidal::centroidal_momentum_matrix(m, &mut d.data, s[0], o).map(|_| ())
                },
                None,
            )
        })
    }

    /// Rate of change of the centroidal momentum `[dl/dt; dk/dt]` `(6,)` at `(q, v, a)`
    /// (world axes, about the centre of mass).
    #[pyo3(signature = (q, v, a, out=None))]
    fn centroidal_momentum_rate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            self.run(
                py,
                "centroidal_momentum_rate",
                &[("q", q, nq), ("v", v, nv), ("a", a, nv)],
                &[6],
                out,
                &|m, d, s, o| {
                    let h = centroidal::centroidal_momentum_rate(m, &mut d.data, s[0], s[1], s[2])?;
                    o.copy_from_slice(h.as_slice());
                    Ok(())
                },
                None,
            )
        })
    }

    /// The centroidal momentum `h_G = A_G v` `(6,)` (or `(N, 6)`) at `(q, v)`
    /// `[linear; angular]` (world axes, about the centre of mass; Pinocchio's
    /// `computeCentroidalMomentum`). `Robot.centroidal_momentum` calls it.
    #[pyo3(signature = (q, v, out=None))]
    fn _centroidal_momentum<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = self.dims();
        self.run(
            py,
            "centroidal_momentum",
            &[("q", q, nq), ("v", v, nv)],
            &[6],
            out,
            &|m, d, s, o| {
                let h = centroidal::centroidal_momentum(m, &mut d.data, s[0], s[1])?;
                o.copy_from_slice(h.as_slice());
                Ok(())
            },
            None,
        )
    }

    /// Hidden, for the tests of the panic guard: the driver of every array method run
    /// on `q` (`(nq,)` on the calling thread, `(N, nq)` on the worker threads) with a
    /// kernel that panics. Must raise `motioncore.errors.InternalError`.
    #[pyo3(signature = (q,))]
    fn _panic_for_tests<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nq = self.dims().0;
        self.run(
            py,
            "panic_for_tests",
            &[("q", q, nq)],
            &[1],
            None,
            &|_, _, _, _| {
                panic!("deliberate panic in a multibody kernel (test of the panic guard)")
            },
            None,
        )
    }

    /// `[dtau/dq, dtau/dv, M]` `(3, nv, nv)` (or `(N, 3, nv, nv)`) at `(q, v, a)`, with
    /// external wrenches `f_ext` as `rnea` takes them: exact derivatives of `rnea`, `q` in
    /// the tangent space (Pinocchio's `computeRNEADerivatives`).
    /// `Robot.rnea_derivatives` splits it.
    #[pyo3(signature = (q, v, a, f_ext=None, out=None))]
    fn _rnea_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.derivatives(
            py,
            "rnea_derivatives",
            [("q", q), ("v", v), ("a", a)],
            f_ext,
            out,
            derivatives::rnea_derivatives_flat,
            batch::rnea_derivatives_batch,
        )
    }

    /// `[da/dq, da/dv, M^-1]` `(3, nv, nv)` (or `(N, 3, nv, nv)`) at `(q, v, tau)`, with
    /// external wrenches `f_ext` as `forward_dynamics` takes them: exact derivatives of
    /// `forward_dynamics`, `q` in the tangent space (Pinocchio's `computeABADerivatives`).
    /// `Robot.forward_dynamics_derivatives` splits it.
    #[pyo3(signature = (q, v, tau, f_ext=None, out=None))]
    fn _aba_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.derivatives(
            py,
            "aba_derivatives",
            [("q", q), ("v", v), ("tau", tau)],
            f_ext,
            out,
            derivatives::aba_derivatives_flat,
            batch::aba_derivatives_batch,
        )
    }

    /// The Jacobian `(6, nv)` (or `(N, 6, nv)`) of frame `frame` (a name of
    /// `frame_names` or an index) at `q`, rows `[linear; angular]` (Pinocchio's order), in
    /// `reference` `"local"`, `"world"` or `"local_world_aligned"` (Pinocchio's
    /// `computeFrameJacobian`).
    #[pyo3(signature = (q, frame, reference="local", out=None))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        reference: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            let f = self.frame_arg(frame)?;
            let r = frames::Reference::parse(reference).map_err(to_py)?;
            self.run(
                py,
                "frame_jacobian",
                &[("q", q, nq)],
                &[6, nv],
                out,
                &|m, w, s, o| frames::frame_jacobian(m, &mut w.data, s[0], f, r, o),
                None,
            )
        })
    }

    /// The spatial velocity `[linear; angular]` `(6,)` (or `(N, 6)`) of frame `frame` at
    /// `(q, v)` in `reference` (`J v`; Pinocchio's `getFrameVelocity`).
    #[pyo3(signature = (q, v, frame, reference="local", out=None))]
    fn frame_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        reference: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            let f = self.frame_arg(frame)?;
            let r = frames::Reference::parse(reference).map_err(to_py)?;
            self.run(
                py,
                "frame_velocity",
                &[("q", q, nq), ("v", v, nv)],
                &[6],
                out,
                &|m, w, s, o| frames::frame_velocity(m, &mut w.data, s[0], s[1], f, r, o),
                None,
            )
        })
    }

    /// The acceleration `[linear; angular]` `(6,)` (or `(N, 6)`) of frame `frame` at
    /// `(q, v, a)` in `reference`: spatial (Pinocchio's `getFrameAcceleration`) or, with
    /// `classical`, the classical acceleration (`getFrameClassicalAcceleration`). At
    /// `a = 0` it is the `dJ/dt v` term.
    #[pyo3(signature = (q, v, a, frame, reference="local", classical=false, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn frame_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        reference: &str,
        classical: bool,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (nq, nv) = self.dims();
            let f = self.frame_arg(frame)?;
            let r = frames::Reference::parse(reference).map_err(to_py)?;
            self.run(
                py,
                "frame_acceleration",
                &[("q", q, nq), ("v", v, nv), ("a", a, nv)],
                &[6],
                out,
                &|m, w, s, o| {
                    frames::frame_acceleration(
                        m,
                        &mut w.data,
                        s[0],
                        s[1],
                        Some(s[2]),
                        f,
                        r,
                        classical,
                        o,
                        false,
                    )
                },
                None,
            )
        })
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "Robot({:?}, {} joints, nq {}, nv {}, {} frames{})",
            m.name,
            m.nb(),
            m.nq(),
            m.nv(),
            m.frames().len(),
            if m.is_floating() {
                ", floating base"
            } else {
                ""
            }
        )
    }
}

impl PyRobot {
    /// A frame argument: a name of `frame_names` or an index.
    fn frame_arg(&self, frame: &Bound<'_, PyAny>) -> PyResult<usize> {
        let m = self.model();
        let nf = m.frames().len();
        if let Ok(name) = frame.extract::<String>() {
            return m.frame_index(&name).ok_or_else(|| {
                value_err(format!(
                    "frame: expected a name of frame_names {:?} or an index, got the unknown name {name:?}",
                    m.frame_names()
                ))
            });
        }
        let not_bool = !frame.is_instance_of::<pyo3::types::PyBool>();
        match frame.extract::<i64>() {
            Ok(k) if not_bool && k >= 0 && (k as usize) < nf => Ok(k as usize),
            Ok(k) if not_bool => Err(value_err(format!(
                "frame: expected an index in [0, {nf}) (n_frames) or a name of frame_names, got {k}"
            ))),
            _ => Err(type_msg_err(format!(
                "frame: expected a frame name (str) or an index (int), got {}",
                frame
                    .get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))),
        }
    }

    /// A per-joint limit spread over the coordinates of `q` (infinite on a free flyer and
    /// a planar joint).
    fn per_q(&self, f: impl Fn(&crate::multibody::Limits) -> f64) -> Vec<f64> {
        let m = self.model();
        let mut v = vec![0.0; m.nq()];
        for (i, l) in m.limits().iter().enumerate() {
            let iq = m.idx_q(i);
            let nq = m.joint_types()[i].nq();
            v[iq..iq + nq].iter_mut().for_each(|y| *y = f(l));
        }
        v
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    Ok(())
}
