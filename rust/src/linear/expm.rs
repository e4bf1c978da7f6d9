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

use crate::error::{Error, Result};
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

/// `‖ |A|^p ‖₁` for the entrywise absolute value `|A|`, exactly, for increasing `p`:
/// `v_p^T = 1^T |A|^p` is advanced one product at a time (the 1-norm of a non-negative
/// matrix is the largest entry of `1^T M`), so the checks for successive degrees share
/// their products.
struct AbsPowers {
    n: usize,
    /// Row-major `|A|`, so that `w^T = v^T |A|` sums contiguous rows.
    rows: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
    p: usize,
}

impl AbsPowers {
    fn new(a: &DMatrix<f64>) -> Self {
        let n = a.nrows();
        let mut rows = vec![0.0; n * n];
        for (j, col) in a.as_slice().chunks_exact(n.max(1)).enumerate() {
            for (i, v) in col.iter().enumerate() {
                rows[i * n + j] = v.abs();
            }
        }
        Self {
            n,
            rows,
            v: vec![1.0; n],
            w: vec![0.0; n],
            p: 0,
        }
    }

    fn norm(&mut self, p: usize) -> f64 {
        debug_assert!(p >= self.p);
        while self.p < p {
            self.w.fill(0.0);
            for (vi, row) in self.v.iter().zip(self.rows.chunks_exact(self.n)) {
                for (wj, rij) in self.w.iter_mut().zip(row) {
                    *wj += vi * rij;
                }
            }
            std::mem::swap(&mut self.v, &mut self.w);
            self.p += 1;
        }
        self.v.iter().copied().fold(0.0, f64::max)
    }
}

/// `ℓ(A, m)` of Al-Mohy and Higham (2009), eq. (5.1): extra squarings needed so that the
/// leading term of the backward error stays below unit roundoff. `pn = ‖ |A|^{2m+1} ‖₁`.
fn ell_from(pn: f64, a_norm: f64, m: usize) -> i32 {
    // 1 / |c_{2m+1}| = binom(2m, m) (2m+1)!
    let mut c_recip = 1.0;
    for k in 0..m {
        c_recip *= (2 * m - k) as f64 / (k + 1) as f64;
    }
    for k in 1..=(2 * m + 1) {
        c_recip *= k as f64;
    }
    if pn == 0.0 || a_norm == 0.0 {
        return 0;
    }
    let alpha = pn / (a_norm * c_recip);
    let u = f64::EPSILON / 2.0;
    let v = ((alpha / u).log2() / (2 * m) as f64).ceil();
    if v.is_finite() && v > 0.0 {
        v as i32
    } else {
        0
    }
}

/// `sum_k c_k M_k` plus `c_I I`.
fn lin_comb(n: usize, c_eye: f64, terms: &[(f64, &DMatrix<f64>)]) -> DMatrix<f64> {
    let mut out = vec![0.0; n * n];
    for &(c, m) in terms {
        for (o, v) in out.iter_mut().zip(m.as_slice()) {
            *o += c * v;
        }
    }
    for i in 0..n {
        out[i * n + i] += c_eye;
    }
    DMatrix::from_vec(n, n, out)
}

/// Solve `(V - U) X = V + U` for the Padé approximant.
fn pade_solve(u: DMatrix<f64>, v: DMatrix<f64>) -> Result<DMatrix<f64>> {
    let mut p = v;
    let mut q = u;
    for (pi, qi) in p.as_mut_slice().iter_mut().zip(q.as_mut_slice()) {
        let (vv, uu) = (*pi, *qi);
        *pi = vv + uu;
        *qi = vv - uu;
    }
    if lu_solve_in_place(&mut q, &mut p) {
        Ok(p)
    } else {
        Err(Error::Singular(
            "expm: the Padé denominator is singular (the matrix is too badly scaled)".into(),
        ))
    }
}

