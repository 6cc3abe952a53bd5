//! Generated dynamics against the numeric Newton–Euler / composite-rigid-body reference and
//! against the same derivation interpreted at run time (what the CLI does for a description
//! file), on the same seeded states: `cargo bench`. Quote ratios measured in one run.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use symdyn::dynamics::{reference, Dynamics, Interpreted};
use symdyn::robots::{Panda, Planar2r, Puma560};
use symdyn::Robot;

fn states<const N: usize>(count: usize) -> Vec<([f64; N], [f64; N], [f64; N])> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(42);
    let mut v = || std::array::from_fn(|_| rng.gen_range(-2.0..2.0));
    (0..count).map(|_| (v(), v(), v())).collect()
}

fn bench_robot<R: Robot<N, P>, const N: usize, const P: usize>(c: &mut Criterion) {
    let xs = states::<N>(64);
    let theta = R::NOMINAL_PARAMS;
    let mut g = c.benchmark_group(R::NAME);
    g.bench_function("inverse_dynamics/generated", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, qd, qdd)| {
                    black_box(R::inverse_dynamics(black_box(q), qd, qdd, &theta))[0]
                })
                .sum::<f64>()
        })
    });
    g.bench_function("inverse_dynamics/reference_rnea", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, qd, qdd)| {
                    black_box(reference::rnea(
                        R::BODIES,
                        R::GRAVITY,
                        black_box(q),
                        qd,
                        qdd,
                        &theta,
                    ))[0]
                })
                .sum::<f64>()
        })
    });
    g.bench_function("mass_matrix/generated", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, _, _)| black_box(R::mass_matrix(black_box(q), &theta))[0][0])
                .sum::<f64>()
        })
    });
    g.bench_function("mass_matrix/reference_crba", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, _, _)| black_box(reference::crba(R::BODIES, black_box(q), &theta))[0][0])
                .sum::<f64>()
        })
    });
    g.bench_function("coriolis_matrix/generated", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, qd, _)| black_box(R::coriolis_matrix(black_box(q), qd, &theta))[0][0])
                .sum::<f64>()
        })
    });
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generated/robots")
        .join(R::SOURCE);
    let interp = Interpreted::<N, P>::load(&path).expect("the shipped description loads");
    g.bench_function("inverse_dynamics/interpreted", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, qd, qdd)| {
                    black_box(Dynamics::inverse_dynamics(
                        &interp,
                        black_box(q),
                        qd,
                        qdd,
                        &theta,
                    ))[0]
                })
                .sum::<f64>()
        })
    });
    g.bench_function("mass_matrix/interpreted", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, _, _)| {
                    black_box(Dynamics::mass_matrix(&interp, black_box(q), &theta))[0][0]
                })
                .sum::<f64>()
        })
    });
    g.bench_function("regressor/generated", |b| {
        b.iter(|| {
            xs.iter()
                .map(|(q, qd, qdd)| black_box(R::regressor(black_box(q), qd, qdd))[0][0])
                .sum::<f64>()
        })
    });
    g.finish();
}

fn all(c: &mut Criterion) {
    bench_robot::<Planar2r, 2, 20>(c);
    bench_robot::<Puma560, 6, 60>(c);
    bench_robot::<Panda, 7, 70>(c);
}

criterion_group!(benches, all);
criterion_main!(benches);
