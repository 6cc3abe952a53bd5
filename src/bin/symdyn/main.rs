//! The `symdyn` command line: simulate scenarios, write reports, run the paper's experiment.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Parser, Subcommand};
use symdyn::dynamics::Dynamics;
use symdyn::sig4;
use symdyn::simulation::run_scenario;
use symdyn::simulation::{ControllerKind, Scenario};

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
    /// For description files: the root link floats free (as `floating = true` in a TOML);
    /// `describe` takes it, the joint-space commands refuse it.
    #[arg(long, global = true)]
    floating: bool,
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
    /// Print the base parameters of a generated robot or a description file, with their
    /// grouping formulas, and check their number by the rank of the stacked base regressor.
    BaseParams {
        robot: String,
        /// Random states of the rank check.
        #[arg(long, default_value_t = 400)]
        samples: usize,
    },
    /// Identify base and friction parameters from measured data (CSV with `t`, `q_<joint>`,
    /// `tau_<joint>`, optionally `qd_<joint>`, `qdd_<joint>`).
    Identify(commands::IdentifyArgs),
    /// Design an exciting trajectory (a Fourier series per joint that minimises the condition
    /// number of the stacked regressor within the joint limits) and simulate its measurements.
    Excite(commands::ExciteArgs),
    /// Run a scenario over a grid of varied keys in parallel (`--vary payload.mass=0:10:0.5`),
    /// writing DIR/sweep.csv and heat maps; `sweep merge DIR... --out DIR` joins shards.
    Sweep(sweep::SweepArgs),
    /// List the shipped robots, and which of them this build compiles.
    Robots,
    /// The paper's experiment in orbit: the free-floating space manipulator `space_arm` tracks
    /// a joint path with CTC, ACTC and Slotine–Li and captures a payload while its base drifts;
    /// writes CSV, metrics and figures to a folder.
    Orbit {
        #[arg(long, default_value = "scenarios/orbit.toml")]
        scenario: PathBuf,
        #[arg(long, default_value = "out/orbit")]
        out: PathBuf,
        /// Print the metrics as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Derive a description file and print what it gives: joints, bodies, base, sizes, the
    /// derivation time and the size of the generated Rust.
    Describe {
        file: PathBuf,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Runs `$body` with `$d` the robot named by `$robot` (a generated robot or a description file,
/// interpreted) and `$n`, `$p` its sizes; `?`s the loading errors.
macro_rules! with_any_robot {
    ($robot:expr, $strict:expr, $d:ident, $n:ident, $p:ident => $body:expr) => {{
        use symdyn::simulation::{resolve_robot, RobotSource};
        let robot: &str = $robot;
        let file = if is_description(robot) {
            Some(std::path::PathBuf::from(robot))
        } else {
            match resolve_robot(robot).map_err(|e| anyhow::anyhow!(e))? {
                RobotSource::File(file) => Some(file),
                RobotSource::Generated => None,
            }
        };
        match file {
            Some(file) => {
                let model = symdyn::simulation::load_description(&file, $strict)?;
                symdyn::with_interpreted!(&model, $d, $n, $p => $body)
                    .ok_or_else(|| symdyn::simulation::unsupported_size(&model))??
            }
            None => symdyn::with_robot!(robot, R, $n, $p => {
                let $d = R::default();
                $body
            })
            .ok_or_else(|| anyhow::anyhow!("no generated robot `{robot}`"))?,
        }
    }};
}

mod commands;
mod floating;
mod sweep;
mod sweep_maps;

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
fn metrics_table(m: &symdyn::simulation::Metrics, joints: &[String], prismatic: &[bool]) -> String {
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
        row("torque variation after", &m.torque_variation, true),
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
    let joint_space = !matches!(
        cli.command,
        Command::Describe { .. } | Command::Robots | Command::Orbit { .. }
    );
    if cli.floating && joint_space {
        anyhow::bail!(
            "--floating: this command takes fixed-base robots; `describe` reads a floating description, `orbit` runs one"
        );
    }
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
            for l in with_any_robot!(&robot, cli.strict, d, N, P => base_params(&d, samples)) {
                println!("{l}");
            }
        }
        Command::Identify(args) => {
            with_any_robot!(&args.robot, cli.strict, d, N, P => commands::identify(&d, &args))?
        }
        Command::Excite(args) => {
            with_any_robot!(&args.robot, cli.strict, d, N, P => commands::excite(&d, &args))?
        }
        Command::Sweep(args) => sweep::run(args, cli.strict)?,
        Command::Robots => {
            // Every shipped robot; those this build does not compile run interpreted.
            for (name, _) in symdyn::robots::SHIPPED {
                if symdyn::ROBOT_NAMES.contains(name) {
                    println!("{name}");
                } else if symdyn::robots::SHIPPED_FLOATING.contains(name) {
                    let built = symdyn::FLOATING_ROBOT_NAMES.contains(name);
                    let how = if built {
                        "compiled"
                    } else {
                        "feature `{name}` compiles it"
                    };
                    println!("{name} (floating base; {})", how.replace("{name}", name));
                } else {
                    println!("{name} (interpreted; feature `{name}` compiles it)");
                }
            }
        }
        Command::Orbit {
            scenario,
            out,
            json,
        } => floating::orbit(&scenario, &out, json)?,
        Command::Describe { file, json } => {
            floating::describe(&file, cli.strict, cli.floating, json)?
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
        .is_some_and(|e| symdyn::DESCRIPTION_EXTENSIONS.contains(&e))
}

/// The generated base parameters of `robot` with their formulas, and the rank of its base
/// regressor stacked over `samples` seeded random states as a check of their number.
fn base_params<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    samples: usize,
) -> Vec<String> {
    use symdyn::identification::{estimate, excite, FrictionModel, Layout};
    let layout = Layout::new(robot, FrictionModel::None);
    let a = layout.stack(robot, &excite::random_states::<N>(samples.max(1), 0x9e37));
    let b = layout.len();
    let cond = estimate::condition_number(&a);
    let mut out = vec![format!(
        "{}: {b} of {P} standard parameters are identifiable (base parameters):",
        robot.name()
    )];
    out.extend(
        robot
            .base_param_names()
            .iter()
            .zip(robot.base_param_formulas())
            .map(|(n, f)| format!("  {n} = {f}")),
    );
    out.push(format!(
        "check: the base regressor stacked over {} random states ({} × {b}) has condition number {} (full rank {})",
        samples.max(1),
        a.nrows(),
        sig4(cond),
        if cond < 1e9 { "confirmed" } else { "NOT confirmed" }
    ));
    out
}
