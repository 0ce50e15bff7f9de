//! The paper's four findings (Section V), each decided by one-sided Welch
//! t-tests at α = 0.05 over the runs' scores of the best configurations
//! ([`super::select`]).
//!
//! A comparison "X > Y" is **supported** when the one-sided p-value of
//! "mean X > mean Y" is below α, **contradicted** when that of "mean X <
//! mean Y" is, and **inconclusive** otherwise; "X ≯ Y" (finding 4) is
//! supported unless "X > Y" is significant. A comparison is **not testable**
//! when the sweep lacks one side or has fewer than two runs.
//!
//! 1. *A critic improves on A.* AC > A decides it (A is AC without its
//!    critic, α_v = 0); AC-S, INAC and INAC-S against A are shown beside it.
//!    Holds iff AC > A is supported.
//! 2. *The best τ is greater than 1.* For each algorithm, the best
//!    configuration with τ > 1 against the best with τ = 1. Holds iff every
//!    algorithm's comparison is supported, except INAC-S on mountain car,
//!    the paper's own exception, which is shown but does not decide.
//! 3. *σ² scaling improves performance.* AC-S > AC and INAC-S > INAC. The
//!    paper says "often": holds iff at least one is supported and none is
//!    contradicted; does not hold iff one is contradicted and none supported.
//! 4. *INAC is not better than AC.* INAC ≯ AC and INAC-S ≯ AC-S: holds iff
//!    neither natural-gradient algorithm is significantly better.
//!
//! Caveats, printed with the report: the best configurations are chosen on
//! the same runs that are tested (the winner's curse favours whichever
//! algorithm had more configurations to choose from), the tests are not
//! corrected for multiple comparisons, and diverged runs make the score
//! distributions skewed, which Welch's test tolerates only approximately.

use acrl_reference::algorithm::Algorithm;

use super::read::ConfigRow;
use super::select::{ConfigStats, best_where};
use super::stats::{Welch, welch_greater};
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

/// A comparison's result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The claim holds at level α.
    Supported,
    /// The opposite is significant at level α.
    Contradicted,
    /// Neither.
    Inconclusive,
    /// A side is missing, or has fewer than two runs.
    NotTestable,
}

impl Outcome {
    /// The outcome in words.
    pub fn name(self) -> &'static str {
        match self {
            Self::Supported => "supported",
            Self::Contradicted => "contradicted",
            Self::Inconclusive => "inconclusive",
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
    /// The result.
    pub outcome: Outcome,
    /// Whether it decides the finding (else it is shown for context).
    pub decides: bool,
    /// A remark (the paper's exception).
    pub note: Option<String>,
}

impl Comparison {
    /// The claim as text: `AC > A`, `INAC ≯ AC`.
    pub fn claim_text(&self) -> String {
        let op = match self.claim {
            Claim::Greater => ">",
            Claim::NotGreater => "≯",
        };
        format!("{} {op} {}", self.x.label, self.y.label)
    }
}

/// A finding's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The deciding comparisons say so.
    Holds,
    /// The deciding comparisons say the opposite.
    DoesNotHold,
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
            Self::DoesNotHold => "does not hold",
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

/// Tests `x` against `y` for `claim`.
pub fn compare(stats: &[ConfigStats], x: Side, y: Side, claim: Claim, decides: bool) -> Comparison {
    let welch = match (x.config, y.config) {
        (Some(a), Some(b)) => welch_greater(&stats[a].scores, &stats[b].scores),
        _ => None,
    };
    let outcome = match welch {
        None => Outcome::NotTestable,
        Some(w) => {
            let greater = w.p_greater < ALPHA;
            let less = w.p_less() < ALPHA;
            match claim {
                Claim::Greater if greater => Outcome::Supported,
                Claim::Greater if less => Outcome::Contradicted,
                Claim::Greater => Outcome::Inconclusive,
                Claim::NotGreater if greater => Outcome::Contradicted,
                Claim::NotGreater => Outcome::Supported,
            }
        }
    };
    Comparison {
        x,
        y,
        claim,
        welch,
        outcome,
        decides,
        note: None,
    }
}

/// Every deciding comparison must be supported (not-testable ones aside).
fn all_rule(cs: &[Comparison]) -> Verdict {
    let deciding: Vec<Outcome> = cs
        .iter()
        .filter(|c| c.decides && c.outcome != Outcome::NotTestable)
        .map(|c| c.outcome)
        .collect();
    if deciding.is_empty() {
        Verdict::NotTestable
    } else if deciding.contains(&Outcome::Contradicted) {
        Verdict::DoesNotHold
    } else if deciding.iter().all(|&o| o == Outcome::Supported) {
        Verdict::Holds
    } else {
        Verdict::Inconclusive
    }
}

/// At least one deciding comparison supported and none contradicted.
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
        Verdict::DoesNotHold
    } else {
        Verdict::Inconclusive
    }
}

