//! The report's pictures, as PNG and SVG (plotters, DejaVu Sans):
//! `learning-curves` (Fig. 1 top: each algorithm's best configuration,
//! mean over runs with a ± one standard-error band) and `sensitivity`
//! (performance of the best configuration at each value of each swept
//! parameter, ± one standard error, log-scaled x).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::curves::Band;
use super::select::{Axis, SensitivityPoint};
use crate::cli_error::CliError;

const FONT: &str = "sans-serif";

/// The learning-curve picture's size in pixels (SVG: user units).
pub const CURVES_SIZE: (u32, u32) = (960, 600);

/// One sensitivity panel's size in pixels.
pub const PANEL_SIZE: (u32, u32) = (500, 360);

/// The colour of each algorithm, the same in every picture.
pub fn colour(algorithm: Algorithm) -> RGBColor {
    match algorithm {
        Algorithm::A => RGBColor(127, 127, 127),
        Algorithm::AC => RGBColor(31, 119, 180),
        Algorithm::ACS => RGBColor(44, 160, 44),
        Algorithm::INAC => RGBColor(214, 39, 40),
        Algorithm::INACS => RGBColor(148, 103, 189),
    }
}

fn register_fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "cannot load the DejaVu Sans font".to_string())
    })
    .clone()
}

/// The learning curves to draw.
#[derive(Clone, Debug)]
pub struct CurvesFigure<'a> {
    /// The title.
    pub title: String,
    /// The x axis' label.
    pub x_desc: String,
    /// The y axis' label.
    pub y_desc: String,
    /// Each algorithm's band, with its legend label.
    pub bands: Vec<(Algorithm, String, &'a Band)>,
}

/// One sensitivity panel: an axis, and each algorithm's curve along it.
pub type Panel<'a> = (Axis, Vec<(Algorithm, &'a [SensitivityPoint])>);

/// The sensitivity panels to draw.
#[derive(Clone, Debug)]
pub struct SensitivityFigure<'a> {
    /// The title.
    pub title: String,
    /// The y axis' label.
    pub y_desc: String,
    /// One panel per axis: each algorithm's curve along it.
    pub panels: Vec<Panel<'a>>,
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Writes `stem.png` and `stem.svg` under `dir` with `draw`; returns their paths.
fn write_both(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<Vec<PathBuf>, CliError> {
    register_fonts().map_err(CliError::Io)?;
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw(&root).map_err(|e| CliError::io("cannot draw", &png, e))?;
        root.present()
            .map_err(|e| CliError::io("cannot write", &png, e))?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_svg(&root).map_err(|e| CliError::io("cannot draw", &svg, e))?;
        root.present()
            .map_err(|e| CliError::io("cannot write", &svg, e))?;
    }
    Ok(vec![png, svg])
}

/// Writes `learning-curves.png` and `.svg` into `dir`.
pub fn write_curves(dir: &Path, fig: &CurvesFigure<'_>) -> Result<Vec<PathBuf>, CliError> {
    write_both(
        dir,
        "learning-curves",
        CURVES_SIZE,
        |root| draw_curves(root, fig).map_err(|e| e.to_string()),
        |root| draw_curves(root, fig).map_err(|e| e.to_string()),
    )
}

/// Writes `sensitivity.png` and `.svg` into `dir` (up to three panels per row).
pub fn write_sensitivity(
    dir: &Path,
    fig: &SensitivityFigure<'_>,
) -> Result<Vec<PathBuf>, CliError> {
    let cols = fig.panels.len().clamp(1, 3);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let size = (PANEL_SIZE.0 * cols as u32, PANEL_SIZE.1 * rows as u32 + 70);
    write_both(
        dir,
        "sensitivity",
        size,
        |root| draw_sensitivity(root, fig, rows, cols).map_err(|e| e.to_string()),
        |root| draw_sensitivity(root, fig, rows, cols).map_err(|e| e.to_string()),
    )
}

