//! The scenario file's schema: the tables and fields serde reads, with their defaults.

use std::path::PathBuf;

use serde::Deserialize;

use crate::control::Adapt;
use crate::simulation::Integrator;
use crate::simulation::JointTrajectory;

/// A diagonal gain: one number for every joint (or parameter), or one per joint.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Gain {
    /// The same value on the whole diagonal.
    Scalar(f64),
    /// One value per joint (or parameter).
    Diagonal(Vec<f64>),
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[[payload]]`: a point mass attached during the run.
pub struct PayloadSpec {
    /// When it is attached, s.
    pub time: f64,
    /// Its mass, kg (≥ 0).
    pub mass: f64,
    /// The frame or link it is attached at.
    pub frame: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[initial]`: the plant's initial state, instead of the trajectory's at t = 0.
pub struct InitialSpec {
    /// q at t = 0, one per joint.
    pub q: Vec<f64>,
    #[serde(default)]
    /// q̇ at t = 0 (default: zero).
    pub qd: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[controllers.ctc]`: computed-torque control.
pub struct CtcSpec {
    /// K_p, 1/s².
    pub kp: Gain,
    /// K_d, 1/s.
    pub kd: Gain,
}

#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
/// `projection`: how an adaptive law keeps its estimate in bounds.
pub struct ProjectionSpec {
    #[serde(default)]
    /// Keep every body physically consistent.
    pub physical: bool,
    /// Lower bounds per parameter.
    pub lower: Option<Gain>,
    /// Upper bounds per parameter.
    pub upper: Option<Gain>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[controllers.actc]`: adaptive computed-torque control (also run with the paper's sign as
/// `actc-paper-sign`).
pub struct ActcSpec {
    /// K_p, 1/s².
    pub kp: Gain,
    /// K_d, 1/s.
    pub kd: Gain,
    /// Λ of s = ė + Λ e, 1/s.
    pub lambda: Gain,
    /// Γ, one number or one per adapted parameter.
    pub gamma: Gain,
    #[serde(default)]
    /// Bounds and physical consistency of θ̂.
    pub projection: Option<ProjectionSpec>,
    /// `standard` (θ, 10 per body) or `base` (the base parameters β).
    #[serde(default)]
    pub adapt: Adapt,
    /// σ-modification: the leak towards the initial estimate (1/s, default 0).
    #[serde(default)]
    pub sigma: f64,
    /// Dead zone on ‖s‖ (rad/s, default 0).
    #[serde(default)]
    pub dead_zone: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[controllers.slotine_li]`: Slotine–Li adaptive control.
pub struct SlotineLiSpec {
    /// Λ of q̇_r = q̇_d + Λ e, 1/s.
    pub lambda: Gain,
    /// K_D of the term K_D s.
    pub kd: Gain,
    /// Γ, one number or one per adapted parameter.
    pub gamma: Gain,
    #[serde(default)]
    /// Bounds and physical consistency of θ̂.
    pub projection: Option<ProjectionSpec>,
    /// `standard` (θ, 10 per body) or `base` (the base parameters β).
    #[serde(default)]
    pub adapt: Adapt,
    /// σ-modification: the leak towards the initial estimate (1/s, default 0).
    #[serde(default)]
    pub sigma: f64,
    /// Dead zone on ‖s‖ (rad/s, default 0).
    #[serde(default)]
    pub dead_zone: f64,
}

/// The Craig–Hsu–Sastry law: ACTC's gains, Λ for the filtered error, Γ, and its projection and
/// robust modifications.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActcCraigSpec {
    /// K_p, 1/s².
    pub kp: Gain,
    /// K_d, 1/s.
    pub kd: Gain,
    /// Λ of the filtered error s = ė + Λ e, below K_d, 1/s.
    pub lambda: Gain,
    /// Γ, one number or one per parameter (or the scale of `relative_gamma`).
    pub gamma: Gain,
    /// Γ_j = gamma · (|θ_j| + 1e-3)² with θ the nominal parameters: each parameter adapts at
    /// a rate of its own size, which arms whose parameters span four decades (a 8 kg upper arm,
    /// a 1e-3 kg·m² wrist) need.
    #[serde(default)]
    pub relative_gamma: bool,
    #[serde(default)]
    /// Bounds and physical consistency of θ̂ (physical keeps M̂ positive definite).
    pub projection: Option<ProjectionSpec>,
    #[serde(default)]
    /// σ-modification: the leak towards the initial estimate (1/s, default 0).
    pub sigma: f64,
    #[serde(default)]
    /// Dead zone on ‖s‖ (rad/s, default 0).
    pub dead_zone: f64,
}

#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
/// `[controllers]`: the joint-space controllers to run, each with its gains.
pub struct ControllersSpec {
    /// Computed-torque control.
    pub ctc: Option<CtcSpec>,
    /// Adaptive computed-torque control.
    pub actc: Option<ActcSpec>,
    /// The Craig–Hsu–Sastry adaptive law.
    pub actc_craig: Option<ActcCraigSpec>,
    /// Slotine–Li adaptive control.
    pub slotine_li: Option<SlotineLiSpec>,
}

pub(super) fn default_smoothing() -> f64 {
    0.05
}

fn default_true() -> bool {
    true
}

/// Joint friction and armature in the plant. Without a `[friction]` table the plant has none,
/// whatever the description says; with one, each value is the description's unless given
/// here (one number for every joint, or one per joint).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Viscous coefficient fv, N·m·s/rad or N·s/m.
    pub viscous: Option<Gain>,
    /// Coulomb level fc, N·m or N.
    pub coulomb: Option<Gain>,
    /// Constant offset fo, N·m or N.
    pub offset: Option<Gain>,
    /// Armature ia, kg·m² or kg.
    pub armature: Option<Gain>,
    /// Whether the controllers' models know it (feed-forward compensation); false makes it
    /// a disturbance they must reject.
    #[serde(default = "default_true")]
    pub model: bool,
    /// ε of the plant's Coulomb model fc·tanh(q̇/ε), in rad/s or m/s. The step's slope fc/ε
    /// must be resolved by the integrator: with dt = 1 ms and fc of a few N·m, ε = 1e-3 makes
    /// RK4 lose 1e-3 J per reversal; the default 0.05 keeps the energy balance to 1e-6 J.
    #[serde(default = "default_smoothing")]
    pub smoothing: f64,
}

/// Sensors and actuators of the plant; every field is optional and off by default.
#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Gaussian noise (standard deviation) on the measured q, rad or m.
    #[serde(default)]
    pub noise_q: f64,
    /// Gaussian noise on the measured q̇, rad/s or m/s.
    #[serde(default)]
    pub noise_qd: f64,
    /// Encoder resolution: the measured q is a multiple of it.
    #[serde(default)]
    pub resolution: f64,
    /// Clip the torque to the description's effort limits.
    #[serde(default)]
    pub saturation: bool,
    /// Clip the torque to these limits instead (a number or one per joint).
    pub effort: Option<Gain>,
    /// Steps of actuation delay.
    #[serde(default)]
    pub delay: usize,
    #[serde(default)]
    /// Seed of the noise.
    pub seed: u64,
}

fn default_max_position() -> f64 {
    1e3
}
fn default_max_velocity() -> f64 {
    1e4
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[bounds]`: |q| and |q̇| beyond which a run stops as diverged.
pub struct BoundsSpec {
    #[serde(default = "default_max_position")]
    /// Largest |q|, rad or m (default 1e3).
    pub max_position: f64,
    #[serde(default = "default_max_velocity")]
    /// Largest |q̇|, rad/s or m/s (default 1e4).
    pub max_velocity: f64,
}

impl Default for BoundsSpec {
    fn default() -> Self {
        BoundsSpec {
            max_position: default_max_position(),
            max_velocity: default_max_velocity(),
        }
    }
}

fn default_plane() -> String {
    "xy".into()
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// `[report]`: how the report draws the runs.
pub struct ReportSpec {
    /// The plane that spatial arms are projected onto in figures and animations: xy, xz or yz.
    #[serde(default = "default_plane")]
    pub plane: String,
    #[serde(default)]
    /// The report's title (default: the scenario's path and robot).
    pub title: Option<String>,
}

impl Default for ReportSpec {
    fn default() -> Self {
        ReportSpec {
            plane: default_plane(),
            title: None,
        }
    }
}

fn default_integrator() -> Integrator {
    Integrator::Rk4
}

pub(super) fn default_tool() -> String {
    "ee".into()
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
/// A scenario file: the robot, the desired motion, the payload, the plant and the controllers to
/// compare (see `docs/scenarios.md`).
pub struct Scenario {
    #[serde(skip)]
    /// The file it was read from.
    pub path: PathBuf,
    /// The file's text, to give the line of a field in messages.
    #[serde(skip)]
    pub text: String,
    /// A generated robot's name, or a description file (relative to this file).
    pub robot: String,
    /// For a description file: refuse inertias that break the triangle inequality instead of
    /// warning (the CLIs' `--strict` sets it too).
    #[serde(default)]
    pub strict: bool,
    /// Simulated time, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    #[serde(default = "default_integrator")]
    /// `rk4` (default) or `euler`.
    pub integrator: Integrator,
    /// The frame whose path is recorded and drawn.
    #[serde(default = "default_tool")]
    pub tool: String,
    /// `[[trajectory]]`: the desired motion, one table per joint.
    pub trajectory: Vec<JointTrajectory>,
    #[serde(default)]
    /// `[[payload]]`: masses attached during the run.
    pub payload: Vec<PayloadSpec>,
    #[serde(default)]
    /// `[initial]`: the plant's initial state.
    pub initial: Option<InitialSpec>,
    #[serde(default)]
    /// `[controllers]`.
    pub controllers: ControllersSpec,
    #[serde(default)]
    /// `[bounds]`.
    pub bounds: BoundsSpec,
    #[serde(default)]
    /// `[friction]`: joint friction in the plant.
    pub friction: Option<FrictionSpec>,
    #[serde(default)]
    /// `[plant]`: sensors and actuators.
    pub plant: PlantSpec,
    #[serde(default)]
    /// `[report]`.
    pub report: ReportSpec,
    /// A task-space scenario: the frame's circle and its controllers.
    #[serde(default)]
    pub task: Option<crate::simulation::TaskSpec>,
}

/// The controllers a scenario can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ControllerKind {
    /// `[controllers.ctc]`.
    Ctc,
    /// `[controllers.actc]`.
    Actc,
    /// `[controllers.actc]` with the paper's (unstable) adaptation sign.
    ActcPaperSign,
    /// `[controllers.actc_craig]`.
    ActcCraig,
    /// `[controllers.slotine_li]`.
    SlotineLi,
    /// `[task.osc]`.
    Osc,
    /// `[task.adaptive]`.
    AdaptiveOsc,
}
