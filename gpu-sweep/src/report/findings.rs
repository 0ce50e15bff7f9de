//! The paper's four findings (Section V), each decided by the protocol of
//! `docs/reproduction/protocol.md`: the same shape for all four.
//!
//! **Selection and testing.** The configurations compared (each
//! algorithm's best, and for finding 2 its best with τ > 1 and with τ = 1)
//! are always chosen on the sweep's runs. The tests run either on those same
//! runs (*in-sample*: optimistic, since the winner of many configurations
//! is partly the luckiest, and shown only for contrast) or, with
//! `acrl report --confirm N`, on N fresh runs of the chosen configurations
//! on a seed no selection used ([`super::confirm`]), which decide.
//!
//! **A comparison** of X against Y. Its statistic is Δ = IQM(X) − IQM(Y),
//! the difference of the interquartile means of the runs' scores; its
//! interval a two-sided percentile interval over a **paired** bootstrap
//! ([`super::bootstrap::paired_interval`]): run `r` of every configuration
//! shares its random draws (common random numbers), so run numbers are
//! resampled jointly. The interval's level is 1 − α/m, where m is the number
//! of comparisons that decide the finding (Bonferroni), so that whatever
//! the finding's verdict says holds with family-wise error at most α = 0.05.
//! Its *result*: X is better when the interval lies above 0, worse when
//! below, no clear difference otherwise. Its *outcome* for the finding's
//! claim: for a claim "X > Y", better agrees, worse contradicts, no clear
//! difference decides nothing; for finding 4's claim "X does not improve on
//! Y" (non-inferiority turned around: X is not better than Y by the margin
//! δ or more), the interval lying wholly below δ agrees, an interval above
//! 0 that reaches δ contradicts, anything else decides nothing. δ is [`MARGIN_FRACTION`] of
//! the task's score range ([`margin`]).
//!
//! Beside each comparison, never deciding: the probability of improvement
//! P(X > Y) with its 95 % interval ([`super::bootstrap::probability_of_improvement`]),
//! each side's diverged runs, and Welch's test of means, flagged where it
//! disagrees with the IQM's result (diverged runs pull a mean, not an IQM).
//! A comparison is **not testable** when the sweep lacks one side or the
//! sides' run counts differ or are below two.
//!
//! **A verdict** is one of *holds*, *contradicted*, *inconclusive* (or *not
//! testable*), by one of two rules:
//!
//! - *all*: holds iff every deciding comparison agrees, contradicted iff
//!   one contradicts, inconclusive otherwise (findings 1, 2 and 4);
//! - *any*: holds iff one agrees and none contradicts, contradicted iff one
//!   contradicts and none agrees, inconclusive otherwise (finding 3, whose
//!   claim is "often").
//!
//! Finding 2 is also read by the paper's own criterion: whether each
//! algorithm's best configuration has τ > 1 (a point estimate from the
//! selection, no test; [`Finding::paper_criterion`]).

use acrl_reference::algorithm::Algorithm;

use super::bootstrap::{Interval, iqm_gap, paired_interval, probability_of_improvement};
use super::read::ConfigRow;
use super::select::{ConfigStats, best_where};
use super::stats::{Welch, welch_greater};
use crate::experiment::Task;

/// The family-wise error rate of every finding's verdict.
pub const ALPHA: f64 = 0.05;

/// Finding 4's margin δ as a fraction of the task's score range (from the
/// divergence value to the best score possible): 1 %, 0.02 reward per step
/// on the pendulum, 50 steps per episode on mountain car.
pub const MARGIN_FRACTION: f64 = 0.01;

/// The best score a run can have: 1 on the pendulum (reward cos θ = 1 at
/// every step), 0 on mountain car and the robot (returns are never positive).
pub fn best_possible(task: Task) -> f64 {
    match task {
        Task::Pendulum => 1.0,
        Task::MountainCar | Task::Robot(_) => 0.0,
    }
}

/// Finding 4's margin δ on a task whose worst score is `worst`.
pub fn margin(task: Task, worst: f64) -> f64 {
    MARGIN_FRACTION * (best_possible(task) - worst)
}

/// The level of the decision interval of a comparison in a family of `m`
/// deciding comparisons: 1 − α/m.
pub fn level(m: usize) -> f64 {
    1.0 - ALPHA / m.max(1) as f64
}

