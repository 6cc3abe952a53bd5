//! Heat maps of a sweep over two keys (or one, as a single row): one cell per grid point, coloured by a metric, with a colour
//! bar. Written as PNG with the report's font.

use std::path::Path;

use plotters::prelude::*;

use super::plots::{err, init_font, save_png, FONT};

/// Values on a grid: `values[ix][iy]`, `None` where the metric does not exist (never settled,
/// diverged), drawn grey.
pub struct Heatmap {
    /// Title above the map.
    pub title: String,
    /// Label of the x axis (the first varied key).
    pub x_label: String,
    /// Label of the y axis (the second varied key).
    pub y_label: String,
    /// Label of the colour bar (the metric).
    pub value_label: String,
    /// Values of the first key.
    pub xs: Vec<f64>,
    /// Values of the second key.
    pub ys: Vec<f64>,
    /// The metric at each point.
    pub values: Vec<Vec<Option<f64>>>,
}

/// A perceptually ordered map from dark blue through green to yellow (viridis, 5 stops).
fn color(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let (i, f) = ((t.floor() as usize).min(3), t - t.floor().min(3.0));
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn edges(v: &[f64]) -> (f64, f64, f64) {
    let h = if v.len() > 1 {
        (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64
    } else {
        1.0
    };
    (v[0] - h / 2.0, v[v.len() - 1] + h / 2.0, h)
}

/// The range the colours span: the finite values'. A flat map (every cell equal) gets a
/// unit-wide scale from its value, so that the colour bar's labels stay distinct.
fn value_range(h: &Heatmap) -> (f64, f64) {
    let finite = h.values.iter().flatten().flatten().copied();
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-9 * lo.abs().max(1.0) {
        (lo, lo + 1.0)
    } else {
        (lo, hi)
    }
}

/// The colour bar from `lo` to `hi`, labelled `label`.
fn draw_scale(
    bar: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    label: &str,
    (lo, hi): (f64, f64),
) -> Result<(), String> {
    let mut scale = ChartBuilder::on(bar)
        .margin_top(50)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(70)
        .caption(label, (FONT, 12))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style((FONT, 12))
        .draw()
        .map_err(err)?;
    let steps = 100;
    scale
        .draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
                color(a).filled(),
            )
        }))
        .map_err(err)?;
    Ok(())
}

/// Writes `stem.png` (appended, so that a stem may hold dots: `..._gamma=0.5`).
pub fn write(h: &Heatmap, stem: &Path) -> Result<(), String> {
    init_font()?;
    let size = (900u32, 640u32);
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("{}: {e}", stem.display());
        root.fill(&WHITE).map_err(err)?;
        let (main, bar) = root.split_horizontally(760);
        let (lo, hi) = value_range(h);
        let (x0, x1, dx) = edges(&h.xs);
        let (y0, y1, dy) = edges(&h.ys);
        let mut chart = ChartBuilder::on(&main)
            .caption(&h.title, (FONT, 18))
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_desc(&h.x_label)
            .y_desc(&h.y_label)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14));
        if h.y_label.is_empty() {
            // A one-key sweep: a single row, whose y coordinate means nothing.
            mesh.disable_y_axis();
        }
        mesh.draw().map_err(err)?;
        let cells =
            h.xs.iter()
                .enumerate()
                .flat_map(|(i, &x)| h.ys.iter().enumerate().map(move |(j, &y)| (i, j, x, y)));
        chart
            .draw_series(cells.map(|(i, j, x, y)| {
                let c = match h.values[i][j] {
                    Some(v) => color((v - lo) / (hi - lo)),
                    None => RGBColor(190, 190, 190),
                };
                Rectangle::new(
                    [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                    c.filled(),
                )
            }))
            .map_err(err)?;
        draw_scale(&bar, &h.value_label, (lo, hi))
            .map_err(|e| format!("{}: {e}", stem.display()))?;
        root.present().map_err(err)?;
    }
    let mut png = stem.as_os_str().to_owned();
    png.push(".png");
    save_png(Path::new(&png), size, &rgb)
}
