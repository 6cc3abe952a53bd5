//! Identification: the generated base parameters are exact and their number is the rank of
//! the regressor; least squares recovers them from simulated measurements, within its own
//! standard errors under noise; bad data gets an error naming the line and column.

use std::path::Path;

use symdyn::dynamics::Dynamics;
use symdyn::identification::{
    estimate, excite, filter, identify, FrictionModel, IdentifyError, Layout, Measurements,
};
use symdyn::nalgebra::DMatrix;
use symdyn_shipped::{Planar2r, Puma560};

use crate::common::*;

/// τ = Y θ = Y_base β(θ) and its Slotine–Li form for random physical θ at random states, and
/// the number of base parameters is the numerical rank of Y stacked over random states
/// (SVD, singular values above 1e-9 of the largest: the exact zeros of a grouped
/// column sit at 1e-15, the smallest true ones of these robots above 1e-4). The friction
/// regressor is the joint model, row i non-zero only in joint i's four columns.
pub fn base_parameters_are_exact<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(41);
    for _ in 0..10 {
        let (q, qd, qdd, v) = (
            vector::<N>(&mut rng, 3.0),
            vector::<N>(&mut rng, 2.0),
            vector::<N>(&mut rng, 4.0),
            vector::<N>(&mut rng, 2.0),
        );
        let theta = physical_params::<P>(&mut rng);
        let beta = r.base_params(&theta);
        let yb = r.base_regressor(&q, &qd, &qdd);
        let tau = r.inverse_dynamics(&q, &qd, &qdd, &theta);
        let dot = |row: &R::BaseRow| -> f64 {
            row.as_ref()
                .iter()
                .zip(beta.as_ref())
                .map(|(a, b)| a * b)
                .sum()
        };
        let ybb: Vec<f64> = yb.iter().map(dot).collect();
        assert_close("Y_base β vs τ", &ybb, &tau, 1e-11, None);
        let ysl = r.regressor_sl(&q, &qd, &v, &qdd);
        let sl: Vec<f64> = (0..N)
            .map(|i| (0..P).map(|j| ysl[i][j] * theta[j]).sum())
            .collect();
        let ybsl: Vec<f64> = r
            .base_regressor_sl(&q, &qd, &v, &qdd)
            .iter()
            .map(dot)
            .collect();
        assert_close("Y_base_sl β vs Y_sl θ", &ybsl, &sl, 1e-11, None);
        let phi: Vec<f64> = (0..4 * N).map(|k| k as f64 * 0.1 + 0.3).collect();
        let tf = r.friction_torque(&qd, &qdd, &phi);
        for i in 0..N {
            let p = &phi[4 * i..4 * i + 4];
            let want = p[0] * qd[i] + p[1] * qd[i].signum() + p[2] + p[3] * qdd[i];
            assert!(
                (tf[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "τ_f[{i}]"
            );
        }
    }
    let states = excite::random_states::<N>(3 * P / N + 10, 42);
    let mut y = DMatrix::<f64>::zeros(N * states.len(), P);
    for (s, (q, qd, qdd)) in states.iter().enumerate() {
        let ys = r.regressor(q, qd, qdd);
        for i in 0..N {
            for j in 0..P {
                y[(s * N + i, j)] = ys[i][j];
            }
        }
    }
    let b = r.base_param_names().len();
    assert_eq!(
        estimate::numerical_rank(&y, 1e-9),
        b,
        "rank of Y vs base count"
    );
    let layout = Layout::new(&R::default(), FrictionModel::None);
    let yb = layout.stack(&R::default(), &states);
    assert_eq!(
        estimate::numerical_rank(&yb, 1e-9),
        b,
        "Y_base has full rank"
    );
}

/// Simulated measurements of an optimised trajectory: (layout, data, true parameters).
fn simulated<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    noise_tau: f64,
    derivatives: bool,
    rate: f64,
) -> (Layout, Measurements<N>, Vec<f64>) {
    simulated_with(robot, &robot.nominal_params(), noise_tau, derivatives, rate)
}

fn simulated_with<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    theta: &[f64; P],
    noise_tau: f64,
    derivatives: bool,
    rate: f64,
) -> (Layout, Measurements<N>, Vec<f64>) {
    let layout = Layout::new(robot, FrictionModel::Full);
    let (f, _) = excite::optimise(robot, &layout, 4, 0.1, 60, 150, 3);
    // Friction of a real arm's order: viscous 0.5–1.2, Coulomb 1–2.2, offset ±0.2, armature 0.1.
    let phi: Vec<f64> = (0..4 * N)
        .map(|k| match k % 4 {
            0 => 0.5 + 0.1 * (k / 4) as f64,
            1 => 1.0 + 0.2 * (k / 4) as f64,
            2 => 0.2 * if k % 8 == 2 { 1.0 } else { -1.0 },
            _ => 0.1,
        })
        .collect();
    let (t, states, q, tau) =
        excite::measure(robot, &f, theta, &phi, rate, 1.0, (0.0, noise_tau), 9);
    let m = Measurements {
        path: "simulated.csv".into(),
        t,
        q,
        qd: derivatives.then(|| states.iter().map(|s| s.1).collect()),
        qdd: derivatives.then(|| states.iter().map(|s| s.2).collect()),
        tau,
    };
    let truth = layout.params(robot, theta, &phi);
    (layout, m, truth)
}

