//! Helpers shared by the report tests that build their data in memory.

#![allow(dead_code)]

use acrl_gpu_sweep::report::score::RunScore;
use acrl_gpu_sweep::report::select::{ConfigStats, config_stats_of};

/// Configuration `config`'s runs with these scores, one run each, none
/// diverged, each curve its one score.
pub fn config_stats(config: usize, scores: &[f64]) -> ConfigStats {
    let runs: Vec<RunScore> = scores
        .iter()
        .enumerate()
        .map(|(run, &score)| RunScore {
            run: run as u32,
            diverged: false,
            completed: 1,
            curve: vec![score],
            score,
        })
        .collect();
    config_stats_of(config, &runs)
}
