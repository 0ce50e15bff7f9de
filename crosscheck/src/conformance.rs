//! A conformance driver: instead of checking the run a third party happened
//! to make, generate the cases that exercise every part of the equations —
//! each algorithm in each setting, λ from 0 to 0.99, γ < 1, σ² scaling,
//! episode starts, terminal and truncated transitions, extreme actions —
//! drive the third party's agent through them, judge every step against
//! the envelope, and shrink a departure to the smallest case that still
//! shows it, written as a trace `acrl crosscheck` reproduces.
//!
//! ## The protocol
//! The third party implements [`Implementation`]: a factory builds an agent
//! from a [`CaseConfig`] (all weights 0, r̄ = 0), and [`Implementation::step`]
//! takes one transition — features x of s, the action a, the reward r,
//! the features of s′ (`None`: terminal) and whether traces are cleared
//! first — and returns what the agent computed ([`Reported`]: before the
//! update v(s), μ(s), σ(s), δ; after it r̄ and the weight sums), each value
//! optional. Step sizes are as applied (no division by the active count);
//! the policy is σ = exp(u_σ·x), μ = u_μ·x (no offset, no floor).
//!
//! ## The cases
//! [`generate`] draws, from a seed: the algorithm (A, AC, AC-S, INAC,
//! INAC-S), the setting, σ² scaling (the algorithm's own, or another), γ
//! (1 in the average-reward setting; 1, 0.99, 0.9 or 0.5 in the
//! starting-state one), λ (0, 0.5, 0.9, 0.99), step sizes, 8 or 32
//! features with 1 to 5 active, and a sequence of steps: episodes of 3 to
//! 30 steps ending terminal or truncated (starting-state), rewards in
//! [−1, 1], actions a = μ + zσ at the reference's own policy with z
//! standard normal and, one step in ten, z = ±4 or ±8. A case is cut
//! before a step the reference cannot run (its update stops being finite)
//! or where its policy leaves 10⁻⁶ ≤ σ ≤ 10⁶, |μ| < 10⁴ (beyond, the
//! reference's exponent clamp and divergence rule decide, not the
//! equations, and rounding alone can take a correct implementation's σ to
//! infinity).
//!
//! ## Shrinking
//! A failing case is cut after its first departing step, then simplified
//! while it still fails: λ → 0, γ → 1, σ² scaling → none, the algorithm →
//! a simpler one (INAC-S → INAC → AC → A, AC-S → AC), one active feature
//! per step, and single steps removed, first to last. Each candidate is run
//! through the third party afresh; one the reference cannot run is skipped.

use acrl_reference::agent::{Agent, AgentConfig};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::mca::mix;
use acrl_reference::policy::SigmaScaling;

use crate::writer::{Line, agent_header};
use crate::{FileReport, Options, check_reader};

/// The configuration of one case (f64; step sizes as applied).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseConfig {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Which compatible features are × σ².
    pub sigma_scaling: SigmaScaling,
    /// Average reward or starting state.
    pub setting: Setting,
    /// γ.
    pub gamma: f64,
    /// λ.
    pub lambda: f64,
    /// The critic's step size (0 for A).
    pub alpha_v: f64,
    /// The actor's step size.
    pub alpha_u: f64,
    /// r̄'s step size (0 in the starting-state setting).
    pub alpha_r: f64,
    /// INAC's w step size.
    pub alpha_w: f64,
    /// The number of features.
    pub n_features: usize,
}

impl CaseConfig {
    /// The reference's configuration of this case.
    pub fn agent_config(&self) -> AgentConfig<f64> {
        let mut c = AgentConfig::<f64>::new(
            self.algorithm,
            self.setting,
            self.n_features,
            self.lambda,
            self.alpha_v,
            self.alpha_u,
            self.alpha_r,
        );
        c.sigma_scaling = self.sigma_scaling;
        c.gamma = self.gamma;
        c.alpha_w = self.alpha_w;
        c.policy.mean_offset = 0.0;
        c.policy.sigma_scale = 1.0;
        c.policy.sigma_epsilon = 0.0;
        c.policy.sigma_min = 0.0;
        c.trace_threshold = 0.0;
        c
    }

    /// The case in a few words.
    pub fn describe(&self) -> String {
        format!(
            "{} (σ² scaling {}), {}, γ = {}, λ = {}, α_v = {}, α_u = {}, α_r = {}, α_w = {}, {} features",
            self.algorithm.name(),
            self.sigma_scaling.name(),
            self.setting.name(),
            self.gamma,
            self.lambda,
            self.alpha_v,
            self.alpha_u,
            self.alpha_r,
            self.alpha_w,
            self.n_features
        )
    }
}

