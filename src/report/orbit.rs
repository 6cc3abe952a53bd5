//! The orbit experiment's outputs: `orbit.csv`, `metrics.json`, `report.md` and the tracking,
//! estimate, base-drift and momentum figures (PNG and SVG), into one folder.

use std::path::Path;

use super::plots::{controller_color, write, Figure, Line, Panel};
use crate::error::{Error, Result};
use crate::simulation::orbit::OrbitRun;

fn out_err(path: &Path, e: impl ToString) -> Error {
    Error::Output {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// Writes every output of `runs` (captured at `capture` s) into `dir`, made if missing.
pub fn write_orbit(dir: &Path, runs: &[OrbitRun], capture: f64) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e))?;
    write_csv(&dir.join("orbit.csv"), runs)?;
    let metrics: serde_json::Map<String, serde_json::Value> = runs
        .iter()
        .map(|r| {
            (
                r.controller.clone(),
                serde_json::to_value(&r.metrics).unwrap_or_default(),
            )
        })
        .collect();
    let json = dir.join("metrics.json");
    let text = serde_json::to_string_pretty(&metrics).map_err(|e| out_err(&json, e))?;
    std::fs::write(&json, text + "\n").map_err(|e| out_err(&json, e))?;
    for (stem, fig) in figures(runs, capture) {
        let path = dir.join(stem);
        write(&fig, &path).map_err(|e| out_err(&path, e))?;
    }
    let md = dir.join("report.md");
    std::fs::write(&md, markdown(runs, capture)).map_err(|e| out_err(&md, e))
}

/// `report.md`: the metrics table and the figures.
fn markdown(runs: &[OrbitRun], capture: f64) -> String {
    let robot = runs.first().map_or("", |r| r.robot.as_str());
    let mut out = format!(
        "# {robot} in orbit\n\nThe arm tracks its joint path and captures the payload at t = {capture} s; \
         nothing acts on the base. Errors are |e| over the joints.\n\n\
         | controller | rms error before | rms error after | max error after | final error | base drift | base rotation | momentum drift | momentum added by the capture |\n\
         |---|---|---|---|---|---|---|---|---|\n"
    );
    for r in runs {
        let m = &r.metrics;
        let deg = |x: f64| format!("{}°", crate::sig4(x.to_degrees()));
        out += &format!(
            "| {} | {} | {} | {} | {} | {} mm | {} | {} | {} |\n",
            r.controller,
            deg(m.rms_error_before),
            deg(m.rms_error_after),
            deg(m.max_error_after),
            deg(m.final_error),
            crate::sig4(1e3 * m.base_drift),
            deg(m.base_rotation),
            crate::sig4(m.momentum_drift),
            crate::sig4(m.capture_momentum)
        );
        if let Some(why) = &r.diverged {
            out += &format!("\n{} diverged: {why}\n", r.controller);
        }
    }
    out += "\n![tracking](orbit_tracking.png)\n\n![estimate](orbit_estimate.png)\n\n\
            ![base](orbit_base.png)\n\n![momentum](orbit_momentum.png)\n";
    out
}

fn write_csv(path: &Path, runs: &[OrbitRun]) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| out_err(path, e))?;
    let header = [
        "controller",
        "t",
        "error",
        "base_x",
        "base_y",
        "base_z",
        "base_rotation",
        "p_x",
        "p_y",
        "p_z",
        "l_x",
        "l_y",
        "l_z",
        "torque",
        "mass_estimate",
    ];
    w.write_record(header).map_err(|e| out_err(path, e))?;
    for r in runs {
        for k in 0..r.t.len() {
            let p = r.base_position[k];
            let h = r.momentum[k];
            let mut row = vec![r.controller.clone()];
            let nums = [r.t[k], r.error[k], p[0], p[1], p[2], r.base_rotation[k]]
                .into_iter()
                .chain(h)
                .chain([r.torque[k], r.mass_estimate[k]]);
            row.extend(nums.map(|x| format!("{x:e}")));
            w.write_record(&row).map_err(|e| out_err(path, e))?;
        }
    }
    w.flush().map_err(|e| out_err(path, e))
}

/// A panel of one series per controller, `f` picking the y of sample k.
fn panel(
    runs: &[OrbitRun],
    (title, y_label): (&str, &str),
    capture: f64,
    f: &dyn Fn(&OrbitRun, usize) -> f64,
) -> Panel {
    let mut p = Panel::new(title, "t (s)", y_label);
    p.vline = Some((capture, "capture".into()));
    for r in runs {
        p.lines.push(Line {
            label: r.controller.clone(),
            points: (0..r.t.len()).map(|k| (r.t[k], f(r, k))).collect(),
            color: controller_color(&r.controller),
            dashed: false,
        });
    }
    p
}

fn figures(runs: &[OrbitRun], capture: f64) -> Vec<(&'static str, Figure)> {
    let norm3 = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let tracking = Figure {
        title: "Joint tracking in orbit, 5 kg captured".into(),
        panels: vec![
            panel(runs, ("Joint error |e|", "|e| (deg)"), capture, &|r, k| {
                r.error[k].to_degrees()
            }),
            panel(
                runs,
                ("Joint torque |τ|", "|τ| (N·m)"),
                capture,
                &|r, k| r.torque[k],
            ),
        ],
        size: (900, 700),
    };
    let base = Figure {
        title: "The free-floating base".into(),
        panels: vec![
            panel(
                runs,
                ("Base drift |p − p₀|", "drift (mm)"),
                capture,
                &|r, k| {
                    let (p, p0) = (r.base_position[k], r.base_position[0]);
                    1e3 * norm3(&[p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]])
                },
            ),
            panel(runs, ("Base rotation", "angle (deg)"), capture, &|r, k| {
                r.base_rotation[k].to_degrees()
            }),
        ],
        size: (900, 700),
    };
    let momentum = Figure {
        title: "Momentum about the centre of mass: conserved, but for the capture".into(),
        panels: vec![
            panel(
                runs,
                ("Linear momentum |p|", "|p| (N·s)"),
                capture,
                &|r, k| norm3(&r.momentum[k][..3]),
            ),
            panel(
                runs,
                ("Angular momentum |L|", "|L| (N·m·s)"),
                capture,
                &|r, k| norm3(&r.momentum[k][3..]),
            ),
        ],
        size: (900, 700),
    };
    let adaptive: Vec<OrbitRun> = runs
        .iter()
        .filter(|r| r.mass_estimate.iter().any(|m| m.is_finite()))
        .cloned()
        .collect();
    let estimate = Figure {
        title: "The adaptive laws' estimate of the payload link's mass".into(),
        panels: vec![panel(
            &adaptive,
            ("Estimated mass", "m̂ (kg)"),
            capture,
            &|r, k| r.mass_estimate[k],
        )],
        size: (900, 400),
    };
    vec![
        ("orbit_tracking", tracking),
        ("orbit_estimate", estimate),
        ("orbit_base", base),
        ("orbit_momentum", momentum),
    ]
}
