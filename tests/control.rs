//! The controllers on the plant: the paper's experiment and its 3R variant, checked against
//! predictions rather than recorded numbers.

use std::path::Path;

use symdyn::control::Controller;
use symdyn::control::Desired;
use symdyn::dynamics::reference;
use symdyn::prelude::*;
use symdyn::simulation::{run_scenario, Outcome};
use symdyn::simulation::{simulate, true_params, Integrator, Setup};
use symdyn::simulation::{ControllerKind, Scenario};
use symdyn_shipped::Planar2r;

fn scenario(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

fn run(s: &Scenario, c: ControllerKind) -> Outcome {
    run_scenario(s, Some(c), &mut |_, _, _| {})
        .unwrap()
        .remove(0)
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// With the exact model, CTC's only error is the zero-order hold of the torque, which is first
/// order in dt: the error is tiny and halves when the step halves.
#[test]
fn ctc_with_exact_model_tracks_to_the_hold_floor() {
    let mut s = scenario("paper.toml");
    s.payload.clear();
    let e1 = rms(&run(&s, ControllerKind::Ctc).metrics.rms_error_before);
    s.dt /= 2.0;
    let e2 = rms(&run(&s, ControllerKind::Ctc).metrics.rms_error_before);
    assert!(e1 < 1e-4, "rms error {e1}");
    assert!(
        e2 < 0.6 * e1 && e2 > 0.4 * e1,
        "halving dt took the error from {e1} to {e2}"
    );
}

/// After the payload, nominal CTC keeps a model-mismatch error. Exactly, the closed loop is
/// M_nom (ë + K_d ė + K_p e) = τ_true(q, q̇, q̈) − τ_nom(q, q̇, q̈); quasi-statically (ë, ė and
/// the inertial mismatch dropped) K_p M_nom(q) e ≈ g_true(q) − g_nom(q).
///
/// The exact balance must hold to the accuracy of the finite-difference ë (checks plant and
/// controller against each other). The quasi-static one is an approximation: with the 5 kg
/// payload the joint-2 loop is lightly damped (M22 grows 16-fold, ζ ≈ 0.25), so at T = 10 s
/// the forced response still differs from it by ~0.07 rad; we assert 0.1 rad.
#[test]
fn nominal_ctc_keeps_the_predicted_gravity_error() {
    let s = scenario("paper.toml");
    let o = run(&s, ControllerKind::Ctc);
    let series = &o.run.series;
    let theta_true: [f64; 20] = o.run.params_true.clone().try_into().unwrap();
    let nominal = Planar2r::NOMINAL_PARAMS;
    let (kp, kd) = (100.0, 20.0);
    let last = series.t.len() - 1;
    let dt = s.dt;
    let arr = |v: &Vec<f64>| -> [f64; 2] { v.clone().try_into().unwrap() };
    let q = arr(&series.q[last - 1]);
    let qd = arr(&series.qd[last - 1]);
    let m = Planar2r.mass_matrix(&q, &nominal);
    let solve = |r: [f64; 2]| {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            (m[1][1] * r[0] - m[0][1] * r[1]) / det,
            (m[0][0] * r[1] - m[1][0] * r[0]) / det,
        ]
    };
    // Exact balance at the second-to-last sample, q̈ and ë by central differences.
    let qdd: [f64; 2] =
        std::array::from_fn(|j| (series.qd[last][j] - series.qd[last - 2][j]) / (2.0 * dt));
    let t = series.t[last - 1];
    let des = symdyn::simulation::desired(&s.setup(&Planar2r).unwrap().trajectory, t);
    let e = series.error(last - 1);
    let ed: [f64; 2] = std::array::from_fn(|j| des.qd[j] - qd[j]);
    let edd: [f64; 2] = std::array::from_fn(|j| des.qdd[j] - qdd[j]);
    let tau_true = Planar2r.inverse_dynamics(&q, &qd, &qdd, &theta_true);
    let tau_nom = Planar2r.inverse_dynamics(&q, &qd, &qdd, &nominal);
    let lhs = solve([tau_true[0] - tau_nom[0], tau_true[1] - tau_nom[1]]);
    for j in 0..2 {
        let rhs = edd[j] + kd * ed[j] + kp * e[j];
        assert!(
            (lhs[j] - rhs).abs() < 1e-2 * kp,
            "exact balance, joint {j}: {} vs {rhs}",
            lhs[j]
        );
    }
    // Quasi-static gravity prediction at the final sample.
    let q = arr(&series.q[last]);
    let m = Planar2r.mass_matrix(&q, &nominal);
    let g_true = Planar2r.gravity(&q, &theta_true);
    let g_nom = Planar2r.gravity(&q, &nominal);
    let det = kp * kp * (m[0][0] * m[1][1] - m[0][1] * m[1][0]);
    let dg = [g_true[0] - g_nom[0], g_true[1] - g_nom[1]];
    let predicted = [
        kp * (m[1][1] * dg[0] - m[0][1] * dg[1]) / det,
        kp * (m[0][0] * dg[1] - m[1][0] * dg[0]) / det,
    ];
    let final_error = &o.metrics.final_error;
    for j in 0..2 {
        assert!(
            (final_error[j] - predicted[j]).abs() < 0.1,
            "joint {j}: final error {} vs quasi-static {}",
            final_error[j],
            predicted[j]
        );
    }
    assert!(
        final_error.iter().any(|e| e.abs() > 0.1),
        "the payload should leave a visible error: {final_error:?}"
    );
}

#[test]
fn adaptive_controllers_beat_nominal_ctc_tenfold_after_the_load() {
    let s = scenario("paper.toml");
    let ctc = rms(&run(&s, ControllerKind::Ctc).metrics.rms_error_after);
    for c in [
        ControllerKind::Actc,
        ControllerKind::ActcCraig,
        ControllerKind::SlotineLi,
    ] {
        let o = run(&s, c);
        assert!(!o.metrics.diverged);
        let e = rms(&o.metrics.rms_error_after);
        assert!(
            e * 10.0 < ctc,
            "{c:?}: rms error after load {e} vs CTC {ctc}"
        );
    }
}

/// With the paper's own gains ACTC is back inside 0.01 rad within 1 s of the load.
#[test]
fn actc_settles_within_one_second_of_the_load() {
    let o = run(&scenario("paper_original.toml"), ControllerKind::Actc);
    let t = o.metrics.settling_time.expect("ACTC settles");
    assert!(t <= 1.0, "settling time {t}");
}

/// The paper's θ̂' = −Γ Yᵀ s drives the estimate away from the truth: the run diverges, and the
/// metrics say so with the time.
#[test]
fn paper_sign_actc_diverges() {
    let o = run(&scenario("paper.toml"), ControllerKind::ActcPaperSign);
    assert!(o.metrics.diverged);
    let t = o.metrics.diverged_at.unwrap();
    assert!(t > 0.0 && t < 10.0);
    let msg = o.run.check().unwrap_err().to_string();
    assert!(
        msg.contains("diverged at t =") && msg.contains("joint"),
        "{msg}"
    );
}

struct Zero;
impl Controller<2, 20> for Zero {
    fn name(&self) -> String {
        "zero".into()
    }
    fn control(&mut self, _: &[f64; 2], _: &[f64; 2], _: &Desired<2>, _: f64) -> [f64; 2] {
        [0.0; 2]
    }
}

/// With τ = 0 the arm is a conservative double pendulum: RK4 at 1 ms keeps T + U constant.
/// Its global error is O(dt⁴) ≈ 1e-12 per unit time scale; over 10 s of a chaotic motion we
/// allow 1e-7 of the energy scale (m g l ≈ 10 J), far above RK4's drift and far below Euler's.
#[test]
fn rk4_plant_conserves_energy_without_torque() {
    for (integrator, must_hold) in [(Integrator::Rk4, true), (Integrator::Euler, false)] {
        let mut s = scenario("paper.toml");
        s.payload.clear();
        let mut setup: Setup<2> = s.setup(&Planar2r).unwrap();
        setup.integrator = integrator;
        setup.initial = Some(([0.3, 1.2], [0.5, -0.7]));
        let r = simulate(&Planar2r, &setup, &mut Zero, |_, _| {});
        assert!(r.diverged.is_none());
        let theta = true_params(&Planar2r, &[], 0.0, setup.dt);
        let energy = |k: usize| {
            let q = &r.series.q[k];
            let qd = &r.series.qd[k];
            reference::kinetic_energy(Planar2r::BODIES, q, qd, &theta)
                + reference::potential_energy(Planar2r::BODIES, Planar2r::GRAVITY, q, &theta)
        };
        let e0 = energy(0);
        let drift = (0..r.series.t.len())
            .map(|k| (energy(k) - e0).abs())
            .fold(0.0, f64::max);
        assert_eq!(
            drift < 1e-7 * 10.0,
            must_hold,
            "{integrator:?}: energy drift {drift} J"
        );
    }
}

#[test]
fn projection_keeps_estimates_physical() {
    let mut s = scenario("paper.toml");
    s.controllers.actc.as_mut().unwrap().projection = Some(symdyn::simulation::ProjectionSpec {
        physical: true,
        lower: None,
        upper: None,
    });
    let o = run(&s, ControllerKind::Actc);
    assert!(!o.metrics.diverged);
    for k in (0..o.run.series.theta_hat.len()).step_by(500) {
        for body in o.run.series.theta_hat[k].chunks(10) {
            assert!(
                symdyn::dynamics::params::is_physical(body, 1e-9),
                "unphysical estimate {body:?}"
            );
        }
    }
}

#[test]
fn planar_3r_scenario_runs_and_adapts() {
    let s = scenario("planar_3r.toml");
    let ctc = rms(&run(&s, ControllerKind::Ctc).metrics.rms_error_after);
    for c in [ControllerKind::Actc, ControllerKind::SlotineLi] {
        let o = run(&s, c);
        assert!(!o.metrics.diverged);
        assert!(
            rms(&o.metrics.rms_error_after) * 10.0 < ctc,
            "{c:?} vs ctc {ctc}"
        );
    }
    assert!(run(&s, ControllerKind::ActcPaperSign).metrics.diverged);
}

fn scenario_error(edit: impl Fn(String) -> String) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let s = match Scenario::parse(Path::new("scenarios/bad.toml"), &text) {
        Err(e) => return e.to_string(),
        Ok(s) => s,
    };
    match run_scenario(&s, None, &mut |_, _, _| {}) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("bad scenario accepted"),
    }
}

