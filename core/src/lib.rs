//! symdyn-core: the [`Robot`] trait that generated dynamics implement and the plain types it
//! speaks in. It has no dependencies.
//!
//! Parameters θ follow symdyn's convention: per moving body
//! `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]` ([`PARAM_SUFFIXES`]), the inertia
//! tensor about the body frame's origin in body axes. Matrices are arrays of rows.
//!
//! Generic code is written once against the traits, for every robot that has the functions it
//! calls (a generated unit type, or an interpreted description):
//!
//! ```
//! use symdyn_core::{spd_inverse, Gravity, MassMatrix};
//!
//! /// q̈ of a robot hanging still under gravity at q: M(q)⁻¹ (−g(q)).
//! fn falling<R: MassMatrix<N, P> + Gravity<N, P>, const N: usize, const P: usize>(
//!     robot: &R,
//!     q: &[f64; N],
//! ) -> [f64; N] {
//!     let theta = robot.nominal_params();
//!     let (m_inv, g) = (spd_inverse(&robot.mass_matrix(q, &theta)), robot.gravity(q, &theta));
//!     core::array::from_fn(|i| -(0..N).map(|j| m_inv[i][j] * g[j]).sum::<f64>())
//! }
//!
//! // spd_inverse inverts a symmetric positive definite matrix, here to rounding.
//! let m = [[2.0, 0.5], [0.5, 1.0]];
//! let inv = spd_inverse(&m);
//! for i in 0..2 {
//!     for j in 0..2 {
//!         let e: f64 = (0..2).map(|k| m[i][k] * inv[k][j]).sum();
//!         assert!((e - if i == j { 1.0 } else { 0.0 }).abs() < 1e-15);
//!     }
//! }
//! ```

#![warn(missing_docs)]
#![no_std]

extern crate alloc;

pub mod floating;
mod fused;
#[cfg(target_arch = "x86_64")]
mod register;
mod tangent;
mod trig;
mod x8;
#[cfg(target_arch = "x86_64")]
mod ymm;
#[cfg(target_arch = "x86_64")]
mod zmm;

pub use floating::FloatingRobot;
#[cfg(target_arch = "x86_64")]
pub use fused::Fused;
#[cfg(target_arch = "x86_64")]
pub use fused::Wide;
pub use fused::{Arith, MulAdd, Split};
#[cfg(target_arch = "x86_64")]
pub use tangent::Avx4;
#[cfg(target_arch = "x86_64")]
pub use tangent::Sse4;
pub use tangent::{NativeArith, NativeTangent, PortableTangent, Tangent};
pub use trig::{kernel_cos, kernel_sin, sin_cos_joints, KernelTrig};
pub use x8::{
    allow_avx2, allow_avx512, has_avx2, has_avx512, lane_group, per_state, Lanes, PutLanes, X8,
};
#[cfg(target_arch = "x86_64")]
pub use ymm::{Ymm4, YmmValue};
#[cfg(target_arch = "x86_64")]
pub use zmm::{Zmm8, ZmmValue};

/// What generated code names besides the robot traits and plain types: the SIMD lanes and
/// tangents its bodies are generic over, the sin/cos kernels and the batched forms' helpers.
/// Not an API: they change with the generator. (A runtime crate that generated code names by
/// `runtime_path` re-exports this module as its own `__private`.)
#[doc(hidden)]
pub mod __private {
    #[cfg(target_arch = "x86_64")]
    pub use crate::tangent::Avx4Wide;
    pub use crate::tangent::{ltdl_scale, ltdl_update};
    pub use crate::trig::sin_cos_joints_from;
    pub use crate::x8::has_avx512_amd;
    pub use crate::{
        kernel_cos, kernel_sin, lane_group, per_state, sin_cos_joints, Arith, Lanes, MulAdd,
        NativeArith, NativeTangent, PortableTangent, PutLanes, Split, Tangent,
    };
    #[cfg(target_arch = "x86_64")]
    pub use crate::{Avx4, Fused, Wide, Ymm4, YmmValue, Zmm8, ZmmValue};
    pub use alloc::vec::Vec;
}

/// The file extensions of robot descriptions: symdyn TOML (and DH tables in it) and URDF.
pub const DESCRIPTION_EXTENSIONS: [&str; 2] = ["toml", "urdf"];

