//! A linear model `(A, B, G)` with runtime sizes, continuous or discrete, that plugs into
//! the same step / rollout / Jacobian / noise machinery as every other [`Model`].
//!
//! - **continuous**: `xdot = A x + B u + G e`; the step comes from the integrator, with
//!   `u` and `e` held constant over the step (so `e` is a continuous disturbance, e.g. a
//!   force, of dimension `ne = columns of G`; `G` defaults to the identity, `ne = nx`);
//! - **discrete** with sample period `dt`: `x_t = Ad x_{t-1} + Bd u_t + Gd e_t` (the
//!   discrete linear model `x_t = A x_{t-1} + B u_t + ε_t` of
//!   docs/theory/motion-models.md#linear-and-nonlinear with `Gd = I`), computed by
//!   [`Model::discrete_step`]; the integrator and the `dt` passed to the step are not
//!   used (one step is one sample). Its [`Model::rhs`] is the difference quotient
//!   `((Ad - I) x + Bd u + Gd e) / dt`, so that an Euler step of length `dt` is the
//!   discrete step.
//!
//! [`LinearSystem::discretized`] turns a continuous system into a discrete one by a
//! [`Method`]; `G` is discretized with `B` (the disturbance is held like the input).
//! For white-noise disturbances, the discrete covariance is
//! [`crate::linear::van_loan::van_loan`]'s.

use super::discretize::{check_dt, discretize, Method};
use super::expm::{check_finite_matrix, check_square};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::models::params::{param_set, FromParams};
use crate::scalar::Real;
use nalgebra::DMatrix;

/// Continuous or discrete time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Time {
    /// `xdot = A x + B u + G e`.
    Continuous,
    /// `x_t = A x_{t-1} + B u_t + G e_t`, sample period `dt` (s).
    Discrete {
        /// Sample period (s).
        dt: f64,
    },
}

/// A linear system (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSystem {
    nx: usize,
    nu: usize,
    ne: usize,
    /// Row-major `nx x nx`.
    a: Vec<f64>,
    /// Row-major `nx x nu`.
    b: Vec<f64>,
    /// Row-major `nx x ne`.
    g: Vec<f64>,
    time: Time,
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