/// Noise-free data with exact q̇ and q̈ gives β and φ to 1e-8 of the largest parameter: the
/// problem's condition number is below 1e3, so rounding leaves ~1e-13.
#[test]
fn noise_free_data_recovers_the_parameters_of_the_puma() {
    let (layout, m, truth) = simulated(&Puma560, 0.0, true, 100.0);
    let id = identify(&Puma560, &layout, &m).unwrap();
    assert!(id.condition_number < 1e3, "cond {}", id.condition_number);
    assert_close("β, φ", &id.base_params, &truth, 1e-8, None);
}

/// With Gaussian torque noise (σ = 0.05 N·m) each estimate's error divided by its reported
/// standard error is a standard normal if the errors are right. For the 58 parameters, all
/// |z| < 4.5 (probability of failing by chance about 4e-4) and the mean of z² within
/// [0.4, 1.8] (its 99.99 % range for 58 degrees of freedom), so that standard errors that are
/// too large fail as well as too small. Seeded: the test is deterministic.
#[test]
fn noisy_estimates_stay_within_their_standard_errors() {
    let (layout, m, truth) = simulated(&Puma560, 0.05, true, 100.0);
    let id = identify(&Puma560, &layout, &m).unwrap();
    let z: Vec<f64> = id
        .base_params
        .iter()
        .zip(&truth)
        .zip(&id.std_errors)
        .map(|((x, t), s)| (x - t) / s)
        .collect();
    let worst = z.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let mean_sq = z.iter().map(|x| x * x).sum::<f64>() / z.len() as f64;
    assert!(worst < 4.5, "max |z| = {worst}: {z:?}");
    assert!((0.4..1.8).contains(&mean_sq), "mean z² = {mean_sq}");
    // The noise is white, so the weighted residual is the noise itself.
    for r in &id.rms_residual {
        assert!((r / 0.05 - 1.0).abs() < 0.1, "rms residual {r}");
    }
}

/// With q alone at 1 kHz, the filter and differences estimate q̇ and q̈: a 20 Hz cut-off
/// passes the trajectory's 0.4 Hz content with a gain error of (0.4/20)^4 ≈ 2e-7, and central
/// differences err by (ω h)²/6 ≈ 1e-5 relative at the 4th harmonic, so β comes within 1e-3.
#[test]
fn estimated_velocities_identify_the_2r_arm() {
    let (layout, m, truth) = simulated(&Planar2r, 0.0, false, 1000.0);
    let m = filter::estimate_derivatives(&m, 20.0).unwrap();
    let id = identify(&Planar2r, &layout, &m).unwrap();
    assert_close("β, φ from filtered q", &id.base_params, &truth, 1e-3, None);
}

/// The first joint's armature multiplies q̈₁, which is also the column of the first body's
/// grouped izz: it is grouped, not identified.
#[test]
fn first_armature_is_grouped_into_the_first_inertia() {
    let layout = Layout::new(&Planar2r, FrictionModel::Full);
    assert_eq!(layout.len(), 6 + 8 - 1);
    assert!(
        layout.grouped[0].starts_with("joint1.ia"),
        "{:?}",
        layout.grouped
    );
    assert_eq!(Layout::new(&Planar2r, FrictionModel::Viscous).len(), 8);
}

fn read(text: &str) -> Result<Measurements<2>, String> {
    Measurements::<2>::from_reader(
        Path::new("data.csv"),
        text.as_bytes(),
        &["joint1", "joint2"],
    )
    .map_err(|e| e.to_string())
}

