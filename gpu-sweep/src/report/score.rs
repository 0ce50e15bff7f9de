//! Each run's performance, and the divergence rule.
//!
//! A run's **curve** has one point per planned curve point: the pendulum's
//! `length.steps / record.bin_steps` bins (mean reward per step of each bin)
//! or mountain car's `length.episodes` episodes (the return of each). Its
//! **score** is the mean of those points: the pendulum's average reward per
//! step over the whole run, mountain car's mean return per episode. Higher
//! is better on both tasks.
//!
//! **The divergence rule.** A run that diverged keeps the points it
//! completed before it diverged; every later point (the one it diverged in
//! included) is the task's worst possible value: −1 on the pendulum (the
//! reward is cos θ ≥ −1), −5,000 on mountain car (reward −1 per step,
//! episodes cut after 5,000 steps; on the robot, −51 per step times its
//! episode cut). So a diverged run is counted, never
//! dropped and never NaN, and it scores no better than it did before it
//! diverged followed by the worst the task allows. The same padded curve is
//! used for the score, the best-configuration choice, the learning curves
//! and every test.

use acrl_envs::mountain_car::PAPER_MAX_STEPS;

use std::path::Path;

use super::read::{InstanceRow, SweepResults};
use crate::cli_error::CliError;
use crate::experiment::{Length, RobotTask, RunResult, Task};
use crate::sweep::results::{CURVES_CSV, INSTANCES_CSV};

/// The worst possible bin mean on the pendulum (reward cos θ).
pub const PENDULUM_WORST: f64 = -1.0;

/// The worst possible episode return on mountain car (−1 per step, at most
/// 5,000 steps).
pub const MOUNTAIN_CAR_WORST: f64 = -(PAPER_MAX_STEPS as f64);

/// The worst possible episode return on the robot: −(1 + 0.5·i²) per step
/// with the measured current at most the sensor's range, times the episode
/// cut.
pub fn robot_worst(task: RobotTask) -> f64 {
    let range = acrl_envs::robot::CURRENT_SENSOR_RANGE;
    -(1.0 + 0.5 * range * range) * task.config().max_episode_steps as f64
}

/// How a task's runs are scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scoring {
    /// The task.
    pub task: Task,
    /// Curve points in a run that did not diverge.
    pub planned: usize,
    /// The value of every point after a divergence.
    pub worst: f64,
    /// Steps per curve point (pendulum), `None` for episodes.
    pub bin_steps: Option<u64>,
}

impl Scoring {
    /// What a curve point measures.
    pub fn point_name(&self) -> &'static str {
        match self.task {
            Task::Pendulum => "mean reward per step",
            Task::MountainCar | Task::Robot(_) => "return per episode",
        }
    }

    /// What a run's score measures.
    pub fn score_name(&self) -> &'static str {
        match self.task {
            Task::Pendulum => "average reward per step over the run",
            Task::MountainCar | Task::Robot(_) => "mean return per episode over the run",
        }
    }
}

/// The scoring of `results`' task. Mountain car needs `length.episodes`
/// (a run measured in steps has no fixed number of episodes to pad to).
pub fn scoring(results: &SweepResults) -> Result<Scoring, CliError> {
    let spec = &results.spec;
    let (planned, worst) = match (spec.task, spec.length, spec.bin_steps) {
        (Task::Pendulum, Length::Steps(steps), Some(bin)) if bin > 0 => {
            ((steps / bin) as usize, PENDULUM_WORST)
        }
        (Task::MountainCar, Length::Episodes(n), _) => (n as usize, MOUNTAIN_CAR_WORST),
        (Task::Robot(r), Length::Episodes(n), _) => (n as usize, robot_worst(r)),
        _ => {
            return Err(CliError::Usage(format!(
                "{}: `acrl report` needs a pendulum sweep measured in steps with \
                 `record.bin_steps`, or a mountain-car or robot sweep measured in `length.episodes`",
                results.dir.join("spec.toml").display()
            )));
        }
    };
    Ok(Scoring {
        task: spec.task,
        planned,
        worst,
        bin_steps: spec.bin_steps.filter(|_| spec.task == Task::Pendulum),
    })
}

/// One run, scored.
#[derive(Clone, Debug, PartialEq)]
pub struct RunScore {
    /// The run number.
    pub run: u32,
    /// Whether it diverged.
    pub diverged: bool,
    /// Points completed before it diverged (all of them if it did not).
    pub completed: usize,
    /// The curve, padded by the divergence rule to [`Scoring::planned`] points.
    pub curve: Vec<f64>,
    /// The mean of `curve`.
    pub score: f64,
}

