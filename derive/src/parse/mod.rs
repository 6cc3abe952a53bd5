//! Reading descriptions: symdyn's TOML (with DH tables, or pointing at a URDF) and bare URDF,
//! each into the format-neutral [`RobotSpec`](crate::model::RobotSpec).

mod dh;
mod toml;
mod urdf;
mod xml;

use std::path::Path;

use crate::error::{Error, Result};
use crate::model::RobotSpec;

/// The description formats symdyn reads, by file extension.
pub use symdyn_core::DESCRIPTION_EXTENSIONS as EXTENSIONS;

/// Parses a description from its text; `path` names it in messages and picks the format.
pub fn parse_spec(path: &Path, source: &str) -> Result<RobotSpec> {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "toml" => toml::parse_toml(path, source),
        "urdf" => urdf::parse_urdf_file(path, source),
        other => Err(Error::syntax(
            path,
            None,
            format!(
                "unknown description format `.{other}`: symdyn reads {}",
                EXTENSIONS.map(|e| format!(".{e}")).join(", ")
            ),
        )),
    }
}