impl LinearSystem {
    /// A system from `A` (`n x n`), `B` (`n x m`) and optional `G` (`n x q`, default `I`).
    pub fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        g: Option<&DMatrix<f64>>,
        time: Time,
    ) -> Result<Self> {
        check_square("A", a)?;
        let n = a.nrows();
        if n == 0 {
            return Err(Error::shape("A", "at least one state", "shape (0, 0)"));
        }
        if b.nrows() != n {
            return Err(Error::shape(
                "B",
                format!("{n} rows (A is {n} x {n})"),
                format!("shape ({}, {})", b.nrows(), b.ncols()),
            ));
        }
        check_finite_matrix("B", b)?;
        let g = match g {
            Some(g) => {
                if g.nrows() != n {
                    return Err(Error::shape(
                        "G",
                        format!("{n} rows (A is {n} x {n})"),
                        format!("shape ({}, {})", g.nrows(), g.ncols()),
                    ));
                }
                check_finite_matrix("G", g)?;
                g.clone()
            }
            None => DMatrix::identity(n, n),
        };
        if let Time::Discrete { dt } = time {
            check_dt(dt)?;
        }
        Ok(Self {
            nx: n,
            nu: b.ncols(),
            ne: g.ncols(),
            a: row_major(a),
            b: row_major(b),
            g: row_major(&g),
            time,
        })
    }

    /// A continuous system `xdot = A x + B u + G e`.
    pub fn continuous(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        g: Option<&DMatrix<f64>>,
    ) -> Result<Self> {
        Self::new(a, b, g, Time::Continuous)
    }

    /// A discrete system `x_t = A x_{t-1} + B u_t + G e_t` with sample period `dt`.
    pub fn discrete(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        g: Option<&DMatrix<f64>>,
        dt: f64,
    ) -> Result<Self> {
        Self::new(a, b, g, Time::Discrete { dt })
    }

    /// The discrete system obtained from this continuous one by `method` over `dt`;
    /// `[B G]` is discretized together, so `Gd` holds `e` like `u`.
    pub fn discretized(&self, dt: f64, method: Method) -> Result<Self> {
        if self.is_discrete() {
            return Err(Error::invalid("system", "is already discrete"));
        }
        let mut bg = DMatrix::<f64>::zeros(self.nx, self.nu + self.ne);
        bg.view_mut((0, 0), (self.nx, self.nu)).copy_from(&self.b());
        bg.view_mut((0, self.nu), (self.nx, self.ne))
            .copy_from(&self.g());
        let (ad, bgd) = discretize(&self.a(), &bg, dt, method, None)?;
        let bd = bgd.columns(0, self.nu).into_owned();
        let gd = bgd.columns(self.nu, self.ne).into_owned();
        Self::discrete(&ad, &bd, Some(&gd), dt)
    }

    /// `A` (or `Ad`).
    pub fn a(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.nx, self.nx, &self.a)
    }
    /// `B` (or `Bd`).
    pub fn b(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.nx, self.nu, &self.b)
    }
    /// `G` (or `Gd`).
    pub fn g(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.nx, self.ne, &self.g)
    }
    /// Continuous or discrete.
    pub fn time(&self) -> Time {
        self.time
    }
    /// Whether the system is discrete.
    pub fn is_discrete(&self) -> bool {
        matches!(self.time, Time::Discrete { .. })
    }

    /// `out = A x + B u + G e` (generic over the scalar).
    #[inline(always)]
    fn affine<T: Real>(&self, x: &[T], u: &[T], e: &[T], out: &mut [T]) {
        let (nx, nu, ne) = (self.nx, self.nu, self.ne);
        for (i, o) in out.iter_mut().enumerate().take(nx) {
            let mut s = T::zero();
            let ar = &self.a[i * nx..(i + 1) * nx];
            for (aij, xj) in ar.iter().zip(x) {
                if *aij != 0.0 {
                    s += T::c(*aij) * *xj;
                }
            }
            let br = &self.b[i * nu..(i + 1) * nu];
            for (bij, uj) in br.iter().zip(u) {
                if *bij != 0.0 {
                    s += T::c(*bij) * *uj;
                }
            }
            let gr = &self.g[i * ne..(i + 1) * ne];
            for (gij, ej) in gr.iter().zip(e) {
                if *gij != 0.0 {
                    s += T::c(*gij) * *ej;
                }
            }
            *o = s;
        }
    }
}

param_set! {
    /// The parameters of a [`LinearSystem`] (docs/models/linear.md): the matrices and how
    /// to read them. With neither `A` nor `B`, the one-state integrator `xdot = u`
    /// (`A = [0]`, `B = [1]`).
    pub struct LinearSystemParams {
        /// `A` (`n x n`).
        pub A: Option<DMatrix<f64>> = None,
        /// `B` (`n x m`).
        pub B: Option<DMatrix<f64>> = None,
        /// `G` (`n x q`; `None`: the identity).
        pub G: Option<DMatrix<f64>> = None,
        /// The sample period (s) of a discrete system, or the step a continuous one is
        /// discretized over by `method`; a continuous system takes its `dt` at each step.
        pub dt: Option<f64> = None,
        /// `A`, `B`, `G` are discrete already (sample period `dt`).
        pub discrete: bool = false,
        /// Discretize the continuous `(A, B, G)` over `dt` by this [`Method`] when built.
        pub method: Option<String> = None,
    }
}

