//! Frame kinematics: Jacobian, velocity and acceleration of a frame (Pinocchio's
//! `computeFrameJacobian`, `getFrameVelocity`, `getFrameAcceleration`,
//! `getFrameClassicalAcceleration`).
//!
//! Results are 6-vectors in Pinocchio's order `[linear; angular]`, in one of three
//! [`Reference`]s (Featherstone 2008, §2.8 for the change of frame of a motion):
//! - `World`: the spatial velocity, world axes, linear part at the world origin;
//! - `Local`: the frame's own axes and origin (`f_M_world` applied to the above);
//! - `LocalWorldAligned`: the frame origin's velocity and the angular velocity, world axes.
//!
//! The Jacobian column of velocity `k` of a joint supporting the frame's body is the joint's
//! motion subspace column in world coordinates, `world_M_joint S_k`, then changed to the
//! reference; the other columns are zero. `J v` is the frame velocity. The classical
//! acceleration is `a_lin + w x v_lin` of the spatial acceleration and velocity in the
//! reference (in `Local` or `LocalWorldAligned`, the acceleration of the frame origin); at
//! `a = 0` the acceleration is the `dJ/dt v` term.

use super::data::Data;
use super::kinematics::{body_poses, support_poses};
use super::model::Model;
use super::num::Num;
use super::rnea::rnea_unchecked;
use super::spatial::{Motion, Se3};
use crate::error::{Error, Result};

/// The frame in which frame quantities are expressed; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// World axes, linear part at the world origin.
    World,
    /// The frame's axes and origin.
    Local,
    /// World axes, linear part at the frame origin.
    LocalWorldAligned,
}

impl Reference {
    /// From `"world"`, `"local"` or `"local_world_aligned"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "world" => Ok(Reference::World),
            "local" => Ok(Reference::Local),
            "local_world_aligned" => Ok(Reference::LocalWorldAligned),
            other => Err(Error::invalid(
                "reference",
                format!("expected 'world', 'local' or 'local_world_aligned', got {other:?}"),
            )),
        }
    }
}

fn check_frame<T: Num>(model: &Model<T>, frame: usize) -> Result<()> {
    if frame >= model.frames().len() {
        return Err(Error::invalid(
            "frame",
            format!(
                "index {frame} out of range ({} frames)",
                model.frames().len()
            ),
        ));
    }
    Ok(())
}

/// `world_M_frame` from the body poses of [`body_poses`].
#[inline]
fn frame_pose<T: Num>(model: &Model<T>, data: &Data<T>, frame: usize) -> Se3<T> {
    let f = &model.frames()[frame];
    match f.body {
        Some(b) => data.o_m_i[b].mul(&f.placement),
        None => f.placement,
    }
}

/// A spatial motion in world coordinates (at the world origin), in `reference` for the
/// frame at `o_m_f`, written `[linear; angular]` into `out` at stride `stride`.
#[inline]
fn put<T: Num>(m: &Motion<T>, o_m_f: &Se3<T>, reference: Reference, out: &mut [T], stride: usize) {
    let (lin, ang) = match reference {
        Reference::World => (m.v, m.w),
        Reference::Local => {
            let l = o_m_f.act_inv_motion(m);
            (l.v, l.w)
        }
        Reference::LocalWorldAligned => (m.v + m.w.cross(&o_m_f.pos), m.w),
    };
    for t in 0..3 {
        out[t * stride] = lin[t];
        out[(3 + t) * stride] = ang[t];
    }
}

/// The Jacobian of frame `frame` at `q` in `reference`: `6 x nv`, row-major, rows
/// `[linear; angular]`. Allocates nothing.
pub fn frame_jacobian<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    frame: usize,
    reference: Reference,
    out: &mut [T],
) -> Result<()> {
    data.check(model)?;
    model.check_config("q", q)?;
    check_frame(model, frame)?;
    let nv = model.nv();
    model.check_rows_nv("out", 6, out)?;
    support_poses(model, data, q, model.frames()[frame].body);
    out.iter_mut().for_each(|x| *x = T::zero());
    let o_m_f = frame_pose(model, data, frame);
    let mut j = model.frames()[frame].body;
    while let Some(b) = j {
        let iv = model.idx_v(b);
        for k in iv..iv + model.nv_joint(b) {
            let sw = data.o_m_i[b].act_motion(model.motion_subspace(k));
            put(&sw, &o_m_f, reference, &mut out[k..], nv);
        }
        j = model.parent(b);
    }
    Ok(())
}

/// The body motion `m` (body coordinates) of the frame's body, in world coordinates.
#[inline]
fn body_to_world<T: Num>(
    model: &Model<T>,
    data: &Data<T>,
    frame: usize,
    m: &[Motion<T>],
) -> Motion<T> {
    match model.frames()[frame].body {
        Some(b) => data.o_m_i[b].act_motion(&m[b]),
        None => Motion::zero(),
    }
}

/// The spatial velocity `[linear; angular]` of frame `frame` at `(q, v)` in `reference`
/// (`J v`). Allocates nothing.
pub fn frame_velocity<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    frame: usize,
    reference: Reference,
    out: &mut [T],
) -> Result<()> {
    frame_acceleration(model, data, q, v, None, frame, reference, false, out, true)
}

/// The acceleration `[linear; angular]` of frame `frame` at `(q, v, a)` in `reference`:
/// spatial, or with `classical` the classical acceleration of the frame origin (linear)
/// and the angular acceleration. `a = None` means zero (the `dJ/dt v` term). With
/// `velocity`, the velocity instead. Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn frame_acceleration<T: Num>(
    model: &Model<T>,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    a: Option<&[T]>,
    frame: usize,
    reference: Reference,
    classical: bool,
    out: &mut [T],
    velocity: bool,
) -> Result<()> {
    data.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    if let Some(a) = a {
        model.check_v("a", a)?;
    }
    check_frame(model, frame)?;
    if out.len() != 6 {
        return Err(Error::shape("out", "6 values", format!("{}", out.len())));
    }
    let z = std::mem::take(&mut data.zeros);
    let mut tau = std::mem::take(&mut data.tau);
    rnea_unchecked(model, data, q, v, a.unwrap_or(&z), None, false, &mut tau);
    data.zeros = z;
    data.tau = tau;
    body_poses(model, data, q);
    let o_m_f = frame_pose(model, data, frame);
    let vw = body_to_world(model, data, frame, &data.v);
    if velocity {
        put(&vw, &o_m_f, reference, out, 1);
        return Ok(());
    }
    let aw = body_to_world(model, data, frame, &data.a);
    put(&aw, &o_m_f, reference, out, 1);
    if classical {
        let mut vv = [T::zero(); 6];
        put(&vw, &o_m_f, reference, &mut vv, 1);
        let lin = nalgebra::Vector3::new(vv[0], vv[1], vv[2]);
        let ang = nalgebra::Vector3::new(vv[3], vv[4], vv[5]);
        let c = ang.cross(&lin);
        for t in 0..3 {
            out[t] += c[t];
        }
    }
    Ok(())
}
