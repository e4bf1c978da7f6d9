//! Array conversion and error mapping shared by the bindings.

use crate::error::Error;
use numpy::ndarray::IxDyn;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A crate error as a Python `ValueError` (the message names the argument).
pub fn to_py(e: Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Any array-like as a C-contiguous float64 array (zero-copy when it already is one).
pub fn f64_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        let aligned = (a.data() as usize).is_multiple_of(std::mem::align_of::<f64>());
        if a.is_c_contiguous() && aligned {
            return Ok(a.readonly());
        }
    }
    // A copy that is C-contiguous and aligned (arrays rebuilt from byte buffers, e.g.
    // after pickling, can be misaligned).
    let np = py.import("numpy")?;
    let conv = np
        .call_method1("require", (obj, "float64", ("C", "A")))
        .map_err(|e| {
            PyTypeError::new_err(format!(
                "{name}: expected an array of float64 (or convertible to one), got {} ({e})",
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
    let a = conv.cast::<PyArrayDyn<f64>>().map_err(|_| {
        PyTypeError::new_err(format!("{name}: could not convert to a float64 array"))
    })?;
    Ok(a.readonly())
}

/// The array arguments of a "one row or a batch" method, checked: at most 4.
pub struct RowArgs<'py> {
    arrays: [Option<PyReadonlyArrayDyn<'py, f64>>; 4],
    len: usize,
    /// `Some(N)` for a batch of `N` rows (the first argument was `(N, len)`).
    pub rows: Option<usize>,
}

impl<'py> RowArgs<'py> {
    /// `args` are `(name, object, row length)`: the first is `(len,)` (one row) or
    /// `(N, len)` (a batch of `N`); every other is `(len,)` (shared by the batch) or, in a
    /// batch, `(N, len)`; all values finite. Errors name the argument and the shape.
    pub fn parse(py: Python<'py>, args: &[(&str, &Bound<'py, PyAny>, usize)]) -> PyResult<Self> {
        assert!(args.len() <= 4, "RowArgs: at most 4 arguments");
        let mut arrays: [Option<PyReadonlyArrayDyn<'py, f64>>; 4] = [None, None, None, None];
        let mut rows = None;
        for (k, &(name, obj, len)) in args.iter().enumerate() {
            let a = f64_array(py, obj, name)?;
            let first = args[0].0;
            let r = match (a.shape(), k, rows) {
                ([l], _, _) if *l == len => None,
                ([m, l], 0, _) if *l == len => Some(*m),
                ([m, l], _, Some(r)) if *l == len && *m == r => Some(r),
                _ => {
                    let exp = match rows {
                        _ if k == 0 => format!("({len},) or (N, {len})"),
                        Some(r) => format!("({len},) or ({r}, {len}) like {first}"),
                        None => format!("({len},) like {first}"),
                    };
                    return Err(shape_err(name, &exp, a.shape()));
                }
            };
            if k == 0 {
                rows = r;
            }
            crate::error::check_finite(name, a.as_slice()?).map_err(to_py)?;
            arrays[k] = Some(a);
        }
        Ok(Self {
            arrays,
            len: args.len(),
            rows,
        })
    }

    /// The arguments' values, in order (`len()` of them).
    pub fn slices(&self) -> PyResult<([&[f64]; 4], usize)> {
        let mut s: [&[f64]; 4] = [&[]; 4];
        for (k, a) in self.arrays.iter().take(self.len).enumerate() {
            if let Some(a) = a {
                s[k] = a.as_slice()?;
            }
        }
        Ok((s, self.len))
    }

    /// The output shape: `tail`, with `N` in front for a batch (at most 4 dimensions).
    pub fn out_shape(&self, tail: &[usize]) -> ([usize; 4], usize) {
        let mut shape = [0usize; 4];
        let mut k = 0;
        if let Some(r) = self.rows {
            shape[0] = r;
            k = 1;
        }
        shape[k..k + tail.len()].copy_from_slice(tail);
        (shape, k + tail.len())
    }
}

/// External wrenches `f_ext` of a dynamics call, checked against `q` (rows of `nq`):
/// `(nbodies, 6)` (shared by a batch) or, with a batch of `N` rows of `q`,
/// `(N, nbodies, 6)`; finite. `bodies` names the rows in the error. `None` stays `None`;
/// a `q` of a bad shape is left to the call to report.
pub fn fext_arg<'py>(
    py: Python<'py>,
    f_ext: Option<&Bound<'py, PyAny>>,
    q: &Bound<'py, PyAny>,
    nq: usize,
    nbodies: usize,
    bodies: &str,
) -> PyResult<Option<PyReadonlyArrayDyn<'py, f64>>> {
    let Some(f) = f_ext.filter(|f| !f.is_none()) else {
        return Ok(None);
    };
    let rows = match f64_array(py, q, "q")?.shape() {
        [r, l] if *l == nq => Some(*r),
        _ => None,
    };
    let a = f64_array(py, f, "f_ext")?;
    let ok = match (a.shape(), rows) {
        ([b, 6], _) => *b == nbodies,
        ([r, b, 6], Some(rr)) => *b == nbodies && *r == rr,
        _ => false,
    };
    if !ok {
        let one = format!("({nbodies}, 6) (one [n; f] row per body of {bodies}, body frame)");
        let exp = match rows {
            None => one,
            Some(r) => format!("{one} or ({r}, {nbodies}, 6)"),
        };
        return Err(shape_err("f_ext", &exp, a.shape()));
    }
    crate::error::check_finite("f_ext", a.as_slice()?).map_err(to_py)?;
    Ok(Some(a))
}

