//! `_core.FloatingRobot`: a kinematic tree on a free-flyer base (Pinocchio's
//! `JointModelFreeFlyer` conventions); see `rust/src/multibody/floating.rs`.
//!
//! Arguments are one row `(len,)` or a batch `(N, len)` (`len` = `nq` for `q`, `nv` for
//! velocities, accelerations and torques); a `(len,)` companion is shared by the batch.
//! A single row runs on the shared workspace with the GIL held; a batch releases the GIL
//! and runs in parallel.

use super::convert::{detached, fext_arg, output, to_py, urdf_options, urdf_text, write, RowArgs};
use crate::error::Result;
use crate::multibody::batch::{par_rows, row};
use crate::multibody::floating::FloatingModel;
use crate::multibody::rnea::unpack_fext;
use crate::multibody::{urdf, Data, Force};
use nalgebra::Vector3;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::{Mutex, RwLock, RwLockReadGuard};

/// A floating-base robot; see `motioncore.dynamics`.
#[pyclass(name = "FloatingRobot", module = "motioncore._core", subclass, frozen)]
pub struct PyFloatingRobot {
    model: RwLock<FloatingModel>,
    data: Mutex<Data>,
}

type Kernel<'a> =
    dyn Fn(&FloatingModel, &mut Data, &[&[f64]], &mut [f64]) -> Result<()> + Sync + 'a;

/// A whole-batch kernel `(model, N, args, out)` (8 rows per vector, `multibody/simd.rs`).
type BatchKernel<'a> =
    dyn Fn(&FloatingModel, usize, &[&[f64]], &mut [f64]) -> Result<()> + Sync + 'a;

