//! Constrained dynamics (Siciliano et al. 2009, §11.4, eqs. 11.26–11.38).
//!
//! A mechanical system with Lagrangian `1/2 qdot^T B(q) qdot - U(q)` and Pfaffian constraints
//! `A^T(q) qdot = 0` obeys (11.28) `B qddot + n(q, qdot) = S tau + A lambda`. With `G(q)` a
//! basis of the null space of `A^T` and pseudo-velocities `v` (`qdot = G v`, 11.30), the
//! multipliers drop out (11.31) and the reduced model is (11.32)
//! `M(q) vdot + m(q, v) = G^T S tau`, `M = G^T B G`, `m = G^T B Gdot v + G^T n(q, G v)`,
//! in state-space form (11.33–11.34) [`Reduced`], a [`Model`] with state `[q, v]` and input
//! `tau`. [`pfl_torque`] is the partial feedback linearization (11.35) that leaves
//! `qdot = G v`, `vdot = a` (11.36–11.37); [`pseudo_velocities`] is (11.38).
//! [`Lagrange`] integrates (11.28) directly (multipliers from the differentiated
//! constraint), as an independent check of the reduction.

use crate::batch::{for_each_row, work, Rows};
use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::model::Model;
use crate::models::names;
use crate::scalar::Real;
use nalgebra::{DMatrix, DVector};

/// A constrained mechanical system (11.26–11.30): `n` coordinates, `k` constraints,
/// `m = n - k` inputs and pseudo-velocities.
pub trait Constrained: Send + Sync {
    /// Short name.
    fn name(&self) -> &'static str;
    /// Number of coordinates `n`.
    fn n(&self) -> usize;
    /// Number of inputs `m` (`= n - k`).
    fn m(&self) -> usize;
    /// Names of the coordinates.
    fn coord_names(&self) -> Vec<String>;
    /// Names of the pseudo-velocities.
    fn velocity_names(&self) -> Vec<String>;
    /// Names of the inputs.
    fn input_names(&self) -> Vec<String>;
    /// Inertia matrix `B(q)` (`n x n`).
    fn b<T: Real>(&self, q: &[T]) -> DMatrix<T>;
    /// `n(q, qdot)` of (11.28) (Coriolis, centrifugal, gravity).
    fn nvec<T: Real>(&self, q: &[T], qdot: &[T]) -> DVector<T>;
    /// Input matrix `S(q)` (`n x m`).
    fn s<T: Real>(&self, q: &[T]) -> DMatrix<T>;
    /// Input fields `G(q)` (`n x m`), `A^T G = 0`.
    fn g<T: Real>(&self, q: &[T]) -> DMatrix<T>;
    /// `Gdot(q) v` along `qdot = G v`.
    fn gdot_v<T: Real>(&self, q: &[T], v: &[T]) -> DVector<T>;
    /// Constraint matrix `A(q)` (`n x k`).
    fn a<T: Real>(&self, q: &[T]) -> DMatrix<T>;
    /// `(d/dt A^T(q)) qdot`, for the multiplier form (11.28).
    fn adot_t_qdot<T: Real>(&self, q: &[T], qdot: &[T]) -> DVector<T>;
    /// Reject singular configurations (default: none).
    fn check_q(&self, _q: &[f64]) -> Result<()> {
        Ok(())
    }
}

/// The unicycle with mass and yaw inertia: `B = diag(m, m, I)`, `n = 0`, inputs a driving
/// force along the heading and a yaw torque, `S = [[cos th, 0], [sin th, 0], [0, 1]]`.
/// Then `M = diag(m, I)`, `m(q, v) = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnicycleDyn {
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Yaw inertia (kg m^2), > 0.
    pub inertia: f64,
}

impl UnicycleDyn {
    /// A unicycle with mass and yaw inertia.
    pub fn new(mass: f64, inertia: f64) -> Result<Self> {
        check_positive("mass", mass)?;
        check_positive("inertia", inertia)?;
        Ok(Self { mass, inertia })
    }
}

fn mat<T: Real>(r: usize, c: usize, v: &[T]) -> DMatrix<T> {
    DMatrix::from_row_slice(r, c, v)
}

