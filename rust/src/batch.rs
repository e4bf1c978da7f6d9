//! The one batch layer: how an argument is given for a batch ([`Rows`]: one row shared by
//! every row of the batch, or one row per row), its checks, the one parallel driver
//! ([`for_each_row`], [`for_each_group`], with the lane transposes [`gather_lanes`] and
//! [`scatter_lanes`] for kernels on 8 rows at a time) and the one table of thresholds ([`work`]) that
//! decides when a batch runs in parallel and when the bindings release the GIL.
//!
//! Errors of a row carry the row ([`Error::at_row`]; `err.row` in Python), and their
//! message names it.
//!
//! Layers: models and algorithms below, the batched entries (rollouts, probabilistic
//! models, nonholonomic maps, multibody batches) and the bindings above.

use crate::error::{check_finite, Error, Result};
use crate::lanes::{F64x8, LANES};
use rayon::prelude::*;

/// An array that is either one row shared by every row of the batch, or one row per row
/// of the batch (row-major). A "row" may be a block, e.g. a `(T, nu)` input sequence.
#[derive(Clone, Copy, Debug)]
pub enum Rows<'a> {
    /// The same row (or block) for every row of the batch.
    Shared(&'a [f64]),
    /// `N` rows (or blocks), row-major.
    PerRow(&'a [f64]),
}

impl<'a> Rows<'a> {
    /// `data` as rows of `len`: `len` values are one shared row, else
    /// per-row (the length is checked by [`Rows::check`]).
    pub fn infer(data: &'a [f64], len: usize) -> Self {
        if data.len() == len {
            Rows::Shared(data)
        } else {
            Rows::PerRow(data)
        }
    }

    /// Row `i` of rows of `len` values (the shared row for every `i`).
    #[inline(always)]
    pub fn row(&self, i: usize, len: usize) -> &'a [f64] {
        match *self {
            Rows::Shared(s) => &s[..len],
            Rows::PerRow(s) => &s[i * len..(i + 1) * len],
        }
    }

    /// All the values.
    #[inline(always)]
    pub fn data(&self) -> &'a [f64] {
        match *self {
            Rows::Shared(s) | Rows::PerRow(s) => s,
        }
    }

    /// Whether one row is shared by the batch.
    #[inline(always)]
    pub fn is_shared(&self) -> bool {
        matches!(self, Rows::Shared(_))
    }

    /// Check the length (`len`, or `n * len` per row) and the finiteness of the values;
    /// `what()` describes one row in the error (e.g. `"(3,)"`).
    pub fn check<W: Fn() -> String>(&self, arg: &str, n: usize, len: usize, what: W) -> Result<()> {
        self.check_shape(arg, n, len, what)?;
        check_finite(arg, self.data())
    }

    /// The length check of [`Rows::check`] alone, for work whose rows check their own
    /// values (and name the row of a bad one).
    pub fn check_shape<W: Fn() -> String>(
        &self,
        arg: &str,
        n: usize,
        len: usize,
        what: W,
    ) -> Result<()> {
        let want = match self {
            Rows::Shared(_) => Some(len),
            Rows::PerRow(_) => n.checked_mul(len),
        };
        if Some(self.data().len()) != want {
            let expected = match self {
                Rows::Shared(_) => what(),
                Rows::PerRow(_) => format!("{n} x {}", what()),
            };
            let values = want.map_or("too many".to_string(), |w| w.to_string());
            return Err(Error::shape(
                arg,
                format!("{expected} ({values} values)"),
                format!("{} values", self.data().len()),
            ));
        }
        Ok(())
    }

    /// [`Rows::check`] with a row described as `(len,)`.
    pub fn check_len(&self, arg: &str, n: usize, len: usize) -> Result<()> {
        self.check(arg, n, len, || format!("({len},)"))
    }
}

