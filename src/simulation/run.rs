//! Running a scenario end to end: pick the robot (a generated one by name, or a description
//! file interpreted at run time), build the setup and controllers, simulate each controller
//! and compute its metrics.

use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::simulation::metrics::{metrics, Metrics};
use crate::simulation::scenario::{ControllerKind, Scenario};
use crate::simulation::{simulate, Run};

/// One controller's run and its figures.
pub struct Outcome {
    pub run: Run,
    pub metrics: Metrics,
}

fn run_for<D: Dynamics<N, P>, const N: usize, const P: usize>(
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
        let metrics = metrics(&run, scenario.t_load());
        out.push(Outcome { run, metrics });
    }
    Ok(out)
}

/// Loads a description file as a model, with the generator's error as the message; its
/// warnings go to stderr, and `strict` makes them errors.
pub fn load_description(path: &std::path::Path, strict: bool) -> Result<symdyn_derive::Model> {
    let model =
        symdyn_derive::load_with(path, strict).map_err(|e| Error::Description(e.to_string()))?;
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    Ok(model)
}

/// The error for a description the interpreter has no size for.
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
    if let Some(file) = scenario.robot_file() {
        let model = load_description(&file, scenario.strict)?;
        return crate::with_interpreted!(&model, d, N, P => run_for(&d, scenario, only, progress)?)
            .unwrap_or_else(|| Err(unsupported_size(&model)));
    }
    crate::with_robot!(scenario.robot.as_str(), R, N, P => run_for(&R::default(), scenario, only, progress))
        .unwrap_or_else(|| {
            Err(Error::Scenario {
        line: None,
                path: scenario.path.clone(),
                field: "robot".into(),
                message: format!("no generated robot `{}`", scenario.robot),
            })
        })
}
