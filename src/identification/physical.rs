//! Physically consistent identification: standard parameters θ whose every body has a
//! positive mass and a positive definite pseudo-inertia, by the log-Cholesky parametrisation
//! (Rucker & Wensing 2022) and Levenberg–Marquardt.
//!
//! Per body, the pseudo-inertia J = [[Σ, h], [hᵀ, m]] (Σ = ½ tr(I) 1 − I about the body
//! origin, h = m c) is written J = U Uᵀ with U = e^α [[e^d₁, s₁₂, s₁₃, t₁], [0, e^d₂, s₂₃, t₂],
//! [0, 0, e^d₃, t₃], [0, 0, 0, 1]]: every real vector of the ten numbers is a body that can
//! exist, and every such body (J positive definite) has one. The fit is that of the weighted
//! least squares of [`super::identify`], reduced to its triangles, plus a pull towards the
//! description's θ that fixes the combinations the data cannot see. The pull starts at 1e-6
//! of the data's weight and each proximal round re-centres it on the last estimate and makes
//! it 10× weaker, so that a start far from the answer (a 17 kg link that is really 0.5 kg,
//! a long way in log-Cholesky coordinates) is reached, and the final pull (1e-13) biases
//! nothing the data can see.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::{estimate, samples, Identification, IdentifyError, Layout, Measurements};
use crate::dynamics::Dynamics;
use crate::PARAMS_PER_BODY;

type M4 = [[f64; 4]; 4];

/// Rounds of the proximal iteration (see [`identify`]).
const PROXIMAL_ROUNDS: usize = 8;

/// Evaluations per round, in units of (parameters + 1).
const PATIENCE: usize = 20;

/// U of the ten log-Cholesky numbers z = [α, d₁, d₂, d₃, s₁₂, s₂₃, s₁₃, t₁, t₂, t₃].
fn factor(z: &[f64]) -> M4 {
    let e = z[0].exp();
    [
        [e * z[1].exp(), e * z[4], e * z[6], e * z[7]],
        [0.0, e * z[2].exp(), e * z[5], e * z[8]],
        [0.0, 0.0, e * z[3].exp(), e * z[9]],
        [0.0, 0.0, 0.0, e],
    ]
}

/// ∂U/∂z_k.
fn factor_derivative(z: &[f64], k: usize) -> M4 {
    let u = factor(z);
    let e = z[0].exp();
    let mut d = [[0.0; 4]; 4];
    match k {
        0 => d = u,
        1..=3 => d[k - 1][k - 1] = u[k - 1][k - 1],
        4 => d[0][1] = e,
        5 => d[1][2] = e,
        6 => d[0][2] = e,
        _ => d[k - 7][3] = e,
    }
    d
}

/// A Bᵀ + B Aᵀ for 4 × 4 A, B (with A = B: the product U Uᵀ twice).
fn sym_product(a: &M4, b: &M4) -> M4 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[j][k] + b[i][k] * a[j][k]).sum())
    })
}

/// θ of a body from its pseudo-inertia.
fn params_of(j: &M4) -> [f64; PARAMS_PER_BODY] {
    let tr = j[0][0] + j[1][1] + j[2][2];
    // I = tr(Σ) 1 − Σ, tensor entries.
    [
        j[3][3],
        j[0][3],
        j[1][3],
        j[2][3],
        tr - j[0][0],
        -j[0][1],
        tr - j[1][1],
        -j[0][2],
        -j[1][2],
        tr - j[2][2],
    ]
}

/// θ of z (10 per body).
pub fn theta_of(z: &[f64]) -> Vec<f64> {
    z.chunks(PARAMS_PER_BODY)
        .flat_map(|zb| {
            let u = factor(zb);
            let j = sym_product(&u, &u).map(|r| r.map(|x| 0.5 * x));
            params_of(&j)
        })
        .collect()
}

/// The pseudo-inertia of a body's θ.
pub fn pseudo_inertia(p: &[f64]) -> M4 {
    let i = [[p[4], p[5], p[7]], [p[5], p[6], p[8]], [p[7], p[8], p[9]]];
    let tr = 0.5 * (i[0][0] + i[1][1] + i[2][2]);
    let mut j = [[0.0; 4]; 4];
    for r in 0..3 {
        for c in 0..3 {
            j[r][c] = if r == c { tr } else { 0.0 } - i[r][c];
        }
        j[r][3] = p[1 + r];
        j[3][r] = p[1 + r];
    }
    j[3][3] = p[0];
    j
}

