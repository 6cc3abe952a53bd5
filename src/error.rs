//! The runtime's error type: a bad scenario names the file and the field; a diverging
//! simulation says when and what.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{path}: cannot read")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}{}: {message}", location.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default())]
    ScenarioSyntax {
        path: PathBuf,
        location: Option<(usize, usize)>,
        message: String,
    },
    #[error("{path}{}: field `{field}`: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Scenario {
        path: PathBuf,
        /// The line of the field in the file, where it is written there.
        line: Option<usize>,
        field: String,
        message: String,
    },
    #[error("simulation of `{robot}` with {controller} diverged at t = {time:.4} s: {what}")]
    Diverged {
        robot: String,
        controller: String,
        time: f64,
        what: String,
    },
    /// A description file the generator refused; the message names the file, line and field.
    #[error("{0}")]
    Description(String),
    #[error("writing {path}: {message}")]
    Output { path: PathBuf, message: String },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
