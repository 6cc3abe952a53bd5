//! Runs the generator over every description in `robots/` and writes the code to OUT_DIR,
//! rewriting only the files whose text changed.

use std::path::{Path, PathBuf};

fn main() {
    let dir = Path::new("robots");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut paths: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| symdyn_derive::EXTENSIONS.contains(&e))
            })
            .collect(),
        Err(e) => fail(&format!("cannot read {}: {e}", dir.display())),
    };
    paths.sort();
    // Every file under robots/ (URDFs that descriptions point at included) triggers a rebuild.
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
        println!("cargo:rerun-if-changed={}", d.display());
    }
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let files = symdyn_derive::generate_all(&paths).unwrap_or_else(|e| fail(&e.to_string()));
    for (name, code) in files {
        let target = out_dir.join(if name == "index" {
            "robots.rs".to_owned()
        } else {
            format!("{name}.rs")
        });
        if std::fs::read_to_string(&target).ok().as_deref() != Some(code.as_str()) {
            std::fs::write(&target, code)
                .unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", target.display())));
        }
    }
}

/// A bad description stops the build with the generator's message, not a backtrace.
fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    println!("cargo:warning={message}");
    std::process::exit(1);
}
