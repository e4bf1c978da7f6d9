//! A robot as a motion model of the crate's contract ([`crate::Model`]): rollouts, noise,
//! exact step Jacobians and filters work on it as on every other model.
//!
//! State `x = [q, v]` (`nq + nv`), inputs `u` and disturbance `e` (a joint-torque noise,
//! `nv`). The continuous dynamics are
//!
//! - `qdot = v` for one-coordinate joints; for a free flyer (`q = [p; quaternion x y z w]`,
//!   `v = [v_lin; w]` in the body frame, Pinocchio's conventions) `pdot = R v_lin` and
//!   `quatdot = quat * (w, 0) / 2` (Sola, Deray & Atchuthan 2018, "A micro Lie theory",
//!   eq. 176); every fixed-step integrator then renormalizes the quaternion at the end of
//!   the step ([`crate::Model::project`]), a retraction onto the unit sphere;
//! - `vdot = ABA(q, v, tau + e - D v)` (Featherstone 2008, Table 7.1), with `D` the diagonal
//!   joint viscous damping, the rotors' inertia (armature) added to the mass matrix's
//!   diagonal, and `tau` the joint torques of the [`Controller`]:
//!   - [`Controller::Torque`]: `u = tau` (`nv`), applied as is. On a free-flying base the
//!     first six entries of `tau` are the wrench `[force; moment]` applied to the base, in
//!     base coordinates (zero for an unactuated base; a push otherwise);
//!   - [`Controller::PdGravity`]: `u = [q_ref, v_ref]`, `tau = K_p (q_ref - q) + K_d (v_ref -
//!     v) + g(q)` (joint-space PD with gravity compensation; Siciliano et al. 2009, §8.5.2);
//!   - [`Controller::ComputedTorque`]: `u = [q_ref, v_ref, a_ref]`, `tau = RNEA(q, v, a_ref +
//!     K_d (v_ref - v) + K_p (q_ref - q)) + D v` (inverse-dynamics control; Siciliano et al.
//!     2009, §8.5.3): the tracking error obeys `e'' + K_d e' + K_p e = 0` exactly.
//!
//!   Controllers are continuous-time: they are evaluated at every stage of the integrator,
//!   inside the core, so a rollout of `N` particles has no Python in its loop. They need a
//!   fixed base (`nq = nv`).
//!
//! The equations are written once over the scalar ([`crate::scalar::Real`]), so the exact
//! Jacobians `F_x`, `F_u`, `F_e` of a step come from dual numbers like every model's. The
//! multibody workspaces ([`Data`]) live in a small per-thread cache keyed by the model and
//! the scalar type, so a step allocates nothing after its first call on a thread.

use super::aba::{aba_kernel, aba_unchecked};
use super::data::Data;
use super::model::{JointType, Model as Tree};
use super::num::Num;
use super::rnea::{rnea_kernel, rnea_unchecked};
use super::spatial::Force;
use crate::error::{Error, Result};
use crate::lanes::{retype, retype_mut, F64x8};
use crate::model::Model;
use crate::scalar::Real;
use crate::simd_dispatch::LaneKernel;
use crate::threads::Cached;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The joint torques of a [`RobotDynamics`]: open loop or one of the built-in controllers.
#[derive(Clone, Debug, PartialEq)]
pub enum Controller {
    /// `u = tau`, the joint torques (`nv`).
    Torque,
    /// `u = [q_ref, v_ref]`: joint-space PD with gravity compensation, gains per joint.
    PdGravity {
        /// Stiffness `K_p` (N m / rad or N / m), one per velocity.
        kp: Vec<f64>,
        /// Damping `K_d` (N m s / rad or N s / m), one per velocity.
        kd: Vec<f64>,
    },
    /// `u = [q_ref, v_ref, a_ref]`: computed torque, gains per joint.
    ComputedTorque {
        /// Stiffness `K_p` (1/s^2), one per velocity.
        kp: Vec<f64>,
        /// Damping `K_d` (1/s), one per velocity.
        kd: Vec<f64>,
    },
}

impl Controller {
    /// `"torque"`, `"pd_gravity"` or `"computed_torque"`.
    pub fn name(&self) -> &'static str {
        match self {
            Controller::Torque => "torque",
            Controller::PdGravity { .. } => "pd_gravity",
            Controller::ComputedTorque { .. } => "computed_torque",
        }
    }
    /// The controller of `name` with gains `kp`, `kd` (ignored for `"torque"`).
    pub fn from_name(name: &str, kp: Vec<f64>, kd: Vec<f64>) -> Result<Self> {
        match name {
            "torque" => Ok(Controller::Torque),
            "pd_gravity" => Ok(Controller::PdGravity { kp, kd }),
            "computed_torque" => Ok(Controller::ComputedTorque { kp, kd }),
            _ => Err(Error::invalid(
                "controller",
                format!(
                    "expected one of [\"torque\", \"pd_gravity\", \"computed_torque\"], \
                     got {name:?}"
                ),
            )),
        }
    }
    /// Reference blocks per velocity in the input (`tau`: 1, PD: 2, computed torque: 3).
    fn blocks(&self) -> usize {
        match self {
            Controller::Torque => 1,
            Controller::PdGravity { .. } => 2,
            Controller::ComputedTorque { .. } => 3,
        }
    }
}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A robot (kinematic tree) as a motion model; see the module docs.
#[derive(Debug)]
pub struct RobotDynamics {
    tree: Arc<Tree<f64>>,
    damping: Vec<f64>,
    controller: Controller,
    vel: Vec<usize>,
    id: u64,
}

