//! Python bindings (cargo feature `python`): arrays in, errors out, no numerics.
//!
//! The module is `motioncore._core`; the public Python API lives in `python/motioncore`.

mod convert;
mod floating;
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
    floating::register(m)?;
    noise::register(m)?;
    linear::register(m)?;
    probabilistic::register(m)?;
    nonholonomic::register(m)?;
    m.add_function(wrap_pyfunction!(set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    Ok(())
}

/// Run every later batched call (rollouts, dynamics batches, samplers) on `n` threads;
/// `0` restores the default, one thread per core (or `RAYON_NUM_THREADS`).
#[pyfunction]
fn set_num_threads(n: i64) -> PyResult<()> {
    let n = usize::try_from(n).map_err(|_| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "n: expected an integer >= 0 (0: one thread per core), got {n}"
        ))
    })?;
    crate::threads::set_num_threads(n).map_err(convert::to_py)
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
