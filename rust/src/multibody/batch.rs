//! Batched forms of the algorithms over `(N, n)` row-major arrays, on the one batch layer
//! ([`crate::batch`]): every input is a [`Rows`] (a full batch of `N * len` values, or one
//! row of `len` values shared by every row of the batch), the rows run on the shared
//! driver with the thresholds of [`work::MULTIBODY`], one workspace per task (never per
//! row; the lane workspaces are kept by the pool's threads between calls,
//! [`crate::threads::Cached`]), and an error of a row names it (`row k of the batch`,
//! [`crate::Error::at_batch_row`]).
//!
//! RNEA, gravity, nonlinear effects, ABA and the derivatives of RNEA and ABA run 8 rows
//! per vector: each group of
//! [`LANES`] rows is transposed into structure-of-arrays form ([`batch::gather_lanes`]:
//! one [`F64x8`] per scalar, lane `l` = row `k0 + l`) and runs the one generic
//! implementation over `F64x8` on the model cast to lanes (see [`super::num`]: a lane
//! equals its single row bit for bit), compiled for the CPU's widest vector instructions
//! ([`crate::simd_dispatch`], one dispatch per group). A group whose lanes fail (a singular joint, a zero
//! quaternion, NaN) is redone row by row over `f64`, which reports the error of a single
//! call with the row named. These batches check their result: a value that is not finite
//! (from finite inputs: an overflow) is [`crate::Error::NonFinite`] named after the
//! algorithm's Python method (`"rnea: expected finite values, got inf at flat index ..."`),
//! as [`crate::validate::check_result`] reports it.

use super::aba::{aba_flat, aba_kernel};
use super::coriolis::coriolis_matrix;
use super::crba::crba;
use super::data::Data;
use super::derivatives::{
    aba_derivatives_flat, aba_derivatives_kernel, rnea_derivatives_flat, rnea_derivatives_kernel,
    DerivativesData, Zero,
};
use super::energy::{kinetic_energy, potential_energy};
use super::kinematics::frame_poses;
use super::model::Model;
use super::rnea::{
    check_dynamics, gravity, nonlinear_effects, rnea_flat, rnea_kernel, unpack_fext,
};
use crate::batch::{self, work, Rows};
use crate::error::Result;
use crate::lanes::{F64x8, LANES};
use crate::simd_dispatch::{self, LaneKernel};
use crate::threads::Cached;
use crate::validate::check_result_from;

type L = F64x8;

/// The input `a` of a batch of `n` rows of `len` values ([`Rows::infer`]), its length
/// checked (its values are checked by the algorithm, per row).
fn rows<'a>(name: &str, a: &'a [f64], n: usize, len: usize) -> Result<Rows<'a>> {
    let r = Rows::infer(a, len);
    r.check_shape(name, n, len, || format!("({len},)"))?;
    Ok(r)
}

/// The algorithm of a lane group: RNEA, gravity (RNEA at `v = a = 0`), nonlinear effects
/// (RNEA at `a = 0`), ABA, or the derivatives of RNEA or ABA (a result row of three
/// `nv x nv` blocks). Inputs `[q, v, a | tau, f_ext]` as far as the algorithm takes them.
#[derive(Clone, Copy)]
enum LaneAlg {
    Rnea,
    Gravity,
    NonlinearEffects,
    Aba,
    RneaDerivatives,
    AbaDerivatives,
}

impl LaneAlg {
    /// The name of the result in its error (the Python method's name): a non-finite
    /// result from finite inputs is `"{name}: expected finite values, got ..."`.
    fn result_name(self) -> &'static str {
        match self {
            LaneAlg::Rnea => "rnea",
            LaneAlg::Gravity => "gravity",
            LaneAlg::NonlinearEffects => "nonlinear_effects",
            LaneAlg::Aba => "forward_dynamics",
            LaneAlg::RneaDerivatives => "rnea_derivatives",
            LaneAlg::AbaDerivatives => "aba_derivatives",
        }
    }
}

/// One group of [`LANES`] rows, run through [`simd_dispatch::run_lanes`]: one out-of-line
/// dispatch per group, the algorithm's always-inlined kernel compiled into each level's
/// clone. Unfused at every level (the fusion mode is not used): the wide clones only widen
/// the vectors, so a lane still equals its row computed over `f64` bit for bit.
struct LaneGroup<'a> {
    alg: LaneAlg,
    model: &'a Model<L>,
    ws: &'a mut DerivativesData<L>,
    ins: &'a [Vec<L>],
    out: &'a mut [L],
}

