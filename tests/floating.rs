//! The floating-base proofs, for every floating robot: the numeric Newton–Euler reference,
//! τ = M a + C v + g = Y θ, the forward dynamics, Ṁ − 2C skew and the power balance by finite
//! differences through `integrate`, the frame Jacobians, centre of mass and centroidal momentum
//! against finite differences and the reference, and momentum conservation in zero gravity.

use symdyn::dynamics::reference;
use symdyn::floating::rotation;
use symdyn::simulation::floating::rk4_step;
use symdyn::FloatingRobot;

use crate::common::{rng, vector};

symdyn::robot!(Floating3r, "tests/robots/floating_3r.toml");
// Limb families that hang from different bodies: four fingers in lanes, two per palm.
symdyn::robot!(TwoHands, "tests/robots/two_hands.toml");
// A fixed-base URDF freed by the macro's `floating` (its root link, massless, carries the
// column fixed to it).
symdyn::robot!(FloatingRrbot, "generated/robots/rrbot.urdf", floating);

/// A random state: a unit quaternion, joints within ±1.5, v and a within ±1.
fn state<const NQ: usize, const NV: usize>(seed: u64) -> ([f64; NQ], [f64; NV], [f64; NV]) {
    let mut r = rng(seed);
    let mut q: [f64; NQ] = vector(&mut r, 1.5);
    let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
    for x in &mut q[3..7] {
        *x /= n;
    }
    (q, vector(&mut r, 1.0), vector(&mut r, 1.0))
}

fn mat_vec<const R: usize, const C: usize>(m: &[[f64; C]; R], x: &[f64; C]) -> [f64; R] {
    std::array::from_fn(|i| (0..C).map(|j| m[i][j] * x[j]).sum())
}

fn max_abs(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0, |a, b| a.max(b.abs()))
}

/// |a − b|∞ ≤ tol · max(1, |b|∞).
fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let scale = max_abs(b.iter().copied()).max(1.0);
    let err = max_abs(a.iter().zip(b).map(|(x, y)| x - y));
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} at scale {scale:e}\n{a:?}\n{b:?}"
    );
}

/// τ against the numeric reference, which shares no code with the derivation (world
/// coordinates, nalgebra); 1e-11 relative: both are exact up to rounding of a few hundred
/// operations.
fn matches_reference<
    R: FloatingRobot<NQ, NV, P>,
    const NQ: usize,
    const NV: usize,
    const P: usize,
>(
    r: &R,
) {
    let theta = r.nominal_params();
    for seed in 0..20 {
        let (q, v, a) = state::<NQ, NV>(seed);
        let tau = r.inverse_dynamics(&q, &v, &a, &theta);
        let want = reference::rnea_floating(r.bodies(), r.gravity_vector(), &q, &v, &a, &theta);
        close(&tau, &want, 1e-11, "τ against the reference");
    }
}

/// τ = M a + C v + g = Y θ = Y_sl(q, v, v, a) θ, and the forward dynamics inverts τ.
fn identities<R: FloatingRobot<NQ, NV, P>, const NQ: usize, const NV: usize, const P: usize>(
    r: &R,
) {
    let theta = r.nominal_params();
    for seed in 100..120 {
        let (q, v, a) = state::<NQ, NV>(seed);
        let tau = r.inverse_dynamics(&q, &v, &a, &theta);
        let (m, c, g) = (
            r.mass_matrix(&q, &theta),
            r.coriolis_matrix(&q, &v, &theta),
            r.gravity(&q, &theta),
        );
        let (ma, cv) = (mat_vec(&m, &a), mat_vec(&c, &v));
        let sum: Vec<f64> = (0..NV).map(|i| ma[i] + cv[i] + g[i]).collect();
        close(&sum, &tau, 1e-12, "M a + C v + g = τ");
        close(
            &mat_vec(&r.regressor(&q, &v, &a), &theta),
            &tau,
            1e-12,
            "Y θ = τ",
        );
        let sl = mat_vec(&r.regressor_sl(&q, &v, &v, &a), &theta);
        close(&sl, &tau, 1e-12, "Y_sl(q, v, v, a) θ = τ");
        // A reference velocity apart from v: M a + C(q, v) v_r + g.
        let (_, vr, _) = state::<NQ, NV>(seed + 1000);
        let cvr = mat_vec(&c, &vr);
        let want: Vec<f64> = (0..NV).map(|i| ma[i] + cvr[i] + g[i]).collect();
        close(
            &mat_vec(&r.regressor_sl(&q, &v, &vr, &a), &theta),
            &want,
            1e-12,
            "Y_sl",
        );
        let back = r.forward_dynamics(&q, &v, &tau, &theta);
        close(&back, &a, 1e-9, "forward dynamics inverts τ");
        for i in 0..NV {
            for j in 0..NV {
                assert_eq!(m[i][j], m[j][i], "M symmetric");
            }
        }
    }
}

