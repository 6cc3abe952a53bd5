//! The animated GIF of a scenario: the arms of all controllers side by side, drawn from the
//! generated forward kinematics, with the desired path, a trailing actual path, the payload once
//! attached, a mark at the payload time and a clock.

use std::borrow::Cow;
use std::path::Path;

use plotters::prelude::*;

use crate::report::plots::{self, controller_color, err, init_font, DESIRED, FONT};
use crate::simulation::Run;

/// Frames per second of simulated time.
pub const FPS: f64 = 25.0;
const PANEL: (u32, u32) = (440, 460);
const PAYLOAD: RGBColor = RGBColor(230, 120, 0);
const ALERT: RGBColor = RGBColor(200, 0, 0);
const LINK: RGBColor = RGBColor(60, 60, 60);

/// Picks two coordinates of a world point.
pub fn project(plane: &str, p: [f64; 3]) -> (f64, f64) {
    match plane {
        "xz" => (p[0], p[2]),
        "yz" => (p[1], p[2]),
        _ => (p[0], p[1]),
    }
}

/// The number of frames a run of `duration` seconds gets.
pub fn frame_count(duration: f64) -> usize {
    (duration * FPS + 1e-9).floor() as usize + 1
}

/// A palette with greys and each drawing colour blended towards white, and a lookup table from
/// 15-bit RGB to the nearest entry, so that anti-aliased frames map to indices quickly.
struct Quantizer {
    palette: Vec<u8>,
    lut: Vec<u8>,
}

impl Quantizer {
    fn new(colors: &[RGBColor]) -> Self {
        let mut entries: Vec<[u8; 3]> = (0..16).map(|i| [(i * 17) as u8; 3]).collect();
        for c in colors {
            for f in [0.0, 0.25, 0.5, 0.75, 0.9] {
                let mix = |x: u8| (x as f64 + (255.0 - x as f64) * f).round() as u8;
                entries.push([mix(c.0), mix(c.1), mix(c.2)]);
            }
        }
        entries.truncate(256);
        let mut lut = vec![0u8; 1 << 15];
        for (key, slot) in lut.iter_mut().enumerate() {
            let rgb = [
                ((key >> 10) & 31) << 3 | 4,
                ((key >> 5) & 31) << 3 | 4,
                (key & 31) << 3 | 4,
            ];
            let best = entries
                .iter()
                .enumerate()
                .min_by_key(|(_, e)| {
                    (0..3)
                        .map(|i| (e[i] as i32 - rgb[i] as i32).pow(2))
                        .sum::<i32>()
                })
                .map(|(i, _)| i)
                .unwrap_or(0);
            *slot = best as u8;
        }
        Quantizer {
            palette: entries.concat(),
            lut,
        }
    }

    fn index(&self, rgb: &[u8]) -> Vec<u8> {
        rgb.chunks_exact(3)
            .map(|p| {
                self.lut[((p[0] as usize >> 3) << 10)
                    | ((p[1] as usize >> 3) << 5)
                    | (p[2] as usize >> 3)]
            })
            .collect()
    }
}

/// The chart of one animation panel: plane coordinates in metres.
type Chart<'a> = plots::Chart<'a, BitMapBackend<'a>>;

pub struct Animation<'a> {
    pub runs: Vec<&'a Run>,
    pub duration: f64,
    pub dt: f64,
    /// Time and mass of the payload event, if any.
    pub payload: Option<(f64, f64)>,
    pub plane: String,
}

