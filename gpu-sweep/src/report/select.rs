//! The best configuration of each algorithm, and the sensitivity curves.
//!
//! **The criterion.** A configuration's performance is the mean over its runs
//! of the run's score ([`super::score`]: average reward per step on the
//! pendulum, mean return per episode on mountain car, diverged runs counted
//! by the divergence rule). The best configuration of a set is the one with
//! the largest performance; a tie goes to the lowest configuration number.

use acrl_reference::algorithm::Algorithm;

use super::read::ConfigRow;
use super::score::RunScore;
use super::stats::{MeanSe, mean_se};

/// One configuration's runs, summarised.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigStats {
    /// The configuration's number.
    pub config: usize,
    /// Each run's score, in run order.
    pub scores: Vec<f64>,
    /// Their mean and standard error.
    pub perf: MeanSe,
    /// Runs that diverged.
    pub diverged: usize,
}

/// [`ConfigStats`] of every configuration.
pub fn config_stats(runs: &[Vec<RunScore>]) -> Vec<ConfigStats> {
    runs.iter()
        .enumerate()
        .map(|(config, rs)| config_stats_of(config, rs))
        .collect()
}

/// [`ConfigStats`] of configuration `config` from its runs.
pub fn config_stats_of(config: usize, rs: &[RunScore]) -> ConfigStats {
    let scores: Vec<f64> = rs.iter().map(|r| r.score).collect();
    ConfigStats {
        config,
        perf: mean_se(&scores),
        diverged: rs.iter().filter(|r| r.diverged).count(),
        scores,
    }
}

/// The best configuration among those `keep` accepts; `None` if it accepts none.
pub fn best_where(
    configs: &[ConfigRow],
    stats: &[ConfigStats],
    keep: impl Fn(&ConfigRow) -> bool,
) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (c, s) in configs.iter().zip(stats) {
        if !keep(c) {
            continue;
        }
        match best {
            Some(b) if stats[b].perf.mean >= s.perf.mean => {}
            _ => best = Some(s.config),
        }
    }
    best
}

/// The best configuration of `algorithm`.
pub fn best_of(
    configs: &[ConfigRow],
    stats: &[ConfigStats],
    algorithm: Algorithm,
) -> Option<usize> {
    best_where(configs, stats, |c| c.algorithm == algorithm)
}

/// A parameter axis of the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// τ = 1 / (1 − λ).
    Tau,
    /// The critic's step-size factor.
    AlphaV,
    /// The actor's step-size factor.
    AlphaU,
    /// The average reward's step-size factor.
    AlphaR,
    /// INAC's α_w factor.
    AlphaW,
}

impl Axis {
    /// Every axis, in the table's order.
    pub const ALL: [Axis; 5] = [
        Self::Tau,
        Self::AlphaV,
        Self::AlphaU,
        Self::AlphaR,
        Self::AlphaW,
    ];

    /// The axis' name in tables and figures.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tau => "τ",
            Self::AlphaV => "α_v",
            Self::AlphaU => "α_u",
            Self::AlphaR => "α_r",
            Self::AlphaW => "α_w",
        }
    }

    /// The configuration's value on this axis (a factor, before division by
    /// the active features); `None` where the algorithm does not use it.
    pub fn value(self, c: &ConfigRow) -> Option<f64> {
        match self {
            Self::Tau => Some(c.tau),
            Self::AlphaV => c.alpha_v,
            Self::AlphaU => Some(c.alpha_u),
            Self::AlphaR => c.alpha_r,
            Self::AlphaW => c.alpha_w,
        }
    }
}

/// One point of a sensitivity curve: the best configuration with this
/// value on the axis, over every other parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityPoint {
    /// The axis value.
    pub value: f64,
    /// The best configuration with it.
    pub config: usize,
    /// Its performance.
    pub perf: MeanSe,
    /// Its diverged runs.
    pub diverged: usize,
}

/// The sensitivity curve of `algorithm` along `axis`, values ascending;
/// empty when the algorithm does not use the axis.
pub fn sensitivity(
    configs: &[ConfigRow],
    stats: &[ConfigStats],
    algorithm: Algorithm,
    axis: Axis,
) -> Vec<SensitivityPoint> {
    let mut values: Vec<f64> = configs
        .iter()
        .filter(|c| c.algorithm == algorithm)
        .filter_map(|c| axis.value(c))
        .collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    values
        .into_iter()
        .filter_map(|v| {
            let b = best_where(configs, stats, |c| {
                c.algorithm == algorithm && axis.value(c) == Some(v)
            })?;
            Some(SensitivityPoint {
                value: v,
                config: b,
                perf: stats[b].perf,
                diverged: stats[b].diverged,
            })
        })
        .collect()
}

/// `τ 4, α_v 0.5, α_u 0.005, α_r 0.001` (factors; unused axes left out).
pub fn describe(c: &ConfigRow) -> String {
    Axis::ALL
        .iter()
        .filter_map(|a| a.value(c).map(|v| format!("{} {v}", a.name())))
        .collect::<Vec<_>>()
        .join(", ")
}
