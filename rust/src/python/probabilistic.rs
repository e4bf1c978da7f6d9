//! Bindings of [`crate::probabilistic`] and [`crate::filters`]: the velocity and
//! odometry models, model log-densities, EKF/UKF predict and particle-filter steps.
//! Arrays in, arrays out; errors as `ValueError` (bad input) or `NotImplementedError`
//! (a density that does not exist for the model).

use super::convert::{
    block_rows, count_opt, detached, f64_array, guard, out_array, run_rows, seed_arg, shape_err,
    slice_mut, value_err, BatchArgs,
};
use super::models::{with_model, AnyModel, PyModel};
use super::noise::gaussian_opt;
use crate::batch::{work, Rows};
use crate::filters::{self, particle, Resampling, UkfParams};
use crate::model::Model;
use crate::probabilistic::{
    density::{log_density_additive, log_density_disturbance, GaussianDensity},
    odometry, ErrorDist, OdometryModel, Parameterization, VelocityModel,
};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// Crate errors as Python exceptions: the one mapping of the bindings
/// (`UnsupportedError`, a `NotImplementedError`, for densities that do not exist).
use super::convert::to_py as err;

/// The `(N, batched)` of parsed arguments and each argument as [`Rows`].
fn rows<'a>(args: &'a BatchArgs<'_>, k: usize) -> PyResult<Rows<'a>> {
    Ok(args.rows(k)?.expect("a required argument"))
}

fn dist_param(
    distribution: &str,
    parameterization: &str,
) -> PyResult<(ErrorDist, Parameterization)> {
    Ok((
        ErrorDist::from_name(distribution).map_err(err)?,
        Parameterization::from_name(parameterization).map_err(err)?,
    ))
}

/// A log-density result: a float for unbatched arguments, else `(N,)`.
fn ld_out<'py>(
    py: Python<'py>,
    n: usize,
    batched: bool,
    f: impl FnOnce(&mut [f64]) -> PyResult<()>,
) -> PyResult<Bound<'py, PyAny>> {
    if batched {
        let out = out_array(py, &[n], "x")?;
        f(slice_mut(&out))?;
        Ok(out.into_any())
    } else {
        let mut v = [0.0];
        f(&mut v)?;
        Ok(v[0].into_pyobject(py)?.into_any())
    }
}

/// The velocity motion model of Probabilistic Robotics (Thrun, Burgard, Fox, 5.3).
#[pyclass(name = "VelocityModel", module = "motioncore._core", subclass, frozen)]
pub struct PyVelocityModel {
    inner: VelocityModel,
}

#[pymethods]
impl PyVelocityModel {
    #[new]
    #[pyo3(signature = (alphas, distribution="normal", parameterization="variance"))]
    fn new(alphas: Vec<f64>, distribution: &str, parameterization: &str) -> PyResult<Self> {
        guard(|| {
            let (d, p) = dist_param(distribution, parameterization)?;
            Ok(Self {
                inner: VelocityModel::new(&alphas, d, p).map_err(err)?,
            })
        })
    }
    /// `a1..a6`.
    #[getter]
    fn alphas(&self) -> Vec<f64> {
        self.inner.alphas.to_vec()
    }
    /// `"normal"` or `"triangular"`.
    #[getter]
    fn distribution(&self) -> &'static str {
        self.inner.dist.name()
    }
    /// `"variance"` or `"linear_std"`.
    #[getter]
    fn parameterization(&self) -> &'static str {
        self.inner.param.name()
    }

    /// Draws of `x_t` (public wrapper: `sample`).
    #[pyo3(signature = (x, u, dt, n=None, seed=None))]
    fn _sample<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        n: Option<&Bound<'py, PyAny>>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let n = count_opt(n, "n")?;
            let seed = seed.map(seed_arg).transpose()?.unwrap_or(0);
            let args = BatchArgs::parse_any(py, &[("x", Some(x), 3), ("u", Some(u), 2)], n)?;
            let (n, batched) = (args.n(), args.rows.is_some());
            let out = out_array(py, &if batched { vec![n, 3] } else { vec![3] }, "n")?;
            let o = slice_mut(&out);
            let (xr, ur) = (rows(&args, 0)?, rows(&args, 1)?);
            let m = &self.inner;
            run_rows(py, &work::SAMPLE, n, || m.sample(xr, ur, n, dt, seed, o))?;
            Ok(out)
        })
    }

    /// `ln p(x_next | x, u)` over `dt`: a float, or `(N,)` for batched arguments.
    /// `control_only=True` gives the book's `motion_model_velocity` value (the product of
    /// the three control-error probabilities, not a density over poses).
    #[pyo3(signature = (x_next, x, u, dt, control_only=false))]
    fn log_density<'py>(
        &self,
        py: Python<'py>,
        x_next: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        control_only: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let args = BatchArgs::parse_any(
                py,
                &[
                    ("x_next", Some(x_next), 3),
                    ("x", Some(x), 3),
                    ("u", Some(u), 2),
                ],
                None,
            )?;
            let (n, batched) = (args.n(), args.rows.is_some());
            let (a, b, c) = (rows(&args, 0)?, rows(&args, 1)?, rows(&args, 2)?);
            let m = &self.inner;
            ld_out(py, n, batched, |o| {
                run_rows(py, &work::SAMPLE, n, || {
                    m.log_density(a, b, c, n, dt, control_only, o)
                })
            })
        })
    }
}

