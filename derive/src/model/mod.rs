//! The kinematic tree every description format is read into: moving bodies in depth-first
//! order with their joint and standard inertial parameters, fixed joints merged away.
//!
//! The parameter convention, everywhere in symdyn: ten per moving body,
//! `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, the inertia tensor taken about the
//! body frame's origin in body-frame axes (tensor entries, so `Ixy = −∫ x y dm`).

mod math;
mod tree;
mod validate;

use std::path::{Path, PathBuf};

use crate::error::Location;

pub use math::{symmetric_eigenvalues, Mat3, Transform, Vec3};

pub use symdyn_core::{
    JointKind, JointLimits, FRICTION_PARAMS_PER_JOINT, FRICTION_SUFFIXES, PARAMS_PER_BODY,
    PARAM_SUFFIXES,
};

/// A value with the place in the source it came from.
#[derive(Clone, Debug)]
pub struct At<T> {
    pub value: T,
    pub location: Option<Location>,
}

impl<T> At<T> {
    pub fn new(value: T, location: Option<Location>) -> Self {
        At { value, location }
    }
}

/// Inertial data of a link as the formats give it: mass, centre of mass in the link frame,
/// and the inertia tensor about the centre of mass in axes `inertia_frame` (relative to the
/// link frame; identity for symdyn's TOML, the `<inertial><origin rpy>` for URDF).
#[derive(Clone, Debug)]
pub struct InertialSpec {
    pub mass: At<f64>,
    pub com: Vec3,
    pub inertia_frame: Mat3,
    pub inertia: At<Mat3>,
}

#[derive(Clone, Debug)]
pub struct LinkSpec {
    pub name: At<String>,
    pub inertial: Option<InertialSpec>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    Prismatic,
    Fixed,
}

#[derive(Clone, Debug)]
pub struct JointSpec {
    pub name: At<String>,
    pub kind: JointType,
    pub parent: At<String>,
    pub child: At<String>,
    pub origin: Transform,
    /// Joint axis in the joint (child) frame; may be missing for fixed joints.
    pub axis: Option<At<Vec3>>,
    /// URDF's `<mimic>`: this joint's value is `multiplier · q_joint + offset`.
    pub mimic: Option<MimicSpec>,
    /// Friction and rotor inertia (URDF `<dynamics>`, TOML `dynamics`), where they were written.
    pub dynamics: At<JointDynamics>,
    /// Limits (URDF `<limit>`, TOML `limit`), where they were written.
    pub limits: At<JointLimits>,
}

/// A joint's friction and reflected rotor inertia, the model of the friction regressor:
/// τ_f = fv q̇ + fc sign(q̇) + fo + ia q̈ (per joint, with sign 0 = 0).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointDynamics {
    /// Viscous coefficient fv (URDF `damping`), N·m·s/rad or N·s/m.
    pub viscous: f64,
    /// Coulomb level fc (URDF `friction`), N·m or N.
    pub coulomb: f64,
    /// Constant offset fo (a torque-sensor bias or an unbalanced cable), N·m or N.
    pub offset: f64,
    /// Armature ia: the rotor inertia seen at the joint, kg·m² or kg.
    pub armature: f64,
}

impl JointDynamics {
    /// `[fv, fc, fo, ia]`, the order of the friction parameters φ.
    pub fn params(&self) -> [f64; FRICTION_PARAMS_PER_JOINT] {
        [self.viscous, self.coulomb, self.offset, self.armature]
    }
}

#[derive(Clone, Debug)]
pub struct MimicSpec {
    pub joint: At<String>,
    pub multiplier: f64,
    pub offset: f64,
}

#[derive(Clone, Debug)]
pub struct FrameSpec {
    pub name: At<String>,
    pub link: At<String>,
    pub origin: Transform,
}

/// A description in the format-neutral form: what the TOML, URDF and DH readers produce.
#[derive(Clone, Debug)]
pub struct RobotSpec {
    pub path: PathBuf,
    pub name: At<String>,
    pub gravity: Vec3,
    pub links: Vec<LinkSpec>,
    pub joints: Vec<JointSpec>,
    pub frames: Vec<FrameSpec>,
    /// Strict mode: warnings (triangle-inequality violations) become errors.
    pub strict: bool,
    /// What the reader skipped or doubted, for the user.
    pub warnings: Vec<String>,
    /// Every file read, the description first (for `rerun-if-changed`).
    pub sources: Vec<PathBuf>,
    /// A floating base: the root link moves freely (TOML `floating = true`, or the reader's
    /// option).
    pub floating: bool,
}

impl RobotSpec {
    pub fn new(path: &Path, name: At<String>, gravity: Vec3) -> Self {
        RobotSpec {
            path: path.to_owned(),
            name,
            gravity,
            links: Vec::new(),
            joints: Vec::new(),
            frames: Vec::new(),
            strict: false,
            warnings: Vec::new(),
            sources: vec![path.to_owned()],
            floating: false,
        }
    }
}