impl Constrained for UnicycleDyn {
    fn name(&self) -> &'static str {
        "unicycle_dynamic"
    }
    fn n(&self) -> usize {
        3
    }
    fn m(&self) -> usize {
        2
    }
    fn coord_names(&self) -> Vec<String> {
        names(&["x", "y", "th"])
    }
    fn velocity_names(&self) -> Vec<String> {
        names(&["v", "w"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["force", "torque"])
    }
    fn b<T: Real>(&self, _q: &[T]) -> DMatrix<T> {
        let (m, i) = (T::c(self.mass), T::c(self.inertia));
        DMatrix::from_diagonal(&DVector::from_vec(vec![m, m, i]))
    }
    fn nvec<T: Real>(&self, _q: &[T], _qd: &[T]) -> DVector<T> {
        DVector::zeros(3)
    }
    fn s<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        self.g(q)
    }
    fn g<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        let (s, c) = q[2].sin_cos();
        let (o, z) = (T::one(), T::zero());
        mat(3, 2, &[c, z, s, z, z, o])
    }
    fn gdot_v<T: Real>(&self, q: &[T], v: &[T]) -> DVector<T> {
        let (s, c) = q[2].sin_cos();
        DVector::from_vec(vec![-s * v[1] * v[0], c * v[1] * v[0], T::zero()])
    }
    fn a<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        let (s, c) = q[2].sin_cos();
        mat(3, 1, &[s, -c, T::zero()])
    }
    fn adot_t_qdot<T: Real>(&self, q: &[T], qd: &[T]) -> DVector<T> {
        let (s, c) = q[2].sin_cos();
        DVector::from_vec(vec![qd[2] * (c * qd[0] + s * qd[1])])
    }
}

/// The rear-wheel-drive bicycle (11.19) with mass, yaw inertia and steering inertia:
/// `B = diag(m, m, I, J)`, `n = 0`, inputs a driving force along the heading at the rear
/// wheel and a steering torque, `S = [[cos th, 0], [sin th, 0], [0, 0], [0, 1]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BicycleDyn {
    /// Wheelbase (m), > 0.
    pub wheelbase: f64,
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Yaw inertia (kg m^2), > 0.
    pub inertia: f64,
    /// Steering inertia (kg m^2), > 0.
    pub steer_inertia: f64,
}

impl BicycleDyn {
    /// A bicycle with its masses and inertias.
    pub fn new(wheelbase: f64, mass: f64, inertia: f64, steer_inertia: f64) -> Result<Self> {
        check_positive("wheelbase", wheelbase)?;
        check_positive("mass", mass)?;
        check_positive("inertia", inertia)?;
        check_positive("steer_inertia", steer_inertia)?;
        Ok(Self {
            wheelbase,
            mass,
            inertia,
            steer_inertia,
        })
    }
}

impl Constrained for BicycleDyn {
    fn name(&self) -> &'static str {
        "bicycle_dynamic"
    }
    fn n(&self) -> usize {
        4
    }
    fn m(&self) -> usize {
        2
    }
    fn coord_names(&self) -> Vec<String> {
        names(&["x", "y", "th", "phi"])
    }
    fn velocity_names(&self) -> Vec<String> {
        names(&["v", "w"])
    }
    fn input_names(&self) -> Vec<String> {
        names(&["force", "steer_torque"])
    }
    fn b<T: Real>(&self, _q: &[T]) -> DMatrix<T> {
        let d = [self.mass, self.mass, self.inertia, self.steer_inertia].map(T::c);
        DMatrix::from_diagonal(&DVector::from_row_slice(&d))
    }
    fn nvec<T: Real>(&self, _q: &[T], _qd: &[T]) -> DVector<T> {
        DVector::zeros(4)
    }
    fn s<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        let (s, c) = q[2].sin_cos();
        let (o, z) = (T::one(), T::zero());
        mat(4, 2, &[c, z, s, z, z, z, z, o])
    }
    fn g<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        let (s, c) = q[2].sin_cos();
        let (o, z) = (T::one(), T::zero());
        mat(
            4,
            2,
            &[c, z, s, z, q[3].tan() / T::c(self.wheelbase), z, z, o],
        )
    }
    fn gdot_v<T: Real>(&self, q: &[T], v: &[T]) -> DVector<T> {
        let (s, c) = q[2].sin_cos();
        let l = T::c(self.wheelbase);
        let thd = q[3].tan() / l * v[0];
        let cf = q[3].cos();
        DVector::from_vec(vec![
            -s * thd * v[0],
            c * thd * v[0],
            v[1] / (cf * cf * l) * v[0],
            T::zero(),
        ])
    }
    fn a<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        let (s, c) = q[2].sin_cos();
        let (sp, cp) = (q[2] + q[3]).sin_cos();
        let z = T::zero();
        mat(
            4,
            2,
            &[s, sp, -c, -cp, z, -T::c(self.wheelbase) * q[3].cos(), z, z],
        )
    }
    fn adot_t_qdot<T: Real>(&self, q: &[T], qd: &[T]) -> DVector<T> {
        let (s, c) = q[2].sin_cos();
        let (sp, cp) = (q[2] + q[3]).sin_cos();
        let l = T::c(self.wheelbase);
        DVector::from_vec(vec![
            qd[2] * (c * qd[0] + s * qd[1]),
            (qd[2] + qd[3]) * (cp * qd[0] + sp * qd[1]) + l * q[3].sin() * qd[3] * qd[2],
        ])
    }
    fn check_q(&self, q: &[f64]) -> Result<()> {
        if q[3].cos().abs() < super::constraints::SINGULAR_COS {
            return Err(super::constraints::singular_phi(q[3]));
        }
        Ok(())
    }
}

