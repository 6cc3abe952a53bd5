//! The per-robot proofs that the generated dynamics are right, instantiated for every robot in
//! `generated/robots/` by `for_each_robot!`: a new description is tested with no code change.

use symdyn::dynamics::reference;
use symdyn::prelude::*;

use crate::common::*;

/// Random states per property.
const SAMPLES: u64 = 25;

fn mat_vec<const N: usize>(m: &[[f64; N]; N], v: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| (0..N).map(|j| m[i][j] * v[j]).sum())
}

fn y_theta<const N: usize, const P: usize>(y: &[[f64; P]; N], theta: &[f64; P]) -> [f64; N] {
    std::array::from_fn(|i| (0..P).map(|j| y[i][j] * theta[j]).sum())
}

fn add<const N: usize>(a: &[f64; N], b: &[f64; N], s: f64) -> [f64; N] {
    std::array::from_fn(|i| a[i] + s * b[i])
}

/// M is the Hessian of the kinetic energy in q̇ (computed from body velocities, not from M).
/// T is quadratic in q̇, so central second differences with a large step are exact up to
/// rounding, which is ~1e-16·T/h²: with h = 0.5 a 1e-10 relative bound is generous.
pub fn mass_is_kinetic_hessian<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(1);
    for _ in 0..SAMPLES {
        let q = vector::<N>(&mut rng, 3.0);
        let qd = vector::<N>(&mut rng, 2.0);
        let theta = physical_params::<P>(&mut rng);
        let t = |v: &[f64; N]| reference::kinetic_energy(r.bodies(), &q, v, &theta);
        let h = 0.5;
        let mut hess = vec![0.0; N * N];
        for i in 0..N {
            for j in 0..N {
                let e = |si: f64, sj: f64| {
                    let mut v = qd;
                    v[i] += si * h;
                    v[j] += sj * h;
                    t(&v)
                };
                hess[i * N + j] =
                    (e(1.0, 1.0) - e(1.0, -1.0) - e(-1.0, 1.0) + e(-1.0, -1.0)) / (4.0 * h * h);
            }
        }
        let m = r.mass_matrix(&q, &theta);
        assert_close("M vs ∂²T/∂q̇²", &flat(&m), &hess, 1e-10, None);
    }
}

/// g is the gradient of the potential energy. Central differences with h = 1e-5 have
/// truncation error ~h²·U''' ≈ 1e-10·|U| and rounding ~1e-16·|U|/h ≈ 1e-11·|U|, so 1e-7 of
/// the energy scale bounds both with margin.
pub fn gravity_is_potential_gradient<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(2);
    for _ in 0..SAMPLES {
        let q = vector::<N>(&mut rng, 3.0);
        let theta = physical_params::<P>(&mut rng);
        let u =
            |q: &[f64; N]| reference::potential_energy(r.bodies(), r.gravity_vector(), q, &theta);
        let h = 1e-5;
        let grad: Vec<f64> = (0..N)
            .map(|i| {
                let (mut a, mut b) = (q, q);
                a[i] += h;
                b[i] -= h;
                (u(&a) - u(&b)) / (2.0 * h)
            })
            .collect();
        let scale = max_abs(&grad).max(theta[0] * 9.81);
        assert_close(
            "g vs ∂U/∂q",
            &r.gravity(&q, &theta),
            &grad,
            1e-7,
            Some(scale),
        );
    }
}

