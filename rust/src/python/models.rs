//! `_core.Model`: every model of the catalogue behind one Python class, dispatched by a
//! Rust enum so that each call runs fully monomorphized code.

use super::convert::{
    block_rows, count_opt, detached, f64_array, guard, out_array, run_rows, seed_arg, shape_err,
    slice_mut, to_py, type_msg_err, uint_arg, value_err, BatchArgs,
};
use super::noise::gaussian_opt;
use crate::batch::work;
use crate::error::Error;
use crate::integrate::Integrator;
use crate::jacobian::Target;
use crate::linear::{Auv, LinearSystem};
use crate::model::Model;
use crate::models::params::{self, FromParams, Value};
use crate::models::*;
use crate::multibody::motion_model::RobotDynamics;
use crate::nonholonomic::{BicycleDyn, Reduced, UnicycleDyn};
use crate::rollout::{
    check_rollout, jacobians_batch, rhs_batch, rollout_given, step_batch, GivenNoise, RolloutArgs,
    Rows,
};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// Every model reachable from Python.
#[derive(Clone, Debug)]
pub enum AnyModel {
    Unicycle(Unicycle),
    DiffDrive(DiffDrive),
    Bicycle(Bicycle),
    BicycleSteered(BicycleSteered),
    Omni3(Omni3),
    Mecanum(Mecanum),
    Pendulum(Pendulum),
    LinearSystem(LinearSystem),
    Auv(Auv),
    RigidBody(RigidBody),
    Quadrotor(Quadrotor),
    FixedWing(FixedWing),
    DiffDriveDynamics(DiffDriveDynamics),
    KinematicSingleTrack(KinematicSingleTrack),
    SingleTrack(SingleTrack),
    SkidSteer(SkidSteer),
    SingleTrackPacejka(SingleTrackPacejka),
    // Nonholonomic reduced dynamics (docs/models/nonholonomic.md, "Constrained dynamics").
    UnicycleDynamic(Reduced<UnicycleDyn>),
    BicycleDynamic(Reduced<BicycleDyn>),
    Robot(RobotDynamics),
}

/// `with_model!(model, m => expr)` runs `expr` with `m` bound to the concrete model.
macro_rules! with_model {
    ($any:expr, $m:ident => $body:expr) => {
        match $any {
            AnyModel::Unicycle($m) => $body,
            AnyModel::DiffDrive($m) => $body,
            AnyModel::Bicycle($m) => $body,
            AnyModel::BicycleSteered($m) => $body,
            AnyModel::Omni3($m) => $body,
            AnyModel::Mecanum($m) => $body,
            AnyModel::Pendulum($m) => $body,
            AnyModel::LinearSystem($m) => $body,
            AnyModel::Auv($m) => $body,
            AnyModel::RigidBody($m) => $body,
            AnyModel::Quadrotor($m) => $body,
            AnyModel::FixedWing($m) => $body,
            AnyModel::DiffDriveDynamics($m) => $body,
            AnyModel::KinematicSingleTrack($m) => $body,
            AnyModel::SingleTrack($m) => $body,
            AnyModel::SkidSteer($m) => $body,
            AnyModel::SingleTrackPacejka($m) => $body,
            AnyModel::UnicycleDynamic($m) => $body,
            AnyModel::BicycleDynamic($m) => $body,
            AnyModel::Robot($m) => $body,
        }
    };
}
pub(super) use with_model;

/// The model kinds, each with its parameters (for `motioncore models`).
pub const KINDS: &[&str] = &[
    "unicycle",
    "diff_drive",
    "bicycle",
    "bicycle_steered",
    "omni3",
    "mecanum",
    "pendulum",
    "linear_system",
    "auv",
    "rigid_body",
    "quadrotor",
    "fixed_wing",
    "diff_drive_dynamics",
    "kinematic_single_track",
    "single_track",
    "skid_steer",
    "single_track_pacejka",
    "unicycle_dynamic",
    "bicycle_dynamic",
    "robot",
];

