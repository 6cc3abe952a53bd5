//! The task-space functions of every frame: J against central differences of the frame pose
//! (the position, and the rotation through its log), J̇ q̇ against differences of J along q̇,
//! the frame velocity against J q̇, and the interpreted description against the generated code.

use crate::common::*;
use symdyn::control::rotation_log as log_so3;
use symdyn::prelude::*;
use symdyn::Pose;

/// Central-difference step: the truncation error is h²/6 · |third derivative| (≈ 1e-11 for
/// joint-space curvatures of order 1-10 on these robots) and the rounding error
/// ε · |p| / h ≈ 2e-11 for positions of order 1 m, so both sit far below the 1e-7 allowed.
const H: f64 = 1e-5;
/// Relative tolerance of a difference quotient against the exact value (see [`H`]).
const FD_TOL: f64 = 1e-7;

/// R_a R_bᵀ.
pub fn relative_rotation(a: &Pose, b: &Pose) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).map(|k| a.rotation[i][k] * b.rotation[j][k]).sum())
    })
}

fn frame_count<R: Robot<N, P> + Default, const N: usize, const P: usize>() -> usize {
    let r = R::default();
    r.frames().len() + r.bodies().len()
}

fn step<const N: usize>(q: &[f64; N], dir: &[f64; N], h: f64) -> [f64; N] {
    std::array::from_fn(|i| q[i] + h * dir[i])
}

/// J by differences of the pose: column j from q ± h e_j.
fn jacobian_by_differences<R, const N: usize, const P: usize>(
    r: &R,
    frame: usize,
    q: &[f64; N],
) -> [[f64; N]; 6]
where
    R: Kinematics<N, P>,
{
    let mut j = [[0.0; N]; 6];
    for c in 0..N {
        let e: [f64; N] = std::array::from_fn(|i| if i == c { 1.0 } else { 0.0 });
        let plus = r.frame_pose(&step(q, &e, H), frame).unwrap();
        let minus = r.frame_pose(&step(q, &e, -H), frame).unwrap();
        let w = log_so3(&relative_rotation(&plus, &minus));
        for k in 0..3 {
            j[k][c] = (plus.translation[k] - minus.translation[k]) / (2.0 * H);
            j[3 + k][c] = w[k] / (2.0 * H);
        }
    }
    j
}

/// The proofs of the task-space functions, for every frame of a robot.
pub fn frames_match_differences<R, const N: usize, const P: usize>()
where
    R: Kinematics<N, P> + FrameJacobian<N, P> + Default,
{
    let r = R::default();
    let mut rng = rng(23);
    for _ in 0..4 {
        let q = vector::<N>(&mut rng, 3.0);
        let qd = vector::<N>(&mut rng, 2.0);
        for frame in 0..frame_count::<R, N, P>() {
            let j = r.frame_jacobian(frame, &q);
            let flat_j: Vec<f64> = j.iter().flatten().copied().collect();
            let scale = Some(max_abs(&flat_j).max(1.0));
            let fd: Vec<f64> = jacobian_by_differences(&r, frame, &q)
                .iter()
                .flatten()
                .copied()
                .collect();
            assert_close("J vs pose differences", &flat_j, &fd, FD_TOL, scale);

            // v = J q̇ to rounding: the generated velocity is the same sum, reassociated.
            let jqd: [f64; 6] = std::array::from_fn(|k| (0..N).map(|c| j[k][c] * qd[c]).sum());
            let v = r.frame_velocity(frame, &q, &qd);
            let vs = Some(max_abs(&jqd).max(1.0));
            assert_close("frame velocity vs J q̇", &v, &jqd, 1e-12, vs);

            // J̇ q̇ = d/dt (J) q̇ along q(t) = q + t q̇.
            let (jp, jm) = (
                r.frame_jacobian(frame, &step(&q, &qd, H)),
                r.frame_jacobian(frame, &step(&q, &qd, -H)),
            );
            let bias_fd: [f64; 6] = std::array::from_fn(|k| {
                (0..N)
                    .map(|c| (jp[k][c] - jm[k][c]) / (2.0 * H) * qd[c])
                    .sum()
            });
            let bias = r.frame_acceleration_bias(frame, &q, &qd);
            let bs = Some(max_abs(&bias_fd).max(1.0));
            assert_close("J̇ q̇ vs differences of J", &bias, &bias_fd, FD_TOL, bs);
        }
    }
}

