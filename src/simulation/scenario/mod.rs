//! Scenario files: which robot, how long, which trajectory, which payloads and which controllers
//! with which gains. Loading checks every field against the robot it names.

mod build;
mod locate;
mod schema;

use std::path::Path;

use crate::error::{Error, Result};
use locate::line_of;
pub use schema::{
    ActcCraigSpec, ActcSpec, BoundsSpec, ControllerKind, ControllersSpec, CtcSpec, FrictionSpec,
    Gain, InitialSpec, PayloadSpec, PlantSpec, ProjectionSpec, ReportSpec, Scenario, SlotineLiSpec,
};

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.into(),
            source: e,
        })?;
        Scenario::parse(path, &text)
    }

    /// Parses and validates a scenario from its text; `path` names it in messages and resolves the
    /// robot's description.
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
                if let Err(message) = crate::simulation::resolve_robot(&self.robot) {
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
}
