//! The findings' rules that `report_stats.rs` (the comparisons' turning
//! points, the all and any rules) leaves out, each on data built to sit on
//! either side of its threshold, the expectations from the protocol's words
//! (`report::findings`' module docs, docs/reproduction/protocol.md) written
//! out here:
//!
//! - when a comparison is not testable (a side missing, run counts unequal
//!   or below two);
//! - the Bonferroni level 1 − α/m, finding 4's margin from each task's
//!   best possible score;
//! - Welch's one-sided direction at α, and the disagreement shown;
//! - finding 2 by the paper's criterion (the best τ exactly 1, the paper's
//!   exception on mountain car) and which comparisons decide it;
//! - what would change each verdict, with its counts;
//! - each comparison's intervals: the paired bootstrap over the pair's own
//!   stream, Δ IQM at the decision level and P(X > Y) at 95 %.

use acrl_gpu_sweep::experiment::Task;
use acrl_gpu_sweep::report::bootstrap::{iqm_gap, paired_interval, probability_of_improvement};
use acrl_gpu_sweep::report::findings::{
    ALPHA, Claim, Comparison, Direction, Finding, Outcome, Rule, Side, Verdict, compare,
    compared_configs, findings, level, margin, pair_stream,
};
use acrl_gpu_sweep::report::read::ConfigRow;
use acrl_gpu_sweep::report::select::ConfigStats;
use acrl_gpu_sweep::report::stats::{MeanSe, Welch, t_cdf, t_quantile};
use acrl_reference::algorithm::Algorithm;

mod report_support;

// Configuration `config`'s runs with these scores (none diverged).
use report_support::config_stats as stats;

fn side(config: Option<usize>) -> Side {
    Side {
        label: config.map_or("none".into(), |c| format!("c{c}")),
        config,
    }
}

/// A comparison with only its outcome and whether it decides set.
fn with_outcome(outcome: Outcome, decides: bool) -> Comparison {
    Comparison {
        x: side(Some(0)),
        y: side(Some(1)),
        claim: Claim::Greater,
        decides,
        family: 1,
        level: 0.95,
        delta: None,
        poi: None,
        diverged: None,
        welch: None,
        direction: None,
        outcome,
        note: None,
    }
}

#[test]
fn comparisons_are_testable_only_with_two_or_more_runs_a_side_in_equal_numbers() {
    let s = [
        stats(0, &[1.0, 2.0]),
        stats(1, &[0.0, 0.5]),
        stats(2, &[1.0, 2.0, 3.0]),
        stats(3, &[1.0]),
        stats(4, &[0.0]),
    ];
    let cmp = |x, y| compare(&s, side(x), side(y), Claim::Greater, true, 1);
    let two = cmp(Some(0), Some(1));
    assert_ne!(two.outcome, Outcome::NotTestable, "two runs a side");
    assert!(two.delta.is_some() && two.poi.is_some() && two.welch.is_some());
    assert_eq!(two.diverged.map(|d| d.map(|s| s.runs)), Some([2, 2]));
    for (x, y) in [
        (Some(0), Some(2)),
        (Some(3), Some(4)),
        (None, Some(1)),
        (Some(0), None),
        (Some(0), Some(9)),
    ] {
        let c = cmp(x, y);
        assert_eq!(c.outcome, Outcome::NotTestable, "{x:?} against {y:?}");
        assert!(c.delta.is_none() && c.direction.is_none() && c.welch.is_none());
    }
    // A family of comparisons that cannot be tested is not testable, by
    // either rule, even beside a context comparison that could be.
    let mut context = cmp(Some(0), Some(1));
    context.decides = false;
    let cs = [cmp(None, Some(1)), context];
    assert_eq!(Rule::All.apply(&cs), Verdict::NotTestable);
    assert_eq!(Rule::Any.apply(&cs), Verdict::NotTestable);
}