/// Transpose rows `k0 .. k0 + cnt` of `rows` (rows of `len` values) into `dst`, `len`
/// lanes in structure-of-arrays form (lane `l` = row `k0 + l`): the gather of a lane
/// kernel run by [`for_each_group`] with `group = LANES`. Lanes past `cnt` repeat the last
/// row (they compute, and are not scattered); a shared row is splat on every lane.
pub fn gather_lanes(rows: Rows, len: usize, k0: usize, cnt: usize, dst: &mut Vec<F64x8>) {
    dst.clear();
    match rows {
        Rows::Shared(s) => dst.extend(s[..len].iter().map(|&x| F64x8::splat(x))),
        Rows::PerRow(_) => {
            let r: [&[f64]; LANES] = std::array::from_fn(|l| rows.row(k0 + l.min(cnt - 1), len));
            dst.extend((0..len).map(|j| F64x8(std::array::from_fn(|l| r[l][j]))));
        }
    }
}

/// Write the first `cnt` lanes of `src` as rows of `out` (rows of `src.len()` values): the
/// scatter that follows [`gather_lanes`]. Whether every value written is finite.
pub fn scatter_lanes(src: &[F64x8], cnt: usize, out: &mut [f64]) -> bool {
    let len = src.len();
    let cnt = cnt.min(LANES).min(out.len() / len.max(1));
    // One pass over `src` (a long row of lanes, e.g. the three `nv x nv` blocks of the
    // dynamics derivatives, does not stay in the first-level cache for a pass per lane),
    // two values at a time: each row gets a pair of consecutive values, which the
    // compiler moves as one 2-value vector (a transpose of 2 x 2 blocks, about twice as
    // fast as value by value). The values are checked on the way, each lane summing
    // [`zero_if_finite`] of its values: no second pass over the rows.
    let mut acc = [0.0; LANES];
    let (pairs, tail) = src.split_at(len / 2 * 2);
    if cnt == LANES {
        // a full group, the rows as separate slices: with the count of rows known at
        // compile time the lane loop unrolls and the stores need no bounds checks (the
        // same loop over a run-time count, as below for the last group, is half as fast)
        let mut rows: [&mut [f64]; LANES] = Default::default();
        let mut rest = &mut out[..LANES * len];
        for r in rows.iter_mut() {
            let (a, b) = std::mem::take(&mut rest).split_at_mut(len);
            *r = a;
            rest = b;
        }
        for (p, xy) in pairs.chunks_exact(2).enumerate() {
            let (x, y) = (&xy[0].0, &xy[1].0);
            for (l, row) in rows.iter_mut().enumerate() {
                acc[l] += zero_if_finite(x[l]) + zero_if_finite(y[l]);
                row[2 * p] = x[l];
                row[2 * p + 1] = y[l];
            }
        }
    } else {
        for (p, xy) in pairs.chunks_exact(2).enumerate() {
            for (l, row) in out.chunks_exact_mut(len).take(cnt).enumerate() {
                let (x, y) = (xy[0].0[l], xy[1].0[l]);
                acc[l] += zero_if_finite(x) + zero_if_finite(y);
                row[2 * p] = x;
                row[2 * p + 1] = y;
            }
        }
    }
    for (t, s) in tail.iter().enumerate() {
        for (l, row) in out.chunks_exact_mut(len).take(cnt).enumerate() {
            let x = s.0[l];
            acc[l] += zero_if_finite(x);
            row[pairs.len() + t] = x;
        }
    }
    acc[..cnt].iter().all(|&x| x == 0.0)
}

/// `x - x`: zero when `x` is finite, NaN when it is infinite or NaN (a sum of them is zero
/// exactly when every term's `x` was finite; no branch per value).
#[inline(always)]
#[allow(clippy::eq_op)]
fn zero_if_finite(x: f64) -> f64 {
    x - x
}

/// [`crate::validate::check_result`] of a result of a batch, the long ones checked in
/// parallel tasks (a result of a few million values is read from memory: one thread's
/// pass after the batch is a serial tail). The same error: the first non-finite value by
/// flat index, naming `what`.
pub fn check_result(what: &str, v: &[f64]) -> Result<()> {
    const TASK: usize = 1 << 15;
    if v.len() <= 2 * TASK {
        return crate::validate::check_result(what, v);
    }
    if v.par_chunks(TASK).all(crate::error::all_finite) {
        return Ok(());
    }
    crate::validate::check_result(what, v)
}

/// When a kind of batched work runs in parallel and when the bindings release the GIL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Work {
    /// Rows (row-steps for a rollout) from which the work runs on rayon's threads.
    pub parallel_from: usize,
    /// Rows from which a binding releases the GIL around the work (below, the call is
    /// too short for the release to pay).
    pub detach_from: usize,
    /// Rows per parallel task (at least; a multiple of the lane width where lanes run).
    pub chunk: usize,
}

