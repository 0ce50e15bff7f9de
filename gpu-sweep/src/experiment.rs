//! One learning run: environment, tile coder, agent and random numbers, the
//! loop every backend implements.
//!
//! Per step t (counted from 0 across episodes):
//! ```text
//! x    = tiles(observation)                        (kept from the previous step)
//! π    = agent.policy(x)                           μ(s), σ(s) — Section IV
//! z    = gaussian(seed, run, t, stream 0)          Box–Muller on Threefry-2x32-20
//! a    = z·σ + μ                                   unclipped; the environment clips
//! r, s′ = env.step(a)
//! x′   = tiles(s′), or none when s′ is terminal
//! agent.update(x, a, r, x′)                        Section III-B
//! if s′ is terminal or the episode is cut: record the episode, reset the
//!   environment, and (starting-state setting) clear the traces
//! ```
//! The run stops after its length (steps or episodes) or at the first step the
//! agent refuses because of divergence.
//!
//! [`RunOptions::pendulum_episode_steps`] makes the pendulum episodic (as
//! RLPark's pendulum test does, 5,000-step episodes): the run is cut into
//! episodes of that many steps, each from the start state with its traces
//! cleared (r̄ and the weights carry on), instead of the paper's
//! re-initialisation every 1,000 steps inside one continuing run.

use acrl_envs::robot::{self, Contact, Robot, RobotConfig};
use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, StepOutcome};
use acrl_reference::agent::{
    Agent, AgentConfig, ConfigError, DivergenceCause, Learner, StepReport, Transition,
};
use acrl_reference::algorithm::Setting;
use acrl_reference::fast::FastAgent;
use acrl_reference::policy::Gaussian;
use acrl_reference::rng::{BLOCK, DrawKey, Stream, gaussian, gaussian_block};
use acrl_reference::{Real, TileCoder};

/// The paper's tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Task {
    /// Continuous mountain car (starting state, per-episode curve).
    MountainCar,
    /// Pendulum swing-up (average reward, binned-reward curve).
    Pendulum,
    /// The simulated omni-wheel robot of Section VI (starting state,
    /// per-episode curve).
    Robot(RobotTask),
}

/// The robot task's settings in a sweep: the control cycle, where the robot
/// starts, and when it is put on the ground (the transition experiment).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RobotTask {
    /// The control cycle, ms (1..=[`RobotTask::MAX_CYCLE_MS`]).
    pub cycle_ms: u32,
    /// The contact mode of the first episode.
    pub contact: Contact,
    /// Put the robot on the ground before episode `n` (0-based), i.e. after
    /// `n` completed episodes; `None`: never switch.
    pub ground_after: Option<u64>,
}

impl RobotTask {
    /// The longest control cycle a sweep accepts, ms (2,500 fine steps at
    /// 250 ms; 1 s is 10,000).
    pub const MAX_CYCLE_MS: u32 = 1000;

    /// The robot's configuration at the start of a run.
    pub fn config(&self) -> RobotConfig {
        RobotConfig::new(self.cycle_ms, self.contact)
    }

    /// A robot at rest in its starting mode.
    ///
    /// # Panics
    /// When `cycle_ms` is 0 or not below [`RobotTask::MAX_CYCLE_MS`]: sweep
    /// specs check it first.
    pub fn robot<R: Real>(&self) -> Robot<R> {
        assert!(
            (1..=Self::MAX_CYCLE_MS).contains(&self.cycle_ms),
            "robot cycle {} ms outside 1..={} ms",
            self.cycle_ms,
            Self::MAX_CYCLE_MS
        );
        Robot::new(self.config()).expect("the default robot with a 1..=1000 ms cycle is valid")
    }
}

impl Task {
    /// The paper's two benchmark tasks of Section V.
    pub const ALL: [Task; 2] = [Task::MountainCar, Task::Pendulum];

