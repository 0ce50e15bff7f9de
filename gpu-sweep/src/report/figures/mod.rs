//! The report's pictures, as PNG and SVG (plotters, DejaVu Sans), sized
//! for a paper:
//!
//! - [`curves`]: `learning-curves`, each algorithm's best configuration,
//!   the mean over runs with its 95 % confidence band;
//! - [`sensitivity`]: the best performance at each value of each swept
//!   parameter, ± one standard error;
//! - [`profiles`]: `performance-profiles`, the fraction of runs scoring
//!   above each threshold, with stratified-bootstrap bands;
//! - [`figure1`]: the paper's whole Fig. 1, both tasks, learning curves on
//!   top and (the [`best`] panels) each algorithm's best parameters and
//!   score beneath.
//!
//! What they share:
//!
//! - **Size**: each figure is given in inches ([`FigureSize`], `acrl report
//!   --figure-size 7x4.2 --dpi 200`); the PNG has `inches × dpi` pixels,
//!   the SVG states its size in inches (1 user unit = 1 pt), so either
//!   drops into a two-column paper at its printed size.
//! - **Text** is set in points: 9 pt tick labels and legend, 9.5 pt axis
//!   labels, 10 pt titles, 7.5 pt captions — readable at 7 in (two
//!   columns).
//! - **Lines that do not hide each other**: every algorithm has its own
//!   colour (Okabe & Ito's colour-blind-safe palette), marker and dash
//!   pattern; the legends sit outside the plots.
//! - **Units** ([`Unit`]): the pendulum's reward per step on a linear axis;
//!   mountain car in the paper's unit, steps per episode (its return is
//!   −1 per step, so steps = −return), on a log axis, where 320 and 1,054
//!   steps lie far apart. Fewer steps are better.
//! - **Every picture says what its bands and bars are**, in its legend or
//!   its caption line.
//!
//! PDF is not written: plotters has no PDF backend. The SVGs convert
//! losslessly (`rsvg-convert -f pdf`, Inkscape).

pub mod best;
pub mod curves;
pub mod figure1;
pub mod profiles;
pub mod sensitivity;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use acrl_reference::algorithm::Algorithm;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::cli_error::CliError;
use crate::experiment::Task;

pub use curves::{CURVES_INCHES, CurveBand, CurvesFigure, write_curves};
pub use figure1::{FIGURE1_INCHES, Figure1, Figure1Task, write_figure1};
pub use profiles::{PROFILES_INCHES, ProfilesFigure, write_profiles};
pub use sensitivity::{Panel, SENSITIVITY_WIDTH, SensitivityFigure, write_sensitivity};

const FONT: &str = "sans-serif";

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

/// The fewest steps an axis in steps shows (a log axis has no 0).
pub const STEP_FLOOR: f64 = 1.0;

/// How a task's values are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// As they are, on a linear axis (the pendulum's reward per step; the
    /// robot's return). More is better.
    Linear,
    /// Returns of −1 per step drawn as steps per episode (−return) on a
    /// log axis (mountain car). Fewer is better.
    StepsLog,
}

impl Unit {
    /// The unit `task`'s values are drawn in.
    pub fn of(task: Task) -> Self {
        match task {
            Task::MountainCar => Self::StepsLog,
            Task::Pendulum | Task::Robot(_) => Self::Linear,
        }
    }

    /// A value (a reward or return: more is better) in this unit.
    pub fn value(self, v: f64) -> f64 {
        match self {
            Self::Linear => v,
            Self::StepsLog => -v,
        }
    }

    /// The interval `[lo, hi]` of values in this unit, ends ascending.
    pub fn interval(self, lo: f64, hi: f64) -> (f64, f64) {
        match self {
            Self::Linear => (lo, hi),
            Self::StepsLog => (-hi, -lo),
        }
    }

    /// Where a value in this unit sits on the axis: itself, or its log10
    /// (from [`STEP_FLOOR`] steps).
    pub fn axis(self, v: f64) -> f64 {
        match self {
            Self::Linear => v,
            Self::StepsLog => v.max(STEP_FLOOR).log10(),
        }
    }

    /// The value in this unit at axis position `y` ([`Unit::axis`]'s inverse).
    pub fn from_axis(self, y: f64) -> f64 {
        match self {
            Self::Linear => y,
            Self::StepsLog => 10f64.powf(y),
        }
    }