impl Work {
    /// `Work { parallel_from, detach_from, chunk }`.
    pub const fn new(parallel_from: usize, detach_from: usize, chunk: usize) -> Self {
        Self {
            parallel_from,
            detach_from,
            chunk,
        }
    }

    /// Whether `rows` rows run in parallel.
    #[inline(always)]
    pub fn parallel(&self, rows: usize) -> bool {
        rows >= self.parallel_from
    }

    /// Whether a binding releases the GIL for `rows` rows.
    #[inline(always)]
    pub fn detach(&self, rows: usize) -> bool {
        rows >= self.detach_from
    }
}

/// The one table of thresholds, a [`Work`] per kind of batched work (measured on the
/// benches of `benches/`; figures in `benches/RESULTS.md`): `Work::new(parallel_from,
/// detach_from, chunk)`.
pub mod work {
    use super::Work;

    /// One step or right-hand side per row (cheap rows).
    pub const STEP: Work = Work::new(2048, 256, 256);
    /// Exact Jacobians per row (dual numbers: about 8 times a step).
    pub const JACOBIAN: Work = Work::new(256, 64, 1);
    /// A rollout: counted in row-steps `N (T + 1)`; always detached (a rollout is long).
    pub const ROLLOUT: Work = Work::new(2048, 0, 16);
    /// Sampling and log-densities of the probabilistic models, per particle.
    pub const SAMPLE: Work = Work::new(4096, 2048, 1024);
    /// A log-density by Newton iterations on the disturbance (about 4 times a
    /// [`SAMPLE`] row), per particle.
    pub const NEWTON_DENSITY: Work = Work::new(1024, 2048, 256);
    /// The nonholonomic maps (chained forms, input fields, reduced dynamics), per row.
    pub const NONHOLONOMIC: Work = Work::new(4096, 0, 4096);
    /// Rigid-body algorithms per row (RNEA, ABA, ...: each row costs microseconds).
    pub const MULTIBODY: Work = Work::new(32, 32, 32);
}

/// Run `f(ws, k, out_row)` for every row `k` of `out` (rows of `out_len` values; `n`
/// rows), serially below `w.parallel_from` rows, else in parallel in tasks of at least
/// `w.chunk` rows, one workspace from `make_ws` per task (never per row). An error of
/// row `k` is reported at row `k` ([`Error::at_row`]) when the batch has more than one
/// row; the first failing row in order is reported.
pub fn for_each_row<W, M, F>(
    w: &Work,
    n: usize,
    out: &mut [f64],
    out_len: usize,
    make_ws: M,
    f: F,
) -> Result<()>
where
    M: Fn() -> W + Sync,
    F: Fn(&mut W, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    let name = |e: Error, k: usize| if n > 1 { e.at_row(k) } else { e };
    for_each_group(w, n, out, out_len, 1, make_ws, |ws, k, o| {
        f(ws, k, o).map_err(|e| name(e, k))
    })
}

/// Run `f(ws, k0, out_rows)` for every group of up to `group` consecutive rows of `out`
/// (`k0` the group's first row; `n` rows of `out_len` values): the lane form of
/// [`for_each_row`] (`group = LANES` for kernels on [`crate::lanes::F64x8`]; `f`
/// gathers its rows, runs the lanes, scatters and names a failing row itself). Tasks
/// hold whole groups; the first error in row order is reported.
pub fn for_each_group<W, M, F>(
    w: &Work,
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
    for_each_group_of_steps(w, n, 1, out, out_len, group, make_ws, f)
}

