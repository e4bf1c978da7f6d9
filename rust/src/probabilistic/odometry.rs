//! The odometry motion model (Thrun, Burgard, Fox, *Probabilistic Robotics*, 2005,
//! section 5.4, tables 5.5 and 5.6).
//!
//! The relative motion between two odometry poses `xb = [xb, yb, thb]` and
//! `xb' = [xb', yb', thb']` is decomposed into a rotation, a translation and a rotation:
//! `d_rot1 = atan2(yb' - yb, xb' - xb) - thb`, `d_trans = |xb' - xb|`,
//! `d_rot2 = thb' - thb - d_rot1` ([`decompose`]; angles wrapped into `[-pi, pi)`, and
//! `d_rot1 = 0` for a pure rotation, `d_trans = 0`). Applied to a pose `x` it gives
//! `x' = x + d_trans cos(th + d_rot1)`, `y' = y + d_trans sin(th + d_rot1)`,
//! `th' = th + d_rot1 + d_rot2` — exact: from `x = xb` it reproduces `xb'`.
//!
//! Noise: `d^_rot1 = d_rot1 - eps(a1 d_rot1^2 + a2 d_trans^2)`,
//! `d^_trans = d_trans - eps(a3 d_trans^2 + a4 (d_rot1^2 + d_rot2^2))`,
//! `d^_rot2 = d_rot2 - eps(a1 d_rot2^2 + a2 d_trans^2)` (book form; the linear
//! standard-deviation form uses `sd = a1 |d_rot1| + a2 d_trans`, ...).
//!
//! - **Backward driving**: driving backwards makes `d_rot1` and `d_rot2` close to `pi`,
//!   which in the book's variances would mean huge rotation noise. As in ROS AMCL, the
//!   rotation magnitudes entering the *variances* are `min(|d_rot|, pi - |d_rot|)`; the
//!   geometry is unchanged. (The variances depend on the odometry only, so sampler and
//!   density stay consistent.)
//! - **Density**: the book's `motion_model_odometry` is the product of the three error
//!   probabilities. [`OdometryModel::log_density`] is the density of the sampler's output
//!   over `(x', y', th')`: the map `(r1, t, r2) -> pose` has `|det| = |t|` and two
//!   preimages, `(r1, t, r2)` and `(r1 + pi, -t, r2 - pi)` (a negative sampled
//!   translation is a backward move), so
//!   `p = [q(r1, t, r2) + q(r1 + pi, -t, r2 - pi)] / t` with `t = |x' - x|`. Angle errors
//!   are wrapped into `[-pi, pi)` (exact while the error mass beyond `pi` is negligible).

use crate::batch::Rows;
use crate::batch::{self, work};
use crate::error::{Error, Result};
use crate::noise::particle_rng;
use crate::probabilistic::{check_alphas, log_add_exp, wrap_angle, ErrorDist, Parameterization};
use std::f64::consts::PI;

/// `[d_rot1, d_trans, d_rot2]` from two odometry poses (see the module docs).
#[inline(always)]
pub fn decompose(prev: &[f64], now: &[f64]) -> [f64; 3] {
    let (dx, dy) = (now[0] - prev[0], now[1] - prev[1]);
    let t = dx.hypot(dy);
    let r1 = if t == 0.0 {
        0.0
    } else {
        wrap_angle(dy.atan2(dx) - prev[2])
    };
    let r2 = wrap_angle(now[2] - prev[2] - r1);
    [r1, t, r2]
}

/// The odometry motion model with its four alphas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryModel {
    /// `a1..a4`.
    pub alphas: [f64; 4],
    /// Error distribution.
    pub dist: ErrorDist,
    /// How the alphas give the variances.
    pub param: Parameterization,
}

#[inline(always)]
fn rot_mag(r: f64) -> f64 {
    let a = r.abs();
    a.min(PI - a)
}

