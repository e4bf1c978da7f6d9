//! Load a URDF and run inverse dynamics (RNEA), forward dynamics (ABA) and the mass
//! matrix (CRBA) from Rust alone.
//!
//! ```text
//! cargo run --example urdf_rnea                    # the shipped 2-link arm
//! cargo run --example urdf_rnea -- path/to/robot.urdf
//! ```

use motioncore::multibody::{aba::aba, crba::crba, rnea::rnea, urdf, Data};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/two_link.urdf").to_string()
    });
    // The model is immutable; the workspace (`Data`) is allocated once and reused.
    let model = urdf::from_urdf_file(&path)?;
    let mut data = Data::new(&model);
    let n = model.nv();
    println!(
        "{}: {n} joints {:?}, gravity {:?}",
        model.name,
        model.joint_names(),
        model.gravity.as_slice()
    );

    let q: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0)).collect();
    let qd = vec![0.5; n];
    let qdd = vec![1.0; n];
    let mut tau = vec![0.0; n];
    rnea(&model, &mut data, &q, &qd, &qdd, None, &mut tau)?;
    println!("tau = rnea(q, qd, qdd) = {tau:.6?} (N m or N)");

    // Forward dynamics inverts it.
    let mut qdd2 = vec![0.0; n];
    aba(&model, &mut data, &q, &qd, &tau, None, &mut qdd2)?;
    println!("aba(q, qd, tau)        = {qdd2:.6?} (rad/s^2 or m/s^2)");

    let mut m = vec![0.0; n * n];
    crba(&model, &mut data, &q, &mut m)?;
    println!("M(q) =");
    for row in m.chunks(n) {
        println!("  {row:10.5?}");
    }
    Ok(())
}
