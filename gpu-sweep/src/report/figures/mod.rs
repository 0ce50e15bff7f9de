//! The report's pictures, as PNG and SVG (plotters, DejaVu Sans), sized
//! for a paper: `learning-curves` (Fig. 1 top: each algorithm's best
//! configuration, mean over runs with a ± one standard-error band) and
//! `sensitivity` (performance of the best configuration at each value of
//! each swept parameter, ± one standard error).
//!
//! - **Size**: each figure is given in inches ([`FigureSize`], `acrl report
//!   --figure-size 7x4.2 --dpi 200`); the PNG has `inches × dpi` pixels,
//!   the SVG states its size in inches (1 user unit = 1 pt), so either
//!   drops into a two-column paper at its printed size.
//! - **Text** is set in points: 9 pt tick labels and legend, 9.5 pt axis
//!   labels, 10 pt titles — readable at 7 in (two columns) and, scaled to
//!   3.4 in (one column), still about 4.5 pt.
//! - **Lines that do not hide each other**: every algorithm has its own
//!   colour (Okabe & Ito's colour-blind-safe palette), marker and dash
//!   pattern; on the sensitivity panels the five algorithms' points are set
//!   side by side around each grid value (a small multiplicative offset), so
//!   error bars never cover each other; the legends sit outside the plots.
//! - **Axes**: step sizes and τ on log axes with one tick at each value of
//!   the grid, labelled compactly (`1e-4`, `0.005`, `0.5`); labels that
//!   would collide are left out, the ticks stay.
//!
//! PDF is not written: plotters has no PDF backend. The SVGs convert
//! losslessly (`rsvg-convert -f pdf`, Inkscape).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::curves::Band;
use super::select::{Axis, SensitivityPoint};
use crate::cli_error::CliError;

const FONT: &str = "sans-serif";

/// The learning-curve figure's default size, inches.
pub const CURVES_INCHES: (f64, f64) = (7.0, 4.2);

/// The sensitivity figure's default width, inches (its height: 2.4 in per
/// row of panels, plus the legend).
pub const SENSITIVITY_WIDTH: f64 = 7.0;

/// How large to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureSize {
    /// Every figure's size in inches; `None`: each figure's default.
    pub inches: Option<(f64, f64)>,
    /// PNG pixels per inch.
    pub dpi: u32,
}

impl Default for FigureSize {
    fn default() -> Self {
        Self {
            inches: None,
            dpi: 200,
        }
    }
}

impl FigureSize {
    /// Parses `WIDTHxHEIGHT` in inches (`7x4.2`; `×` also), each in
    /// 1..=40.
    pub fn parse_size(s: &str) -> Result<(f64, f64), String> {
        let (w, h) = s
            .split_once(['x', 'X', '×'])
            .ok_or_else(|| format!("expected WIDTHxHEIGHT in inches, e.g. 7x4.2, got `{s}`"))?;
        let dim = |t: &str, what: &str| -> Result<f64, String> {
            let v: f64 = t
                .trim()
                .parse()
                .map_err(|_| format!("{what} `{t}` is not a number (inches)"))?;
            if (1.0..=40.0).contains(&v) {
                Ok(v)
            } else {
                Err(format!("{what} must be 1 to 40 inches, got {v}"))
            }
        };
        Ok((dim(w, "width")?, dim(h, "height")?))
    }
}

/// The colour of each algorithm, the same in every picture (Okabe & Ito).
pub fn colour(algorithm: Algorithm) -> RGBColor {
    match algorithm {
        Algorithm::A => RGBColor(0, 0, 0),
        Algorithm::AC => RGBColor(0, 114, 178),
        Algorithm::ACS => RGBColor(0, 158, 115),
        Algorithm::INAC => RGBColor(213, 94, 0),
        Algorithm::INACS => RGBColor(204, 121, 167),
    }
}

/// The dash pattern of each algorithm's line, in points (`None`: solid).
fn dashes(algorithm: Algorithm) -> Option<(f64, f64)> {
    match algorithm {
        Algorithm::A | Algorithm::AC => None,
        Algorithm::ACS => Some((5.0, 2.5)),
        Algorithm::INAC => Some((1.5, 1.5)),
        Algorithm::INACS => Some((8.0, 2.0)),
    }
}