/// The frame indices of `frame_index`: named frames first, then links, and the pose of each
/// index is its frame's.
pub fn frame_index_covers_frames_and_links<R, const N: usize, const P: usize>()
where
    R: Kinematics<N, P> + Default,
{
    let r = R::default();
    let q = [0.3; N];
    for (i, f) in r.frames().iter().enumerate() {
        assert_eq!(r.frame_index(f.name), Some(i), "{}", f.name);
    }
    for (b, body) in r.bodies().iter().enumerate() {
        let i = r.frame_index(body.link).unwrap();
        // A link may share its name with a named frame (then the named frame wins).
        if i >= r.frames().len() {
            assert_eq!(i, r.frames().len() + b);
            assert_eq!(r.frame_pose(&q, i), r.body_pose(&q, b));
        }
    }
    assert_eq!(r.frame_index("no such frame"), None);
    assert_eq!(r.frame_pose(&q, frame_count::<R, N, P>()), None);
}

/// The interpreted description's task-space functions equal the generated ones: one graph,
/// evaluated two ways (a tape and compiled code, which fuses a few products), so to rounding.
#[cfg(feature = "interpreted")]
pub fn interpreted_frames_equal_generated<R, const N: usize, const P: usize>()
where
    R: FrameJacobian<N, P> + Default,
{
    let r = R::default();
    use symdyn::dynamics::Interpreted;
    let model = symdyn_derive::load(&description_file(r.source())).unwrap();
    let interp = Interpreted::<N, P>::new(&model).unwrap();
    let mut rng = rng(24);
    let (q, qd) = (vector::<N>(&mut rng, 3.0), vector::<N>(&mut rng, 2.0));
    for frame in 0..frame_count::<R, N, P>() {
        let a: Vec<f64> = r.frame_jacobian(frame, &q).concat();
        let b: Vec<f64> = interp.frame_jacobian(frame, &q).concat();
        assert_close("interpreted J", &b, &a, 1e-12, Some(max_abs(&a).max(1.0)));
        let (va, vb) = (
            r.frame_velocity(frame, &q, &qd),
            interp.frame_velocity(frame, &q, &qd),
        );
        assert_close(
            "interpreted J q̇",
            &vb,
            &va,
            1e-12,
            Some(max_abs(&va).max(1.0)),
        );
        let (ba, bb) = (
            r.frame_acceleration_bias(frame, &q, &qd),
            interp.frame_acceleration_bias(frame, &q, &qd),
        );
        assert_close(
            "interpreted J̇ q̇",
            &bb,
            &ba,
            1e-12,
            Some(max_abs(&ba).max(1.0)),
        );
    }
}

#[test]
fn rotation_log_inverts_known_rotations() {
    // A rotation of 0.7 rad about z, and the identity.
    let (c, s) = (0.7f64.cos(), 0.7f64.sin());
    let r = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    assert_close("log", &log_so3(&r), &[0.0, 0.0, 0.7], 1e-15, Some(1.0));
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert_eq!(log_so3(&id), [0.0; 3]);
    // 3 rad about (1, 2, 2)/3, by Rodrigues' formula: near π, where the quotient is large.
    let (a, k) = (3.0f64, [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0]);
    let r: [[f64; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let skew = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
            let kk = k[i] * k[j];
            let delta = if i == j { 1.0 } else { 0.0 };
            a.cos() * delta + a.sin() * skew[i][j] + (1.0 - a.cos()) * kk
        })
    });
    assert_close(
        "log near π",
        &log_so3(&r),
        &k.map(|x| a * x),
        1e-12,
        Some(1.0),
    );
}

