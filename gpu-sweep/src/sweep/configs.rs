//! The sweep's configurations, in canonical order, and its instances.
//!
//! Canonical order: algorithms as listed in the spec; within each, the decay
//! values (τ or λ) as listed; then α_v, α_u, α_r and (INAC, INAC-S with their
//! own axis) α_w, each as listed, the last varying fastest. Axes an algorithm
//! ignores collapse to a single "not used" value so that no work repeats:
//! A has no critic (α_v unused, passed to the agent as 0), only INAC and
//! INAC-S use α_w, and mountain car (starting state) has no α_r (0).
//!
//! Instance `config.id × runs + run` runs `config` with run number `run`
//! (the generator's second key word), for run = 0..runs, with the spec's seed.

use acrl_reference::agent::{AgentConfig, ConfigError, DivergenceRule};
use acrl_reference::{Algorithm, PolicyParams, Real, Setting, SigmaScaling};

use super::spec::{AlphaW, Decay, SweepSpec};
use crate::cli_error::CliError;
use crate::experiment::{Recording, RunSpec};
use crate::run_args::{Precision, StepSize};

/// One point of the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepConfig {
    /// Position in canonical order, from 0.
    pub id: u64,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// σ² scaling (the algorithm's, unless `options.sigma_scaling` overrides it).
    pub sigma_scaling: SigmaScaling,
    /// λ and τ.
    pub decay: Decay,
    /// α_v; `None` for A (no critic).
    pub alpha_v: Option<StepSize>,
    /// α_u.
    pub alpha_u: StepSize,
    /// α_r; `None` in the starting-state setting (mountain car).
    pub alpha_r: Option<StepSize>,
    /// α_w; `None` unless the algorithm is natural (INAC, INAC-S).
    pub alpha_w: Option<StepSize>,
}

/// The number of active features of `spec`'s task: the step-size divisor.
pub fn active_features(spec: &SweepSpec) -> usize {
    spec.task.tile_coder::<f64>().n_active()
}

/// The number of configurations [`enumerate`] gives for `spec`, computed
/// without building them (saturating at `u64::MAX`).
pub fn count(spec: &SweepSpec) -> u64 {
    let g = &spec.grid;
    let len = |n: usize| n as u64;
    spec.algorithms
        .iter()
        .map(|a| {
            let v = if a.has_critic() {
                len(g.alpha_v.len())
            } else {
                1
            };
            let r = match spec.task.setting() {
                Setting::AverageReward => len(g.alpha_r.len()),
                Setting::StartingState => 1,
            };
            let w = match (&g.alpha_w, a.is_natural()) {
                (AlphaW::Factors(w), true) => len(w.len()),
                _ => 1,
            };
            [len(g.decay.len()), v, len(g.alpha_u.len()), r, w]
                .into_iter()
                .fold(1u64, u64::saturating_mul)
        })
        .fold(0u64, u64::saturating_add)
}

