//! The velocity motion model (Thrun, Burgard, Fox, *Probabilistic Robotics*, 2005,
//! section 5.3, tables 5.1 and 5.3).
//!
//! State `[x, y, th]`, control `[v, w]`, step `dt`. The executed controls are
//! `v^ = v + eps_1`, `w^ = w + eps_2`, and a final rotation `g^ = eps_3` is added,
//! with error variances (book form, [`Parameterization::Variance`])
//! `b1^2 = a1 v^2 + a2 w^2`, `b2^2 = a3 v^2 + a4 w^2`, `b3^2 = a5 v^2 + a6 w^2`
//! (or standard deviations `a1 |v| + a2 |w|`, ... in [`Parameterization::LinearStd`]).
//! The robot then moves on the arc
//! `x' = x - v^/w^ sin th + v^/w^ sin(th + w^ dt)`,
//! `y' = y + v^/w^ cos th - v^/w^ cos(th + w^ dt)`, `th' = th + w^ dt + g^ dt`.
//!
//! Implementation notes (each tested):
//! - **Straight-line limit**: the arc is evaluated as
//!   `x' = x + v^ dt sinc(phi/2) cos(th + phi/2)`, `y' = y + v^ dt sinc(phi/2) sin(th + phi/2)`
//!   with `phi = w^ dt` — the same formula, with no division by `w^`, exact for `w^ -> 0`.
//! - **Sampling**: particle `i` draws from its own stream seeded by `(seed, i)`
//!   ([`crate::noise::particle_state`]); normal errors are drawn 8 particles at a time
//!   (Box–Muller on the 8 streams side by side, [`crate::lanes::LaneRng`]), triangular ones
//!   per particle. Results depend on `(seed, i)` only, not on `n`, chunking or threads.
//! - **Angle wrapping**: sampled headings are wrapped into `[-pi, pi)`; the density wraps
//!   heading differences, so it does not depend on the 2 pi representative.
//! - **Backward driving** (`v < 0`) is the same arc driven in reverse; the density's
//!   inversion keeps the sign of `v^` (the book's `v^ = dth/dt r*` loses it).
//! - **Density**: the book's `motion_model_velocity` returns the product of the three
//!   error probabilities at the controls that explain the pose change, which is not a
//!   density over poses. [`VelocityModel::log_density`] divides by the Jacobian
//!   `|det d(x', y', th')/d(v^, w^, g^)| = dt^4 |v^| (1 - cos phi)/phi^2` of the
//!   sampler's map, so it is the density of the sampler's output on `R^2 x S^1` and
//!   integrates to one. The inversion takes the principal branch `|w^ dt| < pi`
//!   (`phi = 2 atan(dy/dx)` in the robot frame; `v^ = sign(dx) |chord| / (dt sinc(phi/2))`,
//!   `g^ = wrap(th' - th - phi) / dt`): samples with `|w^ dt| >= pi` (more than half a
//!   turn in one step) are not represented. At `v^ = 0` (pure rotation) the density over
//!   poses is singular (`+inf` on the set reached).

use crate::batch::Rows;
use crate::batch::{self, work};
use crate::error::{Error, Result};
use crate::noise::particle_rng;
use crate::probabilistic::{check_alphas, sinc, wrap_angle, ErrorDist, Parameterization};
use crate::simd_dispatch::{self, LaneKernel};

/// The velocity motion model with its six alphas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityModel {
    /// `a1..a6`.
    pub alphas: [f64; 6],
    /// Error distribution.
    pub dist: ErrorDist,
    /// How the alphas give the variances.
    pub param: Parameterization,
}

impl VelocityModel {
    /// A model from six alphas (finite, `>= 0`).
    pub fn new(alphas: &[f64], dist: ErrorDist, param: Parameterization) -> Result<Self> {
        check_alphas(alphas, 6)?;
        Ok(Self {
            alphas: std::array::from_fn(|i| alphas[i]),
            dist,
            param,
        })
    }

    /// The three error variances for the control `[v, w]`.
    #[inline(always)]
    pub fn variances(&self, v: f64, w: f64) -> [f64; 3] {
        let a = &self.alphas;
        [
            self.param.var(a[0], a[1], v, w),
            self.param.var(a[2], a[3], v, w),
            self.param.var(a[4], a[5], v, w),
        ]
    }

