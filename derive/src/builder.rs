//! The build-script API, in the manner of prost-build: a [`Builder`] collects descriptions and
//! options, [`Builder::generate`] returns the files' text, [`Builder::compile`] writes them.

use std::path::{Path, PathBuf};

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::codegen::{format_file, type_name};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::options::Options;

/// One generated file: its name in the output folder and its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedFile {
    /// The file name in the output folder (`<robot>.rs`, `robots.rs`).
    pub name: String,
    /// The file's Rust.
    pub text: String,
}

/// Generates the dynamics of robot descriptions for a build script.
///
/// ```no_run
/// // build.rs
/// fn main() -> Result<(), symdyn_derive::Error> {
///     symdyn_derive::Builder::new().robot("robots/arm.urdf").compile()
/// }
/// ```
///
/// writes `OUT_DIR/arm.rs` (a module `arm` with `pub struct Arm` implementing
/// `symdyn::Robot<N, P>` and a trait per function, re-exported) and `OUT_DIR/robots.rs`, which includes every robot.
#[derive(Clone, Debug)]
pub struct Builder {
    robots: Vec<PathBuf>,
    runtime_path: String,
    strict: bool,
    floating: bool,
    macros: bool,
    out_dir: Option<PathBuf>,
    functions: Option<Vec<String>>,
    variants: Option<Vec<String>>,
    frames: Option<Vec<String>>,
}

impl Default for Builder {
    fn default() -> Self {
        Self::new()
    }
}

impl Builder {
    /// No robots, the default functions and variants, `::symdyn` as the runtime path.
    pub fn new() -> Self {
        Builder {
            robots: Vec::new(),
            runtime_path: crate::DEFAULT_RUNTIME_PATH.to_owned(),
            strict: false,
            floating: false,
            macros: false,
            out_dir: None,
            functions: None,
            variants: None,
            frames: None,
        }
    }

    /// Adds a description file (`.toml` or `.urdf`), relative to the build script's crate.
    pub fn robot(mut self, path: impl AsRef<Path>) -> Self {
        self.robots.push(path.as_ref().to_owned());
        self
    }

    /// Adds several description files.
    pub fn robots<P: AsRef<Path>>(mut self, paths: impl IntoIterator<Item = P>) -> Self {
        self.robots
            .extend(paths.into_iter().map(|p| p.as_ref().to_owned()));
        self
    }

    /// The absolute path by which generated code names its runtime crate (default `::symdyn`;
    /// `::symdyn_core` works too). Generated code names exactly these of it: the traits of the
    /// functions generated (`Robot`, `MassMatrix`, ..., `FrameJacobian`, `Batched` and the
    /// `*X8` traits), the plain types `Pose`, `BodyInfo`, `FrameInfo`, `JointKind`,
    /// `JointLimits` and `AllTerms`, the functions `coulomb_sign`, `has_avx2` and
    /// `has_avx512`, and the hidden module `__private` (SIMD lanes, tangents, sin/cos kernels).
    pub fn runtime_path(mut self, path: impl Into<String>) -> Self {
        self.runtime_path = path.into();
        self
    }

    /// Strict mode: inertias that break the triangle inequality are errors, not warnings.
    pub fn strict(mut self, strict: bool) -> Self {
        self.strict = strict;
        self
    }

    /// Every robot's root link floats free (as `floating = true` in a TOML): its type
    /// implements `FloatingRobot<NQ, NV, P>`, with q = [x, y, z, qx, qy, qz, qw, joints] and
    /// v = [v_base, ω_base, q̇] in base axes.
    pub fn floating_base(mut self, floating: bool) -> Self {
        self.floating = floating;
        self
    }

    /// Also emit `for_each_robot!` and `with_robot!` in `robots.rs`, for a crate that includes
    /// it at its root and wants code generic over its robots.
    pub fn robot_macros(mut self, yes: bool) -> Self {
        self.macros = yes;
        self
    }

    /// The functions to generate, by name, for every robot (default: the default set, M, C, g,
    /// τ, Y, Y_sl, forward dynamics and the poses; `"default"` and `"all"` name groups). A
    /// function not generated is absent: calling it is a compile error. An unknown name is an
    /// error of [`generate`](Self::generate) that lists the known ones.
    ///
    /// ```no_run
    /// symdyn_derive::Builder::new()
    ///     .robot("robots/arm.urdf")
    ///     .functions(&["inverse_dynamics", "mass_matrix", "gravity"])
    ///     .compile()
    ///     .unwrap();
    /// ```
    pub fn functions<S: AsRef<str>>(mut self, names: &[S]) -> Self {
        self.functions = Some(names.iter().map(|s| s.as_ref().to_owned()).collect());
        self
    }

