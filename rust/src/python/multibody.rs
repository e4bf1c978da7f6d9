//! `_core.Robot`: a kinematic tree (URDF, DH, modified DH) with its dynamics algorithms.
//!
//! Thin layer: arrays in, errors out. The model sits behind an `RwLock` (only `gravity`
//! ever changes) and a preallocated workspace behind a `Mutex`, so that a single
//! configuration runs without allocating in Rust and without releasing the GIL (both
//! would cost more than the algorithm); batches `(N, n)` release the GIL and run in
//! parallel with one workspace per worker thread.

use super::convert::{
    detached, f64_array, fext_arg, output, shape_err, to_py, urdf_options, urdf_text, write,
    RowArgs,
};
use crate::error::check_finite;
use crate::multibody::dh::{from_dh, DhConvention, DhRow};
use crate::multibody::{
    aba, batch, coriolis, crba, energy, kinematics, rnea, urdf, Data, JointType, Model, Se3,
};
use nalgebra::{Matrix3, Matrix4, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use std::sync::{Mutex, MutexGuard, RwLock, RwLockReadGuard};

/// A robot (kinematic tree) with its rigid-body dynamics; see `motioncore.Robot`.
#[pyclass(name = "Robot", module = "motioncore._core", subclass, frozen)]
pub struct PyRobot {
    model: RwLock<Model>,
    data: Mutex<Data>,
}

/// The workspace: the shared one if free, else a fresh one (another thread holds it).
enum Ws<'a> {
    Shared(MutexGuard<'a, Data>),
    Own(Box<Data>),
}
impl std::ops::Deref for Ws<'_> {
    type Target = Data;
    fn deref(&self) -> &Data {
        match self {
            Ws::Shared(g) => g,
            Ws::Own(d) => d,
        }
    }
}
impl std::ops::DerefMut for Ws<'_> {
    fn deref_mut(&mut self) -> &mut Data {
        match self {
            Ws::Shared(g) => &mut *g,
            Ws::Own(d) => &mut *d,
        }
    }
}

fn f64_of(d: &Bound<'_, PyDict>, key: &str, row: usize) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => v
            .extract::<f64>()
            .map(Some)
            .map_err(|_| PyTypeError::new_err(format!("rows[{row}]: {key}: expected a number"))),
        _ => Ok(None),
    }
}

const DH_KEYS: &[&str] = &[
    "joint", "a", "alpha", "d", "theta", "offset", "mass", "com", "inertia", "qlim", "name",
];