    /// The pose after executing `[v^, w^, g^]` from `x` over `dt`.
    #[inline(always)]
    pub fn apply(x: &[f64], vh: f64, wh: f64, gh: f64, dt: f64, out: &mut [f64]) {
        let phi = wh * dt;
        let half = 0.5 * phi;
        let m = vh * dt * sinc(half);
        let (s, c) = (x[2] + half).sin_cos();
        out[0] = x[0] + m * c;
        out[1] = x[1] + m * s;
        out[2] = wrap_angle(x[2] + phi + gh * dt);
    }

    /// One draw (`sample_motion_model_velocity`, table 5.3).
    #[inline(always)]
    pub fn sample_one(
        &self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        rng: &mut crate::noise::ParticleRng,
        out: &mut [f64],
    ) {
        let (v, w) = (u[0], u[1]);
        let var = self.variances(v, w);
        let vh = v + self.dist.sample(var[0], rng);
        let wh = w + self.dist.sample(var[1], rng);
        let gh = self.dist.sample(var[2], rng);
        Self::apply(x, vh, wh, gh, dt, out);
    }

    /// The controls `[v^, w^, g^]` that take `x` to `x_next` over `dt` (principal branch;
    /// see the module docs) and `ln |det|` of the Jacobian of [`VelocityModel::apply`].
    #[inline(always)]
    pub fn invert(x_next: &[f64], x: &[f64], dt: f64) -> ([f64; 3], f64) {
        let (s, c) = crate::fastmath::sin_cos(x[2]);
        let (vh, phi, sc) = Self::invert_sc(x_next, x, s, c, dt);
        let gh = wrap_angle(x_next[2] - x[2] - phi) / dt;
        let logdet = (vh.abs() * sc * sc).ln() + (0.5 * dt.powi(4)).ln();
        ([vh, phi / dt, gh], logdet)
    }

