//! symdyn: exact rigid-body dynamics of robot arms, derived symbolically at build time and
//! generated as straight-line Rust, with the controllers and simulation that use them.
//!
//! The robots live in `symdyn_generated` (one type per description in `generated/robots/`),
//! all implementing [`Robot`]; everything here is generic over it.

pub use symdyn_generated as robots;
pub use symdyn_generated::{
    for_each_robot, with_robot, BodyInfo, FrameInfo, JointKind, Pose, Robot, ROBOT_NAMES,
};

pub mod animation;
pub mod controller;
pub mod error;
pub mod identification;
pub mod metrics;
pub mod params;
pub mod plots;
pub mod reference;
pub mod report;
pub mod run;
pub mod scenario;
pub mod simulation;
pub mod trajectory;

pub use error::{Error, Result};