impl LaneKernel for LaneGroup<'_> {
    type Output = Result<()>;
    #[inline(always)]
    fn run<const F: bool>(self) -> Result<()> {
        let LaneGroup {
            alg,
            model: m,
            ws,
            ins: s,
            out: o,
        } = self;
        let mut buf = std::mem::take(&mut ws.fext);
        let fe = match s.get(3) {
            Some(flat) => {
                unpack_fext(flat, &mut buf);
                Some(&buf[..])
            }
            None => None,
        };
        let n_fext = fe.map(<[_]>::len);
        let res = match alg {
            LaneAlg::RneaDerivatives | LaneAlg::AbaDerivatives => {
                // the shapes hold by construction; the values are checked here
                let nn = m.nv() * m.nv();
                let (d0, rest) = o.split_at_mut(nn);
                let (d1, d2) = rest.split_at_mut(nn);
                match m.check_config("q", &s[0]) {
                    Err(e) => Err(e),
                    Ok(()) if matches!(alg, LaneAlg::AbaDerivatives) => {
                        aba_derivatives_kernel(m, ws, &s[0], &s[1], &s[2], fe, d0, d1, d2)
                    }
                    Ok(()) => {
                        // the buffer is zero where the tree's sparsity puts zeros (made
                        // zero once per task; every group writes the same entries)
                        rnea_derivatives_kernel(
                            m,
                            ws,
                            &s[0],
                            &s[1],
                            &s[2],
                            fe,
                            Zero::None,
                            d0,
                            d1,
                            d2,
                        );
                        Ok(())
                    }
                }
            }
            _ => dynamics(alg, m, &mut ws.data, s, fe, n_fext, o),
        };
        ws.fext = buf;
        res
    }
}

/// RNEA, gravity, nonlinear effects or ABA of a lane group (see [`LaneGroup`]).
#[inline(always)]
fn dynamics(
    alg: LaneAlg,
    m: &Model<L>,
    d: &mut Data<L>,
    s: &[Vec<L>],
    fe: Option<&[super::spatial::Force<L>]>,
    n_fext: Option<usize>,
    o: &mut [L],
) -> Result<()> {
    {
        let z = std::mem::take(&mut d.zeros);
        let (v, x) = match alg {
            LaneAlg::Gravity => (&z[..], &z[..]),
            LaneAlg::NonlinearEffects => (&s[1][..], &z[..]),
            _ => (&s[1][..], &s[2][..]),
        };
        // No closures here (`map`, `and_then`): a closure is a function of its own, not
        // inlined into the dispatch clone, and would run the kernel at the baseline level.
        let res = match alg {
            LaneAlg::Aba => match check_dynamics(m, d, &s[0], v, ("tau", x), ("a", o), n_fext) {
                Ok(()) => aba_kernel(m, d, &s[0], v, x, fe, o),
                Err(e) => Err(e),
            },
            _ => match check_dynamics(m, d, &s[0], v, ("a", x), ("tau", o), n_fext) {
                Ok(()) => {
                    rnea_kernel(m, d, &s[0], v, x, fe, true, o);
                    Ok(())
                }
                Err(e) => Err(e),
            },
        };
        d.zeros = z;
        res
    }
}

/// The same algorithm over `f64` on rows: `(model, workspace, inputs, out)`.
type RowFn<'a> =
    dyn Fn(&Model<f64>, &mut Workspace, &[&[f64]], &mut [f64]) -> Result<()> + Sync + 'a;

/// The workspace of one task: the lanes' (the derivatives' workspace holds the
/// algorithms' [`Data`]) and, made on a group's failure, the rows'. Kept by the pool's
/// threads between calls ([`Cached`], refitted to the model of each call).
struct LaneWs {
    dl: DerivativesData<L>,
    d: Option<Workspace>,
    ins: Vec<Vec<L>>,
    out: Vec<L>,
}

