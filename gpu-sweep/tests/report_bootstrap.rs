//! The IQM intervals' endpoints against an independent computation: the
//! resamples redrawn one by one from the public draws, their interquartile
//! means taken by a textbook trimmed mean, and the 2.5 % and 97.5 %
//! percentiles by sorting and NumPy's linear interpolation, written out
//! here. A wrong endpoint (an off-by-one in the sorted replicates, a wrong
//! tail) moves at least one of them. Also: each draw against the module's
//! rejection rule written out, the probability of improvement against the
//! Mann–Whitney U from ranks, and the cases with no interval.

use acrl_gpu_sweep::report::bootstrap::{
    BOOTSTRAP_SEED, LEVEL, RESAMPLES, draw, iqm_difference, iqm_gap, iqm_interval, iqm_replicates,
    paired_interval, probability_of_improvement,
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

/// The module's rule for one draw, written out from its docs: Threefry-2x32
/// at counter `[i, b + word·RESAMPLES]` under key `[seed, key]` for word =
/// 0, 1, …; each output word in turn, the first below the largest multiple
/// of n that fits in 2³² (here n·⌊2³²/n⌋, not by a remainder) taken
/// modulo n.
fn draw_by_rule(seed: u32, key: u32, b: u32, i: u32, n: usize) -> usize {
    let n = n as u64;
    let zone = n * ((1u64 << 32) / n);
    for word in 0u32.. {
        let ctr = [i, b.wrapping_add(word.wrapping_mul(RESAMPLES))];
        for w in acrl_reference::rng::threefry2x32(ctr, [seed, key]) {
            if u64::from(w) < zone {
                return (u64::from(w) % n) as usize;
            }
        }
    }
    unreachable!()
}

/// The rejection step of the draws: with n = 3·2³⁰ a quarter of the output
/// words lie at or above 3·2³⁰ and must be redrawn (taking them modulo n
/// would favour the lowest quarter of the indices). Every draw equals the
/// rule's, so about a quarter of these cases exercise a rejection; and
/// for n = 2³¹ + 1 (rejecting nearly half) and small n as well.
#[test]
fn draws_reject_the_words_above_the_largest_multiple_of_n() {
    for n in [1usize, 2, 3, 10, 3 << 30, (1 << 31) + 1, u32::MAX as usize] {
        let mut rejected = 0;
        for b in [0u32, 1, 9_999] {
            for i in 0..200u32 {
                let got = draw(BOOTSTRAP_SEED, 5, b, i, n);
                assert!(got < n, "n {n}: draw {got} out of range");
                assert_eq!(
                    got,
                    draw_by_rule(BOOTSTRAP_SEED, 5, b, i, n),
                    "n {n}, b {b}, i {i}"
                );
                let [w0, _] = acrl_reference::rng::threefry2x32([i, b], [BOOTSTRAP_SEED, 5]);
                rejected += usize::from(u64::from(w0) >= n as u64 * ((1u64 << 32) / n as u64));
            }
        }
        if n == 3 << 30 {
            // 600 first words, each rejected with probability ¼: 150 ± 11.
            assert!(
                (100..200).contains(&rejected),
                "n {n}: {rejected} of 600 first words rejected"
            );
        }
    }
}

/// The Mann–Whitney U statistic of x over y from the ranks of the pooled
/// sample (ties given their mean rank): U = R_x − nₓ(nₓ + 1)/2, the count
/// of pairs with x above y, ties one half.
fn mann_whitney_u(x: &[f64], y: &[f64]) -> f64 {
    let mut pooled: Vec<(f64, bool)> = x
        .iter()
        .map(|&v| (v, true))
        .chain(y.iter().map(|&v| (v, false)))
        .collect();
    pooled.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let mut rank_sum = 0.0;
    let mut i = 0;
    while i < pooled.len() {
        let mut j = i;
        while j < pooled.len() && pooled[j].0 == pooled[i].0 {
            j += 1;
        }
        // Ranks i + 1 ..= j share their mean.
        let mean_rank = (i + 1 + j) as f64 / 2.0;
        rank_sum += mean_rank * pooled[i..j].iter().filter(|p| p.1).count() as f64;
        i = j;
    }
    let n = x.len() as f64;
    rank_sum - n * (n + 1.0) / 2.0
}

#[test]
fn probability_of_improvement_is_mann_whitneys_u_over_the_pairs() {
    let cases: [(&[f64], &[f64]); 5] = [
        (&[1.0, 2.0, 3.0], &[2.0, 2.0]),
        (&[3.0, 4.0], &[1.0, 5.0, 3.0]),
        (&[0.5; 4], &[0.5; 3]),
        (&[-1.0, 7.0, 7.0, 2.5, 0.0], &[7.0, 0.0, -3.0]),
        (&[10.0], &[1.0, 2.0, 3.0, 4.0]),
    ];
    for (x, y) in cases {
        let want = mann_whitney_u(x, y) / (x.len() * y.len()) as f64;
        let got = probability_of_improvement(x, y).unwrap();
        assert!(
            (got - want).abs() < 1e-15,
            "{x:?} over {y:?}: {got} vs {want}"
        );
        // And the other way round: P(Y > X) = 1 − P(X > Y).
        let back = probability_of_improvement(y, x).unwrap();
        assert!((got + back - 1.0).abs() < 1e-15);
    }
    assert_eq!(
        probability_of_improvement(&[1.0, 2.0, 3.0], &[2.0, 2.0]),
        Some(0.5)
    );
    assert_eq!(probability_of_improvement(&[], &[1.0]), None);
    assert_eq!(probability_of_improvement(&[1.0], &[]), None);
}

#[test]
fn an_interval_needs_both_sides_and_pairing_needs_equal_sizes() {
    assert_eq!(iqm_difference(&[], &[1.0, 2.0], 0), None);
    assert_eq!(iqm_difference(&[1.0, 2.0], &[], 0), None);
    assert!(
        iqm_difference(&[1.0], &[2.0, 3.0], 0).is_some(),
        "unpaired: sizes may differ"
    );
    assert_eq!(paired_interval(&[], &[], 0, LEVEL, iqm_gap), None);
    assert_eq!(
        paired_interval(&[1.0, 2.0], &[1.0, 2.0, 3.0], 0, LEVEL, iqm_gap),
        None
    );
    assert_eq!(
        paired_interval(&[1.0, 2.0, 3.0], &[1.0, 2.0], 0, LEVEL, iqm_gap),
        None
    );
    let one = paired_interval(&[1.0], &[0.25], 0, LEVEL, iqm_gap).unwrap();
    assert_eq!(
        (one.lo, one.point, one.hi),
        (0.75, 0.75, 0.75),
        "one pair: every resample is it"
    );
}
