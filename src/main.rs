//! The `symdyn` command line: simulate scenarios, write reports, run the paper's experiment.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use symdyn::run::run_scenario;
use symdyn::scenario::{ControllerKind, Scenario};

#[derive(Parser)]
#[command(
    name = "symdyn",
    version,
    about = "Symbolic robot dynamics and model-based control"
)]
struct Cli {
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
    /// List the generated robots.
    Robots,
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Simulate {
            scenario,
            controller,
            json,
        } => {
            let s = Scenario::load(&scenario)?;
            let outcomes =
                run_scenario(&s, controller, &mut |_, _, _| {}).context("running the scenario")?;
            let metrics: Vec<_> = outcomes.iter().map(|o| &o.metrics).collect();
            if json {
                println!("{}", serde_json::to_string_pretty(&metrics)?);
            } else {
                for o in &outcomes {
                    let m = &o.metrics;
                    println!("{} on {}:", m.controller, m.robot);
                    println!("  rms error before load  {:?}", m.rms_error_before);
                    println!("  rms error after load   {:?}", m.rms_error_after);
                    println!("  max error after load   {:?}", m.max_error_after);
                    println!("  final error            {:?}", m.final_error);
                    println!("  settling time          {:?}", m.settling_time);
                    println!("  max torque             {:?}", m.max_torque);
                    if let Err(e) = o.run.check() {
                        println!("  DIVERGED: {e}");
                    }
                }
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
