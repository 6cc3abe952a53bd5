//! The paper's arm against the textbook closed form (Spong, Hutchinson & Vidyasagar): M, C, g of
//! a 2R arm with centres of mass at mid-link and slender-rod inertia, gravity along −y.
//!
//! The paper's a12 omits I2 + m2 lc2² (a typo; with it M is not even the Hessian of the kinetic
//! energy) and prints g with a leading −g (a sign slip: with q measured from the x axis and
//! gravity along −y, raising a link costs positive torque). symdyn follows the textbook.

use symdyn::prelude::*;
use symdyn_shipped::Planar2r;

use crate::common::*;

#[test]
fn matches_textbook_closed_form() {
    let (m1, m2, l1, l2) = (1.0, 1.0, 1.0, 1.0);
    let (lc1, lc2) = (l1 / 2.0, l2 / 2.0);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
    let g0 = 9.81;
    let theta = Planar2r::NOMINAL_PARAMS;
    let mut rng = rng(11);
    for _ in 0..50 {
        let q = vector::<2>(&mut rng, 3.2);
        let qd = vector::<2>(&mut rng, 2.0);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
        let m12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let m22 = i2 + m2 * lc2 * lc2;
        let h = -m2 * l1 * lc2 * s2;
        let c = [h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0];
        let g = [
            (m1 * lc1 + m2 * l1) * g0 * q[0].cos() + m2 * lc2 * g0 * (q[0] + q[1]).cos(),
            m2 * lc2 * g0 * (q[0] + q[1]).cos(),
        ];
        assert_close(
            "M",
            &flat(&Planar2r.mass_matrix(&q, &theta)),
            &[m11, m12, m12, m22],
            1e-14,
            Some(m11),
        );
        assert_close(
            "C",
            &flat(&Planar2r.coriolis_matrix(&q, &qd, &theta)),
            &c,
            1e-14,
            Some(4.0),
        );
        assert_close(
            "g",
            &Planar2r.gravity(&q, &theta),
            &g,
            1e-14,
            Some(15.0 * g0),
        );
        // The paper's a12 is not the mass matrix: it misses I2 + m2 lc2² = 1/3.
        let paper_a12 = m2 * (l1 * l2 / 2.0) * c2;
        assert!(
            (Planar2r.mass_matrix(&q, &theta)[0][1] - paper_a12 - (i2 + m2 * lc2 * lc2)).abs()
                < 1e-14
        );
    }
}

#[test]
fn end_effector_is_at_the_tip() {
    let q = [0.3, -0.8];
    let p = Planar2r
        .frame_pose(&q, Planar2r.frame_index("ee").unwrap())
        .unwrap();
    let x = q[0].cos() + (q[0] + q[1]).cos();
    let y = q[0].sin() + (q[0] + q[1]).sin();
    assert_close("ee", &p.translation, &[x, y, 0.0], 1e-15, Some(1.0));
}
