//! The paper's experiment in orbit: a free-floating space manipulator tracks a joint path with
//! CTC, ACTC and Slotine–Li and captures a payload at its end effector, while its base drifts.
//!
//! Nothing acts on the base, gravity is zero, and the captured payload moves with the gripper
//! (soft docking), so that the momentum is conserved before the capture and after it: the
//! capture adds the payload's own momentum, m v_ee.

use std::path::Path;

use serde::Deserialize;

use super::floating::rk4_step;
use crate::control::floating::{
    Estimate, FloatingActc, FloatingController, FloatingCtc, FloatingSlotineLi, JointTarget,
};
use crate::dynamics::params;
use crate::error::{Error, Result};
use crate::floating::BASE_NV;
use crate::FloatingRobot;

/// An orbit scenario file (`scenarios/orbit.toml`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitScenario {
    /// The floating robot, a generated one (`space_arm`).
    pub robot: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Control and integration step, s.
    pub dt: f64,
    /// The joint path.
    pub trajectory: OrbitPath,
    /// The captured payload.
    pub payload: Capture,
    /// CTC's gains.
    pub ctc: CtcGains,
    /// ACTC's gains and adaptation.
    pub actc: ActcGains,
    /// Slotine–Li's gains and adaptation.
    pub slotine_li: SlotineLiGains,
}

/// q_d,i(t) = offset_i + amplitude_i sin(2π frequency_i t), one entry per joint.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitPath {
    /// rad.
    pub offset: Vec<f64>,
    /// rad.
    pub amplitude: Vec<f64>,
    /// Hz.
    pub frequency: Vec<f64>,
}

/// A point mass joined to a frame at a time.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Capture {
    /// s.
    pub time: f64,
    /// kg.
    pub mass: f64,
    /// The named frame it is joined at (its origin).
    pub frame: String,
}

/// CTC: K_p, K_d per joint.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CtcGains {
    /// 1/s².
    pub kp: Vec<f64>,
    /// 1/s.
    pub kd: Vec<f64>,
}

/// The adaptation gains of the payload body's parameters: Γ for its mass, first moments and
/// inertia (the other bodies are not adapted).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadGamma {
    /// Γ of m.
    pub mass: f64,
    /// Γ of m·c.
    pub first_moment: f64,
    /// Γ of the inertia entries.
    pub inertia: f64,
}

/// ACTC: K_p, K_d, Λ per joint and Γ.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActcGains {
    /// 1/s².
    pub kp: Vec<f64>,
    /// 1/s.
    pub kd: Vec<f64>,
    /// 1/s.
    pub lambda: Vec<f64>,
    /// Γ.
    pub gamma: PayloadGamma,
    /// σ of the σ-modification, 1/s (default 0).
    #[serde(default)]
    pub sigma: f64,
}

/// Slotine–Li: Λ, K_D per joint and Γ.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotineLiGains {
    /// 1/s.
    pub lambda: Vec<f64>,
    /// N·m·s.
    pub kd: Vec<f64>,
    /// Γ.
    pub gamma: PayloadGamma,
    /// σ of the σ-modification, 1/s (default 0).
    #[serde(default)]
    pub sigma: f64,
    /// The low-pass factor of the measured base acceleration (default 0.9; 0: none).
    #[serde(default = "default_base_filter")]
    pub base_filter: f64,
}

fn default_base_filter() -> f64 {
    0.9
}

