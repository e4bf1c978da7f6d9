//! Bindings of [`crate::nonholonomic`]: constraint matrices and input fields, null spaces,
//! the holonomy test, chained-form maps, and the reduced dynamics helpers. Arrays in,
//! arrays out (`(len,)` or `(N, len)`), errors as `ValueError`.

use super::convert::{
    self, detached, f64_array, guard, shape_err, slice_mut, to_py, value_err, BatchArgs,
};
use crate::error::{check_finite, Error, Result};
use crate::nonholonomic::batch::{
    bicycle_chained_rows, bicycle_g_rows, unicycle_chained_rows, unicycle_g_rows, ChainedOp,
    RowInputs,
};
use crate::nonholonomic::chained::map_rows;
use crate::nonholonomic::constraints::apply_g;
use crate::nonholonomic::reduced::{
    lagrange_accel, pfl_torque, pseudo_velocities, reduced_rows, reduced_terms, ReducedOp,
};
use crate::nonholonomic::{
    is_holonomic, null_space, Bicycle, BicycleChained, BicycleDyn, Constrained, Drive, Unicycle,
    UnicycleChained, UnicycleDyn,
};
use crate::validate::check_result;
use numpy::{PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// A built-in kinematic system.
#[derive(Clone, Copy)]
enum Kin {
    Uni(Unicycle),
    Bike(Bicycle),
}

impl Kin {
    fn new(kind: &str, wheelbase: f64, drive: &str) -> Result<Self> {
        match kind {
            "unicycle" => Ok(Kin::Uni(Unicycle)),
            "bicycle" => Ok(Kin::Bike(Bicycle::new(
                wheelbase,
                Drive::from_name(drive)?,
            )?)),
            _ => Err(Error::invalid(
                "kind",
                format!("expected \"unicycle\" or \"bicycle\", got {kind:?}"),
            )),
        }
    }
    fn nk(&self) -> (usize, usize) {
        match self {
            Kin::Uni(_) => (3, 1),
            Kin::Bike(_) => (4, 2),
        }
    }
    fn a(&self, q: &[f64], out: &mut [f64]) {
        match self {
            Kin::Uni(u) => u.a(q, out),
            Kin::Bike(b) => b.a(q, out),
        }
    }
    fn g(&self, q: &[f64], out: &mut [f64]) -> Result<()> {
        match self {
            Kin::Uni(u) => u.g(q, out),
            Kin::Bike(b) => b.g(q, out),
        }
    }
}

/// `(array, n_rows, batched)` of an argument that is `(len,)` or `(N, len)` (the one
/// parser of the bindings, [`BatchArgs`]).
fn lead<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
    len: usize,
) -> PyResult<(PyReadonlyArrayDyn<'py, f64>, usize, bool)> {
    let args = BatchArgs::parse(py, &[(name, obj, len)])?;
    let a = f64_array(py, obj, name)?;
    Ok((a, args.n(), args.rows.is_some()))
}

/// The result of a row map: `tail` per row, `(n, *tail)` for a batch.
fn rows_out<'py>(
    py: Python<'py>,
    n: usize,
    batched: bool,
    tail: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut shape = if batched { vec![n] } else { vec![] };
    shape.extend_from_slice(tail);
    convert::out_array(py, &shape, "q")
}

/// Run a row map, releasing the GIL; `inp` has `ni` per row, `out` `no` per row.
fn run_rows<'py, F>(
    py: Python<'py>,
    inp: &[f64],
    ni: usize,
    n: usize,
    batched: bool,
    tail: &[usize],
    f: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: Fn(usize, &[f64], &mut [f64]) -> Result<()> + Sync + Send,
{
    let out = rows_out(py, n, batched, tail)?;
    let no: usize = tail.iter().product();
    {
        let o = slice_mut(&out);
        detached(py, || {
            check_finite("input", inp)?;
            map_rows(inp, ni, o, no, f)
        })?;
    }
    Ok(out)
}

