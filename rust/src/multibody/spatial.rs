//! Spatial (6-D) algebra in Featherstone's conventions (Rigid Body Dynamics Algorithms,
//! 2008, ch. 2), generic over the scalar.
//!
//! - A **motion** vector (twist, spatial velocity/acceleration) is `[w; v]`: angular part
//!   first, then the linear velocity of the point at the frame origin ([`Motion`]).
//! - A **force** vector (wrench) is `[n; f]`: moment about the frame origin first, then the
//!   linear force ([`Force`]).
//! - A rigid transform [`Se3`] is stored as Pinocchio's `parent_M_child`: `rot` maps child
//!   coordinates to parent coordinates and `pos` is the child origin in parent coordinates.
//!   Featherstone's Plücker transform from parent to child coordinates is
//!   `^cX_p = [E 0; -E [r]x E]` with `E = rot^T`, `r = pos` (eq. 2.24 / Table 2.5), so
//!   [`Se3::act_inv_motion`] applies `^cX_p`, [`Se3::act_force`] applies `^cX_p^T = ^pX_c^*`.
//! - A rigid-body spatial inertia [`Inertia`] is stored compactly as
//!   `(m, h = m c, Ibar = I_c - m [c]x [c]x)` about the frame origin (eq. 2.63), so that
//!   `I [w; v] = [Ibar w + h x v; m v - h x w]`.
//!
//! All operations work on 3-vectors and 3x3 blocks (static nalgebra types), never on
//! dense 6x6 matrices in the hot path.

use super::num::Num;
use nalgebra::{ArrayStorage, Matrix3, Matrix6, Vector3, Vector6};

// The small products of the hot paths, written out entry by entry and always inlined.
// nalgebra's generic operators over a large scalar (the 8 lanes) are not inlined into
// the SIMD-dispatch clones (`crate::simd_dispatch`), so they would run with the
// baseline instructions; these are one implementation for every scalar (`f64`, dual
// numbers, lanes), each sum taken left to right as nalgebra's `Mul` and `tr_mul` take
// it (so the `f64` results are the same bits as nalgebra's). Debug builds only hint
// the inlining: there every inlined temporary keeps a stack slot of its own, and the
// always-inlined dynamics of a lane rollout overflowed a test thread's stack.

/// The entries of a 3-vector.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub(crate) fn ev<T: Num>(v: &Vector3<T>) -> [T; 3] {
    v.data.0[0]
}

/// The columns of a 3x3 matrix (`m[c][r]` is the entry of row `r`, column `c`).
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub(crate) fn em<T: Num>(m: &Matrix3<T>) -> [[T; 3]; 3] {
    m.data.0
}

/// A 3-vector of its entries.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub(crate) fn v3<T: Num>(v: [T; 3]) -> Vector3<T> {
    Vector3::from_array_storage(ArrayStorage([v]))
}

/// A 3x3 matrix of its columns.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub(crate) fn m3<T: Num>(c: [[T; 3]; 3]) -> Matrix3<T> {
    Matrix3::from_array_storage(ArrayStorage(c))
}

/// `a + b` of 3-vectors.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn add3<T: Num>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    let (a, b) = (ev(a), ev(b));
    v3([a[0] + b[0], a[1] + b[1], a[2] + b[2]])
}

/// `a - b` of 3-vectors.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn sub3<T: Num>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    let (a, b) = (ev(a), ev(b));
    v3([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// `a s` of a 3-vector and a scalar.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn scale3<T: Num>(a: &Vector3<T>, s: T) -> Vector3<T> {
    let a = ev(a);
    v3([a[0] * s, a[1] * s, a[2] * s])
}

/// `-a` of a 3-vector.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn neg3<T: Num>(a: &Vector3<T>) -> Vector3<T> {
    let a = ev(a);
    v3([-a[0], -a[1], -a[2]])
}

