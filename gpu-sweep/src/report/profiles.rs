//! Performance profiles (rliable: Agarwal, Schwarzer, Castro, Courville &
//! Bellemare, "Deep Reinforcement Learning at the Edge of the Statistical
//! Precipice", NeurIPS 2021): the fraction of runs whose score exceeds a
//! threshold x, as a function of x, with a pointwise stratified-bootstrap
//! interval.
//!
//! A report covers one task, so a profile is one algorithm's runs (of its
//! best configuration) and its bootstrap resamples draw that many runs
//! with replacement from them (one stratum; rliable resamples within each
//! task). At each threshold the interval is the [`LEVEL`] percentile
//! interval of the resampled fractions over [`RESAMPLES`] resamples,
//! quantiles interpolated linearly as NumPy's (and [`super::bootstrap::quantile`]).
//!
//! The draws are [`bootstrap::draw`]'s under the seed [`PROFILE_SEED`] and
//! the key the caller gives (the configuration's number): the same scores
//! and key always give the same band.

#[cfg(test)]
use super::bootstrap::quantile;
use super::bootstrap::{self, LEVEL, RESAMPLES};

/// The first key word of every profile draw (`"prf"` in ASCII).
pub const PROFILE_SEED: u32 = 0x0070_7266;

/// A performance profile: at each threshold, the fraction of runs whose
/// score is greater, and its bootstrap interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// The thresholds, in the scores' unit, as given.
    pub thresholds: Vec<f64>,
    /// The fraction of the runs with a score greater than each threshold.
    pub fraction: Vec<f64>,
    /// The interval's lower end at each threshold.
    pub lo: Vec<f64>,
    /// The interval's upper end at each threshold.
    pub hi: Vec<f64>,
}

/// How many of `sorted` (ascending) are greater than `t`.
fn above(sorted: &[f64], t: f64) -> usize {
    sorted.len() - sorted.partition_point(|&s| s <= t)
}

/// The `q`-quantile (linear interpolation between order statistics, as
/// [`quantile`] on the sorted values) of `total` values of which
/// `hist[k]` equal `k / n`.
fn hist_quantile(hist: &[u32], n: usize, total: u32, q: f64) -> f64 {
    // The value of order statistic `j` (0-based): the smallest k whose
    // cumulative count exceeds j.
    let order = |j: u32| -> f64 {
        let mut cum = 0u32;
        for (k, &c) in hist.iter().enumerate() {
            cum += c;
            if cum > j {
                return k as f64 / n as f64;
            }
        }
        1.0
    };
    let h = f64::from(total - 1) * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor(), h.ceil());
    let (vlo, vhi) = (order(lo as u32), order(hi as u32));
    vlo + (h - lo) * (vhi - vlo)
}

/// The performance profile of `scores` at `thresholds`, with its
/// bootstrap interval drawn from stream `key`; every fraction 0 (and no
/// interval) for an empty sample.
pub fn profile(scores: &[f64], thresholds: &[f64], key: u32) -> Profile {
    let n = scores.len();
    let mut sorted = scores.to_vec();
    sorted.sort_by(f64::total_cmp);
    let frac = |s: &[f64], t: f64| {
        if n == 0 {
            0.0
        } else {
            above(s, t) as f64 / n as f64
        }
    };
    let fraction: Vec<f64> = thresholds.iter().map(|&t| frac(&sorted, t)).collect();
    if n == 0 {
        return Profile {
            thresholds: thresholds.to_vec(),
            lo: fraction.clone(),
            hi: fraction.clone(),
            fraction,
        };
    }
    // hist[t][k]: resamples with k of their n runs above threshold t.
    let mut hist = vec![vec![0u32; n + 1]; thresholds.len()];
    let mut resample = Vec::with_capacity(n);
    for b in 0..RESAMPLES {
        resample.clear();
        for i in 0..n as u32 {
            resample.push(scores[bootstrap::draw(PROFILE_SEED, key, b, i, n)]);
        }
        resample.sort_by(f64::total_cmp);
        for (h, &t) in hist.iter_mut().zip(thresholds) {
            h[above(&resample, t)] += 1;
        }
    }
    let tail = (1.0 - LEVEL) / 2.0;
    Profile {
        thresholds: thresholds.to_vec(),
        fraction,
        lo: hist
            .iter()
            .map(|h| hist_quantile(h, n, RESAMPLES, tail))
            .collect(),
        hi: hist
            .iter()
            .map(|h| hist_quantile(h, n, RESAMPLES, 1.0 - tail))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fraction_counts_the_scores_strictly_above_each_threshold() {
        let p = profile(&[0.1, 0.5, 0.5, 0.9], &[0.0, 0.1, 0.5, 0.7, 1.0], 1);
        assert_eq!(p.fraction, vec![1.0, 0.75, 0.25, 0.25, 0.0]);
        for i in 0..5 {
            assert!(
                p.lo[i] <= p.fraction[i] && p.fraction[i] <= p.hi[i],
                "{p:?}"
            );
        }
        // Below every score and above every score, every resample agrees.
        assert_eq!((p.lo[0], p.hi[0]), (1.0, 1.0));
        assert_eq!((p.lo[4], p.hi[4]), (0.0, 0.0));
        assert_eq!(p, profile(&[0.1, 0.5, 0.5, 0.9], &p.thresholds, 1));
    }

    #[test]
    fn the_histogram_quantiles_are_numpys_on_the_values_themselves() {
        // 7 values of n = 4: 0, 0.25, 0.25, 0.5, 0.75, 0.75, 1.
        let hist = [1, 2, 1, 2, 1];
        let values = [0.0, 0.25, 0.25, 0.5, 0.75, 0.75, 1.0];
        for q in [0.0, 0.025, 0.1, 0.5, 0.6, 0.975, 1.0] {
            assert_eq!(
                hist_quantile(&hist, 4, 7, q),
                quantile(&values, q),
                "q = {q}"
            );
        }
    }

    #[test]
    fn the_band_is_the_percentile_interval_of_the_resampled_fractions() {
        // The same resamples drawn here one by one, their fractions sorted
        // and cut at the 2.5 % and 97.5 % quantiles.
        let n = 200u32;
        let scores: Vec<f64> = (0..n).map(|i| f64::from(i).sin()).collect();
        let ts = [-0.5, 0.2, 0.7];
        let p = profile(&scores, &ts, 7);
        for (k, &t) in ts.iter().enumerate() {
            let mut reps: Vec<f64> = (0..RESAMPLES)
                .map(|b| {
                    (0..n)
                        .filter(|&i| scores[bootstrap::draw(PROFILE_SEED, 7, b, i, n as usize)] > t)
                        .count() as f64
                        / f64::from(n)
                })
                .collect();
            reps.sort_by(f64::total_cmp);
            assert_eq!(p.lo[k], quantile(&reps, 0.025), "t = {t}");
            assert_eq!(p.hi[k], quantile(&reps, 0.975), "t = {t}");
        }
        assert!(p.lo[1] < p.fraction[1] && p.fraction[1] < p.hi[1], "{p:?}");
    }
}