    /// `(v^, phi = w^ dt, sinc(phi / 2))` from the pose change, given `sin th, cos th`:
    /// `phi / 2 = atan(dy / dx)` in the robot frame, `sin(phi / 2) = sign(dx) dy / chord`,
    /// `v^ = sign(dx) chord / (dt sinc(phi / 2))` (one `atan`, one `sqrt`).
    #[inline(always)]
    fn invert_sc(x_next: &[f64], x: &[f64], s: f64, c: f64, dt: f64) -> (f64, f64, f64) {
        let (dxw, dyw) = (x_next[0] - x[0], x_next[1] - x[1]);
        let dx = c * dxw + s * dyw;
        let dy = -s * dxw + c * dyw;
        if dx == 0.0 && dy == 0.0 {
            return (0.0, 0.0, 1.0);
        }
        let half = (dy / dx).atan();
        let chord = (dx * dx + dy * dy).sqrt();
        let sgn = if dx.is_sign_negative() { -1.0 } else { 1.0 };
        let sc = if half.abs() < 1e-4 {
            let h2 = half * half;
            1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)
        } else {
            sgn * dy / chord / half
        };
        (sgn * chord / (dt * sc), 2.0 * half, sc)
    }

    /// `ln p(x_next | x, u)` over `dt` (see the module docs).
    #[inline(always)]
    pub fn log_density_one(&self, x_next: &[f64], x: &[f64], u: &[f64], dt: f64) -> f64 {
        let k = Consts::new(self, u, dt);
        let (s, c) = crate::fastmath::sin_cos(x[2]);
        self.log_density_with(&k, x_next, x, s, c, dt)
    }

    #[inline(always)]
    fn log_density_with(
        &self,
        k: &Consts,
        x_next: &[f64],
        x: &[f64],
        s: f64,
        c: f64,
        dt: f64,
    ) -> f64 {
        let (vh, phi, sc) = Self::invert_sc(x_next, x, s, c, dt);
        let gh = wrap_fast(x_next[2] - x[2] - phi) / dt;
        let logdet = (vh.abs() * sc * sc).ln() + k.log_half_dt4;
        let e = [vh - k.u[0], phi / dt - k.u[1], gh];
        let mut lp = -logdet;
        match self.dist {
            ErrorDist::Normal if k.regular => {
                for i in 0..3 {
                    lp -= e[i] * e[i] * k.half_inv_var[i] + k.log_norm[i];
                }
            }
            d => {
                for i in 0..3 {
                    lp += d.log_prob(e[i], k.var[i]);
                }
            }
        }
        lp
    }

    /// The book's `motion_model_velocity` value: the product of the three error
    /// probabilities (not a density over poses; see the module docs), as a logarithm.
    pub fn log_control_likelihood_one(&self, x_next: &[f64], x: &[f64], u: &[f64], dt: f64) -> f64 {
        self.log_density_one(x_next, x, u, dt) + Self::invert(x_next, x, dt).1
    }

    /// `n` draws into `out` (`n x 3`); `x` and `u` shared or per particle. Particle `i`
    /// draws from `particle_rng(seed, i)`.
    pub fn sample(
        &self,
        x: Rows,
        u: Rows,
        n: usize,
        dt: f64,
        seed: u64,
        out: &mut [f64],
    ) -> Result<()> {
        check_args(&x, &u, n, dt, out.len(), 3 * n)?;
        if self.dist == ErrorDist::Normal {
            self.sample_lanes(x, u, n, dt, seed, out)?;
            return crate::validate::check_result("sample", out);
        }
        let run = |(i, o): (usize, &mut [f64])| {
            let mut rng = particle_rng(seed, i as u64);
            self.sample_one(x.row(i, 3), u.row(i, 2), dt, &mut rng, o);
        };
        batch::for_each_row_plain(&work::SAMPLE, n, out, 3, |i, o| {
            run((i, o));
            Ok(())
        })?;
        crate::validate::check_result("sample", out)
    }

    /// The normal-error sampler on 8 particles at a time: Box–Muller normals from the 8
    /// streams `particle_state(seed, i)` side by side ([`crate::noise::lane_rng`]), and
    /// the arc in vector arithmetic. Particle `i`'s draw depends on `(seed, i)` alone.
    fn sample_lanes(
        &self,
        x: Rows,
        u: Rows,
        n: usize,
        dt: f64,
        seed: u64,
        out: &mut [f64],
    ) -> Result<()> {
        use crate::lanes::LANES;
        let shared_th = match x {
            Rows::Shared(r) => Some(crate::fastmath::sin_cos(r[2])),
            Rows::PerRow(_) => None,
        };
        let shared_sd = match u {
            Rows::Shared(r) => Some(self.variances(r[0], r[1]).map(f64::sqrt)),
            Rows::PerRow(_) => None,
        };
        // SIMD dispatch: each group of 8 particles runs with the CPU's widest vector
        // instructions (the kernel is inlined into `simd_dispatch::run_lanes`'s variants).
        let run = |(ch, o): (usize, &mut [f64])| {
            simd_dispatch::run_lanes(SampleGroup {
                model: self,
                x,
                u,
                dt,
                seed,
                shared_th,
                shared_sd,
                first: ch * LANES,
                out: o,
            })
        };
        // Groups of LANES particles start at multiples of LANES (the driver's tasks hold
        // whole groups): group `k0 / LANES` draws from the streams of `k0 .. k0 + 8`.
        batch::for_each_group_plain(&work::SAMPLE, n, out, 3, LANES, |k0, o| {
            run((k0 / LANES, o));
            Ok(())
        })
    }

    /// The normal-error density with a shared control on 8 particles at a time (the same
    /// arithmetic as [`VelocityModel::log_density_one`], with the logarithm in lanes).
    #[allow(clippy::too_many_arguments)]
    fn log_density_lanes(
        &self,
        k: &Consts,
        x_next: Rows,
        x: Rows,
        shared_x: Option<(f64, f64)>,
        n: usize,
        dt: f64,
        out: &mut [f64],
    ) -> Result<()> {
        use crate::lanes::LANES;
        // SIMD dispatch, as in `sample_lanes`.
        let run = |(ch, o): (usize, &mut [f64])| {
            simd_dispatch::run_lanes(DensityGroup {
                k,
                x_next,
                x,
                shared_x,
                dt,
                first: ch * LANES,
                out: o,
            })
        };
        batch::for_each_group_plain(&work::SAMPLE, n, out, 1, LANES, |k0, o| {
            run((k0 / LANES, o));
            Ok(())
        })
    }

    /// `out[i] = ln p(x_next_i | x_i, u_i)` for `n` particles (each shared or per
    /// particle). `control_only` gives the book's value instead (see
    /// [`VelocityModel::log_control_likelihood_one`]).
    #[allow(clippy::too_many_arguments)]
    pub fn log_density(
        &self,
        x_next: Rows,
        x: Rows,
        u: Rows,
        n: usize,
        dt: f64,
        control_only: bool,
        out: &mut [f64],
    ) -> Result<()> {
        check_args(&x, &u, n, dt, out.len(), n)?;
        x_next.check_len("x_next", n, 3)?;
        let shared_u = match u {
            Rows::Shared(r) => Some(Consts::new(self, r, dt)),
            Rows::PerRow(_) => None,
        };
        let shared_x = match x {
            Rows::Shared(r) => Some(crate::fastmath::sin_cos(r[2])),
            Rows::PerRow(_) => None,
        };
        if let (false, ErrorDist::Normal, Some(k)) = (control_only, self.dist, &shared_u) {
            if k.regular {
                self.log_density_lanes(k, x_next, x, shared_x, n, dt, out)?;
                return crate::validate::check_log_density("x_next", out);
            }
        }
        let run = |(i, o): (usize, &mut f64)| {
            let (a, b, c) = (x_next.row(i, 3), x.row(i, 3), u.row(i, 2));
            *o = if control_only {
                self.log_control_likelihood_one(a, b, c, dt)
            } else {
                let k = match &shared_u {
                    Some(k) => *k,
                    None => Consts::new(self, c, dt),
                };
                let (s, co) = shared_x.unwrap_or_else(|| crate::fastmath::sin_cos(b[2]));
                self.log_density_with(&k, a, b, s, co, dt)
            };
        };
        batch::for_each_row_plain(&work::SAMPLE, n, out, 1, |i, o| {
            run((i, &mut o[0]));
            Ok(())
        })?;
        crate::validate::check_log_density("x_next", out)
    }
}

