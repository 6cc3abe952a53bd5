//! The floating-base commands: `orbit` (the paper's experiment on a free-floating space
//! manipulator) and `describe` (what a description file derives to, floating or not).

use std::path::Path;

use anyhow::Context;
use symdyn::sig4;
use symdyn::simulation::orbit::{run_orbit, OrbitScenario};

/// `symdyn orbit`: runs the scenario on the shipped `space_arm` and writes its outputs.
pub fn orbit(scenario: &Path, out: &Path, json: bool) -> anyhow::Result<()> {
    let s = OrbitScenario::load(scenario)?;
    if s.robot != "space_arm" {
        anyhow::bail!(
            "{}: field `robot`: `{}` is not a compiled floating robot of this command; it runs `space_arm`",
            scenario.display(),
            s.robot
        );
    }
    let runs =
        run_orbit(&symdyn::robots::SpaceArm, &s, scenario).context("running the orbit scenario")?;
    symdyn::report::orbit::write_orbit(out, &runs, s.payload.time)?;
    if json {
        let m: serde_json::Map<String, serde_json::Value> = runs
            .iter()
            .map(|r| {
                (
                    r.controller.clone(),
                    serde_json::to_value(&r.metrics).unwrap_or_default(),
                )
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&m)?);
        for r in &runs {
            r.check()?;
        }
        return Ok(());
    }
    println!(
        "{} in orbit, {} kg captured at t = {} s (zero gravity, nothing acting on the base):",
        s.robot,
        sig4(s.payload.mass),
        sig4(s.payload.time)
    );
    println!(
        "  {:<11} {:>12} {:>12} {:>12} {:>11} {:>11} {:>15}",
        "controller",
        "rms e before",
        "rms e after",
        "max e after",
        "base drift",
        "base turn",
        "momentum drift"
    );
    for r in &runs {
        let m = &r.metrics;
        println!(
            "  {:<11} {:>8} deg {:>8} deg {:>8} deg {:>8} mm {:>7} deg {:>15}",
            r.controller,
            sig4(m.rms_error_before.to_degrees()),
            sig4(m.rms_error_after.to_degrees()),
            sig4(m.max_error_after.to_degrees()),
            sig4(1e3 * m.base_drift),
            sig4(m.base_rotation.to_degrees()),
            sig4(m.momentum_drift)
        );
    }
    println!(
        "wrote orbit.csv, metrics.json, report.md and the figures to {}",
        out.display()
    );
    for r in &runs {
        r.check()?;
    }
    Ok(())
}

/// `symdyn describe FILE`: derives and emits the description's default set, and says what it
/// is and what it costs.
pub fn describe(file: &Path, strict: bool, floating: bool, json: bool) -> anyhow::Result<()> {
    let reading = symdyn_derive::Reading { strict, floating };
    let model = symdyn_derive::load_as(file, reading).map_err(|e| anyhow::anyhow!("{e}"))?;
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    let start = std::time::Instant::now();
    let options = symdyn_derive::Options::default();
    let code = symdyn_derive::generate(&model, symdyn_derive::DEFAULT_RUNTIME_PATH, &options)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let seconds = start.elapsed().as_secs_f64();
    let n = model.dof();
    let (nq, nv) = if model.floating {
        (n + 7, n + 6)
    } else {
        (n, n)
    };
    let mass: f64 = model.nominal_params().chunks(10).map(|b| b[0]).sum();
    if json {
        let out = serde_json::json!({
            "robot": model.name, "floating": model.floating, "joints": n,
            "bodies": model.bodies.len() + usize::from(model.floating), "nq": nq, "nv": nv,
            "params": model.param_count(), "mass": mass, "frames": model.frames.len(),
            "derivation_seconds": seconds, "code_bytes": code.len(),
        });
        println!("{out}");
        return Ok(());
    }
    let base = if model.floating {
        format!("a floating base (`{}`)", model.root.link)
    } else {
        format!("a fixed base (`{}`)", model.root.link)
    };
    println!("{}: {n} joints on {base}", model.name);
    println!(
        "  q: {nq} entries, v: {nv}; θ: {} parameters over {} moving bodies, {} kg in all; {} named frames",
        model.param_count(),
        model.param_count() / 10,
        sig4(mass),
        model.frames.len()
    );
    println!(
        "  the default set derives and emits in {} s: {} of Rust (unformatted)",
        sig4(seconds),
        bytes(code.len())
    );
    Ok(())
}

fn bytes(n: usize) -> String {
    if n >= 1 << 20 {
        format!("{} MB", sig4(n as f64 / (1 << 20) as f64))
    } else {
        format!("{} kB", sig4(n as f64 / 1024.0))
    }
}
