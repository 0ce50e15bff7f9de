//! `sensitivity.png/.svg`: one panel per swept parameter, each
//! algorithm's best performance at each of its values.
//!
//! - Every grid value is labelled under its tick (the labels turn upright
//!   when a row of them would collide), and each point's marker sits on
//!   its value's tick.
//! - Every panel of a figure shares one y range, so panels compare at a
//!   glance.
//! - Panels fill their rows (up to three a row, as even as can be: four
//!   panels are two rows of two); no panel is left empty.
//! - The x axes say what is on them: τ, or a step size's factor, which the
//!   learner divides by the active features.

use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{
    DrawResult, FigureSize, Scale, Ticked, Unit, algorithm_entries, colour, dashes, grid_label,
    labelled, legend_strip, marker_px, span, with_caption, write_both,
};
use crate::cli_error::CliError;
use crate::report::select::{Axis, SensitivityPoint};

/// The sensitivity figure's default width, inches (its height: 2.4 in per
/// row of panels, plus the title, legend and caption).
pub const SENSITIVITY_WIDTH: f64 = 7.0;

/// One sensitivity panel: an axis, and each algorithm's curve along it.
pub type Panel<'a> = (Axis, Vec<(Algorithm, &'a [SensitivityPoint])>);

/// The sensitivity panels to draw.
#[derive(Clone, Debug)]
pub struct SensitivityFigure<'a> {
    /// The title.
    pub title: String,
    /// The y axis' label.
    pub y_desc: String,
    /// How the values are drawn.
    pub unit: Unit,
    /// The active features each step-size factor is divided by.
    pub features: usize,
    /// One panel per axis: each algorithm's curve along it.
    pub panels: Vec<Panel<'a>>,
    /// The caption: paragraphs, wrapped to the width.
    pub caption: Vec<String>,
}

/// How many panels each row holds: up to three a row, the rows as even as
/// can be (4 → 2 + 2, 5 → 3 + 2, 7 → 3 + 2 + 2).
pub fn row_counts(panels: usize) -> Vec<usize> {
    let rows = panels.div_ceil(3).max(1);
    (0..rows)
        .map(|r| panels / rows + usize::from(r < panels % rows))
        .collect()
}

/// The figure's default size for `panels` panels and a caption of
/// `paragraphs` paragraphs, inches.
pub fn default_inches(panels: usize, paragraphs: usize) -> (f64, f64) {
    (
        SENSITIVITY_WIDTH,
        2.4 * row_counts(panels).len() as f64 + 0.45 + 0.32 * paragraphs as f64,
    )
}

/// Writes `sensitivity.png` and `.svg` into `dir`.
pub fn write_sensitivity(
    dir: &Path,
    fig: &SensitivityFigure<'_>,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    let inches = size
        .inches
        .unwrap_or_else(|| default_inches(fig.panels.len(), fig.caption.len()));
    write_both(
        dir,
        "sensitivity",
        inches,
        size.dpi,
        |root, s| draw_sensitivity(root, fig, s).map_err(|e| e.to_string()),
        |root, s| draw_sensitivity(root, fig, s).map_err(|e| e.to_string()),
    )
}

