//! A robot as a motion model from Rust alone: 1,000 noisy rollouts of an arm tracking a
//! joint reference by computed torque, in parallel, then the exact Jacobians of one step.
//!
//! ```text
//! cargo run --release --example robot_rollout                  # the shipped 2-link arm
//! cargo run --release --example robot_rollout -- robot.urdf    # any fixed-base URDF
//! ```

use motioncore::jacobian::step_jacobians;
use motioncore::multibody::motion_model::{Controller, RobotDynamics};
use motioncore::multibody::urdf;
use motioncore::noise::Gaussian;
use motioncore::rollout::{rollout, RolloutArgs, Rows};
use motioncore::{Integrator, Model};
use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/two_link.urdf").to_string()
    });
    let tree = Arc::new(urdf::from_urdf_file(&path)?);
    let nv = tree.nv();
    // u = [q_ref, v_ref, a_ref]: tau = RNEA(q, v, a_ref + kd (v_ref - v) + kp (q_ref - q))
    let controller = Controller::ComputedTorque {
        kp: vec![100.0; nv],
        kd: vec![20.0; nv],
    };
    let model = RobotDynamics::new(tree, vec![0.05; nv], vec![0.01; nv], controller)?;
    let (n, steps, dt) = (1000, 1000, 1e-3);
    // a reference at rest at q = 0.5 rad (or m) on every joint
    let row: Vec<f64> = [vec![0.5; nv], vec![0.0; nv], vec![0.0; nv]].concat();
    let inputs: Vec<f64> = (0..steps).flat_map(|_| row.iter().copied()).collect();
    // torque noise e ~ N(0, 0.01 I) (N m), drawn per particle and step
    let mut cov = vec![0.0; nv * nv];
    for i in 0..nv {
        cov[i * nv + i] = 0.01;
    }
    let noise = Gaussian::new("disturbance", &cov, nv)?;
    let x0 = vec![0.0; model.nx()];
    let mut out = vec![0.0; n * (steps + 1) * model.nx()];
    let args = RolloutArgs {
        x0: Rows::Shared(&x0),
        inputs: Rows::Shared(&inputs),
        n,
        steps,
        dt,
        additive: None,
        disturbance: Some(&noise),
        seed: 1,
        first_particle: 0,
    };
    let t0 = std::time::Instant::now();
    rollout(&model, Integrator::Rk4, &args, &mut out)?;
    let el = t0.elapsed().as_secs_f64();
    let nx = model.nx();
    let mean_q0: f64 = (0..n)
        .map(|i| out[(i * (steps + 1) + steps) * nx])
        .sum::<f64>()
        / n as f64;
    println!(
        "{n} x {steps} RK4 steps in {el:.3} s ({:.2} us per step); mean final q[0] = {mean_q0:.4}",
        el * 1e6 / (n * steps) as f64
    );
    let j = step_jacobians(&model, Integrator::Rk4, &x0, &row, &vec![0.0; nv], dt)?;
    println!("F_x of one step ({nx} x {nx}):\n{:.6}", j.fx);
    Ok(())
}