impl OrbitScenario {
    /// Reads a scenario file; a bad key or value is an error naming the file, line and field.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let s: OrbitScenario = toml::from_str(&text).map_err(|e| {
            let location = e.span().map(|sp| {
                let before = &text[..sp.start];
                let line = before.matches('\n').count() + 1;
                (line, sp.start - before.rfind('\n').map_or(0, |i| i + 1) + 1)
            });
            Error::ScenarioSyntax {
                path: path.to_owned(),
                location,
                message: e.message().to_owned(),
            }
        })?;
        s.check(path, &text)?;
        Ok(s)
    }

    fn check(&self, path: &Path, text: &str) -> Result<()> {
        // The line of a field's key, for the message.
        let bad = |field: &str, message: String| {
            Err(Error::Scenario {
                path: path.to_owned(),
                line: field_line(text, field),
                field: field.into(),
                message,
            })
        };
        if !(self.dt > 0.0 && self.duration > self.dt) {
            return bad(
                "dt",
                format!(
                    "need 0 < dt < duration, got dt = {} and duration = {}",
                    self.dt, self.duration
                ),
            );
        }
        if !(self.payload.mass >= 0.0 && self.payload.mass.is_finite()) {
            return bad(
                "payload.mass",
                format!("must be finite and ≥ 0, got {}", self.payload.mass),
            );
        }
        let lists = [
            ("trajectory.offset", &self.trajectory.offset),
            ("trajectory.amplitude", &self.trajectory.amplitude),
            ("trajectory.frequency", &self.trajectory.frequency),
            ("ctc.kp", &self.ctc.kp),
            ("ctc.kd", &self.ctc.kd),
            ("actc.kp", &self.actc.kp),
            ("actc.kd", &self.actc.kd),
            ("actc.lambda", &self.actc.lambda),
            ("slotine_li.lambda", &self.slotine_li.lambda),
            ("slotine_li.kd", &self.slotine_li.kd),
        ];
        let n = self.trajectory.offset.len();
        for (field, list) in lists {
            if list.len() != n {
                return bad(
                    field,
                    format!("has {} entries; trajectory.offset has {n}", list.len()),
                );
            }
            if let Some(x) = list.iter().find(|x| !x.is_finite()) {
                return bad(field, format!("contains the non-finite value {x}"));
            }
        }
        Ok(())
    }

    /// The joint target at time t.
    pub fn target(&self, t: f64) -> JointTarget {
        let p = &self.trajectory;
        let w: Vec<f64> = p
            .frequency
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let n = p.offset.len();
        JointTarget {
            q: (0..n)
                .map(|i| p.offset[i] + p.amplitude[i] * (w[i] * t).sin())
                .collect(),
            qd: (0..n)
                .map(|i| p.amplitude[i] * w[i] * (w[i] * t).cos())
                .collect(),
            qdd: (0..n)
                .map(|i| -p.amplitude[i] * w[i] * w[i] * (w[i] * t).sin())
                .collect(),
        }
    }
}

/// The line (from 1) where a field's key is written, for messages: the first `key =` of the
/// last segment of its path.
fn field_line(text: &str, field: &str) -> Option<usize> {
    let key = field.rsplit('.').next().unwrap_or(field);
    let at = text.lines().position(|l| {
        l.trim_start()
            .strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with('='))
    });
    at.map(|l| l + 1)
}

/// One controller's run: samples every step, and its metrics.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OrbitRun {
    /// The robot.
    pub robot: String,
    /// The controller.
    pub controller: String,
    /// t, s.
    pub t: Vec<f64>,
    /// |e| over the joints, rad.
    pub error: Vec<f64>,
    /// The base position in the world, m.
    pub base_position: Vec<[f64; 3]>,
    /// The base's rotation angle from its start, rad.
    pub base_rotation: Vec<f64>,
    /// The momentum about the centre of mass, world axes: linear (N·s), angular (N·m·s).
    pub momentum: Vec<[f64; 6]>,
    /// |τ| over the joints, N·m.
    pub torque: Vec<f64>,
    /// The payload body's mass estimate, kg (adaptive laws).
    pub mass_estimate: Vec<f64>,
    /// The summary, over the samples there are.
    pub metrics: OrbitMetrics,
    /// Why the run stopped early, if it diverged: the samples up to then are kept.
    pub diverged: Option<String>,
}

impl OrbitRun {
    /// Err with the divergence, for a run that stopped early.
    pub fn check(&self) -> Result<()> {
        match &self.diverged {
            Some(what) => Err(Error::Diverged {
                robot: self.robot.clone(),
                controller: self.controller.clone(),
                time: self.t.last().copied().unwrap_or(0.0),
                what: what.clone(),
            }),
            None => Ok(()),
        }
    }
}

/// What a run is judged by.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct OrbitMetrics {
    /// RMS of |e| before the capture, rad.
    pub rms_error_before: f64,
    /// RMS of |e| after the capture, rad.
    pub rms_error_after: f64,
    /// Largest |e| after the capture, rad.
    pub max_error_after: f64,
    /// |e| at the end, rad.
    pub final_error: f64,
    /// Largest distance of the base from its start, m.
    pub base_drift: f64,
    /// Largest rotation of the base from its start, rad.
    pub base_rotation: f64,
    /// Largest change of the momentum within the phase before the capture and within the one
    /// after it, relative to its size: the integrator's error, not the physics.
    pub momentum_drift: f64,
    /// The change of the momentum at the capture, |Δh| (N·s, N·m·s together).
    pub capture_momentum: f64,
}

