//! Joint-space control of a free-floating robot (no wrench on the base): CTC, the paper's ACTC
//! and Slotine–Li, each on the full floating dynamics with the base left free.
//!
//! The base is not actuated, so each law picks the base acceleration its model predicts:
//! M_bb a_b + M_bj q̈ + h_b = 0, and applies the joint rows of τ = M a + h. Slotine–Li takes
//! the base's measured twist and acceleration as the base part of (v_r, a_r), so that
//! s = v_r − v is zero on the base; with Ṁ − 2C skew, V = ½ sᵀ M s + ½ θ̃ᵀ Γ⁻¹ θ̃ then has
//! V̇ = −s_jᵀ K_D s_j, the fixed-base proof with the base rows dropped.

use crate::floating::BASE_NV;
use crate::FloatingRobot;

/// The desired joint motion at one instant: positions, rates, accelerations of the n joints.
#[derive(Clone, Debug, Default)]
pub struct JointTarget {
    /// q_d.
    pub q: Vec<f64>,
    /// q̇_d.
    pub qd: Vec<f64>,
    /// q̈_d.
    pub qdd: Vec<f64>,
}

/// A controller of a free-floating robot's joints.
pub trait FloatingController<const NQ: usize, const NV: usize, const P: usize> {
    /// Its name in outputs (`ctc`, `actc`, `slotine-li`).
    fn name(&self) -> String;
    /// τ (NV, zero on the base) from the state, the base's measured acceleration (its twist's
    /// rate, base axes) and the target; `dt` is the control period.
    fn control(
        &mut self,
        q: &[f64; NQ],
        v: &[f64; NV],
        base_acc: &[f64; 6],
        target: &JointTarget,
        dt: f64,
    ) -> [f64; NV];
    /// The current parameter estimate, for an adaptive law.
    fn estimate(&self) -> Option<&[f64; P]> {
        None
    }
}

/// e = q_d − q and ė of the joints.
fn errors<const NQ: usize, const NV: usize>(
    q: &[f64; NQ],
    v: &[f64; NV],
    t: &JointTarget,
) -> (Vec<f64>, Vec<f64>) {
    let n = NV - BASE_NV;
    let e = (0..n).map(|i| t.q[i] - q[i + 7]).collect();
    let ed = (0..n).map(|i| t.qd[i] - v[i + BASE_NV]).collect();
    (e, ed)
}

/// The generalised acceleration [a_b; q̈] with the base's part the one model θ predicts when
/// nothing acts on the base: a_b = −M_bb⁻¹ (M_bj q̈ + h_b).
pub fn free_base_acceleration<R, const NQ: usize, const NV: usize, const P: usize>(
    robot: &R,
    q: &[f64; NQ],
    v: &[f64; NV],
    qdd: &[f64],
    theta: &[f64; P],
) -> [f64; NV]
where
    R: FloatingRobot<NQ, NV, P>,
{
    let (m, h) = (robot.mass_matrix(q, theta), bias(robot, q, v, theta));
    free_base(&m, &h, qdd)
}

/// h = C v + g: τ at a = 0.
fn bias<R, const NQ: usize, const NV: usize, const P: usize>(
    robot: &R,
    q: &[f64; NQ],
    v: &[f64; NV],
    theta: &[f64; P],
) -> [f64; NV]
where
    R: FloatingRobot<NQ, NV, P>,
{
    robot.inverse_dynamics(q, v, &[0.0; NV], theta)
}

/// [a_b; q̈] with M_bb a_b = −(M_bj q̈ + h_b) (see [`free_base_acceleration`]).
fn free_base<const NV: usize>(m: &[[f64; NV]; NV], h: &[f64; NV], qdd: &[f64]) -> [f64; NV] {
    let r: [f64; 6] = std::array::from_fn(|i| {
        -(h[i]
            + (0..qdd.len())
                .map(|j| m[i][j + BASE_NV] * qdd[j])
                .sum::<f64>())
    });
    let m_bb: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| m[i][j]));
    let inv = crate::spd_inverse(&m_bb);
    let mut a = [0.0; NV];
    for i in 0..6 {
        a[i] = (0..6).map(|j| inv[i][j] * r[j]).sum();
    }
    a[BASE_NV..].copy_from_slice(qdd);
    a
}

