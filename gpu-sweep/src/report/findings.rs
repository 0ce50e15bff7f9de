//! The paper's four findings (Section V), each decided by one-sided Welch
//! t-tests at α = 0.05 over the runs' scores of the best configurations
//! ([`super::select`]).
//!
//! **Selection and testing.** The configurations compared (each
//! algorithm's best, and for finding 2 its best with τ > 1 and with τ = 1)
//! are always chosen on the sweep's runs. The tests run either on those same
//! runs (*in-sample*: optimistic, since the winner of many configurations
//! is partly the luckiest) or, with `acrl report --confirm N`, on N fresh
//! runs of the chosen configurations only ([`super::confirm`]).
//!
//! **A comparison** of X against Y has a *result*, in words: "X is better
//! than Y" when the one-sided p-value of "mean X > mean Y" is below α, "X is
//! worse than Y" when that of "mean X < mean Y" is, "no significant
//! difference between X and Y" otherwise. Its *outcome* says what the result
//! means for the finding's claim: for a claim "X > Y", better agrees,
//! worse contradicts, no difference decides nothing; for a claim "X is not
//! better than Y" (finding 4), better contradicts and either of the others
//! agrees. A comparison is **not testable** when the sweep lacks one side or
//! a side has fewer than two runs.
//!
//! **A verdict** is one of *holds*, *contradicted*, *inconclusive* (or *not
//! testable*):
//!
//! 1. *A critic improves on A.* AC against A decides it (A is AC without
//!    its critic, α_v = 0); AC-S, INAC and INAC-S against A are context.
//! 2. *The best τ is greater than 1.* For each algorithm, its best τ > 1
//!    configuration against its best τ = 1 one. Holds iff every deciding
//!    comparison agrees, contradicted iff one contradicts; INAC-S on
//!    mountain car, the paper's own exception, is shown but does not decide.
//! 3. *σ² scaling improves performance* ("often"). AC-S against AC and
//!    INAC-S against INAC. Holds iff at least one agrees and none
//!    contradicts; contradicted iff one contradicts and none agrees.
//! 4. *The natural gradient does not improve performance.* INAC against
//!    AC, INAC-S against AC-S: holds iff neither natural-gradient algorithm
//!    is significantly better, contradicted iff one is. (A finding that
//!    something does *not* improve cannot come out inconclusive under this
//!    rule; the report says per comparison whether the natural gradient was
//!    significantly worse or only not significantly different, and how large
//!    an improvement the runs could have detected.)
//!
//! Caveats, printed with the report: the tests are not corrected for
//! multiple comparisons, and diverged runs make the score distributions
//! skewed, which Welch's test tolerates only approximately (hence the
//! interquartile means beside it, [`super::bootstrap`]).

use acrl_reference::algorithm::Algorithm;

use super::bootstrap::{Interval, iqm_difference};
use super::read::ConfigRow;
use super::select::{ConfigStats, best_where};
use super::stats::{Welch, t_quantile, welch_greater};
use crate::experiment::Task;

/// The significance level of every test.
pub const ALPHA: f64 = 0.05;

/// What a comparison claims.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Claim {
    /// The first side performs better.
    Greater,
    /// The first side does not perform better.
    NotGreater,
}

/// What a test found, whatever was claimed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// The first side is significantly better.
    Better,
    /// The first side is significantly worse.
    Worse,
    /// Neither one-sided test is significant.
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
    /// A side is missing, or has fewer than two runs.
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

/// One statistical comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// The first side.
    pub x: Side,
    /// The second side.
    pub y: Side,
    /// What is claimed of x against y.
    pub claim: Claim,
    /// Welch's test of "mean x > mean y", when testable.
    pub welch: Option<Welch>,
    /// IQM(x) − IQM(y) with its stratified-bootstrap 95 % interval.
    pub iqm_diff: Option<Interval>,
    /// What the test found, when testable.
    pub direction: Option<Direction>,
    /// What that means for the claim.
    pub outcome: Outcome,
    /// Whether it decides the finding (else it is shown for context).
    pub decides: bool,
    /// A remark (the paper's exception).
    pub note: Option<String>,
}