/// The reduced terms at `(q, v)`: `M(q)`, `m(q, v)` and `G^T S`.
pub fn reduced_terms<T: Real, S: Constrained>(
    sys: &S,
    q: &[T],
    v: &[T],
) -> (DMatrix<T>, DVector<T>, DMatrix<T>) {
    let g = sys.g(q);
    let b = sys.b(q);
    let vv = DVector::from_row_slice(v);
    let qd = &g * &vv;
    let gt = g.transpose();
    let mm = &gt * &b * &g;
    let mv = &gt * (&b * sys.gdot_v(q, v)) + &gt * sys.nvec(q, qd.as_slice());
    let gts = &gt * sys.s(q);
    (mm, mv, gts)
}

fn check_args<S: Constrained>(sys: &S, q: &[f64], v: &[f64], vname: &str) -> Result<()> {
    check_len("q", q, sys.n())?;
    check_len(vname, v, sys.m())?;
    check_finite("q", q)?;
    check_finite(vname, v)?;
    sys.check_q(q)
}

/// The partial feedback linearization (11.35): `tau = (G^T S)^{-1} (M a + m)`. A singular
/// (or numerically singular, reciprocal condition < 1e-12) `G^T S` is an error.
pub fn pfl_torque<S: Constrained>(sys: &S, q: &[f64], v: &[f64], a: &[f64]) -> Result<Vec<f64>> {
    check_args(sys, q, v, "v")?;
    check_len("a", a, sys.m())?;
    check_finite("a", a)?;
    let (mm, mv, gts) = reduced_terms(sys, q, v);
    let sv = gts.singular_values();
    let (smax, smin) = (sv.max(), sv.min());
    if smin.is_nan() || smin <= 1e-12 * smax {
        return Err(Error::Singular(format!(
            "G^T(q) S(q) is singular at q = {q:?} (singular values {:?}); partial feedback linearization (11.35) needs det(G^T S) != 0",
            sv.as_slice()
        )));
    }
    let rhs = &mm * DVector::from_row_slice(a) + mv;
    let tau = gts
        .lu()
        .solve(&rhs)
        .ok_or_else(|| Error::Singular("G^T S".into()))?;
    crate::validate::check_result("pfl", tau.as_slice())?;
    Ok(tau.as_slice().to_vec())
}

/// A batched operation of [`reduced_rows`]: each argument one shared row or one per row.
#[derive(Clone, Copy, Debug)]
pub enum ReducedOp<'a> {
    /// [`pfl_torque`] at `(q, v, a)`: `m` torques per row.
    Pfl {
        /// Pseudo-velocities `v`, rows of `m`.
        v: Rows<'a>,
        /// Pseudo-accelerations `a`, rows of `m`.
        a: Rows<'a>,
    },
    /// [`pseudo_velocities`] at `(q, qdot)`: `m` values per row.
    Pseudo {
        /// Velocities `qdot`, rows of `n`.
        qdot: Rows<'a>,
    },
}

