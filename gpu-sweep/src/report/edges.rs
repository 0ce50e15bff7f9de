//! The edge check: a best value that sits on the edge of its grid (the
//! smallest or the largest value tried) is not known to be a best value —
//! the grid may stop just short of a better one.
//!
//! For every algorithm's best configuration and every axis the algorithm
//! uses with more than one value in the sweep, the best configuration's
//! value is flagged when it is the smallest or the largest value of that
//! axis among the algorithm's configurations (α_w only when it is an axis
//! of its own, not tied to α_v) — except τ = 1 at the bottom: λ = 1 − 1/τ
//! is 0 there, no trace at all, and nothing lies below it.

use acrl_reference::algorithm::Algorithm;

use super::read::ConfigRow;
use super::select::Axis;

/// Which end of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    /// The smallest value tried.
    Lowest,
    /// The largest value tried.
    Highest,
}

impl Edge {
    /// `smallest` or `largest`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Lowest => "smallest",
            Self::Highest => "largest",
        }
    }
}

/// One best value on a grid edge.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeFlag {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its best configuration.
    pub config: usize,
    /// The axis.
    pub axis: Axis,
    /// The best configuration's value on it.
    pub value: f64,
    /// Which edge.
    pub edge: Edge,
    /// The values the sweep tried on the axis, ascending.
    pub tried: Vec<f64>,
}

impl EdgeFlag {
    /// `INAC: best α_v = 0.005 is the smallest value tried (0.005, 0.1, 0.5)`.
    pub fn text(&self) -> String {
        let tried: Vec<String> = self.tried.iter().map(|v| format!("{v}")).collect();
        format!(
            "{}: best {} = {} is the {} value tried ({})",
            self.algorithm.name(),
            self.axis.name(),
            self.value,
            self.edge.name(),
            tried.join(", ")
        )
    }
}

/// Every best value on a grid edge: `best` lists each algorithm's best
/// configuration.
pub fn flags(configs: &[ConfigRow], best: &[(Algorithm, usize)]) -> Vec<EdgeFlag> {
    let mut out = Vec::new();
    // α_w tied to α_v (the paper's choice) is not an axis of its own.
    let tied = configs
        .iter()
        .all(|c| c.alpha_w.is_none() || c.alpha_w == c.alpha_v);
    for &(algorithm, config) in best {
        for axis in Axis::ALL {
            if tied && axis == Axis::AlphaW {
                continue;
            }
            let Some(value) = axis.value(&configs[config]) else {
                continue;
            };
            let mut tried: Vec<f64> = configs
                .iter()
                .filter(|c| c.algorithm == algorithm)
                .filter_map(|c| axis.value(c))
                .collect();
            tried.sort_by(f64::total_cmp);
            tried.dedup();
            if tried.len() < 2 {
                continue;
            }
            // τ = 1 is λ = 0: the end of the axis itself, not of the grid.
            let domain_end = axis == Axis::Tau && value <= 1.0;
            let edge = if value == tried[0] && !domain_end {
                Edge::Lowest
            } else if value == tried[tried.len() - 1] {
                Edge::Highest
            } else {
                continue;
            };
            out.push(EdgeFlag {
                algorithm,
                config,
                axis,
                value,
                edge,
                tried,
            });
        }
    }
    out
}
