//! RNEA and ABA on 8 configurations at once (fixed and floating base).
//!
//! The batched forms of [`super::batch`] and [`super::floating`] cut their rows into
//! groups of [`LANES`]; each group is transposed into structure-of-arrays form (one
//! [`F64x8`] per scalar, lane `l` = row `k0 + l`) and runs the same recursion as the
//! scalar code, with the model's constants broadcast. Every lane operation mirrors the
//! scalar one **in the same order** (nalgebra's small products sum left to right; no
//! fused multiply-adds). The one difference is the joint angles' `sin_cos`: the lanes use
//! the vector [`crate::lanes::sin_cos`] (= [`crate::fastmath::sin_cos`], within 4e-16 of
//! libm), the single-row code keeps nalgebra's (libm, which is faster there, measured:
//! the series is a latency chain in scalar code). So a lane agrees with the single-row
//! result of its row to rounding (tests: 1e-12 relative on Panda, Talos, Solo12 and
//! random trees; every other operation is the scalar one, and with libm's `sin_cos` in the
//! lanes the results were bitwise equal).
//!
//! A group whose lanes would fail (a non-positive articulated inertia, a zero-norm base
//! quaternion, a base inertia that is not positive definite, or NaN) is redone row by row
//! by the scalar code, which reports the error of a single call, with the row named.

use super::data::Data;
use super::model::{AxisKind, JointType, Model};
use super::spatial::{Inertia, Motion};
use crate::error::{Error, Result};
use crate::lanes::{sin_cos, F64x8, LANES};
use nalgebra::{Matrix3, Vector3};

type L = F64x8;

#[inline(always)]
fn sp(x: f64) -> L {
    F64x8::splat(x)
}

#[inline(always)]
fn zero() -> L {
    F64x8::splat(0.0)
}

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V3 {
    x: L,
    y: L,
    z: L,
}

impl V3 {
    #[inline(always)]
    fn new(x: L, y: L, z: L) -> Self {
        V3 { x, y, z }
    }
    #[inline(always)]
    fn zero() -> Self {
        V3::new(zero(), zero(), zero())
    }
    #[inline(always)]
    fn splat(c: &Vector3<f64>) -> Self {
        V3::new(sp(c.x), sp(c.y), sp(c.z))
    }
    #[inline(always)]
    fn scale(&self, s: L) -> Self {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
    /// `c * s` for a constant vector `c`.
    #[inline(always)]
    fn cscale(c: &Vector3<f64>, s: L) -> Self {
        V3::new(sp(c.x) * s, sp(c.y) * s, sp(c.z) * s)
    }
    /// nalgebra's cross product, term by term.
    #[inline(always)]
    fn cross(&self, b: &V3) -> V3 {
        V3::new(
            self.y * b.z - self.z * b.y,
            self.z * b.x - self.x * b.z,
            self.x * b.y - self.y * b.x,
        )
    }
    /// `c x b` for a constant vector `c`.
    #[inline(always)]
    fn ccross(c: &Vector3<f64>, b: &V3) -> V3 {
        V3::splat(c).cross(b)
    }
    #[inline(always)]
    fn dot(&self, b: &V3) -> L {
        self.x * b.x + self.y * b.y + self.z * b.z
    }
    /// `c . b` for a constant vector `c`.
    #[inline(always)]
    fn cdot(c: &Vector3<f64>, b: &V3) -> L {
        sp(c.x) * b.x + sp(c.y) * b.y + sp(c.z) * b.z
    }
    #[inline(always)]
    fn get(&self, k: usize) -> L {
        match k {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }
}

impl std::ops::Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl std::ops::Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

/// A 3x3 matrix of lanes, row-major `m[r][c]`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct M3 {
    m: [[L; 3]; 3],
}

impl M3 {
    #[inline(always)]
    fn splat(c: &Matrix3<f64>) -> Self {
        M3 {
            m: [
                [sp(c[(0, 0)]), sp(c[(0, 1)]), sp(c[(0, 2)])],
                [sp(c[(1, 0)]), sp(c[(1, 1)]), sp(c[(1, 2)])],
                [sp(c[(2, 0)]), sp(c[(2, 1)]), sp(c[(2, 2)])],
            ],
        }
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize, usize) -> L) -> Self {
        M3 {
            m: [
                [f(0, 0), f(0, 1), f(0, 2)],
                [f(1, 0), f(1, 1), f(1, 2)],
                [f(2, 0), f(2, 1), f(2, 2)],
            ],
        }
    }
    /// `M v`: `(m0 v0 + m1 v1) + m2 v2` per row, as nalgebra's gemv.
    #[inline(always)]
    fn mul_v(&self, v: &V3) -> V3 {
        let r = |i: usize| self.m[i][0] * v.x + self.m[i][1] * v.y + self.m[i][2] * v.z;
        V3::new(r(0), r(1), r(2))
    }
    /// `M c` for a constant vector `c`.
    #[inline(always)]
    fn mul_cv(&self, c: &Vector3<f64>) -> V3 {
        self.mul_v(&V3::splat(c))
    }
    /// `M^T v` (nalgebra's `tr_mul`: column dot products).
    #[inline(always)]
    fn tr_mul_v(&self, v: &V3) -> V3 {
        let c = |j: usize| self.m[0][j] * v.x + self.m[1][j] * v.y + self.m[2][j] * v.z;
        V3::new(c(0), c(1), c(2))
    }
    /// `A B`.
    #[inline(always)]
    fn mul(&self, b: &M3) -> M3 {
        M3::from_fn(|i, j| {
            self.m[i][0] * b.m[0][j] + self.m[i][1] * b.m[1][j] + self.m[i][2] * b.m[2][j]
        })
    }
    /// `A B^T`.
    #[inline(always)]
    fn mul_tr(&self, b: &M3) -> M3 {
        M3::from_fn(|i, j| {
            self.m[i][0] * b.m[j][0] + self.m[i][1] * b.m[j][1] + self.m[i][2] * b.m[j][2]
        })
    }
    #[inline(always)]
    fn transpose(&self) -> M3 {
        M3::from_fn(|i, j| self.m[j][i])
    }
    #[inline(always)]
    fn col(&self, j: usize) -> V3 {
        V3::new(self.m[0][j], self.m[1][j], self.m[2][j])
    }
    #[inline(always)]
    fn add(&self, o: &M3) -> M3 {
        M3::from_fn(|i, j| self.m[i][j] + o.m[i][j])
    }
    #[inline(always)]
    fn add_assign(&mut self, o: &M3) {
        for i in 0..3 {
            for j in 0..3 {
                self.m[i][j] += o.m[i][j];
            }
        }
    }
}

