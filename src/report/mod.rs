//! The report of a scenario: figures, animation, CSV time series, metrics JSON, and report.md /
//! report.html (the latter self-contained, images embedded).

mod animation;
mod figures;
pub mod heatmap;
mod html;
mod markdown;
pub mod orbit;
pub mod plots;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::simulation::Metrics;
use crate::simulation::Outcome;
use crate::simulation::{Gain, Scenario};
use animation::Animation;
use plots::{controller_color, Figure, Line, Mark, Panel, DESIRED, PALETTE};

/// What a report wrote and how long the rendering took.
pub struct Written {
    /// Every file written.
    pub files: Vec<PathBuf>,
    /// Frames of the animation.
    pub frames: usize,
    /// Time spent drawing.
    pub rendering: Duration,
}

/// Points of a time series, thinned to at most ~2000 for figures.
fn thin(t: &[f64], y: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    let stride = (t.len() / 2000).max(1);
    let mut pts: Vec<(f64, f64)> = (0..t.len()).step_by(stride).map(|k| (t[k], y(k))).collect();
    if let Some(&last) = t.last() {
        if pts.last().map(|p| p.0) != Some(last) {
            pts.push((last, y(t.len() - 1)));
        }
    }
    pts
}

fn unit(joint_kind_prismatic: bool) -> (&'static str, &'static str) {
    if joint_kind_prismatic {
        ("m", "N")
    } else {
        ("rad", "N·m")
    }
}

fn out_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.into(),
        message: message.into(),
    }
}

fn gain_text(g: &Gain) -> String {
    match g {
        Gain::Scalar(x) => format!("{x} I"),
        Gain::Diagonal(v) => format!("diag{v:?}"),
    }
}

/// At most about 2000 points of a path of `len` samples, projected onto `plane`.
fn projected(plane: &str, len: usize, point: impl Fn(usize) -> [f64; 3]) -> Vec<(f64, f64)> {
    let stride = (len / 2000).max(1);
    (0..len)
        .step_by(stride)
        .map(|k| animation::project(plane, point(k)))
        .collect()
}

fn fmt_vec(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.3e}")).collect();
    format!("[{}]", items.join(", "))
}

/// A scenario's runs, ready to be written as a report.
pub struct Report<'a> {
    /// The scenario that was run.
    pub scenario: &'a Scenario,
    /// One outcome per controller.
    pub outcomes: &'a [Outcome],
    /// Whether each joint is prismatic (for units).
    pub prismatic: Vec<bool>,
}

impl Report<'_> {
    fn vline(&self) -> Option<(f64, String)> {
        self.scenario
            .first_load()
            .map(|(t, mass)| (t, format!("payload {mass} kg")))
    }

    fn write_csv(&self, o: &Outcome, path: &Path) -> Result<()> {
        let r = &o.run;
        let s = &r.series;
        let n = r.joint_names.len();
        let mut w = csv::Writer::from_path(path).map_err(|e| out_err(path, e.to_string()))?;
        let mut header: Vec<String> = vec!["t_s".into()];
        for (j, p) in self.prismatic.iter().enumerate() {
            // Column names carry SI units in ASCII.
            let (u, tu) = if *p { ("m", "N") } else { ("rad", "Nm") };
            header.extend([
                format!("q_des_{}_{u}", j + 1),
                format!("q_{}_{u}", j + 1),
                format!("e_{}_{u}", j + 1),
                format!("tau_{}_{tu}", j + 1),
            ]);
        }
        header.extend(
            [
                "tool_des_x_m",
                "tool_des_y_m",
                "tool_des_z_m",
                "tool_x_m",
                "tool_y_m",
                "tool_z_m",
            ]
            .map(String::from),
        );
        if !s.theta_hat.is_empty() {
            header.extend(r.param_names.iter().map(|p| format!("theta_hat_{p}_si")));
        }
        w.write_record(&header)
            .map_err(|e| out_err(path, e.to_string()))?;
        for k in 0..s.t.len() {
            let mut row: Vec<String> = vec![format!("{}", s.t[k])];
            for j in 0..n {
                row.extend(
                    [
                        s.q_des[k][j],
                        s.q[k][j],
                        s.q_des[k][j] - s.q[k][j],
                        s.tau[k][j],
                    ]
                    .map(|x| format!("{x}")),
                );
            }
            row.extend(
                s.tool_des[k]
                    .iter()
                    .chain(&s.tool[k])
                    .map(|x| format!("{x}")),
            );
            if let Some(th) = s.theta_hat.get(k) {
                row.extend(th.iter().map(|x| format!("{x}")));
            }
            w.write_record(&row)
                .map_err(|e| out_err(path, e.to_string()))?;
        }
        w.flush().map_err(|e| out_err(path, e.to_string()))
    }
}

