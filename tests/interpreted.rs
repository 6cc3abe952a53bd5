//! Description files run without compiling them: the interpreted derivation equals the
//! generated code, and a scenario whose `robot` is a file runs like one naming the robot.

use std::path::{Path, PathBuf};

use symdyn::dynamics::Interpreted;
use symdyn::prelude::*;
use symdyn::simulation::run_scenario;
use symdyn::simulation::Scenario;
use symdyn_shipped::Puma560;

use crate::common::*;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Same graph, same operations: the tape and the compiled code agree to rounding (1e-13
/// relative allows for the compiler's evaluation order of the emitted expressions).
#[test]
fn interpreted_puma_equals_generated() {
    let interp = Interpreted::<6, 60>::load(&root().join("generated/robots/puma560.toml")).unwrap();
    let robot = Puma560;
    assert_eq!(interp.joint_names(), robot.joint_names());
    assert_eq!(interp.nominal_params(), robot.nominal_params());
    assert_eq!(interp.bodies(), robot.bodies());
    let mut rng = rng(21);
    for _ in 0..10 {
        let (q, qd, qdd) = (
            vector::<6>(&mut rng, 3.0),
            vector::<6>(&mut rng, 2.0),
            vector::<6>(&mut rng, 2.0),
        );
        let theta = physical_params::<60>(&mut rng);
        let t = 1e-13;
        assert_close(
            "τ",
            &interp.inverse_dynamics(&q, &qd, &qdd, &theta),
            &robot.inverse_dynamics(&q, &qd, &qdd, &theta),
            t,
            None,
        );
        assert_close(
            "M",
            &interp.mass_matrix(&q, &theta).concat(),
            &robot.mass_matrix(&q, &theta).concat(),
            t,
            None,
        );
        assert_close(
            "C",
            &interp.coriolis_matrix(&q, &qd, &theta).concat(),
            &robot.coriolis_matrix(&q, &qd, &theta).concat(),
            t,
            None,
        );
        assert_close(
            "g",
            &interp.gravity(&q, &theta),
            &robot.gravity(&q, &theta),
            t,
            None,
        );
        assert_close(
            "Y",
            &interp.regressor(&q, &qd, &qdd).concat(),
            &robot.regressor(&q, &qd, &qdd).concat(),
            t,
            None,
        );
        assert_close(
            "Y_sl",
            &interp.regressor_sl(&q, &qd, &qd, &qdd).concat(),
            &robot.regressor_sl(&q, &qd, &qd, &qdd).concat(),
            t,
            None,
        );
        // The interpreter solves M q̈ = τ − h through M⁻¹, the generated code by an unrolled
        // block LDLᵀ: both to rounding times M's condition number (below 1e4 for physical θ here).
        let tau = interp.inverse_dynamics(&q, &qd, &qdd, &theta);
        assert_close(
            "forward dynamics",
            &interp.forward_dynamics(&q, &qd, &tau, &theta),
            &robot.forward_dynamics(&q, &qd, &tau, &theta),
            1e-8,
            Some(max_abs(&qdd).max(1.0)),
        );
        // Rows as vectors (their length is the description's) against the generated arrays.
        let rows = |r: &[Vec<f64>]| r.concat();
        assert_close(
            "Y_base",
            &rows(&interp.base_regressor(&q, &qd, &qdd)),
            &robot.base_regressor(&q, &qd, &qdd).concat(),
            t,
            None,
        );
        assert_close(
            "β",
            &interp.base_params(&theta),
            &robot.base_params(&theta),
            t,
            None,
        );
        assert_eq!(interp.base_param_names(), robot.base_param_names());
        assert_eq!(
            rows(&interp.friction_regressor(&qd, &qdd)),
            robot.friction_regressor(&qd, &qdd).concat()
        );
        let (a, b) = (interp.body_poses(&q), robot.body_poses(&q));
        assert_close(
            "body poses",
            &a.iter().flat_map(|p| p.translation).collect::<Vec<_>>(),
            &b.iter().flat_map(|p| p.translation).collect::<Vec<_>>(),
            t,
            Some(1.0),
        );
        let f = robot.frame_index("ee").unwrap();
        assert_close(
            "ee",
            &interp.frame_pose(&q, f).unwrap().translation,
            &robot.frame_pose(&q, f).unwrap().translation,
            t,
            Some(1.0),
        );
    }
}

/// A scratch folder of the test's own, holding a scenario and the description it names.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("symdyn-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The paper's scenario with `robot = "my_arm.toml"`, a copy of planar_2r's description beside
/// it: every controller's metrics match the compiled run (the closed loops are stable, so
/// rounding differences of the interpreter stay at the 1e-9 level over the 10 000 steps).
#[test]
fn scenario_with_a_description_file_runs_interpreted() {
    let dir = scratch("interp");
    std::fs::copy(
        root().join("generated/robots/planar_2r.toml"),
        dir.join("my_arm.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/paper.toml")).unwrap();
    assert!(text.contains("robot = \"planar_2r\""));
    let file = dir.join("paper.toml");
    std::fs::write(
        &file,
        text.replace("robot = \"planar_2r\"", "robot = \"my_arm.toml\""),
    )
    .unwrap();
    let by_file = run_scenario(&Scenario::load(&file).unwrap(), None, &mut |_, _, _| {}).unwrap();
    let by_name = run_scenario(
        &Scenario::load(&root().join("scenarios/paper.toml")).unwrap(),
        None,
        &mut |_, _, _| {},
    )
    .unwrap();
    assert_eq!(by_file.len(), by_name.len());
    for (a, b) in by_file.iter().zip(&by_name) {
        assert_eq!(a.metrics.controller, b.metrics.controller);
        assert_close(
            "rms error after load",
            &a.metrics.rms_error_after,
            &b.metrics.rms_error_after,
            1e-9,
            None,
        );
        assert_close(
            "max torque",
            &a.metrics.max_torque,
            &b.metrics.max_torque,
            1e-9,
            None,
        );
    }
}

#[test]
fn file_robots_the_interpreter_cannot_size_get_a_clear_error() {
    let dir = scratch("mimic");
    std::fs::copy(
        root().join("tests/robots/gripper.urdf"),
        dir.join("gripper.urdf"),
    )
    .unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/paper.toml")).unwrap();
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        text.replace("robot = \"planar_2r\"", "robot = \"gripper.urdf\""),
    )
    .unwrap();
    let Err(e) = run_scenario(&Scenario::load(&file).unwrap(), None, &mut |_, _, _| {}) else {
        panic!("a mimic robot ran interpreted");
    };
    let e = e.to_string();
    assert!(
        e.contains("gripper.urdf") && e.contains("mimic") && e.contains("robot!"),
        "{e}"
    );
    std::fs::write(
        &file,
        text.replace("robot = \"planar_2r\"", "robot = \"missing.urdf\""),
    )
    .unwrap();
    let e = Scenario::load(&file).unwrap_err().to_string();
    assert!(
        e.contains("field `robot`") && e.contains("missing.urdf"),
        "{e}"
    );
}