impl OdometryModel {
    /// A model from four alphas (finite, `>= 0`).
    pub fn new(alphas: &[f64], dist: ErrorDist, param: Parameterization) -> Result<Self> {
        check_alphas(alphas, 4)?;
        Ok(Self {
            alphas: std::array::from_fn(|i| alphas[i]),
            dist,
            param,
        })
    }

    /// The error variances of `[d_rot1, d_trans, d_rot2]`.
    #[inline(always)]
    pub fn variances(&self, d: &[f64; 3]) -> [f64; 3] {
        let a = &self.alphas;
        let (r1, t, r2) = (rot_mag(d[0]), d[1], rot_mag(d[2]));
        [
            self.param.var(a[0], a[1], r1, t),
            self.param.var(a[2], a[3], t, (r1 * r1 + r2 * r2).sqrt()),
            self.param.var(a[0], a[1], r2, t),
        ]
    }

    /// Apply `[r1, t, r2]` to `x`.
    #[inline(always)]
    pub fn apply(x: &[f64], d: &[f64; 3], out: &mut [f64]) {
        let (s, c) = (x[2] + d[0]).sin_cos();
        out[0] = x[0] + d[1] * c;
        out[1] = x[1] + d[1] * s;
        out[2] = wrap_angle(x[2] + d[0] + d[2]);
    }

    /// One draw (`sample_motion_model_odometry`, table 5.6).
    #[inline(always)]
    pub fn sample_one(
        &self,
        x: &[f64],
        prev: &[f64],
        now: &[f64],
        rng: &mut crate::noise::ParticleRng,
        out: &mut [f64],
    ) {
        let d = decompose(prev, now);
        let var = self.variances(&d);
        let dh = [
            d[0] - self.dist.sample(var[0], rng),
            d[1] - self.dist.sample(var[1], rng),
            d[2] - self.dist.sample(var[2], rng),
        ];
        Self::apply(x, &dh, out);
    }

    /// `ln p(x_next | x, odom_prev, odom_now)` (see the module docs).
    #[inline(always)]
    pub fn log_density_one(&self, x_next: &[f64], x: &[f64], prev: &[f64], now: &[f64]) -> f64 {
        let d = decompose(prev, now);
        let var = self.variances(&d);
        let (dx, dy) = (x_next[0] - x[0], x_next[1] - x[1]);
        let t = dx.hypot(dy);
        let r1 = if t == 0.0 { 0.0 } else { dy.atan2(dx) - x[2] };
        let r2 = x_next[2] - x[2] - r1;
        let q = |r1h: f64, th: f64, r2h: f64| {
            self.dist.log_prob(wrap_angle(d[0] - r1h), var[0])
                + self.dist.log_prob(d[1] - th, var[1])
                + self.dist.log_prob(wrap_angle(d[2] - r2h), var[2])
        };
        log_add_exp(q(r1, t, r2), q(r1 + PI, -t, r2 - PI)) - t.ln()
    }

    /// The book's `motion_model_odometry` value (product of the three error
    /// probabilities at the forward decomposition), as a logarithm.
    pub fn log_control_likelihood_one(
        &self,
        x_next: &[f64],
        x: &[f64],
        prev: &[f64],
        now: &[f64],
    ) -> f64 {
        let d = decompose(prev, now);
        let var = self.variances(&d);
        let dh = decompose(x, x_next);
        self.dist.log_prob(wrap_angle(d[0] - dh[0]), var[0])
            + self.dist.log_prob(d[1] - dh[1], var[1])
            + self.dist.log_prob(wrap_angle(d[2] - dh[2]), var[2])
    }