/// Ṁ − 2C is skew, with Ṁ by central differences along q ⊕ v t (error O(h²) ≈ 1e-10 of M's
/// scale at h = 1e-5, and rounding ~1e-16 / h); the power balance dT/dt = vᵀ (τ − g) along a
/// trajectory whose a is the forward dynamics of τ; and vᵀ g = dV/dt, V = −m g·c.
fn finite_differences<
    R: FloatingRobot<NQ, NV, P>,
    const NQ: usize,
    const NV: usize,
    const P: usize,
>(
    r: &R,
) {
    let theta = r.nominal_params();
    let h = 1e-5;
    for seed in 200..210 {
        let (q, v, tau) = state::<NQ, NV>(seed);
        let (qp, qm) = (r.integrate(&q, &v, h), r.integrate(&q, &v, -h));
        let (mp, mm) = (r.mass_matrix(&qp, &theta), r.mass_matrix(&qm, &theta));
        let c = r.coriolis_matrix(&q, &v, &theta);
        let scale = max_abs(r.mass_matrix(&q, &theta).concat()).max(1.0);
        for i in 0..NV {
            for j in 0..NV {
                let s = |i: usize, j: usize| (mp[i][j] - mm[i][j]) / (2.0 * h) - 2.0 * c[i][j];
                let sym = s(i, j) + s(j, i);
                assert!(sym.abs() < 1e-6 * scale, "Ṁ − 2C skew: ({i}, {j}) {sym:e}");
            }
        }
        // Power: T = ½ vᵀ M v at (q ⊕ ±v h, v ± a h).
        let a = r.forward_dynamics(&q, &v, &tau, &theta);
        let energy = |q: &[f64; NQ], v: &[f64; NV]| {
            let mv = mat_vec(&r.mass_matrix(q, &theta), v);
            0.5 * (0..NV).map(|i| v[i] * mv[i]).sum::<f64>()
        };
        let vp: [f64; NV] = std::array::from_fn(|i| v[i] + a[i] * h);
        let vm: [f64; NV] = std::array::from_fn(|i| v[i] - a[i] * h);
        let dt_energy = (energy(&qp, &vp) - energy(&qm, &vm)) / (2.0 * h);
        let g = r.gravity(&q, &theta);
        let power: f64 = (0..NV).map(|i| v[i] * (tau[i] - g[i])).sum();
        let tol = 1e-6 * power.abs().max(1.0);
        assert!(
            (dt_energy - power).abs() < tol,
            "dT/dt {dt_energy} vs vᵀ(τ − g) {power}"
        );
        // Gravity's power: vᵀ g = dV/dt with V = −m g · c.
        let mass: f64 = theta.chunks(10).map(|b| b[0]).sum();
        let grav = r.gravity_vector();
        let potential = |q: &[f64; NQ]| {
            let c = r.center_of_mass(q, &theta);
            -mass * (0..3).map(|k| grav[k] * c[k]).sum::<f64>()
        };
        let dv = (potential(&qp) - potential(&qm)) / (2.0 * h);
        let vg: f64 = (0..NV).map(|i| v[i] * g[i]).sum();
        assert!(
            (dv - vg).abs() < 1e-6 * vg.abs().max(1.0),
            "dV/dt {dv} vs vᵀ g {vg}"
        );
    }
}