#[cfg(test)]
thread_local! {
    /// The lane workspaces this thread made so far (tests: a kept one is not made again).
    pub(super) static LANE_WS_MADE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

impl LaneWs {
    /// This thread's lane workspace for `ml`: the kept one when it has the model's sizes
    /// (its tree refitted: [`DerivativesData::refit`]), else a new one. Nothing of an
    /// earlier call is read: the kernels write what they read, the result buffer is made
    /// zero again (the RNEA derivatives leave the tree's zeros alone), the rows'
    /// workspace is made anew when needed.
    fn take(ml: &Model<L>, n_ins: usize) -> Cached<LaneWs> {
        // kept per size, so that batches of robots of other sizes do not drop it
        let key = (ml.nb() as u64) << 42 ^ (ml.nv() as u64) << 21 ^ ml.frames().len() as u64;
        let mut w = Cached::take_or(key, || {
            #[cfg(test)]
            LANE_WS_MADE.with(|c| c.set(c.get() + 1));
            LaneWs {
                dl: DerivativesData::new(ml),
                d: None,
                ins: vec![],
                out: vec![],
            }
        });
        if !w.dl.refit(ml) {
            #[cfg(test)]
            LANE_WS_MADE.with(|c| c.set(c.get() + 1));
            w.dl = DerivativesData::new(ml);
        }
        w.d = None;
        w.ins.resize_with(n_ins, Vec::new);
        w.out.clear();
        w
    }
}

/// Run `alg` on `n` rows 8 per vector: `ins` are `(name, values, row length)` (each a
/// batch or one shared row), `out` has rows of `out_len`. A failing group is redone by
/// `row_fn` row by row (its error names the row).
fn lanes_batch(
    model: &Model<f64>,
    n: usize,
    ins: &[(&str, &[f64], usize)],
    out: &mut [f64],
    out_len: usize,
    alg: LaneAlg,
    row_fn: &RowFn<'_>,
) -> Result<()> {
    let mut rs: [(Rows, usize); 4] = [(Rows::Shared(&[]), 0); 4];
    for (j, &(name, src, len)) in ins.iter().enumerate() {
        rs[j] = (rows(name, src, n, len)?, len);
    }
    let rs = &rs[..ins.len()];
    let ml: Model<L> = model.cast();
    batch::for_each_group(
        &work::MULTIBODY,
        n,
        out,
        out_len,
        LANES,
        || LaneWs::take(&ml, rs.len()),
        |w, k0, o| {
            let w = &mut **w;
            let cnt = o.len() / out_len;
            for (dst, &(src, len)) in w.ins.iter_mut().zip(rs) {
                batch::gather_lanes(src, len, k0, cnt, dst);
            }
            // every kernel writes its whole result: the buffer is made (zero) once per
            // task, by `LaneWs::take`
            w.out.resize(out_len, L::splat(0.0));
            let group = LaneGroup {
                alg,
                model: &ml,
                ws: &mut w.dl,
                ins: &w.ins,
                out: &mut w.out,
            };
            if simd_dispatch::run_lanes(group).is_ok() {
                if batch::scatter_lanes(&w.out, cnt, o) {
                    return Ok(());
                }
            } else {
                let d = w.d.get_or_insert_with(|| Workspace::new(model));
                for (j, r) in o.chunks_mut(out_len).enumerate() {
                    let k = k0 + j;
                    let mut one: [&[f64]; 4] = [&[]; 4];
                    for (t, &(src, len)) in rs.iter().enumerate() {
                        one[t] = src.row(k, len);
                    }
                    row_fn(model, d, &one[..rs.len()], r).map_err(|e| e.at_batch_row(k))?;
                }
            }
            // the group's rows, while they are in the cache (a separate pass over a long
            // result would read it back from memory); the scatter checked the lanes'
            check_result_from(alg.result_name(), o, k0 * out_len)
        },
    )
}

/// `tau` for `N` rows of `(q, v, a)` and optional `f_ext` (`(N, nb, 6)` or `(nb, 6)`).
pub fn rnea_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    f_ext: Option<&[f64]>,
    tau: &mut [f64],
) -> Result<()> {
    let (nq, nv, nb) = (model.nq(), model.nv(), model.nb());
    let mut ins = vec![("q", q, nq), ("v", v, nv), ("a", a, nv)];
    if let Some(fe) = f_ext {
        ins.push(("f_ext", fe, 6 * nb));
    }
    lanes_batch(model, n, &ins, tau, nv, LaneAlg::Rnea, &|m, d, s, o| {
        rnea_flat(m, &mut d.data, s[0], s[1], s[2], s.get(3).copied(), o)
    })
}

