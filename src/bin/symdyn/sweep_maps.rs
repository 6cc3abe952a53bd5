//! The heat maps of a sweep, read back from its CSV: per controller, the RMS error after the
//! load and the settling time over the first two varied keys, for any number of keys.
//!
//! One key gives a single-row map. With three or more, the keys after the second select a
//! slice: one pair of maps per slice while there are at most [`MAX_SLICES`], else one pair
//! whose cells hold the worst value over all slices (largest error, latest settling).

use std::collections::BTreeMap;
use std::path::Path;

use symdyn::report::heatmap::{self, Heatmap};

/// More slices than this would flood the folder; the worst case over them is written instead.
pub const MAX_SLICES: usize = 12;

/// The two metrics of one point and controller: log₁₀ of the joints' RMS of the RMS error after
/// the load (`None` when diverged), and the settling time (`None` when it never settles).
type Cell = (Option<f64>, Option<f64>);
/// Key values as bits, so that they order and compare exactly: (x, y, the rest).
type Point = (u64, u64, Vec<u64>);

/// Writes the maps into `out` and returns how many it wrote.
pub fn write_heatmaps(csv_path: &Path, keys: &[String], out: &Path) -> anyhow::Result<usize> {
    if keys.is_empty() {
        return Ok(0);
    }
    let by = read_cells(csv_path, keys.len())?;
    let mut written = 0;
    for (controller, cells) in &by {
        let maps = Maps {
            cells,
            keys,
            controller,
            out,
        };
        let mut slices: Vec<&Vec<u64>> = cells.keys().map(|p| &p.2).collect();
        slices.sort();
        slices.dedup();
        if slices.len() <= MAX_SLICES {
            for slice in slices {
                let (name, title) = slice_label(&keys[2.min(keys.len())..], slice);
                written += maps.write_pair(&name, &title, |p| &p.2 == slice, false)?;
            }
        } else {
            let title = format!(" (worst over {})", keys[2..].join(", "));
            written += maps.write_pair("", &title, |_| true, true)?;
        }
    }
    Ok(written)
}

/// One controller's cells, and where its maps go.
struct Maps<'a> {
    cells: &'a BTreeMap<Point, Cell>,
    keys: &'a [String],
    controller: &'a str,
    out: &'a Path,
}

/// Per controller, every point's cell, from the CSV (keys in columns 1..=k).
fn read_cells(
    csv_path: &Path,
    k: usize,
) -> anyhow::Result<BTreeMap<String, BTreeMap<Point, Cell>>> {
    let mut r = csv::Reader::from_path(csv_path)?;
    let head = r.headers()?.clone();
    let col = |name: &str| head.iter().position(|h| h == name);
    let rms_cols: Vec<usize> = (0..head.len())
        .filter(|&i| head[i].starts_with("rms_error_after_"))
        .collect();
    let (Some(cc), Some(sc), Some(dc)) = (col("controller"), col("settling_time"), col("diverged"))
    else {
        return Ok(BTreeMap::new());
    };
    let mut by: BTreeMap<String, BTreeMap<Point, Cell>> = BTreeMap::new();
    for rec in r.records() {
        let rec = rec?;
        let num = |i: usize| rec.get(i).and_then(|s| s.parse::<f64>().ok());
        let Some(values) = (1..=k).map(num).collect::<Option<Vec<f64>>>() else {
            continue;
        };
        let bits: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        let rms: Vec<f64> = rms_cols
            .iter()
            .map(|&i| num(i).unwrap_or(f64::NAN))
            .collect();
        let mean = (rms.iter().map(|v| v * v).sum::<f64>() / rms.len().max(1) as f64).sqrt();
        let diverged = rec.get(dc) == Some("true");
        let point = (
            bits[0],
            bits.get(1).copied().unwrap_or(0),
            bits[2.min(k)..].to_vec(),
        );
        let cell = (
            (!diverged && mean.is_finite()).then(|| mean.log10()),
            num(sc),
        );
        by.entry(rec.get(cc).unwrap_or("").to_owned())
            .or_default()
            .insert(point, cell);
    }
    Ok(by)
}

