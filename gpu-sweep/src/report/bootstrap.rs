//! Interquartile means with stratified-bootstrap confidence intervals, as
//! rliable does (Agarwal, Schwarzer, Castro, Courville & Bellemare, "Deep
//! Reinforcement Learning at the Edge of the Statistical Precipice",
//! NeurIPS 2021).
//!
//! - **IQM**: the mean of the middle 50 % of the runs' scores: sorted, with
//!   ⌊n/4⌋ cut from each end (`scipy.stats.trim_mean(x, 0.25)`, which
//!   rliable's `aggregate_iqm` calls). Unlike the mean it is not dragged
//!   by a few diverged runs; unlike the median it uses half the runs.
//! - **Stratified bootstrap**: each resample draws, within each stratum
//!   (rliable's strata are tasks; a report covers one task, so a
//!   configuration's runs are one stratum, and the two sides of a difference
//!   are two), as many runs as the stratum has, with replacement.
//! - **Interval**: the percentile interval of [`RESAMPLES`] resamples at
//!   [`LEVEL`], quantiles interpolated linearly between order statistics
//!   (NumPy's default).
//!
//! The resamples are deterministic: draw `i` of resample `b` for stream
//! `key` is Threefry-2x32 ([`acrl_reference::rng::threefry2x32`]) at counter
//! `[i, b]` under the key `[BOOTSTRAP_SEED, key]`, turned into an index by
//! rejection (no modulo bias). The same scores and key always give the same
//! interval, on every machine.

use acrl_reference::rng::threefry2x32;

/// Resamples per interval.
pub const RESAMPLES: u32 = 10_000;

/// The intervals' confidence level.
pub const LEVEL: f64 = 0.95;

/// The first key word of every bootstrap draw (`"iqm"` in ASCII).
pub const BOOTSTRAP_SEED: u32 = 0x0069_716d;

/// An interquartile mean with its bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// The statistic on the sample itself.
    pub point: f64,
    /// The interval's lower end.
    pub lo: f64,
    /// The interval's upper end.
    pub hi: f64,
}

/// The interquartile mean of `xs`: sorted, ⌊n/4⌋ values cut from each end,
/// the rest averaged; 0 for an empty sample.
pub fn iqm(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    iqm_sorted(&v)
}

fn iqm_sorted(v: &[f64]) -> f64 {
    let cut = v.len() / 4;
    let mid = &v[cut..v.len() - cut];
    if mid.is_empty() {
        0.0
    } else {
        mid.iter().sum::<f64>() / mid.len() as f64
    }
}

/// The `q`-quantile of sorted `v` (linear interpolation, NumPy's default).
pub fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// Deterministic uniform indices in `0..n` for one stream.
struct Draws {
    key: [u32; 2],
}

impl Draws {
    /// Index `i` of resample `b`, uniform in `0..n` (`n` ≥ 1).
    fn index(&self, b: u32, i: u32, n: usize) -> usize {
        let n = n as u64;
        // Largest multiple of n that fits in 2³²: draws at or above it are
        // rejected and redrawn from the next counter word.
        let zone = (1u64 << 32) - (1u64 << 32) % n;
        let mut word = 0u32;
        loop {
            let [w0, w1] =
                threefry2x32([i, b.wrapping_add(word.wrapping_mul(RESAMPLES))], self.key);
            for w in [w0, w1] {
                if u64::from(w) < zone {
                    return (u64::from(w) % n) as usize;
                }
            }
            word += 1;
        }
    }

    /// Resample `b` of `xs`: `xs.len()` draws with replacement, sorted.
    fn resample(&self, b: u32, xs: &[f64], offset: u32, out: &mut Vec<f64>) {
        out.clear();
        for i in 0..xs.len() as u32 {
            out.push(xs[self.index(b, offset + i, xs.len())]);
        }
        out.sort_by(f64::total_cmp);
    }
}

/// Draw `i` of resample `b` of the stream keyed `[seed, key]`: an index
/// uniform in `0..n` (`n` ≥ 1), by the same Threefry draws and rejection
/// as the IQM intervals' (which use `seed` = [`BOOTSTRAP_SEED`]). For
/// other bootstrap statistics, under their own `seed`.
pub fn draw(seed: u32, key: u32, b: u32, i: u32, n: usize) -> usize {
    Draws { key: [seed, key] }.index(b, i, n)
}

fn interval(point: f64, reps: Vec<f64>) -> Interval {
    interval_at(point, reps, LEVEL)
}

/// The two-sided percentile interval at `level` of the resampled `reps`.
fn interval_at(point: f64, mut reps: Vec<f64>, level: f64) -> Interval {
    reps.sort_by(f64::total_cmp);
    let tail = (1.0 - level) / 2.0;
    Interval {
        point,
        lo: quantile(&reps, tail),
        hi: quantile(&reps, 1.0 - tail),
    }
}

/// The IQM of `xs` with its percentile interval over [`RESAMPLES`]
/// bootstrap resamples of stream `key`; `None` for an empty sample.
pub fn iqm_interval(xs: &[f64], key: u32) -> Option<Interval> {
    if xs.is_empty() {
        return None;
    }
    Some(interval(iqm(xs), iqm_replicates(xs, key)))
}

/// The [`RESAMPLES`] bootstrap IQMs behind [`iqm_interval`], in resample
/// order: resample `b` takes `xs[draw(BOOTSTRAP_SEED, key, b, i, n)]` for
/// `i` in `0..n`.
pub fn iqm_replicates(xs: &[f64], key: u32) -> Vec<f64> {
    let draws = Draws {
        key: [BOOTSTRAP_SEED, key],
    };
    let mut buf = Vec::with_capacity(xs.len());
    (0..RESAMPLES)
        .map(|b| {
            draws.resample(b, xs, 0, &mut buf);
            iqm_sorted(&buf)
        })
        .collect()
}

