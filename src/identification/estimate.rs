//! Weighted least squares in faer: the observation matrix stacked over the samples, solved by
//! QR, weighted per joint by the noise the first solve leaves, with standard errors from R.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

/// Relative singular value (of the column-normalised observation matrix) below which a
/// combination of parameters counts as unexcited: 1e-9 leaves ~7 digits in the estimate of
/// the worst combination of a well-scaled problem before rounding (~1e-16 · 1/σ) dominates.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// A solved least-squares problem, in the columns' units.
pub struct Solution {
    pub x: Vec<f64>,
    pub std_errors: Vec<f64>,
    /// σ_max / σ_min of the unweighted, unscaled observation matrix.
    pub condition_number: f64,
    /// Per output (joint): RMS of the unweighted residual.
    pub rms_residual: Vec<f64>,
    /// Per joint: the noise level the weights were taken from.
    pub noise: Vec<f64>,
}

/// Combinations the data cannot separate: each as `(coefficients, relative singular value)`.
pub struct Deficient(pub Vec<(Vec<f64>, f64)>);

/// Solves `a x ≈ b` where row k belongs to joint `k % n`: ordinary least squares, then each
/// joint's rows weighted by 1 / (its residual RMS), the estimator of Gautier & Poignet.
pub fn weighted_least_squares(a: &Mat<f64>, b: &[f64], n: usize) -> Result<Solution, Deficient> {
    let (rows, p) = (a.nrows(), a.ncols());
    let norms: Vec<f64> = (0..p)
        .map(|j| {
            (0..rows)
                .map(|i| a[(i, j)] * a[(i, j)])
                .sum::<f64>()
                .sqrt()
                .max(1e-300)
        })
        .collect();
    let scaled = Mat::from_fn(rows, p, |i, j| a[(i, j)] / norms[j]);
    let rhs = Mat::from_fn(rows, 1, |i, _| b[i]);
    let qr = scaled.qr();
    let r = qr.thin_R().to_owned();
    let svd = r.svd().map_err(|_| Deficient(Vec::new()))?;
    let s: Vec<f64> = (0..p).map(|k| svd.S().column_vector()[k]).collect();
    let small: Vec<(Vec<f64>, f64)> = (0..p)
        .filter(|&k| s[k] < RANK_TOLERANCE * s[0])
        .map(|k| ((0..p).map(|j| svd.V()[(j, k)]).collect(), s[k] / s[0]))
        .collect();
    if !small.is_empty() || s.iter().any(|x| !x.is_finite()) {
        return Err(Deficient(small));
    }
    let y = qr.solve_lstsq(&rhs);
    let residual = |y: &Mat<f64>| -> Vec<f64> {
        (0..rows)
            .map(|i| b[i] - (0..p).map(|j| scaled[(i, j)] * y[(j, 0)]).sum::<f64>())
            .collect()
    };
    let rms = |res: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let v: Vec<f64> = res.iter().skip(i).step_by(n).copied().collect();
                (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
            })
            .collect()
    };
    let noise = rms(&residual(&y));
    // A joint with no residual at all (noise-free data) keeps a weight that the others' noise
    // bounds, so that the weights stay finite.
    let floor = noise.iter().fold(0.0, |m: f64, &x| m.max(x)) * 1e-6 + 1e-300;
    let w: Vec<f64> = noise.iter().map(|&x| 1.0 / x.max(floor)).collect();
    let aw = Mat::from_fn(rows, p, |i, j| scaled[(i, j)] * w[i % n]);
    let bw = Mat::from_fn(rows, 1, |i, _| b[i] * w[i % n]);
    let qrw = aw.qr();
    let yw = qrw.solve_lstsq(&bw);
    let res = residual(&yw);
    let dof = (rows.saturating_sub(p)).max(1) as f64;
    let sigma2 = res
        .iter()
        .enumerate()
        .map(|(i, x)| (x * w[i % n]).powi(2))
        .sum::<f64>()
        / dof;
    let rw = qrw.thin_R().to_owned();
    let svdw = rw.svd().map_err(|_| Deficient(Vec::new()))?;
    let sw: Vec<f64> = (0..p).map(|k| svdw.S().column_vector()[k]).collect();
    let std_errors = (0..p)
        .map(|j| {
            let var: f64 = (0..p).map(|k| (svdw.V()[(j, k)] / sw[k]).powi(2)).sum();
            (sigma2 * var).sqrt() / norms[j]
        })
        .collect();
    let unscaled = Mat::from_fn(p, p, |i, j| r[(i, j)] * norms[j]);
    let su = unscaled
        .singular_values()
        .map_err(|_| Deficient(Vec::new()))?;
    Ok(Solution {
        x: (0..p).map(|j| yw[(j, 0)] / norms[j]).collect(),
        std_errors,
        condition_number: su[0] / su[p - 1],
        rms_residual: rms(&res),
        noise,
    })
}

/// The condition number of `a` (σ_max / σ_min), for trajectory design.
pub fn condition_number(a: &Mat<f64>) -> f64 {
    match a.singular_values() {
        Ok(s) if !s.is_empty() && s[s.len() - 1] > 0.0 => s[0] / s[s.len() - 1],
        _ => f64::INFINITY,
    }
}

/// The number of singular values of `a` above `tol` times the largest.
pub fn numerical_rank(a: &Mat<f64>, tol: f64) -> usize {
    match a.singular_values() {
        Ok(s) if !s.is_empty() => s.iter().filter(|&&x| x > tol * s[0]).count(),
        _ => 0,
    }
}