/// `strict = true` in a scenario (or `--strict`) refuses a description whose inertias break the
/// triangle inequality; without it the same file loads and the scenario fails later, on its own
/// trajectory (the PUMA has 6 joints, the paper's trajectory 2).
#[test]
fn strict_scenarios_refuse_triangle_violations() {
    let dir = scratch("strict");
    let puma = root().join("generated/robots/puma560.toml");
    let text = std::fs::read_to_string(root().join("scenarios/paper.toml")).unwrap();
    let text = text.replace(
        "robot = \"planar_2r\"",
        &format!("robot = {:?}", puma.display().to_string()),
    );
    let file = dir.join("s.toml");
    std::fs::write(&file, format!("strict = true\n{text}")).unwrap();
    let Err(e) = run_scenario(&Scenario::load(&file).unwrap(), None, &mut |_, _, _| {}) else {
        panic!("strict mode accepted the PUMA 560's inertias");
    };
    assert!(e.to_string().contains("triangle"), "{e}");
    std::fs::write(&file, text).unwrap();
    let Err(e) = run_scenario(&Scenario::load(&file).unwrap(), None, &mut |_, _, _| {}) else {
        panic!("a 2-joint trajectory ran on a 6-joint arm");
    };
    assert!(e.to_string().contains("trajectory"), "{e}");
}