/// The odometry motion model of Probabilistic Robotics (Thrun, Burgard, Fox, 5.4).
#[pyclass(name = "OdometryModel", module = "motioncore._core", subclass, frozen)]
pub struct PyOdometryModel {
    inner: OdometryModel,
}

#[pymethods]
impl PyOdometryModel {
    #[new]
    #[pyo3(signature = (alphas, distribution="normal", parameterization="variance"))]
    fn new(alphas: Vec<f64>, distribution: &str, parameterization: &str) -> PyResult<Self> {
        guard(|| {
            let (d, p) = dist_param(distribution, parameterization)?;
            Ok(Self {
                inner: OdometryModel::new(&alphas, d, p).map_err(err)?,
            })
        })
    }
    /// `a1..a4`.
    #[getter]
    fn alphas(&self) -> Vec<f64> {
        self.inner.alphas.to_vec()
    }
    /// `"normal"` or `"triangular"`.
    #[getter]
    fn distribution(&self) -> &'static str {
        self.inner.dist.name()
    }
    /// `"variance"` or `"linear_std"`.
    #[getter]
    fn parameterization(&self) -> &'static str {
        self.inner.param.name()
    }

    /// `(d_rot1, d_trans, d_rot2)` of the motion from `odom_prev` to `odom_now` (`(3,)`
    /// each, or `(N, 3)` -> `(N, 3)`).
    #[staticmethod]
    fn decompose<'py>(
        py: Python<'py>,
        odom_prev: &Bound<'py, PyAny>,
        odom_now: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let args = BatchArgs::parse_any(
                py,
                &[
                    ("odom_prev", Some(odom_prev), 3),
                    ("odom_now", Some(odom_now), 3),
                ],
                None,
            )?;
            let (n, batched) = (args.n(), args.rows.is_some());
            let (pr, nr) = (rows(&args, 0)?, rows(&args, 1)?);
            let out = out_array(py, &if batched { vec![n, 3] } else { vec![3] }, "odom_prev")?;
            odometry::decompose_rows(pr, nr, n, slice_mut(&out)).map_err(err)?;
            Ok(out)
        })
    }

    /// Draws of `x_t` (public wrapper: `sample`).
    #[pyo3(signature = (x, odom_prev, odom_now, n=None, seed=None))]
    fn _sample<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        odom_prev: &Bound<'py, PyAny>,
        odom_now: &Bound<'py, PyAny>,
        n: Option<&Bound<'py, PyAny>>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let n = count_opt(n, "n")?;
            let seed = seed.map(seed_arg).transpose()?.unwrap_or(0);
            let args = BatchArgs::parse_any(
                py,
                &[
                    ("x", Some(x), 3),
                    ("odom_prev", Some(odom_prev), 3),
                    ("odom_now", Some(odom_now), 3),
                ],
                n,
            )?;
            let (n, batched) = (args.n(), args.rows.is_some());
            let out = out_array(py, &if batched { vec![n, 3] } else { vec![3] }, "n")?;
            let o = slice_mut(&out);
            let (xr, pr, nr) = (rows(&args, 0)?, rows(&args, 1)?, rows(&args, 2)?);
            let m = &self.inner;
            run_rows(py, &work::SAMPLE, n, || m.sample(xr, pr, nr, n, seed, o))?;
            Ok(out)
        })
    }

    /// `ln p(x_next | x, odom_prev, odom_now)`: a float, or `(N,)` for batched arguments.
    /// `control_only=True` gives the book's `motion_model_odometry` value.
    #[pyo3(signature = (x_next, x, odom_prev, odom_now, control_only=false))]
    fn log_density<'py>(
        &self,
        py: Python<'py>,
        x_next: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        odom_prev: &Bound<'py, PyAny>,
        odom_now: &Bound<'py, PyAny>,
        control_only: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let args = BatchArgs::parse_any(
                py,
                &[
                    ("x_next", Some(x_next), 3),
                    ("x", Some(x), 3),
                    ("odom_prev", Some(odom_prev), 3),
                    ("odom_now", Some(odom_now), 3),
                ],
                None,
            )?;
            let (n, batched) = (args.n(), args.rows.is_some());
            let (a, b, c, d) = (
                rows(&args, 0)?,
                rows(&args, 1)?,
                rows(&args, 2)?,
                rows(&args, 3)?,
            );
            let m = &self.inner;
            ld_out(py, n, batched, |o| {
                run_rows(py, &work::SAMPLE, n, || {
                    m.log_density(a, b, c, d, n, control_only, o)
                })
            })
        })
    }
}

