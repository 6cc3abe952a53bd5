//! Comparable figures of a run: errors before and after the payload, settling, peak torques,
//! final parameter estimates. These are what `simulate --json` prints and the report tabulates.

use serde::Serialize;

use crate::simulation::Run;

/// The error band that counts as settled, rad (or m for prismatic joints).
pub const SETTLING_BAND: f64 = 0.01;

#[derive(Clone, Debug, Serialize, PartialEq)]
/// One controller's figures over a run, per joint where they are vectors (rad or m, N·m or N): the
/// JSON of `symdyn simulate --json` and `metrics.json`.
pub struct Metrics {
    /// The controller's name.
    pub controller: String,
    /// The robot's name.
    pub robot: String,
    /// Time of the payload event, s, if any.
    pub t_load: Option<f64>,
    /// RMS tracking error before the load (the whole run without one).
    pub rms_error_before: Vec<f64>,
    /// RMS tracking error after the load.
    pub rms_error_after: Vec<f64>,
    /// Largest tracking error after the load.
    pub max_error_after: Vec<f64>,
    /// Tracking error at the last step.
    pub final_error: Vec<f64>,
    /// Seconds after the load beyond which max_j |e_j| stays below the band; `None` if it
    /// never settles (or diverged).
    pub settling_time: Option<f64>,
    /// Largest |τ| over the run.
    pub max_torque: Vec<f64>,
    /// Per joint: Σ |τ(k+1) − τ(k)| over the steps after the load (the whole run without one),
    /// N·m or N: how much the torque moves, so that chatter is measured rather than seen.
    pub torque_variation: Vec<f64>,
    /// The adaptive estimate at the end (θ̂ or β̂), for adaptive controllers.
    pub params_final: Option<Vec<f64>>,
    /// The plant's parameters with the payload, in the estimate's form (θ or β).
    pub params_true: Vec<f64>,
    /// Whether the run stopped early.
    pub diverged: bool,
    /// When it stopped, s.
    pub diverged_at: Option<f64>,
    /// The Cartesian figures of a task-space scenario (`[task]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task: Option<crate::simulation::TaskMetrics>,
}

fn rms(rows: &[Vec<f64>], n: usize) -> Vec<f64> {
    if rows.is_empty() {
        return vec![0.0; n];
    }
    (0..n)
        .map(|j| (rows.iter().map(|e| e[j] * e[j]).sum::<f64>() / rows.len() as f64).sqrt())
        .collect()
}

/// Metrics of `run` around the load at `t_load` (`None`: the whole run counts as before).
pub fn metrics(run: &Run, t_load: Option<f64>) -> Metrics {
    let s = &run.series;
    let n = run.joint_names.len();
    let errors: Vec<Vec<f64>> = (0..s.t.len()).map(|k| s.error(k)).collect();
    let split = |t: f64| t_load.is_some_and(|tl| t >= tl - 1e-9);
    let before: Vec<Vec<f64>> = errors
        .iter()
        .zip(&s.t)
        .filter(|(_, &t)| !split(t))
        .map(|(e, _)| e.clone())
        .collect();
    let after: Vec<Vec<f64>> = errors
        .iter()
        .zip(&s.t)
        .filter(|(_, &t)| split(t))
        .map(|(e, _)| e.clone())
        .collect();
    let max_abs = |rows: &[Vec<f64>], j: usize| rows.iter().fold(0.0f64, |m, e| m.max(e[j].abs()));
    let settling_time = match (t_load, &run.diverged) {
        (Some(tl), None) => {
            // The last sample after the load outside the band, searched from the end.
            let last_out = errors
                .iter()
                .zip(&s.t)
                .rev()
                .take_while(|(_, &t)| t >= tl - 1e-9)
                .find(|(e, _)| e.iter().any(|x| x.abs() >= SETTLING_BAND))
                .map(|(_, &t)| t);
            let dt = if s.t.len() > 1 { s.t[1] - s.t[0] } else { 0.0 };
            match last_out {
                None => Some(0.0),
                Some(t) if (t - s.t[s.t.len() - 1]).abs() < 1e-12 => None,
                Some(t) => Some(t + dt - tl),
            }
        }
        _ => None,
    };
    Metrics {
        controller: run.controller.clone(),
        robot: run.robot.clone(),
        t_load,
        rms_error_before: rms(&before, n),
        rms_error_after: rms(&after, n),
        max_error_after: (0..n).map(|j| max_abs(&after, j)).collect(),
        final_error: errors.last().cloned().unwrap_or_default(),
        settling_time,
        max_torque: (0..n).map(|j| max_abs(&s.tau, j)).collect(),
        torque_variation: (0..n)
            .map(|j| {
                let from = s.t.iter().position(|&t| t_load.is_none() || split(t));
                let tau = &s.tau[from.unwrap_or(s.tau.len())..];
                tau.windows(2).map(|w| (w[1][j] - w[0][j]).abs()).sum()
            })
            .collect(),
        params_final: s.theta_hat.last().cloned(),
        params_true: run.params_true.clone(),
        diverged: run.diverged.is_some(),
        diverged_at: run.diverged.as_ref().map(|d| d.time),
        task: None,
    }
}