impl Clone for RobotDynamics {
    fn clone(&self) -> Self {
        // same shapes and numbers: the clone may share the cached workspaces
        Self {
            tree: self.tree.clone(),
            damping: self.damping.clone(),
            controller: self.controller.clone(),
            vel: self.vel.clone(),
            id: self.id,
        }
    }
}

fn check_gains(name: &str, g: &[f64], nv: usize) -> Result<()> {
    if g.len() != nv {
        return Err(Error::shape(
            name,
            format!("{nv} values (one per velocity)"),
            format!("{} values", g.len()),
        ));
    }
    if let Some((k, v)) = g
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
    {
        return Err(Error::invalid(
            name,
            format!("expected finite values >= 0, got {v} at index {k}"),
        ));
    }
    Ok(())
}

/// The per-thread workspace of one model in one scalar type.
struct Work<T: Num> {
    tree: Tree<T>,
    data: Data<T>,
    /// torques (`nv`)
    tau: Vec<T>,
    /// commanded accelerations (`nv`)
    acc: Vec<T>,
}

/// How the dynamics call RNEA and ABA: [`Inlined`] compiles their bodies into the caller (the
/// lane dynamics, so that the SIMD-dispatch clones get them with their vector instructions),
/// [`Called`] calls them (`f64` and dual numbers: one copy of each algorithm, short compiles).
trait Kernels {
    #[allow(clippy::too_many_arguments)]
    fn rnea<T: Num>(
        model: &Tree<T>,
        data: &mut Data<T>,
        q: &[T],
        v: &[T],
        a: &[T],
        f_ext: Option<&[Force<T>]>,
        gravity: bool,
        tau: &mut [T],
    );
    fn aba<T: Num>(
        model: &Tree<T>,
        data: &mut Data<T>,
        q: &[T],
        v: &[T],
        tau: &[T],
        f_ext: Option<&[Force<T>]>,
        qdd: &mut [T],
    ) -> Result<()>;
}

/// RNEA and ABA compiled into the caller.
struct Inlined;
/// RNEA and ABA called.
struct Called;

impl Kernels for Inlined {
    #[inline(always)]
    fn rnea<T: Num>(
        m: &Tree<T>,
        d: &mut Data<T>,
        q: &[T],
        v: &[T],
        a: &[T],
        f: Option<&[Force<T>]>,
        g: bool,
        tau: &mut [T],
    ) {
        rnea_kernel(m, d, q, v, a, f, g, tau)
    }
    #[inline(always)]
    fn aba<T: Num>(
        m: &Tree<T>,
        d: &mut Data<T>,
        q: &[T],
        v: &[T],
        tau: &[T],
        f: Option<&[Force<T>]>,
        qdd: &mut [T],
    ) -> Result<()> {
        aba_kernel(m, d, q, v, tau, f, qdd)
    }
}

impl Kernels for Called {
    #[inline(always)]
    fn rnea<T: Num>(
        m: &Tree<T>,
        d: &mut Data<T>,
        q: &[T],
        v: &[T],
        a: &[T],
        f: Option<&[Force<T>]>,
        g: bool,
        tau: &mut [T],
    ) {
        rnea_unchecked(m, d, q, v, a, f, g, tau)
    }
    #[inline(always)]
    fn aba<T: Num>(
        m: &Tree<T>,
        d: &mut Data<T>,
        q: &[T],
        v: &[T],
        tau: &[T],
        f: Option<&[Force<T>]>,
        qdd: &mut [T],
    ) -> Result<()> {
        aba_unchecked(m, d, q, v, tau, f, qdd)
    }
}