/// `_nh_matrix(kind, wheelbase, drive, which, q)`: `A(q)` (`which = "A"`) or `G(q)`.
#[pyfunction]
fn _nh_matrix<'py>(
    py: Python<'py>,
    kind: &str,
    #[pyo3(from_py_with = super::convert::real::wheelbase)] wheelbase: f64,
    drive: &str,
    which: &str,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let sys = Kin::new(kind, wheelbase, drive).map_err(to_py)?;
        let (n, k) = sys.nk();
        let (q, rows, batched) = lead(py, "q", q, n)?;
        let qs = q.as_slice()?;
        match which {
            "A" => run_rows(py, qs, n, rows, batched, &[n, k], |_, q, o| {
                sys.a(q, o);
                check_result("A(q)", o)
            }),
            "G" => {
                let out = rows_out(py, rows, batched, &[n, n - k])?;
                {
                    let o = slice_mut(&out);
                    detached(py, || match sys {
                        Kin::Uni(_) => unicycle_g_rows(qs, o),
                        Kin::Bike(b) => bicycle_g_rows(&b, qs, o),
                    })?;
                }
                Ok(out)
            }
            _ => Err(value_err(format!(
                "which: expected \"A\" or \"G\", got {which:?}"
            ))),
        }
    })
}

/// `_nh_qdot(kind, wheelbase, drive, q, u)`: `G(q) u`; `q` and `u` have the same rows.
#[pyfunction]
fn _nh_qdot<'py>(
    py: Python<'py>,
    kind: &str,
    #[pyo3(from_py_with = super::convert::real::wheelbase)] wheelbase: f64,
    drive: &str,
    q: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let sys = Kin::new(kind, wheelbase, drive).map_err(to_py)?;
        let (n, k) = sys.nk();
        let m = n - k;
        let (q, rows, batched) = lead(py, "q", q, n)?;
        let (u, ru, bu) = lead(py, "u", u, m)?;
        if (ru, bu) != (rows, batched) {
            return Err(value_err(format!(
                "u: expected shape {} to match q, got {}",
                if batched {
                    format!("({rows}, {m})")
                } else {
                    format!("({m},)")
                },
                super::convert::shape_str(u.shape())
            )));
        }
        let (qs, us) = (q.as_slice()?, u.as_slice()?);
        check_finite("u", us).map_err(to_py)?;
        run_rows(py, qs, n, rows, batched, &[n], |r, q, o| {
            let mut g = [0.0; 8];
            sys.g(q, &mut g[..n * m])?;
            apply_g(&g[..n * m], &us[r * m..(r + 1) * m], o);
            if !crate::error::all_finite(o) {
                return Err(
                    Error::invalid("u", "G(q) u overflows float64 (u is too large)").at_row(r),
                );
            }
            Ok(())
        })
    })
}

/// `_nh_null_space(A, tol)`: `(basis, rank, tol, singular_values)` for an `(n, k)` `A`.
#[pyfunction]
#[pyo3(signature = (a, tol=None))]
fn _nh_null_space<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    tol: Option<f64>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        let a = f64_array(py, a, "A")?;
        let (n, k) = match a.shape() {
            [n, k] => (*n, *k),
            [n] => (*n, 1),
            s => return Err(shape_err("A", "(n, k)", s)),
        };
        let ns = null_space(a.as_slice()?, n, k, tol).map_err(to_py)?;
        let basis = convert::out_array(py, &[n, ns.dim], "A")?;
        slice_mut(&basis).copy_from_slice(&ns.basis);
        (basis, ns.rank, ns.tol, ns.singular_values).into_pyobject(py)
    })
}

