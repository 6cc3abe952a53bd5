//! Scenario files: which robot, how long, which trajectory, which payloads and which controllers
//! with which gains. Loading checks every field against the robot it names.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::control::{
    Actc, ActcCraig, Adapt, AdaptationSign, Controller, Ctc, Projection, SlotineLi,
};
use crate::dynamics::{Dynamics, TaskSpace};
use crate::error::{Error, Result};
use crate::simulation::trajectory::JointTrajectory;
use crate::simulation::{Integrator, Payload, PlantFriction, Realism, Setup};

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

fn default_smoothing() -> f64 {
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

fn default_tool() -> String {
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

/// The line where `field` (`dt`, `payload[1].frame`, `controllers.ctc.kp`) is written in a
/// scenario's text: its key after the header of its table (the i-th one of an array of tables),
/// or the table's header when the key is not written; `None` if neither is found.
fn line_of(text: &str, field: &str) -> Option<usize> {
    let parts: Vec<&str> = field.split('.').collect();
    let (key, tables) = parts.split_last()?;
    let (key, _) = key.split_once('[').unwrap_or((key, ""));
    // The table path with the index of an array-of-tables element, e.g. ("payload", 1).
    let mut want = String::new();
    let mut nth = 0;
    for t in tables {
        let (name, idx) = match t.split_once('[') {
            Some((n, i)) => (n, i.trim_end_matches(']').parse().unwrap_or(0)),
            None => (*t, 0),
        };
        if !want.is_empty() {
            want.push('.');
        }
        want.push_str(name);
        nth = idx;
    }
    let lines: Vec<&str> = text.lines().collect();
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[')
            .then(|| l.trim_matches(['[', ']']).trim().to_string())
    };
    let mut start = 0;
    if !want.is_empty() {
        let mut seen = 0;
        start = lines.iter().position(|l| {
            header(l).is_some_and(|h| h == want) && {
                seen += 1;
                seen > nth
            }
        })? + 1;
    }
    let key_at = lines[start..]
        .iter()
        .take_while(|l| header(l).is_none())
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='))
        });
    let table = if want.is_empty() {
        key.to_string()
    } else {
        format!("{want}.{key}")
    };
    match key_at {
        Some(k) => Some(start + k + 1),
        // The field is itself a table (`[[trajectory]]`): its first header.
        None => lines
            .iter()
            .position(|l| header(l).is_some_and(|h| h == table))
            .map(|k| k + 1)
            .or((start > 0).then_some(start)),
    }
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

impl Scenario {
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.into(),
            source: e,
        })?;
        Scenario::parse(path, &text)
    }

    pub fn parse(path: &Path, text: &str) -> Result<Scenario> {
        let parsed: std::result::Result<Scenario, _> =
            serde_path_to_error::deserialize(toml::Deserializer::new(text));
        let mut s: Scenario = parsed.map_err(|e| {
            let key = e
                .path()
                .to_string()
                .replace(".$__serde_spanned_private_value", "");
            let e = e.into_inner();
            let message = match key.as_str() {
                "." | "" => e.message().trim().to_owned(),
                k => format!("field `{k}`: {}", e.message().trim()),
            };
            let location = e.span().map(|sp| {
                let before = &text[..sp.start];
                (
                    before.matches('\n').count() + 1,
                    before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
                )
            });
            Error::ScenarioSyntax {
                path: path.into(),
                location,
                message,
            }
        })?;
        s.path = path.into();
        s.text = text.to_owned();
        s.check_basic()?;
        Ok(s)
    }

    pub(crate) fn err(&self, field: &str, message: impl Into<String>) -> Error {
        Error::Scenario {
            path: self.path.clone(),
            line: line_of(&self.text, field),
            field: field.into(),
            message: message.into(),
        }
    }

    fn check_basic(&self) -> Result<()> {
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err(self.err("dt", format!("the step must be positive, got {}", self.dt)));
        }
        if !(self.duration > 0.0 && self.duration.is_finite()) {
            return Err(self.err(
                "duration",
                format!("the duration must be positive, got {}", self.duration),
            ));
        }
        if self.dt > self.duration {
            return Err(self.err("dt", "the step is longer than the duration"));
        }
        for (i, p) in self.payload.iter().enumerate() {
            if !(p.mass >= 0.0 && p.mass.is_finite()) {
                return Err(self.err(
                    &format!("payload[{i}].mass"),
                    format!("mass must be ≥ 0, got {}", p.mass),
                ));
            }
            if !(p.time >= 0.0 && p.time.is_finite()) {
                return Err(self.err(
                    &format!("payload[{i}].time"),
                    format!("time must be ≥ 0, got {}", p.time),
                ));
            }
        }
        if !["xy", "xz", "yz"].contains(&self.report.plane.as_str()) {
            return Err(self.err(
                "report.plane",
                format!("`{}` is not one of xy, xz, yz", self.report.plane),
            ));
        }
        match self.robot_file() {
            Some(file) if !file.is_file() => {
                return Err(self.err("robot", format!("no description file {}", file.display())))
            }
            None => {
                if let Err(message) = crate::simulation::run::resolve_robot(&self.robot) {
                    return Err(self.err("robot", message));
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The description file `robot` names, relative to the scenario file, when it is a path
    /// (ends in `.toml` or `.urdf`) rather than the name of a generated robot.
    pub fn robot_file(&self) -> Option<std::path::PathBuf> {
        let ext = std::path::Path::new(&self.robot).extension()?.to_str()?;
        crate::DESCRIPTION_EXTENSIONS.contains(&ext).then(|| {
            self.path
                .parent()
                .unwrap_or(std::path::Path::new(""))
                .join(&self.robot)
        })
    }

    /// The time of the first payload event, which the metrics split at.
    pub fn t_load(&self) -> Option<f64> {
        self.payload.iter().map(|p| p.time).min_by(f64::total_cmp)
    }

    /// The first payload event: its time and the total mass attached then.
    pub fn first_load(&self) -> Option<(f64, f64)> {
        self.t_load().map(|t| {
            (
                t,
                self.payload
                    .iter()
                    .filter(|p| p.time == t)
                    .map(|p| p.mass)
                    .sum(),
            )
        })
    }

    fn gain<const K: usize>(&self, field: &str, g: &Gain, what: &str) -> Result<[f64; K]> {
        let v = match g {
            Gain::Scalar(x) => [*x; K],
            Gain::Diagonal(v) if v.len() == K => std::array::from_fn(|i| v[i]),
            Gain::Diagonal(v) => {
                return Err(self.err(
                    field,
                    format!("has {} entries; the robot has {K} {what}", v.len()),
                ));
            }
        };
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.err(field, "has a non-finite entry"));
        }
        Ok(v)
    }

    pub(crate) fn positive<const K: usize>(
        &self,
        field: &str,
        g: &Gain,
        what: &str,
    ) -> Result<[f64; K]> {
        let v = self.gain::<K>(field, g, what)?;
        if v.iter().any(|x| *x <= 0.0) {
            return Err(self.err(field, format!("gains must be positive, got {v:?}")));
        }
        Ok(v)
    }

    fn projection<const P: usize>(
        &self,
        field: &str,
        p: &Option<ProjectionSpec>,
    ) -> Result<Projection<P>> {
        let Some(p) = p else {
            return Ok(Projection::default());
        };
        Ok(Projection {
            physical: p.physical,
            lower: p
                .lower
                .as_ref()
                .map(|g| self.gain::<P>(&format!("{field}.lower"), g, "parameters"))
                .transpose()?,
            upper: p
                .upper
                .as_ref()
                .map(|g| self.gain::<P>(&format!("{field}.upper"), g, "parameters"))
                .transpose()?,
        })
    }

    /// Checks and sets the robust modifications of the law at `field`.
    fn robust(
        &self,
        field: &str,
        sigma: f64,
        dead_zone: f64,
        robust: &mut crate::control::Robust,
    ) -> Result<()> {
        for (name, x) in [("sigma", sigma), ("dead_zone", dead_zone)] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(self.err(&format!("{field}.{name}"), format!("must be ≥ 0, got {x}")));
            }
        }
        robust.sigma = sigma;
        robust.dead_zone = dead_zone;
        Ok(())
    }

    /// Γ of the adaptive law at `field`: for θ (standard) P values and no β gains; for β the
    /// standard slot unused (ones) and one gain per base parameter.
    #[allow(clippy::type_complexity)]
    fn adaptive_gamma<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        field: &str,
        g: &Gain,
        adapt: Adapt,
        projection: &Option<ProjectionSpec>,
    ) -> Result<([f64; P], Option<Vec<f64>>)> {
        let gamma = format!("{field}.gamma");
        Ok(match adapt {
            Adapt::Standard => (self.positive(&gamma, g, "parameters")?, None),
            Adapt::Base => (
                [1.0; P],
                Some(self.base_gamma(robot, &gamma, g, projection)?),
            ),
        })
    }

    /// Γ of an adaptive law adapting β: one number, or one per base parameter.
    fn base_gamma<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        field: &str,
        g: &Gain,
        projection: &Option<ProjectionSpec>,
    ) -> Result<Vec<f64>> {
        if projection.is_some() {
            return Err(self.err(
                &field.replace(".gamma", ".projection"),
                "adapt = \"base\" has no projection: β has no bounds or physical-consistency constraint of its own",
            ));
        }
        let b = robot.base_param_names().len();
        let v = match g {
            Gain::Scalar(x) => vec![*x; b],
            Gain::Diagonal(v) if v.len() == b => v.clone(),
            Gain::Diagonal(v) => {
                return Err(self.err(
                    field,
                    format!(
                        "has {} entries; with adapt = \"base\" the robot has {b} base parameters",
                        v.len()
                    ),
                ))
            }
        };
        if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(self.err(field, format!("gains must be positive, got {v:?}")));
        }
        Ok(v)
    }

    /// The plant's friction φ (4 per joint), if the scenario has a `[friction]` table.
    pub fn plant_friction<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Option<Vec<f64>>> {
        let Some(f) = &self.friction else {
            return Ok(None);
        };
        let mut phi = robot.nominal_friction();
        let fields = [
            ("viscous", &f.viscous, false),
            ("coulomb", &f.coulomb, false),
            ("offset", &f.offset, true),
            ("armature", &f.armature, false),
        ];
        for (k, (name, g, signed)) in fields.into_iter().enumerate() {
            let Some(g) = g else { continue };
            let field = format!("friction.{name}");
            let v = self.gain::<N>(&field, g, "joints")?;
            if !signed && v.iter().any(|x| *x < 0.0) {
                return Err(self.err(&field, format!("must be ≥ 0, got {v:?}")));
            }
            for i in 0..N {
                phi[4 * i + k] = v[i];
            }
        }
        Ok(Some(phi))
    }

    /// The plant's sensors and actuators from `[plant]`.
    fn realism<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Realism> {
        let p = &self.plant;
        for (name, x) in [
            ("noise_q", p.noise_q),
            ("noise_qd", p.noise_qd),
            ("resolution", p.resolution),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(self.err(&format!("plant.{name}"), format!("must be ≥ 0, got {x}")));
            }
        }
        if p.delay > 1000 {
            return Err(self.err(
                "plant.delay",
                format!(
                    "{} steps is not a delay this simulation models (at most 1000)",
                    p.delay
                ),
            ));
        }
        let effort = match (&p.effort, p.saturation) {
            (Some(g), _) => self.positive::<N>("plant.effort", g, "joints")?.to_vec(),
            (None, true) => {
                let limits = robot.limits();
                if let Some(i) = limits.iter().position(|l| !l.effort.is_finite()) {
                    return Err(self.err(
                        "plant.saturation",
                        format!(
                            "`{}` gives no effort limit for joint `{}`: give `effort` in [plant]",
                            robot.name(),
                            robot.joint_names()[i]
                        ),
                    ));
                }
                limits.iter().map(|l| l.effort).collect()
            }
            (None, false) => Vec::new(),
        };
        Ok(Realism {
            noise_q: p.noise_q,
            noise_qd: p.noise_qd,
            resolution: p.resolution,
            effort,
            delay: p.delay,
            seed: p.seed,
        })
    }

    /// The controllers' model of friction: the plant's when `[friction] model = true`.
    fn model_friction<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Option<Vec<f64>>> {
        match &self.friction {
            Some(f) if f.model => self.plant_friction(robot),
            _ => Ok(None),
        }
    }

    /// The simulation setup for `robot`.
    pub fn setup<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Setup<N>> {
        if self.trajectory.len() != N {
            return Err(self.err(
                "trajectory",
                format!(
                    "has {} joints; `{}` has {N}",
                    self.trajectory.len(),
                    robot.name()
                ),
            ));
        }
        let frame = |field: &str, name: &str| {
            robot.frame_index(name).ok_or_else(|| {
                let names: Vec<&str> = robot.frames().iter().map(|f| f.name).collect();
                self.err(
                    field,
                    format!(
                        "`{}` has no frame `{name}`; its frames are [{}]",
                        robot.name(),
                        names.join(", ")
                    ),
                )
            })
        };
        let payloads = self
            .payload
            .iter()
            .enumerate()
            .map(|(i, p)| {
                Ok(Payload {
                    time: p.time,
                    mass: p.mass,
                    frame: frame(&format!("payload[{i}].frame"), &p.frame)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let tool_frame = if robot.frames().is_empty() && self.tool == default_tool() {
            None
        } else {
            Some(frame("tool", &self.tool)?)
        };
        let initial = match &self.initial {
            None => None,
            Some(i) => {
                let q = self.gain::<N>("initial.q", &Gain::Diagonal(i.q.clone()), "joints")?;
                let qd = match &i.qd {
                    Some(v) => {
                        self.gain::<N>("initial.qd", &Gain::Diagonal(v.clone()), "joints")?
                    }
                    None => [0.0; N],
                };
                Some((q, qd))
            }
        };
        Ok(Setup {
            duration: self.duration,
            dt: self.dt,
            integrator: self.integrator,
            trajectory: std::array::from_fn(|i| self.trajectory[i].clone()),
            payloads,
            initial,
            max_position: self.bounds.max_position,
            max_velocity: self.bounds.max_velocity,
            tool_frame,
            friction: match self.plant_friction(robot)? {
                None => None,
                Some(phi) => {
                    let smoothing = self
                        .friction
                        .as_ref()
                        .map_or(default_smoothing(), |f| f.smoothing);
                    if !(smoothing > 0.0 && smoothing.is_finite()) {
                        return Err(self.err(
                            "friction.smoothing",
                            format!("must be > 0, got {smoothing}"),
                        ));
                    }
                    Some(PlantFriction { phi, smoothing })
                }
            },
            realism: self.realism(robot)?,
        })
    }

    /// The controllers to run: `only` if given, else every one the scenario configures (the
    /// paper-sign ACTC only on request).
    pub fn controllers<D: TaskSpace<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        only: Option<ControllerKind>,
    ) -> Result<Vec<Box<dyn Controller<N, P>>>> {
        let c = &self.controllers;
        let task = |k: &str| {
            self.task.as_ref().is_some_and(|t| match k {
                "osc" => t.osc.is_some(),
                _ => t.adaptive.is_some(),
            })
        };
        let wanted: Vec<ControllerKind> = match only {
            Some(k) => vec![k],
            None => [
                c.ctc.as_ref().map(|_| ControllerKind::Ctc),
                c.actc.as_ref().map(|_| ControllerKind::Actc),
                c.actc_craig.as_ref().map(|_| ControllerKind::ActcCraig),
                c.slotine_li.as_ref().map(|_| ControllerKind::SlotineLi),
                task("osc").then_some(ControllerKind::Osc),
                task("adaptive").then_some(ControllerKind::AdaptiveOsc),
            ]
            .into_iter()
            .flatten()
            .collect(),
        };
        if wanted.is_empty() {
            return Err(self.err("controllers", "no controller configured: add [controllers.ctc], [controllers.actc], [controllers.actc_craig], [controllers.slotine_li], [task.osc] or [task.adaptive]"));
        }
        let nominal = robot.nominal_params();
        let friction = self.model_friction(robot)?;
        let mut out: Vec<Box<dyn Controller<N, P>>> = Vec::new();
        for kind in wanted {
            match kind {
                ControllerKind::Osc => out.extend(self.task_controllers(robot, Some("osc"))?),
                ControllerKind::AdaptiveOsc => {
                    out.extend(self.task_controllers(robot, Some("adaptive"))?)
                }
                ControllerKind::Ctc => {
                    let s = c
                        .ctc
                        .as_ref()
                        .ok_or_else(|| self.err("controllers.ctc", "not configured"))?;
                    let mut ctc = Ctc::new(
                        robot.clone(),
                        self.positive("controllers.ctc.kp", &s.kp, "joints")?,
                        self.positive("controllers.ctc.kd", &s.kd, "joints")?,
                        nominal,
                    );
                    ctc.friction = friction.clone();
                    out.push(Box::new(ctc));
                }
                ControllerKind::Actc | ControllerKind::ActcPaperSign => {
                    let s = c
                        .actc
                        .as_ref()
                        .ok_or_else(|| self.err("controllers.actc", "not configured"))?;
                    let (gamma, base) = self.adaptive_gamma(
                        robot,
                        "controllers.actc",
                        &s.gamma,
                        s.adapt,
                        &s.projection,
                    )?;
                    let mut a = Actc::new(
                        robot.clone(),
                        self.positive("controllers.actc.kp", &s.kp, "joints")?,
                        self.positive("controllers.actc.kd", &s.kd, "joints")?,
                        self.positive("controllers.actc.lambda", &s.lambda, "joints")?,
                        gamma,
                        nominal,
                    );
                    if let Some(g) = base {
                        a = a.adapting_base(g, &nominal);
                    }
                    a.adaptation.projection =
                        self.projection("controllers.actc.projection", &s.projection)?;
                    self.robust(
                        "controllers.actc",
                        s.sigma,
                        s.dead_zone,
                        &mut a.adaptation.robust,
                    )?;
                    if kind == ControllerKind::ActcPaperSign {
                        a.sign = AdaptationSign::Paper;
                    }
                    a.friction = friction.clone();
                    out.push(Box::new(a));
                }
                ControllerKind::ActcCraig => {
                    let s = c
                        .actc_craig
                        .as_ref()
                        .ok_or_else(|| self.err("controllers.actc_craig", "not configured"))?;
                    let f = "controllers.actc_craig";
                    let mut a = ActcCraig::new(
                        robot.clone(),
                        self.positive(&format!("{f}.kp"), &s.kp, "joints")?,
                        self.positive(&format!("{f}.kd"), &s.kd, "joints")?,
                        self.positive(&format!("{f}.lambda"), &s.lambda, "joints")?,
                        {
                            let mut g: [f64; P] =
                                self.positive(&format!("{f}.gamma"), &s.gamma, "parameters")?;
                            if s.relative_gamma {
                                for (g, t) in g.iter_mut().zip(&nominal) {
                                    *g *= (t.abs() + 1e-3).powi(2);
                                }
                            }
                            g
                        },
                        nominal,
                    );
                    a.adaptation.projection =
                        self.projection(&format!("{f}.projection"), &s.projection)?;
                    self.robust(f, s.sigma, s.dead_zone, &mut a.adaptation.robust)?;
                    a.friction = friction.clone();
                    out.push(Box::new(a));
                }
                ControllerKind::SlotineLi => {
                    let s = c
                        .slotine_li
                        .as_ref()
                        .ok_or_else(|| self.err("controllers.slotine_li", "not configured"))?;
                    let (gamma, base) = self.adaptive_gamma(
                        robot,
                        "controllers.slotine_li",
                        &s.gamma,
                        s.adapt,
                        &s.projection,
                    )?;
                    let mut sl = SlotineLi::new(
                        robot.clone(),
                        self.positive("controllers.slotine_li.lambda", &s.lambda, "joints")?,
                        self.positive("controllers.slotine_li.kd", &s.kd, "joints")?,
                        gamma,
                        nominal,
                    );
                    if let Some(g) = base {
                        sl = sl.adapting_base(g, &nominal);
                    }
                    sl.adaptation.projection =
                        self.projection("controllers.slotine_li.projection", &s.projection)?;
                    sl.friction = friction.clone();
                    self.robust(
                        "controllers.slotine_li",
                        s.sigma,
                        s.dead_zone,
                        &mut sl.adaptation.robust,
                    )?;
                    out.push(Box::new(sl));
                }
            }
        }
        Ok(out)
    }
}
