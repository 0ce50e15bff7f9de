//! The report's statistics against values known in closed form or from
//! tables: Student's t CDF (df = 1 is the Cauchy distribution; the 97.5 %
//! quantile of t₁₀), Welch's t and Welch–Satterthwaite df by hand, and the
//! verdict of a one-sided test at α = 0.05 on either side of its threshold.

use acrl_gpu_sweep::report::findings::{Claim, Outcome, Side, compare};
use acrl_gpu_sweep::report::select::ConfigStats;
use acrl_gpu_sweep::report::stats::{
    incomplete_beta, ln_gamma, mean_se, t_cdf, variance, welch_greater, wilson,
};

#[test]
fn t_cdf_with_one_degree_of_freedom_is_the_cauchy_cdf() {
    for t in [-30.0, -2.5, -1.0, -0.1, 0.0, 0.3, 1.0, 4.0, 100.0] {
        let want = 0.5 + f64::atan(t) / std::f64::consts::PI;
        let got = t_cdf(t, 1.0);
        assert!((got - want).abs() < 1e-12, "t = {t}: {got} vs {want}");
    }
}

#[test]
fn t_cdf_matches_the_table_quantiles() {
    // t₀.₉₇₅ for df = 10 and df = 30, t₀.₉₅ for df = 5 (standard tables,
    // 12 significant digits).
    for (t, df, p) in [
        (2.228_138_851_986, 10.0, 0.975),
        (2.042_272_456_301, 30.0, 0.975),
        (2.015_048_372_669, 5.0, 0.95),
    ] {
        let got = t_cdf(t, df);
        assert!((got - p).abs() < 1e-10, "df = {df}: {got} vs {p}");
        assert!((t_cdf(-t, df) - (1.0 - p)).abs() < 1e-10);
    }
}

#[test]
fn incomplete_beta_of_a_uniform_is_x() {
    for x in [0.0, 0.1, 0.5, 0.9, 1.0] {
        assert!((incomplete_beta(1.0, 1.0, x) - x).abs() < 1e-12);
    }
}

#[test]
fn welch_matches_a_hand_computation() {
    let x = [1.0, 2.0, 3.0, 4.0];
    let y = [0.0, 0.5, 1.0];
    // x̄ = 2.5, s²ₓ = 5/3; ȳ = 0.5, s²ᵧ = 0.25.
    let (vx, vy) = (5.0 / 3.0 / 4.0, 0.25 / 3.0);
    let t = 2.0 / f64::sqrt(vx + vy);
    let df = (vx + vy).powi(2) / (vx * vx / 3.0 + vy * vy / 2.0);
    let w = welch_greater(&x, &y).unwrap();
    assert!((w.t - t).abs() < 1e-12, "t {} vs {t}", w.t);
    assert!((w.df - df).abs() < 1e-12, "df {} vs {df}", w.df);
    assert!((w.p_greater - (1.0 - t_cdf(t, df))).abs() < 1e-12);
    assert!((w.p_greater + w.p_less() - 1.0).abs() < 1e-12);
    let m = mean_se(&x);
    assert!((m.se - f64::sqrt(5.0 / 12.0)).abs() < 1e-12);
}

