//! Criterion: one step of each model (RK4 and Euler), and its exact Jacobians.
//!
//!     cargo bench --bench step

use criterion::{criterion_group, criterion_main, Criterion};
use motioncore::integrate::Integrator;
use motioncore::jacobian::{jacobian_workspace_len, jacobians, Target};
use motioncore::model::{step, workspace_len, Model};
use motioncore::models::*;
use motioncore::scalar::Dual8;
use std::hint::black_box;

fn bench_model<M: Model>(c: &mut Criterion, m: &M, x: &[f64], u: &[f64]) {
    let (nx, nu, ne) = (m.nx(), m.nu(), m.ne());
    let e = vec![0.0; ne];
    let mut ws = vec![0.0; workspace_len(nx, nu)];
    let mut out = vec![0.0; nx];
    for integ in [Integrator::Euler, Integrator::Rk4] {
        c.bench_function(&format!("{}/step/{}", m.name(), integ.name()), |b| {
            b.iter(|| {
                step(
                    m,
                    integ,
                    black_box(x),
                    black_box(u),
                    &e,
                    0.01,
                    &mut out,
                    &mut ws,
                );
                black_box(out[0])
            })
        });
    }
    let mut dws = vec![Dual8::from(0.0); jacobian_workspace_len(nx, nu, ne)];
    let (mut fx, mut fu, mut fe) = (vec![0.0; nx * nx], vec![0.0; nx * nu], vec![0.0; nx * ne]);
    c.bench_function(&format!("{}/jacobians/rk4", m.name()), |b| {
        b.iter(|| {
            jacobians(
                m,
                Target::Step(Integrator::Rk4),
                black_box(x),
                black_box(u),
                &e,
                0.01,
                &mut out,
                &mut fx,
                &mut fu,
                &mut fe,
                &mut dws,
            );
            black_box(fx[0])
        })
    });
}

fn models(c: &mut Criterion) {
    bench_model(c, &Unicycle, &[0.1, 0.2, 0.3], &[1.0, 0.3]);
    bench_model(
        c,
        &DiffDrive::with_track(0.033, 0.16).unwrap(),
        &[0.1, 0.2, 0.3],
        &[3.0, 2.0],
    );
    bench_model(
        c,
        &Bicycle::new(2.5).unwrap(),
        &[0.1, 0.2, 0.3],
        &[3.0, 0.2],
    );
    bench_model(
        c,
        &BicycleSteered::new(2.5, Drive::Rear).unwrap(),
        &[0.1, 0.2, 0.3, 0.1],
        &[3.0, 0.2],
    );
    bench_model(
        c,
        &Omni3::new(0.05, 0.2, Omni3::DEFAULT_ANGLES).unwrap(),
        &[0.1, 0.2, 0.3],
        &[1.0, 2.0, 3.0],
    );
    bench_model(
        c,
        &Mecanum::new(0.05, 0.2, 0.2).unwrap(),
        &[0.1, 0.2, 0.3],
        &[1.0, 2.0, 3.0, 4.0],
    );
    bench_model(
        c,
        &Pendulum::new(1.0, 1.0, 9.81, 0.0).unwrap(),
        &[0.1, 0.2],
        &[0.5],
    );
}

criterion_group!(benches, models);
criterion_main!(benches);