/// A parameter value from Python (`None`: not given, the default holds). Conversion only:
/// numbers (not booleans), booleans, strings and (nested) sequences of numbers.
fn param_value(kind: &str, name: &str, v: &Bound<'_, PyAny>) -> PyResult<Option<Value>> {
    use pyo3::types::{PyBool, PyString};
    if v.is_none() {
        return Ok(None);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Some(Value::Flag(v.extract::<bool>()?)));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Some(Value::Name(v.extract::<String>()?)));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Some(Value::Num(x)));
    }
    if let Ok(x) = v.extract::<Vec<f64>>() {
        return Ok(Some(Value::List(x)));
    }
    if let Ok(x) = v.extract::<Vec<Vec<f64>>>() {
        return Ok(Some(Value::Rows(x)));
    }
    Err(to_py(Error::Type {
        arg: name.to_string(),
        expected: format!(
            "a number, a bool, a string or a sequence of numbers (a parameter of {kind})"
        ),
        got: v
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default(),
    }))
}

/// The given parameters as `(name, value)`, `None` values left out, `skip` keys left to the
/// caller.
fn given(
    kind: &str,
    dict: Option<&Bound<'_, PyDict>>,
    skip: &[&str],
) -> PyResult<Vec<(String, Value)>> {
    let mut out = Vec::new();
    if let Some(d) = dict {
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| type_msg_err(format!("{kind}: parameter names must be strings")))?;
            if skip.contains(&k.as_str()) {
                continue;
            }
            if let Some(v) = param_value(kind, &k, &v)? {
                out.push((k, v));
            }
        }
    }
    Ok(out)
}

/// `$kind => Variant(Type)` for every model built from its parameter set
/// ([`crate::models::params`]): the build and the schema from one table.
macro_rules! param_models {
    ($($kind:literal => $variant:ident($ty:ty)),* $(,)?) => {
        fn build_params(kind: &str, given: Vec<(String, Value)>) -> Option<PyResult<AnyModel>> {
            match kind {
                $( $kind => Some(params::build::<$ty>(kind, given).map(AnyModel::$variant).map_err(to_py)), )*
                _ => None,
            }
        }
        fn schema(kind: &str) -> Option<Vec<(&'static str, Option<Value>)>> {
            match kind {
                $( $kind => Some(params::defaults::<<$ty as FromParams>::Params>()), )*
                _ => None,
            }
        }
    };
}

param_models! {
    "unicycle" => Unicycle(Unicycle),
    "diff_drive" => DiffDrive(DiffDrive),
    "bicycle" => Bicycle(Bicycle),
    "bicycle_steered" => BicycleSteered(BicycleSteered),
    "omni3" => Omni3(Omni3),
    "mecanum" => Mecanum(Mecanum),
    "pendulum" => Pendulum(Pendulum),
    "linear_system" => LinearSystem(LinearSystem),
    "auv" => Auv(Auv),
    "rigid_body" => RigidBody(RigidBody),
    "quadrotor" => Quadrotor(Quadrotor),
    "fixed_wing" => FixedWing(FixedWing),
    "diff_drive_dynamics" => DiffDriveDynamics(DiffDriveDynamics),
    "kinematic_single_track" => KinematicSingleTrack(KinematicSingleTrack),
    "single_track" => SingleTrack(SingleTrack),
    "skid_steer" => SkidSteer(SkidSteer),
    "single_track_pacejka" => SingleTrackPacejka(SingleTrackPacejka),
    "unicycle_dynamic" => UnicycleDynamic(Reduced<UnicycleDyn>),
    "bicycle_dynamic" => BicycleDynamic(Reduced<BicycleDyn>),
}

fn build(kind: &str, dict: Option<&Bound<'_, PyDict>>) -> PyResult<AnyModel> {
    if kind == "robot" {
        return Ok(AnyModel::Robot(robot_dynamics(dict)?));
    }
    let given = given(kind, dict, &[])?;
    build_params(kind, given).unwrap_or_else(|| {
        Err(value_err(format!(
            "kind: unknown model {kind:?}; expected one of {KINDS:?}"
        )))
    })
}

/// A [`Value`] as a Python object.
fn value_py<'py>(py: Python<'py>, v: &Option<Value>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        None => py.None().into_bound(py),
        Some(Value::Num(x)) => x.into_pyobject(py)?.into_any(),
        Some(Value::Flag(b)) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
        Some(Value::Name(s)) => s.into_pyobject(py)?.into_any(),
        Some(Value::List(x)) => pyo3::types::PyList::new(py, x)?.into_any(),
        Some(Value::Rows(r)) => pyo3::types::PyList::new(py, r)?.into_any(),
    })
}

