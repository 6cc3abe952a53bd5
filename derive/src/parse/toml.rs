//! symdyn's TOML description format: URDF's links, joints and origins written as TOML, plus
//! gravity and named frames. Reading turns it into a [`RobotSpec`] with source positions.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::error::{Error, Location, Result};
use crate::model::{
    At, FrameSpec, InertialSpec, JointDynamics, JointLimits, JointSpec, JointType, LinkSpec,
    RobotSpec, Transform, Vec3,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Spanned<String>,
    gravity: Vec3,
    /// A URDF file (relative to this one) that gives the links and joints.
    urdf: Option<Spanned<String>>,
    /// Strict mode: inertias that break the triangle inequality are errors, not warnings.
    strict: Option<bool>,
    /// A floating base: the root link moves freely (q gains the base pose, v its twist).
    floating: Option<bool>,
    /// The older spelling: `check_triangle_inequality = true` is `strict = true`.
    check_triangle_inequality: Option<Spanned<bool>>,
    /// A DH table that gives the links and joints.
    dh: Option<super::dh::DhTable>,
    #[serde(default)]
    links: Vec<Spanned<Link>>,
    #[serde(default)]
    joints: Vec<Spanned<Joint>>,
    #[serde(default)]
    frames: Vec<Spanned<Frame>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Link {
    name: Spanned<String>,
    inertial: Option<Inertial>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Inertial {
    mass: Spanned<f64>,
    com: Vec3,
    inertia: Spanned<Inertia>,
}

/// Inertia about the centre of mass, link-frame axes; products of inertia default to zero.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Inertia {
    ixx: f64,
    iyy: f64,
    izz: f64,
    #[serde(default)]
    ixy: f64,
    #[serde(default)]
    ixz: f64,
    #[serde(default)]
    iyz: f64,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Origin {
    #[serde(default)]
    xyz: Vec3,
    #[serde(default)]
    rpy: Vec3,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Joint {
    name: Spanned<String>,
    #[serde(rename = "type")]
    kind: Kind,
    parent: Spanned<String>,
    child: Spanned<String>,
    #[serde(default)]
    origin: Origin,
    axis: Option<Spanned<Vec3>>,
    dynamics: Option<Spanned<Dynamics>>,
    limit: Option<Spanned<Limit>>,
}

/// Joint friction and armature (all default to 0): τ_f = viscous q̇ + coulomb sign q̇ + offset +
/// armature q̈.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct Dynamics {
    #[serde(default)]
    viscous: f64,
    #[serde(default)]
    coulomb: f64,
    #[serde(default)]
    offset: f64,
    #[serde(default)]
    armature: f64,
}

/// Joint limits; a missing one is unlimited.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct Limit {
    lower: Option<f64>,
    upper: Option<f64>,
    velocity: Option<f64>,
    acceleration: Option<f64>,
    effort: Option<f64>,
}

/// A `dynamics` table as the spec's value, located at `location`.
pub(super) fn dynamics_at(d: &Spanned<Dynamics>, location: Option<Location>) -> At<JointDynamics> {
    let v = d.get_ref();
    let value = JointDynamics {
        viscous: v.viscous,
        coulomb: v.coulomb,
        offset: v.offset,
        armature: v.armature,
    };
    At::new(value, location)
}

/// A `limit` table as the spec's value, located at `location`.
pub(super) fn limits_at(l: &Spanned<Limit>, location: Option<Location>) -> At<JointLimits> {
    let v = l.get_ref();
    let none = JointLimits::default();
    let value = JointLimits {
        lower: v.lower.unwrap_or(none.lower),
        upper: v.upper.unwrap_or(none.upper),
        velocity: v.velocity.unwrap_or(none.velocity),
        acceleration: v.acceleration.unwrap_or(none.acceleration),
        effort: v.effort.unwrap_or(none.effort),
    };
    At::new(value, location)
}

/// The spec's dynamics and limits of a joint from the optional tables, located at the table
/// (or at the joint when there is none).
fn extras(
    source: &str,
    joint_at: Option<Location>,
    dynamics: Option<&Spanned<Dynamics>>,
    limit: Option<&Spanned<Limit>>,
) -> (At<JointDynamics>, At<JointLimits>) {
    let loc = |offset: usize| Some(Location::from_offset(source, offset));
    let d = dynamics.map_or(At::new(JointDynamics::default(), joint_at), |d| {
        dynamics_at(d, loc(d.span().start))
    });
    let l = limit.map_or(At::new(JointLimits::default(), joint_at), |l| {
        limits_at(l, loc(l.span().start))
    });
    (d, l)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Frame {
    name: Spanned<String>,
    link: Spanned<String>,
    #[serde(default)]
    origin: Origin,
}

fn at<T: Clone>(source: &str, s: &Spanned<T>) -> At<T> {
    At::new(
        s.get_ref().clone(),
        Some(Location::from_offset(source, s.span().start)),
    )
}

fn link(source: &str, l: &Link) -> LinkSpec {
    LinkSpec {
        name: at(source, &l.name),
        inertial: l.inertial.as_ref().map(|i| {
            let t = i.inertia.get_ref();
            InertialSpec {
                mass: at(source, &i.mass),
                com: i.com,
                inertia_frame: Transform::IDENTITY.rotation,
                inertia: At::new(
                    [
                        [t.ixx, t.ixy, t.ixz],
                        [t.ixy, t.iyy, t.iyz],
                        [t.ixz, t.iyz, t.izz],
                    ],
                    Some(Location::from_offset(source, i.inertia.span().start)),
                ),
            }
        }),
    }
}

fn joint(source: &str, j: &Joint) -> JointSpec {
    let name = at(source, &j.name);
    let (dynamics, limits) = extras(source, name.location, j.dynamics.as_ref(), j.limit.as_ref());
    JointSpec {
        name,
        dynamics,
        limits,
        kind: match j.kind {
            Kind::Revolute | Kind::Continuous => JointType::Revolute,
            Kind::Prismatic => JointType::Prismatic,
            Kind::Fixed => JointType::Fixed,
        },
        parent: at(source, &j.parent),
        child: at(source, &j.child),
        origin: Transform::from_xyz_rpy(j.origin.xyz, j.origin.rpy),
        axis: j.axis.as_ref().map(|a| at(source, a)),
        mimic: None,
    }
}

fn frame(source: &str, f: &Frame) -> FrameSpec {
    FrameSpec {
        name: at(source, &f.name),
        link: at(source, &f.link),
        origin: Transform::from_xyz_rpy(f.origin.xyz, f.origin.rpy),
    }
}

/// `strict`, or else the older `check_triangle_inequality`, which asked for the same check; both
/// default to false now that a triangle violation is a warning.
fn strict_mode(file: &File) -> bool {
    file.strict
        .or(file
            .check_triangle_inequality
            .as_ref()
            .map(|s| *s.get_ref()))
        .unwrap_or(false)
}

/// Deserialises TOML, keeping the key path of an error (`links[1].inertial.mass`; empty when
/// the text is not TOML at all).
pub fn from_toml<T: serde::de::DeserializeOwned>(
    source: &str,
) -> std::result::Result<T, (toml::de::Error, String)> {
    serde_path_to_error::deserialize(toml::Deserializer::new(source)).map_err(|e| {
        // toml's Spanned<T> shows up in the path as a private field: drop it.
        let key = e
            .path()
            .to_string()
            .replace(".$__serde_spanned_private_value", "");
        (e.into_inner(), if key == "." { String::new() } else { key })
    })
}

/// A TOML message with the key it is about, if known.
pub fn with_key(key: &str, message: &str) -> String {
    if key.is_empty() {
        message.to_owned()
    } else {
        format!("field `{key}`: {message}")
    }
}

/// Parses a TOML description; `path` is used in messages only.
pub fn parse_toml(path: &Path, source: &str) -> Result<RobotSpec> {
    let file: File = from_toml(source).map_err(|(e, key)| {
        let location = e.span().map(|s| Location::from_offset(source, s.start));
        Error::syntax(path, location, with_key(&key, e.message().trim()))
    })?;
    let links = file
        .links
        .iter()
        .map(|l| link(source, l.get_ref()))
        .collect();
    let joints = file
        .joints
        .iter()
        .map(|j| joint(source, j.get_ref()))
        .collect();
    let frames = file
        .frames
        .iter()
        .map(|f| frame(source, f.get_ref()))
        .collect();
    let mut spec = RobotSpec::new(path, at(source, &file.name), file.gravity);
    spec.links = links;
    spec.joints = joints;
    spec.frames = frames;
    spec.strict = strict_mode(&file);
    spec.floating = file.floating.unwrap_or(false);
    let loc = |offset: usize| Location::from_offset(source, offset);
    let item = format!("robot `{}`", spec.name.value);
    if let (Some(_), Some(u)) = (&file.dh, &file.urdf) {
        return Err(Error::invalid(
            path,
            Some(loc(u.span().start)),
            item,
            "urdf",
            "a description has either `urdf` or `dh`, not both",
        ));
    }
    if (file.urdf.is_some() || file.dh.is_some())
        && !(spec.links.is_empty() && spec.joints.is_empty())
    {
        let field = if file.urdf.is_some() { "urdf" } else { "dh" };
        return Err(Error::invalid(
            path,
            None,
            item,
            field,
            format!("`{field}` gives the links and joints: the file cannot also list [[links]] or [[joints]]"),
        ));
    }
    if let Some(u) = &file.urdf {
        let urdf_path = path.parent().unwrap_or(Path::new("")).join(u.get_ref());
        let text = std::fs::read_to_string(&urdf_path).map_err(|e| Error::io(&urdf_path, e))?;
        let mut urdf = super::urdf::parse_urdf(&urdf_path, &text, spec.name.clone(), spec.gravity)?;
        urdf.frames = std::mem::take(&mut spec.frames);
        urdf.strict = spec.strict;
        urdf.floating = spec.floating;
        urdf.sources.insert(0, path.to_owned());
        return Ok(urdf);
    }
    if let Some(dh) = &file.dh {
        let (links, joints) = super::dh::links_and_joints(dh, &loc);
        spec.links = links;
        spec.joints = joints;
    }
    Ok(spec)
}
