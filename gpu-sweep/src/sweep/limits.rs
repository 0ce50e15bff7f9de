//! What a sweep may ask for, checked before anything is written: a spec that
//! passes these runs within memory that a laptop or a cluster node has, and
//! a spec that does not is refused (exit status 2) with the limit and why.
//!
//! Every configuration is enumerated and checked in memory before a sweep
//! starts ([`MAX_CONFIGS`]); every finished instance stays in memory until
//! the final files are written from it, and `acrl merge` holds the whole
//! sweep ([`MAX_RESULTS_BYTES`], estimated per instance and per curve
//! point); a run's curve is kept and written whole ([`MAX_POINTS_PER_RUN`],
//! which bounds `acrl run` too).
//! `--threads` is bounded by [`max_threads`]: each CPU instance is
//! compute-bound, so threads beyond the cores only slow a sweep down.

use super::configs;
use super::spec::SweepSpec;
use crate::cli_error::CliError;
use crate::experiment::{Length, Recording, Task};

/// The most configurations a spec may have.
pub const MAX_CONFIGS: u64 = 1_000_000;
/// The most curve points (reward bins plus episodes) one run may record.
pub const MAX_POINTS_PER_RUN: u64 = 1_000_000;
/// The most memory a sweep's results may need, by [`results_bytes`].
pub const MAX_RESULTS_BYTES: u64 = 8 << 30;
/// Memory per finished instance besides its curve: the record, its share of
/// the map holding it, the run's spec while queued, and its journal line
/// while `acrl merge` writes it (measured sizes, rounded up).
const BYTES_PER_INSTANCE: u64 = 512;
/// Memory per curve point: the value in the record and its text in the
/// merged journal.
const BYTES_PER_POINT: u64 = 48;
/// The fewest steps a mountain-car episode can take: from p = −0.5 to the
/// goal p ≥ 0.6 at no more than 0.07 per step.
const MOUNTAIN_CAR_FASTEST_EPISODE: u64 = 16;

/// The most `--threads` accepts: four per core this process may use.
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The most curve points one run of `spec` can record: one bin per
/// `bin_steps` steps, and one point per episode.
pub fn points_per_run(spec: &SweepSpec) -> u64 {
    let bin = spec.bin_steps.unwrap_or(Recording::default().bin_steps);
    curve_points(spec.task, spec.length, bin, None)
}

/// The most curve points one run of `task` for `length` can record: one bin
/// per `bin_steps` steps (at least 1), and one point per episode, the
/// pendulum's being `pendulum_episode_steps` long when given
/// ([`crate::experiment::RunOptions`], `acrl run --episode-steps`) and
/// absent otherwise. Both `acrl sweep` ([`points_per_run`]) and `acrl run`
/// are held to [`MAX_POINTS_PER_RUN`] by it.
pub fn curve_points(
    task: Task,
    length: Length,
    bin_steps: u64,
    pendulum_episode_steps: Option<u64>,
) -> u64 {
    let longest = task.longest_episode().unwrap_or(0);
    let fastest = match task {
        Task::Pendulum => pendulum_episode_steps.unwrap_or(0),
        Task::MountainCar => MOUNTAIN_CAR_FASTEST_EPISODE,
        Task::Robot(_) => 1,
    };
    let (steps, episodes) = match length {
        Length::Steps(n) => match (task, n.checked_div(fastest)) {
            // The episodic pendulum's episodes are exactly that long.
            (Task::Pendulum, Some(e)) => (n, e),
            (_, e) => (n, e.map_or(0, |e| e + 1)),
        },
        Length::Episodes(n) => (n.saturating_mul(longest), n),
    };
    (steps / bin_steps.max(1)).saturating_add(episodes)
}

/// The memory `spec`'s results need, estimated.
pub fn results_bytes(spec: &SweepSpec) -> u64 {
    let per_instance =
        BYTES_PER_INSTANCE.saturating_add(points_per_run(spec).saturating_mul(BYTES_PER_POINT));
    configs::count(spec)
        .saturating_mul(u64::from(spec.runs))
        .saturating_mul(per_instance)
}

/// Refuses `spec` if it asks for more than the limits allow.
pub fn check(spec: &SweepSpec) -> Result<(), CliError> {
    let configs = configs::count(spec);
    if configs > MAX_CONFIGS {
        let key = [
            "grid.tau",
            "grid.lambda",
            "grid.alpha_v",
            "grid.alpha_u",
            "grid.alpha_r",
            "grid.alpha_w",
        ]
        .into_iter()
        .filter(|k| spec.lines.contains_key(*k))
        .min_by_key(|k| spec.lines[*k])
        .unwrap_or("grid");
        return Err(spec.error_at_key(
            key,
            format!(
                "the grid has {configs} configurations; at most {MAX_CONFIGS} (each is built and \
                 checked in memory before the sweep starts): use fewer values per axis"
            ),
        ));
    }
    let points = points_per_run(spec);
    if points > MAX_POINTS_PER_RUN {
        let key = match spec.length {
            Length::Steps(_) if spec.lines.contains_key("record.bin_steps") => "record.bin_steps",
            Length::Steps(_) => "length.steps",
            Length::Episodes(_) => "length.episodes",
        };
        return Err(spec.error_at_key(
            key,
            format!(
                "a run would record up to {points} curve points (one per reward bin and per \
                 episode); at most {MAX_POINTS_PER_RUN} (a run's curve is kept in memory and \
                 written whole): use a larger `record.bin_steps` or shorter runs"
            ),
        ));
    }
    let bytes = results_bytes(spec);
    if bytes > MAX_RESULTS_BYTES {
        let instances = configs.saturating_mul(u64::from(spec.runs));
        return Err(spec.error_at_key(
            "runs",
            format!(
                "{configs} configurations × {} runs = {instances} instances, whose results \
                 need about {} GiB of memory; at most {} GiB (the final files are written from \
                 memory, and `acrl merge` holds the whole sweep): use fewer runs or \
                 configurations, or coarser curves",
                spec.runs,
                bytes.div_ceil(1 << 30),
                MAX_RESULTS_BYTES >> 30
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_points_count_bins_and_episodes() {
        let steps = Length::Steps(1_000_000);
        assert_eq!(curve_points(Task::Pendulum, steps, 1, None), 1_000_000);
        assert_eq!(curve_points(Task::Pendulum, steps, 0, None), 1_000_000);
        // The episodic pendulum: 1000 episodes of exactly 1000 steps.
        assert_eq!(
            curve_points(Task::Pendulum, steps, 10_000, Some(1000)),
            1100
        );
        // Mountain car: an episode takes at least 16 steps (and one may be cut short).
        assert_eq!(
            curve_points(Task::MountainCar, Length::Steps(160), 10_000, None),
            11
        );
        assert_eq!(
            curve_points(Task::MountainCar, Length::Episodes(2), 10_000, None),
            3
        );
    }
}
