//! Exact derivatives of inverse and forward dynamics, fixed and floating base.
//!
//! `rnea_derivatives(q, v, a)` gives `dtau/dq`, `dtau/dv` and `dtau/da = M(q)`;
//! `aba_derivatives(q, v, tau)` gives `da/dq`, `da/dv` and `da/dtau = M(q)^-1`. The
//! derivative with respect to `q` is taken in the tangent space, as Pinocchio's
//! `computeRNEADerivatives` / `computeABADerivatives` define it: column `k` is
//! `d/de tau(q (+) e e_k)` at `e = 0`, with `(+)` the [`super::configuration::integrate`]
//! of the configuration manifold (on a free flyer, a motion in the base frame).
//!
//! `dtau/dq` and `dtau/dv` come from the one generic RNEA run on forward-mode dual numbers
//! ([`DualLanes`]: 8 directions per pass, held in one [`crate::lanes::F64x8`]), so they are
//! exact to rounding. The configuration is moved along the tangent directions to first
//! order (all a first derivative sees): `q + dq` on a one-coordinate joint, `p + R dv`
//! and `quat (x) [dw / 2; 1]` on a free flyer, the differential of `integrate`. The
//! forward-dynamics derivatives follow from the identity `tau(q, v, aba(q, v, tau)) = tau`
//! (Carpentier & Mansard 2018, "Analytical derivatives of rigid body dynamics
//! algorithms", §IV): `da/dq = -M^-1 dtau/dq`, `da/dv = -M^-1 dtau/dv` at `a = aba(q, v,
//! tau)`, `da/dtau = M^-1`.

use super::crba::crba_unchecked;
use super::data::Data;
use super::model::{free_flyer_pose, JointType, Model};
use super::num::{DualLanes, Num};
use super::rnea::rnea_unchecked;
use crate::error::{Error, Result};
use crate::lanes::LANES as CHUNK;
use crate::scalar::Arith;
use nalgebra::Vector3;

type Dual8 = DualLanes;

/// The prepared workspace of the derivatives (allocated once per model).
#[derive(Clone, Debug)]
pub struct DerivativesData {
    md: Model<Dual8>,
    dd: Data<Dual8>,
    d: Data<f64>,
    q: Vec<Dual8>,
    qc: Vec<Dual8>,
    v: Vec<Dual8>,
    a: Vec<Dual8>,
    dx: Vec<Dual8>,
    tau: Vec<Dual8>,
    acc: Vec<f64>,
    work: Vec<f64>,
    fac: Vec<f64>,
}

impl DerivativesData {
    /// A workspace for `model`.
    pub fn new(model: &Model<f64>) -> Self {
        let md: Model<Dual8> = model.cast();
        let (nq, nv) = (model.nq(), model.nv());
        let z = Dual8::c(0.0);
        Self {
            dd: Data::new(&md),
            md,
            d: Data::new(model),
            q: vec![z; nq],
            qc: vec![z; nq],
            v: vec![z; nv],
            a: vec![z; nv],
            dx: vec![z; nv],
            tau: vec![z; nv],
            acc: vec![0.0; nv],
            work: vec![0.0; nv * nv],
            fac: vec![0.0; nv * nv],
        }
    }

    fn check(&self, model: &Model<f64>) -> Result<()> {
        if self.d.fits(model) && self.md.nq() == model.nq() {
            Ok(())
        } else {
            Err(Error::invalid(
                "data",
                "derivatives workspace made for another model",
            ))
        }
    }
}

fn seeded(re: f64, k: Option<usize>) -> Dual8 {
    DualLanes::seeded(re, k)
}

fn eps_of(x: &Dual8, k: usize) -> f64 {
    x.eps.0[k]
}