/// `g(q)` for `N` rows.
pub fn gravity_batch(model: &Model<f64>, n: usize, q: &[f64], tau: &mut [f64]) -> Result<()> {
    lanes_batch(
        model,
        n,
        &[("q", q, model.nq())],
        tau,
        model.nv(),
        LaneAlg::Gravity,
        &|m, d, s, o| gravity(m, &mut d.data, s[0], o),
    )
}

/// `C(q, v) v + g(q)` for `N` rows.
pub fn nonlinear_effects_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    let (nq, nv) = (model.nq(), model.nv());
    lanes_batch(
        model,
        n,
        &[("q", q, nq), ("v", v, nv)],
        tau,
        nv,
        LaneAlg::NonlinearEffects,
        &|m, d, s, o| nonlinear_effects(m, &mut d.data, s[0], s[1], o),
    )
}

/// The acceleration for `N` rows of `(q, v, tau)` and optional `f_ext`.
pub fn aba_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    f_ext: Option<&[f64]>,
    a: &mut [f64],
) -> Result<()> {
    let (nq, nv, nb) = (model.nq(), model.nv(), model.nb());
    let mut ins = vec![("q", q, nq), ("v", v, nv), ("tau", tau, nv)];
    if let Some(fe) = f_ext {
        ins.push(("f_ext", fe, 6 * nb));
    }
    lanes_batch(model, n, &ins, a, nv, LaneAlg::Aba, &|m, d, s, o| {
        aba_flat(m, &mut d.data, s[0], s[1], s[2], s.get(3).copied(), o)
    })
}

/// A derivatives kernel on one row ([`rnea_derivatives_flat`], [`aba_derivatives_flat`]):
/// `(q, v, a | tau, f_ext, three nv x nv blocks)`.
pub type DerivativesRow = fn(
    &Model<f64>,
    &mut DerivativesData<f64>,
    &[f64],
    &[f64],
    &[f64],
    Option<&[f64]>,
    &mut [f64],
    &mut [f64],
    &mut [f64],
) -> Result<()>;

/// The derivatives of RNEA or ABA for `N` rows, 8 per vector: out `(N, 3, nv, nv)`.
#[allow(clippy::too_many_arguments)]
fn derivatives_batch(
    model: &Model<f64>,
    n: usize,
    (x_name, q, v, x): (&str, &[f64], &[f64], &[f64]),
    f_ext: Option<&[f64]>,
    out: &mut [f64],
    alg: LaneAlg,
    row: DerivativesRow,
) -> Result<()> {
    let (nq, nv, nb) = (model.nq(), model.nv(), model.nb());
    let mut ins = vec![("q", q, nq), ("v", v, nv), (x_name, x, nv)];
    if let Some(fe) = f_ext {
        ins.push(("f_ext", fe, 6 * nb));
    }
    let nn = nv * nv;
    lanes_batch(model, n, &ins, out, 3 * nn, alg, &|m, w, s, o| {
        let (d0, rest) = o.split_at_mut(nn);
        let (d1, d2) = rest.split_at_mut(nn);
        let ws = w.derivatives(m);
        row(m, ws, s[0], s[1], s[2], s.get(3).copied(), d0, d1, d2)
    })
}

/// `[dtau/dq, dtau/dv, M]` for `N` rows of `(q, v, a)` and optional `f_ext` (rows of
/// `6 nb` values, `(N, 6 nb)` or one shared row): out `(N, 3, nv, nv)`, each row equal to
/// [`super::derivatives::rnea_derivatives_flat`].
pub fn rnea_derivatives_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    f_ext: Option<&[f64]>,
    out: &mut [f64],
) -> Result<()> {
    derivatives_batch(
        model,
        n,
        ("a", q, v, a),
        f_ext,
        out,
        LaneAlg::RneaDerivatives,
        rnea_derivatives_flat,
    )
}

/// `[da/dq, da/dv, M^-1]` for `N` rows of `(q, v, tau)` and optional `f_ext` (as
/// [`rnea_derivatives_batch`]): out `(N, 3, nv, nv)`, each row equal to
/// [`super::derivatives::aba_derivatives_flat`].
pub fn aba_derivatives_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    f_ext: Option<&[f64]>,
    out: &mut [f64],
) -> Result<()> {
    derivatives_batch(
        model,
        n,
        ("tau", q, v, tau),
        f_ext,
        out,
        LaneAlg::AbaDerivatives,
        aba_derivatives_flat,
    )
}

