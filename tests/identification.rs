//! Base parameters and identification from the generated regressor.

use symdyn::identification::{base_parameters, identify, stacked_regressor, Sample};
use symdyn::robots::{Planar2r, Puma560};
use symdyn::Robot;

use crate::common::*;

fn samples<const N: usize>(count: usize, seed: u64) -> Vec<Sample<N>> {
    let mut r = rng(seed);
    (0..count)
        .map(|_| {
            (
                vector::<N>(&mut r, 3.0),
                vector::<N>(&mut r, 2.0),
                vector::<N>(&mut r, 4.0),
            )
        })
        .collect()
}

/// The 2R arm in its plane sees the six textbook combinations: m·cx1 + m2 l1, m·cy1,
/// Izz1 + m2 l1², m·cx2, m·cy2, Izz2 (m1 and every out-of-plane parameter vanish; l1 = 1 m).
#[test]
fn planar_2r_has_the_six_textbook_base_parameters() {
    let y = stacked_regressor(&Planar2r, &samples(200, 1));
    let base = base_parameters(&y, 1e-8);
    assert_eq!(
        base.rank(),
        6,
        "{:?}",
        base.describe(&Planar2r::PARAM_NAMES)
    );
    let names: Vec<&str> = base
        .independent
        .iter()
        .map(|&i| Planar2r::PARAM_NAMES[i])
        .collect();
    assert_eq!(
        names,
        [
            "link1.mcx",
            "link1.mcy",
            "link1.izz",
            "link2.mcx",
            "link2.mcy",
            "link2.izz"
        ]
    );
    let text = base.describe(&Planar2r::PARAM_NAMES);
    assert_eq!(text[0], "link1.mcx + 1.000·link2.m");
    assert_eq!(text[2], "link1.izz + 1.000·link2.m");
    let theta = physical_params::<20>(&mut rng(3));
    let beta = base.project(&theta);
    for (q, qd, qdd) in samples::<2>(20, 9) {
        let yb = Planar2r::regressor(&q, &qd, &qdd);
        let tau_b: Vec<f64> = (0..2)
            .map(|i| {
                base.independent
                    .iter()
                    .zip(&beta)
                    .map(|(&j, b)| yb[i][j] * b)
                    .sum()
            })
            .collect();
        assert_close(
            "Y_b β vs τ",
            &tau_b,
            &Planar2r::inverse_dynamics(&q, &qd, &qdd, &theta),
            1e-10,
            None,
        );
    }
}

/// Torques measured at exciting states identify β, which then predicts τ at new states.
#[test]
fn identification_recovers_the_dynamics_of_the_puma() {
    let train = samples::<6>(300, 4);
    let base = base_parameters(&stacked_regressor(&Puma560, &train), 1e-8);
    assert!(base.rank() < 60 && base.rank() > 20, "rank {}", base.rank());
    let theta = Puma560::NOMINAL_PARAMS;
    let tau: Vec<[f64; 6]> = train
        .iter()
        .map(|(q, qd, qdd)| Puma560::inverse_dynamics(q, qd, qdd, &theta))
        .collect();
    let beta = identify(&Puma560, &train, &tau, &base).unwrap();
    assert_close(
        "identified β vs projected θ",
        &beta,
        &base.project(&theta),
        1e-8,
        None,
    );
    for (q, qd, qdd) in samples::<6>(20, 5) {
        let y = Puma560::regressor(&q, &qd, &qdd);
        let pred: Vec<f64> = (0..6)
            .map(|i| {
                base.independent
                    .iter()
                    .zip(&beta)
                    .map(|(&j, b)| y[i][j] * b)
                    .sum()
            })
            .collect();
        assert_close(
            "predicted τ",
            &pred,
            &Puma560::inverse_dynamics(&q, &qd, &qdd, &theta),
            1e-9,
            None,
        );
    }
}
