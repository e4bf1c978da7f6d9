//! Array conversion, error mapping and the panic guard shared by the bindings.
//!
//! # The boundary rules
//!
//! - **Errors**: [`to_py`] is the one mapping of a crate [`Error`] onto the classes of
//!   `motioncore.errors` (each also a `ValueError`, `TypeError`, `MemoryError`,
//!   `NotImplementedError` or `RuntimeError`); bindings build their own errors as
//!   [`Error`]s and convert them here, so every message has one format.
//! - **Panics never cross into Python**: every binding entry runs its body inside
//!   [`guard`] (and work with the GIL released inside [`detached`], which guards too).
//!   A panic anywhere below, on the calling thread or on a rayon worker (rayon resumes
//!   the panic on the thread that joined), is caught and raised as
//!   `motioncore.errors.InternalError` ("internal error, please report: ..."), a
//!   `RuntimeError`, never as pyo3's `PanicException`. To guard an entry, wrap its body:
//!
//!   ```ignore
//!   #[pyfunction]
//!   fn entry<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
//!       guard(|| {
//!           // ... the body as before, `?` and `return Err(..)` unchanged ...
//!       })
//!   }
//!   ```
//!
//! - **Sizes**: outputs are allocated by [`out_array`], which checks the size against
//!   the address space ([`crate::validate::alloc_len`]) and allocates large arrays
//!   fallibly, so a huge count is a `TooLargeError` naming the argument, not an abort.
//! - **Types**: [`f64_array`] refuses complex, string and other non-numeric arrays with
//!   an `ArgumentTypeError` (a `TypeError`) naming the argument; [`uint_arg`] reads counts
//!   and seeds (a `bool`, a negative value or one beyond the range is an error naming the
//!   argument).

use crate::batch::{Rows, Work};
use crate::error::Error;
use crate::multibody::urdf;
use crate::validate;
use numpy::ndarray::IxDyn;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyComplex, PyFloat, PyInt, PyType};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The class `name` of `motioncore.errors`, or the built-in `fallback` when the package
/// module cannot be imported (the core used on its own).
fn class<'py>(
    py: Python<'py>,
    name: &str,
    fallback: fn(Python<'py>) -> Bound<'py, PyType>,
) -> Bound<'py, PyType> {
    static MODULE: PyOnceLock<Option<Py<PyModule>>> = PyOnceLock::new();
    let module = MODULE.get_or_init(py, || {
        py.import("motioncore.errors").ok().map(|m| m.unbind())
    });
    module
        .as_ref()
        .and_then(|m| m.bind(py).getattr(name).ok())
        .and_then(|c| c.cast_into::<PyType>().ok())
        .unwrap_or_else(|| fallback(py))
}

/// The class of `motioncore.errors` for an error.
fn error_class<'py>(py: Python<'py>, e: &Error) -> Bound<'py, PyType> {
    let (name, fallback): (&str, fn(Python<'py>) -> Bound<'py, PyType>) = match e.root() {
        Error::Shape { .. } => ("ShapeError", |py| py.get_type::<PyValueError>()),
        Error::NonFinite { .. } => ("NonFiniteError", |py| py.get_type::<PyValueError>()),
        Error::Invalid { .. } => ("InvalidArgumentError", |py| py.get_type::<PyValueError>()),
        Error::Singular(_) => ("SingularError", |py| py.get_type::<PyValueError>()),
        Error::Unsupported(_) => ("UnsupportedError", |py| {
            py.get_type::<pyo3::exceptions::PyNotImplementedError>()
        }),
        Error::Type { .. } => ("ArgumentTypeError", |py| py.get_type::<PyTypeError>()),
        Error::TooLarge { .. } => ("TooLargeError", |py| py.get_type::<PyMemoryError>()),
        Error::Internal(_) => ("InternalError", |py| py.get_type::<PyRuntimeError>()),
        Error::AtRow { .. } => unreachable!("root() has no row context"),
    };
    class(py, name, fallback)
}

/// An `InvalidArgumentError` (a `ValueError`) with a message that already names the
/// argument, what was expected and what came.
pub fn value_err(msg: impl Into<String>) -> PyErr {
    let msg = msg.into();
    Python::attach(|py| {
        PyErr::from_type(
            class(py, "InvalidArgumentError", |py| {
                py.get_type::<PyValueError>()
            }),
            (msg,),
        )
    })
}

