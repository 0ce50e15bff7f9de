//! The simulated omni-wheel robot of the paper's Section VI: accelerate to a
//! target wheel speed while drawing little current.
//!
//! ## Description
//! A round robot with three omni-wheels, each driven by a brushed DC motor
//! through a gearbox ([`motor`]), spins in place. All three motors get the
//! same command, so by symmetry the three wheels turn at the same speed and
//! one drive train is simulated. The paper's robot (Degris, Pilarski & Sutton
//! 2012, Section VI) is a real one; this is a model of such a robot with
//! constants we chose (`docs/robot.md` lists each one, its unit and where its
//! value comes from). Starting-state setting, one episode per acceleration.
//!
//! ## Action
//! | | |
//! |---|---|
//! | action | the rotational motor command, in the robot's units: clipped to [−100, 100], percent of the supply voltage (V = a/100·V_s, averaged PWM) |
//!
//! ## Observation
//! The tile coder's input is the last five (measured speed, measured current,
//! previous command) triples, newest first:
//! `⟨ẋ_t, i_t, a_{t−1}, ẋ_{t−1}, i_{t−1}, a_{t−2}, …, ẋ_{t−4}, i_{t−4}, a_{t−5}⟩`
//! (15 numbers; entries before the episode's start are 0, the robot at rest).
//!
//! | entry | unit | range for tiling | measured how |
//! |---|---|---|---|
//! | ẋ | rad/s at the wheel | [−ẋ*, ẋ*] | encoder edges counted over the control cycle, divided by its length: quantised to 2π/(counts·G·cycle) |
//! | i | A | [−V_s/R, V_s/R] | instantaneous at the cycle's end, plus Gaussian noise (stream [`Stream::Env`]), rounded to the ADC step, clipped to ±5 A |
//! | a | command units | [−100, 100] | the clipped command applied |
//!
//! ## Reward
//! `r = −(1{|ẋ| < ẋ*} + 0.5·i²)` with the measured ẋ and i (i in amperes) of
//! the state reached: −1 per step until the target speed plus a penalty on
//! current. With the stall current V_s/R = 4 A the current term is at most
//! 8 per step, so the two terms trade off: the best constant current to
//! reach a speed (time ∝ 1/i, cost per step 1 + 0.5·i²) is √2 A, and the
//! best constant command is inside the range (about 50 suspended, 70 on the
//! ground; `docs/robot.md`).
//!
//! ## Starting state and termination
//! Each episode starts with the robot at rest (i = 0, ω = 0, encoder phase 0,
//! history 0): on the real robot, a stop phase between episodes that is not
//! learned from. It ends when the measured speed reaches the target in either
//! direction, |ẋ| ≥ ẋ* (terminal; the paper: "allowing it to spin freely in
//! either direction", see `docs/robot.md` for why the magnitude), or is cut
//! after [`RobotConfig::max_episode_steps`] steps (truncated).
//!
//! ## Simulation
//! The physics advances in fine steps of [`FINE_STEP_US`] µs whatever the
//! control cycle; a cycle of T µs is T/100 fine steps with the command held.
//! The contact mode ([`Contact`]) can be switched at any time
//! ([`Robot::set_contact`]): the state (current, speed, encoder phase) is
//! carried over unchanged, only the load changes.

pub mod features;
pub mod motor;

pub use features::tile_coder;
pub use motor::{Contact, DriveParams, DriveState, Load, Stepper};

use crate::{Environment, StepContext, StepOutcome, expect_len};
use acrl_reference::Real;
use acrl_reference::algorithm::Setting;
use acrl_reference::rng::{DrawKey, Stream, gaussian};

/// The fine integration step, µs.
pub const FINE_STEP_US: u32 = 100;
/// The command's bound, in the robot's units.
pub const COMMAND_MAX: f64 = 100.0;
/// Entries of the observation: 5 history offsets × (ẋ, i, a).
pub const OBSERVATION_LEN: usize = 15;
/// The history offsets k = 0…4 of the observation.
pub const HISTORY: usize = 5;
/// The current sensor's range, ±A.
pub const CURRENT_SENSOR_RANGE: f64 = 10.0;

/// Why a robot configuration cannot run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotConfigError(pub String);

impl std::fmt::Display for RobotConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RobotConfigError {}

/// Everything that defines the task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotConfig {
    /// The physical constants.
    pub params: DriveParams,
    /// The control cycle, µs (a positive multiple of [`FINE_STEP_US`]).
    pub cycle_us: u32,
    /// The target wheel speed ẋ*, rad/s.
    pub target_speed: f64,
    /// The contact mode at the start.
    pub contact: Contact,
    /// Steps after which an episode is cut (truncated, not terminal).
    pub max_episode_steps: u64,
}