/// IQM(`x`) − IQM(`y`) with its stratified-bootstrap interval (each side
/// resampled within itself, one stream `key` for both, the sides' draws at
/// disjoint counters); `None` when a side is empty.
pub fn iqm_difference(x: &[f64], y: &[f64], key: u32) -> Option<Interval> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let draws = Draws {
        key: [BOOTSTRAP_SEED, key],
    };
    let (mut bx, mut by) = (Vec::new(), Vec::new());
    let reps = (0..RESAMPLES)
        .map(|b| {
            draws.resample(b, x, 0, &mut bx);
            draws.resample(b, y, x.len() as u32, &mut by);
            iqm_sorted(&bx) - iqm_sorted(&by)
        })
        .collect();
    Some(interval(iqm(x) - iqm(y), reps))
}

/// The probability of improvement P(X > Y) of rliable (Agarwal et al.
/// 2021, Section 4.3): the fraction of pairs (xᵢ, yⱼ), over every run of
/// each side, in which xᵢ > yⱼ, ties counting one half (the Mann–Whitney U
/// statistic over n·m); `None` when a side is empty.
pub fn probability_of_improvement(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let mut wins = 0.0;
    for a in x {
        for b in y {
            wins += match a.total_cmp(b) {
                std::cmp::Ordering::Greater => 1.0,
                std::cmp::Ordering::Equal => 0.5,
                std::cmp::Ordering::Less => 0.0,
            };
        }
    }
    Some(wins / (x.len() * y.len()) as f64)
}

/// A statistic of two paired samples.
pub type PairedStatistic = fn(&[f64], &[f64]) -> f64;

/// IQM(x) − IQM(y).
pub fn iqm_gap(x: &[f64], y: &[f64]) -> f64 {
    iqm(x) - iqm(y)
}

/// `stat(x, y)` with its two-sided percentile interval at `level` over a
/// **paired** bootstrap: `x[r]` and `y[r]` are run `r` of two
/// configurations under common random numbers (the same seed and run
/// number, hence the same draws), so each of the [`RESAMPLES`] resamples
/// draws `n` run numbers with replacement and takes both sides' scores at
/// them, keeping whatever correlation the shared draws induce. `None`
/// unless both sides have the same, non-zero number of runs.
pub fn paired_interval(
    x: &[f64],
    y: &[f64],
    key: u32,
    level: f64,
    stat: PairedStatistic,
) -> Option<Interval> {
    if x.is_empty() || x.len() != y.len() {
        return None;
    }
    let draws = Draws {
        key: [BOOTSTRAP_SEED, key],
    };
    let n = x.len();
    let (mut bx, mut by) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let reps = (0..RESAMPLES)
        .map(|b| {
            bx.clear();
            by.clear();
            for i in 0..n as u32 {
                let r = draws.index(b, i, n);
                bx.push(x[r]);
                by.push(y[r]);
            }
            stat(&bx, &by)
        })
        .collect();
    Some(interval_at(stat(x, y), reps, level))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iqm_cuts_a_quarter_from_each_end_as_scipy_trim_mean_does() {
        // n = 8: cut 2 from each end, mean of 3, 4, 5, 6.
        assert_eq!(iqm(&[8.0, 1.0, 7.0, 2.0, 6.0, 3.0, 5.0, 4.0]), 4.5);
        // n = 5: ⌊5/4⌋ = 1 cut from each end: mean of 2, 3, 4.
        assert_eq!(iqm(&[5.0, 1.0, 4.0, 2.0, 3.0]), 3.0);
        // n = 3: nothing cut.
        assert_eq!(iqm(&[1.0, 2.0, 6.0]), 3.0);
        // A diverged run at the worst value does not drag it.
        assert_eq!(iqm(&[0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, -1.0]), 0.3);
    }

    #[test]
    fn quantiles_interpolate_as_numpy_does() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert_eq!(quantile(&v, 0.025), 1.075);
        assert_eq!(quantile(&v, 1.0), 4.0);
    }

    #[test]
    fn intervals_are_reproducible_and_cover_the_point() {
        let xs: Vec<f64> = (0..30).map(|i| (f64::from(i) * 0.37).sin()).collect();
        let a = iqm_interval(&xs, 3).unwrap();
        assert_eq!(a, iqm_interval(&xs, 3).unwrap());
        assert!(a.lo <= a.point && a.point <= a.hi, "{a:?}");
        assert!(a.lo < a.hi);
        assert_ne!(
            a,
            iqm_interval(&xs, 4).unwrap(),
            "another stream, other draws"
        );
        // Indices are uniform: every index drawn about equally often.
        let d = Draws { key: [1, 2] };
        let mut counts = [0u32; 3];
        for b in 0..3000 {
            counts[d.index(b, 0, 3)] += 1;
        }
        assert!(
            counts.iter().all(|&c| (900..1100).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn a_difference_far_from_zero_has_an_interval_that_excludes_zero() {
        let x: Vec<f64> = (0..20).map(|i| 1.0 + f64::from(i) * 0.01).collect();
        let y: Vec<f64> = (0..20).map(|i| f64::from(i) * 0.01).collect();
        let d = iqm_difference(&x, &y, 0).unwrap();
        assert!((d.point - 1.0).abs() < 1e-12);
        assert!(d.lo > 0.5 && d.hi < 1.5, "{d:?}");
        let same = iqm_difference(&y, &y, 0).unwrap();
        assert!(same.lo < 0.0 && same.hi > 0.0, "{same:?}");
    }
}
