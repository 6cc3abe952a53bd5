//! The report of a scenario: figures, animation, CSV time series, metrics JSON, and report.md /
//! report.html (the latter self-contained, images embedded).

pub mod animation;
pub mod heatmap;
pub mod plots;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use base64::Engine as _;

use crate::error::{Error, Result};
use crate::simulation::metrics::Metrics;
use crate::simulation::run::Outcome;
use crate::simulation::scenario::{Gain, Scenario};
use animation::Animation;
use plots::{controller_color, Figure, Line, Mark, Panel, DESIRED, PALETTE};

/// What a report wrote and how long the rendering took.
pub struct Written {
    pub files: Vec<PathBuf>,
    pub frames: usize,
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

pub struct Report<'a> {
    pub scenario: &'a Scenario,
    pub outcomes: &'a [Outcome],
    pub prismatic: Vec<bool>,
}

impl Report<'_> {
    fn vline(&self) -> Option<(f64, String)> {
        self.scenario
            .first_load()
            .map(|(t, mass)| (t, format!("payload {mass} kg")))
    }

    fn figures(&self) -> Vec<(String, Figure)> {
        let n = self.prismatic.len();
        let mut figs = Vec::new();
        let height = (260 * n as u32).clamp(420, 1400);
        for o in self.outcomes {
            let r = &o.run;
            let s = &r.series;
            let c = controller_color(&r.controller);
            let mut tracking = Vec::new();
            let mut errors = Vec::new();
            for j in 0..n {
                let (u, _) = unit(self.prismatic[j]);
                let mut p = Panel::new(
                    format!("joint {} ({})", j + 1, r.joint_names[j]),
                    "time (s)",
                    format!("q{} ({u})", j + 1),
                );
                p.lines.push(Line {
                    label: "desired".into(),
                    points: thin(&s.t, |k| s.q_des[k][j]),
                    color: DESIRED,
                    dashed: true,
                });
                p.lines.push(Line {
                    label: format!("actual ({})", r.controller),
                    points: thin(&s.t, |k| s.q[k][j]),
                    color: c,
                    dashed: false,
                });
                p.vline = self.vline();
                tracking.push(p);
                let mut p = Panel::new(
                    format!("joint {} error", j + 1),
                    "time (s)",
                    format!("e{} = q{}d − q{} ({u})", j + 1, j + 1, j + 1),
                );
                p.lines.push(Line {
                    label: r.controller.clone(),
                    points: thin(&s.t, |k| s.q_des[k][j] - s.q[k][j]),
                    color: c,
                    dashed: false,
                });
                p.vline = self.vline();
                errors.push(p);
            }
            figs.push((
                format!("tracking_{}", r.controller),
                Figure {
                    title: format!("Joint tracking, {}", r.controller.to_uppercase()),
                    panels: tracking,
                    size: (1000, height),
                },
            ));
            figs.push((
                format!("errors_{}", r.controller),
                Figure {
                    title: format!("Tracking errors, {}", r.controller.to_uppercase()),
                    panels: errors,
                    size: (1000, height),
                },
            ));
            if !s.theta_hat.is_empty() {
                figs.push((format!("params_{}", r.controller), self.params_figure(o)));
            }
        }
        let overlay =
            |title: &str, y: &dyn Fn(&Outcome, usize, usize) -> f64, what: &str| -> Figure {
                let panels = (0..n)
                    .map(|j| {
                        let (u, tu) = unit(self.prismatic[j]);
                        let unit = if what == "torque" { tu } else { u };
                        let label = match what {
                            "torque" => format!("τ{} ({unit})", j + 1),
                            "log error" => format!("log₁₀ |e{}| ({unit})", j + 1),
                            _ => format!("e{} ({unit})", j + 1),
                        };
                        let mut p = Panel::new(format!("joint {}", j + 1), "time (s)", label);
                        for o in self.outcomes {
                            let s = &o.run.series;
                            p.lines.push(Line {
                                label: o.run.controller.clone(),
                                points: thin(&s.t, |k| y(o, k, j)),
                                color: controller_color(&o.run.controller),
                                dashed: false,
                            });
                        }
                        p.vline = self.vline();
                        p
                    })
                    .collect();
                Figure {
                    title: title.into(),
                    panels,
                    size: (1000, height),
                }
            };
        figs.push((
            "errors_all".into(),
            overlay(
                "Tracking errors, all controllers",
                &|o, k, j| o.run.series.q_des[k][j] - o.run.series.q[k][j],
                "error",
            ),
        ));
        // On a log axis, CTC's 0.4 rad and the adaptive laws' 1e-3 rad are both readable.
        figs.push((
            "errors_log".into(),
            overlay(
                "Tracking errors |e|, all controllers, logarithmic",
                &|o, k, j| {
                    (o.run.series.q_des[k][j] - o.run.series.q[k][j])
                        .abs()
                        .max(1e-12)
                        .log10()
                },
                "log error",
            ),
        ));
        figs.push((
            "torques".into(),
            overlay(
                "Control torques",
                &|o, k, j| o.run.series.tau[k][j],
                "torque",
            ),
        ));
        figs.push(("ee_path".into(), self.path_figure()));
        if self.scenario.task.is_some() {
            figs.push(("task_path".into(), self.task_path_figure()));
            figs.push(("task_errors".into(), self.task_error_figure()));
        }
        figs
    }

    /// A task-space scenario's path against its reference, seen from above (xy) and from the
    /// side (xz).
    fn task_path_figure(&self) -> Figure {
        let panel = |plane: &str| {
            let axes: Vec<char> = plane.chars().collect();
            let mut p = Panel::new(
                format!("{plane} projection"),
                format!("{} (m)", axes[0]),
                format!("{} (m)", axes[1]),
            );
            p.equal_aspect = true;
            for o in self.outcomes {
                let s = &o.run.series;
                p.lines.push(Line {
                    label: o.run.controller.clone(),
                    points: projected(plane, s.t.len(), |k| s.tool[k]),
                    color: controller_color(&o.run.controller),
                    dashed: false,
                });
            }
            if let Some(first) = self.outcomes.first() {
                let s = &first.run.series;
                p.lines.push(Line {
                    label: "reference".into(),
                    points: projected(plane, s.t.len(), |k| s.tool_des[k]),
                    color: DESIRED,
                    dashed: true,
                });
            }
            p
        };
        Figure {
            title: "Task-space path against the reference".into(),
            panels: vec![panel("xy"), panel("xz")],
            size: (1400, 700),
        }
    }

    /// The `[task]` section of the report: the reference, the gains and the Cartesian metrics.
    fn task_markdown(&self, md: &mut String) {
        let Some(task) = &self.scenario.task else {
            return;
        };
        let frame = task.frame.as_deref().unwrap_or(&self.scenario.tool);
        let _ = writeln!(md, "\n## Task space\n");
        let _ = writeln!(
            md,
            "Frame `{frame}` on a horizontal circle of radius {} m, period {} s, at its start orientation. Errors: ‖p_d − p‖ and the angle of R_d Rᵀ, after the load; settling: time after the load beyond which the position error stays below {} mm.\n",
            task.radius, task.period, crate::simulation::task::POSITION_BAND_MM
        );
        if let Some(c) = &task.osc {
            let _ = writeln!(md, "- OSC: K_p = {}, K_d = {}, posture K_p = {}, K_d = {}, damping {}, on the nominal model", gain_text(&c.kp), gain_text(&c.kd), c.posture_kp, c.posture_kd, c.damping);
        }
        if let Some(c) = &task.adaptive {
            let _ = writeln!(md, "- adaptive OSC: Λ = {}, K_D = {} · M_ii(q₀), Γ_j = {} (|θ_j| + 0.01), posture {}, damping {}, θ̂(0) = nominal", gain_text(&c.lambda), c.kd, c.gamma, c.posture_kp, c.damping);
        }
        let _ = writeln!(md, "\n| controller | RMS position (mm) | max position (mm) | RMS orientation (°) | max orientation (°) | settling (s) | torque variation (N·m) | min eigenvalue of the task metric | damped steps |");
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
        for o in self.outcomes {
            let Some(t) = &o.metrics.task else { continue };
            let settle = t
                .settling_time
                .map_or("never".to_string(), |x| format!("{x:.3}"));
            let _ = writeln!(
                md,
                "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {settle} | {:.1} | {} | {} |",
                o.metrics.controller,
                t.rms_position_error_mm,
                t.max_position_error_mm,
                t.rms_orientation_error_deg,
                t.max_orientation_error_deg,
                t.torque_variation,
                t.min_task_eigenvalue
                    .map_or("–".into(), |x| format!("{x:.3e}")),
                t.damped_steps.map_or("–".into(), |x| x.to_string()),
            );
        }
    }

    /// A task-space scenario's Cartesian errors over time, every controller.
    fn task_error_figure(&self) -> Figure {
        let panel = |which: usize, label: &str| {
            let title = ["position error", "orientation error"][which];
            let mut p = Panel::new(title, "time (s)", label);
            for o in self.outcomes {
                let s = &o.run.series;
                p.lines.push(Line {
                    label: o.run.controller.clone(),
                    points: thin(&s.t, |k| o.task_errors.get(k).map_or(0.0, |e| e[which])),
                    color: controller_color(&o.run.controller),
                    dashed: false,
                });
            }
            p.vline = self.vline();
            p
        };
        Figure {
            title: "Cartesian errors".into(),
            panels: vec![panel(0, "‖p_d − p‖ (mm)"), panel(1, "‖log(R_d R^T)‖ (°)")],
            size: (1000, 700),
        }
    }

    fn path_figure(&self) -> Figure {
        let plane = &self.scenario.report.plane;
        let axes: Vec<char> = plane.chars().collect();
        let mut p = Panel::new(
            format!("end-effector path, {plane} plane"),
            format!("{} (m)", axes[0]),
            format!("{} (m)", axes[1]),
        );
        p.equal_aspect = true;
        for o in self.outcomes {
            let s = &o.run.series;
            p.lines.push(Line {
                label: o.run.controller.clone(),
                points: projected(plane, s.t.len(), |k| s.tool[k]),
                color: controller_color(&o.run.controller),
                dashed: false,
            });
            if let Some(tl) = self.scenario.t_load() {
                let k = ((tl / self.scenario.dt).round() as usize).min(s.t.len() - 1);
                p.marks.push(Mark {
                    label: format!("payload attached ({})", o.run.controller),
                    at: animation::project(plane, s.tool[k]),
                    color: controller_color(&o.run.controller),
                });
            }
        }
        // The desired path last, so that it stays visible over paths that follow it closely.
        if let Some(first) = self.outcomes.first() {
            let s = &first.run.series;
            p.lines.push(Line {
                label: "desired".into(),
                points: projected(plane, s.t.len(), |k| s.tool_des[k]),
                color: DESIRED,
                dashed: true,
            });
        }
        Figure {
            title: "End-effector path, desired against actual".into(),
            panels: vec![p],
            size: (900, 900),
        }
    }

    /// The estimates that moved most, each against its true value (dashed).
    fn params_figure(&self, o: &Outcome) -> Figure {
        let s = &o.run.series;
        let first = &s.theta_hat[0];
        let mut moved: Vec<(usize, f64)> = (0..first.len())
            .map(|j| {
                let d = s
                    .theta_hat
                    .iter()
                    .map(|th| (th[j] - first[j]).abs())
                    .fold(0.0, f64::max);
                (j, d.max((o.run.params_true[j] - first[j]).abs()))
            })
            .filter(|(_, d)| *d > 1e-9)
            .collect();
        moved.sort_by(|a, b| b.1.total_cmp(&a.1));
        moved.truncate(6);
        moved.sort_by_key(|m| m.0);
        let t = &s.t[..s.theta_hat.len()];
        let mut p = Panel::new(
            "estimates (solid) and true values (dashed)",
            "time (s)",
            "parameter (SI units)",
        );
        for (i, (j, _)) in moved.iter().enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            p.lines.push(Line {
                label: o.run.param_names[*j].clone(),
                points: thin(t, |k| s.theta_hat[k][*j]),
                color: c,
                dashed: false,
            });
            let truth = o.run.params_true[*j];
            p.lines.push(Line {
                label: format!("{} true", o.run.param_names[*j]),
                points: vec![(t[0], truth), (*t.last().unwrap(), truth)],
                color: c,
                dashed: true,
            });
        }
        p.vline = self.vline();
        Figure {
            title: format!("Parameter estimates, {}", o.run.controller.to_uppercase()),
            panels: vec![p],
            size: (1000, 560),
        }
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

    fn markdown(
        &self,
        images: &[(String, String)],
        simulation: Duration,
        rendering: Option<Duration>,
    ) -> String {
        let sc = self.scenario;
        let mut md = String::new();
        let title = sc
            .report
            .title
            .clone()
            .unwrap_or_else(|| format!("{} on `{}`", sc.path.display(), sc.robot));
        let _ = writeln!(md, "# {title}\n");
        let _ = writeln!(
            md,
            "Generated by `symdyn report` from `{}`.\n",
            sc.path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        );
        let _ = writeln!(md, "## Scenario\n");
        let _ = writeln!(
            md,
            "- robot: `{}`; duration {} s; step {} s; integrator {:?}; tool frame `{}`",
            sc.robot, sc.duration, sc.dt, sc.integrator, sc.tool
        );
        for (j, tr) in sc.trajectory.iter().enumerate() {
            let terms: Vec<String> = tr
                .terms
                .iter()
                .map(|t| format!("{} sin({} t + {:.4})", t.amplitude, t.omega, t.phase))
                .collect();
            let _ = writeln!(
                md,
                "- q{}_d(t) = {} + {}",
                j + 1,
                tr.offset,
                terms.join(" + ")
            );
        }
        for p in &sc.payload {
            let _ = writeln!(
                md,
                "- payload: {} kg at frame `{}` from t = {} s",
                p.mass, p.frame, p.time
            );
        }
        let _ = writeln!(md, "\n## Gains\n");
        if let Some(c) = &sc.controllers.ctc {
            let _ = writeln!(
                md,
                "- CTC: K_p = {}, K_d = {}, on the nominal model",
                gain_text(&c.kp),
                gain_text(&c.kd)
            );
        }
        if let Some(c) = &sc.controllers.actc {
            let _ = writeln!(
                md,
                "- ACTC: K_p = {}, K_d = {}, Λ = {}, Γ = {}, θ̂(0) = nominal",
                gain_text(&c.kp),
                gain_text(&c.kd),
                gain_text(&c.lambda),
                gain_text(&c.gamma)
            );
        }
        if let Some(c) = &sc.controllers.slotine_li {
            let _ = writeln!(
                md,
                "- Slotine–Li: Λ = {}, K_D = {}, Γ = {}, θ̂(0) = nominal",
                gain_text(&c.lambda),
                gain_text(&c.kd),
                gain_text(&c.gamma)
            );
        }
        self.task_markdown(&mut md);
        let _ = writeln!(md, "\n## Metrics\n");
        let _ = writeln!(md, "Errors e = q_d − q per joint; RMS before and after the load; settling: time after the load beyond which every |e_j| < 0.01.\n");
        let _ = writeln!(md, "| controller | RMS error before | RMS error after | max error after | final error | settling time (s) | max torque | torque variation after | diverged |");
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
        for o in self.outcomes {
            let m: &Metrics = &o.metrics;
            let settle = m
                .settling_time
                .map_or("never".to_string(), |t| format!("{t:.3}"));
            let div = m
                .diverged_at
                .map_or("no".to_string(), |t| format!("at {t:.3} s"));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                m.controller,
                fmt_vec(&m.rms_error_before),
                fmt_vec(&m.rms_error_after),
                fmt_vec(&m.max_error_after),
                fmt_vec(&m.final_error),
                settle,
                fmt_vec(&m.max_torque),
                fmt_vec(&m.torque_variation),
                div
            );
        }
        let _ = writeln!(md, "\nThe same figures, unrounded, are in `metrics.json` (what `symdyn simulate --json` prints).\n");
        let _ = writeln!(
            md,
            "Simulation took {:.3} s{}.\n",
            simulation.as_secs_f64(),
            rendering.map_or(String::new(), |r| format!(
                ", rendering {:.3} s",
                r.as_secs_f64()
            ))
        );
        let _ = writeln!(md, "## Figures\n");
        for (caption, file) in images {
            let _ = writeln!(md, "### {caption}\n\n![{caption}]({file})\n");
        }
        let _ = writeln!(md, "## Where symdyn departs from the paper\n");
        let _ = writeln!(md, "{}", DEPARTURES);
        md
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
    std::fs::write(&path, html(&md, out)).map_err(|e| out_err(&path, e.to_string()))?;
    files.push(path);
    Ok(Written {
        files,
        frames,
        rendering,
    })
}

