//! The plant: forward dynamics q̈ = M⁻¹(τ − C q̇ − g) from the generated functions with the true
//! parameters, fixed-step RK4 or explicit Euler, payload events, divergence detection.
//!
//! The controller runs once per step and its torque is held over the step (zero-order hold).

pub mod floating;
mod metrics;
pub mod orbit;
mod run;
mod scenario;
pub mod sweep;
mod task;
mod trajectory;

pub use metrics::{metrics, Metrics, SETTLING_BAND};
#[cfg(feature = "interpreted")]
pub use run::{load_description, unsupported_size};
pub use run::{resolve_robot, run_scenario, Outcome, RobotSource};
pub use scenario::{
    ActcCraigSpec, ActcSpec, BoundsSpec, ControllerKind, ControllersSpec, CtcSpec, FrictionSpec,
    Gain, InitialSpec, PayloadSpec, PlantSpec, ProjectionSpec, ReportSpec, Scenario, SlotineLiSpec,
};
pub use task::{AdaptiveSpec, OscSpec, TaskMetrics, TaskSpec, POSITION_BAND_MM};
pub use trajectory::{desired, JointTrajectory, Sinusoid};

use nalgebra::SMatrix;

use crate::control::{Controller, Desired};
use crate::dynamics::params;
use crate::dynamics::Dynamics;
use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
/// The fixed-step integrator of the plant.
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta, the torque held over the step.
    Rk4,
    /// Explicit Euler (the paper's).
    Euler,
}

/// A point mass attached at a named frame from `time` on.
#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    /// When the mass is attached, s.
    pub time: f64,
    /// The mass, kg.
    pub mass: f64,
    /// The frame it is attached at (an index of `Robot::frame_index`).
    pub frame: usize,
}

/// Joint friction and armature acting in the plant: τ_f = fv q̇ + fc tanh(q̇ / ε) + fo, and
/// the armature ia added to M's diagonal. The Coulomb step is smoothed over ε (rad/s or m/s)
/// so that the fixed-step integrators stay accurate through velocity reversals; the
/// identification's regressor keeps the exact sign.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantFriction {
    /// `[fv, fc, fo, ia]` per joint.
    pub phi: Vec<f64>,
    /// ε of the Coulomb term's tanh, rad/s or m/s.
    pub smoothing: f64,
}

impl PlantFriction {
    fn torque<const N: usize>(&self, qd: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| {
            let p = &self.phi[4 * i..4 * i + 4];
            p[0] * qd[i] + p[1] * (qd[i] / self.smoothing).tanh() + p[2]
        })
    }
}

/// What the controller sees and what the motors give, all seeded: Gaussian noise on the
/// measured q and q̇, encoder quantisation of q, torque saturation and a one-step delay.
/// The default is the ideal plant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Realism {
    /// Standard deviations of the measurement noise on q (rad or m) and q̇ (rad/s or m/s).
    pub noise_q: f64,
    /// Standard deviation of the noise on q̇.
    pub noise_qd: f64,
    /// Encoder resolution: measured q is rounded to a multiple of it (0: none).
    pub resolution: f64,
    /// Per-joint torque limits (|τ| is clipped to them); empty: none.
    pub effort: Vec<f64>,
    /// Steps between a torque's computation and its application (0 or more).
    pub delay: usize,
    /// Seed of the noise.
    pub seed: u64,
}

impl Realism {
    fn measure<const N: usize>(
        &self,
        rng: &mut rand::rngs::SmallRng,
        (q, qd): &([f64; N], [f64; N]),
    ) -> ([f64; N], [f64; N]) {
        let mut noisy = |x: f64, sigma: f64| {
            if sigma > 0.0 {
                x + sigma * gaussian(rng)
            } else {
                x
            }
        };
        let mut mq: [f64; N] = std::array::from_fn(|i| noisy(q[i], self.noise_q));
        let mqd: [f64; N] = std::array::from_fn(|i| noisy(qd[i], self.noise_qd));
        if self.resolution > 0.0 {
            mq = mq.map(|x| (x / self.resolution).round() * self.resolution);
        }
        (mq, mqd)
    }

