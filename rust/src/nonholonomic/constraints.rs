//! Pfaffian constraints and kinematic models (Siciliano et al. 2009, §11.1–11.2).
//!
//! Layouts (row-major): `A(q)` is `n x k` (Siciliano's `A`, so that `A^T(q) qdot = 0`),
//! `G(q)` is `n x m` with `m = n - k`, and `A^T G = 0`.

use crate::error::{check_finite, check_len, Error, Result};
use crate::scalar::Arith;
use nalgebra::DMatrix;

/// Reject a configuration with `|cos(angle)|` below this as singular.
pub const SINGULAR_COS: f64 = 1e-9;

/// The unicycle, `q = [x, y, th]`, `u = [v, w]` (11.12, 11.13).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Unicycle;

impl Unicycle {
    /// Configuration dimension.
    pub const N: usize = 3;
    /// Number of constraints.
    pub const K: usize = 1;
    /// Number of inputs.
    pub const M: usize = 2;

    /// `A(q)` (3 x 1): the rolling constraint `xdot sin th - ydot cos th = 0` (11.12).
    pub fn a(&self, q: &[f64], out: &mut [f64]) {
        let (s, c) = q[2].sin_cos();
        out[0] = s;
        out[1] = -c;
        out[2] = 0.0;
    }

    /// `G(q)` (3 x 2) of (11.13).
    pub fn g(&self, q: &[f64], out: &mut [f64]) -> Result<()> {
        out[..6].copy_from_slice(&Self::g_eq(&[q[0], q[1], q[2]]));
        Ok(())
    }

    /// `G(q)` row-major over any [`Arith`] (one row as `f64`, 8 as lanes).
    #[inline(always)]
    pub fn g_eq<T: Arith>(q: &[T; 3]) -> [T; 6] {
        let (s, c) = q[2].sincos();
        let (z, o) = (T::c(0.0), T::c(1.0));
        [c, z, s, z, z, o]
    }
}

/// Which wheel of the bicycle drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// Front-wheel drive (11.18, left): `u1` is the front-wheel speed.
    Front,
    /// Rear-wheel drive (11.19): `u1` is the rear-wheel speed; singular at `phi = ±pi/2`.
    Rear,
}

impl Drive {
    /// `"front"` or `"rear"`.
    pub fn from_name(s: &str) -> Result<Self> {
        match s {
            "front" => Ok(Drive::Front),
            "rear" => Ok(Drive::Rear),
            _ => Err(Error::invalid(
                "drive",
                format!("expected \"front\" or \"rear\", got {s:?}"),
            )),
        }
    }
}

/// The bicycle, `q = [x, y, th, phi]` (rear-wheel contact point, heading, steering angle),
/// `u = [v, w]` (driving speed, steering rate); 11.15–11.19.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bicycle {
    /// Wheelbase `l` (m), > 0.
    pub wheelbase: f64,
    /// Driving wheel.
    pub drive: Drive,
}

impl Bicycle {
    /// Configuration dimension.
    pub const N: usize = 4;
    /// Number of constraints.
    pub const K: usize = 2;
    /// Number of inputs.
    pub const M: usize = 2;

    /// A bicycle with wheelbase `l > 0`.
    pub fn new(wheelbase: f64, drive: Drive) -> Result<Self> {
        crate::error::check_positive("wheelbase", wheelbase)?;
        Ok(Self { wheelbase, drive })
    }

    /// `A(q)` (4 x 2): columns the rear-wheel constraint (11.16) and the front-wheel
    /// constraint (11.17).
    pub fn a(&self, q: &[f64], out: &mut [f64]) {
        let (s, c) = q[2].sin_cos();
        let (sp, cp) = (q[2] + q[3]).sin_cos();
        let l = self.wheelbase;
        out.copy_from_slice(&[s, sp, -c, -cp, 0.0, -l * q[3].cos(), 0.0, 0.0]);
    }