/// A moving body: the link (and everything fixed to it) behind one revolute or prismatic joint.
#[derive(Clone, Debug)]
pub struct Body {
    /// The body's link (after fixed joints are merged, the one nearest the root).
    pub link: String,
    /// The joint that moves the body.
    pub joint: String,
    /// Index of the parent body; `None` when the parent is the root link.
    pub parent: Option<usize>,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit joint axis in the body frame.
    pub axis: Vec3,
    /// Joint frame at q = 0 relative to the parent body frame (or the root link).
    pub origin: Transform,
    /// Nominal standard inertial parameters.
    pub params: [f64; PARAMS_PER_BODY],
    /// The joint value is `multiplier · q[coordinate] + offset` (1 and 0 unless a mimic).
    pub coordinate: usize,
    /// Gain on the coordinate (1 unless a mimic).
    pub multiplier: f64,
    /// Offset of the joint value (0 unless a mimic).
    pub offset: f64,
}

impl Body {
    /// Whether the joint follows another (a URDF `<mimic>`).
    pub fn is_mimic(&self) -> bool {
        self.multiplier != 1.0 || self.offset != 0.0
    }
}

/// A named frame rigidly attached to a body (`None`: to the root link).
#[derive(Clone, Debug)]
pub struct Frame {
    /// The frame's name.
    pub name: String,
    /// The body it is fixed to.
    pub body: Option<usize>,
    /// The frame in its body's frame.
    pub transform: Transform,
}

#[derive(Clone, Debug)]
/// A description as the generator reads it: moving bodies in depth-first order (parents first),
/// fixed joints merged, mimic joints resolved to their coordinates.
pub struct Model {
    /// The robot's name: lower case, digits and `_` (it names a Rust module).
    pub name: String,
    /// The description file.
    pub source: PathBuf,
    /// Gravity as an acceleration vector in the root frame.
    pub gravity: Vec3,
    /// The moving bodies, parents first.
    pub bodies: Vec<Body>,
    /// The named frames.
    pub frames: Vec<Frame>,
    /// Joint names of the independent coordinates, in q order.
    pub coordinates: Vec<String>,
    /// Friction and armature of each coordinate's joint, in q order.
    pub joint_dynamics: Vec<JointDynamics>,
    /// Limits of each coordinate's joint, in q order.
    pub limits: Vec<JointLimits>,
    /// Warnings for the user: skipped elements, inertias that break the triangle inequality.
    pub warnings: Vec<String>,
    /// Every file read, the description first.
    pub sources: Vec<PathBuf>,
    /// Whether the root link floats free: q = [x, y, z, qx, qy, qz, qw, joints] and
    /// v = [v_base, ω_base, q̇] in base axes, and the root is a body with parameters of its own.
    pub floating: bool,
    /// The root link and the links fixed to it: the base body of a floating robot.
    pub root: RootBody,
}

/// The root link with the links fixed to it merged in.
#[derive(Clone, Debug)]
pub struct RootBody {
    /// The root link's name.
    pub link: String,
    /// Its standard inertial parameters, about the root frame's origin.
    pub params: [f64; PARAMS_PER_BODY],
}

impl Model {
    /// Independent coordinates: moving joints that are not mimics.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Standard inertial parameters: 10 per moving body.
    pub fn param_count(&self) -> usize {
        self.moving_links().count() * PARAMS_PER_BODY
    }

    /// The links with parameters in θ, with them: the base first if it floats, then the bodies.
    pub fn moving_links(&self) -> impl Iterator<Item = (&str, &[f64; PARAMS_PER_BODY])> {
        let base = self
            .floating
            .then_some((self.root.link.as_str(), &self.root.params));
        base.into_iter()
            .chain(self.bodies.iter().map(|b| (b.link.as_str(), &b.params)))
    }

    /// θ of the description, body by body.
    pub fn nominal_params(&self) -> Vec<f64> {
        self.moving_links().flat_map(|(_, p)| *p).collect()
    }

    /// The joint of each coordinate, in q order.
    pub fn joint_names(&self) -> Vec<String> {
        self.coordinates.clone()
    }

    /// φ: `[fv, fc, fo, ia]` per coordinate, in q order.
    pub fn nominal_friction(&self) -> Vec<f64> {
        self.joint_dynamics
            .iter()
            .flat_map(|d| d.params())
            .collect()
    }

    /// `<joint>.fv`, `<joint>.fc`, `<joint>.fo`, `<joint>.ia` per coordinate.
    pub fn friction_param_names(&self) -> Vec<String> {
        self.coordinates
            .iter()
            .flat_map(|j| FRICTION_SUFFIXES.iter().map(move |s| format!("{j}.{s}")))
            .collect()
    }

    /// `<link>.<suffix>` for each entry of θ.
    pub fn param_names(&self) -> Vec<String> {
        self.moving_links()
            .flat_map(|(link, _)| PARAM_SUFFIXES.iter().map(move |s| format!("{link}.{s}")))
            .collect()
    }
}
