//! One learning run of AC-S on the simulated robot, episode by episode, with
//! an optional wall-clock pacing of the control loop.
//!
//! Per step t (counted from 0 across episodes), as [`crate::experiment`]:
//! ```text
//! x = tiles(observation)     π = agent.policy(x)
//! z = gaussian(seed, run, t, Stream::Action)      a = z·σ + μ (the robot clips)
//! r, s′ = robot.step(a)      (sensor noise: gaussian(seed, run, t, Stream::Env))
//! agent.update(x, a, r, x′ or terminal)
//! ```
//! An episode ends at the target speed (terminal) or at the robot's episode
//! cut (truncated: bootstrap from s′); then the robot is stopped, the traces
//! cleared and, in the transition experiment, the robot put on the ground
//! after episode `switch_after`.

use std::time::{Duration, Instant};

use acrl_envs::Environment;
use acrl_envs::robot::{self, Contact, Robot, RobotConfig, RobotConfigError};
use acrl_reference::agent::{Agent, AgentConfig, ConfigError, Learner};
use acrl_reference::fast::FastAgent;
use acrl_reference::{Algorithm, PolicyParams, Real, Setting, SigmaScaling};

use crate::experiment::{Implementation, learning_step};

/// RLPark's trace threshold (1e-8), which selects the sparse trace path.
pub const TRACE_THRESHOLD: f64 = 1e-8;

/// The paper's agent for the robot (Section VI): AC-S with only the mean's
/// compatible features scaled by σ², α_v = 1/m, α_u = 0.1/m (m = 51),
/// α_r = 0, γ = 0.99, λ = 0.7, σ0 = 40, σ ≥ 1, trace threshold
/// [`TRACE_THRESHOLD`].
pub fn paper_agent<R: Real>() -> AgentConfig<R> {
    let m = robot::features::N_ACTIVE as f64;
    let mut cfg = AgentConfig::new(
        Algorithm::ACS,
        Setting::StartingState,
        robot::features::N_FEATURES,
        R::from_f64(0.7),
        R::from_f64(1.0 / m),
        R::from_f64(0.1 / m),
        R::ZERO,
    );
    cfg.gamma = R::from_f64(0.99);
    cfg.sigma_scaling = SigmaScaling::MeanOnly;
    cfg.policy = PolicyParams {
        sigma_scale: R::from_f64(40.0),
        sigma_min: R::ONE,
        ..PolicyParams::paper()
    };
    cfg.trace_threshold = R::from_f64(TRACE_THRESHOLD);
    cfg
}

/// Everything that determines one robot run, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotRunSpec<R> {
    /// The robot and task (its `contact` is the starting mode).
    pub robot: RobotConfig,
    /// The agent.
    pub agent: AgentConfig<R>,
    /// Put the robot on the ground after this many episodes (`None`: never).
    pub switch_after: Option<u64>,
    /// Episodes to run.
    pub episodes: u64,
    /// The seed.
    pub seed: u32,
    /// The run number.
    pub run: u32,
}

/// One finished episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeRecord {
    /// The contact mode it ran in.
    pub contact: Contact,
    /// Steps (control cycles).
    pub steps: u64,
    /// The undiscounted return Σr.
    pub total_reward: f64,
    /// Σ i² of the measured current over its steps, A².
    pub sum_current_sq: f64,
    /// σ at the episode's first state (the start state is the same every
    /// episode, so this tracks the learned σ).
    pub sigma_start: f64,
    /// The mean of σ over the episode's steps.
    pub sigma_mean: f64,
    /// Energy drawn from the supply (true, not measured), J.
    pub energy: f64,
    /// Whether it ended at the target speed (else it was cut).
    pub reached: bool,
}

/// Compute time per control cycle and missed deadlines of a paced run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timing {
    /// Compute time of each cycle (policy, physics, features, update), ns.
    pub compute_ns: Vec<u64>,
    /// Cycles whose compute finished after their deadline.
    pub missed: u64,
    /// Wall time of the whole run, s.
    pub wall_seconds: f64,
}

/// What a run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotRunResult {
    /// Every episode, in order.
    pub episodes: Vec<EpisodeRecord>,
    /// Steps taken.
    pub steps: u64,
    /// The final weights' fingerprint.
    pub fingerprint: u64,
    /// Set when the agent refused a step because of divergence (the run stopped).
    pub diverged_at: Option<u64>,
    /// Set for a paced (real-time) run.
    pub timing: Option<Timing>,
}