#[test]
fn bad_scenarios_are_reported_clearly() {
    let e = scenario_error(|t| t.replace("robot = \"planar_2r\"", "robot = \"nope\""));
    assert!(
        e.contains("scenarios/bad.toml") && e.contains("field `robot`") && e.contains("planar_2r"),
        "{e}"
    );
    let e = scenario_error(|t| t.replace("frame = \"ee\"", "frame = \"wrist\""));
    assert!(
        e.contains("payload[0].frame") && e.contains("no frame `wrist`"),
        "{e}"
    );
    let e = scenario_error(|t| t.replace("dt = 0.001", "dt = -0.001"));
    assert!(e.contains("field `dt`") && e.contains("positive"), "{e}");
    let e = scenario_error(|t| t.replacen("kp = 100.0", "kp = [100.0, 100.0, 100.0]", 1));
    assert!(
        e.contains("controllers.ctc.kp") && e.contains("3 entries") && e.contains("2 joints"),
        "{e}"
    );
    let e = scenario_error(|t| t.replace("duration = 10.0", "duration = 10.0\nspeed = 2"));
    assert!(
        e.contains("scenarios/bad.toml:") && e.contains("speed"),
        "{e}"
    );
}

/// The 6- and 7-DOF scenarios: nothing diverges, adaptation cuts the post-load error (norm
/// over the joints of the per-joint RMS) at least fivefold against nominal CTC, and ACTC-Craig
/// settles.
#[test]
fn six_and_seven_dof_scenarios_run_and_adapt() {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    for (file, adaptive) in [
        (
            "ur5.toml",
            vec![ControllerKind::ActcCraig, ControllerKind::SlotineLi],
        ),
        (
            "panda.toml",
            vec![
                ControllerKind::Actc,
                ControllerKind::ActcCraig,
                ControllerKind::SlotineLi,
            ],
        ),
    ] {
        let s = scenario(file);
        let ctc = run(&s, ControllerKind::Ctc);
        assert!(!ctc.metrics.diverged, "{file}: CTC diverged");
        let e_ctc = norm(&ctc.metrics.rms_error_after);
        for c in adaptive {
            let o = run(&s, c);
            assert!(
                !o.metrics.diverged,
                "{file}: {c:?} diverged at {:?}",
                o.metrics.diverged_at
            );
            let e = norm(&o.metrics.rms_error_after);
            assert!(e * 5.0 < e_ctc, "{file}: {c:?} error {e} vs CTC {e_ctc}");
            if c == ControllerKind::ActcCraig {
                // Measured 0.41 s (UR5) and 0.20 s (Panda): back inside 0.01 rad for good.
                let t = o.metrics.settling_time;
                assert!(t.is_some_and(|t| t < 0.6), "{file}: settling time {t:?}");
            }
        }
    }
}

