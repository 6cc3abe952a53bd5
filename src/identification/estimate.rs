//! Weighted least squares in nalgebra. Each joint's equations are reduced by a QR factorisation
//! of `[A_i | b_i]` to a (p + 1) × (p + 1) triangle; the ordinary and the weighted problem
//! are then solved on the stacked triangles alone, with the same minimiser as on the full
//! rows: Σ_i w_i² ‖A_i x − b_i‖² = Σ_i w_i² (‖R_i x − c_i‖² + ρ_i²).

use nalgebra::DMatrix;

/// Relative singular value (of the column-normalised observation matrix) below which a
/// combination of parameters counts as unexcited: 1e-9 leaves ~7 digits in the estimate of
/// the worst combination of a well-scaled problem before rounding (~1e-16 · 1/σ) dominates.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// One joint's equations A_i x ≈ b_i, reduced.
pub struct Reduced {
    /// R_i (p × p), upper triangular.
    r: DMatrix<f64>,
    /// c_i = Q_iᵀ b_i (p).
    c: Vec<f64>,
    /// ρ_i², the part of ‖b_i‖² no x can fit.
    rho2: f64,
    rows: usize,
}

impl Reduced {
    /// (R_i, c_i).
    pub fn triangle(&self) -> (&DMatrix<f64>, &[f64]) {
        (&self.r, &self.c)
    }
}

/// Reduces the equations `a x ≈ b` of one joint.
pub fn reduce(a: DMatrix<f64>, b: &[f64]) -> Reduced {
    let (rows, p) = (a.nrows(), a.ncols());
    let aug = DMatrix::from_fn(rows, p + 1, |i, j| if j < p { a[(i, j)] } else { b[i] });
    drop(a);
    let t = aug.qr().r();
    let k = t.nrows();
    let get = |i: usize, j: usize| if i < k { t[(i, j)] } else { 0.0 };
    Reduced {
        r: DMatrix::from_fn(p, p, get),
        c: (0..p).map(|i| get(i, p)).collect(),
        rho2: get(p, p).powi(2),
        rows,
    }
}

/// A solved least-squares problem, in the columns' units.
pub struct Solution {
    /// The estimate, one value per column.
    pub x: Vec<f64>,
    /// One standard deviation of each value.
    pub std_errors: Vec<f64>,
    /// σ_max / σ_min of the unweighted, unscaled observation matrix.
    pub condition_number: f64,
    /// Per joint: RMS of the residual of the weighted estimate.
    pub rms_residual: Vec<f64>,
    /// Per joint: the noise level the weights are the inverse of.
    pub noise: Vec<f64>,
}

/// Combinations the data cannot separate: each as `(coefficients, relative singular value)`.
pub struct Deficient(pub Vec<(Vec<f64>, f64)>);

/// The joints' triangles stacked with weights `w`: (Σ w_i R_i, Σ w_i c_i).
fn stack(parts: &[Reduced], w: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let p = parts[0].c.len();
    let g = DMatrix::from_fn(p * parts.len(), p, |i, j| {
        w[i / p] * parts[i / p].r[(i % p, j)]
    });
    let h = DMatrix::from_fn(p * parts.len(), 1, |i, _| w[i / p] * parts[i / p].c[i % p]);
    (g, h)
}

/// ‖A_i x − b_i‖² per joint from the triangles.
fn residuals(parts: &[Reduced], x: &[f64]) -> Vec<f64> {
    parts
        .iter()
        .map(|r| {
            let p = x.len();
            let fit: f64 = (0..p)
                .map(|i| ((i..p).map(|j| r.r[(i, j)] * x[j]).sum::<f64>() - r.c[i]).powi(2))
                .sum();
            fit + r.rho2
        })
        .collect()
}

/// The singular values of `m` in descending order and V's columns in the same order (`m` has
/// at least as many rows as columns).
fn singular(m: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), Deficient> {
    let svd = m.clone().svd(false, true);
    let v_t = svd.v_t.ok_or_else(|| Deficient(Vec::new()))?;
    if svd.singular_values.iter().any(|s| !s.is_finite()) {
        return Err(Deficient(Vec::new()));
    }
    // Sorted here rather than trusted to the decomposition.
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let s = order.iter().map(|&k| svd.singular_values[k]).collect();
    let v = DMatrix::from_fn(m.ncols(), order.len(), |j, k| v_t[(order[k], j)]);
    Ok((s, v))
}