/// The UR5's tool frame on a 0.1 m circle (period 4 s) at a fixed orientation, a 5 kg payload
/// attached at t = 2 s; returns the RMS position error (m) over the last period and the RMS
/// orientation error (rad) over the run after the load.
fn track_circle(controller: &str, payload: f64) -> (f64, f64) {
    use symdyn::control::{AdaptiveTaskSpace, Circle, Controller, Osc, Posture};
    use symdyn::simulation::JointTrajectory;
    use symdyn::simulation::{simulate, Integrator, Payload, Realism, Setup};
    let robot = symdyn_shipped::Ur5;
    let q0 = [0.0, -1.2, 1.5, -1.9, -1.57, 0.0];
    let tool = robot.frame_index("ee").unwrap();
    let pose = robot.frame_pose(&q0, tool).unwrap();
    let p0 = pose.translation;
    let circle = Circle {
        center: [p0[0] - 0.1, p0[1], p0[2]],
        radius: 0.1,
        period: 4.0,
        rotation: pose.rotation,
    };
    let posture = Some(Posture {
        q: q0,
        kp: 25.0,
        kd: 10.0,
    });
    let mut c: Box<dyn Controller<6, 60>> = match controller {
        "osc" => {
            let mut c = Osc::new(robot, tool, circle, [400.0; 6], [40.0; 6]);
            c.posture = posture;
            Box::new(c)
        }
        _ => {
            let theta = robot.nominal_params();
            let gamma = std::array::from_fn(|j| 2.0 * (theta[j].abs() + 1e-2));
            // K_D = 40 /s times each joint's own inertia: a uniform gain would be 4e5 /s on the
            // wrist's 1e-4 kg m², far beyond what a 1 ms zero-order hold keeps stable.
            let m = robot.mass_matrix(&q0, &theta);
            let k_d = std::array::from_fn(|i| 40.0 * m[i][i]);
            let mut c = AdaptiveTaskSpace::new(robot, tool, circle, [20.0; 6], k_d, gamma, theta);
            c.posture = posture;
            Box::new(c)
        }
    };
    let setup = Setup {
        duration: 10.0,
        dt: 1e-3,
        integrator: Integrator::Rk4,
        trajectory: q0.map(|x| JointTrajectory {
            offset: x,
            terms: vec![],
        }),
        payloads: vec![Payload {
            time: 2.0,
            mass: payload,
            frame: tool,
        }],
        initial: Some((q0, [0.0; 6])),
        max_position: 50.0,
        max_velocity: 50.0,
        tool_frame: Some(tool),
        friction: None,
        realism: Realism::default(),
    };
    let run = simulate(&robot, &setup, c.as_mut(), |_, _| {});
    run.check().unwrap();
    let s = &run.series;
    let (mut pos, mut rot, mut n_pos, mut n_rot) = (0.0, 0.0, 0, 0);
    for (k, &t) in s.t.iter().enumerate() {
        let target = circle.at(t);
        let q: [f64; 6] = std::array::from_fn(|i| s.q[k][i]);
        let (e, _) = symdyn::control::task_errors(&robot, tool, &q, &[0.0; 6], &target).unwrap();
        if t >= 6.0 {
            pos += e[..3].iter().map(|x| x * x).sum::<f64>();
            n_pos += 1;
        }
        if t >= 2.0 {
            rot += e[3..].iter().map(|x| x * x).sum::<f64>();
            n_rot += 1;
        }
    }
    ((pos / n_pos as f64).sqrt(), (rot / n_rot as f64).sqrt())
}