/// d/dt ∂L/∂q̇ − ∂L/∂q = τ along a smooth trajectory, with L = T − U from body velocities and
/// positions. ∂L/∂q̇ by exact quadratic differences, time and q derivatives by central
/// differences (h = 1e-4: truncation ~1e-8 relative, rounding ~1e-12/h ≈ 1e-8): bound 1e-6.
pub fn euler_lagrange_residual_vanishes<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(3);
    for _ in 0..5 {
        let theta = physical_params::<P>(&mut rng);
        let amp = vector::<N>(&mut rng, 1.5);
        let freq = vector::<N>(&mut rng, 2.0);
        let phase = vector::<N>(&mut rng, 3.0);
        let traj = |t: f64| -> ([f64; N], [f64; N], [f64; N]) {
            (
                std::array::from_fn(|i| amp[i] * (freq[i] * t + phase[i]).sin()),
                std::array::from_fn(|i| amp[i] * freq[i] * (freq[i] * t + phase[i]).cos()),
                std::array::from_fn(|i| {
                    -amp[i] * freq[i] * freq[i] * (freq[i] * t + phase[i]).sin()
                }),
            )
        };
        let lagrangian = |q: &[f64; N], qd: &[f64; N]| {
            reference::kinetic_energy(r.bodies(), q, qd, &theta)
                - reference::potential_energy(r.bodies(), r.gravity_vector(), q, &theta)
        };
        let dl_dqd = |q: &[f64; N], qd: &[f64; N]| -> [f64; N] {
            std::array::from_fn(|i| {
                let (mut a, mut b) = (*qd, *qd);
                a[i] += 0.5;
                b[i] -= 0.5;
                lagrangian(q, &a) - lagrangian(q, &b)
            })
        };
        for k in 0..8 {
            let t = 0.37 * k as f64;
            let h = 1e-4;
            let (q, qd, qdd) = traj(t);
            let (qa, qda, _) = traj(t + h);
            let (qb, qdb, _) = traj(t - h);
            let (pa, pb) = (dl_dqd(&qa, &qda), dl_dqd(&qb, &qdb));
            let dp: Vec<f64> = (0..N).map(|i| (pa[i] - pb[i]) / (2.0 * h)).collect();
            let dl_dq: Vec<f64> = (0..N)
                .map(|i| {
                    let (mut a, mut b) = (q, q);
                    a[i] += h;
                    b[i] -= h;
                    (lagrangian(&a, &qd) - lagrangian(&b, &qd)) / (2.0 * h)
                })
                .collect();
            let residual_free: Vec<f64> = (0..N).map(|i| dp[i] - dl_dq[i]).collect();
            let tau = r.inverse_dynamics(&q, &qd, &qdd, &theta);
            assert_close("d/dt ∂L/∂q̇ − ∂L/∂q vs τ", &residual_free, &tau, 1e-6, None);
        }
    }
}

/// M symmetric positive definite (Cholesky succeeds); Ṁ − 2C skew, Ṁ by central differences
/// along q̇ (h = 1e-6: error ~1e-10 relative); and τ = M q̈ + C q̇ + g.
pub fn structure<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(4);
    for _ in 0..SAMPLES {
        let q = vector::<N>(&mut rng, 3.0);
        let qd = vector::<N>(&mut rng, 2.0);
        let qdd = vector::<N>(&mut rng, 2.0);
        let theta = physical_params::<P>(&mut rng);
        let m = r.mass_matrix(&q, &theta);
        let mm = nalgebra::DMatrix::from_fn(N, N, |i, j| m[i][j]);
        assert_eq!(mm, mm.transpose(), "M is not symmetric");
        assert!(
            mm.clone().cholesky().is_some(),
            "M is not positive definite at q = {q:?}"
        );
        let h = 1e-6;
        let ma = r.mass_matrix(&add(&q, &qd, h), &theta);
        let mb = r.mass_matrix(&add(&q, &qd, -h), &theta);
        let c = r.coriolis_matrix(&q, &qd, &theta);
        let mut n = vec![0.0; N * N];
        for i in 0..N {
            for j in 0..N {
                n[i * N + j] = (ma[i][j] - mb[i][j]) / (2.0 * h) - 2.0 * c[i][j];
            }
        }
        let nt: Vec<f64> = (0..N * N).map(|k| -n[(k % N) * N + k / N]).collect();
        // Ṁ and C scale like |M| |q̇|; the central difference's rounding is ~1e-16 |M| / h.
        let scale = max_abs(&flat(&c)).max(max_abs(&flat(&m)) * max_abs(&qd));
        assert_close("Ṁ − 2C vs −(Ṁ − 2C)ᵀ", &n, &nt, 1e-7, Some(scale));
        let g = r.gravity(&q, &theta);
        let lhs: [f64; N] =
            std::array::from_fn(|i| mat_vec(&m, &qdd)[i] + mat_vec(&c, &qd)[i] + g[i]);
        assert_close(
            "M q̈ + C q̇ + g vs τ",
            &lhs,
            &r.inverse_dynamics(&q, &qd, &qdd, &theta),
            1e-12,
            None,
        );
    }
}