/// z of a body's θ, the start of the fit: its pseudo-inertia plus 1 % of its trace on the
/// diagonal, so that a description's point mass, massless link or non-physical inertia starts
/// well inside the set (a factor on its boundary would have e^d ≈ 0 and no gradient).
fn z_of(p: &[f64]) -> [f64; PARAMS_PER_BODY] {
    let mut j = pseudo_inertia(p);
    let trace: f64 = (0..4).map(|k| j[k][k].abs()).sum();
    let eps = 1e-2 * trace + 1e-9;
    for (k, row) in j.iter_mut().enumerate() {
        row[k] += eps;
    }
    // Cholesky of the reversed matrix gives the upper factor of J.
    let mut u = [[0.0; 4]; 4];
    for c in (0..4).rev() {
        let s: f64 = (c + 1..4).map(|k| u[c][k] * u[c][k]).sum();
        u[c][c] = (j[c][c] - s).max(eps).sqrt();
        for r in (0..c).rev() {
            let s: f64 = (c + 1..4).map(|k| u[r][k] * u[c][k]).sum();
            u[r][c] = (j[r][c] - s) / u[c][c];
        }
    }
    let e = u[3][3];
    [
        e.ln(),
        (u[0][0] / e).ln(),
        (u[1][1] / e).ln(),
        (u[2][2] / e).ln(),
        u[0][1] / e,
        u[1][2] / e,
        u[0][2] / e,
        u[0][3] / e,
        u[1][3] / e,
        u[2][3] / e,
    ]
}

/// Whether every body of θ has a positive mass and a positive semi-definite pseudo-inertia
/// (to `tol` of the largest entry).
pub fn is_physical(theta: &[f64], tol: f64) -> bool {
    theta.chunks(PARAMS_PER_BODY).all(|p| {
        let j = pseudo_inertia(p);
        let scale = j.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let m = nalgebra::Matrix4::from_fn(|r, c| j[r][c]);
        p[0] > 0.0 && m.symmetric_eigenvalues().iter().all(|&e| e >= -tol * scale)
    })
}

/// ‖G x(w) − h‖² + λ ‖w − w₀‖², w = (z, φ): the weighted problem on its triangles.
struct Fit {
    g: DMatrix<f64>,
    h: DVector<f64>,
    bodies: usize,
    w: DVector<f64>,
    w0: DVector<f64>,
    lambda: f64,
}

impl Fit {
    fn x(&self) -> Vec<f64> {
        let p = self.bodies * PARAMS_PER_BODY;
        let mut x = theta_of(&self.w.as_slice()[..p]);
        x.extend_from_slice(&self.w.as_slice()[p..]);
        x
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Fit {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, w: &DVector<f64>) {
        self.w.copy_from(w);
    }

    fn params(&self) -> DVector<f64> {
        self.w.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let x = DVector::from_vec(self.x());
        let fit = &self.g * x - &self.h;
        let prior = (&self.w - &self.w0) * self.lambda.sqrt();
        let r: Vec<f64> = fit.iter().chain(prior.iter()).copied().collect();
        r.iter()
            .all(|v| v.is_finite())
            .then(|| DVector::from_vec(r))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.w.len();
        let p = self.bodies * PARAMS_PER_BODY;
        let rows = self.g.nrows();
        let mut jac = DMatrix::zeros(rows + n, n);
        // ∂x/∂w is block diagonal (10 × 10 per body, identity for φ): G's column blocks times
        // each body's block.
        for b in 0..self.bodies {
            let at = b * PARAMS_PER_BODY;
            let zb = &self.w.as_slice()[at..at + PARAMS_PER_BODY];
            let u = factor(zb);
            let mut dx = nalgebra::SMatrix::<f64, 10, 10>::zeros();
            for k in 0..PARAMS_PER_BODY {
                // dJ = dU Uᵀ + U dUᵀ.
                let dtheta = params_of(&sym_product(&factor_derivative(zb, k), &u));
                for (i, v) in dtheta.iter().enumerate() {
                    dx[(i, k)] = *v;
                }
            }
            let block = self.g.columns(at, PARAMS_PER_BODY) * dx;
            jac.view_mut((0, at), (rows, PARAMS_PER_BODY))
                .copy_from(&block);
        }
        jac.view_mut((0, p), (rows, n - p))
            .copy_from(&self.g.columns(p, n - p));
        for k in 0..n {
            jac[(rows + k, k)] = self.lambda.sqrt();
        }
        jac.iter().all(|v| v.is_finite()).then_some(jac)
    }
}

/// The standard parameters of the full regressor's layout: θ's columns, then the kept friction.
fn full_blocks<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    layout: &Layout,
    m: &Measurements<N>,
    w: &[f64],
) -> (DMatrix<f64>, DVector<f64>) {
    let cols = P + layout.friction.len();
    let states = samples(m);
    let mut blocks: Vec<DMatrix<f64>> =
        (0..N).map(|_| DMatrix::zeros(states.len(), cols)).collect();
    for (s, (q, qd, qdd)) in states.iter().enumerate() {
        let y = robot.regressor(q, qd, qdd);
        let yf = robot.friction_regressor(qd, qdd);
        for (i, a) in blocks.iter_mut().enumerate() {
            for j in 0..P {
                a[(s, j)] = y[i][j];
            }
            for (k, &f) in layout.friction.iter().enumerate() {
                a[(s, P + k)] = yf[i].as_ref()[f];
            }
        }
    }
    let mut gh = DMatrix::<f64>::zeros(N * cols, cols + 1);
    for (i, a) in blocks.into_iter().enumerate() {
        let b: Vec<f64> = m.tau.iter().map(|t| t[i]).collect();
        let reduced = estimate::reduce(a, &b);
        let (r, c) = reduced.triangle();
        for row in 0..cols {
            for col in 0..cols {
                gh[(i * cols + row, col)] = w[i] * r[(row, col)];
            }
            gh[(i * cols + row, cols)] = w[i] * c[row];
        }
    }
    // One more reduction of the stacked triangles: the fit's residual has `cols` rows, which
    // makes each Levenberg–Marquardt step N times cheaper.
    let all = estimate::reduce(
        DMatrix::from_fn(gh.nrows(), cols, |i, j| gh[(i, j)]),
        &(0..gh.nrows()).map(|i| gh[(i, cols)]).collect::<Vec<_>>(),
    );
    let (r, c) = all.triangle();
    let g = DMatrix::from_fn(cols, cols, |i, j| r[(i, j)]);
    let h = DVector::from_fn(cols, |i, _| c[i]);
    (g, h)
}