impl Comparison {
    /// The result in words: `INAC is worse than AC`, `AC is better than A`,
    /// `no significant difference between AC (τ > 1) and AC (τ = 1)`.
    pub fn result_text(&self) -> String {
        let (x, y) = (&self.x.label, &self.y.label);
        match self.direction {
            Some(Direction::Better) => format!("{x} is better than {y}"),
            Some(Direction::Worse) => format!("{x} is worse than {y}"),
            Some(Direction::NoDifference) => {
                format!("no significant difference between {x} and {y}")
            }
            None => format!("{x} against {y}: not testable"),
        }
    }

    /// The claim as text: `AC is better than A`, `INAC is not better than AC`.
    pub fn claim_text(&self) -> String {
        let op = match self.claim {
            Claim::Greater => "is better than",
            Claim::NotGreater => "is not better than",
        };
        format!("{} {op} {}", self.x.label, self.y.label)
    }

    /// What would change this comparison's result, in words: the mean
    /// difference the test needs against the one observed, and (when no
    /// difference was found) about how many runs per side the observed
    /// difference would need at the observed spread.
    pub fn sensitivity_text(&self, fmt: &dyn Fn(f64) -> String) -> Option<String> {
        let w = self.welch?;
        if !w.t.is_finite() || w.df <= 0.0 {
            return Some(format!(
                "{}: no spread within either side, so any difference is decisive",
                self.result_text()
            ));
        }
        let diff = w.x.mean - w.y.mean;
        let se = (w.x.se * w.x.se + w.y.se * w.y.se).sqrt();
        let crit = t_quantile(1.0 - ALPHA, w.df) * se;
        let (x, y) = (&self.x.label, &self.y.label);
        Some(match self.direction? {
            Direction::Better => format!(
                "{x} − {y} = {} in mean; below {} (t₀.₉₅ × SE) it would no longer be significant",
                fmt(diff),
                fmt(crit)
            ),
            Direction::Worse => format!(
                "{x} − {y} = {} in mean; above −{} it would no longer be significant",
                fmt(diff),
                fmt(crit)
            ),
            Direction::NoDifference => {
                let n = (w.x.n + w.y.n) as f64 / 2.0;
                let runs = if diff == 0.0 {
                    "no number of runs would make a zero difference significant".to_string()
                } else {
                    // SE ∝ 1/√n: the runs per side at which |diff| = t·SE.
                    let need = (n * (crit / diff).powi(2)).ceil();
                    format!(
                        "at this spread about {need} runs per side would make a difference this large significant"
                    )
                };
                format!(
                    "{x} − {y} = {} in mean; significant beyond ±{}; {runs}",
                    fmt(diff),
                    fmt(crit)
                )
            }
        })
    }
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

/// One of the paper's findings, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// 1 to 4.
    pub number: u32,
    /// The paper's claim.
    pub claim: &'static str,
    /// How the verdict is reached from the comparisons.
    pub rule: &'static str,
    /// The comparisons.
    pub comparisons: Vec<Comparison>,
    /// The verdict.
    pub verdict: Verdict,
}

impl Finding {
    /// The deciding comparisons' results, joined: `INAC is worse than AC;
    /// no significant difference between INAC-S and AC-S`.
    pub fn summary(&self) -> String {
        self.comparisons
            .iter()
            .filter(|c| c.decides)
            .map(Comparison::result_text)
            .collect::<Vec<_>>()
            .join("; ")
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
        match (self.number, self.verdict) {
            (_, Verdict::NotTestable) => {
                "a sweep with both sides of a deciding comparison would test it".into()
            }
            (1, Verdict::Holds) | (1, Verdict::Contradicted) => {
                "the verdict changes if the AC–A difference loses its significance".into()
            }
            (1, _) => "it holds if AC becomes significantly better than A, and is contradicted \
                       if significantly worse"
                .into(),
            (2, Verdict::Holds) => format!(
                "it becomes inconclusive if any of the {n} deciding comparisons loses its \
                 significance, contradicted if one reverses"
            ),
            (2, Verdict::Contradicted) => format!(
                "{against} deciding comparison(s) favour τ = 1; it stays contradicted while any does"
            ),
            (2, _) => format!(
                "{agree} of {n} deciding comparisons favour τ > 1 significantly; it holds when all do"
            ),
            (3, Verdict::Holds) => format!(
                "{agree} comparison(s) favour σ² scaling significantly; it becomes inconclusive if \
                 none does, or if one reverses significantly"
            ),
            (3, Verdict::Contradicted) => {
                "it stays contradicted while a comparison favours the unscaled algorithm \
                 significantly and none the scaled one"
                    .into()
            }
            (3, _) => "it holds if one comparison favours σ² scaling significantly and none \
                       reverses; it is contradicted in the mirror case"
                .into(),
            (4, Verdict::Holds) => "it is contradicted if INAC or INAC-S becomes significantly \
                                    better than AC or AC-S"
                .into(),
            (4, _) => format!(
                "{against} natural-gradient algorithm(s) are significantly better; it holds when \
                 none is"
            ),
            _ => String::new(),
        }
    }
}

