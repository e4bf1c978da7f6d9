//! Python bindings (cargo feature `python`): arrays in, errors out, no numerics.
//!
//! The module is `motioncore._core`; the public Python API lives in `python/motioncore`.

mod buffers;
mod convert;
mod linear;
mod models;
mod multibody;
mod noise;
mod nonholonomic;
mod probabilistic;

use pyo3::prelude::*;

/// The compiled core of motioncore (private; use the `motioncore` package).
#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    models::register(m)?;
    multibody::register(m)?;
    noise::register(m)?;
    linear::register(m)?;
    probabilistic::register(m)?;
    nonholonomic::register(m)?;
    m.add_function(wrap_pyfunction!(set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add_function(wrap_pyfunction!(buffers::_result_pool, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    Ok(())
}

/// Hidden, for the tests of the panic guard: panic deliberately inside a parallel
/// kernel of the core, on the calling thread (`"guard"`) or with the GIL released
/// (`"detached"`). Both must raise `motioncore.errors.InternalError`.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>, path: &str) -> PyResult<f64> {
    convert::guard(|| match path {
        "guard" => Ok(crate::validate::panic_in_kernel(64)?),
        "detached" => convert::detached(py, || crate::validate::panic_in_kernel(64)),
        _ => Err(convert::value_err(format!(
            "path: expected \"guard\" or \"detached\", got {path:?}"
        ))),
    })
}

/// Run every later batched call (rollouts, dynamics batches, samplers) on `n` threads;
/// `0` restores the default, one thread per core (or `RAYON_NUM_THREADS`).
#[pyfunction]
fn set_num_threads(n: &Bound<'_, PyAny>) -> PyResult<()> {
    convert::guard(|| {
        let n = convert::uint_arg(n, "n", usize::MAX as u64)? as usize;
        crate::threads::set_num_threads(n).map_err(convert::to_py)
    })
}

/// The number of threads batched calls run on.
#[pyfunction]
fn get_num_threads() -> usize {
    crate::threads::num_threads()
}

/// The vector instructions of this process's batched kernels: `"avx512"`, `"avx2"` or
/// `"scalar"` (see `crate::simd_dispatch`); a `ValueError` if `MOTIONCORE_SIMD` is invalid.
#[pyfunction]
fn simd_level() -> PyResult<&'static str> {
    match crate::simd_dispatch::configured() {
        Ok(l) => Ok(l.name()),
        Err(e) => Err(pyo3::exceptions::PyValueError::new_err(e.clone())),
    }
}