/// With τ = 0 and joint friction in the plant, the energy T + U + ½ Σ ia q̇² (armature
/// included) falls by exactly the friction's work: dE/dt = −Σ (fv q̇² + fc q̇ tanh(q̇/ε)).
/// The work is integrated by the trapezoid rule over the 1 ms samples, whose error is
/// ~dt²/12 · |d²P/dt²| · T ≈ 1e-6 J here; we allow 1e-4 of the 10 J energy scale.
#[test]
fn plant_friction_dissipates_exactly_its_work() {
    let mut s = scenario("paper_friction.toml");
    s.payload.clear();
    let mut setup: Setup<2> = s.setup(&Planar2r).unwrap();
    setup.initial = Some(([0.3, 1.2], [2.5, -1.7]));
    setup.duration = 3.0;
    let f = setup.friction.clone().expect("the scenario has friction");
    let r = simulate(&Planar2r, &setup, &mut Zero, |_, _| {});
    assert!(r.diverged.is_none());
    let theta = true_params(&Planar2r, &[], 0.0, setup.dt);
    let energy = |k: usize| {
        let (q, qd) = (&r.series.q[k], &r.series.qd[k]);
        let armature: f64 = (0..2).map(|i| 0.5 * f.phi[4 * i + 3] * qd[i] * qd[i]).sum();
        reference::kinetic_energy(Planar2r::BODIES, q, qd, &theta)
            + reference::potential_energy(Planar2r::BODIES, Planar2r::GRAVITY, q, &theta)
            + armature
    };
    let power = |k: usize| -> f64 {
        let qd = &r.series.qd[k];
        (0..2)
            .map(|i| {
                let p = &f.phi[4 * i..4 * i + 4];
                (p[0] * qd[i] + p[1] * (qd[i] / f.smoothing).tanh() + p[2]) * qd[i]
            })
            .sum()
    };
    let mut work = 0.0;
    for k in 1..r.series.t.len() {
        work += 0.5 * setup.dt * (power(k - 1) + power(k));
        let balance = energy(k) - energy(0) + work;
        assert!(
            balance.abs() < 1e-4 * 10.0,
            "t = {}: E − E₀ + W = {balance}",
            r.series.t[k]
        );
    }
    assert!(work > 1.0, "friction did work {work} J");
}

