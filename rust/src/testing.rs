//! Test helpers shared by the unit tests of every model (compiled for tests only).

use crate::integrate::Integrator;
use crate::jacobian::{jacobian_workspace_len, jacobians, Target};
use crate::model::{step, workspace_len, Model};
use crate::scalar::Dual8;

/// The discrete step in `f64`.
pub fn step_f64<M: Model>(
    m: &M,
    integ: Integrator,
    x: &[f64],
    u: &[f64],
    e: &[f64],
    dt: f64,
) -> Vec<f64> {
    let mut out = vec![0.0; m.nx()];
    let mut ws = vec![0.0; workspace_len(m.nx(), m.nu())];
    step(m, integ, x, u, e, dt, &mut out, &mut ws);
    out
}

/// Roll a model forward `steps` times with constant input and no disturbance.
pub fn simulate<M: Model>(
    m: &M,
    integ: Integrator,
    x0: &[f64],
    u: &[f64],
    dt: f64,
    steps: usize,
) -> Vec<f64> {
    let e = vec![0.0; m.ne()];
    let mut x = x0.to_vec();
    for _ in 0..steps {
        x = step_f64(m, integ, &x, u, &e, dt);
    }
    x
}

/// Check the dual-number Jacobians of the step (every integrator) and of the
/// right-hand side against central finite differences, to `tol` relative.
pub fn check_jacobians<M: Model>(m: &M, x: &[f64], u: &[f64], e: &[f64], dt: f64, tol: f64) {
    let (nx, nu, ne) = (m.nx(), m.nu(), m.ne());
    let mut dws = vec![Dual8::from(0.0); jacobian_workspace_len(nx, nu, ne)];
    let targets = [
        Target::Rhs,
        Target::Step(Integrator::Euler),
        Target::Step(Integrator::SemiImplicitEuler),
        Target::Step(Integrator::Heun),
        Target::Step(Integrator::Rk4),
    ];
    for target in targets {
        let f = |x: &[f64], u: &[f64], e: &[f64]| -> Vec<f64> {
            match target {
                Target::Rhs => {
                    let mut o = vec![0.0; nx];
                    m.rhs(x, u, e, &mut o);
                    o
                }
                Target::Step(i) => step_f64(m, i, x, u, e, dt),
            }
        };
        let mut val = vec![0.0; nx];
        let (mut fx, mut fu, mut fe) = (vec![0.0; nx * nx], vec![0.0; nx * nu], vec![0.0; nx * ne]);
        jacobians(
            m, target, x, u, e, dt, &mut val, &mut fx, &mut fu, &mut fe, &mut dws,
        );
        let v0 = f(x, u, e);
        for i in 0..nx {
            assert!(
                (val[i] - v0[i]).abs() <= 1e-12 * (1.0 + v0[i].abs()),
                "{} {target:?}: value",
                m.name()
            );
        }
        let check =
            |which: &str, n: usize, jac: &[f64], perturb: &dyn Fn(usize, f64) -> Vec<f64>| {
                for j in 0..n {
                    let h = 1e-6;
                    let (p, q) = (perturb(j, h), perturb(j, -h));
                    for i in 0..nx {
                        let fd = (p[i] - q[i]) / (2.0 * h);
                        let ad = jac[i * n + j];
                        let scale = 1.0 + fd.abs().max(ad.abs());
                        assert!(
                            (fd - ad).abs() <= tol * scale,
                            "{} {target:?}: d{which}[{i},{j}] dual {ad} vs finite difference {fd}",
                            m.name()
                        );
                    }
                }
            };
        check("x", nx, &fx, &|j, h| {
            let mut xx = x.to_vec();
            xx[j] += h;
            f(&xx, u, e)
        });
        check("u", nu, &fu, &|j, h| {
            let mut uu = u.to_vec();
            uu[j] += h;
            f(x, &uu, e)
        });
        check("e", ne, &fe, &|j, h| {
            let mut ee = e.to_vec();
            ee[j] += h;
            f(x, u, &ee)
        });
    }
}

/// A small deterministic generator of test numbers in `[lo, hi)`.
pub struct Lcg(pub u64);

impl Lcg {
    /// Next number in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// A vector of `n` numbers in `[lo, hi)`.
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// Whether the process's SIMD level runs the lane kernels with fused multiply-adds while
/// the single-row `f64` functions do not ([`crate::simd_dispatch`]): then dispatched lane
/// results equal the rows to rounding, not bit for bit.
pub fn lanes_fused() -> bool {
    crate::simd_dispatch::level() > crate::simd_dispatch::Level::Scalar
        && !cfg!(target_feature = "fma")
}

/// Results `got` of a dispatched lane kernel against the single-row `f64` results `want`:
/// the same bits at the portable level; where the level fuses ([`lanes_fused`]), within
/// `1e-12 max |want|` (relative to the row's largest value).
pub fn assert_rows(got: &[f64], want: &[f64], what: &str) {
    if !lanes_fused() {
        assert_eq!(got, want, "{what}");
        return;
    }
    assert_eq!(got.len(), want.len(), "{what}");
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    for (g, w) in got.iter().zip(want) {
        assert!(
            g == w || (g - w).abs() <= 1e-12 * scale,
            "{what}: {got:?} vs {want:?}"
        );
    }
}