/// [`for_each_group`] for rows of `steps` steps each (a rollout's particles): whether the
/// work runs in parallel is decided on the `n * steps` row-steps.
#[allow(clippy::too_many_arguments)]
pub fn for_each_group_of_steps<W, M, F>(
    w: &Work,
    n: usize,
    steps: usize,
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
    if Some(out.len()) != n.checked_mul(out_len) {
        return Err(Error::shape(
            "out",
            format!("{n} x {out_len} values"),
            format!("{} values", out.len()),
        ));
    }
    if out_len == 0 || n == 0 {
        return Ok(());
    }
    let group = group.max(1);
    let run = |ws: &mut W, k0: usize, chunk: &mut [f64]| -> Result<()> {
        for (g, o) in chunk.chunks_mut(group * out_len).enumerate() {
            f(ws, k0 + g * group, o)?;
        }
        Ok(())
    };
    if !w.parallel(n.saturating_mul(steps)) {
        return run(&mut make_ws(), 0, out);
    }
    let task = n
        .div_ceil(4 * rayon::current_num_threads())
        .max(w.chunk)
        .next_multiple_of(group);
    par_tasks(out, task * out_len, &|b, chunk| {
        run(&mut make_ws(), b * task, chunk)
    })
}

/// The parallel loop of the drivers, written once over a `dyn` task: rayon's machinery
/// (jobs, splitting, unwinding) is compiled once instead of once per caller, model and
/// closure, where it was about a third of the crate's code. `run(b, chunk)` for each
/// chunk `b` of `task_len` values of `out`; every task runs (no early exit), and the
/// error reported is the first in task order, the same for any thread count.
pub fn par_tasks(
    out: &mut [f64],
    task_len: usize,
    run: &(dyn Fn(usize, &mut [f64]) -> Result<()> + Sync),
) -> Result<()> {
    let res: Vec<Result<()>> = out
        .par_chunks_mut(task_len.max(1))
        .enumerate()
        .map(|(b, chunk)| run(b, chunk))
        .collect();
    res.into_iter().collect()
}

/// [`par_tasks`] over owned tasks (`run(b, task_b)`), generic over the task type only.
pub fn par_items<T: Send>(
    tasks: Vec<T>,
    run: &(dyn Fn(usize, T) -> Result<()> + Sync),
) -> Result<()> {
    let res: Vec<Result<()>> = tasks
        .into_par_iter()
        .enumerate()
        .map(|(b, t)| run(b, t))
        .collect();
    res.into_iter().collect()
}

/// [`for_each_row`] for work without a workspace: `f(k, out_row)`.
pub fn for_each_row_plain<F>(
    w: &Work,
    n: usize,
    out: &mut [f64],
    out_len: usize,
    f: F,
) -> Result<()>
where
    F: Fn(usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    for_each_row(w, n, out, out_len, || (), |_, k, o| f(k, o))
}

/// [`for_each_group`] for work without a workspace: `f(k0, out_rows)`.
pub fn for_each_group_plain<F>(
    w: &Work,
    n: usize,
    out: &mut [f64],
    out_len: usize,
    group: usize,
    f: F,
) -> Result<()>
where
    F: Fn(usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    for_each_group(w, n, out, out_len, group, || (), |_, k0, o| f(k0, o))
}

/// [`for_each_row`] for work with `K` outputs per row (e.g. the three Jacobian blocks):
/// `f(ws, k, [out_0 row k, out_1 row k, ...])`, output `j` in rows of `lens[j]` values
/// (a zero length gives empty rows).
pub fn for_each_row_multi<const K: usize, W, M, F>(
    w: &Work,
    n: usize,
    outs: [&mut [f64]; K],
    lens: [usize; K],
    make_ws: M,
    f: F,
) -> Result<()>
where
    M: Fn() -> W + Sync,
    F: Fn(&mut W, usize, [&mut [f64]; K]) -> Result<()> + Sync + Send,
{
    for (o, &len) in outs.iter().zip(&lens) {
        if Some(o.len()) != n.checked_mul(len) {
            return Err(Error::shape(
                "out",
                format!("{n} x {len} values"),
                format!("{} values", o.len()),
            ));
        }
    }
    if n == 0 {
        return Ok(());
    }
    let name = |e: Error, k: usize| if n > 1 { e.at_row(k) } else { e };
    let run = |ws: &mut W, k0: usize, rows: usize, mut chunk: [&mut [f64]; K]| -> Result<()> {
        for r in 0..rows {
            let row: [&mut [f64]; K] = std::array::from_fn(|j| {
                let (len, c) = (lens[j], std::mem::take(&mut chunk[j]));
                let (head, tail) = c.split_at_mut(len);
                chunk[j] = tail;
                head
            });
            f(ws, k0 + r, row).map_err(|e| name(e, k0 + r))?;
        }
        Ok(())
    };
    if !w.parallel(n) {
        return run(&mut make_ws(), 0, n, outs);
    }
    let task = n
        .div_ceil(4 * rayon::current_num_threads())
        .max(w.chunk.max(1));
    let mut tasks: Vec<[&mut [f64]; K]> = Vec::with_capacity(n.div_ceil(task));
    let mut rest = outs;
    let mut k0 = 0;
    while k0 < n {
        let rows = task.min(n - k0);
        tasks.push(std::array::from_fn(|j| {
            let (head, tail) = std::mem::take(&mut rest[j]).split_at_mut(rows * lens[j]);
            rest[j] = tail;
            head
        }));
        k0 += rows;
    }
    par_items(tasks, &|b, chunk| {
        run(&mut make_ws(), b * task, task.min(n - b * task), chunk)
    })
}

