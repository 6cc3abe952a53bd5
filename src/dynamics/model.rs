//! A robot's dynamics as a value, so that the controllers, the simulation and the report work
//! alike on generated robots (every [`Robot`] type is one) and on descriptions interpreted at
//! run time ([`Interpreted`](super::Interpreted)).

use crate::{
    BaseRegressor, BaseRegressorSl, BodyInfo, CoriolisMatrix, FrameInfo, FrameJacobian, Friction,
    Gravity, InverseDynamics, JointLimits, Kinematics, MassMatrix, Pose, Regressor, RegressorSl,
    Robot, RobotDynamics,
};

/// Everything the runtime asks of a robot, through `&self`. Joint and parameter order are the
/// generator's (see [`Robot`]); matrices are arrays of rows.
///
/// Every generated robot type with the default functions, the base regressors and friction
/// (`functions(default, base_regressor_sl, friction_regressor)`) is a `Dynamics` through a
/// blanket impl (`Puma560` is the value). Its methods share names with the generated
/// functions' traits, so code that imports both calls the generated functions as
/// `<Arm as MassMatrix<N, P>>::mass_matrix(..)` or uses method syntax (`arm.mass_matrix(..)`)
/// for this trait.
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
    /// `<joint>.fv`, `.fc`, `.fo`, `.ia` per joint (see [`Friction::friction_regressor`](crate::Friction::friction_regressor)).
    fn friction_param_names(&self) -> &'static [&'static str];
    /// φ of the description, 4 N values.
    fn nominal_friction(&self) -> Vec<f64>;
    fn limits(&self) -> [JointLimits; N];
    fn base_param_names(&self) -> &'static [&'static str];
    fn base_param_formulas(&self) -> &'static [&'static str];
    /// Y_f(q̇, q̈) row-major, N × 4 N.
    fn friction_regressor(&self, qd: &[f64; N], qdd: &[f64; N]) -> Vec<f64>;
    /// τ_f = Y_f φ.
    fn friction_torque(&self, qd: &[f64; N], qdd: &[f64; N], phi: &[f64]) -> [f64; N];
    /// Y_base(q, q̇, q̈) row-major, N × B.
    fn base_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Vec<f64>;
    /// The Slotine–Li Y_base(q, q̇, v, a) row-major, N × B.
    fn base_regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> Vec<f64>;
    /// β of θ.
    fn base_params(&self, theta: &[f64; P]) -> Vec<f64>;
    /// World pose of every body, in `bodies()` order.
    fn body_poses(&self, q: &[f64; N]) -> Vec<Pose>;
    /// World pose of frame `frame`: an index of [`frame_index`](Self::frame_index), the named
    /// frames then the bodies.
    fn frame_pose(&self, q: &[f64; N], frame: usize) -> Option<Pose>;

    /// Index of the frame or link called `name`, if any (see [`Robot::frame_index`]).
    fn frame_index(&self, name: &str) -> Option<usize> {
        symdyn_core::frame_index(self.frames(), self.bodies(), name)
    }
}