/// Whether a parameter value has a place on a log axis: a value of 0 (an
/// unused step size) or ∞ (τ for λ = 1) has none and is left out.
fn on_log_axis(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// The x axis' label of `axis`.
fn axis_desc(axis: Axis, features: usize) -> String {
    match axis {
        Axis::Tau => "τ = 1/(1 − λ) (log scale)".into(),
        _ => format!("{} factor, ÷ {features} (log scale)", axis.name()),
    }
}

fn draw_sensitivity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &SensitivityFigure<'_>,
    s: Scale,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root
        .margin(s.px(4.0), 0, 0, 0)
        .titled(&fig.title, s.font(10.0))?;
    // One legend for every panel, in a strip under the title.
    let (strip, body) = body.split_vertically(s.px(16.0));
    let entries = algorithm_entries(
        fig.panels
            .iter()
            .flat_map(|(_, curves)| curves.iter().map(|c| c.0)),
    );
    legend_strip(&strip, &entries, s)?;
    let body = with_caption(&body, &fig.caption, s)?;
    let unit = fig.unit;
    // One y range for every panel.
    let (y_lo, y_hi) = span(fig.panels.iter().flat_map(|(_, curves)| {
        curves.iter().flat_map(move |(_, points)| {
            points.iter().flat_map(move |p| {
                let (lo, hi) = unit.interval(p.perf.mean - p.perf.se, p.perf.mean + p.perf.se);
                [unit.axis(lo), unit.axis(hi)]
            })
        })
    }));
    let (y_lo, y_hi) = unit.range(y_lo, y_hi);
    let counts = row_counts(fig.panels.len());
    let cols = counts.iter().copied().max().unwrap_or(1);
    let rows = body.split_evenly((counts.len(), 1));
    let mut panels = fig.panels.iter();
    for (row, &n) in rows.iter().zip(&counts) {
        let (w, _) = row.dim_in_pixel();
        let cell = w as i32 / cols as i32;
        let left = (w as i32 - cell * n as i32) / 2;
        for k in 0..n {
            let Some(panel) = panels.next() else { break };
            let x0 = left + cell * k as i32;
            let area = row.margin(0, 0, x0, w as i32 - x0 - cell);
            sensitivity_panel(&area, fig, panel, (y_lo, y_hi), k == 0, s)?;
        }
    }
    Ok(())
}

