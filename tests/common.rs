//! Shared helpers: seeded random states and physically valid parameters, relative comparison.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use symdyn::dynamics::params;

/// The AVX2 and the portable variants of the generated functions round fused multiply-adds
/// differently, and `symdyn::allow_avx2` switches between them for the whole process. A test
/// that compares two computations bit for bit holds [`same_variant`]; the one test that
/// switches holds [`switch_variants`], so neither sees the other's variant mid-way.
static VARIANT: std::sync::RwLock<()> = std::sync::RwLock::new(());

pub fn same_variant() -> std::sync::RwLockReadGuard<'static, ()> {
    VARIANT.read().unwrap_or_else(|e| e.into_inner())
}

pub fn switch_variants() -> std::sync::RwLockWriteGuard<'static, ()> {
    VARIANT.write().unwrap_or_else(|e| e.into_inner())
}

/// The description file a robot was generated from (`Robot::SOURCE`): the shipped robots live in
/// generated/robots, the macro-generated test robots in tests/robots.
pub fn description_file(source: &str) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    ["generated/robots", "tests/robots"]
        .map(|d| root.join(d).join(source))
        .into_iter()
        .find(|p| p.exists())
        .expect("the robot's description is in generated/robots or tests/robots")
}

pub fn rng(seed: u64) -> SmallRng {
    SmallRng::seed_from_u64(seed)
}

pub fn vector<const N: usize>(rng: &mut SmallRng, scale: f64) -> [f64; N] {
    std::array::from_fn(|_| rng.gen_range(-scale..scale))
}

/// A random rotation from a random unit quaternion.
fn rotation(rng: &mut SmallRng) -> [[f64; 3]; 3] {
    let q: [f64; 4] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    let [w, x, y, z] = q.map(|v| v / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// Random rigid-body parameters for every body: a solid box of random size, mass and pose.
pub fn physical_params<const P: usize>(rng: &mut SmallRng) -> [f64; P] {
    let mut theta = [0.0; P];
    for body in theta.chunks_mut(params::PER_BODY) {
        let m = rng.gen_range(0.2..3.0);
        let [a, b, c]: [f64; 3] = std::array::from_fn(|_| rng.gen_range(0.02..0.5));
        let d = [
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ];
        let r = rotation(rng);
        let ic: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum())
        });
        let com = vector::<3>(rng, 0.3);
        body.copy_from_slice(&params::from_com(m, com, ic));
    }
    theta
}

pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Asserts |a − b| ≤ tol · max(scale, 1e-300) entrywise, scale the largest |b| unless given.
#[track_caller]
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64, scale: Option<f64>) {
    assert_eq!(a.len(), b.len());
    let s = scale
        .unwrap_or_else(|| max_abs(b).max(max_abs(a)))
        .max(1e-300);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * s,
            "{what}[{i}]: {x} vs {y} (difference {:e}, allowed {:e})",
            (x - y).abs(),
            tol * s
        );
    }
}

/// Argument `k` of eight states `[q, q̇, q̈]` in the batched forms' layout: lane l is state l.
pub fn lanes_of<const N: usize>(states: &[[[f64; N]; 3]], k: usize) -> [[f64; 8]; N] {
    std::array::from_fn(|i| std::array::from_fn(|l| states[l][k][i]))
}

pub fn flat<const N: usize>(m: &[[f64; N]; N]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

/// Every scalar function of a generated robot: what the proofs per robot take.
pub trait Full<const N: usize, const P: usize>:
    Default
    + symdyn::RobotDynamics<N, P>
    + symdyn::InverseDynamicsDerivatives<N, P>
    + symdyn::ForwardDynamicsDerivatives<N, P>
    + symdyn::CombinedTerms<N, P>
    + symdyn::BaseRegressorSl<N, P>
    + symdyn::Friction<N, P>
    + symdyn::FrameJacobian<N, P>
{
}

impl<R, const N: usize, const P: usize> Full<N, P> for R where
    R: Default
        + symdyn::RobotDynamics<N, P>
        + symdyn::InverseDynamicsDerivatives<N, P>
        + symdyn::ForwardDynamicsDerivatives<N, P>
        + symdyn::CombinedTerms<N, P>
        + symdyn::BaseRegressorSl<N, P>
        + symdyn::Friction<N, P>
        + symdyn::FrameJacobian<N, P>
{
}
