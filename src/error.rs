//! The runtime's error type: a bad scenario names the file and the field; a diverging
//! simulation says when and what.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
/// What can go wrong in the runtime; every message names what to fix.
pub enum Error {
    #[error("{path}: cannot read")]
    /// A file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    #[error("{path}{}: {message}", location.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default())]
    /// A scenario file that is not valid TOML.
    ScenarioSyntax {
        /// The scenario file.
        path: PathBuf,
        /// Line and column of the error, from 1.
        location: Option<(usize, usize)>,
        /// The parser's message.
        message: String,
    },
    #[error("{path}{}: field `{field}`: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    /// A scenario field with a wrong value.
    Scenario {
        /// The scenario file.
        path: PathBuf,
        /// The line of the field in the file, where it is written there.
        line: Option<usize>,
        /// The field's key path (`payload.mass`).
        field: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    #[error("simulation of `{robot}` with {controller} diverged at t = {time:.4} s: {what}")]
    /// A simulation that left the finite numbers or its bounds, or whose mass matrix lost
    /// definiteness.
    Diverged {
        /// The robot simulated.
        robot: String,
        /// The controller that drove it.
        controller: String,
        /// Simulated time at the first bad step, s.
        time: f64,
        /// What went bad (the state, the torque, or M), and on which joint.
        what: String,
    },
    /// A description file the generator refused; the message names the file, line and field.
    #[error("{0}")]
    Description(String),
    /// A result could not be written.
    #[error("writing {path}: {message}")]
    Output {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

/// A result with the runtime's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