impl RobotDynamics {
    /// A motion model of `tree` with joint viscous `damping` and rotor inertia `armature`
    /// (one value >= 0 per velocity each; empty for none: the tree's own armature is then
    /// kept) and `controller` (fixed base only for the built-in controllers).
    pub fn new(
        tree: Arc<Tree<f64>>,
        damping: Vec<f64>,
        armature: Vec<f64>,
        controller: Controller,
    ) -> Result<Self> {
        let tree = if armature.is_empty() {
            tree
        } else {
            let mut t = (*tree).clone();
            t.set_armature(&armature)?;
            Arc::new(t)
        };
        let nv = tree.nv();
        let damping = if damping.is_empty() {
            vec![0.0; nv]
        } else {
            damping
        };
        check_gains("damping", &damping, nv)?;
        match &controller {
            Controller::Torque => {}
            Controller::PdGravity { kp, kd } | Controller::ComputedTorque { kp, kd } => {
                // q_ref - q is a velocity-like error only where v = dq/dt: one-coordinate
                // joints (not a free flyer's quaternion, nor a planar joint's body-frame
                // velocity).
                if let Some(i) = (0..tree.nb()).find(|&i| tree.kind[i].nv() != 1) {
                    return Err(Error::invalid(
                        "controller",
                        format!(
                            "{:?} needs a fixed base of one-coordinate joints (v = dq/dt); \
                             this robot has the {} joint {:?} (nq = {}, nv = {nv})",
                            controller.name(),
                            tree.kind[i].name(),
                            tree.joint_names[i],
                            tree.nq()
                        ),
                    ));
                }
                check_gains("kp", kp, nv)?;
                check_gains("kd", kd, nv)?;
            }
        }
        let nq = tree.nq();
        Ok(Self {
            tree,
            damping,
            controller,
            vel: (nq..nq + nv).collect(),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        })
    }

    /// [`Model::rhs_lanes`]: not generic over the callers' fusion mode and not inlined,
    /// so that the dynamics are compiled once per SIMD level (not per stage of the
    /// integrators, nor per mode of the caller); they run in the mode of the level
    /// ([`LaneRhs`]).
    #[inline(never)]
    fn lane_rhs(&self, x: &[F64x8], u: &[F64x8], e: &[F64x8], xdot: &mut [F64x8]) {
        crate::simd_dispatch::run_lanes(LaneRhs {
            model: self,
            x,
            u,
            e,
            xdot,
        })
    }