    /// `G(q)` (4 x 2): (11.18) front drive, (11.19) rear drive (singular at `phi = ±pi/2`).
    pub fn g(&self, q: &[f64], out: &mut [f64]) -> Result<()> {
        let (g, guard) = self.g_eq(&[q[0], q[1], q[2], q[3]]);
        if guard.abs() < SINGULAR_COS {
            return Err(singular_phi(q[3]));
        }
        out[..8].copy_from_slice(&g);
        Ok(())
    }

    /// `G(q)` row-major over any [`Arith`], and the guard value that must stay at least
    /// [`SINGULAR_COS`] in magnitude (`cos phi` for rear drive; `1` for front drive).
    #[inline(always)]
    pub fn g_eq<T: Arith>(&self, q: &[T; 4]) -> ([T; 8], T) {
        let (s, c) = q[2].sincos();
        let (sf, cf) = q[3].sincos();
        let l = T::c(self.wheelbase);
        let (z, o) = (T::c(0.0), T::c(1.0));
        match self.drive {
            Drive::Front => ([c * cf, z, s * cf, z, sf / l, z, z, o], o),
            Drive::Rear => ([c, z, s, z, sf / (cf * l), z, z, o], cf),
        }
    }
}

pub(crate) fn singular_phi(phi: f64) -> Error {
    Error::Singular(format!(
        "q: steering angle phi = {phi} is at the singularity phi = ±pi/2 (cos phi = 0)"
    ))
}

/// `qdot = G(q) u` for an `n x m` `G` (row-major).
pub fn apply_g(g: &[f64], u: &[f64], qdot: &mut [f64]) {
    let m = u.len();
    for (i, o) in qdot.iter_mut().enumerate() {
        *o = (0..m).map(|j| g[i * m + j] * u[j]).sum();
    }
}

/// A null-space basis with the numbers that decided it.
#[derive(Clone, Debug, PartialEq)]
pub struct NullSpace {
    /// Orthonormal basis of the null space of `A^T`, `n x (n - rank)`, row-major.
    pub basis: Vec<f64>,
    /// Number of columns of `basis`.
    pub dim: usize,
    /// Numerical rank of `A`.
    pub rank: usize,
    /// The tolerance on singular values used for the rank.
    pub tol: f64,
    /// The singular values of `A`, descending.
    pub singular_values: Vec<f64>,
}

/// The largest number of rows (configuration coordinates) of a constraint matrix whose null
/// space [`null_space`] computes: it pads `A` to `n x n` and takes a dense SVD, `O(n^3)` time
/// and `8 n^2` bytes, so a larger `n` would hang or exhaust memory instead of answering.
pub const MAX_NULL_SPACE_ROWS: usize = 1024;

pub(crate) fn check_null_space_rows(n: usize) -> Result<()> {
    if n > MAX_NULL_SPACE_ROWS {
        return Err(Error::TooLarge {
            arg: "A".to_string(),
            got: format!(
                "{n} rows (configuration coordinates); at most {MAX_NULL_SPACE_ROWS} are \
                 supported (a dense n x n SVD)"
            ),
        });
    }
    Ok(())
}