/// [`pfl_torque`] or [`pseudo_velocities`] for the rows of `q` (`N` rows of `n`), in
/// parallel, into `out` (`N m`); an error names its row.
pub fn reduced_rows<S: Constrained>(
    sys: &S,
    q: &[f64],
    op: ReducedOp<'_>,
    out: &mut [f64],
) -> Result<()> {
    let (n, m) = (sys.n(), sys.m());
    let rows = q.len().checked_div(n).unwrap_or(0);
    if rows * n != q.len() {
        return Err(Error::shape(
            "q",
            format!("rows of length n = {n}"),
            format!("{} values", q.len()),
        ));
    }
    match op {
        ReducedOp::Pfl { v, a } => {
            v.check_len("v", rows, m)?;
            a.check_len("a", rows, m)?;
        }
        ReducedOp::Pseudo { qdot } => qdot.check_len("qdot", rows, n)?,
    }
    for_each_row(
        &work::NONHOLONOMIC,
        rows,
        out,
        m,
        || (),
        |_, r, o| {
            let qr = &q[r * n..(r + 1) * n];
            let res = match op {
                ReducedOp::Pfl { v, a } => pfl_torque(sys, qr, v.row(r, m), a.row(r, m)),
                ReducedOp::Pseudo { qdot } => pseudo_velocities(sys, qr, qdot.row(r, n)),
            };
            o.copy_from_slice(&res.map_err(|e| e.at_row(r))?);
            Ok(())
        },
    )
}

/// Pseudo-velocities (11.38): `v = (G^T G)^{-1} G^T qdot` (least squares if `qdot` violates
/// the constraints).
pub fn pseudo_velocities<S: Constrained>(sys: &S, q: &[f64], qdot: &[f64]) -> Result<Vec<f64>> {
    check_len("q", q, sys.n())?;
    check_len("qdot", qdot, sys.n())?;
    check_finite("q", q)?;
    check_finite("qdot", qdot)?;
    sys.check_q(q)?;
    let g: DMatrix<f64> = sys.g(q);
    let gt = g.transpose();
    let v = (&gt * &g)
        .cholesky()
        .ok_or_else(|| Error::Singular(format!("G^T G is singular at q = {q:?}")))?
        .solve(&(&gt * DVector::from_row_slice(qdot)));
    crate::validate::check_result("pseudo_velocities", v.as_slice())?;
    Ok(v.as_slice().to_vec())
}

/// The state-space reduced model (11.33–11.34) as a [`Model`]: state `[q, v]`, input `tau`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reduced<S> {
    /// The constrained system.
    pub sys: S,
}

impl<S: Constrained> Model for Reduced<S> {
    fn name(&self) -> &'static str {
        self.sys.name()
    }
    fn nx(&self) -> usize {
        self.sys.n() + self.sys.m()
    }
    fn nu(&self) -> usize {
        self.sys.m()
    }
    fn ne(&self) -> usize {
        0
    }
    fn state_names(&self) -> Vec<String> {
        let mut v = self.sys.coord_names();
        v.extend(self.sys.velocity_names());
        v
    }
    fn input_names(&self) -> Vec<String> {
        self.sys.input_names()
    }
    fn disturbance_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn rhs<T: Real>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let n = self.sys.n();
        let (q, v) = x.split_at(n);
        let (mm, mv, gts) = reduced_terms(&self.sys, q, v);
        let qd = self.sys.g(q) * DVector::from_row_slice(v);
        let f = gts * DVector::from_row_slice(u) - mv;
        let vd = mm
            .lu()
            .solve(&f)
            .unwrap_or_else(|| DVector::from_element(v.len(), T::c(f64::NAN)));
        xdot[..n].copy_from_slice(qd.as_slice());
        xdot[n..].copy_from_slice(vd.as_slice());
    }
    fn check_state(&self, x: &[f64]) -> Result<()> {
        self.sys.check_q(&x[..self.sys.n()])
    }
}

/// The constrained dynamics (11.28) in multiplier form, as a [`Model`]: state `[q, qdot]`,
/// input `tau`; `[B -A; A^T 0] [qddot; lambda] = [S tau - n; -(d/dt A^T) qdot]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lagrange<S> {
    /// The constrained system.
    pub sys: S,
}