/// A plant whose M(q) is singular (here a massless distal link) stops at once with a message
/// that names the joint, and keeps the one sample it has.
#[test]
fn singular_mass_matrix_names_the_joint_that_moves_nothing() {
    let dir = scratch("singular");
    let arm = std::fs::read_to_string(root().join("generated/robots/planar_2r.toml")).unwrap();
    let i = arm.find("name = \"link2\"").unwrap();
    let j = i + arm[i..].find("inertial").unwrap();
    let k = j + arm[j..].find('\n').unwrap();
    let massless = "inertial = { mass = 0.0, com = [0.0, 0.0, 0.0], \
                    inertia = { ixx = 0.0, iyy = 0.0, izz = 0.0 } }";
    std::fs::write(
        dir.join("arm.toml"),
        format!("{}{massless}{}", &arm[..j], &arm[k..]),
    )
    .unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/paper.toml")).unwrap();
    let (a, b) = (
        text.find("[[payload]]").unwrap(),
        text.find("[controllers.ctc]").unwrap(),
    );
    let text = format!("{}{}", &text[..a], &text[b..]);
    let file = dir.join("scenario.toml");
    std::fs::write(&file, text.replace("\"planar_2r\"", "\"arm.toml\"")).unwrap();
    let scenario = Scenario::load(&file).unwrap();
    let out = run_scenario(
        &scenario,
        Some(symdyn::simulation::ControllerKind::Ctc),
        &mut |_, _, _| {},
    )
    .unwrap();
    assert!(out[0].metrics.diverged);
    assert_eq!(out[0].metrics.diverged_at, Some(0.0));
    assert_eq!(out[0].run.series.t.len(), 1);
    let msg = out[0].run.check().unwrap_err().to_string();
    assert!(
        msg.contains("joint joint2 moves no mass or inertia"),
        "{msg}"
    );
}

/// A robot name resolves to the compiled robot, to the shipped description of one not compiled
/// in (interpreted), or to an error that lists the shipped robots. The runtime the tests use
/// is the default build (the 2R compiled in); every shipped description exists.
#[test]
fn robot_names_resolve_to_compiled_robots_or_a_clear_error() {
    use symdyn::simulation::{resolve_robot, RobotSource};
    for (name, path) in symdyn::robots::SHIPPED {
        assert!(Path::new(path).is_file(), "{name}: {path}");
        let resolved = resolve_robot(name);
        if symdyn::ROBOT_NAMES.contains(name) {
            assert!(matches!(resolved, Ok(RobotSource::Generated)), "{name}");
        } else if symdyn::robots::SHIPPED_FLOATING.contains(name) {
            // A floating robot is no arm: the error says where it runs instead.
            let e = resolved.err().unwrap_or_default();
            assert!(
                e.contains("floating base") && e.contains(name),
                "{name}: {e}"
            );
        } else {
            assert!(
                matches!(&resolved, Ok(RobotSource::File(p)) if p == Path::new(path)),
                "{name}: {:?}",
                resolved.map(|_| ())
            );
        }
    }
    assert!(
        symdyn::ROBOT_NAMES.contains(&"planar_2r"),
        "the default build's robot"
    );
    let e = resolve_robot("ur6").err().unwrap();
    assert!(
        e.contains("`ur6`") && e.contains("ur5") && e.contains("panda") && !e.contains("g1"),
        "{e}"
    );
}
