//! symdyn: exact rigid-body dynamics of robot arms, derived symbolically at build time and
//! generated as straight-line Rust, with the controllers and simulation that use them.
//!
//! Bring your own robot with [`robot!`] (or symdyn-derive's `Builder` in a build script);
//! the shipped robots are in [`robots`], behind cargo features. Everything here is generic
//! over [`Robot`].
//!
//! ```ignore
//! symdyn::robot!(Arm, "robots/arm.urdf");
//! use symdyn::{Robot, RobotExt};
//! let m = Arm::mass_matrix(&[0.1, 0.2], &Arm::NOMINAL_PARAMS);   // rows
//! let m = Arm::mass_smatrix(&[0.1, 0.2], &Arm::NOMINAL_PARAMS);  // nalgebra SMatrix
//! ```

/// The nalgebra symdyn is built with, for the `RobotExt` views.
pub use nalgebra;
/// What generated code names besides the traits and types above (SIMD lanes, tangents, the
/// sin/cos kernels); not an API.
#[doc(hidden)]
pub use symdyn_core::__private;
pub use symdyn_core::{
    allow_avx2, allow_avx512, coulomb_sign, has_avx2, has_avx512, sig4, spd_inverse, AllTerms,
    BaseRegressor, BaseRegressorSl, Batched, BodyInfo, CombinedTerms, CoriolisMatrix,
    ForwardDynamics, ForwardDynamicsDerivatives, ForwardDynamicsX8, FrameInfo, FrameJacobian,
    Friction, Gravity, GravityX8, InverseDynamics, InverseDynamicsDerivatives, InverseDynamicsX8,
    JointKind, JointLimits, Kinematics, MassMatrix, MassMatrixX8, Pose, Regressor, RegressorSl,
    RegressorX8, Robot, RobotDynamics, DESCRIPTION_EXTENSIONS, FRICTION_PARAMS_PER_JOINT,
    FRICTION_SUFFIXES, PARAMS_PER_BODY, PARAM_SUFFIXES, X8,
};

/// The robot traits, one per generated function, and the nalgebra views: `use
/// symdyn::prelude::*` to call any generated function by its name.
pub mod prelude {
    pub use crate::dynamics::RobotExt;
    pub use symdyn_core::{
        BaseRegressor, BaseRegressorSl, Batched, CombinedTerms, CoriolisMatrix, ForwardDynamics,
        ForwardDynamicsDerivatives, ForwardDynamicsX8, FrameJacobian, Friction, Gravity, GravityX8,
        InverseDynamics, InverseDynamicsDerivatives, InverseDynamicsX8, Kinematics, MassMatrix,
        MassMatrixX8, Regressor, RegressorSl, RegressorX8, Robot, RobotDynamics,
    };
}
pub use symdyn_generated as robots;
pub use symdyn_generated::{for_each_robot, with_robot, ROBOT_NAMES};
pub use symdyn_macros::robot;

pub mod control;
pub mod dynamics;
pub mod error;
#[cfg(feature = "identification")]
pub mod identification;
#[cfg(feature = "report")]
pub mod report;
pub mod simulation;

pub use dynamics::RobotExt;
pub use error::{Error, Result};
