//! The robot task's limits, shared by `acrl robot`'s flags and a sweep
//! spec's `[robot]` table and `length.episodes`, so that both accept the same
//! values and refuse the others in the same words. Each check returns the
//! reason; the caller names the flag or the key.
//!
//! Values are taken as `i128` so that the command line's unsigned flags and
//! the spec's signed TOML integers go through one check unchanged.

use acrl_envs::robot::{Contact, RobotConfig};

use crate::experiment::RobotTask;

/// The most episode records one `acrl robot` command keeps: every episode of
/// every run is held in memory until the end (about 64 bytes each) and
/// written to `episodes.csv` (about 100 bytes a line), so this bounds both
/// at about 1 GB; the paper's experiments need 9,600.
pub const MAX_EPISODE_RECORDS: u64 = 10_000_000;

/// A control cycle, ms: 1..=[`RobotTask::MAX_CYCLE_MS`].
pub fn cycle_ms(ms: i128) -> Result<u32, String> {
    let max = RobotTask::MAX_CYCLE_MS;
    if (1..=i128::from(max)).contains(&ms) {
        Ok(ms as u32)
    } else {
        Err(format!("must be in 1..={max}, got {ms}"))
    }
}

/// Episodes suspended before the robot is put on the ground: at least 1
/// (a robot on the ground from the start is the ground contact mode).
pub fn ground_after(n: i128) -> Result<u64, String> {
    u64::try_from(n)
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| format!("must be at least 1 episode, got {n}"))
}

/// The most episodes a run at `cycle_ms` (valid) may ask for: the
/// generator's step key is 32 bits, and an episode runs up to
/// [`RobotConfig::max_episode_steps`] steps.
pub fn max_episodes(cycle_ms: u32) -> u64 {
    u64::from(u32::MAX) / longest_episode(cycle_ms)
}

/// Steps of the longest episode at `cycle_ms`.
fn longest_episode(cycle_ms: u32) -> u64 {
    RobotConfig::new(cycle_ms, Contact::Ground)
        .max_episode_steps
        .max(1)
}

/// Episodes per run at `cycle_ms` (valid): 1..=[`max_episodes`].
pub fn episodes(n: i128, cycle_ms: u32) -> Result<u64, String> {
    let max = max_episodes(cycle_ms);
    match u64::try_from(n) {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        _ => Err(format!(
            "must be in 1..={max} at a {cycle_ms} ms cycle (the generator's step key is 32 bits \
             and an episode runs up to {} steps), got {n}",
            longest_episode(cycle_ms)
        )),
    }
}

/// Runs of `episodes` episodes each, in `groups` groups (cycle times): at
/// least 1, and at most [`MAX_EPISODE_RECORDS`] episode records in all.
pub fn runs(runs: u64, episodes: u64, groups: usize) -> Result<u32, String> {
    let records = u128::from(runs) * u128::from(episodes) * groups as u128;
    if runs == 0 {
        return Err("must be at least 1".into());
    }
    if records > u128::from(MAX_EPISODE_RECORDS) {
        return Err(format!(
            "runs × episodes × cycle times must be at most {MAX_EPISODE_RECORDS} (each episode's \
             record is kept in memory and written to episodes.csv), got {runs} × {episodes} × \
             {groups}"
        ));
    }
    u32::try_from(runs).map_err(|_| format!("must be at most {}, got {runs}", u32::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_limits_are_the_sweeps() {
        assert_eq!(cycle_ms(1), Ok(1));
        assert_eq!(cycle_ms(1000), Ok(1000));
        assert!(cycle_ms(0).is_err());
        assert!(
            cycle_ms(1001)
                .unwrap_err()
                .starts_with("must be in 1..=1000")
        );
    }

    #[test]
    fn episodes_are_bounded_by_the_step_key() {
        // 20 s episodes: 2,000 steps at 10 ms.
        assert_eq!(max_episodes(10), u64::from(u32::MAX) / 2000);
        assert!(
            episodes(99_999_999_999, 10)
                .unwrap_err()
                .contains("32 bits")
        );
        assert!(episodes(0, 10).is_err());
        assert!(ground_after(0).is_err());
        assert_eq!(ground_after(200), Ok(200));
    }

    #[test]
    fn runs_are_bounded_by_the_records_kept() {
        assert_eq!(runs(6, 800, 2), Ok(6));
        assert!(runs(0, 800, 1).is_err());
        assert!(runs(4_000_000_000, 800, 1).unwrap_err().contains("at most"));
    }
}