/// A tick label: at most 4 decimals, trailing zeros and `-0` dropped.
pub fn tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The y range covering every `(centre, half-width)`, with a margin.
fn y_range(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (m, s) in points {
        lo = lo.min(m - s);
        hi = hi.max(m + s);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &CurvesFigure<'_>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let x_max = fig
        .bands
        .iter()
        .filter_map(|b| b.2.x.last().copied())
        .fold(1.0, f64::max);
    let x_min = fig
        .bands
        .iter()
        .filter_map(|b| b.2.x.first().copied())
        .fold(x_max, f64::min)
        .min(x_max - 1.0);
    let (y_lo, y_hi) = y_range(
        fig.bands
            .iter()
            .flat_map(|b| b.2.mean.iter().copied().zip(b.2.se.iter().copied())),
    );
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FONT, 20))
        .margin(14)
        .margin_right(30)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x_min..x_max, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc(fig.x_desc.as_str())
        .y_desc(fig.y_desc.as_str())
        .max_light_lines(1)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| tick(*y))
        .label_style((FONT, 14))
        .draw()?;
    for (alg, label, band) in &fig.bands {
        let c = colour(*alg);
        let upper = band
            .x
            .iter()
            .zip(band.mean.iter().zip(&band.se))
            .map(|(&x, (&m, &s))| (x, m + s));
        let lower = band
            .x
            .iter()
            .zip(band.mean.iter().zip(&band.se))
            .map(|(&x, (&m, &s))| (x, m - s));
        let polygon: Vec<(f64, f64)> = upper.chain(lower.rev()).collect();
        chart.draw_series(std::iter::once(Polygon::new(polygon, c.mix(0.2).filled())))?;
        chart
            .draw_series(LineSeries::new(
                band.x.iter().copied().zip(band.mean.iter().copied()),
                c.stroke_width(2),
            ))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
}

/// Whether a parameter value has a place on a log axis: a value of 0 (an
/// unused step size) or ∞ (τ for λ = 1) has none and is left out.
fn on_log_axis(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

fn draw_sensitivity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &SensitivityFigure<'_>,
    rows: usize,
    cols: usize,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root.titled(&fig.title, (FONT, 20))?;
    // One legend for every panel, in a strip under the title.
    let (strip, body) = body.split_vertically(30);
    let mut algorithms: Vec<Algorithm> = Vec::new();
    for (_, curves) in &fig.panels {
        for (a, _) in curves {
            if !algorithms.contains(a) {
                algorithms.push(*a);
            }
        }
    }
    for (i, a) in algorithms.iter().enumerate() {
        let x = 90 + 130 * i as i32;
        strip.draw(&PathElement::new(
            vec![(x, 14), (x + 26, 14)],
            colour(*a).stroke_width(3),
        ))?;
        strip.draw(&Text::new(a.name(), (x + 32, 6), (FONT, 15)))?;
    }
    let areas = body.split_evenly((rows, cols));
    for ((axis, curves), area) in fig.panels.iter().zip(&areas) {
        let xs = curves
            .iter()
            .flat_map(|c| c.1.iter().map(|p| p.value))
            .filter(|&v| on_log_axis(v));
        let (x_lo, x_hi) = xs.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let (x_lo, x_hi) = if x_lo.is_finite() {
            (x_lo / 1.5, x_hi * 1.5)
        } else {
            (0.1, 10.0)
        };
        let (y_lo, y_hi) = y_range(
            curves
                .iter()
                .flat_map(|c| c.1.iter().map(|p| (p.perf.mean, p.perf.se))),
        );
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .margin_right(20)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), y_lo..y_hi)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} (log scale)", axis.name()))
            .y_desc(fig.y_desc.as_str())
            .max_light_lines(1)
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .label_style((FONT, 12))
            .draw()?;
        for (alg, points) in curves {
            let c = colour(*alg);
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| on_log_axis(p.value))
                .map(|p| (p.value, p.perf.mean))
                .collect();
            chart.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?;
            // Error bars: a vertical segment of ± one SE and a dot at the mean.
            chart.draw_series(points.iter().filter(|p| on_log_axis(p.value)).map(|p| {
                PathElement::new(
                    vec![
                        (p.value, p.perf.mean - p.perf.se),
                        (p.value, p.perf.mean + p.perf.se),
                    ],
                    c.stroke_width(2),
                )
            }))?;
            chart.draw_series(
                points
                    .iter()
                    .filter(|p| on_log_axis(p.value))
                    .map(|p| Circle::new((p.value, p.perf.mean), 4, c.filled())),
            )?;
        }
    }
    Ok(())
}