/// What a comparison claims.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Claim {
    /// The first side performs better.
    Greater,
    /// The first side is not better by the margin or more.
    NotGreater {
        /// The margin δ.
        margin: f64,
    },
}

/// What an interval says, whatever was claimed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// The interval lies above 0: the first side is better.
    Better,
    /// The interval lies below 0: the first side is worse.
    Worse,
    /// The interval contains 0.
    NoDifference,
}

/// What a comparison's result means for its claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The result agrees with the claim.
    Supported,
    /// The result is the opposite of the claim.
    Contradicted,
    /// The result decides nothing.
    Inconclusive,
    /// A side is missing, or the sides' runs cannot be paired.
    NotTestable,
}

impl Outcome {
    /// What the outcome means for the finding, in words.
    pub fn name(self) -> &'static str {
        match self {
            Self::Supported => "agrees with the finding",
            Self::Contradicted => "contradicts the finding",
            Self::Inconclusive => "decides nothing",
            Self::NotTestable => "not testable",
        }
    }
}

/// One side of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Side {
    /// What it is: `AC`, `INAC-S (τ > 1)`.
    pub label: String,
    /// Its best configuration, if the sweep has one.
    pub config: Option<usize>,
}

/// One side's diverged runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Diverged {
    /// Runs that diverged.
    pub diverged: usize,
    /// Runs.
    pub runs: usize,
}

/// One statistical comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// The first side.
    pub x: Side,
    /// The second side.
    pub y: Side,
    /// What is claimed of x against y.
    pub claim: Claim,
    /// Whether it decides the finding (else it is shown for context).
    pub decides: bool,
    /// The deciding comparisons of its finding (the Bonferroni m); 1 for a
    /// context comparison.
    pub family: usize,
    /// The decision interval's level, 1 − α/m.
    pub level: f64,
    /// Δ = IQM(x) − IQM(y) with its paired-bootstrap interval at `level`.
    pub delta: Option<Interval>,
    /// P(x > y) with its paired-bootstrap 95 % interval.
    pub poi: Option<Interval>,
    /// Each side's diverged runs.
    pub diverged: Option<[Diverged; 2]>,
    /// Welch's test of "mean x > mean y" (shown, never deciding).
    pub welch: Option<Welch>,
    /// What the interval says, when testable.
    pub direction: Option<Direction>,
    /// What that means for the claim.
    pub outcome: Outcome,
    /// A remark (the paper's exception).
    pub note: Option<String>,
}

impl Comparison {
    /// The result in words: `INAC is worse than AC`, `AC is better than A`,
    /// `no clear difference between AC (τ > 1) and AC (τ = 1)`, `INAC-S is
    /// not better than AC-S by 0.02 or more`.
    pub fn result_text(&self) -> String {
        let (x, y) = (&self.x.label, &self.y.label);
        match (self.direction, self.claim, self.outcome) {
            (Some(Direction::Better), Claim::NotGreater { margin }, Outcome::Supported) => {
                format!("{x} is better than {y}, but by less than {}", short(margin))
            }
            (Some(Direction::Better), ..) => format!("{x} is better than {y}"),
            (Some(Direction::Worse), ..) => format!("{x} is worse than {y}"),
            (Some(Direction::NoDifference), Claim::NotGreater { margin }, Outcome::Supported) => {
                format!("{x} is not better than {y} by {} or more", short(margin))
            }
            (Some(Direction::NoDifference), ..) => {
                format!("no clear difference between {x} and {y}")
            }
            (None, ..) => format!("{x} against {y}: not testable"),
        }
    }

    /// The claim as text: `AC is better than A`, `INAC is not better than
    /// AC by 0.02 or more`.
    pub fn claim_text(&self) -> String {
        match self.claim {
            Claim::Greater => format!("{} is better than {}", self.x.label, self.y.label),
            Claim::NotGreater { margin } => format!(
                "{} is not better than {} by {} or more",
                self.x.label,
                self.y.label,
                short(margin)
            ),
        }
    }

