//! The task-space part of a scenario: `[task]` (the frame and its circle) with the controllers
//! `[task.osc]` and `[task.adaptive]`, and the Cartesian metrics of a run.

use serde::{Deserialize, Serialize};

use crate::control::{pose_error, AdaptiveTaskSpace, Circle, Controller, Osc, Posture};
use crate::dynamics::TaskSpace;
use crate::error::Result;
use crate::simulation::Run;
use crate::simulation::{Gain, Scenario};

fn default_damping() -> f64 {
    1e-3
}

/// `[task]`: the frame tracks a horizontal circle at the orientation it starts with.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// A named frame or a link (default: the scenario's `tool`).
    pub frame: Option<String>,
    /// m.
    pub radius: f64,
    /// s.
    pub period: f64,
    /// m, world axes; default: the frame's start position less the radius along x, so that
    /// the circle starts where the frame is.
    pub center: Option<[f64; 3]>,
    /// `[task.osc]`: the operational-space controller, if run.
    pub osc: Option<OscSpec>,
    /// `[task.adaptive]`: the adaptive task-space controller, if run.
    pub adaptive: Option<AdaptiveSpec>,
}

/// `[task.osc]`: Khatib's operational-space controller.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OscSpec {
    /// 1/s²: one number, or six (position then orientation).
    pub kp: Gain,
    /// 1/s.
    pub kd: Gain,
    /// Null-space posture gains (1/s², 1/s) towards the initial q; 0: none.
    #[serde(default)]
    pub posture_kp: f64,
    #[serde(default)]
    /// See `posture_kp`.
    pub posture_kd: f64,
    /// λ of the damped inverse of J M⁻¹ Jᵀ.
    #[serde(default = "default_damping")]
    pub damping: f64,
}

/// `[task.adaptive]`: Slotine–Li with a task-space reference.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSpec {
    /// Λ of the task error, 1/s: one number or six.
    pub lambda: Gain,
    /// K_D as a bandwidth, 1/s: joint i gets kd · M_ii(q₀), so that light wrist joints are not
    /// given the gain of the shoulder.
    pub kd: f64,
    /// Γ_j = gamma · (|θ_j| + 0.01): each parameter adapts at a rate of its own size.
    pub gamma: f64,
    /// Null-space posture rate towards the initial q, 1/s; 0: none.
    #[serde(default)]
    pub posture_kp: f64,
    #[serde(default = "default_damping")]
    /// λ of the damped pseudo-inverse of J.
    pub damping: f64,
}

/// The Cartesian figures of a run after the load (the whole run without one).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TaskMetrics {
    /// The tracked frame.
    pub frame: String,
    /// RMS position error, mm.
    pub rms_position_error_mm: f64,
    /// Largest position error, mm.
    pub max_position_error_mm: f64,
    /// RMS orientation error, degrees.
    pub rms_orientation_error_deg: f64,
    /// Largest orientation error, degrees.
    pub max_orientation_error_deg: f64,
    /// Seconds after the load beyond which the position error stays below
    /// [`POSITION_BAND_MM`]; `None` if it never does (or the run diverged).
    pub settling_time: Option<f64>,
    /// Σ_k Σ_i |τ_i(k+1) − τ_i(k)| after the load, N·m.
    pub torque_variation: f64,
    /// The smallest eigenvalue of J M⁻¹ Jᵀ (OSC) or J Jᵀ (adaptive) seen, and the steps at
    /// which it was below the damping's square: how near the path came to a singularity.
    pub min_task_eigenvalue: Option<f64>,
    /// See `min_task_eigenvalue`.
    pub damped_steps: Option<usize>,
}

/// The position error that counts as settled, mm.
pub const POSITION_BAND_MM: f64 = 1.0;

