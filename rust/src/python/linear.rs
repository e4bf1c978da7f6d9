//! Bindings of [`crate::linear`] and of the adaptive integrator: matrices in, matrices
//! out, errors as `ValueError`s naming the argument.

use super::convert::{
    detached, f64_array, guard, out_array, shape_err, slice_mut, to_py, type_msg_err, value_err,
};
use crate::integrate::dopri5::{self, Options};
use crate::linear::{self, discretize::Method};
use crate::model::Model;
use nalgebra::DMatrix;
use numpy::{PyArrayDyn, PyUntypedArrayMethods};

use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// A 2-D array-like as a matrix (the error names `name`).
pub fn matrix(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DMatrix<f64>> {
    let a = f64_array(py, obj, name)?;
    match a.shape() {
        [r, c] => Ok(DMatrix::from_row_slice(*r, *c, a.as_slice()?)),
        s => Err(shape_err(name, "(rows, columns) (a 2-D array)", s)),
    }
}

/// A matrix as a new `(rows, columns)` float64 array.
pub fn to_array<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (r, c) = m.shape();
    let out = out_array(py, &[r, c], "the result")?;
    let o = slice_mut(&out);
    for i in 0..r {
        for j in 0..c {
            o[i * c + j] = m[(i, j)];
        }
    }
    Ok(out)
}

fn method_of(method: &str) -> PyResult<Method> {
    Method::from_name(method).map_err(to_py)
}

/// `expm(A)`: the matrix exponential `e^A` (Padé with scaling and squaring).
#[pyfunction]
#[pyo3(name = "expm", signature = (A))]
#[allow(non_snake_case)]
fn expm_py<'py>(py: Python<'py>, A: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let a = matrix(py, A, "A")?;
        let e = if a.nrows() > 32 {
            detached(py, || linear::expm(&a))?
        } else {
            linear::expm(&a).map_err(to_py)?
        };
        to_array(py, &e)
    })
}

/// `discretize(A, B, dt, method="zoh", C=None, D=None, prewarp=None)` -> `(Ad, Bd)`, or
/// `(Ad, Bd, Cd, Dd)` when `C` is given.
#[pyfunction]
#[pyo3(name = "discretize", signature = (A, B, dt, method="zoh", C=None, D=None, prewarp=None))]
#[allow(non_snake_case, clippy::too_many_arguments)]
fn discretize_py<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    B: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
    method: &str,
    C: Option<&Bound<'py, PyAny>>,
    D: Option<&Bound<'py, PyAny>>,
    prewarp: Option<f64>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        let m = method_of(method)?;
        let a = matrix(py, A, "A")?;
        let b = matrix(py, B, "B")?;
        let c = C.map(|c| matrix(py, c, "C")).transpose()?;
        let d = D.map(|d| matrix(py, d, "D")).transpose()?;
        let r = linear::discretize_full(&a, &b, c.as_ref(), d.as_ref(), dt, m, prewarp)
            .map_err(to_py)?;
        match (r.cd, r.dd) {
            (Some(cd), Some(dd)) => PyTuple::new(
                py,
                [
                    to_array(py, &r.ad)?,
                    to_array(py, &r.bd)?,
                    to_array(py, &cd)?,
                    to_array(py, &dd)?,
                ],
            ),
            _ => PyTuple::new(py, [to_array(py, &r.ad)?, to_array(py, &r.bd)?]),
        }
    })
}

/// `van_loan(A, Q, dt, G=None)` -> `(Ad, Qd)`: the discrete process noise of
/// `xdot = A x + G w`, `w` white with intensity `Q`.
#[pyfunction]
#[pyo3(name = "van_loan", signature = (A, Q, dt, G=None))]
#[allow(non_snake_case)]
fn van_loan_py<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    Q: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
    G: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        let a = matrix(py, A, "A")?;
        let q = matrix(py, Q, "Q")?;
        let g = G.map(|g| matrix(py, g, "G")).transpose()?;
        let (ad, qd) = linear::van_loan(&a, g.as_ref(), &q, dt).map_err(to_py)?;
        PyTuple::new(py, [to_array(py, &ad)?, to_array(py, &qd)?])
    })
}

fn vector(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let a = f64_array(py, obj, name)?;
    match a.shape() {
        [l] if *l == n => Ok(a.as_slice()?.to_vec()),
        s => Err(shape_err(name, &format!("({n},)"), s)),
    }
}

