//! Running a scenario end to end: pick the robot (a generated one by name, or a description
//! file interpreted at run time), build the setup and controllers, simulate each controller
//! and compute its metrics.

use crate::dynamics::TaskSpace;
use crate::error::{Error, Result};
use crate::simulation::{metrics, Metrics};
use crate::simulation::{simulate, Run};
use crate::simulation::{ControllerKind, Scenario};

/// One controller's run and its figures.
pub struct Outcome {
    /// The simulated run.
    pub run: Run,
    /// Its figures.
    pub metrics: Metrics,
    /// For a task-space scenario: the frame's position (mm) and orientation (degrees) error
    /// at every step; empty otherwise.
    pub task_errors: Vec<[f64; 2]>,
}

// Unused only in a build with no robot and no interpreter, where no scenario can run.
#[allow(dead_code)]
fn run_for<D: TaskSpace<N, P>, const N: usize, const P: usize>(
    robot: &D,
    scenario: &Scenario,
    only: Option<ControllerKind>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Vec<Outcome>> {
    let setup = scenario.setup(robot)?;
    let mut out = Vec::new();
    for mut c in scenario.controllers(robot, only)? {
        let name = c.name();
        let run = simulate(robot, &setup, c.as_mut(), |k, n| progress(&name, k, n));
        let mut run = run;
        let task = scenario.task_outcome(robot, &mut run, &c.diagnostics())?;
        let mut metrics = metrics(&run, scenario.t_load());
        let task_errors = task.map(|(m, errors)| {
            metrics.task = Some(m);
            errors
        });
        out.push(Outcome {
            run,
            metrics,
            task_errors: task_errors.unwrap_or_default(),
        });
    }
    Ok(out)
}

/// Where a scenario's robot comes from.
pub enum RobotSource {
    /// A robot generated and compiled into this build, by name.
    Generated,
    /// A description file, to interpret (a path in the scenario, or the description of a
    /// shipped robot that this build does not compile).
    File(std::path::PathBuf),
}

/// Resolves a robot name: a generated robot of this build, else the description of a shipped
/// robot that is not compiled in (to interpret, with the feature `interpreted`), else an error
/// listing the robots and naming the feature that compiles the one asked for.
pub fn resolve_robot(name: &str) -> std::result::Result<RobotSource, String> {
    if crate::ROBOT_NAMES.contains(&name) {
        return Ok(RobotSource::Generated);
    }
    if crate::robots::SHIPPED_FLOATING.contains(&name) {
        return Err(floating_message(name));
    }
    let shipped = crate::robots::SHIPPED.iter().find(|(n, _)| *n == name);
    match shipped {
        Some((_, path)) if cfg!(feature = "interpreted") && std::path::Path::new(path).is_file() => {
            Ok(RobotSource::File(path.into()))
        }
        Some(_) => Err(format!(
            "robot `{name}` is not compiled into this build: enable symdyn's feature `{name}` (or `robots` for all), or `interpreted` to run it from its description"
        )),
        None => Err(format!(
            "no generated robot `{name}`; the robots are {} (or give a .toml or .urdf description file)",
            crate::robots::SHIPPED
                .iter()
                .map(|(n, _)| *n)
                .filter(|n| !crate::robots::SHIPPED_FLOATING.contains(n))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

/// Why a floating robot cannot run where a fixed base is needed, and where it can.
fn floating_message(name: &str) -> String {
    format!(
        "robot `{name}` has a floating base: the joint-space scenarios, identification and sweeps take fixed-base robots; a floating robot runs through `FloatingRobot` and `symdyn orbit`"
    )
}

/// Loads a description file as a model, with the generator's error as the message; its
/// warnings go to stderr, and `strict` makes them errors.
#[cfg(feature = "interpreted")]
pub fn load_description(path: &std::path::Path, strict: bool) -> Result<symdyn_derive::Model> {
    let model =
        symdyn_derive::load_with(path, strict).map_err(|e| Error::Description(e.to_string()))?;
    if model.floating {
        let at = path.display();
        return Err(Error::Description(format!(
            "{at}: {}",
            floating_message(&model.name)
        )));
    }
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    Ok(model)
}

/// The error for a description the interpreter has no size for.
#[cfg(feature = "interpreted")]
pub fn unsupported_size(model: &symdyn_derive::Model) -> Error {
    Error::Description(format!(
        "{}: {} joints and {} moving bodies: robots given as a file run interpreted for 1 to 7 joints without mimic joints; generate this one with `symdyn::robot!` or the build API instead",
        model.source.display(),
        model.dof(),
        model.bodies.len()
    ))
}

/// Runs every selected controller of `scenario`. A diverged run is returned, not an error:
/// its metrics say `diverged: true` (use [`Run::check`] to turn it into one). A `robot` that
/// is a description file runs interpreted.
pub fn run_scenario(
    scenario: &Scenario,
    only: Option<ControllerKind>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Vec<Outcome>> {
    let file = match scenario.robot_file() {
        Some(file) => file,
        None => match resolve_robot(&scenario.robot) {
            Ok(RobotSource::File(file)) => file,
            Ok(RobotSource::Generated) => {
                return crate::with_robot!(scenario.robot.as_str(), R, N, P => run_for(&R::default(), scenario, only, progress))
                    .unwrap_or_else(|| Err(robot_error(scenario, "not generated".into())));
            }
            Err(message) => return Err(robot_error(scenario, message)),
        },
    };
    run_file(scenario, &file, only, progress)
}

fn robot_error(scenario: &Scenario, message: String) -> Error {
    Error::Scenario {
        line: None,
        path: scenario.path.clone(),
        field: "robot".into(),
        message,
    }
}

#[cfg(feature = "interpreted")]
fn run_file(
    scenario: &Scenario,
    file: &std::path::Path,
    only: Option<ControllerKind>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Vec<Outcome>> {
    let model = load_description(file, scenario.strict)?;
    crate::with_interpreted!(&model, d, N, P => run_for(&d, scenario, only, progress)?)
        .unwrap_or_else(|| Err(unsupported_size(&model)))
}

#[cfg(not(feature = "interpreted"))]
fn run_file(
    scenario: &Scenario,
    file: &std::path::Path,
    _only: Option<ControllerKind>,
    _progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Vec<Outcome>> {
    Err(robot_error(
        scenario,
        format!(
            "{} is a description file, which runs interpreted: enable symdyn's feature `interpreted`",
            file.display()
        ),
    ))
}
