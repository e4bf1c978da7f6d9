//! The chained-form maps and the input fields `G(q)` over many configurations at once:
//! rows are taken 8 at a time into structure-of-arrays [`F64x8`] lanes (run with the
//! CPU's widest vector instructions by [`crate::simd_dispatch`]), the equations — written
//! once over [`Arith`](crate::scalar::Arith) in [`super::chained`] and [`super::constraints`] — run on the lanes
//! (vector `sin_cos`, `atan`, `sqrt`), and the finiteness of the inputs and the
//! singularity guards (`|cos th|`, `|cos phi|` against [`SINGULAR_COS`]) are checked in the
//! same pass as a lane mask. Blocks of rows run in parallel on rayon. A block with a bad lane is rescanned row by
//! row with the scalar checks, so the error names the first bad row and what was expected.
//!
//! Results equal the single-row `f64` functions bitwise where those use the same
//! operations (`sin_cos` is bitwise the scalar [`crate::fastmath::sin_cos`]), and to within
//! an ulp of `atan` where the inverse maps use [`crate::lanes::atan`] instead of libm's
//! (tests below).

use super::chained::{BicycleChained, UnicycleChained};
use super::constraints::{
    check_null_space_rows, null_space, Bicycle, NullSpace, Unicycle, SINGULAR_COS,
};
use crate::batch::{for_each_group, par_items, work};
use crate::error::{check_len, Error, Result};
use crate::lanes::{F64x8, LANES};
use crate::simd_dispatch::{self, LaneKernel};

/// Per-row inputs: a matrix `a` of `NA` columns (named `a_name` in errors) and an optional
/// second matrix `b` of `NB` columns with the same rows (`NB = 0`: none).
#[derive(Clone, Copy)]
pub struct RowInputs<'a> {
    /// Row-major `(N, NA)`.
    pub a: &'a [f64],
    /// Name of `a` in errors (`"q"`, `"z"`).
    pub a_name: &'a str,
    /// Row-major `(N, NB)` (empty when `NB = 0`).
    pub b: &'a [f64],
    /// Name of `b` in errors.
    pub b_name: &'a str,
}

#[inline(always)]
fn load<const N: usize, const F: bool>(src: &[f64]) -> [F64x8<F>; N] {
    let src = &src[..N * LANES];
    let mut x = [F64x8::splat(0.0); N];
    for r in 0..LANES {
        for j in 0..N {
            x[j].0[r] = src[r * N + j];
        }
    }
    x
}

#[inline(always)]
fn store<const N: usize, const F: bool>(x: &[F64x8<F>; N], dst: &mut [f64], rows: usize) {
    let dst = &mut dst[..N * rows];
    for r in 0..rows {
        for j in 0..N {
            dst[r * N + j] = x[j].0[r];
        }
    }
}

/// Load `k < LANES` rows, repeating the first in the unused lanes.
#[inline(always)]
fn load_tail<const N: usize, const F: bool>(src: &[f64], k: usize) -> [F64x8<F>; N] {
    let mut buf = [0.0; 8 * LANES];
    for r in 0..LANES {
        let rr = if r < k { r } else { 0 };
        buf[r * N..(r + 1) * N].copy_from_slice(&src[rr * N..(rr + 1) * N]);
    }
    load::<N, F>(&buf)
}

#[inline(always)]
fn all_finite<const N: usize, const F: bool>(x: &[F64x8<F>; N]) -> bool {
    let mut ok = true;
    for v in x {
        for l in v.0 {
            ok &= l.abs() < f64::INFINITY;
        }
    }
    ok
}

fn non_finite(name: &str, row: &[f64], r: usize) -> Result<()> {
    if let Some(x) = row.iter().find(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            arg: name.to_string(),
            got: format!("{x}"),
        }
        .at_row(r));
    }
    Ok(())
}

