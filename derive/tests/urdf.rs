//! URDF as vendors ship it: inertia checks on merged bodies (errors, warnings, strict mode),
//! tolerance at the noise level, and everything a dynamics reader does not use skipped.

use std::path::Path;

/// A two-joint arm; `{A}` is link a's inertia, `{EXTRA}` goes inside <robot>, `{VISUAL}`
/// inside link b.
const TEMPLATE: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"><inertial><mass value="1"/><inertia {BASE}/></inertial></link>
  <link name="a"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia {A}/></inertial></link>
  <link name="b">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.08" izz="0.085"/></inertial>
    {VISUAL}
  </link>
  <link name="cap"><inertial><mass value="{CAPM}"/><inertia {CAP}/></inertial></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="cap_mount" type="fixed"><parent link="a"/><child link="cap"/></joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  </joint>
  {EXTRA}
</robot>
"#;

const OK: &str = r#"ixx="0.01" iyy="0.08" izz="0.085""#;

fn urdf(parts: &[(&str, &str)]) -> String {
    let mut s = TEMPLATE.to_owned();
    for (k, v) in parts {
        s = s.replace(k, v);
    }
    for k in ["{A}", "{BASE}"] {
        s = s.replace(k, OK);
    }
    // By default the cap fixed to `a` is massless.
    s = s
        .replace("{CAPM}", "0")
        .replace("{CAP}", r#"ixx="0" iyy="0" izz="0""#);
    s.replace("{VISUAL}", "").replace("{EXTRA}", "")
}

fn parse(text: &str, strict: bool) -> Result<symdyn_derive::Model, String> {
    symdyn_derive::parse_with(Path::new("robots/two.urdf"), text, strict).map_err(|e| e.to_string())
}

#[test]
fn clean_file_loads_without_warnings() {
    let m = parse(&urdf(&[]), false).unwrap();
    assert_eq!(m.dof(), 2);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

/// Principal moments 0.01, 0.01, 0.05: positive semi-definite, but 0.05 > 0.01 + 0.01.
#[test]
fn triangle_violation_warns_and_fails_in_strict_mode() {
    let text = urdf(&[("{A}", r#"ixx="0.01" iyy="0.01" izz="0.05""#)]);
    let m = parse(&text, false).unwrap();
    let w = m.warnings.join("\n");
    assert!(
        w.contains("body `a` (with cap merged)")
            && w.contains("triangle")
            && w.contains("two.urdf:4:"),
        "{w}"
    );
    // The margin is 0.05 − 0.02 = 0.03 kg·m², named in the message.
    assert!(w.contains("3.000000e-2"), "{w}");
    let e = parse(&text, true).unwrap_err();
    assert!(
        e.contains("two.urdf:4:") && e.contains("field `inertia`") && e.contains("triangle"),
        "{e}"
    );
}

#[test]
fn non_positive_semidefinite_inertia_always_fails() {
    let text = urdf(&[("{A}", r#"ixx="-0.01" iyy="0.08" izz="0.085""#)]);
    for strict in [false, true] {
        let e = parse(&text, strict).unwrap_err();
        assert!(
            e.contains("two.urdf:4:")
                && e.contains("body `a`")
                && e.contains("positive semi-definite"),
            "{e}"
        );
    }
}

/// Link `cap` alone is not physical (a negative moment), but the body it is merged into is:
/// validity is a property of the body that enters the dynamics.
#[test]
fn merged_body_is_checked_not_its_links() {
    let text = urdf(&[
        ("{CAPM}", "2"),
        ("{CAP}", r#"ixx="-0.002" iyy="0.01" izz="0.01""#),
    ]);
    let m = parse(&text, true).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

/// Inertias at the 1e-20 noise level and principal moments of −1e-22 are within the stated
/// tolerance (1e-9 of the largest body trace, here ~0.3).
#[test]
fn noise_level_inertia_is_within_tolerance() {
    let text = urdf(&[
        ("{CAPM}", "1e-20"),
        (
            "{CAP}",
            r#"ixx="-1e-22" iyy="1e-20" izz="3e-20" ixy="2e-20""#,
        ),
    ]);
    let m = parse(&text, true).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

/// The root never moves: a non-physical root inertia is reported, not refused.
#[test]
fn root_body_is_ignored_with_a_warning() {
    let text = urdf(&[("{BASE}", r#"ixx="-1" iyy="0" izz="0""#)]);
    let m = parse(&text, true).unwrap();
    let w = m.warnings.join("\n");
    assert!(
        w.contains("root body `base`") && w.contains("ignored"),
        "{w}"
    );
}

/// Vendor extensions, xacro leftovers, unknown attributes and odd visual content load, with one
/// warning per kind of element, and leave the dynamics exactly as in the clean file.
#[test]
fn extra_xml_is_skipped_with_one_warning_per_kind() {
    let extra = r#"
  <gazebo reference="a"><material>Gazebo/Red</material></gazebo>
  <gazebo reference="b"><mu1>0.2</mu1></gazebo>
  <transmission name="t"><type>SimpleTransmission</type><joint name="j1"/></transmission>
  <ros2_control name="hw" type="system"><hardware><plugin>mock</plugin></hardware></ros2_control>
  <xacro:include filename="more.xacro"/>
  <material name="m"><color rgba="1 0 0 1"/><texture/></material>"#;
    let visual = r#"<visual vendor="x"><geometry><mesh filename="b.stl" scale="1 1"/></geometry>
      <material name="odd"><color rgba="1 0 0 1 0.5"/><texture/></material></visual>"#;
    let text = urdf(&[("{EXTRA}", extra), ("{VISUAL}", visual)]).replace(
        r#"<joint name="j1" type="revolute">"#,
        r#"<joint name="j1" type="revolute" vendor:id="7">"#,
    );
    let m = parse(&text, false).unwrap();
    let w = m.warnings.join("\n");
    for kind in [
        "<gazebo> (2×)",
        "<transmission> (1×)",
        "<ros2_control>",
        "xacro",
        "attribute `vendor:id` on <joint>",
    ] {
        assert!(w.contains(kind), "no warning {kind:?} in\n{w}");
    }
    assert_eq!(m.warnings.len(), 5, "{w}");
    let clean = parse(&urdf(&[]), false).unwrap();
    assert_eq!(m.nominal_params(), clean.nominal_params());
}

#[test]
fn errors_in_what_is_read_name_a_line() {
    let cases = [
        (
            urdf(&[]).replace(
                r#"type="revolute">
    <parent link="a"/>"#,
                r#"type="hinge">
    <parent link="a"/>"#,
            ),
            "two.urdf:14:",
            "unknown joint type `hinge`",
        ),
        (
            urdf(&[]).replace(r#"<origin xyz="1 0 0"/>"#, r#"<origin xyz="1 0"/>"#),
            "two.urdf:15:",
            "expected 3 numbers",
        ),
        (
            urdf(&[]).replace(
                r#"<mass value="1"/><inertia ixx="0.01" iyy="0.08" izz="0.085"/></inertial>
    "#,
                r#"<mass value="heavy"/><inertia ixx="0.01" iyy="0.08" izz="0.085"/></inertial>
    "#,
            ),
            "two.urdf:6:",
            "not a list of numbers",
        ),
        (
            urdf(&[]).replace("</robot>", ""),
            "two.urdf:2:",
            "never closed",
        ),
    ];
    for (text, place, what) in cases {
        let e = parse(&text, false).unwrap_err();
        assert!(
            e.contains(place) && e.contains(what),
            "{e:?} lacks {place:?} or {what:?}"
        );
    }
}

#[test]
fn mimic_errors_name_the_joint() {
    let text = urdf(&[]).replace(
        r#"<origin xyz="1 0 0"/><axis xyz="0 0 1"/>"#,
        r#"<origin xyz="1 0 0"/><axis xyz="0 0 1"/><mimic joint="j2"/>"#,
    );
    let e = parse(&text, false).unwrap_err();
    assert!(e.contains("joint `j2`") && e.contains("cycle"), "{e}");
    let text = urdf(&[]).replace(
        r#"<origin xyz="1 0 0"/><axis xyz="0 0 1"/>"#,
        r#"<origin xyz="1 0 0"/><axis xyz="0 0 1"/><mimic joint="cap_mount"/>"#,
    );
    let e = parse(&text, false).unwrap_err();
    assert!(e.contains("two.urdf:15:") && e.contains("cap_mount"), "{e}");
}

/// The published PUMA 560 data break the triangle inequality (links 1 and 3): the description
/// loads with a warning for each, with no flag, and strict mode refuses it.
#[test]
fn puma560_loads_without_the_old_flag() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots/puma560.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.contains("check_triangle_inequality"));
    let m = symdyn_derive::load(&path).unwrap();
    let tri: Vec<&String> = m
        .warnings
        .iter()
        .filter(|w| w.contains("triangle"))
        .collect();
    assert_eq!(tri.len(), 2, "{:?}", m.warnings);
    assert!(tri[0].contains("body `link1`") && tri[1].contains("body `link3`"));
    assert!(symdyn_derive::load_with(&path, true).is_err());
}

/// Errors about the whole robot point at its <robot> element.
#[test]
fn robot_level_errors_name_the_robot_line() {
    let text = "<?xml version=\"1.0\"?>\n<robot name=\"x\">\n  <link name=\"a\"/>\n</robot>\n";
    let e = parse(text, false).unwrap_err();
    assert!(
        e.contains("two.urdf:2:1") && e.contains("nothing moves"),
        "{e}"
    );
}

/// An origin printed as π/2 to 12 digits is a right angle: its rotation has exact zeros, so no
/// 1e-13 entry costs a product in every function. An angle 1e-6 away is kept as written.
#[test]
fn right_angles_printed_to_twelve_digits_are_exact() {
    let model = |rpy: &str| {
        let text = urdf(&[("{A}", OK)]).replace(
            r#"<origin xyz="1 0 0"/><axis"#,
            &format!(r#"<origin xyz="1 0 0" rpy="{rpy}"/><axis"#),
        );
        parse(&text, false).unwrap()
    };
    let snapped = model("1.570796326795 0 -3.14159265359");
    let r = snapped.bodies[1].origin.rotation;
    for row in r {
        for x in row {
            assert!(x == 0.0 || x.abs() == 1.0, "{r:?}");
        }
    }
    let kept = model("1.570795 0 0").bodies[1].origin.rotation;
    assert!(
        kept[1][1].abs() > 1e-7 && kept[1][1].abs() < 1e-5,
        "{kept:?}"
    );
}