/// Solve `Q X = P` in place (`P` becomes `X`) by Gaussian elimination with partial
/// pivoting on the column-major storage, inner loops contiguous. `false` if `Q` is
/// singular.
fn lu_solve_in_place(q: &mut DMatrix<f64>, p: &mut DMatrix<f64>) -> bool {
    let n = q.nrows();
    let qs = q.as_mut_slice();
    let ps = p.as_mut_slice();
    let mut perm: Vec<usize> = (0..n).collect();
    // Factor Q = P L U (L unit lower, stored below the diagonal).
    for k in 0..n {
        let col = &qs[k * n..(k + 1) * n];
        let mut piv = k;
        let mut best = col[k].abs();
        for (i, v) in col.iter().enumerate().skip(k + 1) {
            if v.abs() > best {
                best = v.abs();
                piv = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        if piv != k {
            perm.swap(k, piv);
            for c in qs.chunks_exact_mut(n) {
                c.swap(k, piv);
            }
        }
        let inv = 1.0 / qs[k * n + k];
        for v in &mut qs[k * n + k + 1..(k + 1) * n] {
            *v *= inv;
        }
        let (left, right) = qs.split_at_mut((k + 1) * n);
        let l = &left[k * n + k + 1..(k + 1) * n];
        for c in right.chunks_exact_mut(n) {
            let f = c[k];
            if f != 0.0 {
                for (x, li) in c[k + 1..].iter_mut().zip(l) {
                    *x -= li * f;
                }
            }
        }
    }
    // Solve on a row-major copy of P, so that every update is a contiguous row operation
    // across all right-hand sides at once.
    let m = ps.len() / n.max(1);
    let mut rows = vec![0.0; n * m];
    for (j, c) in ps.chunks_exact(n).enumerate() {
        for (i, &pi) in perm.iter().enumerate() {
            rows[i * m + j] = c[pi];
        }
    }
    for k in 0..n {
        let (head, tail) = rows.split_at_mut((k + 1) * m);
        let rk = &head[k * m..];
        for (ri, &l) in tail
            .chunks_exact_mut(m)
            .zip(&qs[k * n + k + 1..(k + 1) * n])
        {
            if l != 0.0 {
                for (x, y) in ri.iter_mut().zip(rk) {
                    *x -= l * y;
                }
            }
        }
    }
    for k in (0..n).rev() {
        let (head, tail) = rows.split_at_mut(k * m);
        let rk = &mut tail[..m];
        let d = qs[k * n + k];
        for x in rk.iter_mut() {
            *x /= d;
        }
        for (ri, &u) in head.chunks_exact_mut(m).zip(&qs[k * n..k * n + k]) {
            if u != 0.0 {
                for (x, y) in ri.iter_mut().zip(rk.iter()) {
                    *x -= u * y;
                }
            }
        }
    }
    for (j, c) in ps.chunks_exact_mut(n).enumerate() {
        for (i, x) in c.iter_mut().enumerate() {
            *x = rows[i * m + j];
        }
    }
    true
}

/// `e^A` without the checks of [`expm`] (square, finite); an overflowing result is an
/// error.
pub fn expm_unchecked(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let x = expm_inner(a)?;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            arg: "expm(A)".into(),
            got: "an overflow (the result is too large for float64)".into(),
        });
    }
    Ok(x)
}

