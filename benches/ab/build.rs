//! Writes `ab.rs`: `SYMDYN_AB_COPIES` modules (default 4) including the file `SYMDYN_AB_A`, as
//! many including `SYMDYN_AB_B`, and one timing call per function both files implement.

use std::fmt::Write as _;

/// (trait, label, call, batched): the functions the harness times, by the trait that has them.
const FIXED: &[(&str, &str, &str, bool)] = &[
    (
        "InverseDynamics",
        "inverse_dynamics",
        "r.inverse_dynamics(&q[k], &v[k], &a[k], &t)",
        false,
    ),
    (
        "MassMatrix",
        "mass_matrix",
        "r.mass_matrix(&q[k], &t)",
        false,
    ),
    ("Gravity", "gravity", "r.gravity(&q[k], &t)", false),
    (
        "ForwardDynamics",
        "forward_dynamics",
        "r.forward_dynamics(&q[k], &v[k], &a[k], &t)",
        false,
    ),
    (
        "CoriolisMatrix",
        "coriolis_matrix",
        "r.coriolis_matrix(&q[k], &v[k], &t)",
        false,
    ),
    (
        "Regressor",
        "regressor",
        "r.regressor(&q[k], &v[k], &a[k])",
        false,
    ),
    (
        "CombinedTerms",
        "all_terms",
        "r.all_terms(&q[k], &v[k], &a[k], &t)",
        false,
    ),
    (
        "InverseDynamicsDerivatives",
        "inverse_dynamics_derivatives",
        "r.inverse_dynamics_derivatives(&q[k], &v[k], &a[k], &t)",
        false,
    ),
    (
        "ForwardDynamicsDerivatives",
        "forward_dynamics_derivatives",
        "r.forward_dynamics_derivatives(&q[k], &v[k], &a[k], &t)",
        false,
    ),
    (
        "InverseDynamicsX8",
        "inverse_dynamics_x8",
        "r.inverse_dynamics_x8(&q8[k], &v8[k], &a8[k], &t)",
        true,
    ),
    (
        "MassMatrixX8",
        "mass_matrix_x8",
        "r.mass_matrix_x8(&q8[k], &t)",
        true,
    ),
    ("GravityX8", "gravity_x8", "r.gravity_x8(&q8[k], &t)", true),
    (
        "RegressorX8",
        "regressor_x8",
        "r.regressor_x8(&q8[k], &v8[k], &a8[k])",
        true,
    ),
    (
        "ForwardDynamicsX8",
        "forward_dynamics_x8",
        "r.forward_dynamics_x8(&q8[k], &v8[k], &a8[k], &t)",
        true,
    ),
];

/// The floating robots' functions (all in `FloatingRobot`).
const FLOATING: &[(&str, &str)] = &[
    (
        "inverse_dynamics",
        "r.inverse_dynamics(&q[k], &v[k], &a[k], &t)",
    ),
    ("mass_matrix", "r.mass_matrix(&q[k], &t)"),
    (
        "forward_dynamics",
        "r.forward_dynamics(&q[k], &v[k], &a[k], &t)",
    ),
    ("gravity", "r.gravity(&q[k], &t)"),
    ("coriolis_matrix", "r.coriolis_matrix(&q[k], &v[k], &t)"),
    ("regressor", "r.regressor(&q[k], &v[k], &a[k])"),
    (
        "centroidal_momentum_matrix",
        "r.centroidal_momentum_matrix(&q[k], &t)",
    ),
];

struct Form {
    path: String,
    text: String,
}

fn form(var: &str) -> Form {
    println!("cargo:rerun-if-env-changed={var}");
    let path = std::env::var(var).unwrap_or_else(|_| {
        panic!(
            "{var} is not set: run benches/ab/run.sh A.rs B.rs, two files of `symdyn-derive emit`"
        )
    });
    println!("cargo:rerun-if-changed={path}");
    let text =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: cannot read: {e}"));
    Form { path, text }
}