    /// The direction of Welch's test of means at α = 0.05 one-sided, when
    /// testable.
    pub fn mean_direction(&self) -> Option<Direction> {
        self.welch.map(|w| {
            if w.p_greater < ALPHA {
                Direction::Better
            } else if w.p_less() < ALPHA {
                Direction::Worse
            } else {
                Direction::NoDifference
            }
        })
    }

    /// Where the test of means and the IQM's interval disagree, in words:
    /// the result then rests on a few runs (diverged runs pull the mean).
    pub fn disagreement(&self) -> Option<String> {
        let (d, m) = (self.direction?, self.mean_direction()?);
        if d == m {
            return None;
        }
        let word = |d: Direction| match d {
            Direction::Better => "better",
            Direction::Worse => "worse",
            Direction::NoDifference => "no different",
        };
        Some(format!(
            "{} against {}: by the IQM {} is {}, by Welch's test of means {}: the means are \
             moved by a few runs{}",
            self.x.label,
            self.y.label,
            self.x.label,
            word(d),
            word(m),
            match self.diverged {
                Some([a, b]) if a.diverged + b.diverged > 0 => format!(
                    " ({} and {} of their runs diverged)",
                    a.diverged, b.diverged
                ),
                _ => String::new(),
            }
        ))
    }
}

/// A short number for the margin in text (`0.02`, `50`).
fn short(v: f64) -> String {
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A finding's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The deciding comparisons agree with the finding.
    Holds,
    /// The deciding comparisons say the opposite.
    Contradicted,
    /// The tests do not decide.
    Inconclusive,
    /// The sweep cannot test it.
    NotTestable,
}

impl Verdict {
    /// The verdict in words.
    pub fn name(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::Contradicted => "contradicted",
            Self::Inconclusive => "inconclusive",
            Self::NotTestable => "not testable",
        }
    }
}

/// How deciding comparisons make a verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Holds iff every one agrees; contradicted iff one contradicts.
    All,
    /// Holds iff one agrees and none contradicts; contradicted iff one
    /// contradicts and none agrees.
    Any,
}

impl Rule {
    /// The rule's name in `findings.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::All => "all",
            Self::Any => "any",
        }
    }

    /// The verdict of `cs`' deciding, testable comparisons.
    pub fn apply(self, cs: &[Comparison]) -> Verdict {
        let deciding: Vec<Outcome> = cs
            .iter()
            .filter(|c| c.decides && c.outcome != Outcome::NotTestable)
            .map(|c| c.outcome)
            .collect();
        let supported = deciding.contains(&Outcome::Supported);
        let contradicted = deciding.contains(&Outcome::Contradicted);
        match self {
            _ if deciding.is_empty() => Verdict::NotTestable,
            Self::All if contradicted => Verdict::Contradicted,
            Self::All if deciding.iter().all(|&o| o == Outcome::Supported) => Verdict::Holds,
            Self::Any if supported && !contradicted => Verdict::Holds,
            Self::Any if contradicted && !supported => Verdict::Contradicted,
            _ => Verdict::Inconclusive,
        }
    }
}

/// A finding read by the paper's own criterion (finding 2: each
/// algorithm's best τ).
#[derive(Clone, Debug, PartialEq)]
pub struct Criterion {
    /// The verdict by that criterion.
    pub verdict: Verdict,
    /// What it rests on, in words.
    pub text: String,
}

/// One of the paper's findings, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// 1 to 4.
    pub number: u32,
    /// The paper's claim.
    pub claim: &'static str,
    /// How the verdict is reached from the comparisons, in words.
    pub rule_text: &'static str,
    /// The rule.
    pub rule: Rule,
    /// The comparisons.
    pub comparisons: Vec<Comparison>,
    /// The verdict.
    pub verdict: Verdict,
    /// The verdict by the paper's own criterion, where it differs in kind
    /// (finding 2).
    pub paper_criterion: Option<Criterion>,
}