/// Friction the controllers model is compensated: CTC's error before the load falls at least
/// 50-fold against friction they do not model. What remains is the plant's Coulomb model
/// (fc·tanh(q̇/ε), ε = 0.05 rad/s) against the model's exact sign, a torque error of up to fc
/// while |q̇| < ε at each reversal.
#[test]
fn modelled_friction_is_compensated_and_unmodelled_is_not() {
    let mut s = scenario("paper_friction.toml");
    s.payload.clear();
    let unknown = rms(&run(&s, ControllerKind::Ctc).metrics.rms_error_before);
    s.friction.as_mut().unwrap().model = true;
    let known = rms(&run(&s, ControllerKind::Ctc).metrics.rms_error_before);
    assert!(unknown > 50.0 * known, "unknown {unknown} vs known {known}");
    assert!(known < 0.01, "known friction: rms error {known} rad");
}

/// Adapting β (`adapt = "base"`) against adapting θ in the paper scenario: both track after
/// the load at least 5× better than nominal CTC (with the same Γ the base law adapts the
/// grouped combinations more slowly, so the standard law's 10× is not asked of it), and the base law's estimate is β itself,
/// so it is compared with β(θ_true) directly; the standard law's through β(θ̂). The stacked
/// regressor along the run has rank 6 in both, which is all of Y_base's columns and 6 of Y's
/// 20: only the base law's adaptation has no unexcited directions to drift in.
#[test]
fn base_parameter_adaptation_tracks_and_converges() {
    let standard = scenario("paper.toml");
    let base = scenario("paper_base.toml");
    let ctc = rms(&run(&standard, ControllerKind::Ctc).metrics.rms_error_after);
    for kind in [ControllerKind::Actc, ControllerKind::SlotineLi] {
        let (s, b) = (run(&standard, kind), run(&base, kind));
        let beta_true = b.run.params_true.clone();
        let theta_final: [f64; 20] =
            std::array::from_fn(|j| s.run.series.theta_hat.last().unwrap()[j]);
        let beta_std = Planar2r.base_params(&theta_final);
        let beta_base = b.run.series.theta_hat.last().unwrap().clone();
        let err = |x: &[f64]| {
            let d: f64 = x.iter().zip(&beta_true).map(|(a, t)| (a - t).powi(2)).sum();
            let n: f64 = beta_true.iter().map(|t| t * t).sum();
            (d / n).sqrt()
        };
        let (es, eb) = (
            rms(&s.metrics.rms_error_after),
            rms(&b.metrics.rms_error_after),
        );
        eprintln!(
            "{kind:?}: rms error after load standard {es:.3e} base {eb:.3e}; settling {:?} vs {:?}; final β error standard {:.3e} base {:.3e}",
            s.metrics.settling_time, b.metrics.settling_time, err(&beta_std), err(&beta_base)
        );
        assert!(eb < ctc / 5.0, "{kind:?}: base {eb} vs ctc {ctc}");
        assert_eq!(b.run.param_names.len(), 6);
    }
    // The regressors along the base run after the load (q̈ by central differences of q̇).
    use symdyn::identification::{estimate, FrictionModel, Layout};
    use symdyn::nalgebra::DMatrix;
    let r = run(&base, ControllerKind::Actc).run;
    let k0 = r.series.t.iter().position(|&t| t >= 5.0).unwrap();
    let states: Vec<([f64; 2], [f64; 2], [f64; 2])> = (k0 + 1..r.series.t.len() - 1)
        .step_by(10)
        .map(|k| {
            let v = |x: &Vec<f64>| [x[0], x[1]];
            let a = std::array::from_fn(|i| {
                (r.series.qd[k + 1][i] - r.series.qd[k - 1][i]) / (2.0 * base.dt)
            });
            (v(&r.series.q[k]), v(&r.series.qd[k]), a)
        })
        .collect();
    let yb = Layout::new(&Planar2r, FrictionModel::None).stack(&Planar2r, &states);
    let mut y = DMatrix::<f64>::zeros(2 * states.len(), 20);
    for (s, (q, qd, qdd)) in states.iter().enumerate() {
        let ys = Planar2r.regressor(q, qd, qdd);
        for i in 0..2 {
            for j in 0..20 {
                y[(2 * s + i, j)] = ys[i][j];
            }
        }
    }
    let cond = estimate::condition_number(&yb);
    eprintln!(
        "stacked regressor after the load: Y rank {} of 20, Y_base condition number {cond:.1}",
        estimate::numerical_rank(&y, 1e-9)
    );
    assert_eq!(estimate::numerical_rank(&y, 1e-9), 6);
    assert!(cond < 1e4, "Y_base condition number {cond}");
}

