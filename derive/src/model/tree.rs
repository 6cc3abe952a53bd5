//! Building the model from a spec: the tree is checked, walked depth first from the root, fixed
//! joints merge links into bodies, mimic joints are resolved onto independent coordinates.

use std::collections::BTreeMap;

use super::math::{mat_mul, norm, snap, transpose};
use super::validate::{self, Merged};
use super::{
    Body, Frame, InertialSpec, JointDynamics, JointKind, JointSpec, JointType, LinkSpec, Model,
    RobotSpec, Transform, PARAMS_PER_BODY,
};
use crate::error::{Error, Location, Result};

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

fn merged(link: &str) -> Merged {
    Merged {
        link: link.to_owned(),
        params: [0.0; PARAMS_PER_BODY],
        links: Vec::new(),
        mass_at: None,
        inertia_at: None,
    }
}

/// What a walk of the tree finds.
struct Walk<'s> {
    /// Where each link sits: (body it is fixed to, link frame in that body's frame).
    placement: BTreeMap<&'s str, (Option<usize>, Transform)>,
    bodies: Vec<Body>,
    /// The merged inertial data of each body, and of the root body.
    masses: Vec<Merged>,
    root_mass: Merged,
    /// The joint behind each body.
    joint_of_body: Vec<usize>,
    /// Links reached from the root.
    reached: usize,
}

impl Walk<'_> {
    /// Adds link `link`'s inertia, placed at `link_tf`, to the body it is fixed to.
    fn merge(&mut self, body: Option<usize>, link: &str, spec: &LinkSpec, link_tf: &Transform) {
        let acc = match body {
            Some(b) => &mut self.masses[b],
            None => &mut self.root_mass,
        };
        if let Some(inertial) = &spec.inertial {
            acc.links.push(link.to_owned());
            for (a, x) in acc.params.iter_mut().zip(link_params(inertial, link_tf)) {
                *a += x;
            }
            acc.mass_at = acc.mass_at.or(inertial.mass.location);
            acc.inertia_at = acc.inertia_at.or(inertial.inertia.location);
        }
    }
}

impl RobotSpec {
    fn err(&self, location: Option<Location>, item: String, field: &str, message: String) -> Error {
        Error::invalid(&self.path, location, item, field, message)
    }

    /// An error about the whole robot, placed where the robot is named (TOML) or opened (URDF).
    fn robot_err(&self, field: &str, message: &str) -> Error {
        self.err(
            self.name.location,
            format!("robot `{}`", self.name.value),
            field,
            message.into(),
        )
    }

    /// Values that no merging can make sense of: NaN or infinite inertial data.
    fn check_finite(&self, link: &LinkSpec) -> Result<()> {
        let Some(i) = &link.inertial else {
            return Ok(());
        };
        let item = format!("link `{}`", link.name.value);
        if !i.mass.value.is_finite() {
            let msg = format!("mass must be finite and ≥ 0, got {}", i.mass.value);
            return Err(self.err(i.mass.location, item, "mass", msg));
        }
        if i.com.iter().any(|x| !x.is_finite()) {
            return Err(self.err(
                i.mass.location,
                item,
                "com",
                "centre of mass is not finite".into(),
            ));
        }
        if i.inertia.value.iter().flatten().any(|x| !x.is_finite()) {
            return Err(self.err(
                i.inertia.location,
                item,
                "inertia",
                "inertia is not finite".into(),
            ));
        }
        Ok(())
    }

    fn check_joint(&self, joint: &JointSpec, links: &BTreeMap<&str, usize>) -> Result<()> {
        let item = format!("joint `{}`", joint.name.value);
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
        if joint.kind == JointType::Fixed {
            return Ok(());
        }
        self.check_dynamics(joint, &item)?;
        match &joint.axis {
            None => Err(self.err(
                joint.name.location,
                item,
                "axis",
                "a moving joint needs an axis".into(),
            )),
            Some(axis)
                if !(norm(axis.value) > 1e-12) || axis.value.iter().any(|x| !x.is_finite()) =>
            {
                Err(self.err(
                    axis.location,
                    item,
                    "axis",
                    format!("axis {:?} is zero or not finite", axis.value),
                ))
            }
            _ => Ok(()),
        }
    }