/// Whether frame `f` has a generated Jacobian by default: every frame up to 8 joints, the named
/// frames beyond.
fn generated<R: FloatingRobot<NQ, NV, P>, const NQ: usize, const NV: usize, const P: usize>(
    r: &R,
    f: usize,
) -> bool {
    NV - 6 <= 8 || f < r.frames().len()
}

type Pose3 = ([[f64; 3]; 3], [f64; 3]);

/// World pose of frame `f` (named frames, then bodies), as `frame_pose` gives it.
fn frame_pose<R: FloatingRobot<NQ, NV, P>, const NQ: usize, const NV: usize, const P: usize>(
    r: &R,
    q: &[f64; NQ],
    f: usize,
) -> Pose3 {
    let p = r.frame_pose(q, f).expect("a frame of the robot");
    (p.rotation, p.translation)
}

/// Each frame's J v against the finite difference of its world pose along q ⊕ v t, its J̇ v
/// against that of J v, the
/// centroidal momentum A_G v against the reference's momentum moved to the centre of mass,
/// and its linear part against m ċ.
fn kinematics<R: FloatingRobot<NQ, NV, P>, const NQ: usize, const NV: usize, const P: usize>(
    r: &R,
) {
    let theta = r.nominal_params();
    let h = 1e-6;
    let count = r.frames().len() + r.bodies().len();
    for seed in 300..305 {
        let (q, v, _) = state::<NQ, NV>(seed);
        let (qp, qm) = (r.integrate(&q, &v, h), r.integrate(&q, &v, -h));
        assert!(r.frame_pose(&q, count).is_none(), "a frame past the last");
        for frame in (0..count).filter(|&f| generated(r, f)) {
            let jv = mat_vec(&r.frame_jacobian(frame, &q), &v);
            let (pp, pm, p0) = (
                frame_pose(r, &qp, frame),
                frame_pose(r, &qm, frame),
                frame_pose(r, &q, frame),
            );
            let dp: Vec<f64> = (0..3).map(|k| (pp.1[k] - pm.1[k]) / (2.0 * h)).collect();
            close(&jv[..3], &dp, 1e-7, "J v linear = ṗ");
            // ω from Ṙ Rᵀ, the skew part.
            let rdot = |i: usize, j: usize| (pp.0[i][j] - pm.0[i][j]) / (2.0 * h);
            let w = |i: usize, j: usize| (0..3).map(|k| rdot(i, k) * p0.0[j][k]).sum::<f64>();
            let omega = [w(2, 1), w(0, 2), w(1, 0)];
            close(&jv[3..], &omega, 1e-7, "J v angular = ω");
            close(
                &r.frame_velocity(frame, &q, &v),
                &jv,
                1e-12,
                "frame_velocity = J v",
            );
            // J̇ v = d/dt (J(q(t)) v) along q ⊕ v t, v held: central differences (error
            // O(h²) and rounding ~1e-10 of the scale at h = 1e-6).
            let (jp, jm) = (
                mat_vec(&r.frame_jacobian(frame, &qp), &v),
                mat_vec(&r.frame_jacobian(frame, &qm), &v),
            );
            let jdot_v: Vec<f64> = (0..6).map(|k| (jp[k] - jm[k]) / (2.0 * h)).collect();
            let bias = r.frame_acceleration_bias(frame, &q, &v);
            close(&bias, &jdot_v, 1e-6, "J̇ v by finite differences");
        }
        let ag = mat_vec(&r.centroidal_momentum_matrix(&q, &theta), &v);
        let (lin, ang0) = reference::momentum_floating(r.bodies(), &q, &v, &theta);
        let c = r.center_of_mass(&q, &theta);
        let c = symdyn::nalgebra::Vector3::from(c);
        let ang = ang0 - c.cross(&lin);
        let want = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
        close(&ag, &want, 1e-11, "A_G v = h_G");
        let mass: f64 = theta.chunks(10).map(|b| b[0]).sum();
        let (cp, cm) = (r.center_of_mass(&qp, &theta), r.center_of_mass(&qm, &theta));
        let mc: Vec<f64> = (0..3).map(|k| mass * (cp[k] - cm[k]) / (2.0 * h)).collect();
        close(&ag[..3], &mc, 1e-7, "A_G's linear rows = m ċ");
    }
}

