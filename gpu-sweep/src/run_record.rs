//! `run.json`: the configuration as run and the run's summary.

use serde::Serialize;

use crate::curve::Curve;
use crate::experiment::{Length, RunResult};
use crate::run_args::{RunPlan, StepSize};

/// The whole file.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    /// `acrl-gpu-sweep`'s version.
    pub version: &'static str,
    /// The configuration.
    pub config: ConfigRecord,
    /// What happened.
    pub summary: SummaryRecord,
    /// The other files of the run, relative to the directory.
    pub files: FilesRecord,
}

/// A step size as given and as applied.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct StepSizeRecord {
    /// The factor given on the command line.
    pub factor: f64,
    /// The step size the agent used: factor / active features, rounded to the
    /// run's precision and written back as f64 (exact).
    pub applied: f64,
}

/// The four step sizes.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct StepSizesRecord {
    /// Critic.
    pub alpha_v: StepSizeRecord,
    /// Actor.
    pub alpha_u: StepSizeRecord,
    /// Average reward.
    pub alpha_r: StepSizeRecord,
    /// INAC's natural gradient estimate.
    pub alpha_w: StepSizeRecord,
}

/// The policy's constants (as applied, widened to f64).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PolicyRecord {
    /// μ0.
    pub mu0: f64,
    /// σ0.
    pub sigma0: f64,
    /// ε.
    pub sigma_epsilon: f64,
    /// σ_min.
    pub sigma_min: f64,
}

/// Everything that determined the run.
#[derive(Clone, Debug, Serialize)]
pub struct ConfigRecord {
    /// Task name.
    pub task: &'static str,
    /// Algorithm name.
    pub algorithm: &'static str,
    /// Setting name.
    pub setting: &'static str,
    /// σ² scaling name.
    pub sigma_scaling: &'static str,
    /// `f32` or `f64`.
    pub precision: &'static str,
    /// `fast` or `reference`.
    pub implementation: &'static str,
    /// Seed.
    pub seed: u32,
    /// Run number.
    pub run: u32,
    /// Requested steps (`None` when the run was given in episodes).
    pub steps: Option<u64>,
    /// Requested episodes (`None` when the run was given in steps).
    pub episodes: Option<u64>,
    /// Steps per curve bin (pendulum), else `None`.
    pub bin_steps: Option<u64>,
    /// `--episode-steps`: the pendulum's episode length, `None` for the
    /// paper's continuing pendulum (and mountain car).
    pub episode_steps: Option<u64>,
    /// The step-size divisor.
    pub active_features: usize,
    /// Length of x(s).
    pub n_features: usize,
    /// Step sizes.
    pub step_sizes: StepSizesRecord,
    /// λ as applied.
    pub lambda: f64,
    /// τ = 1/(1 − λ) as given or implied (`null` for λ = 1).
    pub tau: Option<f64>,
    /// γ as applied.
    pub gamma: f64,
    /// Policy constants.
    pub policy: PolicyRecord,
    /// Trace threshold as applied.
    pub trace_threshold: f64,
    /// Whether `--rlpark` was given.
    pub rlpark: bool,
    /// The divergence rule's bound on |δ|, |v|, |μ|.
    pub divergence_max_abs: f64,
}

/// Where the run diverged.
#[derive(Clone, Debug, Serialize)]
pub struct DivergenceRecord {
    /// The refused step.
    pub step: u64,
    /// What tripped the rule.
    pub cause: &'static str,
}

/// The final weights' sums and r̄.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct WeightSumsRecord {
    /// Σ v.
    pub v: f64,
    /// Σ u_μ.
    pub u_mu: f64,
    /// Σ u_σ.
    pub u_sigma: f64,
    /// Σ w_μ.
    pub w_mu: f64,
    /// Σ w_σ.
    pub w_sigma: f64,
    /// r̄.
    pub r_bar: f64,
}

/// What happened.
#[derive(Clone, Debug, Serialize)]
pub struct SummaryRecord {
    /// Steps taken.
    pub steps: u64,
    /// Completed episodes.
    pub episodes: usize,
    /// What the curve measures.
    pub curve: &'static str,
    /// Points on the curve.
    pub curve_points: usize,
    /// Mean of the curve (`null` when empty).
    pub curve_mean: Option<f64>,
    /// Last point (last bin, or mean of the last 10 episodes); `null` when empty.
    pub curve_final: Option<f64>,
    /// Whether the run stopped on divergence.
    pub diverged: bool,
    /// Where, if it did.
    pub divergence: Option<DivergenceRecord>,
    /// Fingerprint of the final weights, 16 hex digits.
    pub fingerprint: String,
    /// Final weight sums.
    pub weight_sums: WeightSumsRecord,
}

