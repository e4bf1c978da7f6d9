//! The matrix exponential `e^A` by Padé approximation with scaling and squaring.
//!
//! The algorithm is Al-Mohy and Higham (2009), "A new scaling and squaring algorithm for
//! the matrix exponential" (Algorithm 5.1), which refines Higham (2005): the Padé degree
//! `m ∈ {3, 5, 7, 9, 13}` and the number of squarings `s` are chosen from the 1-norms of
//! powers of `A` (`d_k = ||A^k||_1^{1/k}`) against the thresholds `θ_m` of Higham (2005),
//! and the correction `ℓ(A, m)` avoids over-scaling (which loses accuracy on badly scaled
//! and non-normal matrices). The norms are computed exactly (the matrices here are small
//! to medium), not estimated.
//!
//! Non-square or non-finite input is an [`Error`], never a panic.

use crate::error::{all_finite, Error, Result};
use nalgebra::DMatrix;

/// `θ_m`: the largest `||A||` for which the `[m/m]` Padé approximant is accurate to unit
/// roundoff in double precision (Higham 2005, Table 2.3).
const THETA3: f64 = 1.495_585_217_958_292e-2;
const THETA5: f64 = 2.539_398_330_063_23e-1;
const THETA7: f64 = 9.504_178_996_162_932e-1;
const THETA9: f64 = 2.097_847_961_257_068;
const THETA13: f64 = 5.371_920_351_148_152;

/// Coefficients `b_0..b_m` of the `[m/m]` Padé numerator `p_m(x) = Σ b_j x^j`.
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17_297_280.0,
    8_648_640.0,
    1_995_840.0,
    277_200.0,
    25_200.0,
    1_512.0,
    56.0,
    1.0,
];
const B9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3_960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// The 1-norm (largest absolute column sum).
pub fn onenorm(a: &DMatrix<f64>) -> f64 {
    if a.nrows() == 0 {
        return 0.0;
    }
    a.as_slice()
        .chunks_exact(a.nrows())
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Check that `a` is square and finite; `arg` names it in the error.
pub fn check_square(arg: &str, a: &DMatrix<f64>) -> Result<()> {
    if a.nrows() != a.ncols() {
        return Err(Error::shape(
            arg,
            "a square matrix",
            format!("shape ({}, {})", a.nrows(), a.ncols()),
        ));
    }
    check_finite_matrix(arg, a)
}

/// Check that every entry of `a` is finite, naming the first bad one.
pub fn check_finite_matrix(arg: &str, a: &DMatrix<f64>) -> Result<()> {
    // Branch-free scan first (vectorizes); the loop below only finds the culprit.
    if all_finite(a.as_slice()) {
        return Ok(());
    }
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let v = a[(i, j)];
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    arg: arg.to_string(),
                    got: format!("{v} at [{i}, {j}]"),
                });
            }
        }
    }
    Ok(())
}

/// `e^A` of a square, finite matrix.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_square("A", a)?;
    expm_unchecked(a)
}

/// `e^A` without the checks of [`expm`] (square, finite); an overflowing result is an
/// error.
pub fn expm_unchecked(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if n == 1 {
        return finite(DMatrix::from_element(1, 1, a[(0, 0)].exp()));
    }
    let x = expm_top(n, 0, a.as_slice(), &[], 1.0)?;
    finite(unpad(n, n, &x))
}

/// The zero-order-hold exponential, unchecked: `(Φ, Γ)` with
/// `e^{[[A, B], [0, 0]] dt} = [[Φ, Γ], [0, I]]` (`A` n x n, `B` n x m), computed on the
/// top `n` rows only (see `expm_top`).
pub fn expm_zoh_unchecked(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    dt: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let (n, m) = (a.nrows(), b.ncols());
    let x = expm_top(n, m, a.as_slice(), b.as_slice(), dt)?;
    let ld = padded(n);
    let phi = finite(unpad(n, n, &x[..ld * n]))?;
    let gamma = finite(unpad(n, m, &x[ld * n..]))?;
    Ok((phi, gamma))
}

fn finite(x: DMatrix<f64>) -> Result<DMatrix<f64>> {
    if all_finite(x.as_slice()) {
        Ok(x)
    } else {
        Err(Error::NonFinite {
            arg: "expm(A)".into(),
            got: "an overflow (the result is too large for float64)".into(),
        })
    }
}

