//! The `symdyn` command line: simulate scenarios, write reports, run the paper's experiment.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Parser, Subcommand};
use symdyn::dynamics::Dynamics;
use symdyn::simulation::run::run_scenario;
use symdyn::simulation::scenario::{ControllerKind, Scenario};
use symdyn_derive::sig4;

#[derive(Parser)]
#[command(
    name = "symdyn",
    version,
    about = "Symbolic robot dynamics and model-based control"
)]
struct Cli {
    /// For description files: inertias that break the triangle inequality are errors, not
    /// warnings.
    #[arg(long, global = true)]
    strict: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and print each controller's metrics.
    Simulate {
        scenario: PathBuf,
        /// Run only this controller (default: every one the scenario configures).
        #[arg(long, value_enum)]
        controller: Option<ControllerKind>,
        /// Print a JSON array with one object per controller.
        #[arg(long)]
        json: bool,
    },
    /// Simulate a scenario and write figures, an animation, CSV, metrics and a report to a folder.
    Report {
        scenario: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Run only this controller (default: every one the scenario configures).
        #[arg(long, value_enum)]
        controller: Option<ControllerKind>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// The founding paper's experiment: `report scenarios/paper.toml --out out/paper`.
    Paper {
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        #[arg(long, default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        #[arg(long)]
        quiet: bool,
    },
    /// Print the base parameters of a generated robot or a description file (from its regressor
    /// at random states).
    BaseParams {
        robot: String,
        #[arg(long, default_value_t = 400)]
        samples: usize,
    },
    /// List the generated robots.
    Robots,
}

fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // The chain of causes, without a backtrace: the message is for the user.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// One controller's metrics as an aligned table: a row per metric, a column per joint, each
/// value with its unit (rad or m, N·m or N by joint kind).
fn metrics_table(
    m: &symdyn::simulation::metrics::Metrics,
    joints: &[String],
    prismatic: &[bool],
) -> String {
    let unit = |j: usize, force: bool| match (prismatic.get(j).copied().unwrap_or(false), force) {
        (false, false) => "rad",
        (true, false) => "m",
        (false, true) => "N·m",
        (true, true) => "N",
    };
    let row = |label: &str, v: &[f64], force: bool| -> Vec<String> {
        let mut r = vec![label.to_owned()];
        r.extend(
            v.iter()
                .enumerate()
                .map(|(j, x)| format!("{} {}", sig4(*x), unit(j, force))),
        );
        r
    };
    let mut head = vec!["metric".to_owned()];
    head.extend(joints.iter().cloned());
    let settle = match m.settling_time {
        Some(t) => format!("{} s", sig4(t)),
        None => "never".into(),
    };
    let rows = [
        head,
        row("rms error before load", &m.rms_error_before, false),
        row("rms error after load", &m.rms_error_after, false),
        row("max error after load", &m.max_error_after, false),
        row("final error", &m.final_error, false),
        row("max torque", &m.max_torque, true),
        vec!["settling time".into(), settle],
    ];
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> = (0..cols)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let load = m.t_load.map_or(String::new(), |t| {
        format!(" (payload at t = {} s)", sig4(t))
    });
    let mut out = format!("{} on {}{load}\n", m.controller, m.robot);
    for r in &rows {
        let cells: Vec<String> = r
            .iter()
            .enumerate()
            .map(|(c, s)| {
                let pad = width[c] - s.chars().count();
                if c == 0 {
                    format!("{s}{}", " ".repeat(pad))
                } else {
                    format!("{}{s}", " ".repeat(pad))
                }
            })
            .collect();
        out += &format!("  {}\n", cells.join("   ").trim_end());
    }
    out
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate {
            scenario,
            controller,
            json,
        } => {
            let mut s = Scenario::load(&scenario)?;
            s.strict |= cli.strict;
            let outcomes =
                run_scenario(&s, controller, &mut |_, _, _| {}).context("running the scenario")?;
            let metrics: Vec<_> = outcomes.iter().map(|o| &o.metrics).collect();
            if json {
                println!("{}", serde_json::to_string_pretty(&metrics)?);
                // The JSON says `diverged`; the message with time and joint goes to stderr.
                for o in &outcomes {
                    if let Err(e) = o.run.check() {
                        eprintln!("warning: {e}");
                    }
                }
            } else {
                for o in &outcomes {
                    print!(
                        "{}",
                        metrics_table(&o.metrics, &o.run.joint_names, &o.run.prismatic)
                    );
                    if let Err(e) = o.run.check() {
                        println!("  DIVERGED: {e}");
                    }
                }
            }
        }
        Command::Report {
            scenario,
            out,
            controller,
            quiet,
        } => report(&scenario, &out, controller, quiet, cli.strict)?,
        Command::Paper {
            out,
            scenario,
            quiet,
        } => report(&scenario, &out, None, quiet, cli.strict)?,
        Command::BaseParams { robot, samples } => {
            let lines = if is_description(&robot) {
                let model =
                    symdyn::simulation::run::load_description(Path::new(&robot), cli.strict)?;
                symdyn::with_interpreted!(&model, d, N, P => base_params(&d, samples))
                    .ok_or_else(|| symdyn::simulation::run::unsupported_size(&model))??
            } else {
                symdyn::with_robot!(robot.as_str(), R, N, P => base_params(&R::default(), samples))
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "no generated robot `{robot}`; the robots are {} (or give a .toml or .urdf description file)",
                            symdyn::ROBOT_NAMES.join(", ")
                        )
                    })?
            };
            for l in lines {
                println!("{l}");
            }
        }
        Command::Robots => {
            for name in symdyn::ROBOT_NAMES {
                println!("{name}");
            }
        }
    }
    Ok(())
}

