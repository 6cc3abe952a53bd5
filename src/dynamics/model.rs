//! What the runtime asks of a robot: [`Dynamics`] and [`TaskSpace`], bundles of the robot
//! traits of symdyn-core (no methods of their own), so that the controllers, the simulation,
//! identification and the report are written once for generated robots and for descriptions
//! interpreted at run time ([`Interpreted`](super::Interpreted)) alike.

use crate::{BaseRegressorSl, FrameJacobian, Friction, RobotDynamics};

/// A robot with the default functions, the base regressors and friction: every generated
/// robot with `functions(default, base_regressor_sl, friction_regressor)` (the shipped ones),
/// and every [`Interpreted`](super::Interpreted) description. Joint and parameter order are the
/// generator's (see [`Robot`](crate::Robot)); matrices are arrays of rows.
pub trait Dynamics<const N: usize, const P: usize>:
    RobotDynamics<N, P> + BaseRegressorSl<N, P> + Friction<N, P>
{
}

impl<R, const N: usize, const P: usize> Dynamics<N, P> for R where
    R: RobotDynamics<N, P> + BaseRegressorSl<N, P> + Friction<N, P>
{
}

/// A [`Dynamics`] robot with the task-space kinematics of its frames ([`FrameJacobian`]), what
/// the task-space controllers take.
pub trait TaskSpace<const N: usize, const P: usize>: Dynamics<N, P> + FrameJacobian<N, P> {}

impl<R, const N: usize, const P: usize> TaskSpace<N, P> for R where
    R: Dynamics<N, P> + FrameJacobian<N, P>
{
}