#[test]
fn the_decision_level_is_bonferronis_and_the_margin_one_percent_of_the_range() {
    for m in 1..=5usize {
        assert_eq!(level(m), 1.0 - 0.05 / m as f64);
    }
    assert_eq!(level(0), 0.95, "an empty family counts as one");
    assert_eq!(ALPHA, 0.05);
    // Pendulum: from −1 (the divergence value) to 1; mountain car: from
    // −5000 to 0.
    assert!((margin(Task::Pendulum, -1.0) - 0.02).abs() < 1e-15);
    assert!((margin(Task::MountainCar, -5000.0) - 50.0).abs() < 1e-12);
    // Each comparison's level and family: report_stats.rs'
    // a_deciding_comparison_is_bonferroni_corrected_within_its_family.
}

fn welch_of(p_greater: f64, t: f64) -> Welch {
    let m = MeanSe {
        mean: 0.0,
        se: 1.0,
        n: 2,
    };
    Welch {
        x: m,
        y: m,
        t,
        df: 3.0,
        p_greater,
    }
}

#[test]
fn welchs_direction_is_one_sided_at_alpha_and_shown_where_it_disagrees() {
    let mut c = with_outcome(Outcome::Inconclusive, true);
    c.direction = Some(Direction::NoDifference);
    let dir = |c: &mut Comparison, w| {
        c.welch = Some(w);
        c.mean_direction()
    };
    assert_eq!(dir(&mut c, welch_of(0.049, 2.0)), Some(Direction::Better));
    assert!(
        c.disagreement()
            .unwrap()
            .contains("by Welch's test of means better")
    );
    // p exactly α is not below α.
    assert_eq!(
        dir(&mut c, welch_of(ALPHA, 2.0)),
        Some(Direction::NoDifference)
    );
    assert_eq!(c.disagreement(), None);
    // t = −∞: P(T ≤ t) = 0.
    assert_eq!(
        dir(&mut c, welch_of(1.0, f64::NEG_INFINITY)),
        Some(Direction::Worse)
    );
    // t = +∞: P(T ≤ t) = 1, and p_greater decides.
    assert_eq!(
        dir(&mut c, welch_of(0.0, f64::INFINITY)),
        Some(Direction::Better)
    );
    // t = 0 with 3 df: P(T ≤ 0) = ½.
    assert_eq!(
        dir(&mut c, welch_of(0.5, 0.0)),
        Some(Direction::NoDifference)
    );
    c.welch = None;
    assert_eq!(c.mean_direction(), None);
}

/// The opposite direction's boundary too: a t whose P(T ≤ t) is exactly α
/// (found beside the α-quantile) is not worse; the next t down is.
#[test]
fn welchs_worse_needs_p_less_strictly_below_alpha() {
    let mut c = with_outcome(Outcome::Inconclusive, true);
    let mut found = 0;
    for df in 2..=40 {
        let df = f64::from(df);
        let mut t = t_quantile(ALPHA, df);
        for _ in 0..4000 {
            if t_cdf(t, df) == ALPHA {
                break;
            }
            t = if t_cdf(t, df) > ALPHA {
                t.next_down()
            } else {
                t.next_up()
            };
        }
        if t_cdf(t, df) != ALPHA || t_cdf(t.next_down(), df) >= ALPHA {
            continue;
        }
        let mut w = welch_of(0.5, t);
        w.df = df;
        c.welch = Some(w);
        assert_eq!(
            c.mean_direction(),
            Some(Direction::NoDifference),
            "t {t}, df {df}"
        );
        w.t = t.next_down();
        c.welch = Some(w);
        assert_eq!(c.mean_direction(), Some(Direction::Worse), "t {t}, df {df}");
        found += 1;
    }
    assert!(found > 0, "no t with P(T ≤ t) exactly α for 2 to 40 df");
}

/// A finding of these (outcome, decides) comparisons under `rule`.
fn finding_of(rule: Rule, cs: &[(Outcome, bool)]) -> Finding {
    let comparisons: Vec<Comparison> = cs.iter().map(|&(o, d)| with_outcome(o, d)).collect();
    Finding {
        number: 1,
        claim: "",
        rule_text: "",
        rule,
        verdict: rule.apply(&comparisons),
        comparisons,
        paper_criterion: None,
    }
}

