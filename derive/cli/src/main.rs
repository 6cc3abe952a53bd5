//! `symdyn-derive`: emit, count or evaluate the generated dynamics of one description file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use symdyn_derive::__private::{derive, eval, Id};
use symdyn_derive::{load_as, sig4, Model, Reading};
use symdyn_derive_cli::{format_code, stats};

#[derive(Parser)]
#[command(
    name = "symdyn-derive",
    version,
    about = "Derive robot dynamics from a description and emit Rust"
)]
struct Cli {
    /// Strict mode: inertias that break the triangle inequality are errors, not warnings.
    #[arg(long, global = true)]
    strict: bool,
    /// A floating base: the root link moves freely (as `floating = true` in a TOML).
    #[arg(long, global = true)]
    floating: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the generated Rust of a description.
    Emit {
        file: PathBuf,
        /// The runtime crate the code names.
        #[arg(long, default_value = symdyn_derive::DEFAULT_RUNTIME_PATH)]
        runtime_path: String,
        /// The functions to emit, comma-separated (default: the default set; `all` for every
        /// one).
        #[arg(long, value_delimiter = ',')]
        functions: Vec<String>,
        /// The CPU variants and forms to emit, comma-separated: avx2, avx512, x8 (default avx2;
        /// `--variants ''` for the compile target's code alone).
        #[arg(long, value_delimiter = ',')]
        variants: Option<Vec<String>>,
        /// The frames or links whose task-space functions to emit, comma-separated (implies
        /// `frame_jacobian`).
        #[arg(long, value_delimiter = ',')]
        frames: Option<Vec<String>>,
    },
    /// Print the derivation's graph as numbered nodes in topological order, then its outputs.
    Dump { file: PathBuf },
    /// Print the graph size and the operations of each generated function.
    Stats {
        file: PathBuf,
        /// One JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Print the base parameters: count, names and grouping formulas.
    Base {
        file: PathBuf,
        /// One JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate M, C, g, τ and the regressors at one state with the nominal parameters.
    Eval {
        file: PathBuf,
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            required = true
        )]
        q: Vec<f64>,
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        qd: Vec<f64>,
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        qdd: Vec<f64>,
        /// Slotine–Li reference velocity (with --a).
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            requires = "a"
        )]
        v: Option<Vec<f64>>,
        /// Slotine–Li reference acceleration (with --v).
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            requires = "v"
        )]
        a: Option<Vec<f64>>,
        /// Gravity acceleration vector, overriding the description's.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        gravity: Option<Vec<f64>>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
}

fn vector(name: &str, v: Vec<f64>, n: usize) -> Result<Vec<f64>, String> {
    if v.is_empty() {
        return Ok(vec![0.0; n]);
    }
    if v.len() != n {
        return Err(format!(
            "--{name} has {} values; the robot has {n} joints",
            v.len()
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("--{name} contains the non-finite value {x}"));
    }
    Ok(v)
}

/// Loads a description and prints its warnings on stderr.
fn load(file: &Path, reading: Reading) -> Result<Model, String> {
    let model = load_as(file, reading).map_err(|e| e.to_string())?;
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    Ok(model)
}

fn formatted(code: &str) -> Result<String, String> {
    format_code(code).map_err(|e| format!("generated code does not parse: {e}"))
}

fn dump(model: &Model) -> String {
    let d = derive(model);
    let mut roots = Vec::new();
    let mut add = |name: &str, ids: &[Id]| {
        roots.extend(
            ids.iter()
                .enumerate()
                .map(|(i, &id)| (format!("{name}[{i}]"), id)),
        )
    };
    add("tau", &d.tau);
    add("g", &d.gravity);
    for (i, row) in d.mass.iter().enumerate() {
        add(&format!("M[{i}]"), row);
    }
    d.graph.dump(&roots)
}

fn stats_cmd(model: &Model, json: bool) -> Result<(), String> {
    let d = derive(model);
    let everything = symdyn_derive::Options::everything();
    let code = symdyn_derive::generate(model, symdyn_derive::DEFAULT_RUNTIME_PATH, &everything)
        .map_err(|e| e.to_string())?;
    let counts = stats::count(&code).map_err(|e| format!("generated code does not parse: {e}"))?;
    let functions: std::collections::BTreeMap<_, _> = counts
        .into_iter()
        .filter(|(name, _)| !["frame_pose", "body_pose"].contains(&name.as_str()))
        .collect();
    if json {
        let out = serde_json::json!({
            "robot": model.name, "dof": model.dof(), "params": model.param_count(),
            "graph_nodes": d.graph.len(), "functions": functions,
        });
        println!("{out}");
        return Ok(());
    }
    println!(
        "robot {}: {} joints, {} parameters, {} graph nodes",
        model.name,
        model.dof(),
        model.param_count(),
        d.graph.len()
    );
    println!(
        "{:<18} {:>8} {:>8} {:>8} {:>6}",
        "function", "mul", "add", "fma", "trig"
    );
    for (name, c) in &functions {
        println!(
            "{name:<18} {:>8} {:>8} {:>8} {:>6}",
            c.mul, c.add, c.fma, c.trig
        );
    }
    Ok(())
}

fn base_cmd(model: &Model, json: bool) -> Result<(), String> {
    let d = derive(model);
    let base = symdyn_derive::base_parameters(model, &d);
    if json {
        let out = serde_json::json!({
            "robot": model.name, "params": model.param_count(), "base_params": base.len(),
            "grouped_numerically": base.numeric,
            "param_base_names": base.names, "formulas": base.formulas,
            "params_base": base.project(&model.nominal_params()),
        });
        println!("{out}");
        return Ok(());
    }
    println!(
        "robot {}: {} base parameters of {} standard ({} grouped by the rank test)",
        model.name,
        base.len(),
        model.param_count(),
        base.numeric
    );
    for (name, f) in base.names.iter().zip(&base.formulas) {
        println!("  {name} = {f}");
    }
    Ok(())
}

/// Rows of numbers as an aligned block under `title`.
fn print_rows(title: &str, rows: &[Vec<f64>]) {
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| r.iter().map(|&x| sig4(x)).collect())
        .collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(0);
    println!("{title}");
    for r in &cells {
        let line: Vec<String> = r.iter().map(|c| format!("{c:>width$}")).collect();
        println!("  {}", line.join("  "));
    }
}