    /// The axis range (axis coordinates) for values spanning `[lo, hi]`
    /// (axis coordinates): 5 % more each side on a linear axis; out to the
    /// nearest tick ([`Unit::ticks`]) each side on a log one, so that its
    /// ends are labelled.
    pub fn range(self, lo: f64, hi: f64) -> (f64, f64) {
        let (plo, phi) = padded(lo, hi);
        match self {
            Self::Linear => (plo, phi),
            Self::StepsLog => {
                let snap = |y: f64, up: bool| {
                    let k = y.floor();
                    let cands = [0.0, 2f64.log10(), 5f64.log10(), 1.0, 1.0 + 2f64.log10()];
                    let c = cands.iter().map(|c| k + c);
                    if up {
                        c.filter(|&t| t >= y - 1e-9).fold(f64::INFINITY, f64::min)
                    } else {
                        c.filter(|&t| t <= y + 1e-9)
                            .fold(f64::NEG_INFINITY, f64::max)
                    }
                };
                let (a, b) = (snap(lo, false), snap(hi, true));
                if a < b { (a, b) } else { (plo, phi) }
            }
        }
    }

    /// The tick positions (axis coordinates) on `[lo, hi]`: about eight
    /// round values on a linear axis; 1, 2 and 5 times the powers of ten
    /// on a log one.
    pub fn ticks(self, lo: f64, hi: f64) -> Vec<f64> {
        match self {
            Self::Linear => linear_ticks(lo, hi, 8),
            Self::StepsLog => {
                let mut out = Vec::new();
                for k in (lo.floor() as i32)..=(hi.ceil() as i32) {
                    for m in [1.0, 2.0, 5.0] {
                        let y = (m * 10f64.powi(k)).log10();
                        if y >= lo - 1e-9 && y <= hi + 1e-9 {
                            out.push(y);
                        }
                    }
                }
                out
            }
        }
    }

    /// The label of the tick at axis position `y`.
    pub fn tick_label(self, y: f64) -> String {
        match self {
            Self::Linear => tick(y),
            Self::StepsLog => format!("{:.0}", self.from_axis(y)),
        }
    }
}

/// About `target` round ticks (1, 2, 2.5 or 5 times a power of ten apart) on
/// `[lo, hi]`.
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// A linear f64 axis ticked where the figure says (plotters' own
/// `with_key_points` cannot be labelled on a linear f64 axis): its grid
/// lines and labels sit at `ticks`, and no light lines are drawn.
#[derive(Clone, Debug)]
struct Ticked {
    range: std::ops::Range<f64>,
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        Self {
            range: lo..hi,
            ticks,
        }
    }
}

impl plotters::coord::ranged1d::Ranged for Ticked {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        plotters::coord::types::RangedCoordf64::from(self.range.clone()).map(value, limit)
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.clone()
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

/// The position of each algorithm among the five (for staggering markers).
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

/// The smallest and largest of the finite `values`; `(-1, 1)` if none is.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo.is_finite() {
        (lo, hi)
    } else {
        (-1.0, 1.0)
    }
}

/// `[lo, hi]` with a 5 % margin each side (at least 0.001).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

/// One entry of a legend strip.
#[derive(Clone, Debug, PartialEq)]
pub enum LegendEntry {
    /// An algorithm's line and marker, with its name.
    Algorithm(Algorithm),
    /// A shaded box: what the bands are.
    Band(String),
    /// A filled dot on a bar: a point with its interval.
    PointBar(String),
    /// An open circle: a second statistic.
    Open(String),
}

/// The legend strip: its entries in a row, centred.
fn legend_strip<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    s: Scale,
) -> DrawResult<DB> {
    let (w, h) = strip.dim_in_pixel();
    let y = h as i32 / 2;
    let font = s.font(8.5);
    let label = |e: &LegendEntry| match e {
        LegendEntry::Algorithm(a) => a.name().to_string(),
        LegendEntry::Band(t) | LegendEntry::PointBar(t) | LegendEntry::Open(t) => t.clone(),
    };
    let mut widths = Vec::new();
    for e in entries {
        let (tw, _) = strip.estimate_text_size(&label(e), &font)?;
        widths.push(f64::from(tw) / s.0 + 24.0 + 12.0);
    }
    let total: f64 = widths.iter().sum();
    let mut x = ((f64::from(w) / s.0 - total) / 2.0).max(4.0);
    let grey = RGBColor(110, 110, 110);
    for (e, width) in entries.iter().zip(&widths) {
        let (x0, x1) = (s.px(x), s.px(x + 20.0));
        match e {
            LegendEntry::Algorithm(alg) => {
                let c = colour(*alg);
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
                    &(EmptyElement::at(((x0 + x1) / 2, y))
                        + Polygon::new(marker_px(*alg, s), c.filled())),
                )?;
            }
            LegendEntry::Band(_) => {
                strip.draw(&Rectangle::new(
                    [(x0, y - s.px(4.0)), (x1, y + s.px(4.0))],
                    grey.mix(0.25).filled(),
                ))?;
                strip.draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    grey.stroke_width(s.upx(1.3)),
                ))?;
            }
            LegendEntry::PointBar(_) => {
                strip.draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    grey.stroke_width(s.upx(1.2)),
                ))?;
                for xe in [x0, x1] {
                    strip.draw(&PathElement::new(
                        vec![(xe, y - s.px(2.5)), (xe, y + s.px(2.5))],
                        grey.stroke_width(s.upx(1.0)),
                    ))?;
                }
                strip.draw(&Circle::new(((x0 + x1) / 2, y), s.px(2.6), grey.filled()))?;
            }
            LegendEntry::Open(_) => {
                strip.draw(&Circle::new(
                    ((x0 + x1) / 2, y),
                    s.px(2.6),
                    grey.stroke_width(s.upx(1.0)),
                ))?;
            }
        }
        strip.draw(&Text::new(
            label(e),
            (s.px(x + 24.0), y),
            font.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        x += width;
    }
    Ok(())
}