/// Row `r`'s outputs `o` as an error if one is not finite: its inputs are finite and away
/// from the singularities (checked first), so they are too large for the map (e.g.
/// `tan th` beyond 1e154 in the bicycle's input map).
fn overflow(inp: &RowInputs<'_>, (na, nb): (usize, usize), o: &[f64], r: usize) -> Result<()> {
    if o.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    let big = inp.a[r * na..(r + 1) * na]
        .iter()
        .chain(&inp.b[r * nb..(r + 1) * nb])
        .fold(0.0f64, |m, x| m.max(x.abs()));
    Err(Error::invalid(
        inp.a_name,
        format!(
            "the result overflows float64 (inputs up to {big:e} in magnitude are too large \
             for this map)"
        ),
    )
    .at_row(r))
}

/// The `k` rows of a lane group with a bad lane (from `row0`; lane outputs `z`), in order:
/// the first error found (non-finite input, singular configuration by `scalar`, overflowed
/// result). Cold and out of line.
#[cold]
#[inline(never)]
fn scan<const NA: usize, const NB: usize, const NO: usize, const F: bool, S>(
    inp: &RowInputs<'_>,
    scalar: &S,
    row0: usize,
    k: usize,
    z: &[F64x8<F>; NO],
) -> Result<()>
where
    S: Fn(&[f64], &[f64]) -> Result<()>,
{
    for j in 0..k {
        let r = row0 + j;
        let ar = &inp.a[r * NA..(r + 1) * NA];
        let br = &inp.b[r * NB..(r + 1) * NB];
        non_finite(inp.a_name, ar, r)?;
        non_finite(inp.b_name, br, r)?;
        scalar(ar, br).map_err(|e| e.at_row(r))?;
        let orow: [f64; NO] = std::array::from_fn(|c| z[c].0[j]);
        overflow(inp, (NA, NB), &orow, r)?;
    }
    Ok(())
}

/// A map over lanes for [`map_lanes`]: `NO` outputs and `NG` guard values per lane from
/// `NA` and `NB` inputs, in any fusion mode of the lanes (written with `lane_map!`).
pub trait LaneMap<const NA: usize, const NB: usize, const NO: usize, const NG: usize>:
    Sync
{
    /// The map on one group of lanes: writes `out`, returns the guards.
    fn eval<const F: bool>(
        &self,
        a: &[F64x8<F>; NA],
        b: &[F64x8<F>; NB],
        out: &mut [F64x8<F>; NO],
    ) -> [F64x8<F>; NG];
}

/// A [`LaneMap`] written as a closure over lanes of every fusion mode:
/// `lane_map!(NA, NB, NO, NG, [name: Type, ...], |a, b, out| { ...; guards })`, where the
/// bracket lists the references it captures (the closure body sees them by name, `&Type`).
macro_rules! lane_map {
    ($na:literal, $nb:literal, $no:literal, $ng:literal, [$($cap:ident: $ty:ty),*],
     |$a:pat, $b:pat, $o:ident| $body:block) => {{
        struct Map<'c> {
            $($cap: &'c $ty,)*
            _c: std::marker::PhantomData<&'c ()>,
        }
        impl LaneMap<$na, $nb, $no, $ng> for Map<'_> {
            #[inline(always)]
            fn eval<const F: bool>(
                &self,
                $a: &[F64x8<F>; $na],
                $b: &[F64x8<F>; $nb],
                $o: &mut [F64x8<F>; $no],
            ) -> [F64x8<F>; $ng] {
                $(let $cap = self.$cap;)*
                $body
            }
        }
        Map {
            $($cap,)*
            _c: std::marker::PhantomData,
        }
    }};
}

