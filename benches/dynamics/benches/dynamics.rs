//! Every generated function of every shipped robot, beside the numeric Newton–Euler /
//! composite-rigid-body reference and the interpreted derivation, on the same 64 seeded states
//! per iteration: `cargo bench --manifest-path benches/dynamics/Cargo.toml [-- FILTER]`. Throughput is in states, so
//! criterion's elements/s read back as calls per second; quote ratios measured in one run.

use criterion::{
    black_box, criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput,
};
use rand::{Rng, SeedableRng};
use symdyn::dynamics::{reference, Interpreted};
use symdyn::prelude::*;

/// The scalar functions this bench times (the shipped robots have every one).
trait Timed<const N: usize, const P: usize>:
    Default
    + RobotDynamics<N, P>
    + InverseDynamicsDerivatives<N, P>
    + ForwardDynamicsDerivatives<N, P>
    + CombinedTerms<N, P>
{
}

impl<R, const N: usize, const P: usize> Timed<N, P> for R where
    R: Default
        + RobotDynamics<N, P>
        + InverseDynamicsDerivatives<N, P>
        + ForwardDynamicsDerivatives<N, P>
        + CombinedTerms<N, P>
{
}

const STATES: usize = 64;

type State<const N: usize> = ([f64; N], [f64; N], [f64; N]);

fn states<const N: usize>() -> Vec<State<N>> {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(42);
    let mut v = || std::array::from_fn(|_| rng.gen_range(-2.0..2.0));
    (0..STATES).map(|_| (v(), v(), v())).collect()
}

/// The states in batches of eight, structure of arrays.
#[cfg(feature = "x8")]
fn batches<const N: usize>(xs: &[State<N>]) -> Vec<[[[f64; 8]; N]; 3]> {
    xs.chunks_exact(8)
        .map(|c| {
            let soa = |k: usize| {
                std::array::from_fn(|i| std::array::from_fn(|l| [c[l].0, c[l].1, c[l].2][k][i]))
            };
            [soa(0), soa(1), soa(2)]
        })
        .collect()
}

type Group<'a> = BenchmarkGroup<'a, criterion::measurement::WallTime>;

/// Times `f` over every state. A reference to the whole result goes through `black_box`: were
/// one entry taken, the compiler would drop the code of the others, and were the value moved
/// in, each call would pay a copy of its output (a memcpy whose wide loads wait on the
/// function's scalar stores: it made the UR5's M 1.6x slower) that a caller keeping the result
/// where the function wrote it does not.
fn per_state<const N: usize, T>(
    g: &mut Group,
    name: &str,
    xs: &[State<N>],
    f: impl Fn(&State<N>) -> T,
) {
    g.bench_function(name, |b| {
        b.iter(|| {
            for x in xs {
                let r = f(black_box(x));
                black_box(&r);
            }
        })
    });
}

#[cfg(feature = "x8")]
fn per_batch<const N: usize, T>(
    g: &mut Group,
    name: &str,
    xs: &[[[[f64; 8]; N]; 3]],
    f: impl Fn(&[[[f64; 8]; N]; 3]) -> T,
) {
    g.bench_function(name, |b| {
        b.iter(|| {
            for x in xs {
                let r = f(black_box(x));
                black_box(&r);
            }
        })
    });
}

fn generated<R: Timed<N, P>, const N: usize, const P: usize>(
    g: &mut Group,
    xs: &[State<N>],
    t: &[f64; P],
) {
    let r = R::default();
    per_state(g, "inverse_dynamics/generated", xs, |(q, qd, qdd)| {
        r.inverse_dynamics(q, qd, qdd, t)
    });
    per_state(g, "mass_matrix/generated", xs, |(q, _, _)| {
        r.mass_matrix(q, t)
    });
    per_state(g, "coriolis_matrix/generated", xs, |(q, qd, _)| {
        r.coriolis_matrix(q, qd, t)
    });
    per_state(g, "gravity/generated", xs, |(q, _, _)| r.gravity(q, t));
    per_state(g, "regressor/generated", xs, |(q, qd, qdd)| {
        r.regressor(q, qd, qdd)
    });
    per_state(g, "regressor_sl/generated", xs, |(q, qd, a)| {
        r.regressor_sl(q, qd, qd, a)
    });
    per_state(g, "forward_dynamics/generated", xs, |(q, qd, tau)| {
        r.forward_dynamics(q, qd, tau, t)
    });
    per_state(g, "all_terms/generated", xs, |(q, qd, qdd)| {
        r.all_terms(q, qd, qdd, t)
    });
    per_state(
        g,
        "inverse_dynamics_derivatives/generated",
        xs,
        |(q, qd, qdd)| r.inverse_dynamics_derivatives(q, qd, qdd, t),
    );
    per_state(
        g,
        "forward_dynamics_derivatives/generated",
        xs,
        |(q, qd, tau)| r.forward_dynamics_derivatives(q, qd, tau, t),
    );
}