/// `x` to 4 significant digits, for human output: fixed point between 1e-3 and 1e4,
/// scientific outside.
///
/// ```
/// use symdyn_core::sig4;
/// assert_eq!(sig4(0.25091858), "0.2509");
/// assert_eq!(sig4(130.58392), "130.6");
/// assert_eq!(sig4(1.8174921e-5), "1.817e-5");
/// assert_eq!(sig4(-0.0070129), "-0.007013");
/// assert_eq!(sig4(0.99999999), "1.000");
/// assert_eq!(sig4(9999.7), "1.000e4");
/// ```
pub fn sig4(x: f64) -> alloc::string::String {
    use alloc::format;
    if x == 0.0 {
        // Also −0, which a sum of nothing (e.g. a metric over an empty interval) can be.
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    // The exponent after rounding to 4 digits, so that 0.99999 is 1.000, not 1.0000.
    let sci = format!("{x:.3e}");
    let e: i32 = sci
        .rsplit('e')
        .next()
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    if (-3..4).contains(&e) {
        format!("{x:.*}", (3 - e) as usize)
    } else {
        sci
    }
}

/// Parameters per moving body.
pub const PARAMS_PER_BODY: usize = 10;

/// Names of the ten per-body parameters, in θ order; a parameter is named `<link>.<suffix>`.
pub const PARAM_SUFFIXES: [&str; PARAMS_PER_BODY] = [
    "m", "mcx", "mcy", "mcz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz",
];

/// A rigid pose: `x_world = rotation · x_local + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The frame's axes in the parent's: column j is axis j.
    pub rotation: [[f64; 3]; 3],
    /// The frame's origin in the parent's.
    pub translation: [f64; 3],
}