/// Tests `x` against `y` for `claim`, on the runs' scores in `stats`.
pub fn compare(stats: &[ConfigStats], x: Side, y: Side, claim: Claim, decides: bool) -> Comparison {
    compare_on(
        &|c| stats.get(c).map(|s| s.scores.as_slice()),
        x,
        y,
        claim,
        decides,
    )
}

/// Tests `x` against `y` for `claim` on the scores `scores(config)` gives
/// (the sweep's runs, or the confirmation runs).
pub fn compare_on<'a>(
    scores: &'a dyn Fn(usize) -> Option<&'a [f64]>,
    x: Side,
    y: Side,
    claim: Claim,
    decides: bool,
) -> Comparison {
    let sides = match (x.config.and_then(scores), y.config.and_then(scores)) {
        (Some(a), Some(b)) => Some((a, b)),
        _ => None,
    };
    let welch = sides.and_then(|(a, b)| welch_greater(a, b));
    let key = match (x.config, y.config) {
        // A stream per ordered pair of configurations.
        (Some(a), Some(b)) => (a as u32).wrapping_mul(0x9e37_79b9) ^ (b as u32),
        _ => 0,
    };
    let iqm_diff = sides.and_then(|(a, b)| iqm_difference(a, b, key));
    let direction = welch.map(|w| {
        if w.p_greater < ALPHA {
            Direction::Better
        } else if w.p_less() < ALPHA {
            Direction::Worse
        } else {
            Direction::NoDifference
        }
    });
    let outcome = match (direction, claim) {
        (None, _) => Outcome::NotTestable,
        (Some(Direction::Better), Claim::Greater) => Outcome::Supported,
        (Some(Direction::Worse), Claim::Greater) => Outcome::Contradicted,
        (Some(Direction::NoDifference), Claim::Greater) => Outcome::Inconclusive,
        (Some(Direction::Better), Claim::NotGreater) => Outcome::Contradicted,
        (Some(_), Claim::NotGreater) => Outcome::Supported,
    };
    Comparison {
        x,
        y,
        claim,
        welch,
        iqm_diff,
        direction,
        outcome,
        decides,
        note: None,
    }
}

/// Every deciding comparison must agree (not-testable ones aside).
fn all_rule(cs: &[Comparison]) -> Verdict {
    let deciding: Vec<Outcome> = cs
        .iter()
        .filter(|c| c.decides && c.outcome != Outcome::NotTestable)
        .map(|c| c.outcome)
        .collect();
    if deciding.is_empty() {
        Verdict::NotTestable
    } else if deciding.contains(&Outcome::Contradicted) {
        Verdict::Contradicted
    } else if deciding.iter().all(|&o| o == Outcome::Supported) {
        Verdict::Holds
    } else {
        Verdict::Inconclusive
    }
}

/// At least one deciding comparison agrees and none contradicts.
fn any_rule(cs: &[Comparison]) -> Verdict {
    let deciding: Vec<Outcome> = cs
        .iter()
        .filter(|c| c.decides && c.outcome != Outcome::NotTestable)
        .map(|c| c.outcome)
        .collect();
    let supported = deciding.contains(&Outcome::Supported);
    let contradicted = deciding.contains(&Outcome::Contradicted);
    if deciding.is_empty() {
        Verdict::NotTestable
    } else if supported && !contradicted {
        Verdict::Holds
    } else if contradicted && !supported {
        Verdict::Contradicted
    } else {
        Verdict::Inconclusive
    }
}