/// `model_params(kind)`: `{name: default}` of the model's parameters, in order; `None`
/// for an optional parameter without a default (and for `robot`'s robot, required).
#[pyfunction]
fn model_params<'py>(py: Python<'py>, kind: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match schema(kind) {
        Some(s) => {
            for (n, v) in s {
                d.set_item(n, value_py(py, &v)?)?;
            }
        }
        None if kind == "robot" => {
            d.set_item("robot", py.None())?;
            for (n, v) in params::defaults::<crate::multibody::motion_model::RobotDynamicsParams>()
            {
                d.set_item(n, value_py(py, &v)?)?;
            }
        }
        None => {
            return Err(value_err(format!(
                "kind: unknown model {kind:?}; expected one of {KINDS:?}"
            )))
        }
    }
    Ok(d)
}

/// `robot`: a `motioncore.Robot` (copied) and the parameters of
/// [`crate::multibody::motion_model::RobotDynamicsParams`].
fn robot_dynamics(dict: Option<&Bound<'_, PyDict>>) -> PyResult<RobotDynamics> {
    let robot = dict
        .map(|d| d.get_item("robot"))
        .transpose()?
        .flatten()
        .filter(|r| !r.is_none())
        .ok_or_else(|| {
            to_py(Error::invalid(
                "robot",
                "expected a motioncore.Robot, got None",
            ))
        })?;
    let robot = robot
        .cast::<super::multibody::PyRobot>()
        .map_err(|_| type_msg_err("robot: parameter robot: expected a motioncore.Robot"))?;
    let tree = robot.get().tree();
    let p = params::fill("robot", given("robot", dict, &["robot"])?).map_err(to_py)?;
    RobotDynamics::from_params(std::sync::Arc::new(tree), &p).map_err(to_py)
}

/// A motion model of the catalogue (base class of the models in `motioncore.models`).
#[pyclass(name = "Model", module = "motioncore._core", subclass, frozen)]
pub struct PyModel {
    pub(super) model: AnyModel,
    pub(super) integrator: Integrator,
}

impl PyModel {
    fn dims(&self) -> (usize, usize, usize) {
        with_model!(&self.model, m => (m.nx(), m.nu(), Model::ne(m)))
    }

