//! The flags of `acrl run` and their validation into a [`RunPlan`].
//!
//! Every check happens here, before any work is done or anything is written:
//! a [`RunPlan`] is a run that can start.

use std::path::PathBuf;

use acrl_reference::agent::{AgentConfig, ConfigError, DivergenceRule};
use acrl_reference::{Algorithm, PolicyParams, Real, Setting, SigmaScaling};
use clap::{Args, ValueEnum};

use crate::cli_error::CliError;
use crate::experiment::{Implementation, Length, Recording, RunOptions, Task};
use crate::sweep::limits::{self, MAX_POINTS_PER_RUN};

/// Default step-size factors (each is divided by the number of active
/// features, 11), trace decay and lengths, per task.
///
/// How the step-size factors were chosen: a quick experiment with this
/// command (f32, τ = 4 unless said, γ = 1, the paper's policy; "final" is the
/// last point of the curve, "mean" the curve's mean; seeds 1–3):
/// - pendulum, AC-S, 100,000 steps, α_v ∈ {0.1, 0.5, 1} × α_u ∈ {0.001,
///   0.005, 0.01, 0.05} × α_r ∈ {0.001, 0.01}, seeds 1–2: α_u ≥ 0.01 or
///   α_v = 1 diverged in most runs; α_u = 0.005 with α_r = 0.001 was best
///   (final 0.42–0.52). Then 200,000 steps, α_u = 0.005, α_r = 0.001, τ ∈ {2,
///   4, 8}, seeds 1–3: α_v = 0.1, τ = 4 gave final 0.93 / 0.62 / 0.64, mean
///   0.53 / 0.42 / 0.43, no divergence (α_v = 0.5: final 0.47 / 0.52 / 0.42;
///   τ = 8 diverged in 2 of 3 seeds with either α_v). Reward is cos θ, so
///   −1 is hanging down and 1 upright; with α_u = 0 the mean is −0.92.
/// - mountain car, AC, 50 episodes, α_v ∈ {0.1, 0.5, 1} × α_u ∈ {0.001, 0.01,
///   0.05, 0.1, 0.5}, seeds 1–2: every α_u ≥ 0.01 diverged; α_u = 0.001
///   learnt. Then 100 episodes, α_v ∈ {0.1, 0.5} × α_u ∈ {0.0005, 0.001,
///   0.005} × τ ∈ {4, 8}, seeds 1–3: α_v = 0.1, α_u = 0.001 learnt with both
///   τ (τ = 4: last-10-episode mean 136 / 178 / 180 steps, from 5,000 at the
///   start; τ = 8: 129 / 162 / 151); α_v = 0.5 was faster at τ = 4 (120 / 120
///   / 125) but failed at τ = 8, so the default is the robust α_v = 0.1,
///   which is also the paper's rule of thumb (Section VII: α_v ≈ 10% of
///   1/‖x‖²-scale, i.e. factor 0.1). AC-S with these defaults also learns
///   (166 / 165).
/// - α_r: the paper's Section VII advice ("low, e.g. 0.001"); 0.01 was worse
///   on the pendulum. Mountain car is starting-state, so α_r = 0.
///
/// INAC and INAC-S need other step sizes (with these defaults INAC diverges
/// on both tasks and INAC-S learns little): pass them explicitly.
pub mod defaults {
    /// Pendulum: α_v factor.
    pub const PENDULUM_ALPHA_V: f64 = 0.1;
    /// Pendulum: α_u factor.
    pub const PENDULUM_ALPHA_U: f64 = 0.005;
    /// Pendulum: α_r factor.
    pub const PENDULUM_ALPHA_R: f64 = 0.001;
    /// Mountain car: α_v factor.
    pub const MOUNTAIN_CAR_ALPHA_V: f64 = 0.1;
    /// Mountain car: α_u factor.
    pub const MOUNTAIN_CAR_ALPHA_U: f64 = 0.001;
    /// Mountain car: α_r factor (0: the starting-state setting has no r̄).
    pub const MOUNTAIN_CAR_ALPHA_R: f64 = 0.0;
    /// τ = 1/(1 − λ), both tasks.
    pub const TAU: f64 = 4.0;
    /// Pendulum: steps per run.
    pub const PENDULUM_STEPS: u64 = 200_000;
    /// Pendulum: steps per bin of the learning curve (the paper's smoothing).
    pub const PENDULUM_BIN: u64 = 10_000;
    /// Mountain car: episodes per run.
    pub const MOUNTAIN_CAR_EPISODES: u64 = 100;
}