/// P(T ≥ t) for Student's t with `df` degrees of freedom by Simpson's rule
/// on the unnormalised density (1 + u²/df)^(−(df+1)/2), after u = tan θ so
/// that both tails are finite intervals; normalised by the same integral over
/// the whole line. Independent of the code's incomplete beta function.
fn t_upper_tail_by_quadrature(t: f64, df: f64) -> f64 {
    let g = |theta: f64| {
        let u = theta.tan();
        let c = theta.cos();
        (1.0 + u * u / df).powf(-(df + 1.0) / 2.0) / (c * c)
    };
    let simpson = |a: f64, b: f64| {
        let n = 200_000;
        let h = (b - a) / n as f64;
        let mut sum = g(a) + g(b);
        for i in 1..n {
            sum += g(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    };
    // The endpoints ±π/2 have g → 0 for df > 1; stop a hair short of them.
    let edge = std::f64::consts::FRAC_PI_2 - 1e-9;
    simpson(t.atan(), edge) / simpson(-edge, edge)
}

/// The sample mean and the n − 1 variance, by the textbook loops.
fn mean_var(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    (
        m,
        xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0),
    )
}

#[test]
fn welch_t_df_and_p_on_unequal_sizes_and_variances() {
    let cases: [(&[f64], &[f64]); 4] = [
        // n 5 against 12, the small sample far more spread.
        (
            &[0.9, -0.4, 1.7, 0.2, 2.6],
            &[
                0.31, 0.28, 0.33, 0.30, 0.29, 0.35, 0.27, 0.32, 0.30, 0.31, 0.26, 0.34,
            ],
        ),
        // n 3 against 8, x below y.
        (
            &[-3.0, -1.0, -2.5],
            &[0.5, 1.5, -0.5, 2.0, 1.0, 0.0, 1.2, 0.8],
        ),
        // n 30 against 7: a diverged run's worst value on one side.
        (
            &[
                -320.0, -331.0, -315.0, -340.0, -322.0, -318.0, -5000.0, -325.0, -329.0, -317.0,
                -321.0, -333.0, -319.0, -327.0, -324.0, -316.0, -330.0, -323.0, -326.0, -328.0,
                -314.0, -335.0, -320.5, -322.5, -319.5, -324.5, -331.5, -318.5, -326.5, -329.5,
            ],
            &[-360.0, -372.0, -355.0, -349.0, -381.0, -366.0, -358.0],
        ),
        // Equal sizes, very unequal variances.
        (&[10.0, 10.1, 9.9, 10.0], &[0.0, 25.0, -3.0, 12.0]),
    ];
    for (x, y) in cases {
        let ((mx, sx), (my, sy)) = (mean_var(x), mean_var(y));
        let (nx, ny) = (x.len() as f64, y.len() as f64);
        let (vx, vy) = (sx / nx, sy / ny);
        let t = (mx - my) / (vx + vy).sqrt();
        // Welch–Satterthwaite: each variance term over its own n − 1.
        let df = (vx + vy).powi(2) / (vx * vx / (nx - 1.0) + vy * vy / (ny - 1.0));
        let p = t_upper_tail_by_quadrature(t, df);
        let w = welch_greater(x, y).unwrap();
        assert!(
            (w.t - t).abs() < 1e-9 * t.abs().max(1.0),
            "t {} vs {t}",
            w.t
        );
        assert!((w.df - df).abs() < 1e-9 * df, "df {} vs {df}", w.df);
        assert!(
            (w.p_greater - p).abs() < 1e-7,
            "p {} vs {p} (t {t}, df {df})",
            w.p_greater
        );
        assert!((w.p_less() - (1.0 - p)).abs() < 1e-7);
    }
}

#[test]
fn welch_degenerate_cases_are_spelled_out() {
    assert!(welch_greater(&[1.0], &[0.0, 1.0]).is_none());
    let w = welch_greater(&[1.0, 1.0], &[0.0, 0.0]).unwrap();
    assert_eq!((w.t, w.p_greater, w.p_less()), (f64::INFINITY, 0.0, 1.0));
    assert_eq!(w.df, 2.0, "both variances 0: nₓ + nᵧ − 2");
    let w = welch_greater(&[0.0; 3], &[1.0; 4]).unwrap();
    assert_eq!(
        (w.t, w.p_greater, w.p_less()),
        (f64::NEG_INFINITY, 1.0, 0.0)
    );
    assert_eq!(w.df, 5.0);
    let w = welch_greater(&[-5000.0; 3], &[-5000.0; 3]).unwrap();
    assert_eq!((w.t, w.p_greater, w.p_less(), w.df), (0.0, 0.5, 0.5, 4.0));
}

fn stats(config: usize, scores: &[f64]) -> ConfigStats {
    ConfigStats {
        config,
        scores: scores.to_vec(),
        perf: mean_se(scores),
        diverged: 0,
    }
}

fn side(label: &str, config: usize) -> Side {
    Side {
        label: label.into(),
        config: Some(config),
    }
}

/// Paired samples: run r of X scores exactly `d` more than run r of Y. Every
/// paired resample then has Δ* = IQM(y* + d) − IQM(y*) = d, so the interval
/// is [d, d] whatever the level: the decision turns exactly at 0 (and, for
/// finding 4's claim, at the margin).
/// Eight integer-valued runs: every IQM is a sum of four over 4, exact in
/// binary, as are the dyadic shifts used.
fn shifted(d: f64) -> Vec<ConfigStats> {
    let base: Vec<f64> = (0..8).map(|i| f64::from(i * i % 7)).collect();
    let shifted: Vec<f64> = base.iter().map(|v| v + d).collect();
    vec![stats(0, &shifted), stats(1, &base)]
}

#[test]
fn a_comparison_turns_where_its_paired_interval_crosses_zero_or_the_margin() {
    let outcome = |d: f64, claim: Claim| {
        let c = compare(&shifted(d), side("X", 0), side("Y", 1), claim, true, 1);
        let delta = c.delta.expect("paired sides");
        // Exactly representable shifts: the interval is the point.
        assert_eq!((delta.lo, delta.hi), (d, d), "shift {d}");
        c.outcome
    };
    assert_eq!(outcome(0.25, Claim::Greater), Outcome::Supported);
    assert_eq!(outcome(0.0, Claim::Greater), Outcome::Inconclusive);
    assert_eq!(outcome(-0.25, Claim::Greater), Outcome::Contradicted);
    let ng = Claim::NotGreater { margin: 0.5 };
    // Not better by the margin: below it, even if better.
    assert_eq!(outcome(-3.0, ng), Outcome::Supported);
    assert_eq!(outcome(0.25, ng), Outcome::Supported);
    // Better by the margin or more.
    assert_eq!(outcome(0.5, ng), Outcome::Contradicted);
    assert_eq!(outcome(2.0, ng), Outcome::Contradicted);
    let missing = Side {
        label: "Z".into(),
        config: None,
    };
    assert_eq!(
        compare(
            &shifted(1.0),
            side("X", 0),
            missing,
            Claim::Greater,
            true,
            1
        )
        .outcome,
        Outcome::NotTestable
    );
    // Unpaired sides (different run counts) are not testable.
    let uneven = vec![stats(0, &[1.0, 2.0, 3.0]), stats(1, &[0.0, 1.0])];
    assert_eq!(
        compare(&uneven, side("X", 0), side("Y", 1), Claim::Greater, true, 1).outcome,
        Outcome::NotTestable
    );
}

#[test]
fn a_deciding_comparison_is_bonferroni_corrected_within_its_family() {
    // Y's runs 0..30 (IQM 14.5), X the same but run 29 raised by 60: a gap
    // only a few resamples see. Wider intervals for larger families, and the
    // level is 1 − 0.05/m exactly.
    let y: Vec<f64> = (0..30).map(f64::from).collect();
    let mut x = y.clone();
    x[29] += 60.0;
    x[0] += 3.0;
    let st = vec![stats(0, &x), stats(1, &y)];
    let width = |m: usize| {
        let c = compare(&st, side("X", 0), side("Y", 1), Claim::Greater, true, m);
        assert_eq!(c.level, 1.0 - 0.05 / m as f64);
        assert_eq!(c.family, m);
        let d = c.delta.unwrap();
        d.hi - d.lo
    };
    assert!(width(1) < width(4), "{} {}", width(1), width(4));
    // A context comparison is never corrected.
    let c = compare(&st, side("X", 0), side("Y", 1), Claim::Greater, false, 4);
    assert_eq!((c.family, c.level), (1, 0.95));
}

/// A deciding comparison with the given outcome (its numbers do not matter
/// to the rule).
fn with_outcome(outcome: Outcome) -> acrl_gpu_sweep::report::findings::Comparison {
    let mut c = compare(
        &shifted(0.0),
        side("X", 0),
        side("Y", 1),
        Claim::Greater,
        true,
        2,
    );
    c.outcome = outcome;
    c
}

#[test]
fn the_all_and_any_rules_read_every_combination_as_the_protocol_words_them() {
    use Outcome::{Contradicted as C, Inconclusive as I, NotTestable as N, Supported as S};
    use acrl_gpu_sweep::report::findings::{Rule, Verdict};
    let all = [S, C, I, N];
    for a in all {
        for b in all {
            let cs = vec![with_outcome(a), with_outcome(b)];
            let testable: Vec<Outcome> = [a, b].into_iter().filter(|&o| o != N).collect();
            let agree = testable.iter().filter(|&&o| o == S).count();
            let against = testable.iter().filter(|&&o| o == C).count();
            // Rule all (protocol.md §3): holds iff every deciding comparison
            // agrees; contradicted iff one contradicts.
            let want_all = if testable.is_empty() {
                Verdict::NotTestable
            } else if against > 0 {
                Verdict::Contradicted
            } else if agree == testable.len() {
                Verdict::Holds
            } else {
                Verdict::Inconclusive
            };
            // Rule any: holds iff one agrees and none contradicts;
            // contradicted iff one contradicts and none agrees.
            let want_any = if testable.is_empty() {
                Verdict::NotTestable
            } else if agree > 0 && against == 0 {
                Verdict::Holds
            } else if against > 0 && agree == 0 {
                Verdict::Contradicted
            } else {
                Verdict::Inconclusive
            };
            assert_eq!(Rule::All.apply(&cs), want_all, "all of {a:?}, {b:?}");
            assert_eq!(Rule::Any.apply(&cs), want_any, "any of {a:?}, {b:?}");
        }
    }
    // A context comparison never decides, whatever its outcome.
    let mut context = with_outcome(C);
    context.decides = false;
    assert_eq!(Rule::All.apply(&[with_outcome(S), context]), Verdict::Holds);
}

/// The n − 1 variance and the standard error s/√n on samples worked by hand,
/// two values (the smallest with a variance) included: the mutation run of
/// issue 36 found `variance` and `mean_se` unchecked at n = 2 and in their
/// sums (Welch's own test recomputes them itself).
#[test]
fn variance_and_standard_error_by_hand() {
    assert_eq!(variance(&[]), 0.0);
    assert_eq!(variance(&[5.0]), 0.0);
    // (1 − 2)² + (3 − 2)² = 2, over n − 1 = 1.
    assert_eq!(variance(&[1.0, 3.0]), 2.0);
    // Mean 5; squared deviations 9+1+1+1+0+0+4+16 = 32, over 7.
    let xs = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
    assert!((variance(&xs) - 32.0 / 7.0).abs() < 1e-15);
    // Shifted far from 0 and off the integers, so that a sum of
    // (x + m)(x − m), equal in exact arithmetic, rounds away from the
    // squares' (it gives 0.04545 here): the variance of 0.1·x is 0.32/7.
    let ys: Vec<f64> = xs.iter().map(|x| 0.1 * x + 1e6).collect();
    assert!(
        (variance(&ys) - 0.32 / 7.0).abs() < 1e-9,
        "{}",
        variance(&ys)
    );

    let two = mean_se(&[1.0, 3.0]);
    assert_eq!((two.mean, two.se, two.n), (2.0, 1.0, 2), "√(2/2) = 1");
    let one = mean_se(&[4.0]);
    assert_eq!((one.mean, one.se, one.n), (4.0, 0.0, 1));
    let empty = mean_se(&[]);
    assert_eq!((empty.mean, empty.se, empty.n), (0.0, 0.0, 0));
    let eight = mean_se(&xs);
    assert_eq!(eight.mean, 5.0);
    assert!(
        (eight.se - (4.0f64 / 7.0).sqrt()).abs() < 1e-15,
        "√(32/7/8)"
    );
}

/// ln Γ at known values, the reflection branch (x < 1/2) included: Γ(5) = 4!,
/// Γ(1/2) = √π, and Γ(1/4), Γ(1/10) as an independent implementation gives
/// them (`python3 -c "import math; print(math.gamma(0.25), math.gamma(0.1))"`:
/// 3.6256099082219087 9.513507698668732).
#[test]
fn ln_gamma_at_known_values() {
    let cases = [
        (5.0, 24.0f64.ln()),
        (0.5, std::f64::consts::PI.sqrt().ln()),
        (1.0, 0.0),
        (0.25, 3.625_609_908_221_908_7_f64.ln()),
        (0.1, 9.513_507_698_668_732_f64.ln()),
    ];
    for (x, want) in cases {
        let got = ln_gamma(x);
        assert!((got - want).abs() < 1e-13, "ln Γ({x}) = {got}, want {want}");
    }
}

/// Wilson's interval as the roots of its defining quadratic, solved here:
/// the p with (p̂ − p)² = z² p (1 − p) / n, i.e.
/// (1 + z²/n) p² − (2p̂ + z²/n) p + p̂² = 0 (the code uses the closed form
/// of centre and half-width instead). The mutation run of issue 36 found
/// `wilson`, which the reports' divergence tables print, untested.
#[test]
fn wilson_interval_is_the_roots_of_its_quadratic() {
    let z = 1.959_963_984_540_054_f64;
    for (k, n) in [(8usize, 10usize), (1, 30), (15, 30), (29, 30), (3, 7)] {
        let (kf, nf) = (k as f64, n as f64);
        let ph = kf / nf;
        let (a, b, c) = (1.0 + z * z / nf, -(2.0 * ph + z * z / nf), ph * ph);
        let root = (b * b - 4.0 * a * c).sqrt();
        let (lo, hi) = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a));
        let (p, l, h) = wilson(k, n).expect("an interval");
        assert_eq!(p, ph);
        assert!(
            (l - lo).abs() < 1e-12 && (h - hi).abs() < 1e-12,
            "{k}/{n}: ({l}, {h}) vs ({lo}, {hi})"
        );
    }
    // 8 of 10: the textbook (0.490, 0.943).
    let (_, l, h) = wilson(8, 10).unwrap();
    assert_eq!(
        (format!("{l:.3}"), format!("{h:.3}")),
        ("0.490".into(), "0.943".into())
    );
    // At the ends: 0 of n starts at 0 and n of n ends at 1 (to rounding:
    // centre − half is 0 in exact arithmetic), inside [0, 1] either way.
    let zero = wilson(0, 12).unwrap().1;
    assert!((0.0..1e-15).contains(&zero), "{zero}");
    let one = wilson(12, 12).unwrap().2;
    assert!(one <= 1.0 && one > 1.0 - 1e-15, "{one}");
    // No interval without runs, or with more successes than runs.
    assert_eq!(wilson(0, 0), None);
    assert_eq!(wilson(5, 4), None);
    assert!(wilson(4, 4).is_some());
}

#[test]
fn t_cdf_at_infinity_is_zero_or_one() {
    for df in [1.0, 4.5, 30.0] {
        assert_eq!(t_cdf(f64::INFINITY, df), 1.0);
        assert_eq!(t_cdf(f64::NEG_INFINITY, df), 0.0);
    }
}