/// Y θ = τ; Y does not depend on θ so τ is linear in θ; each column of Y is ∂τ/∂θ_j
/// (exactly: τ is linear, so a unit step difference is exact up to rounding);
/// Y_sl(q, q̇, q̇, q̈) = Y(q, q̇, q̈) and Y_sl θ = M a + C v + g.
pub fn regressors<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(5);
    for _ in 0..SAMPLES {
        let q = vector::<N>(&mut rng, 3.0);
        let qd = vector::<N>(&mut rng, 2.0);
        let qdd = vector::<N>(&mut rng, 2.0);
        let t1 = physical_params::<P>(&mut rng);
        let t2 = physical_params::<P>(&mut rng);
        let alpha = 0.37;
        let y = r.regressor(&q, &qd, &qdd);
        let tau1 = r.inverse_dynamics(&q, &qd, &qdd, &t1);
        let tau2 = r.inverse_dynamics(&q, &qd, &qdd, &t2);
        assert_close("Y θ vs τ", &y_theta(&y, &t1), &tau1, 1e-12, None);
        let mix = add(&t1, &t2, alpha);
        assert_close(
            "τ(θ1 + α θ2) vs τ(θ1) + α τ(θ2)",
            &r.inverse_dynamics(&q, &qd, &qdd, &mix),
            &add(&tau1, &tau2, alpha),
            1e-12,
            None,
        );
        let scale = max_abs(&y.iter().flatten().copied().collect::<Vec<_>>());
        for j in 0..P {
            let mut e = t1;
            e[j] += 1.0;
            let d: Vec<f64> = (0..N)
                .map(|i| r.inverse_dynamics(&q, &qd, &qdd, &e)[i] - tau1[i])
                .collect();
            let col: Vec<f64> = (0..N).map(|i| y[i][j]).collect();
            assert_close(
                &format!("Y[:, {j}] vs ∂τ/∂θ"),
                &col,
                &d,
                1e-11,
                Some(scale.max(max_abs(&tau1))),
            );
        }
        let ysl = r.regressor_sl(&q, &qd, &qd, &qdd);
        assert_close(
            "Y_sl(q, q̇, q̇, q̈) vs Y",
            &ysl.iter().flatten().copied().collect::<Vec<_>>(),
            &y.iter().flatten().copied().collect::<Vec<_>>(),
            1e-12,
            Some(scale),
        );
        let v = vector::<N>(&mut rng, 2.0);
        let a = vector::<N>(&mut rng, 2.0);
        let m = r.mass_matrix(&q, &t1);
        let c = r.coriolis_matrix(&q, &qd, &t1);
        let g = r.gravity(&q, &t1);
        let rhs: [f64; N] = std::array::from_fn(|i| mat_vec(&m, &a)[i] + mat_vec(&c, &v)[i] + g[i]);
        assert_close(
            "Y_sl θ vs M a + C v + g",
            &y_theta(&r.regressor_sl(&q, &qd, &v, &a), &t1),
            &rhs,
            1e-12,
            None,
        );
    }
}

/// The generated code agrees with the numeric world-frame Newton–Euler and composite-rigid-body
/// reference to 1e-12 of the magnitudes involved (a few dozen flops of rounding each side).
pub fn matches_numeric_reference<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(6);
    for _ in 0..SAMPLES {
        let q = vector::<N>(&mut rng, 3.0);
        let qd = vector::<N>(&mut rng, 2.0);
        let qdd = vector::<N>(&mut rng, 2.0);
        let theta = physical_params::<P>(&mut rng);
        let tau = reference::rnea(r.bodies(), r.gravity_vector(), &q, &qd, &qdd, &theta);
        assert_close(
            "τ vs RNEA",
            &r.inverse_dynamics(&q, &qd, &qdd, &theta),
            &tau,
            1e-12,
            None,
        );
        let m = reference::crba(r.bodies(), &q, &theta);
        assert_close(
            "M vs CRBA",
            &flat(&r.mass_matrix(&q, &theta)),
            &m.concat(),
            1e-12,
            None,
        );
        let g = reference::rnea(
            r.bodies(),
            r.gravity_vector(),
            &q,
            &[0.0; N],
            &[0.0; N],
            &theta,
        );
        assert_close(
            "g vs RNEA(q, 0, 0)",
            &r.gravity(&q, &theta),
            &g,
            1e-12,
            None,
        );
        let cqd = reference::rnea(r.bodies(), [0.0; 3], &q, &qd, &[0.0; N], &theta);
        let c = r.coriolis_matrix(&q, &qd, &theta);
        assert_close(
            "C q̇ vs RNEA(q, q̇, 0) without gravity",
            &mat_vec(&c, &qd),
            &cqd,
            1e-12,
            None,
        );
        let poses: Vec<symdyn::Pose> = r.body_poses(&q);
        let pl = reference::placements(r.bodies(), &q);
        for (i, p) in poses.iter().enumerate() {
            let o = pl[i].origin;
            assert_close(
                "body origin vs reference",
                &p.translation,
                &[o.x, o.y, o.z],
                1e-12,
                Some(1.0),
            );
            let r: Vec<f64> = (0..9).map(|k| pl[i].rotation[(k / 3, k % 3)]).collect();
            assert_close(
                "body rotation vs reference",
                &p.rotation.concat(),
                &r,
                1e-12,
                Some(1.0),
            );
        }
        for (k, f) in r.frames().iter().enumerate() {
            let (rot, o) = reference::frame_pose(r.bodies(), &q, f.body, &f.offset);
            let p = r.frame_pose(&q, k).expect("frame index in range");
            assert_close(
                "frame origin vs reference",
                &p.translation,
                &[o.x, o.y, o.z],
                1e-12,
                Some(1.0),
            );
            let rot: Vec<f64> = (0..9).map(|k| rot[(k / 3, k % 3)]).collect();
            assert_close(
                "frame rotation vs reference",
                &p.rotation.concat(),
                &rot,
                1e-12,
                Some(1.0),
            );
        }
    }
}