/// The physically consistent estimate: β and φ of the best θ that real bodies can have, with
/// the unconstrained estimate's standard errors and condition number (the constraint only
/// decides where they bind).
pub fn identify<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    layout: &Layout,
    m: &Measurements<N>,
) -> Result<Identification, IdentifyError> {
    let free = super::identify(robot, layout, m)?;
    let w: Vec<f64> = free.noise.iter().map(|&s| 1.0 / s).collect();
    let (g, h) = full_blocks(robot, layout, m, &w);
    let theta0 = robot.nominal_params();
    let mut w0: Vec<f64> = theta0.chunks(PARAMS_PER_BODY).flat_map(z_of).collect();
    w0.extend(layout.friction.iter().map(|&f| robot.nominal_friction()[f]));
    let w0 = DVector::from_vec(w0);
    let lambda = 1e-6 * g.norm_squared() / g.ncols() as f64;
    let mut fit = Fit {
        g,
        h,
        bodies: P / PARAMS_PER_BODY,
        w: w0.clone(),
        w0,
        lambda,
    };
    // Proximal rounds with a weakening pull: measured on the PUMA from random bodies, a fixed
    // pull of 1e-6 stalled at 2e-4 relative error after six rounds; weakening it 10× a round
    // reaches 1e-15 in eight rounds and about 1000 evaluations.
    let (mut evaluations, mut converged) = (0, true);
    for _ in 0..PROXIMAL_ROUNDS {
        let (done, report) = LevenbergMarquardt::new()
            .with_patience(PATIENCE)
            .with_scale_diag(false)
            .with_tol(1e-14)
            .minimize(fit);
        evaluations += report.number_of_evaluations;
        // Running out of evaluations still leaves a physical estimate (every w is one), only
        // not the best: an optimum on the boundary of the set (a description whose bodies are
        // not physical) lies at infinity in these coordinates and is approached slowly.
        let stalled = matches!(
            report.termination,
            levenberg_marquardt::TerminationReason::LostPatience
        );
        converged &= !stalled;
        if !(report.termination.was_successful() || stalled) {
            return Err(IdentifyError::NotConverged {
                path: m.path.clone(),
                reason: format!("{:?}", report.termination),
            });
        }
        fit = done;
        fit.w0 = fit.w.clone();
        fit.lambda *= 0.1;
    }
    let x = fit.x();
    let theta: [f64; P] = std::array::from_fn(|j| x[j]);
    // The grouped friction parameters (the first armature) are in θ's inertia here.
    let mut params = robot.base_params(&theta).as_ref().to_vec();
    params.extend_from_slice(&x[P..]);
    let rms = super::prediction_rms(robot, layout, &params, m);
    Ok(Identification {
        base_params: params,
        rms_residual: rms,
        standard_params: Some(theta.to_vec()),
        physical_fit: Some(super::PhysicalFit {
            evaluations,
            converged,
        }),
        standard_param_names: Some(robot.param_names().iter().map(|s| s.to_string()).collect()),
        ..free
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic ∂θ/∂z against central differences (step 1e-6: truncation ~1e-12).
    #[test]
    fn jacobian_matches_differences() {
        let z = [0.3, -0.2, 0.1, 0.4, 0.05, -0.3, 0.2, 0.1, -0.4, 0.25];
        let u = factor(&z);
        for k in 0..10 {
            let du = factor_derivative(&z, k);
            let analytic = params_of(&sym_product(&du, &u));
            let mut zp = z;
            let mut zm = z;
            zp[k] += 1e-6;
            zm[k] -= 1e-6;
            let (tp, tm) = (theta_of(&zp), theta_of(&zm));
            for i in 0..10 {
                let fd = (tp[i] - tm[i]) / 2e-6;
                assert!(
                    (fd - analytic[i]).abs() < 1e-7,
                    "k {k} i {i}: {fd} vs {}",
                    analytic[i]
                );
            }
        }
        // And z_of inverts theta_of for a body well inside the set.
        let theta = theta_of(&z);
        let back = theta_of(&z_of(&theta));
        let scale = theta.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(back
            .iter()
            .zip(&theta)
            .all(|(a, b)| (a - b).abs() < 0.05 * scale));
    }
}