/// The multipliers `lambda` and accelerations `qddot` of (11.28) at `(q, qdot, tau)`.
pub fn lagrange_accel<T: Real, S: Constrained>(
    sys: &S,
    q: &[T],
    qd: &[T],
    tau: &[T],
) -> Option<(DVector<T>, DVector<T>)> {
    let n = sys.n();
    let a = sys.a(q);
    let k = a.ncols();
    let mut kkt = DMatrix::<T>::zeros(n + k, n + k);
    kkt.view_mut((0, 0), (n, n)).copy_from(&sys.b(q));
    kkt.view_mut((0, n), (n, k)).copy_from(&(-&a));
    kkt.view_mut((n, 0), (k, n)).copy_from(&a.transpose());
    let mut r = DVector::<T>::zeros(n + k);
    let f = sys.s(q) * DVector::from_row_slice(tau) - sys.nvec(q, qd);
    r.rows_mut(0, n).copy_from(&f);
    r.rows_mut(n, k).copy_from(&(-sys.adot_t_qdot(q, qd)));
    let sol = kkt.lu().solve(&r)?;
    Some((sol.rows(0, n).into_owned(), sol.rows(n, k).into_owned()))
}

impl<S: Constrained> Model for Lagrange<S> {
    fn name(&self) -> &'static str {
        "lagrange"
    }
    fn nx(&self) -> usize {
        2 * self.sys.n()
    }
    fn nu(&self) -> usize {
        self.sys.m()
    }
    fn ne(&self) -> usize {
        0
    }
    fn state_names(&self) -> Vec<String> {
        let mut v = self.sys.coord_names();
        v.extend(self.sys.coord_names().iter().map(|s| format!("{s}_dot")));
        v
    }
    fn input_names(&self) -> Vec<String> {
        self.sys.input_names()
    }
    fn disturbance_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn rhs<T: Real>(&self, x: &[T], u: &[T], _e: &[T], xdot: &mut [T]) {
        let n = self.sys.n();
        let (q, qd) = x.split_at(n);
        xdot[..n].copy_from_slice(qd);
        match lagrange_accel(&self.sys, q, qd, u) {
            Some((qdd, _)) => xdot[n..].copy_from_slice(qdd.as_slice()),
            None => xdot[n..].iter_mut().for_each(|v| *v = T::c(f64::NAN)),
        }
    }
}

crate::models::params::param_set! {
    /// Parameters of [`UnicycleDyn`]. Defaults: `m = 1` kg, `I = 0.1` kg m^2.
    pub struct UnicycleDynParams {
        /// Mass `m` (kg).
        pub mass: f64 = 1.0,
        /// Yaw inertia `I` (kg m^2).
        pub inertia: f64 = 0.1,
    }
}

impl crate::models::params::FromParams for Reduced<UnicycleDyn> {
    type Params = UnicycleDynParams;
    fn from_params(p: &UnicycleDynParams) -> Result<Self> {
        Ok(Reduced {
            sys: UnicycleDyn::new(p.mass, p.inertia)?,
        })
    }
}

crate::models::params::param_set! {
    /// Parameters of [`BicycleDyn`]. Defaults: wheelbase 1 m, `m = 1` kg, yaw inertia
    /// 0.1 kg m^2, steering inertia 0.01 kg m^2.
    pub struct BicycleDynParams {
        /// Wheelbase `l` (m).
        pub wheelbase: f64 = 1.0,
        /// Mass `m` (kg).
        pub mass: f64 = 1.0,
        /// Yaw inertia (kg m^2).
        pub inertia: f64 = 0.1,
        /// Steering inertia (kg m^2).
        pub steer_inertia: f64 = 0.01,
    }
}

