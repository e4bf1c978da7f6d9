//! The configuration manifold: `integrate` (`q (+) v dt`) and `difference` (`q1 (-) q0`),
//! joint by joint (Pinocchio's `integrate` / `difference`).
//!
//! A one-coordinate joint is a vector space: `q + v dt`, `q1 - q0`. A free flyer moves by
//! the exponential map of SE(3) in its own frame (Murray, Li & Sastry 1994, §2.3; Sola,
//! Deray & Atchuthan 2018, "A micro Lie theory", Example 7): with `v = [v_lin; w]`,
//! `p' = p + R V(w) v_lin`, `R' = R exp([w]x)`, `V(w) = 1 + (1 - cos t)/t^2 [w]x +
//! (t - sin t)/t^3 [w]x^2` (`t = |w|`), and `difference` is its logarithm. Small angles use
//! the Taylor series. A planar joint `[x, y, theta]` moves by the exponential map of SE(2)
//! in its own frame: with `v = [vx, vy, w]` and `a = w dt`, `theta' = theta + a`, `[x'; y']
//! = [x; y] + R(theta) V(a) [vx; vy] dt`, `V(a) = [[sin a, cos a - 1], [1 - cos a, sin a]] /
//! a`; `difference` is its logarithm, the relative angle in `(-pi, pi]` (as Pinocchio's
//! SE(2) logarithm: `V(a)` is singular at whole turns), so that `integrate(q0,
//! difference(q0, q1), 1)` is `q1` up to whole turns of `theta`. Written over
//! [`Real`] (`f64` and dual numbers: derivatives on the
//! manifold come from the same code).

use super::model::{check_quaternion, free_flyer_pose, JointType, Model};
use crate::error::Result;
use crate::scalar::Real;
use nalgebra::{Matrix3, Vector3};

/// `[x y z w]` quaternion product `a b`.
#[inline]
fn qmul<T: Real>(a: &[T; 4], b: &[T; 4]) -> [T; 4] {
    let (ax, ay, az, aw) = (a[0], a[1], a[2], a[3]);
    let (bx, by, bz, bw) = (b[0], b[1], b[2], b[3]);
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn skew3<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    super::spatial::skew(w)
}

/// `exp` of a twist `(v, w)` in the body frame: the quaternion and translation.
fn exp6<T: Real>(v: &Vector3<T>, w: &Vector3<T>) -> ([T; 4], Vector3<T>) {
    let th2 = w.norm_squared();
    let c = T::c;
    let (a, b, sh, ch) = if th2.re() < 1e-8 {
        // (1 - cos t)/t^2, (t - sin t)/t^3, sin(t/2)/t, cos(t/2) by series
        (
            c(0.5) - th2 / c(24.0) + th2 * th2 / c(720.0),
            c(1.0 / 6.0) - th2 / c(120.0) + th2 * th2 / c(5040.0),
            c(0.5) - th2 / c(48.0) + th2 * th2 / c(3840.0),
            c(1.0) - th2 / c(8.0) + th2 * th2 / c(384.0),
        )
    } else {
        let th = th2.sqrt();
        (
            (c(1.0) - th.cos()) / th2,
            (th - th.sin()) / (th2 * th),
            (th * c(0.5)).sin() / th,
            (th * c(0.5)).cos(),
        )
    };
    let wx = skew3(w);
    let vmat = Matrix3::identity() + wx * a + wx * wx * b;
    ([w.x * sh, w.y * sh, w.z * sh, ch], vmat * v)
}

/// `log` of a relative pose (unit quaternion `r`, translation `p`): the twist `(v, w)`.
fn log6<T: Real>(r: &[T; 4], p: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
    let mut qq = *r;
    if qq[3].re() < 0.0 {
        qq = [-qq[0], -qq[1], -qq[2], -qq[3]];
    }
    let im = Vector3::new(qq[0], qq[1], qq[2]);
    let s2 = im.norm_squared();
    let c = T::c;
    let (w, th) = if s2.re() < 1e-24 {
        (im * c(2.0), c(0.0))
    } else {
        let s = s2.sqrt();
        let th = c(2.0) * s.atan2(qq[3]);
        (im * (th / s), th)
    };
    let th2 = w.norm_squared();
    let wx = skew3(&w);
    let k = if th.re() < 1e-4 {
        c(1.0 / 12.0) + th2 / c(720.0)
    } else {
        (c(1.0) - th * th.sin() / (c(2.0) * (c(1.0) - th.cos()))) / th2
    };
    let vinv = Matrix3::identity() - wx * c(0.5) + wx * wx * k;
    (vinv * p, w)
}

