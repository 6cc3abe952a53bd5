//! symdyn-derive: reads robot descriptions (symdyn TOML, DH tables, URDF), derives their
//! rigid-body dynamics symbolically and emits straight-line Rust.
//!
//! In a build script, [`Builder`] writes the code of each robot into `OUT_DIR`
//! (`Builder::new().robot("robots/arm.urdf").compile()`), then
//! `include!(concat!(env!("OUT_DIR"), "/arm.rs"));` defines `pub struct Arm` implementing
//! `symdyn::Robot<N, P>` and one trait per function. [`Builder::generate`] is the pure step: it
//! returns the files' text. `symdyn::robot!(Arm, "robots/arm.urdf")` does the same from a macro.
//!
//! ```
//! use std::path::Path;
//!
//! // The 2R arm of the founding paper, as symdyn ships it.
//! let model = symdyn_derive::load(Path::new("../generated/robots/planar_2r.toml")).unwrap();
//! assert_eq!((model.dof(), model.param_count()), (2, 20));
//! assert_eq!(model.joint_names(), ["joint1", "joint2"]);
//!
//! # #[cfg(feature = "codegen")]
//! # {
//! // Only the functions asked for are generated, each as its trait's implementation.
//! let options = symdyn_derive::Options::default()
//!     .with_functions(&["mass_matrix"])
//!     .unwrap();
//! let code = symdyn_derive::generate(&model, "::symdyn", &options).unwrap();
//! let code: String = code.split_whitespace().collect();
//! assert!(code.contains("impl::symdyn::MassMatrix<2,20>forPlanar2r"));
//! assert!(!code.contains("impl::symdyn::Gravity<2,20>forPlanar2r"));
//! # }
//! ```

#![warn(missing_docs)]

mod base;
#[cfg(feature = "codegen")]
mod builder;
#[cfg(feature = "codegen")]
mod codegen;
mod derivation;
mod error;
#[doc(hidden)]
pub mod eval;
mod expr;
mod model;
mod options;
mod parse;
mod tape;

use std::path::Path;

#[cfg(feature = "codegen")]
use derivation::{derive, Derivation};

pub use base::{base_parameters, BaseParameters, RANK_TOLERANCE, ZERO_TOLERANCE};
#[cfg(feature = "codegen")]
pub use builder::{write_if_changed, Builder, GeneratedFile};
pub use error::{Error, Location, Result};
pub use model::{
    Body, Frame, JointDynamics, JointKind, JointLimits, Model, RootBody, FRICTION_PARAMS_PER_JOINT,
    FRICTION_SUFFIXES, PARAMS_PER_BODY, PARAM_SUFFIXES,
};
pub use options::{Function, Options, UnknownName, Variant};
pub use parse::EXTENSIONS;

/// The generator's intermediate forms, for symdyn's own crates (the runtime's interpreter, the
/// `symdyn-derive` command, the tests): the expression graph, the derivation, its evaluation
/// and the interpreter's tapes. Not an API: they change with the generator.
#[doc(hidden)]
pub mod __private {
    pub use crate::derivation::{
        derive, frame_targets, Derivation, FloatingTerms, FrameRef, FrameTerms, BASE_NQ, BASE_NV,
    };
    pub use crate::eval::{self, evaluate, Evaluation, State};
    pub use crate::expr::{Graph, Id, Node, Var};
    pub use crate::tape::Tape;
}

/// Reads and validates a description file (not in strict mode).
pub fn load(path: &Path) -> Result<Model> {
    load_with(path, false)
}

/// Reads and validates a description file; `strict` turns warnings into errors.
pub fn load_with(path: &Path, strict: bool) -> Result<Model> {
    load_as(
        path,
        Reading {
            strict,
            floating: false,
        },
    )
}

/// How a description is read, beyond what the file says itself: each option forces its
/// setting on (a file may ask for strict mode or a floating base on its own).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reading {
    /// Warnings (inertias that break the triangle inequality) become errors.
    pub strict: bool,
    /// The root link floats free, as with `floating = true` in the TOML.
    pub floating: bool,
}

/// Reads and validates a description file with the options of `reading`.
pub fn load_as(path: &Path, reading: Reading) -> Result<Model> {
    let source = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_as(path, &source, reading)
}

/// Parses a description from its text; `path` names it in messages and picks the format.
pub fn parse(path: &Path, source: &str) -> Result<Model> {
    parse_with(path, source, false)
}

/// [`parse`], with strict mode forced on when `strict` (a description may ask for it itself).
pub fn parse_with(path: &Path, source: &str, strict: bool) -> Result<Model> {
    let reading = Reading {
        strict,
        floating: false,
    };
    parse_as(path, source, reading)
}

/// [`parse`] with the options of `reading`.
pub fn parse_as(path: &Path, source: &str, reading: Reading) -> Result<Model> {
    let mut spec = parse::parse_spec(path, source)?;
    spec.strict |= reading.strict;
    spec.floating |= reading.floating;
    check_name(&spec)?;
    let mut model = spec.build()?;
    // DH tables carry each joint on a massless `linkN_joint`; name the body after its link.
    for b in &mut model.bodies {
        if let Some(stem) = b.link.strip_suffix("_joint") {
            b.link = stem.to_owned();
        }
    }
    // Messages and `SOURCE` name the description the user wrote, not the URDF it points at.
    model.source = path.to_owned();
    Ok(model)
}

fn check_name(spec: &model::RobotSpec) -> Result<()> {
    let name = &spec.name.value;
    let ok = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            &spec.path,
            spec.name.location,
            format!("robot `{name}`"),
            "name",
            "a robot name is lower-case letters, digits and `_`, starting with a letter (it names a Rust module)",
        ))
    }
}

/// CamelCase type name of a robot: `planar_2r` → `Planar2r`.
pub fn type_name(robot: &str) -> String {
    robot
        .split(['_', '-'])
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

pub use symdyn_core::sig4;

/// The runtime path generated code names by default.
pub const DEFAULT_RUNTIME_PATH: &str = "::symdyn";

/// The generated Rust of one robot as a file: a module `<name>` with the type, re-exported.
/// `runtime_path` is the crate that defines `Robot` (e.g. `::symdyn`); `options` picks the
/// functions and variants.
#[cfg(feature = "codegen")]
pub fn generate(model: &Model, runtime_path: &str, options: &Options) -> Result<String> {
    let rt = builder::runtime_tokens(runtime_path)?;
    let d = derive_for(model, options)?;
    Ok(codegen::format_file(codegen::robot_module(
        model, &d, &rt, options,
    )))
}

/// The derivation with what `options` asks beyond `derive`: the task-space terms of the
/// frames picked.
#[cfg(feature = "codegen")]
fn derive_for(model: &Model, options: &Options) -> Result<Derivation> {
    let mut d = derive(model);
    // A floating robot always has its frame Jacobians (of the frames picked, or the default).
    if options.has(Function::FrameJacobian) || model.floating {
        d.add_frames(model, options.frames())
            .map_err(|e| Error::invalid(&model.source, None, "frames(..)", "frame", e))?;
    }
    Ok(d)
}

/// The items of one robot for a macro expansion: `pub struct <ty>;` and its trait impls,
/// naming its runtime by `runtime_path`.
#[cfg(feature = "codegen")]
pub fn generate_items(
    model: &Model,
    ty: &proc_macro2::Ident,
    runtime_path: &str,
    options: &Options,
) -> Result<proc_macro2::TokenStream> {
    let rt = builder::runtime_tokens(runtime_path)?;
    Ok(codegen::robot_items(
        model,
        &derive_for(model, options)?,
        ty,
        &rt,
        options,
    ))
}