// The algebra of block upper-triangular matrices `X = [[X11, X12], [0, c I_m]]` (`X11`
// n x n, `X12` n x m) is closed under sums and products, and contains `M = [[F, G], [0,
// 0]]`, its powers, the Padé numerator and denominator and their quotient. Every matrix
// of the algorithm is kept as its top n rows, column-major `n x p` with `p = n + m`
// (`X11` then `X12`); the bottom rows are never formed. For `m = 0` this is the plain
// matrix exponential. Products cost `n^2 p` instead of `p^3`, the LU solve is `n x n`
// instead of `p x p`: for the 12-state, 4-input ZOH about half the work of the `16 x 16`
// exponential, with the same Padé degree and scaling (the 1-norms of the powers of `M`
// are the column sums of their top rows).
//
// Storage: each column is padded with zeros to `ld` rows, a multiple of the vector
// width `L`, so that the products run on whole vectors held in registers.

/// Vector width of the kernels (8 doubles: one AVX-512 register, two AVX2 ones).
const L: usize = 8;

/// Rows of a padded column.
fn padded(n: usize) -> usize {
    n.div_ceil(L) * L
}

/// The first `r` rows of a padded `ld x c` column-major array, as a matrix.
fn unpad(r: usize, c: usize, x: &[f64]) -> DMatrix<f64> {
    let ld = padded(r);
    DMatrix::from_fn(r, c, |i, j| x[j * ld + i])
}

/// `out = X11 Y + [0, cy X12]`: the top rows of `X Y` where `Y`'s bottom block is
/// `cy I`. Padded storage (`ld` rows); the padding rows of `out` stay zero.
#[inline]
fn gemm(n: usize, ld: usize, x: &[f64], y: &[f64], cy: f64, out: &mut [f64]) {
    let cols = out.len() / ld;
    let mut j = 0;
    while j + 8 <= cols {
        gemm_cols::<8>(n, ld, x, &y[j * ld..], &mut out[j * ld..]);
        j += 8;
    }
    while j + 2 <= cols {
        gemm_cols::<2>(n, ld, x, &y[j * ld..], &mut out[j * ld..]);
        j += 2;
    }
    if j < cols {
        gemm_cols::<1>(n, ld, x, &y[j * ld..], &mut out[j * ld..]);
    }
    if cy != 0.0 {
        for (o, &xv) in out[n * ld..].iter_mut().zip(&x[n * ld..]) {
            *o = xv.mul_add(cy, *o);
        }
    }
}

/// `G` columns of `X11 Y`: `G` independent accumulators per row block of `L`, held in
/// registers over `k` (one accumulator would wait on the latency of each multiply-add).
#[inline(always)]
fn gemm_cols<const G: usize>(n: usize, ld: usize, x: &[f64], y: &[f64], out: &mut [f64]) {
    for rb in 0..ld / L {
        let mut acc = [[0.0; L]; G];
        for k in 0..n {
            let xs = &x[k * ld + rb * L..k * ld + rb * L + L];
            for (g, a) in acc.iter_mut().enumerate() {
                let ykj = y[g * ld + k];
                for r in 0..L {
                    a[r] = xs[r].mul_add(ykj, a[r]);
                }
            }
        }
        for (g, a) in acc.iter().enumerate() {
            out[g * ld + rb * L..g * ld + rb * L + L].copy_from_slice(a);
        }
    }
}

/// `out = Σ c_k X_k + c_eye [I, 0]` (top rows, padded).
#[inline]
fn comb(n: usize, ld: usize, out: &mut [f64], c_eye: f64, terms: &[(f64, &[f64])]) {
    out.fill(0.0);
    for &(c, x) in terms {
        for (o, &v) in out.iter_mut().zip(x) {
            *o = v.mul_add(c, *o);
        }
    }
    for i in 0..n {
        out[i * ld + i] += c_eye;
    }
}

