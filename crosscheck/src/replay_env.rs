//! Replay of an env trace: the environment is put in each recorded state,
//! the recorded action applied, and the recorded outcome compared.
//!
//! Replaying from `obs` cannot know an episode's step count or the
//! pendulum's re-initialisation schedule, so:
//! - the pendulum is RLPark's plain `SwingPendulum` (never re-initialised);
//!   a step marked `"reset": true` (an extension; RLPark's
//!   `SwingPendulumWithReset`) is expected to move to the start (π/2, 0)
//!   with reward cos(π/2), whatever the action;
//! - mountain car and the robot have no time limit: `terminal` is compared
//!   exactly, except at a step marked `"truncated": true` whose `obs_next` is
//!   not at the goal: a time limit that the producer treated as terminal,
//!   counted in a note and not compared.
//!
//! ## The robot
//! Its observation (the last five cycles' measured speed, measured current
//! and command, newest first) does not determine the next one: the true
//! current i and wheel speed ω and the encoder phase (edges accumulated and
//! not yet counted) are hidden, and the current sensor adds noise. So a
//! robot step also records `state` = [i, ω, phase] before the cycle,
//! `noise` (the sensor's standard-normal draw z: the measured current is
//! i + 0.05·z before clipping and rounding) and `state_next` after it, and
//! may give `contact` (default: the header's). The replay puts the
//! reference robot ([`acrl_envs::robot::Robot`], `docs/robot.md`'s constants,
//! the header's control cycle) in (`obs`, `state`), runs one cycle with `a`
//! and z injected, and compares `r`, every entry of `obs_next` (the three
//! new ones apart, the shifted history as one field) and of `state_next`,
//! and `terminal`. The scale of every robot number is
//! 1 + Σ|state| + Σ|state_next|: the magnitudes the cycle integrates. The
//! measured values are quantised (encoder edges, the current's ADC step), so
//! an implementation whose state differs in its last bits may, rarely, read
//! one quantum more or less; `state_next` then shows that the physics agree.

use std::io::BufRead;

use acrl_envs::robot::{DriveState, OBSERVATION_LEN, Robot, RobotConfig};
use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};
use acrl_reference::Real;

use crate::Outcome;
use crate::compare::Tolerance;
use crate::compare::{FieldSet, Val};
use crate::header::{EnvHeader, EnvName, RobotParams, contact_from_name};
use crate::reader::{Fields, LineReader, TraceError, describe_str};
use crate::replay_agent::real;

/// The compared fields of the pendulum and mountain car, in report order.
pub const FIELDS: [&str; 4] = ["r", "obs_next[0]", "obs_next[1]", "terminal"];

/// The compared fields of the robot, in report order: the measured speed,
/// the measured current and the command applied (`obs_next[0..3]`), the
/// shifted history (`obs_next[3..]`, its largest error), the true current,
/// speed and encoder phase after the cycle.
pub const ROBOT_FIELDS: [&str; 9] = [
    "r",
    "obs_next[0]",
    "obs_next[1]",
    "obs_next[2]",
    "obs_next[3..]",
    "state_next[0]",
    "state_next[1]",
    "state_next[2]",
    "terminal",
];

/// What a robot step records beyond the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotStep<R> {
    /// [i, ω, phase] before the cycle.
    pub state: [R; 3],
    /// [i, ω, phase] after it.
    pub state_next: [R; 3],
    /// The current sensor's standard-normal draw.
    pub noise: R,
    /// The contact mode during the cycle.
    pub contact: acrl_envs::robot::Contact,
}

/// One env step as read (the observations go to buffers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvStep<R> {
    /// The action, unclipped.
    pub a: R,
    /// The recorded reward.
    pub r: R,
    /// The recorded `terminal`.
    pub terminal: bool,
    /// `truncated` (an extension; default false).
    pub truncated: bool,
    /// The pendulum's `reset` (an extension; default false).
    pub reset: bool,
    /// The robot's hidden state, noise and contact (`None` for the others).
    pub robot: Option<RobotStep<R>>,
}

/// A 3-entry state array of a robot step, in `R`.
fn drive_state<R: Real>(
    f: &Fields<'_>,
    key: &str,
    buf: &mut Vec<f64>,
) -> Result<[R; 3], TraceError> {
    f.floats_into(key, buf)?;
    if buf.len() != 3 {
        return Err(f.err(
            key,
            format!(
                "{} entries, expected 3: [current (A), wheel speed (rad/s), encoder phase (edges \
                 not yet counted, in [0, 1])]",
                buf.len()
            ),
        ));
    }
    if !(0.0..=1.0).contains(&buf[2]) {
        return Err(f.err(
            key,
            format!(
                "entry 2, the encoder phase, must be in [0, 1] (edges not yet counted), got {}",
                buf[2]
            ),
        ));
    }
    Ok([
        real(f, key, buf[0])?,
        real(f, key, buf[1])?,
        real(f, key, buf[2])?,
    ])
}

