//! symdyn-derive's own tests, one binary with a module per concern: the description
//! formats and their errors, URDF as vendors ship it, base parameters.

mod base;
mod descriptions;
mod urdf;