/// The four findings on a sweep of `task`.
pub fn findings(task: Task, configs: &[ConfigRow], stats: &[ConfigStats]) -> Vec<Finding> {
    use Algorithm::{A, AC, ACS, INAC, INACS};
    let best = |alg: Algorithm| best_where(configs, stats, |c| c.algorithm == alg);
    let side = |alg: Algorithm| Side {
        label: alg.name().to_string(),
        config: best(alg),
    };

    // 1. A critic improves on A.
    let mut c1 = vec![compare(stats, side(AC), side(A), Claim::Greater, true)];
    for alg in [ACS, INAC, INACS] {
        c1.push(compare(stats, side(alg), side(A), Claim::Greater, false));
    }
    let v1 = match c1[0].outcome {
        Outcome::Supported => Verdict::Holds,
        Outcome::Contradicted => Verdict::DoesNotHold,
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
        let mut c = compare(stats, traces, none, Claim::Greater, !exception);
        if exception {
            c.note =
                Some("the paper's exception: its best INAC-S on mountain car has τ = 1".into());
        }
        c2.push(c);
    }
    let v2 = all_rule(&c2);

    // 3. σ² scaling improves performance.
    let c3 = vec![
        compare(stats, side(ACS), side(AC), Claim::Greater, true),
        compare(stats, side(INACS), side(INAC), Claim::Greater, true),
    ];
    let v3 = any_rule(&c3);

    // 4. INAC is not better than AC.
    let c4 = vec![
        compare(stats, side(INAC), side(AC), Claim::NotGreater, true),
        compare(stats, side(INACS), side(ACS), Claim::NotGreater, true),
    ];
    let v4 = all_rule(&c4);

    vec![
        Finding {
            number: 1,
            claim: "a critic improves on A (\"a critic drastically improved the performance\")",
            rule: "holds iff AC > A is supported (A is AC without its critic); the other \
                   critic algorithms against A are shown for context",
            comparisons: c1,
            verdict: v1,
        },
        Finding {
            number: 2,
            claim: "the best τ is greater than 1 for each algorithm (\"almost always with \
                    eligibility traces\"; the exception: INAC-S on mountain car)",
            rule: "holds iff, for every algorithm but the paper's exception, its best \
                   configuration with τ > 1 beats its best with τ = 1",
            comparisons: c2,
            verdict: v2,
        },
        Finding {
            number: 3,
            claim: "σ² scaling improves performance (\"often\", \"particularly on the pendulum\")",
            rule: "holds iff AC-S > AC or INAC-S > INAC is supported and neither is contradicted",
            comparisons: c3,
            verdict: v3,
        },
        Finding {
            number: 4,
            claim: "the natural gradient does not improve performance (INAC vs AC, INAC-S vs AC-S)",
            rule: "holds iff neither INAC > AC nor INAC-S > AC-S is significant",
            comparisons: c4,
            verdict: v4,
        },
    ]
}