/// The generated Rust agrees with the derivation's graph interpreted by `symdyn-derive` on the
/// robot's own description file: emission and formatting lose nothing.
pub fn matches_interpreted_graph<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let model = symdyn_derive::load(&description_file(r.source()))
        .expect("the description that generated the code loads");
    let d = symdyn_derive::__private::derive(&model);
    assert_eq!(model.nominal_params(), r.nominal_params().to_vec());
    let mut rng = rng(7);
    for _ in 0..SAMPLES {
        let q = vector::<N>(&mut rng, 3.0);
        let qd = vector::<N>(&mut rng, 2.0);
        let qdd = vector::<N>(&mut rng, 2.0);
        let v = vector::<N>(&mut rng, 2.0);
        let a = vector::<N>(&mut rng, 2.0);
        let theta = physical_params::<P>(&mut rng);
        let state = symdyn_derive::__private::eval::State {
            q: &q,
            qd: &qd,
            qdd: &qdd,
            va: Some((&v, &a)),
            theta: &theta,
        };
        let e = symdyn_derive::__private::eval::evaluate(&model, &d, &state);
        let tol = 1e-13;
        assert_close(
            "M vs graph",
            &flat(&r.mass_matrix(&q, &theta)),
            &e.m.concat(),
            tol,
            None,
        );
        assert_close(
            "C vs graph",
            &flat(&r.coriolis_matrix(&q, &qd, &theta)),
            &e.c.concat(),
            tol,
            None,
        );
        assert_close("g vs graph", &r.gravity(&q, &theta), &e.g, tol, None);
        assert_close(
            "τ vs graph",
            &r.inverse_dynamics(&q, &qd, &qdd, &theta),
            &e.tau,
            tol,
            None,
        );
        let y: Vec<f64> = r
            .regressor(&q, &qd, &qdd)
            .iter()
            .flatten()
            .copied()
            .collect();
        assert_close("Y vs graph", &y, &e.y.concat(), tol, None);
        let ysl: Vec<f64> = r
            .regressor_sl(&q, &qd, &v, &a)
            .iter()
            .flatten()
            .copied()
            .collect();
        assert_close("Y_sl vs graph", &ysl, &e.y_sl.unwrap().concat(), tol, None);
    }
}

/// Forward dynamics inverts inverse dynamics: FD(q, q̇, ID(q, q̇, q̈)) = q̈. The LDLᵀ solve loses
/// about cond(M)·ε; the random boxes keep cond(M) below ~1e4, so 1e-9 of |q̈| is generous.
pub fn forward_inverts_inverse<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let mut rng = rng(31);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) = (
            vector::<N>(&mut rng, 3.0),
            vector::<N>(&mut rng, 2.0),
            vector::<N>(&mut rng, 2.0),
        );
        let theta = physical_params::<P>(&mut rng);
        let tau = r.inverse_dynamics(&q, &qd, &qdd, &theta);
        assert_close(
            "FD(ID(q̈))",
            &r.forward_dynamics(&q, &qd, &tau, &theta),
            &qdd,
            1e-9,
            None,
        );
    }
}