/// Apply the lane map `kern` to every row of `inp`, writing `NO` values per row into
/// `out`. `kern` returns `NG` guard values per lane that must satisfy
/// `|g| >= SINGULAR_COS`; `scalar(a_row, b_row)` gives the error of a bad row.
pub fn map_lanes<const NA: usize, const NB: usize, const NO: usize, const NG: usize, K, S>(
    inp: RowInputs<'_>,
    out: &mut [f64],
    kern: K,
    scalar: S,
) -> Result<()>
where
    K: LaneMap<NA, NB, NO, NG>,
    S: Fn(&[f64], &[f64]) -> Result<()> + Sync,
{
    let n = out.len() / NO;
    debug_assert!(inp.a.len() == n * NA && inp.b.len() == n * NB && NA * LANES <= 64);
    // SIMD dispatch: each task runs with the CPU's widest vector instructions (the group
    // kernel and `kern` are inlined into `simd_dispatch::run_lanes`'s variants).
    for_each_group(
        &work::NONHOLONOMIC,
        n,
        out,
        NO,
        LANES,
        || (),
        |_, row, o| {
            simd_dispatch::run_lanes(MapGroup::<NA, NB, NO, NG, K, S> {
                inp: &inp,
                kern: &kern,
                scalar: &scalar,
                row,
                out: o,
            })
        },
    )
}

/// One group of up to 8 rows of [`map_lanes`] (its lane kernel), from row `row`.
struct MapGroup<'a, const NA: usize, const NB: usize, const NO: usize, const NG: usize, K, S> {
    inp: &'a RowInputs<'a>,
    kern: &'a K,
    scalar: &'a S,
    row: usize,
    out: &'a mut [f64],
}

impl<const NA: usize, const NB: usize, const NO: usize, const NG: usize, K, S> LaneKernel
    for MapGroup<'_, NA, NB, NO, NG, K, S>
where
    K: LaneMap<NA, NB, NO, NG>,
    S: Fn(&[f64], &[f64]) -> Result<()>,
{
    type Output = Result<()>;
    #[inline(always)]
    fn run<const F: bool>(self) -> Result<()> {
        let MapGroup {
            inp,
            kern,
            scalar,
            row,
            out: o,
        } = self;
        let k = o.len() / NO;
        let (x, y) = if k == LANES {
            (
                load::<NA, F>(&inp.a[row * NA..]),
                load::<NB, F>(&inp.b[row * NB..]),
            )
        } else {
            (
                load_tail::<NA, F>(&inp.a[row * NA..], k),
                load_tail::<NB, F>(&inp.b[row * NB..], k),
            )
        };
        let mut z = [F64x8::<F>::splat(0.0); NO];
        let g = kern.eval(&x, &y, &mut z);
        let mut ok = all_finite(&x) & all_finite(&y) & all_finite(&z);
        for v in &g {
            for l in v.0 {
                ok &= l.abs() >= SINGULAR_COS;
            }
        }
        if !ok {
            scan::<NA, NB, NO, F, _>(inp, scalar, row, k, &z)?;
        }
        store(&z, o, k);
        Ok(())
    }
}

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    v[..N].try_into().expect("row length")
}

/// Which chained-form operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainedOp {
    /// `z = T(q)`.
    To,
    /// `q = T^{-1}(z)`.
    From,
    /// `v` from `(q, u)`.
    InputsTo,
    /// `u` from `(z, v)`.
    InputsFrom,
}