/// The paper scenario's defaults keep every adaptive controller's torque smooth: Σ|Δτ| after
/// the load within 2× CTC's on both joints, with the RMS error still 10× below CTC's. With the
/// paper's own gains (paper_original.toml) ACTC and Slotine–Li both break the first bound.
#[test]
fn adaptive_torques_stay_smooth_in_the_paper_scenario() {
    // Ok when both bounds hold; otherwise the measured variation and error against CTC's.
    let smooth = |file: &str, c: ControllerKind| {
        let s = scenario(file);
        let ctc = run(&s, ControllerKind::Ctc).metrics;
        let m = run(&s, c).metrics;
        let holds = (0..2).all(|j| {
            m.torque_variation[j] <= 2.0 * ctc.torque_variation[j]
                && m.rms_error_after[j] * 10.0 < ctc.rms_error_after[j]
        });
        let detail = format!(
            "{c:?} in {file}: variation {:?} vs CTC {:?}, error {:?} vs CTC {:?}",
            m.torque_variation, ctc.torque_variation, m.rms_error_after, ctc.rms_error_after
        );
        (holds, detail)
    };
    for c in [
        ControllerKind::Actc,
        ControllerKind::ActcCraig,
        ControllerKind::SlotineLi,
    ] {
        let (holds, detail) = smooth("paper.toml", c);
        assert!(holds, "{detail}");
    }
    for c in [ControllerKind::Actc, ControllerKind::SlotineLi] {
        let (holds, detail) = smooth("paper_original.toml", c);
        assert!(!holds, "{detail}");
    }
}