/// `_nh_null_space_batch(A, tol)`: `(bases, rank, tols, singular_values)` for an
/// `(N, n, k)` batch of matrices of one numerical rank: bases `(N, n, n - rank)`, `tols`
/// `(N,)`, `singular_values` `(N, min(n, k))`.
#[pyfunction]
#[pyo3(signature = (a, tol=None))]
fn _nh_null_space_batch<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    tol: Option<f64>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        let a = f64_array(py, a, "A")?;
        let (count, n, k) = match a.shape() {
            [c, n, k] => (*c, *n, *k),
            s => return Err(shape_err("A", "(N, n, k)", s)),
        };
        let s = a.as_slice()?;
        let all = detached(py, || {
            crate::nonholonomic::batch::null_space_batch(s, count, n, k, tol)
        })?;
        let (dim, rank, nsv) = all
            .first()
            .map(|x| (x.dim, x.rank, x.singular_values.len()))
            .unwrap_or((n, 0, k.min(n)));
        let bases = convert::out_array(py, &[count, n, dim], "A")?;
        let tols = convert::out_array(py, &[count], "A")?;
        let svs = convert::out_array(py, &[count, nsv], "A")?;
        {
            let (b, t, v) = (slice_mut(&bases), slice_mut(&tols), slice_mut(&svs));
            for (j, x) in all.iter().enumerate() {
                b[j * n * dim..(j + 1) * n * dim].copy_from_slice(&x.basis);
                t[j] = x.tol;
                v[j * nsv..(j + 1) * nsv].copy_from_slice(&x.singular_values);
            }
        }
        (bases, rank, tols, svs).into_pyobject(py)
    })
}

/// `_nh_is_holonomic(fields, q, m, rtol)`: `(holonomic, rank, m, n, singular_values)`;
/// `fields(q)` returns `G(q)` as an `(n, m)` array.
#[pyfunction]
#[pyo3(signature = (fields, q, m, rtol=None))]
fn _nh_is_holonomic<'py>(
    py: Python<'py>,
    fields: &Bound<'py, PyAny>,
    q: Vec<f64>,
    m: usize,
    rtol: Option<f64>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        let cell: std::cell::RefCell<Option<PyErr>> = std::cell::RefCell::new(None);
        let f = |x: &[f64]| -> Result<Vec<f64>> {
            let call = || -> PyResult<Vec<f64>> {
                let arr = numpy::PyArray1::from_slice(py, x);
                let r = fields.call1((arr,))?;
                let g = f64_array(py, &r, "G(q)")?;
                Ok(g.as_slice()?.to_vec())
            };
            call().map_err(|e| {
                let msg = e.to_string();
                *cell.borrow_mut() = Some(e);
                Error::invalid("fields", msg)
            })
        };
        match is_holonomic(&f, &q, m, rtol) {
            Ok(h) => (h.holonomic, h.rank, h.m, h.n, h.singular_values).into_pyobject(py),
            Err(e) => Err(cell.borrow_mut().take().unwrap_or_else(|| to_py(e))),
        }
    })
}

#[derive(Clone, Copy)]
enum Chain {
    Uni(UnicycleChained),
    Bike(BicycleChained),
}

/// `_nh_chained(kind, wheelbase, op, a, b)`: `op` one of `to`, `from` (`a` only),
/// `inputs_to` (`a = q`, `b = u`), `inputs_from` (`a = z`, `b = v`).
#[pyfunction]
#[pyo3(signature = (kind, wheelbase, op, a, b=None))]
fn _nh_chained<'py>(
    py: Python<'py>,
    kind: &str,
    #[pyo3(from_py_with = super::convert::real::wheelbase)] wheelbase: f64,
    op: &str,
    a: &Bound<'py, PyAny>,
    b: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let ch = match kind {
            "unicycle" => Chain::Uni(UnicycleChained),
            "bicycle" => Chain::Bike(BicycleChained::new(wheelbase).map_err(to_py)?),
            _ => {
                return Err(value_err(format!(
                    "kind: expected \"unicycle\" or \"bicycle\", got {kind:?}"
                )))
            }
        };
        let n = match ch {
            Chain::Uni(_) => 3,
            Chain::Bike(_) => 4,
        };
        let (an, bn) = match op {
            "to" => ("q", None),
            "from" => ("z", None),
            "inputs_to" => ("q", Some("u")),
            "inputs_from" => ("z", Some("v")),
            _ => {
                return Err(value_err(format!(
                    "op: unknown chained-form operation {op:?}"
                )))
            }
        };
        let cop = match op {
            "to" => ChainedOp::To,
            "from" => ChainedOp::From,
            "inputs_to" => ChainedOp::InputsTo,
            _ => ChainedOp::InputsFrom,
        };
        let (a, rows, batched) = lead(py, an, a, n)?;
        let s = a.as_slice()?;
        let barr = match (bn, b) {
            (None, _) => None,
            (Some(bn), Some(b)) => {
                let (b, rb, bb) = lead(py, bn, b, 2)?;
                if (rb, bb) != (rows, batched) {
                    return Err(value_err(format!(
                        "{bn}: expected shape {} to match {an}, got {}",
                        if batched {
                            format!("({rows}, 2)")
                        } else {
                            "(2,)".to_string()
                        },
                        super::convert::shape_str(b.shape())
                    )));
                }
                Some(b)
            }
            (Some(bn), None) => return Err(value_err(format!("{bn}: required for {op:?}"))),
        };
        let bs: &[f64] = match &barr {
            Some(b) => b.as_slice()?,
            None => &[],
        };
        let inp = RowInputs {
            a: s,
            a_name: an,
            b: bs,
            b_name: bn.unwrap_or(""),
        };
        let no = if bn.is_some() { 2 } else { n };
        let out = rows_out(py, rows, batched, &[no])?;
        {
            let o = slice_mut(&out);
            detached(py, || match ch {
                Chain::Uni(_) => unicycle_chained_rows(cop, inp, o),
                Chain::Bike(c) => bicycle_chained_rows(&c, cop, inp, o),
            })?;
        }
        Ok(out)
    })
}

