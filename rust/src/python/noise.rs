//! Gaussian noise: a covariance validated and factored once (`_core.Gaussian`, held by
//! `motioncore.noise.Additive` / `Disturbance`), and the one reader of a noise argument
//! ([`gaussian_arg`]) used by every binding that draws noise.

use super::convert::value_err;
use super::convert::{f64_array, guard, out_array, shape_err, shape_str, slice_mut, to_py};
use crate::noise::Gaussian;
use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::ops::Deref;

/// `Gaussian(cov, name="cov")`: a zero-mean Gaussian `N(0, cov)` whose covariance
/// (square, finite, symmetric, positive semi-definite) is checked and factored here, once:
/// `factor` `S` with `S S^T = cov` (Cholesky where `cov` is positive definite). `name`
/// is the argument named in error messages.
#[pyclass(frozen, name = "Gaussian", module = "motioncore._core")]
pub struct PyGaussian(Gaussian);

#[pymethods]
impl PyGaussian {
    #[new]
    #[pyo3(signature = (cov, name="cov"))]
    fn new(py: Python<'_>, cov: &Bound<'_, PyAny>, name: &str) -> PyResult<Self> {
        guard(|| {
            let a = f64_array(py, cov, name)?;
            let d = match a.shape() {
                [r, c] if r == c => *r,
                s => return Err(shape_err(name, "(d, d)", s)),
            };
            Ok(Self(Gaussian::new(name, a.as_slice()?, d).map_err(to_py)?))
        })
    }

    /// The dimension `d`.
    #[getter]
    fn dim(&self) -> usize {
        self.0.dim()
    }

    /// The covariance `(d, d)` (a new array).
    #[getter]
    fn cov<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.square(py, self.0.cov())
    }

    /// The factor `S` `(d, d)` with `S S^T = cov` (a new array).
    #[getter]
    fn factor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.square(py, self.0.factor())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let cov = slf.get().cov(py)?;
        PyTuple::new(
            py,
            [
                slf.get_type().into_any(),
                PyTuple::new(py, [cov.into_any()])?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        format!("Gaussian(dim={})", self.0.dim())
    }
}

impl PyGaussian {
    fn square<'py>(&self, py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let d = self.0.dim();
        let out = out_array(py, &[d, d], "cov")?;
        slice_mut(&out).copy_from_slice(v);
        Ok(out)
    }
}

/// A noise argument as read by [`gaussian_arg`]: the `Gaussian` the caller built
/// (borrowed, not factored again) or one built here from a covariance array.
pub enum GaussianArg<'py> {
    /// A `_core.Gaussian` object.
    Built(Bound<'py, PyGaussian>),
    /// Factored from a covariance array given in its place.
    Owned(Gaussian),
}

impl Deref for GaussianArg<'_> {
    type Target = Gaussian;
    fn deref(&self) -> &Gaussian {
        match self {
            GaussianArg::Built(b) => &b.get().0,
            GaussianArg::Owned(g) => g,
        }
    }
}

/// The noise argument `noise` of a model: a `Gaussian` (as `motioncore.noise.Additive` /
/// `Disturbance` hold one) or a covariance array, of dimension `d` (the model's `dim`,
/// `"nx"` or `"ne"`); `what` says which noise (`"additive"`, `"disturbance"`).
pub fn gaussian_arg<'py>(
    py: Python<'py>,
    c: &Bound<'py, PyAny>,
    what: &str,
    dim: &str,
    d: usize,
) -> PyResult<GaussianArg<'py>> {
    let wrong = |got: &[usize]| {
        value_err(format!(
            "noise: the {what} covariance must be ({d}, {d}) for this model ({dim} = {d}), got {}",
            shape_str(got)
        ))
    };
    if let Ok(g) = c.cast::<PyGaussian>() {
        let k = g.get().0.dim();
        return if k == d {
            Ok(GaussianArg::Built(g.clone()))
        } else {
            Err(wrong(&[k, k]))
        };
    }
    let a = f64_array(py, c, "noise")?;
    if a.shape() != [d, d] {
        return Err(wrong(a.shape()));
    }
    Gaussian::new(&format!("noise ({what} covariance)"), a.as_slice()?, d)
        .map(GaussianArg::Owned)
        .map_err(to_py)
}

/// [`gaussian_arg`] of an optional argument.
pub fn gaussian_opt<'py>(
    py: Python<'py>,
    c: Option<&Bound<'py, PyAny>>,
    what: &str,
    dim: &str,
    d: usize,
) -> PyResult<Option<GaussianArg<'py>>> {
    c.map(|c| gaussian_arg(py, c, what, dim, d)).transpose()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyGaussian>()?;
    Ok(())
}
