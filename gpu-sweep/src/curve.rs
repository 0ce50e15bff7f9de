//! A run's learning curve and its CSV form.
//!
//! Mountain car: one point per completed episode (steps to the goal, the
//! paper's Fig. 1); pendulum: one point per bin of steps (mean reward per step).
//! CSV floats use Rust's `{}` for f64, which round-trips exactly.

use std::fmt::Write as _;

use crate::experiment::{Episode, RunResult};

/// The paper's smoothing for mountain car: each point is the mean of the
/// previous 10 episodes.
pub const EPISODE_WINDOW: usize = 10;

/// A learning curve.
#[derive(Clone, Debug, PartialEq)]
pub enum Curve {
    /// One entry per completed episode.
    Episodes(Vec<Episode>),
    /// Mean reward per step over consecutive bins of `bin_steps` steps.
    Bins {
        /// Steps per bin.
        bin_steps: u64,
        /// Mean reward of each completed bin.
        means: Vec<f64>,
    },
}

impl Curve {
    /// The curve of `result`: per bin when `bin_steps` is given, else per episode.
    pub fn from_result(result: &RunResult, bin_steps: Option<u64>) -> Self {
        match bin_steps {
            Some(bin_steps) => Self::Bins {
                bin_steps,
                means: result.reward_bins.clone(),
            },
            None => Self::Episodes(result.episodes.clone()),
        }
    }

    /// What a point measures, for captions and run.json.
    pub fn quantity(&self) -> &'static str {
        match self {
            Self::Episodes(_) => "steps per episode",
            Self::Bins { .. } => "mean reward per step",
        }
    }

    /// The plotted values: steps per episode, or each bin's mean reward.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Self::Episodes(e) => e.iter().map(|e| e.steps as f64).collect(),
            Self::Bins { means, .. } => means.clone(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        match self {
            Self::Episodes(e) => e.len(),
            Self::Bins { means, .. } => means.len(),
        }
    }

    /// Whether the curve has no point (the run stopped before the first
    /// episode or bin was complete).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The mean of [`Curve::values`]; `None` when empty.
    pub fn mean(&self) -> Option<f64> {
        let v = self.values();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }

    /// The curve's last point as the paper plots it: the last bin, or the
    /// mean of the last [`EPISODE_WINDOW`] episodes. `None` when empty.
    pub fn final_value(&self) -> Option<f64> {
        match self {
            Self::Episodes(_) => smoothed(&self.values(), EPISODE_WINDOW).last().copied(),
            Self::Bins { means, .. } => means.last().copied(),
        }
    }

    /// The CSV text, header first: `episode,total_reward,steps,reached_terminal`
    /// (episodes counted from 1) or `bin,end_step,mean_reward` (bins from 1).
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        match self {
            Self::Episodes(episodes) => {
                s.push_str("episode,total_reward,steps,reached_terminal\n");
                for (i, e) in episodes.iter().enumerate() {
                    let _ = writeln!(
                        s,
                        "{},{},{},{}",
                        i + 1,
                        e.total_reward,
                        e.steps,
                        e.reached_terminal
                    );
                }
            }
            Self::Bins { bin_steps, means } => {
                s.push_str("bin,end_step,mean_reward\n");
                for (i, m) in means.iter().enumerate() {
                    let _ = writeln!(s, "{},{},{}", i + 1, (i as u64 + 1) * bin_steps, m);
                }
            }
        }
        s
    }
}

/// Trailing means: point i is the mean of `values[i+1−window ..= i]` (fewer at
/// the start).
pub fn smoothed(values: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    (0..values.len())
        .map(|i| {
            let w = &values[(i + 1).saturating_sub(window)..=i];
            w.iter().sum::<f64>() / w.len() as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_means() {
        let s = smoothed(&[1.0, 2.0, 3.0, 4.0], 2);
        assert_eq!(s, vec![1.0, 1.5, 2.5, 3.5]);
    }

    #[test]
    fn csv_rows() {
        let c = Curve::Bins {
            bin_steps: 10,
            means: vec![0.5, -0.25],
        };
        assert_eq!(
            c.to_csv(),
            "bin,end_step,mean_reward\n1,10,0.5\n2,20,-0.25\n"
        );
        let e = Episode {
            total_reward: -120.0,
            steps: 120,
            reached_terminal: true,
        };
        let c = Curve::Episodes(vec![e]);
        assert_eq!(
            c.to_csv(),
            "episode,total_reward,steps,reached_terminal\n1,-120,120,true\n"
        );
        assert_eq!(c.final_value(), Some(120.0));
    }
}
