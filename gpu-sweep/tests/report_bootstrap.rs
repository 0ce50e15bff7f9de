//! The IQM intervals' endpoints against an independent computation: the
//! resamples redrawn one by one from the public draws, their interquartile
//! means taken by a textbook trimmed mean, and the 2.5 % and 97.5 %
//! percentiles by sorting and NumPy's linear interpolation, written out
//! here. A wrong endpoint (an off-by-one in the sorted replicates, a wrong
//! tail) moves at least one of them.

use acrl_gpu_sweep::report::bootstrap::{
    BOOTSTRAP_SEED, LEVEL, RESAMPLES, draw, iqm_interval, iqm_replicates,
};

/// scipy.stats.trim_mean(x, 0.25): sort, cut ⌊n/4⌋ from each end, average.
fn trim_mean(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let cut = v.len() / 4;
    let mid = &v[cut..v.len() - cut];
    mid.iter().sum::<f64>() / mid.len() as f64
}

/// numpy.percentile(v, 100·q) with the default linear method.
fn numpy_quantile(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let h = (v.len() - 1) as f64 * q;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    if lo + 1 < v.len() {
        v[lo] + frac * (v[lo + 1] - v[lo])
    } else {
        v[lo]
    }
}

#[test]
fn iqm_interval_endpoints_are_the_percentiles_of_the_redrawn_resamples() {
    // Scores with a long tail, as with diverged runs.
    let xs: Vec<f64> = (0..30)
        .map(|i| {
            let i = f64::from(i);
            if i < 27.0 {
                0.3 + 0.01 * (i * 1.7).sin()
            } else {
                -1.0 + 0.1 * i / 30.0
            }
        })
        .collect();
    for key in [0u32, 7, 0x8000_0003] {
        let n = xs.len();
        let redrawn: Vec<f64> = (0..RESAMPLES)
            .map(|b| {
                let r: Vec<f64> = (0..n as u32)
                    .map(|i| xs[draw(BOOTSTRAP_SEED, key, b, i, n)])
                    .collect();
                trim_mean(&r)
            })
            .collect();
        let reps = iqm_replicates(&xs, key);
        assert_eq!(reps.len(), RESAMPLES as usize);
        for (b, (a, w)) in reps.iter().zip(&redrawn).enumerate() {
            assert!((a - w).abs() < 1e-12, "resample {b}: {a} vs {w}");
        }
        let tail = (1.0 - LEVEL) / 2.0;
        let i = iqm_interval(&xs, key).unwrap();
        assert!((i.point - trim_mean(&xs)).abs() < 1e-12);
        let (lo, hi) = (
            numpy_quantile(&redrawn, tail),
            numpy_quantile(&redrawn, 1.0 - tail),
        );
        assert!((i.lo - lo).abs() < 1e-12, "key {key}: lo {} vs {lo}", i.lo);
        assert!((i.hi - hi).abs() < 1e-12, "key {key}: hi {} vs {hi}", i.hi);
        assert!(i.lo < i.hi, "a spread sample has a proper interval");
    }
}
