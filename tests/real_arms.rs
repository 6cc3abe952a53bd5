//! Real arms from DH tables and URDF: published values, format equivalences, URDF errors.

use std::path::Path;

use symdyn::prelude::*;
use symdyn_shipped::{Planar2r, Puma560};

use crate::common::*;

/// Corke's nominal PUMA configuration `qn`.
const QN: [f64; 6] = [
    0.0,
    std::f64::consts::FRAC_PI_4,
    std::f64::consts::PI,
    0.0,
    std::f64::consts::FRAC_PI_4,
    0.0,
];

/// Corke's Robotics Toolbox, `p560.gravload(qn)` at qn = [0, π/4, π, 0, π/4, 0]:
/// [0, 31.6399, 6.0351, 0, 0.0283, 0] N·m (printed to 4 decimals).
#[test]
fn puma560_gravity_matches_the_published_values() {
    let g = Puma560.gravity(&QN, &Puma560::NOMINAL_PARAMS);
    assert_close(
        "g(qn)",
        &g,
        &[0.0, 31.6399, 6.0351, 0.0, 0.0283, 0.0],
        5e-5 / 31.6399,
        Some(31.6399),
    );
    // τ at rest is the gravity load.
    let tau = Puma560.inverse_dynamics(&QN, &[0.0; 6], &[0.0; 6], &Puma560::NOMINAL_PARAMS);
    assert_close("τ(qn, 0, 0)", &tau, &g, 1e-15, Some(31.6399));
}

/// Corke's `p560.inertia(qn)` first row is [3.6594, −0.4044, 0.1006, −0.0025, 0, 0]; its diagonal
/// includes the motor inertia Jm G² (link 1: 200e-6 · 62.6111²), which is not a rigid-body
/// parameter and which symdyn's M leaves out.
#[test]
fn puma560_inertia_matches_the_published_values() {
    let m = Puma560.mass_matrix(&QN, &Puma560::NOMINAL_PARAMS);
    let armature = 200e-6 * 62.6111f64.powi(2);
    let row = [
        m[0][0] + armature,
        m[0][1],
        m[0][2],
        m[0][3],
        m[0][4],
        m[0][5],
    ];
    assert_close(
        "M(qn) row 1",
        &row,
        &[3.6594, -0.4044, 0.1006, -0.0025, 0.0, 0.0],
        5e-5 / 3.6594,
        Some(3.6594),
    );
}

fn parse(name: &str, text: &str) -> Result<symdyn_derive::Model, String> {
    symdyn_derive::parse(Path::new(name), text).map_err(|e| e.to_string())
}

const ROD: &str = "inertia = { ixx = 0.0, iyy = 0.083333333333333333, izz = 0.083333333333333333 }";

/// The paper's arm written as a standard and as a modified DH table gives the same dynamics as
/// the hand-written TOML description: three routes into one model.
#[test]
fn dh_tables_reproduce_the_planar_arm() {
    // Standard DH: frame i sits at the far end of link i, so the centre of mass is at −l/2.
    let standard = format!(
        "name = \"dh_std\"\ngravity = [0.0, -9.81, 0.0]\n[dh]\nconvention = \"standard\"\n\
         [[dh.links]]\na = 1.0\nmass = 1.0\ncom = [-0.5, 0.0, 0.0]\n{ROD}\n\
         [[dh.links]]\na = 1.0\nmass = 1.0\ncom = [-0.5, 0.0, 0.0]\n{ROD}\n"
    );
    // Modified DH: frame i sits at joint i, so the centre of mass is at +l/2.
    let modified = format!(
        "name = \"dh_mod\"\ngravity = [0.0, -9.81, 0.0]\n[dh]\nconvention = \"modified\"\n\
         [[dh.links]]\nmass = 1.0\ncom = [0.5, 0.0, 0.0]\n{ROD}\n\
         [[dh.links]]\na = 1.0\nmass = 1.0\ncom = [0.5, 0.0, 0.0]\n{ROD}\n"
    );
    let mut rng = rng(21);
    for text in [standard, modified] {
        let model = parse("robots/dh.toml", &text).unwrap();
        assert_eq!(model.dof(), 2);
        assert_eq!(model.param_names()[0], "link1.m");
        let d = symdyn_derive::__private::derive(&model);
        let theta = model.nominal_params();
        for _ in 0..10 {
            let q = vector::<2>(&mut rng, 3.0);
            let qd = vector::<2>(&mut rng, 2.0);
            let qdd = vector::<2>(&mut rng, 2.0);
            let state = symdyn_derive::__private::eval::State {
                q: &q,
                qd: &qd,
                qdd: &qdd,
                va: None,
                theta: &theta,
            };
            let e = symdyn_derive::__private::eval::evaluate(&model, &d, &state);
            let p = Planar2r::NOMINAL_PARAMS;
            assert_close(
                "M",
                &e.m.concat(),
                &flat(&Planar2r.mass_matrix(&q, &p)),
                1e-13,
                None,
            );
            assert_close("g", &e.g, &Planar2r.gravity(&q, &p), 1e-13, Some(30.0));
            assert_close(
                "τ",
                &e.tau,
                &Planar2r.inverse_dynamics(&q, &qd, &qdd, &p),
                1e-13,
                Some(30.0),
            );
        }
    }
}

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="world"/>
  <link name="a">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0.7"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.085"/>
    </inertial>
  </link>
  <link name="b">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.083333333333333333" iyz="0" izz="0.083333333333333333"/>
    </inertial>
  </link>
  <link name="sensor"/>
  <link name="tip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="j1" type="continuous">
    <parent link="world"/><child link="a"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="s" type="fixed">
    <parent link="a"/><child link="sensor"/><origin xyz="0.2 0 0"/>
  </joint>
  <joint name="t" type="fixed">
    <parent link="b"/><child link="tip"/><origin xyz="1 0 0"/>
  </joint>