/// `a . b` of 3-vectors.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn dot3<T: Num>(a: &Vector3<T>, b: &Vector3<T>) -> T {
    let (a, b) = (ev(a), ev(b));
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b` of 3-vectors.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn cross3<T: Num>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    let (a, b) = (ev(a), ev(b));
    v3([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ])
}

/// `m v` of a 3x3 matrix and a 3-vector.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_vec<T: Num>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    let (m, v) = (em(m), ev(v));
    let mut o = [T::zero(); 3];
    for (r, o) in o.iter_mut().enumerate() {
        *o = m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2];
    }
    v3(o)
}

/// `m^T v` of a 3x3 matrix and a 3-vector.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_tr_vec<T: Num>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    let (m, v) = (em(m), ev(v));
    let mut o = [T::zero(); 3];
    for (c, o) in o.iter_mut().enumerate() {
        *o = m[c][0] * v[0] + m[c][1] * v[1] + m[c][2] * v[2];
    }
    v3(o)
}

/// `a b` of 3x3 matrices.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_mul<T: Num>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (a, b) = (em(a), em(b));
    let mut o = [[T::zero(); 3]; 3];
    for c in 0..3 {
        for r in 0..3 {
            o[c][r] = a[0][r] * b[c][0] + a[1][r] * b[c][1] + a[2][r] * b[c][2];
        }
    }
    m3(o)
}

/// `a b^T` of 3x3 matrices.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_mul_tr<T: Num>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (a, b) = (em(a), em(b));
    let mut o = [[T::zero(); 3]; 3];
    for c in 0..3 {
        for r in 0..3 {
            o[c][r] = a[0][r] * b[0][c] + a[1][r] * b[1][c] + a[2][r] * b[2][c];
        }
    }
    m3(o)
}

/// `m^T` of a 3x3 matrix.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_tr<T: Num>(m: &Matrix3<T>) -> Matrix3<T> {
    let m = em(m);
    let mut o = m;
    for c in 0..3 {
        for r in 0..3 {
            o[c][r] = m[r][c];
        }
    }
    m3(o)
}

/// `a + b` of 3x3 matrices.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_add<T: Num>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (mut a, b) = (em(a), em(b));
    for c in 0..3 {
        for r in 0..3 {
            a[c][r] += b[c][r];
        }
    }
    m3(a)
}

/// `a - b` of 3x3 matrices.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn mat_sub<T: Num>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (mut a, b) = (em(a), em(b));
    for c in 0..3 {
        for r in 0..3 {
            a[c][r] -= b[c][r];
        }
    }
    m3(a)
}

/// `u w^T` of 3-vectors.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn outer3<T: Num>(u: &Vector3<T>, w: &Vector3<T>) -> Matrix3<T> {
    let (u, w) = (ev(u), ev(w));
    let mut o = [[T::zero(); 3]; 3];
    for c in 0..3 {
        for r in 0..3 {
            o[c][r] = u[r] * w[c];
        }
    }
    m3(o)
}

/// The skew-symmetric matrix `[a]x` with `[a]x b = a x b`.
#[inline(always)]
pub fn skew<T: Num>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    let a = ev(a);
    m3([[z, a[2], -a[1]], [-a[2], z, a[0]], [a[1], -a[0], z]])
}

/// A spatial motion vector `[w; v]` (angular; linear at the frame origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T: Num> {
    /// Angular part `w` (rad/s or rad/s^2).
    pub w: Vector3<T>,
    /// Linear part `v` at the frame origin (m/s or m/s^2).
    pub v: Vector3<T>,
}

/// A spatial force vector `[n; f]` (moment about the frame origin; force).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T: Num> {
    /// Moment `n` about the frame origin (N m).
    pub n: Vector3<T>,
    /// Linear force `f` (N).
    pub f: Vector3<T>,
}

impl<T: Num> Motion<T> {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            w: Vector3::zeros(),
            v: Vector3::zeros(),
        }
    }
    /// From angular and linear parts.
    #[inline(always)]
    pub fn new(w: Vector3<T>, v: Vector3<T>) -> Self {
        Self { w, v }
    }
    /// `[w; v]` as a 6-vector.
    #[inline]
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }
    /// From a 6-vector `[w; v]`.
    #[inline]
    pub fn from_vector(x: &Vector6<T>) -> Self {
        Self::new(
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        )
    }
    /// `self * s` for a scalar `s`.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Self {
        Self::new(scale3(&self.w, s), scale3(&self.v, s))
    }
    /// Motion cross product `self x m` (Featherstone eq. 2.31):
    /// `[w x mw; w x mv + v x mw]`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            cross3(&self.w, &m.w),
            add3(&cross3(&self.w, &m.v), &cross3(&self.v, &m.w)),
        )
    }
    /// Force cross product `self x* f` (Featherstone eq. 2.32):
    /// `[w x n + v x f; w x f]`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            add3(&cross3(&self.w, &f.n), &cross3(&self.v, &f.f)),
            cross3(&self.w, &f.f),
        )
    }
    /// The power `self . f` of a force on this motion.
    #[inline(always)]
    pub fn dot(&self, f: &Force<T>) -> T {
        dot3(&self.w, &f.n) + dot3(&self.v, &f.f)
    }
    /// The 6x6 matrix `[self]x` of the motion cross product.
    pub fn cross_matrix(&self) -> Matrix6<T> {
        let mut m = Matrix6::zeros();
        let sw = skew(&self.w);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&sw);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&sw);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&self.v));
        m
    }
}

impl<T: Num> std::ops::Add for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(add3(&self.w, &o.w), add3(&self.v, &o.v))
    }
}
impl<T: Num> std::ops::Sub for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(sub3(&self.w, &o.w), sub3(&self.v, &o.v))
    }
}
impl<T: Num> std::ops::Neg for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(neg3(&self.w), neg3(&self.v))
    }
}

impl<T: Num> Force<T> {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            n: Vector3::zeros(),
            f: Vector3::zeros(),
        }
    }
    /// From moment and force parts.
    #[inline(always)]
    pub fn new(n: Vector3<T>, f: Vector3<T>) -> Self {
        Self { n, f }
    }
    /// `[n; f]` as a 6-vector.
    #[inline]
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(self.n.x, self.n.y, self.n.z, self.f.x, self.f.y, self.f.z)
    }
    /// From a 6-vector `[n; f]`.
    #[inline]
    pub fn from_vector(x: &Vector6<T>) -> Self {
        Self::new(
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        )
    }
    /// `self * s` for a scalar `s`.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Self {
        Self::new(scale3(&self.n, s), scale3(&self.f, s))
    }
    /// The 6x6 matrix `f x̄*` with `(f x̄*) m = m x* f` (used by the Coriolis factorization).
    pub fn cross_bar_matrix(&self) -> Matrix6<T> {
        // m x* f = [w x n + v x f; w x f] = [-[n] w - [f] v; -[f] w]
        let mut m = Matrix6::zeros();
        let sn = -skew(&self.n);
        let sf = -skew(&self.f);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&sn);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&sf);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&sf);
        m
    }
}

impl<T: Num> std::ops::Add for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(add3(&self.n, &o.n), add3(&self.f, &o.f))
    }
}
impl<T: Num> std::ops::Sub for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(sub3(&self.n, &o.n), sub3(&self.f, &o.f))
    }
}
impl<T: Num> std::ops::AddAssign for Force<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.n = add3(&self.n, &o.n);
        self.f = add3(&self.f, &o.f);
    }
}
impl<T: Num> std::ops::SubAssign for Force<T> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        self.n = sub3(&self.n, &o.n);
        self.f = sub3(&self.f, &o.f);
    }
}

/// A rigid transform `parent_M_child`: `p_parent = rot p_child + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3<T: Num> {
    /// Rotation from child to parent coordinates (columns: child axes in the parent).
    pub rot: Matrix3<T>,
    /// Child origin in parent coordinates (m).
    pub pos: Vector3<T>,
}