/// What would change a verdict names the rule's turning point with the
/// counts of the deciding, testable comparisons: a context comparison
/// (which would agree) and a deciding one that cannot be tested are in
/// every list, and counted nowhere.
#[test]
fn what_would_change_a_verdict_counts_only_the_deciding_testable_comparisons() {
    use Outcome::{Contradicted as C, Inconclusive as I, NotTestable as N, Supported as S};
    let with_noise = |cs: &[Outcome]| -> Vec<(Outcome, bool)> {
        let mut v: Vec<(Outcome, bool)> = cs.iter().map(|&o| (o, true)).collect();
        v.extend([(S, false), (N, true), (C, false)]);
        v
    };
    let cases: [(Rule, &[Outcome], Verdict, &str); 7] = [
        (
            Rule::All,
            &[S, S],
            Verdict::Holds,
            "any of the 2 deciding interval(s)",
        ),
        (
            Rule::All,
            &[C, S, I],
            Verdict::Contradicted,
            "1 deciding comparison(s) contradict it",
        ),
        (
            Rule::All,
            &[S, I],
            Verdict::Inconclusive,
            "1 of 2 deciding comparison(s) agree",
        ),
        (
            Rule::Any,
            &[S, I, I],
            Verdict::Holds,
            "1 of 3 comparison(s) agree",
        ),
        (
            Rule::Any,
            &[C, I],
            Verdict::Contradicted,
            "stays contradicted while",
        ),
        (
            Rule::Any,
            &[S, C, I],
            Verdict::Inconclusive,
            "1 agree and 1 contradict of 3",
        ),
        (
            Rule::All,
            &[],
            Verdict::NotTestable,
            "a sweep with both sides",
        ),
    ];
    for (rule, cs, verdict, words) in cases {
        let f = finding_of(rule, &with_noise(cs));
        assert_eq!(f.verdict, verdict, "{rule:?} {cs:?}");
        let text = f.what_would_change();
        assert!(text.contains(words), "{rule:?} {cs:?}: {text}");
        assert_eq!(
            f.family(),
            cs.len() + 1,
            "the deciding ones, testable or not"
        );
    }
}

/// A configuration row of `algorithm` with this τ.
fn row(id: u64, algorithm: Algorithm, tau: f64) -> ConfigRow {
    ConfigRow {
        id,
        algorithm,
        tau,
        alpha_v: Some(0.1),
        alpha_u: 0.01,
        alpha_r: Some(0.001),
        alpha_w: Some(0.0001),
    }
}

/// Every algorithm at τ = 1 and τ = 4; each configuration's runs at its
/// score plus a small spread shared by all (so comparisons are clear).
fn grid(score: impl Fn(Algorithm, f64) -> f64) -> (Vec<ConfigRow>, Vec<ConfigStats>) {
    let mut configs = Vec::new();
    let mut st = Vec::new();
    for alg in Algorithm::ALL {
        for tau in [1.0, 4.0] {
            let id = configs.len();
            configs.push(row(id as u64, alg, tau));
            let s = score(alg, tau);
            let runs: Vec<f64> = (0..10).map(|r| s + f64::from(r) * 1e-3).collect();
            st.push(stats(id, &runs));
        }
    }
    (configs, st)
}

fn finding(fs: &[Finding], number: u32) -> &Finding {
    fs.iter().find(|f| f.number == number).unwrap()
}