fn print_evaluation(model: &Model, e: &eval::Evaluation) {
    println!(
        "{}: {} joints ({}), nominal parameters",
        model.name,
        e.dof,
        e.joint_names.join(", ")
    );
    print_rows("M (kg·m², kg·m or kg by joint kinds)", &e.m);
    print_rows("C (N·m·s, N·s)", &e.c);
    print_rows("g (N·m or N)", std::slice::from_ref(&e.g));
    print_rows(
        "tau = M qdd + C qd + g (N·m or N)",
        std::slice::from_ref(&e.tau),
    );
    println!(
        "Y: {} × {} and Y_sl with --v, --a: see --json",
        e.dof,
        e.param_names.len()
    );
}

#[allow(clippy::too_many_arguments)]
fn eval_cmd(
    mut model: Model,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    va: Option<(Vec<f64>, Vec<f64>)>,
    gravity: Option<Vec<f64>>,
    json: bool,
) -> Result<(), String> {
    if let Some(g) = gravity {
        let g = vector("gravity", g, 3)?;
        model.gravity = [g[0], g[1], g[2]];
    }
    let n = model.dof();
    let (q, qd, qdd) = (
        vector("q", q, n)?,
        vector("qd", qd, n)?,
        vector("qdd", qdd, n)?,
    );
    let va = match va {
        Some((v, a)) => Some((vector("v", v, n)?, vector("a", a, n)?)),
        None => None,
    };
    let theta = model.nominal_params();
    let d = derive(&model);
    let state = eval::State {
        q: &q,
        qd: &qd,
        qdd: &qdd,
        va: va.as_ref().map(|(v, a)| (v.as_slice(), a.as_slice())),
        theta: &theta,
    };
    let e = eval::evaluate(&model, &d, &state);
    if json {
        println!("{}", serde_json::to_string(&e).map_err(|e| e.to_string())?);
    } else {
        print_evaluation(&model, &e);
    }
    Ok(())
}

/// The commands that work on joint space alone refuse a floating robot by name.
fn fixed_base(model: Model, command: &str) -> Result<Model, String> {
    if model.floating {
        return Err(format!(
            "`{command}` is for fixed-base robots; `{}` has a floating base (emit, stats and dump take it)",
            model.name
        ));
    }
    Ok(model)
}

fn run(cli: Cli) -> Result<(), String> {
    let strict = Reading {
        strict: cli.strict,
        floating: cli.floating,
    };
    match cli.command {
        Command::Emit {
            file,
            runtime_path,
            functions,
            variants,
            frames,
        } => {
            let mut options = symdyn_derive::Options::default();
            if !functions.is_empty() {
                options = options
                    .with_functions(&functions)
                    .map_err(|e| e.to_string())?;
            }
            if let Some(variants) = variants {
                let variants: Vec<String> =
                    variants.into_iter().filter(|v| !v.is_empty()).collect();
                options = options
                    .with_variants(&variants)
                    .map_err(|e| e.to_string())?;
            }
            if let Some(frames) = frames {
                options = options.with_frames(&frames);
            }
            let model = load(&file, strict)?;
            let code = symdyn_derive::generate(&model, &runtime_path, &options)
                .map_err(|e| e.to_string())?;
            print!("{}", formatted(&code)?);
        }
        Command::Dump { file } => print!("{}", dump(&load(&file, strict)?)),
        Command::Stats { file, json } => stats_cmd(&load(&file, strict)?, json)?,
        Command::Base { file, json } => base_cmd(&fixed_base(load(&file, strict)?, "base")?, json)?,
        Command::Eval {
            file,
            q,
            qd,
            qdd,
            v,
            a,
            gravity,
            json,
        } => {
            let va = v.zip(a);
            let model = fixed_base(load(&file, strict)?, "eval")?;
            eval_cmd(model, q, qd, qdd, va, gravity, json)?
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
