//! Replay of an agent trace: every recorded transition (x, a, r, x′) is fed
//! to the reference [`Agent`] with the recorded action injected, and each
//! reported value is compared.
//!
//! Before a step's update: `v`, `mu`, `sigma`, `delta`; after it: `r_bar`
//! and the weight sums. `sum_w` is the plain sum of INAC's whole vector
//! w = (w_μ, w_σ), summed over w_μ then w_σ in index order; `sum_w_mu` and
//! `sum_w_sigma` (an extension) are its two parts.

use std::io::BufRead;

use acrl_reference::Real;
use acrl_reference::agent::{Agent, Learner, StepReport, Transition};
use acrl_reference::algorithm::Setting;
use acrl_reference::mca::Base;
use serde_json::Value;

use crate::Outcome;
use crate::compare::{FieldSet, Tolerance};
use crate::envelope::{Ensemble, Envelope, epsilon};
use crate::header::AgentHeader;
use crate::reader::{Fields, LineReader, TraceError};

/// Steps read, replayed and compared at a time (the envelope's replays run
/// over a batch in parallel).
const BATCH: usize = 1024;

/// The reported fields, in report order.
pub const FIELDS: [&str; 11] = [
    "v",
    "mu",
    "sigma",
    "delta",
    "r_bar",
    "sum_v",
    "sum_u_mu",
    "sum_u_sigma",
    "sum_w",
    "sum_w_mu",
    "sum_w_sigma",
];

/// A number of the trace as an `R`, refusing values outside `R`'s range.
pub(crate) fn real<R: Real>(f: &Fields<'_>, key: &str, x: f64) -> Result<R, TraceError> {
    let r = R::from_f64(x);
    if r.is_finite() {
        Ok(r)
    } else {
        Err(f.err(key, format!("{x} is outside the {} range", R::NAME)))
    }
}

fn abs_sum<R: Real>(w: &[R], x: &[u32]) -> f64 {
    x.iter().map(|&i| w[i as usize].to_f64().abs()).sum()
}

/// One agent step as read (the features and reported values go to buffers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentStep<R> {
    /// Its `t` (the step's position among the steps when absent).
    pub t: u64,
    /// Whether traces were reset before it.
    pub episode_start: bool,
    /// The action, unclipped.
    pub a: R,
    /// The reward.
    pub r: R,
    /// `x_next` is null: s′ is terminal.
    pub terminal: bool,
    /// The episode is cut after it.
    pub truncated: bool,
}

/// Reads and checks one step line of an agent trace with `n` features (the
/// checks of the replay; also the writers' check before
/// a line is written): `x` and `x_next` go to their buffers, the reported
/// [`FIELDS`] to `reported`. `position` is the step's index among the steps.
pub fn read_step<R: Real>(
    f: &Fields<'_>,
    n: u64,
    position: u64,
    x: &mut Vec<u32>,
    x_next: &mut Vec<u32>,
    reported: &mut [Option<f64>; FIELDS.len()],
) -> Result<AgentStep<R>, TraceError> {
    let t = f.u64_opt("t")?.unwrap_or(position);
    // Required: a step that does not say whether traces were reset is
    // malformed, not "no reset" (docs/trace-format.md, docs/crosscheck.md).
    let episode_start = f.bool("episode_start")?;
    f.indices_into("x", n, x)?;
    let a: R = real(f, "a", f.f64("a")?)?;
    let r: R = real(f, "r", f.f64("r")?)?;
    let terminal = matches!(f.get("x_next"), Some(Value::Null));
    if !terminal {
        f.indices_into("x_next", n, x_next)?;
    }
    let truncated = f.bool_or("truncated", false)?;
    if terminal && truncated {
        return Err(f.err(
            "truncated",
            "true, but `x_next` is null (terminal): a step is cut or terminal, not both",
        ));
    }
    for (k, name) in FIELDS.iter().enumerate() {
        reported[k] = match f.f64_opt(name)? {
            Some(v) => Some(real::<R>(f, name, v)?.to_f64()),
            None => None,
        };
    }
    Ok(AgentStep {
        t,
        episode_start,
        a,
        r,
        terminal,
        truncated,
    })
}

/// One step's recorded inputs, as the replays take them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Input {
    /// The step's index among the steps.
    pub(crate) position: u64,
    /// Traces cleared before it.
    pub(crate) episode_start: bool,
    /// Active features of s.
    pub(crate) x: Vec<u32>,
    /// Active features of s′ (`None`: terminal).
    pub(crate) x_next: Option<Vec<u32>>,
    /// The action (exactly representable in the producer's precision).
    pub(crate) a: f64,
    /// The reward (likewise).
    pub(crate) r: f64,
}

/// One step as read: its inputs, where it is, and what the trace reports.
#[derive(Clone, Debug, Default)]
struct Step {
    input: Input,
    t: u64,
    line: usize,
    reported: [Option<f64>; FIELDS.len()],
}