fn square(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    name: &str,
    d: usize,
    what: &str,
) -> PyResult<Vec<f64>> {
    let a = f64_array(py, obj, name)?;
    if a.shape() != [d, d] {
        return Err(shape_err(name, &format!("({d}, {d}) ({what})"), a.shape()));
    }
    Ok(a.as_slice()?.to_vec())
}

/// `ln p(x_next | x, u)` of a catalogue model (public wrapper: `MotionModel.log_density`).
#[pyfunction]
#[pyo3(signature = (model, x_next, x, u, dt, additive=None, disturbance=None))]
#[allow(clippy::too_many_arguments)]
fn model_log_density<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyModel>,
    x_next: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
    additive: Option<&Bound<'py, PyAny>>,
    disturbance: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let pm = model.get();
        let (am, integ): (&AnyModel, _) = (&pm.model, pm.integrator);
        let (nx, nu, ne) = with_model!(am, m => (m.nx(), m.nu(), Model::ne(m)));
        let args = BatchArgs::parse_any(
            py,
            &[
                ("x_next", Some(x_next), nx),
                ("x", Some(x), nx),
                ("u", Some(u), nu),
            ],
            None,
        )?;
        let (n, batched) = (args.n(), args.rows.is_some());
        let (a, b, c) = (rows(&args, 0)?, rows(&args, 1)?, rows(&args, 2)?);
        let (dens, disturb) = match (additive, disturbance) {
            (Some(cov), None) => (
                square(py, cov, "noise", nx, "the additive covariance, nx x nx")?,
                false,
            ),
            (None, Some(cov)) => {
                if ne != nx {
                    // Report the missing density before looking at the covariance.
                    let dummy = GaussianDensity::new("noise", &[1.0], 1).map_err(err)?;
                    let mut o = [0.0];
                    return Err(err(with_model!(am, m => log_density_disturbance(m, integ, a, b, c, 1, dt, &dummy, &mut o)).unwrap_err()));
                }
                (
                    square(py, cov, "noise", ne, "the disturbance covariance, ne x ne")?,
                    true,
                )
            }
            _ => {
                return Err(value_err(
                    "noise: give exactly one of an Additive or a Disturbance noise",
                ))
            }
        };
        let g = GaussianDensity::new("noise", &dens, if disturb { ne } else { nx }).map_err(err)?;
        ld_out(py, n, batched, |o| {
            let f = || {
                with_model!(am, m => if disturb {
                    log_density_disturbance(m, integ, a, b, c, n, dt, &g, o)
                } else {
                    log_density_additive(m, integ, a, b, c, n, dt, &g, o)
                })
            };
            run_rows(py, &work::SAMPLE, n, f)
        })
    })
}

/// `ekf_predict(model, x, P, u, dt, Q)` -> `(x_pred, P_pred)`: the extended Kalman filter
/// predict `x^- = F(x, u, 0)`, `P^- = F_x P F_x^T + F_e Q F_e^T` with the exact Jacobians
/// of the model's step; `Q` is the covariance of the model's disturbance `e` (`(ne, ne)`).
#[pyfunction]
#[pyo3(signature = (model, x, P, u, dt, Q))]
#[allow(non_snake_case)]
fn ekf_predict<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyModel>,
    x: &Bound<'py, PyAny>,
    P: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
    Q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| kf_predict(py, model, x, P, u, dt, Q, None))
}