impl Pose {
    /// No rotation and no translation.
    pub const IDENTITY: Pose = Pose {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// The pose of a frame whose pose in this one is `local`: R = R_self R_local,
    /// t = t_self + R_self t_local.
    pub fn compose(&self, local: &Pose) -> Pose {
        let r = &self.rotation;
        let times =
            |i: usize, x: &dyn Fn(usize) -> f64| (0..3).map(|k| r[i][k] * x(k)).sum::<f64>();
        Pose {
            rotation: core::array::from_fn(|i| {
                core::array::from_fn(|j| times(i, &|k| local.rotation[k][j]))
            }),
            translation: core::array::from_fn(|i| {
                self.translation[i] + times(i, &|k| local.translation[k])
            }),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// The motion a joint allows about (or along) its axis.
pub enum JointKind {
    /// Rotation about the axis; q in rad, its effort in N·m.
    Revolute,
    /// Translation along the axis; q in m, its effort in N.
    Prismatic,
}

/// The kinematic data of one moving body, for code that needs the tree itself (the numeric
/// reference dynamics, payload placement, drawing).
///
/// A body's joint variable is `multiplier · q[coordinate] + offset`: an independent joint has
/// its own coordinate, multiplier 1 and offset 0; a URDF `<mimic>` joint follows another's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInfo {
    /// The body's link (the first of the links merged into it by fixed joints).
    pub link: &'static str,
    /// The joint that moves the body.
    pub joint: &'static str,
    /// Index of the parent body, `None` when the parent is the fixed root.
    pub parent: Option<usize>,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit joint axis in the body frame.
    pub axis: [f64; 3],
    /// Joint frame at q = 0 in the parent body frame.
    pub origin: Pose,
    /// Index into q of the coordinate that drives this body's joint.
    pub coordinate: usize,
    /// Gain on the coordinate (1 unless a mimic).
    pub multiplier: f64,
    /// Offset added to the joint value (0 unless a mimic).
    pub offset: f64,
}

impl BodyInfo {
    /// This body's joint value from the generalised coordinates (its rate is
    /// `multiplier · qd[coordinate]`, without the offset).
    pub fn joint_value(&self, q: &[f64]) -> f64 {
        self.multiplier * q[self.coordinate] + self.offset
    }

    /// Whether the joint follows another (a URDF `<mimic>`).
    pub fn is_mimic(&self) -> bool {
        self.multiplier != 1.0 || self.offset != 0.0
    }
}

/// A named frame rigidly attached to a body (`None`: to the fixed root).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameInfo {
    /// The frame's name (a URDF link merged by a fixed joint, or a TOML frame).
    pub name: &'static str,
    /// The body it is fixed to.
    pub body: Option<usize>,
    /// The frame in its body's frame.
    pub offset: Pose,
}

/// Friction parameters per joint, `[fv, fc, fo, ia]` (see [`Friction::friction_regressor`]).
pub const FRICTION_PARAMS_PER_JOINT: usize = 4;

/// Names of a joint's friction parameters, in φ order; a parameter is named `<joint>.<suffix>`.
pub const FRICTION_SUFFIXES: [&str; FRICTION_PARAMS_PER_JOINT] = ["fv", "fc", "fo", "ia"];

/// sign(x) with sign(0) = 0: the Coulomb column of the friction regressor, so that a joint at
/// rest contributes no Coulomb torque to an identification.
pub fn coulomb_sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A joint's limits from the description; infinite where it gives none (URDF's `effort` and
/// `velocity` of 0 mean "not given").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position, rad or m.
    pub lower: f64,
    /// Highest position, rad or m.
    pub upper: f64,
    /// Largest speed, rad/s or m/s.
    pub velocity: f64,
    /// Largest acceleration, rad/s² or m/s².
    pub acceleration: f64,
    /// Largest torque or force, N·m or N.
    pub effort: f64,
}

impl Default for JointLimits {
    /// No limits: every bound infinite.
    fn default() -> Self {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            acceleration: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// M, C, g and τ at one state, computed by one pass that shares trigonometry and kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllTerms<const N: usize> {
    /// M(q), as rows.
    pub mass: [[f64; N]; N],
    /// C(q, q̇) in Christoffel form, as rows.
    pub coriolis: [[f64; N]; N],
    /// g(q).
    pub gravity: [f64; N],
    /// τ = M q̈ + C q̇ + g.
    pub tau: [f64; N],
}

/// A robot with `N` independent joints and `P = 10 ×` (moving bodies) standard inertial
/// parameters: its data. Without mimic joints there is one body per joint and `P = 10 N`.
///
/// This is the one robot abstraction: a generated robot (a unit type, so that `&self` costs
/// nothing) and a description interpreted at run time (`symdyn::dynamics::Interpreted`) both
/// implement it and the function traits. The functions are extension traits, one per function
/// ([`MassMatrix`], [`Gravity`], ...), so that a robot generated with `functions(..)`
/// implements only those it has and calling any other is a compile error. [`RobotDynamics`]
/// bundles the default set; `use symdyn_core::*` (or `symdyn::prelude::*`) brings them all into
/// scope. A generated type also has its data as inherent constants (`Arm::NOMINAL_PARAMS`).
///
/// Every generated function is straight-line code; θ is an argument so parameters may change
/// at run time. Joints are ordered depth first from the root, parents before children,
/// siblings in file order; mimic joints are not coordinates.
pub trait Robot<const N: usize, const P: usize>: Clone + Send + Sync + 'static {
    /// The robot's name (the description's, a valid Rust identifier).
    fn name(&self) -> &'static str;
    /// File name of the description the robot comes from.
    fn source(&self) -> &'static str;
    /// The joint of each coordinate, in q order.
    fn joint_names(&self) -> &'static [&'static str];
    /// `<link>.<suffix>` for each entry of θ ([`PARAM_SUFFIXES`]).
    fn param_names(&self) -> &'static [&'static str];
    /// θ of the description.
    fn nominal_params(&self) -> [f64; P];
    /// Gravity acceleration in the root frame.
    fn gravity_vector(&self) -> [f64; 3];
    /// Every moving body, mimic bodies included, parents first.
    fn bodies(&self) -> &'static [BodyInfo];
    /// The named frames of the description.
    fn frames(&self) -> &'static [FrameInfo];
    /// What the generator warned about (e.g. inertias that break the triangle inequality).
    fn warnings(&self) -> &'static [&'static str];
    /// Joint limits of the description, in q order.
    fn limits(&self) -> [JointLimits; N];
    /// `<joint>.fv`, `<joint>.fc`, `<joint>.fo`, `<joint>.ia` for each joint: the names of φ.
    fn friction_param_names(&self) -> &'static [&'static str];
    /// φ of the description (URDF `<dynamics damping friction>`, TOML `dynamics`), 4 N values.
    fn nominal_friction(&self) -> &'static [f64];

    /// Index of the frame called `name`, if any. Frames are numbered the named frames first
    /// (`frames()` order), then the body frames by link name (`frames().len() + body`), the
    /// index that [`Kinematics::frame_pose`] and the [`FrameJacobian`] functions take.
    fn frame_index(&self, name: &str) -> Option<usize> {
        frame_index(self.frames(), self.bodies(), name)
    }
}

