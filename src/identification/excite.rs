//! Exciting trajectories: a finite Fourier series per joint whose coefficients minimise the
//! condition number of the stacked observation matrix, inside the joint limits, and the
//! simulated measurements of running it.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use super::{estimate, Layout, Sample};
use crate::dynamics::Dynamics;
use crate::simulation::gaussian;
use crate::JointKind;

/// Bounds used where the description gives none: revolute ±π rad, 2 rad/s, 8 rad/s²;
/// prismatic ±0.5 m, 0.5 m/s, 2 m/s².
const DEFAULT_REVOLUTE: [f64; 3] = [std::f64::consts::PI, 2.0, 8.0];
const DEFAULT_PRISMATIC: [f64; 3] = [0.5, 0.5, 2.0];

/// The share of each limit a trajectory may use.
const MARGIN: f64 = 0.9;

/// `q_i(t) = q0_i + Σ_l a_il sin(l ω t) + b_il cos(l ω t)`, ω = 2π · base frequency: periodic,
/// so that it can be repeated and averaged, with analytic q̇ and q̈.
#[derive(Clone, Debug, Serialize)]
pub struct Fourier<const N: usize> {
    /// f, Hz: the trajectory repeats every 1 / f.
    pub base_frequency: f64,
    #[serde(skip)]
    /// The centre of each joint's motion.
    pub q0: [f64; N],
    /// `a[l][i]`, `b[l][i]`: harmonic l + 1 of joint i.
    #[serde(skip)]
    pub a: Vec<[f64; N]>,
    #[serde(skip)]
    /// The cosine coefficients, as `a`.
    pub b: Vec<[f64; N]>,
}

impl<const N: usize> Fourier<N> {
    /// Harmonics per joint.
    pub fn harmonics(&self) -> usize {
        self.a.len()
    }

    /// The period 1 / f, s.
    pub fn period(&self) -> f64 {
        1.0 / self.base_frequency
    }

    /// (q, q̇, q̈) at time t.
    pub fn state(&self, t: f64) -> Sample<N> {
        let w = 2.0 * std::f64::consts::PI * self.base_frequency;
        let (mut q, mut qd, mut qdd) = (self.q0, [0.0; N], [0.0; N]);
        for l in 0..self.harmonics() {
            let wl = w * (l + 1) as f64;
            let (s, c) = (wl * t).sin_cos();
            for i in 0..N {
                let (a, b) = (self.a[l][i], self.b[l][i]);
                q[i] += a * s + b * c;
                qd[i] += wl * (a * c - b * s);
                qdd[i] -= wl * wl * (a * s + b * c);
            }
        }
        (q, qd, qdd)
    }

    /// `count` states evenly over one period.
    pub fn states(&self, count: usize) -> Vec<Sample<N>> {
        (0..count)
            .map(|k| self.state(k as f64 * self.period() / count as f64))
            .collect()
    }
}

/// The position range, velocity and acceleration bounds of each joint.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    /// Lowest position.
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest speed.
    pub velocity: f64,
    /// Largest acceleration.
    pub acceleration: f64,
}

/// Each joint's bounds from the description, defaults where it gives none.
pub fn bounds<D: Dynamics<N, P>, const N: usize, const P: usize>(robot: &D) -> [Bounds; N] {
    let limits = robot.limits();
    std::array::from_fn(|i| {
        let prismatic = robot
            .bodies()
            .iter()
            .find(|b| b.coordinate == i && !b.is_mimic())
            .is_some_and(|b| b.kind == JointKind::Prismatic);
        let d = if prismatic {
            DEFAULT_PRISMATIC
        } else {
            DEFAULT_REVOLUTE
        };
        let l = limits[i];
        let (lower, upper) = if l.lower.is_finite() && l.upper.is_finite() {
            (l.lower, l.upper)
        } else {
            (-d[0], d[0])
        };
        let finite_or = |x: f64, default: f64| if x.is_finite() { x } else { default };
        Bounds {
            lower,
            upper,
            velocity: finite_or(l.velocity, d[1]),
            acceleration: finite_or(l.acceleration, d[2]),
        }
    })
}

/// Scales each joint's harmonics down until its position, velocity and acceleration stay
/// within `MARGIN` of the bounds at `count` points of the period (exactly feasible there).
fn make_feasible<const N: usize>(f: &mut Fourier<N>, bounds: &[Bounds; N], count: usize) {
    let states = f.states(count);
    for i in 0..N {
        let half = 0.5 * (bounds[i].upper - bounds[i].lower);
        let mut worst: f64 = 0.0;
        for (q, qd, qdd) in &states {
            worst = worst
                .max((q[i] - f.q0[i]).abs() / (MARGIN * half))
                .max(qd[i].abs() / (MARGIN * bounds[i].velocity))
                .max(qdd[i].abs() / (MARGIN * bounds[i].acceleration));
        }
        if worst > 1.0 {
            for l in 0..f.harmonics() {
                f.a[l][i] /= worst;
                f.b[l][i] /= worst;
            }
        }
    }
}

