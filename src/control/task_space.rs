//! Task-space control of one frame's pose: Khatib's operational-space controller ([`Osc`]) and
//! an adaptive task-space law ([`AdaptiveTaskSpace`]), on the generated J, J̇ q̇, M and the
//! regressor. Errors are in world axes: e = [p_d − p; log(R_d Rᵀ)], metres and radians.

use nalgebra::{SMatrix, SVector};

use super::estimate::Adaptation;
use super::Controller;
use super::Desired;
use crate::dynamics::nalgebra_views::rows;
use crate::dynamics::TaskSpace;
use crate::Pose;

/// A frame's wanted pose, velocity [v; ω] and acceleration [a; ω̇] at one instant, world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskTarget {
    /// Origin of the frame, m.
    pub position: [f64; 3],
    /// Orientation of the frame (its axes as columns).
    pub rotation: [[f64; 3]; 3],
    /// [v; ω], m/s and rad/s.
    pub velocity: [f64; 6],
    /// [a; ω̇], m/s² and rad/s².
    pub acceleration: [f64; 6],
}

/// A horizontal circle at a fixed orientation: p(t) = c + r (cos ωt, sin ωt, 0), ω = 2π / T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre c, m.
    pub center: [f64; 3],
    /// Radius r, m.
    pub radius: f64,
    /// Period T, s.
    pub period: f64,
    /// The orientation held along the circle.
    pub rotation: [[f64; 3]; 3],
}

impl Circle {
    /// The target at time `t`, with its exact derivatives.
    pub fn at(&self, t: f64) -> TaskTarget {
        let w = 2.0 * std::f64::consts::PI / self.period;
        let (s, c) = (w * t).sin_cos();
        let r = self.radius;
        let [cx, cy, cz] = self.center;
        TaskTarget {
            position: [cx + r * c, cy + r * s, cz],
            rotation: self.rotation,
            velocity: [-r * w * s, r * w * c, 0.0, 0.0, 0.0, 0.0],
            acceleration: [-r * w * w * c, -r * w * w * s, 0.0, 0.0, 0.0, 0.0],
        }
    }
}

/// The rotation vector (axis · angle, |angle| ≤ π) of R.
pub fn rotation_log(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let cos = ((r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let angle = cos.acos();
    let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    // angle / (2 sin angle): its series near 0, where the quotient loses digits. Near π the
    // skew part vanishes too; an error that large is far outside any tracking task's range.
    let k = if angle < 1e-4 {
        0.5 + angle * angle / 12.0
    } else {
        angle / (2.0 * angle.sin().max(1e-12))
    };
    v.map(|x| k * x)
}

/// The pose error e = [p_d − p; log(R_d Rᵀ)] of a frame at `pose`.
pub fn pose_error(pose: &Pose, target: &TaskTarget) -> [f64; 6] {
    let rd = &target.rotation;
    let rel: [[f64; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).map(|k| rd[i][k] * pose.rotation[j][k]).sum())
    });
    let w = rotation_log(&rel);
    std::array::from_fn(|k| match k {
        0..=2 => target.position[k] - pose.translation[k],
        _ => w[k - 3],
    })
}

/// The pose error e = [p_d − p; log(R_d Rᵀ)] and velocity error [v_d − v; ω_d − ω] of `frame`.
pub fn task_errors<D: TaskSpace<N, P>, const N: usize, const P: usize>(
    robot: &D,
    frame: usize,
    q: &[f64; N],
    qd: &[f64; N],
    target: &TaskTarget,
) -> Option<([f64; 6], [f64; 6])> {
    let pose = robot.frame_pose(q, frame)?;
    let v = robot.frame_velocity(frame, q, qd);
    Some((pose_error(&pose, target), velocity_error(&v, target)))
}

fn velocity_error(v: &[f64; 6], target: &TaskTarget) -> [f64; 6] {
    std::array::from_fn(|k| target.velocity[k] - v[k])
}

/// What both controllers take of the frame at (q, q̇): e, ė, J and J̇ q̇, from one evaluation of
/// the task-space terms.
struct FrameState<const N: usize> {
    e: [f64; 6],
    ed: [f64; 6],
    j: SMatrix<f64, 6, N>,
    bias: [f64; 6],
}