/// The index of frame `name` among `frames` then the links of `bodies` (see
/// [`Robot::frame_index`]).
pub fn frame_index(frames: &[FrameInfo], bodies: &[BodyInfo], name: &str) -> Option<usize> {
    let named = frames.iter().position(|f| f.name == name);
    named.or_else(|| {
        let body = bodies.iter().position(|b| b.link == name)?;
        Some(frames.len() + body)
    })
}

/// Task-space kinematics of every frame (function name `frame_jacobian`), in Pinocchio's
/// LOCAL_WORLD_ALIGNED convention: the velocity of the frame's origin and the frame's angular
/// velocity, both in world axes. `frame` is an index of [`Robot::frame_index`].
///
/// # Panics
/// If `frame` is out of range, or is a frame whose functions were not generated (the robot
/// picked others with `frames(..)`); the message names the fix.
pub trait FrameJacobian<const N: usize, const P: usize>: Robot<N, P> {
    /// J(q), 6 × N: rows v_x, v_y, v_z, ω_x, ω_y, ω_z. Columns are the independent joints (a
    /// mimic joint's motion is in its coordinate's column).
    fn frame_jacobian(&self, frame: usize, q: &[f64; N]) -> [[f64; N]; 6];
    /// J(q) q̇: the frame's velocity [v; ω].
    fn frame_velocity(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6];
    /// J̇(q, q̇) q̇: the classical acceleration of the frame's origin (and its angular
    /// acceleration) when q̈ = 0, so that [a; ω̇] = J q̈ + J̇ q̇.
    fn frame_acceleration_bias(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6];
    /// (J, J q̇, J̇ q̇) at once, what a task-space controller takes each step (an interpreted
    /// robot evaluates them in one pass).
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

/// τ = M(q) q̈ + C(q, q̇) q̇ + g(q).
pub trait InverseDynamics<const N: usize, const P: usize>: Robot<N, P> {
    /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q).
    fn inverse_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> [f64; N];
}

/// The joint-space inertia matrix.
pub trait MassMatrix<const N: usize, const P: usize>: Robot<N, P> {
    /// The joint-space inertia matrix M(q), as rows.
    fn mass_matrix(&self, q: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N];
}

/// The Coriolis matrix in Christoffel form.
pub trait CoriolisMatrix<const N: usize, const P: usize>: Robot<N, P> {
    /// The Coriolis matrix in Christoffel form, as rows: Ṁ − 2C is skew-symmetric.
    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N];
}

/// The gravity torque.
pub trait Gravity<const N: usize, const P: usize>: Robot<N, P> {
    /// The gravity torque g(q).
    fn gravity(&self, q: &[f64; N], theta: &[f64; P]) -> [f64; N];
}

/// The regressor of the standard parameters.
pub trait Regressor<const N: usize, const P: usize>: Robot<N, P> {
    /// Y(q, q̇, q̈) with τ = Y θ, as N rows of P.
    fn regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [[f64; P]; N];
}

/// The Slotine–Li regressor.
pub trait RegressorSl<const N: usize, const P: usize>: Robot<N, P> {
    /// The Slotine–Li regressor: Y(q, q̇, v, a) θ = M a + C v + g.
    fn regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [[f64; P]; N];
}

/// The forward dynamics.
pub trait ForwardDynamics<const N: usize, const P: usize>: Robot<N, P> {
    /// q̈ = M⁻¹(τ − C q̇ − g): generated M and bias, then an unrolled block LDLᵀ solve (blocks
    /// of three coordinates, each inverted by its cofactors). Not finite when M is singular, and
    /// meaningless when it is not positive definite (θ that no body has).
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        theta: &[f64; P],
    ) -> [f64; N];
}

/// The world poses of the bodies and named frames (function name `poses`).
pub trait Kinematics<const N: usize, const P: usize>: Robot<N, P> {
    /// World pose of body `body` (index into `BODIES`).
    fn body_pose(&self, q: &[f64; N], body: usize) -> Option<Pose>;
    /// World pose of frame `frame` (an index of [`Robot::frame_index`]: named frames, then
    /// bodies).
    fn frame_pose(&self, q: &[f64; N], frame: usize) -> Option<Pose>;

    /// World pose of every body, in `BODIES` order (for drawing; the generated type's
    /// `body_pose_array` gives them as an array in one pass).
    fn body_poses(&self, q: &[f64; N]) -> alloc::vec::Vec<Pose> {
        (0..self.bodies().len())
            .filter_map(|b| self.body_pose(q, b))
            .collect()
    }
}