/// Which of the [`FIELDS`] a batch's steps report (the sums are computed
/// only where some step reports them).
pub(crate) type Wanted = [bool; FIELDS.len()];

/// The [`FIELDS`] an agent reports after `report`'s update, in order (a
/// weight sum not `wanted` is left NaN), each weight vector summed by `sum`.
pub(crate) fn reported_values<R: Real>(
    agent: &(impl Learner<R> + ?Sized),
    report: &StepReport<R>,
    wanted: &Wanted,
    sum: impl Fn(&[R], R) -> R,
) -> [f64; FIELDS.len()] {
    let w = agent.weights();
    let mut out = [f64::NAN; FIELDS.len()];
    out[..5].copy_from_slice(&[
        report.v.to_f64(),
        report.mu.to_f64(),
        report.sigma.to_f64(),
        report.delta.to_f64(),
        report.r_bar.to_f64(),
    ]);
    for (k, v) in [(5, &w.v), (6, &w.u_mu), (7, &w.u_sigma)] {
        if wanted[k] {
            out[k] = sum(v, R::ZERO).to_f64();
        }
    }
    // sum_w is the plain sum over w_μ then w_σ: w_σ's sum starts from w_μ's.
    if wanted[8] || wanted[9] || wanted[10] {
        let w_mu = sum(&w.w_mu, R::ZERO);
        out[8] = sum(&w.w_sigma, w_mu).to_f64();
        out[9] = w_mu.to_f64();
        out[10] = sum(&w.w_sigma, R::ZERO).to_f64();
    }
    out
}

/// The reference's sum of a weight vector from `start`: in index order, in
/// `R` ([`acrl_reference::agent::Weights::sums`]'s order).
pub(crate) fn sum_in_order<R: Real>(w: &[R], start: R) -> R {
    w.iter().fold(start, |s, &x| s + x)
}

