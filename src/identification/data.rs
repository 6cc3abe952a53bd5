//! Measured data from CSV: a header, then one row per sample with `t`, `q_<joint>`,
//! `tau_<joint>` and optionally `qd_<joint>` and `qdd_<joint>`, named by joint name.

use std::path::{Path, PathBuf};

/// Why a data file could not be used: every message names the file, and the line (the header
/// is line 1) and the column where there is one.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("{path}: cannot read")]
    /// The file could not be read.
    Io {
        /// The data file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}")]
    /// A row with a bad value.
    Row {
        /// The data file.
        path: PathBuf,
        /// The row's line (the header is line 1).
        line: u64,
        /// What is wrong, naming the column.
        message: String,
    },
    /// A problem of the whole file (a missing column, no rows, time going backwards).
    #[error("{path}: {message}")]
    File {
        /// The data file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Samples of one run, in time order. `qd` and `qdd` are `None` when the file has no such
/// columns (they are then estimated, see [`super::filter`]).
#[derive(Clone, Debug)]
pub struct Measurements<const N: usize> {
    /// The file the samples were read from.
    pub path: PathBuf,
    /// Sample times, s, increasing.
    pub t: Vec<f64>,
    /// Joint positions.
    pub q: Vec<[f64; N]>,
    /// Joint velocities, if the file has them.
    pub qd: Option<Vec<[f64; N]>>,
    /// Joint accelerations, if the file has them.
    pub qdd: Option<Vec<[f64; N]>>,
    /// Joint torques (or forces).
    pub tau: Vec<[f64; N]>,
}

/// Column indices of one quantity for every joint: all given, none given, or an error.
fn columns<const N: usize>(
    path: &Path,
    header: &[String],
    prefix: &str,
    joints: &[&str],
    required: bool,
) -> Result<Option<[usize; N]>, DataError> {
    let found: Vec<Option<usize>> = joints
        .iter()
        .map(|j| header.iter().position(|h| *h == format!("{prefix}_{j}")))
        .collect();
    if found.iter().all(Option::is_none) && !required {
        return Ok(None);
    }
    if let Some(k) = found.iter().position(Option::is_none) {
        let names: Vec<String> = joints.iter().map(|j| format!("{prefix}_{j}")).collect();
        return Err(DataError::Row {
            path: path.to_owned(),
            line: 1,
            message: format!(
                "header: missing column `{prefix}_{}`: {} needs {} (the robot's joints, in order)",
                joints[k],
                if required {
                    "the data"
                } else {
                    "a file with any of them"
                },
                names.join(", ")
            ),
        });
    }
    Ok(Some(std::array::from_fn(|i| found[i].expect("checked"))))
}

impl<const N: usize> Measurements<N> {
    /// Reads `path` for a robot with joints `joints` (in q order).
    pub fn read(path: &Path, joints: &[&str]) -> Result<Self, DataError> {
        let file = std::fs::File::open(path).map_err(|source| DataError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_reader(path, file, joints)
    }

    /// Reads CSV text from `reader`; `path` names it in messages.
    pub fn from_reader(
        path: &Path,
        reader: impl std::io::Read,
        joints: &[&str],
    ) -> Result<Self, DataError> {
        let mut csv = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(reader);
        let row_err = |line: u64, message: String| DataError::Row {
            path: path.to_owned(),
            line,
            message,
        };
        let header: Vec<String> = csv
            .headers()
            .map_err(|e| row_err(1, format!("cannot read the header: {e}")))?
            .iter()
            .map(str::to_owned)
            .collect();
        let t_col = header
            .iter()
            .position(|h| h == "t")
            .ok_or_else(|| DataError::Row {
                path: path.to_owned(),
                line: 1,
                message: "header: missing column `t` (time in seconds)".into(),
            })?;
        let q = columns::<N>(path, &header, "q", joints, true)?.expect("required");
        let tau = columns::<N>(path, &header, "tau", joints, true)?.expect("required");
        let qd = columns::<N>(path, &header, "qd", joints, false)?;
        let qdd = columns::<N>(path, &header, "qdd", joints, false)?;
        let mut m = Measurements {
            path: path.to_owned(),
            t: Vec::new(),
            q: Vec::new(),
            qd: qd.map(|_| Vec::new()),
            qdd: qdd.map(|_| Vec::new()),
            tau: Vec::new(),
        };
        for record in csv.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                row_err(line, format!("malformed row: {e}"))
            })?;
            let line = record.position().map_or(0, |p| p.line());
            let value = |c: usize| -> Result<f64, DataError> {
                let text = record.get(c).unwrap_or("");
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(row_err(
                        line,
                        format!("column `{}`: `{text}` is not a finite number", header[c]),
                    )),
                }
            };
            let vector = |cols: &[usize; N]| -> Result<[f64; N], DataError> {
                let mut v = [0.0; N];
                for (x, &c) in v.iter_mut().zip(cols) {
                    *x = value(c)?;
                }
                Ok(v)
            };
            let t = value(t_col)?;
            if let Some(&prev) = m.t.last() {
                if t <= prev {
                    return Err(row_err(
                        line,
                        format!("column `t`: {t} does not increase (previous {prev})"),
                    ));
                }
            }
            m.t.push(t);
            m.q.push(vector(&q)?);
            m.tau.push(vector(&tau)?);
            if let (Some(cols), Some(v)) = (&qd, &mut m.qd) {
                v.push(vector(cols)?);
            }
            if let (Some(cols), Some(v)) = (&qdd, &mut m.qdd) {
                v.push(vector(cols)?);
            }
        }
        Ok(m)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Writes `t`, `q_`, then optionally `qd_`/`qdd_`, then `tau_` columns.
pub fn write_csv<const N: usize>(
    path: &Path,
    joints: &[&str],
    t: &[f64],
    columns: &[(&str, &[[f64; N]])],
) -> Result<(), DataError> {
    let io = |source: std::io::Error| DataError::Io {
        path: path.to_owned(),
        source,
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| io(e.into()))?;
    let mut header = vec!["t".to_string()];
    for (prefix, _) in columns {
        header.extend(joints.iter().map(|j| format!("{prefix}_{j}")));
    }
    w.write_record(&header).map_err(|e| io(e.into()))?;
    for (k, &tk) in t.iter().enumerate() {
        let mut row = vec![format!("{tk}")];
        for (_, values) in columns {
            row.extend(values[k].iter().map(|x| format!("{x}")));
        }
        w.write_record(&row).map_err(|e| io(e.into()))?;
    }
    w.flush().map_err(io)
}