impl<T: Num> Se3<T> {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }
    /// From rotation and translation.
    #[inline]
    pub fn new(rot: Matrix3<T>, pos: Vector3<T>) -> Self {
        Self { rot, pos }
    }
    /// A pure translation.
    pub fn translation(p: Vector3<T>) -> Self {
        Self::new(Matrix3::identity(), p)
    }
    /// A pure rotation.
    pub fn rotation(r: Matrix3<T>) -> Self {
        Self::new(r, Vector3::zeros())
    }
    /// `self * o` (`a_M_b * b_M_c = a_M_c`).
    #[inline(always)]
    pub fn mul(&self, o: &Se3<T>) -> Se3<T> {
        Se3::new(
            mat_mul(&self.rot, &o.rot),
            add3(&mat_vec(&self.rot, &o.pos), &self.pos),
        )
    }
    /// The inverse transform `child_M_parent`.
    #[inline]
    pub fn inverse(&self) -> Se3<T> {
        let rt = self.rot.transpose();
        Se3::new(rt, -(rt * self.pos))
    }
    /// A point in child coordinates, in parent coordinates.
    #[inline(always)]
    pub fn act_point(&self, p: &Vector3<T>) -> Vector3<T> {
        add3(&mat_vec(&self.rot, p), &self.pos)
    }
    /// A motion in child coordinates, in parent coordinates (`^pX_c m`).
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let w = mat_vec(&self.rot, &m.w);
        Motion::new(w, add3(&mat_vec(&self.rot, &m.v), &cross3(&self.pos, &w)))
    }
    /// A motion in parent coordinates, in child coordinates (`^cX_p m`, eq. 2.24).
    #[inline(always)]
    pub fn act_inv_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            mat_tr_vec(&self.rot, &m.w),
            mat_tr_vec(&self.rot, &sub3(&m.v, &cross3(&self.pos, &m.w))),
        )
    }
    /// A force in child coordinates, in parent coordinates (`^pX_c^* f = ^cX_p^T f`).
    #[inline(always)]
    pub fn act_force(&self, f: &Force<T>) -> Force<T> {
        let ff = mat_vec(&self.rot, &f.f);
        Force::new(add3(&mat_vec(&self.rot, &f.n), &cross3(&self.pos, &ff)), ff)
    }
    /// A force in parent coordinates, in child coordinates (`^cX_p^* f`).
    #[inline(always)]
    pub fn act_inv_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            mat_tr_vec(&self.rot, &sub3(&f.n, &cross3(&self.pos, &f.f))),
            mat_tr_vec(&self.rot, &f.f),
        )
    }
    /// The 4x4 homogeneous matrix, row-major, into `out` (16 values).
    pub fn write_homogeneous(&self, out: &mut [T]) {
        let (z, o) = (T::zero(), T::one());
        for r in 0..3 {
            for c in 0..3 {
                out[4 * r + c] = self.rot[(r, c)];
            }
            out[4 * r + 3] = self.pos[r];
        }
        out[12] = z;
        out[13] = z;
        out[14] = z;
        out[15] = o;
    }
    /// The 6x6 Plücker matrix acting on motions, child to parent (`^pX_c`).
    pub fn motion_matrix(&self) -> Matrix6<T> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.pos) * self.rot));
        x
    }
}

