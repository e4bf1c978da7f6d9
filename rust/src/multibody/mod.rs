//! Rigid-body dynamics of kinematic trees (SPEC section 5, note 002), Featherstone style.
//!
//! - [`spatial`]: 6-D motion/force vectors `[angular; linear]`, spatial inertias,
//!   rigid transforms acting as Plücker transforms; generic over the scalar.
//! - [`model`]: the immutable tree ([`Model`], built by [`ModelBuilder`], [`dh`] or
//!   [`urdf`], which reads files with [`urdf_reader`]); [`data`]: the reusable workspace
//!   ([`Data`]).
//! - Algorithms, each a forward and a backward pass after Featherstone's *Rigid Body
//!   Dynamics Algorithms* (2008): [`rnea`] (inverse dynamics, gravity, nonlinear effects),
//!   [`crba`] (mass matrix), [`aba`] (forward dynamics), [`kinematics`], [`energy`],
//!   [`coriolis`]; [`batch`] runs them over `(N, n)` arrays in parallel.
//!
//! Conventions: SI units, radians; world z up, gravity `(0, 0, -9.81)` by default
//! ([`Model::gravity`]); `q`, `qd`, `qdd`, `tau` in the order of [`Model::joint_names`];
//! matrices row-major.
//!
//! ```
//! use motioncore::multibody::{urdf, Data, rnea::rnea};
//! let model = urdf::from_urdf_str(r#"<robot name="p">
//!   <link name="base"/>
//!   <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
//!     <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
//!   <joint name="j" type="continuous"><parent link="base"/><child link="arm"/>
//!     <axis xyz="0 1 0"/></joint></robot>"#).unwrap();
//! let mut data = Data::new(&model);
//! let mut tau = [0.0];
//! rnea(&model, &mut data, &[0.0], &[0.0], &[0.0], None, &mut tau).unwrap();
//! assert!((tau[0] + 0.5 * 9.81).abs() < 1e-12); // holding a horizontal point mass
//! ```

// The passes index bodies 0..nb as Featherstone's pseudo-code does.
#![allow(clippy::needless_range_loop)]

pub mod aba;
pub mod batch;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod dh;
pub mod energy;
pub mod floating;
pub mod kinematics;
pub mod model;
pub mod rnea;
mod simd;
pub mod spatial;
pub mod urdf;
pub mod urdf_reader;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod urdf_tests;

pub use data::Data;
pub use model::{Frame, JointType, Limits, Model, ModelBuilder};
pub use spatial::{Force, Inertia, Motion, Se3};