/// How each reported value is judged.
pub enum Judge<'a> {
    /// A fixed tolerance.
    Fixed(&'a Tolerance),
    /// The envelope of randomised-rounding replays.
    Envelope(&'a Envelope),
}

/// Replays every step after the header into `out`, judging each reported
/// value by `judge`.
pub fn replay<R: Base, B: BufRead>(
    h: &AgentHeader,
    rd: &mut LineReader<B>,
    judge: Judge<'_>,
    out: &mut Outcome,
) -> Result<(), TraceError> {
    let cfg = h
        .config::<R>()
        .map_err(|e| rd.error_at(1, format!("{e} (in {})", R::NAME)))?;
    let mut agent = Agent::new(cfg).map_err(|e| rd.error_at(1, e.to_string()))?;
    let mut ensemble = match judge {
        Judge::Envelope(e) => Some(Ensemble::new(*e, &cfg).map_err(|e| rd.error_at(1, e))?),
        Judge::Fixed(_) => None,
    };
    out.fields = FieldSet::new(FIELDS);
    let n = h.n_features;
    let eps = epsilon::<R>();
    let mut previous_ended: Option<usize> = None;
    let mut batch: Vec<Step> = Vec::with_capacity(BATCH);
    let mut inputs: Vec<Input> = Vec::with_capacity(BATCH);
    let mut ours = Vec::with_capacity(BATCH);
    let mut x_next = Vec::new();
    let mut eof = false;
    let mut unjudged_from: Option<u64> = None;
    while !eof {
        batch.clear();
        while batch.len() < BATCH {
            let Some((line, map)) = rd.next_object()? else {
                eof = true;
                break;
            };
            let f = Fields::new(&map, rd.file(), line);
            let mut step = Step {
                line,
                ..Step::default()
            };
            let AgentStep {
                t,
                episode_start,
                a,
                r,
                terminal,
                truncated,
            } = read_step::<R>(
                &f,
                n,
                out.steps,
                &mut step.input.x,
                &mut x_next,
                &mut step.reported,
            )?;
            step.t = t;
            step.input = Input {
                position: out.steps,
                episode_start,
                x: std::mem::take(&mut step.input.x),
                x_next: (!terminal).then(|| x_next.clone()),
                a: a.to_f64(),
                r: r.to_f64(),
            };
            if out.first_line == 0 {
                out.first_line = line;
            }
            out.last_line = line;
            out.steps += 1;
            if let Some(ended) = previous_ended.take()
                && !episode_start
                && cfg.setting == Setting::StartingState
            {
                out.warn(
                    "a step after a terminal or truncated step is not marked episode_start: its traces were not reset",
                    ended + 1,
                );
            }
            if terminal || truncated {
                previous_ended = Some(line);
            }
            if out.stopped.is_none() && out.unjudged.is_none() {
                batch.push(step);
            }
        }
        let mut wanted: Wanted = [false; FIELDS.len()];
        for step in &batch {
            for (w, r) in wanted.iter_mut().zip(&step.reported) {
                *w |= r.is_some();
            }
        }
        // The round-to-nearest replay: ours, and each value's scale.
        ours.clear();
        let mut ours_stop = None;
        for step in &batch {
            let Input {
                episode_start,
                ref x,
                ref x_next,
                a,
                r,
                ..
            } = step.input;
            if episode_start {
                agent.begin_episode();
            }
            let w = agent.weights();
            let v_scale = abs_sum(&w.v, x);
            let mu_scale = abs_sum(&w.u_mu, x) + cfg.policy.mean_offset.to_f64().abs();
            let log_sigma_scale = abs_sum(&w.u_sigma, x);
            let v_next_scale = x_next.as_deref().map_or(0.0, |xn| abs_sum(&w.v, xn));
            let r_bar_before = w.r_bar.to_f64();
            let report = agent.update(&Transition {
                x,
                a: R::from_f64(a),
                r: R::from_f64(r),
                x_next: x_next.as_deref(),
            });
            if let Some(cause) = report.diverged {
                ours_stop = Some((step.input.position, step.line, step.t, cause.name()));
                break;
            }
            let values = reported_values(&agent, &report, &wanted, sum_in_order);
            let w = agent.weights();
            let total = |k: usize, v: &[R]| {
                if wanted[k] {
                    v.iter().map(|x| x.to_f64().abs()).sum::<f64>()
                } else {
                    0.0
                }
            };
            let (delta, sigma) = (values[3], values[2]);
            let scales = [
                v_scale,
                mu_scale,
                sigma * (1.0 + log_sigma_scale),
                r.abs() + r_bar_before.abs() + cfg.gamma.to_f64() * v_next_scale + v_scale,
                r_bar_before.abs() + (cfg.alpha_r.to_f64() * delta).abs(),
                total(5, &w.v),
                total(6, &w.u_mu),
                total(7, &w.u_sigma),
                total(8, &w.w_mu) + total(8, &w.w_sigma),
                total(9, &w.w_mu),
                total(10, &w.w_sigma),
            ];
            ours.push((values, scales));
        }
        // The replays run over the steps ours did, and the step at which
        // ours stopped being finite, if it did.
        let done = ours.len();
        let run = (done + usize::from(ours_stop.is_some())).min(batch.len());
        if let Some(ens) = &mut ensemble {
            inputs.clear();
            inputs.extend(batch[..run].iter().map(|s| s.input.clone()));
            ens.run(&inputs, &wanted);
        }
        // From the first step at which a replay stopped being finite,
        // rounding alone can make the run diverge: nothing after it can be
        // judged (ours stopping there is no departure either).
        let unstable = ensemble.as_ref().and_then(Ensemble::first_stop);
        if let Some((position, line, t, cause)) = ours_stop {
            match unstable {
                Some(p) if p <= position => {}
                _ => {
                    let none = if ensemble.is_some() {
                        ", where none of the randomised-rounding replays stopped"
                    } else {
                        ""
                    };
                    out.stopped = Some(format!(
                        "line {line} (t = {t}): the reference's update is not finite here ({cause}){none}; the replay stopped"
                    ));
                }
            }
        }
        if let (Some(p), Some(ens)) = (unstable, &ensemble)
            && let Some(step) = batch[..run].iter().find(|s| s.input.position >= p)
            && out.stopped.is_none()
        {
            let (j, _) = ens
                .diverged()
                .min_by_key(|&(_, at)| at)
                .expect("a replay stopped");
            let what = if j < ens.envelope().replays as u64 {
                "a stochastically rounded replay"
            } else {
                "a replay rounded in one direction"
            };
            unjudged_from = Some(step.input.position);
            out.unjudged = Some(format!(
                "from line {} (t = {}) on: {what} of the envelope (number {j}) stopped being finite there, so rounding alone can make this run diverge",
                step.line, step.t
            ));
        }
        for (i, (step, (values, scales))) in batch.iter().zip(&ours).enumerate() {
            if unstable.is_some_and(|p| step.input.position >= p) {
                break;
            }
            for (k, theirs) in step.reported.iter().enumerate() {
                let Some(theirs) = *theirs else { continue };
                let ours = values[k];
                let (allowance, width) = match (&judge, &ensemble) {
                    (Judge::Envelope(_), Some(ens)) => {
                        let e = ens.envelope();
                        let (s, d) = (ens.spread(i, k, ours), ens.drift(i, k, ours));
                        let allowance = e.allowance(s, d, theirs, scales[k], eps);
                        (allowance, Some(e.k * s + e.drift * d))
                    }
                    (Judge::Fixed(tol), _) => (tol.allowance(theirs, scales[k]), None),
                    (Judge::Envelope(_), None) => unreachable!("the envelope's replays exist"),
                };
                out.fields
                    .at(k)
                    .number(step.t, step.line, ours, theirs, allowance, width);
            }
        }
    }
    if let (Some(p), Some(u)) = (unjudged_from, &mut out.unjudged) {
        u.push_str(&format!(
            "; the {} steps from it on were not compared",
            out.steps - p
        ));
    }
    Ok(())
}