/// `ukf_predict(model, x, P, u, dt, Q, alpha=1.0, beta=2.0, kappa=0.0)` -> `(x_pred,
/// P_pred)`: the unscented predict with sigma points of the state augmented by the
/// disturbance `e ~ N(0, Q)` (scaled unscented transform, Wan and van der Merwe 2000).
#[pyfunction]
#[pyo3(signature = (model, x, P, u, dt, Q, alpha=1.0, beta=2.0, kappa=0.0))]
#[allow(non_snake_case, clippy::too_many_arguments)]
fn ukf_predict<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyModel>,
    x: &Bound<'py, PyAny>,
    P: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
    Q: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::alpha)] alpha: f64,
    #[pyo3(from_py_with = super::convert::real::beta)] beta: f64,
    #[pyo3(from_py_with = super::convert::real::kappa)] kappa: f64,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        kf_predict(
            py,
            model,
            x,
            P,
            u,
            dt,
            Q,
            Some(UkfParams { alpha, beta, kappa }),
        )
    })
}

#[allow(non_snake_case, clippy::too_many_arguments)]
fn kf_predict<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyModel>,
    x: &Bound<'py, PyAny>,
    P: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    dt: f64,
    Q: &Bound<'py, PyAny>,
    ukf: Option<UkfParams>,
) -> PyResult<Bound<'py, PyTuple>> {
    let pm = model.get();
    let integ = pm.integrator;
    let nx = with_model!(&pm.model, m => m.nx());
    let ne = with_model!(&pm.model, m => Model::ne(m));
    let (xa, pa, ua, qa) = (
        f64_array(py, x, "x")?,
        f64_array(py, P, "P")?,
        f64_array(py, u, "u")?,
        f64_array(py, Q, "Q")?,
    );
    if xa.ndim() != 1 {
        return Err(shape_err("x", &format!("({nx},)"), xa.shape()));
    }
    if pa.shape() != [nx, nx] {
        return Err(shape_err("P", &format!("({nx}, {nx})"), pa.shape()));
    }
    if qa.shape() != [ne, ne] {
        return Err(shape_err(
            "Q",
            &format!("({ne}, {ne}) (the covariance of the model's disturbance e)"),
            qa.shape(),
        ));
    }
    let xo = out_array(py, &[nx], "x")?;
    let po = out_array(py, &[nx, nx], "P")?;
    let (xs, ps, us, qs) = (
        xa.as_slice()?,
        pa.as_slice()?,
        ua.as_slice()?,
        qa.as_slice()?,
    );
    let (xw, pw) = (slice_mut(&xo), slice_mut(&po));
    match ukf {
        None => with_model!(&pm.model, m => filters::ekf_predict(m, integ, xs, ps, us, dt, qs, xw, pw)),
        Some(prm) => with_model!(&pm.model, m => filters::ukf_predict(m, integ, xs, ps, us, dt, qs, prm, xw, pw)),
    }
    .map_err(err)?;
    PyTuple::new(py, [xo, po])
}

/// Particle-filter predict: `(N, nx)` particles -> a new `(N, nx)` array of draws of
/// `F(x_i, u, e) + eps` (public wrapper: `ParticleFilter.predict`).
#[pyfunction]
#[pyo3(signature = (model, particles, u, dt, additive=None, disturbance=None, seed=None))]
#[allow(clippy::too_many_arguments)]
fn pf_predict<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyModel>,
    particles: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
    additive: Option<&Bound<'py, PyAny>>,
    disturbance: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let seed = seed.map(seed_arg).transpose()?.unwrap_or(0);
        let pm = model.get();
        let integ = pm.integrator;
        let (nx, nu, ne) = with_model!(&pm.model, m => (m.nx(), m.nu(), Model::ne(m)));
        let pa = f64_array(py, particles, "particles")?;
        let n = match pa.shape() {
            [n, l] if *l == nx => *n,
            s => return Err(shape_err("particles", &format!("(N, {nx})"), s)),
        };
        let ua = f64_array(py, u, "u")?;
        let ur = block_rows(&ua, "u", &[nu], n, true, || {
            format!("({nu},) or ({n}, {nu})")
        })?;
        let add = gaussian_opt(py, additive, "additive", "nx", nx)?;
        let dist = gaussian_opt(py, disturbance, "disturbance", "ne", ne)?;
        let out = out_array(py, &[n, nx], "particles")?;
        let o = slice_mut(&out);
        o.copy_from_slice(pa.as_slice()?);
        let (add, dist) = (add.as_deref(), dist.as_deref());
        detached(
            py,
            || with_model!(&pm.model, m => particle::predict(m, integ, o, ur, dt, add, dist, seed)),
        )?;
        Ok(out)
    })
}