fn robot_step<R: Real>(p: &RobotParams, f: &Fields<'_>) -> Result<RobotStep<R>, TraceError> {
    let mut buf = Vec::with_capacity(3);
    let state = drive_state(f, "state", &mut buf)?;
    let state_next = drive_state(f, "state_next", &mut buf)?;
    let noise: R = real(f, "noise", f.f64("noise")?)?;
    let contact = match f.str_opt("contact")? {
        None => p.contact,
        Some(name) => contact_from_name(name).ok_or_else(|| {
            f.err(
                "contact",
                format!(
                    "expected \"ground\" or \"suspended\", got {}",
                    describe_str(name)
                ),
            )
        })?,
    };
    Ok(RobotStep {
        state,
        state_next,
        noise,
        contact,
    })
}

/// Reads and checks one step line of an env trace (the checks of the
/// replay; also the trace writers' check before a line is written): `obs`
/// and `obs_next` go to their buffers, as read (f64) and in `R`.
pub fn read_step<R: Real>(
    h: &EnvHeader,
    f: &Fields<'_>,
    (obs, obs_r): (&mut Vec<f64>, &mut Vec<R>),
    (next, next_r): (&mut Vec<f64>, &mut Vec<R>),
) -> Result<EnvStep<R>, TraceError> {
    f.floats_into("obs", obs)?;
    f.floats_into("obs_next", next)?;
    obs_r.clear();
    for &o in obs.iter() {
        obs_r.push(real(f, "obs", o)?);
    }
    next_r.clear();
    for &o in next.iter() {
        next_r.push(real(f, "obs_next", o)?);
    }
    let a: R = real(f, "a", f.f64("a")?)?;
    let r: R = real(f, "r", f.f64("r")?)?;
    let terminal = f.bool("terminal")?;
    let truncated = f.bool_or("truncated", false)?;
    let reset = h.env == EnvName::Pendulum && f.bool_or("reset", false)?;
    // The observation's length, as the environment checks it.
    let (len, robot) = match (h.env, &h.robot) {
        (EnvName::Robot, Some(p)) => (OBSERVATION_LEN, Some(robot_step(p, f)?)),
        _ => (2, None),
    };
    if obs.len() != len {
        return Err(f.err(
            "obs",
            format!(
                "{}: observation has {} entries, expected {len}",
                h.env.name(),
                obs.len()
            ),
        ));
    }
    if next.len() != obs.len() {
        return Err(f.err(
            "obs_next",
            format!("{} entries, but `obs` has {}", next.len(), obs.len()),
        ));
    }
    Ok(EnvStep {
        a,
        r,
        terminal,
        truncated,
        reset,
        robot,
    })
}

/// Replays every step after the header into `out`.
pub fn replay<R: Real, B: BufRead>(
    h: &EnvHeader,
    rd: &mut LineReader<B>,
    tol: &Tolerance,
    out: &mut Outcome,
) -> Result<(), TraceError> {
    if let Some(p) = &h.robot {
        return replay_robot::<R, B>(p, h, rd, tol, out);
    }
    let mut env: Box<dyn Environment<R>> = match h.env {
        EnvName::Pendulum => Box::new(Pendulum::new(None)),
        _ => Box::new(MountainCar::new(u32::MAX, TimeLimit::Truncate)),
    };
    out.fields = FieldSet::new(FIELDS);
    let ctx = StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let (mut obs, mut next) = (Vec::new(), Vec::new());
    let (mut obs_r, mut next_r) = (Vec::<R>::new(), Vec::<R>::new());
    let mut time_limit_terminals = 0u64;
    while let Some((line, map)) = rd.next_object()? {
        let f = Fields::new(&map, rd.file(), line);
        let step = out.steps;
        let EnvStep {
            a,
            r,
            terminal,
            truncated,
            reset,
            ..
        } = read_step::<R>(h, &f, (&mut obs, &mut obs_r), (&mut next, &mut next_r))?;
        env.set_observation(&obs_r).map_err(|e| f.err("obs", e))?;
        if out.first_line == 0 {
            out.first_line = line;
        }
        out.last_line = line;
        out.steps += 1;
        let (reward, ours_terminal) = if reset {
            env.set_observation(&Pendulum::<R>::start())
                .map_err(|e| f.err("obs", e))?;
            (Pendulum::<R>::start()[0].cos(), false)
        } else {
            let o = env.step(a, ctx);
            (o.reward, o.terminal)
        };
        let ours = env.observation();
        let scale = 1.0 + obs.iter().chain(&next).map(|x| x.abs()).sum::<f64>();
        out.fields.at(0).number(
            step,
            line,
            reward.to_f64(),
            r.to_f64(),
            tol.allowance(r.to_f64(), scale),
            None,
        );
        for k in 0..2 {
            out.fields.at(1 + k).number(
                step,
                line,
                ours[k].to_f64(),
                next_r[k].to_f64(),
                tol.allowance(next_r[k].to_f64(), scale),
                None,
            );
        }
        let by_time_limit = h.env == EnvName::MountainCar
            && terminal
            && truncated
            && !MountainCar::at_goal([next_r[0], next_r[1]]);
        if by_time_limit {
            time_limit_terminals += 1;
        } else {
            out.fields
                .at(3)
                .exact(step, line, Val::Bool(ours_terminal), Val::Bool(terminal));
        }
    }
    time_limit_note(time_limit_terminals, out);
    Ok(())
}