    /// The command-line and trace-format name.
    pub fn name(self) -> &'static str {
        match self {
            Self::MountainCar => "mountain-car",
            Self::Pendulum => "pendulum",
            Self::Robot(_) => "robot",
        }
    }

    /// Parses [`Task::name`]'s spelling of the two Section V tasks.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == s)
    }

    /// The task's environment, as the paper defines it.
    pub fn environment<R: Real>(self) -> Box<dyn Environment<R>> {
        match self {
            Self::MountainCar => Box::new(MountainCar::paper()),
            Self::Pendulum => Box::new(Pendulum::paper()),
            Self::Robot(r) => Box::new(r.robot::<R>()),
        }
    }

    /// The most steps an episode of this task takes before it is cut:
    /// mountain car's 5,000, the robot's cut at its cycle; `None` for the
    /// pendulum, a continuing task.
    pub fn longest_episode(self) -> Option<u64> {
        match self {
            Self::MountainCar => Some(u64::from(acrl_envs::mountain_car::PAPER_MAX_STEPS)),
            Self::Pendulum => None,
            Self::Robot(r) => Some(r.config().max_episode_steps),
        }
    }

    /// The paper's setting for this task.
    pub fn setting(self) -> Setting {
        match self {
            Self::MountainCar | Self::Robot(_) => Setting::StartingState,
            Self::Pendulum => Setting::AverageReward,
        }
    }

    /// The paper's features for this task: ten 10×10 tilings plus the
    /// constant (Section V); the robot's five groups of ten 10×10×10 tilings
    /// plus the constant (Section VI).
    pub fn tile_coder<R: Real>(self) -> TileCoder<R> {
        match self {
            Self::Robot(r) => robot::tile_coder(&r.robot::<R>()),
            _ => {
                let ranges = self.environment::<R>().observation_ranges();
                TileCoder::paper_2d([ranges[0], ranges[1]])
            }
        }
    }
}

/// How long a run lasts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Length {
    /// A number of time steps.
    Steps(u64),
    /// A number of completed episodes.
    Episodes(u64),
}

/// What a run records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recording {
    /// Mean reward over consecutive bins of this many steps (the pendulum's
    /// curve; the paper smooths over 10,000 steps).
    pub bin_steps: u64,
}

impl Default for Recording {
    fn default() -> Self {
        Self { bin_steps: 10_000 }
    }
}

/// Everything that determines one run, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec<R> {
    /// The task.
    pub task: Task,
    /// The agent (its `n_features` must match the task's tile coder).
    pub agent: AgentConfig<R>,
    /// The seed.
    pub seed: u32,
    /// The run number (the second key word of the generator).
    pub run: u32,
    /// How long.
    pub length: Length,
    /// What to record.
    pub recording: Recording,
}

/// One finished episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Episode {
    /// The sum of rewards (undiscounted).
    pub total_reward: f64,
    /// Number of steps.
    pub steps: u64,
    /// Whether it ended at a terminal state (else it was cut by the time limit).
    pub reached_terminal: bool,
}

/// Where a run diverged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Divergence {
    /// The step the agent refused.
    pub step: u64,
    /// What tripped the rule.
    pub cause: DivergenceCause,
}

/// What a run produced. Curve values are computed in `R` and widened to f64.
///
/// Equality compares every float by its bits, so two results are equal
/// exactly when the runs were bit-for-bit the same (NaN included: the last
/// accepted update of a diverging run may leave non-finite weights, which the
/// next step's divergence check then catches).
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Completed episodes, in order.
    pub episodes: Vec<Episode>,
    /// Mean reward of each completed bin of `bin_steps` steps.
    pub reward_bins: Vec<f64>,
    /// Steps taken (updates applied).
    pub steps: u64,
    /// Set when the run stopped because of divergence.
    pub diverged: Option<Divergence>,
    /// [`acrl_reference::agent::Weights::fingerprint`] of the final weights.
    pub fingerprint: u64,
    /// The final weights' sums (v, u_μ, u_σ, w_μ, w_σ) and r̄.
    pub weight_sums: [f64; 6],
}

impl PartialEq for RunResult {
    fn eq(&self, other: &Self) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let episode = |e: &Episode| (e.total_reward.to_bits(), e.steps, e.reached_terminal);
        self.episodes
            .iter()
            .map(episode)
            .eq(other.episodes.iter().map(episode))
            && bits(&self.reward_bins) == bits(&other.reward_bins)
            && self.steps == other.steps
            && self.diverged == other.diverged
            && self.fingerprint == other.fingerprint
            && bits(&self.weight_sums) == bits(&other.weight_sums)
    }
}