fn frame_state<D: TaskSpace<N, P>, const N: usize, const P: usize>(
    robot: &D,
    frame: usize,
    q: &[f64; N],
    qd: &[f64; N],
    target: &TaskTarget,
) -> Option<FrameState<N>> {
    let pose = robot.frame_pose(q, frame)?;
    let (j, v, bias) = robot.frame_terms(frame, q, qd);
    Some(FrameState {
        e: pose_error(&pose, target),
        ed: velocity_error(&v, target),
        j: rows(&j),
        bias,
    })
}

/// The damped inverse of a symmetric positive semi-definite A, (A² + λ² I)⁻¹ A: each eigenvalue
/// σ becomes σ / (σ² + λ²), which is 1/σ where σ ≫ λ and goes to 0, not ∞, at a singularity.
/// Returns it and A's smallest eigenvalue.
pub fn damped_inverse(a: &SMatrix<f64, 6, 6>, damping: f64) -> (SMatrix<f64, 6, 6>, f64) {
    let eig = a.symmetric_eigen();
    let lambda2 = damping * damping;
    let inv = SVector::<f64, 6>::from_fn(|i, _| {
        let s = eig.eigenvalues[i];
        s / (s * s + lambda2)
    });
    let out = eig.eigenvectors * SMatrix::from_diagonal(&inv) * eig.eigenvectors.transpose();
    (out, eig.eigenvalues.min())
}

/// How close to singular the task-space inertia came, over a run: what a report shows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Conditioning {
    /// The smallest eigenvalue of J M⁻¹ Jᵀ (or J Jᵀ) seen.
    pub min_eigenvalue: f64,
    /// Steps at which it was below the damping's square: there the damping shaped the motion.
    pub damped_steps: usize,
}

impl Conditioning {
    /// As [`Controller::diagnostics`] gives them.
    pub fn diagnostics(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("min_task_eigenvalue", self.min_eigenvalue),
            ("damped_steps", self.damped_steps as f64),
        ]
    }

    fn see(&mut self, min_eigenvalue: f64, damping: f64, first: bool) {
        if first || min_eigenvalue < self.min_eigenvalue {
            self.min_eigenvalue = min_eigenvalue;
        }
        if min_eigenvalue < damping * damping {
            self.damped_steps += 1;
        }
    }
}

/// A joint posture held in the task's null space: τ₀ = M (K_p (q₀ − q) − K_d q̇), projected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Posture<const N: usize> {
    /// The posture q₀.
    pub q: [f64; N],
    /// K_p of the posture, 1/s².
    pub kp: f64,
    /// K_d of the posture, 1/s.
    pub kd: f64,
}

fn column<const K: usize>(a: &[f64; K]) -> SVector<f64, K> {
    SVector::from_fn(|i, _| a[i])
}

fn array<const K: usize>(v: &SVector<f64, K>) -> [f64; K] {
    std::array::from_fn(|i| v[i])
}

/// Khatib's operational-space controller (Khatib, "A unified approach for motion and force
/// control of robot manipulators: the operational space formulation", IEEE J. Robotics and
/// Automation 3(1), 1987):
/// Λ = (J M⁻¹ Jᵀ)⁻¹, F = Λ (ẍ_d + K_d ė + K_p e − J̇ q̇) + Λ J M⁻¹ (C q̇ + g),
/// τ = Jᵀ F + (I − Jᵀ J̄ᵀ) τ₀ with J̄ = M⁻¹ Jᵀ Λ the dynamically consistent inverse and τ₀ the
/// posture term. Λ is the damped inverse ([`damped_inverse`], damping `damping` in the units of
/// J M⁻¹ Jᵀ's eigenvalues, 1/kg and 1/(kg m²)); M, C and g are the fixed `model`'s.
pub struct Osc<D, const N: usize, const P: usize> {
    /// The robot, with its frame Jacobians.
    pub robot: D,
    /// The controlled frame (an index of `Robot::frame_index`).
    pub frame: usize,
    /// The circle the frame tracks.
    pub reference: Circle,
    /// Position (first three) and orientation gains, 1/s² and 1/s.
    pub kp: [f64; 6],
    /// Position (first three) and orientation damping gains, 1/s.
    pub kd: [f64; 6],
    /// The null-space posture, if any.
    pub posture: Option<Posture<N>>,
    /// θ of the model.
    pub model: [f64; P],
    /// Damping of Λ's inverse, in the units of J M⁻¹ Jᵀ's eigenvalues.
    pub damping: f64,
    /// The conditioning of J M⁻¹ Jᵀ seen so far.
    pub conditioning: Conditioning,
    time: f64,
}