/// The unicycle transform over rows: `a` is `(N, 3)`, `b` `(N, 2)` for the input maps.
pub fn unicycle_chained_rows(op: ChainedOp, inp: RowInputs<'_>, out: &mut [f64]) -> Result<()> {
    use super::chained::ChainedMap;
    let u = UnicycleChained;
    let none = |_: &[f64], _: &[f64]| Ok(());
    match op {
        ChainedOp::To => map_lanes::<3, 0, 3, 0, _, _>(
            inp,
            out,
            lane_map!(3, 0, 3, 0, [], |q, _, z| {
                *z = UnicycleChained::to_eq(q);
                []
            }),
            none,
        ),
        ChainedOp::From => map_lanes::<3, 0, 3, 0, _, _>(
            inp,
            out,
            lane_map!(3, 0, 3, 0, [], |z, _, q| {
                *q = UnicycleChained::from_eq(z);
                []
            }),
            none,
        ),
        ChainedOp::InputsTo => map_lanes::<3, 2, 2, 0, _, _>(
            inp,
            out,
            lane_map!(3, 2, 2, 0, [], |q, w, v| {
                *v = UnicycleChained::inputs_to_eq(q, w);
                []
            }),
            |a, b| u.inputs_to_chained(a, b, &mut [0.0; 2]),
        ),
        ChainedOp::InputsFrom => map_lanes::<3, 2, 2, 0, _, _>(
            inp,
            out,
            lane_map!(3, 2, 2, 0, [], |z, w, v| {
                *v = UnicycleChained::inputs_from_eq(z, w);
                []
            }),
            none,
        ),
    }
}

/// The rear-wheel-drive bicycle transform over rows: `a` is `(N, 4)`, `b` `(N, 2)`.
pub fn bicycle_chained_rows(
    bc: &BicycleChained,
    op: ChainedOp,
    inp: RowInputs<'_>,
    out: &mut [f64],
) -> Result<()> {
    use super::chained::ChainedMap;
    match op {
        ChainedOp::To => map_lanes::<4, 0, 4, 2, _, _>(
            inp,
            out,
            lane_map!(4, 0, 4, 2, [bc: BicycleChained], |q, _, z| {
                let (zz, g) = bc.to_eq(q);
                *z = zz;
                g
            }),
            |a, _| bc.to_chained(a, &mut [0.0; 4]),
        ),
        ChainedOp::From => map_lanes::<4, 0, 4, 0, _, _>(
            inp,
            out,
            lane_map!(4, 0, 4, 0, [bc: BicycleChained], |z, _, q| {
                *q = bc.from_eq(z);
                []
            }),
            |_, _| Ok(()),
        ),
        ChainedOp::InputsTo => map_lanes::<4, 2, 2, 2, _, _>(
            inp,
            out,
            lane_map!(4, 2, 2, 2, [bc: BicycleChained], |q, u, v| {
                let (vv, g) = bc.inputs_to_eq(q, u);
                *v = vv;
                g
            }),
            |a, b| bc.inputs_to_chained(a, b, &mut [0.0; 2]),
        ),
        ChainedOp::InputsFrom => map_lanes::<4, 2, 2, 0, _, _>(
            inp,
            out,
            lane_map!(4, 2, 2, 0, [bc: BicycleChained], |z, v, u| {
                *u = bc.inputs_from_eq(z, v);
                []
            }),
            |_, _| Ok(()),
        ),
    }
}

/// `G(q)` of the unicycle over rows: `q` `(N, 3)`, `out` `(N, 3, 2)`.
pub fn unicycle_g_rows(q: &[f64], out: &mut [f64]) -> Result<()> {
    let inp = RowInputs {
        a: q,
        a_name: "q",
        b: &[],
        b_name: "",
    };
    map_lanes::<3, 0, 6, 0, _, _>(
        inp,
        out,
        lane_map!(3, 0, 6, 0, [], |q, _, g| {
            *g = Unicycle::g_eq(q);
            []
        }),
        |_, _| Ok(()),
    )
}

/// `G(q)` of the bicycle over rows: `q` `(N, 4)`, `out` `(N, 4, 2)`.
pub fn bicycle_g_rows(b: &Bicycle, q: &[f64], out: &mut [f64]) -> Result<()> {
    let inp = RowInputs {
        a: q,
        a_name: "q",
        b: &[],
        b_name: "",
    };
    map_lanes::<4, 0, 8, 1, _, _>(
        inp,
        out,
        lane_map!(4, 0, 8, 1, [b: Bicycle], |q, _, g| {
            let (gg, guard) = b.g_eq(q);
            *g = gg;
            [guard]
        }),
        |a, _| b.g(&arr::<4>(a), &mut [0.0; 8]),
    )
}