/// `--task`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TaskArg {
    /// Pendulum swing-up (average reward; curve: mean reward per bin of steps).
    Pendulum,
    /// Continuous mountain car (starting state; curve: steps per episode).
    MountainCar,
}

impl From<TaskArg> for Task {
    fn from(t: TaskArg) -> Self {
        match t {
            TaskArg::Pendulum => Task::Pendulum,
            TaskArg::MountainCar => Task::MountainCar,
        }
    }
}

/// `--algorithm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AlgorithmArg {
    /// Actor only (no critic).
    #[value(name = "A")]
    A,
    /// Actor–critic with eligibility traces.
    #[value(name = "AC")]
    Ac,
    /// AC with σ²-scaled compatible features.
    #[value(name = "AC-S")]
    AcS,
    /// Incremental natural actor–critic.
    #[value(name = "INAC")]
    Inac,
    /// INAC with σ²-scaled compatible features.
    #[value(name = "INAC-S")]
    InacS,
}

impl From<AlgorithmArg> for Algorithm {
    fn from(a: AlgorithmArg) -> Self {
        match a {
            AlgorithmArg::A => Algorithm::A,
            AlgorithmArg::Ac => Algorithm::AC,
            AlgorithmArg::AcS => Algorithm::ACS,
            AlgorithmArg::Inac => Algorithm::INAC,
            AlgorithmArg::InacS => Algorithm::INACS,
        }
    }
}

/// `--setting`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SettingArg {
    /// Continuing; objective the average reward, r̄ learnt with α_r.
    AverageReward,
    /// Episodic from a start state; traces cleared at each episode start.
    StartingState,
}

impl From<SettingArg> for Setting {
    fn from(s: SettingArg) -> Self {
        match s {
            SettingArg::AverageReward => Setting::AverageReward,
            SettingArg::StartingState => Setting::StartingState,
        }
    }
}

/// `--sigma-scaling`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ScalingArg {
    /// Eq. (9)–(10) as written (AC, INAC).
    None,
    /// Both parts × σ² (AC-S, INAC-S).
    Both,
    /// Only the mean's part × σ² (the robot of Section VI).
    Mean,
}

impl From<ScalingArg> for SigmaScaling {
    fn from(s: ScalingArg) -> Self {
        match s {
            ScalingArg::None => SigmaScaling::None,
            ScalingArg::Both => SigmaScaling::Both,
            ScalingArg::Mean => SigmaScaling::MeanOnly,
        }
    }
}

/// `--precision`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Precision {
    /// Deterministic f32 arithmetic, bit-reproducible (and GPU-matchable).
    F32,
    /// f64 with the standard library's math.
    F64,
}

impl Precision {
    /// `"f32"` or `"f64"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::F64 => "f64",
        }
    }
}

/// `--implementation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ImplementationArg {
    /// The optimised update (same bits as the reference).
    Fast,
    /// The readable reference update.
    Reference,
}

impl ImplementationArg {
    /// `"fast"` or `"reference"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fast => "fast",
            Self::Reference => "reference",
        }
    }
}

impl From<ImplementationArg> for Implementation {
    fn from(i: ImplementationArg) -> Self {
        match i {
            ImplementationArg::Fast => Implementation::Fast,
            ImplementationArg::Reference => Implementation::Reference,
        }
    }
}

/// The flags of `acrl run`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "One learning run of any algorithm on either task, with its learning curve",
    long_about = "One learning run of any of the paper's algorithms on either task. \
        A progress bar goes to stderr, a summary to stdout, and the output directory \
        receives curve.csv, curve.png, curve.svg and run.json.\n\n\
        Step sizes are given as factors and divided by the tile coder's number of \
        active features (ten tilings + the constant feature = 11), as the paper does: \
        --alpha-v 0.1 applies α_v = 0.1/11. A step size the run has no use for is \
        refused, not ignored: --alpha-v with A (no critic), --alpha-w outside INAC \
        and INAC-S, a nonzero --alpha-r outside the average-reward setting.\n\n\
        Files are written under temporary names (*.partial.*) and renamed when \
        complete, run.json last: a directory with run.json holds a complete run, \
        one without it does not.\n\n\
        Bad flags print `error: --flag: …` and exit with status 2 before anything \
        is written; I/O errors exit with status 1.\n\n\
        A run's curve is kept in memory and written whole, so it may have at most \
        1000000 points (reward bins plus episodes, the limit of a sweep's runs): \
        --steps 4294967295 --bin 1 is refused."
)]
pub struct RunArgs {
    /// The task.
    #[arg(long, value_enum, default_value_t = TaskArg::Pendulum)]
    pub task: TaskArg,