/// The paper scenario's ACTC and ACTC-Craig run with σ-modification because without it their
/// estimates drift until M̂ makes the high K_d unstable at dt = 1 ms (measured: ACTC diverged at
/// t = 9.1 s and ACTC-Craig at t = 15.7 s with 10 kg attached at t = 2 s). With the defaults the
/// heaviest payload of the README's sweep runs to 30 s; with σ = 0 the same run diverges.
#[test]
fn sigma_keeps_the_paper_defaults_stable_under_a_heavy_payload() {
    let mut s = scenario("paper.toml");
    s.duration = 30.0;
    s.payload[0].mass = 10.0;
    s.payload[0].time = 2.0;
    for c in [ControllerKind::Actc, ControllerKind::ActcCraig] {
        let m = run(&s, c).metrics;
        assert!(!m.diverged, "{c:?} diverged at {:?}", m.diverged_at);
    }
    s.controllers.actc.as_mut().unwrap().sigma = 0.0;
    s.controllers.actc_craig.as_mut().unwrap().sigma = 0.0;
    for c in [ControllerKind::Actc, ControllerKind::ActcCraig] {
        assert!(run(&s, c).metrics.diverged, "{c:?} with σ = 0");
    }
}

/// σ-modification with no tracking error is a pure leak: θ̂ − θ̂₀ decays as e^(−σΓt); a dead
/// zone wider than ‖s‖ stops adaptation altogether.
#[test]
fn sigma_modification_leaks_and_dead_zone_stops() {
    use symdyn::control::Desired;
    use symdyn::control::{Controller, SlotineLi};
    let nominal = Planar2r::NOMINAL_PARAMS;
    let mut sl = SlotineLi::new(Planar2r, [1.0; 2], [1.0; 2], [2.0; 20], nominal);
    sl.adaptation.robust.sigma = 0.5;
    sl.adaptation.theta[0] += 1.0;
    let q = [0.3, 0.4];
    let des = Desired {
        q,
        qd: [0.0; 2],
        qdd: [0.0; 2],
    };
    let dt = 1e-3;
    for _ in 0..1000 {
        sl.control(&q, &[0.0; 2], &des, dt);
    }
    // Explicit Euler of x' = −σΓx: (1 − σΓ dt)^1000 = (0.999)^1000.
    let expected = (1.0 - 0.5 * 2.0 * dt).powi(1000);
    assert!(
        (sl.adaptation.theta[0] - nominal[0] - expected).abs() < 1e-12,
        "{}",
        sl.adaptation.theta[0]
    );
    let mut sl = SlotineLi::new(Planar2r, [1.0; 2], [1.0; 2], [2.0; 20], nominal);
    sl.adaptation.robust.dead_zone = 1.0;
    let des = Desired {
        q: [0.31, 0.4],
        qd: [0.2, 0.0],
        qdd: [0.0; 2],
    };
    sl.control(&q, &[0.0; 2], &des, dt);
    assert_eq!(
        sl.estimate().unwrap(),
        nominal.to_vec(),
        "‖s‖ = 0.21 < 1: no update"
    );
}