    /// The CPU variants and forms to generate, by name: `avx2` (a second compilation, taken at
    /// run time where the CPU has AVX2 and FMA), `avx512` (a third, for τ and the batched
    /// forms) and `x8` (the batched forms). Default: `avx2`; an empty list compiles each
    /// function once, for the compile target.
    pub fn variants<S: AsRef<str>>(mut self, names: &[S]) -> Self {
        self.variants = Some(names.iter().map(|s| s.as_ref().to_owned()).collect());
        self
    }

    /// The frames (named frames or links) whose task-space functions (`frame_jacobian`) are
    /// generated; naming any generates `frame_jacobian`. Default with `frame_jacobian`: every
    /// frame of a robot up to 8 joints, the named frames of a larger one.
    pub fn frames<S: AsRef<str>>(mut self, names: &[S]) -> Self {
        self.frames = Some(names.iter().map(|s| s.as_ref().to_owned()).collect());
        self
    }

    /// The options the functions and variants give, or the error naming a bad one.
    pub fn options(&self) -> Result<Options> {
        let bad = |e: crate::options::UnknownName| {
            Error::invalid(
                Path::new("Builder"),
                None,
                "the builder",
                e.kind,
                e.to_string(),
            )
        };
        let mut options = Options::default();
        if let Some(names) = &self.functions {
            options = options.with_functions(names).map_err(bad)?;
        }
        if let Some(names) = &self.variants {
            options = options.with_variants(names).map_err(bad)?;
        }
        if let Some(names) = &self.frames {
            options = options.with_frames(names);
        }
        Ok(options)
    }

    /// Where [`compile`](Self::compile) writes (default: `OUT_DIR`).
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_owned());
        self
    }

    /// Loads and checks every description, in the order given.
    pub fn models(&self) -> Result<Vec<Model>> {
        let mut models: Vec<Model> = Vec::new();
        for path in &self.robots {
            let reading = crate::Reading {
                strict: self.strict,
                floating: self.floating,
            };
            let model = crate::load_as(path, reading)?;
            if let Some(other) = models.iter().find(|m| m.name == model.name) {
                return Err(Error::invalid(
                    path,
                    None,
                    format!("robot `{}`", model.name),
                    "name",
                    format!("the name is already used by {}", other.source.display()),
                ));
            }
            models.push(model);
        }
        Ok(models)
    }

    /// The pure step: every robot's file (`<name>.rs`) and the index `robots.rs`.
    pub fn generate(&self) -> Result<Vec<GeneratedFile>> {
        let models = self.models()?;
        self.generate_models(&models)
    }

    fn generate_models(&self, models: &[Model]) -> Result<Vec<GeneratedFile>> {
        let options = self.options()?;
        let mut files = Vec::new();
        for m in models {
            files.push(GeneratedFile {
                name: format!("{}.rs", m.name),
                text: crate::generate(m, &self.runtime_path, &options)?,
            });
        }
        files.push(GeneratedFile {
            name: "robots.rs".into(),
            text: index(models, self.macros),
        });
        Ok(files)
    }

    /// Generates and writes into the output folder, rewriting only files whose text changed,
    /// and tells cargo to rerun on every file read and to show every warning.
    pub fn compile(&self) -> Result<()> {
        let dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR").map(PathBuf::from).ok_or_else(|| {
                Error::io(Path::new("OUT_DIR"), std::io::Error::other("OUT_DIR is not set: call compile() from a build script, or set out_dir()"))
            })?,
        };
        for path in &self.robots {
            // Before loading, so that a broken file is watched too.
            println!("cargo:rerun-if-changed={}", path.display());
        }
        self.options()?;
        let models = self.models()?;
        for m in &models {
            for source in &m.sources {
                println!("cargo:rerun-if-changed={}", source.display());
            }
            for w in &m.warnings {
                println!("cargo:warning={w}");
            }
        }
        for file in self.generate_models(&models)? {
            write_if_changed(&dir.join(&file.name), &file.text)?;
        }
        Ok(())
    }
}

