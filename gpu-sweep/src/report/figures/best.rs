//! The bottom row of the paper's Fig. 1: each algorithm's best parameters
//! and its score with a 95 % interval, one row per algorithm (a labelled
//! dot-and-bar chart).
//!
//! Each row has two lines. Above: the parameters and how many runs
//! diverged. Below: the algorithm's name (left), its interquartile mean
//! (filled marker) with the interval (bar, capped), its mean (open
//! circle), and the numbers (right).

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{DrawResult, Scale, Ticked, Unit, colour, marker_px, span};

/// One algorithm's row.
#[derive(Clone, Debug, PartialEq)]
pub struct BestEntry {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its best parameters, as the row shows them (`τ 2, α_v 0.5, α_u 0.001`).
    pub params: String,
    /// The interquartile mean and its interval, `(point, lo, hi)`, in the
    /// unit drawn.
    pub iqm: (f64, f64, f64),
    /// The mean, in the unit drawn.
    pub mean: f64,
    /// Runs that diverged.
    pub diverged: usize,
    /// Runs.
    pub runs: usize,
}

/// One task's panel.
#[derive(Clone, Debug)]
pub struct BestPanel {
    /// The x axis' label.
    pub x_desc: String,
    /// How the values are drawn.
    pub unit: Unit,
    /// One row per algorithm, top to bottom.
    pub entries: Vec<BestEntry>,
    /// Decimals of the numbers shown.
    pub decimals: usize,
}

impl BestEntry {
    /// The row's numbers: `IQM [lo, hi]` with `decimals` decimals.
    pub fn numbers(&self, decimals: usize) -> String {
        let (p, lo, hi) = self.iqm;
        format!("{p:.decimals$} [{lo:.decimals$}, {hi:.decimals$}]")
    }

    /// The row's upper line: the parameters and the diverged runs.
    pub fn upper_line(&self) -> String {
        format!("{} · {}/{} diverged", self.params, self.diverged, self.runs)
    }
}

/// Draws `panel` in `area`.
pub(super) fn best_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &BestPanel,
    s: Scale,
) -> DrawResult<DB> {
    let unit = panel.unit;
    let n = panel.entries.len().max(1) as f64;
    let name_font = s.font(8.5);
    let number_font = s.font(7.5);
    let mut name_w = 0u32;
    let mut number_w = 0u32;
    for e in &panel.entries {
        name_w = name_w.max(area.estimate_text_size(e.algorithm.name(), &name_font)?.0);
        number_w = number_w.max(
            area.estimate_text_size(&e.numbers(panel.decimals), &number_font)?
                .0,
        );
    }
    let (x_lo, x_hi) = span(
        panel
            .entries
            .iter()
            .flat_map(|e| [e.iqm.1, e.iqm.2, e.mean].map(|v| unit.axis(v))),
    );
    let (x_lo, x_hi) = unit.range(x_lo, x_hi);
    let ticks = unit.ticks(x_lo, x_hi);
    let mut chart = ChartBuilder::on(area)
        .margin(s.px(4.0))
        .margin_right(number_w as i32 + s.px(10.0))
        .x_label_area_size(s.px(28.0))
        .y_label_area_size(name_w as i32 + s.px(6.0))
        .build_cartesian_2d(Ticked::new(x_lo, x_hi, ticks), 0.0..n)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_desc.as_str())
        .disable_y_mesh()
        .y_labels(0)
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.08))
        .x_label_formatter(&|x| unit.tick_label(*x))
        .label_style(s.font(8.5))
        .axis_desc_style(s.font(9.0))
        .draw()?;
    let base = area.get_base_pixel();
    let rel = |(x, y): (i32, i32)| (x - base.0, y - base.1);
    let grey = RGBColor(70, 70, 70);
    // Room for the upper line: the plot and the numbers' column.
    let (left_px, _) = chart.backend_coord(&(x_lo, 0.0));
    let (right_px, _) = chart.backend_coord(&(x_hi, 0.0));
    let room = (right_px - left_px) as u32 + number_w;
    for (i, e) in panel.entries.iter().enumerate() {
        let top = n - i as f64;
        let (y_bar, y_text) = (top - 0.68, top - 0.3);
        if i > 0 {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x_lo, top), (x_hi, top)],
                BLACK.mix(0.1).stroke_width(s.upx(0.5)),
            )))?;
        }
        let c = colour(e.algorithm);
        let (p, lo, hi) = e.iqm;
        let (lo, hi, p) = (unit.axis(lo), unit.axis(hi), unit.axis(p));
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(lo, y_bar), (hi, y_bar)],
            c.stroke_width(s.upx(1.4)),
        )))?;
        let cap = s.px(3.0);
        for x in [lo, hi] {
            chart.draw_series(std::iter::once(
                EmptyElement::at((x, y_bar))
                    + PathElement::new(vec![(0, -cap), (0, cap)], c.stroke_width(s.upx(1.1))),
            ))?;
        }
        chart.draw_series(std::iter::once(
            EmptyElement::at((unit.axis(e.mean), y_bar))
                + Circle::new((0, 0), s.px(2.8), c.stroke_width(s.upx(1.0))),
        ))?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((p, y_bar)) + Polygon::new(marker_px(e.algorithm, s), c.filled()),
        ))?;
        // The name, left; the numbers, right; the parameters above.
        let (lx, ly) = rel(chart.backend_coord(&(x_lo, y_bar)));
        area.draw(&Text::new(
            e.algorithm.name().to_string(),
            (lx - s.px(4.0), ly),
            name_font.color(&c).pos(Pos::new(HPos::Right, VPos::Center)),
        ))?;
        let (rx, ry) = rel(chart.backend_coord(&(x_hi, y_bar)));
        area.draw(&Text::new(
            e.numbers(panel.decimals),
            (rx + s.px(4.0), ry),
            number_font.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        let line = e.upper_line();
        let mut pt = 7.0;
        while pt > 5.0 && area.estimate_text_size(&line, &s.font(pt))?.0 > room {
            pt -= 0.25;
        }
        let (tx, ty) = rel(chart.backend_coord(&(x_lo, y_text)));
        area.draw(&Text::new(
            line,
            (tx + s.px(3.0), ty),
            s.font(pt)
                .color(&grey)
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}
