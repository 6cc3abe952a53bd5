//! Identification of a real arm from its generated base regressor: measured data from CSV,
//! velocities by zero-phase filtering, friction columns, weighted least squares in nalgebra and
//! exciting trajectories.
//!
//! The model identified is τ = Y_base(q, q̇, q̈) β + Y_f(q̇, q̈) φ, with β the robot's base
//! parameters (`BaseRegressor::base_param_names`, grouping formulas in `base_param_formulas`) and φ
//! the friction and armature parameters asked for ([`FrictionModel`]).

pub mod data;
pub mod estimate;
pub mod excite;
pub mod filter;
pub mod physical;

use std::path::PathBuf;

use nalgebra::DMatrix;
use serde::Serialize;

use crate::dynamics::Dynamics;
pub use data::{DataError, Measurements};

/// A state (q, q̇, q̈) of `N` joints.
pub type Sample<const N: usize> = ([f64; N], [f64; N], [f64; N]);

/// Which friction columns enter the model, per joint: viscous `fv`; Coulomb `fv`, `fc`; full
/// `fv`, `fc`, the offset `fo` and the armature `ia`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrictionModel {
    /// No friction columns.
    None,
    /// Viscous friction `fv`.
    Viscous,
    /// Viscous and Coulomb friction, `fv` and `fc`.
    Coulomb,
    #[default]
    /// `fv`, `fc`, the offset `fo` and the armature `ia`.
    Full,
}

impl FrictionModel {
    /// Indices into a joint's `[fv, fc, fo, ia]`.
    pub fn kinds(self) -> &'static [usize] {
        match self {
            FrictionModel::None => &[],
            FrictionModel::Viscous => &[0],
            FrictionModel::Coulomb => &[0, 1],
            FrictionModel::Full => &[0, 1, 2, 3],
        }
    }
}

impl std::str::FromStr for FrictionModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(FrictionModel::None),
            "viscous" => Ok(FrictionModel::Viscous),
            "coulomb" => Ok(FrictionModel::Coulomb),
            "full" => Ok(FrictionModel::Full),
            _ => Err(format!(
                "`{s}` is not a friction model: none, viscous, coulomb or full"
            )),
        }
    }
}

/// Why an identification failed.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    #[error(transparent)]
    /// The data file could not be read or is malformed.
    Data(#[from] DataError),
    #[error("{path}:{line}: the data ends after {samples} samples, which give {rows} equations for {params} parameters; at least {needed} samples are needed")]
    /// Fewer equations than unknowns.
    TooFewSamples {
        /// The data file.
        path: PathBuf,
        /// The line of the last sample (the header is line 1).
        line: usize,
        /// Samples read.
        samples: usize,
        /// Equations they give (N per sample).
        rows: usize,
        /// Unknowns.
        params: usize,
        /// Samples needed.
        needed: usize,
    },
    #[error("{path}: the physically consistent fit did not converge ({reason})")]
    /// The physically consistent fit did not converge.
    NotConverged {
        /// The data file.
        path: PathBuf,
        /// How it ended.
        reason: String,
    },
    #[error("{path}: the data does not excite {} combination(s) of the parameters, so they cannot be identified:\n{}", .combinations.len(), .combinations.join("\n"))]
    /// The data leaves combinations of the parameters unexcited.
    RankDeficient {
        /// The data file.
        path: PathBuf,
        /// The combinations, as text.
        combinations: Vec<String>,
    },
}

/// The unknowns of an identification: the robot's base parameters, then the friction
/// parameters asked for, less those the base parameters already contain (the first joint's
/// armature, whose column q̈₁ is also the column of the first body's grouped `izz`).
#[derive(Clone, Debug, Serialize)]
pub struct Layout {
    /// The name of each unknown, base parameters first.
    pub names: Vec<String>,
    /// How many of them are base parameters.
    pub base: usize,
    /// Indices into φ (4 per joint) of the friction columns kept.
    pub friction: Vec<usize>,
    /// Friction parameters dropped because the kept columns span theirs, as text.
    pub grouped: Vec<String>,
    /// Each dropped friction parameter (index into φ) with the coefficients by which it
    /// enters the kept parameters: x_k += c_k φ_f.
    pub grouping: Vec<(usize, Vec<(usize, f64)>)>,
}

