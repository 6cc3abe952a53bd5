//! The kinematic tree every description format is read into: moving bodies in depth-first
//! order with their joint and standard inertial parameters, fixed joints merged away.
//!
//! The parameter convention, everywhere in symdyn: ten per moving body,
//! `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, the inertia tensor taken about the
//! body frame's origin in body-frame axes (tensor entries, so `Ixy = −∫ x y dm`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::error::{Error, Location, Result};

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

/// Parameters per moving body.
pub const PARAMS_PER_BODY: usize = 10;

/// Names of the ten per-body parameters, in order.
pub const PARAM_SUFFIXES: [&str; PARAMS_PER_BODY] = [
    "m", "mcx", "mcy", "mcz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz",
];

/// A rigid transform: `x_parent = rotation · x_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub rotation: Mat3,
    pub translation: Vec3,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// URDF's origin: translation `xyz`, then fixed-axis roll, pitch, yaw (R = Rz(y) Ry(p) Rx(r)).
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Self {
        Transform {
            rotation: rpy_matrix(rpy),
            translation: xyz,
        }
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: add(self.apply_rotation(other.translation), self.translation),
        }
    }

    pub fn apply_rotation(&self, v: Vec3) -> Vec3 {
        mat_vec(&self.rotation, v)
    }

    pub fn apply(&self, p: Vec3) -> Vec3 {
        add(self.apply_rotation(p), self.translation)
    }

    /// Snaps entries within 1e-15 of 0 or ±1 to the exact value, so that origins written with
    /// rounded π/2 still give the structural zeros that keep the generated code small.
    pub fn snapped(mut self) -> Self {
        for row in &mut self.rotation {
            for x in row.iter_mut() {
                *x = snap(*x);
            }
        }
        for x in &mut self.translation {
            *x = snap(*x);
        }
        self
    }
}

fn snap(x: f64) -> f64 {
    for target in [0.0, 1.0, -1.0] {
        if (x - target).abs() < 1e-15 {
            return target;
        }
    }
    x
}