/// One group of up to 8 particles of [`VelocityModel::sample_lanes`] (its lane kernel):
/// `shared_th` is `(sin, cos)` of a heading shared by every particle, `shared_sd` the
/// standard deviations of a shared control.
struct SampleGroup<'a> {
    model: &'a VelocityModel,
    x: Rows<'a>,
    u: Rows<'a>,
    dt: f64,
    seed: u64,
    shared_th: Option<(f64, f64)>,
    shared_sd: Option<[f64; 3]>,
    first: usize,
    out: &'a mut [f64],
}

impl LaneKernel for SampleGroup<'_> {
    type Output = ();
    #[inline(always)]
    fn run<const F: bool>(self) {
        use crate::lanes::{sin_cos, F64x8};
        let SampleGroup {
            model,
            x,
            u,
            dt,
            seed,
            shared_th,
            shared_sd,
            first,
            out: o,
        } = self;
        let (a, param) = (model.alphas, model.param);
        let np = o.len() / 3;
        let mut rng = crate::noise::lane_rng(seed, first as u64);
        let p_of = |l: usize| first + l.min(np - 1);
        let gather = |rows: &Rows, len: usize, k: usize| -> F64x8<F> {
            match *rows {
                Rows::Shared(r) => F64x8::splat(r[k]),
                Rows::PerRow(_) => F64x8(std::array::from_fn(|l| rows.row(p_of(l), len)[k])),
            }
        };
        let (x0, x1, x2) = (gather(&x, 3, 0), gather(&x, 3, 1), gather(&x, 3, 2));
        let (v, w) = (gather(&u, 2, 0), gather(&u, 2, 1));
        let (b0, b1, b2) = match shared_sd {
            Some(b) => (F64x8::splat(b[0]), F64x8::splat(b[1]), F64x8::splat(b[2])),
            None => {
                let sd = |p: f64, q: f64| -> F64x8<F> {
                    F64x8(std::array::from_fn(|l| {
                        param.var(p, q, v.0[l], w.0[l]).sqrt()
                    }))
                };
                (sd(a[0], a[1]), sd(a[2], a[3]), sd(a[4], a[5]))
            }
        };
        let (n0, n1, n2) = (rng.normal(), rng.normal(), rng.normal());
        let vh = v + b0 * n0;
        let wh = w + b1 * n1;
        let gh = b2 * n2;
        let dtv = F64x8::splat(dt);
        let phi = wh * dtv;
        let half = phi * F64x8::splat(0.5);
        let (sh, ch) = sin_cos(half);
        let sc = F64x8(std::array::from_fn(|l| {
            let h = half.0[l];
            if h.abs() < 1e-4 {
                let h2 = h * h;
                1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)
            } else {
                sh.0[l] / h
            }
        }));
        let m = vh * dtv * sc;
        // sin/cos(th + phi/2) by the addition formulas when th is shared.
        let (s, c) = match shared_th {
            Some((s0, c0)) => {
                let (s0, c0) = (F64x8::splat(s0), F64x8::splat(c0));
                (s0 * ch + c0 * sh, c0 * ch - s0 * sh)
            }
            None => sin_cos(x2 + half),
        };
        let ox = x0 + m * c;
        let oy = x1 + m * s;
        let th = x2 + phi + gh * dtv;
        for p in 0..np {
            o[3 * p] = ox.0[p];
            o[3 * p + 1] = oy.0[p];
            o[3 * p + 2] = wrap_fast(th.0[p]);
        }
    }
}