/// `(sin a / a, (1 - cos a) / a)`: the entries of SE(2)'s `V(a)` (series near 0).
fn se2_v<T: Real>(a: T) -> (T, T) {
    let c = T::c;
    let a2 = a * a;
    if a2.re() < 1e-8 {
        (
            c(1.0) - a2 / c(6.0) + a2 * a2 / c(120.0),
            a * (c(0.5) - a2 / c(24.0) + a2 * a2 / c(720.0)),
        )
    } else {
        (a.sin() / a, (c(1.0) - a.cos()) / a)
    }
}

/// The unit quaternion of the free-flyer coordinates `q` of joint `i` (argument `name`),
/// checked as every algorithm checks it ([`check_quaternion`]) and normalized.
fn unit_quat<T: Real>(model: &Model<T>, i: usize, name: &str, q: &[T]) -> Result<[T; 4]> {
    check_quaternion(model, i, name, &q[3..7])?;
    let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
    Ok([q[3] / n, q[4] / n, q[5] / n, q[6] / n])
}

/// `out = q (+) v dt` (length `nq`); a free flyer's quaternion comes out unit.
pub fn integrate<T: Real>(model: &Model<T>, q: &[T], v: &[T], dt: T, out: &mut [T]) -> Result<()> {
    model.check_q("q", q)?;
    model.check_v("v", v)?;
    model.check_q("out", out)?;
    for i in 0..model.nb() {
        let (iq, iv) = (model.idx_q[i], model.idx_v[i]);
        match model.kind[i] {
            JointType::FreeFlyer => {
                let qi = &q[iq..iq + 7];
                let r0 = unit_quat(model, i, "q", qi)?;
                let pose = free_flyer_pose(qi);
                let lin = Vector3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                let ang = Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt;
                let (dr, dp) = exp6(&lin, &ang);
                let p = pose.pos + pose.rot * dp;
                let r = qmul(&r0, &dr);
                let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt();
                out[iq..iq + 3].copy_from_slice(p.as_slice());
                for k in 0..4 {
                    out[iq + 3 + k] = r[k] / n;
                }
            }
            JointType::Planar => {
                let a = v[iv + 2] * dt;
                let (sa, ca) = se2_v(a);
                let (ux, uy) = (v[iv] * dt, v[iv + 1] * dt);
                // V(a) u in the joint frame, then rotated by theta into the plane's axes
                let (lx, ly) = (sa * ux - ca * uy, ca * ux + sa * uy);
                let (s, c) = (q[iq + 2].sin(), q[iq + 2].cos());
                out[iq] = q[iq] + (c * lx - s * ly);
                out[iq + 1] = q[iq + 1] + (s * lx + c * ly);
                out[iq + 2] = q[iq + 2] + a;
            }
            _ => out[iq] = q[iq] + v[iv] * dt,
        }
    }
    Ok(())
}

/// `out = q1 (-) q0` (length `nv`): the `v` with `integrate(q0, v, 1) = q1`.
pub fn difference<T: Real>(model: &Model<T>, q0: &[T], q1: &[T], out: &mut [T]) -> Result<()> {
    model.check_q("q0", q0)?;
    model.check_q("q1", q1)?;
    model.check_v("out", out)?;
    for i in 0..model.nb() {
        let (iq, iv) = (model.idx_q[i], model.idx_v[i]);
        match model.kind[i] {
            JointType::FreeFlyer => {
                let (a, b) = (&q0[iq..iq + 7], &q1[iq..iq + 7]);
                let r0 = unit_quat(model, i, "q0", a)?;
                let r1 = unit_quat(model, i, "q1", b)?;
                let r0inv = [-r0[0], -r0[1], -r0[2], r0[3]];
                let dr = qmul(&r0inv, &r1);
                let rot0 = free_flyer_pose(a).rot;
                let dp = rot0.tr_mul(&(Vector3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2])));
                let (lv, w) = log6(&dr, &dp);
                out[iv..iv + 3].copy_from_slice(lv.as_slice());
                out[iv + 3..iv + 6].copy_from_slice(w.as_slice());
            }
            JointType::Planar => {
                let d = q1[iq + 2] - q0[iq + 2];
                let a = d.sin().atan2(d.cos());
                let (s, c) = (q0[iq + 2].sin(), q0[iq + 2].cos());
                let (dx, dy) = (q1[iq] - q0[iq], q1[iq + 1] - q0[iq + 1]);
                // the displacement in the joint frame of q0, then V(a)^-1
                let (lx, ly) = (c * dx + s * dy, c * dy - s * dx);
                let (sa, ca) = se2_v(a);
                let det = sa * sa + ca * ca;
                out[iv] = (sa * lx + ca * ly) / det;
                out[iv + 1] = (sa * ly - ca * lx) / det;
                out[iv + 2] = a;
            }
            _ => out[iv] = q1[iq] - q0[iq],
        }
    }
    Ok(())
}