impl crate::models::params::FromParams for Reduced<BicycleDyn> {
    type Params = BicycleDynParams;
    fn from_params(p: &BicycleDynParams) -> Result<Self> {
        Ok(Reduced {
            sys: BicycleDyn::new(p.wheelbase, p.mass, p.inertia, p.steer_inertia)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::dopri5::{solve, Options};
    use crate::testing::Lcg;

    #[test]
    fn pfl_gives_vdot_equal_a() {
        let mut rng = Lcg(17);
        let uni = Reduced {
            sys: UnicycleDyn::new(3.0, 0.4).unwrap(),
        };
        let bike = Reduced {
            sys: BicycleDyn::new(2.5, 1200.0, 1800.0, 5.0).unwrap(),
        };
        for _ in 0..200 {
            let a = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
            let v = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
            let q = [
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.2, 1.2),
            ];
            let tau = pfl_torque(&uni.sys, &q[..3], &v, &a).unwrap();
            let x: Vec<f64> = q[..3].iter().chain(&v).copied().collect();
            let mut xd = [0.0; 5];
            uni.rhs(&x, &tau, &[], &mut xd);
            assert!((xd[3] - a[0]).abs() < 1e-10 && (xd[4] - a[1]).abs() < 1e-10);
            let tau = pfl_torque(&bike.sys, &q, &v, &a).unwrap();
            let x: Vec<f64> = q.iter().chain(&v).copied().collect();
            let mut xd = [0.0; 6];
            bike.rhs(&x, &tau, &[], &mut xd);
            assert!(
                (xd[4] - a[0]).abs() < 1e-10 && (xd[5] - a[1]).abs() < 1e-10,
                "{xd:?} {a:?}"
            );
            // Pseudo-velocities invert qdot = G v.
            let vb = pseudo_velocities(&bike.sys, &q, &xd[..4]).unwrap();
            assert!((vb[0] - v[0]).abs() < 1e-12 && (vb[1] - v[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn reduced_agrees_with_lagrange_multipliers() {
        let opts = Options {
            rtol: 1e-11,
            atol: 1e-12,
            ..Options::default()
        };
        let t_eval = [0.0, 1.0, 2.0, 3.0];
        for (sysq, tau) in [([0.2, -0.5, 0.7, 0.0], [1.5, -0.3])] {
            let u = UnicycleDyn::new(2.0, 0.3).unwrap();
            let v0 = [0.5, 0.8];
            let q0 = &sysq[..3];
            let xr: Vec<f64> = q0.iter().chain(&v0).copied().collect();
            let g: DMatrix<f64> = u.g(q0);
            let qd0 = &g * DVector::from_row_slice(&v0);
            let xl: Vec<f64> = q0.iter().chain(qd0.iter()).copied().collect();
            let sr = solve(
                &Reduced { sys: u },
                &xr,
                &tau,
                (0.0, 3.0),
                Some(&t_eval),
                &opts,
            )
            .unwrap();
            let sl = solve(
                &Lagrange { sys: u },
                &xl,
                &tau,
                (0.0, 3.0),
                Some(&t_eval),
                &opts,
            )
            .unwrap();
            for k in 0..t_eval.len() {
                let (r, l) = (&sr.x[5 * k..5 * k + 5], &sl.x[6 * k..6 * k + 6]);
                for i in 0..3 {
                    assert!(
                        (r[i] - l[i]).abs() < 1e-8,
                        "t={} q{i}: {} vs {}",
                        t_eval[k],
                        r[i],
                        l[i]
                    );
                }
                let v = pseudo_velocities(&u, &l[..3], &l[3..]).unwrap();
                assert!((v[0] - r[3]).abs() < 1e-8 && (v[1] - r[4]).abs() < 1e-8);
                // The multiplier solution keeps the rolling constraint.
                let a: DMatrix<f64> = u.a(&l[..3]);
                let c = (a.transpose() * DVector::from_row_slice(&l[3..]))[0];
                assert!(c.abs() < 1e-8);
            }
        }
    }

    #[test]
    fn bicycle_reduced_agrees_with_lagrange() {
        let opts = Options {
            rtol: 1e-11,
            atol: 1e-12,
            ..Options::default()
        };
        let b = BicycleDyn::new(2.0, 3.0, 1.5, 0.2).unwrap();
        let (q0, v0, tau) = ([0.1, 0.2, 0.3, 0.2], [1.0, 0.1], [0.5, -0.05]);
        let g: DMatrix<f64> = b.g(&q0);
        let qd0 = &g * DVector::from_row_slice(&v0);
        let xr: Vec<f64> = q0.iter().chain(&v0).copied().collect();
        let xl: Vec<f64> = q0.iter().chain(qd0.iter()).copied().collect();
        let te = [0.0, 1.0, 2.0];
        let sr = solve(&Reduced { sys: b }, &xr, &tau, (0.0, 2.0), Some(&te), &opts).unwrap();
        let sl = solve(
            &Lagrange { sys: b },
            &xl,
            &tau,
            (0.0, 2.0),
            Some(&te),
            &opts,
        )
        .unwrap();
        for k in 0..te.len() {
            for i in 0..4 {
                assert!((sr.x[6 * k + i] - sl.x[8 * k + i]).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn singular_gts_is_an_error() {
        struct Bad(UnicycleDyn);
        impl Constrained for Bad {
            fn name(&self) -> &'static str {
                "bad"
            }
            fn n(&self) -> usize {
                3
            }
            fn m(&self) -> usize {
                2
            }
            fn coord_names(&self) -> Vec<String> {
                self.0.coord_names()
            }
            fn velocity_names(&self) -> Vec<String> {
                self.0.velocity_names()
            }
            fn input_names(&self) -> Vec<String> {
                self.0.input_names()
            }
            fn b<T: Real>(&self, q: &[T]) -> DMatrix<T> {
                self.0.b(q)
            }
            fn nvec<T: Real>(&self, q: &[T], qd: &[T]) -> DVector<T> {
                self.0.nvec(q, qd)
            }
            fn s<T: Real>(&self, _q: &[T]) -> DMatrix<T> {
                let (o, z) = (T::one(), T::zero());
                mat(3, 2, &[z, z, z, z, o, o])
            }
            fn g<T: Real>(&self, q: &[T]) -> DMatrix<T> {
                self.0.g(q)
            }
            fn gdot_v<T: Real>(&self, q: &[T], v: &[T]) -> DVector<T> {
                self.0.gdot_v(q, v)
            }
            fn a<T: Real>(&self, q: &[T]) -> DMatrix<T> {
                self.0.a(q)
            }
            fn adot_t_qdot<T: Real>(&self, q: &[T], qd: &[T]) -> DVector<T> {
                self.0.adot_t_qdot(q, qd)
            }
        }
        let e = pfl_torque(
            &Bad(UnicycleDyn::new(1.0, 1.0).unwrap()),
            &[0.0; 3],
            &[0.0; 2],
            &[1.0, 0.0],
        );
        assert!(matches!(e, Err(Error::Singular(_))), "{e:?}");
    }

    #[test]
    fn reduced_model_in_rollout() {
        // The state-space form is a Model: a batched rollout of the unicycle with mass and
        // inertia under constant tau gives v = v0 + diag(1/m, 1/I) tau t and qdot = G v.
        use crate::integrate::Integrator;
        use crate::rollout::{rollout, RolloutArgs};
        let (m, i) = (2.0, 0.5);
        let model = Reduced {
            sys: UnicycleDyn::new(m, i).unwrap(),
        };
        let (steps, dt) = (200, 0.01);
        let x0 = [0.0, 0.0, 0.3, 1.0, 0.2, 0.5, -1.0, 1.0, 0.0, 0.0];
        let tau: Vec<f64> = (0..steps).flat_map(|_| [0.4, -0.1]).collect();
        let args = RolloutArgs {
            x0: Rows::PerRow(&x0),
            inputs: Rows::Shared(&tau),
            n: 2,
            steps,
            dt,
            additive: None,
            disturbance: None,
            seed: 0,
            first_particle: 0,
        };
        let mut out = vec![0.0; 2 * (steps + 1) * 5];
        rollout(&model, Integrator::Rk4, &args, &mut out).unwrap();
        for p in 0..2 {
            let traj = &out[p * (steps + 1) * 5..(p + 1) * (steps + 1) * 5];
            let last = &traj[steps * 5..];
            let t = steps as f64 * dt;
            assert!((last[3] - (x0[5 * p + 3] + 0.4 / m * t)).abs() < 1e-12);
            assert!((last[4] - (x0[5 * p + 4] - 0.1 / i * t)).abs() < 1e-12);
            for k in 1..steps {
                let (a, b, c) = (
                    &traj[(k - 1) * 5..k * 5],
                    &traj[k * 5..k * 5 + 5],
                    &traj[(k + 1) * 5..(k + 2) * 5],
                );
                let qd = [
                    (c[0] - a[0]) / (2.0 * dt),
                    (c[1] - a[1]) / (2.0 * dt),
                    (c[2] - a[2]) / (2.0 * dt),
                ];
                let g = [b[2].cos() * b[3], b[2].sin() * b[3], b[4]];
                for j in 0..3 {
                    assert!((qd[j] - g[j]).abs() < 1e-3, "k={k} j={j}");
                }
            }
        }
    }
}
