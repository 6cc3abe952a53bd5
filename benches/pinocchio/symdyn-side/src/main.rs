//! Times symdyn's generated functions as bench.cpp times Pinocchio's: the minimum over 30
//! repetitions of the mean ns per call over 1000 seeded states. One JSON object per line.

use std::hint::black_box;
use std::time::Instant;

use symdyn::prelude::*;

#[allow(dead_code)] // ROBOT_NAMES
mod robots {
    include!(concat!(env!("OUT_DIR"), "/robots.rs"));
}

const S: usize = 1000;

/// `SYMDYN_SIDE_ONLY=robot:function` times only that one, 3000 times over, for a profiler
/// (`perf record -e cpu-clock`) to see it alone; the README's speed section shows how.
fn only() -> Option<String> {
    std::env::var("SYMDYN_SIDE_ONLY").ok()
}

fn repetitions() -> usize {
    if only().is_some() {
        3000
    } else {
        30
    }
}

/// A reference to the whole result goes through `black_box`: were one entry taken, the
/// compiler would drop the code of the others.
fn time_ns<T>(mut f: impl FnMut(usize) -> T) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repetitions() {
        let t0 = Instant::now();
        for k in 0..S {
            // A reference, not the value: moving the result into `black_box` copied it, a
            // memcpy whose wide loads wait on the function's scalar stores (the UR5's M took
            // 73 ns with it, 46 without). A caller that keeps the result where the function
            // wrote it does not pay that, nor does Pinocchio writing into its `Data`.
            let r = f(black_box(k));
            black_box(&r);
        }
        best = best.min(t0.elapsed().as_nanos() as f64 / S as f64);
    }
    best
}

#[path = "../../../common/states.rs"]
mod common;

fn states<const N: usize>(seed: u64) -> Vec<[f64; N]> {
    common::states(seed, S)
}

fn bench<R, const N: usize, const P: usize>()
where
    R: Default
        + RobotDynamics<N, P>
        + InverseDynamicsDerivatives<N, P>
        + ForwardDynamicsDerivatives<N, P>
        + CombinedTerms<N, P>,
{
    let r = R::default();
    let (q, v, a) = (states::<N>(1), states::<N>(2), states::<N>(3));
    let t = r.nominal_params();
    let report = |f: &str, ns: f64| {
        println!(
            "{{\"robot\": \"{}\", \"fn\": \"{f}\", \"ns\": {ns:.2}}}",
            r.name()
        )
    };
    let want = |f: &str| only().is_none_or(|o| o == format!("{}:{f}", r.name()));
    if want("inverse_dynamics") {
        report(
            "inverse_dynamics",
            time_ns(|k| r.inverse_dynamics(&q[k], &v[k], &a[k], &t)),
        );
    }
    if want("mass_matrix") {
        report("mass_matrix", time_ns(|k| r.mass_matrix(&q[k], &t)));
    }
    if want("forward_dynamics") {
        report(
            "forward_dynamics",
            time_ns(|k| r.forward_dynamics(&q[k], &v[k], &a[k], &t)),
        );
    }
    if want("coriolis_matrix") {
        report(
            "coriolis_matrix",
            time_ns(|k| r.coriolis_matrix(&q[k], &v[k], &t)),
        );
    }
    if want("gravity") {
        report("gravity", time_ns(|k| r.gravity(&q[k], &t)));
    }
    if want("regressor") {
        report("regressor", time_ns(|k| r.regressor(&q[k], &v[k], &a[k])));
    }
    if want("all_terms") {
        report(
            "all_terms",
            time_ns(|k| r.all_terms(&q[k], &v[k], &a[k], &t)),
        );
    }
    if want("inverse_dynamics_derivatives") {
        report(
            "inverse_dynamics_derivatives",
            time_ns(|k| r.inverse_dynamics_derivatives(&q[k], &v[k], &a[k], &t)),
        );
    }
    if want("forward_dynamics_derivatives") {
        report(
            "forward_dynamics_derivatives",
            time_ns(|k| r.forward_dynamics_derivatives(&q[k], &v[k], &a[k], &t)),
        );
    }
}

/// The floating robots (`FloatingRobot`), as Pinocchio times them on its free-flyer: q with a
/// unit quaternion, v and a uniform in [−2, 2).
mod floating {
    include!(concat!(env!("OUT_DIR"), "/solo12.rs"));
    include!(concat!(env!("OUT_DIR"), "/g1.rs"));
}

fn bench_floating<R, const NQ: usize, const NV: usize, const P: usize>()
where
    R: Default + FloatingRobot<NQ, NV, P>,
{
    let r = R::default();
    let q = common::floating_states::<NQ>(1, S);
    let (v, a) = (states::<NV>(2), states::<NV>(3));
    let t = r.nominal_params();
    let report = |f: &str, ns: f64| {
        println!(
            "{{\"robot\": \"{}\", \"fn\": \"{f}\", \"ns\": {ns:.2}}}",
            r.name()
        )
    };
    let want = |f: &str| only().is_none_or(|o| o == format!("{}:{f}", r.name()));
    let cases: [(&str, &dyn Fn(usize)); 7] = [
        ("inverse_dynamics", &|k| {
            black_box(&r.inverse_dynamics(&q[k], &v[k], &a[k], &t));
        }),
        ("mass_matrix", &|k| {
            black_box(&r.mass_matrix(&q[k], &t));
        }),
        ("forward_dynamics", &|k| {
            black_box(&r.forward_dynamics(&q[k], &v[k], &a[k], &t));
        }),
        ("coriolis_matrix", &|k| {
            black_box(&r.coriolis_matrix(&q[k], &v[k], &t));
        }),
        ("gravity", &|k| {
            black_box(&r.gravity(&q[k], &t));
        }),
        ("regressor", &|k| {
            black_box(&r.regressor(&q[k], &v[k], &a[k]));
        }),
        ("centroidal_momentum_matrix", &|k| {
            black_box(&r.centroidal_momentum_matrix(&q[k], &t));
        }),
    ];
    for (name, f) in cases {
        if want(name) {
            report(name, time_ns(f));
        }
    }
}

