//! The controllers, generic over robots: computed-torque (CTC), adaptive computed-torque (ACTC,
//! and Craig's), and Slotine–Li, each turning a state and a desired state into a joint torque.
//!
//! Errors are e = q_d − q throughout. The adaptive laws are integrated once per control step.
//! The task-space controllers ([`Osc`], [`AdaptiveTaskSpace`]) track a frame's pose instead.

mod adaptive;
mod estimate;
pub mod floating;
mod task_space;

pub use adaptive::{Actc, ActcCraig, AdaptationSign, SlotineLi};
pub use estimate::{Adapt, Adaptation, Projection, Robust};
pub use task_space::{
    damped_inverse, pose_error, rotation_log, task_errors, AdaptiveTaskSpace, Circle, Conditioning,
    Osc, Posture, TaskTarget,
};

use crate::dynamics::Dynamics;

/// Position, velocity and acceleration wanted at one instant: what a controller tracks. (It is
/// defined here, not with the trajectories that produce it, so that the controllers depend on
/// nothing of the simulation, which depends on them.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired<const N: usize> {
    /// Joint positions.
    pub q: [f64; N],
    /// Joint velocities.
    pub qd: [f64; N],
    /// Joint accelerations.
    pub qdd: [f64; N],
}

/// A feedback law. `control` returns the torque for the coming step and then advances the
/// controller's internal state (its parameter estimate) over `dt`.
pub trait Controller<const N: usize, const P: usize> {
    /// The controller's name in tables and figures.
    fn name(&self) -> String;
    /// The torque at the measured (q, q̇) for the wanted motion `des`; then the internal state
    /// advances by `dt`.
    fn control(&mut self, q: &[f64; N], qd: &[f64; N], des: &Desired<N>, dt: f64) -> [f64; N];
    /// The current parameter estimate, for adaptive controllers: θ̂ (P values), or β̂ (the
    /// robot's base parameters) when [`adapts_base`](Self::adapts_base).
    fn estimate(&self) -> Option<Vec<f64>> {
        None
    }
    /// Whether [`estimate`](Self::estimate) is β̂ rather than θ̂.
    fn adapts_base(&self) -> bool {
        false
    }
    /// Figures of the run so far that the controller alone knows (e.g. the task-space
    /// controllers' `min_task_eigenvalue` and `damped_steps`), by name.
    fn diagnostics(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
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
    /// The robot whose M, C and g the law computes.
    pub robot: D,
    /// K_p, 1/s².
    pub kp: [f64; N],
    /// K_d, 1/s.
    pub kd: [f64; N],
    /// θ of the model (the nominal one, or a wrong one to see the law's sensitivity).
    pub model: [f64; P],
    /// The model's friction φ (4 per joint), compensated by feed-forward.
    pub friction: Option<Vec<f64>>,
}

impl<D: Dynamics<N, P>, const N: usize, const P: usize> Ctc<D, N, P> {
    /// The law with gains K_p, K_d and model θ, without friction compensation.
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