</robot>
"#;

#[test]
fn urdf_is_read_with_fixed_joints_merged_and_inertia_rotated() {
    let m = parse("robots/two.urdf", URDF).unwrap();
    assert_eq!(m.name, "two");
    assert_eq!(m.joint_names(), ["j1", "j2"]);
    // Leaf links become frames; `sensor` (massless, no <inertial>) and `tip` are leaves.
    let frames: Vec<&str> = m.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(frames, ["sensor", "tip"]);
    let a = m.bodies[0].params;
    // Inertia about the centre of mass rotated by yaw 0.7 about z: the xy block turns, izz stays.
    let (s, c) = 0.7f64.sin_cos();
    let ixx = 0.01 * c * c + 0.08 * s * s;
    let ixy = (0.01 - 0.08) * s * c;
    assert!((a[4] - ixx).abs() < 1e-15, "{} vs {ixx}", a[4]);
    assert!((a[5] - ixy).abs() < 1e-15);
    assert!((a[9] - (0.085 + 0.25)).abs() < 1e-15);
    // The 0.5 kg tip is merged into b at 1 m: m = 1.5, m·cx = 0.5 + 0.5.
    let b = m.bodies[1].params;
    assert!((b[0] - 1.5).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15);
}

#[test]
fn urdf_unsupported_features_are_named() {
    let floating = URDF.replace(
        "name=\"j2\" type=\"revolute\"",
        "name=\"j2\" type=\"floating\"",
    );
    let e = parse("robots/two.urdf", &floating).unwrap_err();
    assert!(
        e.contains("two.urdf:")
            && e.contains("joint `j2`")
            && e.contains("floating")
            && e.contains("supports"),
        "{e}"
    );
    let planar = URDF.replace(
        "name=\"j2\" type=\"revolute\"",
        "name=\"j2\" type=\"planar\"",
    );
    assert!(parse("robots/two.urdf", &planar)
        .unwrap_err()
        .contains("planar"));
    let mimic = URDF.replace(
        "<axis xyz=\"0 0 1\"/>\n    <limit",
        "<axis xyz=\"0 0 1\"/><mimic joint=\"nowhere\"/>\n    <limit",
    );
    let e = parse("robots/two.urdf", &mimic).unwrap_err();
    assert!(
        e.contains("joint `j2`") && e.contains("mimic") && e.contains("nowhere"),
        "{e}"
    );
    let two_roots = URDF.replace(
        "<link name=\"sensor\"/>",
        "<link name=\"sensor\"/><link name=\"loose\"/>",
    );
    assert!(parse("robots/two.urdf", &two_roots)
        .unwrap_err()
        .contains("two root links"));
    let e = parse("robots/two.urdf", "<robot name=\"x\"><link name=\"a\"").unwrap_err();
    assert!(e.contains("two.urdf") && e.contains("URDF"), "{e}");
}

/// The shipped real arms: joint counts, and the URDF order (depth first, parents first). The
/// UR5 and the Panda are features, so their descriptions are read here, compiled in or not.
#[test]
fn shipped_real_arms_have_their_joints() {
    use symdyn::dynamics::Interpreted;
    assert_eq!(
        Puma560::JOINT_NAMES,
        ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
    );
    let shipped = |name: &str| {
        let (_, path) = symdyn::robots::SHIPPED
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap();
        std::path::PathBuf::from(path)
    };
    let ur5 = Interpreted::<6, 60>::load(&shipped("ur5")).unwrap();
    let panda = Interpreted::<7, 70>::load(&shipped("panda")).unwrap();
    assert_eq!(ur5.joint_names().len(), 6);
    assert_eq!(panda.joint_names().len(), 7);
    assert_eq!(
        ur5.bodies().iter().map(|b| b.parent).collect::<Vec<_>>(),
        [None, Some(0), Some(1), Some(2), Some(3), Some(4)]
    );
    // UR5 flange with every joint at zero, from the DH table: x = a2 + a3, y = −(d4 + d6), z = d1 − d5.
    let p = ur5
        .frame_pose(&[0.0; 6], ur5.frame_index("ee").unwrap())
        .unwrap();
    assert_close(
        "UR5 flange at q = 0",
        &p.translation,
        &[-0.81725, -0.19145, -0.005491],
        1e-12,
        Some(1.0),
    );
}
