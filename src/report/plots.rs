//! Figures with plotters, PNG and SVG from one drawing routine, in one style: stacked panels
//! with labelled axes and units, a legend, and a marked payload time.
//!
//! Text is drawn with the DejaVu Sans font compiled into the binary, so rendering needs no
//! system font.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

/// The family name the embedded font is registered under.
pub const FONT: &str = "sans-serif";

/// Registers the embedded font once per process.
pub fn init_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("the embedded font could not be loaded".into())
    }
}

/// Colour of each controller, the same in every figure and the animation.
pub fn controller_color(name: &str) -> RGBColor {
    match name {
        "ctc" => RGBColor(214, 39, 40),
        "actc" => RGBColor(31, 119, 180),
        "slotine-li" => RGBColor(44, 160, 44),
        "actc-paper-sign" => RGBColor(148, 103, 189),
        "osc" => RGBColor(214, 39, 40),
        "adaptive-osc" => RGBColor(44, 160, 44),
        _ => RGBColor(255, 127, 14),
    }
}

/// Colour of the desired trajectory.
pub const DESIRED: RGBColor = RGBColor(30, 30, 30);
/// Colour of marks and reference lines.
pub const MARKER: RGBColor = RGBColor(110, 110, 110);
/// Colours for the joints or parameters of one controller's panels.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A series of one panel.
pub struct Line {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
    /// Dashed rather than solid.
    pub dashed: bool,
}

/// A point to mark with a dot and a label.
pub struct Mark {
    /// Text beside the dot.
    pub label: String,
    /// The point.
    pub at: (f64, f64),
    /// Dot colour.
    pub color: RGBColor,
}

/// One set of axes of a figure.
pub struct Panel {
    /// Title above the axes.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The series drawn.
    pub lines: Vec<Line>,
    /// A vertical line at this x with a label (the payload time).
    pub vline: Option<(f64, String)>,
    /// Labelled points.
    pub marks: Vec<Mark>,
    /// Equal scales on both axes (paths in the plane).
    pub equal_aspect: bool,
}

impl Panel {
    /// An empty panel with these labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines: Vec::new(),
            vline: None,
            marks: Vec::new(),
            equal_aspect: false,
        }
    }
}

/// Panels stacked vertically, written as PNG and SVG.
pub struct Figure {
    /// Title above the panels.
    pub title: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 {
        0.06 * span
    } else {
        lo.abs().max(1e-3) * 0.5
    };
    (lo - pad, hi + pad)
}

/// The axes' ranges of a panel: the data's, padded; a time axis starts and ends with the
/// data; with `equal_aspect` both axes get the same scale on an area of `(w, h)` pixels.
fn panel_bounds(p: &Panel, (w, h): (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let xs = p
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|q| q.0))
        .chain(p.marks.iter().map(|m| m.at.0));
    let ys = p
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|q| q.1))
        .chain(p.marks.iter().map(|m| m.at.1));
    let (mut x0, mut x1) = range(xs);
    let (mut y0, mut y1) = range(ys);
    if !p.equal_aspect {
        if let Some(first) = p.lines.first().and_then(|l| l.points.first()) {
            // Time axes start where the data starts.
            let last = p.lines[0].points.last().unwrap();
            if first.0 < last.0 && p.x_label.starts_with("time") {
                x0 = first.0;
                x1 = last.0;
            }
        }
    } else {
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let scale = ((x1 - x0) / w as f64).max((y1 - y0) / h as f64);
        x0 = cx - scale * w as f64 / 2.0;
        x1 = cx + scale * w as f64 / 2.0;
        y0 = cy - scale * h as f64 / 2.0;
        y1 = cy + scale * h as f64 / 2.0;
    }
    ((x0, x1), (y0, y1))
}

/// A panel's chart: data coordinates on both axes.
pub(super) type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A drawing error as the report's message.
pub(super) fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = panel_bounds(p, area.dim_in_pixel());
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 17))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(err)?;
    draw_lines(&mut chart, p)?;
    if let Some((t, label)) = &p.vline {
        let style = ShapeStyle::from(&MARKER).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(vec![(*t, y0), (*t, y1)], 4, 4, style))
            .map_err(err)?;
        let dx = (x1 - x0) * 0.008;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*t + dx, y1 - (y1 - y0) * 0.03),
                (FONT, 13).into_font().color(&MARKER),
            )))
            .map_err(err)?;
    }
    draw_marks(&mut chart, p)?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.88))
        .border_style(RGBColor(180, 180, 180))
        .label_font((FONT, 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// A panel's lines, each with its legend entry.
fn draw_lines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, p: &Panel) -> Result<(), String> {
    for line in &p.lines {
        let style = ShapeStyle::from(&line.color).stroke_width(2);
        let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 22, y)], style);
        if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    line.points.iter().copied(),
                    7,
                    5,
                    style,
                ))
                .map_err(err)?
                .label(&line.label)
                .legend(legend);
        } else {
            chart
                .draw_series(LineSeries::new(line.points.iter().copied(), style))
                .map_err(err)?
                .label(&line.label)
                .legend(legend);
        }
    }
    Ok(())
}

/// A panel's marks: a dot each, with its legend entry.
fn draw_marks<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, p: &Panel) -> Result<(), String> {
    for m in &p.marks {
        let c = m.color;
        chart
            .draw_series(std::iter::once(Circle::new(
                m.at,
                6,
                ShapeStyle::from(&c).filled(),
            )))
            .map_err(err)?
            .label(&m.label)
            .legend(move |(x, y)| Circle::new((x + 11, y), 5, ShapeStyle::from(&c).filled()));
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(&fig.title, (FONT, 21))
        .map_err(|e| e.to_string())?;
    let areas = root.split_evenly((fig.panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `stem.png` and `stem.svg`.
pub fn write(fig: &Figure, stem: &Path) -> Result<(), String> {
    init_font()?;
    let png = stem.with_extension("png");
    let mut rgb = vec![0u8; (fig.size.0 * fig.size.1 * 3) as usize];
    draw(
        BitMapBackend::with_buffer(&mut rgb, fig.size).into_drawing_area(),
        fig,
    )
    .map_err(|e| format!("{}: {e}", png.display()))?;
    save_png(&png, fig.size, &rgb)?;
    let svg = stem.with_extension("svg");
    draw(SVGBackend::new(&svg, fig.size).into_drawing_area(), fig)
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(())
}

/// Writes an RGB buffer as a PNG file.
pub fn save_png(path: &Path, (w, h): (u32, u32), rgb: &[u8]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| err(&e))?;
    writer.write_image_data(rgb).map_err(|e| err(&e))?;
    writer.finish().map_err(|e| err(&e))
}
