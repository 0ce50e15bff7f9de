//! `figure1.png/.svg`: the paper's whole Fig. 1 — one column per task
//! (mountain car left, the pendulum right, in the order given), the
//! learning curves of each algorithm's best configuration on top and,
//! beneath, each algorithm's best parameters and score ([`super::best`]);
//! one legend per row, and a caption saying what the bands and bars are.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::best::{BestPanel, best_panel};
use super::curves::{CurvesFigure, curves_panel};
use super::{
    DrawResult, FigureSize, LegendEntry, Scale, algorithm_entries, legend_strip, with_caption,
    write_both,
};
use crate::cli_error::CliError;

/// The figure's default size, inches: a two-column paper's full width.
pub const FIGURE1_INCHES: (f64, f64) = (7.0, 6.8);

/// One task's column.
#[derive(Clone, Debug)]
pub struct Figure1Task {
    /// The learning curves (top), titled.
    pub curves: CurvesFigure,
    /// The bottom panel's title.
    pub best_title: String,
    /// The best parameters and scores (bottom).
    pub best: BestPanel,
}

/// The whole figure.
#[derive(Clone, Debug)]
pub struct Figure1 {
    /// The columns, left to right.
    pub tasks: Vec<Figure1Task>,
    /// What the top row's bands are, for its legend.
    pub band_label: String,
    /// What the bottom row's markers and bars are, for its legend.
    pub point_label: String,
    /// What its open circles are.
    pub open_label: String,
    /// The caption: paragraphs, wrapped to the width.
    pub caption: Vec<String>,
}

/// Writes `figure1.png` and `.svg` into `dir`.
pub fn write_figure1(
    dir: &Path,
    fig: &Figure1,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    write_both(
        dir,
        "figure1",
        size.inches.unwrap_or(FIGURE1_INCHES),
        size.dpi,
        |root, s| draw_figure1(root, fig, s).map_err(|e| e.to_string()),
        |root, s| draw_figure1(root, fig, s).map_err(|e| e.to_string()),
    )
}

fn draw_figure1<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure1,
    s: Scale,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (strip, body) = root.margin(s.px(3.0), 0, 0, 0).split_vertically(s.px(16.0));
    let mut entries = algorithm_entries(
        fig.tasks
            .iter()
            .flat_map(|t| t.curves.curves.iter().map(|c| c.algorithm)),
    );
    entries.push(LegendEntry::Band(fig.band_label.clone()));
    legend_strip(&strip, &entries, s)?;
    let body = with_caption(&body, &fig.caption, s)?;
    let (_, h) = body.dim_in_pixel();
    let (top, bottom) = body.split_vertically(h as i32 / 2);
    let (strip, bottom) = bottom.split_vertically(s.px(18.0));
    legend_strip(
        &strip,
        &[
            LegendEntry::PointBar(fig.point_label.clone()),
            LegendEntry::Open(fig.open_label.clone()),
        ],
        s,
    )?;
    let cols = fig.tasks.len().max(1);
    let tops = top.split_evenly((1, cols));
    let bottoms = bottom.split_evenly((1, cols));
    for ((task, t), b) in fig.tasks.iter().zip(&tops).zip(&bottoms) {
        let t = t.titled(&task.curves.title, s.font(9.5))?;
        curves_panel(&t, &task.curves, s)?;
        let b = b.titled(&task.best_title, s.font(9.0))?;
        best_panel(&b, &task.best, s)?;
    }
    Ok(())
}