/// Records what it is shown and commands a torque that grows by 1 N·m per step.
struct Recorder {
    seen: Vec<([f64; 2], [f64; 2])>,
}
impl Controller<2, 20> for Recorder {
    fn name(&self) -> String {
        "recorder".into()
    }
    fn control(&mut self, q: &[f64; 2], qd: &[f64; 2], _: &Desired<2>, _: f64) -> [f64; 2] {
        self.seen.push((*q, *qd));
        let k = self.seen.len() as f64;
        [k, -k]
    }
}

/// The realistic plant of `paper_realistic.toml`: the torque applied is the command of one step
/// before (0 first) clipped to the limits; the controller sees q on the encoder's grid with
/// noise of the stated size (its sample standard deviation within 10 % over 2000 samples:
/// the standard error of a standard deviation is 1/√(2n) ≈ 1.6 %); and a seeded run repeats.
#[test]
fn realistic_plant_delays_clips_quantises_and_adds_noise() {
    // It runs the same simulation twice and compares the bits.
    let _variant = crate::common::same_variant();
    let mut s = scenario("paper_realistic.toml");
    s.payload.clear();
    s.duration = 2.0;
    let setup: Setup<2> = s.setup(&Planar2r).unwrap();
    let r = &setup.realism;
    let mut rec = Recorder { seen: Vec::new() };
    let run = simulate(&Planar2r, &setup, &mut rec, |_, _| {});
    let tau = &run.series.tau;
    assert_eq!(
        tau[0],
        vec![0.0, 0.0],
        "nothing applied before the first command"
    );
    for k in 1..tau.len() {
        let want = [(k as f64).min(r.effort[0]), (-(k as f64)).max(-r.effort[1])];
        assert_eq!(tau[k], want.to_vec(), "step {k}");
    }
    let mut dev = Vec::new();
    for (k, (q, qd)) in rec.seen.iter().enumerate() {
        for i in 0..2 {
            let counts = q[i] / r.resolution;
            assert!(
                (counts - counts.round()).abs() < 1e-6,
                "q off the encoder grid: {counts}"
            );
            dev.push(qd[i] - run.series.qd[k][i]);
        }
    }
    let sd = (dev.iter().map(|x| x * x).sum::<f64>() / dev.len() as f64).sqrt();
    assert!(
        (sd / r.noise_qd - 1.0).abs() < 0.1,
        "q̇ noise {sd} vs {}",
        r.noise_qd
    );
    let again = simulate(
        &Planar2r,
        &setup,
        &mut Recorder { seen: Vec::new() },
        |_, _| {},
    );
    assert_eq!(again.series.q, run.series.q, "seeded: the same run twice");
}

