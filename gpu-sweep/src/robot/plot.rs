//! The robot figures (Fig. 2 of the paper), as PNG and SVG: one or more
//! stacked panels of binned per-episode means, one line per series, with an
//! optional vertical line (the contact switch).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::FontStyle;

/// Registers DejaVu Sans as plotters' `sans-serif`, as `crate::plot` does
/// (once per process; registering the same font again is harmless).
fn register_sans() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "cannot load the DejaVu Sans font".to_string())
    })
    .clone()
}

const FONT: &str = "sans-serif";
const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// One line: its label and (episode, value) points.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

/// One panel.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The y axis label.
    pub y_desc: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// A figure: a title, stacked panels, the x range and a vertical marker.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The title.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// The last episode.
    pub x_max: f64,
    /// Where to draw a vertical line, and its label.
    pub marker: Option<(f64, String)>,
}

impl Figure {
    fn size(&self) -> (u32, u32) {
        (720, 60 + 190 * self.panels.len() as u32)
    }
}

/// Writes `fig` as a PNG at `path`.
pub fn write_png(path: &Path, fig: &Figure) -> Result<(), String> {
    register_sans()?;
    let root = BitMapBackend::new(path, fig.size()).into_drawing_area();
    draw(&root, fig)?;
    root.present().map_err(|e| e.to_string())
}

/// `fig` as an SVG document.
pub fn svg(fig: &Figure) -> Result<String, String> {
    register_sans()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size()).into_drawing_area();
        draw(&root, fig)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let area = root.titled(&fig.title, (FONT, 15)).map_err(err)?;
    let areas = area.split_evenly((fig.panels.len().max(1), 1));
    for (panel, a) in fig.panels.iter().zip(&areas) {
        draw_panel(a, fig, panel).map_err(err)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Figure,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let values = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(1e-6);
    let (y_lo, y_hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(30)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..fig.x_max.max(1.0), y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .max_light_lines(1)
        .y_desc(panel.y_desc.as_str())
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.1}"))
        .label_style((FONT, 12))
        .draw()?;
    for (k, s) in panel.series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(s.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    if let Some((x, label)) = &fig.marker {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*x, y_lo), (*x, y_hi)],
                BLACK.mix(0.5).stroke_width(1),
            )))?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
}