/// In zero gravity with no wrench on the base, the momentum of the whole robot is conserved
/// while PD joint torques swing the joints for 10 s (RK4, 1 ms). The reference's world
/// momentum is the measure: to 1e-9 relative, the integrator's error (O(dt⁴)) is far below it.
fn conserves_momentum<
    R: FloatingRobot<NQ, NV, P>,
    const NQ: usize,
    const NV: usize,
    const P: usize,
>(
    r: &R,
) {
    let theta = r.nominal_params();
    let (mut q, mut v, _) = state::<NQ, NV>(400);
    for x in &mut v {
        *x *= 0.3;
    }
    let momentum = |q: &[f64; NQ], v: &[f64; NV]| {
        let (l, k) = reference::momentum_floating(r.bodies(), q, v, &theta);
        [l.x, l.y, l.z, k.x, k.y, k.z]
    };
    let h0 = momentum(&q, &v);
    let scale = max_abs(h0);
    let dt = 1e-3;
    // PD gains of a 2 rad/s, 0.7-damped loop on each joint's effective inertia 1/(M⁻¹)_ii (what
    // the joint feels with the base and the other joints free), so that every robot moves at
    // the same pace whatever its size, and no loop is stiffer than the step.
    let m_inv = symdyn::spd_inverse(&r.mass_matrix(&q, &theta));
    let m0: [[f64; NV]; NV] = std::array::from_fn(|i| {
        std::array::from_fn(|j| if i == j { 1.0 / m_inv[i][i] } else { 0.0 })
    });
    let torque = |t: f64, q: &[f64; NQ], v: &[f64; NV]| -> [f64; NV] {
        let g = r.gravity(q, &theta);
        std::array::from_fn(|i| {
            // Gravity is cancelled (the description's is not zero); the base gets nothing else.
            let joint = if i >= 6 {
                let target = 0.8 * (1.3 * t + i as f64).sin();
                m0[i][i] * (4.0 * (target - q[i + 1]) - 2.8 * v[i])
            } else {
                0.0
            };
            joint + g[i]
        })
    };
    let mut worst: f64 = 0.0;
    for k in 0..10_000 {
        let t = k as f64 * dt;
        (q, v) = rk4_step(r, &q, &v, &theta, dt, |s, q, v| torque(t + s, q, v));
        let h = momentum(&q, &v);
        worst = worst.max(max_abs((0..6).map(|i| h[i] - h0[i])) / scale);
    }
    let moved = max_abs((6..NV).map(|i| v[i]));
    assert!(moved > 0.1, "the joints moved: |q̇|∞ = {moved}");
    assert!(worst < 1e-9, "momentum drifted by {worst:e} relative");
    let r0 = rotation([q[3], q[4], q[5], q[6]]);
    assert!(r0.iter().flatten().all(|x| x.is_finite()));
}

