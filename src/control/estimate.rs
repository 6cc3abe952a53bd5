//! The parameter estimate that every adaptive law carries: θ̂ or β̂, its gains Γ, and the
//! projection and robust modifications applied at each update.

use crate::dynamics::params;
use crate::dynamics::Dynamics;

/// Which parameters an adaptive law estimates: the 10 per body of θ, or the base parameters β
/// (`BaseRegressor::base_param_names`), which are all the dynamics can see: fewer to adapt, and no
/// direction in which the estimate can drift without changing the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Adapt {
    #[default]
    /// θ̂, the P standard parameters.
    Standard,
    /// β̂, the base parameters.
    Base,
}

/// How an adaptive law keeps its estimate in bounds.
#[derive(Clone, Debug, Default)]
pub struct Projection<const P: usize> {
    /// Per-parameter bounds, applied after each update.
    pub lower: Option<[f64; P]>,
    /// Upper bounds, applied after each update.
    pub upper: Option<[f64; P]>,
    /// Keep each body physically consistent: m ≥ 0 and inertia about the centre of mass
    /// positive semi-definite.
    pub physical: bool,
}

impl<const P: usize> Projection<P> {
    fn apply(&self, theta: &mut [f64; P]) {
        if let Some(lo) = &self.lower {
            theta.iter_mut().zip(lo).for_each(|(t, l)| *t = t.max(*l));
        }
        if let Some(hi) = &self.upper {
            theta.iter_mut().zip(hi).for_each(|(t, h)| *t = t.min(*h));
        }
        if self.physical {
            for body in theta.chunks_mut(params::PER_BODY) {
                // A small positive floor keeps the centre of mass h/m defined.
                params::project_physical(body, 1e-6);
            }
        }
    }
}

/// Robust modifications of an adaptive law's update, both off by default:
/// θ̂' = Γ (w(s) Yᵀ s − σ (θ̂ − θ̂₀)), with θ̂₀ the initial estimate and the dead-zone weight
/// w(s) = max(0, 1 − δ / ‖s‖) (continuous, so the torque does not jump at the zone's edge).
/// σ-modification pulls the estimate back towards θ̂₀, which bounds it without persistent
/// excitation; the dead zone stops adapting to errors as small as noise would make them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Robust {
    /// σ of the σ-modification (0: off).
    pub sigma: f64,
    /// δ of the dead zone, in the units of s (0: off).
    pub dead_zone: f64,
    /// θ̂₀, set by the controller from its initial estimate.
    pub prior: Vec<f64>,
}

impl Robust {
    fn weight<const N: usize>(&self, s: &[f64; N]) -> f64 {
        if self.dead_zone <= 0.0 {
            return 1.0;
        }
        let norm = s.iter().map(|x| x * x).sum::<f64>().sqrt();
        (1.0 - self.dead_zone / norm.max(f64::MIN_POSITIVE)).max(0.0)
    }
}

/// An adaptive law's estimate and how it is updated.
#[derive(Clone, Debug)]
pub struct Adaptation<const P: usize> {
    /// θ̂ (P values), or β̂ (one per base parameter) with `adapt = Base`.
    pub theta: Vec<f64>,
    /// Γ, one per adapted parameter.
    pub gamma: Vec<f64>,
    /// Whether θ̂ or β̂ is adapted.
    pub adapt: Adapt,
    /// Bounds and physical consistency of θ̂ (with `adapt = Standard` only).
    pub projection: Projection<P>,
    /// σ-modification and dead zone.
    pub robust: Robust,
}

impl<const P: usize> Adaptation<P> {
    /// θ̂ from `initial`, unprojected and with no robust modification.
    pub fn new(gamma: [f64; P], initial: [f64; P]) -> Self {
        Adaptation {
            theta: initial.to_vec(),
            gamma: gamma.to_vec(),
            adapt: Adapt::Standard,
            projection: Projection::default(),
            robust: Robust {
                prior: initial.to_vec(),
                ..Robust::default()
            },
        }
    }

    /// Adapting β instead: from β(`initial`), with Γ one per base parameter.
    pub fn to_base<D: Dynamics<N, P>, const N: usize>(
        &mut self,
        robot: &D,
        gamma: Vec<f64>,
        initial: &[f64; P],
    ) {
        self.theta = robot.base_params(initial).as_ref().to_vec();
        self.robust.prior = self.theta.clone();
        self.gamma = gamma;
        self.adapt = Adapt::Base;
    }

    /// The regressor in the adapted parameters, row-major N × (P or B): Y(q, q̇, q̈), or with
    /// `sl = Some((v, a))` Slotine–Li's Y_sl(q, q̇, v, a).
    pub(super) fn rows<D: Dynamics<N, P>, const N: usize>(
        &self,
        robot: &D,
        sl: Option<(&[f64; N], &[f64; N])>,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> Vec<f64> {
        use crate::dynamics::flatten;
        match (self.adapt, sl) {
            (Adapt::Standard, None) => flatten(&robot.regressor(q, qd, qdd)),
            (Adapt::Standard, Some((v, a))) => flatten(&robot.regressor_sl(q, qd, v, a)),
            (Adapt::Base, None) => flatten(&robot.base_regressor(q, qd, qdd)),
            (Adapt::Base, Some((v, a))) => flatten(&robot.base_regressor_sl(q, qd, v, a)),
        }
    }

    /// `rows` · estimate: the torque of the current estimate.
    pub(super) fn torque<const N: usize>(&self, rows: &[f64]) -> [f64; N] {
        let p = self.theta.len();
        std::array::from_fn(|i| (0..p).map(|j| rows[i * p + j] * self.theta[j]).sum())
    }

    /// One update over `dt`: estimate += dt Γ (sign w(s) rowsᵀ s − σ (θ̂ − θ̂₀)), then the
    /// projection (of θ̂ only: β has no bounds or physical constraint of its own).
    pub(super) fn step<const N: usize>(&mut self, rows: &[f64], s: &[f64; N], dt: f64, sign: f64) {
        let p = self.theta.len();
        let w = sign * self.robust.weight(s);
        for j in 0..p {
            let yts: f64 = (0..N).map(|i| rows[i * p + j] * s[i]).sum();
            let prior = self.robust.prior.get(j).copied().unwrap_or(0.0);
            let leak = self.robust.sigma * (self.theta[j] - prior);
            self.theta[j] += dt * self.gamma[j] * (w * yts - leak);
        }
        if self.adapt == Adapt::Standard {
            if let Ok(theta) = <&mut [f64; P]>::try_from(self.theta.as_mut_slice()) {
                self.projection.apply(theta);
            }
        }
    }
}
