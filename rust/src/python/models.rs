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
use crate::models::ground::{LongitudinalLimits, SteeringLimits};
use crate::models::*;
use crate::multibody::motion_model::{Controller, RobotDynamics};
use crate::nonholonomic::{BicycleDyn, Reduced, UnicycleDyn};
use crate::rollout::{
    check_rollout, jacobians_batch, rhs_batch, rollout_given, step_batch, GivenNoise, RolloutArgs,
    Rows,
};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::collections::BTreeSet;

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

/// Keyword parameters of a model, with unknown keys rejected.
struct Params<'a, 'py> {
    kind: &'a str,
    dict: Option<&'a Bound<'py, PyDict>>,
    used: BTreeSet<String>,
}

impl<'a, 'py> Params<'a, 'py> {
    fn get(&mut self, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.used.insert(name.to_string());
        match self.dict {
            Some(d) => match d.get_item(name)? {
                Some(v) if !v.is_none() => Ok(Some(v)),
                _ => Ok(None),
            },
            None => Ok(None),
        }
    }
    fn f64_opt(&mut self, name: &str) -> PyResult<Option<f64>> {
        match self.get(name)? {
            Some(v) => v.extract::<f64>().map(Some).map_err(|_| {
                type_msg_err(format!(
                    "{}: parameter {name}: expected a number, got {}",
                    self.kind,
                    v.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            }),
            None => Ok(None),
        }
    }
    fn f64_or(&mut self, name: &str, default: f64) -> PyResult<f64> {
        Ok(self.f64_opt(name)?.unwrap_or(default))
    }
    fn string_or(&mut self, name: &str, default: &str) -> PyResult<String> {
        match self.get(name)? {
            Some(v) => v.extract::<String>().map_err(|_| {
                type_msg_err(format!(
                    "{}: parameter {name}: expected a string",
                    self.kind
                ))
            }),
            None => Ok(default.to_string()),
        }
    }
    fn vec_opt(&mut self, name: &str) -> PyResult<Option<Vec<f64>>> {
        match self.get(name)? {
            Some(v) => v.extract::<Vec<f64>>().map(Some).map_err(|_| {
                type_msg_err(format!(
                    "{}: parameter {name}: expected a sequence of numbers",
                    self.kind
                ))
            }),
            None => Ok(None),
        }
    }
    fn bool_or(&mut self, name: &str, default: bool) -> PyResult<bool> {
        match self.get(name)? {
            Some(v) => v.extract::<bool>().map_err(|_| {
                type_msg_err(format!("{}: parameter {name}: expected a bool", self.kind))
            }),
            None => Ok(default),
        }
    }
    fn finish(self) -> PyResult<()> {
        if let Some(d) = self.dict {
            for k in d.keys() {
                let k: String = k.extract()?;
                if !self.used.contains(&k) {
                    return Err(value_err(format!(
                        "{}: unknown parameter {k:?}; expected some of {:?}",
                        self.kind, self.used
                    )));
                }
            }
        }
        Ok(())
    }
}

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

fn build(kind: &str, dict: Option<&Bound<'_, PyDict>>) -> PyResult<AnyModel> {
    let mut p = Params {
        kind,
        dict,
        used: BTreeSet::new(),
    };
    let m = match kind {
        "robot" => AnyModel::Robot(robot_dynamics(&mut p)?),
        "unicycle" => AnyModel::Unicycle(Unicycle),
        "diff_drive" => {
            let r = p.f64_or("wheel_radius", 0.1)?;
            let l = p.f64_opt("half_track")?;
            let d = p.f64_opt("track")?;
            AnyModel::DiffDrive(match (l, d) {
                (Some(_), Some(_)) => {
                    return Err(value_err(
                        "diff_drive: give either half_track (l, wheel to centre) or track (d = 2 l), not both",
                    ))
                }
                (None, Some(d)) => DiffDrive::with_track(r, d),
                (l, None) => DiffDrive::with_half_track(r, l.unwrap_or(0.25)),
            }
            .map_err(to_py)?)
        }
        "bicycle" => AnyModel::Bicycle(Bicycle::new(p.f64_or("wheelbase", 1.0)?).map_err(to_py)?),
        "bicycle_steered" => {
            let l = p.f64_or("wheelbase", 1.0)?;
            let drive = Drive::from_name(&p.string_or("drive", "rear")?).map_err(to_py)?;
            AnyModel::BicycleSteered(BicycleSteered::new(l, drive).map_err(to_py)?)
        }
        "omni3" => {
            let r = p.f64_or("wheel_radius", 0.05)?;
            let big_r = p.f64_or("base_radius", 0.2)?;
            let a = match p.vec_opt("wheel_angles")? {
                None => Omni3::DEFAULT_ANGLES,
                Some(v) if v.len() == 3 => [v[0], v[1], v[2]],
                Some(v) => {
                    return Err(value_err(format!(
                        "omni3: wheel_angles: expected 3 angles, got {}",
                        v.len()
                    )))
                }
            };
            AnyModel::Omni3(Omni3::new(r, big_r, a).map_err(to_py)?)
        }
        "mecanum" => AnyModel::Mecanum(
            Mecanum::new(
                p.f64_or("wheel_radius", 0.05)?,
                p.f64_or("half_wheelbase", 0.2)?,
                p.f64_or("half_track", 0.2)?,
            )
            .map_err(to_py)?,
        ),
        "pendulum" => AnyModel::Pendulum(
            Pendulum::new(
                p.f64_or("mass", 1.0)?,
                p.f64_or("length", 1.0)?,
                p.f64_or("gravity", 9.81)?,
                p.f64_or("damping", 0.0)?,
            )
            .map_err(to_py)?,
        ),
        "linear_system" => {
            AnyModel::LinearSystem(super::linear::build_linear_system(&mut |k| p.get(k))?)
        }
        "auv" => AnyModel::Auv(
            Auv::new(
                p.f64_or("mass", 2.0)?,
                [
                    p.f64_or("drag_n", 1.0)?,
                    p.f64_or("drag_e", 1.0)?,
                    p.f64_or("drag_d", 1.0)?,
                ],
            )
            .map_err(to_py)?,
        ),
        "rigid_body" => AnyModel::RigidBody(aerial_rigid_body(&mut p)?),
        "quadrotor" => AnyModel::Quadrotor(aerial_quadrotor(&mut p)?),
        "fixed_wing" => AnyModel::FixedWing(aerial_fixed_wing(&mut p)?),
        "diff_drive_dynamics" => AnyModel::DiffDriveDynamics(
            DiffDriveDynamics::new(
                p.f64_or("mass", 1.0)?,
                p.f64_or("yaw_inertia", 0.01)?,
                p.f64_or("track", 0.16)?,
                p.f64_or("com_offset", 0.0)?,
                p.f64_or("rolling_resistance", 0.0)?,
                p.f64_opt("wheel_radius")?,
            )
            .map_err(to_py)?,
        ),
        "kinematic_single_track" => {
            let (st, lo) = ground_limits(&mut p)?;
            let strict = p.bool_or("strict", false)?;
            AnyModel::KinematicSingleTrack(
                KinematicSingleTrack::new(
                    p.f64_or("wheelbase", 0.88392 + 1.50876)?,
                    st,
                    lo,
                    strict,
                )
                .map_err(to_py)?,
            )
        }
        "single_track" => {
            let (st, lo) = ground_limits(&mut p)?;
            let (mu, ky) = crate::models::ground::single_track::COMMONROAD_TIRE;
            AnyModel::SingleTrack(
                SingleTrack::new(
                    p.f64_or("mass", 1225.8878467253344)?,
                    p.f64_or("yaw_inertia", 1538.8533713561394)?,
                    p.f64_or("lf", 0.88392)?,
                    p.f64_or("lr", 1.50876)?,
                    p.f64_or("h_cg", 0.59436)?,
                    p.f64_or("friction", mu)?,
                    p.f64_or("cornering_stiffness_front", ky / mu)?,
                    p.f64_or("cornering_stiffness_rear", ky / mu)?,
                    st,
                    lo,
                    p.f64_or("air_drag", 0.0)?,
                    p.f64_or("rolling_resistance", 0.0)?,
                    p.bool_or("strict", false)?,
                )
                .map_err(to_py)?,
            )
        }
        "single_track_pacejka" => {
            let (st, lo) = ground_limits(&mut p)?;
            AnyModel::SingleTrackPacejka(
                SingleTrackPacejka::new(
                    p.f64_or("mass", 1225.8878467253344)?,
                    p.f64_or("yaw_inertia", 1538.8533713561394)?,
                    p.f64_or("lf", 0.88392)?,
                    p.f64_or("lr", 1.50876)?,
                    p.f64_or("h_cg", 0.59436)?,
                    p.f64_or("wheel_radius", 0.344)?,
                    p.f64_or("wheel_inertia", 1.7)?,
                    p.f64_or("brake_split_front", 0.76)?,
                    p.f64_or("engine_split_front", 1.0)?,
                    st,
                    lo,
                    crate::models::ground::MagicFormulaTire::COMMONROAD,
                    p.bool_or("strict", false)?,
                )
                .map_err(to_py)?,
            )
        }
        "skid_steer" => AnyModel::SkidSteer(
            SkidSteer::new(
                p.f64_or("wheel_radius", 0.1)?,
                p.f64_or("track", 0.5)?,
                p.f64_or("icr_expansion", 1.0)?,
                p.f64_or("icr_x", 0.0)?,
                p.f64_or("slip_right", 0.0)?,
                p.f64_or("slip_left", 0.0)?,
            )
            .map_err(to_py)?,
        ),
        "unicycle_dynamic" => AnyModel::UnicycleDynamic(Reduced {
            sys: UnicycleDyn::new(p.f64_or("mass", 1.0)?, p.f64_or("inertia", 0.1)?)
                .map_err(to_py)?,
        }),
        "bicycle_dynamic" => AnyModel::BicycleDynamic(Reduced {
            sys: BicycleDyn::new(
                p.f64_or("wheelbase", 1.0)?,
                p.f64_or("mass", 1.0)?,
                p.f64_or("inertia", 0.1)?,
                p.f64_or("steer_inertia", 0.01)?,
            )
            .map_err(to_py)?,
        }),
        _ => {
            return Err(value_err(format!(
                "kind: unknown model {kind:?}; expected one of {KINDS:?}"
            )))
        }
    };
    p.finish()?;
    Ok(m)
}

// --- 6-DOF vehicles (models::aerial) ---

fn vec_n(p: &mut Params<'_, '_>, name: &str, n: usize, default: &[f64]) -> PyResult<Vec<f64>> {
    match p.vec_opt(name)? {
        None => Ok(default.to_vec()),
        Some(v) if v.len() == n => Ok(v),
        Some(v) => Err(value_err(format!(
            "{}: {name}: expected {n} numbers, got {}",
            p.kind,
            v.len()
        ))),
    }
}

const EYE3: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// `robot`: a `motioncore.Robot` (copied), `damping`, `armature`, `controller`, `kp`, `kd`.
fn robot_dynamics(p: &mut Params<'_, '_>) -> PyResult<RobotDynamics> {
    let robot = p.get("robot")?.ok_or_else(|| {
        to_py(Error::invalid(
            "robot",
            "expected a motioncore.Robot, got None",
        ))
    })?;
    let robot = robot
        .cast::<super::multibody::PyRobot>()
        .map_err(|_| type_msg_err("robot: parameter robot: expected a motioncore.Robot"))?;
    let tree = robot.get().tree();
    let damping = p.vec_opt("damping")?.unwrap_or_default();
    let armature = p.vec_opt("armature")?.unwrap_or_default();
    let name = p.string_or("controller", "torque")?;
    let kp = p.vec_opt("kp")?.unwrap_or_default();
    let kd = p.vec_opt("kd")?.unwrap_or_default();
    let controller = Controller::from_name(&name, kp, kd).map_err(to_py)?;
    RobotDynamics::new(std::sync::Arc::new(tree), damping, armature, controller).map_err(to_py)
}

fn aerial_rigid_body(p: &mut Params<'_, '_>) -> PyResult<RigidBody> {
    use crate::models::aerial::{Attitude, Form};
    let mass = p.f64_or("mass", 1.0)?;
    let j = vec_n(p, "inertia", 9, &EYE3)?;
    let form = Form::from_name(&p.string_or("form", "mixed")?).map_err(to_py)?;
    let att = Attitude::from_name(&p.string_or("attitude", "quaternion")?).map_err(to_py)?;
    let g = p.f64_or("gravity", 0.0)?;
    RigidBody::new(mass, &j, form, att, g).map_err(to_py)
}

fn aerial_quadrotor(p: &mut Params<'_, '_>) -> PyResult<Quadrotor> {
    use crate::models::aerial::QuadInputs;
    let mass = p.f64_or("mass", 0.03)?;
    let j = vec_n(
        p,
        "inertia",
        9,
        &[1.43e-5, 0.0, 0.0, 0.0, 1.43e-5, 0.0, 0.0, 0.0, 2.89e-5],
    )?;
    let arm = p.f64_or("arm_length", 0.043)?;
    let layout = p.string_or("layout", "x")?;
    let angles = match p.vec_opt("arm_angles")? {
        Some(v) if v.len() == 4 => [v[0], v[1], v[2], v[3]],
        Some(v) => {
            return Err(value_err(format!(
                "quadrotor: arm_angles: expected 4 angles (rad), got {}",
                v.len()
            )))
        }
        None => Quadrotor::layout_angles(&layout).map_err(to_py)?,
    };
    let s = vec_n(p, "spin", 4, &[-1.0, 1.0, -1.0, 1.0])?;
    let bd = vec_n(p, "body_drag", 3, &[0.0; 3])?;
    let k_f = p.f64_or("k_f", 2.3e-8)?;
    let k_m = p.f64_or("k_m", 7.8e-10)?;
    let kd = p.f64_or("rotor_drag", 0.0)?;
    let inputs = QuadInputs::from_name(&p.string_or("inputs", "thrusts")?).map_err(to_py)?;
    let lag = p.f64_or("motor_lag", 0.0)?;
    let g = p.f64_or("gravity", 9.81)?;
    // Rotor limits are used by the Python `saturate`, not by the dynamics.
    p.f64_opt("rotor_speed_min")?;
    p.f64_opt("rotor_speed_max")?;
    Quadrotor::new(
        mass,
        &j,
        arm,
        angles,
        [s[0], s[1], s[2], s[3]],
        k_f,
        k_m,
        kd,
        [bd[0], bd[1], bd[2]],
        inputs,
        lag,
        g,
    )
    .map_err(to_py)
}

fn aerial_fixed_wing(p: &mut Params<'_, '_>) -> PyResult<FixedWing> {
    use crate::models::aerial::fixed_wing::{AEROSONDE, AERO_NAMES};
    let mass = p.f64_or("mass", 13.5)?;
    let jx = p.f64_or("J_x", 0.8244)?;
    let jy = p.f64_or("J_y", 1.135)?;
    let jz = p.f64_or("J_z", 1.759)?;
    let mut c = AEROSONDE;
    for (i, n) in AERO_NAMES.iter().enumerate() {
        c[i] = p.f64_or(n, c[i])?;
    }
    FixedWing::new(mass, jx, jy, jz, c).map_err(to_py)
}

/// Steering and longitudinal limits of the single-track cars (CommonRoad layout);
/// defaults: CommonRoad vehicle 1 (Ford Escort).
fn ground_limits(p: &mut Params<'_, '_>) -> PyResult<(SteeringLimits, LongitudinalLimits)> {
    let st = SteeringLimits::new(
        p.f64_or("steering_min", -0.91)?,
        p.f64_or("steering_max", 0.91)?,
        p.f64_or("steering_rate_min", -0.4)?,
        p.f64_or("steering_rate_max", 0.4)?,
    )
    .map_err(to_py)?;
    let lo = LongitudinalLimits::new(
        p.f64_or("speed_min", -13.9)?,
        p.f64_or("speed_max", 45.8)?,
        p.f64_or("speed_switch", 4.755)?,
        p.f64_or("acceleration_max", 11.5)?,
    )
    .map_err(to_py)?;
    Ok((st, lo))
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

/// `model_kinds()`: the model kinds known to the core.
#[pyfunction]
fn model_kinds() -> Vec<&'static str> {
    KINDS.to_vec()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(model_kinds, m)?)?;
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
