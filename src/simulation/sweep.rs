//! Parameter sweeps: a scenario with some of its keys varied over a grid, each grid point a
//! scenario of its own, and the metrics of every point and controller as one flat row.
//!
//! A key is a dotted path into the scenario file (`payload.mass`, `controllers.actc.gamma`);
//! through an array of tables (`payload`) it sets the field in every element.

use std::path::Path;

use crate::error::{Error, Result};
use crate::simulation::Metrics;
use crate::simulation::Scenario;

/// One varied key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// The dotted key into the scenario (`payload.mass`).
    pub key: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

fn vary_err(spec: &str, message: impl Into<String>) -> Error {
    Error::Scenario {
        line: None,
        path: "--vary".into(),
        field: spec.into(),
        message: message.into(),
    }
}

impl Vary {
    /// `key=start:stop:step` (stop included when the steps reach it) or `key=a,b,c`.
    pub fn parse(spec: &str) -> Result<Vary> {
        let (key, range) = spec
            .split_once('=')
            .ok_or_else(|| vary_err(spec, "expected key=start:stop:step or key=a,b,c"))?;
        let num = |s: &str| -> Result<f64> {
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(vary_err(spec, format!("`{s}` is not a finite number"))),
            }
        };
        let values = if range.contains(':') {
            let parts: Vec<&str> = range.split(':').collect();
            let [a, b, h] = parts[..] else {
                return Err(vary_err(spec, "a range is start:stop:step"));
            };
            let (a, b, h) = (num(a)?, num(b)?, num(h)?);
            if !(h > 0.0) || b < a {
                return Err(vary_err(spec, "a range needs step > 0 and stop ≥ start"));
            }
            let count = ((b - a) / h + 1e-9).floor() as usize + 1;
            if count > 10_000_000 {
                return Err(vary_err(
                    spec,
                    format!("{count} values is too many for one key"),
                ));
            }
            (0..count).map(|k| a + k as f64 * h).collect()
        } else {
            range.split(',').map(num).collect::<Result<Vec<f64>>>()?
        };
        if key.is_empty() || values.is_empty() {
            return Err(vary_err(spec, "no key or no values"));
        }
        Ok(Vary {
            key: key.to_string(),
            values,
        })
    }
}

/// The grid: every combination of the keys' values, the first key varying slowest.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The varied keys, slowest first.
    pub keys: Vec<Vary>,
}

impl Grid {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.keys.iter().map(|k| k.values.len()).product()
    }

    /// Whether the grid has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of point `index`.
    pub fn point(&self, mut index: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.keys.len()];
        for (k, vary) in self.keys.iter().enumerate().rev() {
            let n = vary.values.len();
            out[k] = vary.values[index % n];
            index /= n;
        }
        out
    }
}

/// Sets `key` (dotted) to `value` in `doc`; through arrays of tables, in every element.
fn set(doc: &mut toml::Value, key: &[&str], value: f64) -> std::result::Result<(), String> {
    match doc {
        toml::Value::Array(items) => {
            if items.is_empty() {
                return Err("is an empty array".into());
            }
            items.iter_mut().try_for_each(|v| set(v, key, value))
        }
        toml::Value::Table(t) => {
            let Some((first, rest)) = key.split_first() else {
                return Err("names a table, not a number".into());
            };
            if rest.is_empty() {
                match t.get(*first) {
                    Some(toml::Value::Float(_) | toml::Value::Integer(_)) | None => {
                        t.insert(first.to_string(), toml::Value::Float(value));
                        Ok(())
                    }
                    Some(other) => {
                        Err(format!("`{first}` is a {}, not a number", other.type_str()))
                    }
                }
            } else {
                let next = t
                    .get_mut(*first)
                    .ok_or_else(|| format!("the scenario has no `{first}`"))?;
                set(next, rest, value)
            }
        }
        other => Err(format!("reaches a {}, not a table", other.type_str())),
    }
}

/// The scenario of one grid point: the file's text with every key set, parsed and checked.
pub fn point_scenario(path: &Path, text: &str, grid: &Grid, index: usize) -> Result<Scenario> {
    let mut doc: toml::Value = toml::from_str(text).map_err(|e| Error::ScenarioSyntax {
        path: path.into(),
        location: None,
        message: e.message().trim().to_owned(),
    })?;
    for (vary, value) in grid.keys.iter().zip(grid.point(index)) {
        let parts: Vec<&str> = vary.key.split('.').collect();
        set(&mut doc, &parts, value).map_err(|message| Error::Scenario {
            line: None,
            path: path.into(),
            field: vary.key.clone(),
            message,
        })?;
    }
    let text = toml::to_string(&doc).map_err(|e| Error::Scenario {
        line: None,
        path: path.into(),
        field: "--vary".into(),
        message: e.to_string(),
    })?;
    Scenario::parse(path, &text)
}

/// The CSV header: `point`, the keys, `controller`, then the metrics per joint.
pub fn header(grid: &Grid, joints: usize) -> Vec<String> {
    let mut h = vec!["point".to_string()];
    h.extend(grid.keys.iter().map(|k| k.key.clone()));
    h.push("controller".into());
    for name in PER_JOINT {
        h.extend((1..=joints).map(|j| format!("{name}_{j}")));
    }
    h.extend(["settling_time", "diverged", "diverged_at"].map(String::from));
    h
}

const PER_JOINT: [&str; 6] = [
    "rms_error_before",
    "rms_error_after",
    "max_error_after",
    "final_error",
    "max_torque",
    "torque_variation",
];

/// One row of the CSV (empty fields where a value does not exist).
pub fn row(index: usize, values: &[f64], m: &Metrics) -> Vec<String> {
    let mut r = vec![index.to_string()];
    r.extend(values.iter().map(|v| format!("{v}")));
    r.push(m.controller.clone());
    for v in [
        &m.rms_error_before,
        &m.rms_error_after,
        &m.max_error_after,
        &m.final_error,
        &m.max_torque,
        &m.torque_variation,
    ] {
        r.extend(v.iter().map(|x| format!("{x}")));
    }
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    r.push(opt(m.settling_time));
    r.push(m.diverged.to_string());
    r.push(opt(m.diverged_at));
    r
}
