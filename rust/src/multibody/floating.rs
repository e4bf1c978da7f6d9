//! Floating-base trees: a free-flyer root joint (Featherstone 2008, ch. 9; Pinocchio's
//! `JointModelFreeFlyer` conventions).
//!
//! The tree of a [`Model`] is placed on a free rigid body, the *base* (the URDF root link
//! with every link fixed to it merged in). Configuration and velocity are Pinocchio's:
//!
//! - `q = [p (3), quaternion x y z w (4), joint positions (nb)]`, `nq = nb + 7`: the pose
//!   `world_M_base = (R(quat), p)`;
//! - `v = [linear, angular velocity of the base, both in base coordinates, joint
//!   velocities]`, `nv = nb + 6`; `a` and `tau` follow `v` (the 6 base entries of `tau`
//!   are the wrench `[force; moment]` applied to the base, in base coordinates).
//!
//! In the tree [`Model`] the bodies whose parent is `None` hang from the base (their
//! `origin` is in base coordinates), and the frames on `None` are frames of the base.
//! The algorithms here are the fixed-base ones with the base as body "-1": its velocity
//! is `v_base`, its acceleration `a_base` (minus gravity, Featherstone §5.3), and the
//! base step of ABA solves the 6x6 articulated-inertia system (RBDA Table 9.x).
//! The fixed-base algorithms are untouched.

use super::batch::{check_rows, row};
use super::data::Data;
use super::model::Model;
use super::spatial::{ArtInertia, Force, Inertia, Motion, Se3};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};

/// A floating-base model: the tree on a free-flying base.
#[derive(Clone, Debug)]
pub struct FloatingModel {
    /// The tree, placed in the base frame.
    pub tree: Model<f64>,
    /// Spatial inertia of the base in its frame (root link and the links fixed to it).
    pub base_inertia: Inertia<f64>,
    /// Name of the base link.
    pub base_name: String,
}

/// Read a quaternion `x y z w` (normalized; error on a zero or non-finite norm).
pub fn quat_of(name: &str, q: &[f64]) -> Result<UnitQuaternion<f64>> {
    let qq = Quaternion::new(q[3], q[0], q[1], q[2]);
    let n = qq.norm();
    if !n.is_finite() || n < 1e-12 {
        return Err(Error::invalid(
            name,
            format!(
                "the base quaternion q[3:7] (x y z w) must have a non-zero norm, got {:?} (norm {n})",
                &q[..4]
            ),
        ));
    }
    Ok(UnitQuaternion::new_unchecked(qq / n))
}

#[inline]
fn motion6(v: &[f64]) -> Motion<f64> {
    // Pinocchio order [linear; angular] -> ours [angular; linear]
    Motion::new(
        Vector3::new(v[3], v[4], v[5]),
        Vector3::new(v[0], v[1], v[2]),
    )
}

#[inline]
fn put_force(f: &Force<f64>, out: &mut [f64]) {
    out[0] = f.f.x;
    out[1] = f.f.y;
    out[2] = f.f.z;
    out[3] = f.n.x;
    out[4] = f.n.y;
    out[5] = f.n.z;
}

