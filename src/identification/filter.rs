//! Velocities and accelerations from sampled positions: a zero-phase low-pass filter
//! (a second-order Butterworth run forward and backward, so a fourth-order magnitude response
//! with no delay), then central differences, twice.

use super::data::{DataError, Measurements};

/// Second-order Butterworth low-pass at `cutoff` Hz for sampling rate `rate` Hz, by the
/// bilinear transform with pre-warping: (b0, b1, b2, a1, a2).
fn butterworth(cutoff: f64, rate: f64) -> [f64; 5] {
    let k = (std::f64::consts::PI * cutoff / rate).tan();
    let norm = 1.0 / (1.0 + std::f64::consts::SQRT_2 * k + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - std::f64::consts::SQRT_2 * k + k * k) * norm,
    ]
}

/// One pass, started at rest on the first value (the filter's DC gain is 1).
fn pass(c: &[f64; 5], x: &[f64]) -> Vec<f64> {
    let [b0, b1, b2, a1, a2] = *c;
    let x0 = x.first().copied().unwrap_or(0.0);
    let (mut x1, mut x2, mut y1, mut y2) = (x0, x0, x0, x0);
    x.iter()
        .map(|&xn| {
            let y = b0 * xn + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
            (x2, x1, y2, y1) = (x1, xn, y1, y);
            y
        })
        .collect()
}

/// Zero-phase filtering of one signal: padded at both ends by odd reflection over `pad`
/// samples, so that the transients fall outside the data.
pub fn filtfilt(cutoff: f64, rate: f64, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let pad = ((3.0 * rate / cutoff).ceil() as usize).clamp(1, n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    let c = butterworth(cutoff, rate);
    let mut y = pass(&c, &ext);
    y.reverse();
    let mut y = pass(&c, &y);
    y.reverse();
    y[pad..pad + n].to_vec()
}

/// dx/dt by central differences (one-sided at the ends).
pub fn derivative(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (x[b] - x[a]) / (t[b] - t[a])
        })
        .collect()
}

/// The sampling rate of uniformly sampled `t`, or why it is not.
pub fn sampling_rate(m_path: &std::path::Path, t: &[f64]) -> Result<f64, DataError> {
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for (k, w) in t.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 0.01 * dt {
            return Err(DataError::Row {
                path: m_path.to_owned(),
                line: k as u64 + 3,
                message: format!(
                    "column `t`: step {} s differs from the mean step {dt} s by more than 1 %; \
                     estimating q̇ and q̈ needs uniform sampling (or give qd_ and qdd_ columns)",
                    w[1] - w[0]
                ),
            });
        }
    }
    Ok(1.0 / dt)
}

/// Applies `f` to each joint's column of `x`.
fn per_joint<const N: usize>(x: &[[f64; N]], f: impl Fn(&[f64]) -> Vec<f64>) -> Vec<[f64; N]> {
    let cols: Vec<Vec<f64>> = (0..N)
        .map(|i| f(&x.iter().map(|v| v[i]).collect::<Vec<_>>()))
        .collect();
    (0..x.len())
        .map(|k| std::array::from_fn(|i| cols[i][k]))
        .collect()
}

/// Fills in q̇ and q̈ where the data has none: q is filtered at `cutoff` Hz and differentiated,
/// and `edge` = ⌈rate / cutoff⌉ samples are dropped at each end, where the differences and the
/// filter are least accurate. τ is left as measured: least squares averages its white noise
/// anyway, and filtering it would smear the Coulomb steps that the regressor's sign q̇ keeps
/// sharp. Data with both columns is returned as it is.
pub fn estimate_derivatives<const N: usize>(
    m: &Measurements<N>,
    cutoff: f64,
) -> Result<Measurements<N>, DataError> {
    if m.qd.is_some() && m.qdd.is_some() {
        return Ok(m.clone());
    }
    let file_err = |message: String| DataError::File {
        path: m.path.clone(),
        message,
    };
    if m.len() < 8 {
        return Err(file_err(format!(
            "{} samples are too few to estimate velocities",
            m.len()
        )));
    }
    let rate = sampling_rate(&m.path, &m.t)?;
    if !(cutoff > 0.0 && cutoff < 0.5 * rate) {
        return Err(file_err(format!(
            "the filter cut-off {cutoff} Hz must be above 0 and below half the sampling rate ({} Hz)",
            0.5 * rate
        )));
    }
    let q = per_joint(&m.q, |x| filtfilt(cutoff, rate, x));
    let qd = match &m.qd {
        Some(qd) => qd.clone(),
        None => per_joint(&q, |x| derivative(&m.t, x)),
    };
    let qdd = per_joint(&qd, |x| derivative(&m.t, x));
    let edge = ((rate / cutoff).ceil() as usize).max(2);
    if m.len() <= 2 * edge + 1 {
        return Err(file_err(format!(
            "{} samples leave nothing after dropping {edge} at each end for the filter",
            m.len()
        )));
    }
    let keep = |v: Vec<[f64; N]>| v[edge..v.len() - edge].to_vec();
    Ok(Measurements {
        path: m.path.clone(),
        t: m.t[edge..m.len() - edge].to_vec(),
        q: keep(q),
        qd: Some(keep(qd)),
        qdd: Some(keep(qdd)),
        tau: m.tau[edge..m.len() - edge].to_vec(),
    })
}