/// `model._linearize`: `(A, B, G, f0, Ad, Bd, fd, Qd or None)`.
#[allow(clippy::too_many_arguments)]
pub fn linearize_py<'py, M: Model>(
    py: Python<'py>,
    model: &M,
    x: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    dt: f64,
    method: &str,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let m = method_of(method)?;
    let x = vector(py, x, "x", model.nx())?;
    let u = vector(py, u, "u", model.nu())?;
    let q = q.map(|q| matrix(py, q, "Q")).transpose()?;
    let lin = linear::linearize(model, &x, &u, dt, m, q.as_ref()).map_err(to_py)?;
    let qd = match &lin.qd {
        Some(q) => to_array(py, q)?.into_any(),
        None => py.None().into_bound(py),
    };
    let items: Vec<Bound<'py, PyAny>> = vec![
        to_array(py, &lin.a)?.into_any(),
        to_array(py, &lin.b)?.into_any(),
        to_array(py, &lin.g)?.into_any(),
        to_array(py, &lin.f0)?.into_any(),
        to_array(py, &lin.ad)?.into_any(),
        to_array(py, &lin.bd)?.into_any(),
        to_array(py, &lin.fd)?.into_any(),
        qd,
    ];
    PyTuple::new(py, items)
}

/// `model._solve_adaptive`: `(t, x, n_steps, n_rejected, n_rhs)`; for a batch of
/// initial states `x` is `(N, len(t_eval), nx)` and the counts are lists of `N`.
#[allow(clippy::too_many_arguments)]
pub fn solve_adaptive_py<'py, M: Model>(
    py: Python<'py>,
    model: &M,
    x0: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    t_span: (f64, f64),
    t_eval: Option<&Bound<'py, PyAny>>,
    opts: Options,
) -> PyResult<Bound<'py, PyTuple>> {
    let (nx, nu) = (model.nx(), model.nu());
    let xa = f64_array(py, x0, "x0")?;
    let ua = f64_array(py, u, "u")?;
    let te = t_eval.map(|t| f64_array(py, t, "t_eval")).transpose()?;
    let te_s: Option<&[f64]> = match &te {
        Some(a) => match a.shape() {
            [_] => Some(a.as_slice()?),
            s => return Err(shape_err("t_eval", "(T,)", s)),
        },
        None => None,
    };
    match xa.shape() {
        [l] if *l == nx => {
            match ua.shape() {
                [k] if *k == nu => {}
                s => return Err(shape_err("u", &format!("({nu},)"), s)),
            }
            let (xs, us) = (xa.as_slice()?, ua.as_slice()?);
            let sol = detached(py, || dopri5::solve(model, xs, us, t_span, te_s, &opts))?;
            let nt = sol.t.len();
            let t = out_array(py, &[nt], "t_eval")?;
            slice_mut(&t).copy_from_slice(&sol.t);
            let x = out_array(py, &[nt, nx], "t_eval")?;
            slice_mut(&x).copy_from_slice(&sol.x);
            let s = sol.stats;
            (t, x, s.n_steps, s.n_rejected, s.n_rhs).into_pyobject(py)
        }
        [n, l] if *l == nx => {
            let n = *n;
            let te_s = te_s.ok_or_else(|| {
                type_msg_err("t_eval: required for a batch of initial states (x0 of shape (N, nx))")
            })?;
            match ua.shape() {
                [k] if *k == nu => {}
                [m, k] if *k == nu && *m == n => {}
                s => return Err(shape_err("u", &format!("({nu},) or ({n}, {nu})"), s)),
            }
            let (xs, us) = (xa.as_slice()?, ua.as_slice()?);
            let nt = te_s.len();
            let x = out_array(py, &[n, nt, nx], "t_eval")?;
            let o = slice_mut(&x);
            let stats = detached(py, || {
                dopri5::solve_batch(model, xs, us, t_span, te_s, &opts, o)
            })?;
            let t = out_array(py, &[nt], "t_eval")?;
            slice_mut(&t).copy_from_slice(te_s);
            let ns: Vec<usize> = stats.iter().map(|s| s.n_steps).collect();
            let nr: Vec<usize> = stats.iter().map(|s| s.n_rejected).collect();
            let nf: Vec<usize> = stats.iter().map(|s| s.n_rhs).collect();
            (t, x, ns, nr, nf).into_pyobject(py)
        }
        s => Err(value_err(format!(
            "x0: expected shape ({nx},) or (N, {nx}), got {}",
            super::convert::shape_str(s)
        ))),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(expm_py, m)?)?;
    m.add_function(wrap_pyfunction!(discretize_py, m)?)?;
    m.add_function(wrap_pyfunction!(van_loan_py, m)?)?;
    Ok(())
}