#[test]
fn bad_data_names_the_line_and_column() {
    let head = "t,q_joint1,q_joint2,tau_joint1,tau_joint2\n";
    let e = read("t,q_joint1,tau_joint1,tau_joint2\n0,1,2,3\n").unwrap_err();
    assert!(
        e.contains("data.csv") && e.contains("missing column `q_joint2`"),
        "{e}"
    );
    let e = read(&format!("{head}0,1,2,3,4\n0.1,1,NaN,3,4\n")).unwrap_err();
    assert!(
        e.contains("data.csv:3") && e.contains("column `q_joint2`"),
        "{e}"
    );
    let e = read(&format!("{head}0,1,2,3,4\n0.1,1,x,3,4\n")).unwrap_err();
    assert!(
        e.contains("data.csv:3") && e.contains("`x` is not a finite number"),
        "{e}"
    );
    let e = read(&format!("{head}0,1,2,3,4\n0,1,2,3,4\n")).unwrap_err();
    assert!(e.contains("data.csv:3") && e.contains("column `t`"), "{e}");
    let e = read(&format!("{head}0,1,2,3\n")).unwrap_err();
    assert!(e.contains("data.csv:2"), "{e}");
    let e = read("t,q_joint1,q_joint2,tau_joint1,tau_joint2,qd_joint1\n0,1,2,3,4,5\n").unwrap_err();
    assert!(e.contains("missing column `qd_joint2`"), "{e}");
    let m = read(&format!("{head}0,1,2,3,4\n0.1,1,2,3,4\n")).unwrap();
    let e = filter::estimate_derivatives(&m, 5.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("too few"), "{e}");
}

#[test]
fn too_few_samples_and_no_excitation_are_errors() {
    let layout = Layout::new(&Planar2r, FrictionModel::None);
    let still = |count: usize| Measurements::<2> {
        path: "still.csv".into(),
        t: (0..count).map(|k| k as f64 * 0.01).collect(),
        q: vec![[0.3, -0.2]; count],
        qd: Some(vec![[0.0; 2]; count]),
        qdd: Some(vec![[0.0; 2]; count]),
        tau: vec![[1.0, 0.5]; count],
    };
    match identify(&Planar2r, &layout, &still(3)) {
        Err(IdentifyError::TooFewSamples { needed, .. }) => assert_eq!(needed, 7),
        other => panic!("{:?}", other.map(|i| i.base_params)),
    }
    // At rest in one pose only gravity acts: the inertias are not excited.
    match identify(&Planar2r, &layout, &still(100)) {
        Err(e @ IdentifyError::RankDeficient { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("still.csv") && msg.contains("izz"), "{msg}");
        }
        other => panic!("{:?}", other.map(|i| i.base_params)),
    }
}

/// The command line end to end: excite writes data that identify reads back, with the JSON
/// keys of the interface, and a description file works as well as a generated robot.
#[test]
fn excite_then_identify_from_the_command_line() {
    let dir = std::env::temp_dir().join(format!("symdyn-ident-{}", std::process::id()));
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let d = dir.to_str().unwrap();
    run(&[
        "excite",
        "planar_2r",
        "--out",
        d,
        "--derivatives",
        "--iterations",
        "50",
    ]);
    let data = dir.join("measurements.csv");
    let json = run(&[
        "identify",
        "planar_2r",
        data.to_str().unwrap(),
        "--json",
        "--validate",
        data.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in [
        "base_param_names",
        "base_params",
        "std_errors",
        "condition_number",
        "rms_residual",
        "samples",
        "validation_rms",
    ] {
        assert!(v.get(key).is_some(), "no `{key}` in {json}");
    }
    assert_eq!(v["samples"], 1000);
    let description = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots/planar_2r.toml");
    let text = run(&[
        "identify",
        description.to_str().unwrap(),
        data.to_str().unwrap(),
    ]);
    assert!(text.contains("link1.izzR"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--physical` on data from random real bodies (not the description's): every body of the
/// estimate is physically consistent, and β, φ come within 1e-6 of the truth without noise
/// (the pull towards the description is 1e-8 of the data's weight) and fit noisy data as well
/// as the unconstrained estimate (RMS within 1 %).
#[test]
fn physical_estimates_are_consistent_and_fit() {
    use symdyn::identification::physical;
    let theta = physical_params::<60>(&mut rng(77));
    let (layout, m, truth) = simulated_with(&Puma560, &theta, 0.0, true, 100.0);
    let id = physical::identify(&Puma560, &layout, &m).unwrap();
    let est = id.standard_params.as_ref().unwrap();
    assert!(physical::is_physical(est, 1e-12), "{est:?}");
    let diff: Vec<f64> = id
        .base_params
        .iter()
        .zip(&truth)
        .map(|(a, b)| a - b)
        .collect();
    eprintln!("DIFF {diff:?}");
    assert_close("physical β, φ", &id.base_params, &truth, 1e-6, None);
    let (layout, m, _) = simulated_with(&Puma560, &theta, 0.05, true, 100.0);
    let free = identify(&Puma560, &layout, &m).unwrap();
    let id = physical::identify(&Puma560, &layout, &m).unwrap();
    assert!(physical::is_physical(
        id.standard_params.as_ref().unwrap(),
        1e-12
    ));
    for (p, f) in id.rms_residual.iter().zip(&free.rms_residual) {
        assert!(p <= &(1.01 * f), "physical rms {p} vs free {f}");
    }
}