/// The paragraph on the founding paper's errors, shared by reports and the README.
pub const DEPARTURES: &str = "symdyn derives the dynamics from the description instead of copying the paper's equations, and three of them differ. \
(1) The paper's inertia entry a12 = m2 (l1 l2 / 2) cos q2 omits I2 + m2 lc2²: with it, M is not the Hessian of the kinetic energy. The textbook value \
a12 = I2 + m2 (lc2² + l1 lc2 cos q2) is what the derivation gives, and a test checks it. (2) The paper prints g(q) with a leading −g; with angles \
measured from the x axis and gravity along −y, lifting a link needs positive torque, so g1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2) with a plus \
sign. (3) The paper's adaptation law θ̂' = −Γ Yᵀ s, with e = q_d − q, pushes the estimate the wrong way: the error it feeds back has the sign of the \
parameter error, the closed loop has a real positive pole and the run diverges for every Γ > 0 (the `actc-paper-sign` controller reproduces it). \
symdyn uses θ̂' = +Γ Yᵀ s. The paper gives no link inertia; symdyn uses slender rods (I = m l²/12 about the centre of mass).";

/// Writes every output of `report` into `out`.
pub fn write(
    report: &Report,
    out: &Path,
    simulation: Duration,
    mut progress: impl FnMut(&str, usize, usize),
) -> Result<Written> {
    std::fs::create_dir_all(out).map_err(|e| out_err(out, e.to_string()))?;
    let start = Instant::now();
    let mut files = Vec::new();
    let mut images: Vec<(String, String)> = Vec::new();
    let figs = report.figures();
    let nfig = figs.len();
    for (i, (name, fig)) in figs.into_iter().enumerate() {
        let stem = out.join(&name);
        plots::write(&fig, &stem).map_err(|e| out_err(&stem, e))?;
        images.push((fig.title.clone(), format!("{name}.png")));
        files.push(stem.with_extension("png"));
        files.push(stem.with_extension("svg"));
        progress("figures", i + 1, nfig);
    }
    let gif = out.join("animation.gif");
    let anim = Animation {
        runs: report.outcomes.iter().map(|o| &o.run).collect(),
        duration: report.scenario.duration,
        dt: report.scenario.dt,
        payload: report.scenario.first_load(),
        plane: report.scenario.report.plane.clone(),
    };
    let frames = anim
        .write(&gif, |k, n| progress("animation", k + 1, n))
        .map_err(|e| out_err(&gif, e))?;
    images.push(("Animation".into(), "animation.gif".into()));
    files.push(gif);
    for o in report.outcomes {
        let path = out.join(format!("{}.csv", o.run.controller));
        report.write_csv(o, &path)?;
        files.push(path);
    }
    let metrics: Vec<&Metrics> = report.outcomes.iter().map(|o| &o.metrics).collect();
    let path = out.join("metrics.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&metrics).unwrap_or_default(),
    )
    .map_err(|e| out_err(&path, e.to_string()))?;
    files.push(path);
    let rendering = start.elapsed();
    let md = report.markdown(&images, simulation, Some(rendering));
    let path = out.join("report.md");
    std::fs::write(&path, &md).map_err(|e| out_err(&path, e.to_string()))?;
    files.push(path);
    let path = out.join("report.html");
    std::fs::write(&path, html::html(&md, out)).map_err(|e| out_err(&path, e.to_string()))?;
    files.push(path);
    Ok(Written {
        files,
        frames,
        rendering,
    })
}