/// Central differences of `f` along each coordinate of `x`, as columns of a Jacobian.
fn central<const N: usize>(
    x: &[f64; N],
    h: f64,
    f: impl Fn(&[f64; N]) -> [f64; N],
) -> [[f64; N]; N] {
    let mut jac = [[0.0; N]; N];
    for j in 0..N {
        let (mut p, mut m) = (*x, *x);
        p[j] += h;
        m[j] -= h;
        let (fp, fm) = (f(&p), f(&m));
        for i in 0..N {
            jac[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// ∂τ/∂q and ∂τ/∂q̇ against central differences with h = 1e-5: the truncation error, h²/6 times
/// the third derivative, is ~1e-11 of τ's scale and rounding ε·|τ|/h ~1e-11, so 1e-7 of the
/// larger of |τ| and the Jacobian's entries is a bound that a wrong column exceeds by far.
pub fn inverse_dynamics_derivatives_match_differences<
    R: Full<N, P>,
    const N: usize,
    const P: usize,
>() {
    let r = R::default();
    let mut rng = rng(32);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) = (
            vector::<N>(&mut rng, 3.0),
            vector::<N>(&mut rng, 2.0),
            vector::<N>(&mut rng, 2.0),
        );
        let theta = physical_params::<P>(&mut rng);
        let (dq, dqd) = r.inverse_dynamics_derivatives(&q, &qd, &qdd, &theta);
        let fq = central(&q, 1e-5, |x| r.inverse_dynamics(x, &qd, &qdd, &theta));
        let fqd = central(&qd, 1e-5, |x| r.inverse_dynamics(&q, x, &qdd, &theta));
        let scale = max_abs(&r.inverse_dynamics(&q, &qd, &qdd, &theta)).max(max_abs(&flat(&dq)));
        assert_close("∂τ/∂q", &flat(&dq), &flat(&fq), 1e-7, Some(scale));
        assert_close("∂τ/∂q̇", &flat(&dqd), &flat(&fqd), 1e-7, Some(scale));
    }
}

/// ∂q̈/∂q, ∂q̈/∂q̇ of the forward dynamics against central differences (h = 1e-5, the same
/// error budget as above times cond(M) ≲ 1e4 from the solve: 1e-5 of the scale), and M⁻¹ M = E.
pub fn forward_dynamics_derivatives_match_differences<
    R: Full<N, P>,
    const N: usize,
    const P: usize,
>() {
    let r = R::default();
    let mut rng = rng(33);
    for _ in 0..SAMPLES {
        let (q, qd, tau) = (
            vector::<N>(&mut rng, 3.0),
            vector::<N>(&mut rng, 2.0),
            vector::<N>(&mut rng, 5.0),
        );
        let theta = physical_params::<P>(&mut rng);
        let (dq, dqd, minv) = r.forward_dynamics_derivatives(&q, &qd, &tau, &theta);
        let fq = central(&q, 1e-5, |x| r.forward_dynamics(x, &qd, &tau, &theta));
        let fqd = central(&qd, 1e-5, |x| r.forward_dynamics(&q, x, &tau, &theta));
        let scale = max_abs(&r.forward_dynamics(&q, &qd, &tau, &theta))
            .max(max_abs(&flat(&dq)))
            .max(max_abs(&flat(&dqd)));
        assert_close("∂q̈/∂q", &flat(&dq), &flat(&fq), 1e-5, Some(scale));
        assert_close("∂q̈/∂q̇", &flat(&dqd), &flat(&fqd), 1e-5, Some(scale));
        let m = r.mass_matrix(&q, &theta);
        let prod: [[f64; N]; N] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..N).map(|k| minv[i][k] * m[k][j]).sum())
        });
        let eye: [[f64; N]; N] =
            std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
        assert_close("M⁻¹ M", &flat(&prod), &flat(&eye), 1e-9, Some(1.0));
    }
}

/// all_terms computes every node as the single functions do, in the same order of operations,
/// so its results are the same to the bit.
pub fn all_terms_equal_the_single_functions<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let _variant = same_variant();
    let mut rng = rng(34);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) = (
            vector::<N>(&mut rng, 3.0),
            vector::<N>(&mut rng, 2.0),
            vector::<N>(&mut rng, 2.0),
        );
        let theta = physical_params::<P>(&mut rng);
        let all = r.all_terms(&q, &qd, &qdd, &theta);
        assert_eq!(all.mass, r.mass_matrix(&q, &theta));
        assert_eq!(all.coriolis, r.coriolis_matrix(&q, &qd, &theta));
        assert_eq!(all.gravity, r.gravity(&q, &theta));
        assert_eq!(all.tau, r.inverse_dynamics(&q, &qd, &qdd, &theta));
    }
}

/// The batched forms equal the scalar ones lane by lane, to the bit: both run the same
/// operations in the same order (the compiler may not contract or reorder floating point), and
/// the same sin/cos kernel; Y to rounding, as below. Forward dynamics of the batched τ returns q̈ within the solve's
/// rounding, cond(M) ≲ 1e4 times 1e-16 of q̈'s scale: 1e-9.
pub fn batched_equal_scalar<R: Full<N, P> + Batched<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let _variant = same_variant();
    let mut rng = rng(35);
    let theta = physical_params::<P>(&mut rng);
    let states: Vec<[[f64; N]; 3]> = (0..8)
        .map(|_| {
            [
                vector::<N>(&mut rng, 3.0),
                vector::<N>(&mut rng, 2.0),
                vector::<N>(&mut rng, 2.0),
            ]
        })
        .collect();
    let (q, qd, qdd) = (
        lanes_of(&states, 0),
        lanes_of(&states, 1),
        lanes_of(&states, 2),
    );
    let tau = r.inverse_dynamics_x8(&q, &qd, &qdd, &theta);
    let m = r.mass_matrix_x8(&q, &theta);
    let g = r.gravity_x8(&q, &theta);
    let y = r.regressor_x8(&q, &qd, &qdd);
    let fd = r.forward_dynamics_x8(&q, &qd, &tau, &theta);
    let fd_exact = r.forward_dynamics_x8(&q, &qd, &qdd, &theta);
    for (l, [ql, qdl, qddl]) in states.iter().enumerate() {
        let lane = |v: &[[f64; 8]; N]| -> Vec<f64> { v.iter().map(|x| x[l]).collect() };
        assert_eq!(
            lane(&tau),
            r.inverse_dynamics(ql, qdl, qddl, &theta),
            "τ x8"
        );
        assert_eq!(lane(&g), r.gravity(ql, &theta), "g x8");
        let ml: Vec<f64> = m.iter().flat_map(|r| r.iter().map(|x| x[l])).collect();
        assert_eq!(ml, flat(&r.mass_matrix(ql, &theta)), "M x8");
        let yl: Vec<f64> = y.iter().flat_map(|r| r.iter().map(|x| x[l])).collect();
        let ys: Vec<f64> = r
            .regressor(ql, qdl, qddl)
            .iter()
            .flatten()
            .copied()
            .collect();
        // The scalar Y may take its rows on lanes (the Panda's: see the generator's
        // `regressor_on_lanes`). It runs the same products and sums, but where a lane holds an
        // exact zero that the per-pair form had folded away, a multiply-add can take another
        // product as its addend: an extra rounding of an intermediate below 10x the largest
        // entry, so 1e-14 of it (measured: 4 entries of the Panda's 490 differ, by 1 ulp).
        assert_close("Y x8", &yl, &ys, 1e-14, Some(max_abs(&ys)));
        assert_eq!(
            lane(&fd_exact),
            r.forward_dynamics(ql, qdl, qddl, &theta),
            "FD x8"
        );
        assert_close("FD x8 (of ID x8)", &lane(&fd), qddl, 1e-9, None);
    }
}

