//! Planar wheeled robots: pose `[x, y, th]` in the world x-y plane, heading `th`
//! counter-clockwise from the x axis.

pub mod bicycle;
pub mod bicycle_steered;
pub mod diff_drive;
pub mod omni;
pub mod unicycle;

pub use bicycle::{Bicycle, CarLike, Tricycle};
pub use bicycle_steered::{BicycleSteered, Drive};
pub use diff_drive::DiffDrive;
pub use omni::{Mecanum, Omni3};
pub use unicycle::{SynchroDrive, Unicycle};