/// The robot's type and dimensions, from `impl ::symdyn::Robot<N, P> for T` (or
/// `FloatingRobot<NQ, NV, P>`).
fn robot(f: &Form) -> (String, Vec<usize>, bool) {
    for (key, floating) in [
        ("::symdyn::FloatingRobot<", true),
        ("::symdyn::Robot<", false),
    ] {
        if let Some(line) = f
            .text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("impl {key}")))
        {
            let rest = &line[line.find(key).unwrap() + key.len()..];
            let (dims, ty) = rest.split_once("> for ").unwrap();
            let dims = dims.split(',').map(|d| d.trim().parse().unwrap()).collect();
            return (ty.trim_end_matches(" {").trim().to_string(), dims, floating);
        }
    }
    panic!(
        "{}: no `impl ::symdyn::Robot` or `FloatingRobot`: not a file of `symdyn-derive emit`",
        f.path
    )
}

fn main() {
    let (a, b) = (form("SYMDYN_AB_A"), form("SYMDYN_AB_B"));
    println!("cargo:rerun-if-env-changed=SYMDYN_AB_COPIES");
    let copies: usize = std::env::var("SYMDYN_AB_COPIES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(4);
    assert!(
        copies >= 1,
        "SYMDYN_AB_COPIES is {copies}: each form needs a copy at least"
    );
    let (ty, dims, floating) = robot(&a);
    let (ty_b, dims_b, _) = robot(&b);
    assert!(
        ty == ty_b && dims == dims_b,
        "A is {ty} {dims:?}, B is {ty_b} {dims_b:?}: not one robot"
    );
    // Every trait of symdyn in scope, for the calls below.
    let mut out = String::from("#[allow(unused_imports)]\nuse symdyn::*;\n");
    for (tag, f) in [("a", &a), ("b", &b)] {
        for c in 0..copies {
            // Interleaved in the source (a0, b0, a1, ...) would not fix their order in the
            // binary; the copies are what spreads each form over several addresses.
            writeln!(
                out,
                "#[allow(dead_code, unused_imports)] mod {tag}{c} {{ include!({:?}); }}",
                f.path
            )
            .unwrap();
        }
    }
    let list = |tag: &str| {
        (0..copies)
            .map(|c| format!("{tag}{c}::{ty}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (la, lb) = (list("a"), list("b"));
    writeln!(out, "pub const ROBOT: &str = {ty:?};").unwrap();
    writeln!(
        out,
        "pub fn run(rounds: usize, only: &dyn Fn(&str) -> bool) {{"
    )
    .unwrap();
    if floating {
        let (nq, nv) = (dims[0], dims[1]);
        writeln!(out, "    let (q, v, a) = (crate::floating_states::<{nq}>(1), crate::states::<{nv}>(2), crate::states::<{nv}>(3));").unwrap();
        for (label, call) in FLOATING {
            writeln!(out, "    if only({label:?}) {{ crate::ab!({label:?}, 1.0, 1000, rounds, [{la}], [{lb}], |r, t, k| {call}); }}").unwrap();
        }
    } else {
        let n = dims[0];
        writeln!(out, "    let (q, v, a) = (crate::states::<{n}>(1), crate::states::<{n}>(2), crate::states::<{n}>(3));").unwrap();
        writeln!(
            out,
            "    let (q8, v8, a8) = (crate::lanes(&q), crate::lanes(&v), crate::lanes(&a));"
        )
        .unwrap();
        writeln!(out, "    let _ = (&q8, &v8, &a8);").unwrap();
        for (tr, label, call, batched) in FIXED {
            let has = |f: &Form| f.text.contains(&format!("impl ::symdyn::{tr}<"));
            if has(&a) && has(&b) {
                let (per, calls) = if *batched {
                    ("8.0", "125")
                } else {
                    ("1.0", "1000")
                };
                writeln!(out, "    if only({label:?}) {{ crate::ab!({label:?}, {per}, {calls}, rounds, [{la}], [{lb}], |r, t, k| {call}); }}").unwrap();
            }
        }
    }
    writeln!(out, "}}").unwrap();
    std::fs::write(
        std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("ab.rs"),
        out,
    )
    .unwrap();
}
