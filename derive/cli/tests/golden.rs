//! Expected-output files of the emitted code, as bindgen keeps them: the 2R arm with every
//! function and variant (each code path of the generator), and the UR5 with the default set and
//! variant as a user gets it. A change to the emitted code shows here as a diff.
//!
//! The files hold the code as `symdyn-derive emit` prints it: the builder's output, formatted.
//! After a deliberate change, rewrite them and review the diff:
//! `SYMDYN_BLESS=1 cargo test --release -p symdyn-derive-cli --test lib golden`.

use std::path::{Path, PathBuf};

use symdyn_derive::Builder;
use symdyn_derive_cli::format_code;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The first file the builder writes for `robot`, formatted.
fn emitted(builder: Builder, robot: &str) -> String {
    let path = root().join("generated/robots").join(robot);
    let files = builder.robot(path).generate().unwrap();
    format_code(&files[0].text).expect("the emitted code parses")
}

fn check(text: &str, golden: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(golden);
    if std::env::var_os("SYMDYN_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (SYMDYN_BLESS=1 writes it)", path.display()));
    if expected != text {
        let line = expected
            .lines()
            .zip(text.lines())
            .position(|(a, b)| a != b)
            .map_or(expected.lines().count().min(text.lines().count()), |i| i);
        panic!(
            "{} differs from the emitted code from line {} on (expected {:?}, emitted {:?}); \
             if the change is meant, SYMDYN_BLESS=1 rewrites it",
            path.display(),
            line + 1,
            expected.lines().nth(line),
            text.lines().nth(line)
        );
    }
}

#[test]
fn golden_planar_2r_every_function_and_variant() {
    let builder = Builder::new()
        .functions(&["all"])
        .variants(&["avx2", "avx512", "x8"]);
    check(&emitted(builder, "planar_2r.toml"), "planar_2r_all.rs");
}

#[test]
fn golden_ur5_default_set() {
    check(&emitted(Builder::new(), "ur5.toml"), "ur5_default.rs");
}

#[test]
fn unknown_function_or_variant_is_an_error_naming_the_known_ones() {
    let path = root().join("generated/robots/planar_2r.toml");
    let e = Builder::new()
        .robot(&path)
        .functions(&["mass_matrix", "jacobian"])
        .generate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("`jacobian`") && e.contains("mass_matrix"), "{e}");
    let e = Builder::new()
        .robot(&path)
        .variants(&["neon"])
        .generate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("`neon`") && e.contains("avx2"), "{e}");
}

/// What is not asked for is not emitted: no stub, no trait impl.
#[test]
fn only_the_functions_asked_for_are_emitted() {
    let none: [&str; 0] = [];
    let builder = Builder::new()
        .functions(&["inverse_dynamics", "mass_matrix", "gravity"])
        .variants(&none);
    let text = emitted(builder, "planar_2r.toml");
    for present in ["InverseDynamics<", "MassMatrix<", "Gravity<", "Robot<"] {
        assert!(
            text.contains(&format!("::symdyn::{present}")),
            "{present} missing"
        );
    }
    for absent in [
        "CoriolisMatrix<",
        "Regressor<",
        "ForwardDynamics<",
        "Kinematics<",
        "X8<",
        "avx2",
    ] {
        assert!(
            !text.contains(absent),
            "{absent} emitted though not asked for"
        );
    }
}

/// `frames(..)` picks the frames of `frame_jacobian`: a frame not picked gets an arm that says
/// how to add it, and a name the robot does not have is an error listing the ones it has.
#[test]
fn frames_pick_the_task_space_functions() {
    let builder = Builder::new().functions(&["poses"]).frames(&["ee"]);
    let text = emitted(builder, "planar_2r.toml");
    assert!(
        text.contains("::symdyn::FrameJacobian<"),
        "frames(..) implies frame_jacobian"
    );
    // The 2R's frames: `ee`, then the links `link1` and `link2`, both not picked.
    assert_eq!(
        text.matches("name it in `frames(..)`").count(),
        2 * 3,
        "two links, three functions"
    );
    let e = Builder::new()
        .robot(root().join("generated/robots/planar_2r.toml"))
        .frames(&["tool9"])
        .generate()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`tool9`") && e.contains("ee") && e.contains("link2"),
        "{e}"
    );
}