impl<D: TaskSpace<N, P>, const N: usize, const P: usize> Osc<D, N, P> {
    /// The controller with the nominal θ as its model, no posture and damping 1e-3.
    pub fn new(robot: D, frame: usize, reference: Circle, kp: [f64; 6], kd: [f64; 6]) -> Self {
        let model = robot.nominal_params();
        Osc {
            robot,
            frame,
            reference,
            kp,
            kd,
            posture: None,
            model,
            damping: 1e-3,
            conditioning: Conditioning::default(),
            time: 0.0,
        }
    }

    /// The torque at (q, q̇) for `target`, and A = J M⁻¹ Jᵀ's smallest eigenvalue.
    pub fn torque(&self, q: &[f64; N], qd: &[f64; N], target: &TaskTarget) -> ([f64; N], f64) {
        let Some(FrameState { e, ed, j, bias }) =
            frame_state(&self.robot, self.frame, q, qd, target)
        else {
            return ([0.0; N], 0.0);
        };
        let m = rows(&self.robot.mass_matrix(q, &self.model));
        let h = column(&self.robot.inverse_dynamics(q, qd, &[0.0; N], &self.model));
        // M of a physical θ is positive definite; for a model θ without a definite M the
        // identity stands in, so that the torque stays finite rather than NaN.
        let minv = m
            .cholesky()
            .map(|c| c.inverse())
            .unwrap_or_else(SMatrix::identity);
        let (lambda, min_eig) = damped_inverse(&(j * minv * j.transpose()), self.damping);
        let cmd = SVector::<f64, 6>::from_fn(|k, _| {
            target.acceleration[k] + self.kd[k] * ed[k] + self.kp[k] * e[k] - bias[k]
        });
        let f = lambda * cmd + lambda * j * minv * h;
        let mut tau = j.transpose() * f;
        if let Some(p) = &self.posture {
            let t0 = m * SVector::<f64, N>::from_fn(|i, _| p.kp * (p.q[i] - q[i]) - p.kd * qd[i]);
            let jbar = minv * j.transpose() * lambda;
            tau += t0 - j.transpose() * (jbar.transpose() * t0);
        }
        (array(&tau), min_eig)
    }
}

impl<D: TaskSpace<N, P>, const N: usize, const P: usize> Controller<N, P> for Osc<D, N, P> {
    fn name(&self) -> String {
        "osc".into()
    }

    /// The joint-space `des` is not used: the target is the task-space reference at the
    /// controller's own clock, which advances by `dt` a call.
    fn control(&mut self, q: &[f64; N], qd: &[f64; N], _des: &Desired<N>, dt: f64) -> [f64; N] {
        let target = self.reference.at(self.time);
        let (tau, min_eig) = self.torque(q, qd, &target);
        self.conditioning
            .see(min_eig, self.damping, self.time == 0.0);
        self.time += dt;
        tau
    }

    fn diagnostics(&self) -> Vec<(&'static str, f64)> {
        self.conditioning.diagnostics()
    }
}