/// One group of up to 8 particles of [`VelocityModel::log_density_lanes`] (its lane
/// kernel).
struct DensityGroup<'a> {
    k: &'a Consts,
    x_next: Rows<'a>,
    x: Rows<'a>,
    shared_x: Option<(f64, f64)>,
    dt: f64,
    first: usize,
    out: &'a mut [f64],
}

impl LaneKernel for DensityGroup<'_> {
    type Output = ();
    #[inline(always)]
    fn run<const F: bool>(self) {
        use crate::lanes::{ln, F64x8, LANES};
        let DensityGroup {
            k,
            x_next,
            x,
            shared_x,
            dt,
            first,
            out: o,
        } = self;
        let mut arg = [1.0; LANES];
        let mut rest = [0.0; LANES];
        for l in 0..o.len() {
            let i = first + l;
            let (a, b) = (x_next.row(i, 3), x.row(i, 3));
            let (s, c) = shared_x.unwrap_or_else(|| crate::fastmath::sin_cos(b[2]));
            let (vh, phi, sc) = VelocityModel::invert_sc(a, b, s, c, dt);
            let gh = wrap_fast(a[2] - b[2] - phi) / dt;
            let e = [vh - k.u[0], phi / dt - k.u[1], gh];
            let mut lp = -k.log_half_dt4;
            for j in 0..3 {
                lp -= e[j] * e[j] * k.half_inv_var[j] + k.log_norm[j];
            }
            rest[l] = lp;
            arg[l] = vh.abs() * sc * sc;
        }
        let lg = ln(F64x8::<F>(arg)).0;
        for (l, ol) in o.iter_mut().enumerate() {
            let a = arg[l];
            let lv = if a.is_normal() && a > 0.0 {
                lg[l]
            } else {
                a.ln()
            };
            *ol = rest[l] - lv;
        }
    }
}

/// Per-control constants of the density.
#[derive(Clone, Copy, Debug)]
struct Consts {
    u: [f64; 2],
    var: [f64; 3],
    half_inv_var: [f64; 3],
    log_norm: [f64; 3],
    log_half_dt4: f64,
    /// Every variance is positive.
    regular: bool,
}

impl Consts {
    #[inline(always)]
    fn new(m: &VelocityModel, u: &[f64], dt: f64) -> Self {
        let var = m.variances(u[0], u[1]);
        Self {
            u: [u[0], u[1]],
            var,
            half_inv_var: var.map(|v| 0.5 / v),
            log_norm: var.map(|v| 0.5 * (2.0 * std::f64::consts::PI * v).ln()),
            log_half_dt4: (0.5 * dt.powi(4)).ln(),
            regular: var.iter().all(|v| *v > 0.0),
        }
    }
}

/// [`wrap_angle`] without the remainder for angles within one turn of the range.
#[inline(always)]
fn wrap_fast(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a >= PI {
        if a < PI + TAU {
            return a - TAU;
        }
    } else if a < -PI {
        if a >= -PI - TAU {
            return a + TAU;
        }
    } else {
        return a;
    }
    wrap_angle(a)
}

