//! Denavit–Hartenberg tables as a TOML shorthand, standard or modified (Craig / Khalil), with
//! per-link inertial data in the DH link frame, turned into the format-neutral spec.
//!
//! Links are named `link1`..`linkN` (frame i of the table) on a root `base`; joints `joint1`...

use serde::Deserialize;

use crate::model::{
    At, InertialSpec, JointDynamics, JointLimits, JointSpec, JointType, LinkSpec, Mat3, Transform,
    Vec3,
};

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// T = Rz(θ) Tz(d) Tx(a) Rx(α): joint i turns about z_{i−1}.
    Standard,
    /// Craig's T = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i): joint i turns about z_i; row i holds
    /// α_{i−1}, a_{i−1}, d_i, θ_i.
    Modified,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug, Default)]
#[serde(rename_all = "lowercase")]
pub enum DhJoint {
    #[default]
    Revolute,
    Prismatic,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct DhInertia {
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    #[serde(default)]
    pub ixy: f64,
    #[serde(default)]
    pub ixz: f64,
    #[serde(default)]
    pub iyz: f64,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct DhRow {
    #[serde(default)]
    pub a: f64,
    #[serde(default)]
    pub alpha: f64,
    #[serde(default)]
    pub d: f64,
    /// Joint-angle offset (revolute) or the angle itself (prismatic).
    #[serde(default)]
    pub theta: f64,
    #[serde(default, rename = "type")]
    pub kind: DhJoint,
    pub mass: toml::Spanned<f64>,
    pub com: Vec3,
    /// About the centre of mass, in the DH link frame.
    pub inertia: toml::Spanned<DhInertia>,
    /// The joint's friction and armature, as for a TOML joint.
    pub dynamics: Option<toml::Spanned<super::toml::Dynamics>>,
    /// The joint's limits, as for a TOML joint.
    pub limit: Option<toml::Spanned<super::toml::Limit>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct DhTable {
    pub convention: Convention,
    pub links: Vec<DhRow>,
}

fn rot_x(a: f64) -> Transform {
    let (s, c) = a.sin_cos();
    Transform {
        rotation: [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        translation: [0.0; 3],
    }
}

fn rot_z(t: f64) -> Transform {
    let (s, c) = t.sin_cos();
    Transform {
        rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    }
}

fn trans(x: f64, y: f64, z: f64) -> Transform {
    Transform {
        rotation: Transform::IDENTITY.rotation,
        translation: [x, y, z],
    }
}

/// The inertial data of one row, in DH frame i.
fn row_inertial(row: &DhRow, loc: &dyn Fn(usize) -> crate::error::Location) -> InertialSpec {
    let t = row.inertia.get_ref();
    let inertia: Mat3 = [
        [t.ixx, t.ixy, t.ixz],
        [t.ixy, t.iyy, t.iyz],
        [t.ixz, t.iyz, t.izz],
    ];
    InertialSpec {
        mass: At::new(*row.mass.get_ref(), Some(loc(row.mass.span().start))),
        com: row.com,
        inertia_frame: Transform::IDENTITY.rotation,
        inertia: At::new(inertia, Some(loc(row.inertia.span().start))),
    }
}

fn joint(
    name: At<String>,
    kind: JointType,
    parent: &str,
    child: At<String>,
    origin: Transform,
) -> JointSpec {
    JointSpec {
        dynamics: At::new(JointDynamics::default(), name.location),
        limits: At::new(JointLimits::default(), name.location),
        name,
        kind,
        parent: At::new(parent.to_owned(), None),
        child,
        origin,
        axis: (kind != JointType::Fixed).then(|| At::new([0.0, 0.0, 1.0], None)),
        mimic: None,
    }
}

/// A row's friction, armature and limits onto its joint.
fn extras(joint: &mut JointSpec, row: &DhRow, loc: &dyn Fn(usize) -> crate::error::Location) {
    let at = |span: std::ops::Range<usize>| loc(span.start);
    if let Some(d) = &row.dynamics {
        joint.dynamics = super::toml::dynamics_at(d, Some(at(d.span())));
    }
    if let Some(l) = &row.limit {
        joint.limits = super::toml::limits_at(l, Some(at(l.span())));
    }
}

/// Links and joints of a DH table; `loc` turns a byte offset into a location.
pub(crate) fn links_and_joints(
    table: &DhTable,
    loc: &dyn Fn(usize) -> crate::error::Location,
) -> (Vec<LinkSpec>, Vec<JointSpec>) {
    let mut links = vec![LinkSpec {
        name: At::new("base".into(), None),
        inertial: None,
    }];
    let mut joints = Vec::new();
    let mut parent = "base".to_string();
    for (k, row) in table.links.iter().enumerate() {
        let i = k + 1;
        let inertial = Some(row_inertial(row, loc));
        let kind = if row.kind == DhJoint::Prismatic {
            JointType::Prismatic
        } else {
            JointType::Revolute
        };
        // For a prismatic joint θ is a constant rotation and d the offset of the coordinate.
        let name = At::new(format!("link{i}"), Some(loc(row.mass.span().start)));
        let joint_name = At::new(format!("joint{i}"), name.location);
        match table.convention {
            Convention::Modified => {
                // The joint turns about z of its own frame, which is frame i of the table.
                let origin = rot_x(row.alpha)
                    .compose(&trans(row.a, 0.0, 0.0))
                    .compose(&rot_z(row.theta))
                    .compose(&trans(0.0, 0.0, row.d));
                joints.push(joint(joint_name, kind, &parent, name.clone(), origin));
                extras(joints.last_mut().expect("just pushed"), row, loc);
            }
            Convention::Standard => {
                // The joint turns about z_{i−1}: a massless joint-frame link carries the motion and
                // frame i (with the link's inertia) is fixed to it by Rz(θ) Tz(d) Tx(a) Rx(α).
                let rotor = At::new(format!("link{i}_joint"), None);
                joints.push(joint(
                    joint_name,
                    kind,
                    &parent,
                    rotor.clone(),
                    Transform::IDENTITY,
                ));
                extras(joints.last_mut().expect("just pushed"), row, loc);
                let fixed = rot_z(row.theta)
                    .compose(&trans(0.0, 0.0, row.d))
                    .compose(&trans(row.a, 0.0, 0.0))
                    .compose(&rot_x(row.alpha));
                let dh = At::new(format!("link{i}_dh"), None);
                joints.push(joint(
                    dh,
                    JointType::Fixed,
                    &rotor.value,
                    name.clone(),
                    fixed,
                ));
                links.push(LinkSpec {
                    name: rotor,
                    inertial: None,
                });
            }
        }
        links.push(LinkSpec {
            name: name.clone(),
            inertial,
        });
        parent = name.value.clone();
    }
    (links, joints)
}
