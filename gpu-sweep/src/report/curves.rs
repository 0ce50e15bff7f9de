//! Learning curves over runs, smoothed as the paper's Fig. 1: each mountain
//! car point is the mean of the previous 10 episodes (fewer at the start),
//! each pendulum point the mean reward over 10,000 steps (recorded bins are
//! merged into 10,000-step bins when their size divides 10,000; other bin
//! sizes are drawn as recorded). The band is ± one standard error over runs
//! at each point; diverged runs enter with their padded curves
//! ([`super::score`]).

use super::score::{RunScore, Scoring};
use super::stats::mean_se;
use crate::curve::{EPISODE_WINDOW, smoothed};

/// The paper's pendulum smoothing, in steps.
pub const PENDULUM_SMOOTHING_STEPS: u64 = 10_000;

/// A learning curve with its standard-error band.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// x of each point: the episode number, or the time step at the bin's end.
    pub x: Vec<f64>,
    /// The mean over runs.
    pub mean: Vec<f64>,
    /// The standard error over runs.
    pub se: Vec<f64>,
}

/// One run's curve smoothed as the paper does, with its x values.
pub fn smooth_run(curve: &[f64], scoring: &Scoring) -> (Vec<f64>, Vec<f64>) {
    match scoring.bin_steps {
        None => {
            let y = smoothed(curve, EPISODE_WINDOW);
            let x = (1..=y.len()).map(|i| i as f64).collect();
            (x, y)
        }
        Some(bin) => {
            let k = if bin > 0 && PENDULUM_SMOOTHING_STEPS.is_multiple_of(bin) {
                (PENDULUM_SMOOTHING_STEPS / bin) as usize
            } else {
                1
            };
            let y: Vec<f64> = curve
                .chunks(k)
                .filter(|c| c.len() == k)
                .map(|c| c.iter().sum::<f64>() / k as f64)
                .collect();
            let x = (1..=y.len())
                .map(|i| (i as u64 * k as u64 * bin) as f64)
                .collect();
            (x, y)
        }
    }
}

/// The mean and standard error over `runs` of their smoothed curves.
pub fn band(runs: &[RunScore], scoring: &Scoring) -> Band {
    let smoothed: Vec<(Vec<f64>, Vec<f64>)> =
        runs.iter().map(|r| smooth_run(&r.curve, scoring)).collect();
    let x = smoothed.first().map(|s| s.0.clone()).unwrap_or_default();
    let mut mean = Vec::with_capacity(x.len());
    let mut se = Vec::with_capacity(x.len());
    for i in 0..x.len() {
        let column: Vec<f64> = smoothed
            .iter()
            .filter_map(|s| s.1.get(i).copied())
            .collect();
        let m = mean_se(&column);
        mean.push(m.mean);
        se.push(m.se);
    }
    Band { x, mean, se }
}