#[derive(Clone, Copy)]
enum Dyn {
    Uni(UnicycleDyn),
    Bike(BicycleDyn),
}

fn dyn_of(kind: &str, p: &[f64]) -> Result<Dyn> {
    match (kind, p) {
        ("unicycle", [m, i]) => Ok(Dyn::Uni(UnicycleDyn::new(*m, *i)?)),
        ("bicycle", [l, m, i, j]) => Ok(Dyn::Bike(BicycleDyn::new(*l, *m, *i, *j)?)),
        _ => Err(Error::invalid(
            "kind",
            format!("expected \"unicycle\" [mass, inertia] or \"bicycle\" [wheelbase, mass, inertia, steer_inertia], got {kind:?} with {} parameters", p.len()),
        )),
    }
}

fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = convert::out_array(py, &[v.len()], "the result")?;
    slice_mut(&a).copy_from_slice(v);
    Ok(a)
}

fn mat_out<'py>(
    py: Python<'py>,
    m: &nalgebra::DMatrix<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = convert::out_array(py, &[m.nrows(), m.ncols()], "the result")?;
    let s = slice_mut(&a);
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            s[i * m.ncols() + j] = m[(i, j)];
        }
    }
    Ok(a)
}

fn terms<'py, S: Constrained>(
    py: Python<'py>,
    s: &S,
    op: &str,
    x: &[f64],
    y: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    let (n, m) = (s.n(), s.m());
    let need = |name: &str, v: &[f64], l: usize| -> PyResult<()> {
        if v.len() != l {
            return Err(value_err(format!(
                "{name}: expected length {l}, got length {}",
                v.len()
            )));
        }
        check_finite(name, v).map_err(to_py)
    };
    match op {
        "terms" => {
            need("q", x, n)?;
            need("v", y, m)?;
            s.check_q(x).map_err(to_py)?;
            let (mm, mv, gts) = reduced_terms(s, x, y);
            for r in [mm.as_slice(), mv.as_slice(), gts.as_slice()] {
                check_result("terms", r).map_err(to_py)?;
            }
            let mats = (
                mat_out(py, &mm)?,
                vec_out(py, mv.as_slice())?,
                mat_out(py, &gts)?,
                mat_out(py, &s.b(x))?,
                mat_out(py, &s.s(x))?,
                mat_out(py, &s.g(x))?,
                mat_out(py, &s.a(x))?,
            );
            Ok(mats.into_pyobject(py)?.into_any())
        }
        "pseudo" => Ok(vec_out(py, &pseudo_velocities(s, x, y).map_err(to_py)?)?.into_any()),
        "lagrange" => {
            need("x", x, 2 * n)?;
            need("tau", y, m)?;
            let (qdd, lam) = lagrange_accel(s, &x[..n], &x[n..], y).ok_or_else(|| {
                value_err("singular: the constrained system's KKT matrix is singular")
            })?;
            check_result("lagrange_accel", qdd.as_slice()).map_err(to_py)?;
            check_result("lagrange_accel", lam.as_slice()).map_err(to_py)?;
            Ok((vec_out(py, qdd.as_slice())?, vec_out(py, lam.as_slice())?)
                .into_pyobject(py)?
                .into_any())
        }
        _ => Err(value_err(format!(
            "op: unknown reduced-dynamics operation {op:?}"
        ))),
    }
}

