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
    Ok(())
}