/// An `ArgumentTypeError` (a `TypeError`) with a message that already names the argument.
pub fn type_msg_err(msg: impl Into<String>) -> PyErr {
    let msg = msg.into();
    Python::attach(|py| {
        PyErr::from_type(
            class(py, "ArgumentTypeError", |py| py.get_type::<PyTypeError>()),
            (msg,),
        )
    })
}

/// A crate error as the Python exception of its class (see the module docs).
pub fn to_py(e: Error) -> PyErr {
    // An UnsupportedError says what it is: its message is the bare text.
    let msg = match &e {
        Error::Unsupported(m) => m.clone(),
        other => other.to_string(),
    };
    Python::attach(|py| {
        let err = PyErr::from_type(error_class(py, &e), (msg,));
        if let Some(row) = e.row() {
            // The row of the batch, for code that handles the error (`err.row`).
            let _ = err.value(py).setattr("row", row);
        }
        err
    })
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        to_py(e)
    }
}

/// The message of a caught panic as an [`Error::Internal`].
fn internal(p: Box<dyn std::any::Any + Send>) -> Error {
    let msg = p
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    Error::Internal(msg)
}

/// Run the body of a binding entry, turning a panic (here or on a worker thread) into
/// `motioncore.errors.InternalError` instead of pyo3's `PanicException`.
pub fn guard<T, F: FnOnce() -> PyResult<T>>(f: F) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(to_py(internal(p))))
}

/// A type error naming the argument (an `ArgumentTypeError`).
pub fn type_err(arg: &str, expected: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    to_py(Error::Type {
        arg: arg.to_string(),
        expected: expected.to_string(),
        got: type_name(obj),
    })
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default()
}

/// A real-number argument: a Python `float` or `int`, or a numpy real scalar. A `bool`, a
/// complex number (whose imaginary part a plain float conversion would drop) or anything
/// else is a `TypeError` naming `arg`; the value itself is checked by the core.
pub fn real_arg(obj: &Bound<'_, PyAny>, arg: &str) -> PyResult<f64> {
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(f.value());
    }
    let name = type_name(obj);
    if obj.is_instance_of::<PyBool>()
        || obj.is_instance_of::<PyComplex>()
        || name.starts_with("complex")
        || name.starts_with("bool")
    {
        return Err(type_err(arg, "a real number (float or int)", obj));
    }
    obj.extract::<f64>()
        .map_err(|_| type_err(arg, "a real number (float or int)", obj))
}

/// [`real_arg`] for each real-valued keyword of the bindings, as the converters that
/// `#[pyo3(from_py_with = ...)]` takes (one function per argument name).
pub mod real {
    use pyo3::prelude::*;

    macro_rules! real_args {
        ($($f:ident),* $(,)?) => {
            $(
                #[doc = concat!("The argument `", stringify!($f), "` (see [`super::real_arg`]).")]
                pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
                    super::real_arg(obj, stringify!($f))
                }
            )*
        };
    }
    real_args!(dt, rtol, atol, wheelbase, alpha, beta, kappa);
}

/// A non-negative integer argument (a count or a seed) at most `max`: a `bool`, a
/// non-integer, a negative value or one beyond `max` is an error naming `arg`.
pub fn uint_arg(obj: &Bound<'_, PyAny>, arg: &str, max: u64) -> PyResult<u64> {
    if obj.is_instance_of::<PyBool>() {
        return Err(type_err(arg, "an integer", obj));
    }
    let v = if obj.is_instance_of::<PyInt>() {
        obj.clone()
    } else {
        // numpy integers and other objects with __index__
        match obj.call_method0("__index__") {
            Ok(v) if v.is_instance_of::<PyInt>() => v,
            _ => return Err(type_err(arg, "an integer", obj)),
        }
    };
    match v.extract::<i128>() {
        Ok(i) => validate::check_count(arg, i, max).map_err(to_py),
        Err(_) => Err(to_py(Error::invalid(
            arg,
            format!("expected an integer >= 0 and <= {max}, got {}", v.str()?),
        ))),
    }
}

/// An optional count (`None` stays `None`), as [`uint_arg`] with `max = usize::MAX`.
pub fn count_opt(obj: Option<&Bound<'_, PyAny>>, arg: &str) -> PyResult<Option<usize>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(None),
        Some(o) => Ok(Some(uint_arg(o, arg, usize::MAX as u64)? as usize)),
    }
}

/// A seed: an integer in `[0, 2**64 - 1]`.
pub fn seed_arg(obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    uint_arg(obj, "seed", u64::MAX)
}