impl Se3<f64> {
    /// Cast to another scalar.
    pub fn cast<U: Num>(&self) -> Se3<U> {
        Se3::new(self.rot.map(U::c), self.pos.map(U::c))
    }
}

/// Rotation about the unit axis `k` by the angle with sine `s` and cosine `c` (Rodrigues).
#[inline(always)]
pub fn axis_rotation<T: Num>(k: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let t = T::one() - c;
    let (x, y, z) = (k.x, k.y, k.z);
    let (tx, ty, tz) = (t * x, t * y, t * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    Matrix3::new(
        tx * x + c,
        tx * y - sz,
        tx * z + sy,
        tx * y + sz,
        ty * y + c,
        ty * z - sx,
        tx * z - sy,
        ty * z + sx,
        tz * z + c,
    )
}

/// Rotation matrix from URDF roll-pitch-yaw: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// A rigid-body spatial inertia about the frame origin, compact form (eq. 2.63).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<T: Num> {
    /// Mass `m` (kg).
    pub mass: T,
    /// First moment `h = m c` (kg m), `c` the centre of mass.
    pub h: Vector3<T>,
    /// Rotational inertia about the frame origin, `Ibar = I_c - m [c]x [c]x` (kg m^2).
    pub ibar: Matrix3<T>,
}

impl<T: Num> Inertia<T> {
    /// The zero inertia (a massless body).
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            h: Vector3::zeros(),
            ibar: Matrix3::zeros(),
        }
    }
    /// From mass, centre of mass `com` and rotational inertia `i_com` about the centre of
    /// mass, all in the body frame (eq. 2.63).
    pub fn from_com(mass: T, com: Vector3<T>, i_com: Matrix3<T>) -> Self {
        let sc = skew(&com);
        Self {
            mass,
            h: com * mass,
            ibar: i_com - sc * sc * mass,
        }
    }
    /// `I m`, the momentum of a motion.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force::new(
            add3(&mat_vec(&self.ibar, &m.w), &cross3(&self.h, &m.v)),
            sub3(&scale3(&m.v, self.mass), &cross3(&self.h, &m.w)),
        )
    }
    /// This inertia, given in child coordinates, expressed in parent coordinates by
    /// `a = parent_M_child`: `^pX_c^* I ^cX_p` (Table 2.5, `X^T I X`), without division.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline)]
    pub fn transformed(&self, a: &Se3<T>) -> Inertia<T> {
        let rh = mat_vec(&a.rot, &self.h);
        let h2 = add3(&rh, &scale3(&a.pos, self.mass));
        let sp = skew(&a.pos);
        let rir = mat_mul_tr(&mat_mul(&a.rot, &self.ibar), &a.rot);
        let ibar = mat_sub(
            &mat_sub(&rir, &mat_mul(&skew(&rh), &sp)),
            &mat_mul(&sp, &skew(&h2)),
        );
        Inertia {
            mass: self.mass,
            h: h2,
            ibar,
        }
    }
    /// The sum of two inertias in the same frame.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline)]
    pub fn add(&self, o: &Inertia<T>) -> Inertia<T> {
        Inertia {
            mass: self.mass + o.mass,
            h: add3(&self.h, &o.h),
            ibar: mat_add(&self.ibar, &o.ibar),
        }
    }
    /// The dense 6x6 matrix `[Ibar [h]x; -[h]x m 1]`.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let mut m = Matrix6::zeros();
        let sh = skew(&self.h);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.ibar);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&sh);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sh));
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        m
    }
}

