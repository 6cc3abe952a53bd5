//! Helpers over any generated [`Robot`](crate::Robot): nalgebra views of its dynamics, its
//! inertial parameters, and the numeric reference dynamics used as a test oracle.

mod nalgebra_views;
pub mod params;
pub mod reference;

pub use nalgebra_views::RobotExt;