/// `obj` when it is a float64 array that can be read in place (C-contiguous, aligned).
fn direct<'a, 'py>(obj: &'a Bound<'py, PyAny>) -> Option<&'a Bound<'py, PyArrayDyn<f64>>> {
    let a = obj.cast::<PyArrayDyn<f64>>().ok()?;
    let aligned = (a.data() as usize).is_multiple_of(std::mem::align_of::<f64>());
    (a.is_c_contiguous() && aligned).then_some(a)
}

/// The longest one-dimensional argument [`BatchArgs`] copies instead of borrowing.
const COPY_MAX: usize = 32;

/// Room for the copies of one call's short arguments ([`BatchArgs`]'s pool): a robot's
/// `q, v, a` up to `nv = 21`, or any model's `x, u, e`.
const POOL: usize = 64;

/// Where [`BatchArgs`] keeps the values of one argument: a short row (at most
/// [`COPY_MAX`] values: a state, an input, a robot's configuration) copied into the
/// call's pool while the GIL is held, as rust-numpy's own `to_vec` reads, which costs less
/// than the bookkeeping of a borrow; anything longer (or beyond the pool) read in place
/// under rust-numpy's shared borrow. The pool lives on the stack on purpose (boxing it
/// would be the allocation it saves), and the variants are small so that moving the
/// parsed arguments stays cheap.
enum ArgValues<'py> {
    Copied {
        shape: [usize; 1],
        /// The first value's index in the pool.
        at: usize,
        /// The addresses the values were read from (`[start, end)`), for [`write`]'s
        /// aliasing check (the borrow that would have caught it is not taken).
        source: (usize, usize),
    },
    Borrowed(PyReadonlyArrayDyn<'py, f64>),
}

impl ArgValues<'_> {
    fn shape(&self) -> &[usize] {
        match self {
            Self::Copied { shape, .. } => shape,
            Self::Borrowed(a) => a.shape(),
        }
    }
}

/// Any array-like as a C-contiguous float64 array (zero-copy when it already is one).
pub fn f64_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Some(a) = direct(obj) {
        return Ok(a.readonly());
    }
    // A copy that is C-contiguous and aligned (arrays rebuilt from byte buffers, e.g.
    // after pickling, can be misaligned). Complex values would lose their imaginary
    // part and strings would be parsed: both are refused, naming the argument.
    let np = py.import("numpy")?;
    let refuse = |e: String| {
        to_py(Error::Type {
            arg: name.to_string(),
            expected: "an array of float64 (or of real numbers convertible to it)".into(),
            got: e,
        })
    };
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| refuse(format!("{} ({e})", type_name(obj))))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u" | "b") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(refuse(format!("{} of dtype {dtype}", type_name(obj))));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let conv = np
        .call_method1("require", (arr, "float64", ("C", "A")))
        .map_err(|e| {
            // the contiguous copy of a huge (e.g. broadcast) array: a size, not a type
            if e.is_instance_of::<PyMemoryError>(py) {
                to_py(validate::alloc_failed(name, &shape, 8))
            } else {
                refuse(format!("{} ({e})", type_name(obj)))
            }
        })?;
    let a = conv
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| refuse(type_name(obj)))?;
    Ok(a.readonly())
}

/// The one parser of the array arguments of a "one row or a batch" call: each argument
/// converted once ([`f64_array`]), its shape checked against its row length, its values
/// checked finite; every error names the argument, the expected and the received shape.
/// Two ways to set the batch:
///
/// - [`BatchArgs::parse`]: the first argument leads, `(len,)` (one row) or `(N, len)` (a
///   batch of `N`); every other is `(len,)` (shared) or, in a batch, `(N, len)`;
/// - [`BatchArgs::parse_any`]: any argument may be `(N, len)` (all with the same `N`),
///   the others shared; an optional `n` sets the batch of shared rows.
///
/// The rows go to the core as [`Rows`] ([`BatchArgs::rows`]), where the batch layer
/// ([`crate::batch`]) runs them.
pub struct BatchArgs<'py> {
    arrays: [Option<ArgValues<'py>>; MAX_ARGS],
    /// The copied arguments' values ([`ArgValues::Copied`]), `used` of them.
    pool: [f64; POOL],
    used: usize,
    len: usize,
    /// `Some(N)` for a batch of `N` rows.
    pub rows: Option<usize>,
}

/// The most array arguments of one call.
const MAX_ARGS: usize = 6;

/// The name multibody bindings use for [`BatchArgs`].
pub type RowArgs<'py> = BatchArgs<'py>;

