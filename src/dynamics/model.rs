//! A robot's dynamics as a value, so that the controllers, the simulation and the report work
//! alike on generated robots (every [`Robot`] type is one) and on descriptions interpreted at
//! run time ([`Interpreted`](super::Interpreted)).

use crate::{BodyInfo, FrameInfo, Pose, Robot};

/// Everything the runtime asks of a robot, through `&self`. Joint and parameter order are the
/// generator's (see [`Robot`]); matrices are arrays of rows.
///
/// Every generated robot type is a `Dynamics` through a blanket impl (`Puma560` is the value).
/// Its methods share names with [`Robot`]'s associated functions, so code that imports both
/// traits calls the generated functions as `<Arm as Robot<N, P>>::mass_matrix(..)` or uses
/// method syntax (`arm.mass_matrix(..)`) for this trait.
pub trait Dynamics<const N: usize, const P: usize>: Clone + Send + Sync + 'static {
    fn name(&self) -> &'static str;
    fn joint_names(&self) -> &'static [&'static str];
    fn param_names(&self) -> &'static [&'static str];
    fn nominal_params(&self) -> [f64; P];
    /// Gravity acceleration in the root frame.
    fn gravity_vector(&self) -> [f64; 3];
    fn bodies(&self) -> &'static [BodyInfo];
    fn frames(&self) -> &'static [FrameInfo];
    fn inverse_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> [f64; N];
    fn mass_matrix(&self, q: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N];
    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N];
    fn gravity(&self, q: &[f64; N], theta: &[f64; P]) -> [f64; N];
    fn regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [[f64; P]; N];
    fn regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [[f64; P]; N];
    /// World pose of every body, in `bodies()` order.
    fn body_poses(&self, q: &[f64; N]) -> Vec<Pose>;
    /// World pose of named frame `frame` (index into `frames()`).
    fn frame_pose(&self, q: &[f64; N], frame: usize) -> Option<Pose>;

    /// Index of the named frame, if any.
    fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames().iter().position(|f| f.name == name)
    }
}

impl<R: Robot<N, P>, const N: usize, const P: usize> Dynamics<N, P> for R {
    fn name(&self) -> &'static str {
        R::NAME
    }
    fn joint_names(&self) -> &'static [&'static str] {
        &<R as Robot<N, P>>::JOINT_NAMES
    }
    fn param_names(&self) -> &'static [&'static str] {
        &<R as Robot<N, P>>::PARAM_NAMES
    }
    fn nominal_params(&self) -> [f64; P] {
        R::NOMINAL_PARAMS
    }
    fn gravity_vector(&self) -> [f64; 3] {
        R::GRAVITY
    }
    fn bodies(&self) -> &'static [BodyInfo] {
        R::BODIES
    }
    fn frames(&self) -> &'static [FrameInfo] {
        R::FRAMES
    }
    fn inverse_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> [f64; N] {
        <R as Robot<N, P>>::inverse_dynamics(q, qd, qdd, theta)
    }
    fn mass_matrix(&self, q: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N] {
        <R as Robot<N, P>>::mass_matrix(q, theta)
    }
    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N] {
        <R as Robot<N, P>>::coriolis_matrix(q, qd, theta)
    }
    fn gravity(&self, q: &[f64; N], theta: &[f64; P]) -> [f64; N] {
        <R as Robot<N, P>>::gravity(q, theta)
    }
    fn regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [[f64; P]; N] {
        <R as Robot<N, P>>::regressor(q, qd, qdd)
    }
    fn regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [[f64; P]; N] {
        <R as Robot<N, P>>::regressor_sl(q, qd, v, a)
    }
    fn body_poses(&self, q: &[f64; N]) -> Vec<Pose> {
        <R as Robot<N, P>>::body_poses(q).collect()
    }
    fn frame_pose(&self, q: &[f64; N], frame: usize) -> Option<Pose> {
        <R as Robot<N, P>>::frame_pose(q, frame)
    }
}