#[test]
fn finding_2_by_the_papers_criterion_counts_a_best_tau_of_exactly_1_against_it() {
    // Traces help every algorithm: holds, by the criterion and by the tests.
    let (configs, st) = grid(|_, tau| if tau > 1.0 { 0.5 } else { 0.1 });
    let fs = findings(Task::Pendulum, -1.0, &configs, &st);
    let f2 = finding(&fs, 2);
    assert_eq!(f2.paper_criterion.as_ref().unwrap().verdict, Verdict::Holds);
    assert_eq!(f2.verdict, Verdict::Holds);
    assert_eq!(f2.family(), 5, "every algorithm decides on the pendulum");
    // AC does best at τ = 1 exactly: contradicted by both readings.
    let (configs, st) = grid(|alg, tau| {
        if (alg == Algorithm::AC) != (tau > 1.0) {
            0.5
        } else {
            0.1
        }
    });
    let fs = findings(Task::Pendulum, -1.0, &configs, &st);
    let f2 = finding(&fs, 2);
    let crit = f2.paper_criterion.as_ref().unwrap();
    assert_eq!(crit.verdict, Verdict::Contradicted, "{}", crit.text);
    assert!(crit.text.ends_with("τ = 1 is best for AC"), "{}", crit.text);
    assert_eq!(f2.verdict, Verdict::Contradicted);
}

#[test]
fn inac_s_on_mountain_car_is_the_papers_exception_and_decides_nothing() {
    // Only INAC-S does best without traces.
    let (configs, st) = grid(|alg, tau| {
        let traces = tau > 1.0;
        if (alg == Algorithm::INACS) != traces {
            -100.0
        } else {
            -500.0
        }
    });
    // On mountain car that is the exception: finding 2 holds, with four
    // deciding comparisons and INAC-S's shown, noted, not deciding.
    let fs = findings(Task::MountainCar, -5000.0, &configs, &st);
    let f2 = finding(&fs, 2);
    assert_eq!(f2.family(), 4);
    let inacs = f2
        .comparisons
        .iter()
        .find(|c| c.x.label.starts_with("INAC-S"))
        .unwrap();
    assert!(!inacs.decides && inacs.note.is_some());
    assert_eq!(inacs.outcome, Outcome::Contradicted, "worse with traces");
    assert_eq!(f2.verdict, Verdict::Holds);
    assert_eq!(f2.paper_criterion.as_ref().unwrap().verdict, Verdict::Holds);
    for c in &f2.comparisons {
        if c.decides {
            assert_eq!(c.level, 1.0 - 0.05 / 4.0, "{}", c.x.label);
        }
    }
    assert!(
        inacs
            .note
            .as_ref()
            .unwrap()
            .ends_with("acrl's best INAC-S here has τ = 1 too"),
        "{:?}",
        inacs.note
    );
    // Where INAC-S does best with traces, the note says it is the opposite.
    let (with_traces, st_traces) = grid(|_, tau| if tau > 1.0 { -100.0 } else { -500.0 });
    let fs = findings(Task::MountainCar, -5000.0, &with_traces, &st_traces);
    let note = finding(&fs, 2)
        .comparisons
        .iter()
        .find_map(|c| c.note.clone())
        .unwrap();
    assert!(
        note.ends_with("acrl's best INAC-S here has τ = 4, the opposite"),
        "{note}"
    );
    // On the pendulum the same runs contradict it.
    let fs = findings(Task::Pendulum, -1.0, &configs, &st);
    let f2 = finding(&fs, 2);
    assert_eq!(f2.family(), 5);
    assert_eq!(f2.verdict, Verdict::Contradicted);
    assert_eq!(
        f2.paper_criterion.as_ref().unwrap().verdict,
        Verdict::Contradicted
    );
}