/// Why a robot run could not start.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotRunError {
    /// The robot configuration.
    Robot(RobotConfigError),
    /// The agent configuration.
    Agent(ConfigError),
}

impl std::fmt::Display for RobotRunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Robot(e) => e.fmt(f),
            Self::Agent(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for RobotRunError {}

/// Runs `spec` with `implementation`, as fast as possible (`pace` = `None`)
/// or with each control cycle waiting for its wall-clock deadline, calling
/// `on_episode` after each episode.
pub fn run<R: Real>(
    spec: &RobotRunSpec<R>,
    implementation: Implementation,
    pace: Option<Duration>,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
) -> Result<RobotRunResult, RobotRunError> {
    match implementation {
        Implementation::Reference => run_learner(
            spec,
            Agent::new(spec.agent).map_err(RobotRunError::Agent)?,
            pace,
            on_episode,
        ),
        Implementation::Fast => run_learner(
            spec,
            FastAgent::new(spec.agent).map_err(RobotRunError::Agent)?,
            pace,
            on_episode,
        ),
    }
}

fn run_learner<R: Real>(
    spec: &RobotRunSpec<R>,
    mut agent: impl Learner<R>,
    pace: Option<Duration>,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
) -> Result<RobotRunResult, RobotRunError> {
    let mut env = Robot::<R>::new(spec.robot).map_err(RobotRunError::Robot)?;
    let tiles = robot::tile_coder(&env);
    if spec.agent.n_features != tiles.n_features() {
        return Err(RobotRunError::Agent(ConfigError {
            field: "n_features",
            reason: format!(
                "{} features, but the robot has {}",
                spec.agent.n_features,
                tiles.n_features()
            ),
        }));
    }
    let mut out = RobotRunResult {
        episodes: Vec::with_capacity(spec.episodes as usize),
        steps: 0,
        fingerprint: 0,
        diverged_at: None,
        timing: pace.map(|_| Timing::default()),
    };
    let start = Instant::now();
    let mut deadline = start;
    let mut t: u64 = 0;
    let mut x = Vec::with_capacity(tiles.n_active());
    let mut x_next = Vec::with_capacity(tiles.n_active());
    'episodes: for episode in 0..spec.episodes {
        if spec.switch_after == Some(episode) {
            env.set_contact(Contact::Ground);
        }
        env.reset();
        agent.begin_episode();
        tiles.active_into(env.observation(), &mut x);
        let sigma_start = agent.policy(&x).sigma.to_f64();
        let (mut total, mut sum_i2, mut sigma_sum, mut energy) = (R::ZERO, R::ZERO, 0.0, R::ZERO);
        let mut steps = 0u64;
        loop {
            let cycle_start = Instant::now();
            let step = learning_step(
                &mut agent,
                &mut env,
                &tiles,
                &x,
                &mut x_next,
                spec.seed,
                spec.run,
                t,
            );
            if step.report.diverged.is_some() {
                out.diverged_at = Some(t);
                break 'episodes;
            }
            let (pi, outcome) = (step.policy, step.outcome);
            if let (Some(cycle), Some(timing)) = (pace, out.timing.as_mut()) {
                let done = Instant::now();
                timing
                    .compute_ns
                    .push((done - cycle_start).as_nanos() as u64);
                deadline += cycle;
                if done > deadline {
                    timing.missed += 1;
                    deadline = done;
                } else {
                    std::thread::sleep(deadline - done);
                }
            }
            t += 1;
            steps += 1;
            total += outcome.reward;
            let i = env.measured_current();
            sum_i2 += i * i;
            sigma_sum += pi.sigma.to_f64();
            energy += env.last_cycle().supply_energy;
            if outcome.terminal || outcome.truncated {
                let record = EpisodeRecord {
                    contact: env.contact(),
                    steps,
                    total_reward: total.to_f64(),
                    sum_current_sq: sum_i2.to_f64(),
                    sigma_start,
                    sigma_mean: sigma_sum / steps as f64,
                    energy: energy.to_f64(),
                    reached: outcome.terminal,
                };
                on_episode(&record);
                out.episodes.push(record);
                break;
            }
            std::mem::swap(&mut x, &mut x_next);
        }
    }
    out.steps = t;
    out.fingerprint = agent.weights().fingerprint();
    if let Some(timing) = out.timing.as_mut() {
        timing.wall_seconds = start.elapsed().as_secs_f64();
    }
    Ok(out)
}

/// The `q`-quantile (0 ≤ q ≤ 1, nearest rank) of `sorted`, or 0 when empty.
pub fn quantile(sorted: &[u64], q: f64) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}
