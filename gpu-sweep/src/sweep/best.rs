//! The best configuration of each algorithm, as the bottom of the paper's
//! Fig. 1 picks it: the largest mean over runs of the curve's mean (pendulum:
//! reward per step) or the smallest (mountain car: steps per episode), among
//! configurations none of whose runs diverged; on the robot, whose reward
//! also charges the current, the largest mean return per episode. Printed,
//! not written.

use std::fmt::Write as _;

use super::configs::{SweepConfig, config_and_run};
use super::record::InstanceRecord;
use super::spec::SweepSpec;
use crate::curve::Curve;
use crate::experiment::Task;
use crate::run_args::StepSize;

/// Lines `best AC: config 4 (…): mean 0.53 over 5 runs`, one per algorithm.
pub fn best_per_algorithm(
    spec: &SweepSpec,
    configs: &[SweepConfig],
    records: &[InstanceRecord],
) -> String {
    // (sum of curve means, runs, any diverged) per config.
    let mut acc = vec![(0.0f64, 0u32, false); configs.len()];
    for r in records {
        let (config, _) = config_and_run(spec, r.index);
        let a = &mut acc[config as usize];
        let mean = r.result().and_then(|res| match spec.task {
            Task::Robot(_) => (!res.episodes.is_empty()).then(|| {
                res.episodes.iter().map(|e| e.total_reward).sum::<f64>() / res.episodes.len() as f64
            }),
            _ => Curve::from_result(&res, spec.bin_steps).mean(),
        });
        match (mean, &r.diverged) {
            (Some(m), None) => {
                a.0 += m;
                a.1 += 1;
            }
            _ => a.2 = true,
        }
    }
    let better = |x: f64, y: f64| match spec.task {
        Task::Pendulum | Task::Robot(_) => x > y,
        Task::MountainCar => x < y,
    };
    let measure = match spec.task {
        Task::Robot(_) => "mean return per episode",
        _ => "mean",
    };
    let mut s = String::new();
    for &algorithm in &spec.algorithms {
        let best = configs
            .iter()
            .zip(&acc)
            .filter(|(c, a)| c.algorithm == algorithm && !a.2 && a.1 > 0)
            .map(|(c, a)| (c, a.0 / f64::from(a.1), a.1))
            .fold(None::<(&SweepConfig, f64, u32)>, |b, x| match b {
                Some(b) if !better(x.1, b.1) => Some(b),
                _ => Some(x),
            });
        match best {
            Some((c, mean, runs)) => {
                let _ = writeln!(
                    s,
                    "best {}: config {} ({}): {measure} {mean:.4} over {runs} runs",
                    algorithm.name(),
                    c.id,
                    describe(c)
                );
            }
            None => {
                let mine = || {
                    configs
                        .iter()
                        .zip(&acc)
                        .filter(|(c, _)| c.algorithm == algorithm)
                };
                let (diverged, total) = (mine().filter(|(_, a)| a.2).count(), mine().count());
                let why = if diverged == total {
                    format!("each of its {total} configurations has a diverged run")
                } else {
                    format!(
                        "{diverged} of its {total} configurations have a diverged run, \
                         the others are unfinished"
                    )
                };
                let _ = writeln!(
                    s,
                    "best {}: none ({why}; a configuration with a diverged run is not ranked)",
                    algorithm.name()
                );
            }
        }
    }
    s
}

/// `τ 4, α_v 0.1, α_u 0.005, α_r 0.001` (factors; unused axes left out).
fn describe(c: &SweepConfig) -> String {
    let mut parts = vec![format!("τ {}", c.decay.tau)];
    let mut push = |name: &str, s: Option<StepSize>| {
        if let Some(s) = s {
            parts.push(format!("{name} {}", s.factor));
        }
    };
    push("α_v", c.alpha_v);
    push("α_u", Some(c.alpha_u));
    push("α_r", c.alpha_r);
    push("α_w", c.alpha_w);
    parts.join(", ")
}
