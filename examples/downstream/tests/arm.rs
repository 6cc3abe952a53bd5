//! The user's view: both routes compile, agree to the bit, and give dynamics that pass the
//! identities a user would check first.

use downstream::{built::MyArm, MacroArm};
use symdyn::dynamics::reference;
use symdyn::prelude::*;

const Q: [f64; 4] = [0.3, -0.7, 1.1, 0.02];
const QD: [f64; 4] = [0.5, -0.2, 0.9, 0.01];
const QDD: [f64; 4] = [-1.0, 0.4, 0.3, -0.05];

#[test]
fn mimic_finger_is_not_a_coordinate() {
    assert_eq!(
        MacroArm::JOINT_NAMES,
        ["waist", "shoulder_pitch", "elbow", "finger_a_joint"]
    );
    assert_eq!(MacroArm::BODIES.len(), 5);
    assert_eq!(MacroArm::PARAM_NAMES.len(), 50);
    assert!(MacroArm::WARNINGS.iter().any(|w| w.contains("<gazebo>")));
}

#[test]
fn macro_and_build_script_agree_to_the_bit() {
    let theta = MacroArm::NOMINAL_PARAMS;
    assert_eq!(theta, MyArm::NOMINAL_PARAMS);
    assert_eq!(
        MacroArm.inverse_dynamics(&Q, &QD, &QDD, &theta),
        MyArm.inverse_dynamics(&Q, &QD, &QDD, &theta)
    );
    assert_eq!(
        MacroArm.mass_matrix(&Q, &theta),
        MyArm.mass_matrix(&Q, &theta)
    );
    assert_eq!(
        MacroArm.regressor(&Q, &QD, &QDD),
        MyArm.regressor(&Q, &QD, &QDD)
    );
}

/// τ = M q̈ + C q̇ + g = Y θ, and both equal symdyn's numeric Newton–Euler reference (which
/// shares no code with the generated functions), to 1e-12 relative.
#[test]
fn dynamics_agree_with_the_reference() {
    let theta = MyArm::NOMINAL_PARAMS;
    let tau = MyArm.inverse_dynamics_svector(&Q, &QD, &QDD, &theta);
    let m = MyArm.mass_smatrix(&Q, &theta);
    let c = MyArm.coriolis_smatrix(&Q, &QD, &theta);
    let g = MyArm.gravity_svector(&Q, &theta);
    let sum =
        m * symdyn::nalgebra::SVector::from(QDD) + c * symdyn::nalgebra::SVector::from(QD) + g;
    let y = MyArm.regressor_smatrix(&Q, &QD, &QDD) * symdyn::nalgebra::SVector::from(theta);
    let r = reference::rnea(MyArm::BODIES, MyArm::GRAVITY, &Q, &QD, &QDD, &theta);
    let scale = tau.amax();
    for i in 0..4 {
        assert!((sum[i] - tau[i]).abs() < 1e-12 * scale, "M q̈ + C q̇ + g");
        assert!((y[i] - tau[i]).abs() < 1e-12 * scale, "Y θ");
        assert!(
            (r[i] - tau[i]).abs() < 1e-12 * scale,
            "reference RNEA: {} vs {}",
            r[i],
            tau[i]
        );
    }
    assert!(m.cholesky().is_some(), "M is positive definite");
}