fn report(
    path: &std::path::Path,
    out: &std::path::Path,
    only: Option<ControllerKind>,
    quiet: bool,
    strict: bool,
) -> anyhow::Result<()> {
    use std::io::IsTerminal;
    let mut scenario = Scenario::load(path)?;
    scenario.strict |= strict;
    let show = !quiet && std::io::stderr().is_terminal();
    let bar = if show {
        indicatif::ProgressBar::new(100)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg:>18} [{bar:40}] {pos}/{len}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let outcomes = run_scenario(&scenario, only, &mut |name, k, n| {
        bar.set_message(format!("simulating {name}"));
        bar.set_length(n as u64);
        bar.set_position(k as u64);
    })
    .context("running the scenario")?;
    let simulation = start.elapsed();
    let prismatic = outcomes
        .first()
        .map(|o| o.run.prismatic.clone())
        .unwrap_or_default();
    let rep = symdyn::report::Report {
        scenario: &scenario,
        outcomes: &outcomes,
        prismatic,
    };
    let written = symdyn::report::write(&rep, out, simulation, |what, k, n| {
        bar.set_message(what.to_string());
        bar.set_length(n as u64);
        bar.set_position(k as u64);
    })?;
    bar.finish_and_clear();
    for o in &outcomes {
        if let Err(e) = o.run.check() {
            eprintln!("warning: {e}");
        }
    }
    println!(
        "wrote {} files ({} animation frames) to {} in {:.2} s: simulation {:.2} s, rendering {:.2} s",
        written.files.len(),
        written.frames,
        out.display(),
        start.elapsed().as_secs_f64(),
        simulation.as_secs_f64(),
        written.rendering.as_secs_f64()
    );
    Ok(())
}

/// Whether a `robot` argument is a description file rather than a generated robot's name.
fn is_description(robot: &str) -> bool {
    Path::new(robot)
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| symdyn_derive::EXTENSIONS.contains(&e))
}

/// Base parameters of `robot` from its regressor stacked over seeded pseudo-random states.
fn base_params<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    samples: usize,
) -> Vec<String> {
    // A small linear congruential sequence keeps the states reproducible without a rand dependency.
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
    };
    let states: Vec<symdyn::identification::Sample<N>> = (0..samples.max(1))
        .map(|_| {
            (
                std::array::from_fn(|_| 1.5 * next()),
                std::array::from_fn(|_| next()),
                std::array::from_fn(|_| 2.0 * next()),
            )
        })
        .collect();
    let y = symdyn::identification::stacked_regressor(robot, &states);
    let base = symdyn::identification::base_parameters(&y, 1e-8);
    let mut out = vec![format!(
        "{}: {} of {P} standard parameters are identifiable (base parameters):",
        robot.name(),
        base.rank()
    )];
    out.extend(
        base.describe(robot.param_names())
            .into_iter()
            .enumerate()
            .map(|(i, d)| format!("  β{} = {d}", i + 1)),
    );
    out
}