/// A constant matrix times a lane matrix.
#[inline(always)]
fn cmul(c: &Matrix3<f64>, b: &M3) -> M3 {
    M3::splat(c).mul(b)
}

/// `R S R^T` for a symmetric `S`, as `spatial::rot_sym` (upper triangle, mirrored).
#[inline(always)]
fn rot_sym(r: &M3, s: &M3) -> M3 {
    let t = r.mul(s);
    let e =
        |i: usize, j: usize| t.m[i][0] * r.m[j][0] + t.m[i][1] * r.m[j][1] + t.m[i][2] * r.m[j][2];
    let (m00, m01, m02, m11, m12, m22) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    M3 {
        m: [[m00, m01, m02], [m01, m11, m12], [m02, m12, m22]],
    }
}

/// `[p]x M`, column by column, as `spatial::cross_cols`.
#[inline(always)]
fn cross_cols(p: &V3, m: &M3) -> M3 {
    let c0 = p.cross(&m.col(0));
    let c1 = p.cross(&m.col(1));
    let c2 = p.cross(&m.col(2));
    M3 {
        m: [[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]],
    }
}

/// Motion `[w; v]` of lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LMotion {
    w: V3,
    v: V3,
}

/// Force `[n; f]` of lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LForce {
    n: V3,
    f: V3,
}