/// The configurations the findings compare, chosen on `stats` (the sweep's
/// runs): each algorithm's best and, per algorithm, its best with τ > 1 and
/// with τ = 1; ascending, without repeats.
pub fn compared_configs(configs: &[ConfigRow], stats: &[ConfigStats]) -> Vec<usize> {
    let mut out = Vec::new();
    for alg in Algorithm::ALL {
        out.extend(best_where(configs, stats, |c| c.algorithm == alg));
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

/// The four findings on a sweep of `task`, selected and tested on the
/// sweep's runs (`stats`).
pub fn findings(task: Task, configs: &[ConfigRow], stats: &[ConfigStats]) -> Vec<Finding> {
    findings_on(task, configs, stats, &|c| {
        stats.get(c).map(|s| s.scores.as_slice())
    })
}

/// The four findings: the configurations compared chosen on `selection`
/// (the sweep's runs), the tests run on `scores(config)`.
pub fn findings_on<'a>(
    task: Task,
    configs: &[ConfigRow],
    selection: &[ConfigStats],
    scores: &'a dyn Fn(usize) -> Option<&'a [f64]>,
) -> Vec<Finding> {
    use Algorithm::{A, AC, ACS, INAC, INACS};
    let stats = selection;
    let best = |alg: Algorithm| best_where(configs, stats, |c| c.algorithm == alg);
    let side = |alg: Algorithm| Side {
        label: alg.name().to_string(),
        config: best(alg),
    };
    let cmp = |x, y, claim, decides| compare_on(scores, x, y, claim, decides);

    // 1. A critic improves on A.
    let mut c1 = vec![cmp(side(AC), side(A), Claim::Greater, true)];
    for alg in [ACS, INAC, INACS] {
        c1.push(cmp(side(alg), side(A), Claim::Greater, false));
    }
    let v1 = match c1[0].outcome {
        Outcome::Supported => Verdict::Holds,
        Outcome::Contradicted => Verdict::Contradicted,
        Outcome::Inconclusive => Verdict::Inconclusive,
        Outcome::NotTestable => Verdict::NotTestable,
    };

    // 2. The best τ is greater than 1.
    let mut c2 = Vec::new();
    for alg in Algorithm::ALL {
        if !configs.iter().any(|c| c.algorithm == alg) {
            continue;
        }
        let traces = Side {
            label: format!("{} (τ > 1)", alg.name()),
            config: best_where(configs, stats, |c| c.algorithm == alg && c.tau > 1.0),
        };
        let none = Side {
            label: format!("{} (τ = 1)", alg.name()),
            config: best_where(configs, stats, |c| c.algorithm == alg && c.tau == 1.0),
        };
        let exception = task == Task::MountainCar && alg == INACS;
        let mut c = cmp(traces, none, Claim::Greater, !exception);
        if exception {
            c.note =
                Some("the paper's exception: its best INAC-S on mountain car has τ = 1".into());
        }
        c2.push(c);
    }
    let v2 = all_rule(&c2);

    // 3. σ² scaling improves performance.
    let c3 = vec![
        cmp(side(ACS), side(AC), Claim::Greater, true),
        cmp(side(INACS), side(INAC), Claim::Greater, true),
    ];
    let v3 = any_rule(&c3);

    // 4. INAC is not better than AC.
    let c4 = vec![
        cmp(side(INAC), side(AC), Claim::NotGreater, true),
        cmp(side(INACS), side(ACS), Claim::NotGreater, true),
    ];
    let v4 = all_rule(&c4);

    vec![
        Finding {
            number: 1,
            claim: "a critic improves on A (\"a critic drastically improved the performance\")",
            rule: "holds iff AC is significantly better than A (A is AC without its critic), \
                   contradicted iff significantly worse; the other critic algorithms against A \
                   are shown for context",
            comparisons: c1,
            verdict: v1,
        },
        Finding {
            number: 2,
            claim: "the best τ is greater than 1 for each algorithm (\"almost always with \
                    eligibility traces\"; the exception: INAC-S on mountain car)",
            rule: "holds iff, for every algorithm but the paper's exception, its best \
                   configuration with τ > 1 is significantly better than its best with τ = 1; \
                   contradicted iff one is significantly worse",
            comparisons: c2,
            verdict: v2,
        },
        Finding {
            number: 3,
            claim: "σ² scaling improves performance (\"often\", \"particularly on the pendulum\")",
            rule: "holds iff AC-S is significantly better than AC or INAC-S than INAC, and \
                   neither is significantly worse; contradicted in the mirror case",
            comparisons: c3,
            verdict: v3,
        },
        Finding {
            number: 4,
            claim: "the natural gradient does not improve performance (INAC vs AC, INAC-S vs AC-S)",
            rule: "holds iff neither INAC nor INAC-S is significantly better than AC or AC-S; \
                   contradicted iff one is",
            comparisons: c4,
            verdict: v4,
        },
    ]
}