/// The mission's default set of functions, implemented by every robot that has them all.
pub trait RobotDynamics<const N: usize, const P: usize>:
    InverseDynamics<N, P>
    + MassMatrix<N, P>
    + CoriolisMatrix<N, P>
    + Gravity<N, P>
    + Regressor<N, P>
    + RegressorSl<N, P>
    + ForwardDynamics<N, P>
    + Kinematics<N, P>
{
}

impl<R, const N: usize, const P: usize> RobotDynamics<N, P> for R where
    R: InverseDynamics<N, P>
        + MassMatrix<N, P>
        + CoriolisMatrix<N, P>
        + Gravity<N, P>
        + Regressor<N, P>
        + RegressorSl<N, P>
        + ForwardDynamics<N, P>
        + Kinematics<N, P>
{
}

/// The derivatives of τ (opt-in: `inverse_dynamics_derivatives`).
pub trait InverseDynamicsDerivatives<const N: usize, const P: usize>: Robot<N, P> {
    /// (∂τ/∂q, ∂τ/∂q̇) at (q, q̇, q̈), as rows: entry (i, j) is ∂τ_i/∂q_j.
    fn inverse_dynamics_derivatives(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> ([[f64; N]; N], [[f64; N]; N]);
}

/// The derivatives of the forward dynamics (opt-in: `forward_dynamics_derivatives`).
pub trait ForwardDynamicsDerivatives<const N: usize, const P: usize>: Robot<N, P> {
    /// (∂q̈/∂q, ∂q̈/∂q̇, M⁻¹) of the forward dynamics at (q, q̇, τ): with q̈ = FD(q, q̇, τ),
    /// ∂q̈/∂x = −M⁻¹ ∂τ/∂x at that q̈ (differentiating M q̈ + h = τ).
    #[allow(clippy::type_complexity)]
    fn forward_dynamics_derivatives(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        theta: &[f64; P],
    ) -> ([[f64; N]; N], [[f64; N]; N], [[f64; N]; N]);
}

/// M, C, g and τ from one pass (opt-in: `all_terms`).
pub trait CombinedTerms<const N: usize, const P: usize>: Robot<N, P> {
    /// M, C, g and τ = M q̈ + C q̇ + g from one pass.
    fn all_terms(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> AllTerms<N>;
}

/// The base parameters and their regressor (opt-in: `base_regressor`).
pub trait BaseRegressor<const N: usize, const P: usize>: Robot<N, P> {
    /// A row of [`base_regressor`](Self::base_regressor): `[f64; B]`, B base parameters.
    type BaseRow: Clone + AsRef<[f64]> + AsMut<[f64]> + core::fmt::Debug;
    /// Names of the base parameters β: the parameter of each kept column, with `R` appended
    /// when others are grouped into it.
    fn base_param_names(&self) -> &'static [&'static str];
    /// Each β as a combination of standard parameters, with the description's numbers, e.g.
    /// `link2.izz + 0.4318^2·link3.m`; terms found by the rank test rather than by a grouping
    /// rule carry `≈`.
    fn base_param_formulas(&self) -> &'static [&'static str];
    /// Y_base(q, q̇, q̈) with τ = Y_base β: the columns of Y that the base parameters keep.
    fn base_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [Self::BaseRow; N];
    /// β = K θ, the base parameters of standard parameters θ.
    fn base_params(&self, theta: &[f64; P]) -> Self::BaseRow;
}

/// The Slotine–Li form of the base regressor (opt-in: `base_regressor_sl`).
pub trait BaseRegressorSl<const N: usize, const P: usize>: BaseRegressor<N, P> {
    /// The Slotine–Li form: Y_base(q, q̇, v, a) β = M a + C v + g.
    fn base_regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [Self::BaseRow; N];
}

/// Joint friction and armature (opt-in: `friction_regressor`).
pub trait Friction<const N: usize, const P: usize>: Robot<N, P> {
    /// A row of [`friction_regressor`](Self::friction_regressor): `[f64; 4 N]`.
    type FrictionRow: Clone + AsRef<[f64]> + AsMut<[f64]> + core::fmt::Debug;
    /// Y_f(q̇, q̈), N rows of 4 N, with τ = Y θ + Y_f φ: row i has q̇_i, sign q̇_i (0 at rest),
    /// 1 and q̈_i in the columns of joint i's `fv`, `fc`, `fo` and `ia`, and zeros elsewhere.
    fn friction_regressor(&self, qd: &[f64; N], qdd: &[f64; N]) -> [Self::FrictionRow; N];

