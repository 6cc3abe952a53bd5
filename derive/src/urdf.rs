//! URDF descriptions, read with urdf-rs into the same format-neutral spec as symdyn's TOML.
//!
//! revolute and continuous joints are revolute, prismatic is prismatic, fixed merges the child
//! into its parent; floating, planar and spherical joints and `<mimic>` are refused by name.

use std::path::Path;

use crate::error::{Error, Location, Result};
use crate::model::{
    rpy_matrix, At, FrameSpec, InertialSpec, JointSpec, JointType, LinkSpec, RobotSpec, Transform,
};

/// Gravity when nothing says otherwise: URDF has no gravity; ROS's convention is z up.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Where `name="..."` of an element first appears, for messages (urdf-rs keeps no positions).
fn locate(source: &str, tag: &str, name: &str) -> Option<Location> {
    let needle_a = format!("name=\"{name}\"");
    let needle_b = format!("name='{name}'");
    let mut from = 0;
    while let Some(i) = source[from..].find(&format!("<{tag}")) {
        let start = from + i;
        let end = source[start..]
            .find('>')
            .map_or(source.len(), |e| start + e);
        let head = &source[start..end];
        if head.contains(&needle_a) || head.contains(&needle_b) {
            return Some(Location::from_offset(source, start));
        }
        from = end;
    }
    None
}

/// Parses URDF text into a spec named `name` with the given gravity and no frames.
pub fn parse_urdf(
    path: &Path,
    source: &str,
    name: At<String>,
    gravity: [f64; 3],
) -> Result<RobotSpec> {
    let robot = urdf_rs::read_from_string(source)
        .map_err(|e| Error::syntax(path, None, format!("not valid URDF: {e}")))?;
    let links = robot
        .links
        .iter()
        .map(|l| {
            let loc = locate(source, "link", &l.name);
            let i = &l.inertial;
            let t = &i.inertia;
            LinkSpec {
                name: At::new(l.name.clone(), loc),
                // urdf-rs gives a link without <inertial> zero mass and inertia: massless.
                inertial: Some(InertialSpec {
                    mass: At::new(i.mass.value, loc),
                    com: *i.origin.xyz,
                    inertia_frame: rpy_matrix(*i.origin.rpy),
                    inertia: At::new(
                        [
                            [t.ixx, t.ixy, t.ixz],
                            [t.ixy, t.iyy, t.iyz],
                            [t.ixz, t.iyz, t.izz],
                        ],
                        loc,
                    ),
                }),
            }
        })
        .collect();
    let mut joints = Vec::new();
    for j in &robot.joints {
        let loc = locate(source, "joint", &j.name);
        let item = format!("joint `{}`", j.name);
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointType::Revolute,
            urdf_rs::JointType::Prismatic => JointType::Prismatic,
            urdf_rs::JointType::Fixed => JointType::Fixed,
            ref other => {
                return Err(Error::invalid(
                    path,
                    loc,
                    item,
                    "type",
                    format!("{other:?} joints are not supported: symdyn supports revolute, continuous, prismatic and fixed").to_lowercase(),
                ))
            }
        };
        if j.mimic.is_some() {
            return Err(Error::invalid(
                path,
                loc,
                item,
                "mimic",
                "<mimic> couples joints, which symdyn does not support: every moving joint is an independent coordinate",
            ));
        }
        joints.push(JointSpec {
            name: At::new(j.name.clone(), loc),
            kind,
            parent: At::new(j.parent.link.clone(), loc),
            child: At::new(j.child.link.clone(), loc),
            origin: Transform::from_xyz_rpy(*j.origin.xyz, *j.origin.rpy),
            axis: Some(At::new(*j.axis.xyz, loc)),
        });
    }
    Ok(RobotSpec {
        path: path.to_owned(),
        name,
        gravity,
        links,
        joints,
        frames: Vec::new(),
        check_triangle: true,
    })
}

/// A bare `.urdf` file: named after the file, default gravity, one frame per leaf link (named
/// like the link) and `ee` for the leaf when there is only one.
pub fn parse_urdf_file(path: &Path, source: &str) -> Result<RobotSpec> {
    let stem = path
        .file_stem()
        .map(|s| {
            s.to_string_lossy()
                .to_lowercase()
                .replace(['-', ' ', '.'], "_")
        })
        .unwrap_or_default();
    let mut spec = parse_urdf(path, source, At::new(stem, None), DEFAULT_GRAVITY)?;
    let leaves: Vec<String> = spec
        .links
        .iter()
        .filter(|l| !spec.joints.iter().any(|j| j.parent.value == l.name.value))
        .map(|l| l.name.value.clone())
        .collect();
    for leaf in &leaves {
        spec.frames.push(FrameSpec {
            name: At::new(leaf.clone(), None),
            link: At::new(leaf.clone(), None),
            origin: Transform::IDENTITY,
        });
    }
    if let [leaf] = leaves.as_slice() {
        if leaf != "ee" {
            spec.frames.push(FrameSpec {
                name: At::new("ee".into(), None),
                link: At::new(leaf.clone(), None),
                origin: Transform::IDENTITY,
            });
        }
    }
    Ok(spec)
}