/// The legend entries of `algorithms`, in the usual order.
fn algorithm_entries(algorithms: impl Iterator<Item = Algorithm>) -> Vec<LegendEntry> {
    let mut algs: Vec<Algorithm> = Vec::new();
    for a in algorithms {
        if !algs.contains(&a) {
            algs.push(a);
        }
    }
    algs.sort_by_key(|a| slot(*a));
    algs.into_iter().map(LegendEntry::Algorithm).collect()
}

/// The caption's font size, points.
const CAPTION_PT: f64 = 7.5;

/// `paragraphs` broken into lines that fit `area`'s width (less a margin
/// of 8 pt each side) in the caption's font.
fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    paragraphs: &[String],
    s: Scale,
) -> Result<Vec<String>, DrawingAreaErrorKind<DB::ErrorType>> {
    let font = s.font(CAPTION_PT);
    let width = area.dim_in_pixel().0.saturating_sub(s.upx(16.0));
    let mut lines = Vec::new();
    for p in paragraphs {
        let mut line = String::new();
        for word in p.split(' ') {
            let candidate = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if !line.is_empty() && area.estimate_text_size(&candidate, &font)?.0 > width {
                lines.push(std::mem::replace(&mut line, word.to_string()));
            } else {
                line = candidate;
            }
        }
        if !line.is_empty() {
            lines.push(line);
        }
    }
    Ok(lines)
}

/// `root` split into the area above the caption and the caption, drawn:
/// `paragraphs` wrapped to the width, 7.5 pt, left-aligned.
fn with_caption<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    paragraphs: &[String],
    s: Scale,
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let lines = wrap(root, paragraphs, s)?;
    let (_, h) = root.dim_in_pixel();
    let foot_pt = if lines.is_empty() {
        0.0
    } else {
        4.0 + 10.0 * lines.len() as f64
    };
    let (body, foot) = root.split_vertically(h as i32 - s.px(foot_pt));
    let font = s.font(CAPTION_PT).pos(Pos::new(HPos::Left, VPos::Top));
    for (i, line) in lines.iter().enumerate() {
        foot.draw(&Text::new(
            line.clone(),
            (s.px(8.0), s.px(2.0 + 10.0 * i as f64)),
            font.clone(),
        ))?;
    }
    Ok(body)
}

/// The marker of `alg` as a polygon in pixels around (0, 0).
fn marker_px(alg: Algorithm, s: Scale) -> Vec<(i32, i32)> {
    marker_shape(alg)
        .into_iter()
        .map(|(x, y)| (s.px(x), s.px(y)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_axis_in_steps_is_ticked_at_1_2_5_times_powers_of_ten() {
        let u = Unit::StepsLog;
        let labels: Vec<String> = u
            .ticks(u.axis(150.0), u.axis(5000.0))
            .into_iter()
            .map(|y| u.tick_label(y))
            .collect();
        assert_eq!(labels, ["200", "500", "1000", "2000", "5000"]);
        // A log range reaches out to the ticks around its values.
        let (lo, hi) = u.range(u.axis(260.0), u.axis(4300.0));
        assert_eq!(
            (u.tick_label(lo), u.tick_label(hi)),
            ("200".into(), "5000".into())
        );
        let (lo, hi) = u.range(u.axis(120.0), u.axis(180.0));
        assert_eq!(
            (u.tick_label(lo), u.tick_label(hi)),
            ("100".into(), "200".into())
        );
        // Returns become steps, and an interval's ends swap.
        assert_eq!(u.value(-320.0), 320.0);
        assert_eq!(u.interval(-330.0, -310.0), (310.0, 330.0));
        assert_eq!(Unit::Linear.interval(-0.5, 0.5), (-0.5, 0.5));
    }

    #[test]
    fn linear_ticks_are_round() {
        // 2 / 6 = 0.33 rounds up to steps of 0.5; 7 / 6 to 2; 1.6 / 7 to 0.25.
        assert_eq!(linear_ticks(-1.0, 1.0, 6), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(linear_ticks(0.0, 7.0, 6), vec![0.0, 2.0, 4.0, 6.0]);
        assert_eq!(
            linear_ticks(-0.8, 0.8, 7),
            vec![-0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75]
        );
    }
}