impl FromParams for LinearSystem {
    type Params = LinearSystemParams;
    fn from_params(p: &LinearSystemParams) -> Result<Self> {
        let required = |k: &str, other: &str| {
            Error::invalid(k, format!("parameter {k} is required with {other}"))
        };
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let (a, b) = match (&p.A, &p.B) {
            (None, None) => (one(0.0), one(1.0)),
            (Some(a), Some(b)) => (a.clone(), b.clone()),
            (None, Some(_)) => return Err(required("A", "B")),
            (Some(_), None) => return Err(required("B", "A")),
        };
        let g = p.G.as_ref();
        match (p.discrete, &p.method, p.dt) {
            (true, Some(_), _) => Err(Error::invalid(
                "method",
                "give discrete = true (A, B already discrete) or a method (to discretize), not both",
            )),
            (true, None, Some(dt)) => Self::discrete(&a, &b, g, dt),
            (true, None, None) => Err(Error::invalid(
                "dt",
                "the sample period is required with discrete = true",
            )),
            (false, Some(m), Some(dt)) => {
                let method = Method::from_name(m)?;
                Self::continuous(&a, &b, g)?.discretized(dt, method)
            }
            (false, Some(_), None) => Err(Error::invalid(
                "dt",
                "required with a method (the step to discretize over)",
            )),
            (false, None, Some(_)) => Err(Error::invalid(
                "dt",
                "only used with discrete = true or a method; a continuous system takes dt at each step",
            )),
            (false, None, None) => Self::continuous(&a, &b, g),
        }
    }
}