    /// The arguments `(x, u, e)` of a step, right-hand side or Jacobian call, parsed
    /// once: `x` leads (`(nx,)` or `(N, nx)`), `u` and `e` shared or per row.
    #[inline(always)]
    fn xue<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        e: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<BatchArgs<'py>> {
        let (nx, nu, ne) = self.dims();
        match e.filter(|e| !e.is_none()) {
            None => BatchArgs::parse(py, &[("x", x, nx), ("u", u, nu)]),
            Some(e) => BatchArgs::parse(py, &[("x", x, nx), ("u", u, nu), ("e", e, ne)]),
        }
    }

    /// A call at `(x, u, e)` whose result has the shape of `x` (a step, a right-hand
    /// side): the arguments parsed once, the output allocated, `f` run by the batch
    /// layer's rule for the GIL ([`run_rows`]).
    fn state_call<'py, F>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        e: Option<&Bound<'py, PyAny>>,
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: FnOnce(&AnyModel, &[f64], Rows, Option<Rows>, &mut [f64]) -> crate::error::Result<()>
            + Send,
    {
        let nx = self.dims().0;
        let args = self.xue(py, x, u, e)?;
        let (shape, k) = args.out_shape(&[nx]);
        let out = out_array(py, &shape[..k], "x")?;
        let o = slice_mut(&out);
        let (xs, urows, erows) = (args.slice(0)?, args.rows(1)?.expect("u"), args.rows(2)?);
        let model = &self.model;
        run_rows(py, &work::STEP, args.n(), move || {
            f(model, xs, urows, erows, o)
        })?;
        Ok(out)
    }
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (kind, params=None, integrator="euler"))]
    fn new(kind: &str, params: Option<&Bound<'_, PyDict>>, integrator: &str) -> PyResult<Self> {
        guard(|| {
            let model = build(kind, params)?;
            let integrator = Integrator::from_name(integrator).map_err(to_py)?;
            Ok(Self { model, integrator })
        })
    }

    /// The model's kind, e.g. `"unicycle"`.
    #[getter]
    fn kind(&self) -> &'static str {
        with_model!(&self.model, m => m.name())
    }
    /// State dimension.
    #[getter]
    fn nx(&self) -> usize {
        self.dims().0
    }
    /// Input dimension.
    #[getter]
    fn nu(&self) -> usize {
        self.dims().1
    }
    /// Disturbance dimension.
    #[getter]
    fn ne(&self) -> usize {
        self.dims().2
    }
    /// Names of the state components.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        with_model!(&self.model, m => m.state_names())
    }
    /// Names of the input components.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        with_model!(&self.model, m => m.input_names())
    }
    /// Names of the disturbance components.
    #[getter]
    fn disturbance_names(&self) -> Vec<String> {
        with_model!(&self.model, m => m.disturbance_names())
    }
    /// The integrator used by `step`, `jacobians` and `rollout`.
    #[getter]
    fn integrator(&self) -> &'static str {
        self.integrator.name()
    }

    /// One discrete step `x_t = F(x, u, e)` over `dt`. `x` is `(nx,)` or `(N, nx)`; `u`
    /// and `e` are one row shared by all or one row per state. `e=None` is zero.
    #[pyo3(signature = (x, u, dt, e=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        e: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let integ = self.integrator;
            self.state_call(py, x, u, e, move |model, xs, urows, erows, o| {
                with_model!(model, m => step_batch(m, integ, xs, urows, erows, dt, o))
            })
        })
    }

    /// The continuous right-hand side `xdot = f(x, u, e)`, shapes as in `step`.
    #[pyo3(signature = (x, u, e=None))]
    fn deriv<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        e: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            self.state_call(py, x, u, e, |model, xs, urows, erows, o| {
                with_model!(model, m => rhs_batch(m, xs, urows, erows, o))
            })
        })
    }

    /// Exact Jacobians `(F_x, F_u, F_e)` of the discrete step at `(x, u, e)`:
    /// `(nx, nx)`, `(nx, nu)`, `(nx, ne)`, or with a leading `N` for a batch.
    #[pyo3(signature = (x, u, dt, e=None))]
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        e: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| self.jac_impl(py, Target::Step(self.integrator), x, u, dt, e))
    }

    /// Exact Jacobians `(A, B, G)` of the continuous right-hand side `f(x, u, e)`.
    #[pyo3(signature = (x, u, e=None))]
    fn deriv_jacobians<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        e: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| self.jac_impl(py, Target::Rhs, x, u, 0.0, e))
    }

    /// Roll out particles; the public, documented wrapper is `rollout` in Python.
    /// `additive_samples` / `disturbance_samples`: noise values given instead of drawn,
    /// `(T, nx)` / `(T, ne)` shared or `(N, T, nx)` / `(N, T, ne)` per particle.
    #[pyo3(signature = (x0, inputs, dt, additive=None, disturbance=None, n=None, seed=None, first_particle=None, out=None, additive_samples=None, disturbance_samples=None, dry_run=false))]
    #[allow(clippy::too_many_arguments)]
    fn _rollout<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        inputs: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        additive: Option<&Bound<'py, PyAny>>,
        disturbance: Option<&Bound<'py, PyAny>>,
        n: Option<&Bound<'py, PyAny>>,
        seed: Option<&Bound<'py, PyAny>>,
        first_particle: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        additive_samples: Option<&Bound<'py, PyAny>>,
        disturbance_samples: Option<&Bound<'py, PyAny>>,
        dry_run: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let n = count_opt(n, "n")?;
            let seed = seed.map(seed_arg).transpose()?.unwrap_or(0);
            let first_particle = first_particle
                .map(|f| uint_arg(f, "first_particle", u64::MAX))
                .transpose()?
                .unwrap_or(0);
            let (nx, nu, ne) = self.dims();
            let xa = f64_array(py, x0, "x0")?;
            let (single, n, x0rows) = match (xa.shape(), n) {
                ([l], None) if *l == nx => (true, 1, Rows::Shared(xa.as_slice()?)),
                ([l], Some(n)) if *l == nx => (false, n, Rows::Shared(xa.as_slice()?)),
                ([m, l], nn) if *l == nx => {
                    if let Some(nn) = nn {
                        if nn != *m {
                            return Err(to_py(Error::invalid(
                                "n",
                                format!("x0 has {m} rows but n = {nn}; expected n = {m} or none (give n only with a single x0 of shape ({nx},))"),
                            )));
                        }
                    }
                    (false, *m, Rows::PerRow(xa.as_slice()?))
                }
                (s, _) => return Err(shape_err("x0", &format!("({nx},) or (N, {nx})"), s)),
            };
            let ua = f64_array(py, inputs, "U")?;
            let t = match ua.shape() {
                [t, _] | [_, t, _] => *t,
                _ => 0,
            };
            let urows = block_rows(&ua, "U", &[t, nu], n, !single, || {
                format!("(T, {nu}) shared by every particle, or ({n}, T, {nu}) per particle")
            })?;
            let add_s = additive_samples
                .map(|a| f64_array(py, a, "additive_samples"))
                .transpose()?;
            let dist_s = disturbance_samples
                .map(|a| f64_array(py, a, "disturbance_samples"))
                .transpose()?;
            let given = GivenNoise {
                additive: given_rows(add_s.as_ref(), "additive_samples", (n, t, nx), "nx", single)?,
                disturbance: given_rows(
                    dist_s.as_ref(),
                    "disturbance_samples",
                    (n, t, ne),
                    "ne",
                    single,
                )?,
            };
            let add = gaussian_opt(py, additive, "additive", "nx", nx)?;
            let dist = gaussian_opt(py, disturbance, "disturbance", "ne", ne)?;
            let shape: Vec<usize> = if single {
                vec![t + 1, nx]
            } else {
                vec![n, t + 1, nx]
            };
            let size_arg = if single { "U" } else { "n" };
            let out = match out.filter(|o| !o.is_none()) {
                Some(o) => {
                    let expected = || {
                        format!(
                            "a writeable C-contiguous float64 array of shape {}",
                            super::convert::shape_str(&shape)
                        )
                    };
                    let a = o
                        .cast::<PyArrayDyn<f64>>()
                        .map_err(|_| {
                            let dtype = o
                                .getattr("dtype")
                                .map(|d| format!(" of dtype {d}"))
                                .unwrap_or_default();
                            to_py(Error::Type {
                                arg: "out".into(),
                                expected: expected(),
                                got: format!(
                                    "{}{dtype}",
                                    o.get_type()
                                        .name()
                                        .map(|n| n.to_string())
                                        .unwrap_or_default()
                                ),
                            })
                        })?
                        .clone();
                    if a.shape() != &shape[..] || !a.is_c_contiguous() {
                        return Err(to_py(Error::shape(
                            "out",
                            expected(),
                            format!(
                                "shape {}{}",
                                super::convert::shape_str(a.shape()),
                                if a.is_c_contiguous() {
                                    ""
                                } else {
                                    " (not C-contiguous)"
                                }
                            ),
                        )));
                    }
                    a
                }
                None => out_array(py, &shape, size_arg)?,
            };
            let mut wguard = out
                .try_readwrite()
                .map_err(|_| value_err("out: the array is read-only or borrowed elsewhere"))?;
            let o = wguard.as_slice_mut()?;
            let args = RolloutArgs {
                x0: x0rows,
                inputs: urows,
                n,
                steps: t,
                dt,
                additive: add.as_deref(),
                disturbance: dist.as_deref(),
                seed,
                first_particle,
            };
            let integ = self.integrator;
            let model = &self.model;
            if dry_run {
                // Every check of a run, and the output, without the run (used by the chunked
                // run behind `progress=True`, which then fills `out` chunk by chunk).
                with_model!(model, m => check_rollout(m, &args, &given, o.len())).map_err(to_py)?;
            } else {
                detached(
                    py,
                    || with_model!(model, m => rollout_given(m, integ, &args, &given, o)),
                )?;
            }
            drop(wguard);
            Ok(out)
        })
    }

    /// Linearize at `(x, u)` and discretize over `dt` (public wrapper:
    /// `motioncore.linear.linearize`): `(A, B, G, f0, Ad, Bd, fd, Qd or None)`.
    #[pyo3(signature = (x, u, dt, method="zoh", q=None))]
    fn _linearize<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = super::convert::real::dt)] dt: f64,
        method: &str,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        guard(
            || with_model!(&self.model, m => super::linear::linearize_py(py, m, x, u, dt, method, q)),
        )
    }

    /// Adaptive Dormand–Prince 5(4) over `t_span` with `u` held constant (public
    /// wrapper: `motioncore.linear.integrate_adaptive`): `(t, x, n_steps, n_rejected, n_rhs)`.
    #[pyo3(signature = (x0, u, t_span, t_eval=None, rtol=1e-6, atol=1e-9, max_steps=100_000, max_step=None, first_step=None))]
    #[allow(clippy::too_many_arguments)]
    fn _solve_adaptive<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        t_span: (f64, f64),
        t_eval: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = super::convert::real::rtol)] rtol: f64,
        #[pyo3(from_py_with = super::convert::real::atol)] atol: f64,
        max_steps: usize,
        max_step: Option<f64>,
        first_step: Option<f64>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| {
            let opts = crate::integrate::dopri5::Options {
                rtol,
                atol,
                max_steps,
                max_step: max_step.unwrap_or(f64::INFINITY),
                first_step,
                beta: 0.0,
            };
            with_model!(&self.model, m => super::linear::solve_adaptive_py(py, m, x0, u, t_span, t_eval, opts))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}, integrator={:?})",
            self.kind(),
            self.integrator.name()
        )
    }
}

