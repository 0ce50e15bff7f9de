//! The learning-curve plot, as PNG and SVG (plotters, DejaVu Sans).
//!
//! Mountain car: steps per episode on a log scale, the raw curve as a light
//! line and the paper's smoothing (mean of the previous 10 episodes) on top.
//! Pendulum: mean reward per step of each bin against the time step.
//! A divergence is a red vertical line, and the caption says where.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::curve::{Curve, EPISODE_WINDOW, smoothed};

/// PNG size in pixels (SVG uses the same user units).
pub const SIZE: (u32, u32) = (1024, 640);

const FONT: &str = "sans-serif";
const BLUE_LINE: RGBColor = RGBColor(31, 119, 180);
const RED_LINE: RGBColor = RGBColor(214, 39, 40);

/// What to draw.
#[derive(Clone, Debug)]
pub struct PlotSpec<'a> {
    /// First line: task and algorithm.
    pub title: String,
    /// Second line: the key parameters (and the divergence, if any).
    pub caption: String,
    /// The curve.
    pub curve: &'a Curve,
    /// The right end of the x axis (the run's planned length in episodes or
    /// steps), extended to fit the curve.
    pub x_max: f64,
    /// Where the run diverged, in the curve's x units (episode number or time
    /// step), with a short label.
    pub divergence: Option<(f64, String)>,
}

/// Registers DejaVu Sans as plotters' `sans-serif` (once per process).
fn register_fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "cannot load the DejaVu Sans font".to_string())
    })
    .clone()
}

/// Draws `spec` into a PNG file at `path` (which must end in `.png`).
pub fn write_png(path: &Path, spec: &PlotSpec<'_>) -> Result<(), String> {
    register_fonts()?;
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    draw(&root, spec)?;
    root.present().map_err(|e| e.to_string())
}

/// Draws `spec` as an SVG document.
pub fn svg(spec: &PlotSpec<'_>) -> Result<String, String> {
    register_fonts()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        draw(&root, spec)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &PlotSpec<'_>,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let area = root.titled(&spec.title, (FONT, 24)).map_err(err)?;
    match spec.curve {
        Curve::Episodes(_) => draw_episodes(&area, spec).map_err(err),
        Curve::Bins { bin_steps, means } => draw_bins(&area, spec, *bin_steps, means).map_err(err),
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_episodes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &PlotSpec<'_>,
) -> DrawResult<DB> {
    let steps = spec.curve.values();
    let smooth = smoothed(&steps, EPISODE_WINDOW);
    let div_x = spec.divergence.as_ref().map(|d| d.0);
    let n = steps.len() as f64;
    let x_max = n.max(div_x.unwrap_or(0.0)).max(spec.x_max).max(2.0);
    let lo = steps.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = steps.iter().copied().fold(0.0, f64::max);
    // The log axis labels powers of ten from the first one above its start
    // (plotters' rule), so start at a power of ten.
    let (y_lo, y_hi) = if steps.is_empty() {
        (1.0, 10_000.0)
    } else {
        (10f64.powf(lo.max(1.0).log10().floor()), hi * 1.5)
    };

    let mut chart = ChartBuilder::on(area)
        .caption(&spec.caption, (FONT, 15))
        .margin(14)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(1.0..x_max, (y_lo..y_hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .y_desc("steps per episode (log scale)")
        .y_labels(20)
        .max_light_lines(2)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style((FONT, 14))
        .draw()?;
    let xs = (1..=steps.len()).map(|i| i as f64);
    chart
        .draw_series(LineSeries::new(
            xs.clone().zip(steps.iter().copied()),
            BLUE_LINE.mix(0.3),
        ))?
        .label("each episode")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE_LINE.mix(0.3)));
    chart
        .draw_series(LineSeries::new(xs.zip(smooth), BLUE_LINE.stroke_width(2)))?
        .label(format!("mean of the previous {EPISODE_WINDOW} episodes"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE_LINE.stroke_width(2)));
    if let Some((x, label)) = &spec.divergence {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*x, y_lo), (*x, y_hi)],
                RED_LINE.stroke_width(2),
            )))?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED_LINE.stroke_width(2)));
    }
    if steps.is_empty() {
        chart.draw_series(std::iter::once(Text::new(
            "no completed episode",
            (1.2, (y_lo * y_hi).sqrt()),
            (FONT, 20),
        )))?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

fn draw_bins<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &PlotSpec<'_>,
    bin_steps: u64,
    means: &[f64],
) -> DrawResult<DB> {
    let div_x = spec.divergence.as_ref().map(|d| d.0);
    let x_max = ((means.len() as u64 * bin_steps) as f64)
        .max(div_x.unwrap_or(0.0))
        .max(spec.x_max)
        .max(bin_steps as f64);
    let lo = means.iter().copied().fold(-1.0, f64::min);
    let hi = means.iter().copied().fold(1.0, f64::max);
    let (y_lo, y_hi) = (lo - 0.05, hi + 0.05);

    let mut chart = ChartBuilder::on(area)
        .caption(&spec.caption, (FONT, 15))
        .margin(14)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc("time step")
        .y_desc(format!("mean reward per step (bins of {bin_steps} steps)"))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{:.1}", if y.abs() < 1e-9 { 0.0 } else { *y }))
        .label_style((FONT, 14))
        .draw()?;
    let points: Vec<(f64, f64)> = means
        .iter()
        .enumerate()
        .map(|(i, &m)| (((i as u64 + 1) * bin_steps) as f64, m))
        .collect();
    chart
        .draw_series(LineSeries::new(
            points.iter().copied(),
            BLUE_LINE.stroke_width(2),
        ))?
        .label(format!("mean reward over each {bin_steps} steps"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE_LINE.stroke_width(2)));
    if points.len() <= 200 {
        chart.draw_series(
            points
                .iter()
                .map(|&p| Circle::new(p, 3, BLUE_LINE.mix(0.5).filled())),
        )?;
    }
    if let Some((x, label)) = &spec.divergence {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*x, y_lo), (*x, y_hi)],
                RED_LINE.stroke_width(2),
            )))?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED_LINE.stroke_width(2)));
    }
    if means.is_empty() {
        chart.draw_series(std::iter::once(Text::new(
            "no completed bin",
            (x_max * 0.05, 0.0),
            (FONT, 20),
        )))?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)
}

fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult<DB> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
}