/// The file-name suffix and the title suffix of a slice, e.g. `_payload.time=2` and
/// ` (payload.time = 2)`; empty for no extra keys.
fn slice_label(keys: &[String], slice: &[u64]) -> (String, String) {
    if keys.is_empty() {
        return (String::new(), String::new());
    }
    let parts: Vec<(String, String)> = keys
        .iter()
        .zip(slice)
        .map(|(k, b)| (k.clone(), format!("{}", f64::from_bits(*b))))
        .collect();
    let name = parts.iter().map(|(k, v)| format!("_{k}={v}")).collect();
    let title = parts
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ");
    (name, format!(" ({title})"))
}

/// The worse of two values of a cell's metric: `None` (diverged, never settled) is worst.
fn worse(a: Option<Option<f64>>, b: Option<f64>) -> Option<Option<f64>> {
    Some(match (a, b) {
        (None, b) => b,
        (Some(None), _) | (_, None) => None,
        (Some(Some(a)), Some(b)) => Some(a.max(b)),
    })
}

impl Maps<'_> {
    /// The RMS-error and settling-time maps over the points `pick` selects, reduced to the
    /// worst value per (x, y) when `reduce`: `heatmap_{rms,settling}_{controller}{name}.png`.
    fn write_pair(
        &self,
        name: &str,
        title: &str,
        pick: impl Fn(&Point) -> bool,
        reduce: bool,
    ) -> anyhow::Result<usize> {
        let chosen: Vec<(&Point, &Cell)> = self.cells.iter().filter(|(p, _)| pick(p)).collect();
        let axis = |f: fn(&Point) -> u64| {
            let mut v: Vec<f64> = chosen.iter().map(|(p, _)| f64::from_bits(f(p))).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (xs, ys) = (axis(|p| p.0), axis(|p| p.1));
        let index = |v: &[f64], b: u64| v.iter().position(|x| x.to_bits() == b).unwrap_or(0);
        for (what, label, unit, metric) in [
            (
                "rms",
                "log₁₀ RMS error after the load (grey: diverged)",
                "log₁₀ rad",
                0,
            ),
            (
                "settling",
                "settling time after the load (grey: never)",
                "s",
                1,
            ),
        ] {
            let mut grid: Vec<Vec<Option<Option<f64>>>> = vec![vec![None; ys.len()]; xs.len()];
            for (p, c) in &chosen {
                let v = if metric == 0 { c.0 } else { c.1 };
                let slot = &mut grid[index(&xs, p.0)][index(&ys, p.1)];
                *slot = if reduce { worse(*slot, v) } else { Some(v) };
            }
            let h = Heatmap {
                title: format!("{}: {label}{title}", self.controller),
                x_label: self.keys[0].clone(),
                y_label: self.keys.get(1).cloned().unwrap_or_default(),
                value_label: unit.into(),
                xs: xs.clone(),
                ys: ys.clone(),
                values: grid
                    .into_iter()
                    .map(|col| col.into_iter().map(Option::flatten).collect())
                    .collect(),
            };
            let stem = self
                .out
                .join(format!("heatmap_{what}_{}{name}", self.controller));
            heatmap::write(&h, &stem).map_err(|e| anyhow::anyhow!(e))?;
        }
        Ok(2)
    }
}

#[cfg(test)]
mod tests {
    use super::worse;

    /// A diverged or never-settled cell (`None`) is the worst; otherwise the larger value.
    #[test]
    fn worst_over_slices() {
        let fold = |v: &[Option<f64>]| v.iter().fold(None, |a, &b| worse(a, b)).flatten();
        assert_eq!(fold(&[Some(1.0), Some(3.0), Some(2.0)]), Some(3.0));
        assert_eq!(fold(&[Some(1.0), None, Some(2.0)]), None);
        assert_eq!(fold(&[None, Some(2.0)]), None);
        assert_eq!(fold(&[Some(-2.0)]), Some(-2.0));
    }
}