    fn saturate<const N: usize>(&self, tau: [f64; N]) -> [f64; N] {
        if self.effort.is_empty() {
            return tau;
        }
        std::array::from_fn(|i| tau[i].clamp(-self.effort[i], self.effort[i]))
    }
}

/// A standard normal sample (Box–Muller).
pub(crate) fn gaussian(rng: &mut rand::rngs::SmallRng) -> f64 {
    use rand::Rng;
    let u: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
    let v: f64 = rng.gen_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Everything about a run except the controller.
#[derive(Clone, Debug)]
pub struct Setup<const N: usize> {
    /// Simulated time, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// The plant's integrator.
    pub integrator: Integrator,
    /// The desired motion of each joint.
    pub trajectory: [JointTrajectory; N],
    /// Masses attached during the run.
    pub payloads: Vec<Payload>,
    /// Initial (q, q̇); `None` starts on the desired trajectory.
    pub initial: Option<([f64; N], [f64; N])>,
    /// |q| and |q̇| beyond these stop the run as diverged.
    pub max_position: f64,
    /// See `max_position`.
    pub max_velocity: f64,
    /// The frame whose path is recorded (end effector).
    pub tool_frame: Option<usize>,
    /// Friction in the plant (`None`: the rigid bodies alone).
    pub friction: Option<PlantFriction>,
    /// Sensors and actuators (default: ideal).
    pub realism: Realism,
}

impl<const N: usize> Setup<N> {
    /// The initial (q, q̇): `initial`, or the trajectory's at t = 0.
    pub fn start(&self) -> ([f64; N], [f64; N]) {
        let d0 = desired(&self.trajectory, 0.0);
        self.initial.unwrap_or((d0.q, d0.qd))
    }
}

/// The recorded time series, one row per step (steps + 1 rows).
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Time, s.
    pub t: Vec<f64>,
    /// Desired q.
    pub q_des: Vec<Vec<f64>>,
    /// q of the plant.
    pub q: Vec<Vec<f64>>,
    /// q̇ of the plant.
    pub qd: Vec<Vec<f64>>,
    /// The applied torque.
    pub tau: Vec<Vec<f64>>,
    /// The adaptive estimate (empty for fixed-model controllers).
    pub theta_hat: Vec<Vec<f64>>,
    /// Desired position of the tool point, world frame.
    pub tool_des: Vec<[f64; 3]>,
    /// Position of the tool point, world frame.
    pub tool: Vec<[f64; 3]>,
    /// World positions of every body origin and then the tool, for drawing the arm.
    pub skeleton: Vec<Vec<[f64; 3]>>,
}

impl Series {
    /// The tracking error q_d − q at row `k`.
    pub fn error(&self, k: usize) -> Vec<f64> {
        self.q_des[k]
            .iter()
            .zip(&self.q[k])
            .map(|(d, q)| d - q)
            .collect()
    }
}

/// Where and why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Simulated time of the first bad step, s.
    pub time: f64,
    /// What went bad.
    pub what: String,
}

#[derive(Clone, Debug)]
/// One controller's simulated run: what it recorded and where it stopped.
pub struct Run {
    /// The robot's name.
    pub robot: String,
    /// The controller's name.
    pub controller: String,
    /// The joint of each coordinate.
    pub joint_names: Vec<String>,
    /// The name of each adapted parameter (θ's or β's).
    pub param_names: Vec<String>,
    /// Parent of each body (`None`: the root), and the body carrying the tool point.
    pub parents: Vec<Option<usize>>,
    /// See `parents`.
    pub tool_body: Option<usize>,
    /// Whether each joint is prismatic (metres and newtons) rather than revolute.
    pub prismatic: Vec<bool>,
    /// The recorded series.
    pub series: Series,
    /// The plant's parameters with the payload, in the estimate's form.
    pub params_true: Vec<f64>,
    /// Where and why the run stopped early, if it did.
    pub diverged: Option<Divergence>,
}

