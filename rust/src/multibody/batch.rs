//! Batched forms of the algorithms over `(N, n)` row-major arrays, run in parallel with
//! rayon: the rows are cut into a few blocks per thread, each block with one workspace
//! (allocated once per block, never per row).
//!
//! Every input is either a full batch (`N * len` values) or a single row (`len` values)
//! shared by every row of the batch.

use super::aba::aba;
use super::coriolis::coriolis_matrix;
use super::crba::crba;
use super::data::Data;
use super::energy::{kinetic_energy, potential_energy};
use super::kinematics::frame_poses;
use super::model::Model;
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Rows below which a batch runs on the calling thread.
const SERIAL_BELOW: usize = 32;

/// Row `k` of `a`: a batch of rows of length `len`, or one shared row.
#[inline(always)]
pub(crate) fn row(a: &[f64], k: usize, len: usize) -> &[f64] {
    if a.len() == len {
        a
    } else {
        &a[k * len..(k + 1) * len]
    }
}

pub(crate) fn check_rows(name: &str, a: &[f64], n: usize, len: usize) -> Result<()> {
    if a.len() == len || a.len() == n * len {
        Ok(())
    } else {
        Err(Error::shape(
            name,
            format!("{len} values (one row) or {} ({n} rows x {len})", n * len),
            format!("{} values", a.len()),
        ))
    }
}

/// Run `f(data, k, out_row)` for every row `k` of `out` (rows of `out_len`), in parallel.
pub fn par_rows<F>(
    model: &Model<f64>,
    n: usize,
    out: &mut [f64],
    out_len: usize,
    f: F,
) -> Result<()>
where
    F: Fn(&mut Data<f64>, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    par_blocks(n, out, out_len, 1, || Data::new(model), f)
}

/// Run `f(ws, k0, out_rows)` for every group of up to `group` consecutive rows of `out`
/// (rows of `out_len`; `k0` the group's first row), in parallel: the groups are cut into a
/// few blocks per thread (serially below [`SERIAL_BELOW`] rows), one workspace `ws` from
/// `make_ws` per block, never per row.
pub(crate) fn par_blocks<W, M, F>(
    n: usize,
    out: &mut [f64],
    out_len: usize,
    group: usize,
    make_ws: M,
    f: F,
) -> Result<()>
where
    M: Fn() -> W + Sync,
    F: Fn(&mut W, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    if out.len() != n * out_len {
        return Err(Error::shape(
            "out",
            format!("{} values", n * out_len),
            format!("{} values", out.len()),
        ));
    }
    if out_len == 0 || n == 0 {
        return Ok(());
    }
    let run_block = |k0: usize, chunk: &mut [f64]| -> Result<()> {
        let mut ws = make_ws();
        for (g, o) in chunk.chunks_mut(group * out_len).enumerate() {
            f(&mut ws, k0 + g * group, o)?;
        }
        Ok(())
    };
    if n < SERIAL_BELOW {
        return run_block(0, out);
    }
    let block = n
        .div_ceil(4 * rayon::current_num_threads())
        .max(SERIAL_BELOW)
        .next_multiple_of(group);
    out.par_chunks_mut(block * out_len)
        .enumerate()
        .try_for_each(|(b, chunk)| run_block(b * block, chunk))
}

/// `tau` for `N` rows of `(q, qd, qdd)` and optional `f_ext` (`(N, nb, 6)` or `(nb, 6)`).
pub fn rnea_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    f_ext: Option<&[f64]>,
    tau: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    check_rows("qd", qd, n, nb)?;
    check_rows("qdd", qdd, n, nb)?;
    if let Some(fe) = f_ext {
        check_rows("f_ext", fe, n, 6 * nb)?;
    }
    super::simd::rnea_batch(model, n, q, qd, qdd, f_ext, tau)
}

/// `g(q)` for `N` rows.
pub fn gravity_batch(model: &Model<f64>, n: usize, q: &[f64], tau: &mut [f64]) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    let z = vec![0.0; nb];
    super::simd::rnea_batch(model, n, q, &z, &z, None, tau)
}

/// `C(q, qd) qd + g(q)` for `N` rows.
pub fn nonlinear_effects_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    check_rows("qd", qd, n, nb)?;
    let z = vec![0.0; nb];
    super::simd::rnea_batch(model, n, q, qd, &z, None, tau)
}

/// `M(q)` for `N` rows, out `(N, nb, nb)`.
pub fn mass_matrix_batch(model: &Model<f64>, n: usize, q: &[f64], m: &mut [f64]) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    par_rows(model, n, m, nb * nb, |d, k, o| {
        crba(model, d, row(q, k, nb), o)
    })
}

/// `C(q, qd)` for `N` rows, out `(N, nb, nb)`.
pub fn coriolis_matrix_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    c: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    check_rows("qd", qd, n, nb)?;
    par_rows(model, n, c, nb * nb, |d, k, o| {
        coriolis_matrix(model, d, row(q, k, nb), row(qd, k, nb), o)
    })
}

/// `qdd` for `N` rows of `(q, qd, tau)` and optional `f_ext`.
pub fn aba_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[f64]>,
    qdd: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    check_rows("qd", qd, n, nb)?;
    check_rows("tau", tau, n, nb)?;
    if let Some(fe) = f_ext {
        check_rows("f_ext", fe, n, 6 * nb)?;
    }
    // 8 rows per vector; a group that fails is redone row by row here (same errors)
    let scalar = |d: &mut Data<f64>, k: usize, o: &mut [f64]| match f_ext {
        None => aba(
            model,
            d,
            row(q, k, nb),
            row(qd, k, nb),
            row(tau, k, nb),
            None,
            o,
        ),
        Some(fe) => {
            let mut buf = std::mem::take(&mut d.fext);
            super::rnea::unpack_fext(row(fe, k, 6 * nb), &mut buf);
            let r = aba(
                model,
                d,
                row(q, k, nb),
                row(qd, k, nb),
                row(tau, k, nb),
                Some(&buf),
                o,
            );
            d.fext = buf;
            r
        }
    };
    super::simd::aba_batch(model, n, q, qd, tau, f_ext, qdd, scalar)
}

/// Frame poses for `N` rows, out `(N, n_frames, 4, 4)`.
pub fn forward_kinematics_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    let nf = model.frames().len();
    par_rows(model, n, out, 16 * nf, |d, k, o| {
        frame_poses(model, d, row(q, k, nb), o)
    })
}

/// Kinetic energy for `N` rows.
pub fn kinetic_energy_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    check_rows("qd", qd, n, nb)?;
    par_rows(model, n, out, 1, |d, k, o| {
        o[0] = kinetic_energy(model, d, row(q, k, nb), row(qd, k, nb))?;
        Ok(())
    })
}

/// Potential energy for `N` rows.
pub fn potential_energy_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let nb = model.nb();
    check_rows("q", q, n, nb)?;
    par_rows(model, n, out, 1, |d, k, o| {
        o[0] = potential_energy(model, d, row(q, k, nb))?;
        Ok(())
    })
}