    /// The algorithm, spelled exactly so.
    #[arg(long, value_enum, default_value_t = AlgorithmArg::AcS)]
    pub algorithm: AlgorithmArg,

    /// Critic step-size factor: α_v = FACTOR/11; not for A, which has no
    /// critic [default: 0.1]
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub alpha_v: Option<f64>,

    /// Actor step-size factor: α_u = FACTOR/11 [default: pendulum 0.005, mountain car 0.001]
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub alpha_u: Option<f64>,

    /// Average-reward step-size factor: α_r = FACTOR/11; only the
    /// average-reward setting has r̄ (elsewhere only 0 is accepted)
    /// [default: pendulum 0.001, mountain car 0]
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub alpha_r: Option<f64>,

    /// INAC's natural-gradient step-size factor: α_w = FACTOR/11; INAC and
    /// INAC-S only [default: the α_v factor]
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub alpha_w: Option<f64>,

    /// Trace decay as the paper's τ = 1/(1 − λ), τ ≥ 1 (1: no traces) [default: 4]
    #[arg(
        long,
        value_name = "T",
        allow_negative_numbers = true,
        conflicts_with = "lambda"
    )]
    pub tau: Option<f64>,

    /// Trace decay λ ∈ [0, 1] (instead of --tau).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: Option<f64>,

    /// Discount rate γ ∈ [0, 1].
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub gamma: f64,

    /// The setting [default: the task's: pendulum average-reward, mountain car starting-state].
    #[arg(long, value_enum)]
    pub setting: Option<SettingArg>,

    /// Which compatible features are scaled by σ² [default: the algorithm's:
    /// both for AC-S and INAC-S, none otherwise].
    #[arg(long, value_enum)]
    pub sigma_scaling: Option<ScalingArg>,

    /// σ0 > 0: σ(s) = max(σ_min, σ0·exp(u_σ·x(s)) + ε).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub sigma0: f64,

    /// ε ≥ 0 added to σ [default: 0, or 1e-7 with --rlpark].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma_epsilon: Option<f64>,

    /// σ_min ≥ 0, a lower bound on σ (0: none).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub sigma_min: f64,

    /// μ0, added to the policy mean u_μ·x(s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub mu0: f64,

    /// Trace entries with |e| ≤ this are zeroed after each step [default: 0
    /// (the paper's dense equations), or 1e-8 with --rlpark].
    #[arg(long, allow_negative_numbers = true)]
    pub trace_threshold: Option<f64>,

    /// RLPark's constants: ε = 1e-7 in σ and a trace threshold of 1e-8
    /// (explicit --sigma-epsilon / --trace-threshold override them).
    #[arg(long)]
    pub rlpark: bool,

    /// Run this many time steps [default: pendulum 200000].
    #[arg(
        long,
        conflicts_with = "episodes",
        allow_negative_numbers = true,
        value_parser = whole_number::<u64>
    )]
    pub steps: Option<u64>,

    /// Run this many episodes (mountain car only; the pendulum is continuing)
    /// [default: mountain car 100].
    #[arg(long, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub episodes: Option<u64>,

    /// Pendulum only: run episodes of N steps, each from the start state with
    /// the traces cleared (r̄ and the weights carry on; the last step of each
    /// is a truncation), as RLPark's pendulum test does with N = 5000,
    /// instead of the paper's re-initialisation every 1,000 steps in one
    /// continuing run. The run still lasts --steps steps.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub episode_steps: Option<u64>,

    /// Pendulum only: steps per point of the learning curve (mean reward per
    /// bin); must divide --steps [default: 10000, the paper's smoothing].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub bin: Option<u64>,

    /// The seed (first key word of the random-number generator).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = whole_number::<u32>)]
    pub seed: u32,

    /// The run number (second key word of the generator).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = whole_number::<u32>)]
    pub run: u32,

    /// Arithmetic.
    #[arg(long, value_enum, default_value_t = Precision::F32)]
    pub precision: Precision,

    /// Which implementation of the agent's update runs (both give the same bits).
    #[arg(long, value_enum, default_value_t = ImplementationArg::Fast)]
    pub implementation: ImplementationArg,

    /// Output directory [default: runs/TASK-ALGORITHM-SEED-RUN, e.g. runs/pendulum-AC-S-1-0].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Do not show the progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