/// The 1-norm of `[[X11, X12], [0, 0]]` (a power of `M`): the largest column sum of the
/// top rows.
fn norm1(ld: usize, x: &[f64]) -> f64 {
    x.chunks_exact(ld)
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `‖ |M|^q ‖₁` for the entrywise absolute value `|M|`, exactly (up to rounding), for
/// increasing `q`: `w^T = 1^T |M|^q` is advanced one product at a time (the 1-norm of a
/// non-negative matrix is the largest entry of `1^T |M|^q`; the zero bottom rows of `|M|`
/// drop out), so the checks for successive degrees share their products.
struct AbsPowers {
    /// `|M|`, top rows, row-major with rows padded to `pp` columns: `w^T += v_i |M|_i`
    /// runs on whole vectors.
    abs: Vec<f64>,
    pp: usize,
    v: Vec<f64>,
    w: Vec<f64>,
    q: usize,
    /// `log2` of the scale of `v` (`e^T |M|^q = 2^log2 v`).
    log2: f64,
}

impl AbsPowers {
    fn new(n: usize, ld: usize, top: &[f64]) -> Self {
        let p = top.len() / ld;
        let pp = padded(p);
        let mut abs = vec![0.0; n * pp];
        for (j, col) in top.chunks_exact(ld).enumerate() {
            for (i, v) in col[..n].iter().enumerate() {
                abs[i * pp + j] = v.abs();
            }
        }
        Self {
            abs,
            pp,
            v: vec![1.0; n],
            w: vec![0.0; pp],
            q: 0,
            log2: 0.0,
        }
    }

    /// `log2 ‖ |M|^q ‖₁`, exact, without overflow or underflow: the row vector
    /// `e^T |M|^k` is rescaled whenever its largest entry leaves `[2^-300, 2^300]`, the
    /// scale kept as a base-2 logarithm (`-inf` when the power is zero). One step grows
    /// the entries by at most `‖M‖₁ < 2^512` (larger norms are refused before), so no
    /// product overflows in between.
    fn log2_norm(&mut self, q: usize) -> f64 {
        const HI: f64 = 2.037_035_976_334_486e90; // 2^300
        const LO: f64 = 1.0 / HI;
        while self.q < q {
            // Column blocks of `L` held in registers across the rows.
            for (cb, wc) in self.w.chunks_exact_mut(L).enumerate() {
                let mut acc = [0.0; L];
                for (&vi, row) in self.v.iter().zip(self.abs.chunks_exact(self.pp)) {
                    let rc = &row[cb * L..cb * L + L];
                    for r in 0..L {
                        acc[r] = rc[r].mul_add(vi, acc[r]);
                    }
                }
                wc.copy_from_slice(&acc);
            }
            let n = self.v.len();
            self.v.copy_from_slice(&self.w[..n]);
            self.q += 1;
            let big = self.v.iter().copied().fold(0.0, f64::max);
            if big > 0.0 && !(LO..=HI).contains(&big) {
                let inv = 1.0 / big;
                self.v.iter_mut().for_each(|x| *x *= inv);
                self.w.iter_mut().for_each(|x| *x *= inv);
                self.log2 += big.log2();
            }
        }
        let big = self.w.iter().copied().fold(0.0, f64::max);
        if big > 0.0 {
            self.log2 + big.log2()
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// `ℓ(A, m)` of Al-Mohy and Higham (2009), eq. (5.1): extra squarings needed so that the
/// leading term of the backward error stays below unit roundoff. Takes base-2 logarithms,
/// `log2_pn = log2 ‖ |A|^{2m+1} ‖₁` and `log2_norm = log2 ‖A‖₁`, so that neither the power
/// of a large matrix (overflow) nor that of a strongly scaled one (underflow) is lost.
fn ell_from(log2_pn: f64, log2_norm: f64, m: usize) -> i32 {
    // 1 / |c_{2m+1}| = binom(2m, m) (2m+1)!
    let mut c_recip = 1.0f64;
    for k in 0..m {
        c_recip *= (2 * m - k) as f64 / (k + 1) as f64;
    }
    for k in 1..=(2 * m + 1) {
        c_recip *= k as f64;
    }
    if log2_pn == f64::NEG_INFINITY || log2_norm == f64::NEG_INFINITY {
        return 0;
    }
    let log2_alpha = log2_pn - log2_norm - c_recip.log2();
    let log2_u = -53.0; // unit roundoff 2^-53
    let v = ((log2_alpha - log2_u) / (2 * m) as f64).ceil();
    if v.is_finite() && v > 0.0 {
        v as i32
    } else {
        0
    }
}

/// One Gauss-Jordan step on every column `c` of `cols` (columns of `ld` rows):
/// `c -= l c_k`, then `c_k = c_k / q_kk` (`l_k = 0`). Not inlined, so that the compiler
/// knows `cols` and `l` do not overlap and vectorizes the update.
#[inline(never)]
fn eliminate(cols: &mut [f64], ld: usize, k: usize, l: &[f64], dinv: f64) {
    for c in cols.chunks_exact_mut(ld) {
        let f = c[k];
        if f != 0.0 {
            for (cc, lc) in c.chunks_exact_mut(L).zip(l.chunks_exact(L)) {
                for i in 0..L {
                    cc[i] = (-lc[i]).mul_add(f, cc[i]);
                }
            }
            c[k] = f * dinv;
        }
    }
}

/// Solve `Q X = P` in place (`r` holds `P` and becomes `X`; `q` is overwritten) by
/// Gauss-Jordan elimination with partial pivoting, column-major with columns of `ld`
/// rows (the first `n` used, the padding zero). Pivot `k` updates every later column `c`
/// by one vector operation `c -= l c_k`, with `l_i = q_ik / q_kk` (`i != k`, `l_k = 0`),
/// then `c_k /= q_kk`, so no back substitution is left. `q` is n x n, `r` has
/// `r.len() / ld` columns, `l` is scratch of `ld`. `false` if `Q` is singular.
fn gauss_jordan(n: usize, ld: usize, q: &mut [f64], r: &mut [f64], l: &mut [f64]) -> bool {
    for k in 0..n {
        let mut piv = k;
        let mut best = q[k * ld + k].abs();
        for i in k + 1..n {
            let v = q[k * ld + i].abs();
            if v > best {
                best = v;
                piv = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        if piv != k {
            // Columns before k are unit vectors with zeros in rows k and piv.
            for c in q[k * ld..].chunks_exact_mut(ld) {
                c.swap(k, piv);
            }
            for c in r.chunks_exact_mut(ld) {
                c.swap(k, piv);
            }
        }
        let (left, right) = q.split_at_mut((k + 1) * ld);
        let qk = &left[k * ld..];
        let dinv = 1.0 / qk[k];
        for (li, &qi) in l.iter_mut().zip(qk) {
            *li = qi * dinv;
        }
        l[k] = 0.0;
        eliminate(right, ld, k, l, dinv);
        eliminate(r, ld, k, l, dinv);
    }
    true
}

/// The top rows of `e^M`, `M = [[F, G], [0, 0]] scale` (`f` n x n and `g` n x m,
/// column-major; `m = 0`: any square matrix), padded to `ld = padded(n)` rows. Algorithm 5.1 of Al-Mohy
/// and Higham (2009) on the block-triangular algebra above. The bottom block of the
/// result is `I_m`.
fn expm_top(n: usize, m: usize, f: &[f64], g: &[f64], scale: f64) -> Result<Vec<f64>> {
    let p = n + m;
    let ld = padded(n);
    let np = ld * p;
    // One allocation for every intermediate: t, a2, a4, a6, a8, u, v, w, q, l.
    let mut ws = vec![0.0; 8 * np + ld * n + ld];
    let (t, rest) = ws.split_at_mut(np);
    for (j, col) in f
        .chunks_exact(n.max(1))
        .chain(g.chunks_exact(n.max(1)))
        .enumerate()
    {
        for (ti, &ci) in t[j * ld..j * ld + n].iter_mut().zip(col) {
            *ti = ci * scale;
        }
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let a_norm = norm1(ld, t);
    if a_norm == 0.0 {
        // M = 0 (G = 0 too): e^M = I.
        t.fill(0.0);
        for i in 0..n {
            t[i * ld + i] = 1.0;
        }
        ws.truncate(np);
        return Ok(ws);
    }
    let (a2, rest) = rest.split_at_mut(np);
    let (a4, rest) = rest.split_at_mut(np);
    let (a6, rest) = rest.split_at_mut(np);
    let (a8, rest) = rest.split_at_mut(np);
    let (u, rest) = rest.split_at_mut(np);
    let (v, rest) = rest.split_at_mut(np);
    let (w, rest) = rest.split_at_mut(np);
    let (qm, lbuf) = rest.split_at_mut(ld * n);
    gemm(n, ld, t, t, 0.0, a2);
    if !all_finite(a2) {
        return Err(Error::invalid(
            "A",
            format!("norm {a_norm:e} is too large for the matrix exponential"),
        ));
    }
    gemm(n, ld, a2, a2, 0.0, a4);
    gemm(n, ld, a4, a2, 0.0, a6);
    let d4 = norm1(ld, a4).powf(0.25);
    let d6 = norm1(ld, a6).powf(1.0 / 6.0);
    let eta1 = d4.max(d6);
    let mut absp = AbsPowers::new(n, ld, t);
    let la = a_norm.log2();
    // Degrees 3 to 9: U = M (b1 I + b3 M^2 + ...), V = b0 I + b2 M^2 + ...
    let low = |b: &[f64], pw: &[&[f64]], t: &[f64], u: &mut [f64], v: &mut [f64], w: &mut [f64]| {
        let k = pw.len();
        let mut odd = [(0.0, pw[0]); 4];
        let mut even = [(0.0, pw[0]); 4];
        for (i, x) in pw.iter().enumerate() {
            odd[i] = (b[2 * i + 3], *x);
            even[i] = (b[2 * i + 2], *x);
        }
        comb(n, ld, w, b[1], &odd[..k]);
        gemm(n, ld, t, w, b[1], u);
        comb(n, ld, v, b[0], &even[..k]);
    };
    let mut s = 0;
    if eta1 <= THETA3 && ell_from(absp.log2_norm(7), la, 3) == 0 {
        low(&B3, &[&*a2], t, u, v, w);
    } else if eta1 <= THETA5 && ell_from(absp.log2_norm(11), la, 5) == 0 {
        low(&B5, &[&*a2, &*a4], t, u, v, w);
    } else {
        gemm(n, ld, a4, a4, 0.0, a8);
        let d8 = norm1(ld, a8).powf(0.125);
        let eta3 = d6.max(d8);
        if eta3 <= THETA7 && ell_from(absp.log2_norm(15), la, 7) == 0 {
            low(&B7, &[&*a2, &*a4, &*a6], t, u, v, w);
        } else if eta3 <= THETA9 && ell_from(absp.log2_norm(19), la, 9) == 0 {
            low(&B9, &[&*a2, &*a4, &*a6, &*a8], t, u, v, w);
        } else {
            // Degree 13 with scaling and squaring.
            gemm(n, ld, a4, a6, 0.0, w);
            let d10 = norm1(ld, w).powf(0.1);
            let eta4 = d8.max(d10);
            let eta5 = eta3.min(eta4);
            s = ((eta5 / THETA13).log2().ceil()).max(0.0) as i32;
            let scale = |s: i32| 2f64.powi(-s);
            // |2^-s A|^27 = 2^-27s |A|^27: the same products, rescaled (in logarithms).
            let s0 = f64::from(s);
            s += ell_from(absp.log2_norm(27) - 27.0 * s0, la - s0, 13);
            if s > 1074 {
                return Err(Error::invalid(
                    "A",
                    format!("norm {a_norm:e} is too large for the matrix exponential"),
                ));
            }
            let sc = scale(s);
            for (x, f) in [
                (&mut *t, sc),
                (&mut *a2, sc * sc),
                (&mut *a4, sc.powi(4)),
                (&mut *a6, sc.powi(6)),
            ] {
                x.iter_mut().for_each(|v| *v *= f);
            }
            let b = &B13;
            comb(
                n,
                ld,
                a8,
                0.0,
                &[(b[13], &*a6), (b[11], &*a4), (b[9], &*a2)],
            );
            gemm(n, ld, a6, a8, 0.0, w);
            comb(n, ld, v, b[1], &[(b[7], &*a6), (b[5], &*a4), (b[3], &*a2)]);
            w.iter_mut().zip(v.iter()).for_each(|(x, y)| *x += y);
            gemm(n, ld, t, w, b[1], u);
            comb(
                n,
                ld,
                a8,
                0.0,
                &[(b[12], &*a6), (b[10], &*a4), (b[8], &*a2)],
            );
            gemm(n, ld, a6, a8, 0.0, v);
            comb(n, ld, w, b[0], &[(b[6], &*a6), (b[4], &*a4), (b[2], &*a2)]);
            v.iter_mut().zip(w.iter()).for_each(|(x, y)| *x += y);
        }
    }
    // Padé quotient: (V - U) X = V + U. With Q = V - U = [[Q11, Q12], [0, b0 I]] and
    // P = V + U = [[P11, P12], [0, b0 I]], X = [[X11, X12], [0, I]] where
    // Q11 X11 = P11 and Q11 X12 = P12 - Q12 = 2 U12.
    let r = t;
    let nn = ld * n;
    for i in 0..np {
        let (vv, uu) = (v[i], u[i]);
        if i < nn {
            qm[i] = vv - uu;
            r[i] = vv + uu;
        } else {
            r[i] = 2.0 * uu;
        }
    }
    if !gauss_jordan(n, ld, qm, r, lbuf) {
        return Err(Error::Singular(
            "expm: the Padé denominator is singular (the matrix is too badly scaled)".into(),
        ));
    }
    // Squaring: X <- X X, with X's bottom block I.
    for _ in 0..s {
        gemm(n, ld, r, r, 1.0, u);
        r.copy_from_slice(u);
    }
    ws.truncate(np);
    Ok(ws)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, rtol: f64) -> bool {
        (a - b).norm() <= rtol * b.norm().max(1e-300)
    }

    /// `exp [[a, b], [0, c]] = [[e^a, b (e^a - e^c) / (a - c)], [0, e^c]]` for off-diagonal
    /// `b` up to 1e16: norms where `|A|^27` overflows (and, scaled, `2^-27s` underflows),
    /// so the ℓ correction must be computed in logarithms. Also checks ℓ itself: a
    /// strongly non-normal matrix needs extra squarings.
    #[test]
    fn badly_scaled_triangular_closed_form() {
        let mut worst = 0.0f64;
        for b in [1e3, 1e9, 1e12, 1e13, 1e14, 1e16] {
            for (a, c) in [(-1.0f64, -2.0f64), (0.5, -0.3), (-0.1, -0.2), (-3.0, 1.0)] {
                let m = DMatrix::from_row_slice(2, 2, &[a, b, 0.0, c]);
                let e = expm(&m).unwrap();
                let want = DMatrix::from_row_slice(
                    2,
                    2,
                    &[a.exp(), b * (a.exp() - c.exp()) / (a - c), 0.0, c.exp()],
                );
                worst = worst.max((&e - &want).abs().max() / want.abs().max());
            }
        }
        assert!(worst < 1e-13, "worst relative error {worst:e}");
        // ℓ from logarithms: a power far beyond float64 (|A|^27 = 2^2000 for ||A|| = 2^40)
        // asks for squarings instead of none; a zero power for none
        assert!(ell_from(2000.0, 40.0, 13) > 0);
        assert_eq!(ell_from(f64::NEG_INFINITY, 3.0, 13), 0);
    }

    #[test]
    fn diagonal_and_rotation() {
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 2.0]);
        let e = expm(&a).unwrap();
        let want = DMatrix::from_row_slice(2, 2, &[(-1f64).exp(), 0.0, 0.0, 2f64.exp()]);
        assert!(close(&e, &want, 1e-14));
        for &t in &[0.001, 0.3, 1.0, 3.0, 30.0, 300.0] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, t, -t, 0.0]);
            let e = expm(&a).unwrap();
            let want = DMatrix::from_row_slice(2, 2, &[t.cos(), t.sin(), -t.sin(), t.cos()]);
            assert!(close(&e, &want, 1e-12), "t = {t}: {e}");
        }
    }

    #[test]
    fn nilpotent_is_exact_polynomial() {
        // N^3 = 0: e^N = I + N + N^2 / 2.
        let nm = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, -3.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0]);
        let e = expm(&nm).unwrap();
        let want = DMatrix::identity(3, 3) + &nm + &nm * &nm * 0.5;
        assert!(close(&e, &want, 1e-15));
    }

    #[test]
    fn triangular_closed_form_large_norm() {
        // e^[[a, b], [0, c]] = [[e^a, b (e^a - e^c) / (a - c)], [0, e^c]].
        for &(a, b, c) in &[
            (-20.0f64, 100.0, 3.0),
            (0.5, 1e3, -0.25),
            (-1.0, 1e-3, -1.5),
        ] {
            let m = DMatrix::from_row_slice(2, 2, &[a, b, 0.0, c]);
            let e = expm(&m).unwrap();
            let want = DMatrix::from_row_slice(
                2,
                2,
                &[a.exp(), b * (a.exp() - c.exp()) / (a - c), 0.0, c.exp()],
            );
            assert!(close(&e, &want, 1e-13), "{e} vs {want}");
        }
    }

    /// Column-major with columns padded to `padded(nrows)` rows.
    fn pad(a: &DMatrix<f64>) -> Vec<f64> {
        let ld = padded(a.nrows());
        let mut out = vec![0.0; ld * a.ncols()];
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                out[j * ld + i] = a[(i, j)];
            }
        }
        out
    }

    #[test]
    fn gauss_jordan_matches_a_direct_check() {
        for n in [1, 2, 7, 8, 9, 17] {
            let q = DMatrix::from_fn(n, n, |i, j| {
                ((i * 3 + j * 5) % 7) as f64 - 3.0 + if i == j { 0.5 } else { 0.0 }
            });
            let p = DMatrix::from_fn(n, 3, |i, j| (i + j) as f64 - 2.0);
            let ld = padded(n);
            let (mut qq, mut x) = (pad(&q), pad(&p));
            assert!(gauss_jordan(n, ld, &mut qq, &mut x, &mut vec![0.0; ld]));
            let x = unpad(n, 3, &x);
            assert!((&q * &x - &p).norm() < 1e-12 * p.norm(), "n = {n}");
        }
        let sing = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let (mut qq, mut rhs) = (pad(&sing), pad(&DMatrix::identity(2, 2)));
        assert!(!gauss_jordan(2, 8, &mut qq, &mut rhs, &mut [0.0; 8]));
    }

    #[test]
    fn zoh_block_equals_the_full_exponential() {
        // e^[[F, G], [0, 0]] on the top rows only equals the plain exponential of the
        // assembled matrix, for every Padé degree (norms from 1e-3 to 1e3, degree 13 with squarings).
        let (n, m) = (5, 3);
        for &scale in &[1e-3, 0.05, 0.5, 1.5, 4.0, 50.0, 200.0] {
            let f =
                DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 5.0 - 1.0) * scale;
            let g = DMatrix::from_fn(n, m, |i, j| ((i + 2 * j) % 5) as f64 / 2.0 - 1.0) * scale;
            let mut full = DMatrix::zeros(n + m, n + m);
            full.view_mut((0, 0), (n, n)).copy_from(&f);
            full.view_mut((0, n), (n, m)).copy_from(&g);
            let e = expm(&full).unwrap();
            let (phi, gamma) = expm_zoh_unchecked(&f, &g, 1.0).unwrap();
            assert!(
                close(&phi, &e.view((0, 0), (n, n)).into_owned(), 1e-13),
                "scale {scale}"
            );
            assert!(
                close(&gamma, &e.view((0, n), (n, m)).into_owned(), 1e-13),
                "scale {scale}"
            );
            let bottom = e.view((n, 0), (m, n + m)).into_owned();
            let mut want = DMatrix::zeros(m, n + m);
            want.view_mut((0, n), (m, m)).fill_with_identity();
            assert!(
                (&bottom - &want).norm() <= 1e-13 * e.norm(),
                "scale {scale}"
            );
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let a = DMatrix::from_row_slice(2, 3, &[0.0; 6]);
        assert!(matches!(expm(&a), Err(Error::Shape { .. })));
        let a = DMatrix::from_row_slice(2, 2, &[0.0, f64::NAN, 0.0, 0.0]);
        assert!(matches!(expm(&a), Err(Error::NonFinite { .. })));
        let a = DMatrix::from_row_slice(2, 2, &[1e300, 0.0, 0.0, 1e300]);
        assert!(expm(&a).is_err());
        assert_eq!(expm(&DMatrix::zeros(0, 0)).unwrap().nrows(), 0);
    }
}
