//! The report's figures of a run: tracking, errors, torques, paths, parameter estimates and the
//! task-space views, each a plots::Figure to draw.

use super::*;

impl Report<'_> {
    /// Every figure of the report, with its file stem.
    pub(super) fn figures(&self) -> Vec<(String, Figure)> {
        let mut figs = Vec::new();
        for o in self.outcomes {
            let r = &o.run;
            let (tracking, errors) = self.joint_figures(o);
            figs.push((format!("tracking_{}", r.controller), tracking));
            figs.push((format!("errors_{}", r.controller), errors));
            if !r.series.theta_hat.is_empty() {
                figs.push((format!("params_{}", r.controller), self.params_figure(o)));
            }
        }
        figs.push((
            "errors_all".into(),
            self.overlay(
                "Tracking errors, all controllers",
                &|o, k, j| o.run.series.q_des[k][j] - o.run.series.q[k][j],
                "error",
            ),
        ));
        // On a log axis, CTC's 0.4 rad and the adaptive laws' 1e-3 rad are both readable.
        figs.push((
            "errors_log".into(),
            self.overlay(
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
            self.overlay(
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

    /// The height of a figure with a panel per joint.
    fn joint_figure_height(&self) -> u32 {
        (260 * self.prismatic.len() as u32).clamp(420, 1400)
    }

    /// One controller's tracking (desired and actual q) and error figures, a panel per joint.
    fn joint_figures(&self, o: &Outcome) -> (Figure, Figure) {
        let (r, s) = (&o.run, &o.run.series);
        let c = controller_color(&r.controller);
        let mut tracking = Vec::new();
        let mut errors = Vec::new();
        for j in 0..self.prismatic.len() {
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
            let error = thin(&s.t, |k| s.q_des[k][j] - s.q[k][j]);
            p.lines.push(controller_line(o, error));
            p.vline = self.vline();
            errors.push(p);
        }
        let figure = |title: &str, panels| Figure {
            title: format!("{title}, {}", r.controller.to_uppercase()),
            panels,
            size: (1000, self.joint_figure_height()),
        };
        (
            figure("Joint tracking", tracking),
            figure("Tracking errors", errors),
        )
    }

    /// Every controller's `y(outcome, step, joint)` in one panel per joint: `what` is `error`,
    /// `log error` or `torque` (the axis label and unit).
    fn overlay(
        &self,
        title: &str,
        y: &dyn Fn(&Outcome, usize, usize) -> f64,
        what: &str,
    ) -> Figure {
        let panels = (0..self.prismatic.len())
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
                    p.lines.push(controller_line(o, thin(&s.t, |k| y(o, k, j))));
                }
                p.vline = self.vline();
                p
            })
            .collect();
        Figure {
            title: title.into(),
            panels,
            size: (1000, self.joint_figure_height()),
        }
    }

    /// A task-space scenario's path against its reference, seen from above (xy) and from the
    /// side (xz).
    pub(super) fn task_path_figure(&self) -> Figure {
        let panel = |plane: &str| {
            let mut p = plane_panel(format!("{plane} projection"), plane);
            for o in self.outcomes {
                let s = &o.run.series;
                p.lines.push(controller_line(
                    o,
                    projected(plane, s.t.len(), |k| s.tool[k]),
                ));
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
    pub(super) fn task_error_figure(&self) -> Figure {
        let panel = |which: usize, label: &str| {
            let title = ["position error", "orientation error"][which];
            let mut p = Panel::new(title, "time (s)", label);
            for o in self.outcomes {
                let s = &o.run.series;
                p.lines.push(controller_line(
                    o,
                    thin(&s.t, |k| o.task_errors.get(k).map_or(0.0, |e| e[which])),
                ));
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

    pub(super) fn path_figure(&self) -> Figure {
        let plane = &self.scenario.report.plane;
        let mut p = plane_panel(format!("end-effector path, {plane} plane"), plane);
        for o in self.outcomes {
            let s = &o.run.series;
            p.lines.push(controller_line(
                o,
                projected(plane, s.t.len(), |k| s.tool[k]),
            ));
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
    pub(super) fn params_figure(&self, o: &Outcome) -> Figure {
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
}

/// One controller's series in its colour, labelled with its name.
fn controller_line(o: &Outcome, points: Vec<(f64, f64)>) -> Line {
    Line {
        label: o.run.controller.clone(),
        points,
        color: controller_color(&o.run.controller),
        dashed: false,
    }
}

/// An empty panel of paths in `plane` (`xy`, `xz` or `yz`), metres on both axes at one scale.
fn plane_panel(title: String, plane: &str) -> Panel {
    let axes: Vec<char> = plane.chars().collect();
    let mut p = Panel::new(
        title,
        format!("{} (m)", axes[0]),
        format!("{} (m)", axes[1]),
    );
    p.equal_aspect = true;
    p
}
