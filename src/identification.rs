//! Base parameters and least-squares identification from the generated regressor.
//!
//! Stacking Y(q, q̇, q̈) over many exciting states shows which combinations of the standard
//! parameters the dynamics can see: the base parameters β = θ_b + K θ_d, with τ = Y_b β.

use nalgebra::DMatrix;

use crate::dynamics::Dynamics;

/// A state (q, q̇, q̈) of `N` joints.
pub type Sample<const N: usize> = ([f64; N], [f64; N], [f64; N]);

/// The base parameters of a robot: which standard parameters are kept as independent and how
/// each of the others folds into them.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    /// Indices (into θ) of the independent columns, in parameter order.
    pub independent: Vec<usize>,
    /// Indices of the other columns that do not vanish.
    pub dependent: Vec<usize>,
    /// β_i = θ[independent[i]] + Σ_j k[(i, j)] θ[dependent[j]].
    pub k: DMatrix<f64>,
}

impl BaseParameters {
    pub fn rank(&self) -> usize {
        self.independent.len()
    }

    /// β for a full parameter vector θ.
    pub fn project(&self, theta: &[f64]) -> Vec<f64> {
        (0..self.rank())
            .map(|i| {
                theta[self.independent[i]]
                    + (0..self.dependent.len())
                        .map(|j| self.k[(i, j)] * theta[self.dependent[j]])
                        .sum::<f64>()
            })
            .collect()
    }

    /// Human-readable definitions, `β_i = name + c·name + ...` with c to 4 significant digits,
    /// dropping coefficients below 1e-9.
    pub fn describe(&self, names: &[&str]) -> Vec<String> {
        (0..self.rank())
            .map(|i| {
                let mut s = names[self.independent[i]].to_string();
                for (j, &d) in self.dependent.iter().enumerate() {
                    let c = self.k[(i, j)];
                    if c.abs() > 1e-9 {
                        s += &format!(
                            " {} {}·{}",
                            if c < 0.0 { "−" } else { "+" },
                            symdyn_derive::sig4(c.abs()),
                            names[d]
                        );
                    }
                }
                s
            })
            .collect()
    }
}

/// The regressors of all samples stacked: (N · samples) × P.
pub fn stacked_regressor<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    samples: &[Sample<N>],
) -> DMatrix<f64> {
    let mut y = DMatrix::zeros(N * samples.len(), P);
    for (s, (q, qd, qdd)) in samples.iter().enumerate() {
        let ys = robot.regressor(q, qd, qdd);
        for i in 0..N {
            for j in 0..P {
                y[(s * N + i, j)] = ys[i][j];
            }
        }
    }
    y
}

/// Base parameters from a stacked regressor: columns are taken in parameter order and kept when
/// their residual after projection onto the kept ones exceeds `tol` of their norm (Gram–Schmidt
/// with re-orthogonalisation); the rest are expressed through the kept ones by least squares.
pub fn base_parameters(y: &DMatrix<f64>, tol: f64) -> BaseParameters {
    let scale = y
        .column_iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max)
        .max(1e-300);
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::new();
    let (mut independent, mut dependent) = (Vec::new(), Vec::new());
    for (j, col) in y.column_iter().enumerate() {
        let norm = col.norm();
        if norm <= tol * scale {
            continue;
        }
        let mut r = col.into_owned();
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&r);
                r -= b * d;
            }
        }
        if r.norm() > tol * norm {
            basis.push(r.normalize());
            independent.push(j);
        } else {
            dependent.push(j);
        }
    }
    let yb = y.select_columns(&independent);
    let yd = y.select_columns(&dependent);
    let k = if dependent.is_empty() {
        DMatrix::zeros(independent.len(), 0)
    } else {
        yb.clone()
            .svd(true, true)
            .solve(&yd, 1e-12)
            .unwrap_or_else(|_| DMatrix::zeros(independent.len(), dependent.len()))
    };
    BaseParameters {
        independent,
        dependent,
        k,
    }
}

/// Least-squares base parameters from measured torques (`tau[s]` at `samples[s]`).
pub fn identify<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    samples: &[Sample<N>],
    tau: &[[f64; N]],
    base: &BaseParameters,
) -> Option<Vec<f64>> {
    let y = stacked_regressor(robot, samples).select_columns(&base.independent);
    let b = DMatrix::from_iterator(N * tau.len(), 1, tau.iter().flat_map(|t| t.iter().copied()));
    let beta = y.svd(true, true).solve(&b, 1e-12).ok()?;
    Some(beta.iter().copied().collect())
}