thread_local! {
    static SCRATCH_F64: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
    static SCRATCH_DUAL: std::cell::RefCell<Vec<crate::scalar::Dual8>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Run `f` on a scratch buffer of `len` values kept by the calling thread: the workspace
/// of a single-row call, which then allocates nothing but its result (a nested call gets a
/// fresh buffer). The buffer is not made zero again (a new one is zero): the kernels write
/// what they read, as a batch task's workspace serves its rows one after the other.
pub fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    with_kept(&SCRATCH_F64, len, 0.0, f)
}

/// [`with_scratch`] for a buffer of dual numbers (the workspace of exact Jacobians).
pub fn with_dual_scratch<R>(len: usize, f: impl FnOnce(&mut [crate::scalar::Dual8]) -> R) -> R {
    with_kept(&SCRATCH_DUAL, len, crate::scalar::Dual8::from(0.0), f)
}

/// `f` on the first `len` values of this thread's `buf` (grown with `fill`), or on a fresh
/// buffer while `buf` is in use.
#[inline(always)]
fn with_kept<T: Clone + 'static, R>(
    buf: &'static std::thread::LocalKey<std::cell::RefCell<Vec<T>>>,
    len: usize,
    fill: T,
    f: impl FnOnce(&mut [T]) -> R,
) -> R {
    buf.with(|c| match c.try_borrow_mut() {
        Ok(mut v) => {
            if v.len() < len {
                v.resize(len, fill);
            }
            f(&mut v[..len])
        }
        Err(_) => f(&mut vec![fill; len]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_checks() {
        let a = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(Rows::Shared(&a[..2]).row(5, 2), &[1.0, 2.0]);
        assert_eq!(Rows::PerRow(&a).row(1, 2), &[3.0, 4.0]);
        assert!(Rows::PerRow(&a).check_len("u", 2, 2).is_ok());
        let e = Rows::PerRow(&a).check_len("u", 3, 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "u: expected 3 x (2,) (6 values), got 4 values"
        );
        let e = Rows::Shared(&[f64::NAN, 0.0])
            .check_len("u", 3, 2)
            .unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e}");
        assert!(Rows::infer(&a[..2], 2).is_shared());
        assert!(!Rows::infer(&a, 2).is_shared());
    }

    #[test]
    fn driver_names_the_first_bad_row_for_any_split() {
        for &n in &[1usize, 5, 100, 10_000] {
            for w in [work::STEP, work::JACOBIAN, work::MULTIBODY] {
                let mut out = vec![0.0; 2 * n];
                let r = for_each_row(
                    &w,
                    n,
                    &mut out,
                    2,
                    || 0usize,
                    |ws, k, o| {
                        *ws += 1;
                        o.fill(k as f64);
                        if k >= 3 && k % 3 == 0 {
                            return Err(Error::invalid("x", "bad"));
                        }
                        Ok(())
                    },
                );
                if n > 3 {
                    let e = r.unwrap_err();
                    assert_eq!(e.row(), Some(3));
                    assert_eq!(e.to_string(), "x: row 3: bad");
                    assert!(matches!(e.root(), Error::Invalid { .. }));
                } else {
                    r.unwrap();
                    assert!(out.chunks(2).enumerate().all(|(k, o)| o[0] == k as f64));
                }
            }
        }
        let mut out = vec![0.0; 3];
        let e = for_each_row(&work::STEP, 2, &mut out, 2, || (), |_, _, _| Ok(())).unwrap_err();
        assert!(matches!(e, Error::Shape { .. }), "{e}");
    }

    #[test]
    fn multi_output_rows() {
        for &n in &[1usize, 3, 1000] {
            let (mut a, mut b, mut c) = (vec![0.0; 2 * n], vec![0.0; 3 * n], vec![0.0; 0]);
            for_each_row_multi(
                &work::JACOBIAN,
                n,
                [&mut a[..], &mut b[..], &mut c[..]],
                [2, 3, 0],
                || (),
                |_, k, [x, y, z]| {
                    x.fill(k as f64);
                    y.fill(-(k as f64));
                    assert!(z.is_empty());
                    Ok(())
                },
            )
            .unwrap();
            assert!(a.chunks(2).enumerate().all(|(k, r)| r == [k as f64; 2]));
            assert!(b.chunks(3).enumerate().all(|(k, r)| r == [-(k as f64); 3]));
        }
    }

    #[test]
    fn row_context_has_one_format() {
        let e = Error::Singular("cos th = 0".into()).at_row(4);
        assert_eq!(e.to_string(), "singular: cos th = 0 (row 4)");
        let e = Error::NonFinite {
            arg: "q".into(),
            got: "nan".into(),
        }
        .at_row(2)
        .at_row(9);
        assert_eq!(e.row(), Some(2));
        assert_eq!(e.to_string(), "q: expected finite values, got nan in row 2");
        let e = Error::Singular("joint \"b\"".into()).at_batch_row(7);
        assert_eq!(e.row(), Some(7));
        assert_eq!(e.to_string(), "singular: row 7 of the batch: joint \"b\"");
        let e = Error::invalid("q", "zero norm").at_batch_row(1);
        assert_eq!(e.to_string(), "q: row 1 of the batch: zero norm");
    }

    #[test]
    fn lanes_gather_and_scatter_rows() {
        let a: Vec<f64> = (0..30).map(f64::from).collect();
        let mut v = vec![];
        gather_lanes(Rows::PerRow(&a), 3, 4, 5, &mut v);
        assert_eq!(v.len(), 3);
        // lanes 0..5 are rows 4..9, the last ones repeat row 8
        assert_eq!(v[1].0, [13.0, 16.0, 19.0, 22.0, 25.0, 25.0, 25.0, 25.0]);
        gather_lanes(Rows::Shared(&a[..3]), 3, 4, 5, &mut v);
        assert_eq!(v[2].0, [2.0; LANES]);
        let mut out = vec![-1.0; 3 * LANES];
        gather_lanes(Rows::PerRow(&a), 3, 0, 5, &mut v);
        assert!(scatter_lanes(&v, 5, &mut out));
        assert_eq!(&out[..15], &a[..15]);
        assert!(out[15..].iter().all(|&x| x == -1.0));
        // rows longer than a block of 8 values, and not a multiple of it
        let b: Vec<f64> = (0..19 * 8).map(f64::from).collect();
        gather_lanes(Rows::PerRow(&b), 19, 0, 8, &mut v);
        let mut out = vec![0.0; 19 * 8];
        assert!(scatter_lanes(&v, 8, &mut out));
        assert_eq!(out, b);
        // a value that is not finite: reported in a written lane, not in one left out
        v[17].0[6] = f64::INFINITY;
        assert!(scatter_lanes(&v, 6, &mut out));
        assert!(!scatter_lanes(&v, 7, &mut out));
        assert_eq!(out[6 * 19 + 17], f64::INFINITY);
        // in a full group: the first and the second of a pair, and the odd last value
        for (j, l, x) in [
            (4, 0, f64::NAN),
            (9, 7, f64::NEG_INFINITY),
            (18, 3, f64::NAN),
        ] {
            gather_lanes(Rows::PerRow(&b), 19, 0, 8, &mut v);
            assert!(scatter_lanes(&v, 8, &mut out));
            v[j].0[l] = x;
            assert!(!scatter_lanes(&v, 8, &mut out), "lane {l} value {j}");
            assert_eq!(out[l * 19 + j].to_bits(), x.to_bits());
            assert_eq!(out.iter().filter(|y| !y.is_finite()).count(), 1);
        }
    }
}