/// How the search went.
#[derive(Clone, Debug, Serialize)]
pub struct Excitation {
    /// The condition number of the stacked regressor reached.
    pub condition_number: f64,
    /// Harmonics per joint.
    pub harmonics: usize,
    /// The base frequency, Hz.
    pub base_frequency: f64,
    /// Condition numbers evaluated by the search.
    pub evaluations: usize,
}

/// The feasible Fourier trajectory with the smallest condition number a (1+1) evolution
/// strategy finds in `iterations` steps from a seeded start (step size by the 1/5 rule).
/// The condition number is that of `layout`'s observation matrix at `points` states of one
/// period.
#[allow(clippy::too_many_arguments)]
pub fn optimise<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    layout: &Layout,
    harmonics: usize,
    base_frequency: f64,
    points: usize,
    iterations: usize,
    seed: u64,
) -> (Fourier<N>, Excitation) {
    let bounds = bounds(robot);
    let mut rng = SmallRng::seed_from_u64(seed);
    let dim = 2 * harmonics * N;
    let unpack = |z: &[f64]| -> Fourier<N> {
        let joint_scale = |i: usize| 0.5 * (bounds[i].upper - bounds[i].lower);
        let coeff = |k: usize, l: usize, i: usize| {
            z[(k * harmonics + l) * N + i] * joint_scale(i) / harmonics as f64
        };
        let mut f = Fourier {
            base_frequency,
            q0: std::array::from_fn(|i| 0.5 * (bounds[i].upper + bounds[i].lower)),
            a: (0..harmonics)
                .map(|l| std::array::from_fn(|i| coeff(0, l, i)))
                .collect(),
            b: (0..harmonics)
                .map(|l| std::array::from_fn(|i| coeff(1, l, i)))
                .collect(),
        };
        make_feasible(&mut f, &bounds, points);
        f
    };
    let cost = |z: &[f64]| -> f64 {
        let f = unpack(z);
        estimate::condition_number(&layout.stack(robot, &f.states(points)))
    };
    let mut z: Vec<f64> = (0..dim).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut best = cost(&z);
    let mut step = 0.3;
    for _ in 0..iterations {
        let trial: Vec<f64> = z.iter().map(|x| x + step * gaussian(&mut rng)).collect();
        let c = cost(&trial);
        if c < best {
            (z, best) = (trial, c);
            step *= 1.5;
        } else {
            step *= 1.5f64.powf(-0.25);
        }
        step = step.clamp(1e-4, 2.0);
    }
    let f = unpack(&z);
    let e = Excitation {
        condition_number: best,
        harmonics,
        base_frequency,
        evaluations: iterations + 1,
    };
    (f, e)
}

/// `count` seeded states in q ∈ [−π, π], q̇ ∈ [−2, 2], q̈ ∈ [−4, 4].
pub fn random_states<const N: usize>(count: usize, seed: u64) -> Vec<Sample<N>> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut v = |s: f64| -> [f64; N] { std::array::from_fn(|_| rng.gen_range(-s..s)) };
    (0..count)
        .map(|_| (v(std::f64::consts::PI), v(2.0), v(4.0)))
        .collect()
}

/// Simulated measurements of running `f` for `periods` periods at `rate` Hz on the robot
/// with parameters θ and friction φ (exact Coulomb sign): (t, states, τ), with seeded
/// Gaussian noise of standard deviation `noise_q` on q and `noise_tau` on τ.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn measure<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    f: &Fourier<N>,
    theta: &[f64; P],
    phi: &[f64],
    rate: f64,
    periods: f64,
    noise: (f64, f64),
    seed: u64,
) -> (Vec<f64>, Vec<Sample<N>>, Vec<[f64; N]>, Vec<[f64; N]>) {
    let count = (periods * f.period() * rate).round() as usize;
    let mut rng = SmallRng::seed_from_u64(seed);
    let t: Vec<f64> = (0..count).map(|k| k as f64 / rate).collect();
    let states: Vec<Sample<N>> = t.iter().map(|&tk| f.state(tk)).collect();
    let mut q_meas = Vec::with_capacity(count);
    let mut tau_meas = Vec::with_capacity(count);
    for (q, qd, qdd) in &states {
        let tau = robot.inverse_dynamics(q, qd, qdd, theta);
        let tf = robot.friction_torque(qd, qdd, phi);
        q_meas.push(std::array::from_fn(|i| q[i] + noise.0 * gaussian(&mut rng)));
        tau_meas.push(std::array::from_fn(|i| {
            tau[i] + tf[i] + noise.1 * gaussian(&mut rng)
        }));
    }
    (t, states, q_meas, tau_meas)
}