impl LMotion {
    #[inline(always)]
    fn zero() -> Self {
        LMotion {
            w: V3::zero(),
            v: V3::zero(),
        }
    }
    #[inline(always)]
    fn add(&self, o: &LMotion) -> LMotion {
        LMotion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
    #[inline(always)]
    fn cross_force(&self, f: &LForce) -> LForce {
        LForce {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }
}

impl LForce {
    #[inline(always)]
    fn zero() -> Self {
        LForce {
            n: V3::zero(),
            f: V3::zero(),
        }
    }
    #[inline(always)]
    fn add(&self, o: &LForce) -> LForce {
        LForce {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
    #[inline(always)]
    fn sub(&self, o: &LForce) -> LForce {
        LForce {
            n: self.n - o.n,
            f: self.f - o.f,
        }
    }
    #[inline(always)]
    fn add_assign(&mut self, o: &LForce) {
        *self = self.add(o);
    }
    #[inline(always)]
    fn scale(&self, s: L) -> LForce {
        LForce {
            n: self.n.scale(s),
            f: self.f.scale(s),
        }
    }
}

/// `S s` for the motion subspace of joint `i` (a constant unit twist).
#[inline(always)]
fn s_scale(s: &Motion<f64>, x: L) -> LMotion {
    LMotion {
        w: V3::cscale(&s.w, x),
        v: V3::cscale(&s.v, x),
    }
}

/// `base + S_i x`, the zero half of `S_i` skipped (adding a zero changes nothing but
/// the sign of a zero result).
#[inline(always)]
fn add_s(m: &Model<f64>, i: usize, base: &LMotion, x: L) -> LMotion {
    let d = V3::cscale(&m.axis[i], x);
    match m.kind[i] {
        JointType::Prismatic => LMotion {
            w: base.w,
            v: base.v + d,
        },
        _ => LMotion {
            w: base.w + d,
            v: base.v,
        },
    }
}

/// `v x (S_i x)` (`cross_motion` with the zero half of `S_i` skipped).
#[inline(always)]
fn cross_s(m: &Model<f64>, i: usize, v: &LMotion, x: L) -> LMotion {
    let d = V3::cscale(&m.axis[i], x);
    match m.kind[i] {
        JointType::Prismatic => LMotion {
            w: V3::zero(),
            v: v.w.cross(&d),
        },
        _ => LMotion {
            w: v.w.cross(&d),
            v: v.v.cross(&d),
        },
    }
}

/// `S_i^T f`.
#[inline(always)]
fn project(m: &Model<f64>, i: usize, f: &LForce) -> L {
    match m.kind[i] {
        JointType::Prismatic => V3::cdot(&m.axis[i], &f.f),
        _ => V3::cdot(&m.axis[i], &f.n),
    }
}

/// `I m` for a constant rigid inertia.
#[inline(always)]
fn inertia_mul(i: &Inertia<f64>, m: &LMotion) -> LForce {
    LForce {
        n: M3::splat(&i.ibar).mul_v(&m.w) + V3::ccross(&i.h, &m.v),
        f: m.v.scale(sp(i.mass)) - V3::ccross(&i.h, &m.w),
    }
}

/// A rigid transform of lanes (`parent_M_child`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LSe3 {
    rot: M3,
    pos: V3,
}

impl LSe3 {
    #[inline(always)]
    fn act_inv_motion(&self, m: &LMotion) -> LMotion {
        LMotion {
            w: self.rot.tr_mul_v(&m.w),
            v: self.rot.tr_mul_v(&(m.v - self.pos.cross(&m.w))),
        }
    }
    #[inline(always)]
    fn act_force(&self, f: &LForce) -> LForce {
        let ff = self.rot.mul_v(&f.f);
        LForce {
            n: self.rot.mul_v(&f.n) + self.pos.cross(&ff),
            f: ff,
        }
    }
}

/// `parent_M_i(q_i)` on lanes, as [`Model::joint_placement`].
#[inline(always)]
fn joint_placement(m: &Model<f64>, i: usize, qi: L) -> LSe3 {
    let o = &m.origin[i];
    match m.kind[i] {
        JointType::Prismatic => {
            let d = M3::splat(&o.rot).mul_v(&V3::cscale(&m.axis[i], qi));
            LSe3 {
                rot: M3::splat(&o.rot),
                pos: V3::splat(&o.pos) + d,
            }
        }
        _ => {
            let (s, c) = sin_cos(qi);
            let r = &o.rot;
            let col = |j: usize| V3::new(sp(r[(0, j)]), sp(r[(1, j)]), sp(r[(2, j)]));
            let from_cols = |a: V3, b: V3, d: V3| M3 {
                m: [[a.x, b.x, d.x], [a.y, b.y, d.y], [a.z, b.z, d.z]],
            };
            let rot = match m.axis_kind[i] {
                AxisKind::Z => {
                    let (c0, c1) = (col(0), col(1));
                    from_cols(c0.scale(c) + c1.scale(s), c1.scale(c) - c0.scale(s), col(2))
                }
                AxisKind::X => {
                    let (c1, c2) = (col(1), col(2));
                    from_cols(col(0), c1.scale(c) + c2.scale(s), c2.scale(c) - c1.scale(s))
                }
                AxisKind::Y => {
                    let (c0, c2) = (col(0), col(2));
                    from_cols(c0.scale(c) - c2.scale(s), col(1), c0.scale(s) + c2.scale(c))
                }
                AxisKind::General => cmul(r, &axis_rotation(&m.axis[i], s, c)),
            };
            LSe3 {
                rot,
                pos: V3::splat(&o.pos),
            }
        }
    }
}

/// Rodrigues on lanes, as `spatial::axis_rotation`.
#[inline(always)]
fn axis_rotation(k: &Vector3<f64>, s: L, c: L) -> M3 {
    let t = sp(1.0) - c;
    let (x, y, z) = (sp(k.x), sp(k.y), sp(k.z));
    let (tx, ty, tz) = (t * x, t * y, t * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    M3 {
        m: [
            [tx * x + c, tx * y - sz, tx * z + sy],
            [tx * y + sz, ty * y + c, ty * z - sx],
            [tx * z - sy, ty * z + sx, tz * z + c],
        ],
    }
}

/// An articulated-body inertia `[A B; B^T D]` of lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LArt {
    a: M3,
    b: M3,
    d: M3,
}

impl LArt {
    #[inline(always)]
    fn from_rigid(i: &Inertia<f64>) -> Self {
        let h = &i.h;
        let z = 0.0;
        LArt {
            a: M3::splat(&i.ibar),
            b: M3::splat(&Matrix3::new(z, -h.z, h.y, h.z, z, -h.x, -h.y, h.x, z)),
            d: M3::splat(&Matrix3::from_diagonal_element(i.mass)),
        }
    }
    #[inline(always)]
    fn mul_motion(&self, m: &LMotion) -> LForce {
        LForce {
            n: self.a.mul_v(&m.w) + self.b.mul_v(&m.v),
            f: self.b.tr_mul_v(&m.w) + self.d.mul_v(&m.v),
        }
    }
    /// `I S` for a constant motion subspace (zero parts skipped: adding `0 * x` changes
    /// nothing but the sign of a zero).
    #[inline(always)]
    fn mul_s(&self, m: &Model<f64>, i: usize) -> LForce {
        let ax = &m.axis[i];
        match m.kind[i] {
            JointType::Prismatic => LForce {
                n: self.b.mul_cv(ax),
                f: self.d.mul_cv(ax),
            },
            _ => LForce {
                n: self.a.mul_cv(ax),
                f: self.b.tr_mul_v(&V3::splat(ax)),
            },
        }
    }
    #[inline(always)]
    fn sub_rank1(&self, u: &LForce, dinv: L) -> Self {
        let un = u.n.scale(dinv);
        let uf = u.f.scale(dinv);
        let outer = |p: &V3, q: &V3| M3::from_fn(|i, j| p.get(i) * q.get(j));
        let sub = |a: &M3, o: &M3| M3::from_fn(|i, j| a.m[i][j] - o.m[i][j]);
        LArt {
            a: sub(&self.a, &outer(&un, &u.n)),
            b: sub(&self.b, &outer(&un, &u.f)),
            d: sub(&self.d, &outer(&uf, &u.f)),
        }
    }
    /// As `ArtInertia::transformed`.
    #[inline(always)]
    fn transformed(&self, x: &LSe3) -> Self {
        let r = &x.rot;
        let a1 = rot_sym(r, &self.a);
        let b1 = r.mul(&self.b).mul_tr(r);
        let d1 = rot_sym(r, &self.d);
        let p = &x.pos;
        let bpd = b1.add(&cross_cols(p, &d1));
        let a = a1
            .add(&cross_cols(p, &b1.transpose()))
            .add(&cross_cols(p, &bpd.transpose()).transpose());
        LArt { a, b: bpd, d: d1 }
    }
    #[inline(always)]
    fn add_assign(&mut self, o: &Self) {
        self.a.add_assign(&o.a);
        self.b.add_assign(&o.b);
        self.d.add_assign(&o.d);
    }
}

/// Whether every lane of `d` is `> 0` (NaN fails).
#[inline(always)]
fn all_positive(d: L) -> bool {
    let mut ok = true;
    for v in d.0 {
        ok &= v > 0.0;
    }
    ok
}

/// The lane workspace of one thread (sized for a model; allocated once per block).
pub(crate) struct LaneData {
    x: Vec<LSe3>,
    v: Vec<LMotion>,
    a: Vec<LMotion>,
    f: Vec<LForce>,
    c: Vec<LMotion>,
    ia: Vec<LArt>,
    pa: Vec<LForce>,
    u: Vec<LForce>,
    dinv: Vec<L>,
    uu: Vec<L>,
    /// Transposed inputs (up to 4 arguments) and output.
    ins: [Vec<L>; 4],
    out: Vec<L>,
    /// The scalar workspace for the fallback.
    pub(crate) scalar: Data<f64>,
}

impl LaneData {
    pub(crate) fn new(m: &Model<f64>) -> Self {
        let nb = m.nb();
        let id = LSe3 {
            rot: M3::splat(&Matrix3::identity()),
            pos: V3::zero(),
        };
        let art = LArt::from_rigid(&Inertia::zero());
        LaneData {
            x: vec![id; nb],
            v: vec![LMotion::zero(); nb],
            a: vec![LMotion::zero(); nb],
            f: vec![LForce::zero(); nb],
            c: vec![LMotion::zero(); nb],
            ia: vec![art; nb],
            pa: vec![LForce::zero(); nb],
            u: vec![LForce::zero(); nb],
            dinv: vec![zero(); nb],
            uu: vec![zero(); nb],
            ins: Default::default(),
            out: Vec::new(),
            scalar: Data::new(m),
        }
    }
}

/// Lane `l` of an external force `(nb, 6)` `[n; f]` block of lanes.
#[inline(always)]
fn fext_of(fe: &[L], i: usize) -> LForce {
    let r = &fe[6 * i..6 * i + 6];
    LForce {
        n: V3::new(r[0], r[1], r[2]),
        f: V3::new(r[3], r[4], r[5]),
    }
}

/// Fixed-base RNEA on lanes (as `rnea::rnea_unchecked`).
#[inline(always)] // (SIMD dispatch)
fn rnea_lanes(
    m: &Model<f64>,
    w: &mut LaneData,
    q: &[L],
    qd: &[L],
    qdd: &[L],
    fext: Option<&[L]>,
    tau: &mut [L],
) {
    let nb = m.nb();
    let a0 = LMotion {
        w: V3::zero(),
        v: V3::splat(&-m.gravity),
    };
    for i in 0..nb {
        let x = joint_placement(m, i, q[i]);
        w.x[i] = x;
        let s = &m.s[i];
        let (v, a) = match m.parent[i] {
            Some(p) => {
                let v = add_s(m, i, &x.act_inv_motion(&w.v[p]), qd[i]);
                let a =
                    add_s(m, i, &x.act_inv_motion(&w.a[p]), qdd[i]).add(&cross_s(m, i, &v, qd[i]));
                (v, a)
            }
            None => (
                s_scale(s, qd[i]),
                add_s(m, i, &x.act_inv_motion(&a0), qdd[i]),
            ),
        };
        let inertia = &m.inertia[i];
        let mut f = inertia_mul(inertia, &a).add(&v.cross_force(&inertia_mul(inertia, &v)));
        if let Some(fe) = fext {
            f = f.sub(&fext_of(fe, i));
        }
        w.v[i] = v;
        w.a[i] = a;
        w.f[i] = f;
    }
    for i in (0..nb).rev() {
        tau[i] = project(m, i, &w.f[i]);
        if let Some(p) = m.parent[i] {
            let fp = w.x[i].act_force(&w.f[i]);
            w.f[p].add_assign(&fp);
        }
    }
}

/// The backward pass of ABA (Table 7.1, lines 10-19) for bodies `0..nb`; the roots'
/// contributions go to `root` (`None`: dropped, a fixed base). `false` if a lane fails.
#[inline(always)]
fn aba_backward(
    m: &Model<f64>,
    w: &mut LaneData,
    tau: &[L],
    mut root: Option<(&mut LArt, &mut LForce)>,
) -> bool {
    for i in (0..m.nb()).rev() {
        let u = w.ia[i].mul_s(m, i);
        let d = project(m, i, &u);
        if !all_positive(d) {
            return false;
        }
        let dinv = sp(1.0) / d;
        let uu = tau[i] - project(m, i, &w.pa[i]);
        w.u[i] = u;
        w.dinv[i] = dinv;
        w.uu[i] = uu;
        let parent = m.parent[i];
        if parent.is_none() && root.is_none() {
            continue;
        }
        let ia = w.ia[i].sub_rank1(&u, dinv);
        let pa = w.pa[i]
            .add(&ia.mul_motion(&w.c[i]))
            .add(&u.scale(uu * dinv));
        let x = &w.x[i];
        let iap = ia.transformed(x);
        let pap = x.act_force(&pa);
        match parent {
            Some(p) => {
                w.ia[p].add_assign(&iap);
                w.pa[p].add_assign(&pap);
            }
            None => {
                if let Some((ib, pb)) = root.as_mut() {
                    ib.add_assign(&iap);
                    pb.add_assign(&pap);
                }
            }
        }
    }
    true
}

/// Fixed-base ABA on lanes (as `aba::aba_unchecked`); `false` if a lane fails.
#[inline(always)] // (SIMD dispatch)
fn aba_lanes(
    m: &Model<f64>,
    w: &mut LaneData,
    q: &[L],
    qd: &[L],
    tau: &[L],
    fext: Option<&[L]>,
    qdd: &mut [L],
) -> bool {
    let nb = m.nb();
    for i in 0..nb {
        let x = joint_placement(m, i, q[i]);
        w.x[i] = x;
        let (v, c) = match m.parent[i] {
            Some(p) => {
                let v = add_s(m, i, &x.act_inv_motion(&w.v[p]), qd[i]);
                (v, cross_s(m, i, &v, qd[i]))
            }
            None => (s_scale(&m.s[i], qd[i]), LMotion::zero()),
        };
        let inertia = &m.inertia[i];
        let mut pa = v.cross_force(&inertia_mul(inertia, &v));
        if let Some(fe) = fext {
            pa = pa.sub(&fext_of(fe, i));
        }
        w.v[i] = v;
        w.c[i] = c;
        w.ia[i] = LArt::from_rigid(inertia);
        w.pa[i] = pa;
    }
    if !aba_backward(m, w, tau, None) {
        return false;
    }
    let a0 = LMotion {
        w: V3::zero(),
        v: V3::splat(&-m.gravity),
    };
    for i in 0..nb {
        let x = &w.x[i];
        let ap = match m.parent[i] {
            Some(p) => x.act_inv_motion(&w.a[p]).add(&w.c[i]),
            None => x.act_inv_motion(&a0),
        };
        let u = &w.u[i];
        let qddi = (w.uu[i] - (u.n.dot(&ap.w) + u.f.dot(&ap.v))) * w.dinv[i];
        qdd[i] = qddi;
        w.a[i] = add_s(m, i, &ap, qddi);
    }
    true
}

/// `[linear; angular]` (Pinocchio order) lanes to a motion.
#[inline(always)]
fn motion6(v: &[L]) -> LMotion {
    LMotion {
        w: V3::new(v[3], v[4], v[5]),
        v: V3::new(v[0], v[1], v[2]),
    }
}

/// The base rotation from the quaternion lanes `x y z w` (as `floating::quat_of` and
/// nalgebra's `to_rotation_matrix`); `None` if a lane has a zero or non-finite norm.
#[inline(always)]
fn base_rotation(q: &[L]) -> Option<M3> {
    let (i, j, k, w) = (q[0], q[1], q[2], q[3]);
    // nalgebra's 4-vector dot: (i i + k k) + (j j + w w)
    let n2 = (i * i + k * k) + (j * j + w * w);
    let n = n2.map(f64::sqrt);
    for v in n.0 {
        if !v.is_finite() || v < 1e-12 {
            return None;
        }
    }
    let (i, j, k, w) = (i / n, j / n, k / n, w / n);
    let two = sp(2.0);
    let ww = w * w;
    let ii = i * i;
    let jj = j * j;
    let kk = k * k;
    let ij = i * j * two;
    let wk = w * k * two;
    let wj = w * j * two;
    let ik = i * k * two;
    let jk = j * k * two;
    let wi = w * i * two;
    Some(M3 {
        m: [
            [ww + ii - jj - kk, ij - wk, wj + ik],
            [wk + ij, ww - ii + jj - kk, jk - wi],
            [ik - wj, wi + jk, ww - ii - jj + kk],
        ],
    })
}

/// Floating-base RNEA on lanes (as `FloatingModel::rnea`); `false` if a lane fails.
#[allow(clippy::too_many_arguments)]
#[inline(always)] // (SIMD dispatch)
fn floating_rnea_lanes(
    fm: &super::floating::FloatingModel,
    w: &mut LaneData,
    q: &[L],
    v: &[L],
    a: &[L],
    fext: Option<&[L]>,
    gravity: bool,
    tau: &mut [L],
) -> bool {
    let Some(rot) = base_rotation(&q[3..7]) else {
        return false;
    };
    let m = &fm.tree;
    let g = if gravity { m.gravity } else { Vector3::zeros() };
    let gb = rot.tr_mul_v(&V3::splat(&g));
    let vb = motion6(&v[..6]);
    let mut ab = motion6(&a[..6]);
    ab.v = ab.v - gb;
    let ib = &fm.base_inertia;
    let mut fb = inertia_mul(ib, &ab).add(&vb.cross_force(&inertia_mul(ib, &vb)));
    if let Some(fe) = fext {
        fb = fb.sub(&fext_of(fe, 0));
    }
    let (qj, vj_, aj) = (&q[7..], &v[6..], &a[6..]);
    for i in 0..m.nb() {
        let x = joint_placement(m, i, qj[i]);
        w.x[i] = x;
        let (vp, ap) = match m.parent[i] {
            Some(p) => (&w.v[p], &w.a[p]),
            None => (&vb, &ab),
        };
        let vi = add_s(m, i, &x.act_inv_motion(vp), vj_[i]);
        let ai = add_s(m, i, &x.act_inv_motion(ap), aj[i]).add(&cross_s(m, i, &vi, vj_[i]));
        let inertia = &m.inertia[i];
        let mut f = inertia_mul(inertia, &ai).add(&vi.cross_force(&inertia_mul(inertia, &vi)));
        if let Some(fe) = fext {
            f = f.sub(&fext_of(fe, i + 1));
        }
        w.v[i] = vi;
        w.a[i] = ai;
        w.f[i] = f;
    }
    for i in (0..m.nb()).rev() {
        tau[6 + i] = project(m, i, &w.f[i]);
        let fp = w.x[i].act_force(&w.f[i]);
        match m.parent[i] {
            Some(p) => w.f[p].add_assign(&fp),
            None => fb.add_assign(&fp),
        }
    }
    tau[0] = fb.f.x;
    tau[1] = fb.f.y;
    tau[2] = fb.f.z;
    tau[3] = fb.n.x;
    tau[4] = fb.n.y;
    tau[5] = fb.n.z;
    true
}

/// Solve `M x = b` for the 6x6 `M = [A B; B^T D]` by nalgebra's Cholesky (reading the
/// lower triangle; same operation order); `None` if a lane is not positive definite.
#[inline(always)]
fn cholesky_solve6(ia: &LArt, b: &mut [L; 6]) -> Option<()> {
    let mut mm = [[zero(); 6]; 6];
    for r in 0..3 {
        for c in 0..3 {
            mm[r][c] = ia.a.m[r][c];
            mm[r][c + 3] = ia.b.m[r][c];
            mm[r + 3][c] = ia.b.m[c][r];
            mm[r + 3][c + 3] = ia.d.m[r][c];
        }
    }
    // factorization, column by column (nalgebra's `Cholesky::new`)
    for j in 0..6 {
        for k in 0..j {
            let factor = -mm[j][k];
            for i in j..6 {
                mm[i][j] = factor * mm[i][k] + mm[i][j];
            }
        }
        let diag = mm[j][j];
        if !all_positive(diag) {
            return None;
        }
        let denom = diag.map(f64::sqrt);
        mm[j][j] = denom;
        for i in j + 1..6 {
            mm[i][j] /= denom;
        }
    }
    // L y = b
    for i in 0..6 {
        let coeff = b[i] / mm[i][i];
        b[i] = coeff;
        let nc = -coeff;
        for r in i + 1..6 {
            b[r] = nc * mm[r][i] + b[r];
        }
    }
    // L^T x = y
    for i in (0..6).rev() {
        let mut dot = zero();
        for k in i + 1..6 {
            dot += mm[k][i] * b[k];
        }
        b[i] = (b[i] - dot) / mm[i][i];
    }
    Some(())
}

/// Floating-base ABA on lanes (as `FloatingModel::aba`); `false` if a lane fails.
#[inline(always)] // (SIMD dispatch)
fn floating_aba_lanes(
    fm: &super::floating::FloatingModel,
    w: &mut LaneData,
    q: &[L],
    v: &[L],
    tau: &[L],
    fext: Option<&[L]>,
    out: &mut [L],
) -> bool {
    let Some(rot) = base_rotation(&q[3..7]) else {
        return false;
    };
    let m = &fm.tree;
    let (qj, vj_, tj) = (&q[7..], &v[6..], &tau[6..]);
    let vb = motion6(&v[..6]);
    let ib = &fm.base_inertia;
    let mut iab = LArt::from_rigid(ib);
    let mut pab = vb.cross_force(&inertia_mul(ib, &vb));
    if let Some(fe) = fext {
        pab = pab.sub(&fext_of(fe, 0));
    }
    for i in 0..m.nb() {
        let x = joint_placement(m, i, qj[i]);
        w.x[i] = x;
        let vp = match m.parent[i] {
            Some(p) => &w.v[p],
            None => &vb,
        };
        let vi = add_s(m, i, &x.act_inv_motion(vp), vj_[i]);
        let inertia = &m.inertia[i];
        let mut pa = vi.cross_force(&inertia_mul(inertia, &vi));
        if let Some(fe) = fext {
            pa = pa.sub(&fext_of(fe, i + 1));
        }
        w.v[i] = vi;
        w.c[i] = cross_s(m, i, &vi, vj_[i]);
        w.ia[i] = LArt::from_rigid(inertia);
        w.pa[i] = pa;
    }
    if !aba_backward(m, w, tj, Some((&mut iab, &mut pab))) {
        return false;
    }
    let mut rhs = [
        tau[3] - pab.n.x,
        tau[4] - pab.n.y,
        tau[5] - pab.n.z,
        tau[0] - pab.f.x,
        tau[1] - pab.f.y,
        tau[2] - pab.f.z,
    ];
    if cholesky_solve6(&iab, &mut rhs).is_none() {
        return false;
    }
    let ap = LMotion {
        w: V3::new(rhs[0], rhs[1], rhs[2]),
        v: V3::new(rhs[3], rhs[4], rhs[5]),
    };
    let gb = rot.tr_mul_v(&V3::splat(&m.gravity));
    for i in 0..m.nb() {
        let x = &w.x[i];
        let app = match m.parent[i] {
            Some(p) => x.act_inv_motion(&w.a[p]).add(&w.c[i]),
            None => x.act_inv_motion(&ap).add(&w.c[i]),
        };
        let u = &w.u[i];
        let qddi = (w.uu[i] - (u.n.dot(&app.w) + u.f.dot(&app.v))) * w.dinv[i];
        out[6 + i] = qddi;
        w.a[i] = add_s(m, i, &app, qddi);
    }
    let lin = ap.v + gb;
    out[0] = lin.x;
    out[1] = lin.y;
    out[2] = lin.z;
    out[3] = ap.w.x;
    out[4] = ap.w.y;
    out[5] = ap.w.z;
    true
}

/// Transpose rows `k0 .. k0 + cnt` of `src` (rows of `len`, or one shared row) into
/// `dst` (`len` lanes); lanes past `cnt` repeat the last row.
#[inline]
fn gather(src: &[f64], len: usize, k0: usize, cnt: usize, dst: &mut Vec<L>) {
    dst.clear();
    dst.resize(len, zero());
    if src.len() == len {
        for (d, &s) in dst.iter_mut().zip(src) {
            *d = sp(s);
        }
        return;
    }
    let mut rows: [&[f64]; LANES] = [&[]; LANES];
    for (l, r) in rows.iter_mut().enumerate() {
        let k = k0 + l.min(cnt - 1);
        *r = &src[k * len..(k + 1) * len];
    }
    for (j, d) in dst.iter_mut().enumerate() {
        let mut v = [0.0; LANES];
        for l in 0..LANES {
            v[l] = rows[l][j];
        }
        *d = F64x8(v);
    }
}

/// Write the first `cnt` lanes of `src` as rows of `out` (rows of `src.len()`).
#[inline]
fn scatter(src: &[L], cnt: usize, out: &mut [f64]) {
    let len = src.len();
    for l in 0..cnt {
        let row = &mut out[l * len..(l + 1) * len];
        for (o, s) in row.iter_mut().zip(src) {
            *o = s.0[l];
        }
    }
}

/// The single-row error `e` of row `k` of a batch, with the row named.
fn at_row(e: Error, k: usize) -> Error {
    match e {
        Error::Singular(s) => Error::Singular(format!("row {k} of the batch: {s}")),
        Error::Invalid { arg, msg } => Error::Invalid {
            arg,
            msg: format!("row {k} of the batch: {msg}"),
        },
        e => e,
    }
}

/// Run `f(ws, k0, out_rows)` for every group of up to [`LANES`] rows of `out` (rows of
/// `out_len`), in parallel, one lane workspace per block ([`super::batch::par_blocks`]).
fn par_groups<F>(m: &Model<f64>, n: usize, out: &mut [f64], out_len: usize, f: F) -> Result<()>
where
    F: Fn(&mut LaneData, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    // SIMD dispatch: each group runs with the CPU's widest vector instructions (`f` and
    // the `*_lanes` kernels are `#[inline(always)]`, compiled into the dispatched code).
    let f = |w: &mut LaneData, k0: usize, o: &mut [f64]| {
        crate::simd_dispatch::run(
            #[inline(always)]
            || f(w, k0, o),
        )
    };
    super::batch::par_blocks(n, out, out_len, LANES, || LaneData::new(m), f)
}

/// Batched fixed-base RNEA on lanes; argument lengths checked by the caller
/// (`f_ext`: `(N, nb, 6)` or `(nb, 6)` flat).
pub(crate) fn rnea_batch(
    m: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    f_ext: Option<&[f64]>,
    tau: &mut [f64],
) -> Result<()> {
    let nb = m.nb();
    par_groups(
        m,
        n,
        tau,
        nb,
        #[inline(always)]
        |w, k0, o| {
            let cnt = o.len() / nb;
            let mut ins = std::mem::take(&mut w.ins);
            gather(q, nb, k0, cnt, &mut ins[0]);
            gather(qd, nb, k0, cnt, &mut ins[1]);
            gather(qdd, nb, k0, cnt, &mut ins[2]);
            if let Some(fe) = f_ext {
                gather(fe, 6 * nb, k0, cnt, &mut ins[3]);
            }
            let mut out = std::mem::take(&mut w.out);
            out.clear();
            out.resize(nb, zero());
            let fe = f_ext.map(|_| &ins[3][..]);
            rnea_lanes(m, w, &ins[0], &ins[1], &ins[2], fe, &mut out);
            scatter(&out, cnt, o);
            w.ins = ins;
            w.out = out;
            Ok(())
        },
    )
}

/// Batched fixed-base ABA on lanes (a failing group is redone by `scalar(ws, k, row)`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn aba_batch<S>(
    m: &Model<f64>,
    n: usize,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[f64]>,
    qdd: &mut [f64],
    scalar: S,
) -> Result<()>
where
    S: Fn(&mut Data<f64>, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    let nb = m.nb();
    par_groups(
        m,
        n,
        qdd,
        nb,
        #[inline(always)]
        |w, k0, o| {
            let cnt = o.len() / nb;
            let mut ins = std::mem::take(&mut w.ins);
            gather(q, nb, k0, cnt, &mut ins[0]);
            gather(qd, nb, k0, cnt, &mut ins[1]);
            gather(tau, nb, k0, cnt, &mut ins[2]);
            if let Some(fe) = f_ext {
                gather(fe, 6 * nb, k0, cnt, &mut ins[3]);
            }
            let mut out = std::mem::take(&mut w.out);
            out.clear();
            out.resize(nb, zero());
            let fe = f_ext.map(|_| &ins[3][..]);
            let ok = aba_lanes(m, w, &ins[0], &ins[1], &ins[2], fe, &mut out);
            w.ins = ins;
            if ok {
                scatter(&out, cnt, o);
            }
            w.out = out;
            if !ok {
                for (j, row) in o.chunks_mut(nb).enumerate() {
                    scalar(&mut w.scalar, k0 + j, row).map_err(|e| at_row(e, k0 + j))?;
                }
            }
            Ok(())
        },
    )
}

/// Batched floating-base RNEA / ABA on lanes: `args` are `q` (rows of `nq`) and two
/// velocity-like arrays (rows of `nv`), each a batch or one shared row; `fext` flat
/// `[n; f]` per body, base first: `6 (nb + 1)` values shared by the batch or as many per
/// row. A failing group is redone by `scalar(ws, k, row)`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn floating_batch<S>(
    fm: &super::floating::FloatingModel,
    aba: bool,
    gravity: bool,
    n: usize,
    args: [&[f64]; 3],
    fext: Option<&[f64]>,
    out: &mut [f64],
    scalar: S,
) -> Result<()>
where
    S: Fn(&mut Data<f64>, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    let (nq, nv) = (fm.nq(), fm.nv());
    par_groups(
        &fm.tree,
        n,
        out,
        nv,
        #[inline(always)]
        |w, k0, o| {
            let cnt = o.len() / nv;
            let mut ins = std::mem::take(&mut w.ins);
            gather(args[0], nq, k0, cnt, &mut ins[0]);
            gather(args[1], nv, k0, cnt, &mut ins[1]);
            gather(args[2], nv, k0, cnt, &mut ins[2]);
            if let Some(fe) = fext {
                gather(fe, 6 * (fm.nb() + 1), k0, cnt, &mut ins[3]);
            }
            let fe = fext.map(|_| &ins[3][..]);
            let mut res = std::mem::take(&mut w.out);
            res.clear();
            res.resize(nv, zero());
            let ok = if aba {
                floating_aba_lanes(fm, w, &ins[0], &ins[1], &ins[2], fe, &mut res)
            } else {
                floating_rnea_lanes(fm, w, &ins[0], &ins[1], &ins[2], fe, gravity, &mut res)
            };
            w.ins = ins;
            if ok {
                scatter(&res, cnt, o);
            }
            w.out = res;
            if !ok {
                for (j, row) in o.chunks_mut(nv).enumerate() {
                    scalar(&mut w.scalar, k0 + j, row).map_err(|e| at_row(e, k0 + j))?;
                }
            }
            Ok(())
        },
    )
}