impl Model for LinearSystem {
    fn name(&self) -> &'static str {
        "linear_system"
    }
    fn nx(&self) -> usize {
        self.nx
    }
    fn nu(&self) -> usize {
        self.nu
    }
    fn ne(&self) -> usize {
        self.ne
    }
    fn state_names(&self) -> Vec<String> {
        (0..self.nx).map(|i| format!("x{i}")).collect()
    }
    fn input_names(&self) -> Vec<String> {
        (0..self.nu).map(|i| format!("u{i}")).collect()
    }
    fn disturbance_names(&self) -> Vec<String> {
        (0..self.ne).map(|i| format!("e{i}")).collect()
    }
    #[inline(always)]
    fn rhs<T: Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        self.affine(x, u, e, xdot);
        if let Time::Discrete { dt } = self.time {
            let inv = T::c(1.0 / dt);
            for (o, xi) in xdot.iter_mut().zip(x) {
                *o = (*o - *xi) * inv;
            }
        }
    }
    fn check_dt(&self, dt: f64) -> Result<()> {
        match self.time {
            Time::Discrete { dt: period } if (dt - period).abs() > 1e-9 * period.abs() => {
                Err(Error::invalid(
                    "dt",
                    format!("this discrete LinearSystem has sample period {period}, got dt = {dt}"),
                ))
            }
            _ => Ok(()),
        }
    }
    #[inline(always)]
    fn discrete_step<T: Real>(&self, x: &[T], u: &[T], e: &[T], _dt: T, out: &mut [T]) -> bool {
        match self.time {
            Time::Continuous => false,
            Time::Discrete { .. } => {
                self.affine(x, u, e, out);
                true
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::model::{step, workspace_len};

    #[test]
    fn the_parameters_hold_the_rules() {
        use crate::models::params::{build, Value};
        let rows = |r: &[&[f64]]| Value::Rows(r.iter().map(|r| r.to_vec()).collect());
        let b = |given: Vec<(&str, Value)>| {
            build::<LinearSystem>(
                "linear_system",
                given.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
            )
        };
        let err = |given: Vec<(&str, Value)>| b(given).unwrap_err().to_string();
        // no matrices: the integrator xdot = u
        let s = b(vec![]).unwrap();
        assert_eq!(
            (s.a(), s.b(), s.is_discrete()),
            (
                DMatrix::zeros(1, 1),
                DMatrix::from_element(1, 1, 1.0),
                false
            )
        );
        let ab = || {
            vec![
                ("A", rows(&[&[0.0, 1.0], &[0.0, -0.5]])),
                ("B", rows(&[&[0.0], &[0.5]])),
            ]
        };
        let c = b(ab()).unwrap();
        assert_eq!(c.a(), DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -0.5]));
        // method + dt: discretized, as LinearSystem::discretized does
        let mut g = ab();
        g.extend([
            ("dt", Value::Num(0.1)),
            ("method", Value::Name("zoh".into())),
        ]);
        assert_eq!(b(g).unwrap(), c.discretized(0.1, Method::Zoh).unwrap());
        let mut g = ab();
        g.extend([("dt", Value::Num(0.1)), ("discrete", Value::Flag(true))]);
        let d = b(g).unwrap();
        assert_eq!((d.a(), d.is_discrete()), (c.a(), true));
        assert_eq!(
            err(vec![("B", rows(&[&[1.0]]))]),
            "A: parameter A is required with B"
        );
        let mut g = ab();
        g.push(("discrete", Value::Flag(true)));
        assert!(err(g).starts_with("dt: the sample period is required"));
        let mut g = ab();
        g.push(("dt", Value::Num(0.1)));
        assert!(err(g).starts_with("dt: only used with"));
        let mut g = ab();
        g.extend([
            ("dt", Value::Num(0.1)),
            ("discrete", Value::Flag(true)),
            ("method", Value::Name("zoh".into())),
        ]);
        assert!(err(g).contains("not both"));
        let mut g = ab();
        g.extend([
            ("dt", Value::Num(0.1)),
            ("method", Value::Name("bogus".into())),
        ]);
        assert!(err(g).starts_with("method: expected one of"));
        assert!(err(vec![("A", rows(&[&[1.0, 2.0]])), ("B", rows(&[&[1.0]]))]).contains("square"));
        assert!(err(vec![
            ("A", rows(&[&[1.0, 2.0], &[3.0]])),
            ("B", rows(&[&[1.0]]))
        ])
        .starts_with(
            "A: expected a matrix (rows of 2 numbers like row 0), got row 1 of 1 numbers"
        ));
        assert!(
            err(vec![("A", Value::List(vec![1.0])), ("B", rows(&[&[1.0]]))])
                .starts_with("A: expected a matrix")
        );
    }

    #[test]
    fn continuous_and_discrete_steps() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 0.5]);
        let sys = LinearSystem::continuous(&a, &b, None).unwrap();
        assert_eq!((sys.nx(), sys.nu(), Model::ne(&sys)), (2, 1, 2));
        let mut ws = vec![0.0; workspace_len(2, 1)];
        let mut out = [0.0; 2];
        step(
            &sys,
            Integrator::Euler,
            &[1.0, 2.0],
            &[3.0],
            &[0.0, 0.0],
            0.1,
            &mut out,
            &mut ws,
        );
        assert!((out[0] - 1.2).abs() < 1e-15 && (out[1] - (2.0 - 0.1 + 0.15)).abs() < 1e-15);
        // Euler discretization = Euler integration.
        let d = sys.discretized(0.1, Method::Euler).unwrap();
        let mut out2 = [0.0; 2];
        step(
            &d,
            Integrator::Rk4,
            &[1.0, 2.0],
            &[3.0],
            &[0.0, 0.0],
            0.1,
            &mut out2,
            &mut ws,
        );
        assert!((out[0] - out2[0]).abs() < 1e-15 && (out[1] - out2[1]).abs() < 1e-15);
        // ZOH discretization = the exact flow for constant u: compare with many RK4 steps.
        let z = sys.discretized(0.1, Method::Zoh).unwrap();
        step(
            &z,
            Integrator::Euler,
            &[1.0, 2.0],
            &[3.0],
            &[0.0, 0.0],
            0.1,
            &mut out2,
            &mut ws,
        );
        let mut x = [1.0, 2.0];
        for _ in 0..100 {
            let mut o = [0.0; 2];
            step(
                &sys,
                Integrator::Rk4,
                &x,
                &[3.0],
                &[0.0, 0.0],
                1e-3,
                &mut o,
                &mut ws,
            );
            x = o;
        }
        assert!((x[0] - out2[0]).abs() < 1e-12 && (x[1] - out2[1]).abs() < 1e-12);
        assert!(z.discretized(0.1, Method::Zoh).is_err());
    }

    #[test]
    fn bad_shapes() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0; 4]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0; 3]);
        assert!(LinearSystem::continuous(&a, &b, None).is_err());
        let b = DMatrix::from_row_slice(2, 1, &[0.0; 2]);
        assert!(LinearSystem::discrete(&a, &b, None, 0.0).is_err());
        let g = DMatrix::from_row_slice(1, 1, &[0.0]);
        assert!(LinearSystem::continuous(&a, &b, Some(&g)).is_err());
    }
}