/// One transition of a case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseStep {
    /// Clear the traces before this step.
    pub episode_start: bool,
    /// Active features of s.
    pub x: Vec<u32>,
    /// The action.
    pub a: f64,
    /// The reward.
    pub r: f64,
    /// Active features of s′ (`None`: s′ is terminal).
    pub x_next: Option<Vec<u32>>,
    /// The episode is cut after this step (s′ is not terminal).
    pub truncated: bool,
}

/// A configuration and its steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The configuration.
    pub config: CaseConfig,
    /// The steps.
    pub steps: Vec<CaseStep>,
}

/// What the third party's agent computed at one step (each value optional:
/// report what you have).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reported {
    /// v(s), before the update.
    pub v: Option<f64>,
    /// μ(s), before the update.
    pub mu: Option<f64>,
    /// σ(s), before the update.
    pub sigma: Option<f64>,
    /// δ.
    pub delta: Option<f64>,
    /// r̄ after the update.
    pub r_bar: Option<f64>,
    /// Σ v after the update.
    pub sum_v: Option<f64>,
    /// Σ u_μ after the update.
    pub sum_u_mu: Option<f64>,
    /// Σ u_σ after the update.
    pub sum_u_sigma: Option<f64>,
    /// Σ w (INAC: w_μ then w_σ) after the update.
    pub sum_w: Option<f64>,
}

/// The third party's side of the protocol (module docs).
pub trait Implementation {
    /// One transition; returns the values computed, or why it could not
    /// (which stops [`run`]: an error is the third party's to fix, not a
    /// departure to shrink).
    fn step(&mut self, step: &CaseStep) -> Result<Reported, String>;
}

/// A departure, shrunk.
#[derive(Clone, Debug)]
pub struct Departure {
    /// Which generated case (0-based).
    pub case_index: usize,
    /// Its steps before shrinking.
    pub original_steps: usize,
    /// The smallest failing case found.
    pub case: Case,
    /// Its report.
    pub report: FileReport,
    /// Its trace, which `acrl crosscheck` reproduces (up to the step before
    /// `non_finite_step`, when that is set).
    pub trace: String,
    /// The step at which the implementation reported a value that is not
    /// finite (which JSON cannot hold) where the reference's is, if that is
    /// the departure.
    pub non_finite_step: Option<usize>,
}

/// What [`run`] found.
#[derive(Clone, Debug, Default)]
pub struct Conformance {
    /// Cases run.
    pub cases: usize,
    /// Steps run in all (before shrinking).
    pub steps: usize,
    /// The departures, one per failing case, shrunk.
    pub departures: Vec<Departure>,
}

/// A tiny counter-based generator for the cases (SplitMix64).
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix(self.0)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[(self.next() % items.len() as u64) as usize]
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.unit().max(1e-300), self.unit());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    fn features(&mut self, n: usize, m: usize) -> Vec<u32> {
        let mut x: Vec<u32> = Vec::with_capacity(m);
        while x.len() < m {
            let i = (self.next() % n as u64) as u32;
            if !x.contains(&i) {
                x.push(i);
            }
        }
        x
    }
}

/// The σ a case stays within: far from the exponent guard (σ = e⁷⁰⁰) and
/// from σ² underflowing, and short of the chaotic regime in which rounding
/// alone takes a correct implementation's σ to infinity where the
/// reference's stays finite (which JSON cannot record).
const SANE_SIGMA: std::ops::RangeInclusive<f64> = 1e-6..=1e6;

/// The |μ| a case stays below (the divergence rule's bound is 10⁶).
const SANE_MEAN: f64 = 1e4;

