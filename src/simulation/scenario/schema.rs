//! The scenario file's schema: the tables and fields serde reads, with their defaults.

use std::path::PathBuf;

use serde::Deserialize;

use crate::control::Adapt;
use crate::simulation::trajectory::JointTrajectory;
use crate::simulation::Integrator;

/// A diagonal gain: one number for every joint (or parameter), or one per joint.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Gain {
    Scalar(f64),
    Diagonal(Vec<f64>),
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    pub time: f64,
    pub mass: f64,
    pub frame: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    pub q: Vec<f64>,
    #[serde(default)]
    pub qd: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CtcSpec {
    pub kp: Gain,
    pub kd: Gain,
}

#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ProjectionSpec {
    #[serde(default)]
    pub physical: bool,
    pub lower: Option<Gain>,
    pub upper: Option<Gain>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActcSpec {
    pub kp: Gain,
    pub kd: Gain,
    pub lambda: Gain,
    pub gamma: Gain,
    #[serde(default)]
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
pub struct SlotineLiSpec {
    pub lambda: Gain,
    pub kd: Gain,
    pub gamma: Gain,
    #[serde(default)]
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
    pub kp: Gain,
    pub kd: Gain,
    pub lambda: Gain,
    pub gamma: Gain,
    /// Γ_j = gamma · (|θ_j| + 1e-3)² with θ the nominal parameters: each parameter adapts at
    /// a rate of its own size, which arms whose parameters span four decades (a 8 kg upper arm,
    /// a 1e-3 kg·m² wrist) need.
    #[serde(default)]
    pub relative_gamma: bool,
    #[serde(default)]
    pub projection: Option<ProjectionSpec>,
    #[serde(default)]
    pub sigma: f64,
    #[serde(default)]
    pub dead_zone: f64,
}

#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ControllersSpec {
    pub ctc: Option<CtcSpec>,
    pub actc: Option<ActcSpec>,
    pub actc_craig: Option<ActcCraigSpec>,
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
    pub viscous: Option<Gain>,
    pub coulomb: Option<Gain>,
    pub offset: Option<Gain>,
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
pub struct BoundsSpec {
    #[serde(default = "default_max_position")]
    pub max_position: f64,
    #[serde(default = "default_max_velocity")]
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
pub struct ReportSpec {
    /// The plane that spatial arms are projected onto in figures and animations: xy, xz or yz.
    #[serde(default = "default_plane")]
    pub plane: String,
    #[serde(default)]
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
pub struct Scenario {
    #[serde(skip)]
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
    pub duration: f64,
    pub dt: f64,
    #[serde(default = "default_integrator")]
    pub integrator: Integrator,
    /// The frame whose path is recorded and drawn.
    #[serde(default = "default_tool")]
    pub tool: String,
    pub trajectory: Vec<JointTrajectory>,
    #[serde(default)]
    pub payload: Vec<PayloadSpec>,
    #[serde(default)]
    pub initial: Option<InitialSpec>,
    #[serde(default)]
    pub controllers: ControllersSpec,
    #[serde(default)]
    pub bounds: BoundsSpec,
    #[serde(default)]
    pub friction: Option<FrictionSpec>,
    #[serde(default)]
    pub plant: PlantSpec,
    #[serde(default)]
    pub report: ReportSpec,
    /// A task-space scenario: the frame's circle and its controllers.
    #[serde(default)]
    pub task: Option<crate::simulation::task::TaskSpec>,
}

/// The controllers a scenario can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ControllerKind {
    Ctc,
    Actc,
    ActcPaperSign,
    ActcCraig,
    SlotineLi,
    /// `[task.osc]`.
    Osc,
    /// `[task.adaptive]`.
    AdaptiveOsc,
}
