//! URDF descriptions, read leniently into the same format-neutral spec as symdyn's TOML.
//!
//! Links, joints, inertials, origins, axes, limits, dynamics and mimic are read strictly, with
//! line and column in every error; everything a dynamics reader does not use (visuals,
//! collisions, materials, `<gazebo>`, `<transmission>`, `<ros2_control>`, xacro leftovers,
//! unknown attributes) is skipped, with one warning per kind.

use std::collections::BTreeMap;
use std::path::Path;

use super::xml::{self, Element};
use crate::error::{Error, Location, Result};
use crate::model::{
    At, FrameSpec, InertialSpec, JointDynamics, JointLimits, JointSpec, JointType, LinkSpec,
    MimicSpec, RobotSpec, Transform, Vec3,
};

/// Gravity when nothing says otherwise: URDF has no gravity; ROS's convention is z up.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// The reader's state: the file, for messages, and what it skipped, by kind.
struct Reader<'a> {
    path: &'a Path,
    source: &'a str,
    skipped: BTreeMap<String, (usize, Location)>,
}

impl Reader<'_> {
    fn loc(&self, e: &Element) -> Option<Location> {
        Some(Location::from_offset(self.source, e.offset))
    }

    fn skip(&mut self, kind: String, e: &Element) {
        let loc = Location::from_offset(self.source, e.offset);
        self.skipped.entry(kind).or_insert((0, loc)).0 += 1;
    }

    /// Warns about attributes of `e` that are not in `known`.
    fn check_attrs(&mut self, e: &Element, known: &[&str]) {
        for (k, _) in &e.attrs {
            if !known.contains(&k.as_str()) && !k.starts_with("xmlns") {
                self.skip(format!("attribute `{k}` on <{}>", e.name), e);
            }
        }
    }

    fn err(&self, e: &Element, item: &str, field: &str, message: String) -> Error {
        Error::invalid(self.path, self.loc(e), item, field, message)
    }

    fn required<'e>(&self, e: &'e Element, attr: &str, item: &str) -> Result<&'e str> {
        e.attr(attr).ok_or_else(|| {
            self.err(
                e,
                item,
                attr,
                format!("<{}> needs a `{attr}` attribute", e.name),
            )
        })
    }

    fn numbers<const K: usize>(
        &self,
        e: &Element,
        attr: &str,
        item: &str,
    ) -> Result<Option<[f64; K]>> {
        let Some(text) = e.attr(attr) else {
            return Ok(None);
        };
        let field = format!("{}.{attr}", e.name);
        let values: Vec<f64> = text
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| {
                self.err(
                    e,
                    item,
                    &field,
                    format!("`{text}` is not a list of numbers"),
                )
            })?;
        let arr: [f64; K] = values.try_into().map_err(|v: Vec<f64>| {
            self.err(
                e,
                item,
                &field,
                format!("expected {K} numbers, got {} in `{text}`", v.len()),
            )
        })?;
        if arr.iter().any(|x| !x.is_finite()) {
            return Err(self.err(e, item, &field, format!("`{text}` is not finite")));
        }
        Ok(Some(arr))
    }

    fn number(&self, e: &Element, attr: &str, item: &str) -> Result<Option<f64>> {
        Ok(self.numbers::<1>(e, attr, item)?.map(|[x]| x))
    }

    fn origin(&mut self, parent: &Element, item: &str) -> Result<Transform> {
        let Some(o) = parent.child("origin") else {
            return Ok(Transform::IDENTITY);
        };
        self.check_attrs(o, &["xyz", "rpy"]);
        let xyz = self.numbers::<3>(o, "xyz", item)?.unwrap_or_default();
        let rpy = self.numbers::<3>(o, "rpy", item)?.unwrap_or_default();
        Ok(Transform::from_xyz_rpy(xyz, rpy))
    }

    fn inertial(&mut self, e: &Element, item: &str) -> Result<InertialSpec> {
        let loc = self.loc(e);
        let origin = self.origin(e, item)?;
        let mass_el = e
            .child("mass")
            .ok_or_else(|| self.err(e, item, "mass", "<inertial> needs <mass value=..>".into()))?;
        self.check_attrs(mass_el, &["value"]);
        let mass = self
            .number(mass_el, "value", item)?
            .ok_or_else(|| self.err(mass_el, item, "mass", "<mass> needs a `value`".into()))?;
        let inertia_el = e.child("inertia").ok_or_else(|| {
            self.err(
                e,
                item,
                "inertia",
                "<inertial> needs <inertia ixx=.. ..>".into(),
            )
        })?;
        let keys = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
        self.check_attrs(inertia_el, &keys);
        let mut v = [0.0; 6];
        for (k, slot) in keys.iter().zip(&mut v) {
            match self.number(inertia_el, k, item)? {
                Some(x) => *slot = x,
                // The products of inertia may be left out; the moments may not.
                None if ["ixx", "iyy", "izz"].contains(k) => {
                    return Err(self.err(inertia_el, item, k, format!("<inertia> needs `{k}`")))
                }
                None => {}
            }
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = v;
        let inertia_loc = self.loc(inertia_el);
        Ok(InertialSpec {
            mass: At::new(mass, self.loc(mass_el).or(loc)),
            com: origin.translation,
            inertia_frame: origin.rotation,
            inertia: At::new(
                [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
                inertia_loc,
            ),
        })
    }

    fn link(&mut self, e: &Element) -> Result<LinkSpec> {
        let name = self.required(e, "name", "link")?.to_owned();
        let item = format!("link `{name}`");
        self.check_attrs(e, &["name", "type"]);
        let mut inertial = None;
        for c in &e.children {
            match c.name.as_str() {
                "inertial" if inertial.is_none() => inertial = Some(self.inertial(c, &item)?),
                "inertial" => {
                    return Err(self.err(
                        c,
                        &item,
                        "inertial",
                        "a link has at most one <inertial>".into(),
                    ))
                }
                // Geometry and looks: a dynamics reader does not use them, whatever they hold.
                "visual" | "collision" => {}
                other => self.skip(format!("<{other}> in <link>"), c),
            }
        }
        Ok(LinkSpec {
            name: At::new(name, self.loc(e)),
            inertial,
        })
    }

    fn joint_type(&self, e: &Element, item: &str) -> Result<JointType> {
        let text = self.required(e, "type", item)?;
        match text {
            "revolute" | "continuous" => Ok(JointType::Revolute),
            "prismatic" => Ok(JointType::Prismatic),
            "fixed" => Ok(JointType::Fixed),
            // URDF's other types (and `spherical`, which some exporters write).
            "floating" | "planar" | "spherical" => Err(self.err(e, item, "type", format!(
                "{text} joints are not supported: symdyn supports fixed-base trees of revolute, continuous, prismatic and fixed joints"
            ))),
            other => Err(self.err(e, item, "type", format!(
                "unknown joint type `{other}`: URDF has revolute, continuous, prismatic, fixed, floating and planar"
            ))),
        }
    }

    fn link_ref(&mut self, e: &Element, tag: &str, item: &str) -> Result<At<String>> {
        let c = e
            .child(tag)
            .ok_or_else(|| self.err(e, item, tag, format!("<joint> needs <{tag} link=..>")))?;
        self.check_attrs(c, &["link"]);
        Ok(At::new(
            self.required(c, "link", item)?.to_owned(),
            self.loc(c),
        ))
    }

    fn joint(&mut self, e: &Element) -> Result<JointSpec> {
        let name = self.required(e, "name", "joint")?.to_owned();
        let item = format!("joint `{name}`");
        self.check_attrs(e, &["name", "type"]);
        let kind = self.joint_type(e, &item)?;
        let parent = self.link_ref(e, "parent", &item)?;
        let child = self.link_ref(e, "child", &item)?;
        let origin = self.origin(e, &item)?;
        // URDF's default axis is x.
        let mut axis = At::new([1.0, 0.0, 0.0], self.loc(e));
        let mut mimic = None;
        let mut dynamics = At::new(JointDynamics::default(), self.loc(e));
        let mut limits = At::new(JointLimits::default(), self.loc(e));
        for c in &e.children {
            match c.name.as_str() {
                "origin" | "parent" | "child" => {}
                "axis" => {
                    self.check_attrs(c, &["xyz"]);
                    let xyz: Vec3 = self
                        .numbers::<3>(c, "xyz", &item)?
                        .unwrap_or([1.0, 0.0, 0.0]);
                    axis = At::new(xyz, self.loc(c));
                }
                "limit" => {
                    self.check_attrs(c, &["lower", "upper", "effort", "velocity"]);
                    limits = At::new(
                        self.limits(c, &item, e.attr("type").unwrap_or(""))?,
                        self.loc(c),
                    );
                }
                "dynamics" => {
                    // `armature` is symdyn's addition: URDF has no rotor inertia.
                    self.check_attrs(c, &["damping", "friction", "armature"]);
                    let value = |k| self.number(c, k, &item).map(|x| x.unwrap_or(0.0));
                    let d = JointDynamics {
                        viscous: value("damping")?,
                        coulomb: value("friction")?,
                        offset: 0.0,
                        armature: value("armature")?,
                    };
                    dynamics = At::new(d, self.loc(c));
                }
                "mimic" => {
                    self.check_attrs(c, &["joint", "multiplier", "offset"]);
                    mimic = Some(MimicSpec {
                        joint: At::new(self.required(c, "joint", &item)?.to_owned(), self.loc(c)),
                        multiplier: self.number(c, "multiplier", &item)?.unwrap_or(1.0),
                        offset: self.number(c, "offset", &item)?.unwrap_or(0.0),
                    });
                }
                "calibration" | "safety_controller" => {}
                other => self.skip(format!("<{other}> in <joint>"), c),
            }
        }
        Ok(JointSpec {
            name: At::new(name, self.loc(e)),
            kind,
            parent,
            child,
            origin,
            axis: Some(axis),
            mimic,
            dynamics,
            limits,
        })
    }

    /// `<limit>`: a continuous joint has no position limits, and an effort or velocity of 0 (the
    /// URDF default) means none was given.
    fn limits(&self, c: &Element, item: &str, kind: &str) -> Result<JointLimits> {
        let given = |x: Option<f64>| x.filter(|&x| x != 0.0).unwrap_or(f64::INFINITY);
        let mut l = JointLimits {
            velocity: given(self.number(c, "velocity", item)?),
            effort: given(self.number(c, "effort", item)?),
            ..JointLimits::default()
        };
        let (lower, upper) = (
            self.number(c, "lower", item)?,
            self.number(c, "upper", item)?,
        );
        if kind != "continuous" && (lower.is_some() || upper.is_some()) {
            l.lower = lower.unwrap_or(0.0);
            l.upper = upper.unwrap_or(0.0);
        }
        Ok(l)
    }

    fn warnings(&self) -> Vec<String> {
        self.skipped
            .iter()
            .map(|(kind, (count, loc))| {
                format!(
                    "{}:{}:{}: skipped {kind} ({count}×): a dynamics reader does not use it",
                    self.path.display(),
                    loc.line,
                    loc.column
                )
            })
            .collect()
    }
}

/// Parses URDF text into a spec named `name` with the given gravity and no frames.
pub fn parse_urdf(
    path: &Path,
    source: &str,
    name: At<String>,
    gravity: [f64; 3],
) -> Result<RobotSpec> {
    let root = xml::parse(path, source)?;
    let mut r = Reader {
        path,
        source,
        skipped: BTreeMap::new(),
    };
    if root.name != "robot" {
        return Err(Error::syntax(
            path,
            r.loc(&root),
            format!("a URDF file's root element is <robot>, not <{}>", root.name),
        ));
    }
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for c in &root.children {
        match c.name.as_str() {
            "link" => links.push(r.link(c)?),
            "joint" => joints.push(r.joint(c)?),
            // Top-level materials only name colours for visuals.
            "material" => {}
            kind if kind.starts_with("xacro:") => {
                r.skip("xacro leftovers (run xacro first)".into(), c)
            }
            other => r.skip(format!("<{other}>"), c),
        }
    }
    // A bare URDF's robot is named after the file; its errors point at <robot>.
    let name = At::new(name.value, name.location.or(r.loc(&root)));
    let mut spec = RobotSpec::new(path, name, gravity);
    spec.links = links;
    spec.joints = joints;
    spec.warnings = r.warnings();
    Ok(spec)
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
