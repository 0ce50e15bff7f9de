//! `performance-profiles.png/.svg`: for each algorithm's best
//! configuration, the fraction of its runs that score better than x, as
//! a function of x ([`crate::report::profiles`]), drawn as a staircase
//! with its bootstrap band. A curve above another is the better algorithm
//! at that threshold.

use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    DrawResult, FigureSize, LegendEntry, Scale, Ticked, Unit, algorithm_entries, colour, dashes,
    legend_strip, linear_ticks, marker_px, slot, tick, with_caption, write_both,
};
use crate::cli_error::CliError;

/// The figure's default size, inches.
pub const PROFILES_INCHES: (f64, f64) = (7.0, 4.4);

/// One algorithm's profile, in the unit drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileCurve {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The thresholds, ascending, in the unit drawn.
    pub x: Vec<f64>,
    /// The fraction of runs better than each threshold.
    pub fraction: Vec<f64>,
    /// The band's lower end.
    pub lo: Vec<f64>,
    /// The band's upper end.
    pub hi: Vec<f64>,
}

/// The profiles to draw.
#[derive(Clone, Debug)]
pub struct ProfilesFigure {
    /// The title.
    pub title: String,
    /// The x axis' label.
    pub x_desc: String,
    /// The y axis' label.
    pub y_desc: String,
    /// How the thresholds are drawn.
    pub unit: Unit,
    /// Each algorithm's profile.
    pub curves: Vec<ProfileCurve>,
    /// What the band is, for the legend.
    pub band_label: String,
    /// The caption: paragraphs, wrapped to the width.
    pub caption: Vec<String>,
}

/// Writes `performance-profiles.png` and `.svg` into `dir`.
pub fn write_profiles(
    dir: &Path,
    fig: &ProfilesFigure,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    write_both(
        dir,
        "performance-profiles",
        size.inches.unwrap_or(PROFILES_INCHES),
        size.dpi,
        |root, s| draw_profiles(root, fig, s).map_err(|e| e.to_string()),
        |root, s| draw_profiles(root, fig, s).map_err(|e| e.to_string()),
    )
}

/// `(x, y)` as a staircase: each y held until the next x.
fn staircase(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * x.len());
    for i in 0..x.len().min(y.len()) {
        if i > 0 {
            out.push((x[i], y[i - 1]));
        }
        out.push((x[i], y[i]));
    }
    out
}

fn draw_profiles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &ProfilesFigure,
    s: Scale,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root
        .margin(s.px(4.0), 0, 0, 0)
        .titled(&fig.title, s.font(10.0))?;
    let (strip, body) = body.split_vertically(s.px(16.0));
    let mut entries = algorithm_entries(fig.curves.iter().map(|c| c.algorithm));
    entries.push(LegendEntry::Band(fig.band_label.clone()));
    legend_strip(&strip, &entries, s)?;
    let body = with_caption(&body, &fig.caption, s)?;
    let unit = fig.unit;
    let axis_x = |c: &ProfileCurve| -> Vec<f64> { c.x.iter().map(|&v| unit.axis(v)).collect() };
    let (x_lo, x_hi) = fig
        .curves
        .iter()
        .flat_map(axis_x)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let (x_lo, x_hi) = match unit {
        Unit::StepsLog if x_lo < x_hi => unit.range(x_lo, x_hi),
        _ if x_lo < x_hi => (x_lo, x_hi),
        _ => (x_lo - 1.0, x_lo + 1.0),
    };
    let mut chart = ChartBuilder::on(&body)
        .margin(s.px(4.0))
        .margin_right(s.px(14.0))
        .x_label_area_size(s.px(30.0))
        .y_label_area_size(s.px(44.0))
        .build_cartesian_2d(
            Ticked::new(x_lo, x_hi, unit.ticks(x_lo, x_hi)),
            Ticked::new(-0.02, 1.02, linear_ticks(0.0, 1.0, 5)),
        )?;
    chart
        .configure_mesh()
        .x_desc(fig.x_desc.as_str())
        .y_desc(fig.y_desc.as_str())
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.1))
        .x_label_formatter(&|x| unit.tick_label(*x))
        .y_label_formatter(&|y| tick(*y))
        .label_style(s.font(9.0))
        .axis_desc_style(s.font(9.5))
        .draw()?;
    for c in &fig.curves {
        let x = axis_x(c);
        let upper = staircase(&x, &c.hi);
        let lower = staircase(&x, &c.lo);
        let polygon: Vec<(f64, f64)> = upper.into_iter().chain(lower.into_iter().rev()).collect();
        chart.draw_series(std::iter::once(Polygon::new(
            polygon,
            colour(c.algorithm).mix(0.15).filled(),
        )))?;
    }
    for c in &fig.curves {
        let alg = c.algorithm;
        let col = colour(alg);
        let x = axis_x(c);
        let pts = staircase(&x, &c.fraction);
        let style = col.stroke_width(s.upx(1.3));
        match dashes(alg) {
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
        // About six markers per curve, staggered between algorithms so
        // that they do not fall on one another.
        let every = (x.len() / 6).max(1);
        let phase = (slot(alg) + 2) as usize * every / 5;
        let marks: Vec<(f64, f64)> = x
            .iter()
            .zip(&c.fraction)
            .skip(phase)
            .step_by(every)
            .map(|(&a, &b)| (a, b))
            .collect();
        chart.draw_series(
            marks
                .into_iter()
                .map(move |p| EmptyElement::at(p) + Polygon::new(marker_px(alg, s), col.filled())),
        )?;
    }
    Ok(())
}