#[cfg(feature = "x8")]
fn batched<R: Timed<N, P> + Batched<N, P>, const N: usize, const P: usize>(
    g: &mut Group,
    xs: &[State<N>],
    t: &[f64; P],
) {
    let r = R::default();
    let bs = batches(xs);
    per_batch(g, "inverse_dynamics/x8", &bs, |[q, qd, qdd]| {
        r.inverse_dynamics_x8(q, qd, qdd, t)
    });
    per_batch(g, "mass_matrix/x8", &bs, |[q, _, _]| r.mass_matrix_x8(q, t));
    per_batch(g, "gravity/x8", &bs, |[q, _, _]| r.gravity_x8(q, t));
    per_batch(g, "regressor/x8", &bs, |[q, qd, qdd]| {
        r.regressor_x8(q, qd, qdd)
    });
    per_batch(g, "forward_dynamics/x8", &bs, |[q, qd, tau]| {
        r.forward_dynamics_x8(q, qd, tau, t)
    });
}

fn baselines<R: Timed<N, P>, const N: usize, const P: usize>(
    g: &mut Group,
    xs: &[State<N>],
    t: &[f64; P],
) {
    let r = R::default();
    per_state(g, "inverse_dynamics/reference_rnea", xs, |(q, qd, qdd)| {
        reference::rnea(r.bodies(), r.gravity_vector(), q, qd, qdd, t)
    });
    per_state(g, "mass_matrix/reference_crba", xs, |(q, _, _)| {
        reference::crba(r.bodies(), q, t)
    });
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generated/robots")
        .join(r.source());
    if let Ok(interp) = Interpreted::<N, P>::load(&path) {
        per_state(g, "inverse_dynamics/interpreted", xs, |(q, qd, qdd)| {
            interp.inverse_dynamics(q, qd, qdd, t)
        });
        per_state(g, "mass_matrix/interpreted", xs, |(q, _, _)| {
            interp.mass_matrix(q, t)
        });
    }
}

#[cfg(feature = "x8")]
fn bench_robot<R: Timed<N, P> + Batched<N, P>, const N: usize, const P: usize>(c: &mut Criterion) {
    let r = R::default();
    let xs = states::<N>();
    let theta = r.nominal_params();
    let mut g = c.benchmark_group(r.name());
    g.throughput(Throughput::Elements(STATES as u64));
    generated::<R, N, P>(&mut g, &xs, &theta);
    batched::<R, N, P>(&mut g, &xs, &theta);
    baselines::<R, N, P>(&mut g, &xs, &theta);
    g.finish();
}

/// Without the batched forms (feature `x8`), the scalar functions and the baselines.
#[cfg(not(feature = "x8"))]
fn bench_robot<R: Timed<N, P>, const N: usize, const P: usize>(c: &mut Criterion) {
    let r = R::default();
    let xs = states::<N>();
    let theta = r.nominal_params();
    let mut g = c.benchmark_group(r.name());
    g.throughput(Throughput::Elements(STATES as u64));
    generated::<R, N, P>(&mut g, &xs, &theta);
    baselines::<R, N, P>(&mut g, &xs, &theta);
    g.finish();
}

fn all(c: &mut Criterion) {
    macro_rules! each {
        ($module:ident, $ty:ty, $n:literal, $p:literal) => {
            bench_robot::<$ty, $n, $p>(c);
        };
    }
    symdyn_shipped::for_each_robot!(each);
}

criterion_group!(benches, all);
criterion_main!(benches);
