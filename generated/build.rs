//! The shipped robots are one user of symdyn-derive's build API: each description in `robots/`
//! whose feature is on (or every one, with `all`) is generated into OUT_DIR.

use std::path::{Path, PathBuf};

fn main() {
    let dir = Path::new("robots");
    println!("cargo:rerun-if-changed={}", dir.display());
    let all = std::env::var_os("CARGO_FEATURE_ALL").is_some();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| fail(&format!("cannot read {}: {e}", dir.display())))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            let feature = format!("CARGO_FEATURE_{}", stem.to_uppercase().replace('-', "_"));
            symdyn_derive::EXTENSIONS.contains(&ext) && (all || std::env::var_os(feature).is_some())
        })
        .collect();
    paths.sort();
    let result = symdyn_derive::Builder::new()
        .robots(&paths)
        .runtime_path("::symdyn_core")
        .robot_macros(true)
        .compile();
    if let Err(e) = result {
        fail(&e.to_string());
    }
}

/// A bad description stops the build with the generator's message, not a backtrace.
fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    println!("cargo:warning={message}");
    std::process::exit(1);
}