/// Adaptive task-space control: the Slotine–Li law (Slotine and Li, "On the adaptive control of
/// robot manipulators", IJRR 6(3), 1987) with its reference velocity taken from the task
/// space through a damped pseudo-inverse J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹, as in its Cartesian form:
/// q̇_r = J⁺ (ẋ_d + Λ e) + (I − J⁺ J) k₀ (q₀ − q), q̈_r = J⁺ (ẍ_d + Λ ė − J̇ q̇),
/// s = q̇_r − q̇, τ = Y_sl(q, q̇, q̇_r, q̈_r) θ̂ + K_D s, θ̂' = Γ Y_slᵀ s. Adapting θ̂ from the
/// regressor, it learns a payload and leaves no steady Cartesian error. J̇ q̇ stands in for
/// J̇ q̇_r (equal once s = 0), and the derivative of J⁺ is left out of q̈_r.
pub struct AdaptiveTaskSpace<D, const N: usize, const P: usize> {
    /// The robot, with its frame Jacobians.
    pub robot: D,
    /// The controlled frame (an index of `Robot::frame_index`).
    pub frame: usize,
    /// The circle the frame tracks.
    pub reference: Circle,
    /// Λ of the task error, 1/s, position then orientation.
    pub lambda: [f64; 6],
    /// K_D of the term K_D s.
    pub k_d: [f64; N],
    /// The null-space posture, if any (its K_p is k₀).
    pub posture: Option<Posture<N>>,
    /// θ̂, Γ, projection and robust modifications.
    pub adaptation: Adaptation<P>,
    /// Damping λ of the pseudo-inverse.
    pub damping: f64,
    /// The conditioning of J Jᵀ seen so far.
    pub conditioning: Conditioning,
    time: f64,
}

impl<D: TaskSpace<N, P>, const N: usize, const P: usize> AdaptiveTaskSpace<D, N, P> {
    /// The law with gains Λ, K_D and Γ from the estimate θ̂ = `initial`, no posture and damping
    /// 1e-3.
    pub fn new(
        robot: D,
        frame: usize,
        reference: Circle,
        lambda: [f64; 6],
        k_d: [f64; N],
        gamma: [f64; P],
        initial: [f64; P],
    ) -> Self {
        AdaptiveTaskSpace {
            robot,
            frame,
            reference,
            lambda,
            k_d,
            posture: None,
            adaptation: Adaptation::new(gamma, initial),
            damping: 1e-3,
            conditioning: Conditioning::default(),
            time: 0.0,
        }
    }

    /// q̇_r, q̈_r and J J ᵀ's smallest eigenvalue at (q, q̇) for `target`.
    fn reference_motion(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        target: &TaskTarget,
    ) -> ([f64; N], [f64; N], f64) {
        let Some(FrameState { e, ed, j, bias }) =
            frame_state(&self.robot, self.frame, q, qd, target)
        else {
            return ([0.0; N], [0.0; N], 0.0);
        };
        let (inner, min_eig) = damped_inverse(&(j * j.transpose()), self.damping);
        let pinv = j.transpose() * inner;
        let xd_r = SVector::<f64, 6>::from_fn(|k, _| target.velocity[k] + self.lambda[k] * e[k]);
        let xdd_r = SVector::<f64, 6>::from_fn(|k, _| {
            target.acceleration[k] + self.lambda[k] * ed[k] - bias[k]
        });
        let mut v = pinv * xd_r;
        if let Some(p) = &self.posture {
            let z = SVector::<f64, N>::from_fn(|i, _| p.kp * (p.q[i] - q[i]));
            v += z - pinv * (j * z);
        }
        (array(&v), array(&(pinv * xdd_r)), min_eig)
    }
}

impl<D: TaskSpace<N, P>, const N: usize, const P: usize> Controller<N, P>
    for AdaptiveTaskSpace<D, N, P>
{
    fn name(&self) -> String {
        "adaptive-osc".into()
    }

    fn control(&mut self, q: &[f64; N], qd: &[f64; N], _des: &Desired<N>, dt: f64) -> [f64; N] {
        let target = self.reference.at(self.time);
        let (v, a, min_eig) = self.reference_motion(q, qd, &target);
        self.conditioning
            .see(min_eig, self.damping, self.time == 0.0);
        self.time += dt;
        let s: [f64; N] = std::array::from_fn(|i| v[i] - qd[i]);
        let zero = [0.0; N];
        let rows = self
            .adaptation
            .rows(&self.robot, Some((&v, &a)), q, qd, &zero);
        let ff: [f64; N] = self.adaptation.torque(&rows);
        self.adaptation.step(&rows, &s, dt, 1.0);
        std::array::from_fn(|i| ff[i] + self.k_d[i] * s[i])
    }

    fn estimate(&self) -> Option<Vec<f64>> {
        Some(self.adaptation.theta.clone())
    }

    fn diagnostics(&self) -> Vec<(&'static str, f64)> {
        self.conditioning.diagnostics()
    }
}