/// The marker of each algorithm, as a polygon around (0, 0) in points.
fn marker_shape(algorithm: Algorithm) -> Vec<(f64, f64)> {
    let r = 2.6;
    match algorithm {
        Algorithm::A => (0..12)
            .map(|i| {
                let a = f64::from(i) * std::f64::consts::PI / 6.0;
                (r * a.cos(), r * a.sin())
            })
            .collect(),
        Algorithm::AC => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
        Algorithm::ACS => vec![(0.0, -1.2 * r), (1.1 * r, 0.8 * r), (-1.1 * r, 0.8 * r)],
        Algorithm::INAC => vec![
            (0.0, -1.3 * r),
            (1.3 * r, 0.0),
            (0.0, 1.3 * r),
            (-1.3 * r, 0.0),
        ],
        Algorithm::INACS => vec![(0.0, 1.2 * r), (1.1 * r, -0.8 * r), (-1.1 * r, -0.8 * r)],
    }
}

/// The position of each algorithm among the five (for the side-by-side offset).
fn slot(algorithm: Algorithm) -> i32 {
    match algorithm {
        Algorithm::A => -2,
        Algorithm::AC => -1,
        Algorithm::ACS => 0,
        Algorithm::INAC => 1,
        Algorithm::INACS => 2,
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

/// Points to pixels: `s` pixels per point.
#[derive(Clone, Copy, Debug)]
struct Scale(f64);

impl Scale {
    fn px(self, pt: f64) -> i32 {
        (pt * self.0).round() as i32
    }
    fn upx(self, pt: f64) -> u32 {
        (pt * self.0).round().max(1.0) as u32
    }
    /// A font of `pt` points (plotters' sizes are pixel heights, ~1.24 × the
    /// em size its SVG writes).
    fn font(self, pt: f64) -> TextStyle<'static> {
        (FONT, pt * 1.24 * self.0).into_font().into()
    }
}

/// Writes `stem.png` and `stem.svg` of `inches` under `dir`; returns their paths.
fn write_both(
    dir: &Path,
    stem: &str,
    inches: (f64, f64),
    dpi: u32,
    draw: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>, Scale) -> Result<(), String>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>, Scale) -> Result<(), String>,
) -> Result<Vec<PathBuf>, CliError> {
    register_fonts().map_err(CliError::Io)?;
    let px = |s: f64| ((inches.0 * s).round() as u32, (inches.1 * s).round() as u32);
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, px(f64::from(dpi))).into_drawing_area();
        draw(&root, Scale(f64::from(dpi) / 72.0))
            .map_err(|e| CliError::io("cannot draw", &png, e))?;
        root.present()
            .map_err(|e| CliError::io("cannot write", &png, e))?;
    }
    let svg_path = dir.join(format!("{stem}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, px(72.0)).into_drawing_area();
        draw_svg(&root, Scale(1.0)).map_err(|e| CliError::io("cannot draw", &svg_path, e))?;
        root.present()
            .map_err(|e| CliError::io("cannot write", &svg_path, e))?;
    }
    // 1 user unit = 1 pt: state the physical size.
    let (w, h) = px(72.0);
    let svg = svg.replacen(
        &format!("<svg width=\"{w}\" height=\"{h}\""),
        &format!("<svg width=\"{}in\" height=\"{}in\"", inches.0, inches.1),
        1,
    );
    std::fs::write(&svg_path, svg).map_err(|e| CliError::io("cannot write", &svg_path, e))?;
    Ok(vec![png, svg_path])
}

/// Writes `learning-curves.png` and `.svg` into `dir`.
pub fn write_curves(
    dir: &Path,
    fig: &CurvesFigure<'_>,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    write_both(
        dir,
        "learning-curves",
        size.inches.unwrap_or(CURVES_INCHES),
        size.dpi,
        |root, s| draw_curves(root, fig, s).map_err(|e| e.to_string()),
        |root, s| draw_curves(root, fig, s).map_err(|e| e.to_string()),
    )
}

/// The paper's Fig. 1 (top) layout's default size, inches: two panels side
/// by side.
pub const FIGURE1_INCHES: (f64, f64) = (7.0, 3.0);