/// The run's other files.
#[derive(Clone, Debug, Serialize)]
pub struct FilesRecord {
    /// The learning curve.
    pub curve_csv: &'static str,
    /// Its plot, PNG.
    pub curve_png: &'static str,
    /// Its plot, SVG.
    pub curve_svg: &'static str,
}

fn step(s: StepSize, applied: f64) -> StepSizeRecord {
    StepSizeRecord {
        factor: s.factor,
        applied,
    }
}

impl RunRecord {
    /// The record of `plan`, run with step sizes, λ, γ, policy and threshold
    /// `applied` (the agent's values widened to f64), giving `result`.
    pub fn new(
        plan: &RunPlan,
        applied: &AppliedValues,
        result: &RunResult,
        curve: &Curve,
        files: FilesRecord,
    ) -> Self {
        let (steps, episodes) = match plan.length {
            Length::Steps(n) => (Some(n), None),
            Length::Episodes(n) => (None, Some(n)),
        };
        let s = result.weight_sums;
        Self {
            version: env!("CARGO_PKG_VERSION"),
            config: ConfigRecord {
                task: plan.task.name(),
                algorithm: plan.algorithm.name(),
                setting: plan.setting.name(),
                sigma_scaling: plan.sigma_scaling.name(),
                precision: plan.precision.name(),
                implementation: plan.implementation.name(),
                seed: plan.seed,
                run: plan.run,
                steps,
                episodes,
                bin_steps: plan.bin_steps,
                episode_steps: plan.episode_steps,
                active_features: plan.active_features,
                n_features: plan.n_features,
                step_sizes: StepSizesRecord {
                    alpha_v: step(plan.alpha_v, applied.alpha_v),
                    alpha_u: step(plan.alpha_u, applied.alpha_u),
                    alpha_r: step(plan.alpha_r, applied.alpha_r),
                    alpha_w: step(plan.alpha_w, applied.alpha_w),
                },
                lambda: applied.lambda,
                tau: plan.tau.is_finite().then_some(plan.tau),
                gamma: applied.gamma,
                policy: applied.policy,
                trace_threshold: applied.trace_threshold,
                rlpark: plan.rlpark,
                divergence_max_abs: applied.divergence_max_abs,
            },
            summary: SummaryRecord {
                steps: result.steps,
                episodes: result.episodes.len(),
                curve: curve.quantity(),
                curve_points: curve.len(),
                curve_mean: curve.mean(),
                curve_final: curve.final_value(),
                diverged: result.diverged.is_some(),
                divergence: result.diverged.map(|d| DivergenceRecord {
                    step: d.step,
                    cause: d.cause.name(),
                }),
                fingerprint: format!("{:016x}", result.fingerprint),
                weight_sums: WeightSumsRecord {
                    v: s[0],
                    u_mu: s[1],
                    u_sigma: s[2],
                    w_mu: s[3],
                    w_sigma: s[4],
                    r_bar: s[5],
                },
            },
            files,
        }
    }
}

/// The agent configuration's values, widened to f64 from the run's precision.
#[derive(Clone, Copy, Debug)]
pub struct AppliedValues {
    /// α_v.
    pub alpha_v: f64,
    /// α_u.
    pub alpha_u: f64,
    /// α_r.
    pub alpha_r: f64,
    /// α_w.
    pub alpha_w: f64,
    /// λ.
    pub lambda: f64,
    /// γ.
    pub gamma: f64,
    /// Policy constants.
    pub policy: PolicyRecord,
    /// Trace threshold.
    pub trace_threshold: f64,
    /// Divergence bound.
    pub divergence_max_abs: f64,
}

impl AppliedValues {
    /// Widens `c`'s values.
    pub fn of<R: acrl_reference::Real>(c: &acrl_reference::AgentConfig<R>) -> Self {
        Self {
            alpha_v: c.alpha_v.to_f64(),
            alpha_u: c.alpha_u.to_f64(),
            alpha_r: c.alpha_r.to_f64(),
            alpha_w: c.alpha_w.to_f64(),
            lambda: c.lambda.to_f64(),
            gamma: c.gamma.to_f64(),
            policy: PolicyRecord {
                mu0: c.policy.mean_offset.to_f64(),
                sigma0: c.policy.sigma_scale.to_f64(),
                sigma_epsilon: c.policy.sigma_epsilon.to_f64(),
                sigma_min: c.policy.sigma_min.to_f64(),
            },
            trace_threshold: c.trace_threshold.to_f64(),
            divergence_max_abs: c.divergence.max_abs.to_f64(),
        }
    }
}
