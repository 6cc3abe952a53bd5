//! The build-script route: the generator writes `OUT_DIR/my_arm.rs` and `OUT_DIR/robots.rs`.

fn main() {
    if let Err(e) = symdyn_derive::Builder::new()
        .robot("robots/my_arm.urdf")
        .compile()
    {
        // The generator's message names the file, the line and the field.
        panic!("{e}");
    }
}
