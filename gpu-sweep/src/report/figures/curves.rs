//! Learning curves: each algorithm's mean over runs with a shaded band,
//! in the task's [`Unit`]; `learning-curves.png/.svg`, and the top row of
//! [`super::figure1`].

use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    DrawResult, FigureSize, LegendEntry, Scale, Ticked, Unit, algorithm_entries, colour, dashes,
    legend_strip, marker_px, slot, span, steps_label, with_caption, write_both,
};
use crate::cli_error::CliError;
use crate::report::curves::Band;
use crate::report::stats::t_quantile;

/// The learning-curve figure's default size, inches.
pub const CURVES_INCHES: (f64, f64) = (7.0, 4.4);

/// One algorithm's learning curve in the unit drawn: the mean over runs at
/// each x and the band around it.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveBand {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// x of each point: the episode, or the time step at the bin's end.
    pub x: Vec<f64>,
    /// The mean over runs.
    pub mean: Vec<f64>,
    /// The band's lower end.
    pub lo: Vec<f64>,
    /// The band's upper end.
    pub hi: Vec<f64>,
}

impl CurveBand {
    /// The 95 % confidence band of the mean of `band` over its `runs`
    /// runs, mean ± t₀.₉₇₅(runs − 1) · SE (no band for fewer than two
    /// runs), in `unit`.
    pub fn t95(algorithm: Algorithm, band: &Band, runs: usize, unit: Unit) -> Self {
        let t = if runs >= 2 {
            t_quantile(0.975, (runs - 1) as f64)
        } else {
            0.0
        };
        let mut out = Self {
            algorithm,
            x: band.x.clone(),
            mean: Vec::with_capacity(band.x.len()),
            lo: Vec::with_capacity(band.x.len()),
            hi: Vec::with_capacity(band.x.len()),
        };
        for (&m, &se) in band.mean.iter().zip(&band.se) {
            let (lo, hi) = unit.interval(m - t * se, m + t * se);
            out.mean.push(unit.value(m));
            out.lo.push(lo);
            out.hi.push(hi);
        }
        out
    }

    /// The band cut to `[lo, hi]` at each point (the range of the runs'
    /// own values there, in the unit drawn: a mean lies in it).
    pub fn clipped(mut self, lo: &[f64], hi: &[f64]) -> Self {
        for (b, &l) in self.lo.iter_mut().zip(lo) {
            *b = b.max(l);
        }
        for (b, &h) in self.hi.iter_mut().zip(hi) {
            *b = b.min(h);
        }
        self
    }
}

/// The learning curves to draw.
#[derive(Clone, Debug)]
pub struct CurvesFigure {
    /// The title (a panel of [`super::figure1`] is titled by its task).
    pub title: String,
    /// The x axis' label.
    pub x_desc: String,
    /// The y axis' label.
    pub y_desc: String,
    /// How the values are drawn.
    pub unit: Unit,
    /// Each algorithm's curve.
    pub curves: Vec<CurveBand>,
    /// What the band is, for the legend.
    pub band_label: String,
    /// The caption under the plot: paragraphs, wrapped to its width.
    pub caption: Vec<String>,
}

/// Writes `learning-curves.png` and `.svg` into `dir`.
pub fn write_curves(
    dir: &Path,
    fig: &CurvesFigure,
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

fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &CurvesFigure,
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
    curves_panel(&body, fig, s)
}

/// One learning-curve chart (no title, legend or caption) in `body`.
pub(super) fn curves_panel<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    fig: &CurvesFigure,
    s: Scale,
) -> DrawResult<DB> {
    let unit = fig.unit;
    let x_max = fig
        .curves
        .iter()
        .filter_map(|b| b.x.last().copied())
        .fold(1.0, f64::max);
    let x_min = fig
        .curves
        .iter()
        .filter_map(|b| b.x.first().copied())
        .fold(x_max, f64::min)
        .min(x_max - 1.0);
    let (y_lo, y_hi) = span(
        fig.curves
            .iter()
            .flat_map(|b| b.lo.iter().chain(&b.hi).map(|&v| unit.axis(v))),
    );
    let (y_lo, y_hi) = unit.range(y_lo, y_hi);
    let ticks = unit.ticks(y_lo, y_hi);
    let mut chart = ChartBuilder::on(body)
        .margin(s.px(4.0))
        .margin_right(s.px(12.0))
        .x_label_area_size(s.px(30.0))
        .y_label_area_size(s.px(44.0))
        .build_cartesian_2d(x_min..x_max, Ticked::new(y_lo, y_hi, ticks))?;
    let steps = fig.x_desc.contains("step");
    chart
        .configure_mesh()
        .x_desc(fig.x_desc.as_str())
        .y_desc(fig.y_desc.as_str())
        .max_light_lines(1)
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.12))
        .x_labels(8)
        .x_label_formatter(&|x| {
            if steps {
                steps_label(*x)
            } else {
                format!("{x:.0}")
            }
        })
        .y_label_formatter(&|y| unit.tick_label(*y))
        .label_style(s.font(9.0))
        .axis_desc_style(s.font(9.5))
        .draw()?;
    let clamp = |v: f64| unit.axis(v).clamp(y_lo, y_hi);
    for b in &fig.curves {
        let c = colour(b.algorithm);
        let upper = b.x.iter().zip(&b.hi).map(|(&x, &v)| (x, clamp(v)));
        let lower = b.x.iter().zip(&b.lo).map(|(&x, &v)| (x, clamp(v)));
        let polygon: Vec<(f64, f64)> = upper.chain(lower.rev()).collect();
        chart.draw_series(std::iter::once(Polygon::new(polygon, c.mix(0.15).filled())))?;
    }
    for b in &fig.curves {
        let alg = b.algorithm;
        let c = colour(alg);
        let pts: Vec<(f64, f64)> =
            b.x.iter()
                .zip(&b.mean)
                .map(|(&x, &m)| (x, clamp(m)))
                .collect();
        let style = c.stroke_width(s.upx(1.3));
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
        // About eight markers per curve, staggered between algorithms so
        // that they do not fall on one another.
        let every = (pts.len() / 8).max(1);
        let phase = (slot(alg) + 2) as usize * every / 5;
        let marks: Vec<(f64, f64)> = pts.iter().copied().skip(phase).step_by(every).collect();
        chart.draw_series(
            marks
                .into_iter()
                .map(move |p| EmptyElement::at(p) + Polygon::new(marker_px(alg, s), c.filled())),
        )?;
    }
    Ok(())
}