/// Orthonormal basis of the null space of `A^T` for an `n x k` matrix `A` (row-major), by a
/// full SVD. Singular values `<= tol` count as zero; the default `tol` is
/// `max(n, k) * eps * sigma_max` (as numpy's `matrix_rank`).
/// At most [`MAX_NULL_SPACE_ROWS`] rows.
pub fn null_space(a: &[f64], n: usize, k: usize, tol: Option<f64>) -> Result<NullSpace> {
    if n == 0 || k == 0 {
        return Err(Error::shape(
            "A",
            "shape (n, k) with n, k >= 1",
            format!("({n}, {k})"),
        ));
    }
    check_len("A", a, n * k)?;
    check_null_space_rows(n)?;
    check_finite("A", a)?;
    if let Some(t) = tol {
        if !(t.is_finite() && t >= 0.0) {
            return Err(Error::invalid(
                "tol",
                format!("expected a finite value >= 0, got {t}"),
            ));
        }
    }
    // Pad A to n x max(n, k) so that the SVD returns all n left singular vectors.
    let cols = n.max(k);
    let mut p = DMatrix::<f64>::zeros(n, cols);
    for i in 0..n {
        for j in 0..k {
            p[(i, j)] = a[i * k + j];
        }
    }
    let svd = p.svd(true, false);
    let u = svd.u.as_ref().expect("u requested");
    let sv: Vec<f64> = svd.singular_values.iter().copied().collect();
    crate::validate::check_result("null_space (singular values of A)", &sv)?;
    crate::validate::check_result("null_space (basis)", u.as_slice())?;
    let smax = sv.iter().copied().fold(0.0, f64::max);
    let tol = tol.unwrap_or(cols as f64 * f64::EPSILON * smax);
    let mut order: Vec<usize> = (0..sv.len()).collect();
    order.sort_by(|&i, &j| sv[j].total_cmp(&sv[i]));
    let rank = sv.iter().filter(|&&s| s > tol).count().min(k);
    // Columns of U beyond the rank (in descending singular-value order) span null(A^T).
    let null_cols: Vec<usize> = order[rank..n].to_vec();
    let dim = null_cols.len();
    let mut basis = vec![0.0; n * dim];
    for (c, &j) in null_cols.iter().enumerate() {
        for i in 0..n {
            basis[i * dim + c] = u[(i, j)];
        }
    }
    let mut sorted: Vec<f64> = order.iter().map(|&i| sv[i]).collect();
    sorted.truncate(k.min(n));
    Ok(NullSpace {
        basis,
        dim,
        rank,
        tol,
        singular_values: sorted,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Lcg;

    fn at_g(a: &[f64], g: &[f64], n: usize, k: usize, m: usize) -> f64 {
        let mut worst: f64 = 0.0;
        for r in 0..k {
            for c in 0..m {
                let v: f64 = (0..n).map(|i| a[i * k + r] * g[i * m + c]).sum();
                worst = worst.max(v.abs());
            }
        }
        worst
    }

    #[test]
    fn a_transpose_g_is_zero() {
        let mut rng = Lcg(3);
        for _ in 0..500 {
            let q: Vec<f64> = (0..4).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let (mut a, mut g) = ([0.0; 3], [0.0; 6]);
            Unicycle.a(&q, &mut a);
            Unicycle.g(&q, &mut g).unwrap();
            assert!(at_g(&a, &g, 3, 1, 2) < 1e-14);
            for drive in [Drive::Front, Drive::Rear] {
                let b = Bicycle::new(2.5, drive).unwrap();
                let (mut a, mut g) = ([0.0; 8], [0.0; 8]);
                b.a(&q, &mut a);
                b.g(&q, &mut g).unwrap();
                assert!(at_g(&a, &g, 4, 2, 2) < 1e-13, "{drive:?} {q:?}");
            }
        }
    }

    #[test]
    fn rear_drive_singularity() {
        let b = Bicycle::new(1.0, Drive::Rear).unwrap();
        let mut g = [0.0; 8];
        let e = b.g(&[0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2], &mut g);
        assert!(matches!(e, Err(Error::Singular(_))));
        assert!(Bicycle::new(0.0, Drive::Rear).is_err());
    }

    #[test]
    fn null_space_of_bicycle_and_rank_deficient() {
        let b = Bicycle::new(1.3, Drive::Front).unwrap();
        let mut a = [0.0; 8];
        b.a(&[0.3, -0.2, 0.7, 0.4], &mut a);
        let ns = null_space(&a, 4, 2, None).unwrap();
        assert_eq!((ns.rank, ns.dim), (2, 2));
        assert!(at_g(&a, &ns.basis, 4, 2, 2) < 1e-14);
        // Two identical constraints: rank 1, a 3-dimensional null space.
        let a2 = [1.0, 1.0, 2.0, 2.0, 0.0, 0.0];
        let ns = null_space(&a2, 3, 2, None).unwrap();
        assert_eq!((ns.rank, ns.dim), (1, 2));
        assert!(at_g(&a2, &ns.basis, 3, 2, 2) < 1e-14);
    }
}