/// Writes `text` unless the file already holds it, so that unchanged code is not recompiled.
pub fn write_if_changed(path: &Path, text: &str) -> Result<()> {
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return Ok(());
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Parses a runtime path such as `::symdyn` or `crate::core`: identifiers joined by `::`,
/// optionally with a leading `::`.
pub(crate) fn runtime_tokens(path: &str) -> Result<TokenStream> {
    let bad = |why: &str| {
        Error::syntax(
            Path::new("runtime_path"),
            None,
            format!("`{path}` is not a Rust path: {why}"),
        )
    };
    let body = path.trim().strip_prefix("::").unwrap_or(path.trim());
    let ident = |s: &str| {
        let mut c = s.chars();
        c.next().is_some_and(|f| f == '_' || f.is_alphabetic())
            && c.all(|ch| ch == '_' || ch.is_alphanumeric())
            && s != "_"
    };
    if body.is_empty() {
        return Err(bad("it is empty"));
    }
    if let Some(seg) = body.split("::").find(|seg| !ident(seg)) {
        return Err(bad(&format!("`{seg}` is not an identifier")));
    }
    path.parse::<TokenStream>().map_err(|e| bad(&e.to_string()))
}

/// The index that includes every robot's file from `OUT_DIR`, the list of names and, with
/// `macros`, the `for_each_robot!` / `with_robot!` macros that make code generic over robots.
fn index(models: &[Model], macros: bool) -> String {
    let files = models.iter().map(|m| format!("/{}.rs", m.name));
    let names: Vec<&str> = models
        .iter()
        .filter(|m| !m.floating)
        .map(|m| m.name.as_str())
        .collect();
    let count = Literal::usize_unsuffixed(names.len());
    let floating: Vec<&str> = models
        .iter()
        .filter(|m| m.floating)
        .map(|m| m.name.as_str())
        .collect();
    let floating_count = Literal::usize_unsuffixed(floating.len());
    let sizes = |m: &Model| {
        (
            Literal::usize_unsuffixed(m.dof()),
            Literal::usize_unsuffixed(m.param_count()),
        )
    };
    // The macros are over arms (`Robot<N, P>`); a floating robot is named by its type.
    let arms_only = || models.iter().filter(|m| !m.floating);
    let each = arms_only().map(|m| {
        let module = format_ident!("{}", m.name);
        let ty = format_ident!("{}", type_name(&m.name));
        let (n, p) = sizes(m);
        quote!($m!(#module, $crate::#ty, #n, #p);)
    });
    let arms = arms_only().map(|m| {
        let name = &m.name;
        let ty = format_ident!("{}", type_name(&m.name));
        let (n, p) = sizes(m);
        quote!(#name => {
            #[allow(non_camel_case_types, dead_code)]
            type $r = $crate::#ty;
            #[allow(non_upper_case_globals, dead_code)]
            const $n: usize = #n;
            #[allow(non_upper_case_globals, dead_code)]
            const $p: usize = #p;
            ::core::option::Option::Some($body)
        })
    });
    let macros = macros.then(|| {
        quote! {
            /// Calls `$m!(module, Type, DOF, PARAMS)` once per generated robot.
            #[macro_export]
            macro_rules! for_each_robot {
                ($m:ident) => { #(#each)* };
            }

            /// Runs `$body` with `$r` the robot type named `$name` and `$n`, `$p` its joint and
            /// parameter counts: `Some(result)`, or `None` for an unknown name.
            #[macro_export]
            macro_rules! with_robot {
                ($name:expr, $r:ident, $n:ident, $p:ident => $body:expr) => {
                    match $name {
                        #(#arms)*
                        _ => ::core::option::Option::None,
                    }
                };
            }
        }
    });
    format_file(quote! {
        #(include!(concat!(env!("OUT_DIR"), #files));)*

        /// Names of every generated fixed-base robot (`Robot<N, P>`), in the order given to the
        /// builder.
        pub const ROBOT_NAMES: [&str; #count] = [#(#names),*];

        /// Names of every generated floating-base robot (`FloatingRobot<NQ, NV, P>`).
        pub const FLOATING_ROBOT_NAMES: [&str; #floating_count] = [#(#floating),*];

        #macros
    })
}