/// The default target speed ẋ*, rad/s at the wheel: 30% of the no-load speed
/// at full voltage, reachable in both contact modes with margin (suspended
/// from command ≈ 35, on the ground from ≈ 50).
pub const DEFAULT_TARGET_SPEED: f64 = 10.0;
/// The default episode cut, in seconds of simulated time.
pub const DEFAULT_MAX_EPISODE_SECONDS: f64 = 20.0;

impl RobotConfig {
    /// The default robot and task with control cycle `cycle_ms` milliseconds,
    /// starting in `contact`.
    pub fn new(cycle_ms: u32, contact: Contact) -> Self {
        let cycle_us = cycle_ms.saturating_mul(1000);
        let steps = (DEFAULT_MAX_EPISODE_SECONDS * 1e6 / f64::from(cycle_us.max(1))).ceil();
        Self {
            params: DriveParams::critterbot_like(),
            cycle_us,
            target_speed: DEFAULT_TARGET_SPEED,
            contact,
            max_episode_steps: steps as u64,
        }
    }

    /// Checks the cycle, the target, the episode cut and the physical
    /// constants (finite; positive where a division or a range needs it).
    pub fn validate(&self) -> Result<(), RobotConfigError> {
        if self.cycle_us == 0 || !self.cycle_us.is_multiple_of(FINE_STEP_US) {
            return Err(RobotConfigError(format!(
                "robot cycle: must be a positive multiple of {FINE_STEP_US} µs, got {} µs",
                self.cycle_us
            )));
        }
        if !(self.target_speed.is_finite() && self.target_speed > 0.0) {
            return Err(RobotConfigError(format!(
                "robot target speed: must be finite and > 0, got {}",
                self.target_speed
            )));
        }
        let p = &self.params;
        let positive = [
            ("supply_voltage", p.supply_voltage),
            ("resistance", p.resistance),
            ("inductance", p.inductance),
            ("torque_constant", p.torque_constant),
            ("back_emf_constant", p.back_emf_constant),
            ("rotor_inertia", p.rotor_inertia),
            ("gear_ratio", p.gear_ratio),
            ("wheel_radius", p.wheel_radius),
            ("robot_radius", p.robot_radius),
            ("encoder_counts", p.encoder_counts),
            ("current_step", p.current_step),
        ];
        let non_negative = [
            ("motor_viscous", p.motor_viscous),
            ("motor_coulomb", p.motor_coulomb),
            ("wheel_inertia", p.wheel_inertia),
            ("robot_mass", p.robot_mass),
            ("robot_inertia", p.robot_inertia),
            ("rolling_resistance", p.rolling_resistance),
            ("floor_viscous", p.floor_viscous),
            ("gravity", p.gravity),
            ("current_noise", p.current_noise),
        ];
        for (name, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return Err(RobotConfigError(format!(
                    "robot `{name}`: must be finite and > 0, got {x}"
                )));
            }
        }
        for (name, x) in non_negative {
            if !(x.is_finite() && x >= 0.0) {
                return Err(RobotConfigError(format!(
                    "robot `{name}`: must be finite and ≥ 0, got {x}"
                )));
            }
        }
        if self.max_episode_steps == 0 {
            return Err(RobotConfigError(
                "robot episode cut: must be at least 1 step".into(),
            ));
        }
        Ok(())
    }

    /// Fine steps per control cycle.
    pub fn substeps(&self) -> u32 {
        self.cycle_us / FINE_STEP_US
    }

    /// The control cycle, s.
    pub fn cycle_seconds(&self) -> f64 {
        f64::from(self.cycle_us) * 1e-6
    }
}

/// What the last control cycle did, beyond the observation (for reports and
/// tests; not seen by the agent).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CycleLog<R> {
    /// Energy drawn from the supply, ∫V·i dt, J (negative when regenerating).
    pub supply_energy: R,
    /// ∫i² dt over the cycle, A²·s.
    pub current_squared_time: R,
    /// The largest |i| reached in the cycle, A.
    pub peak_current: R,
}

/// The constants of one control cycle, in `R` ([`Robot::cycle_constants`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleConstants<R> {
    /// Volts per command unit, V_s/100.
    pub volts_per_unit: R,
    /// Encoder edges per radian of the wheel times the fine step.
    pub edges_per_rad_dt: R,
    /// Wheel speed per edge counted in a cycle, rad/s.
    pub speed_per_edge: R,
    /// The target speed ẋ*, rad/s.
    pub target: R,
    /// 0.5 (rounding and the reward's current term).
    pub half_step: R,
    /// The current ADC step, A.
    pub current_step: R,
    /// The current noise's standard deviation, A.
    pub current_noise: R,
    /// The current sensor's range, ±A.
    pub current_range: R,
    /// The command bound, 100.
    pub command_max: R,
    /// Fine steps per cycle.
    pub substeps: u32,
    /// The episode cut, steps.
    pub max_episode_steps: u64,
}

