//! The report's statistics against values known in closed form or from
//! tables: Student's t CDF (df = 1 is the Cauchy distribution; the 97.5 %
//! quantile of t₁₀), Welch's t and Welch–Satterthwaite df by hand, and the
//! verdict of a one-sided test at α = 0.05 on either side of its threshold.

use acrl_gpu_sweep::report::findings::{ALPHA, Claim, Outcome, Side, compare};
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

/// The samples 0, 1, …, 9 shifted by `d`, and unshifted.
fn pair(d: f64) -> Vec<ConfigStats> {
    let base: Vec<f64> = (0..10).map(f64::from).collect();
    let shifted: Vec<f64> = base.iter().map(|v| v + d).collect();
    vec![stats(0, &shifted), stats(1, &base)]
}

#[test]
fn the_verdict_turns_at_alpha() {
    // Both samples 0..9 (s² = 55/6), shifted by d; t = d / √(2 · 55/60), df = 18.
    let se = (2.0 * 55.0 / 60.0f64).sqrt();
    // One-sided t₀.₉₅ for df = 18 is 1.734064; just above and below it.
    let above = compare(
        &pair(1.75 * se),
        side("X", 0),
        side("Y", 1),
        Claim::Greater,
        true,
    );
    let below = compare(
        &pair(1.70 * se),
        side("X", 0),
        side("Y", 1),
        Claim::Greater,
        true,
    );
    assert!(above.welch.unwrap().p_greater < ALPHA);
    assert_eq!(above.outcome, Outcome::Supported);
    assert!(below.welch.unwrap().p_greater > ALPHA);
    assert_eq!(below.outcome, Outcome::Inconclusive);
    let worse = compare(
        &pair(-1.75 * se),
        side("X", 0),
        side("Y", 1),
        Claim::Greater,
        true,
    );
    assert_eq!(worse.outcome, Outcome::Contradicted);
    // "X ≯ Y" fails only when X > Y is significant.
    let ng = |d: f64| {
        compare(
            &pair(d * se),
            side("X", 0),
            side("Y", 1),
            Claim::NotGreater,
            true,
        )
        .outcome
    };
    assert_eq!(ng(1.75), Outcome::Contradicted);
    assert_eq!(ng(1.70), Outcome::Supported);
    assert_eq!(ng(-3.0), Outcome::Supported);
    let missing = Side {
        label: "Z".into(),
        config: None,
    };
    assert_eq!(
        compare(&pair(1.0), side("X", 0), missing, Claim::Greater, true).outcome,
        Outcome::NotTestable
    );
}
