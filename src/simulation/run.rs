//! Running a scenario end to end: pick the robot by name, build the setup and controllers,
//! simulate each controller and compute its metrics.

use crate::error::{Error, Result};
use crate::simulation::metrics::{metrics, Metrics};
use crate::simulation::scenario::{ControllerKind, Scenario};
use crate::simulation::{simulate, Run};
use crate::Robot;

/// One controller's run and its figures.
pub struct Outcome {
    pub run: Run,
    pub metrics: Metrics,
}

// Unused only in a build with no shipped robot, where `with_robot!` has no arm.
#[cfg_attr(not(feature = "robots"), allow(dead_code))]
fn run_for<R: Robot<N, P>, const N: usize, const P: usize>(
    scenario: &Scenario,
    only: Option<ControllerKind>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Vec<Outcome>> {
    let setup = scenario.setup::<R, N, P>()?;
    let mut out = Vec::new();
    for mut c in scenario.controllers::<R, N, P>(only)? {
        let name = c.name();
        let run = simulate::<R, N, P>(&setup, c.as_mut(), |k, n| progress(&name, k, n));
        let metrics = metrics(&run, scenario.t_load());
        out.push(Outcome { run, metrics });
    }
    Ok(out)
}

/// Runs every selected controller of `scenario`. A diverged run is returned, not an error:
/// its metrics say `diverged: true` (use [`Run::check`] to turn it into one).
pub fn run_scenario(
    scenario: &Scenario,
    only: Option<ControllerKind>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Vec<Outcome>> {
    let _ = (&only, &progress);
    crate::with_robot!(scenario.robot.as_str(), R, N, P => run_for::<R, N, P>(scenario, only, progress)).unwrap_or_else(|| {
        Err(Error::Scenario {
            path: scenario.path.clone(),
            field: "robot".into(),
            message: format!("no generated robot `{}`", scenario.robot),
        })
    })
}