/// One DH row from a dict with keys `DH_KEYS`.
fn dh_row(d: &Bound<'_, PyDict>, k: usize) -> PyResult<DhRow> {
    for key in d.keys() {
        let key: String = key.extract()?;
        if !DH_KEYS.contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!(
                "rows[{k}]: unknown key {key:?}; expected some of {DH_KEYS:?}"
            )));
        }
    }
    let joint = match d.get_item("joint")? {
        None => JointType::Revolute,
        Some(v) if v.is_none() => JointType::Revolute,
        Some(v) => match v.extract::<String>()?.as_str() {
            "revolute" | "R" | "continuous" => JointType::Revolute,
            "prismatic" | "P" => JointType::Prismatic,
            other => {
                return Err(PyValueError::new_err(format!(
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
            .map_err(|_| PyTypeError::new_err(format!("rows[{k}]: com: expected 3 numbers")))?;
        if c.len() != 3 {
            return Err(PyValueError::new_err(format!(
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
                return Err(PyValueError::new_err(format!("rows[{k}]: inertia: expected a 3x3 matrix")))
            }
            Err(_) => v.extract::<Vec<f64>>().map_err(|_| {
                PyTypeError::new_err(format!(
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
                return Err(PyValueError::new_err(format!(
                    "rows[{k}]: inertia: expected 9, 3 or 6 values, got {n}"
                )))
            }
        };
    }
    if let Some(v) = d.get_item("qlim")?.filter(|v| !v.is_none()) {
        let l: (f64, f64) = v.extract().map_err(|_| {
            PyTypeError::new_err(format!("rows[{k}]: qlim: expected (lower, upper)"))
        })?;
        r.limits = Some(l);
    }
    if let Some(v) = d.get_item("name")?.filter(|v| !v.is_none()) {
        r.name = Some(v.extract()?);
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
        return Err(PyValueError::new_err(format!(
            "{name}: the rotation block is not a rotation matrix"
        )));
    }
    Ok(Se3::new(rot, Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)])))
}

fn gravity_arg(g: Option<[f64; 3]>) -> PyResult<Option<Vector3<f64>>> {
    match g {
        None => Ok(None),
        Some(g) if g.iter().all(|x| x.is_finite()) => Ok(Some(Vector3::from(g))),
        Some(g) => Err(PyValueError::new_err(format!(
            "gravity: expected 3 finite values, got {g:?}"
        ))),
    }
}

impl PyRobot {
    fn from_model(model: Model) -> Self {
        let data = Data::new(&model);
        Self {
            model: RwLock::new(model),
            data: Mutex::new(data),
        }
    }
    fn model(&self) -> RwLockReadGuard<'_, Model> {
        self.model.read().unwrap_or_else(|e| e.into_inner())
    }
    fn ws(&self, model: &Model) -> Ws<'_> {
        match self.data.try_lock() {
            Ok(g) => Ws::Shared(g),
            Err(std::sync::TryLockError::Poisoned(p)) => Ws::Shared(p.into_inner()),
            Err(_) => Ws::Own(Box::new(Data::new(model))),
        }
    }

    /// Shared driver of the `(q, [a, [b]]) -> array` methods: `per_row` is the length
    /// of one output row (`shape_tail` its shape); `single` runs one configuration on the
    /// shared workspace; `batched` runs `N` rows.
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &self,
        py: Python<'py>,
        args: &[(&str, &Bound<'py, PyAny>)],
        shape_tail: &[usize],
        out: Option<&Bound<'py, PyAny>>,
        single: impl FnOnce(&Model, &mut Data, &[&[f64]], &mut [f64]) -> crate::error::Result<()>,
        batched: impl FnOnce(&Model, usize, &[&[f64]], &mut [f64]) -> crate::error::Result<()> + Send,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        // The model's shape never changes (only gravity does), so a short read suffices
        // here; the algorithm takes its own read below (inside the GIL-free region for
        // a batch, so that a waiting gravity setter cannot deadlock with the GIL).
        let n = self.model().nb();
        let mut spec: [(&str, &Bound<'py, PyAny>, usize); 3] = [("", args[0].1, 0); 3];
        for (k, &(name, obj)) in args.iter().enumerate() {
            spec[k] = (name, obj, n);
        }
        let parsed = RowArgs::parse(py, &spec[..args.len()])?;
        let (sl, k) = parsed.slices()?;
        let slices = &sl[..k];
        let rows = parsed.rows;
        let (shape, dims) = parsed.out_shape(shape_tail);
        let (arr, given) = output(py, out, &shape[..dims])?;
        write(&arr, given, |o| match rows {
            None => {
                let m = self.model();
                let mut ws = self.ws(&m);
                single(&m, &mut ws, slices, o).map_err(to_py)
            }
            Some(r) => detached(py, || batched(&self.model(), r, slices, o)),
        })?;
        Ok(arr)
    }
}

#[pymethods]
impl PyRobot {
    /// Build from `source` of kind `"urdf"` (a path), `"urdf_string"` (URDF text), `"dh"`
    /// or `"mdh"` (a list of row dicts). `base` and `tool` (4x4) apply to DH tables;
    /// `gravity` (3,) overrides the default `(0, 0, -9.81)`.
    #[new]
    #[pyo3(signature = (source, kind="urdf", base=None, tool=None, gravity=None, allow_indefinite_inertia=None))]
    fn new(
        source: &Bound<'_, PyAny>,
        kind: &str,
        base: Option<&Bound<'_, PyAny>>,
        tool: Option<&Bound<'_, PyAny>>,
        gravity: Option<[f64; 3]>,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Self> {
        let g = gravity_arg(gravity)?;
        let py = source.py();
        let mut model = match kind {
            "urdf" | "urdf_string" => {
                if base.is_some_and(|b| !b.is_none()) || tool.is_some_and(|t| !t.is_none()) {
                    return Err(PyValueError::new_err("base/tool: only for DH tables"));
                }
                let opts = urdf_options(allow_indefinite_inertia);
                let text = urdf_text(source, kind, &opts)?;
                py.detach(|| urdf::from_urdf_str_with(&text, &opts))
                    .map_err(to_py)?
            }
            "dh" | "mdh" => {
                if allow_indefinite_inertia.is_some() {
                    return Err(PyValueError::new_err(format!(
                        "{}: only for URDF sources",
                        urdf::ALLOW_INDEFINITE_INERTIA
                    )));
                }
                let list: Vec<Bound<'_, PyAny>> = source
                    .extract()
                    .map_err(|_| PyTypeError::new_err("rows: expected a list of dicts"))?;
                let mut rows = Vec::with_capacity(list.len());
                for (k, r) in list.iter().enumerate() {
                    let d = r.cast::<PyDict>().map_err(|_| {
                        PyTypeError::new_err(format!("rows[{k}]: expected a dict (or a DHRow)"))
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
                return Err(PyValueError::new_err(format!(
                    "kind: expected 'urdf', 'urdf_string', 'dh' or 'mdh', got {other:?}"
                )))
            }
        };
        if let Some(g) = g {
            model.set_gravity(g);
        }
        Ok(Self::from_model(model))
    }

    /// Load a URDF file.
    #[classmethod]
    #[pyo3(signature = (path, gravity=None, allow_indefinite_inertia=None))]
    fn from_urdf<'py>(
        cls: &Bound<'py, PyType>,
        path: &Bound<'py, PyAny>,
        gravity: Option<[f64; 3]>,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let kw = PyDict::new(cls.py());
        kw.set_item("kind", "urdf")?;
        kw.set_item("gravity", gravity)?;
        kw.set_item(urdf::ALLOW_INDEFINITE_INERTIA, allow_indefinite_inertia)?;
        cls.call((path,), Some(&kw))
    }

    /// Parse URDF text.
    #[classmethod]
    #[pyo3(signature = (text, gravity=None, allow_indefinite_inertia=None))]
    fn from_urdf_string<'py>(
        cls: &Bound<'py, PyType>,
        text: &Bound<'py, PyAny>,
        gravity: Option<[f64; 3]>,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let kw = PyDict::new(cls.py());
        kw.set_item("kind", "urdf_string")?;
        kw.set_item("gravity", gravity)?;
        kw.set_item(urdf::ALLOW_INDEFINITE_INERTIA, allow_indefinite_inertia)?;
        cls.call((text,), Some(&kw))
    }

    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.model().name.clone()
    }
    /// Joint names: the order of `q`, `qd`, `qdd`, `tau`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model().joint_names().to_vec()
    }
    /// Joint types (`"revolute"`, `"continuous"`, `"prismatic"`).
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.model()
            .joint_types()
            .iter()
            .map(|t| t.name())
            .collect()
    }
    /// Names of the moving bodies (the child link of each joint), the rows of `f_ext`.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model().body_names().to_vec()
    }
    /// Names of the frames, the order of `forward_kinematics`.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model().frame_names()
    }
    /// Dimension of `q`.
    #[getter]
    fn nq(&self) -> usize {
        self.model().nq()
    }
    /// Dimension of `qd`, `qdd`, `tau`.
    #[getter]
    fn nv(&self) -> usize {
        self.model().nv()
    }
    /// Number of moving joints.
    #[getter]
    fn n_joints(&self) -> usize {
        self.model().nb()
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
    /// Lower joint limits (rad or m; -inf when absent).
    #[getter]
    fn lower_limits(&self) -> Vec<f64> {
        self.model().limits().iter().map(|l| l.lower).collect()
    }
    /// Upper joint limits (rad or m; inf when absent).
    #[getter]
    fn upper_limits(&self) -> Vec<f64> {
        self.model().limits().iter().map(|l| l.upper).collect()
    }
    /// Effort limits (N m or N; inf when absent).
    #[getter]
    fn effort_limits(&self) -> Vec<f64> {
        self.model().limits().iter().map(|l| l.effort).collect()
    }
    /// Gravity acceleration in world coordinates (m/s^2), default `(0, 0, -9.81)`.
    #[getter]
    fn gravity_vector(&self) -> [f64; 3] {
        let g = self.model().gravity;
        [g.x, g.y, g.z]
    }
    #[setter]
    fn set_gravity_vector(&self, py: Python<'_>, g: [f64; 3]) -> PyResult<()> {
        let g = gravity_arg(Some(g))?.expect("given");
        // Wait for running batches (which hold the read lock and need the GIL to return)
        // with the GIL released.
        py.detach(|| {
            self.model
                .write()
                .unwrap_or_else(|e| e.into_inner())
                .set_gravity(g)
        });
        Ok(())
    }

    /// Inverse dynamics (RNEA): `tau = M(q) qdd + C(q, qd) qd + g(q) - sum_i J_i^T f_ext_i`.
    ///
    /// `q` (rad or m), `qd`, `qdd`: `(n,)` or `(N, n)` (an `(n,)` companion is shared by
    /// the batch). `f_ext`: `(n_bodies, 6)` or `(N, n_bodies, 6)`, rows `[moment; force]`
    /// (N m; N) per body of `body_names`, in that body's frame. Returns `tau` (N m or N),
    /// `(n,)` or `(N, n)`, written into `out` if given.
    #[pyo3(signature = (q, qd, qdd, f_ext=None, out=None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model().nb();
        let fe = fext_arg(py, f_ext, q, n, n, "body_names")?;
        let fs = fe.as_ref().map(|a| a.as_slice()).transpose()?;
        self.run(
            py,
            &[("q", q), ("qd", qd), ("qdd", qdd)],
            &[n],
            out,
            |m, d, s, o| rnea::rnea_flat(m, d, s[0], s[1], s[2], fs, o),
            |m, r, s, o| batch::rnea_batch(m, r, s[0], s[1], s[2], fs, o),
        )
    }

    /// Generalized gravity `g(q)` = `rnea(q, 0, 0)` (N m or N): `(n,)` or `(N, n)`.
    #[pyo3(signature = (q, out=None))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model().nb();
        self.run(
            py,
            &[("q", q)],
            &[n],
            out,
            |m, d, s, o| rnea::gravity(m, d, s[0], o),
            |m, r, s, o| batch::gravity_batch(m, r, s[0], o),
        )
    }

    /// Nonlinear effects `C(q, qd) qd + g(q)` = `rnea(q, qd, 0)` (N m or N): `(n,)` or `(N, n)`.
    #[pyo3(signature = (q, qd, out=None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model().nb();
        self.run(
            py,
            &[("q", q), ("qd", qd)],
            &[n],
            out,
            |m, d, s, o| rnea::nonlinear_effects(m, d, s[0], s[1], o),
            |m, r, s, o| batch::nonlinear_effects_batch(m, r, s[0], s[1], o),
        )
    }

    /// The Coriolis matrix `C(q, qd)` with `Mdot - 2C` skew-symmetric: `(n, n)` or `(N, n, n)`.
    #[pyo3(signature = (q, qd, out=None))]
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model().nb();
        self.run(
            py,
            &[("q", q), ("qd", qd)],
            &[n, n],
            out,
            |m, d, s, o| coriolis::coriolis_matrix(m, d, s[0], s[1], o),
            |m, r, s, o| batch::coriolis_matrix_batch(m, r, s[0], s[1], o),
        )
    }

    /// The joint-space mass matrix `M(q)` by CRBA, both triangles filled (kg m^2, kg m,
    /// kg): `(n, n)` or `(N, n, n)`.
    #[pyo3(signature = (q, out=None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model().nb();
        self.run(
            py,
            &[("q", q)],
            &[n, n],
            out,
            |m, d, s, o| crba::crba(m, d, s[0], o),
            |m, r, s, o| batch::mass_matrix_batch(m, r, s[0], o),
        )
    }

    /// Forward dynamics (ABA): `qdd = M^-1 (tau - C qd - g + sum J^T f_ext)` (rad/s^2 or
    /// m/s^2), `(n,)` or `(N, n)`; arguments as in `rnea`, `tau` in N m or N.
    #[pyo3(signature = (q, qd, tau, f_ext=None, out=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model().nb();
        let fe = fext_arg(py, f_ext, q, n, n, "body_names")?;
        let fs = fe.as_ref().map(|a| a.as_slice()).transpose()?;
        self.run(
            py,
            &[("q", q), ("qd", qd), ("tau", tau)],
            &[n],
            out,
            |m, d, s, o| match fs {
                None => aba::aba(m, d, s[0], s[1], s[2], None, o),
                Some(fe) => {
                    let mut buf = std::mem::take(&mut d.fext);
                    rnea::unpack_fext(fe, &mut buf);
                    let r = aba::aba(m, d, s[0], s[1], s[2], Some(&buf), o);
                    d.fext = buf;
                    r
                }
            },
            |m, r, s, o| batch::aba_batch(m, r, s[0], s[1], s[2], fs, o),
        )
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
        let nf = self.model().frames().len();
        self.run(
            py,
            &[("q", q)],
            &[nf, 4, 4],
            out,
            |m, d, s, o| kinematics::frame_poses(m, d, s[0], o),
            |m, r, s, o| batch::forward_kinematics_batch(m, r, s[0], o),
        )
    }

    /// Kinetic energy (J): a float, or `(N,)` for a batch.
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let a = self.run(
            py,
            &[("q", q), ("qd", qd)],
            &[],
            None,
            |m, d, s, o| {
                o[0] = energy::kinetic_energy(m, d, s[0], s[1])?;
                Ok(())
            },
            |m, r, s, o| batch::kinetic_energy_batch(m, r, s[0], s[1], o),
        )?;
        scalar_or_array(py, a)
    }

    /// Potential energy `-sum m g . c` (J): a float, or `(N,)` for a batch.
    fn potential_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Py<PyAny>> {
        let a = self.run(
            py,
            &[("q", q)],
            &[],
            None,
            |m, d, s, o| {
                o[0] = energy::potential_energy(m, d, s[0])?;
                Ok(())
            },
            |m, r, s, o| batch::potential_energy_batch(m, r, s[0], o),
        )?;
        scalar_or_array(py, a)
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "Robot({:?}, {} joints, {} frames)",
            m.name,
            m.nb(),
            m.frames().len()
        )
    }
}

fn scalar_or_array(py: Python<'_>, a: Bound<'_, PyArrayDyn<f64>>) -> PyResult<Py<PyAny>> {
    if a.ndim() == 0 {
        let v: f64 = a.readonly().as_slice()?[0];
        Ok(v.into_pyobject(py)?.into_any().unbind())
    } else {
        Ok(a.into_any().unbind())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    Ok(())
}