impl Finding {
    /// The deciding comparisons' results, joined: `INAC is worse than AC;
    /// no clear difference between INAC-S and AC-S`.
    pub fn summary(&self) -> String {
        self.comparisons
            .iter()
            .filter(|c| c.decides)
            .map(Comparison::result_text)
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// The deciding comparisons in the family (the Bonferroni m).
    pub fn family(&self) -> usize {
        self.comparisons.iter().filter(|c| c.decides).count()
    }

    /// What would change the verdict, in words (the rule's turning point).
    pub fn what_would_change(&self) -> String {
        let deciding: Vec<&Comparison> = self
            .comparisons
            .iter()
            .filter(|c| c.decides && c.outcome != Outcome::NotTestable)
            .collect();
        let agree = deciding
            .iter()
            .filter(|c| c.outcome == Outcome::Supported)
            .count();
        let against = deciding
            .iter()
            .filter(|c| c.outcome == Outcome::Contradicted)
            .count();
        let n = deciding.len();
        match (self.rule, self.verdict) {
            (_, Verdict::NotTestable) => {
                "a sweep with both sides of a deciding comparison would test it".into()
            }
            (Rule::All, Verdict::Holds) => format!(
                "it becomes inconclusive if any of the {n} deciding interval(s) reaches the \
                 claim's boundary, contradicted if one crosses to the other side"
            ),
            (Rule::All, Verdict::Contradicted) => format!(
                "{against} deciding comparison(s) contradict it; it stays contradicted while any does"
            ),
            (Rule::All, _) => format!(
                "{agree} of {n} deciding comparison(s) agree; it holds when all do, and is \
                 contradicted if one contradicts"
            ),
            (Rule::Any, Verdict::Holds) => format!(
                "{agree} of {n} comparison(s) agree; it becomes inconclusive if none does, or if \
                 one contradicts"
            ),
            (Rule::Any, Verdict::Contradicted) => {
                "it stays contradicted while a comparison contradicts it and none agrees".into()
            }
            (Rule::Any, _) => format!(
                "{agree} agree and {against} contradict of {n}; it holds if one agrees and none \
                 contradicts, and is contradicted in the mirror case"
            ),
        }
    }
}

/// One side's runs, when the sweep has them.
pub type Samples<'a> = &'a dyn Fn(usize) -> Option<&'a ConfigStats>;

/// The bootstrap stream of the ordered pair (x, y) of configurations,
/// x·0x9e3779b9 ⊕ y (mod 2³²): a stream of its own for every ordered pair
/// of a sweep of up to 4,096 configurations (`report_rules.rs` checks
/// 1,024), so that no two comparisons share their resamples.
pub fn pair_stream(x: usize, y: usize) -> u32 {
    (x as u32).wrapping_mul(0x9e37_79b9) ^ (y as u32)
}

/// Tests `x` against `y` for `claim` on the runs `samples(config)` gives
/// (the sweep's runs, or the confirmation runs), its decision interval at
/// [`level`]`(family)`.
pub fn compare_on(
    samples: Samples<'_>,
    x: Side,
    y: Side,
    claim: Claim,
    decides: bool,
    family: usize,
) -> Comparison {
    let family = if decides { family.max(1) } else { 1 };
    let level = level(family);
    let sides = match (x.config.and_then(samples), y.config.and_then(samples)) {
        (Some(a), Some(b)) if a.scores.len() == b.scores.len() && a.scores.len() >= 2 => {
            Some((a, b))
        }
        _ => None,
    };
    let key = match (x.config, y.config) {
        (Some(a), Some(b)) => pair_stream(a, b),
        _ => 0,
    };
    let delta = sides.and_then(|(a, b)| paired_interval(&a.scores, &b.scores, key, level, iqm_gap));
    let poi = sides.and_then(|(a, b)| {
        paired_interval(&a.scores, &b.scores, key, 1.0 - ALPHA, |p, q| {
            probability_of_improvement(p, q).unwrap_or(0.5)
        })
    });
    let welch = sides.and_then(|(a, b)| welch_greater(&a.scores, &b.scores));
    let diverged = sides.map(|(a, b)| {
        [a, b].map(|s| Diverged {
            diverged: s.diverged,
            runs: s.scores.len(),
        })
    });
    let direction = delta.map(|d| {
        if d.lo > 0.0 {
            Direction::Better
        } else if d.hi < 0.0 {
            Direction::Worse
        } else {
            Direction::NoDifference
        }
    });
    let outcome = match (delta, direction, claim) {
        (Some(_), Some(Direction::Better), Claim::Greater) => Outcome::Supported,
        (Some(_), Some(Direction::Worse), Claim::Greater) => Outcome::Contradicted,
        (Some(_), Some(Direction::NoDifference), Claim::Greater) => Outcome::Inconclusive,
        (Some(d), Some(_), Claim::NotGreater { margin }) if d.hi < margin => Outcome::Supported,
        (Some(_), Some(Direction::Better), Claim::NotGreater { .. }) => Outcome::Contradicted,
        (Some(_), Some(_), Claim::NotGreater { .. }) => Outcome::Inconclusive,
        _ => Outcome::NotTestable,
    };
    Comparison {
        x,
        y,
        claim,
        decides,
        family,
        level,
        delta,
        poi,
        diverged,
        welch,
        direction,
        outcome,
        note: None,
    }
}

/// [`compare_on`] over `stats`, indexed by configuration.
pub fn compare(
    stats: &[ConfigStats],
    x: Side,
    y: Side,
    claim: Claim,
    decides: bool,
    family: usize,
) -> Comparison {
    compare_on(&|c| stats.get(c), x, y, claim, decides, family)
}

/// The configurations the findings compare, chosen on `stats` (the sweep's
/// runs): each algorithm's best and, per algorithm, its best with τ > 1 and
/// with τ = 1; ascending, without repeats.
pub fn compared_configs(configs: &[ConfigRow], stats: &[ConfigStats]) -> Vec<usize> {
    // An algorithm's best is its best with τ > 1 or its best with τ = 1
    // (a spec's τ is at least 1): the two cover it.
    let mut out = Vec::new();
    for alg in Algorithm::ALL {
        out.extend(best_where(configs, stats, |c| {
            c.algorithm == alg && c.tau > 1.0
        }));
        out.extend(best_where(configs, stats, |c| {
            c.algorithm == alg && c.tau == 1.0
        }));
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The four findings on a sweep of `task` (worst score `worst`), selected
/// and tested on the sweep's runs (`stats`).
pub fn findings(
    task: Task,
    worst: f64,
    configs: &[ConfigRow],
    stats: &[ConfigStats],
) -> Vec<Finding> {
    findings_on(task, worst, configs, stats, &|c| stats.get(c))
}

/// Whether finding 2's comparison of `alg` is the paper's exception (INAC-S
/// on mountain car does best without traces), shown but not deciding.
fn is_exception(task: Task, alg: Algorithm) -> bool {
    task == Task::MountainCar && alg == Algorithm::INACS
}

/// Finding 2 by the paper's criterion: each algorithm's best configuration
/// (chosen on the selection runs) has τ > 1, the exception aside.
fn best_tau_criterion(task: Task, configs: &[ConfigRow], stats: &[ConfigStats]) -> Criterion {
    let mut parts = Vec::new();
    let mut at_one = Vec::new();
    let mut any = false;
    for alg in Algorithm::ALL {
        let Some(b) = best_where(configs, stats, |c| c.algorithm == alg) else {
            continue;
        };
        let tau = configs[b].tau;
        let exception = is_exception(task, alg);
        parts.push(format!(
            "{} {}{}",
            alg.name(),
            tau,
            if exception { " (the exception)" } else { "" }
        ));
        if !exception {
            any = true;
            if tau <= 1.0 {
                at_one.push(alg.name());
            }
        }
    }
    let verdict = if !any {
        Verdict::NotTestable
    } else if at_one.is_empty() {
        Verdict::Holds
    } else {
        Verdict::Contradicted
    };
    let text = format!(
        "each algorithm's best τ on the selection runs: {}{}",
        parts.join(", "),
        if at_one.is_empty() {
            String::new()
        } else {
            format!("; τ = 1 is best for {}", at_one.join(", "))
        }
    );
    Criterion { verdict, text }
}

/// The four findings: the configurations compared chosen on `selection`
/// (the sweep's runs), the tests run on `samples(config)`.
pub fn findings_on(
    task: Task,
    worst: f64,
    configs: &[ConfigRow],
    selection: &[ConfigStats],
    samples: Samples<'_>,
) -> Vec<Finding> {
    use Algorithm::{A, AC, ACS, INAC, INACS};
    let stats = selection;
    let best = |alg: Algorithm| best_where(configs, stats, |c| c.algorithm == alg);
    let side = |alg: Algorithm| Side {
        label: alg.name().to_string(),
        config: best(alg),
    };
    let cmp = |x, y, claim, decides, m| compare_on(samples, x, y, claim, decides, m);

    // 1. A critic improves on A: one deciding comparison.
    let mut c1 = vec![cmp(side(AC), side(A), Claim::Greater, true, 1)];
    for alg in [ACS, INAC, INACS] {
        c1.push(cmp(side(alg), side(A), Claim::Greater, false, 1));
    }

    // 2. The best τ is greater than 1: one deciding comparison per
    // algorithm of the sweep but the exception.
    let present: Vec<Algorithm> = Algorithm::ALL
        .into_iter()
        .filter(|&a| configs.iter().any(|c| c.algorithm == a))
        .collect();
    let m2 = present.iter().filter(|&&a| !is_exception(task, a)).count();
    let mut c2 = Vec::new();
    for &alg in &present {
        let traces = Side {
            label: format!("{} (τ > 1)", alg.name()),
            config: best_where(configs, stats, |c| c.algorithm == alg && c.tau > 1.0),
        };
        let none = Side {
            label: format!("{} (τ = 1)", alg.name()),
            config: best_where(configs, stats, |c| c.algorithm == alg && c.tau == 1.0),
        };
        let exception = is_exception(task, alg);
        let mut c = cmp(traces, none, Claim::Greater, !exception, m2);
        if exception {
            let here = match best(alg).map(|b| configs[b].tau) {
                Some(t) if t > 1.0 => {
                    format!("; acrl's best INAC-S here has τ = {t}, the opposite")
                }
                Some(_) => "; acrl's best INAC-S here has τ = 1 too".into(),
                None => String::new(),
            };
            c.note = Some(format!(
                "the paper's exception: its best INAC-S on mountain car has τ = 1{here}"
            ));
        }
        c2.push(c);
    }

    // 3. σ² scaling improves performance: two deciding comparisons.
    let c3 = vec![
        cmp(side(ACS), side(AC), Claim::Greater, true, 2),
        cmp(side(INACS), side(INAC), Claim::Greater, true, 2),
    ];

    // 4. The natural gradient does not improve performance, by a margin.
    let not_greater = Claim::NotGreater {
        margin: margin(task, worst),
    };
    let c4 = vec![
        cmp(side(INAC), side(AC), not_greater, true, 2),
        cmp(side(INACS), side(ACS), not_greater, true, 2),
    ];

    let finding = |number, claim, rule_text, rule: Rule, comparisons: Vec<Comparison>| Finding {
        number,
        claim,
        rule_text,
        rule,
        verdict: rule.apply(&comparisons),
        comparisons,
        paper_criterion: None,
    };
    let mut f2 = finding(
        2,
        "the best τ is greater than 1 for each algorithm (\"almost always with eligibility \
         traces\"; the exception: INAC-S on mountain car)",
        "rule all: holds iff, for every algorithm but the paper's exception, its best \
         configuration with τ > 1 is better than its best with τ = 1 (Δ's interval above 0); \
         contradicted iff one is worse (below 0)",
        Rule::All,
        c2,
    );
    f2.paper_criterion = Some(best_tau_criterion(task, configs, stats));
    vec![
        finding(
            1,
            "a critic improves on A (\"a critic drastically improved the performance\")",
            "rule all, one deciding comparison: holds iff AC is better than A (A is AC without \
             its critic; Δ's interval above 0), contradicted iff worse (below 0); the other \
             critic algorithms against A are context",
            Rule::All,
            c1,
        ),
        f2,
        finding(
            3,
            "σ² scaling improves performance (\"often\", \"particularly on the pendulum\")",
            "rule any: holds iff AC-S is better than AC or INAC-S than INAC (Δ's interval above \
             0) and neither is worse; contradicted iff one is worse and neither better",
            Rule::Any,
            c3,
        ),
        finding(
            4,
            "the natural gradient does not improve performance (INAC vs AC, INAC-S vs AC-S)",
            "rule all, with a margin δ: holds iff neither INAC nor INAC-S is better than AC or \
             AC-S by δ or more (Δ's interval wholly below δ); contradicted iff one is better \
             (above 0)",
            Rule::All,
            c4,
        ),
    ]
}
