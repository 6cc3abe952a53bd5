//! Physically consistent identification (placeholder until the solver is chosen).

use super::{Identification, IdentifyError, Layout, Measurements};
use crate::dynamics::Dynamics;

/// Not yet available.
pub fn identify<D: Dynamics<N, P>, const N: usize, const P: usize>(
    _robot: &D,
    _layout: &Layout,
    m: &Measurements<N>,
) -> Result<Identification, IdentifyError> {
    Err(IdentifyError::Data(super::DataError::File {
        path: m.path.clone(),
        message: "--physical is not available yet".into(),
    }))
}