impl Layout {
    /// The layout for `robot` with `friction`: each friction column asked for is kept unless
    /// the base regressor's columns (and the friction columns kept before it) span it at
    /// random states (residual below 1e-8 of its norm).
    pub fn new<D: Dynamics<N, P>, const N: usize, const P: usize>(
        robot: &D,
        friction: FrictionModel,
    ) -> Layout {
        let base = robot.base_param_names().len();
        let asked: Vec<usize> = (0..N)
            .flat_map(|i| friction.kinds().iter().map(move |k| 4 * i + k))
            .collect();
        let states = excite::random_states::<N>(4 * (base + asked.len()) / N + 8, 0x5eed);
        let mut layout = Layout {
            names: robot
                .base_param_names()
                .iter()
                .map(|s| s.to_string())
                .collect(),
            base,
            friction: Vec::new(),
            grouped: Vec::new(),
            grouping: Vec::new(),
        };
        for &f in &asked {
            let mut trial = layout.clone();
            trial.friction.push(f);
            let a = trial.stack(robot, &states);
            let cols = a.ncols();
            let kept = DMatrix::from_fn(a.nrows(), cols - 1, |i, j| a[(i, j)]);
            let col: Vec<f64> = (0..a.nrows()).map(|i| a[(i, cols - 1)]).collect();
            let name = robot.friction_param_names()[f];
            if let Some(c) = spans(&kept, &col) {
                let into: Vec<(usize, f64)> = c
                    .into_iter()
                    .enumerate()
                    .filter(|(_, x)| x.abs() > 1e-9)
                    .collect();
                let text: Vec<String> = into
                    .iter()
                    .map(|&(k, x)| format!("{}·{}", symdyn_core::sig4(x), layout.names[k]))
                    .collect();
                layout.grouped.push(format!(
                    "{name} is grouped into {}: its column is theirs",
                    text.join(" + ")
                ));
                layout.grouping.push((f, into));
            } else {
                layout.friction.push(f);
                layout.names.push(name.to_string());
            }
        }
        layout
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.base + self.friction.len()
    }

    /// Whether there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The N × len rows of one state, row-major.
    pub fn rows<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> Vec<f64> {
        let yb = robot.base_regressor(q, qd, qdd);
        let yf = robot.friction_regressor(qd, qdd);
        let mut out = Vec::with_capacity(N * self.len());
        for i in 0..N {
            out.extend_from_slice(yb[i].as_ref());
            out.extend(self.friction.iter().map(|&f| yf[i].as_ref()[f]));
        }
        out
    }

    /// The observation matrix of `states`: (N · states) × len.
    pub fn stack<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        states: &[Sample<N>],
    ) -> DMatrix<f64> {
        let p = self.len();
        let mut a = DMatrix::<f64>::zeros(N * states.len(), p);
        for (s, (q, qd, qdd)) in states.iter().enumerate() {
            let rows = self.rows(robot, q, qd, qdd);
            for i in 0..N {
                for j in 0..p {
                    a[(s * N + i, j)] = rows[i * p + j];
                }
            }
        }
        a
    }

    /// The observation matrix of `states` split by joint: N matrices of states × len, so that
    /// each joint's equations can be reduced (and weighted) on their own.
    pub fn joint_blocks<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        states: &[Sample<N>],
    ) -> Vec<DMatrix<f64>> {
        let p = self.len();
        let mut blocks: Vec<DMatrix<f64>> =
            (0..N).map(|_| DMatrix::zeros(states.len(), p)).collect();
        for (s, (q, qd, qdd)) in states.iter().enumerate() {
            let rows = self.rows(robot, q, qd, qdd);
            for (i, block) in blocks.iter_mut().enumerate() {
                for j in 0..p {
                    block[(s, j)] = rows[i * p + j];
                }
            }
        }
        blocks
    }

    /// τ predicted with parameters `x` (in `names` order).
    pub fn predict<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        x: &[f64],
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> [f64; N] {
        let rows = self.rows(robot, q, qd, qdd);
        let p = self.len();
        std::array::from_fn(|i| (0..p).map(|j| rows[i * p + j] * x[j]).sum())
    }

    /// The true parameters in this layout: β of θ, then the kept entries of φ.
    pub fn params<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        theta: &[f64; P],
        phi: &[f64],
    ) -> Vec<f64> {
        let mut x = robot.base_params(theta).as_ref().to_vec();
        x.extend(self.friction.iter().map(|&f| phi[f]));
        for (f, into) in &self.grouping {
            for &(k, c) in into {
                x[k] += c * phi[*f];
            }
        }
        x
    }
}

