//! The spec file's TOML shape, as serde reads it (`deny_unknown_fields`
//! everywhere), with the span of every value that [`super::spec`] checks
//! itself so that its messages can name the line.

use serde::Deserialize;
use toml::Spanned;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecToml {
    /// `task = "pendulum"`, `"mountain-car"` or `"robot"`.
    pub task: Spanned<String>,
    /// `algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]`.
    pub algorithms: Spanned<Vec<Spanned<String>>>,
    /// Runs per configuration.
    pub runs: Spanned<i64>,
    /// The generator's seed word.
    pub seed: Spanned<i64>,
    /// `"f32"` (default) or `"f64"`.
    #[serde(default)]
    pub precision: Option<Spanned<String>>,
    /// `[length]`.
    pub length: Spanned<LengthToml>,
    /// `[grid]`.
    pub grid: Spanned<GridToml>,
    /// `[record]`.
    #[serde(default)]
    pub record: Option<RecordToml>,
    /// `[options]`.
    #[serde(default)]
    pub options: Option<OptionsToml>,
    /// `[robot]` (the robot task only).
    #[serde(default)]
    pub robot: Option<Spanned<RobotToml>>,
}

/// `[robot]`: the robot task's settings, each with a default.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotToml {
    /// The control cycle, ms (default 10).
    pub cycle_ms: Option<Spanned<i64>>,
    /// `"ground"` (default) or `"suspended"`: the first episode's contact.
    pub contact: Option<Spanned<String>>,
    /// Put the robot on the ground after this many episodes (from suspended).
    pub ground_after: Option<Spanned<i64>>,
}

/// `[length]`: exactly one of the two.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LengthToml {
    /// Steps per run.
    pub steps: Option<Spanned<i64>>,
    /// Episodes per run (mountain car).
    pub episodes: Option<Spanned<i64>>,
}

/// A list of numbers, each with its span.
pub type Numbers = Spanned<Vec<Spanned<f64>>>;

/// `[grid]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridToml {
    /// Critic step-size factors.
    pub alpha_v: Numbers,
    /// Actor step-size factors.
    pub alpha_u: Numbers,
    /// Average-reward step-size factors.
    pub alpha_r: Option<Numbers>,
    /// INAC's factors: the string `"alpha_v"` (tied) or a list.
    pub alpha_w: Option<Spanned<toml::Value>>,
    /// τ = 1/(1 − λ) values.
    pub tau: Option<Numbers>,
    /// λ values (instead of `tau`).
    pub lambda: Option<Numbers>,
}

/// `[record]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordToml {
    /// Steps per bin of the pendulum's curve.
    pub bin_steps: Option<Spanned<i64>>,
    /// Whether to write `curves.csv`.
    pub curves: Option<bool>,
}

/// `[options]`: the agent's remaining constants.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptionsToml {
    /// γ.
    pub gamma: Option<Spanned<f64>>,
    /// `"default"`, `"none"`, `"both"` or `"mean"`.
    pub sigma_scaling: Option<Spanned<String>>,
    /// Trace threshold.
    pub trace_threshold: Option<Spanned<f64>>,
    /// σ0.
    pub sigma0: Option<Spanned<f64>>,
    /// ε added to σ.
    pub sigma_epsilon: Option<Spanned<f64>>,
    /// σ_min.
    pub sigma_min: Option<Spanned<f64>>,
    /// μ0.
    pub mu0: Option<Spanned<f64>>,
}
