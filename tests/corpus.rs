//! The malformed-input corpus (`tests/corpus/`): descriptions (TOML, DH, URDF), scenarios and
//! CSV data, each with its golden message in `<file>.err`. Every one is refused by the library
//! with that message, and by the command line with it on stderr, a failure exit and no panic.
//! `SYMDYN_BLESS=1 cargo test --release --test lib corpus` rewrites the golden files.

use std::path::{Path, PathBuf};
use std::process::Command;

use symdyn::identification::Measurements;
use symdyn::simulation::run_scenario;
use symdyn::simulation::Scenario;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

/// The message with the corpus folder written `corpus`, so that goldens do not depend on
/// where the checkout is.
fn normal(msg: &str) -> String {
    msg.replace(&dir().display().to_string(), "corpus")
        .trim()
        .to_owned()
}

/// The library's error for one input.
fn library_error(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_str()?;
    let result: Result<(), String> = if name.ends_with(".scenario.toml") {
        Scenario::load(path)
            .and_then(|s| run_scenario(&s, None, &mut |_, _, _| {}).map(|_| ()))
            .map_err(|e| e.to_string())
    } else if name.ends_with(".csv") {
        Measurements::<2>::read(path, &["joint1", "joint2"])
            .map_err(|e| e.to_string())
            .and_then(|m| {
                let layout = symdyn::identification::Layout::new(
                    &symdyn_shipped::Planar2r,
                    symdyn::identification::FrictionModel::None,
                );
                symdyn::identification::identify(&symdyn_shipped::Planar2r, &layout, &m)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            })
    } else {
        symdyn_derive::load(path)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    result.err().map(|e| normal(&e))
}

/// The command that reads the input the way a user would.
fn cli(path: &Path) -> Command {
    let name = path.file_name().unwrap().to_str().unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_symdyn"));
    if name.ends_with(".scenario.toml") {
        c.arg("simulate").arg(path);
    } else if name.ends_with(".csv") {
        c.args(["identify", "planar_2r"])
            .arg(path)
            .args(["--friction", "none"]);
    } else {
        c.arg("base-params").arg(path);
    }
    c
}

#[test]
fn every_malformed_input_gets_its_golden_message() {
    let bless = std::env::var_os("SYMDYN_BLESS").is_some();
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "err"))
        .collect();
    inputs.sort();
    assert!(inputs.len() >= 40, "the corpus has {} inputs", inputs.len());
    for path in &inputs {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let msg = library_error(path).unwrap_or_else(|| panic!("{name} was accepted"));
        let golden = path.with_file_name(format!("{name}.err"));
        if bless {
            std::fs::write(&golden, format!("{msg}\n")).unwrap();
        }
        let want = std::fs::read_to_string(&golden)
            .unwrap_or_else(|_| panic!("no golden {}", golden.display()));
        assert_eq!(msg, want.trim(), "{name}: the message changed");
        // Every message names the file and a line in it.
        let at = format!("corpus/{name}:");
        assert!(
            msg.contains(&at)
                && msg[msg.find(&at).unwrap() + at.len()..]
                    .starts_with(|c: char| c.is_ascii_digit()),
            "{name}: {msg:?} names no line"
        );
        let out = cli(path).output().unwrap();
        let stderr = normal(&String::from_utf8_lossy(&out.stderr));
        assert!(!out.status.success(), "{name}: the CLI succeeded");
        assert!(
            !stderr.contains("panicked"),
            "{name}: the CLI panicked:\n{stderr}"
        );
        assert!(
            stderr.contains(want.trim()),
            "{name}: CLI said\n{stderr}\nnot\n{want}"
        );
    }
}