/// With an exact model OSC tracks the circle and holds the orientation (what is left comes from
/// the 1 ms zero-order hold: micrometres). With its model fixed it leaves a steady error after
/// the payload (Λ J M⁻¹ g lacks the load's weight, and the wrist's small inertia lets the load's
/// moment tilt the tool); the adaptive law learns the load, so its error over the last period
/// is a fraction of OSC's.
#[test]
fn adaptive_task_space_control_removes_the_payloads_cartesian_error() {
    let (free_pos, free_rot) = track_circle("osc", 0.0);
    let (osc_pos, osc_rot) = track_circle("osc", 5.0);
    let (ad_pos, ad_rot) = track_circle("adaptive", 5.0);
    eprintln!(
        "RMS errors: osc without load {free_pos:e} m, {free_rot:e} rad; with 5 kg: osc \
         {osc_pos:e} m, {osc_rot:e} rad; adaptive {ad_pos:e} m, {ad_rot:e} rad"
    );
    assert!(
        free_pos < 1e-4 && free_rot < 1e-3,
        "OSC, exact model: {free_pos} m, {free_rot} rad"
    );
    // 5 kg under K_p = 400 /s²: a steady error of millimetres at least.
    assert!(
        osc_pos > 1e-3,
        "OSC's error with the load unmodelled: {osc_pos} m"
    );
    assert!(
        ad_pos < 0.1 * osc_pos,
        "adaptive {ad_pos} m vs OSC {osc_pos} m"
    );
    assert!(
        ad_rot < 0.2 * osc_rot,
        "orientation: adaptive {ad_rot} rad vs OSC {osc_rot} rad"
    );
}

fn scenario_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// The shipped task-space scenarios as `symdyn simulate` runs them: both controllers finish,
/// and the adaptive law's Cartesian error after the 5 kg load is a fraction of OSC's (whose
/// fixed model leaves centimetres), in position and in orientation.
#[test]
fn task_scenarios_run_and_the_adaptive_law_removes_the_payload_error() {
    use symdyn::simulation::run_scenario;
    use symdyn::simulation::Scenario;
    for file in ["ur5_task.toml", "panda_task.toml"] {
        let s = Scenario::load(&scenario_path(file)).unwrap();
        let out = run_scenario(&s, None, &mut |_, _, _| {}).unwrap();
        let task = |name: &str| {
            let o = out.iter().find(|o| o.metrics.controller == name).unwrap();
            assert!(!o.metrics.diverged, "{file}: {name} diverged");
            assert_eq!(o.task_errors.len(), o.run.series.t.len());
            o.metrics.task.clone().unwrap()
        };
        let (osc, adaptive) = (task("osc"), task("adaptive-osc"));
        assert!(osc.rms_position_error_mm > 10.0, "{file}: {osc:?}");
        assert!(
            adaptive.rms_position_error_mm < 0.2 * osc.rms_position_error_mm,
            "{file}: adaptive {adaptive:?} vs osc {osc:?}"
        );
        assert!(adaptive.rms_orientation_error_deg < 0.2 * osc.rms_orientation_error_deg);
        assert!(adaptive.settling_time.is_some() && osc.settling_time.is_none());
        assert!(
            osc.min_task_eigenvalue.unwrap() > 0.0,
            "{file}: no singularity on the path"
        );
    }
}

/// A task frame the robot does not have is an error naming the field, its line and the
/// frames there are.
#[test]
fn task_scenario_with_an_unknown_frame_names_field_line_and_frames() {
    use symdyn::simulation::run_scenario;
    use symdyn::simulation::Scenario;
    let path = scenario_path("ur5_task.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("frame = \"ee\"\nradius", "frame = \"flange9\"\nradius");
    let s = Scenario::parse(&path, &text).unwrap();
    let Err(e) = run_scenario(&s, None, &mut |_, _, _| {}) else {
        panic!("an unknown task frame ran");
    };
    let line = text.lines().position(|l| l.contains("flange9")).unwrap() + 1;
    let e = e.to_string();
    assert!(
        e.contains("task.frame") && e.contains(&format!(":{line}")) && e.contains("ee"),
        "{e}"
    );
}