/// The AVX2 and the portable variants agree on τ, M, the forward dynamics, A_G and Y. Where a robot has
/// isomorphic limbs (Solo 12's legs, the G1's legs and arms) these compute them in four lanes,
/// in one AVX register or two SSE2 ones, products fused or not: each must be the graph's value
/// to rounding (1e-12 relative; the forward dynamics solves with M, 1e-10), and the portable τ
/// must match the reference as the AVX2 one does.
fn variants_agree<R: FloatingRobot<NQ, NV, P>, const NQ: usize, const NV: usize, const P: usize>(
    r: &R,
) {
    let _only = crate::common::switch_variants();
    let theta = r.nominal_params();
    let run = || -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
        (0..8)
            .map(|seed| {
                let (q, v, a) = state::<NQ, NV>(seed);
                let tau = r.inverse_dynamics(&q, &v, &a, &theta).to_vec();
                let m = r
                    .mass_matrix(&q, &theta)
                    .iter()
                    .flatten()
                    .copied()
                    .collect();
                let fd = r.forward_dynamics(&q, &v, &tau.clone().try_into().unwrap(), &theta);
                let ag = r.centroidal_momentum_matrix(&q, &theta);
                let y = r.regressor(&q, &v, &a).iter().flatten().copied().collect();
                (
                    tau,
                    m,
                    fd.to_vec(),
                    ag.iter().flatten().copied().collect(),
                    y,
                )
            })
            .collect()
    };
    let fast = run();
    symdyn::allow_avx2(false);
    let portable = run();
    let (q, v, a) = state::<NQ, NV>(3);
    let tau = r.inverse_dynamics(&q, &v, &a, &theta);
    symdyn::allow_avx2(true);
    let want = reference::rnea_floating(r.bodies(), r.gravity_vector(), &q, &v, &a, &theta);
    close(&tau, &want, 1e-11, "portable τ against the reference");
    for ((t1, m1, f1, g1, y1), (t2, m2, f2, g2, y2)) in fast.iter().zip(&portable) {
        close(g2, g1, 1e-12, "portable A_G against AVX2");
        close(y2, y1, 1e-12, "portable Y against AVX2");
        close(t2, t1, 1e-12, "portable τ against AVX2");
        close(m2, m1, 1e-12, "portable M against AVX2");
        close(f2, f1, 1e-10, "portable forward dynamics against AVX2");
    }
}

macro_rules! floating_tests {
    ($module:ident, $ty:ty) => {
        mod $module {
            use super::*;
            #[test]
            fn matches_numeric_reference() {
                matches_reference(&<$ty>::default());
            }
            #[test]
            fn dynamics_identities() {
                identities(&<$ty>::default());
            }
            #[test]
            fn finite_differences_through_integrate() {
                finite_differences(&<$ty>::default());
            }
            #[test]
            fn frames_com_and_centroidal_momentum() {
                kinematics(&<$ty>::default());
            }
            #[test]
            fn variants_agree_on_tau_m_and_forward_dynamics() {
                variants_agree(&<$ty>::default());
            }
            #[test]
            fn momentum_is_conserved_in_zero_gravity() {
                conserves_momentum(&<$ty>::default());
            }
        }
    };
}

floating_tests!(floating_3r, Floating3r);
floating_tests!(rrbot_by_the_macro, FloatingRrbot);
floating_tests!(two_hands, TwoHands);
floating_tests!(solo12, symdyn_shipped::Solo12);
floating_tests!(g1, symdyn_shipped::G1);
floating_tests!(space_arm, symdyn_shipped::SpaceArm);

/// A floating description's q and v layout, and that `integrate` and `difference` are inverse.
#[test]
fn integrate_and_difference_are_inverse() {
    let r = Floating3r;
    assert_eq!((Floating3r::NQ, Floating3r::NV), (11, 10));
    assert_eq!(r.param_names()[0], "base.m");
    let (q, v, _) = state::<11, 10>(7);
    let q1 = r.integrate(&q, &v, 0.7);
    let back = r.difference(&q, &q1);
    let want: Vec<f64> = v.iter().map(|x| x * 0.7).collect();
    close(
        &back,
        &want,
        1e-12,
        "difference(q, integrate(q, v, t)) = v t",
    );
}

