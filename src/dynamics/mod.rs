//! Robots as values ([`Dynamics`]: generated or interpreted at run time), nalgebra views of
//! the generated dynamics, inertial parameters, and the numeric reference used as a test oracle.

#[cfg(feature = "interpreted")]
mod interpreted;
mod model;
pub(crate) mod nalgebra_views;
pub mod params;
pub mod reference;

#[cfg(feature = "interpreted")]
pub use interpreted::{tree, Interpreted};
pub use model::{Dynamics, TaskSpace};
pub use nalgebra_views::RobotExt;

/// Rows (of a regressor, generated as arrays or interpreted as vectors) as one row-major vector.
pub(crate) fn flatten<T: AsRef<[f64]>>(rows: &[T]) -> Vec<f64> {
    rows.iter()
        .flat_map(|r| r.as_ref().iter().copied())
        .collect()
}
