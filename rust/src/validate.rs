//! The one validation layer: every check of an argument that more than one entry point
//! takes is written here once, and every entry (the batched drivers, the filters, the
//! samplers and the Python bindings) goes through it.
//!
//! - sizes: [`alloc_len`] and [`try_vec`] check the size of an output or a buffer against
//!   the address space (checked arithmetic) and allocate fallibly, so that a huge count
//!   is an [`Error::TooLarge`] naming the argument and the size, before any work;
//! - rows: [`check_rows`] applies a model's admissibility check to *every* row of a
//!   batch or of a shared input sequence, naming the row;
//! - steps: [`check_dt`] is the one rule for a step `dt` (finite and `> 0`);
//! - results: [`check_result`] reports a result that overflowed from finite inputs like
//!   a non-finite input (an [`Error::NonFinite`] naming the result).
//!
//! One message format: `"{arg}: expected {expected}, got {got}"`.

pub use crate::error::{all_finite, check_finite, check_finite_scalar, check_len, check_positive};
use crate::error::{Error, Result};

/// Bytes of the largest allocation Rust (and numpy) can describe: `isize::MAX`.
pub const MAX_BYTES: usize = isize::MAX as usize;

fn shape_text(dims: &[usize]) -> String {
    match dims {
        [d] => format!("({d},)"),
        _ => format!(
            "({})",
            dims.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The number of elements of an array of shape `dims` with elements of `elem` bytes,
/// or [`Error::TooLarge`] naming `arg` when the size overflows or exceeds
/// [`MAX_BYTES`]. Allocates nothing.
pub fn alloc_len(arg: &str, dims: &[usize], elem: usize) -> Result<usize> {
    let len = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    match len.and_then(|l| l.checked_mul(elem.max(1)).map(|b| (l, b))) {
        Some((l, b)) if b <= MAX_BYTES => Ok(l),
        _ => {
            let total: f64 = dims.iter().map(|&d| d as f64).product();
            Err(Error::TooLarge {
                arg: arg.to_string(),
                got: format!(
                    "an array of shape {} ({:.3e} bytes, beyond the address space)",
                    shape_text(dims),
                    total * elem as f64
                ),
            })
        }
    }
}

/// [`Error::TooLarge`] for an allocation of `len` elements of `elem` bytes that failed.
pub fn alloc_failed(arg: &str, dims: &[usize], elem: usize) -> Error {
    let total: f64 = dims.iter().map(|&d| d as f64).product();
    Error::TooLarge {
        arg: arg.to_string(),
        got: format!(
            "an array of shape {} ({:.3e} bytes) that could not be allocated",
            shape_text(dims),
            total * elem as f64
        ),
    }
}

/// A vector of `len` copies of `value`, allocated fallibly: [`Error::TooLarge`] naming
/// `arg` (and no abort) when the memory is not there.
pub fn try_vec<T: Clone>(arg: &str, len: usize, value: T) -> Result<Vec<T>> {
    let elem = std::mem::size_of::<T>();
    alloc_len(arg, &[len], elem)?;
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| alloc_failed(arg, &[len], elem))?;
    v.resize(len, value);
    Ok(v)
}

/// `v` as one row of `n` values: `"{arg}: expected shape (n,), got (len,)"`.
pub fn check_row(arg: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::shape(
            arg,
            format!("shape ({n},)"),
            format!("({},)", v.len()),
        ));
    }
    Ok(())
}

/// The checks of one step of `model` at `(x, u, dt)` taken by every entry that steps a
/// single row (the filters' predictions), the same as a step's: `dt` ([`check_model_dt`]),
/// `x` of shape `(nx,)` and `u` of shape `(nu,)`, finite, admissible for the model.
pub fn check_step_row<M: crate::model::Model + ?Sized>(
    model: &M,
    x: &[f64],
    u: &[f64],
    dt: f64,
) -> Result<()> {
    check_model_dt(model, dt)?;
    check_row("x", x, model.nx())?;
    check_row("u", u, model.nu())?;
    check_finite("x", x)?;
    check_finite("u", u)?;
    check_rows("x", x, model.nx(), |r| model.check_state(r))?;
    check_rows("u", u, model.nu(), |r| model.check_input(r))
}

/// The one rule for a step: `dt` finite and `> 0`.
pub fn check_dt(dt: f64) -> Result<()> {
    check_positive("dt", dt)
}

/// The step `dt` of `model`: [`check_dt`], then the model's own rule
/// ([`crate::model::Model::check_dt`], e.g. a discrete system's sample period).
pub fn check_model_dt<M: crate::model::Model + ?Sized>(model: &M, dt: f64) -> Result<()> {
    check_dt(dt)?;
    model.check_dt(dt)
}

/// Apply `f` to every row (of `len` values) of `data`, naming `arg` and the row in the
/// error: a shared input sequence `(T, nu)` is checked step by step, not by its first
/// row. An empty `data` (zero rows) passes.
pub fn check_rows<F: Fn(&[f64]) -> Result<()>>(
    arg: &str,
    data: &[f64],
    len: usize,
    f: F,
) -> Result<()> {
    if len == 0 {
        return Ok(());
    }
    let rows = data.len() / len;
    data.chunks_exact(len).enumerate().try_for_each(|(i, r)| {
        f(r).map_err(|e| match e {
            Error::Invalid { msg, .. } if rows > 1 => Error::invalid(arg, msg).at_row(i),
            Error::Invalid { msg, .. } => Error::invalid(arg, msg),
            other => other,
        })
    })
}