/// `_nh_reduced(kind, params, op, x, y, a=None)`: `op = "terms"` (`x = q`, `y = v`):
/// `(M, m, G^T S, B, S, G, A)`; `"pfl"` (`q, v, a`): `tau`; `"pseudo"` (`q, qdot`): `v`;
/// `"lagrange"` (`x = [q, qdot]`, `y = tau`): `(qddot, lambda)`.
#[pyfunction]
#[pyo3(signature = (kind, params, op, x, y, a=None))]
fn _nh_reduced<'py>(
    py: Python<'py>,
    kind: &str,
    params: Vec<f64>,
    op: &str,
    x: Vec<f64>,
    y: Vec<f64>,
    a: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let d = dyn_of(kind, &params).map_err(to_py)?;
        if op == "pfl" {
            let a = a.ok_or_else(|| value_err("a: required for \"pfl\""))?;
            let tau = match d {
                Dyn::Uni(s) => pfl_torque(&s, &x, &y, &a),
                Dyn::Bike(s) => pfl_torque(&s, &x, &y, &a),
            }
            .map_err(to_py)?;
            return Ok(vec_out(py, &tau)?.into_any());
        }
        match d {
            Dyn::Uni(s) => terms(py, &s, op, &x, &y),
            Dyn::Bike(s) => terms(py, &s, op, &x, &y),
        }
    })
}

/// `_nh_reduced_batch(kind, params, op, q, y, a=None)`: [`_nh_reduced`]'s `"pfl"`
/// (`y = v`, `a`: torques) or `"pseudo"` (`y = qdot`: pseudo-velocities) for `(N, n)` rows
/// of `q`, in parallel; `y` and `a` are `(N, len)` or one shared row. Returns `(N, m)`.
#[pyfunction]
#[pyo3(signature = (kind, params, op, q, y, a=None))]
#[allow(clippy::too_many_arguments)]
fn _nh_reduced_batch<'py>(
    py: Python<'py>,
    kind: &str,
    params: Vec<f64>,
    op: &str,
    q: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    a: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let d = dyn_of(kind, &params).map_err(to_py)?;
        let (n, m) = match &d {
            Dyn::Uni(s) => (s.n(), s.m()),
            Dyn::Bike(s) => (s.n(), s.m()),
        };
        let (yname, ylen) = match op {
            "pfl" => ("v", m),
            "pseudo" => ("qdot", n),
            other => {
                return Err(value_err(format!(
                    "op: expected \"pfl\" or \"pseudo\" for a batch, got {other:?}"
                )))
            }
        };
        let mut spec = vec![("q", q, n), (yname, y, ylen)];
        if op == "pfl" {
            let a = a.ok_or_else(|| value_err("a: required for \"pfl\""))?;
            spec.push(("a", a, m));
        }
        let args = BatchArgs::parse(py, &spec)?;
        let rows = args
            .rows
            .ok_or_else(|| value_err(format!("q: expected a batch (N, {n}) here, got one row")))?;
        let (qs, yr) = (args.slice(0)?, args.rows(1)?.expect("y"));
        let rop = match op {
            "pfl" => ReducedOp::Pfl {
                v: yr,
                a: args.rows(2)?.expect("a"),
            },
            _ => ReducedOp::Pseudo { qdot: yr },
        };
        let out = convert::out_array(py, &[rows, m], "q")?;
        {
            let o = slice_mut(&out);
            detached(py, || match &d {
                Dyn::Uni(s) => reduced_rows(s, qs, rop, o),
                Dyn::Bike(s) => reduced_rows(s, qs, rop, o),
            })?;
        }
        Ok(out)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_nh_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_qdot, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_null_space, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_null_space_batch, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_is_holonomic, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_chained, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_reduced, m)?)?;
    m.add_function(wrap_pyfunction!(_nh_reduced_batch, m)?)?;
    Ok(())
}