/// Which implementation of the update a run uses; both give the same bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Implementation {
    /// [`acrl_reference::agent::Agent`], the readable definition.
    Reference,
    /// [`acrl_reference::fast::FastAgent`], fused dense passes or sparse traces.
    Fast,
}

/// What a run may do beyond its [`RunSpec`], which sweeps and every backend
/// share (the default: nothing more).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Pendulum only: episodes of this many steps (≥ 1), each from the start
    /// state with the traces cleared, the last step of each a truncation
    /// (bootstrapped from the real s′); the paper's re-initialisation every
    /// 1,000 steps is off. `None`: the paper's continuing pendulum.
    pub pendulum_episode_steps: Option<u64>,
}

/// Checks that `spec` can run, then runs it (with the fast implementation).
pub fn run<R: Real>(spec: &RunSpec<R>) -> Result<RunResult, ConfigError> {
    run_with_progress(spec, Implementation::Fast, &mut |_| {})
}

/// [`run`] with a chosen implementation, calling `progress(steps_done)` every
/// 4,096 steps and at the end.
pub fn run_with_progress<R: Real>(
    spec: &RunSpec<R>,
    implementation: Implementation,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ConfigError> {
    run_with_options(spec, implementation, &RunOptions::default(), progress)
}

/// [`run_with_progress`] with [`RunOptions`]. An option that does not apply
/// to the task (episodes of the pendulum on another task) or that cannot run
/// (episodes of 0 steps) is a [`ConfigError`].
pub fn run_with_options<R: Real>(
    spec: &RunSpec<R>,
    implementation: Implementation,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ConfigError> {
    if let Some(n) = options.pendulum_episode_steps {
        if spec.task != Task::Pendulum {
            return Err(ConfigError {
                field: "pendulum_episode_steps",
                reason: format!(
                    "applies to the pendulum only, not `{}` (whose episodes end by themselves)",
                    spec.task.name()
                ),
            });
        }
        if n == 0 {
            return Err(ConfigError {
                field: "pendulum_episode_steps",
                reason: "must be at least 1, got 0".into(),
            });
        }
    }
    match implementation {
        Implementation::Reference => run_learner(spec, Agent::new(spec.agent)?, options, progress),
        Implementation::Fast => run_learner(spec, FastAgent::new(spec.agent)?, options, progress),
    }
}

/// The pendulum cut into episodes of `episode_steps` steps: never
/// re-initialised inside an episode, the last step of each truncated.
#[derive(Clone, Debug)]
pub struct EpisodicPendulum<R> {
    inner: Pendulum<R>,
    episode_steps: u64,
    steps: u64,
}

impl<R: Real> EpisodicPendulum<R> {
    /// Episodes of `episode_steps` steps (≥ 1; 0 behaves as 1).
    pub fn new(episode_steps: u64) -> Self {
        Self {
            inner: Pendulum::new(None),
            episode_steps: episode_steps.max(1),
            steps: 0,
        }
    }

    /// Steps taken in the current episode.
    pub fn episode_step(&self) -> u64 {
        self.steps
    }
}

impl<R: Real> Environment<R> for EpisodicPendulum<R> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn observation(&self) -> &[R] {
        self.inner.observation()
    }
    fn observation_ranges(&self) -> Vec<(R, R)> {
        self.inner.observation_ranges()
    }
    fn action_range(&self) -> (R, R) {
        self.inner.action_range()
    }
    fn setting(&self) -> Setting {
        self.inner.setting()
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.steps = 0;
    }
    fn step(&mut self, a: R, ctx: StepContext) -> StepOutcome<R> {
        let mut o = self.inner.step(a, ctx);
        self.steps += 1;
        o.truncated = self.steps >= self.episode_steps;
        o
    }
    fn set_observation(&mut self, obs: &[R]) -> Result<(), String> {
        self.inner.set_observation(obs)
    }
}

/// What one step of the learning loop did.
#[derive(Clone, Copy, Debug)]
pub struct StepDone<R> {
    /// The policy at s, with the weights before the update.
    pub policy: Gaussian<R>,
    /// The action drawn (unclipped; the environment clips it).
    pub action: R,
    /// The environment's reward and how the episode goes on.
    pub outcome: StepOutcome<R>,
    /// The agent's report: v, v′, μ, σ, δ, r̄, and `diverged`, set when it
    /// refused the update (the run stops there).
    pub report: StepReport<R>,
}

/// One step of the loop, the same for every task and backend: the policy at
/// `x`, the action from `gaussian(seed, run, t, Stream::Action)`, the
/// environment's step (its own draws keyed by (seed, run, t)), the features
/// of s′ into `x_next` unless s′ is terminal, and the agent's update.
#[allow(clippy::too_many_arguments)]
pub fn learning_step<R: Real, E: Environment<R> + ?Sized>(
    agent: &mut impl Learner<R>,
    env: &mut E,
    tiles: &TileCoder<R>,
    x: &[u32],
    x_next: &mut Vec<u32>,
    seed: u32,
    run: u32,
    t: u64,
) -> StepDone<R> {
    let z = gaussian::<R>(DrawKey::new(seed, run, t as u32, Stream::Action));
    learning_step_drawn(agent, env, tiles, x, x_next, seed, run, t, z)
}

/// [`learning_step`] with its action noise `z` = `gaussian(seed, run, t,
/// Stream::Action)` already drawn (by [`ActionDraws`], a block ahead).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn learning_step_drawn<R: Real, E: Environment<R> + ?Sized>(
    agent: &mut impl Learner<R>,
    env: &mut E,
    tiles: &TileCoder<R>,
    x: &[u32],
    x_next: &mut Vec<u32>,
    seed: u32,
    run: u32,
    t: u64,
    z: R,
) -> StepDone<R> {
    let policy = agent.policy(x);
    let action = policy.sample(z);
    let ctx = StepContext {
        seed,
        run,
        step: t as u32,
    };
    let outcome = env.step(action, ctx);
    if !outcome.terminal {
        tiles.active_into(env.observation(), x_next);
    }
    let report = agent.update(&Transition {
        x,
        a: action,
        r: outcome.reward,
        x_next: (!outcome.terminal).then_some(x_next.as_slice()),
    });
    StepDone {
        policy,
        action,
        outcome,
        report,
    }
}