    /// The kinematic tree.
    pub fn tree(&self) -> &Tree<f64> {
        &self.tree
    }
    /// The joint viscous damping (one per velocity).
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Run `f` on this thread's workspace for scalar `T` (made on first use, then kept
    /// by the thread: [`crate::threads::Cached`], under this model's id). Always inlined
    /// with `f`, so that a lane rollout compiles the dynamics into its SIMD-dispatch
    /// clone: `f` runs here, not in a closure of `LocalKey::with` (a function of its own,
    /// compiled for the baseline instructions). (A nested call for the same model and
    /// scalar makes a workspace of its own.)
    #[inline(always)]
    fn with_work<T: Num + 'static, R>(&self, f: impl FnOnce(&mut Work<T>) -> R) -> R {
        let mut w = Cached::take_or(self.id, || {
            let tree = self.tree.cast::<T>();
            let data = Data::new(&tree);
            let nv = tree.nv();
            Work {
                tree,
                data,
                tau: vec![T::zero(); nv],
                acc: vec![T::zero(); nv],
            }
        });
        f(&mut *w)
    }

    /// `qdot` of the joints from `(q, v)` (the tangent map at `dt = 0` of
    /// [`super::configuration::integrate`]).
    #[inline(always)]
    fn qdot<T: Num>(&self, q: &[T], v: &[T], qd: &mut [T]) {
        let tree = &*self.tree;
        for i in 0..tree.nb() {
            let (iq, iv) = (tree.idx_q[i], tree.idx_v[i]);
            match tree.kind[i] {
                JointType::FreeFlyer => {
                    let (x, y, z, w) = (q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                    let n2 = x * x + y * y + z * z + w * w;
                    let (vx, vy, vz) = (v[iv], v[iv + 1], v[iv + 2]);
                    // p' = R v_lin, R of the normalized quaternion
                    let two = T::c(2.0);
                    let r = [
                        [
                            (w * w + x * x - y * y - z * z) / n2,
                            two * (x * y - w * z) / n2,
                            two * (x * z + w * y) / n2,
                        ],
                        [
                            two * (x * y + w * z) / n2,
                            (w * w - x * x + y * y - z * z) / n2,
                            two * (y * z - w * x) / n2,
                        ],
                        [
                            two * (x * z - w * y) / n2,
                            two * (y * z + w * x) / n2,
                            (w * w - x * x - y * y + z * z) / n2,
                        ],
                    ];
                    for a in 0..3 {
                        qd[iq + a] = r[a][0] * vx + r[a][1] * vy + r[a][2] * vz;
                    }
                    // quat' = quat * (w, 0) / 2
                    let h = T::c(0.5);
                    let (ox, oy, oz) = (v[iv + 3], v[iv + 4], v[iv + 5]);
                    qd[iq + 3] = h * (w * ox + y * oz - z * oy);
                    qd[iq + 4] = h * (w * oy + z * ox - x * oz);
                    qd[iq + 5] = h * (w * oz + x * oy - y * ox);
                    qd[iq + 6] = -h * (x * ox + y * oy + z * oz);
                }
                JointType::Planar => {
                    // [x'; y'] = R(theta) [vx; vy]
                    let (s, c) = q[iq + 2].joint_sin_cos();
                    qd[iq] = c * v[iv] - s * v[iv + 1];
                    qd[iq + 1] = s * v[iv] + c * v[iv + 1];
                    qd[iq + 2] = v[iv + 2];
                }
                _ => qd[iq] = v[iv],
            }
        }
    }

    /// `vdot` from `(q, v)` and the input and disturbance, through the controller.
    #[inline(always)]
    fn vdot<T: Num + 'static, K: Kernels>(&self, q: &[T], v: &[T], u: &[T], e: &[T], vd: &mut [T]) {
        let nv = self.tree.nv();
        self.with_work::<T, _>(
            #[inline(always)]
            |w| {
                let Work {
                    tree,
                    data,
                    tau,
                    acc,
                } = w;
                match &self.controller {
                    Controller::Torque => tau.copy_from_slice(&u[..nv]),
                    Controller::PdGravity { kp, kd } => {
                        acc.fill(T::zero());
                        K::rnea(tree, data, q, acc, acc, None, true, tau);
                        for i in 0..nv {
                            tau[i] +=
                                T::c(kp[i]) * (u[i] - q[i]) + T::c(kd[i]) * (u[nv + i] - v[i]);
                        }
                    }
                    Controller::ComputedTorque { kp, kd } => {
                        for i in 0..nv {
                            acc[i] = u[2 * nv + i]
                                + T::c(kd[i]) * (u[nv + i] - v[i])
                                + T::c(kp[i]) * (u[i] - q[i]);
                        }
                        K::rnea(tree, data, q, v, acc, None, true, tau);
                        for i in 0..nv {
                            tau[i] += T::c(self.damping[i]) * v[i];
                        }
                    }
                }
                for i in 0..nv {
                    tau[i] = tau[i] + e[i] - T::c(self.damping[i]) * v[i];
                }
                if K::aba(tree, data, q, v, tau, None, vd).is_err() {
                    // a singular articulated inertia: the rollout reports the non-finite state
                    vd.fill(T::c(f64::NAN));
                }
            },
        )
    }

    /// `xdot = [qdot; vdot]`, written once over the scalar (`f64`, duals, lanes).
    #[inline(always)]
    fn rhs_num<T: Num + 'static, K: Kernels>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        let nq = self.tree.nq();
        let (q, v) = x.split_at(nq);
        let (qd, vd) = xdot.split_at_mut(nq);
        self.qdot(q, v, qd);
        self.vdot::<T, K>(q, v, u, e, vd);
    }

    /// Only the `qdot` part of [`Self::rhs_num`].
    #[inline(always)]
    fn positions_num<T: Num>(&self, x: &[T], xdot: &mut [T]) {
        let nq = self.tree.nq();
        let (q, v) = x.split_at(nq);
        self.qdot(q, v, &mut xdot[..nq]);
    }

    /// Renormalize the free-flyer quaternions.
    #[inline(always)]
    fn project_num<T: Num>(&self, x: &mut [T]) {
        let t = &*self.tree;
        for i in 0..t.nb() {
            if t.kind[i] == JointType::FreeFlyer {
                let iq = t.idx_q[i];
                let qq = &mut x[iq + 3..iq + 7];
                let n = (qq[0] * qq[0] + qq[1] * qq[1] + qq[2] * qq[2] + qq[3] * qq[3]).sqrt();
                for c in qq.iter_mut() {
                    *c /= n;
                }
            }
        }
    }
}