/// A step size: the factor given on the command line and the step size it
/// implies (factor / number of active features), in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSize {
    /// The factor, as given (or defaulted).
    pub factor: f64,
    /// `factor / active_features`.
    pub applied: f64,
}

/// A validated `acrl run`: everything needed to start, every value checked.
#[derive(Clone, Debug, PartialEq)]
pub struct RunPlan {
    /// The task.
    pub task: Task,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The setting.
    pub setting: Setting,
    /// σ² scaling.
    pub sigma_scaling: SigmaScaling,
    /// Active features per state (the step-size divisor).
    pub active_features: usize,
    /// Length of x(s).
    pub n_features: usize,
    /// α_v.
    pub alpha_v: StepSize,
    /// α_u.
    pub alpha_u: StepSize,
    /// α_r.
    pub alpha_r: StepSize,
    /// α_w.
    pub alpha_w: StepSize,
    /// λ.
    pub lambda: f64,
    /// τ = 1/(1 − λ) (infinite for λ = 1).
    pub tau: f64,
    /// Whether the decay was given as `--lambda` (for error messages).
    pub lambda_given: bool,
    /// γ.
    pub gamma: f64,
    /// The policy's constants.
    pub policy: PolicyParams<f64>,
    /// The trace threshold.
    pub trace_threshold: f64,
    /// Whether `--rlpark` was given.
    pub rlpark: bool,
    /// How long.
    pub length: Length,
    /// Steps per bin (pendulum); `None` for mountain car's per-episode curve.
    pub bin_steps: Option<u64>,
    /// `--episode-steps`: the pendulum in episodes of this many steps.
    pub episode_steps: Option<u64>,
    /// The seed.
    pub seed: u32,
    /// The run number.
    pub run: u32,
    /// Arithmetic.
    pub precision: Precision,
    /// Which update implementation.
    pub implementation: ImplementationArg,
    /// Output directory.
    pub out: PathBuf,
    /// Whether to show the progress bar.
    pub progress: bool,
}

/// clap's parser for a whole-number flag (`u32`, `u64`): a negative number
/// is a value, refused as such ("must be ≥ 0, got -1") rather than taken for
/// a flag or called an invalid digit.
pub fn whole_number<T: TryFrom<i128>>(s: &str) -> Result<T, String> {
    let n: i128 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected a whole number, got `{s}`"))?;
    if n < 0 {
        return Err(format!("must be ≥ 0, got {n}"));
    }
    T::try_from(n).map_err(|_| format!("too large, got {n}"))
}

fn nonneg(flag: &str, x: f64) -> Result<f64, CliError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(CliError::flag(
            flag,
            format!("must be finite and ≥ 0, got {x}"),
        ))
    }
}

fn unit(flag: &str, x: f64) -> Result<f64, CliError> {
    if x.is_finite() && (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(CliError::flag(flag, format!("must be in [0, 1], got {x}")))
    }
}

/// Refuses a run whose curve could have more than [`MAX_POINTS_PER_RUN`]
/// points (the sweep's limit, by the same count, [`limits::curve_points`]):
/// the whole curve is kept in memory and written at the end, so `--steps
/// 4294967295 --bin 1` grew by tens of MB a second until allocation failed.
/// The message names the flags that make the count.
fn check_points(
    task: Task,
    length: Length,
    bin_steps: Option<u64>,
    episode_steps: Option<u64>,
) -> Result<(), CliError> {
    let bin = bin_steps.unwrap_or(Recording::default().bin_steps);
    let points = limits::curve_points(task, length, bin, episode_steps);
    if points <= MAX_POINTS_PER_RUN {
        return Ok(());
    }
    let (what, fix) = match (task, length) {
        (Task::Pendulum, Length::Steps(n)) => match episode_steps {
            None => (
                format!("--steps {n} / --bin {bin} is {points} curve points per run"),
                "a larger --bin or fewer --steps",
            ),
            Some(e) => (
                format!(
                    "--steps {n} / --bin {bin} + --steps {n} / --episode-steps {e} is {points} \
                     curve points per run (reward bins and episodes)"
                ),
                "a larger --bin and --episode-steps, or fewer --steps",
            ),
        },
        (_, Length::Steps(n)) => (
            format!(
                "--steps {n} is up to {points} curve points per run (a reward bin per {bin} \
                 steps and an episode, of {} steps or more, each)",
                task.name()
            ),
            "fewer --steps, or --episodes",
        ),
        (_, Length::Episodes(n)) => (
            format!(
                "--episodes {n} is up to {points} curve points per run (an episode each, and a \
                 reward bin per {bin} of their up to {} steps each)",
                task.longest_episode().unwrap_or(0)
            ),
            "fewer --episodes",
        ),
    };
    Err(CliError::Usage(format!(
        "{what}, more than {MAX_POINTS_PER_RUN} (a run's curve is kept in memory and written \
         whole): use {fix}"
    )))
}