impl PyFloatingRobot {
    fn model(&self) -> RwLockReadGuard<'_, FloatingModel> {
        self.model.read().unwrap_or_else(|e| e.into_inner())
    }

    /// Run `f` on one row or a batch; `args` are `(name, array, row length)`.
    fn run<'py>(
        &self,
        py: Python<'py>,
        out: Option<&Bound<'py, PyAny>>,
        args: &[(&str, &Bound<'py, PyAny>, usize)],
        tail: &[usize],
        f: &Kernel<'_>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.run_batched(py, out, args, tail, f, None)
    }

    /// [`Self::run`], a batch by `batch` when given.
    fn run_batched<'py>(
        &self,
        py: Python<'py>,
        out: Option<&Bound<'py, PyAny>>,
        args: &[(&str, &Bound<'py, PyAny>, usize)],
        tail: &[usize],
        f: &Kernel<'_>,
        batch: Option<&BatchKernel<'_>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let parsed = RowArgs::parse(py, args)?;
        let (sl, k) = parsed.slices()?;
        let slices = &sl[..k];
        let rows = parsed.rows;
        let per: usize = tail.iter().product();
        let (shape, dims) = parsed.out_shape(tail);
        let (arr, given) = output(py, out, &shape[..dims])?;
        write(&arr, given, |out| {
            self.run_into(py, slices, rows, per, args, f, batch, out)
        })?;
        Ok(arr)
    }

    /// The computation of [`Self::run_batched`] into `out`.
    #[allow(clippy::too_many_arguments)]
    fn run_into(
        &self,
        py: Python<'_>,
        slices: &[&[f64]],
        rows: Option<usize>,
        per: usize,
        args: &[(&str, &Bound<'_, PyAny>, usize)],
        f: &Kernel<'_>,
        batch: Option<&BatchKernel<'_>>,
        out: &mut [f64],
    ) -> PyResult<()> {
        match (rows, batch) {
            (None, _) => {
                let m = self.model();
                let mut d = self.data.lock().unwrap_or_else(|e| e.into_inner());
                f(&m, &mut d, slices, out).map_err(to_py)?;
            }
            (Some(n), Some(b)) => {
                detached(py, || b(&self.model(), n, slices, out))?;
            }
            (Some(n), None) => {
                let lens: Vec<usize> = args.iter().map(|a| a.2).collect();
                detached(py, || {
                    let m = self.model();
                    par_rows(&m.tree, n, out, per.max(1), |d, k, o| {
                        let mut rs: [&[f64]; 4] = [&[]; 4];
                        for (j, s) in slices.iter().enumerate() {
                            rs[j] = row(s, k, lens[j]);
                        }
                        f(&m, d, &rs[..slices.len()], o)
                    })
                })?;
            }
        }
        Ok(())
    }

    fn fext<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<PyReadonlyArrayDyn<'py, f64>>> {
        let m = self.model();
        fext_arg(py, f_ext, q, m.nq(), m.nb() + 1, "body_names, base first")
    }
}

/// The wrenches of one configuration from a flat `(nb + 1, 6)` `f_ext`.
fn forces(flat: Option<&[f64]>) -> Option<Vec<Force<f64>>> {
    flat.map(|s| {
        let mut v = vec![Force::zero(); s.len() / 6];
        unpack_fext(s, &mut v);
        v
    })
}

fn scalar_or_array(py: Python<'_>, a: Bound<'_, PyArrayDyn<f64>>) -> PyResult<Py<PyAny>> {
    if a.ndim() == 0 {
        let v: f64 = a.readonly().as_slice()?[0];
        Ok(v.into_pyobject(py)?.into_any().unbind())
    } else {
        Ok(a.into_any().unbind())
    }
}

#[pymethods]
impl PyFloatingRobot {
    /// Build from URDF `source` (a path, or the text when `kind == "urdf_string"`).
    #[new]
    #[pyo3(signature = (source, kind="urdf", gravity=None, allow_indefinite_inertia=None))]
    fn new(
        source: &Bound<'_, PyAny>,
        kind: &str,
        gravity: Option<[f64; 3]>,
        allow_indefinite_inertia: Option<bool>,
    ) -> PyResult<Self> {
        if kind != "urdf" && kind != "urdf_string" {
            return Err(PyValueError::new_err(format!(
                "kind: a floating base is built from 'urdf' or 'urdf_string', got {kind:?}"
            )));
        }
        let opts = urdf_options(allow_indefinite_inertia);
        let text = urdf_text(source, kind, &opts)?;
        let mut m = source
            .py()
            .detach(|| urdf::from_urdf_str_floating_with(&text, &opts))
            .map_err(to_py)?;
        if let Some(g) = gravity {
            if g.iter().any(|x| !x.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "gravity: expected 3 finite values, got {g:?}"
                )));
            }
            m.tree.set_gravity(Vector3::from(g));
        }
        let data = Data::new(&m.tree);
        Ok(Self {
            model: RwLock::new(m),
            data: Mutex::new(data),
        })
    }

    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.model().tree.name.clone()
    }
    /// Name of the base link (the free-flyer body).
    #[getter]
    fn base_name(&self) -> String {
        self.model().base_name.clone()
    }
    /// Movable joints after the root, in the order of `q[7:]` and `v[6:]`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model().tree.joint_names().to_vec()
    }
    /// Bodies: the base, then the child link of each joint (rows of `f_ext`).
    #[getter]
    fn body_names(&self) -> Vec<String> {
        let m = self.model();
        let mut v = vec![m.base_name.clone()];
        v.extend(m.tree.body_names().iter().cloned());
        v
    }
    /// Frames, in the order of `forward_kinematics`.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model().tree.frame_names()
    }
    /// `n_joints + 7`.
    #[getter]
    fn nq(&self) -> usize {
        self.model().nq()
    }
    /// `n_joints + 6`.
    #[getter]
    fn nv(&self) -> usize {
        self.model().nv()
    }
    /// Number of movable joints after the root.
    #[getter]
    fn n_joints(&self) -> usize {
        self.model().nb()
    }
    /// Total mass (kg), base included.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model().total_mass()
    }
    /// Lower joint limits (joints after the root).
    #[getter]
    fn lower_limits(&self) -> Vec<f64> {
        self.model().tree.limits().iter().map(|l| l.lower).collect()
    }
    /// Upper joint limits (joints after the root).
    #[getter]
    fn upper_limits(&self) -> Vec<f64> {
        self.model().tree.limits().iter().map(|l| l.upper).collect()
    }
    /// Gravity (world, m/s^2).
    #[getter]
    fn gravity_vector(&self) -> [f64; 3] {
        self.model().tree.gravity.into()
    }
    #[setter]
    fn set_gravity_vector(&self, py: Python<'_>, g: [f64; 3]) -> PyResult<()> {
        if g.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "gravity_vector: expected 3 finite values, got {g:?}"
            )));
        }
        // Wait for running batches (they hold the read lock) with the GIL released, as
        // Robot's setter does: the interpreter keeps running meanwhile.
        py.detach(|| {
            self.model
                .write()
                .unwrap_or_else(|e| e.into_inner())
                .tree
                .set_gravity(Vector3::from(g))
        });
        Ok(())
    }

    /// Inverse dynamics `tau` (nv) for `(q, v, a)`; `f_ext` `(n_bodies, 6)` in body frames
    /// (shared by a batch) or `(N, n_bodies, 6)` (one set per configuration).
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
        let fa = self.fext(py, q, f_ext)?;
        let fs = fa.as_ref().map(|a| a.as_slice()).transpose()?;
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run_batched(
            py,
            out,
            &[("q", q, nq), ("v", v, nv), ("a", a, nv)],
            &[nv],
            &|m, d, s, o| m.rnea(d, s[0], s[1], s[2], forces(fs).as_deref(), true, o),
            Some(&|m, n, s, o| m.rnea_batch(n, s[0], s[1], s[2], fs, true, o)),
        )
    }

    /// Generalized gravity `rnea(q, 0, 0)` (nv).
    #[pyo3(signature = (q, out=None))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        let z = vec![0.0; nv];
        self.run_batched(
            py,
            out,
            &[("q", q, nq)],
            &[nv],
            &|m, d, s, o| m.rnea(d, s[0], &z, &z, None, true, o),
            Some(&|m, n, s, o| m.rnea_batch(n, s[0], &z, &z, None, true, o)),
        )
    }

    /// `C(q, v) v + g(q)` = `rnea(q, v, 0)` (nv).
    #[pyo3(signature = (q, v, out=None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        let z = vec![0.0; nv];
        self.run_batched(
            py,
            out,
            &[("q", q, nq), ("v", v, nv)],
            &[nv],
            &|m, d, s, o| m.rnea(d, s[0], s[1], &z, None, true, o),
            Some(&|m, n, s, o| m.rnea_batch(n, s[0], s[1], &z, None, true, o)),
        )
    }

    /// The Coriolis matrix `C(q, v)` `(nv, nv)`, `Mdot - 2C` skew-symmetric.
    #[pyo3(signature = (q, v, out=None))]
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run(
            py,
            out,
            &[("q", q, nq), ("v", v, nv)],
            &[nv, nv],
            &|m, d, s, o| m.coriolis(d, s[0], s[1], o),
        )
    }

    /// Mass matrix `(nv, nv)` (CRBA), base rows/columns first.
    #[pyo3(signature = (q, out=None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run(py, out, &[("q", q, nq)], &[nv, nv], &|m, d, s, o| {
            m.crba(d, s[0], o)
        })
    }

    /// Forward dynamics (ABA): `a` (nv) under `tau` at `(q, v)`; `f_ext` as in `rnea`.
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
        let fa = self.fext(py, q, f_ext)?;
        let fs = fa.as_ref().map(|a| a.as_slice()).transpose()?;
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run_batched(
            py,
            out,
            &[("q", q, nq), ("v", v, nv), ("tau", tau, nv)],
            &[nv],
            &|m, d, s, o| m.aba(d, s[0], s[1], s[2], forces(fs).as_deref(), o),
            Some(&|m, n, s, o| m.aba_batch(n, s[0], s[1], s[2], fs, o)),
        )
    }

    /// World poses of every frame, `(n_frames, 4, 4)`.
    #[pyo3(signature = (q, out=None))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nq = self.model().nq();
        let nf = self.model().tree.frames().len();
        self.run(py, out, &[("q", q, nq)], &[nf, 4, 4], &|m, d, s, o| {
            m.frame_poses(d, s[0], o)
        })
    }

    /// Kinetic energy (J): a float, or `(N,)`.
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        let a = self.run(
            py,
            None,
            &[("q", q, nq), ("v", v, nv)],
            &[],
            &|m, d, s, o| {
                o[0] = m.kinetic_energy(d, s[0], s[1])?;
                Ok(())
            },
        )?;
        scalar_or_array(py, a)
    }

    /// Potential energy `-sum m g . c` (J): a float, or `(N,)`.
    fn potential_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Py<PyAny>> {
        let nq = self.model().nq();
        let a = self.run(py, None, &[("q", q, nq)], &[], &|m, d, s, o| {
            o[0] = m.potential_energy(d, s[0])?;
            Ok(())
        })?;
        scalar_or_array(py, a)
    }

    /// `q (+) v dt` (nq): exponential map on the base, quaternion kept unit.
    #[pyo3(signature = (q, v, dt, out=None))]
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        dt: f64,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if !dt.is_finite() {
            return Err(PyValueError::new_err(format!(
                "dt: expected a finite float, got {dt}"
            )));
        }
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run(
            py,
            out,
            &[("q", q, nq), ("v", v, nv)],
            &[nq],
            &|m, _d, s, o| m.integrate(s[0], s[1], dt, o),
        )
    }

    /// `q1 (-) q0` (nv): the `v` with `integrate(q0, v, 1) == q1`.
    #[pyo3(signature = (q0, q1, out=None))]
    fn difference<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        q1: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run(
            py,
            out,
            &[("q0", q0, nq), ("q1", q1, nq)],
            &[nv],
            &|m, _d, s, o| m.difference(s[0], s[1], o),
        )
    }

    /// Centre of mass (world, m), `(3,)`.
    #[pyo3(signature = (q, out=None))]
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nq = self.model().nq();
        self.run(py, out, &[("q", q, nq)], &[3], &|m, d, s, o| {
            let c = m.com(d, s[0])?;
            o.copy_from_slice(c.as_slice());
            Ok(())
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
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run(py, out, &[("q", q, nq)], &[6, nv], &|m, d, s, o| {
            m.ccrba(d, s[0], o).map(|_| ())
        })
    }

    /// Rate of change of the centroidal momentum `[dl/dt; dk/dt]` (6,) at `(q, v, a)`
    /// (world axes, about the centre of mass), from the base rows of a gravity-free RNEA.
    #[pyo3(signature = (q, v, a, out=None))]
    fn centroidal_momentum_rate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (nq, nv) = (self.model().nq(), self.model().nv());
        self.run(
            py,
            out,
            &[("q", q, nq), ("v", v, nv), ("a", a, nv)],
            &[6],
            &|m, d, s, o| {
                let mut t = vec![0.0; nv];
                let h = m.momentum_rate(d, s[0], s[1], s[2], &mut t)?;
                o.copy_from_slice(h.as_slice());
                Ok(())
            },
        )
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "FloatingRobot({:?}, base {:?}, {} joints, nq {}, nv {})",
            m.tree.name,
            m.base_name,
            m.nb(),
            m.nq(),
            m.nv()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFloatingRobot>()?;
    Ok(())
}
