//! Robots brought the way a user brings one: `symdyn::robot!` on a URDF of the tests' own
//! (`tests/robots/gripper.urdf`, two mimic joints), and on the shipped UR5's description for
//! its batched Y in every variant; plus the nalgebra views' orientation.

use symdyn::prelude::*;

use crate::common::*;

symdyn::robot!(
    Gripper,
    "tests/robots/gripper.urdf",
    functions(all),
    variants(avx512, x8)
);

// The same URDF with the task-space functions of one link only.
symdyn::robot!(
    GripperFinger,
    "tests/robots/gripper.urdf",
    functions(poses),
    variants(),
    frames(finger_right)
);

/// `frames(..)` in the macro: the picked link's J is the one every frame's code gives (a mimic
/// link: its coordinate's column carries the multiplier −1), and a frame not picked panics
/// with the fix rather than returning a wrong value.
#[test]
fn macro_frames_pick_the_task_space_functions() {
    let f = GripperFinger.frame_index("finger_right").unwrap();
    assert_eq!(Gripper.frame_index("finger_right"), Some(f));
    let q = [0.4, 0.02];
    assert_eq!(
        GripperFinger.frame_jacobian(f, &q),
        Gripper.frame_jacobian(f, &q)
    );
    let other = GripperFinger.frame_index("arm").unwrap();
    let e = std::panic::catch_unwind(|| GripperFinger.frame_jacobian(other, &q)).unwrap_err();
    let message = e.downcast_ref::<&str>().copied().unwrap_or_default();
    assert!(
        message.contains("`arm`") && message.contains("frames(..)"),
        "{message}"
    );
}

#[test]
fn macro_robot_counts_only_independent_joints() {
    assert_eq!(Gripper::JOINT_NAMES, ["j1", "j_left"]);
    assert_eq!(Gripper::BODIES.len(), 4);
    assert_eq!(Gripper::PARAM_NAMES.len(), 40);
    let mimics: Vec<(&str, usize, f64, f64)> = Gripper::BODIES
        .iter()
        .filter(|b| b.is_mimic())
        .map(|b| (b.joint, b.coordinate, b.multiplier, b.offset))
        .collect();
    assert_eq!(mimics, [("j_tilt", 0, 0.5, 0.1), ("j_right", 1, -1.0, 0.0)]);
}

#[test]
fn macro_robot_carries_the_readers_warnings() {
    let w = Gripper::WARNINGS.join("\n");
    for kind in ["<gazebo>", "<transmission>", "xacro", "root body `base`"] {
        assert!(w.contains(kind), "no warning about {kind} in\n{w}");
    }
}

/// The mimic joints move as URDF says: j_right = −j_left (the finger slides the other way
/// along the palm's y axis) and j_tilt = 0.5 j1 + 0.1 (a rotation about the wrist's x).
#[test]
fn mimic_joints_follow_their_joint() {
    let bodies = |q: [f64; 2]| Gripper.body_pose_array(&q);
    let (a, b) = (bodies([0.3, 0.0]), bodies([0.3, 0.01]));
    let palm_y = [0, 1, 2].map(|i| a[1].rotation[i][1]);
    for i in 0..3 {
        let left = b[2].translation[i] - a[2].translation[i];
        let right = b[3].translation[i] - a[3].translation[i];
        assert!(
            (left - 0.01 * palm_y[i]).abs() < 1e-15,
            "left finger moves +0.01 along y"
        );
        assert!(
            (right + 0.01 * palm_y[i]).abs() < 1e-15,
            "right finger moves −0.01 along y"
        );
    }
    // The wrist's rotation relative to the arm is its origin rotation times Rx(0.5 q1 + 0.1).
    let q1 = 0.3;
    let rel = |p: &symdyn::Pose, c: &symdyn::Pose| -> [[f64; 3]; 3] {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|k| p.rotation[k][i] * c.rotation[k][j]).sum())
        })
    };
    let r = rel(&a[0], &a[1]);
    let (s0, c0) = 0.2f64.sin_cos();
    let (s, c) = (0.5 * q1 + 0.1f64).sin_cos();
    // Rx(0.2) Rx(0.5 q1 + 0.1) = Rx(0.2 + 0.5 q1 + 0.1).
    let (st, ct) = (s0 * c + c0 * s, c0 * c - s0 * s);
    let expect = [[1.0, 0.0, 0.0], [0.0, ct, -st], [0.0, st, ct]];
    assert_close(
        "wrist rotation",
        &r.concat(),
        &expect.concat(),
        1e-14,
        Some(1.0),
    );
}