/// The portable variants (SSE2 and plain arrays) agree with the AVX2 ones, and the AVX-512 ones
/// (which every other test runs on a machine with AVX-512) equal the AVX2 ones to the bit. They run the same operations in the same order except that
/// the AVX2 ones fuse each a·b + c, which rounds once instead of twice: a difference of at most
/// half an ulp of an intermediate per fused operation. Along a path of a few hundred operations
/// on intermediates within 10× of the output's largest entry that stays below 1e-13 of it; 1e-12
/// allows for the longest (the Panda's ∂τ). Forward dynamics and its derivatives divide by M,
/// which multiplies that by cond(M) ≲ 1e4 here: 1e-8. With AVX2 off, the batched forms still
/// equal the scalar ones to the bit.
pub fn portable_variants_agree<R: Full<N, P> + Batched<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let _switch = switch_variants();
    let mut rng = rng(37);
    let theta = physical_params::<P>(&mut rng);
    let (q, qd, qdd) = (
        vector::<N>(&mut rng, 3.0),
        vector::<N>(&mut rng, 2.0),
        vector::<N>(&mut rng, 2.0),
    );
    let lanes = |rng: &mut _| -> [[f64; 8]; N] {
        let v: Vec<[f64; N]> = (0..8).map(|_| vector::<N>(rng, 2.0)).collect();
        std::array::from_fn(|i| std::array::from_fn(|l| v[l][i]))
    };
    let (q8, qd8, qdd8) = (lanes(&mut rng), lanes(&mut rng), lanes(&mut rng));
    let rows = |m: &[[f64; N]; N]| flat(m);
    let x8 = |v: &[[f64; 8]; N]| v.iter().flatten().copied().collect::<Vec<f64>>();
    let run = || -> Vec<(&'static str, Vec<f64>, f64)> {
        let (dq, dqd) = r.inverse_dynamics_derivatives(&q, &qd, &qdd, &theta);
        let (fq, fqd, minv) = r.forward_dynamics_derivatives(&q, &qd, &qdd, &theta);
        let all = r.all_terms(&q, &qd, &qdd, &theta);
        let m8 = r.mass_matrix_x8(&q8, &theta);
        vec![
            (
                "τ",
                r.inverse_dynamics(&q, &qd, &qdd, &theta).to_vec(),
                1e-12,
            ),
            ("M", rows(&r.mass_matrix(&q, &theta)), 1e-12),
            ("g", r.gravity(&q, &theta).to_vec(), 1e-12),
            (
                "Y",
                r.regressor(&q, &qd, &qdd)
                    .iter()
                    .flatten()
                    .copied()
                    .collect(),
                1e-12,
            ),
            (
                "FD",
                r.forward_dynamics(&q, &qd, &qdd, &theta).to_vec(),
                1e-8,
            ),
            ("C", rows(&r.coriolis_matrix(&q, &qd, &theta)), 1e-12),
            ("∂τ/∂q", rows(&dq), 1e-12),
            ("∂τ/∂q̇", rows(&dqd), 1e-12),
            ("∂q̈/∂q", rows(&fq), 1e-8),
            ("∂q̈/∂q̇", rows(&fqd), 1e-8),
            ("M⁻¹", rows(&minv), 1e-8),
            ("all_terms M", rows(&all.mass), 1e-12),
            ("all_terms τ", all.tau.to_vec(), 1e-12),
            (
                "τ x8",
                x8(&r.inverse_dynamics_x8(&q8, &qd8, &qdd8, &theta)),
                1e-12,
            ),
            (
                "M x8",
                m8.iter().flatten().flatten().copied().collect(),
                1e-12,
            ),
            (
                "FD x8",
                x8(&r.forward_dynamics_x8(&q8, &qd8, &qdd8, &theta)),
                1e-8,
            ),
        ]
    };
    let fast = run();
    // The AVX-512 variants (where the CPU has them, else these are the AVX2 ones again) run the
    // AVX2 ones' operations: the same bits. Y may take its other form there (on lanes, where 32
    // registers make it the faster one), which agrees to rounding.
    symdyn::allow_avx512(false);
    let avx2 = run();
    symdyn::allow_avx512(true);
    // Y's entries, and the bits of the rest.
    let split = |r: &[(&'static str, Vec<f64>, f64)]| {
        let (y, rest): (Vec<_>, Vec<_>) = r.iter().partition(|e| e.0 == "Y");
        (y[0].1.clone(), format!("{rest:?}"))
    };
    let ((fast_y, fast_rest), (avx2_y, avx2_rest)) = (split(&fast), split(&avx2));
    assert_eq!(fast_rest, avx2_rest, "AVX-512 against AVX2 variants");
    assert_close("AVX-512 Y", &fast_y, &avx2_y, 1e-14, Some(max_abs(&avx2_y)));
    symdyn::allow_avx2(false);
    let portable = run();
    let lane0 = |v: &[[f64; 8]; N]| v.map(|x| x[0]);
    let (tau8, tau0) = (
        r.inverse_dynamics_x8(&q8, &qd8, &qdd8, &theta),
        r.inverse_dynamics(&lane0(&q8), &lane0(&qd8), &lane0(&qdd8), &theta),
    );
    symdyn::allow_avx2(true);
    assert_eq!(lane0(&tau8), tau0, "portable τ x8 lane 0 vs portable τ");
    for ((what, a, tol), (_, b, _)) in fast.iter().zip(&portable) {
        assert_close(what, a, b, *tol, None);
    }
}

