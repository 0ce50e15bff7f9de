//! The sensitivity curves' selection against its definition written out
//! here: at each value of an axis, the best configuration of that
//! algorithm with that value, over every other parameter, by the largest
//! mean score, a tie to the lowest configuration number.

use acrl_gpu_sweep::report::read::ConfigRow;
use acrl_gpu_sweep::report::select::{Axis, ConfigStats, sensitivity};
use acrl_reference::algorithm::Algorithm;

mod report_support;

use report_support::config_stats;

fn row(id: u64, algorithm: Algorithm, tau: f64, alpha_u: f64) -> ConfigRow {
    ConfigRow {
        id,
        algorithm,
        tau,
        alpha_v: Some(0.1),
        alpha_u,
        alpha_r: Some(0.001),
        alpha_w: None,
    }
}

/// Configuration `config`: three runs, each scoring `score`.
fn stats(config: usize, score: f64) -> ConfigStats {
    config_stats(config, &[score; 3])
}

#[test]
fn each_point_is_the_best_of_its_algorithm_at_that_value() {
    // AC and INAC share the grid; INAC scores higher everywhere, so a curve
    // that looked past its own algorithm, or past the axis value, would
    // pick an INAC or another value's configuration.
    let mut configs = Vec::new();
    let mut scores = Vec::new();
    for alg in [Algorithm::AC, Algorithm::INAC] {
        for tau in [1.0, 4.0] {
            for alpha_u in [0.01, 0.05, 0.1] {
                let id = configs.len();
                configs.push(row(id as u64, alg, tau, alpha_u));
                let base = if alg == Algorithm::INAC { 10.0 } else { 0.0 };
                // AC: best at α_u 0.05 for τ 1, 0.1 for τ 4; τ 4 better.
                let s = base + tau - (alpha_u - if tau == 1.0 { 0.05 } else { 0.1 }).abs();
                scores.push(s);
            }
        }
    }
    let st: Vec<ConfigStats> = scores
        .iter()
        .enumerate()
        .map(|(c, &s)| stats(c, s))
        .collect();
    // The definition: for each value v of the axis among AC's configurations,
    // the AC configuration with that value whose mean is largest.
    for axis in [Axis::Tau, Axis::AlphaU] {
        let curve = sensitivity(&configs, &st, Algorithm::AC, axis);
        let mut values: Vec<f64> = configs
            .iter()
            .filter(|c| c.algorithm == Algorithm::AC)
            .filter_map(|c| axis.value(c))
            .collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        assert_eq!(
            curve.iter().map(|p| p.value).collect::<Vec<_>>(),
            values,
            "{axis:?}"
        );
        for p in &curve {
            let mut best: Option<usize> = None;
            for (i, c) in configs.iter().enumerate() {
                let here = c.algorithm == Algorithm::AC && axis.value(c) == Some(p.value);
                if here && best.is_none_or(|b| scores[i] > scores[b]) {
                    best = Some(i);
                }
            }
            assert_eq!(Some(p.config), best, "{axis:?} = {}", p.value);
            assert!((p.perf.mean - scores[p.config]).abs() < 1e-12);
            assert_eq!(configs[p.config].algorithm, Algorithm::AC);
        }
    }
    // An axis AC does not use (α_w): no curve.
    assert!(sensitivity(&configs, &st, Algorithm::AC, Axis::AlphaW).is_empty());
    // Ties go to the lowest configuration number.
    let flat: Vec<ConfigStats> = (0..configs.len()).map(|c| stats(c, 1.0)).collect();
    let curve = sensitivity(&configs, &flat, Algorithm::INAC, Axis::Tau);
    assert_eq!(curve.iter().map(|p| p.config).collect::<Vec<_>>(), [6, 9]);
}