fn check_args(x: &Rows, u: &Rows, n: usize, dt: f64, got: usize, want: usize) -> Result<()> {
    crate::error::check_positive("dt", dt)?;
    x.check_len("x", n, 3)?;
    u.check_len("u", n, 2)?;
    if got != want {
        return Err(Error::shape(
            "out",
            format!("{want} values"),
            format!("{got}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apply_matches_the_book_and_the_straight_line() {
        let x = [1.0, -2.0, 0.7];
        let (v, w, g, dt) = (1.3, 0.4, 0.05, 0.5);
        let mut o = [0.0; 3];
        VelocityModel::apply(&x, v, w, g, dt, &mut o);
        let r = v / w;
        let bx = x[0] - r * x[2].sin() + r * (x[2] + w * dt).sin();
        let by = x[1] + r * x[2].cos() - r * (x[2] + w * dt).cos();
        assert!((o[0] - bx).abs() < 1e-14 && (o[1] - by).abs() < 1e-14);
        assert!((o[2] - (x[2] + w * dt + g * dt)).abs() < 1e-15);
        // w -> 0: the straight line, continuously.
        VelocityModel::apply(&x, v, 0.0, 0.0, dt, &mut o);
        assert_eq!(o[0], x[0] + v * dt * x[2].cos());
        VelocityModel::apply(&x, v, 1e-9, 0.0, dt, &mut o);
        assert!((o[1] - (x[1] + v * dt * x[2].sin())).abs() < 1e-9);
    }

    #[test]
    fn invert_recovers_controls_forward_backward_and_straight() {
        let x = [0.3, 0.1, 3.0];
        for &(v, w, g) in &[
            (1.0, 0.5, 0.1),
            (-0.8, 0.9, -0.2),
            (0.7, 0.0, 0.0),
            (-1.2, -1.5, 0.3),
        ] {
            let mut o = [0.0; 3];
            VelocityModel::apply(&x, v, w, g, 0.4, &mut o);
            let ([vh, wh, gh], _) = VelocityModel::invert(&o, &x, 0.4);
            assert!((vh - v).abs() < 1e-12, "{vh} {v}");
            assert!((wh - w).abs() < 1e-12, "{wh} {w}");
            assert!((gh - g).abs() < 1e-12, "{gh} {g}");
        }
    }

    #[test]
    fn log_det_matches_finite_differences() {
        let x = [0.0, 0.0, 0.4];
        let (v, w, g, dt) = (0.9, 0.7, 0.0, 0.3);
        let f = |p: [f64; 3]| {
            let mut o = [0.0; 3];
            VelocityModel::apply(&x, p[0], p[1], p[2], dt, &mut o);
            o
        };
        let h = 1e-6;
        let mut j = [[0.0; 3]; 3];
        for k in 0..3 {
            let mut a = [v, w, g];
            let mut b = a;
            a[k] += h;
            b[k] -= h;
            let (fa, fb) = (f(a), f(b));
            for r in 0..3 {
                j[r][k] = (fa[r] - fb[r]) / (2.0 * h);
            }
        }
        let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
            - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
            + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
        let (_, logdet) = VelocityModel::invert(&f([v, w, g]), &x, dt);
        assert!(
            (det.abs().ln() - logdet).abs() < 1e-6,
            "{} {logdet}",
            det.abs().ln()
        );
    }

    #[test]
    fn batched_lane_paths_equal_the_scalar_ones() {
        let m = VelocityModel::new(
            &[0.02, 0.01, 0.01, 0.02, 0.01, 0.01],
            ErrorDist::Normal,
            Parameterization::Variance,
        )
        .unwrap();
        let (x, u, dt, n) = ([0.5, -0.2, 0.3], [1.0, 0.5], 0.1, 37);
        let mut s = vec![0.0; 3 * n];
        m.sample(Rows::Shared(&x), Rows::Shared(&u), n, dt, 9, &mut s)
            .unwrap();
        let mut s2 = vec![0.0; 3 * 10];
        m.sample(Rows::Shared(&x), Rows::Shared(&u), 10, dt, 9, &mut s2)
            .unwrap();
        assert_eq!(&s[..30], &s2[..]);
        let mut ld = vec![0.0; n];
        m.log_density(
            Rows::PerRow(&s),
            Rows::Shared(&x),
            Rows::Shared(&u),
            n,
            dt,
            false,
            &mut ld,
        )
        .unwrap();
        for i in 0..n {
            let want = m.log_density_one(&s[3 * i..3 * i + 3], &x, &u, dt);
            assert!(
                (ld[i] - want).abs() < 1e-12 * want.abs().max(1.0),
                "{i}: {} {want}",
                ld[i]
            );
        }
    }
}