/// Shape of an array as a string like `(3, 2)`.
pub fn shape_str(shape: &[usize]) -> String {
    match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A shape error as a `ValueError`.
pub fn shape_err(name: &str, expected: &str, got: &[usize]) -> PyErr {
    PyValueError::new_err(format!(
        "{name}: expected shape {expected}, got {}",
        shape_str(got)
    ))
}

/// A new, uninitialized float64 array of `shape`. The caller writes every element.
pub fn new_array<'py>(py: Python<'py>, shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
    // SAFETY: every caller writes every element before handing the array to Python.
    unsafe { PyArrayDyn::<f64>::new(py, IxDyn(shape), false) }
}

/// A mutable view of a freshly created array (no other reference to it exists yet).
#[allow(clippy::mut_from_ref)]
pub fn slice_mut<'a>(a: &'a Bound<'_, PyArrayDyn<f64>>) -> &'a mut [f64] {
    // SAFETY: the array was just created by `new_array`, is C-contiguous, and no
    // other view of it exists while the returned slice lives.
    unsafe { a.as_slice_mut().expect("new arrays are contiguous") }
}

/// Run `f` with the GIL released, on the threads chosen by
/// [`crate::threads::set_num_threads`]; a panic becomes a `RuntimeError` instead of
/// crossing into Python.
pub fn detached<T: Send, F: FnOnce() -> crate::error::Result<T> + Send>(
    py: Python<'_>,
    f: F,
) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(|| crate::threads::install(f))))
        .map_err(|p| {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            PyRuntimeError::new_err(format!("motioncore internal error (please report): {msg}"))
        })?
        .map_err(to_py)
}

/// A non-negative integer argument.
pub fn positive_dt(dt: f64) -> PyResult<f64> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(PyValueError::new_err(format!(
            "dt: expected a finite value > 0, got {dt}"
        )));
    }
    Ok(dt)
}

/// The output array: a new one of `shape`, or the caller's `out` (checked).
pub fn output<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, bool)> {
    match out {
        None => Ok((new_array(py, shape), false)),
        Some(o) => {
            let a = o.cast::<PyArrayDyn<f64>>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "out: expected a float64 numpy array of shape {}, got {}",
                    shape_str(shape),
                    o.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?;
            if a.shape() != shape {
                return Err(shape_err("out", &shape_str(shape), a.shape()));
            }
            if !a.is_c_contiguous() {
                return Err(PyValueError::new_err("out: expected a C-contiguous array"));
            }
            Ok((a.clone(), true))
        }
    }
}

/// Run `f` on the output slice of `arr` (borrow-checked when it is the caller's `out`).
pub fn write<F: FnOnce(&mut [f64]) -> PyResult<()>>(
    arr: &Bound<'_, PyArrayDyn<f64>>,
    given: bool,
    f: F,
) -> PyResult<()> {
    if given {
        let mut rw = arr.try_readwrite().map_err(|_| {
            PyValueError::new_err("out: the array is not writeable or aliases an input argument")
        })?;
        f(rw.as_slice_mut()?)
    } else {
        f(slice_mut(arr))
    }
}