impl Model for RobotDynamics {
    fn name(&self) -> &'static str {
        "robot"
    }
    fn nx(&self) -> usize {
        self.tree.nq() + self.tree.nv()
    }
    fn nu(&self) -> usize {
        self.controller.blocks() * self.tree.nv()
    }
    fn ne(&self) -> usize {
        self.tree.nv()
    }
    fn state_names(&self) -> Vec<String> {
        let t = &*self.tree;
        let mut q = Vec::with_capacity(self.nx());
        let mut v = Vec::with_capacity(t.nv());
        for (i, name) in t.joint_names.iter().enumerate() {
            if t.kind[i] == JointType::FreeFlyer {
                for c in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
                    q.push(format!("{name}.{c}"));
                }
                for c in ["vx", "vy", "vz", "wx", "wy", "wz"] {
                    v.push(format!("{name}.{c}"));
                }
            } else if t.kind[i] == JointType::Planar {
                for c in ["x", "y", "theta"] {
                    q.push(format!("{name}.{c}"));
                }
                for c in ["vx", "vy", "wz"] {
                    v.push(format!("{name}.{c}"));
                }
            } else {
                q.push(name.clone());
                v.push(format!("{name}.v"));
            }
        }
        q.extend(v);
        q
    }
    fn input_names(&self) -> Vec<String> {
        let v: Vec<String> = self.state_names().split_off(self.tree.nq());
        let tau = v
            .iter()
            .map(|n| format!("{}.tau", n.trim_end_matches(".v")));
        match self.controller {
            Controller::Torque => tau.collect(),
            _ => {
                let q = &self.state_names()[..self.tree.nq()];
                let mut names: Vec<String> = q.iter().map(|n| format!("{n}.ref")).collect();
                names.extend(v.iter().map(|n| format!("{n}.ref")));
                if matches!(self.controller, Controller::ComputedTorque { .. }) {
                    names.extend(
                        v.iter()
                            .map(|n| format!("{}.a.ref", n.trim_end_matches(".v"))),
                    );
                }
                names
            }
        }
    }
    fn disturbance_names(&self) -> Vec<String> {
        let v: Vec<String> = self.state_names().split_off(self.tree.nq());
        v.iter()
            .map(|n| format!("{}.tau_noise", n.trim_end_matches(".v")))
            .collect()
    }

    fn rhs<T: Real>(&self, x: &[T], u: &[T], e: &[T], xdot: &mut [T]) {
        self.rhs_num::<T, Called>(x, u, e, xdot)
    }

    /// Semi-implicit Euler's second evaluation needs only `qdot` (no second ABA).
    fn rhs_positions<T: Real>(&self, x: &[T], _u: &[T], _e: &[T], xdot: &mut [T]) {
        self.positions_num(x, xdot)
    }

    /// The same equations on 8 particles at once (the generic ABA over lanes).
    const SIMD: bool = true;

    /// The dynamics run compiled for the CPU's widest vectors, once per SIMD level
    /// (`RobotDynamics::lane_rhs`).
    #[inline(always)]
    fn rhs_lanes<const F: bool>(
        &self,
        x: &[F64x8<F>],
        u: &[F64x8<F>],
        e: &[F64x8<F>],
        xdot: &mut [F64x8<F>],
    ) {
        self.lane_rhs(retype(x), retype(u), retype(e), retype_mut(xdot))
    }

    #[inline(always)]
    fn rhs_positions_lanes<const F: bool>(
        &self,
        x: &[F64x8<F>],
        _u: &[F64x8<F>],
        _e: &[F64x8<F>],
        xdot: &mut [F64x8<F>],
    ) {
        self.positions_num(x, xdot)
    }

    /// The torque noise enters the equations: nothing to perturb.
    #[inline(always)]
    fn perturb_lanes<const F: bool>(
        &self,
        _x: &mut [F64x8<F>],
        _u: &mut [F64x8<F>],
        _e: &[F64x8<F>],
    ) {
    }

    fn velocity_states(&self) -> &[usize] {
        &self.vel
    }

    fn check_state(&self, x: &[f64]) -> Result<()> {
        let t = &*self.tree;
        for i in 0..t.nb() {
            if t.kind[i] == JointType::FreeFlyer {
                let iq = t.idx_q[i];
                let n = x[iq + 3..iq + 7].iter().map(|v| v * v).sum::<f64>().sqrt();
                if (n - 1.0).abs() > 1e-6 {
                    return Err(Error::invalid(
                        "x",
                        format!(
                            "the quaternion x[{}:{}] (x y z w) of joint {:?} must be unit \
                             (|norm - 1| <= 1e-6), got norm {n}",
                            iq + 3,
                            iq + 7,
                            t.joint_names[i]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    const PROJECT: bool = true;

    fn project<T: Real>(&self, x: &mut [T]) {
        self.project_num(x)
    }

    #[inline(always)]
    fn project_lanes<const F: bool>(&self, x: &mut [F64x8<F>]) {
        self.project_num(x)
    }
}

/// The lane dynamics of [`RobotDynamics::lane_rhs`] as a [`LaneKernel`]: it runs in the
/// fusion mode of the level it is dispatched at (the lanes it is given are retyped to it;
/// the caller's mode is that of the same level).
struct LaneRhs<'a> {
    model: &'a RobotDynamics,
    x: &'a [F64x8],
    u: &'a [F64x8],
    e: &'a [F64x8],
    xdot: &'a mut [F64x8],
}

impl LaneKernel for LaneRhs<'_> {
    type Output = ();
    #[inline(always)]
    fn run<const F: bool>(self) {
        let xdot = retype_mut(self.xdot);
        self.model.rhs_num::<F64x8<F>, Inlined>(
            retype(self.x),
            retype(self.u),
            retype(self.e),
            xdot,
        )
    }
}

crate::models::params::param_set! {
    /// Parameters of [`RobotDynamics`] beside the robot itself: per-velocity `damping` and
    /// `armature` (none by default), the `controller` (`"torque"`, `"pd_gravity"`,
    /// `"computed_torque"`; the joint torques by default) and its gains `kp`, `kd`.
    pub struct RobotDynamicsParams {
        /// Joint viscous damping, one value >= 0 per velocity.
        pub damping: Option<Vec<f64>> = None,
        /// Rotor inertia added to the mass matrix's diagonal, one value >= 0 per velocity.
        pub armature: Option<Vec<f64>> = None,
        /// `"torque"`, `"pd_gravity"` or `"computed_torque"`.
        pub controller: String = String::from("torque"),
        /// Proportional gains, one per velocity.
        pub kp: Option<Vec<f64>> = None,
        /// Derivative gains, one per velocity.
        pub kd: Option<Vec<f64>> = None,
    }
}

impl RobotDynamics {
    /// The robot `tree` as a motion model with the parameters `p` (checked here).
    pub fn from_params(tree: Arc<Tree<f64>>, p: &RobotDynamicsParams) -> Result<Self> {
        let v = |x: &Option<Vec<f64>>| x.clone().unwrap_or_default();
        let controller = Controller::from_name(&p.controller, v(&p.kp), v(&p.kd))?;
        Self::new(tree, v(&p.damping), v(&p.armature), controller)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;
    use crate::jacobian::step_jacobians;
    use crate::model::{step, workspace_len};
    use crate::multibody::energy::kinetic_energy;
    use crate::multibody::urdf::{from_urdf_str, from_urdf_str_floating};
    use crate::rollout::{rollout, RolloutArgs, Rows};
    use nalgebra::Vector3;

    const ARM: &str = r#"<robot name="arm">
      <link name="base"/>
      <link name="l1"><inertial><origin xyz="0.2 0.01 0"/><mass value="2"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
      <link name="l2"><inertial><origin xyz="0.15 0 0.02"/><mass value="1"/>
        <inertia ixx="0.004" ixy="0.001" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <link name="l3"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
        <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="0.4 0 0" rpy="1.5707963 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
      <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
        <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
    </robot>"#;

    const BOX: &str = r#"<robot name="box"><link name="torso"><inertial><mass value="3"/>
      <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
      <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
      <joint name="j" type="revolute"><parent link="torso"/><child link="arm"/>
      <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
      <limit lower="-3" upper="3" effort="10" velocity="5"/></joint></robot>"#;

    fn arm(controller: Controller) -> RobotDynamics {
        RobotDynamics::new(
            Arc::new(from_urdf_str(ARM).unwrap()),
            vec![],
            vec![],
            controller,
        )
        .unwrap()
    }

    fn run(
        m: &RobotDynamics,
        integ: Integrator,
        x0: &[f64],
        u: &[f64],
        dt: f64,
        steps: usize,
    ) -> Vec<f64> {
        let nx = m.nx();
        let mut out = vec![0.0; (steps + 1) * nx];
        let args = RolloutArgs {
            x0: Rows::Shared(x0),
            inputs: Rows::Shared(u),
            n: 1,
            steps,
            dt,
            additive: None,
            disturbance: None,
            seed: 1,
            first_particle: 0,
        };
        rollout(m, integ, &args, &mut out).unwrap();
        out
    }

    #[test]
    fn computed_torque_follows_a_constant_acceleration_reference() {
        // tau = RNEA(q, v, a_ref) (no feedback): the closed loop has qdd = a_ref exactly,
        // so RK4 follows q_ref(t) = q0 + v0 t + a t^2 / 2 to rounding.
        let m = arm(Controller::ComputedTorque {
            kp: vec![0.0; 3],
            kd: vec![0.0; 3],
        });
        let (q0, v0, a) = ([0.3, -0.5, 0.1], [0.2, 0.1, -0.05], [0.4, -0.3, 0.2]);
        let (dt, steps) = (1e-2, 100);
        let u: Vec<f64> = (0..steps)
            .flat_map(|_| [[0.0; 3], [0.0; 3], a].concat())
            .collect();
        let x0 = [q0, v0].concat();
        let out = run(&m, Integrator::Rk4, &x0, &u, dt, steps);
        let t = dt * steps as f64;
        for i in 0..3 {
            let q = q0[i] + v0[i] * t + 0.5 * a[i] * t * t;
            let v = v0[i] + a[i] * t;
            assert!((out[steps * 6 + i] - q).abs() < 1e-12, "q{i}");
            assert!((out[steps * 6 + 3 + i] - v).abs() < 1e-12, "v{i}");
        }
    }

    #[test]
    fn computed_torque_feedback_converges() {
        // e'' + kd e' + kp e = 0 from an initial error: after 3 s with kp = 100, kd = 20
        // (critically damped, rate 10/s) the error is about 31 e^-30.
        let m = arm(Controller::ComputedTorque {
            kp: vec![100.0; 3],
            kd: vec![20.0; 3],
        });
        let r = [0.5, 0.2, -0.1];
        let u: Vec<f64> = (0..3000)
            .flat_map(|_| [r, [0.0; 3], [0.0; 3]].concat())
            .collect();
        let out = run(&m, Integrator::Rk4, &[0.0; 6], &u, 1e-3, 3000);
        for i in 0..3 {
            let e0 = r[i];
            let tt = 3.0;
            let e = e0 * (1.0 + 10.0 * tt) * (-10.0 * tt).exp();
            assert!((r[i] - out[3000 * 6 + i] - e).abs() < 1e-9);
        }
    }

    #[test]
    fn energy_is_conserved_without_torque_and_gravity() {
        let mut tree = from_urdf_str(ARM).unwrap();
        tree.set_gravity(Vector3::zeros());
        let m =
            RobotDynamics::new(Arc::new(tree.clone()), vec![], vec![], Controller::Torque).unwrap();
        let x0 = [0.3, -0.5, 0.1, 1.0, -2.0, 0.5];
        let mut d = Data::new(&tree);
        let e0 = kinetic_energy(&tree, &mut d, &x0[..3], &x0[3..]).unwrap();
        let mut drift = [0.0; 2];
        for (k, dt) in [2e-3, 1e-3].iter().enumerate() {
            let steps = (1.0 / dt) as usize;
            let out = run(&m, Integrator::Rk4, &x0, &vec![0.0; 3 * steps], *dt, steps);
            let x1 = &out[steps * 6..];
            let e1 = kinetic_energy(&tree, &mut d, &x1[..3], &x1[3..]).unwrap();
            drift[k] = ((e1 - e0) / e0).abs();
        }
        assert!(drift[1] < 1e-9, "{drift:?}");
        // fourth order: halving dt divides the drift by about 16
        assert!(drift[0] / drift[1] > 10.0, "{drift:?}");
    }

    #[test]
    fn a_thrown_body_follows_the_parabola_of_its_centre_of_mass() {
        // a free box with a limb at rest in its joint: the centre of mass moves on a
        // parabola whatever the tumbling; the quaternion stays unit over 1e5 steps
        let tree = from_urdf_str_floating(BOX).unwrap();
        let m =
            RobotDynamics::new(Arc::new(tree.clone()), vec![], vec![], Controller::Torque).unwrap();
        assert_eq!((m.nx(), m.nu(), m.ne()), (8 + 7, 7, 7));
        let x0 = [
            0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, // q: p, quaternion, joint
            1.0, 0.5, 4.0, 0.3, -2.0, 1.0, 0.0, // v: linear, angular (body), joint
        ];
        let com = |x: &[f64]| {
            let mut d = Data::new(&tree);
            crate::multibody::centroidal::center_of_mass(&tree, &mut d, &x[..8]).unwrap()
        };
        let c0 = com(&x0);
        // initial CoM velocity: the linear rows of the centroidal momentum matrix
        let mut d = Data::new(&tree);
        let mut ag = vec![0.0; 6 * 7];
        crate::multibody::centroidal::centroidal_momentum_matrix(&tree, &mut d, &x0[..8], &mut ag)
            .unwrap();
        let mut vc0 = Vector3::zeros();
        for r in 0..3 {
            vc0[r] = (0..7).map(|k| ag[r * 7 + k] * x0[8 + k]).sum::<f64>() / tree.total_mass();
        }
        let (dt, steps) = (1e-3, 10_000); // 1e5 steps in tests/test_robot_model.py (release)
        let out = run(&m, Integrator::Rk4, &x0, &vec![0.0; 7 * steps], dt, steps);
        for k in [steps / 10, steps] {
            let x = &out[k * 15..(k + 1) * 15];
            let t = k as f64 * dt;
            let want = c0 + vc0 * t + tree.gravity * (0.5 * t * t);
            let got = com(x);
            assert!(
                (got - want).norm() < 1e-8 * (1.0 + want.norm()),
                "t = {t}: {got} vs {want}"
            );
            let n: f64 = x[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn step_jacobians_equal_finite_differences() {
        for m in [
            arm(Controller::Torque),
            arm(Controller::PdGravity {
                kp: vec![10.0, 20.0, 5.0],
                kd: vec![1.0, 2.0, 0.5],
            }),
            arm(Controller::ComputedTorque {
                kp: vec![10.0, 20.0, 5.0],
                kd: vec![1.0, 2.0, 0.5],
            }),
        ] {
            let (nx, nu) = (m.nx(), m.nu());
            let x = [0.3, -0.5, 0.1, 1.0, -2.0, 0.5];
            let u: Vec<f64> = (0..nu).map(|k| 0.3 * (k as f64 + 1.0).sin()).collect();
            let e = [0.1, -0.2, 0.05];
            let dt = 0.01;
            let j = step_jacobians(&m, Integrator::Rk4, &x, &u, &e, dt).unwrap();
            let f = |x: &[f64], u: &[f64], e: &[f64]| {
                let mut out = vec![0.0; nx];
                let mut ws = vec![0.0; workspace_len(nx, nu)];
                step(&m, Integrator::Rk4, x, u, e, dt, &mut out, &mut ws);
                out
            };
            let h = 1e-6;
            for c in 0..nx {
                let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
                xp[c] += h;
                xm[c] -= h;
                let (fp, fm) = (f(&xp, &u, &e), f(&xm, &u, &e));
                for r in 0..nx {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (j.fx[(r, c)] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{} F_x",
                        m.controller.name()
                    );
                }
            }
            for c in 0..nu {
                let (mut up, mut um) = (u.clone(), u.clone());
                up[c] += h;
                um[c] -= h;
                let (fp, fm) = (f(&x, &up, &e), f(&x, &um, &e));
                for r in 0..nx {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!((j.fu[(r, c)] - fd).abs() < 1e-6 * (1.0 + fd.abs()));
                }
            }
        }
    }

    #[test]
    fn semi_implicit_euler_is_v_then_q() {
        let m = arm(Controller::Torque);
        let tree = from_urdf_str(ARM).unwrap();
        let (x, u, dt) = ([0.3, -0.5, 0.1, 1.0, -2.0, 0.5], [0.5, -0.2, 0.1], 1e-3);
        let mut out = [0.0; 6];
        let mut ws = vec![0.0; workspace_len(6, 3)];
        step(
            &m,
            Integrator::SemiImplicitEuler,
            &x,
            &u,
            &[0.0; 3],
            dt,
            &mut out,
            &mut ws,
        );
        let mut a = [0.0; 3];
        let mut d = Data::new(&tree);
        crate::multibody::aba::aba(&tree, &mut d, &x[..3], &x[3..], &u, None, &mut a).unwrap();
        for i in 0..3 {
            let v = x[3 + i] + dt * a[i];
            assert_eq!(out[3 + i], v);
            assert_eq!(out[i], x[i] + dt * v);
        }
    }

    #[test]
    fn bad_arguments_are_named() {
        let tree = Arc::new(from_urdf_str(ARM).unwrap());
        let e = RobotDynamics::new(
            tree.clone(),
            vec![0.1, -1.0, 0.0],
            vec![],
            Controller::Torque,
        );
        assert!(format!("{}", e.unwrap_err()).contains("damping"));
        let e = RobotDynamics::new(tree.clone(), vec![0.1], vec![], Controller::Torque);
        assert!(format!("{}", e.unwrap_err()).contains("damping"));
        let c = Controller::PdGravity {
            kp: vec![1.0; 2],
            kd: vec![1.0; 3],
        };
        assert!(format!(
            "{}",
            RobotDynamics::new(tree, vec![], vec![], c).unwrap_err()
        )
        .contains("kp"));
        let fl = Arc::new(from_urdf_str_floating(BOX).unwrap());
        let c = Controller::ComputedTorque {
            kp: vec![1.0; 7],
            kd: vec![1.0; 7],
        };
        assert!(format!(
            "{}",
            RobotDynamics::new(fl.clone(), vec![], vec![], c).unwrap_err()
        )
        .contains("fixed base"));
        let m = RobotDynamics::new(fl, vec![], vec![], Controller::Torque).unwrap();
        let mut x = vec![0.0; 15];
        x[6] = 1.1;
        assert!(format!("{}", m.check_state(&x).unwrap_err()).contains("quaternion"));
    }

    #[test]
    fn armature_is_on_the_mass_matrix_diagonal_in_rnea_crba_and_aba() {
        use crate::multibody::{aba::aba, crba::crba, rnea::rnea};
        let plain = from_urdf_str(ARM).unwrap();
        let mut arm_tree = plain.clone();
        let r = [0.3, 0.2, 0.1];
        arm_tree.set_armature(&r).unwrap();
        let (q, v, a) = ([0.3, -0.5, 0.1], [1.0, -2.0, 0.5], [0.4, -0.3, 0.2]);
        let (mut d0, mut d1) = (Data::new(&plain), Data::new(&arm_tree));
        let (mut m0, mut m1) = ([0.0; 9], [0.0; 9]);
        crba(&plain, &mut d0, &q, &mut m0).unwrap();
        crba(&arm_tree, &mut d1, &q, &mut m1).unwrap();
        let (mut t0, mut t1) = ([0.0; 3], [0.0; 3]);
        rnea(&plain, &mut d0, &q, &v, &a, None, &mut t0).unwrap();
        rnea(&arm_tree, &mut d1, &q, &v, &a, None, &mut t1).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let want = m0[i * 3 + j] + if i == j { r[i] } else { 0.0 };
                assert!((m1[i * 3 + j] - want).abs() < 1e-14);
            }
            assert!((t1[i] - t0[i] - r[i] * a[i]).abs() < 1e-13);
        }
        let mut back = [0.0; 3];
        aba(&arm_tree, &mut d1, &q, &v, &t1, None, &mut back).unwrap();
        for i in 0..3 {
            assert!((back[i] - a[i]).abs() < 1e-12, "{back:?}");
        }
        let m = RobotDynamics::new(
            Arc::new(plain),
            vec![],
            vec![0.1, -0.1, 0.0],
            Controller::Torque,
        );
        assert!(format!("{}", m.unwrap_err()).contains("armature"));
    }
}