fn norm(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The three controllers of a scenario, each with the model of the robot before the capture.
#[allow(clippy::type_complexity)]
pub fn controllers<R, const NQ: usize, const NV: usize, const P: usize>(
    robot: &R,
    s: &OrbitScenario,
    payload_body: usize,
) -> Vec<Box<dyn FloatingController<NQ, NV, P>>>
where
    R: FloatingRobot<NQ, NV, P>,
{
    let theta = robot.nominal_params();
    let gamma = |g: &PayloadGamma| -> [f64; P] {
        let first = (payload_body + 1) * params::PER_BODY;
        std::array::from_fn(|k| match k.checked_sub(first) {
            Some(0) => g.mass,
            Some(1..=3) => g.first_moment,
            Some(4..=9) => g.inertia,
            _ => 0.0,
        })
    };
    vec![
        Box::new(FloatingCtc {
            robot: robot.clone(),
            theta,
            kp: s.ctc.kp.clone(),
            kd: s.ctc.kd.clone(),
        }),
        Box::new(FloatingActc {
            robot: robot.clone(),
            estimate: Estimate::new(theta, gamma(&s.actc.gamma), s.actc.sigma),
            kp: s.actc.kp.clone(),
            kd: s.actc.kd.clone(),
            lambda: s.actc.lambda.clone(),
        }),
        Box::new(FloatingSlotineLi {
            robot: robot.clone(),
            estimate: Estimate::new(theta, gamma(&s.slotine_li.gamma), s.slotine_li.sigma),
            base_filter: s.slotine_li.base_filter,
            base_acc: [0.0; 6],
            lambda: s.slotine_li.lambda.clone(),
            k_d: s.slotine_li.kd.clone(),
        }),
    ]
}

/// Runs every controller of `s` on `robot`; an error names a bad frame or a joint count that
/// does not match. A run that diverges stops there and says so (`OrbitRun::check`), its
/// samples kept.
pub fn run_orbit<R, const NQ: usize, const NV: usize, const P: usize>(
    robot: &R,
    s: &OrbitScenario,
    path: &Path,
) -> Result<Vec<OrbitRun>>
where
    R: FloatingRobot<NQ, NV, P>,
{
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let bad = |field: &str, message: String| Error::Scenario {
        path: path.to_owned(),
        line: field_line(&text, field),
        field: field.into(),
        message,
    };
    if s.trajectory.offset.len() != NV - BASE_NV {
        let msg = format!(
            "the path has {} joints; `{}` has {}",
            s.trajectory.offset.len(),
            robot.name(),
            NV - BASE_NV
        );
        return Err(bad("trajectory.offset", msg));
    }
    let frame = robot
        .frames()
        .iter()
        .find(|f| f.name == s.payload.frame)
        .ok_or_else(|| {
            let names: Vec<&str> = robot.frames().iter().map(|f| f.name).collect();
            let msg = format!(
                "no frame `{}`; `{}` has {}",
                s.payload.frame,
                robot.name(),
                names.join(", ")
            );
            bad("payload.frame", msg)
        })?;
    let body = frame.body.ok_or_else(|| {
        bad(
            "payload.frame",
            "the frame is on the base, not on the arm".into(),
        )
    })?;
    controllers(robot, s, body)
        .into_iter()
        .map(|c| simulate(robot, s, c, body, frame.offset.translation))
        .collect()
}

/// One controller's run (see [`run_orbit`]).
fn simulate<R, const NQ: usize, const NV: usize, const P: usize>(
    robot: &R,
    s: &OrbitScenario,
    mut controller: Box<dyn FloatingController<NQ, NV, P>>,
    body: usize,
    point: [f64; 3],
) -> Result<OrbitRun>
where
    R: FloatingRobot<NQ, NV, P>,
{
    let steps = (s.duration / s.dt).round() as usize;
    let mut theta = robot.nominal_params();
    let start = s.target(0.0);
    let mut q = [0.0; NQ];
    q[6] = 1.0;
    q[7..].copy_from_slice(&start.q);
    let mut v = [0.0; NV];
    v[BASE_NV..].copy_from_slice(&start.qd);
    let mut tau = [0.0; NV];
    let mut captured = false;
    let name = controller.name();
    let mut run = OrbitRun {
        robot: robot.name().into(),
        controller: name.clone(),
        t: Vec::with_capacity(steps),
        error: Vec::new(),
        base_position: Vec::new(),
        base_rotation: Vec::new(),
        momentum: Vec::new(),
        torque: Vec::new(),
        mass_estimate: Vec::new(),
        metrics: OrbitMetrics::default(),
        diverged: None,
    };
    let mass_index = (body + 1) * params::PER_BODY;
    for k in 0..=steps {
        let t = k as f64 * s.dt;
        if !captured && t >= s.payload.time {
            let p = &mut theta[mass_index..mass_index + params::PER_BODY];
            params::add_point_mass(p, s.payload.mass, point);
            captured = true;
        }
        let target = s.target(t);
        // The base's acceleration under the torque held over the last step, as an IMU would
        // measure it.
        let a = robot.forward_dynamics(&q, &v, &tau, &theta);
        let e = norm((0..NV - BASE_NV).map(|i| target.q[i] - q[i + 7]));
        let h = mat_vec(&robot.centroidal_momentum_matrix(&q, &theta), &v);
        if !(e.is_finite() && h.iter().all(|x| x.is_finite())) || e > 10.0 {
            run.diverged = Some(format!("the joint error is {e:.3e} rad (bound 10 rad)"));
            break;
        }
        run.t.push(t);
        run.error.push(e);
        run.base_position.push([q[0], q[1], q[2]]);
        run.base_rotation.push(2.0 * q[6].abs().min(1.0).acos());
        run.momentum.push(h);
        run.torque.push(norm(tau[BASE_NV..].iter().copied()));
        run.mass_estimate
            .push(controller.estimate().map_or(f64::NAN, |th| th[mass_index]));
        if k == steps {
            break;
        }
        let base_acc: [f64; 6] = std::array::from_fn(|i| a[i]);
        tau = controller.control(&q, &v, &base_acc, &target, s.dt);
        let held = tau;
        (q, v) = rk4_step(robot, &q, &v, &theta, s.dt, |_, _, _| held);
    }
    run.metrics = metrics(&run, s.payload.time);
    Ok(run)
}

fn mat_vec<const R: usize, const C: usize>(m: &[[f64; C]; R], x: &[f64; C]) -> [f64; R] {
    std::array::from_fn(|i| (0..C).map(|j| m[i][j] * x[j]).sum())
}

/// The summary of a run with the capture at `capture` s.
fn metrics(run: &OrbitRun, capture: f64) -> OrbitMetrics {
    let split = run
        .t
        .iter()
        .position(|&t| t >= capture)
        .unwrap_or(run.t.len());
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt();
    let (before, after) = run.error.split_at(split);
    let p0 = run.base_position[0];
    let drift = run
        .base_position
        .iter()
        .map(|p| norm((0..3).map(|k| p[k] - p0[k])))
        .fold(0.0, f64::max);
    let phase_drift = |h: &[[f64; 6]]| -> (f64, f64) {
        let Some(h0) = h.first() else {
            return (0.0, 0.0);
        };
        let worst = h
            .iter()
            .map(|x| norm((0..6).map(|i| x[i] - h0[i])))
            .fold(0.0, f64::max);
        (worst, norm(h0.iter().copied()))
    };
    // The momentum right after the capture step starts the second phase.
    let (hb, ha) = run.momentum.split_at(split.min(run.momentum.len()));
    let ((d1, s1), (d2, s2)) = (phase_drift(hb), phase_drift(ha));
    let jump = match (hb.last(), ha.first()) {
        (Some(a), Some(b)) => norm((0..6).map(|i| b[i] - a[i])),
        _ => 0.0,
    };
    OrbitMetrics {
        rms_error_before: rms(before),
        rms_error_after: rms(after),
        max_error_after: after.iter().copied().fold(0.0, f64::max),
        final_error: run.error.last().copied().unwrap_or(0.0),
        base_drift: drift,
        base_rotation: run.base_rotation.iter().copied().fold(0.0, f64::max),
        momentum_drift: (d1 / s1.max(f64::MIN_POSITIVE)).max(d2 / s2.max(f64::MIN_POSITIVE)),
        capture_momentum: jump,
    }
}