/// The task-space kinematics of a robot's frames through `&self` (see [`FrameJacobian`]):
/// generated robots with `frame_jacobian` and interpreted descriptions alike. `frame` is an
/// index of [`Dynamics::frame_index`].
pub trait TaskSpace<const N: usize, const P: usize>: Dynamics<N, P> {
    /// J(q), 6 × N, rows v then ω in world axes (LOCAL_WORLD_ALIGNED).
    fn frame_jacobian(&self, frame: usize, q: &[f64; N]) -> [[f64; N]; 6];
    /// J q̇.
    fn frame_velocity(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6];
    /// J̇ q̇: the classical acceleration of the frame at q̈ = 0.
    fn frame_acceleration_bias(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6];
    /// (J, J q̇, J̇ q̇) at once, what a task-space controller takes each step; an interpreted
    /// robot evaluates them in one pass.
    #[allow(clippy::type_complexity)]
    fn frame_terms(
        &self,
        frame: usize,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> ([[f64; N]; 6], [f64; 6], [f64; 6]) {
        (
            self.frame_jacobian(frame, q),
            self.frame_velocity(frame, q, qd),
            self.frame_acceleration_bias(frame, q, qd),
        )
    }
}

impl<R, const N: usize, const P: usize> TaskSpace<N, P> for R
where
    R: Dynamics<N, P> + FrameJacobian<N, P>,
{
    fn frame_jacobian(&self, frame: usize, q: &[f64; N]) -> [[f64; N]; 6] {
        <R as FrameJacobian<N, P>>::frame_jacobian(frame, q)
    }
    fn frame_velocity(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6] {
        <R as FrameJacobian<N, P>>::frame_velocity(frame, q, qd)
    }
    fn frame_acceleration_bias(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6] {
        <R as FrameJacobian<N, P>>::frame_acceleration_bias(frame, q, qd)
    }
}

impl<R, const N: usize, const P: usize> Dynamics<N, P> for R
where
    R: RobotDynamics<N, P> + BaseRegressorSl<N, P> + Friction<N, P>,
{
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
        <R as InverseDynamics<N, P>>::inverse_dynamics(q, qd, qdd, theta)
    }
    fn mass_matrix(&self, q: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N] {
        <R as MassMatrix<N, P>>::mass_matrix(q, theta)
    }
    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N] {
        <R as CoriolisMatrix<N, P>>::coriolis_matrix(q, qd, theta)
    }
    fn gravity(&self, q: &[f64; N], theta: &[f64; P]) -> [f64; N] {
        <R as Gravity<N, P>>::gravity(q, theta)
    }
    fn regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [[f64; P]; N] {
        <R as Regressor<N, P>>::regressor(q, qd, qdd)
    }
    fn regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [[f64; P]; N] {
        <R as RegressorSl<N, P>>::regressor_sl(q, qd, v, a)
    }
    fn friction_param_names(&self) -> &'static [&'static str] {
        R::FRICTION_PARAM_NAMES
    }
    fn nominal_friction(&self) -> Vec<f64> {
        R::NOMINAL_FRICTION.to_vec()
    }
    fn limits(&self) -> [JointLimits; N] {
        R::LIMITS
    }
    fn base_param_names(&self) -> &'static [&'static str] {
        <R as BaseRegressor<N, P>>::BASE_PARAM_NAMES
    }
    fn base_param_formulas(&self) -> &'static [&'static str] {
        <R as BaseRegressor<N, P>>::BASE_PARAM_FORMULAS
    }
    fn friction_regressor(&self, qd: &[f64; N], qdd: &[f64; N]) -> Vec<f64> {
        flatten(&<R as Friction<N, P>>::friction_regressor(qd, qdd))
    }
    fn friction_torque(&self, qd: &[f64; N], qdd: &[f64; N], phi: &[f64]) -> [f64; N] {
        <R as Friction<N, P>>::friction_torque(qd, qdd, phi)
    }
    fn base_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Vec<f64> {
        flatten(&<R as BaseRegressor<N, P>>::base_regressor(q, qd, qdd))
    }
    fn base_regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> Vec<f64> {
        flatten(&<R as BaseRegressorSl<N, P>>::base_regressor_sl(
            q, qd, v, a,
        ))
    }
    fn base_params(&self, theta: &[f64; P]) -> Vec<f64> {
        <R as BaseRegressor<N, P>>::base_params(theta)
            .as_ref()
            .to_vec()
    }
    fn body_poses(&self, q: &[f64; N]) -> Vec<Pose> {
        <R as Kinematics<N, P>>::body_poses(q).collect()
    }
    fn frame_pose(&self, q: &[f64; N], frame: usize) -> Option<Pose> {
        <R as Kinematics<N, P>>::frame_pose(q, frame)
    }
}

/// Rows as one row-major vector.
fn flatten<T: AsRef<[f64]>>(rows: &[T]) -> Vec<f64> {
    rows.iter()
        .flat_map(|r| r.as_ref().iter().copied())
        .collect()
}