impl FloatingModel {
    /// Wrap `tree` on a base of inertia `base_inertia` (error if the base is massless).
    pub fn new(tree: Model<f64>, base_inertia: Inertia<f64>, base_name: &str) -> Result<Self> {
        if base_inertia.mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::invalid(
                format!("link {base_name:?}"),
                format!(
                    "a floating base needs a root link with inertia (mass > 0), got mass {}",
                    base_inertia.mass
                ),
            ));
        }
        Ok(Self {
            tree,
            base_inertia,
            base_name: base_name.to_string(),
        })
    }
    /// Number of joints of the tree.
    pub fn nb(&self) -> usize {
        self.tree.nb()
    }
    /// `nb + 7`.
    pub fn nq(&self) -> usize {
        self.nb() + 7
    }
    /// `nb + 6`.
    pub fn nv(&self) -> usize {
        self.nb() + 6
    }
    /// Total mass (kg), base included.
    pub fn total_mass(&self) -> f64 {
        self.base_inertia.mass + self.tree.total_mass()
    }

    /// Length checks of `q` and the `v`-like arguments; returns the base pose.
    pub fn check(&self, q: &[f64], vs: &[(&str, &[f64])]) -> Result<Se3<f64>> {
        if q.len() != self.nq() {
            return Err(Error::shape(
                "q",
                format!(
                    "length {} (nq = 7 base coordinates [x y z qx qy qz qw] + {} joints)",
                    self.nq(),
                    self.nb()
                ),
                format!("length {}", q.len()),
            ));
        }
        for (name, v) in vs {
            if v.len() != self.nv() {
                return Err(Error::shape(
                    *name,
                    format!(
                        "length {} (nv = 6 base velocities [v; w] + {} joints)",
                        self.nv(),
                        self.nb()
                    ),
                    format!("length {}", v.len()),
                ));
            }
        }
        let r = quat_of("q", &q[3..7])?;
        Ok(Se3::new(
            r.to_rotation_matrix().into_inner(),
            Vector3::new(q[0], q[1], q[2]),
        ))
    }

    /// Inverse dynamics: `tau` (nv) for `(q, v, a)`, optional external forces (one per
    /// body, base first then `tree` bodies, body coordinates, `[n; f]`).
    #[allow(clippy::too_many_arguments)]
    pub fn rnea(
        &self,
        data: &mut Data<f64>,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        f_ext: Option<&[Force<f64>]>,
        gravity: bool,
        tau: &mut [f64],
    ) -> Result<()> {
        let base = self.check(q, &[("v", v), ("a", a), ("tau", tau)])?;
        if let Some(fe) = f_ext {
            if fe.len() != self.nb() + 1 {
                return Err(Error::shape(
                    "f_ext",
                    format!("{} bodies (base first)", self.nb() + 1),
                    format!("{}", fe.len()),
                ));
            }
        }
        let m = &self.tree;
        let g = if gravity { m.gravity } else { Vector3::zeros() };
        let gb = base.rot.tr_mul(&g);
        let vb = motion6(&v[..6]);
        let mut ab = motion6(&a[..6]);
        ab.v -= gb;
        let ib = &self.base_inertia;
        let mut fb = ib.mul_motion(&ab) + vb.cross_force(&ib.mul_motion(&vb));
        if let Some(fe) = f_ext {
            fb -= fe[0];
        }
        let (qj, vj_, aj) = (&q[7..], &v[6..], &a[6..]);
        for i in 0..m.nb() {
            let x = m.joint_placement(i, qj[i]);
            data.li_m_i[i] = x;
            let s = m.motion_subspace(i);
            let vj = s.scale(vj_[i]);
            let (vp, ap) = match m.parent[i] {
                Some(p) => (data.v[p], data.a[p]),
                None => (vb, ab),
            };
            let vi = x.act_inv_motion(&vp) + vj;
            let ai = x.act_inv_motion(&ap) + s.scale(aj[i]) + vi.cross_motion(&vj);
            let inertia = &m.inertia[i];
            let mut f = inertia.mul_motion(&ai) + vi.cross_force(&inertia.mul_motion(&vi));
            if let Some(fe) = f_ext {
                f -= fe[i + 1];
            }
            data.v[i] = vi;
            data.a[i] = ai;
            data.f[i] = f;
        }
        for i in (0..m.nb()).rev() {
            tau[6 + i] = m.project(i, &data.f[i]);
            let fp = data.li_m_i[i].act_force(&data.f[i]);
            match m.parent[i] {
                Some(p) => data.f[p] += fp,
                None => fb += fp,
            }
        }
        put_force(&fb, &mut tau[..6]);
        Ok(())
    }

    /// The mass matrix `M(q)` (nv x nv, row-major, base rows/columns first).
    pub fn crba(&self, data: &mut Data<f64>, q: &[f64], out: &mut [f64]) -> Result<()> {
        self.check(q, &[])?;
        let nv = self.nv();
        if out.len() != nv * nv {
            return Err(Error::shape(
                "M",
                format!("length {}", nv * nv),
                format!("length {}", out.len()),
            ));
        }
        let m = &self.tree;
        let qj = &q[7..];
        for i in 0..m.nb() {
            data.li_m_i[i] = m.joint_placement(i, qj[i]);
            data.ycrb[i] = m.inertia[i];
        }
        out.iter_mut().for_each(|x| *x = 0.0);
        let mut yb = self.base_inertia;
        let mut col = [0.0; 6];
        for i in (0..m.nb()).rev() {
            let ii = 6 + i;
            let mut f = data.ycrb[i].mul_motion(m.motion_subspace(i));
            out[ii * nv + ii] = m.project(i, &f);
            let mut j = i;
            loop {
                f = data.li_m_i[j].act_force(&f);
                match m.parent[j] {
                    Some(p) => {
                        j = p;
                        let mij = m.project(j, &f);
                        out[ii * nv + 6 + j] = mij;
                        out[(6 + j) * nv + ii] = mij;
                    }
                    None => {
                        put_force(&f, &mut col);
                        for r in 0..6 {
                            out[r * nv + ii] = col[r];
                            out[ii * nv + r] = col[r];
                        }
                        break;
                    }
                }
            }
            let y = data.ycrb[i].transformed(&data.li_m_i[i]);
            match m.parent[i] {
                Some(p) => data.ycrb[p] = data.ycrb[p].add(&y),
                None => yb = yb.add(&y),
            }
        }
        // base block: [lin; ang] order of the composite inertia
        let mb = yb.to_matrix();
        for r in 0..6 {
            for c in 0..6 {
                out[r * nv + c] = mb[((r + 3) % 6, (c + 3) % 6)];
            }
        }
        Ok(())
    }

    /// Forward dynamics (ABA with a floating base): `a` (nv) under `tau` at `(q, v)`.
    pub fn aba(
        &self,
        data: &mut Data<f64>,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        f_ext: Option<&[Force<f64>]>,
        out: &mut [f64],
    ) -> Result<()> {
        let base = self.check(q, &[("v", v), ("tau", tau), ("out", out)])?;
        if let Some(fe) = f_ext {
            if fe.len() != self.nb() + 1 {
                return Err(Error::shape(
                    "f_ext",
                    format!("{} bodies (base first)", self.nb() + 1),
                    format!("{}", fe.len()),
                ));
            }
        }
        let m = &self.tree;
        let (qj, vj_, tj) = (&q[7..], &v[6..], &tau[6..]);
        let vb = motion6(&v[..6]);
        let ib = &self.base_inertia;
        let mut iab = ArtInertia::from_rigid(ib);
        let mut pab = vb.cross_force(&ib.mul_motion(&vb));
        if let Some(fe) = f_ext {
            pab -= fe[0];
        }
        for i in 0..m.nb() {
            let x = m.joint_placement(i, qj[i]);
            data.li_m_i[i] = x;
            let vj = m.motion_subspace(i).scale(vj_[i]);
            let vp = match m.parent[i] {
                Some(p) => data.v[p],
                None => vb,
            };
            let vi = x.act_inv_motion(&vp) + vj;
            let inertia = &m.inertia[i];
            let mut pa = vi.cross_force(&inertia.mul_motion(&vi));
            if let Some(fe) = f_ext {
                pa -= fe[i + 1];
            }
            data.v[i] = vi;
            data.c[i] = vi.cross_motion(&vj);
            data.ia[i] = ArtInertia::from_rigid(inertia);
            data.pa[i] = pa;
        }
        for i in (0..m.nb()).rev() {
            let s = m.motion_subspace(i);
            let u = data.ia[i].mul_motion(s);
            let d = m.project(i, &u);
            if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(Error::Singular(format!(
                    "joint {:?}: articulated inertia about the joint axis is {d} (a massless subtree?)",
                    m.joint_names[i]
                )));
            }
            let dinv = 1.0 / d;
            let uu = tj[i] - m.project(i, &data.pa[i]);
            data.u[i] = u;
            data.dinv[i] = dinv;
            data.uu[i] = uu;
            let ia = data.ia[i].sub_rank1(&u, dinv);
            let pa = data.pa[i] + ia.mul_motion(&data.c[i]) + u.scale(uu * dinv);
            let x = &data.li_m_i[i];
            let iap = ia.transformed(x);
            let pap = x.act_force(&pa);
            match m.parent[i] {
                Some(p) => {
                    data.ia[p].add_assign(&iap);
                    data.pa[p] += pap;
                }
                None => {
                    iab.add_assign(&iap);
                    pab += pap;
                }
            }
        }
        // base step: I^A a' = tau_b - p^A, a' = a_base - g (base coordinates)
        let taub = Force::new(
            Vector3::new(tau[3], tau[4], tau[5]),
            Vector3::new(tau[0], tau[1], tau[2]),
        );
        let rhs = (taub - pab).to_vector();
        let chol = iab.to_matrix().cholesky().ok_or_else(|| {
            Error::Singular("the articulated inertia of the base is not positive definite".into())
        })?;
        let ap = Motion::from_vector(&chol.solve(&rhs));
        let gb = base.rot.tr_mul(&m.gravity);
        for i in 0..m.nb() {
            let x = &data.li_m_i[i];
            let app = match m.parent[i] {
                Some(p) => x.act_inv_motion(&data.a[p]) + data.c[i],
                None => x.act_inv_motion(&ap) + data.c[i],
            };
            let u = &data.u[i];
            let qddi = (data.uu[i] - (u.n.dot(&app.w) + u.f.dot(&app.v))) * data.dinv[i];
            out[6 + i] = qddi;
            data.a[i] = app + m.motion_subspace(i).scale(qddi);
        }
        let lin = ap.v + gb;
        out[..3].copy_from_slice(lin.as_slice());
        out[3..6].copy_from_slice(ap.w.as_slice());
        Ok(())
    }

    /// [`Self::rnea`] for `n` rows: `q` `(n, nq)`, `v`, `a` `(n, nv)` (each may be one
    /// shared row); `f_ext` flat `[n; f]` rows per body (base first, body frames): one set
    /// of `6 (nb + 1)` values shared by the batch or `6 (nb + 1)` per row; `tau` `(n, nv)`.
    /// Runs 8 rows per vector in parallel (the single-row results to rounding: see
    /// `super::simd`).
    #[allow(clippy::too_many_arguments)]
    pub fn rnea_batch(
        &self,
        n: usize,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        f_ext: Option<&[f64]>,
        gravity: bool,
        tau: &mut [f64],
    ) -> Result<()> {
        let (nq, nv) = (self.nq(), self.nv());
        check_rows("q", q, n, nq)?;
        check_rows("v", v, n, nv)?;
        check_rows("a", a, n, nv)?;
        self.check_fext(n, f_ext)?;
        super::simd::floating_batch(self, false, gravity, n, [q, v, a], f_ext, tau, |d, k, o| {
            let fe = self.fext_row(f_ext, k);
            self.rnea(
                d,
                row(q, k, nq),
                row(v, k, nv),
                row(a, k, nv),
                fe.as_deref(),
                gravity,
                o,
            )
        })
    }

    /// [`Self::aba`] for `n` rows (as [`Self::rnea_batch`]).
    #[allow(clippy::too_many_arguments)]
    pub fn aba_batch(
        &self,
        n: usize,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        f_ext: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        let (nq, nv) = (self.nq(), self.nv());
        check_rows("q", q, n, nq)?;
        check_rows("v", v, n, nv)?;
        check_rows("tau", tau, n, nv)?;
        self.check_fext(n, f_ext)?;
        super::simd::floating_batch(self, true, true, n, [q, v, tau], f_ext, out, |d, k, o| {
            let fe = self.fext_row(f_ext, k);
            self.aba(
                d,
                row(q, k, nq),
                row(v, k, nv),
                row(tau, k, nv),
                fe.as_deref(),
                o,
            )
        })
    }

    /// A batch's flat `f_ext`: one shared set of `6 (nb + 1)` values or one per row.
    fn check_fext(&self, n: usize, f_ext: Option<&[f64]>) -> Result<()> {
        match f_ext {
            Some(fe) => check_rows("f_ext", fe, n, 6 * (self.nb() + 1)),
            None => Ok(()),
        }
    }

    /// The wrenches of row `k` of a batch's flat `f_ext` (the scalar fallback of a lane
    /// group that failed; not a hot path).
    fn fext_row(&self, f_ext: Option<&[f64]>, k: usize) -> Option<Vec<Force<f64>>> {
        f_ext.map(|fe| {
            let mut v = vec![Force::zero(); self.nb() + 1];
            super::rnea::unpack_fext(row(fe, k, 6 * (self.nb() + 1)), &mut v);
            v
        })
    }

    /// Body poses `world_M_i` into `data.o_m_i`; returns the base pose.
    pub fn body_poses(&self, data: &mut Data<f64>, q: &[f64]) -> Result<Se3<f64>> {
        let base = self.check(q, &[])?;
        let m = &self.tree;
        for i in 0..m.nb() {
            let x = m.joint_placement(i, q[7 + i]);
            data.li_m_i[i] = x;
            data.o_m_i[i] = match m.parent[i] {
                Some(p) => data.o_m_i[p].mul(&x),
                None => base.mul(&x),
            };
        }
        Ok(base)
    }

    /// World poses of every frame as row-major 4x4 matrices (`n_frames * 16` values).
    pub fn frame_poses(&self, data: &mut Data<f64>, q: &[f64], out: &mut [f64]) -> Result<()> {
        let nf = self.tree.frames.len();
        if out.len() != 16 * nf {
            return Err(Error::shape(
                "out",
                format!("{} values", 16 * nf),
                format!("{}", out.len()),
            ));
        }
        let base = self.body_poses(data, q)?;
        for (k, f) in self.tree.frames.iter().enumerate() {
            let x = match f.body {
                Some(b) => data.o_m_i[b].mul(&f.placement),
                None => base.mul(&f.placement),
            };
            x.write_homogeneous(&mut out[16 * k..16 * k + 16]);
        }
        Ok(())
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self, data: &mut Data<f64>, q: &[f64], v: &[f64]) -> Result<f64> {
        self.check(q, &[("v", v)])?;
        let m = &self.tree;
        let vb = motion6(&v[..6]);
        let mut e = vb.dot(&self.base_inertia.mul_motion(&vb));
        for i in 0..m.nb() {
            let x = m.joint_placement(i, q[7 + i]);
            let vj = m.motion_subspace(i).scale(v[6 + i]);
            let vp = match m.parent[i] {
                Some(p) => data.v[p],
                None => vb,
            };
            let vi = x.act_inv_motion(&vp) + vj;
            data.v[i] = vi;
            e += vi.dot(&m.inertia[i].mul_motion(&vi));
        }
        Ok(0.5 * e)
    }

    /// `sum m_i c_i` (world) of all bodies, base included.
    fn mass_moment(&self, data: &mut Data<f64>, q: &[f64]) -> Result<(Se3<f64>, Vector3<f64>)> {
        let base = self.body_poses(data, q)?;
        let ib = &self.base_inertia;
        let mut mc = base.rot * ib.h + base.pos * ib.mass;
        for i in 0..self.nb() {
            let x = &data.o_m_i[i];
            let inertia = &self.tree.inertia[i];
            mc += x.rot * inertia.h + x.pos * inertia.mass;
        }
        Ok((base, mc))
    }

    /// Potential energy `-sum m_i g . c_i` (J).
    pub fn potential_energy(&self, data: &mut Data<f64>, q: &[f64]) -> Result<f64> {
        let (_, mc) = self.mass_moment(data, q)?;
        Ok(-self.tree.gravity.dot(&mc))
    }

    /// Centre of mass (world, m).
    pub fn com(&self, data: &mut Data<f64>, q: &[f64]) -> Result<Vector3<f64>> {
        let (_, mc) = self.mass_moment(data, q)?;
        Ok(mc / self.total_mass())
    }

    /// The centroidal momentum matrix `A_G` (6 x nv, row-major, rows `[linear; angular]`
    /// momentum about the centre of mass, world-aligned axes) into `out`; returns the
    /// centre of mass. Column of joint `i`: `I^c_i S_i` carried to the base (the system
    /// momentum per unit joint velocity); base columns: the composite inertia of the tree.
    pub fn ccrba(&self, data: &mut Data<f64>, q: &[f64], out: &mut [f64]) -> Result<Vector3<f64>> {
        let nv = self.nv();
        if out.len() != 6 * nv {
            return Err(Error::shape(
                "out",
                format!("{} values", 6 * nv),
                format!("{}", out.len()),
            ));
        }
        let base = self.check(q, &[])?;
        let m = &self.tree;
        // forward: base_M_i in data.o_m_i; composite inertias from the leaves
        for i in 0..m.nb() {
            let x = m.joint_placement(i, q[7 + i]);
            data.li_m_i[i] = x;
            data.o_m_i[i] = match m.parent[i] {
                Some(p) => data.o_m_i[p].mul(&x),
                None => x,
            };
            data.ycrb[i] = m.inertia[i];
        }
        let mut yb = self.base_inertia;
        for i in (0..m.nb()).rev() {
            let y = data.ycrb[i].transformed(&data.li_m_i[i]);
            match m.parent[i] {
                Some(p) => data.ycrb[p] = data.ycrb[p].add(&y),
                None => yb = yb.add(&y),
            }
        }
        let cb = yb.h / yb.mass; // centre of mass, base coordinates
        let r = base.rot;
        let mut put = |k: usize, f: &Force<f64>| {
            // about the centre of mass, world axes: R (n - c_b x f), R f
            let fw = r * f.f;
            let nw = r * (f.n - cb.cross(&f.f));
            for t in 0..3 {
                out[t * nv + k] = fw[t];
                out[(3 + t) * nv + k] = nw[t];
            }
        };
        for k in 0..6 {
            let mut e = Vector3::zeros();
            e[k % 3] = 1.0;
            let ml = if k < 3 {
                Motion::new(Vector3::zeros(), e)
            } else {
                Motion::new(e, Vector3::zeros())
            };
            put(k, &yb.mul_motion(&ml));
        }
        for i in 0..m.nb() {
            let f = data.ycrb[i].mul_motion(m.motion_subspace(i));
            put(6 + i, &data.o_m_i[i].act_force(&f));
        }
        Ok(base.act_point(&cb))
    }

    /// Gravity-free base rows of RNEA turned into world coordinates: the rate of change
    /// of the spatial momentum `[dl/dt; dk/dt]` about the centre of mass (world axes).
    pub fn momentum_rate(
        &self,
        data: &mut Data<f64>,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        tau: &mut [f64],
    ) -> Result<Vector6<f64>> {
        self.rnea(data, q, v, a, None, false, tau)?;
        let (base, mc) = self.mass_moment(data, q)?;
        let c = mc / self.total_mass();
        let f = base.rot * Vector3::new(tau[0], tau[1], tau[2]);
        let n = base.rot * Vector3::new(tau[3], tau[4], tau[5]) + (base.pos - c).cross(&f);
        Ok(Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z))
    }
}

