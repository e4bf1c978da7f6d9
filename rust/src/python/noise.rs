//! Noise helpers: covariance validation and factors (`_core.gaussian_factor`).

use super::convert::{f64_array, guard, out_array, shape_err, slice_mut, to_py};
use crate::noise::Gaussian;
use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Validate a covariance (square, finite, symmetric, positive semi-definite) and return
/// a factor `S` with `S S^T = cov`. `name` is used in error messages.
#[pyfunction]
#[pyo3(signature = (cov, name="cov"))]
fn gaussian_factor<'py>(
    py: Python<'py>,
    cov: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let a = f64_array(py, cov, name)?;
        let d = match a.shape() {
            [r, c] if r == c => *r,
            s => return Err(shape_err(name, "(d, d)", s)),
        };
        let g = Gaussian::new(name, a.as_slice()?, d).map_err(to_py)?;
        let out = out_array(py, &[d, d], name)?;
        slice_mut(&out).copy_from_slice(g.factor());
        Ok(out)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(gaussian_factor, m)?)?;
    Ok(())
}
