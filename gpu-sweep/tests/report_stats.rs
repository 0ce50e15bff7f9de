//! The report's statistics against values known in closed form or from
//! tables: Student's t CDF (df = 1 is the Cauchy distribution; the 97.5 %
//! quantile of t₁₀), Welch's t and Welch–Satterthwaite df by hand, and the
//! verdict of a one-sided test at α = 0.05 on either side of its threshold.

use acrl_gpu_sweep::report::findings::{Claim, Outcome, Side, compare};
use acrl_gpu_sweep::report::select::ConfigStats;
use acrl_gpu_sweep::report::stats::{incomplete_beta, mean_se, t_cdf, welch_greater};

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

#[test]
fn welch_degenerate_cases_are_spelled_out() {
    assert!(welch_greater(&[1.0], &[0.0, 1.0]).is_none());
    let w = welch_greater(&[1.0, 1.0], &[0.0, 0.0]).unwrap();
    assert_eq!((w.t, w.p_greater, w.p_less()), (f64::INFINITY, 0.0, 1.0));
    let w = welch_greater(&[-5000.0; 3], &[-5000.0; 3]).unwrap();
    assert_eq!((w.t, w.p_greater), (0.0, 0.5));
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