/// `exp` of a twist `[v; w]` (body coordinates): the relative pose `(R, p)`.
fn exp6(v: &Vector3<f64>, w: &Vector3<f64>) -> (UnitQuaternion<f64>, Vector3<f64>) {
    let th2 = w.norm_squared();
    let th = th2.sqrt();
    let (a, b) = if th < 1e-4 {
        // (1 - cos t)/t^2, (t - sin t)/t^3 by series
        (
            0.5 - th2 / 24.0 + th2 * th2 / 720.0,
            1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0,
        )
    } else {
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    let wx = Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
    let vmat = Matrix3::identity() + wx * a + wx * wx * b;
    (UnitQuaternion::from_scaled_axis(*w), vmat * v)
}

/// `log` of a relative pose: the twist `[v; w]` (body coordinates).
fn log6(r: &UnitQuaternion<f64>, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let mut qq = *r.quaternion();
    if qq.w < 0.0 {
        qq = -qq;
    }
    let s = qq.imag().norm();
    let th = 2.0 * s.atan2(qq.w);
    let w = if s < 1e-12 {
        qq.imag() * 2.0
    } else {
        qq.imag() * (th / s)
    };
    let th2 = th * th;
    let wx = Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
    let c = if th < 1e-4 {
        1.0 / 12.0 + th2 / 720.0
    } else {
        (1.0 - th * th.sin() / (2.0 * (1.0 - th.cos()))) / th2
    };
    let vinv = Matrix3::identity() - wx * 0.5 + wx * wx * c;
    (vinv * p, w)
}

impl FloatingModel {
    /// `q (+) v dt`: the base moves by `exp(v_base dt)` in its own frame, the joints by
    /// `v dt`; the quaternion stays unit.
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) -> Result<()> {
        let base = self.check(q, &[("v", v)])?;
        if out.len() != self.nq() {
            return Err(Error::shape(
                "out",
                format!("length {}", self.nq()),
                format!("length {}", out.len()),
            ));
        }
        let r0 = quat_of("q", &q[3..7])?;
        let lin = Vector3::new(v[0], v[1], v[2]) * dt;
        let ang = Vector3::new(v[3], v[4], v[5]) * dt;
        let (dr, dp) = exp6(&lin, &ang);
        let p = base.pos + base.rot * dp;
        let mut r = r0 * dr;
        // Pinocchio keeps w's sign from the product; renormalize
        r.renormalize();
        out[..3].copy_from_slice(p.as_slice());
        let c = r.quaternion().coords; // x y z w
        out[3..7].copy_from_slice(c.as_slice());
        for i in 0..self.nb() {
            out[7 + i] = q[7 + i] + v[6 + i] * dt;
        }
        Ok(())
    }

    /// `q1 (-) q0`: the velocity `v` with `integrate(q0, v, 1) = q1`.
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
        let b0 = self.check(q0, &[("out", out)])?;
        if q1.len() != self.nq() {
            return Err(Error::shape(
                "q1",
                format!("length {}", self.nq()),
                format!("length {}", q1.len()),
            ));
        }
        let r0 = quat_of("q0", &q0[3..7])?;
        let r1 = quat_of("q1", &q1[3..7])?;
        let dr = r0.inverse() * r1;
        let dp = b0.rot.tr_mul(&(Vector3::new(q1[0], q1[1], q1[2]) - b0.pos));
        let (v, w) = log6(&dr, &dp);
        out[..3].copy_from_slice(v.as_slice());
        out[3..6].copy_from_slice(w.as_slice());
        for i in 0..self.nb() {
            out[6 + i] = q1[7 + i] - q0[7 + i];
        }
        Ok(())
    }
}

