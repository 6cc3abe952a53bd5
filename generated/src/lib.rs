//! The robots shipped with symdyn, one type per description in `generated/robots/`, generated
//! at build time by symdyn-derive's [build API](https://docs.rs/symdyn-derive) and each behind
//! a cargo feature named after its file (`all` for every one).

#![warn(missing_docs)]
#![allow(clippy::excessive_precision, clippy::approx_constant)]

pub use symdyn_core::{AllTerms, BodyInfo, FrameInfo, JointKind, Pose, Robot};

include!(concat!(env!("OUT_DIR"), "/robots.rs"));
include!(concat!(env!("OUT_DIR"), "/shipped.rs"));
