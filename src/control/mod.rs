//! The controllers, generic over robots: computed-torque (CTC), adaptive computed-torque (ACTC)
//! and Slotine–Li, each turning a state and a desired state into a joint torque.
//!
//! Errors are e = q_d − q throughout. The adaptive laws are integrated once per control step.

use crate::dynamics::params;
use crate::dynamics::Dynamics;
use crate::simulation::trajectory::Desired;

/// A feedback law. `control` returns the torque for the coming step and then advances the
/// controller's internal state (its parameter estimate) over `dt`.
pub trait Controller<const N: usize, const P: usize> {
    fn name(&self) -> String;
    fn control(&mut self, q: &[f64; N], qd: &[f64; N], des: &Desired<N>, dt: f64) -> [f64; N];
    /// The current parameter estimate, for adaptive controllers: θ̂ (P values), or β̂ (the
    /// robot's base parameters) when [`adapts_base`](Self::adapts_base).
    fn estimate(&self) -> Option<Vec<f64>> {
        None
    }
    fn adapts_base(&self) -> bool {
        false
    }
}

/// Which parameters an adaptive law estimates: the 10 per body of θ, or the base parameters β
/// (`Robot::BASE_PARAM_NAMES`), which are all the dynamics can see: fewer to adapt, and no
/// direction in which the estimate can drift without changing the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Adapt {
    #[default]
    Standard,
    Base,
}

/// An adaptive law's regressor in the parameters it adapts, row-major N × (P or B).
fn adaptive_rows<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    adapt: Adapt,
    sl: Option<(&[f64; N], &[f64; N])>,
    q: &[f64; N],
    qd: &[f64; N],
    qdd: &[f64; N],
) -> Vec<f64> {
    match (adapt, sl) {
        (Adapt::Standard, None) => robot
            .regressor(q, qd, qdd)
            .iter()
            .flatten()
            .copied()
            .collect(),
        (Adapt::Standard, Some((v, a))) => robot
            .regressor_sl(q, qd, v, a)
            .iter()
            .flatten()
            .copied()
            .collect(),
        (Adapt::Base, None) => robot.base_regressor(q, qd, qdd),
        (Adapt::Base, Some((v, a))) => robot.base_regressor_sl(q, qd, v, a),
    }
}

/// Robust modifications of an adaptive law's update, both off by default:
/// θ̂' = Γ (w(s) Yᵀ s − σ (θ̂ − θ̂₀)), with θ̂₀ the initial estimate and the dead-zone weight
/// w(s) = max(0, 1 − δ / ‖s‖) (continuous, so the torque does not jump at the zone's edge).
/// σ-modification pulls the estimate back towards θ̂₀, which bounds it without persistent
/// excitation; the dead zone stops adapting to errors as small as noise would make them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Robust {
    pub sigma: f64,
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

/// One step of an adaptive law on `rows` (N × len): estimate += dt Γ (sign w(s) Yᵀ s − σ (θ̂ −
/// θ̂₀)), and returns Y · estimate (before the step).
fn adapt_step<const N: usize>(
    rows: &[f64],
    estimate: &mut [f64],
    gamma: &[f64],
    s: &[f64; N],
    (dt, sign): (f64, f64),
    robust: &Robust,
) -> [f64; N] {
    let p = estimate.len();
    let tau = std::array::from_fn(|i| (0..p).map(|j| rows[i * p + j] * estimate[j]).sum());
    let w = sign * robust.weight(s);
    for j in 0..p {
        let yts: f64 = (0..N).map(|i| rows[i * p + j] * s[i]).sum();
        let leak = robust.sigma * (estimate[j] - robust.prior.get(j).copied().unwrap_or(0.0));
        estimate[j] += dt * gamma[j] * (w * yts - leak);
    }
    tau
}

fn errors<const N: usize>(q: &[f64; N], qd: &[f64; N], des: &Desired<N>) -> ([f64; N], [f64; N]) {
    (
        std::array::from_fn(|i| des.q[i] - q[i]),
        std::array::from_fn(|i| des.qd[i] - qd[i]),
    )
}

/// τ plus the model's friction Y_f(q̇_d, q̈_r) φ: the desired velocity rather than the
/// measured one decides the Coulomb sign, so that noise near a reversal does not chatter it.
fn with_friction<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    phi: &Option<Vec<f64>>,
    tau: [f64; N],
    des: &Desired<N>,
    qdd_r: &[f64; N],
) -> [f64; N] {
    match phi {
        None => tau,
        Some(phi) => {
            let tf = robot.friction_torque(&des.qd, qdd_r, phi);
            std::array::from_fn(|i| tau[i] + tf[i])
        }
    }
}