    /// Friction and armature must be finite, and all but the offset non-negative; limits must
    /// be ordered and positive.
    fn check_dynamics(&self, joint: &JointSpec, item: &str) -> Result<()> {
        let d = &joint.dynamics.value;
        let signed = [
            ("viscous", d.viscous, false),
            ("coulomb", d.coulomb, false),
            ("offset", d.offset, true),
            ("armature", d.armature, false),
        ];
        for (field, x, may_be_negative) in signed {
            if !x.is_finite() || (!may_be_negative && x < 0.0) {
                let want = if may_be_negative {
                    "finite"
                } else {
                    "finite and ≥ 0"
                };
                let msg = format!("{field} must be {want}, got {x}");
                return Err(self.err(joint.dynamics.location, item.into(), field, msg));
            }
        }
        let l = &joint.limits.value;
        let err =
            |field: &str, msg: String| self.err(joint.limits.location, item.into(), field, msg);
        if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
            return Err(err(
                "lower",
                format!(
                    "lower limit {} is above the upper limit {}",
                    l.lower, l.upper
                ),
            ));
        }
        for (field, x) in [
            ("velocity", l.velocity),
            ("acceleration", l.acceleration),
            ("effort", l.effort),
        ] {
            if !(x > 0.0) {
                return Err(err(field, format!("{field} limit must be > 0, got {x}")));
            }
        }
        Ok(())
    }

    /// Link indices by name and the parent joint of each link, with the tree's local checks.
    fn index(&self) -> Result<(BTreeMap<&str, usize>, BTreeMap<&str, usize>)> {
        let mut links: BTreeMap<&str, usize> = BTreeMap::new();
        for (i, link) in self.links.iter().enumerate() {
            if links.insert(&link.name.value, i).is_some() {
                let item = format!("link `{}`", link.name.value);
                return Err(self.err(
                    link.name.location,
                    item,
                    "name",
                    "duplicate link name".into(),
                ));
            }
            self.check_finite(link)?;
        }
        if self.links.is_empty() {
            return Err(self.robot_err("links", "no links"));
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
            self.check_joint(joint, &links)?;
            if let Some(&other) = parent_joint.get(joint.child.value.as_str()) {
                let msg = format!(
                    "link `{}` already has parent joint `{}`: a kinematic tree has one parent per link (closed loops are not supported)",
                    joint.child.value, self.joints[other].name.value
                );
                return Err(self.err(joint.child.location, item, "child", msg));
            }
            parent_joint.insert(&joint.child.value, j);
        }
        Ok((links, parent_joint))
    }

    fn root(&self, parent_joint: &BTreeMap<&str, usize>) -> Result<&LinkSpec> {
        let roots: Vec<&LinkSpec> = self
            .links
            .iter()
            .filter(|l| !parent_joint.contains_key(l.name.value.as_str()))
            .collect();
        match roots.as_slice() {
            [root] => Ok(root),
            [] => Err(self.robot_err("joints", "every link has a parent: the joints form a cycle")),
            [a, b, ..] => Err(self.err(
                b.name.location,
                format!("link `{}`", b.name.value),
                "name",
                format!(
                    "two root links, `{}` and `{}`: a description is one tree; connect them with a joint",
                    a.name.value, b.name.value
                ),
            )),
        }
    }

    fn body_of(&self, joint: &JointSpec, parent: Option<usize>, origin: Transform) -> Body {
        let a = joint.axis.as_ref().expect("checked in index").value;
        let n = norm(a);
        Body {
            link: joint.child.value.clone(),
            joint: joint.name.value.clone(),
            parent,
            kind: if joint.kind == JointType::Revolute {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            },
            axis: [a[0] / n, a[1] / n, a[2] / n].map(snap),
            origin,
            params: [0.0; PARAMS_PER_BODY],
            coordinate: 0,
            multiplier: 1.0,
            offset: 0.0,
        }
    }

    /// Walks the tree depth first from `root`, siblings in file order, numbering each moving
    /// body when its child link is reached (so each subtree is contiguous, parents first) and
    /// merging every link's inertia into the body it is fixed to.
    fn walk<'s>(&'s self, root: &'s LinkSpec, links: &BTreeMap<&str, usize>) -> Walk<'s> {
        let mut children: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (j, joint) in self.joints.iter().enumerate() {
            children.entry(&joint.parent.value).or_default().push(j);
        }
        let mut w = Walk {
            placement: BTreeMap::from([(root.name.value.as_str(), (None, Transform::IDENTITY))]),
            bodies: Vec::new(),
            masses: Vec::new(),
            root_mass: merged(&root.name.value),
            joint_of_body: Vec::new(),
            reached: 0,
        };
        let mut pending: BTreeMap<&str, (usize, Option<usize>, Transform)> = BTreeMap::new();
        // Push in reverse, pop in order.
        let mut stack: Vec<&str> = vec![&root.name.value];
        while let Some(link) = stack.pop() {
            w.reached += 1;
            if let Some((j, parent, joint_tf)) = pending.remove(link) {
                w.bodies
                    .push(self.body_of(&self.joints[j], parent, joint_tf));
                w.masses.push(merged(link));
                w.joint_of_body.push(j);
                w.placement
                    .insert(link, (Some(w.bodies.len() - 1), Transform::IDENTITY));
            }
            let (body, link_tf) = w.placement[link];
            w.merge(body, link, &self.links[links[link]], &link_tf);
            let kids = children.get(link).cloned().unwrap_or_default();
            for &j in &kids {
                let joint = &self.joints[j];
                let child = joint.child.value.as_str();
                let joint_tf = link_tf.compose(&joint.origin).snapped();
                if joint.kind == JointType::Fixed {
                    w.placement.insert(child, (body, joint_tf));
                } else {
                    pending.insert(child, (j, body, joint_tf));
                    w.placement.insert(child, (None, Transform::IDENTITY));
                }
            }
            stack.extend(
                kids.iter()
                    .rev()
                    .map(|&j| self.joints[j].child.value.as_str()),
            );
        }
        w
    }

    /// Validates the tree and builds the model: depth-first from the root, parents before
    /// children, siblings in file order; fixed joints merge their child into the parent body.
    pub fn build(&self) -> Result<Model> {
        let (links, parent_joint) = self.index()?;
        let root = self.root(&parent_joint)?;
        let Walk {
            placement,
            mut bodies,
            masses,
            root_mass,
            joint_of_body,
            reached,
        } = self.walk(root, &links);
        if reached != self.links.len() {
            let lost = self
                .links
                .iter()
                .find(|l| !placement.contains_key(l.name.value.as_str()))
                .expect("some link was not reached");
            return Err(self.err(
                lost.name.location,
                format!("link `{}`", lost.name.value),
                "name",
                "link is not reachable from the root: its joints form a cycle".into(),
            ));
        }
        if bodies.is_empty() {
            return Err(self.robot_err("joints", "no revolute or prismatic joint: nothing moves"));
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(self.robot_err("gravity", "gravity is not finite"));
        }
        let mut warnings = self.warnings.clone();
        warnings.extend(validate::check(self, &masses, &root_mass)?);
        for (b, m) in bodies.iter_mut().zip(&masses) {
            b.params = m.params;
        }
        let coordinates = self.resolve_mimics(&mut bodies, &joint_of_body)?;
        let coordinate_joints: Vec<&JointSpec> = joint_of_body
            .iter()
            .map(|&j| &self.joints[j])
            .filter(|j| j.mimic.is_none())
            .collect();
        for j in joint_of_body.iter().map(|&j| &self.joints[j]) {
            if j.mimic.is_some() && j.dynamics.value != JointDynamics::default() {
                warnings.push(format!(
                    "joint `{}`: friction and armature of a mimic joint are not modelled",
                    j.name.value
                ));
            }
        }
        let frames = self.frames(&placement)?;
        Ok(Model {
            name: self.name.value.clone(),
            source: self.path.clone(),
            gravity: self.gravity,
            bodies,
            frames,
            coordinates,
            joint_dynamics: coordinate_joints.iter().map(|j| j.dynamics.value).collect(),
            limits: coordinate_joints.iter().map(|j| j.limits.value).collect(),
            warnings,
            sources: self.sources.clone(),
            floating: self.floating,
            root: super::RootBody {
                link: root_mass.link.clone(),
                params: root_mass.params,
            },
        })
    }

    /// Gives every body its coordinate: independent joints in body order, mimic joints the
    /// coordinate of the joint they follow (through chains of mimics), and returns the
    /// independent joints' names.
    fn resolve_mimics(&self, bodies: &mut [Body], joint_of_body: &[usize]) -> Result<Vec<String>> {
        let body_of_joint: BTreeMap<&str, usize> = joint_of_body
            .iter()
            .enumerate()
            .map(|(b, &j)| (self.joints[j].name.value.as_str(), b))
            .collect();
        let mut coordinates = Vec::new();
        let mut coordinate_of_body = vec![None; bodies.len()];
        for (b, &j) in joint_of_body.iter().enumerate() {
            if self.joints[j].mimic.is_none() {
                coordinate_of_body[b] = Some(coordinates.len());
                coordinates.push(self.joints[j].name.value.clone());
            }
        }
        for b in 0..bodies.len() {
            let (mut mult, mut off, mut at) = (1.0, 0.0, b);
            let mut seen = vec![b];
            while let Some(m) = &self.joints[joint_of_body[at]].mimic {
                let item = format!("joint `{}`", self.joints[joint_of_body[at]].name.value);
                let Some(&target) = body_of_joint.get(m.joint.value.as_str()) else {
                    let msg = format!(
                        "`{}` is not a revolute, continuous or prismatic joint of this robot",
                        m.joint.value
                    );
                    return Err(self.err(m.joint.location, item, "mimic", msg));
                };
                if seen.contains(&target) {
                    return Err(self.err(
                        m.joint.location,
                        item,
                        "mimic",
                        "mimic joints follow each other in a cycle".into(),
                    ));
                }
                seen.push(target);
                // q_at = m · q_target + o, and q_target = mult' q + off' further up.
                off += mult * m.offset;
                mult *= m.multiplier;
                at = target;
            }
            if !(mult.is_finite() && off.is_finite()) {
                return Err(self.robot_err("mimic", "a mimic multiplier or offset is not finite"));
            }
            bodies[b].coordinate =
                coordinate_of_body[at].expect("the chain ends at an independent joint");
            bodies[b].multiplier = mult;
            bodies[b].offset = off;
        }
        Ok(coordinates)
    }

    fn frames(&self, placement: &BTreeMap<&str, (Option<usize>, Transform)>) -> Result<Vec<Frame>> {
        let mut frames: Vec<Frame> = Vec::new();
        for f in &self.frames {
            let item = format!("frame `{}`", f.name.value);
            if frames.iter().any(|g| g.name == f.name.value) {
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
        Ok(frames)
    }
}