impl Run {
    /// The run as a `Result`: `Err` with the divergence message if it diverged.
    pub fn check(&self) -> Result<()> {
        match &self.diverged {
            None => Ok(()),
            Some(d) => Err(Error::Diverged {
                robot: self.robot.clone(),
                controller: self.controller.clone(),
                time: d.time,
                what: d.what.clone(),
            }),
        }
    }
}

/// q̈ = M⁻¹(τ − (C q̇ + g)), the bias computed as inverse dynamics at q̈ = 0.
pub fn forward_dynamics<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    q: &[f64; N],
    qd: &[f64; N],
    tau: &[f64; N],
    theta: &[f64; P],
) -> Option<[f64; N]> {
    forward_dynamics_with_friction(robot, q, qd, tau, theta, None)
}

/// q̈ = (M + diag ia)⁻¹(τ − C q̇ − g − τ_f) with the plant's friction, if any.
pub fn forward_dynamics_with_friction<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    q: &[f64; N],
    qd: &[f64; N],
    tau: &[f64; N],
    theta: &[f64; P],
    friction: Option<&PlantFriction>,
) -> Option<[f64; N]> {
    let bias = robot.inverse_dynamics(q, qd, &[0.0; N], theta);
    let mut m = robot.mass_matrix(q, theta);
    let mut tf = [0.0; N];
    if let Some(f) = friction {
        tf = f.torque(qd);
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += f.phi[4 * i + 3];
        }
    }
    let m = SMatrix::<f64, N, N>::from_fn(|i, j| m[i][j]);
    let rhs = SMatrix::<f64, N, 1>::from_fn(|i, _| tau[i] - bias[i] - tf[i]);
    let sol = m.cholesky()?.solve(&rhs);
    Some(std::array::from_fn(|i| sol[i]))
}

/// Why the plant's M(q) has no Cholesky factor, for the divergence message: a joint that moves
/// no mass or inertia (a massless end of the chain) is the usual cause, and is named.
fn singular_mass_matrix<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    q: &[f64; N],
    theta: &[f64; P],
) -> String {
    let m = robot.mass_matrix(q, theta);
    let largest = (0..N).map(|i| m[i][i].abs()).fold(0.0, f64::max);
    match (0..N).find(|&i| !(m[i][i] > 1e-12 * largest.max(f64::MIN_POSITIVE))) {
        Some(i) => format!(
            "the mass matrix is singular: joint {} moves no mass or inertia (M[{i}][{i}] = {:e}); \
             give the bodies it carries a mass and an inertia",
            robot.joint_names()[i],
            m[i][i]
        ),
        None => "the mass matrix is not positive definite".into(),
    }
}

type State<const N: usize> = ([f64; N], [f64; N]);

fn axpy<const N: usize>(x: &[f64; N], a: f64, y: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| x[i] + a * y[i])
}

/// One step of the plant with the torque held constant.
pub fn step<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    integrator: Integrator,
    (q, qd): State<N>,
    tau: &[f64; N],
    theta: &[f64; P],
    dt: f64,
    friction: Option<&PlantFriction>,
) -> Option<State<N>> {
    let f = |q: &[f64; N], qd: &[f64; N]| {
        forward_dynamics_with_friction(robot, q, qd, tau, theta, friction).map(|a| (*qd, a))
    };
    match integrator {
        Integrator::Euler => {
            let (v, a) = f(&q, &qd)?;
            Some((axpy(&q, dt, &v), axpy(&qd, dt, &a)))
        }
        Integrator::Rk4 => {
            let (k1q, k1v) = f(&q, &qd)?;
            let (k2q, k2v) = f(&axpy(&q, dt / 2.0, &k1q), &axpy(&qd, dt / 2.0, &k1v))?;
            let (k3q, k3v) = f(&axpy(&q, dt / 2.0, &k2q), &axpy(&qd, dt / 2.0, &k2v))?;
            let (k4q, k4v) = f(&axpy(&q, dt, &k3q), &axpy(&qd, dt, &k3v))?;
            let comb = |x: &[f64; N],
                        a: &[f64; N],
                        b: &[f64; N],
                        c: &[f64; N],
                        d: &[f64; N]|
             -> [f64; N] {
                std::array::from_fn(|i| x[i] + dt / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]))
            };
            Some((
                comb(&q, &k1q, &k2q, &k3q, &k4q),
                comb(&qd, &k1v, &k2v, &k3v, &k4v),
            ))
        }
    }
}

