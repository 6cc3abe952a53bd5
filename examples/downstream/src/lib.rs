//! A user's crate with its own arm, generated twice: once by the `robot!` macro and once by the
//! build script, so that the tests can check that both routes give the same dynamics.

// The macro route: one line, the path relative to this crate's Cargo.toml.
symdyn::robot!(MacroArm, "robots/my_arm.urdf");

/// The build-script route: `build.rs` wrote this module into OUT_DIR.
pub mod built {
    include!(concat!(env!("OUT_DIR"), "/my_arm.rs"));
}