/// An estimate θ̂ and its law θ̂' = Γ (Y_jᵀ s − σ (θ̂ − θ̂₀)): σ-modification pulls it back
/// towards the initial θ̂₀, which bounds its drift while the error never vanishes exactly.
#[derive(Clone, Debug)]
pub struct Estimate<const P: usize> {
    /// θ̂.
    pub theta: [f64; P],
    /// θ̂₀, where σ pulls.
    pub initial: [f64; P],
    /// Γ, one per parameter (0: not adapted).
    pub gamma: [f64; P],
    /// σ, 1/s (0: none).
    pub sigma: f64,
}

impl<const P: usize> Estimate<P> {
    /// θ̂ = θ̂₀ = `initial`.
    pub fn new(initial: [f64; P], gamma: [f64; P], sigma: f64) -> Self {
        Estimate {
            theta: initial,
            initial,
            gamma,
            sigma,
        }
    }

    /// The joint rows of Y θ̂, then θ̂ moved by one step of the law.
    fn step<const NV: usize>(&mut self, y: &[[f64; P]; NV], s: &[f64], dt: f64) -> [f64; NV] {
        let mut tau = [0.0; NV];
        for i in BASE_NV..NV {
            tau[i] = (0..P).map(|k| y[i][k] * self.theta[k]).sum();
        }
        for k in (0..P).filter(|&k| self.gamma[k] != 0.0) {
            let ys: f64 = (BASE_NV..NV).map(|i| y[i][k] * s[i - BASE_NV]).sum();
            let leak = self.sigma * (self.theta[k] - self.initial[k]);
            self.theta[k] += dt * self.gamma[k] * (ys - leak);
        }
        tau
    }
}

/// q̈* = q̈_d + K_d ė + K_p e.
fn computed_acceleration(
    t: &JointTarget,
    e: &[f64],
    ed: &[f64],
    kp: &[f64],
    kd: &[f64],
) -> Vec<f64> {
    (0..e.len())
        .map(|i| t.qdd[i] + kd[i] * ed[i] + kp[i] * e[i])
        .collect()
}

/// s = ė + Λ e.
fn filtered_error(e: &[f64], ed: &[f64], lambda: &[f64]) -> Vec<f64> {
    (0..e.len()).map(|i| ed[i] + lambda[i] * e[i]).collect()
}

/// Computed-torque control with a fixed model θ̂: q̈* = q̈_d + K_d ė + K_p e, the base's
/// acceleration from the model, τ = the joint rows of τ(q, v, [a_b; q̈*]; θ̂).
pub struct FloatingCtc<R, const P: usize> {
    /// The model.
    pub robot: R,
    /// θ̂, fixed.
    pub theta: [f64; P],
    /// K_p, 1/s².
    pub kp: Vec<f64>,
    /// K_d, 1/s.
    pub kd: Vec<f64>,
}

impl<R, const NQ: usize, const NV: usize, const P: usize> FloatingController<NQ, NV, P>
    for FloatingCtc<R, P>
where
    R: FloatingRobot<NQ, NV, P>,
{
    fn name(&self) -> String {
        "ctc".into()
    }

    fn control(
        &mut self,
        q: &[f64; NQ],
        v: &[f64; NV],
        _: &[f64; 6],
        t: &JointTarget,
        _: f64,
    ) -> [f64; NV] {
        let (e, ed) = errors(q, v, t);
        let qdd = computed_acceleration(t, &e, &ed, &self.kp, &self.kd);
        // M and h give both the base's acceleration and the joints' rows of M a + h.
        let (m, h) = (
            self.robot.mass_matrix(q, &self.theta),
            bias(&self.robot, q, v, &self.theta),
        );
        let a = free_base(&m, &h, &qdd);
        let mut tau = [0.0; NV];
        for i in BASE_NV..NV {
            tau[i] = h[i] + (0..NV).map(|k| m[i][k] * a[k]).sum::<f64>();
        }
        tau
    }
}

