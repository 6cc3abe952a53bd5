//! Generates the robots run.sh placed in ../robots (planar_2r, ur5, panda).
fn main() {
    let robots = ["../robots/planar_2r.urdf", "../robots/ur5.urdf", "../robots/panda.urdf"];
    if let Err(e) = symdyn_derive::Builder::new().robots(robots).compile() {
        panic!("{e}");
    }
}
