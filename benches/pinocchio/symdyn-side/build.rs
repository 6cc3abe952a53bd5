//! Generates the robots run.sh placed in ../robots (planar_2r, ur5, panda, and solo12 and g1 on
//! a floating base), with every function and every variant: the comparison times each. `SYMDYN_SIDE_VARIANTS=avx2,x8` (say) picks
//! the variants instead, to time what a user's default or chosen build runs.
fn main() {
    println!("cargo:rerun-if-env-changed=SYMDYN_SIDE_VARIANTS");
    let robots = [
        "../robots/planar_2r.urdf",
        "../robots/ur5.urdf",
        "../robots/panda.urdf",
    ];
    let variants = std::env::var("SYMDYN_SIDE_VARIANTS").unwrap_or_else(|_| "avx512,x8".into());
    let variants: Vec<&str> = variants.split(',').filter(|v| !v.is_empty()).collect();
    // main.rs times the batched forms where they are generated.
    println!("cargo::rustc-check-cfg=cfg(x8)");
    if variants.contains(&"x8") {
        println!("cargo::rustc-cfg=x8");
    }
    let builder = symdyn_derive::Builder::new()
        .robots(robots)
        .functions(&["all"])
        .variants(&variants);
    if let Err(e) = builder.compile() {
        panic!("{e}");
    }
    // The floating robots: their files beside the arms', named by main.rs (the index, which
    // would replace the arms', is not written).
    let floating = symdyn_derive::Builder::new()
        .robots(["../robots/solo12.urdf", "../robots/g1.urdf"])
        .floating_base(true)
        .variants(&variants);
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    match floating.generate() {
        Ok(files) => {
            for f in files.iter().filter(|f| f.name != "robots.rs") {
                symdyn_derive::write_if_changed(&out.join(&f.name), &f.text)
                    .unwrap_or_else(|e| panic!("{e}"));
            }
        }
        Err(e) => panic!("{e}"),
    }
    for f in ["../robots/solo12.urdf", "../robots/g1.urdf"] {
        println!("cargo:rerun-if-changed={f}");
    }
}