/// The batched forms, where the build has them (variant `x8`).
#[cfg(x8)]
fn bench_x8<R: Batched<N, P> + Default, const N: usize, const P: usize>() {
    let r = R::default();
    let (q, v, a) = (states::<N>(1), states::<N>(2), states::<N>(3));
    let t = r.nominal_params();
    let (q8, v8, a8) = (common::lanes(&q), common::lanes(&v), common::lanes(&a));
    let batches: Vec<_> = (0..S / 8).map(|b| (q8[b], v8[b], a8[b])).collect();
    let report = |f: &str, ns: f64| {
        println!(
            "{{\"robot\": \"{}\", \"fn\": \"{f}\", \"ns\": {ns:.2}}}",
            r.name()
        )
    };
    let want = |f: &str| only().is_none_or(|o| o == format!("{}:{f}", r.name()));
    // Per state: the time of one batch over 8.
    let per_batch = |f: &dyn Fn(&([[f64; 8]; N], [[f64; 8]; N], [[f64; 8]; N]))| {
        time_ns(|k| {
            if k % 8 == 0 {
                f(&batches[k / 8])
            }
        })
    };
    if want("inverse_dynamics_x8") {
        report(
            "inverse_dynamics_x8",
            per_batch(&|(q, v, a)| {
                black_box(&r.inverse_dynamics_x8(q, v, a, &t));
            }),
        );
    }
    if want("mass_matrix_x8") {
        report(
            "mass_matrix_x8",
            per_batch(&|(q, _, _)| {
                black_box(&r.mass_matrix_x8(q, &t));
            }),
        );
    }
    if want("gravity_x8") {
        report(
            "gravity_x8",
            per_batch(&|(q, _, _)| {
                black_box(&r.gravity_x8(q, &t));
            }),
        );
    }
    if want("regressor_x8") {
        report(
            "regressor_x8",
            per_batch(&|(q, v, a)| {
                black_box(&r.regressor_x8(q, v, a));
            }),
        );
    }
    if want("forward_dynamics_x8") {
        report(
            "forward_dynamics_x8",
            per_batch(&|(q, v, a)| {
                black_box(&r.forward_dynamics_x8(q, v, a, &t));
            }),
        );
    }
}

/// The θ-baked variants (inherent functions of each type, so one macro arm per robot).
macro_rules! nominal {
    ($ty:ty, $n:literal) => {{
        let (q, v, a) = (states::<$n>(1), states::<$n>(2), states::<$n>(3));
        let name = <$ty>::NAME;
        let r = <$ty>::default();
        let report = |f: &str, ns: f64| {
            println!("{{\"robot\": \"{name}\", \"fn\": \"{f}\", \"ns\": {ns:.2}}}")
        };
        report(
            "inverse_dynamics_nominal",
            time_ns(|k| r.inverse_dynamics_nominal(&q[k], &v[k], &a[k])),
        );
        report(
            "mass_matrix_nominal",
            time_ns(|k| r.mass_matrix_nominal(&q[k])),
        );
        report("gravity_nominal", time_ns(|k| r.gravity_nominal(&q[k])));
        report(
            "forward_dynamics_nominal",
            time_ns(|k| r.forward_dynamics_nominal(&q[k], &v[k], &a[k])),
        );
    }};
}

fn main() {
    // `SYMDYN_SIDE_PORTABLE=1` times the portable variants (no AVX2), as on a CPU without it.
    if std::env::var_os("SYMDYN_SIDE_PORTABLE").is_some() {
        symdyn::allow_avx2(false);
    }
    // `SYMDYN_SIDE_NO_AVX512=1` times the AVX2 variants of the batched forms, as on a CPU with
    // AVX2 but not AVX-512.
    if std::env::var_os("SYMDYN_SIDE_NO_AVX512").is_some() {
        symdyn::allow_avx512(false);
    }
    bench::<robots::Planar2r, 2, 20>();
    bench::<robots::Ur5, 6, 60>();
    bench::<robots::Panda, 7, 70>();
    bench_floating::<floating::Solo12, 19, 18, 130>();
    bench_floating::<floating::G1, 36, 35, 300>();
    #[cfg(x8)]
    {
        bench_x8::<robots::Planar2r, 2, 20>();
        bench_x8::<robots::Ur5, 6, 60>();
        bench_x8::<robots::Panda, 7, 70>();
    }
    if only().is_some() {
        return;
    }
    nominal!(robots::Planar2r, 2);
    nominal!(robots::Ur5, 6);
    nominal!(robots::Panda, 7);
}
