//! The shipped robots are one user of symdyn-derive's build API: each description in `robots/`
//! whose feature is on (or every one, with `all`) is generated into OUT_DIR.

use std::path::{Path, PathBuf};

fn main() {
    // symdyn-shipped (shipped/, every robot for symdyn's tests) runs this script from its own
    // folder, one below the descriptions.
    let dir = ["robots", "../robots"]
        .into_iter()
        .map(Path::new)
        .find(|d| d.is_dir())
        .unwrap_or(Path::new("robots"));
    println!("cargo:rerun-if-changed={}", dir.display());
    let feature = |name: &str| std::env::var_os(format!("CARGO_FEATURE_{name}")).is_some();
    let all = feature("ALL");
    let mut shipped: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| fail(&format!("cannot read {}: {e}", dir.display())))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            symdyn_derive::EXTENSIONS.contains(&ext)
        })
        .collect();
    shipped.sort();
    let stem = |p: &Path| {
        p.file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("")
            .to_owned()
    };
    let paths: Vec<&PathBuf> = shipped
        .iter()
        .filter(|p| all || feature(&stem(p).to_uppercase().replace('-', "_")))
        .collect();
    // Every function, so that the runtime and its tests find all of them; the default variant
    // (avx2) and those of the crate's features.
    let variants: Vec<&str> = ["avx2", "avx512", "x8"]
        .into_iter()
        .filter(|v| *v == "avx2" || feature(&v.to_uppercase()))
        .collect();
    let result = symdyn_derive::Builder::new()
        .robots(&paths)
        .runtime_path("::symdyn_core")
        .robot_macros(true)
        .functions(&["all"])
        .variants(&variants)
        .compile();
    if let Err(e) = result {
        fail(&e.to_string());
    }
    // Every shipped description, compiled in or not, so that the runtime can name the feature
    // of one that is not (or interpret its file).
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let entries: String = shipped
        .iter()
        .map(|p| {
            format!(
                "({:?}, {:?}),",
                stem(p),
                Path::new(&root).join(p).display().to_string()
            )
        })
        .collect();
    let out = std::env::var_os("OUT_DIR")
        .map(PathBuf::from)
        .unwrap_or_default();
    // Which of them float: parsing a description takes milliseconds (no derivation).
    let floating: String = shipped
        .iter()
        .filter(|p| symdyn_derive::load(p).is_ok_and(|m| m.floating))
        .map(|p| format!("{:?},", stem(p)))
        .collect();
    let text = format!(
        "/// Every description shipped in `generated/robots/`, compiled in or not: its name (also\n\
         /// its cargo feature) and the path of its file where this crate was built.\n\
         pub const SHIPPED: &[(&str, &str)] = &[{entries}];\n\
         /// The shipped descriptions with a floating base (`FloatingRobot`), by name.\n\
         pub const SHIPPED_FLOATING: &[&str] = &[{floating}];\n"
    );
    if let Err(e) = symdyn_derive::write_if_changed(&out.join("shipped.rs"), &text) {
        fail(&e.to_string());
    }
}

/// A bad description stops the build with the generator's message, not a backtrace.
fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    println!("cargo:warning={message}");
    std::process::exit(1);
}