/// The singular values of `m`, largest first.
fn singular_values(m: &DMatrix<f64>) -> Vec<f64> {
    let mut s: Vec<f64> = m
        .clone()
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

/// The least-squares solution of `a x ≈ b` for `a` of full column rank, by QR: R x = Qᵀ b.
pub fn least_squares(a: &DMatrix<f64>, b: &[f64]) -> Vec<f64> {
    let qr = a.clone().qr();
    let qtb = qr.q().transpose() * nalgebra::DVector::from_column_slice(b);
    let x = qr.r().solve_upper_triangular(&qtb);
    x.map_or_else(
        || vec![f64::NAN; a.ncols()],
        |x| x.iter().copied().collect(),
    )
}

/// Ordinary least squares, then each joint's equations weighted by 1 / (its residual RMS):
/// the estimator of Gautier & Poignet. Standard errors are σ̂ √diag((GᵀG)⁻¹) of the weighted
/// problem G x ≈ h, σ̂² its residual over the degrees of freedom.
pub fn weighted_least_squares(parts: &[Reduced]) -> Result<Solution, Deficient> {
    let (n, p) = (parts.len(), parts[0].c.len());
    let (g, h) = stack(parts, &vec![1.0; n]);
    // Column norms of G are those of A (Q is orthogonal): the rank test on unit columns.
    let norms: Vec<f64> = (0..p)
        .map(|j| {
            (0..g.nrows())
                .map(|i| g[(i, j)].powi(2))
                .sum::<f64>()
                .sqrt()
                .max(1e-300)
        })
        .collect();
    let (s, v) = singular(&DMatrix::from_fn(g.nrows(), p, |i, j| g[(i, j)] / norms[j]))?;
    let small: Vec<(Vec<f64>, f64)> = (0..p)
        .filter(|&k| !(s[k] >= RANK_TOLERANCE * s[0]))
        .map(|k| ((0..p).map(|j| v[(j, k)]).collect(), s[k] / s[0]))
        .collect();
    if !small.is_empty() {
        return Err(Deficient(small));
    }
    let solve = |g: &DMatrix<f64>, h: &DMatrix<f64>| -> Vec<f64> {
        least_squares(g, h.column(0).as_slice())
    };
    let x0 = solve(&g, &h);
    let rows: Vec<usize> = parts.iter().map(|r| r.rows).collect();
    // A residual at the rounding level (noise-free data) says nothing about noise: the floor,
    // 1e-9 of the joint's RMS torque, then weights the joints by their torque scale instead.
    let noise: Vec<f64> = residuals(parts, &x0)
        .iter()
        .zip(parts)
        .map(|(r2, part)| {
            let m = part.rows.max(1) as f64;
            let tau_rms = ((part.c.iter().map(|c| c * c).sum::<f64>() + part.rho2) / m).sqrt();
            (r2 / m).sqrt().max(1e-9 * tau_rms).max(1e-300)
        })
        .collect();
    let w: Vec<f64> = noise.iter().map(|&x| 1.0 / x).collect();
    let (gw, hw) = stack(parts, &w);
    let x = solve(&gw, &hw);
    let r2 = residuals(parts, &x);
    let total: usize = rows.iter().sum();
    let dof = total.saturating_sub(p).max(1) as f64;
    let sigma2 = r2.iter().zip(&w).map(|(r, w)| r * w * w).sum::<f64>() / dof;
    let (sw, vw) = singular(&gw)?;
    let std_errors = (0..p)
        .map(|j| {
            let var: f64 = (0..p).map(|k| (vw[(j, k)] / sw[k]).powi(2)).sum();
            (sigma2 * var).sqrt()
        })
        .collect();
    let su = singular_values(&g);
    Ok(Solution {
        x,
        std_errors,
        condition_number: su[0] / su[p - 1],
        rms_residual: r2
            .iter()
            .zip(&rows)
            .map(|(r, &m)| (r / m.max(1) as f64).sqrt())
            .collect(),
        noise,
    })
}

/// The condition number of `a` (σ_max / σ_min), for trajectory design.
pub fn condition_number(a: &DMatrix<f64>) -> f64 {
    match singular_values(a) {
        s if !s.is_empty() && s[s.len() - 1] > 0.0 => s[0] / s[s.len() - 1],
        _ => f64::INFINITY,
    }
}

/// The number of singular values of `a` above `tol` times the largest.
pub fn numerical_rank(a: &DMatrix<f64>, tol: f64) -> usize {
    match singular_values(a) {
        s if !s.is_empty() => s.iter().filter(|&&x| x > tol * s[0]).count(),
        _ => 0,
    }
}