/// A run's action noise, drawn [`BLOCK`] steps at a time
/// ([`gaussian_block`]: the same bits as [`gaussian`] step by step).
#[derive(Clone, Debug)]
pub struct ActionDraws<R> {
    seed: u32,
    run: u32,
    /// The first step of `z`, or `None` before the first draw.
    start: Option<u64>,
    z: [R; BLOCK],
}

impl<R: Real> ActionDraws<R> {
    /// No draws yet for run `run` of sweep `seed`.
    pub fn new(seed: u32, run: u32) -> Self {
        Self {
            seed,
            run,
            start: None,
            z: [R::ZERO; BLOCK],
        }
    }

    /// `gaussian(seed, run, t, Stream::Action)`, from the block holding `t`
    /// (drawn now if it is not the current one).
    #[inline]
    pub fn at(&mut self, t: u64) -> R {
        let start = t - t % BLOCK as u64;
        if self.start != Some(start) {
            self.z = gaussian_block(self.seed, self.run, start as u32, Stream::Action);
            self.start = Some(start);
        }
        self.z[(t - start) as usize]
    }
}

fn run_learner<R: Real>(
    spec: &RunSpec<R>,
    agent: impl Learner<R>,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ConfigError> {
    let tiles = spec.task.tile_coder::<R>();
    if spec.agent.n_features != tiles.n_features() {
        return Err(ConfigError {
            field: "n_features",
            reason: format!(
                "{} features, but task `{}` has {}",
                spec.agent.n_features,
                spec.task.name(),
                tiles.n_features()
            ),
        });
    }
    match spec.task {
        Task::Robot(r) => {
            let mut env = r.robot::<R>();
            let switch = |env: &mut Robot<R>, done: u64| {
                if r.ground_after == Some(done) {
                    env.set_contact(Contact::Ground);
                }
            };
            run_loop(spec, agent, &mut env, &tiles, switch, false, progress)
        }
        Task::Pendulum if options.pendulum_episode_steps.is_some() => {
            let n = options.pendulum_episode_steps.unwrap_or(1);
            let mut env = EpisodicPendulum::<R>::new(n);
            run_loop(spec, agent, &mut env, &tiles, |_, _| {}, true, progress)
        }
        task => {
            let mut env = task.environment::<R>();
            run_loop(spec, agent, &mut *env, &tiles, |_, _| {}, false, progress)
        }
    }
}

/// The loop of the module's description on `env`; `between(env, n)` runs
/// before the environment is reset for episode n (after n episodes ended).
/// Traces are cleared at each episode's start in the starting-state setting,
/// and in any setting when `clear_traces` is set (the episodic pendulum).
/// A stop requested through [`crate::interrupt`] ends it with that error.
fn run_loop<R: Real, E: Environment<R> + ?Sized>(
    spec: &RunSpec<R>,
    mut agent: impl Learner<R>,
    env: &mut E,
    tiles: &TileCoder<R>,
    mut between: impl FnMut(&mut E, u64),
    clear_traces: bool,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ConfigError> {
    let clear_at_start = spec.agent.setting == Setting::StartingState || clear_traces;
    let bin = spec.recording.bin_steps.max(1);

    let mut out = RunResult {
        episodes: Vec::new(),
        reward_bins: Vec::new(),
        steps: 0,
        diverged: None,
        fingerprint: 0,
        weight_sums: [0.0; 6],
    };
    between(env, 0);
    env.reset();
    agent.begin_episode();
    let mut x = tiles.active(env.observation());
    let mut x_next = Vec::with_capacity(x.len());
    let (mut episode_reward, mut episode_steps) = (R::ZERO, 0u64);
    let mut bin_reward = R::ZERO;

    let mut draws = ActionDraws::new(spec.seed, spec.run);
    let mut t: u64 = 0;
    loop {
        let done = match spec.length {
            Length::Steps(n) => t >= n,
            Length::Episodes(n) => out.episodes.len() as u64 >= n,
        };
        if done {
            break;
        }
        let step = learning_step_drawn(
            &mut agent,
            env,
            tiles,
            &x,
            &mut x_next,
            spec.seed,
            spec.run,
            t,
            draws.at(t),
        );
        if let Some(cause) = step.report.diverged {
            out.diverged = Some(Divergence { step: t, cause });
            break;
        }
        let outcome = step.outcome;
        t += 1;
        episode_reward += outcome.reward;
        episode_steps += 1;
        bin_reward += outcome.reward;
        if t.is_multiple_of(bin) {
            out.reward_bins
                .push((bin_reward / R::from_f64(bin as f64)).to_f64());
            bin_reward = R::ZERO;
        }
        if outcome.terminal || outcome.truncated {
            out.episodes.push(Episode {
                total_reward: episode_reward.to_f64(),
                steps: episode_steps,
                reached_terminal: outcome.terminal,
            });
            (episode_reward, episode_steps) = (R::ZERO, 0);
            between(env, out.episodes.len() as u64);
            env.reset();
            if clear_at_start {
                agent.begin_episode();
            }
            tiles.active_into(env.observation(), &mut x);
        } else {
            std::mem::swap(&mut x, &mut x_next);
        }
        if t.is_multiple_of(4096) {
            if crate::interrupt::requested() {
                return Err(crate::interrupt::error());
            }
            progress(t);
        }
    }
    progress(t);
    out.steps = t;
    let w = agent.weights();
    out.fingerprint = w.fingerprint();
    let sums = w.sums();
    out.weight_sums = [
        sums[0].to_f64(),
        sums[1].to_f64(),
        sums[2].to_f64(),
        sums[3].to_f64(),
        sums[4].to_f64(),
        w.r_bar.to_f64(),
    ];
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Draws a block ahead are the draws step by step, in the loop's order
    /// and in any other: forwards across blocks, back into an earlier
    /// block, within one block out of order, and near the u32 wrap of the
    /// step key.
    #[test]
    fn action_draws_are_the_step_by_step_draws() {
        let (seed, run) = (3, 11);
        let mut draws = ActionDraws::<f32>::new(seed, run);
        let wrap = u64::from(u32::MAX) - 2;
        let order = (0..40)
            .chain([7, 3, 31, 8, 8, 0, 15, 9])
            .chain(wrap..wrap + 12)
            .chain([1 << 40, 5]);
        for t in order {
            let want = gaussian::<f32>(DrawKey::new(seed, run, t as u32, Stream::Action));
            assert_eq!(draws.at(t).to_bits(), want.to_bits(), "step {t}");
        }
    }
}
