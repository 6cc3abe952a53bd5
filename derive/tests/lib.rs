//! symdyn-derive's own tests, one binary with a module per concern: the command line, the
//! description formats and their errors, URDF as vendors ship it.

mod base;
mod cli;
mod descriptions;
mod golden;
mod urdf;
