//! Calls every function of the default set of one robot, so that all of them are compiled.

use std::hint::black_box;

#[cfg(feature = "panda")]
symdyn::robot!(Arm, "robots/panda.urdf");
#[cfg(feature = "humanoid")]
symdyn::robot!(Arm, "robots/humanoid.urdf");

#[cfg(any(feature = "panda", feature = "humanoid"))]
fn run<R: symdyn::RobotDynamics<N, P> + Default, const N: usize, const P: usize>() {
    let r = R::default();
    let q = [0.1; N];
    let theta = r.nominal_params();
    let tau = r.inverse_dynamics(&q, &q, &q, &theta);
    black_box(r.mass_matrix(&q, &theta));
    black_box(r.coriolis_matrix(&q, &q, &theta));
    black_box(r.gravity(&q, &theta));
    black_box(r.regressor(&q, &q, &q));
    black_box(r.regressor_sl(&q, &q, &q, &q));
    black_box(r.forward_dynamics(&q, &q, &tau, &theta));
    black_box(r.body_poses(&q).len());
    black_box(r.frame_pose(&q, 0));
    println!("{}: {} joints, τ₀ = {:.4}", r.name(), N, tau[0]);
}

fn main() {
    #[cfg(feature = "panda")]
    run::<Arm, 7, 70>();
    #[cfg(feature = "humanoid")]
    run::<Arm, 32, 320>();
    #[cfg(not(any(feature = "panda", feature = "humanoid")))]
    println!("no robot: the empty crate's build");
}