/// The paper's adaptive CTC (sign corrected): q̈_r = q̈_d + K_d ė + K_p e, τ = Y_j(q, v,
/// [a_b; q̈_r]) θ̂ with the base's acceleration from θ̂, s = ė + Λ e, θ̂' = Γ Y_jᵀ s.
pub struct FloatingActc<R, const P: usize> {
    /// The model.
    pub robot: R,
    /// θ̂ and its law.
    pub estimate: Estimate<P>,
    /// K_p, 1/s².
    pub kp: Vec<f64>,
    /// K_d, 1/s.
    pub kd: Vec<f64>,
    /// Λ, 1/s.
    pub lambda: Vec<f64>,
}

impl<R, const NQ: usize, const NV: usize, const P: usize> FloatingController<NQ, NV, P>
    for FloatingActc<R, P>
where
    R: FloatingRobot<NQ, NV, P>,
{
    fn name(&self) -> String {
        "actc".into()
    }

    fn control(
        &mut self,
        q: &[f64; NQ],
        v: &[f64; NV],
        _: &[f64; 6],
        t: &JointTarget,
        dt: f64,
    ) -> [f64; NV] {
        let (e, ed) = errors(q, v, t);
        let qdd = computed_acceleration(t, &e, &ed, &self.kp, &self.kd);
        let s = filtered_error(&e, &ed, &self.lambda);
        let a = free_base_acceleration(&self.robot, q, v, &qdd, &self.estimate.theta);
        let y = self.robot.regressor(q, v, &a);
        self.estimate.step(&y, &s, dt)
    }

    fn estimate(&self) -> Option<&[f64; P]> {
        Some(&self.estimate.theta)
    }
}

/// Slotine–Li on the free-floating robot: v_r = [v_b; q̇_d + Λ e], a_r = [a_b; q̈_d + Λ ė] with
/// the base's measured twist and acceleration, s = ė + Λ e, τ = Y_sl,j(q, v, v_r, a_r) θ̂ +
/// K_D s, θ̂' = Γ Y_sl,jᵀ s (see the module's proof).
pub struct FloatingSlotineLi<R, const P: usize> {
    /// The model.
    pub robot: R,
    /// θ̂ and its law.
    pub estimate: Estimate<P>,
    /// The low-pass factor α of the measured base acceleration, â ← α â + (1 − α) a: the
    /// measurement is one step old, and the loop it closes (τ moves the base, whose
    /// acceleration enters τ) has a gain below −1 where the arm's inertia rivals the base's;
    /// the filter's pole α + (1 − α) gain keeps it inside the unit circle.
    pub base_filter: f64,
    /// The filtered base acceleration.
    pub base_acc: [f64; 6],
    /// Λ, 1/s.
    pub lambda: Vec<f64>,
    /// K_D, N·m·s.
    pub k_d: Vec<f64>,
}

impl<R, const NQ: usize, const NV: usize, const P: usize> FloatingController<NQ, NV, P>
    for FloatingSlotineLi<R, P>
where
    R: FloatingRobot<NQ, NV, P>,
{
    fn name(&self) -> String {
        "slotine-li".into()
    }

    fn control(
        &mut self,
        q: &[f64; NQ],
        v: &[f64; NV],
        base_acc: &[f64; 6],
        t: &JointTarget,
        dt: f64,
    ) -> [f64; NV] {
        let (e, ed) = errors(q, v, t);
        let n = e.len();
        let alpha = self.base_filter;
        for (f, a) in self.base_acc.iter_mut().zip(base_acc) {
            *f = alpha * *f + (1.0 - alpha) * a;
        }
        let mut v_r = *v;
        let mut a_r = [0.0; NV];
        a_r[..BASE_NV].copy_from_slice(&self.base_acc);
        for i in 0..n {
            v_r[i + BASE_NV] = t.qd[i] + self.lambda[i] * e[i];
            a_r[i + BASE_NV] = t.qdd[i] + self.lambda[i] * ed[i];
        }
        let s = filtered_error(&e, &ed, &self.lambda);
        let y = self.robot.regressor_sl(q, v, &v_r, &a_r);
        let mut tau = self.estimate.step(&y, &s, dt);
        for i in 0..n {
            tau[i + BASE_NV] += self.k_d[i] * s[i];
        }
        tau
    }

    fn estimate(&self) -> Option<&[f64; P]> {
        Some(&self.estimate.theta)
    }
}