#[test]
fn a_sweep_of_one_algorithm_tests_only_what_it_can() {
    // Only AC at τ = 1: no comparison of finding 1 (no A), 2 (no τ > 1), 3
    // or 4 can be tested; by the paper's criterion finding 2 is
    // contradicted (AC's best τ is 1).
    let configs = vec![row(0, Algorithm::AC, 1.0)];
    let st = vec![stats(0, &[0.1, 0.2, 0.3])];
    let fs = findings(Task::Pendulum, -1.0, &configs, &st);
    for f in &fs {
        assert_eq!(f.verdict, Verdict::NotTestable, "finding {}", f.number);
    }
    // Finding 2 compares the algorithms the sweep has, and only those.
    let labels = |fs: &[Finding]| -> Vec<String> {
        let f2 = finding(fs, 2);
        f2.comparisons.iter().map(|c| c.x.label.clone()).collect()
    };
    assert_eq!(labels(&fs), ["AC (τ > 1)"]);
    let two = vec![row(0, Algorithm::A, 1.0), row(1, Algorithm::AC, 4.0)];
    let st2 = vec![stats(0, &[0.1, 0.2, 0.3]), stats(1, &[0.3, 0.4, 0.5])];
    let fs2 = findings(Task::Pendulum, -1.0, &two, &st2);
    assert_eq!(labels(&fs2), ["A (τ > 1)", "AC (τ > 1)"]);
    assert_eq!(finding(&fs2, 2).family(), 2);
    assert_eq!(
        finding(&fs, 2).paper_criterion.as_ref().unwrap().verdict,
        Verdict::Contradicted
    );
    // Only the exception: nothing to read by the criterion either.
    let configs = vec![row(0, Algorithm::INACS, 4.0)];
    let fs = findings(Task::MountainCar, -5000.0, &configs, &st);
    assert_eq!(
        finding(&fs, 2).paper_criterion.as_ref().unwrap().verdict,
        Verdict::NotTestable
    );
}

/// A stream of its own for every ordered pair of configurations: none of
/// the 1,024² ordered pairs of a 1,024-configuration sweep shares one (an
/// `|` or `&` for the `⊕` would give thousands of pairs the same resamples).
#[test]
fn every_ordered_pair_of_configurations_draws_its_own_stream() {
    let n = 1024;
    let mut seen = std::collections::HashSet::with_capacity(n * n);
    for x in 0..n {
        for y in 0..n {
            assert!(
                seen.insert(pair_stream(x, y)),
                "({x}, {y}) shares its stream"
            );
        }
    }
}

/// A comparison's intervals are the paired bootstrap over its pair's
/// stream: Δ IQM at the decision level 1 − α/m, P(X > Y) at 95 % whatever
/// the family (docs/reproduction/protocol.md), not the same stream for the
/// pair reversed.
#[test]
fn a_comparisons_intervals_are_the_paired_bootstrap_at_their_levels() {
    let s = [
        stats(0, &[0.4, 0.35, 0.6, 0.2, 0.5, 0.1, 0.45, 0.3]),
        stats(1, &[0.9, 0.1, 0.5, 0.7, 0.3, 0.8, 0.2, 0.6]),
    ];
    let poi = |p: &[f64], q: &[f64]| probability_of_improvement(p, q).unwrap();
    for family in [1, 4] {
        let c = compare(
            &s,
            side(Some(1)),
            side(Some(0)),
            Claim::Greater,
            true,
            family,
        );
        let (x, y) = (&s[1].scores, &s[0].scores);
        let key = pair_stream(1, 0);
        assert_eq!(
            c.delta,
            paired_interval(x, y, key, level(family), iqm_gap),
            "m = {family}"
        );
        assert_eq!(c.poi, paired_interval(x, y, key, 0.95, poi), "m = {family}");
        assert_ne!(c.poi, paired_interval(x, y, pair_stream(0, 1), 0.95, poi));
        let p = c.poi.unwrap();
        assert!(
            0.0 < p.lo && p.lo < p.point && p.point < p.hi && p.hi < 1.0,
            "{p:?}"
        );
    }
}

/// The configurations compared are each algorithm's best with τ > 1 and
/// its best with τ = 1: here every one of the grid's ten, though every
/// algorithm does best at τ = 1 and the τ = 4 ones rank apart.
#[test]
fn the_compared_configurations_are_each_algorithms_best_with_and_without_traces() {
    let rank = |alg: Algorithm| Algorithm::ALL.iter().position(|&a| a == alg).unwrap() as f64;
    let (configs, st) = grid(|alg, tau| {
        if tau > 1.0 {
            0.1 * rank(alg)
        } else {
            1.0 + rank(alg)
        }
    });
    assert_eq!(compared_configs(&configs, &st), (0..10).collect::<Vec<_>>());
}