impl RunArgs {
    /// Checks every flag and fills in the task's and algorithm's defaults.
    /// Nothing is written.
    pub fn plan(&self) -> Result<RunPlan, CliError> {
        let task = Task::from(self.task);
        let algorithm = Algorithm::from(self.algorithm);
        let tiles = task.tile_coder::<f64>();
        let (active_features, n_features) = (tiles.n_active(), tiles.n_features());
        let divisor = active_features as f64;

        let (dv, du, dr) = match task {
            Task::Pendulum => (
                defaults::PENDULUM_ALPHA_V,
                defaults::PENDULUM_ALPHA_U,
                defaults::PENDULUM_ALPHA_R,
            ),
            Task::MountainCar => (
                defaults::MOUNTAIN_CAR_ALPHA_V,
                defaults::MOUNTAIN_CAR_ALPHA_U,
                defaults::MOUNTAIN_CAR_ALPHA_R,
            ),
            Task::Robot(_) => unreachable!("`acrl run` offers the Section V tasks"),
        };
        let step = |flag: &str, given: Option<f64>, default: f64| -> Result<StepSize, CliError> {
            let factor = nonneg(flag, given.unwrap_or(default))?;
            Ok(StepSize {
                factor,
                applied: factor / divisor,
            })
        };
        let alpha_v = step("--alpha-v", self.alpha_v, dv)?;
        let alpha_u = step("--alpha-u", self.alpha_u, du)?;
        let alpha_r = step("--alpha-r", self.alpha_r, dr)?;
        let alpha_w = step("--alpha-w", self.alpha_w, alpha_v.factor)?;

        let (lambda, tau) = match (self.lambda, self.tau) {
            (Some(_), Some(_)) => {
                return Err(CliError::flag("--tau", "cannot be used with --lambda"));
            }
            (Some(l), None) => {
                let l = unit("--lambda", l)?;
                (l, 1.0 / (1.0 - l))
            }
            (None, t) => {
                let t = t.unwrap_or(defaults::TAU);
                if !(t.is_finite() && t >= 1.0) {
                    return Err(CliError::flag(
                        "--tau",
                        format!("must be finite and ≥ 1, got {t}"),
                    ));
                }
                (1.0 - 1.0 / t, t)
            }
        };
        let gamma = unit("--gamma", self.gamma)?;

        if !(self.sigma0.is_finite() && self.sigma0 > 0.0) {
            return Err(CliError::flag(
                "--sigma0",
                format!("must be finite and > 0, got {}", self.sigma0),
            ));
        }
        let preset = if self.rlpark {
            PolicyParams::<f64>::rlpark()
        } else {
            PolicyParams::paper()
        };
        let sigma_epsilon = nonneg(
            "--sigma-epsilon",
            self.sigma_epsilon.unwrap_or(preset.sigma_epsilon),
        )?;
        let sigma_min = nonneg("--sigma-min", self.sigma_min)?;
        if !self.mu0.is_finite() {
            return Err(CliError::flag(
                "--mu0",
                format!("must be finite, got {}", self.mu0),
            ));
        }
        let policy = PolicyParams {
            mean_offset: self.mu0,
            sigma_scale: self.sigma0,
            sigma_epsilon,
            sigma_min,
        };
        let default_threshold = if self.rlpark { 1e-8 } else { 0.0 };
        let trace_threshold = nonneg(
            "--trace-threshold",
            self.trace_threshold.unwrap_or(default_threshold),
        )?;

        let (length, bin_steps) = self.length(task)?;
        let episode_steps = match (task, self.episode_steps) {
            (_, None) => None,
            (Task::Pendulum, Some(0)) => {
                return Err(CliError::flag(
                    "--episode-steps",
                    "must be at least 1, got 0",
                ));
            }
            (Task::Pendulum, Some(n)) => Some(n),
            (task, Some(_)) => {
                return Err(CliError::flag(
                    "--episode-steps",
                    format!(
                        "applies to the pendulum only ({}'s episodes end by themselves)",
                        task.name()
                    ),
                ));
            }
        };
        check_points(task, length, bin_steps, episode_steps)?;
        let setting = self.setting.map_or(task.setting(), Setting::from);
        self.check_applies(task, algorithm, setting)?;

        let out = self.out.clone().unwrap_or_else(|| {
            PathBuf::from("runs").join(format!(
                "{}-{}-{}-{}",
                task.name(),
                algorithm.name(),
                self.seed,
                self.run
            ))
        });
        if out.as_os_str().is_empty() {
            return Err(CliError::flag("--out", "must not be empty"));
        }

        let plan = RunPlan {
            task,
            algorithm,
            setting,
            sigma_scaling: self
                .sigma_scaling
                .map_or(algorithm.default_sigma_scaling(), SigmaScaling::from),
            active_features,
            n_features,
            alpha_v,
            alpha_u,
            alpha_r,
            alpha_w,
            lambda,
            tau,
            lambda_given: self.lambda.is_some(),
            gamma,
            policy,
            trace_threshold,
            rlpark: self.rlpark,
            length,
            bin_steps,
            episode_steps,
            seed: self.seed,
            run: self.run,
            precision: self.precision,
            implementation: self.implementation,
            out,
            progress: !self.no_progress,
        };
        // The agent's own checks, in the arithmetic that will run.
        match plan.precision {
            Precision::F32 => plan.agent_config::<f32>().map(drop)?,
            Precision::F64 => plan.agent_config::<f64>().map(drop)?,
        }
        Ok(plan)
    }