/// Case `index` of the stream `seed`, `steps` steps long (or shorter, where
/// the reference cannot go on).
pub fn generate(seed: u64, index: usize, steps: usize) -> Case {
    let mut d = Draw(mix(seed ^ mix(index as u64 + 1)));
    let algorithm = d.pick(&Algorithm::ALL);
    let setting = d.pick(&[Setting::AverageReward, Setting::StartingState]);
    let sigma_scaling = if d.unit() < 0.75 {
        algorithm.default_sigma_scaling()
    } else {
        d.pick(&[
            SigmaScaling::None,
            SigmaScaling::Both,
            SigmaScaling::MeanOnly,
        ])
    };
    let n_features = d.pick(&[8usize, 32]);
    let m = 1 + (d.next() % 5) as usize;
    let per = 1.0 / m as f64;
    let config = CaseConfig {
        algorithm,
        sigma_scaling,
        setting,
        gamma: match setting {
            Setting::AverageReward => 1.0,
            Setting::StartingState => d.pick(&[1.0, 0.99, 0.9, 0.5]),
        },
        lambda: d.pick(&[0.0, 0.5, 0.9, 0.99]),
        alpha_v: if algorithm == Algorithm::A {
            0.0
        } else {
            d.pick(&[0.05, 0.2]) * per
        },
        alpha_u: d.pick(&[0.005, 0.05]) * per,
        alpha_r: match setting {
            Setting::AverageReward => d.pick(&[0.01, 0.1]) * per,
            Setting::StartingState => 0.0,
        },
        alpha_w: d.pick(&[0.01, 0.1]) * per,
        n_features,
    };
    let mut reference = Agent::new(config.agent_config()).expect("a valid generated configuration");
    let mut out = Vec::with_capacity(steps);
    let mut episode_start = true;
    let mut left_in_episode = 3 + d.next() % 28;
    let mut x = d.features(n_features, m);
    for _ in 0..steps {
        let pi = reference.policy(&x);
        let z = if d.unit() < 0.1 {
            d.pick(&[4.0, -4.0, 8.0, -8.0])
        } else {
            d.normal()
        };
        let a = pi.mu + z * pi.sigma;
        let r = 2.0 * d.unit() - 1.0;
        // Episodes end only in the starting-state setting.
        let ends = setting == Setting::StartingState && {
            left_in_episode -= 1;
            left_in_episode == 0
        };
        let terminal = ends && d.unit() < 0.5;
        let next = d.features(n_features, m);
        let step = CaseStep {
            episode_start,
            x: x.clone(),
            a,
            r,
            x_next: (!terminal).then(|| next.clone()),
            truncated: ends && !terminal,
        };
        if !feed(&mut reference, &step) {
            break;
        }
        out.push(step);
        episode_start = ends;
        if ends {
            left_in_episode = 3 + d.next() % 28;
            x = d.features(n_features, m);
        } else {
            x = next;
        }
    }
    Case { config, steps: out }
}

/// One step through the reference; false when the step is outside what
/// the equations alone decide: the policy at s outside the sane range (the
/// reference's guards — σ's exponent clamp, the divergence rule — would
/// decide from here on), a non-finite action, or an update that is not
/// finite.
fn feed(agent: &mut Agent<f64>, s: &CaseStep) -> bool {
    let pi = agent.policy(&s.x);
    if !(SANE_SIGMA.contains(&pi.sigma) && pi.mu.abs() < SANE_MEAN && s.a.is_finite()) {
        return false;
    }
    if s.episode_start {
        agent.begin_episode();
    }
    agent
        .update(&acrl_reference::agent::Transition {
            x: &s.x,
            a: s.a,
            r: s.r,
            x_next: s.x_next.as_deref(),
        })
        .diverged
        .is_none()
}

/// Whether the reference runs `case` to its end.
fn reference_runs(case: &Case) -> bool {
    match Agent::new(case.config.agent_config()) {
        Ok(mut a) => case.steps.iter().all(|s| feed(&mut a, s)),
        Err(_) => false,
    }
}

/// The trace of `case` with the values `reported`, up to the first step
/// whose reported values are not all finite (the second element: that step).
pub fn trace(case: &Case, reported: &[Reported], producer: &str) -> (String, Option<usize>) {
    let header = agent_header(&case.config.agent_config(), producer);
    let mut out = header.finish().expect("a header of finite values");
    for (t, (s, rep)) in case.steps.iter().zip(reported).enumerate() {
        let mut line = Line::new()
            .int("t", t as u64)
            .bool("episode_start", s.episode_start)
            .indices("x", &s.x)
            .num("a", s.a)
            .num("r", s.r);
        line = match &s.x_next {
            Some(xn) => line.indices("x_next", xn),
            None => line.null("x_next"),
        };
        if s.truncated {
            line = line.bool("truncated", true);
        }
        for (key, v) in [
            ("v", rep.v),
            ("mu", rep.mu),
            ("sigma", rep.sigma),
            ("delta", rep.delta),
            ("r_bar", rep.r_bar),
            ("sum_v", rep.sum_v),
            ("sum_u_mu", rep.sum_u_mu),
            ("sum_u_sigma", rep.sum_u_sigma),
            ("sum_w", rep.sum_w),
        ] {
            if let Some(v) = v {
                line = line.num(key, v);
            }
        }
        match line.finish() {
            Ok(l) => out += &l,
            Err(_) => return (out, Some(t)),
        }
    }
    (out, None)
}

/// The outcome of running one case through the third party.
enum Verdict {
    /// Every step holds.
    Holds,
    /// The first departing step, the report, the trace and whether the
    /// departure is a non-finite value at that step.
    Departs(usize, Box<FileReport>, String, bool),
    /// The reference cannot run the case (a shrinking candidate to skip).
    Invalid,
}

