//! Bad descriptions get errors that name the file, the item, the field and the line.

use std::path::Path;

const GOOD: &str = r#"
name = "arm"
gravity = [0.0, 0.0, -9.81]

[[links]]
name = "base"

[[links]]
name = "l1"
inertial = { mass = 1.0, com = [0.1, 0.0, 0.0], inertia = { ixx = 0.01, iyy = 0.01, izz = 0.01 } }

[[links]]
name = "l2"
inertial = { mass = 1.0, com = [0.1, 0.0, 0.0], inertia = { ixx = 0.01, iyy = 0.01, izz = 0.01 } }

[[joints]]
name = "j1"
type = "revolute"
parent = "base"
child = "l1"
axis = [0.0, 0.0, 1.0]

[[joints]]
name = "j2"
type = "prismatic"
parent = "l1"
child = "l2"
origin = { xyz = [0.5, 0.0, 0.0] }
axis = [1.0, 0.0, 0.0]

[[frames]]
name = "ee"
link = "l2"
"#;

fn error_of(text: &str) -> String {
    match symdyn_derive::parse(Path::new("robots/arm.toml"), text) {
        Ok(_) => panic!("description was accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[track_caller]
fn assert_error(text: &str, parts: &[&str]) {
    let msg = error_of(text);
    for p in parts {
        assert!(msg.contains(p), "error message {msg:?} lacks {p:?}");
    }
}

#[test]
fn good_description_builds() {
    let m = symdyn_derive::parse(Path::new("robots/arm.toml"), GOOD).unwrap();
    assert_eq!(m.dof(), 2);
    assert_eq!(m.joint_names(), ["j1", "j2"]);
    assert_eq!(m.param_count(), 20);
}

#[test]
fn negative_mass_names_link_field_and_line() {
    let text = GOOD.replacen("mass = 1.0", "mass = -1.0", 1);
    assert_error(
        &text,
        &["robots/arm.toml:10:21", "body `l1`", "field `mass`", "-1"],
    );
}

#[test]
fn non_positive_semidefinite_inertia_is_rejected() {
    let text = GOOD.replacen("ixx = 0.01, iyy = 0.01", "ixx = -0.01, iyy = 0.01", 1);
    assert_error(
        &text,
        &[
            "arm.toml:10:",
            "body `l1`",
            "field `inertia`",
            "positive semi-definite",
        ],
    );
}

/// A triangle violation is a warning; `strict = true`, or the older
/// `check_triangle_inequality = true`, makes it an error.
#[test]
fn triangle_inequality_warns_and_strict_refuses() {
    let text = GOOD.replacen(
        "izz = 0.01 } }\n\n[[links]]\nname = \"l2\"",
        "izz = 0.05 } }\n\n[[links]]\nname = \"l2\"",
        1,
    );
    let m = symdyn_derive::parse(Path::new("robots/arm.toml"), &text).unwrap();
    let w = m.warnings.join("\n");
    assert!(
        w.contains("body `l1`")
            && w.contains("triangle inequality")
            && w.contains("robots/arm.toml:10:"),
        "{w}"
    );
    for key in ["strict = true", "check_triangle_inequality = true"] {
        let strict = text.replacen("gravity =", &format!("{key}\ngravity ="), 1);
        assert_error(
            &strict,
            &["body `l1`", "field `inertia`", "triangle inequality"],
        );
    }
    let forced = symdyn_derive::parse_with(Path::new("robots/arm.toml"), &text, true);
    assert!(forced
        .unwrap_err()
        .to_string()
        .contains("triangle inequality"));
}

#[test]
fn zero_axis_is_rejected() {
    let text = GOOD.replacen("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 0.0]", 1);
    assert_error(
        &text,
        &["arm.toml:21:", "joint `j1`", "field `axis`", "zero"],
    );
}

#[test]
fn missing_parent_link_is_rejected() {
    let text = GOOD.replacen("parent = \"l1\"", "parent = \"l9\"", 1);
    assert_error(
        &text,
        &[
            "arm.toml:26:",
            "joint `j2`",
            "field `parent`",
            "no link named `l9`",
        ],
    );
}

#[test]
fn unknown_key_is_a_syntax_error_with_position() {
    let text = GOOD.replacen(
        "type = \"revolute\"",
        "type = \"revolute\"\ndamping = 0.1",
        1,
    );
    assert_error(&text, &["arm.toml:19:", "damping"]);
}

#[test]
fn missing_field_is_reported() {
    let text = GOOD.replacen("child = \"l1\"\n", "", 1);
    assert_error(&text, &["arm.toml:", "child"]);
}

#[test]
fn unsupported_joint_type_is_reported() {
    let text = GOOD.replacen("type = \"prismatic\"", "type = \"floating\"", 1);
    assert_error(&text, &["arm.toml:25:", "floating"]);
}

#[test]
fn two_roots_are_rejected() {
    let text = format!("{GOOD}\n[[links]]\nname = \"stray\"\n");
    assert_error(&text, &["link `stray`", "two root links"]);
}

#[test]
fn cycle_is_rejected() {
    let text = format!(
        "{GOOD}\n[[joints]]\nname = \"j3\"\ntype = \"fixed\"\nparent = \"l2\"\nchild = \"base\"\n"
    );
    assert_error(&text, &["cycle"]);
}

#[test]
fn second_parent_is_rejected() {
    let text = format!(
        "{GOOD}\n[[joints]]\nname = \"j3\"\ntype = \"fixed\"\nparent = \"base\"\nchild = \"l2\"\n"
    );
    assert_error(
        &text,
        &[
            "joint `j3`",
            "field `child`",
            "already has parent joint `j2`",
        ],
    );
}

#[test]
fn unknown_frame_link_is_rejected() {
    let text = GOOD.replacen("link = \"l2\"", "link = \"hand\"", 1);
    assert_error(
        &text,
        &["frame `ee`", "field `link`", "no link named `hand`"],
    );
}

#[test]
fn bad_robot_name_is_rejected() {
    let text = GOOD.replacen("name = \"arm\"", "name = \"My Arm\"", 1);
    assert_error(&text, &["robot `My Arm`", "field `name`"]);
}

#[test]
fn fixed_joint_merges_child_into_parent() {
    // A 1 kg point-like tool fixed 0.2 m along x of l2 adds m = 1 and m·cx = 1·(0.1 + 0.2) ... to l2.
    let text = format!(
        "{GOOD}\n[[links]]\nname = \"tool\"\ninertial = {{ mass = 1.0, com = [0.0, 0.0, 0.0], inertia = {{ ixx = 0.0, iyy = 0.0, izz = 0.0 }} }}\n\n[[joints]]\nname = \"mount\"\ntype = \"fixed\"\nparent = \"l2\"\nchild = \"tool\"\norigin = {{ xyz = [0.2, 0.0, 0.0] }}\n"
    );
    let m = symdyn_derive::parse(Path::new("robots/arm.toml"), &text).unwrap();
    assert_eq!(m.dof(), 2);
    let p = m.bodies[1].params;
    assert!((p[0] - 2.0).abs() < 1e-15);
    assert!((p[1] - (0.1 + 0.2)).abs() < 1e-15);
    // Izz about the l2 origin: 0.01 + 1·0.1² + 1·0.2²
    assert!((p[9] - (0.01 + 0.01 + 0.04)).abs() < 1e-15);
}
