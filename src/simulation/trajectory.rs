//! Desired joint trajectories: per joint an offset plus a sum of sinusoids, with their exact
//! first and second derivatives.

use crate::control::Desired;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
/// One term amplitude · sin(omega t + phase) of a joint's desired motion.
pub struct Sinusoid {
    /// Amplitude, rad or m.
    pub amplitude: f64,
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Phase, rad: the term is amplitude · sin(omega t + phase).
    #[serde(default)]
    pub phase: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
/// A joint's desired motion: an offset plus sinusoids.
pub struct JointTrajectory {
    #[serde(default)]
    /// Constant part, rad or m.
    pub offset: f64,
    #[serde(default)]
    /// The sinusoids.
    pub terms: Vec<Sinusoid>,
}

impl JointTrajectory {
    /// (q, q̇, q̈) at time t.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let mut out = (self.offset, 0.0, 0.0);
        for s in &self.terms {
            let (sn, cs) = (s.omega * t + s.phase).sin_cos();
            out.0 += s.amplitude * sn;
            out.1 += s.amplitude * s.omega * cs;
            out.2 -= s.amplitude * s.omega * s.omega * sn;
        }
        out
    }
}

/// The desired state of all joints at time `t`.
pub fn desired<const N: usize>(joints: &[JointTrajectory; N], t: f64) -> Desired<N> {
    let v: [(f64, f64, f64); N] = std::array::from_fn(|i| joints[i].eval(t));
    Desired {
        q: v.map(|x| x.0),
        qd: v.map(|x| x.1),
        qdd: v.map(|x| x.2),
    }
}