impl Scenario {
    /// The frame index of `[task]`, the circle it tracks from the initial state, and q₀.
    fn task_reference<D: TaskSpace<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        task: &TaskSpec,
    ) -> Result<(usize, Circle, [f64; N])> {
        let name = task.frame.as_deref().unwrap_or(&self.tool);
        let frame = robot.frame_index(name).ok_or_else(|| {
            let known: Vec<&str> = robot.frames().iter().map(|f| f.name).collect();
            self.err(
                "task.frame",
                format!(
                    "`{}` has no frame or link `{name}` (its frames: {})",
                    robot.name(),
                    known.join(", ")
                ),
            )
        })?;
        for (field, x) in [("task.radius", task.radius), ("task.period", task.period)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(self.err(field, format!("must be positive, got {x}")));
            }
        }
        let (q0, _) = self.setup(robot)?.start();
        let pose = robot
            .frame_pose(&q0, frame)
            .ok_or_else(|| self.err("task.frame", "no pose"))?;
        let p = pose.translation;
        let center = task.center.unwrap_or([p[0] - task.radius, p[1], p[2]]);
        let circle = Circle {
            center,
            radius: task.radius,
            period: task.period,
            rotation: pose.rotation,
        };
        Ok((frame, circle, q0))
    }

    /// The task-space controllers `[task]` configures (`osc` and `adaptive` select one).
    pub(crate) fn task_controllers<D: TaskSpace<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        which: Option<&str>,
    ) -> Result<Vec<Box<dyn Controller<N, P>>>> {
        let Some(task) = &self.task else {
            return match which {
                Some(w) => Err(self.err("task", format!("`{w}` needs a [task] table"))),
                None => Ok(Vec::new()),
            };
        };
        let (frame, circle, q0) = self.task_reference(robot, task)?;
        let mut out: Vec<Box<dyn Controller<N, P>>> = Vec::new();
        if let (Some(s), None | Some("osc")) = (&task.osc, which) {
            let kp = self.positive::<6>("task.osc.kp", &s.kp, "task directions")?;
            let kd = self.positive::<6>("task.osc.kd", &s.kd, "task directions")?;
            let mut c = Osc::new(robot.clone(), frame, circle, kp, kd);
            c.damping = self.non_negative("task.osc.damping", s.damping)?;
            let (pkp, pkd) = (
                self.non_negative("task.osc.posture_kp", s.posture_kp)?,
                self.non_negative("task.osc.posture_kd", s.posture_kd)?,
            );
            c.posture = (pkp > 0.0 || pkd > 0.0).then_some(Posture {
                q: q0,
                kp: pkp,
                kd: pkd,
            });
            out.push(Box::new(c));
        }
        if let (Some(s), None | Some("adaptive")) = (&task.adaptive, which) {
            let lambda =
                self.positive::<6>("task.adaptive.lambda", &s.lambda, "task directions")?;
            let kd = self.non_negative("task.adaptive.kd", s.kd)?;
            let gamma = self.non_negative("task.adaptive.gamma", s.gamma)?;
            let theta = robot.nominal_params();
            let m = robot.mass_matrix(&q0, &theta);
            let k_d = std::array::from_fn(|i| kd * m[i][i]);
            let g = std::array::from_fn(|j| gamma * (theta[j].abs() + 0.01));
            let mut c = AdaptiveTaskSpace::new(robot.clone(), frame, circle, lambda, k_d, g, theta);
            c.damping = self.non_negative("task.adaptive.damping", s.damping)?;
            let pkp = self.non_negative("task.adaptive.posture_kp", s.posture_kp)?;
            c.posture = (pkp > 0.0).then_some(Posture {
                q: q0,
                kp: pkp,
                kd: 0.0,
            });
            out.push(Box::new(c));
        }
        if let (true, Some(w)) = (out.is_empty(), which) {
            return Err(self.err("task", format!("no [task.{w}] table")));
        }
        Ok(out)
    }

    fn non_negative(&self, field: &str, x: f64) -> Result<f64> {
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("must be ≥ 0, got {x}")))
        }
    }

    /// For a scenario with `[task]`: the reference path in `run`'s desired tool positions
    /// (what the figures and the animation draw), the position (mm) and orientation (degrees)
    /// error of every step, and the Cartesian metrics.
    pub fn task_outcome<D: TaskSpace<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        run: &mut Run,
        diagnostics: &[(&'static str, f64)],
    ) -> Result<Option<(TaskMetrics, Vec<[f64; 2]>)>> {
        let Some(task) = &self.task else {
            return Ok(None);
        };
        let (frame, circle, _) = self.task_reference(robot, task)?;
        let s = &mut run.series;
        let mut errors = Vec::with_capacity(s.t.len());
        for (k, &t) in s.t.iter().enumerate() {
            let target = circle.at(t);
            s.tool_des[k] = target.position;
            let q: [f64; N] = std::array::from_fn(|i| s.q[k][i]);
            let e = robot
                .frame_pose(&q, frame)
                .map_or([f64::NAN; 6], |pose| pose_error(&pose, &target));
            let p = 1e3 * e[..3].iter().map(|x| x * x).sum::<f64>().sqrt();
            let r = e[3..]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
                .to_degrees();
            errors.push([p, r]);
        }
        let s = &run.series;
        let from = self.t_load().unwrap_or(0.0) - 1e-9;
        let (mut pos, mut rot) = (Vec::new(), Vec::new());
        let mut last_out = None;
        for (&t, &[p, r]) in s.t.iter().zip(&errors).filter(|(&t, _)| t >= from) {
            if p >= POSITION_BAND_MM {
                last_out = Some(t);
            }
            pos.push(p);
            rot.push(r);
        }
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
        let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(*x));
        let end = s.t.last().copied().unwrap_or(0.0);
        let dt = self.dt;
        let settling_time = match (last_out, &run.diverged) {
            (_, Some(_)) => None,
            (None, None) => Some(0.0),
            (Some(t), None) if (t - end).abs() < 1e-12 => None,
            (Some(t), None) => Some(t + dt - from.max(0.0)),
        };
        let first = s.t.iter().position(|&t| t >= from).unwrap_or(s.t.len());
        let torque_variation = s.tau[first..]
            .windows(2)
            .map(|w| {
                w[1].iter()
                    .zip(&w[0])
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>()
            })
            .sum();
        let diag = |k: &str| diagnostics.iter().find(|(n, _)| *n == k).map(|(_, x)| *x);
        let metrics = TaskMetrics {
            frame: task.frame.clone().unwrap_or_else(|| self.tool.clone()),
            rms_position_error_mm: rms(&pos),
            max_position_error_mm: max(&pos),
            rms_orientation_error_deg: rms(&rot),
            max_orientation_error_deg: max(&rot),
            settling_time,
            torque_variation,
            min_task_eigenvalue: diag("min_task_eigenvalue"),
            damped_steps: diag("damped_steps").map(|x| x as usize),
        };
        Ok(Some((metrics, errors)))
    }
}