fn sensitivity_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &SensitivityFigure<'_>,
    (axis, curves): &Panel<'_>,
    (y_lo, y_hi): (f64, f64),
    first_in_row: bool,
    s: Scale,
) -> DrawResult<DB> {
    let unit = fig.unit;
    let mut values: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.1.iter().map(|p| p.value))
        .filter(|&v| on_log_axis(v))
        .collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let (x_lo, x_hi) = match (values.first(), values.last()) {
        (Some(&lo), Some(&hi)) => {
            let pad = (hi / lo).powf(0.06).max(1.3);
            (lo / pad, hi * pad)
        }
        _ => (0.1, 10.0),
    };
    let label_font = s.font(8.0);
    let y_label_pt = if first_in_row { 46.0 } else { 34.0 };
    let (area_w, _) = area.dim_in_pixel();
    let plot_px = f64::from(area_w) - s.0 * (y_label_pt + 14.0);
    let (char_w, _) = area.estimate_text_size("0", &label_font)?;
    // Every value labelled: across if they fit, else upright.
    let across =
        labelled(&values, x_lo, x_hi, plot_px, f64::from(char_w) * 1.05).len() == values.len();
    let longest = values
        .iter()
        .map(|&v| {
            area.estimate_text_size(&grid_label(v), &label_font)
                .map(|d| d.0)
        })
        .try_fold(0u32, |m, w| w.map(|w| m.max(w)))?;
    let label_px = if across {
        s.px(10.0)
    } else {
        longest as i32 + s.px(4.0)
    };
    let ticks: Vec<f64> = unit.ticks(y_lo, y_hi);
    let mut chart = ChartBuilder::on(area)
        .margin(s.px(4.0))
        .margin_right(s.px(10.0))
        .x_label_area_size(label_px + s.px(16.0))
        .y_label_area_size(s.px(y_label_pt))
        .build_cartesian_2d(
            (x_lo..x_hi).log_scale().with_key_points(values.clone()),
            Ticked::new(y_lo, y_hi, ticks),
        )?;
    let y_fmt = |y: &f64| unit.tick_label(*y);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axis_desc(*axis, fig.features))
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.08))
        .x_label_formatter(&|_| String::new())
        .y_label_formatter(&y_fmt)
        .label_style(s.font(8.5))
        .axis_desc_style(s.font(9.0));
    if first_in_row {
        mesh.y_desc(fig.y_desc.as_str());
    }
    mesh.draw()?;
    // The grid values' labels, each under its tick.
    let base = area.get_base_pixel();
    for &v in &values {
        let (px, py) = chart.backend_coord(&(v, y_lo));
        let at = (px - base.0, py - base.1 + s.px(3.0));
        let text = grid_label(v);
        if across {
            area.draw(&Text::new(
                text,
                at,
                label_font.pos(Pos::new(HPos::Center, VPos::Top)),
            ))?;
        } else {
            area.draw(&Text::new(
                text,
                at,
                label_font
                    .transform(FontTransform::Rotate270)
                    .pos(Pos::new(HPos::Right, VPos::Center)),
            ))?;
        }
    }
    let y_of = |m: f64| unit.axis(unit.value(m)).clamp(y_lo, y_hi);
    for (alg, points) in curves {
        let c = colour(*alg);
        let shown: Vec<&SensitivityPoint> =
            points.iter().filter(|p| on_log_axis(p.value)).collect();
        let pts: Vec<(f64, f64)> = shown.iter().map(|p| (p.value, y_of(p.perf.mean))).collect();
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
        for p in &shown {
            let (lo, hi) = (y_of(p.perf.mean - p.perf.se), y_of(p.perf.mean + p.perf.se));
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(p.value, lo), (p.value, hi)],
                c.stroke_width(s.upx(0.9)),
            )))?;
            for y in [lo, hi] {
                chart.draw_series(std::iter::once(
                    EmptyElement::at((p.value, y))
                        + PathElement::new(vec![(-cap, 0), (cap, 0)], c.stroke_width(s.upx(0.9))),
                ))?;
            }
        }
        let a = *alg;
        chart.draw_series(
            pts.into_iter()
                .map(move |p| EmptyElement::at(p) + Polygon::new(marker_px(a, s), c.filled())),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::stats::MeanSe;

    /// The paper's grid of step-size factors.
    const GRID: [f64; 9] = [1e-4, 5e-4, 1e-3, 5e-3, 0.01, 0.05, 0.1, 0.5, 1.0];

    fn points(values: &[f64], level: f64) -> Vec<SensitivityPoint> {
        values
            .iter()
            .enumerate()
            .map(|(i, &v)| SensitivityPoint {
                value: v,
                config: i,
                perf: MeanSe {
                    mean: level + 0.01 * i as f64,
                    se: 0.02,
                    n: 30,
                },
                diverged: 0,
            })
            .collect()
    }

    /// `(x, anchor, text)` of every `<text>` plotters wrote (the anchor
    /// of upright text suffixed `, rotated`).
    fn texts(svg: &str) -> Vec<(f64, String, String)> {
        svg.split("<text x=\"")
            .skip(1)
            .map(|t| {
                let x = t[..t.find('"').unwrap()].parse().unwrap();
                let head = &t[..t.find('>').unwrap()];
                let a = &head[head.find("text-anchor=\"").unwrap() + 13..];
                let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
                let mut anchor = a[..a.find('"').unwrap()].to_string();
                if head.contains("rotate(") {
                    anchor.push_str(", rotated");
                }
                (x, anchor, body.trim().to_string())
            })
            .collect()
    }

    #[test]
    fn every_grid_value_is_labelled_under_its_markers_and_panels_share_one_y_range() {
        let taus = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
        // The α panels' ranges differ (AC near 0.5 on α_v, −0.8 on α_r).
        let (ac, acs) = (points(&GRID, 0.4), points(&GRID, -0.8));
        let (tau_ac, tau_acs) = (points(&taus, 0.1), points(&taus, 0.2));
        let fig = SensitivityFigure {
            title: "t".into(),
            y_desc: "y".into(),
            unit: Unit::Linear,
            features: 11,
            panels: vec![
                (
                    Axis::Tau,
                    vec![(Algorithm::AC, &tau_ac[..]), (Algorithm::ACS, &tau_acs[..])],
                ),
                (Axis::AlphaV, vec![(Algorithm::AC, &ac[..])]),
                (
                    Axis::AlphaU,
                    vec![(Algorithm::AC, &ac[..]), (Algorithm::ACS, &acs[..])],
                ),
                (Axis::AlphaR, vec![(Algorithm::ACS, &acs[..])]),
            ],
            caption: vec!["bars: ± 1 standard error".into()],
        };
        let dir = tempfile::tempdir().unwrap();
        write_sensitivity(dir.path(), &fig, &FigureSize::default()).unwrap();
        let svg = std::fs::read_to_string(dir.path().join("sensitivity.svg")).unwrap();
        let t = texts(&svg);
        let count = |s: &str| t.iter().filter(|x| x.2 == s).count();
        // Every value of the three α panels labelled, each in each panel.
        for v in GRID {
            assert_eq!(
                count(&grid_label(v)),
                3 + usize::from(v == 1.0),
                "{v}: {t:?}"
            );
        }
        for v in [2.0, 4.0, 8.0, 16.0, 32.0] {
            assert_eq!(count(&grid_label(v)), 1, "τ {v}");
        }
        for a in ["α_v", "α_u", "α_r"] {
            assert_eq!(count(&format!("{a} factor, ÷ 11 (log scale)")), 1, "{a}");
        }
        // One y range: the same y tick labels (right-aligned numbers) in
        // all four panels.
        let mut y_ticks: Vec<&String> = t
            .iter()
            .filter(|x| x.1 == "end" && x.2.parse::<f64>().is_ok())
            .map(|x| &x.2)
            .collect();
        y_ticks.sort();
        let mut distinct = y_ticks.clone();
        distinct.dedup();
        assert!(distinct.len() >= 3, "{y_ticks:?}");
        assert_eq!(y_ticks.len(), 4 * distinct.len(), "{y_ticks:?}");
        // Four panels, two rows of two: two columns of x axis labels.
        let mut columns: Vec<i64> = t
            .iter()
            .filter(|x| x.2.ends_with("(log scale)"))
            .map(|x| x.0.round() as i64)
            .collect();
        columns.sort_unstable();
        columns.dedup();
        assert_eq!(columns.len(), 2, "{columns:?}");
        // AC's square markers sit on the ticks of their values: each
        // centre at the x of a grid value's label.
        let ticks: Vec<f64> = t
            .iter()
            .filter(|x| GRID.iter().chain(&taus).any(|&v| grid_label(v) == x.2))
            .map(|x| x.0)
            .collect();
        let markers: Vec<f64> = svg
            .split("<polygon ")
            .skip(1)
            .filter(|p| p.contains("fill=\"#0072B2\""))
            .map(|p| {
                let pts = &p[p.find("points=\"").unwrap() + 8..];
                let xs: Vec<f64> = pts[..pts.find('"').unwrap()]
                    .split_whitespace()
                    .map(|xy| xy.split(',').next().unwrap().parse().unwrap())
                    .collect();
                xs.iter().sum::<f64>() / xs.len() as f64
            })
            .collect();
        // The legend's marker and one per value of AC's three panels.
        assert_eq!(markers.len(), 1 + taus.len() + 2 * GRID.len());
        for m in &markers[1..] {
            assert!(
                ticks.iter().any(|t| (t - m).abs() <= 1.0),
                "marker at x = {m}, no tick there: {ticks:?}"
            );
        }
    }

    #[test]
    fn rows_are_as_even_as_can_be_and_none_is_empty() {
        assert_eq!(row_counts(1), [1]);
        assert_eq!(row_counts(3), [3]);
        assert_eq!(row_counts(4), [2, 2]);
        assert_eq!(row_counts(5), [3, 2]);
        assert_eq!(row_counts(7), [3, 2, 2]);
        for n in 1..20 {
            let r = row_counts(n);
            assert_eq!(r.iter().sum::<usize>(), n);
            assert!(r.iter().all(|&k| (1..=3).contains(&k)), "{n}: {r:?}");
        }
    }
}