impl PyModel {
    fn jac_impl<'py>(
        &self,
        py: Python<'py>,
        target: Target,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
        e: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (nx, nu, ne) = self.dims();
        let args = self.xue(py, x, u, e)?;
        let mk = |c: usize| {
            let (shape, k) = args.out_shape(&[nx, c]);
            out_array(py, &shape[..k], "x")
        };
        let (fx, fu, fe) = (mk(nx)?, mk(nu)?, mk(ne)?);
        let (a, b, c) = (slice_mut(&fx), slice_mut(&fu), slice_mut(&fe));
        let (xs, urows, erows) = (args.slice(0)?, args.rows(1)?.expect("u"), args.rows(2)?);
        let model = &self.model;
        run_rows(
            py,
            &work::JACOBIAN,
            args.n(),
            move || with_model!(model, m => jacobians_batch(m, target, xs, urows, erows, dt, a, b, c)),
        )?;
        PyTuple::new(py, [fx, fu, fe])
    }
}

/// `model_preset(name)`: `{name: value}` of the `[params]` of the shipped preset `name`, as
/// the core reads it (the same file the Python package loads).
#[pyfunction]
fn model_preset<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let p = crate::models::presets::preset(name).map_err(to_py)?;
    let d = PyDict::new(py);
    for (k, v) in p.params {
        d.set_item(k, value_py(py, &Some(v))?)?;
    }
    Ok(d)
}