impl Animation<'_> {
    fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self.runs.iter().flat_map(|r| {
            r.series
                .skeleton
                .iter()
                .flatten()
                .chain(&r.series.tool_des)
                .map(|p| project(&self.plane, *p))
                .chain([(0.0, 0.0)])
        });
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let half = ((x1 - x0).max(y1 - y0) / 2.0 * 1.12).max(0.1);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        ((cx - half, cx + half), (cy - half, cy + half))
    }

    /// One controller's frame at time `t`: the desired path, the tool's trail, the arm, the
    /// clock and the payload and divergence events.
    fn draw_panel(
        &self,
        area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
        run: &Run,
        t: f64,
        bounds: ((f64, f64), (f64, f64)),
    ) -> Result<(), String> {
        let ((x0, x1), (y0, y1)) = bounds;
        let s = &run.series;
        let k = ((t / self.dt).round() as usize).min(s.t.len() - 1);
        let color = controller_color(&run.controller);
        let mut chart = ChartBuilder::on(area)
            .caption(
                run.controller.to_uppercase(),
                (FONT, 20).into_font().color(&color),
            )
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(44)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let axes: Vec<char> = self.plane.chars().collect();
        chart
            .configure_mesh()
            .x_desc(format!("{} (m)", axes[0]))
            .y_desc(format!("{} (m)", axes[1]))
            .label_style((FONT, 12))
            // No grid: it would cost most of the GIF's bytes and hide the arm.
            .disable_mesh()
            .draw()
            .map_err(err)?;
        self.draw_paths(&mut chart, run, k, color)?;
        let tool = self.draw_arm(&mut chart, run, k)?;
        let text_at = |down: f64| (x0 + (x1 - x0) * 0.03, y1 - (y1 - y0) * down);
        let clock = format!("t = {t:5.2} s");
        chart
            .draw_series(std::iter::once(Text::new(clock, text_at(0.06), (FONT, 16))))
            .map_err(err)?;
        self.draw_events(&mut chart, run, t, tool, text_at)
    }

    /// The desired tool path (dashed) and the last two seconds of the actual one.
    fn draw_paths(
        &self,
        chart: &mut Chart<'_>,
        run: &Run,
        k: usize,
        color: RGBColor,
    ) -> Result<(), String> {
        let s = &run.series;
        let stride = (s.tool_des.len() / 400).max(1);
        let desired: Vec<(f64, f64)> = s
            .tool_des
            .iter()
            .step_by(stride)
            .map(|p| project(&self.plane, *p))
            .collect();
        chart
            .draw_series(DashedLineSeries::new(
                desired,
                5,
                4,
                ShapeStyle::from(&DESIRED.mix(0.5)).stroke_width(1),
            ))
            .map_err(err)?;
        let trail_start = k.saturating_sub((2.0 / self.dt) as usize);
        let trail: Vec<(f64, f64)> = s.tool[trail_start..=k]
            .iter()
            .step_by(10)
            .chain(std::iter::once(&s.tool[k]))
            .map(|p| project(&self.plane, *p))
            .collect();
        chart
            .draw_series(LineSeries::new(
                trail,
                ShapeStyle::from(&color).stroke_width(2),
            ))
            .map_err(err)?;
        Ok(())
    }

    /// The arm at step `k`: its links, joints and base; returns the tool point, projected.
    fn draw_arm(&self, chart: &mut Chart<'_>, run: &Run, k: usize) -> Result<(f64, f64), String> {
        let skeleton = &run.series.skeleton[k];
        let n = run.parents.len();
        let mut links: Vec<(f64, f64, f64, f64)> = Vec::new();
        for (i, parent) in run.parents.iter().enumerate() {
            let a = parent.map_or([0.0; 3], |p| skeleton[p]);
            let (ax, ay) = project(&self.plane, a);
            let (bx, by) = project(&self.plane, skeleton[i]);
            links.push((ax, ay, bx, by));
        }
        let tool_base = run.tool_body.map_or([0.0; 3], |b| skeleton[b]);
        let (tx, ty) = project(&self.plane, skeleton[n]);
        let (bx, by) = project(&self.plane, tool_base);
        links.push((bx, by, tx, ty));
        for (ax, ay, bx, by) in links {
            chart
                .draw_series(LineSeries::new(
                    vec![(ax, ay), (bx, by)],
                    ShapeStyle::from(&LINK).stroke_width(5),
                ))
                .map_err(err)?;
        }
        let joints = skeleton[..n].iter().map(|p| {
            Circle::new(
                project(&self.plane, *p),
                5,
                ShapeStyle::from(&LINK).stroke_width(2),
            )
        });
        chart.draw_series(joints).map_err(err)?;
        chart
            .draw_series(std::iter::once(Circle::new(
                (0.0, 0.0),
                7,
                ShapeStyle::from(&LINK).filled(),
            )))
            .map_err(err)?;
        Ok((tx, ty))
    }

    /// The payload (a cross where it was caught, a dot on the tool, a ring for a second, a
    /// caption) and the divergence message, once they have happened.
    fn draw_events(
        &self,
        chart: &mut Chart<'_>,
        run: &Run,
        t: f64,
        tool: (f64, f64),
        text_at: impl Fn(f64) -> (f64, f64),
    ) -> Result<(), String> {
        let s = &run.series;
        if let Some((tl, mass)) = self.payload.filter(|(tl, _)| t + 1e-9 >= *tl) {
            let kl = ((tl / self.dt).round() as usize).min(s.t.len() - 1);
            let at = project(&self.plane, s.tool[kl]);
            let alert = ShapeStyle::from(&ALERT).stroke_width(3);
            chart
                .draw_series(std::iter::once(Cross::new(at, 7, alert)))
                .map_err(err)?;
            let dot = ShapeStyle::from(&PAYLOAD).filled();
            chart
                .draw_series(std::iter::once(Circle::new(tool, 10, dot)))
                .map_err(err)?;
            let caption = format!("{mass} kg payload attached at t = {tl} s");
            let style = (FONT, 14).into_font().color(&ALERT);
            chart
                .draw_series(std::iter::once(Text::new(caption, text_at(0.12), style)))
                .map_err(err)?;
            if t - tl < 1.0 {
                chart
                    .draw_series(std::iter::once(Circle::new(tool, 18, alert)))
                    .map_err(err)?;
            }
        }
        if let Some(d) = run.diverged.as_ref().filter(|d| t >= d.time) {
            let style = (FONT, 16).into_font().color(&ALERT);
            let msg = format!("diverged at t = {:.2} s", d.time);
            chart
                .draw_series(std::iter::once(Text::new(msg, text_at(0.18), style)))
                .map_err(err)?;
        }
        Ok(())
    }

    /// Renders every frame and writes the GIF; returns the number of frames.
    pub fn write(
        &self,
        path: &Path,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<usize, String> {
        init_font()?;
        let (w, h) = (PANEL.0 * self.runs.len().max(1) as u32, PANEL.1);
        let mut colors: Vec<RGBColor> = self
            .runs
            .iter()
            .map(|r| controller_color(&r.controller))
            .collect();
        colors.extend([PAYLOAD, ALERT, LINK, DESIRED]);
        let q = Quantizer::new(&colors);
        let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut enc = gif::Encoder::new(
            std::io::BufWriter::new(file),
            w as u16,
            h as u16,
            &q.palette,
        )
        .map_err(|e| e.to_string())?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        let bounds = self.bounds();
        let frames = frame_count(self.duration);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        for f in 0..frames {
            let t = (f as f64 / FPS).min(self.duration);
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| e.to_string())?;
                let panels = root.split_evenly((1, self.runs.len().max(1)));
                for (area, run) in panels.iter().zip(&self.runs) {
                    self.draw_panel(area, run, t, bounds)?;
                }
                root.present().map_err(|e| e.to_string())?;
            }
            let frame = gif::Frame {
                width: w as u16,
                height: h as u16,
                delay: (100.0 / FPS) as u16,
                buffer: Cow::Owned(q.index(&buf)),
                ..gif::Frame::default()
            };
            enc.write_frame(&frame)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            progress(f, frames);
        }
        Ok(frames)
    }
}