/// The scalar functions' AVX2 variant (every generated robot's default) against the portable
/// one, with the tolerances of [`portable_variants_agree`], for robots without batched forms.
pub fn scalar_variants_agree<R: Full<N, P>, const N: usize, const P: usize>() {
    let r = R::default();
    let _switch = switch_variants();
    let mut rng = rng(41);
    let theta = physical_params::<P>(&mut rng);
    let (q, qd, qdd) = (
        vector::<N>(&mut rng, 3.0),
        vector::<N>(&mut rng, 2.0),
        vector::<N>(&mut rng, 2.0),
    );
    let run = || -> Vec<(&'static str, Vec<f64>, f64)> {
        let (dq, dqd) = r.inverse_dynamics_derivatives(&q, &qd, &qdd, &theta);
        let (fq, _, minv) = r.forward_dynamics_derivatives(&q, &qd, &qdd, &theta);
        let y: Vec<f64> = r
            .regressor(&q, &qd, &qdd)
            .iter()
            .flatten()
            .copied()
            .collect();
        vec![
            (
                "τ",
                r.inverse_dynamics(&q, &qd, &qdd, &theta).to_vec(),
                1e-12,
            ),
            ("M", flat(&r.mass_matrix(&q, &theta)), 1e-12),
            ("g", r.gravity(&q, &theta).to_vec(), 1e-12),
            ("Y", y, 1e-12),
            ("C", flat(&r.coriolis_matrix(&q, &qd, &theta)), 1e-12),
            (
                "FD",
                r.forward_dynamics(&q, &qd, &qdd, &theta).to_vec(),
                1e-8,
            ),
            ("∂τ/∂q", flat(&dq), 1e-12),
            ("∂τ/∂q̇", flat(&dqd), 1e-12),
            ("∂q̈/∂q", flat(&fq), 1e-8),
            ("M⁻¹", flat(&minv), 1e-8),
        ]
    };
    let fast = run();
    symdyn::allow_avx2(false);
    let portable = run();
    symdyn::allow_avx2(true);
    for ((what, a, tol), (_, b, _)) in fast.iter().zip(&portable) {
        assert_close(what, a, b, *tol, None);
    }
}