/// The robot task as an [`Environment`].
#[derive(Clone, Debug)]
pub struct Robot<R> {
    cfg: RobotConfig,
    contact: Contact,
    stepper: Stepper<R>,
    state: DriveState<R>,
    /// Encoder edges accumulated but not yet counted, in edges.
    phase: R,
    obs: [R; OBSERVATION_LEN],
    last: CycleLog<R>,
    steps_in_episode: u64,
    /// Constants in `R`.
    dt: R,
    volts_per_unit: R,
    edges_per_rad_dt: R,
    speed_per_edge: R,
    target: R,
    half_step: R,
    current_step: R,
    current_noise: R,
    current_range: R,
}

impl<R: Real> Robot<R> {
    /// A robot at rest; errors name what is wrong with `cfg`.
    pub fn new(cfg: RobotConfig) -> Result<Self, RobotConfigError> {
        cfg.validate()?;
        let p = cfg.params;
        let dt = f64::from(FINE_STEP_US) * 1e-6;
        let edges_per_rad = p.encoder_counts * p.gear_ratio / std::f64::consts::TAU;
        Ok(Self {
            cfg,
            contact: cfg.contact,
            stepper: Stepper::new(&p, cfg.contact, dt),
            state: DriveState::default(),
            phase: R::ZERO,
            obs: [R::ZERO; OBSERVATION_LEN],
            last: CycleLog::default(),
            steps_in_episode: 0,
            dt: R::from_f64(dt),
            volts_per_unit: R::from_f64(p.supply_voltage / COMMAND_MAX),
            edges_per_rad_dt: R::from_f64(edges_per_rad * dt),
            speed_per_edge: R::from_f64(1.0 / (edges_per_rad * cfg.cycle_seconds())),
            target: R::from_f64(cfg.target_speed),
            half_step: R::from_f64(0.5),
            current_step: R::from_f64(p.current_step),
            current_noise: R::from_f64(p.current_noise),
            current_range: R::from_f64(CURRENT_SENSOR_RANGE),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RobotConfig {
        &self.cfg
    }

    /// The contact mode now.
    pub fn contact(&self) -> Contact {
        self.contact
    }

    /// Puts the robot down or lifts it up; the state carries over unchanged.
    pub fn set_contact(&mut self, contact: Contact) {
        self.contact = contact;
        self.stepper = self.stepper_for(contact);
    }

    /// The fine step's coefficients in `contact`, as the robot uses them.
    pub fn stepper_for(&self, contact: Contact) -> Stepper<R> {
        Stepper::new(&self.cfg.params, contact, f64::from(FINE_STEP_US) * 1e-6)
    }

    /// The constants of a control cycle in `R`, as [`Environment::step`]
    /// uses them: for other implementations of the same arithmetic (the wgpu
    /// kernel).
    pub fn cycle_constants(&self) -> CycleConstants<R> {
        CycleConstants {
            volts_per_unit: self.volts_per_unit,
            edges_per_rad_dt: self.edges_per_rad_dt,
            speed_per_edge: self.speed_per_edge,
            target: self.target,
            half_step: self.half_step,
            current_step: self.current_step,
            current_noise: self.current_noise,
            current_range: self.current_range,
            command_max: R::from_f64(COMMAND_MAX),
            substeps: self.cfg.substeps(),
            max_episode_steps: self.cfg.max_episode_steps,
        }
    }

    /// The true (unmeasured) current and wheel speed.
    pub fn drive_state(&self) -> DriveState<R> {
        self.state
    }

    /// The true state and the encoder phase, for continuity checks.
    pub fn full_state(&self) -> (DriveState<R>, R) {
        (self.state, self.phase)
    }

    /// What the last cycle did.
    pub fn last_cycle(&self) -> CycleLog<R> {
        self.last
    }

    /// The measured wheel speed ẋ_t.
    pub fn measured_speed(&self) -> R {
        self.obs[0]
    }

    /// The measured current i_t.
    pub fn measured_current(&self) -> R {
        self.obs[1]
    }

    /// Runs one control cycle with the (clipped) command held, without
    /// sensing: the true physics only. Returns the cycle's log.
    pub fn advance(&mut self, command: R) -> CycleLog<R> {
        let max = R::from_f64(COMMAND_MAX);
        let v = command.clamp_to(-max, max) * self.volts_per_unit;
        let mut log: CycleLog<R> = CycleLog::default();
        for _ in 0..self.cfg.substeps() {
            self.state = self.stepper.step(self.state, v);
            let i = self.state.current;
            log.supply_energy += v * i * self.dt;
            log.current_squared_time += i * i * self.dt;
            log.peak_current = log.peak_current.max_of(i.abs());
            self.phase += self.state.speed * self.edges_per_rad_dt;
        }
        self.last = log;
        log
    }

    /// The current sensor's standard-normal draw at `ctx` (stream
    /// [`Stream::Env`]), which [`Environment::step`] scales by the noise's
    /// standard deviation.
    pub fn noise_draw(ctx: StepContext) -> R {
        gaussian::<R>(DrawKey::new(ctx.seed, ctx.run, ctx.step, Stream::Env))
    }

    /// Puts the robot in a recorded state: the observation (the history),
    /// the true drive state and the encoder phase (edges accumulated but not
    /// yet counted, in [0, 1]): everything a control cycle depends on besides
    /// the command and the current sensor's noise. For replaying recorded
    /// transitions ([`Robot::step_with_noise`]); errors name what is wrong.
    pub fn set_state(&mut self, obs: &[R], drive: DriveState<R>, phase: R) -> Result<(), String> {
        expect_len(obs, OBSERVATION_LEN, "robot")?;
        if !(phase >= R::ZERO && phase <= R::ONE) {
            return Err(format!(
                "robot: the encoder phase must be in [0, 1] (edges not yet counted), got {phase}"
            ));
        }
        self.obs.copy_from_slice(obs);
        self.state = drive;
        self.phase = phase;
        Ok(())
    }

    /// One control cycle, as [`Environment::step`], with the current sensor's
    /// standard-normal draw `z` given instead of drawn from the generator:
    /// `step(a, ctx)` is `step_with_noise(a, Robot::noise_draw(ctx))`.
    pub fn step_with_noise(&mut self, a: R, z: R) -> StepOutcome<R> {
        let max = R::from_f64(COMMAND_MAX);
        let command = a.clamp_to(-max, max);
        self.advance(command);
        let (speed, current) = self.sense(z);
        self.obs.copy_within(0..OBSERVATION_LEN - 3, 3);
        self.obs[0] = speed;
        self.obs[1] = current;
        self.obs[2] = command;
        self.steps_in_episode += 1;
        let reached = self.reached(speed);
        let below = if reached { R::ZERO } else { R::ONE };
        StepOutcome {
            reward: -(below + self.half_step * (current * current)),
            terminal: reached,
            truncated: !reached && self.steps_in_episode >= self.cfg.max_episode_steps,
        }
    }

    /// Whether a measured speed ends the episode: |ẋ| ≥ ẋ*.
    pub fn reached(&self, speed: R) -> bool {
        speed.abs() >= self.target
    }

    /// The sensors at the end of a cycle: (ẋ, i) as measured, with the
    /// current noise's standard-normal draw `z`.
    fn sense(&mut self, z: R) -> (R, R) {
        let edges = self.phase.floor();
        self.phase -= edges;
        let speed = edges * self.speed_per_edge;
        let noisy = (self.state.current + z * self.current_noise)
            .clamp_to(-self.current_range, self.current_range);
        let current = (noisy / self.current_step + self.half_step).floor() * self.current_step;
        (speed, current)
    }
}

impl<R: Real> Environment<R> for Robot<R> {
    fn name(&self) -> &'static str {
        "robot"
    }
    fn observation(&self) -> &[R] {
        &self.obs
    }
    fn observation_ranges(&self) -> Vec<(R, R)> {
        let v = R::from_f64(self.cfg.target_speed);
        let i = R::from_f64(self.cfg.params.stall_current());
        let a = R::from_f64(COMMAND_MAX);
        (0..HISTORY)
            .flat_map(|_| [(-v, v), (-i, i), (-a, a)])
            .collect()
    }
    fn action_range(&self) -> (R, R) {
        let a = R::from_f64(COMMAND_MAX);
        (-a, a)
    }
    fn setting(&self) -> Setting {
        Setting::StartingState
    }
    fn reset(&mut self) {
        self.state = DriveState::default();
        self.phase = R::ZERO;
        self.obs = [R::ZERO; OBSERVATION_LEN];
        self.last = CycleLog::default();
        self.steps_in_episode = 0;
    }
    fn step(&mut self, a: R, ctx: StepContext) -> StepOutcome<R> {
        self.step_with_noise(a, Self::noise_draw(ctx))
    }
    fn set_observation(&mut self, obs: &[R]) -> Result<(), String> {
        expect_len(obs, OBSERVATION_LEN, "robot")?;
        self.obs.copy_from_slice(obs);
        self.state = DriveState {
            current: obs[1],
            speed: obs[0],
        };
        self.phase = R::ZERO;
        Ok(())
    }
}