impl<'py> BatchArgs<'py> {
    #[inline(always)]
    fn empty(len: usize) -> Self {
        assert!(len <= MAX_ARGS, "BatchArgs: at most {MAX_ARGS} arguments");
        Self {
            arrays: Default::default(),
            pool: [0.0; POOL],
            used: 0,
            len,
            rows: None,
        }
    }

    /// Argument `k` read from `obj` ([`ArgValues`]: copied into the pool when short, else
    /// converted by [`f64_array`] and borrowed).
    #[inline(always)]
    fn read(
        &mut self,
        py: Python<'py>,
        k: usize,
        obj: &Bound<'py, PyAny>,
        name: &str,
    ) -> PyResult<()> {
        if let Some(a) = direct(obj) {
            let n = a.len();
            let at = self.used;
            if a.ndim() == 1 && n <= COPY_MAX && at + n <= POOL {
                // SAFETY: a C-contiguous aligned float64 array of `n` values, read while the
                // GIL is held, into a copy (what `PyArrayMethods::to_vec` does); the copy
                // is all the call reads afterwards.
                self.pool[at..at + n].copy_from_slice(unsafe { a.as_slice() }?);
                self.used += n;
                let start = a.data() as usize;
                let source = (start, start + n * std::mem::size_of::<f64>());
                self.arrays[k] = Some(ArgValues::Copied {
                    shape: [n],
                    at,
                    source,
                });
                return Ok(());
            }
        }
        self.arrays[k] = Some(ArgValues::Borrowed(f64_array(py, obj, name)?));
        Ok(())
    }

    /// The shape of present argument `k`.
    fn shape_of(&self, k: usize) -> &[usize] {
        self.arrays[k].as_ref().map_or(&[], |a| a.shape())
    }