macro_rules! robot_tests {
    ($module:ident, $ty:ty, $n:literal, $p:literal) => {
        mod $module {
            type R = $ty;
            #[test]
            fn mass_matrix_is_hessian_of_kinetic_energy() {
                super::mass_is_kinetic_hessian::<R, $n, $p>();
            }
            #[test]
            fn gravity_is_gradient_of_potential_energy() {
                super::gravity_is_potential_gradient::<R, $n, $p>();
            }
            #[test]
            fn euler_lagrange_residual_vanishes() {
                super::euler_lagrange_residual_vanishes::<R, $n, $p>();
            }
            #[test]
            fn mass_spd_coriolis_skew_and_tau_consistent() {
                super::structure::<R, $n, $p>();
            }
            #[test]
            fn regressors_are_linear_and_exact() {
                super::regressors::<R, $n, $p>();
            }
            #[test]
            fn matches_numeric_newton_euler_and_crba() {
                super::matches_numeric_reference::<R, $n, $p>();
            }
            #[test]
            fn matches_interpreted_graph() {
                super::matches_interpreted_graph::<R, $n, $p>();
            }
            #[test]
            fn forward_dynamics_inverts_inverse_dynamics() {
                super::forward_inverts_inverse::<R, $n, $p>();
            }
            #[test]
            fn inverse_dynamics_derivatives_match_differences() {
                super::inverse_dynamics_derivatives_match_differences::<R, $n, $p>();
            }
            #[test]
            fn forward_dynamics_derivatives_match_differences() {
                super::forward_dynamics_derivatives_match_differences::<R, $n, $p>();
            }
            #[test]
            fn scalar_variants_agree() {
                super::scalar_variants_agree::<R, $n, $p>();
            }
            #[cfg(feature = "x8")]
            #[test]
            fn portable_variants_agree() {
                super::portable_variants_agree::<R, $n, $p>();
            }
            /// The θ-baked variants equal the θ-argument forms at the nominal θ, to rounding:
            /// folding θ into the constants reassociates a product or two per term. The forward
            /// dynamics solves with M, which amplifies that rounding by M's condition number:
            /// 1e-10 of the largest q̈.
            #[test]
            fn nominal_variants_equal_the_theta_argument_forms() {
                use crate::common::*;
                use symdyn::prelude::*;
                let r = R::default();
                let t = R::NOMINAL_PARAMS;
                let mut rng = rng(36);
                for _ in 0..super::SAMPLES {
                    let (q, qd, qdd) = (
                        vector::<$n>(&mut rng, 3.0),
                        vector::<$n>(&mut rng, 2.0),
                        vector::<$n>(&mut rng, 2.0),
                    );
                    let tau = r.inverse_dynamics(&q, &qd, &qdd, &t);
                    assert_close(
                        "τ nominal",
                        &r.inverse_dynamics_nominal(&q, &qd, &qdd),
                        &tau,
                        1e-12,
                        None,
                    );
                    let m = flat(&r.mass_matrix(&q, &t));
                    assert_close(
                        "M nominal",
                        &flat(&r.mass_matrix_nominal(&q)),
                        &m,
                        1e-12,
                        None,
                    );
                    let g = r.gravity(&q, &t);
                    assert_close(
                        "g nominal",
                        &r.gravity_nominal(&q),
                        &g,
                        1e-12,
                        Some(max_abs(&tau).max(1.0)),
                    );
                    assert_close(
                        "forward dynamics nominal",
                        &r.forward_dynamics_nominal(&q, &qd, &tau),
                        &r.forward_dynamics(&q, &qd, &tau, &t),
                        1e-10,
                        None,
                    );
                }
            }
            #[test]
            fn base_parameters_are_exact() {
                crate::identification::base_parameters_are_exact::<R, $n, $p>();
            }
            #[cfg(feature = "x8")]
            #[test]
            fn batched_forms_equal_the_scalar_ones() {
                super::batched_equal_scalar::<R, $n, $p>();
            }
            #[test]
            fn all_terms_equal_the_single_functions() {
                super::all_terms_equal_the_single_functions::<R, $n, $p>();
            }
            #[test]
            fn frame_jacobians_match_differences() {
                crate::task_space::frames_match_differences::<R, $n, $p>();
            }
            #[test]
            fn frame_index_covers_frames_and_links() {
                crate::task_space::frame_index_covers_frames_and_links::<R, $n, $p>();
            }
            #[cfg(feature = "interpreted")]
            #[test]
            fn interpreted_frames_equal_generated() {
                crate::task_space::interpreted_frames_equal_generated::<R, $n, $p>();
            }
        }
    };
}

symdyn_shipped::for_each_robot!(robot_tests);
// A robot of the tests' own, from `symdyn::robot!`, with mimic joints: every proof above.
robot_tests!(gripper_macro, crate::own_robot::Gripper, 2, 40);

/// The shipped robots' variants are features; the tests' own robot has every variant, so that
/// the dispatch and the batched forms are proved in every build.
mod gripper_variants {
    type R = crate::own_robot::Gripper;
    #[test]
    fn portable_variants_agree() {
        super::portable_variants_agree::<R, 2, 40>();
    }
    #[test]
    fn batched_forms_equal_the_scalar_ones() {
        super::batched_equal_scalar::<R, 2, 40>();
    }
}