/// The workspace of one thread: the algorithms' [`Data`] and, made on first use, the
/// derivatives' [`DerivativesData`].
#[derive(Clone, Debug)]
pub struct Workspace {
    /// The algorithms' workspace.
    pub data: Data<f64>,
    deriv: Option<Box<DerivativesData>>,
}

impl Workspace {
    /// A workspace for `model`.
    pub fn new(model: &Model<f64>) -> Self {
        Self {
            data: Data::new(model),
            deriv: None,
        }
    }
    /// The derivatives' workspace (made on the first call).
    pub fn derivatives(&mut self, model: &Model<f64>) -> &mut DerivativesData {
        self.deriv
            .get_or_insert_with(|| Box::new(DerivativesData::new(model)))
    }
}

/// Run `f(workspace, rows, out_row)` for every row of a batch on the shared driver (one
/// [`Workspace`] per task): `ins` are `(name, values, row length)` (each a batch of `n`
/// rows or one shared row), `out` has rows of `out_len`. Errors name the row.
pub fn map_rows<F>(
    model: &Model<f64>,
    n: usize,
    ins: &[(&str, &[f64], usize)],
    out: &mut [f64],
    out_len: usize,
    f: F,
) -> Result<()>
where
    F: Fn(&mut Workspace, &[&[f64]], &mut [f64]) -> Result<()> + Sync + Send,
{
    let mut rs: [(Rows, usize); 4] = [(Rows::Shared(&[]), 0); 4];
    for (j, &(name, src, len)) in ins.iter().enumerate() {
        rs[j] = (rows(name, src, n, len)?, len);
    }
    let rs = &rs[..ins.len()];
    let make = || Workspace::new(model);
    batch::for_each_group(&work::MULTIBODY, n, out, out_len, 1, make, |w, k, o| {
        let mut one: [&[f64]; 4] = [&[]; 4];
        for (t, &(src, len)) in rs.iter().enumerate() {
            one[t] = src.row(k, len);
        }
        f(w, &one[..rs.len()], o).map_err(|e| e.at_batch_row(k))
    })
}

/// `M(q)` for `N` rows, out `(N, nv, nv)`.
pub fn mass_matrix_batch(model: &Model<f64>, n: usize, q: &[f64], m: &mut [f64]) -> Result<()> {
    let nv = model.nv();
    map_rows(model, n, &[("q", q, model.nq())], m, nv * nv, |w, s, o| {
        crba(model, &mut w.data, s[0], o)
    })
}

/// `C(q, v)` for `N` rows, out `(N, nv, nv)`.
pub fn coriolis_matrix_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    c: &mut [f64],
) -> Result<()> {
    let nv = model.nv();
    map_rows(
        model,
        n,
        &[("q", q, model.nq()), ("v", v, nv)],
        c,
        nv * nv,
        |w, s, o| coriolis_matrix(model, &mut w.data, s[0], s[1], o),
    )
}

/// Frame poses for `N` rows, out `(N, n_frames, 4, 4)`.
pub fn forward_kinematics_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let nf = model.frames().len();
    map_rows(
        model,
        n,
        &[("q", q, model.nq())],
        out,
        16 * nf,
        |w, s, o| frame_poses(model, &mut w.data, s[0], o),
    )
}

/// Kinetic energy for `N` rows.
pub fn kinetic_energy_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    v: &[f64],
    out: &mut [f64],
) -> Result<()> {
    map_rows(
        model,
        n,
        &[("q", q, model.nq()), ("v", v, model.nv())],
        out,
        1,
        |w, s, o| {
            o[0] = kinetic_energy(model, &mut w.data, s[0], s[1])?;
            Ok(())
        },
    )
}

/// Potential energy for `N` rows.
pub fn potential_energy_batch(
    model: &Model<f64>,
    n: usize,
    q: &[f64],
    out: &mut [f64],
) -> Result<()> {
    map_rows(model, n, &[("q", q, model.nq())], out, 1, |w, s, o| {
        o[0] = potential_energy(model, &mut w.data, s[0])?;
        Ok(())
    })
}