/// `q (+) dx` to first order in `dx` (see the module docs): `out` has `nq` entries.
fn perturb<T: Num>(model: &Model<T>, q: &[T], dx: &[T], out: &mut [T]) {
    for i in 0..model.nb() {
        let (iq, iv) = (model.idx_q(i), model.idx_v(i));
        match model.joint_types()[i] {
            JointType::FreeFlyer => {
                let pose = free_flyer_pose(&q[iq..iq + 7]);
                let p = pose.pos + pose.rot * Vector3::new(dx[iv], dx[iv + 1], dx[iv + 2]);
                out[iq..iq + 3].copy_from_slice(p.as_slice());
                let h = T::c(0.5);
                let (bx, by, bz) = (dx[iv + 3] * h, dx[iv + 4] * h, dx[iv + 5] * h);
                let (ax, ay, az, aw) = (q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                // [a] (x) [b; 1]
                out[iq + 3] = aw * bx + ax + ay * bz - az * by;
                out[iq + 4] = aw * by - ax * bz + ay + az * bx;
                out[iq + 5] = aw * bz + ax * by - ay * bx + az;
                out[iq + 6] = aw - ax * bx - ay * by - az * bz;
            }
            _ => out[iq] = q[iq] + dx[iv],
        }
    }
}

/// `dtau/dq`, `dtau/dv` (row-major `nv x nv`, the tangent space for `q`) and the mass
/// matrix `M` at `(q, v, a)`. Allocates nothing on a prepared workspace.
#[allow(clippy::too_many_arguments)]
pub fn rnea_derivatives(
    model: &Model<f64>,
    ws: &mut DerivativesData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    dtau_dq: &mut [f64],
    dtau_dv: &mut [f64],
    m: &mut [f64],
) -> Result<()> {
    ws.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    model.check_v("a", a)?;
    let nv = model.nv();
    model.check_rows_nv("dtau_dq", nv, dtau_dq)?;
    model.check_rows_nv("dtau_dv", nv, dtau_dv)?;
    model.check_rows_nv("M", nv, m)?;
    rnea_derivatives_unchecked(model, ws, q, v, a, dtau_dq, dtau_dv);
    crba_unchecked(model, &mut ws.d, q, m);
    Ok(())
}

fn rnea_derivatives_unchecked(
    model: &Model<f64>,
    ws: &mut DerivativesData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    dtau_dq: &mut [f64],
    dtau_dv: &mut [f64],
) {
    let nv = model.nv();
    ws.md.gravity = model.gravity.map(Dual8::c);
    for (x, &y) in ws.qc.iter_mut().zip(q) {
        *x = Dual8::c(y);
    }
    for (x, &y) in ws.a.iter_mut().zip(a) {
        *x = Dual8::c(y);
    }
    // 2 nv directions: q (tangent) then v, 8 per pass
    for c0 in (0..2 * nv).step_by(CHUNK) {
        for j in 0..nv {
            let k = (j >= c0 && j < c0 + CHUNK).then(|| j - c0);
            ws.dx[j] = seeded(0.0, k);
            let jv = nv + j;
            let kv = (jv >= c0 && jv < c0 + CHUNK).then(|| jv - c0);
            ws.v[j] = seeded(v[j], kv);
        }
        if c0 < nv {
            perturb(&ws.md, &ws.qc, &ws.dx, &mut ws.q);
        } else {
            ws.q.copy_from_slice(&ws.qc);
        }
        rnea_unchecked(
            &ws.md,
            &mut ws.dd,
            &ws.q,
            &ws.v,
            &ws.a,
            None,
            true,
            &mut ws.tau,
        );
        for k in 0..CHUNK {
            let col = c0 + k;
            if col >= 2 * nv {
                break;
            }
            let (dst, c) = if col < nv {
                (&mut *dtau_dq, col)
            } else {
                (&mut *dtau_dv, col - nv)
            };
            for r in 0..nv {
                dst[r * nv + c] = eps_of(&ws.tau[r], k);
            }
        }
    }
}

/// `L L^T = m` in place of `l` (row-major lower triangle), then `m^-1` into `inv`; error
/// when `m` is not positive definite.
fn spd_inverse(m: &[f64], nv: usize, l: &mut [f64], inv: &mut [f64]) -> Result<()> {
    for j in 0..nv {
        let mut s = m[j * nv + j];
        for k in 0..j {
            s -= l[j * nv + k] * l[j * nv + k];
        }
        if s.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::Singular(format!(
                "the mass matrix is not positive definite (pivot {j}: {s})"
            )));
        }
        let d = s.sqrt();
        l[j * nv + j] = d;
        for i in j + 1..nv {
            let mut s = m[i * nv + j];
            for k in 0..j {
                s -= l[i * nv + k] * l[j * nv + k];
            }
            l[i * nv + j] = s / d;
        }
    }
    for c in 0..nv {
        // forward then backward substitution of e_c, written into column c of inv
        for i in 0..nv {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                s -= l[i * nv + k] * inv[k * nv + c];
            }
            inv[i * nv + c] = s / l[i * nv + i];
        }
        for i in (0..nv).rev() {
            let mut s = inv[i * nv + c];
            for k in i + 1..nv {
                s -= l[k * nv + i] * inv[k * nv + c];
            }
            inv[i * nv + c] = s / l[i * nv + i];
        }
    }
    Ok(())
}

/// `x = -minv x` for row-major `nv x nv` matrices (`col`: a scratch of length `nv`).
fn neg_mul(minv: &[f64], x: &mut [f64], nv: usize, col: &mut [f64]) {
    for c in 0..nv {
        for r in 0..nv {
            col[r] = x[r * nv + c];
        }
        for r in 0..nv {
            let mut s = 0.0;
            for k in 0..nv {
                s += minv[r * nv + k] * col[k];
            }
            x[r * nv + c] = -s;
        }
    }
}

/// `da/dq`, `da/dv` (row-major `nv x nv`, the tangent space for `q`) and `M^-1` at
/// `(q, v, tau)`. Errors as forward dynamics does (naming a singular joint). Allocates
/// nothing on a prepared workspace.
#[allow(clippy::too_many_arguments)]
pub fn aba_derivatives(
    model: &Model<f64>,
    ws: &mut DerivativesData,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    da_dq: &mut [f64],
    da_dv: &mut [f64],
    minv: &mut [f64],
) -> Result<()> {
    ws.check(model)?;
    model.check_config("q", q)?;
    model.check_v("v", v)?;
    model.check_v("tau", tau)?;
    let nv = model.nv();
    model.check_rows_nv("da_dq", nv, da_dq)?;
    model.check_rows_nv("da_dv", nv, da_dv)?;
    model.check_rows_nv("Minv", nv, minv)?;
    let mut acc = std::mem::take(&mut ws.acc);
    let r = super::aba::aba_unchecked(model, &mut ws.d, q, v, tau, None, &mut acc);
    if let Err(e) = r {
        ws.acc = acc;
        return Err(e);
    }
    rnea_derivatives_unchecked(model, ws, q, v, &acc, da_dq, da_dv);
    // M, its Cholesky factor, its inverse
    let (mut work, mut fac) = (std::mem::take(&mut ws.work), std::mem::take(&mut ws.fac));
    crba_unchecked(model, &mut ws.d, q, &mut work);
    let res = spd_inverse(&work, nv, &mut fac, minv);
    if res.is_ok() {
        neg_mul(minv, da_dq, nv, &mut acc);
        neg_mul(minv, da_dv, nv, &mut acc);
    }
    ws.work = work;
    ws.fac = fac;
    ws.acc = acc;
    res
}