    /// Refuses a step size given for a part the run does not have, rather
    /// than ignore it: α_v without a critic (A), α_w outside INAC and INAC-S,
    /// and a nonzero α_r outside the average-reward setting (as a spec's
    /// `grid.alpha_r` on mountain car).
    fn check_applies(
        &self,
        task: Task,
        algorithm: Algorithm,
        setting: Setting,
    ) -> Result<(), CliError> {
        if self.alpha_v.is_some() && !algorithm.has_critic() {
            return Err(CliError::flag(
                "--alpha-v",
                "applies to algorithms with a critic (AC, AC-S, INAC, INAC-S); A has none",
            ));
        }
        if self.alpha_w.is_some() && !algorithm.is_natural() {
            return Err(CliError::flag(
                "--alpha-w",
                format!(
                    "applies to INAC and INAC-S only (the natural gradient's w), not {algorithm}"
                ),
            ));
        }
        if let Some(r) = self.alpha_r
            && r != 0.0
            && setting != Setting::AverageReward
        {
            let whose = if self.setting.is_some() {
                "--setting".to_owned()
            } else {
                format!("{}'s", task.name())
            };
            return Err(CliError::flag(
                "--alpha-r",
                format!(
                    "applies to the average-reward setting only (r̄); this run is {setting} ({whose}): omit it or give 0, got {r}"
                ),
            ));
        }
        Ok(())
    }