impl Inertia<f64> {
    /// Cast to another scalar.
    pub fn cast<U: Num>(&self) -> Inertia<U> {
        Inertia {
            mass: U::c(self.mass),
            h: self.h.map(U::c),
            ibar: self.ibar.map(U::c),
        }
    }
    /// Centre of mass (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }
}

/// `R S R^T` for a symmetric `S` (only the upper triangle is computed).
#[inline(always)]
fn rot_sym<T: Num>(r: &Matrix3<T>, s: &Matrix3<T>) -> Matrix3<T> {
    let t = em(&mat_mul(r, s));
    let rc = em(r);
    let mut o = [[T::zero(); 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let e = t[0][i] * rc[0][j] + t[1][i] * rc[1][j] + t[2][i] * rc[2][j];
            o[j][i] = e;
            o[i][j] = e;
        }
    }
    m3(o)
}

/// `[p]x M`, column by column.
#[inline(always)]
pub(crate) fn cross_cols<T: Num>(p: &Vector3<T>, m: &Matrix3<T>) -> Matrix3<T> {
    let m = em(m);
    let mut o = m;
    for (o, m) in o.iter_mut().zip(m) {
        *o = ev(&cross3(p, &v3(m)));
    }
    m3(o)
}

/// A symmetric 6x6 articulated-body inertia `[A B; B^T D]` in 3x3 blocks (ABA, ch. 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArtInertia<T: Num> {
    /// Angular-angular block (symmetric).
    pub a: Matrix3<T>,
    /// Angular-linear block.
    pub b: Matrix3<T>,
    /// Linear-linear block (symmetric).
    pub d: Matrix3<T>,
}

