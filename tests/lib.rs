//! symdyn's integration tests, one binary with a module per concern.

mod common;
mod control;
mod corpus;
mod dynamics;
mod floating;
mod identification;
mod interpreted;
mod mutation;
mod own_robot;
mod planar_2r;
mod random_trees;
mod real_arms;
#[cfg(feature = "report")]
mod report;
mod task_space;