    /// The first argument leads (see the type's docs); `args` are `(name, object, row
    /// length)`.
    #[inline(always)]
    pub fn parse(py: Python<'py>, args: &[(&str, &Bound<'py, PyAny>, usize)]) -> PyResult<Self> {
        let mut this = Self::empty(args.len());
        for (k, &(name, obj, len)) in args.iter().enumerate() {
            this.read(py, k, obj, name)?;
            let first = args[0].0;
            let rows = this.rows;
            let r = match (this.shape_of(k), k, rows) {
                ([l], _, _) if *l == len => None,
                ([m, l], 0, _) if *l == len => Some(*m),
                ([m, l], _, Some(r)) if *l == len && *m == r => Some(r),
                (got, _, _) => {
                    let exp = match rows {
                        _ if k == 0 => format!("({len},) or (N, {len})"),
                        Some(r) => format!("({len},) or ({r}, {len}) like {first}"),
                        None => format!("({len},) like {first}"),
                    };
                    return Err(shape_err(name, &exp, got));
                }
            };
            if k == 0 {
                this.rows = r;
            }
            crate::error::check_finite(name, this.slice(k)?).map_err(to_py)?;
        }
        Ok(this)
    }

    /// Any argument may be batched (see the type's docs); `None` objects are absent
    /// arguments; `n` is the batch of shared rows (an error when it disagrees with a
    /// batched argument).
    pub fn parse_any(
        py: Python<'py>,
        args: &[(&str, Option<&Bound<'py, PyAny>>, usize)],
        n: Option<usize>,
    ) -> PyResult<Self> {
        let mut this = Self::empty(args.len());
        let mut rows: Option<(usize, &str)> = None;
        for (k, &(name, obj, len)) in args.iter().enumerate() {
            let Some(obj) = obj.filter(|o| !o.is_none()) else {
                continue;
            };
            this.read(py, k, obj, name)?;
            match this.shape_of(k) {
                [l] if *l == len => {}
                [m, l] if *l == len => match rows {
                    None => rows = Some((*m, name)),
                    Some((r, other)) if r != *m => {
                        return Err(value_err(format!(
                            "{name}: has {m} rows but {other} has {r}; batched arguments need the same number of rows"
                        )))
                    }
                    _ => {}
                },
                s => return Err(shape_err(name, &format!("({len},) or (N, {len})"), s)),
            }
            crate::error::check_finite(name, this.slice(k)?).map_err(to_py)?;
        }
        this.rows = match (rows, n) {
            (Some((r, name)), Some(nn)) if nn != r => {
                return Err(value_err(format!(
                    "n: {name} has {r} rows but n = {nn}; give n only with unbatched arguments"
                )))
            }
            (Some((r, _)), _) | (None, Some(r)) => Some(r),
            (None, None) => None,
        };
        Ok(this)
    }

    /// Whether `out` shares memory with an argument that was copied (a borrowed one is
    /// caught by rust-numpy's borrow of `out`).
    fn aliased_by(&self, out: &Bound<'_, PyArrayDyn<f64>>) -> bool {
        let start = out.data() as usize;
        let end = start + out.len() * std::mem::size_of::<f64>();
        self.arrays.iter().flatten().any(|a| match a {
            ArgValues::Copied { source, .. } => source.0 < end && start < source.1,
            ArgValues::Borrowed(_) => false,
        })
    }

    /// The number of rows (1 for one row).
    pub fn n(&self) -> usize {
        self.rows.unwrap_or(1)
    }

    /// Argument `k` as [`Rows`]: shared when it is one row, else per row; `None` when
    /// the (optional) argument is absent.
    #[inline(always)]
    pub fn rows(&self, k: usize) -> PyResult<Option<Rows<'_>>> {
        match &self.arrays[k] {
            None => Ok(None),
            Some(a) if a.shape().len() == 1 => Ok(Some(Rows::Shared(self.slice(k)?))),
            Some(_) => Ok(Some(Rows::PerRow(self.slice(k)?))),
        }
    }

    /// The values of argument `k` (empty when absent).
    #[inline(always)]
    pub fn slice(&self, k: usize) -> PyResult<&[f64]> {
        match &self.arrays[k] {
            None => Ok(&[]),
            Some(ArgValues::Copied { shape, at, .. }) => Ok(&self.pool[*at..*at + shape[0]]),
            Some(ArgValues::Borrowed(a)) => Ok(a.as_slice()?),
        }
    }

    /// The arguments' values, in order (`len()` of them; at most 4 here).
    pub fn slices(&self) -> PyResult<([&[f64]; 4], usize)> {
        let mut s: [&[f64]; 4] = [&[]; 4];
        let k = self.len.min(4);
        for (j, v) in s.iter_mut().enumerate().take(k) {
            *v = self.slice(j)?;
        }
        Ok((s, k))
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

/// A block argument of a rollout-like call (e.g. an input sequence `(T, nu)`): `tail`
/// (one block shared by every row of the batch) or, when `batched`, `(n, *tail)` (one
/// block per row); else a shape error naming `name` with `expected()` as the accepted
/// shapes. The values are checked finite by the core.
pub fn block_rows<'a>(
    a: &'a PyReadonlyArrayDyn<'_, f64>,
    name: &str,
    tail: &[usize],
    n: usize,
    batched: bool,
    expected: impl FnOnce() -> String,
) -> PyResult<Rows<'a>> {
    let shape = a.shape();
    if shape == tail {
        Ok(Rows::Shared(a.as_slice()?))
    } else if batched && shape.len() == tail.len() + 1 && shape[0] == n && &shape[1..] == tail {
        Ok(Rows::PerRow(a.as_slice()?))
    } else {
        Err(shape_err(name, &expected(), shape))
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
    // The rows of `q` from its shape: an array's is read as it is (no conversion: the call
    // converts `q` once, after this), anything else is converted to learn it.
    let q_rows = |shape: &[usize]| match shape {
        [r, l] if *l == nq => Some(*r),
        _ => None,
    };
    let rows = match q.cast::<numpy::PyUntypedArray>() {
        Ok(arr) => q_rows(arr.shape()),
        Err(_) => q_rows(f64_array(py, q, "q")?.shape()),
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
    to_py(Error::shape(
        name,
        format!("shape {expected}"),
        shape_str(got),
    ))
}

/// Arrays of at least this many elements are allocated through `numpy.empty`, whose
/// failure is a `MemoryError` (the direct constructor would abort on it).
const FALLIBLE_MIN: usize = 1 << 20;

/// A new, uninitialized float64 array of `shape` for a result whose size is set by
/// `arg`: the size is checked against the address space and large arrays are
/// allocated fallibly, so a huge request is a `TooLargeError` naming `arg`; one of at
/// least 32 MiB reuses the memory of an earlier one ([`super::buffers`]). The caller
/// writes every element.
pub fn out_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    arg: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let len = validate::alloc_len(arg, shape, 8).map_err(to_py)?;
    if len < FALLIBLE_MIN {
        return Ok(new_array(py, shape));
    }
    if len * 8 >= super::buffers::POOL_MIN_BYTES {
        return super::buffers::pooled_array(py, shape, len)?
            .ok_or_else(|| to_py(validate::alloc_failed(arg, shape, 8)));
    }
    let np = py.import("numpy")?;
    match np.call_method1("empty", (shape.to_vec(), "float64")) {
        Ok(a) => Ok(a.cast_into::<PyArrayDyn<f64>>()?),
        Err(e) if e.is_instance_of::<PyMemoryError>(py) || e.is_instance_of::<PyValueError>(py) => {
            Err(to_py(validate::alloc_failed(arg, shape, 8)))
        }
        Err(e) => Err(e),
    }
}

/// A new, uninitialized float64 array of `shape`, unchecked: only for [`out_array`]'s
/// small sizes. The caller writes every element.
fn new_array<'py>(py: Python<'py>, shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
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
/// [`crate::threads::set_num_threads`]; a panic becomes `motioncore.errors.InternalError`
/// (a `RuntimeError`) instead of crossing into Python.
pub fn detached<T: Send, F: FnOnce() -> crate::error::Result<T> + Send>(
    py: Python<'_>,
    f: F,
) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(|| crate::threads::install(f))))
        .map_err(|p| to_py(internal(p)))?
        .map_err(to_py)
}

