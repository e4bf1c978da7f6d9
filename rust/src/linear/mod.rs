//! Linear systems and their exact discretization (docs/models/linear.md,
//! docs/theory/discretization.md).
//!
//! - [`expm()`]: the matrix exponential (Padé with scaling and squaring);
//! - [`discretize()`]: `(A, B[, C, D]) -> (Ad, Bd[, Cd, Dd])` by `euler`, `backward_euler`,
//!   `zoh`, `foh`, `tustin` (optionally prewarped);
//! - [`van_loan()`]: the discrete process-noise covariance of continuous white noise;
//! - [`system`]: [`LinearSystem`], continuous or discrete, a [`crate::Model`];
//! - [`auv`]: the linear three-thruster AUV;
//! - [`linearize()`]: linearize any model at `(x, u)`, then discretize.

pub mod auv;
pub mod discretize;
pub mod expm;
pub mod linearize;
pub mod system;
pub mod van_loan;

pub use auv::Auv;
pub use discretize::{discretize, discretize_full, Discrete, Method};
pub use expm::expm;
pub use linearize::{linearize, Linearization};
pub use system::{LinearSystem, LinearSystemParams, Time};
pub use van_loan::van_loan;