/// The report's Markdown as a self-contained HTML page (pulldown-cmark, with tables), its images
/// embedded as data URIs.
fn html(md: &str, dir: &Path) -> String {
    use pulldown_cmark::{Event, Options, Parser, Tag};
    let events = Parser::new_ext(md, Options::ENABLE_TABLES).map(|event| match event {
        Event::Start(Tag::Image {
            link_type,
            dest_url,
            title,
            id,
        }) => Event::Start(Tag::Image {
            link_type,
            dest_url: data_uri(dir, &dest_url).map_or(dest_url, Into::into),
            title,
            id,
        }),
        other => other,
    });
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, events);
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>symdyn report</title>\n\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:auto}} img{{max-width:100%}} \
         table{{border-collapse:collapse;font-size:90%}} th,td{{border:1px solid #999;padding:4px}}</style>\n\
         </head>\n<body>\n{body}</body></html>\n"
    )
}

/// A figure of the report folder as a data URI, if it is there.
fn data_uri(dir: &Path, file: &str) -> Option<String> {
    let mime = if file.ends_with(".gif") {
        "image/gif"
    } else {
        "image/png"
    };
    let bytes = std::fs::read(dir.join(file)).ok()?;
    let data = base64::engine::general_purpose::STANDARD.encode(bytes);
    Some(format!("data:{mime};base64,{data}"))
}
