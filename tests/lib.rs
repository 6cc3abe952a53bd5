//! symdyn's integration tests, one binary with a module per concern.

mod common;
mod descriptions;
mod dynamics;
mod planar_2r;