    /// `n` draws into `out` (`n x 3`); `x`, `prev`, `now` shared or per particle.
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &self,
        x: Rows,
        prev: Rows,
        now: Rows,
        n: usize,
        seed: u64,
        out: &mut [f64],
    ) -> Result<()> {
        check_args(&x, &prev, &now, n, out.len(), 3 * n)?;
        let run = |(i, o): (usize, &mut [f64])| {
            let mut rng = particle_rng(seed, i as u64);
            self.sample_one(x.row(i, 3), prev.row(i, 3), now.row(i, 3), &mut rng, o);
        };
        batch::for_each_row_plain(&work::SAMPLE, n, out, 3, |i, o| {
            run((i, o));
            Ok(())
        })?;
        crate::validate::check_result("sample", out)
    }

    /// `out[i] = ln p(x_next_i | x_i, prev_i, now_i)`; `control_only` gives the book's
    /// value.
    #[allow(clippy::too_many_arguments)]
    pub fn log_density(
        &self,
        x_next: Rows,
        x: Rows,
        prev: Rows,
        now: Rows,
        n: usize,
        control_only: bool,
        out: &mut [f64],
    ) -> Result<()> {
        check_args(&x, &prev, &now, n, out.len(), n)?;
        x_next.check_len("x_next", n, 3)?;
        let run = |(i, o): (usize, &mut f64)| {
            let a = (x_next.row(i, 3), x.row(i, 3), prev.row(i, 3), now.row(i, 3));
            *o = if control_only {
                self.log_control_likelihood_one(a.0, a.1, a.2, a.3)
            } else {
                self.log_density_one(a.0, a.1, a.2, a.3)
            };
        };
        batch::for_each_row_plain(&work::SAMPLE, n, out, 1, |i, o| {
            run((i, &mut o[0]));
            Ok(())
        })?;
        crate::validate::check_log_density("x_next", out)
    }
}

/// [`decompose`] of `n` motions (`prev`, `now` shared or per row) into `out` (`n x 3`),
/// checked: lengths and finite values.
pub fn decompose_rows(prev: Rows, now: Rows, n: usize, out: &mut [f64]) -> Result<()> {
    prev.check_len("odom_prev", n, 3)?;
    now.check_len("odom_now", n, 3)?;
    if out.len() != 3 * n {
        return Err(Error::shape(
            "out",
            format!("{} values", 3 * n),
            format!("{}", out.len()),
        ));
    }
    for (i, c) in out.chunks_exact_mut(3).enumerate() {
        c.copy_from_slice(&decompose(prev.row(i, 3), now.row(i, 3)));
    }
    Ok(())
}

fn check_args(x: &Rows, prev: &Rows, now: &Rows, n: usize, got: usize, want: usize) -> Result<()> {
    x.check_len("x", n, 3)?;
    prev.check_len("odom_prev", n, 3)?;
    now.check_len("odom_now", n, 3)?;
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
    fn decomposition_is_exact_on_noise_free_input() {
        let prev = [1.0, 2.0, 0.3];
        let now = [1.5, 1.7, -2.9];
        let d = decompose(&prev, &now);
        let mut o = [0.0; 3];
        OdometryModel::apply(&prev, &d, &mut o);
        assert!((o[0] - now[0]).abs() < 1e-14 && (o[1] - now[1]).abs() < 1e-14);
        assert!(wrap_angle(o[2] - now[2]).abs() < 1e-14);
        let m =
            OdometryModel::new(&[0.0; 4], ErrorDist::Normal, Parameterization::Variance).unwrap();
        let mut rng = particle_rng(1, 0);
        let x = [-3.0, 0.5, 1.0];
        let mut s = [0.0; 3];
        m.sample_one(&x, &prev, &now, &mut rng, &mut s);
        OdometryModel::apply(&x, &d, &mut o);
        assert_eq!(s, o);
    }

    #[test]
    fn negative_alpha_rejected() {
        let e = OdometryModel::new(
            &[0.1, -0.1, 0.0, 0.0],
            ErrorDist::Normal,
            Parameterization::Variance,
        );
        assert!(e.unwrap_err().to_string().contains("a2 = -0.1"));
    }
}
