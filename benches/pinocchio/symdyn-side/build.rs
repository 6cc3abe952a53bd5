//! Generates the robots run.sh placed in ../robots (planar_2r, ur5, panda), with every function
//! and every variant: the comparison times each. `SYMDYN_SIDE_VARIANTS=avx2,x8` (say) picks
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
}