/// Scores a curve: pads `points` (the completed points) with `worst` up to
/// `planned` and returns the padded curve and its mean.
pub fn pad_and_score(points: &[f64], planned: usize, worst: f64) -> (Vec<f64>, f64) {
    let mut curve: Vec<f64> = points.iter().copied().take(planned).collect();
    curve.resize(planned, worst);
    let score = if curve.is_empty() {
        worst
    } else {
        curve.iter().sum::<f64>() / curve.len() as f64
    };
    (curve, score)
}

/// Scores run `run` from its completed curve points: a run that did not
/// diverge must have every planned point, a diverged one at most that many
/// (else the error says how many it has and expects).
pub fn score_points(
    run: u32,
    diverged: bool,
    points: &[f64],
    scoring: &Scoring,
) -> Result<RunScore, String> {
    let bad = if diverged {
        points.len() > scoring.planned
    } else {
        points.len() != scoring.planned
    };
    if bad {
        return Err(format!(
            "has {} curve points, expected {}{}",
            points.len(),
            if diverged { "at most " } else { "" },
            scoring.planned
        ));
    }
    let (curve, score) = pad_and_score(points, scoring.planned, scoring.worst);
    Ok(RunScore {
        run,
        diverged,
        completed: points.len(),
        curve,
        score,
    })
}

/// [`score_points`] for an instance read from `curves_path`, which an
/// error names.
pub fn score_instance(
    inst: &InstanceRow,
    points: &[f64],
    scoring: &Scoring,
    curves_path: &Path,
) -> Result<RunScore, CliError> {
    score_points(inst.run, inst.diverged, points, scoring).map_err(|e| {
        CliError::Usage(format!(
            "{}: config {} run {} {e}",
            curves_path.display(),
            inst.config,
            inst.run
        ))
    })
}

/// A finished run's curve points, cut at the first non-finite one (as
/// `curves.csv` leaves a non-finite point empty and the reader stops
/// there): its reward bins when `binned`, else its episodes' returns.
pub fn result_points(result: &RunResult, binned: bool) -> Vec<f64> {
    let all: Vec<f64> = if binned {
        result.reward_bins.clone()
    } else {
        result.episodes.iter().map(|e| e.total_reward).collect()
    };
    let end = all.iter().position(|v| !v.is_finite()).unwrap_or(all.len());
    all[..end].to_vec()
}

/// Every run of every configuration, scored: `out[config]` holds its runs in
/// run order.
///
/// Errors (naming `instances.csv` or `curves.csv`): a configuration without
/// exactly `runs` runs, a run listed twice, a run that did not diverge but
/// has fewer or more points than planned, or a diverged run with more.
pub fn score_runs(
    results: &SweepResults,
    scoring: &Scoring,
) -> Result<Vec<Vec<RunScore>>, CliError> {
    let runs = results.spec.runs;
    let instances_path = results.dir.join(INSTANCES_CSV);
    let curves_path = results.dir.join(CURVES_CSV);
    let mut out: Vec<Vec<Option<RunScore>>> =
        vec![vec![None; runs as usize]; results.configs.len()];
    for inst in &results.instances {
        let slot = out
            .get_mut(inst.config as usize)
            .and_then(|c| c.get_mut(inst.run as usize))
            .ok_or_else(|| {
                CliError::Usage(format!(
                    "{}: config {} run {}: the spec has {runs} runs per configuration",
                    instances_path.display(),
                    inst.config,
                    inst.run
                ))
            })?;
        if slot.is_some() {
            return Err(CliError::Usage(format!(
                "{}: config {} run {} is listed twice",
                instances_path.display(),
                inst.config,
                inst.run
            )));
        }
        let points: &[f64] = results
            .curves
            .get(&(inst.config, inst.run))
            .map_or(&[], Vec::as_slice);
        *slot = Some(score_instance(inst, points, scoring, &curves_path)?);
    }
    out.into_iter()
        .enumerate()
        .map(|(config, runs)| {
            runs.into_iter()
                .enumerate()
                .map(|(run, r)| {
                    r.ok_or_else(|| {
                        CliError::Usage(format!(
                            "{}: config {config} run {run} is missing",
                            instances_path.display()
                        ))
                    })
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diverged_run_is_padded_with_the_worst_value() {
        let (curve, score) = pad_and_score(&[0.5, 0.3], 4, -1.0);
        assert_eq!(curve, vec![0.5, 0.3, -1.0, -1.0]);
        assert_eq!(score, (0.5 + 0.3 - 2.0) / 4.0);
        assert_eq!(pad_and_score(&[], 3, -5000.0).1, -5000.0);
    }
}