/// Spatial inertia matrix in Pinocchio's `[linear; angular]` order (tests).
pub fn inertia_lin_ang(i: &Inertia<f64>) -> Matrix6<f64> {
    let m = i.to_matrix();
    Matrix6::from_fn(|r, c| m[((r + 3) % 6, (c + 3) % 6)])
}

impl FloatingModel {
    /// The Coriolis matrix `C(q, v)` (nv x nv, row-major) with `Mdot - 2C` skew-symmetric
    /// and `C v = nonlinear_effects - gravity`: the factorization of
    /// [`super::coriolis`] with the base as a 6-DoF joint (world-frame columns
    /// `S_b = Ad(world_M_base) e_k`, `Sdot_b = v_base x S_b`).
    pub fn coriolis(
        &self,
        data: &mut Data<f64>,
        q: &[f64],
        v: &[f64],
        c: &mut [f64],
    ) -> Result<()> {
        let nv = self.nv();
        let base = self.check(q, &[("v", v)])?;
        if c.len() != nv * nv {
            return Err(Error::shape(
                "C",
                format!("length {}", nv * nv),
                format!("length {}", c.len()),
            ));
        }
        self.body_poses(data, q)?;
        let m = &self.tree;
        let vb = motion6(&v[..6]);
        let bterm = |inertia: &Inertia<f64>, o: &Se3<f64>, vl: &Motion<f64>| {
            let vw = o.act_motion(vl);
            let iw = inertia.transformed(o);
            let im = iw.to_matrix();
            let hv = iw.mul_motion(&vw);
            let crm = vw.cross_matrix();
            let crf = -crm.transpose();
            (im, (crf * im + hv.cross_bar_matrix() - im * crm) * 0.5, vw)
        };
        let (mut icb, mut bcb, vbw) = bterm(&self.base_inertia, &base, &vb);
        for i in 0..m.nb() {
            let x = &data.li_m_i[i];
            let vj = m.motion_subspace(i).scale(v[6 + i]);
            let vp = match m.parent[i] {
                Some(p) => data.v[p],
                None => vb,
            };
            let vi = x.act_inv_motion(&vp) + vj;
            data.v[i] = vi;
            let o = data.o_m_i[i];
            let (im, bm, vw) = bterm(&m.inertia[i], &o, &vi);
            let sw = o.act_motion(m.motion_subspace(i));
            data.s_w[i] = sw.to_vector();
            data.sd_w[i] = vw.cross_motion(&sw).to_vector();
            data.ic_w[i] = im;
            data.bc_w[i] = bm;
        }
        for i in (0..m.nb()).rev() {
            let (ic, bc) = (data.ic_w[i], data.bc_w[i]);
            match m.parent[i] {
                Some(p) => {
                    data.ic_w[p] += ic;
                    data.bc_w[p] += bc;
                }
                None => {
                    icb += ic;
                    bcb += bc;
                }
            }
        }
        // base columns in Pinocchio's order [linear; angular]
        let mut sb = [Vector6::zeros(); 6];
        let mut sdb = [Vector6::zeros(); 6];
        for k in 0..6 {
            let mut e = Vector3::zeros();
            e[k % 3] = 1.0;
            let ml = if k < 3 {
                Motion::new(Vector3::zeros(), e)
            } else {
                Motion::new(e, Vector3::zeros())
            };
            let sw = base.act_motion(&ml);
            sb[k] = sw.to_vector();
            sdb[k] = vbw.cross_motion(&sw).to_vector();
        }
        c.iter_mut().for_each(|x| *x = 0.0);
        for j in 0..m.nb() {
            let jj = 6 + j;
            let (ic, bc) = (&data.ic_w[j], &data.bc_w[j]);
            let sj = &data.s_w[j];
            let col = bc * sj + ic * data.sd_w[j];
            c[jj * nv + jj] = sj.dot(&col);
            let mut k = j;
            while let Some(p) = m.parent[k] {
                k = p;
                let sk = &data.s_w[k];
                c[(6 + k) * nv + jj] = sk.dot(&col);
                c[jj * nv + 6 + k] = sj.dot(&(bc * sk + ic * data.sd_w[k]));
            }
            for r in 0..6 {
                c[r * nv + jj] = sb[r].dot(&col);
                c[jj * nv + r] = sj.dot(&(bc * sb[r] + ic * sdb[r]));
            }
        }
        let mut colb = [Vector6::zeros(); 6];
        for l in 0..6 {
            colb[l] = bcb * sb[l] + icb * sdb[l];
        }
        for r in 0..6 {
            for l in 0..6 {
                c[r * nv + l] = sb[r].dot(&colb[l]);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::urdf::from_urdf_str_floating;

    const URDF: &str = r#"<robot name="q">
      <link name="base"><inertial><origin xyz="0.01 0.02 -0.03"/><mass value="3"/>
        <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
      <link name="deco"><inertial><mass value="0.5"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="fix" type="fixed"><parent link="base"/><child link="deco"/>
        <origin xyz="0.1 0 0" rpy="0 0.3 0"/></joint>
      <link name="a"><inertial><origin xyz="0 0 -0.1"/><mass value="1"/>
        <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
      <joint name="ja" type="revolute"><parent link="base"/><child link="a"/>
        <origin xyz="0.2 0.1 0" rpy="0.1 0 0.2"/><axis xyz="0 1 0"/>
        <limit lower="-2" upper="2" effort="5" velocity="5"/></joint>
      <link name="b"><inertial><origin xyz="0 0 -0.1"/><mass value="0.7"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
      <joint name="jb" type="prismatic"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 -0.2"/><axis xyz="0.3 0 1"/>
        <limit lower="-1" upper="1" effort="5" velocity="5"/></joint>
      <link name="c"><inertial><origin xyz="0.05 0 0"/><mass value="0.4"/>
        <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/></inertial></link>
      <joint name="jc" type="continuous"><parent link="base"/><child link="c"/>
        <origin xyz="-0.2 0 0.05"/><axis xyz="1 0 0"/></joint>
    </robot>"#;

    fn state(m: &FloatingModel) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut q = vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.8];
        q.extend([0.4, -0.3, 1.1]);
        let n = (q[3..7].iter().map(|x| x * x).sum::<f64>()).sqrt();
        q[3..7].iter_mut().for_each(|x| *x /= n);
        let v: Vec<f64> = (0..m.nv()).map(|k| 0.3 * (k as f64) - 0.7).collect();
        let a: Vec<f64> = (0..m.nv()).map(|k| 0.5 - 0.2 * (k as f64)).collect();
        (q, v, a)
    }

    #[test]
    fn rnea_crba_aba_are_consistent() {
        let m = from_urdf_str_floating(URDF).unwrap();
        assert_eq!((m.nq(), m.nv()), (10, 9));
        assert!((m.total_mass() - 5.6).abs() < 1e-12);
        let mut d = Data::new(&m.tree);
        let (q, v, a) = state(&m);
        let nv = m.nv();
        let (mut t, mut t0, mut mm) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv * nv]);
        m.rnea(&mut d, &q, &v, &a, None, true, &mut t).unwrap();
        m.rnea(&mut d, &q, &v, &vec![0.0; nv], None, true, &mut t0)
            .unwrap();
        m.crba(&mut d, &q, &mut mm).unwrap();
        for r in 0..nv {
            let ma: f64 = (0..nv).map(|c| mm[r * nv + c] * a[c]).sum();
            assert!((t[r] - t0[r] - ma).abs() < 1e-12, "row {r}");
            for c in 0..nv {
                assert!((mm[r * nv + c] - mm[c * nv + r]).abs() < 1e-14);
            }
        }
        let mut acc = vec![0.0; nv];
        m.aba(&mut d, &q, &v, &t, None, &mut acc).unwrap();
        for k in 0..nv {
            assert!((acc[k] - a[k]).abs() < 1e-11, "{k}: {} vs {}", acc[k], a[k]);
        }
        // kinetic energy is 1/2 v^T M v
        let ke = m.kinetic_energy(&mut d, &q, &v).unwrap();
        let vmv: f64 = (0..nv)
            .map(|r| (0..nv).map(|c| v[r] * mm[r * nv + c] * v[c]).sum::<f64>())
            .sum();
        assert!((ke - 0.5 * vmv).abs() < 1e-12);
        // C v = nle - g
        let mut c = vec![0.0; nv * nv];
        m.coriolis(&mut d, &q, &v, &mut c).unwrap();
        let mut g = vec![0.0; nv];
        let z = vec![0.0; nv];
        m.rnea(&mut d, &q, &z, &z, None, true, &mut g).unwrap();
        for r in 0..nv {
            let cv: f64 = (0..nv).map(|k| c[r * nv + k] * v[k]).sum();
            assert!((cv - (t0[r] - g[r])).abs() < 1e-12);
        }
    }

    #[test]
    fn lane_batches_match_the_single_rows() {
        // up to the rounding of the lanes' sin_cos (multibody/simd.rs)
        let eq = |a: &[f64], b: &[f64]| {
            let s = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
            a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * s)
        };
        let m = from_urdf_str_floating(URDF).unwrap();
        let mut d = Data::new(&m.tree);
        let (q0, v0, a0) = state(&m);
        let (nq, nv) = (m.nq(), m.nv());
        // wrenches of row r (base first): distinct per row
        let wrench = |r: usize| -> Vec<Force<f64>> {
            (0..m.nb() + 1)
                .map(|k| {
                    let (x, y) = (k as f64, r as f64);
                    Force::new(
                        Vector3::new(0.1 * x, -0.2 + 0.01 * y, 0.3),
                        Vector3::new(1.0, x, -0.5 - 0.1 * y),
                    )
                })
                .collect()
        };
        let flat = |fs: &[Force<f64>]| -> Vec<f64> {
            fs.iter()
                .flat_map(|f| f.n.iter().chain(f.f.iter()).copied().collect::<Vec<_>>())
                .collect()
        };
        let fe = wrench(0);
        let fe_flat = flat(&fe);
        for rows in [1usize, 8, 13, 45] {
            let (mut q, mut v, mut a) = (vec![], vec![], vec![]);
            for k in 0..rows {
                let s = 0.1 * k as f64;
                let mut qk = q0.clone();
                qk[3..].iter_mut().for_each(|x| *x += s);
                q.extend(qk);
                v.extend(v0.iter().map(|x| x - s));
                a.extend(a0.iter().map(|x| x * (1.0 + s)));
            }
            let mut tau = vec![0.0; rows * nv];
            let mut acc = vec![0.0; rows * nv];
            let mut one = vec![0.0; nv];
            let per_row: Vec<f64> = (0..rows).flat_map(|k| flat(&wrench(k))).collect();
            for (f_ext, grav) in [
                (None, true),
                (Some(&fe_flat[..]), true),
                (Some(&per_row[..]), true),
                (None, false),
            ] {
                m.rnea_batch(rows, &q, &v, &a, f_ext, grav, &mut tau)
                    .unwrap();
                m.aba_batch(rows, &q, &v, &tau, f_ext, &mut acc).unwrap();
                for k in 0..rows {
                    let (qk, vk) = (&q[nq * k..nq * (k + 1)], &v[nv * k..nv * (k + 1)]);
                    let ak = &a[nv * k..nv * (k + 1)];
                    let fk = f_ext.map(|f| {
                        if f.len() == fe_flat.len() {
                            wrench(0)
                        } else {
                            wrench(k)
                        }
                    });
                    let fk = fk.as_deref();
                    m.rnea(&mut d, qk, vk, ak, fk, grav, &mut one).unwrap();
                    assert!(eq(&tau[nv * k..nv * (k + 1)], &one), "rnea row {k}");
                    let tk = &tau[nv * k..nv * (k + 1)];
                    m.aba(&mut d, qk, vk, tk, fk, &mut one).unwrap();
                    assert!(eq(&acc[nv * k..nv * (k + 1)], &one), "aba row {k}");
                    if grav {
                        for j in 0..nv {
                            assert!((one[j] - ak[j]).abs() < 1e-9, "row {k} {j}");
                        }
                    }
                }
            }
            // a shared row, and a zero quaternion in one row: the single-row error
            m.rnea_batch(rows, &q, &v[..nv], &a, None, true, &mut tau)
                .unwrap();
            let k = rows - 1;
            m.rnea(
                &mut d,
                &q[nq * k..],
                &v[..nv],
                &a[nv * k..],
                None,
                true,
                &mut one,
            )
            .unwrap();
            assert!(eq(&tau[nv * k..], &one));
            q[nq * k + 3..nq * k + 7].iter_mut().for_each(|x| *x = 0.0);
            let e = m.aba_batch(rows, &q, &v, &tau, None, &mut acc).unwrap_err();
            assert!(e.to_string().contains("non-zero norm"), "{e}");
            assert!(
                e.to_string().contains(&format!("row {k} of the batch")),
                "{e}"
            );
            let e = m
                .rnea_batch(rows, &q, &v, &a, None, true, &mut tau)
                .unwrap_err();
            assert!(e.to_string().contains("non-zero norm"), "{e}");
            assert!(m
                .rnea_batch(rows, &q[1..], &v, &a, None, true, &mut tau)
                .is_err());
        }
    }

    #[test]
    fn integrate_difference_roundtrip() {
        let m = from_urdf_str_floating(URDF).unwrap();
        let (q, v, _) = state(&m);
        let mut q1 = vec![0.0; m.nq()];
        let mut dv = vec![0.0; m.nv()];
        for dt in [1.0, 1e-7, 0.0] {
            m.integrate(&q, &v, dt, &mut q1).unwrap();
            m.difference(&q, &q1, &mut dv).unwrap();
            for k in 0..m.nv() {
                assert!((dv[k] - dt * v[k]).abs() < 1e-13, "dt {dt} k {k}");
            }
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let m = from_urdf_str_floating(URDF).unwrap();
        let mut d = Data::new(&m.tree);
        let (mut q, v, a) = state(&m);
        let mut t = vec![0.0; m.nv()];
        assert!(m.rnea(&mut d, &q[..9], &v, &a, None, true, &mut t).is_err());
        q[3..7].iter_mut().for_each(|x| *x = 0.0);
        let e = m.rnea(&mut d, &q, &v, &a, None, true, &mut t).unwrap_err();
        assert!(e.to_string().contains("non-zero norm"));
        let massless = URDF
            .replace(r#"<mass value="3"/>"#, r#"<mass value="0"/>"#)
            .replace(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#);
        let e = from_urdf_str_floating(&massless).unwrap_err();
        assert!(e.to_string().contains("root link with inertia"), "{e}");
    }
}
