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
use acrl_reference::agent::{Agent, Transition};
use acrl_reference::algorithm::Setting;
use serde_json::Value;

use crate::Outcome;
use crate::compare::{FieldSet, Tolerance};
use crate::header::AgentHeader;
use crate::reader::{Fields, LineReader, TraceError};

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

/// Replays every step after the header into `out`.
pub fn replay<R: Real, B: BufRead>(
    h: &AgentHeader,
    rd: &mut LineReader<B>,
    tol: &Tolerance,
    out: &mut Outcome,
) -> Result<(), TraceError> {
    let cfg = h
        .config::<R>()
        .map_err(|e| rd.error_at(1, format!("{e} (in {})", R::NAME)))?;
    let mut agent = Agent::new(cfg).map_err(|e| rd.error_at(1, e.to_string()))?;
    out.fields = FieldSet::new(FIELDS);
    let n = h.n_features;
    let (mut x, mut x_next) = (Vec::new(), Vec::new());
    let mut previous_ended: Option<usize> = None;
    let mut reported = [None; FIELDS.len()];
    while let Some((line, map)) = rd.next_object()? {
        let f = Fields::new(&map, rd.file(), line);
        let AgentStep {
            t,
            episode_start,
            a,
            r,
            terminal,
            truncated,
        } = read_step::<R>(&f, n, out.steps, &mut x, &mut x_next, &mut reported)?;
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
        if out.stopped.is_some() {
            continue;
        }
        if episode_start {
            agent.begin_episode();
        }
        let w = agent.weights();
        let v_scale = abs_sum(&w.v, &x);
        let mu_scale = abs_sum(&w.u_mu, &x) + cfg.policy.mean_offset.to_f64().abs();
        let log_sigma_scale = abs_sum(&w.u_sigma, &x);
        let v_next_scale = if terminal {
            0.0
        } else {
            abs_sum(&w.v, &x_next)
        };
        let r_bar_before = w.r_bar.to_f64();
        let report = agent.update(&Transition {
            x: &x,
            a,
            r,
            x_next: (!terminal).then_some(x_next.as_slice()),
        });
        if let Some(cause) = report.diverged {
            out.stopped = Some(format!(
                "line {line} (t = {t}): the reference's update is not finite here ({}); the replay stopped",
                cause.name()
            ));
            continue;
        }
        let w = agent.weights();
        let sums = w.sums();
        let sum_w = w.w_mu.iter().chain(&w.w_sigma).fold(R::ZERO, |s, &x| s + x);
        let total = |v: &[R]| v.iter().map(|x| x.to_f64().abs()).sum::<f64>();
        let delta = report.delta.to_f64();
        let sigma = report.sigma.to_f64();
        let ours_and_scale = [
            (report.v.to_f64(), v_scale),
            (report.mu.to_f64(), mu_scale),
            (sigma, sigma * (1.0 + log_sigma_scale)),
            (
                delta,
                r.to_f64().abs() + r_bar_before.abs() + cfg.gamma.to_f64() * v_next_scale + v_scale,
            ),
            (
                report.r_bar.to_f64(),
                r_bar_before.abs() + (cfg.alpha_r.to_f64() * delta).abs(),
            ),
            (sums[0].to_f64(), total(&w.v)),
            (sums[1].to_f64(), total(&w.u_mu)),
            (sums[2].to_f64(), total(&w.u_sigma)),
            (sum_w.to_f64(), total(&w.w_mu) + total(&w.w_sigma)),
            (sums[3].to_f64(), total(&w.w_mu)),
            (sums[4].to_f64(), total(&w.w_sigma)),
        ];
        for (k, theirs) in reported.iter().enumerate() {
            if let Some(theirs) = *theirs {
                let (ours, scale) = ours_and_scale[k];
                out.fields.at(k).number(t, line, ours, theirs, scale, tol);
            }
        }
    }
    Ok(())
}
