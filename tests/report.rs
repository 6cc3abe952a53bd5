//! `symdyn report` and `symdyn paper` as a user runs them: the files exist and decode, and the
//! report's metrics are those of `simulate --json`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn symdyn(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "symdyn {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("symdyn-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn is_png(path: &Path) -> bool {
    std::fs::read(path)
        .map(|b| b.starts_with(b"\x89PNG\r\n\x1a\n") && b.len() > 1000)
        .unwrap_or(false)
}

#[test]
fn paper_report_writes_decodable_files_with_simulate_metrics() {
    let dir = temp("paper");
    let out = symdyn(&["paper", "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(out.contains("wrote") && out.contains("rendering"), "{out}");
    for c in ["ctc", "actc", "slotine-li"] {
        for fig in ["tracking", "errors"] {
            assert!(is_png(&dir.join(format!("{fig}_{c}.png"))), "{fig}_{c}.png");
            let svg = std::fs::read_to_string(dir.join(format!("{fig}_{c}.svg"))).unwrap();
            assert!(svg.starts_with("<svg") || svg.contains("<svg"));
        }
        // One CSV per controller: a header and steps + 1 rows (10 s at 1 ms).
        let csv = std::fs::read_to_string(dir.join(format!("{c}.csv"))).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().unwrap();
        assert!(
            header.starts_with("t_s,q_des_1_rad,q_1_rad,e_1_rad,tau_1_Nm"),
            "{header}"
        );
        assert_eq!(lines.count(), 10_001);
    }
    for fig in [
        "errors_all",
        "errors_log",
        "torques",
        "ee_path",
        "params_actc",
        "params_slotine-li",
    ] {
        assert!(is_png(&dir.join(format!("{fig}.png"))), "{fig}.png");
    }
    // The animation: a GIF with 25 frames per simulated second, 0 s to 10 s inclusive.
    let file = std::fs::File::open(dir.join("animation.gif")).unwrap();
    let mut decoder = gif::DecodeOptions::new().read_info(file).unwrap();
    let mut frames = 0;
    while let Some(f) = decoder.read_next_frame().unwrap() {
        assert_eq!(f.delay, 4);
        frames += 1;
    }
    assert_eq!(frames, 251);
    // The report's metrics are exactly what `simulate --json` prints.
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    let simulated: serde_json::Value =
        serde_json::from_str(&symdyn(&["simulate", "scenarios/paper.toml", "--json"])).unwrap();
    assert_eq!(report, simulated);
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for m in simulated.as_array().unwrap() {
        let rms = m["rms_error_after"].as_array().unwrap();
        let cell = format!(
            "[{:.3e}, {:.3e}]",
            rms[0].as_f64().unwrap(),
            rms[1].as_f64().unwrap()
        );
        assert!(
            md.contains(&format!("| {} |", m["controller"].as_str().unwrap()))
                && md.contains(&cell),
            "report.md lacks {cell}"
        );
    }
    assert!(
        md.contains("a12") && md.contains("−Γ Yᵀ s"),
        "report.md lacks the departures from the paper"
    );
    // The gains of every controller the scenario configures (the paper's four).
    for controller in ["- CTC:", "- ACTC:", "- ACTC-Craig:", "- Slotine–Li:"] {
        assert!(
            md.contains(controller),
            "report.md lacks the gains `{controller}`"
        );
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("data:image/png;base64,iVBOR")
            && html.contains("data:image/gif;base64,R0lGOD")
    );
    // Markdown rendered as HTML: the table, and inline code as code.
    assert!(
        html.contains("<table>") && html.contains("<code>planar_2r</code>"),
        "report.html lacks the rendered table or inline code"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run that diverges keeps what it computed: the report is written with the time series up
/// to the divergence, `metrics.json` says when, and the warning gives the time and the cause.
#[test]
fn diverged_run_keeps_its_partial_results() {
    let dir = temp("diverged");
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args([
            "report",
            "scenarios/paper.toml",
            "--controller",
            "actc-paper-sign",
        ])
        .args(["--out", dir.to_str().unwrap(), "--quiet"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("diverged at t = ") && stderr.contains("joint"),
        "{stderr}"
    );
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics[0]["diverged"], true);
    let t = metrics[0]["diverged_at"].as_f64().unwrap();
    assert!(t > 5.0 && t < 10.0, "diverged at {t}");
    // Every step up to the divergence, at 1 ms: none lost, none invented.
    let csv = std::fs::read_to_string(dir.join("actc-paper-sign.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(
        (rows as f64 * 1e-3 - t).abs() <= 1.5e-3,
        "{rows} rows, diverged at {t}"
    );
    assert!(is_png(&dir.join("errors_actc-paper-sign.png")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_works_for_the_spatial_arm_and_one_controller() {
    let dir = temp("spatial");
    symdyn(&[
        "report",
        "scenarios/spatial_3r.toml",
        "--out",
        dir.to_str().unwrap(),
        "--controller",
        "slotine-li",
        "--quiet",
    ]);
    assert!(is_png(&dir.join("tracking_slotine-li.png")));
    assert!(is_png(&dir.join("ee_path.png")));
    let csv = std::fs::read_to_string(dir.join("slotine-li.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4001);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A task-space scenario's report: the path against the reference in two projections, the
/// Cartesian errors over time, and the task metrics in the Markdown and the JSON.
#[test]
fn task_space_report_writes_its_figures_and_metrics() {
    let dir = temp("task");
    symdyn(&[
        "report",
        "scenarios/ur5_task.toml",
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(is_png(&dir.join("task_path.png")));
    assert!(is_png(&dir.join("task_errors.png")));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("## Task space") && md.contains("adaptive-osc"),
        "{md}"
    );
    let json = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    assert!(json.contains("rms_position_error_mm"), "{json}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scenario_gives_a_clear_error_not_a_panic() {
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["simulate", "no/such.toml"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no/such.toml") && !err.contains("panicked"),
        "{err}"
    );
}