fn time_limit_note(count: u64, out: &mut Outcome) {
    if count > 0 {
        out.notes.push(format!(
            "{count} steps marked truncated and terminal, not at the goal (a time limit treated as terminal): `terminal` not compared there"
        ));
    }
}

/// The robot's replay (the module's "The robot").
fn replay_robot<R: Real, B: BufRead>(
    p: &RobotParams,
    h: &EnvHeader,
    rd: &mut LineReader<B>,
    tol: &Tolerance,
    out: &mut Outcome,
) -> Result<(), TraceError> {
    let mut robot = Robot::<R>::new(RobotConfig::new(p.cycle_ms, p.contact))
        .map_err(|e| rd.error_at(1, format!("field `params`: {e}")))?;
    out.fields = FieldSet::new(ROBOT_FIELDS);
    let (mut obs, mut next) = (Vec::new(), Vec::new());
    let (mut obs_r, mut next_r) = (Vec::<R>::new(), Vec::<R>::new());
    let mut time_limit_terminals = 0u64;
    while let Some((line, map)) = rd.next_object()? {
        let f = Fields::new(&map, rd.file(), line);
        let step = out.steps;
        let s = read_step::<R>(h, &f, (&mut obs, &mut obs_r), (&mut next, &mut next_r))?;
        let Some(rs) = s.robot else {
            unreachable!("read_step reads a robot step for a robot header")
        };
        if robot.contact() != rs.contact {
            robot.set_contact(rs.contact);
        }
        let drive = DriveState {
            current: rs.state[0],
            speed: rs.state[1],
        };
        robot
            .set_state(&obs_r, drive, rs.state[2])
            .map_err(|e| f.err("state", e))?;
        if out.first_line == 0 {
            out.first_line = line;
        }
        out.last_line = line;
        out.steps += 1;
        let o = robot.step_with_noise(s.a, rs.noise);
        let (ours_drive, ours_phase) = robot.full_state();
        let ours_state = [ours_drive.current, ours_drive.speed, ours_phase];
        let ours = robot.observation();
        let scale = 1.0
            + rs.state
                .iter()
                .chain(&rs.state_next)
                .map(|x| x.to_f64().abs())
                .sum::<f64>();
        // Each number against the fixed rule's allowance for its scale (the
        // envelope is the agent replay's; an env step is one cycle).
        let fields = &mut out.fields;
        let mut compare = |k: usize, ours: f64, theirs: f64| {
            fields
                .at(k)
                .number(step, line, ours, theirs, tol.allowance(theirs, scale), None);
        };
        compare(0, o.reward.to_f64(), s.r.to_f64());
        for k in 0..3 {
            compare(1 + k, ours[k].to_f64(), next_r[k].to_f64());
        }
        // The history, as its entry furthest from ours.
        let worst = (3..OBSERVATION_LEN)
            .max_by(|&i, &j| {
                let e = |k: usize| (ours[k].to_f64() - next_r[k].to_f64()).abs();
                e(i).total_cmp(&e(j))
            })
            .unwrap_or(3);
        compare(4, ours[worst].to_f64(), next_r[worst].to_f64());
        for (k, (ours, theirs)) in ours_state.iter().zip(&rs.state_next).enumerate() {
            compare(5 + k, ours.to_f64(), theirs.to_f64());
        }
        let fields = &mut out.fields;
        if s.terminal && s.truncated && !robot.reached(next_r[0]) {
            time_limit_terminals += 1;
        } else {
            fields
                .at(8)
                .exact(step, line, Val::Bool(o.terminal), Val::Bool(s.terminal));
        }
    }
    time_limit_note(time_limit_terminals, out);
    Ok(())
}