/// [`null_space`] of each of `count` matrices `n x k` (row-major, one after the other), in
/// parallel. Their numerical ranks must agree, so that the bases stack to
/// `count x n x (n - rank)`; otherwise the error names the first matrix whose rank differs
/// from that of matrix 0.
pub fn null_space_batch(
    a: &[f64],
    count: usize,
    n: usize,
    k: usize,
    tol: Option<f64>,
) -> Result<Vec<NullSpace>> {
    if n == 0 || k == 0 {
        return Err(Error::shape(
            "A",
            "shape (N, n, k) with n, k >= 1",
            format!("({count}, {n}, {k})"),
        ));
    }
    check_len("A", a, count * n * k)?;
    check_null_space_rows(n)?;
    let mut slots: Vec<Option<NullSpace>> = (0..count).map(|_| None).collect();
    let tasks: Vec<_> = a.chunks(n * k).zip(slots.iter_mut()).collect();
    par_items(tasks, &|j, (m, slot)| {
        *slot = Some(null_space(m, n, k, tol).map_err(|e| e.at_matrix(j))?);
        Ok(())
    })?;
    let all: Vec<NullSpace> = slots.into_iter().flatten().collect();
    if let Some(r0) = all.first().map(|x| x.rank) {
        if let Some((j, o)) = all.iter().enumerate().find(|(_, x)| x.rank != r0) {
            return Err(Error::invalid(
                "A",
                format!(
                    "the matrices of the batch have different numerical ranks: matrix 0 has \
                     rank {r0}, matrix {j} rank {} (singular values {:?}, tol {:.3e}); their \
                     null spaces do not stack",
                    o.rank, o.singular_values, o.tol
                ),
            ));
        }
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    /// Rows per parallel task.
    const BLOCK: usize = work::NONHOLONOMIC.chunk;
    use super::*;
    use crate::nonholonomic::chained::ChainedMap;
    use crate::nonholonomic::Drive;
    use crate::testing::Lcg;

    fn rows(a: &[f64], b: &[f64]) -> RowInputs<'static> {
        RowInputs {
            a: Box::leak(a.to_vec().into_boxed_slice()),
            a_name: "q",
            b: Box::leak(b.to_vec().into_boxed_slice()),
            b_name: "u",
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300) || a == b
    }

    /// Every batched operation against the single-row `f64` function, row by row, on
    /// random configurations with a row count that leaves a partial lane group and spans
    /// several parallel blocks: bitwise for the forward maps and `G` (same `sin_cos`), to
    /// 4e-16 relative where `atan` (lanes vs libm) enters; to 1e-12 relative where the
    /// process's SIMD level fuses the multiply-adds.
    #[test]
    fn lanes_equal_single_rows() {
        let mut rng = Lcg(3);
        let n = 2 * BLOCK + 13;
        let bc = BicycleChained::new(2.3).unwrap();
        let q4: Vec<f64> = (0..n)
            .flat_map(|_| {
                [
                    rng.uniform(-5.0, 5.0),
                    rng.uniform(-5.0, 5.0),
                    rng.uniform(-1.5, 1.5),
                    rng.uniform(-1.5, 1.5),
                ]
            })
            .collect();
        let q3: Vec<f64> = (0..n)
            .flat_map(|_| {
                [
                    rng.uniform(-5.0, 5.0),
                    rng.uniform(-5.0, 5.0),
                    rng.uniform(-9.0, 9.0),
                ]
            })
            .collect();
        let u: Vec<f64> = (0..2 * n).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let mut z4 = vec![0.0; 4 * n];
        bicycle_chained_rows(&bc, ChainedOp::To, rows(&q4, &[]), &mut z4).unwrap();
        let mut z3 = vec![0.0; 3 * n];
        unicycle_chained_rows(ChainedOp::To, rows(&q3, &[]), &mut z3).unwrap();
        // Where the level fuses the multiply-adds: to rounding (crate::simd_dispatch).
        let fused = crate::testing::lanes_fused();
        let check = |got: &[f64], want: &[f64], tol: f64, what: &str| {
            let tol = if fused { 1e-12 } else { tol };
            for (i, (g, w)) in got.iter().zip(want).enumerate() {
                assert!(close(*g, *w, tol), "{what} [{i}]: {g:e} vs {w:e}");
            }
        };
        for (op, tol) in [
            (ChainedOp::To, 0.0),
            (ChainedOp::From, 4e-16),
            (ChainedOp::InputsTo, 0.0),
            (ChainedOp::InputsFrom, 4e-16),
        ] {
            let (a4, a3) = match op {
                ChainedOp::To | ChainedOp::InputsTo => (&q4, &q3),
                _ => (&z4, &z3),
            };
            let b: &[f64] = if matches!(op, ChainedOp::To | ChainedOp::From) {
                &[]
            } else {
                &u
            };
            let no = if b.is_empty() { 4 } else { 2 };
            let mut got = vec![0.0; no * n];
            bicycle_chained_rows(&bc, op, rows(a4, b), &mut got).unwrap();
            let mut want = vec![0.0; no * n];
            for r in 0..n {
                let (a, o) = (&a4[4 * r..4 * r + 4], &mut want[no * r..no * (r + 1)]);
                match op {
                    ChainedOp::To => bc.to_chained(a, o),
                    ChainedOp::From => bc.from_chained(a, o),
                    ChainedOp::InputsTo => bc.inputs_to_chained(a, &u[2 * r..2 * r + 2], o),
                    ChainedOp::InputsFrom => bc.inputs_from_chained(a, &u[2 * r..2 * r + 2], o),
                }
                .unwrap();
            }
            check(&got, &want, tol, &format!("bicycle {op:?}"));
            let no = if b.is_empty() { 3 } else { 2 };
            let mut got = vec![0.0; no * n];
            unicycle_chained_rows(op, rows(a3, b), &mut got).unwrap();
            let mut want = vec![0.0; no * n];
            let uc = UnicycleChained;
            for r in 0..n {
                let (a, o) = (&a3[3 * r..3 * r + 3], &mut want[no * r..no * (r + 1)]);
                match op {
                    ChainedOp::To => uc.to_chained(a, o),
                    ChainedOp::From => uc.from_chained(a, o),
                    ChainedOp::InputsTo => uc.inputs_to_chained(a, &u[2 * r..2 * r + 2], o),
                    ChainedOp::InputsFrom => uc.inputs_from_chained(a, &u[2 * r..2 * r + 2], o),
                }
                .unwrap();
            }
            check(&got, &want, 0.0, &format!("unicycle {op:?}"));
        }
        for drive in [Drive::Front, Drive::Rear] {
            let bike = Bicycle::new(2.3, drive).unwrap();
            let mut got = vec![0.0; 8 * n];
            bicycle_g_rows(&bike, &q4, &mut got).unwrap();
            let mut want = vec![0.0; 8 * n];
            for r in 0..n {
                bike.g(&q4[4 * r..4 * r + 4], &mut want[8 * r..8 * r + 8])
                    .unwrap();
            }
            check(&got, &want, 0.0, "bicycle G");
        }
        let mut got = vec![0.0; 6 * n];
        unicycle_g_rows(&q3, &mut got).unwrap();
        let mut want = vec![0.0; 6 * n];
        for r in 0..n {
            Unicycle
                .g(&q3[3 * r..3 * r + 3], &mut want[6 * r..6 * r + 6])
                .unwrap();
        }
        check(&got, &want, 0.0, "unicycle G");
    }

    /// A bad row anywhere (in a full lane group, in the tail, in a later block) is
    /// reported with its row and what was expected; the first bad row wins.
    #[test]
    fn bad_rows_are_named() {
        let n = BLOCK + 21;
        let bc = BicycleChained::new(2.0).unwrap();
        let base: Vec<f64> = (0..n).flat_map(|i| [i as f64, 1.0, 0.1, 0.2]).collect();
        let mut out = vec![0.0; 4 * n];
        for (row, col, val, want) in [
            (5, 2, std::f64::consts::FRAC_PI_2, "th = ±pi/2"),
            (n - 1, 3, -std::f64::consts::FRAC_PI_2, "phi"),
            (BLOCK + 3, 0, f64::NAN, "q: expected finite values, got NaN"),
            (17, 1, f64::INFINITY, "expected finite values, got inf"),
        ] {
            let mut q = base.clone();
            q[4 * row + col] = val;
            let e = bicycle_chained_rows(&bc, ChainedOp::To, rows(&q, &[]), &mut out)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want) && e.contains(&format!("row {row}")), "{e}");
            let bike = Bicycle::new(2.0, Drive::Rear).unwrap();
            let r = bicycle_g_rows(&bike, &q, &mut vec![0.0; 8 * n]);
            assert_eq!(r.is_err(), col != 2, "{r:?}");
        }
        // Two bad rows: the first is named.
        let mut q = base.clone();
        q[4 * (BLOCK + 2) + 2] = std::f64::consts::FRAC_PI_2;
        q[4 * 40 + 1] = f64::NAN;
        let e = bicycle_chained_rows(&bc, ChainedOp::To, rows(&q, &[]), &mut out).unwrap_err();
        assert!(e.to_string().contains("row 40"), "{e}");
        // The second argument is checked too.
        let mut u = vec![0.5; 2 * n];
        u[2 * 9 + 1] = f64::NEG_INFINITY;
        let mut o2 = vec![0.0; 2 * n];
        let e = bicycle_chained_rows(&bc, ChainedOp::InputsTo, rows(&base, &u), &mut o2)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("u: expected finite values") && e.contains("row 9"),
            "{e}"
        );
    }

    /// Finite inputs whose result overflows (`tan th = z3` near 1e200: `sqrt(1 + z3^2)`)
    /// are an error naming the row, never an `inf` or `NaN` in the output.
    #[test]
    fn overflowing_results_are_errors() {
        let bc = BicycleChained::new(1.0).unwrap();
        let mut z = [0.1, 0.2, 0.3, 0.4].repeat(11);
        z[4 * 9 + 2] = 1e200;
        let v = vec![1.0; 2 * 11];
        let mut u = vec![0.0; 2 * 11];
        let e = bicycle_chained_rows(&bc, ChainedOp::InputsFrom, inp_of(&z, &v), &mut u)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("z: row 9: the result overflows") && e.contains("1e200"),
            "{e}"
        );
        // an overflow before a non-finite input in the same group: the first row wins
        let mut z2 = z.clone();
        z2[4 * 10] = f64::NAN;
        let e = bicycle_chained_rows(&bc, ChainedOp::InputsFrom, inp_of(&z2, &v), &mut u)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("z: row 9: the result overflows"), "{e}");
        z2[4 * 8] = f64::NAN;
        let e = bicycle_chained_rows(&bc, ChainedOp::InputsFrom, inp_of(&z2, &v), &mut u)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("z: expected finite values") && e.contains("row 8"),
            "{e}"
        );
        z[4 * 9 + 2] = 1e100; // large but representable: fine
        bicycle_chained_rows(&bc, ChainedOp::InputsFrom, inp_of(&z, &v), &mut u).unwrap();
        assert!(u.iter().all(|x| x.is_finite()));
    }

    fn inp_of<'a>(a: &'a [f64], b: &'a [f64]) -> RowInputs<'a> {
        RowInputs {
            a,
            a_name: "z",
            b,
            b_name: "v",
        }
    }
}