/// The true parameters at time `t`: nominal plus every payload attached by then.
pub fn true_params<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    payloads: &[Payload],
    t: f64,
    dt: f64,
) -> [f64; P] {
    let mut theta = robot.nominal_params();
    for p in payloads.iter().filter(|p| p.time <= t + 1e-9 * dt) {
        let f = &robot.frames()[p.frame];
        // A payload on a frame of the fixed root moves nothing and changes no parameter.
        if let Some(b) = f.body {
            params::add_point_mass(
                &mut theta[b * params::PER_BODY..(b + 1) * params::PER_BODY],
                p.mass,
                f.offset.translation,
            );
        }
    }
    theta
}

fn tool_position<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    q: &[f64; N],
    frame: Option<usize>,
) -> [f64; 3] {
    match frame.and_then(|f| robot.frame_pose(q, f)) {
        Some(p) => p.translation,
        None => robot
            .body_poses(q)
            .last()
            .map_or([0.0; 3], |p| p.translation),
    }
}

/// The motors: each command is applied `delay` steps after it was computed (zero torque
/// before the first), clipped to the effort limits.
#[derive(Default)]
struct Actuators<const N: usize> {
    pending: std::collections::VecDeque<[f64; N]>,
}

impl<const N: usize> Actuators<N> {
    fn apply(&mut self, command: [f64; N], realism: &Realism) -> [f64; N] {
        self.pending.push_back(command);
        let tau = if self.pending.len() > realism.delay {
            self.pending.pop_front().expect("non-empty")
        } else {
            [0.0; N]
        };
        realism.saturate(tau)
    }
}

impl Series {
    /// Appends the step at time `t`: the desired and actual state, the torque applied, the
    /// estimate and the tool point and skeleton for drawing.
    #[allow(clippy::too_many_arguments)]
    fn record<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &mut self,
        robot: &D,
        tool_frame: Option<usize>,
        t: f64,
        des: &Desired<N>,
        state: &State<N>,
        tau: &[f64; N],
        estimate: Option<Vec<f64>>,
    ) {
        self.t.push(t);
        self.q_des.push(des.q.to_vec());
        self.q.push(state.0.to_vec());
        self.qd.push(state.1.to_vec());
        self.tau.push(tau.to_vec());
        if let Some(e) = estimate {
            self.theta_hat.push(e);
        }
        self.tool_des.push(tool_position(robot, &des.q, tool_frame));
        let tool = tool_position(robot, &state.0, tool_frame);
        self.tool.push(tool);
        let mut skeleton: Vec<[f64; 3]> = robot
            .body_poses(&state.0)
            .iter()
            .map(|p| p.translation)
            .collect();
        skeleton.push(tool);
        self.skeleton.push(skeleton);
    }
}

/// Why `state` ends the run, if it does: a non-finite value, or |q| or |q̇| beyond the bounds.
fn out_of_bounds<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    setup: &Setup<N>,
    state: &State<N>,
) -> Option<String> {
    (0..N).find_map(|i| {
        let (q, v) = (state.0[i], state.1[i]);
        if !q.is_finite() || q.abs() > setup.max_position {
            Some(format!(
                "position of joint {} is {q:.6e}, beyond ±{}",
                robot.joint_names()[i],
                setup.max_position
            ))
        } else if !v.is_finite() || v.abs() > setup.max_velocity {
            Some(format!(
                "velocity of joint {} is {v:.6e}, beyond ±{}",
                robot.joint_names()[i],
                setup.max_velocity
            ))
        } else {
            None
        }
    })
}