/// Under noise, quantisation, saturation and delay every controller still runs the whole
/// paper scenario, the adaptive ones still 5× below CTC's error after the load (noise through
/// Slotine–Li's K_D = 120 costs it about half of its 10× margin).
#[test]
fn controllers_cope_with_the_realistic_plant() {
    let s = scenario("paper_realistic.toml");
    let ctc = run(&s, ControllerKind::Ctc).metrics;
    for kind in [ControllerKind::Actc, ControllerKind::SlotineLi] {
        let m = run(&s, kind).metrics;
        assert!(!m.diverged, "{kind:?} diverged at {:?}", m.diverged_at);
        assert!(
            rms(&m.rms_error_after) * 5.0 < rms(&ctc.rms_error_after),
            "{kind:?}"
        );
        for (j, t) in m.max_torque.iter().enumerate() {
            assert!(
                *t <= [160.0, 80.0][j],
                "{kind:?}: torque {t} beyond the limit"
            );
        }
    }
}

/// `symdyn sweep` end to end: one row per grid point and controller with the varied keys'
/// values, shards that merge into exactly the unsharded file, and bad keys named.
#[test]
fn sweep_runs_the_grid_and_shards_merge_exactly() {
    let base = std::env::temp_dir().join(format!("symdyn-sweep-{}", std::process::id()));
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let run = |extra: &[&str]| {
        let mut args = vec!["sweep", paper.to_str().unwrap()];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .args(&args)
            .output()
            .unwrap()
    };
    let dir = |name: &str| base.join(name).to_string_lossy().into_owned();
    let grid = [
        "--vary",
        "payload.mass=0:4:2",
        "--vary",
        "payload.time=4,6",
        "--controller",
        "ctc",
        "--quiet",
    ];
    let full = run(&[&grid[..], &["--out", &dir("full")]].concat());
    assert!(
        full.status.success(),
        "{}",
        String::from_utf8_lossy(&full.stderr)
    );
    let text = std::fs::read_to_string(base.join("full/sweep.csv")).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert!(rows[0].starts_with("point,payload.mass,payload.time,controller,rms_error_before_1"));
    assert_eq!(rows.len(), 1 + 6, "3 masses × 2 times, one controller");
    assert!(rows[6].starts_with("5,4,6,ctc,"), "{}", rows[6]);
    for i in 0..2 {
        let shard = format!("{i}/2");
        let o = run(&[
            &grid[..],
            &["--out", &dir(&format!("s{i}")), "--shard", &shard],
        ]
        .concat());
        assert!(o.status.success());
    }
    let merged = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args([
            "sweep",
            "merge",
            &dir("s0"),
            &dir("s1"),
            "--out",
            &dir("merged"),
        ])
        .output()
        .unwrap();
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(base.join("merged/sweep.csv")).unwrap(),
        text
    );
    assert!(base.join("full/heatmap_rms_ctc.png").is_file());
    // A third key slices the maps, one pair per value; past 12 slices one pair holds the
    // worst value over them.
    let sliced = run(&[
        &grid[..],
        &[
            "--vary",
            "controllers.ctc.kp=100,200",
            "--out",
            &dir("sliced"),
        ],
    ]
    .concat());
    assert!(sliced.status.success());
    for what in ["rms", "settling"] {
        for kp in [100, 200] {
            let f = format!("sliced/heatmap_{what}_ctc_controllers.ctc.kp={kp}.png");
            assert!(base.join(&f).is_file(), "{f}");
        }
    }
    let many = run(&[
        "--vary",
        "payload.mass=2",
        "--vary",
        "payload.time=4",
        "--vary",
        "controllers.ctc.kp=100:1300:100",
        "--controller",
        "ctc",
        "--quiet",
        "--out",
        &dir("worst"),
    ]);
    assert!(many.status.success());
    let mut maps: Vec<String> = std::fs::read_dir(base.join("worst"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    maps.sort();
    assert_eq!(maps, ["heatmap_rms_ctc.png", "heatmap_settling_ctc.png"]);
    let bad = run(&["--vary", "controllers.ctc.nope.x=1,2", "--out", &dir("bad")]);
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && msg.contains("controllers.ctc.nope.x"),
        "{msg}"
    );
    let bad = run(&["--vary", "payload.mass=3:1:1", "--out", &dir("bad")]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("stop ≥ start"));
    std::fs::remove_dir_all(&base).ok();
}
