//! The `symdyn-derive` command line: emit, stats and eval on the shipped descriptions.

use std::process::Command;

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn-derive"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("runs the binary");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn eval_prints_the_documented_json() {
    let (ok, out, err) = run(&[
        "eval",
        "generated/robots/planar_2r.toml",
        "--q",
        "0.3,-0.4",
        "--qd",
        "0.1,0.2",
        "--qdd",
        "1,-1",
        "--v",
        "0.5,0.5",
        "--a",
        "0,1",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dof"], 2);
    assert_eq!(v["joint_names"], serde_json::json!(["joint1", "joint2"]));
    assert_eq!(v["param_names"].as_array().unwrap().len(), 20);
    let y = v["Y"].as_array().unwrap();
    assert_eq!(y.len(), 2);
    assert_eq!(y[0].as_array().unwrap().len(), 20);
    assert!(v["Y_sl"].is_array());
    // τ = Y θ with the nominal θ, computed from the printed numbers alone.
    let theta: Vec<f64> = v["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for i in 0..2 {
        let yt: f64 = y[i]
            .as_array()
            .unwrap()
            .iter()
            .zip(&theta)
            .map(|(a, b)| a.as_f64().unwrap() * b)
            .sum();
        let tau = v["tau"][i].as_f64().unwrap();
        assert!(
            (yt - tau).abs() < 1e-12 * tau.abs().max(1.0),
            "{yt} vs {tau}"
        );
    }
}

#[test]
fn eval_gravity_override_changes_g() {
    let (ok, out, _) = run(&[
        "eval",
        "generated/robots/planar_2r.toml",
        "--q",
        "0,0",
        "--gravity",
        "0,0,-9.81",
        "--json",
    ]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // Gravity along −z is perpendicular to the arm's plane: no gravity torque.
    assert_eq!(v["g"], serde_json::json!([0.0, 0.0]));
}

#[test]
fn eval_rejects_wrong_length_and_bad_file() {
    let (ok, _, err) = run(&["eval", "generated/robots/planar_2r.toml", "--q", "1,2,3"]);
    assert!(!ok);
    assert!(
        err.contains("--q has 3 values; the robot has 2 joints"),
        "{err}"
    );
    let (ok, _, err) = run(&["eval", "no/such/file.toml", "--q", "1"]);
    assert!(!ok);
    assert!(
        err.contains("no/such/file.toml") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn stats_json_counts_the_emitted_code() {
    let (ok, out, err) = run(&["stats", "generated/robots/spatial_3r.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for f in [
        "inverse_dynamics",
        "mass_matrix",
        "coriolis_matrix",
        "gravity",
        "regressor",
        "regressor_sl",
    ] {
        let c = &v["functions"][f];
        assert!(c["mul"].as_u64().unwrap() > 0, "{f}: {c}");
        assert!(c["add"].as_u64().is_some() && c["trig"].as_u64().is_some());
    }
}

#[test]
fn emit_is_deterministic_and_marked_generated() {
    let (ok, a, _) = run(&["emit", "generated/robots/spatial_3r.toml"]);
    let (_, b, _) = run(&["emit", "generated/robots/spatial_3r.toml"]);
    assert!(ok);
    assert!(a.starts_with("// @generated"));
    assert_eq!(a, b);
    let loops = a.lines().filter(|l| {
        !l.trim_start().starts_with("impl")
            && (l.contains("for ") || l.contains("while ") || l.contains("loop {"))
    });
    assert_eq!(loops.count(), 0, "generated code has loops");
    // The one branch allowed: a function choosing its AVX2 or AVX-512 variant on a CPU that
    // has it (never on data).
    let branches: Vec<&str> = a.lines().filter(|l| l.contains("if ")).collect();
    assert!(
        branches.iter().all(|l| l.trim().starts_with("if ::")
            && (l.trim().ends_with("::has_avx2() {") || l.trim().ends_with("::has_avx512() {"))),
        "generated code branches: {branches:?}"
    );
    assert!(
        !a.contains("Vec") && !a.contains("Box"),
        "generated code allocates"
    );
}

#[test]
fn urdf_files_are_accepted_like_toml() {
    let (ok, out, err) = run(&[
        "eval",
        "generated/robots/rrbot.urdf",
        "--q",
        "0.3,0.2",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // Depth-first tree order; the fixed world joint and the fixed sensor are merged away.
    assert_eq!(v["joint_names"], serde_json::json!(["joint1", "joint2"]));
    let (ok, out, _) = run(&["stats", "generated/robots/rrbot.urdf", "--json"]);
    assert!(ok && out.contains("\"inverse_dynamics\""));
    let (ok, out, _) = run(&["emit", "generated/robots/ur5.toml"]);
    assert!(ok && out.contains("impl ::symdyn::Robot<6, 60> for Ur5"));
}

/// A negative first value is a value, not a flag; the human output is aligned numbers.
#[test]
fn negative_values_and_human_output() {
    let (ok, out, err) = run(&[
        "eval",
        "generated/robots/planar_2r.toml",
        "--q",
        "-0.3,0.4",
        "--qd",
        "-0.1,0.2",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("M (kg") && out.contains("tau = M qdd"),
        "{out}"
    );
    let (ok, json, _) = run(&[
        "eval",
        "generated/robots/planar_2r.toml",
        "--q",
        "-0.3,0.4",
        "--json",
    ]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    // g of the 2R arm is not even in q1: −0.3 must have been read as −0.3.
    let (_, plus, _) = run(&[
        "eval",
        "generated/robots/planar_2r.toml",
        "--q",
        "0.3,0.4",
        "--json",
    ]);
    let w: serde_json::Value = serde_json::from_str(&plus).unwrap();
    assert_ne!(v["g"], w["g"]);
}

/// Warnings go to stderr; `--strict` turns the PUMA 560's triangle warnings into an error.
#[test]
fn strict_flag_and_warnings() {
    let (ok, _, err) = run(&["stats", "generated/robots/puma560.toml"]);
    assert!(
        ok && err.contains("warning:") && err.contains("triangle"),
        "{err}"
    );
    let (ok, _, err) = run(&["--strict", "stats", "generated/robots/puma560.toml"]);
    assert!(
        !ok && err.contains("puma560.toml:22:") && err.contains("triangle"),
        "{err}"
    );
}

/// `dump` lists every node before its use, then the outputs.
#[test]
fn dump_is_topological() {
    let (ok, out, err) = run(&["dump", "generated/robots/planar_2r.toml"]);
    assert!(ok, "{err}");
    let mut defined = std::collections::BTreeSet::new();
    for line in out.lines() {
        let (lhs, rhs) = line.split_once(" = ").expect("name = expression");
        for used in rhs
            .split(|c: char| !(c.is_ascii_digit() || c == '%'))
            .filter(|t| t.starts_with('%'))
        {
            assert!(
                defined.contains(used),
                "{used} used before it is defined in `{line}`"
            );
        }
        if lhs.starts_with('%') {
            defined.insert(lhs.to_owned());
        }
    }
    assert!(out.contains("tau[1] = %") && out.contains("M[0][1] = %"));
}
