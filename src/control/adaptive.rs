//! The adaptive laws: the paper's ACTC, Slotine–Li, and the ACTC of Craig, Hsu and Sastry,
//! each a torque from its current estimate and an update of that estimate.

use super::estimate::{Adapt, Adaptation};
use super::Desired;
use super::{errors, with_friction, Controller};
use crate::dynamics::Dynamics;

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
    /// The model the law adapts: its regressor and (for the friction) its joints.
    pub robot: D,
    /// K_p, 1/s².
    pub kp: [f64; N],
    /// K_d, 1/s.
    pub kd: [f64; N],
    /// Λ of the filtered error s = ė + Λ e, 1/s.
    pub lambda: [f64; N],
    /// The sign of the update: corrected (stable) or as the paper prints it.
    pub sign: AdaptationSign,
    /// θ̂ or β̂, Γ, projection and robust modifications.
    pub adaptation: Adaptation<P>,
    /// The model's friction φ, compensated by feed-forward (not adapted).
    pub friction: Option<Vec<f64>>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Actc<D, N, P> {
    /// The corrected law with gains K_p, K_d, Λ and Γ, from the estimate θ̂ = `initial`, without
    /// friction compensation.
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
            sign: AdaptationSign::Corrected,
            adaptation: Adaptation::new(gamma, initial),
            friction: None,
        }
    }

    /// Adapting β instead: from β(`initial`), with Γ one per base parameter.
    pub fn adapting_base(mut self, gamma: Vec<f64>, initial: &[f64; P]) -> Self {
        self.adaptation.to_base(&self.robot, gamma, initial);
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
        let rows = self.adaptation.rows(&self.robot, None, q, qd, &qdd_r);
        let tau = self.adaptation.torque(&rows);
        let sign = match self.sign {
            AdaptationSign::Corrected => 1.0,
            AdaptationSign::Paper => -1.0,
        };
        self.adaptation.step(&rows, &s, dt, sign);
        with_friction(&self.robot, &self.friction, tau, des, &qdd_r)
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.adaptation.theta.clone())
    }

    fn adapts_base(&self) -> bool {
        self.adaptation.adapt == Adapt::Base
    }
}

/// Slotine–Li adaptive control: q̇_r = q̇_d + Λ e, q̈_r = q̈_d + Λ ė, s = ė + Λ e,
/// τ = Y_sl(q, q̇, q̇_r, q̈_r) θ̂ + K_D s, θ̂' = Γ Y_slᵀ s.
pub struct SlotineLi<D, const N: usize, const P: usize> {
    /// The model the law adapts.
    pub robot: D,
    /// Λ of q̇_r = q̇_d + Λ e, 1/s.
    pub lambda: [f64; N],
    /// K_D of the term K_D s.
    pub k_d: [f64; N],
    /// θ̂ or β̂, Γ, projection and robust modifications.
    pub adaptation: Adaptation<P>,
    /// The model's friction φ, compensated by feed-forward (not adapted).
    pub friction: Option<Vec<f64>>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> SlotineLi<D, N, P> {
    /// The law with gains Λ, K_D and Γ, from the estimate θ̂ = `initial`, without friction
    /// compensation.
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
            adaptation: Adaptation::new(gamma, initial),
            friction: None,
        }
    }

    /// Adapting β instead: from β(`initial`), with Γ one per base parameter.
    pub fn adapting_base(mut self, gamma: Vec<f64>, initial: &[f64; P]) -> Self {
        self.adaptation.to_base(&self.robot, gamma, initial);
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
        let zero = q.map(|_| 0.0);
        let rows = self
            .adaptation
            .rows(&self.robot, Some((&v, &a)), q, qd, &zero);
        let ff: [f64; N] = self.adaptation.torque(&rows);
        self.adaptation.step(&rows, &s, dt, 1.0);
        let tau = std::array::from_fn(|i| ff[i] + self.k_d[i] * s[i]);
        with_friction(&self.robot, &self.friction, tau, des, &a)
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.adaptation.theta.clone())
    }

    fn adapts_base(&self) -> bool {
        self.adaptation.adapt == Adapt::Base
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
/// and the 2R diverges for every Γ tried) it stays positive definite. It adapts θ only.
pub struct ActcCraig<D, const N: usize, const P: usize> {
    /// The model the law adapts.
    pub robot: D,
    /// K_p, 1/s².
    pub kp: [f64; N],
    /// K_d, 1/s.
    pub kd: [f64; N],
    /// Λ of the filtered error s = ė + Λ e (below K_d), 1/s.
    pub lambda: [f64; N],
    /// θ̂, Γ, projection (physical projection keeps M̂ positive definite) and robust
    /// modifications.
    pub adaptation: Adaptation<P>,
    /// The model's friction φ, compensated by feed-forward (not adapted).
    pub friction: Option<Vec<f64>>,
    /// (q, q̇, s) at the start of the last interval.
    last: Option<([f64; N], [f64; N], [f64; N])>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> ActcCraig<D, N, P> {
    /// The law with gains K_p, K_d, Λ and Γ, from the estimate θ̂ = `initial`, without friction
    /// compensation.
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
            adaptation: Adaptation::new(gamma, initial),
            friction: None,
            last: None,
        }
    }

    /// M̂(q)⁻¹ s, or `None` while M̂ is not positive definite.
    fn minv_s(&self, q: &[f64; N], s: &[f64; N]) -> Option<[f64; N]> {
        let theta: [f64; P] = std::array::from_fn(|j| self.adaptation.theta[j]);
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
                let w = self.adaptation.rows(&self.robot, None, &q0, &qd0, &qdd);
                self.adaptation.step(&w, &ms, dt, 1.0);
            }
        }
        let (e, ed) = errors(q, qd, des);
        let qdd_r: [f64; N] =
            std::array::from_fn(|i| des.qdd[i] + self.kd[i] * ed[i] + self.kp[i] * e[i]);
        let s: [f64; N] = std::array::from_fn(|i| ed[i] + self.lambda[i] * e[i]);
        self.last = Some((*q, *qd, s));
        let y = self.adaptation.rows(&self.robot, None, q, qd, &qdd_r);
        let tau = self.adaptation.torque(&y);
        with_friction(&self.robot, &self.friction, tau, des, &qdd_r)
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.adaptation.theta.clone())
    }
}