/// `col` as a combination of `a`'s columns, if it lies in their span (relative residual below
/// 1e-8).
fn spans(a: &DMatrix<f64>, col: &[f64]) -> Option<Vec<f64>> {
    let x = estimate::least_squares(a, col);
    let res: f64 = (0..col.len())
        .map(|i| {
            let ax: f64 = (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum();
            (col[i] - ax).powi(2)
        })
        .sum::<f64>()
        .sqrt();
    let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
    (res <= 1e-8 * norm).then_some(x)
}

/// What `symdyn identify` prints (`--json` keys).
#[derive(Clone, Debug, Serialize)]
pub struct Identification {
    /// The name of each identified parameter: the base parameters, then the friction parameters
    /// kept.
    pub base_param_names: Vec<String>,
    /// The estimate of each.
    pub base_params: Vec<f64>,
    /// One standard deviation of each estimate, from the weighted residual.
    pub std_errors: Vec<f64>,
    /// σ_max / σ_min of the stacked observation matrix.
    pub condition_number: f64,
    /// Per joint: RMS of τ − τ̂ on the identification data.
    pub rms_residual: Vec<f64>,
    /// Samples used.
    pub samples: usize,
    /// Friction parameters asked for that a base parameter absorbs.
    pub grouped: Vec<String>,
    /// Per joint: the noise level (RMS residual of the ordinary fit) the weights came from.
    #[serde(skip)]
    pub noise: Vec<f64>,
    /// With `--physical`: the standard parameters θ found, every body physically consistent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub standard_params: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// The names of `standard_params`.
    pub standard_param_names: Option<Vec<String>>,
    /// With `--physical`: how the nonlinear fit ended.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physical_fit: Option<PhysicalFit>,
    /// Per joint: RMS of τ − τ̂ on the validation data (`--validate`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub validation_rms: Option<Vec<f64>>,
}

/// How a physically consistent fit ended.
#[derive(Clone, Debug, Serialize)]
pub struct PhysicalFit {
    /// Residual evaluations spent.
    pub evaluations: usize,
    /// False when a round ran out of evaluations: the estimate is physical but may not be the
    /// best one (the optimum is on the boundary of the physical set).
    pub converged: bool,
}

/// The samples of `m` (which must have q̇ and q̈) as states.
pub fn samples<const N: usize>(m: &Measurements<N>) -> Vec<Sample<N>> {
    let (qd, qdd) = (
        m.qd.as_ref().expect("derivatives estimated"),
        m.qdd.as_ref().expect("derivatives estimated"),
    );
    (0..m.len()).map(|k| (m.q[k], qd[k], qdd[k])).collect()
}

/// Identifies the parameters of `layout` from `m` (q̇ and q̈ present).
pub fn identify<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    layout: &Layout,
    m: &Measurements<N>,
) -> Result<Identification, IdentifyError> {
    let p = layout.len();
    // Twice as many equations as unknowns, at the least, to estimate the noise at all.
    let needed = (2 * p).div_ceil(N) + 1;
    if m.len() < needed {
        return Err(IdentifyError::TooFewSamples {
            path: m.path.clone(),
            line: m.len() + 1,
            samples: m.len(),
            rows: N * m.len(),
            params: p,
            needed,
        });
    }
    let parts: Vec<estimate::Reduced> = layout
        .joint_blocks(robot, &samples(m))
        .into_iter()
        .enumerate()
        .map(|(i, a)| {
            let b: Vec<f64> = m.tau.iter().map(|t| t[i]).collect();
            estimate::reduce(a, &b)
        })
        .collect();
    let sol =
        estimate::weighted_least_squares(&parts).map_err(|d| IdentifyError::RankDeficient {
            path: m.path.clone(),
            combinations: d
                .0
                .iter()
                .map(|(v, s)| combination(&layout.names, v, *s))
                .collect(),
        })?;
    Ok(Identification {
        base_param_names: layout.names.clone(),
        base_params: sol.x,
        std_errors: sol.std_errors,
        condition_number: sol.condition_number,
        rms_residual: sol.rms_residual,
        samples: m.len(),
        grouped: layout.grouped.clone(),
        noise: sol.noise,
        standard_params: None,
        standard_param_names: None,
        physical_fit: None,
        validation_rms: None,
    })
}

/// A null direction as `0.707·a − 0.707·b` over its large coefficients.
fn combination(names: &[String], v: &[f64], s: f64) -> String {
    let max = v.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    let terms: Vec<String> = v
        .iter()
        .zip(names)
        .filter(|(x, _)| x.abs() >= 0.05 * max)
        .map(|(x, n)| format!("{}{:.3}·{n}", if *x < 0.0 { "−" } else { "+" }, x.abs()))
        .collect();
    format!("  {} (relative singular value {s:.1e})", terms.join(" "))
}

/// Per joint: RMS of the torque prediction error of `x` on `m` (q̇ and q̈ present).
pub fn prediction_rms<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    layout: &Layout,
    x: &[f64],
    m: &Measurements<N>,
) -> Vec<f64> {
    let mut sum = [0.0; N];
    for ((q, qd, qdd), tau) in samples(m).iter().zip(&m.tau) {
        let pred = layout.predict(robot, x, q, qd, qdd);
        for i in 0..N {
            sum[i] += (tau[i] - pred[i]).powi(2);
        }
    }
    sum.iter()
        .map(|s| (s / m.len().max(1) as f64).sqrt())
        .collect()
}