/// The paper's experiment in orbit: the adaptive laws recover after the capture where CTC does
/// not, the base drifts, and the momentum is conserved within each phase (1e-9 relative, the
/// integrator's error) while the capture adds the payload's.
#[test]
fn orbit_scenario() {
    use symdyn::simulation::orbit::{run_orbit, OrbitScenario};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/orbit.toml");
    let s = OrbitScenario::load(&path).expect("the shipped scenario loads");
    let runs = run_orbit(&symdyn_shipped::SpaceArm, &s, &path).expect("it runs");
    let by = |name: &str| {
        &runs
            .iter()
            .find(|r| r.controller == name)
            .expect(name)
            .metrics
    };
    for r in &runs {
        r.check().expect("no run diverges");
        let m = &r.metrics;
        assert!(
            m.momentum_drift < 1e-9,
            "{}: momentum drift {:e}",
            r.controller,
            m.momentum_drift
        );
        assert!(
            m.base_drift > 0.05,
            "{}: the base drifts ({} m)",
            r.controller,
            m.base_drift
        );
        assert!(
            m.capture_momentum > 0.1,
            "{}: the capture adds momentum",
            r.controller
        );
        assert!(
            m.rms_error_before < 1e-3,
            "{}: tracks before the capture",
            r.controller
        );
    }
    let ctc = by("ctc").rms_error_after;
    for adaptive in ["actc", "slotine-li"] {
        let a = by(adaptive).rms_error_after;
        assert!(
            a < ctc / 3.0,
            "{adaptive}: rms error after the capture {a} vs CTC's {ctc}"
        );
    } // The outputs: every sample of every run in the CSV, the metrics of each controller.
    #[cfg(feature = "report")]
    {
        let dir = std::env::temp_dir().join("symdyn-orbit-report");
        symdyn::report::orbit::write_orbit(&dir, &runs, s.payload.time).unwrap();
        for f in [
            "report.md",
            "orbit_tracking.png",
            "orbit_estimate.png",
            "orbit_base.png",
        ] {
            assert!(dir.join(f).is_file(), "{f}");
        }
        let csv = std::fs::read_to_string(dir.join("orbit.csv")).unwrap();
        let samples: usize = runs.iter().map(|r| r.t.len()).sum();
        assert_eq!(csv.lines().count(), 1 + samples);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap())
                .unwrap();
        for r in &runs {
            let got = json[&r.controller]["rms_error_after"].as_f64().unwrap();
            // JSON's decimal keeps 15 digits at least.
            let want = r.metrics.rms_error_after;
            assert!(
                (got - want).abs() <= 1e-14 * want,
                "{}: {got} vs {want}",
                r.controller
            );
        }
    }
}

/// A scenario with a wrong value names the file, the line and the field.
#[test]
fn orbit_scenario_errors_name_the_field() {
    use symdyn::simulation::orbit::OrbitScenario;
    let dir = std::env::temp_dir().join("symdyn-orbit-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/orbit.toml"),
    )
    .unwrap();
    let cases = [
        ("mass = 5.0\nframe", "mass = -1.0\nframe", "payload.mass"),
        ("dt = 0.001", "dt = 0.0", "dt"),
        ("duration = 10.0", "duration = 10.0\nspeed = 2.0", "speed"),
    ];
    for (from, to, field) in cases {
        let path = dir.join(format!("{field}.toml"));
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let e = OrbitScenario::load(&path).expect_err(field).to_string();
        assert!(e.contains(&*path.to_string_lossy()), "{e}");
        assert!(e.contains(field), "{field}: {e}");
        assert!(e.contains(':'), "{e}");
    }
    // A frame the robot does not have: found when the run starts, still with its line.
    let path = dir.join("frame.toml");
    std::fs::write(
        &path,
        good.replacen("frame = \"ee\"", "frame = \"hand\"", 1),
    )
    .unwrap();
    let s = OrbitScenario::load(&path).unwrap();
    let e = symdyn::simulation::orbit::run_orbit(&symdyn_shipped::SpaceArm, &s, &path)
        .expect_err("no frame `hand`")
        .to_string();
    let line = good.lines().position(|l| l.starts_with("frame =")).unwrap() + 1;
    let at = format!("{}:{line}: field `payload.frame`", path.display());
    assert!(
        e.contains(&at) && e.contains("`hand`") && e.contains("ee"),
        "{e}"
    );
}

/// A root link's inertia never matters on a fixed base (a warning), but a floating base moves:
/// the same non-physical inertia is an error naming the file, the line and the field.
#[test]
fn a_floating_base_is_checked_as_a_body() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/robots/gripper.urdf");
    let fixed = symdyn_derive::load(&path).expect("a fixed base only warns");
    assert!(
        fixed.warnings.iter().any(|w| w.contains("never moves")),
        "{:?}",
        fixed.warnings
    );
    let reading = symdyn_derive::Reading {
        strict: false,
        floating: true,
    };
    let e = symdyn_derive::load_as(&path, reading)
        .expect_err("a floating base is a body")
        .to_string();
    assert!(
        e.contains("gripper.urdf:8") && e.contains("`inertia`") && e.contains("base"),
        "{e}"
    );
}