/// Writes `figure1.png` and `.svg` into `dir`: the paper's layout, one
/// learning-curve panel per task side by side (in the order given; the
/// paper puts mountain car left, the pendulum right), one legend for both.
pub fn write_figure1(
    dir: &Path,
    panels: &[CurvesFigure<'_>],
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    write_both(
        dir,
        "figure1",
        size.inches.unwrap_or(FIGURE1_INCHES),
        size.dpi,
        |root, s| draw_figure1(root, panels, s).map_err(|e| e.to_string()),
        |root, s| draw_figure1(root, panels, s).map_err(|e| e.to_string()),
    )
}

fn draw_figure1<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[CurvesFigure<'_>],
    s: Scale,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (strip, body) = root.margin(s.px(3.0), 0, 0, 0).split_vertically(s.px(16.0));
    let mut entries: Vec<(Algorithm, String)> = Vec::new();
    for fig in panels {
        for (a, _, _) in &fig.bands {
            if !entries.iter().any(|e| e.0 == *a) {
                entries.push((*a, a.name().to_string()));
            }
        }
    }
    entries.sort_by_key(|e| slot(e.0));
    legend_strip(&strip, &entries, s)?;
    let areas = body.split_evenly((1, panels.len().max(1)));
    for (fig, area) in panels.iter().zip(&areas) {
        let area = area.titled(&fig.title, s.font(9.5))?;
        curves_panel(&area, fig, s)?;
    }
    Ok(())
}

/// Writes `sensitivity.png` and `.svg` into `dir` (up to three panels per row).
pub fn write_sensitivity(
    dir: &Path,
    fig: &SensitivityFigure<'_>,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    let cols = fig.panels.len().clamp(1, 3);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let inches = size
        .inches
        .unwrap_or((SENSITIVITY_WIDTH, 2.4 * rows as f64 + 0.6));
    write_both(
        dir,
        "sensitivity",
        inches,
        size.dpi,
        |root, s| draw_sensitivity(root, fig, rows, cols, s).map_err(|e| e.to_string()),
        |root, s| draw_sensitivity(root, fig, rows, cols, s).map_err(|e| e.to_string()),
    )
}

/// A tick label: at most 4 decimals, trailing zeros and `-0` dropped.
pub fn tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// A grid value's label, short: `1e-4`, `5e-4`, `0.001`, `0.05`, `1`, `16`.
pub fn grid_label(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:e}")
    } else {
        let s = format!("{v}");
        if s.len() > 6 { format!("{v:e}") } else { s }
    }
}

/// A step count: `50k`, `1.5M`.
fn steps_label(x: f64) -> String {
    if x.abs() >= 1e6 {
        format!("{}M", tick(x / 1e6))
    } else if x.abs() >= 1e3 {
        format!("{}k", tick(x / 1e3))
    } else {
        format!("{x:.0}")
    }
}

/// The labelled subset of `values` (ascending, > 0) on a log axis
/// `width_px` wide spanning `[lo, hi]`: a label is left out when it would
/// overlap the previous one (`char_px` per character).
pub fn labelled(values: &[f64], lo: f64, hi: f64, width_px: f64, char_px: f64) -> Vec<f64> {
    let per_decade = width_px / (hi / lo).log10();
    let mut out: Vec<f64> = Vec::new();
    let mut last_right = f64::NEG_INFINITY;
    for &v in values {
        let x = (v / lo).log10() * per_decade;
        let half = grid_label(v).chars().count() as f64 * char_px / 2.0;
        if x - half >= last_right + char_px * 0.8 {
            out.push(v);
            last_right = x + half;
        }
    }
    out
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

/// The legend strip: each algorithm's line, marker and name in a row.
fn legend_strip<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    entries: &[(Algorithm, String)],
    s: Scale,
) -> DrawResult<DB> {
    let (w, h) = strip.dim_in_pixel();
    let y = h as i32 / 2;
    // Entry widths from their text; centred as one row.
    let char_w = 5.0;
    let widths: Vec<f64> = entries
        .iter()
        .map(|(_, l)| 26.0 + l.chars().count() as f64 * char_w + 12.0)
        .collect();
    let total: f64 = widths.iter().sum();
    let mut x = ((f64::from(w) / s.0 - total) / 2.0).max(4.0);
    for ((alg, label), width) in entries.iter().zip(&widths) {
        let c = colour(*alg);
        let (x0, x1) = (s.px(x), s.px(x + 20.0));
        let style = c.stroke_width(s.upx(1.3));
        match dashes(*alg) {
            None => strip.draw(&PathElement::new(vec![(x0, y), (x1, y)], style))?,
            Some((on, off)) => strip.draw(&DashedPathElement::new(
                vec![(x0, y), (x1, y)],
                s.px(on),
                s.px(off),
                style,
            ))?,
        }
        strip.draw(
            &(EmptyElement::at(((x0 + x1) / 2, y)) + Polygon::new(marker_px(*alg, s), c.filled())),
        )?;
        strip.draw(&Text::new(
            label.clone(),
            (s.px(x + 24.0), y - s.px(4.5)),
            s.font(9.0),
        ))?;
        x += width;
    }
    Ok(())
}