/// How many payloads are attached at time `t`.
fn attached_at(payloads: &[Payload], t: f64, dt: f64) -> usize {
    payloads.iter().filter(|p| p.time <= t + 1e-9 * dt).count()
}

/// Runs `controller` on the plant for the whole setup. A non-finite value or a state beyond
/// the bounds stops the run; the returned [`Run`] then carries the divergence.
pub fn simulate<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    setup: &Setup<N>,
    controller: &mut dyn Controller<N, P>,
    mut progress: impl FnMut(usize, usize),
) -> Run {
    let steps = (setup.duration / setup.dt).round() as usize;
    let dt = setup.dt;
    let mut state = setup.start();
    let mut series = Series::default();
    let mut diverged = None;
    let mut theta = robot.nominal_params();
    let mut attached = usize::MAX;
    let mut rng = <rand::rngs::SmallRng as rand::SeedableRng>::seed_from_u64(setup.realism.seed);
    let mut motors = Actuators::default();
    for k in 0..=steps {
        let t = k as f64 * dt;
        // q and q̇ are continuous across a payload event; only the parameters jump.
        let now = attached_at(&setup.payloads, t, dt);
        if now != attached {
            theta = true_params(robot, &setup.payloads, t, dt);
            attached = now;
        }
        let des = desired(&setup.trajectory, t);
        let estimate = controller.estimate();
        let (mq, mqd) = setup.realism.measure(&mut rng, &state);
        let tau = motors.apply(controller.control(&mq, &mqd, &des, dt), &setup.realism);
        series.record(robot, setup.tool_frame, t, &des, &state, &tau, estimate);
        if k % 256 == 0 {
            progress(k, steps);
        }
        if let Some(i) = tau.iter().position(|x| !x.is_finite()) {
            diverged = Some(Divergence {
                time: t,
                what: format!("torque of joint {} is {}", robot.joint_names()[i], tau[i]),
            });
            break;
        }
        if k == steps {
            break;
        }
        let friction = setup.friction.as_ref();
        let Some(next) = step(robot, setup.integrator, state, &tau, &theta, dt, friction) else {
            diverged = Some(Divergence {
                time: t,
                what: singular_mass_matrix(robot, &state.0, &theta),
            });
            break;
        };
        state = next;
        if let Some(what) = out_of_bounds(robot, setup, &state) {
            diverged = Some(Divergence { time: t + dt, what });
            break;
        }
    }
    progress(steps, steps);
    finished_run(robot, setup, &*controller, series, &theta, diverged)
}

/// The [`Run`] of a finished (or stopped) simulation: the robot's names and tree, the series
/// and the plant's parameters at the end.
fn finished_run<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    setup: &Setup<N>,
    controller: &dyn Controller<N, P>,
    series: Series,
    theta: &[f64; P],
    diverged: Option<Divergence>,
) -> Run {
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    Run {
        robot: robot.name().into(),
        controller: controller.name(),
        joint_names: names(robot.joint_names()),
        param_names: if controller.adapts_base() {
            names(robot.base_param_names())
        } else {
            names(robot.param_names())
        },
        parents: robot.bodies().iter().map(|b| b.parent).collect(),
        prismatic: robot
            .bodies()
            .iter()
            .map(|b| b.kind == crate::JointKind::Prismatic)
            .collect(),
        tool_body: match setup.tool_frame {
            Some(f) => robot.frames()[f].body,
            None => robot.bodies().len().checked_sub(1),
        },
        series,
        params_true: if controller.adapts_base() {
            robot.base_params(theta).as_ref().to_vec()
        } else {
            theta.to_vec()
        },
        diverged,
    }
}