pub fn rpy_matrix([r, p, y]: Vec3) -> Mat3 {
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

pub fn transpose(a: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

pub fn mat_vec(a: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn norm(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Eigenvalues of a symmetric 3×3 matrix (cyclic Jacobi; exact enough for validation).
pub fn symmetric_eigenvalues(a: &Mat3) -> Vec3 {
    let mut m = *a;
    for _ in 0..50 {
        let off = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
        if off < 1e-30 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            r[p][p] = c;
            r[q][q] = c;
            r[p][q] = s;
            r[q][p] = -s;
            m = mat_mul(&transpose(&r), &mat_mul(&m, &r));
        }
    }
    [m[0][0], m[1][1], m[2][2]]
}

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
    /// Check the triangle inequality of link inertias (positive semi-definiteness is always checked).
    pub check_triangle: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// A moving body: the link (and everything fixed to it) behind one revolute or prismatic joint.
#[derive(Clone, Debug)]
pub struct Body {
    pub link: String,
    pub joint: String,
    pub parent: Option<usize>,
    pub kind: JointKind,
    /// Unit joint axis in the body frame.
    pub axis: Vec3,
    /// Joint frame at q = 0 relative to the parent body frame (or the root link).
    pub origin: Transform,
    /// Nominal standard inertial parameters.
    pub params: [f64; PARAMS_PER_BODY],
}

/// A named frame rigidly attached to a body (`None`: to the root link).
#[derive(Clone, Debug)]
pub struct Frame {
    pub name: String,
    pub body: Option<usize>,
    pub transform: Transform,
}

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub source: PathBuf,
    /// Gravity as an acceleration vector in the root frame.
    pub gravity: Vec3,
    pub bodies: Vec<Body>,
    pub frames: Vec<Frame>,
}

impl Model {
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    pub fn param_count(&self) -> usize {
        self.bodies.len() * PARAMS_PER_BODY
    }

    pub fn nominal_params(&self) -> Vec<f64> {
        self.bodies.iter().flat_map(|b| b.params).collect()
    }

    pub fn joint_names(&self) -> Vec<String> {
        self.bodies.iter().map(|b| b.joint.clone()).collect()
    }

    pub fn param_names(&self) -> Vec<String> {
        self.bodies
            .iter()
            .flat_map(|b| {
                PARAM_SUFFIXES
                    .iter()
                    .map(move |s| format!("{}.{s}", b.link))
            })
            .collect()
    }
}

/// Standard parameters, about the body origin in body axes, of a link whose frame is `link_in_body`.
fn link_params(inertial: &InertialSpec, link_in_body: &Transform) -> [f64; PARAMS_PER_BODY] {
    let m = inertial.mass.value;
    let c = link_in_body.apply(inertial.com);
    let r = mat_mul(&link_in_body.rotation, &inertial.inertia_frame);
    let ic = mat_mul(&r, &mat_mul(&inertial.inertia.value, &transpose(&r)));
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    // Parallel-axis theorem: I_o = I_c + m (|c|² E − c cᵀ).
    let io = |i: usize, j: usize| ic[i][j] + m * (if i == j { cc } else { 0.0 } - c[i] * c[j]);
    [
        m,
        m * c[0],
        m * c[1],
        m * c[2],
        io(0, 0),
        io(0, 1),
        io(1, 1),
        io(0, 2),
        io(1, 2),
        io(2, 2),
    ]
}

impl RobotSpec {
    fn err(&self, location: Option<Location>, item: String, field: &str, message: String) -> Error {
        Error::invalid(&self.path, location, item, field, message)
    }

    fn check_inertial(&self, link: &LinkSpec) -> Result<()> {
        let Some(inertial) = &link.inertial else {
            return Ok(());
        };
        let item = format!("link `{}`", link.name.value);
        let m = inertial.mass.value;
        if !m.is_finite() || m < 0.0 {
            return Err(self.err(
                inertial.mass.location,
                item,
                "mass",
                format!("mass must be finite and ≥ 0, got {m}"),
            ));
        }
        if inertial.com.iter().any(|x| !x.is_finite()) {
            return Err(self.err(
                inertial.mass.location,
                item,
                "com",
                "centre of mass is not finite".into(),
            ));
        }
        let i = &inertial.inertia.value;
        let loc = inertial.inertia.location;
        if i.iter().flatten().any(|x| !x.is_finite()) {
            return Err(self.err(loc, item, "inertia", "inertia is not finite".into()));
        }
        let scale = i[0][0].abs() + i[1][1].abs() + i[2][2].abs();
        let tol = 1e-9 * scale.max(1e-12);
        let mut e = symmetric_eigenvalues(i);
        e.sort_by(f64::total_cmp);
        if e[0] < -tol {
            return Err(self.err(
                loc,
                item,
                "inertia",
                format!("inertia about the centre of mass is not positive semi-definite (principal moments {e:?})"),
            ));
        }
        if self.check_triangle && e[2] > e[0] + e[1] + tol {
            return Err(self.err(
                loc,
                item,
                "inertia",
                format!(
                    "principal moments {e:?} break the triangle inequality (largest {} > sum of the others {}): no rigid body has them",
                    e[2],
                    e[0] + e[1]
                ),
            ));
        }
        Ok(())
    }

    /// Validates the tree and builds the model: depth-first from the root, parents before
    /// children, siblings in file order; fixed joints merge their child into the parent body.
    pub fn build(&self) -> Result<Model> {
        let mut links: BTreeMap<&str, usize> = BTreeMap::new();
        for (i, link) in self.links.iter().enumerate() {
            if links.insert(&link.name.value, i).is_some() {
                return Err(self.err(
                    link.name.location,
                    format!("link `{}`", link.name.value),
                    "name",
                    "duplicate link name".into(),
                ));
            }
            self.check_inertial(link)?;
        }
        if self.links.is_empty() {
            return Err(self.err(
                None,
                format!("robot `{}`", self.name.value),
                "links",
                "no links".into(),
            ));
        }
        let mut joint_names = BTreeMap::new();
        let mut parent_joint: BTreeMap<&str, usize> = BTreeMap::new();
        for (j, joint) in self.joints.iter().enumerate() {
            let item = format!("joint `{}`", joint.name.value);
            if joint_names.insert(joint.name.value.as_str(), j).is_some() {
                return Err(self.err(
                    joint.name.location,
                    item,
                    "name",
                    "duplicate joint name".into(),
                ));
            }
            for (field, end) in [("parent", &joint.parent), ("child", &joint.child)] {
                if !links.contains_key(end.value.as_str()) {
                    return Err(self.err(
                        end.location,
                        item,
                        field,
                        format!("no link named `{}`", end.value),
                    ));
                }
            }
            if joint.parent.value == joint.child.value {
                return Err(self.err(
                    joint.child.location,
                    item,
                    "child",
                    "a link cannot be its own parent".into(),
                ));
            }
            if let Some(&other) = parent_joint.get(joint.child.value.as_str()) {
                return Err(self.err(
                    joint.child.location,
                    item,
                    "child",
                    format!(
                        "link `{}` already has parent joint `{}`: a kinematic tree has one parent per link (closed loops are not supported)",
                        joint.child.value, self.joints[other].name.value
                    ),
                ));
            }
            parent_joint.insert(&joint.child.value, j);
            if joint.kind != JointType::Fixed {
                match &joint.axis {
                    None => {
                        return Err(self.err(
                            joint.name.location,
                            item,
                            "axis",
                            "a moving joint needs an axis".into(),
                        ))
                    }
                    Some(axis)
                        if !(norm(axis.value) > 1e-12)
                            || axis.value.iter().any(|x| !x.is_finite()) =>
                    {
                        return Err(self.err(
                            axis.location,
                            item,
                            "axis",
                            format!("axis {:?} is zero or not finite", axis.value),
                        ))
                    }
                    _ => {}
                }
            }
        }
        let roots: Vec<&LinkSpec> = self
            .links
            .iter()
            .filter(|l| !parent_joint.contains_key(l.name.value.as_str()))
            .collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => {
                return Err(self.err(
                    None,
                    format!("robot `{}`", self.name.value),
                    "joints",
                    "every link has a parent: the joints form a cycle".into(),
                ))
            }
            [a, b, ..] => {
                return Err(self.err(
                    b.name.location,
                    format!("link `{}`", b.name.value),
                    "name",
                    format!(
                        "two root links, `{}` and `{}`: a description is one tree; connect them with a joint",
                        a.name.value, b.name.value
                    ),
                ))
            }
        };

        let mut children: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (j, joint) in self.joints.iter().enumerate() {
            children.entry(&joint.parent.value).or_default().push(j);
        }

        // Where each link sits: (body it is fixed to, link frame in that body's frame).
        let mut placement: BTreeMap<&str, (Option<usize>, Transform)> = BTreeMap::new();
        let mut bodies: Vec<Body> = Vec::new();
        placement.insert(&root.name.value, (None, Transform::IDENTITY));
        let mut stack: Vec<&str> = vec![&root.name.value];
        let mut order: Vec<&str> = Vec::new();
        while let Some(link) = stack.pop() {
            order.push(link);
            let (body, link_tf) = placement[link];
            if let Some(link_spec) = self.links.get(links[link]) {
                if let (Some(b), Some(inertial)) = (body, &link_spec.inertial) {
                    let p = link_params(inertial, &link_tf);
                    for (acc, x) in bodies[b].params.iter_mut().zip(p) {
                        *acc += x;
                    }
                }
            }
            let kids = children.get(link).cloned().unwrap_or_default();
            for &j in kids.iter().rev() {
                let joint = &self.joints[j];
                let child = joint.child.value.as_str();
                let joint_tf = link_tf.compose(&joint.origin).snapped();
                let placed = match joint.kind {
                    JointType::Fixed => (body, joint_tf),
                    kind => {
                        let a = joint.axis.as_ref().expect("checked above").value;
                        let n = norm(a);
                        let axis = [a[0] / n, a[1] / n, a[2] / n].map(snap);
                        bodies.push(Body {
                            link: child.to_owned(),
                            joint: joint.name.value.clone(),
                            parent: body,
                            kind: if kind == JointType::Revolute {
                                JointKind::Revolute
                            } else {
                                JointKind::Prismatic
                            },
                            axis,
                            origin: joint_tf,
                            params: [0.0; PARAMS_PER_BODY],
                        });
                        (Some(bodies.len() - 1), Transform::IDENTITY)
                    }
                };
                placement.insert(child, placed);
            }
            // Depth first with siblings in file order: push in reverse, pop in order.
            for &j in kids.iter().rev() {
                stack.push(&self.joints[j].child.value);
            }
        }
        // Bodies were numbered when their joint was met, which is breadth-of-siblings order;
        // renumber depth-first so that each subtree is contiguous and parents come first.
        let mut dfs_index: Vec<usize> = Vec::new();
        for link in &order {
            if let Some(b) = bodies.iter().position(|b| b.link == *link) {
                dfs_index.push(b);
            }
        }
        let mut new_of_old = vec![0; bodies.len()];
        for (new, &old) in dfs_index.iter().enumerate() {
            new_of_old[old] = new;
        }
        let mut sorted: Vec<Body> = dfs_index.iter().map(|&old| bodies[old].clone()).collect();
        for b in &mut sorted {
            b.parent = b.parent.map(|p| new_of_old[p]);
        }
        for (link, (body, _)) in placement.iter_mut() {
            let _ = link;
            *body = body.map(|b| new_of_old[b]);
        }
        if order.len() != self.links.len() {
            let lost = self
                .links
                .iter()
                .find(|l| !placement.contains_key(l.name.value.as_str()))
                .unwrap();
            return Err(self.err(
                lost.name.location,
                format!("link `{}`", lost.name.value),
                "name",
                "link is not reachable from the root: its joints form a cycle".into(),
            ));
        }

        let mut frames = Vec::new();
        let mut frame_names = BTreeMap::new();
        for f in &self.frames {
            let item = format!("frame `{}`", f.name.value);
            if frame_names.insert(f.name.value.clone(), ()).is_some() {
                return Err(self.err(f.name.location, item, "name", "duplicate frame name".into()));
            }
            let Some(&(body, link_tf)) = placement.get(f.link.value.as_str()) else {
                return Err(self.err(
                    f.link.location,
                    item,
                    "link",
                    format!("no link named `{}`", f.link.value),
                ));
            };
            frames.push(Frame {
                name: f.name.value.clone(),
                body,
                transform: link_tf.compose(&f.origin).snapped(),
            });
        }
        if sorted.is_empty() {
            return Err(self.err(
                None,
                format!("robot `{}`", self.name.value),
                "joints",
                "no revolute or prismatic joint: nothing moves".into(),
            ));
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(self.err(
                None,
                format!("robot `{}`", self.name.value),
                "gravity",
                "gravity is not finite".into(),
            ));
        }
        Ok(Model {
            name: self.name.value.clone(),
            source: self.path.clone(),
            gravity: self.gravity,
            bodies: sorted,
            frames,
        })
    }
}
