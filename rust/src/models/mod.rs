//! The model catalogue. One model per file; see each file for its state, inputs,
//! disturbance, parameters and equations.

pub mod aerial;
pub mod gait;
pub mod ground;
pub mod params;
pub mod pendulum;
pub mod planar;
pub mod presets;

pub use aerial::{FixedWing, Quadrotor, RigidBody};

pub use gait::RollingPolygonGait;
pub use ground::{
    DiffDriveDynamics, KinematicSingleTrack, SingleTrack, SingleTrackPacejka, SkidSteer,
};
pub use params::{FromParams, ParamSet};
pub use pendulum::Pendulum;
pub use planar::{
    Bicycle, BicycleSteered, CarLike, DiffDrive, Drive, Mecanum, Omni3, SynchroDrive, Tricycle,
    Unicycle,
};

/// `names(&["x", "y"])` as owned strings.
pub(crate) fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}
