//! Replay of an env trace: the environment is put in each recorded `obs`,
//! the recorded action applied, and `r`, `obs_next` and `terminal` compared.
//!
//! Replaying from `obs` cannot know an episode's step count or the
//! pendulum's re-initialisation schedule, so:
//! - the pendulum is RLPark's plain `SwingPendulum` (never re-initialised);
//!   a step marked `"reset": true` (an extension; RLPark's
//!   `SwingPendulumWithReset`) is expected to move to the start (π/2, 0)
//!   with reward cos(π/2), whatever the action;
//! - mountain car has no time limit: `terminal` is compared exactly, except
//!   at a step marked `"truncated": true` (an extension, as in agent traces)
//!   whose `obs_next` is not at the goal: a time limit that the producer
//!   treated as terminal, counted in a note and not compared.

use std::io::BufRead;

use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};
use acrl_reference::Real;

use crate::Outcome;
use crate::compare::Tolerance;
use crate::compare::{FieldSet, Val};
use crate::header::{EnvHeader, EnvName};
use crate::reader::{Fields, LineReader, TraceError};
use crate::replay_agent::real;

/// The compared fields, in report order.
pub const FIELDS: [&str; 4] = ["r", "obs_next[0]", "obs_next[1]", "terminal"];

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
    let mut env: Box<dyn Environment<R>> = match h.env {
        EnvName::Pendulum => Box::new(Pendulum::new(None)),
        EnvName::MountainCar => Box::new(MountainCar::new(u32::MAX, TimeLimit::Truncate)),
    };
    env.set_observation(obs_r).map_err(|e| f.err("obs", e))?;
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
    })
}

/// Replays every step after the header into `out`.
pub fn replay<R: Real, B: BufRead>(
    h: &EnvHeader,
    rd: &mut LineReader<B>,
    tol: &Tolerance,
    out: &mut Outcome,
) -> Result<(), TraceError> {
    let mut env: Box<dyn Environment<R>> = match h.env {
        EnvName::Pendulum => Box::new(Pendulum::new(None)),
        EnvName::MountainCar => Box::new(MountainCar::new(u32::MAX, TimeLimit::Truncate)),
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
    if time_limit_terminals > 0 {
        out.notes.push(format!(
            "{time_limit_terminals} steps marked truncated and terminal, not at the goal (a time limit treated as terminal): `terminal` not compared there"
        ));
    }
    Ok(())
}