fn expm_inner(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    if n == 1 {
        return Ok(DMatrix::from_element(1, 1, a[(0, 0)].exp()));
    }
    let a_norm = onenorm(a);
    if a_norm == 0.0 {
        return Ok(DMatrix::identity(n, n));
    }
    let a2 = a * a;
    if !a2.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid(
            "A",
            format!("norm {a_norm:e} is too large for the matrix exponential"),
        ));
    }
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let d4 = onenorm(&a4).powf(0.25);
    let d6 = onenorm(&a6).powf(1.0 / 6.0);
    let eta1 = d4.max(d6);
    let mut absp = AbsPowers::new(a);
    let mut ell = |m: usize| ell_from(absp.norm(2 * m + 1), a_norm, m);
    if eta1 <= THETA3 && ell(3) == 0 {
        let b = &B3;
        let u = a * lin_comb(n, b[1], &[(b[3], &a2)]);
        let v = lin_comb(n, b[0], &[(b[2], &a2)]);
        return pade_solve(u, v);
    }
    if eta1 <= THETA5 && ell(5) == 0 {
        let b = &B5;
        let u = a * lin_comb(n, b[1], &[(b[5], &a4), (b[3], &a2)]);
        let v = lin_comb(n, b[0], &[(b[4], &a4), (b[2], &a2)]);
        return pade_solve(u, v);
    }
    let a8 = &a4 * &a4;
    let d8 = onenorm(&a8).powf(0.125);
    let eta3 = d6.max(d8);
    if eta3 <= THETA7 && ell(7) == 0 {
        let b = &B7;
        let u = a * lin_comb(n, b[1], &[(b[7], &a6), (b[5], &a4), (b[3], &a2)]);
        let v = lin_comb(n, b[0], &[(b[6], &a6), (b[4], &a4), (b[2], &a2)]);
        return pade_solve(u, v);
    }
    if eta3 <= THETA9 && ell(9) == 0 {
        let b = &B9;
        let u = a * lin_comb(
            n,
            b[1],
            &[(b[9], &a8), (b[7], &a6), (b[5], &a4), (b[3], &a2)],
        );
        let v = lin_comb(
            n,
            b[0],
            &[(b[8], &a8), (b[6], &a6), (b[4], &a4), (b[2], &a2)],
        );
        return pade_solve(u, v);
    }
    // Degree 13 with scaling and squaring.
    let d10 = onenorm(&(&a4 * &a6)).powf(0.1);
    let eta4 = d8.max(d10);
    let eta5 = eta3.min(eta4);
    let mut s = ((eta5 / THETA13).log2().ceil()).max(0.0) as i32;
    let scale = |s: i32| 2f64.powi(-s);
    // |2^-s A|^27 = 2^-27s |A|^27: the same products, rescaled.
    let sc0 = scale(s);
    s += ell_from(absp.norm(27) * sc0.powi(27), a_norm * sc0, 13);
    if s > 1074 {
        return Err(Error::invalid(
            "A",
            format!("norm {a_norm:e} is too large for the matrix exponential"),
        ));
    }
    let sc = scale(s);
    let a1 = a * sc;
    let a2 = a2 * (sc * sc);
    let a4 = a4 * sc.powi(4);
    let a6 = a6 * sc.powi(6);
    let b = &B13;
    let inner_u = lin_comb(n, 0.0, &[(b[13], &a6), (b[11], &a4), (b[9], &a2)]);
    let u = &a1 * (&a6 * inner_u + lin_comb(n, b[1], &[(b[7], &a6), (b[5], &a4), (b[3], &a2)]));
    let inner_v = lin_comb(n, 0.0, &[(b[12], &a6), (b[10], &a4), (b[8], &a2)]);
    let v = &a6 * inner_v + lin_comb(n, b[0], &[(b[6], &a6), (b[4], &a4), (b[2], &a2)]);
    let mut x = pade_solve(u, v)?;
    for _ in 0..s {
        x = &x * &x;
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, rtol: f64) -> bool {
        (a - b).norm() <= rtol * b.norm().max(1e-300)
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

    #[test]
    fn lu_solve_matches_a_direct_check() {
        let n = 7;
        let q = DMatrix::from_fn(n, n, |i, j| {
            ((i * 3 + j * 5) % 7) as f64 - 3.0 + if i == j { 0.5 } else { 0.0 }
        });
        let p = DMatrix::from_fn(n, 3, |i, j| (i + j) as f64 - 2.0);
        let (mut qq, mut x) = (q.clone(), p.clone());
        assert!(lu_solve_in_place(&mut qq, &mut x));
        assert!((&q * &x - &p).norm() < 1e-12 * p.norm());
        let mut sing = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let mut rhs = DMatrix::identity(2, 2);
        assert!(!lu_solve_in_place(&mut sing, &mut rhs));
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