/// The nalgebra views keep rows as rows: C is not symmetric, so a transposed C fails
/// τ = M q̈ + C q̇ + g by far more than rounding.
#[test]
fn nalgebra_views_are_not_transposed() {
    let _variant = crate::common::same_variant();
    let mut rng = rng(11);
    let q = vector::<2>(&mut rng, 2.0);
    let qd = vector::<2>(&mut rng, 2.0);
    let qdd = vector::<2>(&mut rng, 2.0);
    let theta = Gripper::NOMINAL_PARAMS;
    let c = Gripper.coriolis_smatrix(&q, &qd, &theta);
    let rows = Gripper.coriolis_matrix(&q, &qd, &theta);
    assert!(
        (rows[0][1] - rows[1][0]).abs() > 1e-6,
        "the test needs an asymmetric C"
    );
    assert_eq!(c[(0, 1)], rows[0][1]);
    let m = Gripper.mass_smatrix(&q, &theta);
    let g = Gripper.gravity_svector(&q, &theta);
    let tau = m * nalgebra::SVector::from(qdd) + c * nalgebra::SVector::from(qd) + g;
    let direct = Gripper.inverse_dynamics_svector(&q, &qd, &qdd, &theta);
    assert_close(
        "M q̈ + C q̇ + g",
        tau.as_slice(),
        direct.as_slice(),
        1e-12,
        None,
    );
    let y = Gripper.regressor_smatrix(&q, &qd, &qdd);
    let y_theta = y * nalgebra::SVector::from(theta);
    assert_close("Y θ", y_theta.as_slice(), direct.as_slice(), 1e-12, None);
}

// A six-joint arm's regressor and its batched form alone: large enough (400 operations or more)
// that the batched form writes its register bodies straight into the output.
symdyn::robot!(
    ArmRegressor,
    "generated/robots/ur5.toml",
    functions(regressor),
    variants(avx512, x8)
);

/// Each lane of the batched Y equals the scalar Y of its state, in every variant the CPU can
/// run: the AVX-512 body on `Zmm8`, the AVX2 one on `Ymm4` (two passes, each writing one half
/// of every entry, the first the structural zeros), and the portable one (the scalar Y per
/// state). They run the same products and sums as the scalar Y of the variant, so they agree
/// to its rounding, 1e-14 of the largest entry (see `batched_equal_scalar`); an entry a pass
/// left unwritten or wrote to the wrong lane would be off by the entry itself.
#[test]
fn batched_regressor_equals_the_scalar_one_in_every_variant() {
    let _switch = switch_variants();
    let mut rng = rng(41);
    let states: Vec<[[f64; 6]; 3]> = (0..8)
        .map(|_| std::array::from_fn(|k| vector::<6>(&mut rng, [3.0, 2.0, 2.0][k])))
        .collect();
    let (q, qd, qdd) = (
        lanes_of(&states, 0),
        lanes_of(&states, 1),
        lanes_of(&states, 2),
    );
    let check = |variant: &str| {
        let y8 = ArmRegressor.regressor_x8(&q, &qd, &qdd);
        for (l, [ql, qdl, qddl]) in states.iter().enumerate() {
            let ys: Vec<f64> = ArmRegressor
                .regressor(ql, qdl, qddl)
                .iter()
                .flatten()
                .copied()
                .collect();
            let yl: Vec<f64> = y8.iter().flat_map(|r| r.iter().map(|x| x[l])).collect();
            assert_close(
                &format!("{variant} Y x8 lane {l}"),
                &yl,
                &ys,
                1e-14,
                Some(max_abs(&ys)),
            );
        }
    };
    check("fastest");
    symdyn::allow_avx512(false);
    check("AVX2");
    symdyn::allow_avx2(false);
    check("portable");
    symdyn::allow_avx2(true);
    symdyn::allow_avx512(true);
}