impl<T: Num> ArtInertia<T> {
    /// A rigid-body inertia as an articulated inertia.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline)]
    pub fn from_rigid(i: &Inertia<T>) -> Self {
        let sh = skew(&i.h);
        let (m, z) = (i.mass, T::zero());
        Self {
            a: i.ibar,
            b: sh,
            d: m3([[m, z, z], [z, m, z], [z, z, m]]),
        }
    }
    /// `I m` (a force).
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force::new(
            add3(&mat_vec(&self.a, &m.w), &mat_vec(&self.b, &m.v)),
            add3(&mat_tr_vec(&self.b, &m.w), &mat_vec(&self.d, &m.v)),
        )
    }
    /// `self - u u^T / d` for a force-like 6-vector `u` (the articulated update, eq. 7.xx).
    #[inline(always)]
    pub fn sub_rank1(&self, u: &Force<T>, dinv: T) -> Self {
        let un = scale3(&u.n, dinv);
        let uf = scale3(&u.f, dinv);
        Self {
            a: mat_sub(&self.a, &outer3(&un, &u.n)),
            b: mat_sub(&self.b, &outer3(&un, &u.f)),
            d: mat_sub(&self.d, &outer3(&uf, &u.f)),
        }
    }
    /// `self - u w^T` for force-like 6-vectors `u`, `w` (one term of the symmetric
    /// `U D^-1 U^T` of a joint with several velocities).
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline)]
    pub fn sub_outer(&self, u: &Force<T>, w: &Force<T>) -> Self {
        Self {
            a: mat_sub(&self.a, &outer3(&u.n, &w.n)),
            b: mat_sub(&self.b, &outer3(&u.n, &w.f)),
            d: mat_sub(&self.d, &outer3(&u.f, &w.f)),
        }
    }
    /// This inertia, in child coordinates, in parent coordinates by `a = parent_M_child`:
    /// `^cX_p^T I ^cX_p`, computed blockwise as rotation then translation.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline)]
    pub fn transformed(&self, x: &Se3<T>) -> Self {
        let r = &x.rot;
        let a1 = rot_sym(r, &self.a);
        let b1 = mat_mul_tr(&mat_mul(r, &self.b), r);
        let d1 = rot_sym(r, &self.d);
        let p = &x.pos;
        // T^T [A B; B^T D] T with T = [1 0; -[p] 1]:
        // B' = B + [p] D, A' = A + [p] B^T - B' [p] = A + [p] B^T + ([p] B'^T)^T
        let bpd = mat_add(&b1, &cross_cols(p, &d1));
        let a = mat_add(
            &mat_add(&a1, &cross_cols(p, &mat_tr(&b1))),
            &mat_tr(&cross_cols(p, &mat_tr(&bpd))),
        );
        Self { a, b: bpd, d: d1 }
    }
    /// `self += o`.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &Self) {
        self.a = mat_add(&self.a, &o.a);
        self.b = mat_add(&self.b, &o.b);
        self.d = mat_add(&self.d, &o.d);
    }
    /// The dense 6x6 matrix.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.b.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.d);
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rnd(k: &mut u64) -> f64 {
        *k = k
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*k >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn v3(k: &mut u64) -> Vector3<f64> {
        Vector3::new(rnd(k), rnd(k), rnd(k))
    }
    fn se3(k: &mut u64) -> Se3<f64> {
        Se3::new(rpy(rnd(k), rnd(k), rnd(k)), v3(k))
    }

    #[test]
    fn transforms_match_dense_plucker() {
        let mut k = 7;
        let x = se3(&mut k);
        let m = Motion::new(v3(&mut k), v3(&mut k));
        let f = Force::new(v3(&mut k), v3(&mut k));
        let xm = x.motion_matrix();
        assert!((x.act_motion(&m).to_vector() - xm * m.to_vector()).norm() < 1e-12);
        let back = x.act_inv_motion(&x.act_motion(&m));
        assert!((back.to_vector() - m.to_vector()).norm() < 1e-12);
        // force transform is the inverse transpose of the motion transform
        let xf = xm.try_inverse().unwrap().transpose();
        assert!((x.act_force(&f).to_vector() - xf * f.to_vector()).norm() < 1e-12);
        let back = x.act_inv_force(&x.act_force(&f));
        assert!((back.to_vector() - f.to_vector()).norm() < 1e-12);
        // power is invariant
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-12);
    }

    #[test]
    fn inertia_ops_match_dense() {
        let mut k = 11;
        let i = Inertia::from_com(
            2.5,
            v3(&mut k),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let m = Motion::new(v3(&mut k), v3(&mut k));
        assert!((i.mul_motion(&m).to_vector() - i.to_matrix() * m.to_vector()).norm() < 1e-12);
        let x = se3(&mut k);
        let xinv = x.inverse().motion_matrix(); // ^cX_p
        let dense = xinv.transpose() * i.to_matrix() * xinv;
        assert!((i.transformed(&x).to_matrix() - dense).norm() < 1e-12);
        let a = ArtInertia::from_rigid(&i);
        assert!((a.to_matrix() - i.to_matrix()).norm() < 1e-14);
        assert!((a.transformed(&x).to_matrix() - dense).norm() < 1e-12);
        // cross products: v x* (I v) equals -[v]x^T I v
        let cf = m.cross_force(&i.mul_motion(&m)).to_vector();
        let dense = -m.cross_matrix().transpose() * i.to_matrix() * m.to_vector();
        assert!((cf - dense).norm() < 1e-12);
        let f = i.mul_motion(&m);
        let n = Motion::new(v3(&mut k), v3(&mut k));
        assert!(
            (f.cross_bar_matrix() * n.to_vector() - n.cross_force(&f).to_vector()).norm() < 1e-12
        );
    }

    #[test]
    fn rodrigues_and_rpy() {
        let k = Vector3::new(1.0, 2.0, -0.5).normalize();
        let (s, c) = 0.7f64.sin_cos();
        let r = axis_rotation(&k, s, c);
        let na = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(k), 0.7);
        assert!((r - na.matrix()).norm() < 1e-14);
        let r = rpy(0.1, -0.2, 0.3);
        let na = nalgebra::Rotation3::from_euler_angles(0.1, -0.2, 0.3);
        assert!((r - na.matrix()).norm() < 1e-14);
    }
}