fn judge<A: Implementation>(
    case: &Case,
    factory: &mut impl FnMut(&CaseConfig) -> Result<A, String>,
    opts: &Options,
    producer: &str,
) -> Result<Verdict, String> {
    if case.steps.is_empty() || !reference_runs(case) {
        return Ok(Verdict::Invalid);
    }
    let mut agent = factory(&case.config)?;
    let reported = case
        .steps
        .iter()
        .map(|s| agent.step(s))
        .collect::<Result<Vec<Reported>, String>>()?;
    let (text, non_finite) = trace(case, &reported, producer);
    let report = match check_reader("conformance.jsonl", text.as_bytes(), opts) {
        Ok(r) => r,
        Err(e) => panic!("the conformance driver wrote a malformed trace: {e}"),
    };
    let first = report
        .fields
        .iter()
        .filter_map(|f| f.first_failure.as_ref().map(|ff| ff.t as usize))
        .min()
        .or(non_finite);
    Ok(match first {
        Some(t) => Verdict::Departs(t, Box::new(report), text, Some(t) == non_finite),
        None if report.holds() => Verdict::Holds,
        // The replay stopped although the reference runs the case: only a
        // malformed report could do that; treat it as a departure at the end.
        None => Verdict::Departs(case.steps.len() - 1, Box::new(report), text, false),
    })
}

/// The simplifications of `case` to try, simplest first.
fn candidates(case: &Case) -> Vec<Case> {
    let mut out = Vec::new();
    let c = case.config;
    let with = |config: CaseConfig| Case {
        config,
        steps: case.steps.clone(),
    };
    if c.lambda != 0.0 {
        out.push(with(CaseConfig { lambda: 0.0, ..c }));
    }
    if c.gamma != 1.0 {
        out.push(with(CaseConfig { gamma: 1.0, ..c }));
    }
    if c.sigma_scaling != SigmaScaling::None {
        out.push(with(CaseConfig {
            sigma_scaling: SigmaScaling::None,
            ..c
        }));
    }
    let simpler = match c.algorithm {
        Algorithm::INACS => Some(Algorithm::INAC),
        Algorithm::INAC | Algorithm::ACS => Some(Algorithm::AC),
        Algorithm::AC => Some(Algorithm::A),
        Algorithm::A => None,
    };
    if let Some(algorithm) = simpler {
        out.push(with(CaseConfig {
            algorithm,
            alpha_v: if algorithm == Algorithm::A {
                0.0
            } else {
                c.alpha_v
            },
            ..c
        }));
    }
    if case.steps.iter().any(|s| s.x.len() > 1) {
        let mut one = case.clone();
        for s in &mut one.steps {
            s.x.truncate(1);
            if let Some(xn) = &mut s.x_next {
                xn.truncate(1);
            }
        }
        out.push(one);
    }
    for i in 0..case.steps.len().saturating_sub(1) {
        let mut fewer = case.clone();
        let removed = fewer.steps.remove(i);
        if removed.episode_start {
            fewer.steps[i].episode_start = true;
        }
        out.push(fewer);
    }
    out
}

/// Runs `cases` generated cases of `steps` steps from `seed` through the
/// agents `factory` builds, judging each with `opts` (the envelope by
/// default), and shrinks each departure. `producer` names the third party
/// in the traces written. The first error of the factory or of a step stops
/// the run and is returned.
pub fn run<A: Implementation>(
    mut factory: impl FnMut(&CaseConfig) -> Result<A, String>,
    cases: usize,
    steps: usize,
    seed: u64,
    opts: &Options,
    producer: &str,
) -> Result<Conformance, String> {
    let mut found = Conformance::default();
    for index in 0..cases {
        let case = generate(seed, index, steps);
        found.cases += 1;
        found.steps += case.steps.len();
        let Verdict::Departs(t, _, _, _) = judge(&case, &mut factory, opts, producer)? else {
            continue;
        };
        let original_steps = case.steps.len();
        let mut best = case;
        best.steps.truncate(t + 1);
        'shrink: loop {
            for candidate in candidates(&best) {
                if let Verdict::Departs(t, ..) = judge(&candidate, &mut factory, opts, producer)? {
                    best = candidate;
                    best.steps.truncate(t + 1);
                    continue 'shrink;
                }
            }
            break;
        }
        // The shrunk case departs (the prefix up to a departure departs
        // there), so this is its report.
        let Verdict::Departs(t, report, trace, non_finite) =
            judge(&best, &mut factory, opts, producer)?
        else {
            unreachable!("a prefix ending at its departure departs")
        };
        found.departures.push(Departure {
            case_index: index,
            original_steps,
            case: best,
            report: *report,
            trace,
            non_finite_step: non_finite.then_some(t),
        });
    }
    Ok(found)
}
