//! Robots as values ([`Dynamics`]: generated or interpreted at run time), nalgebra views of
//! the generated dynamics, inertial parameters, and the numeric reference used as a test oracle.

mod interpreted;
mod model;
mod nalgebra_views;
pub mod params;
pub mod reference;

pub use interpreted::{tree, Interpreted};
pub use model::Dynamics;
pub use nalgebra_views::RobotExt;