/// Computed-torque control on a fixed model (the paper's eq. 2):
/// τ = M(q̈_d + K_d ė + K_p e) + C q̇ + g, with M, C, g from `model`.
pub struct Ctc<D, const N: usize, const P: usize> {
    pub robot: D,
    pub kp: [f64; N],
    pub kd: [f64; N],
    pub model: [f64; P],
    /// The model's friction φ (4 per joint), compensated by feed-forward.
    pub friction: Option<Vec<f64>>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Ctc<D, N, P> {
    pub fn new(robot: D, kp: [f64; N], kd: [f64; N], model: [f64; P]) -> Self {
        Ctc {
            robot,
            kp,
            kd,
            model,
            friction: None,
        }
    }
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Controller<N, P> for Ctc<D, N, P> {
    fn name(&self) -> String {
        "ctc".into()
    }

    fn control(&mut self, q: &[f64; N], qd: &[f64; N], des: &Desired<N>, _dt: f64) -> [f64; N] {
        let (e, ed) = errors(q, qd, des);
        let qdd_r: [f64; N] =
            std::array::from_fn(|i| des.qdd[i] + self.kd[i] * ed[i] + self.kp[i] * e[i]);
        // M q̈_r + C q̇ + g is the inverse dynamics at (q, q̇, q̈_r).
        let tau = self.robot.inverse_dynamics(q, qd, &qdd_r, &self.model);
        with_friction(&self.robot, &self.friction, tau, des, &qdd_r)
    }
}

/// How an adaptive law keeps its estimate in bounds.
#[derive(Clone, Debug, Default)]
pub struct Projection<const P: usize> {
    /// Per-parameter bounds, applied after each update.
    pub lower: Option<[f64; P]>,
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

/// Sign of the ACTC adaptation law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptationSign {
    /// θ̂' = +Γ Yᵀ s: the stable law for e = q_d − q.
    Corrected,
    /// θ̂' = −Γ Yᵀ s as the paper prints it; unstable for every Γ > 0.
    Paper,
}

/// Adaptive computed-torque control (the paper's Section IV, sign corrected by default):
/// τ = Y(q, q̇, q̈_r) θ̂ with q̈_r = q̈_d + K_d ė + K_p e; s = ė + Λ e; θ̂' = ±Γ Yᵀ s.
pub struct Actc<D, const N: usize, const P: usize> {
    pub robot: D,
    pub kp: [f64; N],
    pub kd: [f64; N],
    pub lambda: [f64; N],
    /// Γ, one per adapted parameter (P for θ, B for β).
    pub gamma: Vec<f64>,
    pub sign: AdaptationSign,
    /// Bounds and physical consistency of θ̂ (with `adapt = Standard` only).
    pub projection: Projection<P>,
    /// θ̂, or β̂ with `adapt = Base`.
    pub theta: Vec<f64>,
    pub adapt: Adapt,
    /// σ-modification and dead zone.
    pub robust: Robust,
    /// The model's friction φ, compensated by feed-forward (not adapted).
    pub friction: Option<Vec<f64>>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Actc<D, N, P> {
    pub fn new(
        robot: D,
        kp: [f64; N],
        kd: [f64; N],
        lambda: [f64; N],
        gamma: [f64; P],
        initial: [f64; P],
    ) -> Self {
        Actc {
            robot,
            kp,
            kd,
            lambda,
            gamma: gamma.to_vec(),
            sign: AdaptationSign::Corrected,
            projection: Projection::default(),
            theta: initial.to_vec(),
            adapt: Adapt::Standard,
            robust: Robust {
                prior: initial.to_vec(),
                ..Robust::default()
            },
            friction: None,
        }
    }

    /// Adapting β instead: from β(`initial`), with Γ one per base parameter.
    pub fn adapting_base(mut self, gamma: Vec<f64>, initial: &[f64; P]) -> Self {
        self.theta = self.robot.base_params(initial);
        self.robust.prior = self.theta.clone();
        self.gamma = gamma;
        self.adapt = Adapt::Base;
        self
    }
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Controller<N, P> for Actc<D, N, P> {
    fn name(&self) -> String {
        match self.sign {
            AdaptationSign::Corrected => "actc".into(),
            AdaptationSign::Paper => "actc-paper-sign".into(),
        }
    }

    fn control(&mut self, q: &[f64; N], qd: &[f64; N], des: &Desired<N>, dt: f64) -> [f64; N] {
        let (e, ed) = errors(q, qd, des);
        let qdd_r: [f64; N] =
            std::array::from_fn(|i| des.qdd[i] + self.kd[i] * ed[i] + self.kp[i] * e[i]);
        let s: [f64; N] = std::array::from_fn(|i| ed[i] + self.lambda[i] * e[i]);
        let rows = adaptive_rows(&self.robot, self.adapt, None, q, qd, &qdd_r);
        let sign = if self.sign == AdaptationSign::Corrected {
            1.0
        } else {
            -1.0
        };
        let tau = adapt_step(
            &rows,
            &mut self.theta,
            &self.gamma,
            &s,
            (dt, sign),
            &self.robust,
        );
        self.project();
        with_friction(&self.robot, &self.friction, tau, des, &qdd_r)
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.theta.clone())
    }

    fn adapts_base(&self) -> bool {
        self.adapt == Adapt::Base
    }
}

/// Projects a standard-parameter estimate; a base-parameter one has no projection.
fn project_estimate<const P: usize>(projection: &Projection<P>, adapt: Adapt, est: &mut [f64]) {
    if adapt == Adapt::Standard {
        if let Ok(theta) = <&mut [f64; P]>::try_from(est) {
            projection.apply(theta);
        }
    }
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Actc<D, N, P> {
    fn project(&mut self) {
        project_estimate(&self.projection, self.adapt, &mut self.theta);
    }
}

/// Slotine–Li adaptive control: q̇_r = q̇_d + Λ e, q̈_r = q̈_d + Λ ė, s = ė + Λ e,
/// τ = Y_sl(q, q̇, q̇_r, q̈_r) θ̂ + K_D s, θ̂' = Γ Y_slᵀ s.
pub struct SlotineLi<D, const N: usize, const P: usize> {
    pub robot: D,
    pub lambda: [f64; N],
    pub k_d: [f64; N],
    /// Γ, one per adapted parameter (P for θ, B for β).
    pub gamma: Vec<f64>,
    /// Bounds and physical consistency of θ̂ (with `adapt = Standard` only).
    pub projection: Projection<P>,
    /// θ̂, or β̂ with `adapt = Base`.
    pub theta: Vec<f64>,
    pub adapt: Adapt,
    /// σ-modification and dead zone.
    pub robust: Robust,
    /// The model's friction φ, compensated by feed-forward (not adapted).
    pub friction: Option<Vec<f64>>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> SlotineLi<D, N, P> {
    pub fn new(
        robot: D,
        lambda: [f64; N],
        k_d: [f64; N],
        gamma: [f64; P],
        initial: [f64; P],
    ) -> Self {
        SlotineLi {
            robot,
            lambda,
            k_d,
            gamma: gamma.to_vec(),
            projection: Projection::default(),
            theta: initial.to_vec(),
            adapt: Adapt::Standard,
            robust: Robust {
                prior: initial.to_vec(),
                ..Robust::default()
            },
            friction: None,
        }
    }

    /// Adapting β instead: from β(`initial`), with Γ one per base parameter.
    pub fn adapting_base(mut self, gamma: Vec<f64>, initial: &[f64; P]) -> Self {
        self.theta = self.robot.base_params(initial);
        self.robust.prior = self.theta.clone();
        self.gamma = gamma;
        self.adapt = Adapt::Base;
        self
    }
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Controller<N, P> for SlotineLi<D, N, P> {
    fn name(&self) -> String {
        "slotine-li".into()
    }

    fn control(&mut self, q: &[f64; N], qd: &[f64; N], des: &Desired<N>, dt: f64) -> [f64; N] {
        let (e, ed) = errors(q, qd, des);
        let v: [f64; N] = std::array::from_fn(|i| des.qd[i] + self.lambda[i] * e[i]);
        let a: [f64; N] = std::array::from_fn(|i| des.qdd[i] + self.lambda[i] * ed[i]);
        let s: [f64; N] = std::array::from_fn(|i| ed[i] + self.lambda[i] * e[i]);
        let rows = adaptive_rows(
            &self.robot,
            self.adapt,
            Some((&v, &a)),
            q,
            qd,
            &q.map(|_| 0.0),
        );
        let ff = adapt_step(
            &rows,
            &mut self.theta,
            &self.gamma,
            &s,
            (dt, 1.0),
            &self.robust,
        );
        let tau = std::array::from_fn(|i| ff[i] + self.k_d[i] * s[i]);
        project_estimate(&self.projection, self.adapt, &mut self.theta);
        with_friction(&self.robot, &self.friction, tau, des, &a)
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.theta.clone())
    }

    fn adapts_base(&self) -> bool {
        self.adapt == Adapt::Base
    }
}

/// The adaptive computed-torque law of Craig, Hsu and Sastry (1987): ACTC's torque,
/// τ = Y(q, q̇, q̈_r) θ̂ with q̈_r = q̈_d + K_d ė + K_p e, adapted through the error dynamics it
/// creates, ë + K_d ė + K_p e = −M̂⁻¹ Y(q, q̇, q̈) θ̃, by θ̂' = Γ Y(q, q̇, q̈)ᵀ M̂⁻¹ s with the
/// filtered error s = ė + Λ e (Λ below K_d for the error filter to be positive real). The
/// M̂⁻¹ is what the paper's law lacks. The law needs q̈: each step updates with the interval
/// that has just ended, q̈ the difference of the measured q̇ across it and Y, M̂ and s at its
/// start, where the torque of that interval was computed. While M̂ is not positive definite
/// the estimate is held; with physical projection (measured: without it M̂ loses definiteness
/// and the 2R diverges for every Γ tried) it stays positive definite.
pub struct ActcCraig<D, const N: usize, const P: usize> {
    pub robot: D,
    pub kp: [f64; N],
    pub kd: [f64; N],
    pub lambda: [f64; N],
    pub gamma: Vec<f64>,
    /// Bounds and physical consistency of θ̂; physical projection keeps M̂ positive definite.
    pub projection: Projection<P>,
    pub theta: Vec<f64>,
    pub robust: Robust,
    pub friction: Option<Vec<f64>>,
    /// (q, q̇, s) at the start of the last interval.
    last: Option<([f64; N], [f64; N], [f64; N])>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> ActcCraig<D, N, P> {
    pub fn new(
        robot: D,
        kp: [f64; N],
        kd: [f64; N],
        lambda: [f64; N],
        gamma: [f64; P],
        initial: [f64; P],
    ) -> Self {
        ActcCraig {
            robot,
            kp,
            kd,
            lambda,
            gamma: gamma.to_vec(),
            projection: Projection::default(),
            theta: initial.to_vec(),
            robust: Robust {
                prior: initial.to_vec(),
                ..Robust::default()
            },
            friction: None,
            last: None,
        }
    }

    /// M̂(q)⁻¹ s, or `None` while M̂ is not positive definite.
    fn minv_s(&self, q: &[f64; N], s: &[f64; N]) -> Option<[f64; N]> {
        let theta: [f64; P] = std::array::from_fn(|j| self.theta[j]);
        let m = self.robot.mass_matrix(q, &theta);
        let m = nalgebra::SMatrix::<f64, N, N>::from_fn(|i, j| m[i][j]);
        let x = m
            .cholesky()?
            .solve(&nalgebra::SVector::<f64, N>::from_fn(|i, _| s[i]));
        Some(std::array::from_fn(|i| x[i]))
    }
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Controller<N, P> for ActcCraig<D, N, P> {
    fn name(&self) -> String {
        "actc-craig".into()
    }

    fn control(&mut self, q: &[f64; N], qd: &[f64; N], des: &Desired<N>, dt: f64) -> [f64; N] {
        if let Some((q0, qd0, s0)) = self.last {
            let qdd: [f64; N] = std::array::from_fn(|i| (qd[i] - qd0[i]) / dt);
            if let Some(ms) = self.minv_s(&q0, &s0) {
                let w = adaptive_rows(&self.robot, Adapt::Standard, None, &q0, &qd0, &qdd);
                let mut est = self.theta.clone();
                adapt_step(&w, &mut est, &self.gamma, &ms, (dt, 1.0), &self.robust);
                self.theta = est;
                project_estimate(&self.projection, Adapt::Standard, &mut self.theta);
            }
        }
        let (e, ed) = errors(q, qd, des);
        let qdd_r: [f64; N] =
            std::array::from_fn(|i| des.qdd[i] + self.kd[i] * ed[i] + self.kp[i] * e[i]);
        let s: [f64; N] = std::array::from_fn(|i| ed[i] + self.lambda[i] * e[i]);
        self.last = Some((*q, *qd, s));
        let y = adaptive_rows(&self.robot, Adapt::Standard, None, q, qd, &qdd_r);
        let p = self.theta.len();
        let tau = std::array::from_fn(|i| (0..p).map(|j| y[i * p + j] * self.theta[j]).sum());
        with_friction(&self.robot, &self.friction, tau, des, &qdd_r)
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.theta.clone())
    }
}