    /// τ_f = Y_f φ: the friction and armature torque for friction parameters `phi` (4 N).
    fn friction_torque(&self, qd: &[f64; N], qdd: &[f64; N], phi: &[f64]) -> [f64; N] {
        let y = self.friction_regressor(qd, qdd);
        core::array::from_fn(|i| y[i].as_ref().iter().zip(phi).map(|(a, b)| a * b).sum())
    }
}

/// [`InverseDynamics`] of 8 states at once (variant `x8`), structure of arrays: `q[i][l]` is
/// joint i of state l; θ is shared. Each lane equals the scalar form's result to the bit (the
/// same operations in the same order, and the same sin/cos kernel).
pub trait InverseDynamicsX8<const N: usize, const P: usize>: Robot<N, P> {
    /// τ of 8 states.
    fn inverse_dynamics_x8(
        &self,
        q: &[[f64; 8]; N],
        qd: &[[f64; 8]; N],
        qdd: &[[f64; 8]; N],
        theta: &[f64; P],
    ) -> [[f64; 8]; N];
}

/// [`MassMatrix`] of 8 states (variant `x8`).
pub trait MassMatrixX8<const N: usize, const P: usize>: Robot<N, P> {
    /// M of 8 states: entry `[i][j][l]`.
    fn mass_matrix_x8(&self, q: &[[f64; 8]; N], theta: &[f64; P]) -> [[[f64; 8]; N]; N];
}

/// [`Gravity`] of 8 states (variant `x8`).
pub trait GravityX8<const N: usize, const P: usize>: Robot<N, P> {
    /// g of 8 states.
    fn gravity_x8(&self, q: &[[f64; 8]; N], theta: &[f64; P]) -> [[f64; 8]; N];
}

/// [`Regressor`] of 8 states (variant `x8`).
pub trait RegressorX8<const N: usize, const P: usize>: Robot<N, P> {
    /// Y of 8 states: entry `[i][j][l]`.
    fn regressor_x8(
        &self,
        q: &[[f64; 8]; N],
        qd: &[[f64; 8]; N],
        qdd: &[[f64; 8]; N],
    ) -> [[[f64; 8]; P]; N];
}

/// [`ForwardDynamics`] of 8 states (variant `x8`).
pub trait ForwardDynamicsX8<const N: usize, const P: usize>: Robot<N, P> {
    /// q̈ of 8 states.
    fn forward_dynamics_x8(
        &self,
        q: &[[f64; 8]; N],
        qd: &[[f64; 8]; N],
        tau: &[[f64; 8]; N],
        theta: &[f64; P],
    ) -> [[f64; 8]; N];
}

/// Every batched form, implemented by every robot that has them all.
pub trait Batched<const N: usize, const P: usize>:
    InverseDynamicsX8<N, P>
    + MassMatrixX8<N, P>
    + GravityX8<N, P>
    + RegressorX8<N, P>
    + ForwardDynamicsX8<N, P>
{
}

impl<R, const N: usize, const P: usize> Batched<N, P> for R where
    R: InverseDynamicsX8<N, P>
        + MassMatrixX8<N, P>
        + GravityX8<N, P>
        + RegressorX8<N, P>
        + ForwardDynamicsX8<N, P>
{
}

/// The inverse of a symmetric positive definite matrix by LDLᵀ (not finite if it is not).
// Indices, as in the formulas: the loops read entries of several arrays at once.
#[allow(clippy::needless_range_loop)]
pub fn spd_inverse<const N: usize>(m: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut l = [[0.0; N]; N];
    let mut d = [0.0; N];
    for j in 0..N {
        d[j] = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k] * d[k]).sum::<f64>();
        l[j][j] = 1.0;
        for i in j + 1..N {
            l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k] * d[k]).sum::<f64>()) / d[j];
        }
    }
    // Column c of the inverse solves L D Lᵀ x = e_c.
    let mut inv = [[0.0; N]; N];
    for c in 0..N {
        let mut y = [0.0; N];
        for i in 0..N {
            y[i] = if i == c { 1.0 } else { 0.0 } - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>();
        }
        let mut x = [0.0; N];
        for i in (0..N).rev() {
            x[i] = y[i] / d[i] - (i + 1..N).map(|k| l[k][i] * x[k]).sum::<f64>();
        }
        for i in 0..N {
            inv[i][c] = x[i];
        }
    }
    inv
}