/// The marker of `alg` as a polygon in pixels around (0, 0).
fn marker_px(alg: Algorithm, s: Scale) -> Vec<(i32, i32)> {
    marker_shape(alg)
        .into_iter()
        .map(|(x, y)| (s.px(x), s.px(y)))
        .collect()
}

fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &CurvesFigure<'_>,
    s: Scale,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root
        .margin(s.px(4.0), 0, 0, 0)
        .titled(&fig.title, s.font(10.0))?;
    let (strip, body) = body.split_vertically(s.px(16.0));
    let entries: Vec<(Algorithm, String)> = fig
        .bands
        .iter()
        .map(|(a, _, _)| (*a, a.name().to_string()))
        .collect();
    legend_strip(&strip, &entries, s)?;
    curves_panel(&body, fig, s)
}

/// One learning-curve chart (no title, no legend) in `body`.
fn curves_panel<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    fig: &CurvesFigure<'_>,
    s: Scale,
) -> DrawResult<DB> {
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
    let mut chart = ChartBuilder::on(body)
        .margin(s.px(4.0))
        .margin_right(s.px(12.0))
        .x_label_area_size(s.px(30.0))
        .y_label_area_size(s.px(44.0))
        .build_cartesian_2d(x_min..x_max, y_lo..y_hi)?;
    let steps = fig.x_desc.contains("step");
    chart
        .configure_mesh()
        .x_desc(fig.x_desc.as_str())
        .y_desc(fig.y_desc.as_str())
        .max_light_lines(1)
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.12))
        .x_labels(8)
        .y_labels(7)
        .x_label_formatter(&|x| {
            if steps {
                steps_label(*x)
            } else {
                format!("{x:.0}")
            }
        })
        .y_label_formatter(&|y| tick(*y))
        .label_style(s.font(9.0))
        .axis_desc_style(s.font(9.5))
        .draw()?;
    for (alg, _, band) in &fig.bands {
        let c = colour(*alg);
        let upper = band
            .x
            .iter()
            .zip(band.mean.iter().zip(&band.se))
            .map(|(&x, (&m, &e))| (x, m + e));
        let lower = band
            .x
            .iter()
            .zip(band.mean.iter().zip(&band.se))
            .map(|(&x, (&m, &e))| (x, m - e));
        let polygon: Vec<(f64, f64)> = upper.chain(lower.rev()).collect();
        chart.draw_series(std::iter::once(Polygon::new(polygon, c.mix(0.15).filled())))?;
    }
    for (alg, _, band) in &fig.bands {
        let c = colour(*alg);
        let pts: Vec<(f64, f64)> = band
            .x
            .iter()
            .copied()
            .zip(band.mean.iter().copied())
            .collect();
        let style = c.stroke_width(s.upx(1.3));
        match dashes(*alg) {
            None => {
                chart.draw_series(LineSeries::new(pts.iter().copied(), style))?;
            }
            Some((on, off)) => {
                chart.draw_series(DashedLineSeries::new(
                    pts.iter().copied(),
                    s.px(on),
                    s.px(off),
                    style,
                ))?;
            }
        }
        // About eight markers per curve, staggered between algorithms so
        // that they do not fall on one another.
        let every = (pts.len() / 8).max(1);
        let phase = (slot(*alg) + 2) as usize * every / 5;
        let marks: Vec<(f64, f64)> = pts.iter().copied().skip(phase).step_by(every).collect();
        let a = *alg;
        chart.draw_series(
            marks
                .into_iter()
                .map(move |p| EmptyElement::at(p) + Polygon::new(marker_px(a, s), c.filled())),
        )?;
    }
    Ok(())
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
    s: Scale,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root
        .margin(s.px(4.0), 0, 0, 0)
        .titled(&fig.title, s.font(10.0))?;
    // One legend for every panel, in a strip under the title.
    let (strip, body) = body.split_vertically(s.px(16.0));
    let mut algorithms: Vec<Algorithm> = Vec::new();
    for (_, curves) in &fig.panels {
        for (a, _) in curves {
            if !algorithms.contains(a) {
                algorithms.push(*a);
            }
        }
    }
    let entries: Vec<(Algorithm, String)> = algorithms
        .iter()
        .map(|a| (*a, a.name().to_string()))
        .collect();
    legend_strip(&strip, &entries, s)?;
    let areas = body.split_evenly((rows, cols));
    for (i, ((axis, curves), area)) in fig.panels.iter().zip(&areas).enumerate() {
        let mut values: Vec<f64> = curves
            .iter()
            .flat_map(|c| c.1.iter().map(|p| p.value))
            .filter(|&v| on_log_axis(v))
            .collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        let (x_lo, x_hi) = match (values.first(), values.last()) {
            (Some(&lo), Some(&hi)) => {
                let pad = (hi / lo).powf(0.08).max(1.4);
                (lo / pad, hi * pad)
            }
            _ => (0.1, 10.0),
        };
        // Side-by-side offset: a fraction of the smallest gap between values.
        let gap = values
            .windows(2)
            .map(|w| (w[1] / w[0]).ln())
            .fold((x_hi / x_lo).ln() / 4.0, f64::min);
        let dodge = |alg: Algorithm, v: f64| v * (gap * 0.07 * f64::from(slot(alg))).exp();
        let (y_lo, y_hi) = y_range(
            curves
                .iter()
                .flat_map(|c| c.1.iter().map(|p| (p.perf.mean, p.perf.se))),
        );
        let y_label_pt = if i % cols == 0 { 44.0 } else { 34.0 };
        let (area_w, _) = area.dim_in_pixel();
        let plot_px = f64::from(area_w) - s.0 * (y_label_pt + 14.0);
        let labels = labelled(&values, x_lo, x_hi, plot_px, 5.2 * s.0);
        let mut chart = ChartBuilder::on(area)
            .margin(s.px(4.0))
            .margin_right(s.px(10.0))
            .x_label_area_size(s.px(28.0))
            .y_label_area_size(s.px(y_label_pt))
            .build_cartesian_2d(
                (x_lo..x_hi).log_scale().with_key_points(values.clone()),
                y_lo..y_hi,
            )?;
        let x_fmt = |x: &f64| {
            if labels.iter().any(|v| (v / x - 1.0).abs() < 1e-9) {
                grid_label(*x)
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(format!("{} (log scale)", axis.name()))
            .max_light_lines(0)
            .bold_line_style(BLACK.mix(0.08))
            .y_labels(6)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&|y| tick(*y))
            .label_style(s.font(8.5))
            .axis_desc_style(s.font(9.5));
        if i % cols == 0 {
            mesh.y_desc(fig.y_desc.as_str());
        }
        mesh.draw()?;
        for (alg, points) in curves {
            let c = colour(*alg);
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| on_log_axis(p.value))
                .map(|p| (dodge(*alg, p.value), p.perf.mean))
                .collect();
            let style = c.stroke_width(s.upx(1.1));
            match dashes(*alg) {
                None => {
                    chart.draw_series(LineSeries::new(pts.iter().copied(), style))?;
                }
                Some((on, off)) => {
                    chart.draw_series(DashedLineSeries::new(
                        pts.iter().copied(),
                        s.px(on),
                        s.px(off),
                        style,
                    ))?;
                }
            }
            // Error bars: ± one SE, with caps.
            let cap = s.px(1.8);
            for p in points.iter().filter(|p| on_log_axis(p.value)) {
                let x = dodge(*alg, p.value);
                let (lo, hi) = (p.perf.mean - p.perf.se, p.perf.mean + p.perf.se);
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    c.stroke_width(s.upx(0.9)),
                )))?;
                for y in [lo, hi] {
                    chart.draw_series(std::iter::once(
                        EmptyElement::at((x, y))
                            + PathElement::new(
                                vec![(-cap, 0), (cap, 0)],
                                c.stroke_width(s.upx(0.9)),
                            ),
                    ))?;
                }
            }
            let a = *alg;
            chart
                .draw_series(pts.into_iter().map(move |p| {
                    EmptyElement::at(p) + Polygon::new(marker_px(a, s), c.filled())
                }))?;
        }
    }
    Ok(())
}