/// Every configuration of `spec`, in canonical order, each checked by
/// [`AgentConfig::validate`] in the spec's arithmetic.
pub fn enumerate(spec: &SweepSpec) -> Result<Vec<SweepConfig>, CliError> {
    let divisor = active_features(spec) as f64;
    let step = |factor: f64| StepSize {
        factor,
        applied: factor / divisor,
    };
    let g = &spec.grid;
    let mut out = Vec::new();
    for &algorithm in &spec.algorithms {
        let alpha_v: Vec<Option<f64>> = if algorithm.has_critic() {
            g.alpha_v.iter().copied().map(Some).collect()
        } else {
            vec![None]
        };
        let alpha_r: Vec<Option<f64>> = match spec.task.setting() {
            Setting::AverageReward => g.alpha_r.iter().copied().map(Some).collect(),
            Setting::StartingState => vec![None],
        };
        for &decay in &g.decay {
            for &v in &alpha_v {
                for &u in &g.alpha_u {
                    for &r in &alpha_r {
                        let alpha_w: Vec<Option<f64>> = match (&g.alpha_w, algorithm.is_natural()) {
                            (_, false) => vec![None],
                            (AlphaW::TiedToAlphaV, true) => vec![v],
                            (AlphaW::Factors(w), true) => w.iter().copied().map(Some).collect(),
                        };
                        for w in alpha_w {
                            let config = SweepConfig {
                                id: out.len() as u64,
                                algorithm,
                                sigma_scaling: spec
                                    .options
                                    .sigma_scaling
                                    .unwrap_or(algorithm.default_sigma_scaling()),
                                decay,
                                alpha_v: v.map(step),
                                alpha_u: step(u),
                                alpha_r: r.map(step),
                                alpha_w: w.map(step),
                            };
                            check(spec, &config)?;
                            out.push(config);
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

fn check(spec: &SweepSpec, config: &SweepConfig) -> Result<(), CliError> {
    let result = match spec.precision {
        Precision::F32 => config.agent_config::<f32>(spec).validate(),
        Precision::F64 => config.agent_config::<f64>(spec).validate(),
    };
    result.map_err(|e| config_error(spec, config, e))
}

/// Names the spec key behind an [`AgentConfig`] field.
fn config_error(spec: &SweepSpec, config: &SweepConfig, e: ConfigError) -> CliError {
    let key = match e.field {
        "gamma" => "options.gamma",
        "lambda" if spec.lines.contains_key("grid.lambda") => "grid.lambda",
        "lambda" => "grid.tau",
        "alpha_v" => "grid.alpha_v",
        "alpha_u" => "grid.alpha_u",
        "alpha_r" => "grid.alpha_r",
        "alpha_w" if spec.lines.contains_key("grid.alpha_w") => "grid.alpha_w",
        "alpha_w" => "grid.alpha_v",
        "trace_threshold" => "options.trace_threshold",
        "sigma_epsilon" => "options.sigma_epsilon",
        "sigma_min" => "options.sigma_min",
        "sigma_scale" => "options.sigma0",
        "mean_offset" => "options.mu0",
        other => other,
    };
    let what = if e.field.starts_with("alpha_") {
        format!("the applied step size (factor/{}) ", active_features(spec))
    } else {
        String::new()
    };
    spec.error_at_key(
        key,
        format!(
            "{what}{} in {} arithmetic (configuration {}, {})",
            e.reason,
            spec.precision.name(),
            config.id,
            config.algorithm.name()
        ),
    )
}

impl SweepConfig {
    /// The agent this configuration runs, in `R`.
    pub fn agent_config<R: Real>(&self, spec: &SweepSpec) -> AgentConfig<R> {
        let r = R::from_f64;
        let o = &spec.options;
        let applied = |s: Option<StepSize>| r(s.map_or(0.0, |s| s.applied));
        AgentConfig {
            algorithm: self.algorithm,
            sigma_scaling: self.sigma_scaling,
            setting: spec.task.setting(),
            gamma: r(o.gamma),
            lambda: r(self.decay.lambda),
            alpha_v: applied(self.alpha_v),
            alpha_u: r(self.alpha_u.applied),
            alpha_r: applied(self.alpha_r),
            alpha_w: applied(self.alpha_w),
            policy: PolicyParams {
                mean_offset: r(o.mu0),
                sigma_scale: r(o.sigma0),
                sigma_epsilon: r(o.sigma_epsilon),
                sigma_min: r(o.sigma_min),
            },
            trace_threshold: r(o.trace_threshold),
            n_features: spec.task.tile_coder::<f64>().n_features(),
            divergence: DivergenceRule::default(),
            r_bar0: R::ZERO,
        }
    }

    /// The run of instance (`self`, `run`).
    pub fn run_spec<R: Real>(&self, spec: &SweepSpec, run: u32) -> RunSpec<R> {
        RunSpec {
            task: spec.task,
            agent: self.agent_config(spec),
            seed: spec.seed,
            run,
            length: spec.length,
            recording: Recording {
                bin_steps: spec.bin_steps.unwrap_or(Recording::default().bin_steps),
            },
        }
    }
}

/// The instance index of (`config`, `run`).
pub fn instance_index(spec: &SweepSpec, config: u64, run: u32) -> u64 {
    config * u64::from(spec.runs) + u64::from(run)
}

/// The (config, run) of instance `index`.
pub fn config_and_run(spec: &SweepSpec, index: u64) -> (u64, u32) {
    let runs = u64::from(spec.runs);
    (index / runs, (index % runs) as u32)
}