    fn length(&self, task: Task) -> Result<(Length, Option<u64>), CliError> {
        let max_steps = u64::from(u32::MAX);
        let length = match (self.steps, self.episodes) {
            (Some(_), Some(_)) => {
                return Err(CliError::flag("--steps", "cannot be used with --episodes"));
            }
            (Some(n), None) => {
                if n == 0 || n > max_steps {
                    return Err(CliError::flag(
                        "--steps",
                        format!(
                            "must be in 1..={max_steps} (the generator's step key is 32 bits), got {n}"
                        ),
                    ));
                }
                Length::Steps(n)
            }
            (None, Some(n)) => {
                if task == Task::Pendulum {
                    return Err(CliError::flag(
                        "--episodes",
                        "the pendulum is a continuing task with no episodes; use --steps",
                    ));
                }
                // The longest episode bounds `--episodes`, so that the
                // generator's 32-bit step counter cannot wrap.
                let max = max_steps / task.longest_episode().unwrap_or(1);
                if n == 0 || n > max {
                    return Err(CliError::flag(
                        "--episodes",
                        format!(
                            "must be in 1..={max} (the generator's step key is 32 bits), got {n}"
                        ),
                    ));
                }
                Length::Episodes(n)
            }
            (None, None) => match task {
                Task::Pendulum => Length::Steps(defaults::PENDULUM_STEPS),
                Task::MountainCar => Length::Episodes(defaults::MOUNTAIN_CAR_EPISODES),
                Task::Robot(_) => unreachable!("`acrl run` offers the Section V tasks"),
            },
        };
        let bin = match (task, self.bin) {
            (Task::MountainCar, Some(_)) => {
                return Err(CliError::flag(
                    "--bin",
                    "applies to the pendulum only (mountain car's curve is per episode)",
                ));
            }
            (Task::MountainCar, None) => None,
            (Task::Robot(_), _) => unreachable!("`acrl run` offers the Section V tasks"),
            (Task::Pendulum, given) => {
                let bin = given.unwrap_or(defaults::PENDULUM_BIN);
                let Length::Steps(steps) = length else {
                    unreachable!("pendulum runs steps")
                };
                if bin == 0 {
                    return Err(CliError::flag("--bin", "must be at least 1, got 0"));
                }
                if steps % bin != 0 {
                    let which = if given.is_some() {
                        ""
                    } else {
                        " (the default)"
                    };
                    return Err(CliError::flag(
                        "--bin",
                        format!("{bin}{which} must divide --steps {steps}"),
                    ));
                }
                Some(bin)
            }
        };
        Ok((length, bin))
    }
}

impl RunPlan {
    /// The agent's configuration in `R`, checked by [`AgentConfig::validate`]
    /// with its field names mapped to flags.
    pub fn agent_config<R: Real>(&self) -> Result<AgentConfig<R>, CliError> {
        let r = R::from_f64;
        let config = AgentConfig {
            algorithm: self.algorithm,
            sigma_scaling: self.sigma_scaling,
            setting: self.setting,
            gamma: r(self.gamma),
            lambda: r(self.lambda),
            alpha_v: r(self.alpha_v.applied),
            alpha_u: r(self.alpha_u.applied),
            alpha_r: r(self.alpha_r.applied),
            alpha_w: r(self.alpha_w.applied),
            policy: PolicyParams {
                mean_offset: r(self.policy.mean_offset),
                sigma_scale: r(self.policy.sigma_scale),
                sigma_epsilon: r(self.policy.sigma_epsilon),
                sigma_min: r(self.policy.sigma_min),
            },
            trace_threshold: r(self.trace_threshold),
            n_features: self.n_features,
            divergence: DivergenceRule::default(),
            r_bar0: R::ZERO,
        };
        config.validate().map_err(|e| self.config_error(e))?;
        Ok(config)
    }

    /// The run's [`RunOptions`] (`--episode-steps`).
    pub fn options(&self) -> RunOptions {
        RunOptions {
            pendulum_episode_steps: self.episode_steps,
        }
    }

    /// What the run records.
    pub fn recording(&self) -> Recording {
        Recording {
            bin_steps: self.bin_steps.unwrap_or(Recording::default().bin_steps),
        }
    }

    fn config_error(&self, e: ConfigError) -> CliError {
        let flag = match e.field {
            "gamma" => "--gamma",
            "lambda" if self.lambda_given => "--lambda",
            "lambda" => "--tau",
            "alpha_v" => "--alpha-v",
            "alpha_u" => "--alpha-u",
            "alpha_r" => "--alpha-r",
            "alpha_w" => "--alpha-w",
            "trace_threshold" => "--trace-threshold",
            "sigma_epsilon" => "--sigma-epsilon",
            "sigma_min" => "--sigma-min",
            "sigma_scale" => "--sigma0",
            "mean_offset" => "--mu0",
            other => return CliError::Usage(format!("agent `{other}`: {}", e.reason)),
        };
        let what = if e.field.starts_with("alpha_") {
            format!("the applied step size (factor/{}) ", self.active_features)
        } else {
            String::new()
        };
        CliError::flag(
            flag,
            format!("{what}{} in {} arithmetic", e.reason, self.precision.name()),
        )
    }
}