/// In place: `log_weights += log_likelihood`, normalized; returns the effective sample
/// size. Raises `ValueError` on NaN/+inf log-likelihoods or when every weight is zero.
#[pyfunction]
fn pf_update(
    log_weights: &Bound<'_, PyArray1<f64>>,
    log_likelihood: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    guard(|| {
        let py = log_weights.py();
        let ll = f64_array(py, log_likelihood, "log_likelihood")?;
        if ll.ndim() != 1 {
            return Err(shape_err("log_likelihood", "(N,)", ll.shape()));
        }
        let mut w = log_weights
            .try_readwrite()
            .map_err(|_| value_err("log_weights: not writeable"))?;
        let ws = w.as_slice_mut()?;
        let mut tmp = crate::validate::try_vec("log_weights", ws.len(), 0.0)?;
        tmp.copy_from_slice(ws);
        let ess = particle::update_log_weights(&mut tmp, ll.as_slice()?).map_err(err)?;
        ws.copy_from_slice(&tmp);
        Ok(ess)
    })
}

/// Effective sample size `1 / sum w_i^2` of normalized log-weights.
#[pyfunction]
fn pf_ess(log_weights: &Bound<'_, PyAny>) -> PyResult<f64> {
    guard(|| {
        let a = f64_array(log_weights.py(), log_weights, "log_weights")?;
        if a.ndim() != 1 {
            return Err(shape_err("log_weights", "(N,)", a.shape()));
        }
        particle::effective_sample_size_checked(a.as_slice()?).map_err(err)
    })
}

/// Indices `(n,)` (int64) resampled from the log-weights by `"systematic"` or
/// `"stratified"` resampling.
#[pyfunction]
#[pyo3(signature = (log_weights, method="systematic", seed=None, n=None))]
fn pf_resample<'py>(
    py: Python<'py>,
    log_weights: &Bound<'py, PyAny>,
    method: &str,
    seed: Option<&Bound<'py, PyAny>>,
    n: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    guard(|| {
        let seed = seed.map(seed_arg).transpose()?.unwrap_or(0);
        let n = count_opt(n, "n")?;
        let a = f64_array(py, log_weights, "log_weights")?;
        if a.ndim() != 1 {
            return Err(shape_err("log_weights", "(N,)", a.shape()));
        }
        let m = Resampling::from_name(method).map_err(err)?;
        let idx = particle::resample_n(a.as_slice()?, m, seed, n).map_err(err)?;
        // in place (same size and alignment): no second allocation
        let idx: Vec<i64> = idx.into_iter().map(|i| i as i64).collect();
        Ok(PyArray1::from_vec(py, idx))
    })
}

/// The seed of step `stream` of a run (SplitMix64 mixing).
#[pyfunction]
fn stream_seed(seed: &Bound<'_, PyAny>, stream: &Bound<'_, PyAny>) -> PyResult<u64> {
    guard(|| {
        Ok(particle::stream_seed(
            seed_arg(seed)?,
            super::convert::uint_arg(stream, "stream", u64::MAX)?,
        ))
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyVelocityModel>()?;
    m.add_class::<PyOdometryModel>()?;
    m.add_function(wrap_pyfunction!(model_log_density, m)?)?;
    m.add_function(wrap_pyfunction!(ekf_predict, m)?)?;
    m.add_function(wrap_pyfunction!(ukf_predict, m)?)?;
    m.add_function(wrap_pyfunction!(pf_predict, m)?)?;
    m.add_function(wrap_pyfunction!(pf_update, m)?)?;
    m.add_function(wrap_pyfunction!(pf_ess, m)?)?;
    m.add_function(wrap_pyfunction!(pf_resample, m)?)?;
    m.add_function(wrap_pyfunction!(stream_seed, m)?)?;
    Ok(())
}