/// `model_kinds()`: the model kinds known to the core.
#[pyfunction]
fn model_kinds() -> Vec<&'static str> {
    KINDS.to_vec()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(model_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(model_params, m)?)?;
    m.add_function(wrap_pyfunction!(model_preset, m)?)?;
    // the one default that the schema cannot state as a field's (`track` and `half_track`
    // are alternatives, both `None` by default)
    m.add(
        "DIFF_DRIVE_DEFAULT_TRACK",
        crate::models::planar::diff_drive::DiffDriveParams::DEFAULT_TRACK,
    )?;
    Ok(())
}

/// Given noise values `(T, dim)` (shared) or `(N, T, dim)` (per particle) as [`Rows`].
fn given_rows<'a>(
    a: Option<&'a numpy::PyReadonlyArrayDyn<'_, f64>>,
    name: &str,
    (n, t, dim): (usize, usize, usize),
    dname: &str,
    single: bool,
) -> PyResult<Option<Rows<'a>>> {
    a.map(|a| {
        block_rows(a, name, &[t, dim], n, !single, || {
            if single {
                format!("({t}, {dim}) (T steps x {dname})")
            } else {
                format!("({t}, {dim}) shared or ({n}, {t}, {dim}) per particle (T steps x {dname})")
            }
        })
    })
    .transpose()
}