/// Run the core work `f` on `rows` rows of the kind `w`: with the GIL released
/// ([`detached`]) from [`Work::detach_from`] rows, else on the calling thread with the GIL
/// held (a short call, where the release would cost more than it frees).
pub fn run_rows<T: Send, F: FnOnce() -> crate::error::Result<T> + Send>(
    py: Python<'_>,
    w: &Work,
    rows: usize,
    f: F,
) -> PyResult<T> {
    if w.detach(rows) {
        detached(py, f)
    } else {
        f().map_err(to_py)
    }
}

/// The output array: a new one of `shape`, or the caller's `out` (checked).
pub fn output<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, bool)> {
    match out {
        None => Ok((out_array(py, shape, "out")?, false)),
        Some(o) => {
            let a = o.cast::<PyArrayDyn<f64>>().map_err(|_| {
                type_err(
                    "out",
                    &format!("a float64 numpy array of shape {}", shape_str(shape)),
                    o,
                )
            })?;
            if a.shape() != shape {
                return Err(shape_err("out", &shape_str(shape), a.shape()));
            }
            if !a.is_c_contiguous() {
                return Err(to_py(Error::invalid(
                    "out",
                    "expected a C-contiguous array, got a non-contiguous one",
                )));
            }
            Ok((a.clone(), true))
        }
    }
}

/// Run `f` on the output slice of `arr` (borrow-checked when it is the caller's `out`,
/// which may not overlap the call's `inputs`).
pub fn write<F: FnOnce(&mut [f64]) -> PyResult<()>>(
    arr: &Bound<'_, PyArrayDyn<f64>>,
    given: bool,
    inputs: &BatchArgs<'_>,
    f: F,
) -> PyResult<()> {
    if given {
        let refuse = || value_err("out: the array is not writeable or aliases an input argument");
        if inputs.aliased_by(arr) {
            return Err(refuse());
        }
        let mut rw = arr.try_readwrite().map_err(|_| refuse())?;
        f(rw.as_slice_mut()?)
    } else {
        f(slice_mut(arr))
    }
}

/// The URDF options of a loader call: `None` keeps the default of [`urdf::UrdfOptions`].
pub(crate) fn urdf_options(allow_indefinite_inertia: Option<bool>) -> urdf::UrdfOptions {
    let mut opts = urdf::UrdfOptions::DEFAULT;
    if let Some(a) = allow_indefinite_inertia {
        opts.allow_indefinite_inertia = a;
    }
    opts
}

/// The URDF text of `source`: the file it names when `kind == "urdf"` (read only if it is
/// a regular file within the limits, see [`urdf::read_urdf_file`]), else the text itself.
pub(crate) fn urdf_text(
    source: &Bound<'_, PyAny>,
    kind: &str,
    opts: &urdf::UrdfOptions,
) -> PyResult<String> {
    if kind == "urdf" {
        let path: std::path::PathBuf = source.extract().map_err(|_| {
            PyTypeError::new_err("source: expected a path (str or os.PathLike) to a URDF file")
        })?;
        source
            .py()
            .detach(|| urdf::read_urdf_file(&path, &opts.limits))
            .map_err(to_py)
    } else {
        source
            .extract()
            .map_err(|_| PyTypeError::new_err("source: expected the URDF text as a str"))
    }
}