/// A result computed from finite inputs must be finite: otherwise it overflowed (or hit
/// a singularity) and is reported like a non-finite input, naming `what`.
pub fn check_result(what: &str, v: &[f64]) -> Result<()> {
    check_result_from(what, v, 0)
}

/// [`check_result`] of the part `v` of a result that starts at flat index `offset` (a
/// batch checks each block of rows it wrote, while it is in the cache).
pub fn check_result_from(what: &str, v: &[f64], offset: usize) -> Result<()> {
    if all_finite(v) {
        return Ok(());
    }
    let (i, x) = v
        .iter()
        .enumerate()
        .find(|(_, x)| !x.is_finite())
        .map(|(i, x)| (offset + i, *x))
        .unwrap_or((offset, f64::NAN));
    Err(Error::NonFinite {
        arg: what.to_string(),
        got: format!(
            "{x} at flat index {i} from finite inputs (the result overflowed float64 or reached a singularity; try smaller values or a smaller dt)"
        ),
    })
}

/// The first `NaN` or `+inf` of log-values (log-weights, log-densities), if any: a
/// `-inf` (probability zero) is a value.
pub fn nan_or_pos_inf(v: &[f64]) -> Option<(usize, f64)> {
    v.iter()
        .enumerate()
        .find(|(_, v)| v.is_nan() || **v == f64::INFINITY)
        .map(|(i, v)| (i, *v))
}

/// Log-values computed from finite inputs: a `NaN` or `+inf` means an intermediate
/// result (e.g. the model's step) overflowed; reported like [`check_result`].
pub fn check_log_result(what: &str, out: &[f64]) -> Result<()> {
    match nan_or_pos_inf(out) {
        None => Ok(()),
        Some((i, x)) => Err(Error::NonFinite {
            arg: what.to_string(),
            got: format!(
                "{x} at row {i} from finite inputs (an intermediate result, e.g. the model step, overflowed float64; try smaller values)"
            ),
        }),
    }
}

/// Log-densities must be defined: a `NaN` or `+inf` (the density of a point mass) at a
/// degenerate point is an error naming `arg` and the row; `-inf` (probability zero)
/// is a value.
pub fn check_log_density(arg: &str, out: &[f64]) -> Result<()> {
    if let Some((i, v)) = nan_or_pos_inf(out) {
        return Err(Error::invalid(
            arg,
            format!(
                "expected a point where the density is finite, got ln p = {v} at row {i}: the distribution is degenerate there (a zero error variance, from zero alphas or no motion, makes it a point mass)"
            ),
        ));
    }
    Ok(())
}

/// An integer count or seed given as a wider integer (e.g. from Python): within
/// `0..=max`, else an error naming `arg`, the range and the value.
pub fn check_count(arg: &str, v: i128, max: u64) -> Result<u64> {
    if v < 0 || v > max as i128 {
        return Err(Error::invalid(
            arg,
            format!("expected an integer >= 0 and <= {max}, got {v}"),
        ));
    }
    Ok(v as u64)
}

/// A deliberate panic inside a parallel kernel, for the tests of the panic guard of the
/// bindings (it must surface as an internal error, never abort or cross into Python).
#[doc(hidden)]
pub fn panic_in_kernel(n: usize) -> Result<f64> {
    use rayon::prelude::*;
    let s: f64 = (0..n.max(2))
        .into_par_iter()
        .map(|i| {
            if i == 1 {
                panic!("deliberate panic in a kernel (test of the panic guard)");
            }
            i as f64
        })
        .sum();
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_checked_before_allocation() {
        assert_eq!(alloc_len("n", &[3, 4], 8).unwrap(), 12);
        let e = alloc_len("n", &[1 << 40, 1 << 30, 3], 8).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e}");
        assert!(e.to_string().starts_with("n: expected a size"), "{e}");
        let e = try_vec("n", usize::MAX / 4, 0u64).unwrap_err();
        assert!(e.to_string().contains("n:"), "{e}");
        // beyond the memory of any machine but within the address space
        let e = try_vec::<u8>("n", (1usize << 62) + 1, 0).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e}");
        assert_eq!(try_vec("n", 3, 1.5).unwrap(), vec![1.5; 3]);
    }

    #[test]
    fn every_row_is_checked() {
        let f = |r: &[f64]| {
            if r[1] > 1.0 {
                Err(Error::invalid("u", "too big"))
            } else {
                Ok(())
            }
        };
        assert!(check_rows("U", &[0.0, 0.0, 0.0, 0.5], 2, f).is_ok());
        let e = check_rows("U", &[0.0, 0.0, 0.0, 2.0], 2, f).unwrap_err();
        assert_eq!(e.to_string(), "U: row 1: too big");
        assert!(check_rows("U", &[], 2, f).is_ok());
    }

    #[test]
    fn results_and_counts() {
        assert!(check_result("x", &[1.0, 2.0]).is_ok());
        let e = check_result("step", &[1.0, f64::INFINITY]).unwrap_err();
        assert!(e.to_string().starts_with("step: expected finite"), "{e}");
        assert_eq!(check_count("seed", 5, u64::MAX).unwrap(), 5);
        assert!(check_count("seed", -1, u64::MAX).is_err());
        assert!(check_count("n", 1 << 64, u64::MAX).is_err());
        assert!(check_dt(0.0).is_err() && check_dt(-1.0).is_err() && check_dt(0.1).is_ok());
    }
}
