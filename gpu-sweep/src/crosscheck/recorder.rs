//! Traces of the reference's own computations, for the golden vectors:
//! agent traces of learning runs (the loop of [`crate::experiment`], with
//! the reference [`Agent`]), env traces from chosen states, and tiles traces
//! over edge cases. Every reported value is filled in.

use std::io::Write;

use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};
use acrl_reference::agent::{Agent, AgentConfig};
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Real, TileCoder};

use crate::experiment::{Task, learning_step};
use acrl_crosscheck::writer::{Line, agent_header};

/// The producer string of every golden vector.
pub const PRODUCER: &str = "acrl-reference (acrl vectors)";

/// The environment an agent trace's run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunEnv {
    /// The pendulum re-initialised every `reset_period` steps (the paper: 1,000).
    Pendulum {
        /// Steps between re-initialisations.
        reset_period: u64,
    },
    /// Mountain car with a time limit.
    MountainCar {
        /// Steps per episode before the cut.
        max_steps: u32,
        /// How the cut ends the episode.
        time_limit: TimeLimit,
    },
}

impl RunEnv {
    /// The task.
    pub fn task(self) -> Task {
        match self {
            Self::Pendulum { .. } => Task::Pendulum,
            Self::MountainCar { .. } => Task::MountainCar,
        }
    }

    fn params(self) -> Line {
        match self {
            Self::Pendulum { reset_period } => Line::new().int("reset_period", reset_period),
            Self::MountainCar {
                max_steps,
                time_limit,
            } => Line::new().int("max_steps", max_steps.into()).str(
                "time_limit",
                match time_limit {
                    TimeLimit::Truncate => "truncate",
                    TimeLimit::Terminate => "terminate",
                },
            ),
        }
    }

    fn build<R: Real>(self) -> Box<dyn Environment<R>> {
        match self {
            Self::Pendulum { reset_period } => Box::new(Pendulum::new(Some(reset_period))),
            Self::MountainCar {
                max_steps,
                time_limit,
            } => Box::new(MountainCar::new(max_steps, time_limit)),
        }
    }
}

/// One learning run to record.
#[derive(Clone, Copy, Debug)]
pub struct AgentRun<R> {
    /// The environment.
    pub env: RunEnv,
    /// The agent.
    pub cfg: AgentConfig<R>,
    /// The generator's key words.
    pub seed: u32,
    /// The run number.
    pub run: u32,
    /// Steps to record.
    pub steps: u64,
}

fn io(e: std::io::Error) -> String {
    format!("write failed: {e}")
}

fn emit(out: &mut dyn Write, line: Line) -> Result<(), String> {
    out.write_all(line.finish()?.as_bytes()).map_err(io)
}

/// Writes the agent trace of `run` to `out`: the header, then one line per step.
pub fn agent_trace<R: Real>(run: &AgentRun<R>, out: &mut dyn Write) -> Result<(), String> {
    let c = &run.cfg;
    let task = run.env.task();
    let tiles: TileCoder<R> = task.tile_coder();
    if c.n_features != tiles.n_features() {
        return Err(format!(
            "n_features {} ≠ the task's {}",
            c.n_features,
            tiles.n_features()
        ));
    }
    let header = agent_header(c, PRODUCER)
        .str("task", task.name())
        .object("env_params", run.env.params())
        .int("seed", run.seed.into())
        .int("run", run.run.into());
    emit(out, header)?;

    let mut agent = Agent::new(*c).map_err(|e| e.to_string())?;
    let mut env = run.env.build::<R>();
    env.reset();
    agent.begin_episode();
    let mut episode_start = true;
    let mut x = tiles.active(env.observation());
    let mut x_next = Vec::with_capacity(x.len());
    for t in 0..run.steps {
        let reset = matches!(run.env, RunEnv::Pendulum { reset_period } if t % reset_period == 0);
        let step = learning_step(
            &mut agent,
            &mut *env,
            &tiles,
            &x,
            &mut x_next,
            run.seed,
            run.run,
            t,
        );
        let (a, o, report) = (step.action, step.outcome, step.report);
        if let Some(cause) = report.diverged {
            return Err(format!("the run diverged at step {t} ({})", cause.name()));
        }
        let w = agent.weights();
        let s = w.sums();
        let sum_w = w
            .w_mu
            .iter()
            .chain(&w.w_sigma)
            .fold(R::ZERO, |acc, &v| acc + v);
        let mut line = Line::new()
            .int("t", t)
            .bool("episode_start", episode_start)
            .indices("x", &x)
            .num("a", a)
            .num("r", o.reward);
        line = if o.terminal {
            line.null("x_next")
        } else {
            line.indices("x_next", &x_next)
        };
        if o.truncated {
            line = line.bool("truncated", true);
        }
        if reset {
            line = line.bool("reset", true);
        }
        let line = line
            .num("v", report.v)
            .num("mu", report.mu)
            .num("sigma", report.sigma)
            .num("delta", report.delta)
            .num("r_bar", report.r_bar)
            .num("sum_v", s[0])
            .num("sum_u_mu", s[1])
            .num("sum_u_sigma", s[2])
            .num("sum_w", sum_w)
            .num("sum_w_mu", s[3])
            .num("sum_w_sigma", s[4]);
        emit(out, line)?;
        episode_start = false;
        if o.terminal || o.truncated {
            env.reset();
            if c.setting == acrl_reference::Setting::StartingState {
                agent.begin_episode();
                episode_start = true;
            }
            tiles.active_into(env.observation(), &mut x);
        } else {
            std::mem::swap(&mut x, &mut x_next);
        }
    }
    Ok(())
}

/// One stretch of an env trace: a start state and how many steps to take
/// from it (fewer if it reaches a terminal state), with actions
/// `action_scale · z` from the counter-based generator.
#[derive(Clone, Copy, Debug)]
pub struct Segment {
    /// The state to start from.
    pub start: [f64; 2],
    /// Steps.
    pub steps: u32,
    /// Actions are this times a standard normal draw.
    pub action_scale: f64,
}

/// Writes an env trace of `task` over `segments` (the plain environment: no
/// re-initialisation, no time limit).
pub fn env_trace<R: Real>(
    task: Task,
    segments: &[Segment],
    seed: u32,
    out: &mut dyn Write,
) -> Result<(), String> {
    let mut env: Box<dyn Environment<R>> = match task {
        Task::Pendulum => Box::new(Pendulum::new(None)),
        Task::MountainCar => Box::new(MountainCar::new(u32::MAX, TimeLimit::Truncate)),
        Task::Robot(_) => return Err("env traces cover the pendulum and mountain car".into()),
    };
    emit(
        out,
        Line::new()
            .str("format", "acrl-trace")
            .int("version", 1)
            .str("kind", "env")
            .str("producer", PRODUCER)
            .str("precision", R::NAME)
            .str("env", task.name())
            .object("params", Line::new()),
    )?;
    let mut t = 0u32;
    for (k, seg) in segments.iter().enumerate() {
        env.set_observation(&seg.start.map(R::from_f64))?;
        for _ in 0..seg.steps {
            let obs: Vec<R> = env.observation().to_vec();
            let z: R = gaussian(DrawKey {
                seed,
                run: k as u32,
                step: t,
                stream: Stream::Action as u32,
            });
            let a = z * R::from_f64(seg.action_scale);
            let o = env.step(
                a,
                StepContext {
                    seed,
                    run: 0,
                    step: t,
                },
            );
            t += 1;
            emit(
                out,
                Line::new()
                    .int("segment", k as u64)
                    .nums("obs", &obs)
                    .num("a", a)
                    .num("r", o.reward)
                    .nums("obs_next", env.observation())
                    .bool("terminal", o.terminal),
            )?;
            if o.terminal {
                break;
            }
        }
    }
    Ok(())
}

/// Steps to the neighbouring representable numbers, for tile-edge cases.
pub trait Ulp: Real {
    /// The next number up.
    fn up(self) -> Self;
    /// The next number down.
    fn down(self) -> Self;
}

// By the bits (`f32::next_up` needs Rust 1.86; the MSRV is 1.85). Only for
// finite values, which is all the edge cases use.
macro_rules! ulp_by_bits {
    ($t:ty) => {
        impl Ulp for $t {
            fn up(self) -> Self {
                if self.is_nan() || self == <$t>::INFINITY {
                    self
                } else if self == 0.0 {
                    <$t>::from_bits(1)
                } else if self > 0.0 {
                    <$t>::from_bits(self.to_bits() + 1)
                } else {
                    <$t>::from_bits(self.to_bits() - 1)
                }
            }
            fn down(self) -> Self {
                -(-self).up()
            }
        }
    };
}
ulp_by_bits!(f32);
ulp_by_bits!(f64);

/// Writes a tiles trace: one joint group of `tilings` tilings of
/// `resolution` tiles per input over `ranges`, RLPark's layout, over the
/// bounds, tile edges (exactly and one ulp either side), points outside the
/// ranges and random interior points.
pub fn tiles_trace<R: Ulp>(
    ranges: &[(f64, f64)],
    resolution: u32,
    tilings: u32,
    bias: bool,
    random_points: u32,
    seed: u32,
    out: &mut dyn Write,
) -> Result<(), String> {
    let rr: Vec<(R, R)> = ranges
        .iter()
        .map(|&(lo, hi)| (R::from_f64(lo), R::from_f64(hi)))
        .collect();
    let group = acrl_reference::tiles::TilingGroup {
        inputs: (0..ranges.len()).collect(),
        resolution,
        n_tilings: tilings,
    };
    let coder = TileCoder::new(&rr, vec![group], bias).map_err(|e| e.to_string())?;
    let mut header = format!(
        "{{\"format\":\"acrl-trace\",\"version\":1,\"kind\":\"tiles\",\"producer\":\"{PRODUCER}\",\"precision\":\"{}\",\"tilings\":{tilings},\"resolution\":[{}],\"ranges\":[",
        R::NAME,
        vec![resolution.to_string(); ranges.len()].join(",")
    );
    for (k, &(lo, hi)) in rr.iter().enumerate() {
        if k > 0 {
            header.push(',');
        }
        let n = |x: R| acrl_crosscheck::writer::number(x).unwrap_or_default();
        header.push_str(&format!("[{},{}]", n(lo), n(hi)));
    }
    header.push_str(&format!(
        "],\"bias\":{bias},\"layout\":\"rlpark\",\"n_features\":{}}}\n",
        coder.n_features()
    ));
    out.write_all(header.as_bytes()).map_err(io)?;

    let mid: Vec<R> = rr
        .iter()
        .map(|&(lo, hi)| (lo + hi) * R::from_f64(0.5))
        .collect();
    let mut cases: Vec<(&'static str, Vec<R>)> = Vec::new();
    // Every corner and edge midpoint of the box.
    let d = rr.len();
    for code in 0..3usize.pow(d as u32) {
        let mut c = code;
        let obs = (0..d)
            .map(|i| {
                let pick = c % 3;
                c /= 3;
                [rr[i].0, mid[i], rr[i].1][pick]
            })
            .collect();
        cases.push(("bound", obs));
    }
    // Tile edges of a few tilings, in each input, the others at the middle.
    let n = R::from_u32(tilings);
    let r = R::from_u32(resolution);
    for (i, &(lo, hi)) in rr.iter().enumerate() {
        let offset = (hi - lo) / R::from_u32(resolution * tilings - tilings + 1);
        for k in [0, tilings / 2, tilings - 1] {
            let min = lo - R::from_u32(k) * offset;
            let max = min + (offset * n) * r;
            let width = (max - min) / r;
            for j in [1, resolution / 2, resolution - 1] {
                let edge = min + R::from_u32(j) * width;
                for (case, v) in [
                    ("edge", edge),
                    ("edge-ulp-down", edge.down()),
                    ("edge-ulp-up", edge.up()),
                ] {
                    let mut obs = mid.clone();
                    obs[i] = v;
                    cases.push((case, obs));
                }
            }
        }
        // Outside the range, near and far.
        for (case, v) in [
            ("below", lo - (hi - lo)),
            ("above", hi + (hi - lo)),
            ("far-below", R::from_f64(-1e30)),
            ("far-above", R::from_f64(1e30)),
            ("lo-ulp-down", lo.down()),
            ("hi-ulp-up", hi.up()),
        ] {
            let mut obs = mid.clone();
            obs[i] = v;
            cases.push((case, obs));
        }
    }
    for p in 0..random_points {
        let obs = rr
            .iter()
            .enumerate()
            .map(|(i, &(lo, hi))| {
                let bits = acrl_reference::rng::draw_u32x2(DrawKey {
                    seed,
                    run: i as u32,
                    step: p,
                    stream: Stream::Env as u32,
                })[0];
                lo + (hi - lo) * R::unit_open(bits)
            })
            .collect();
        cases.push(("random", obs));
    }
    let mut x = Vec::new();
    for (case, obs) in &cases {
        coder.active_into(obs, &mut x);
        emit(
            out,
            Line::new()
                .str("case", case)
                .nums("obs", obs)
                .indices("x", &x),
        )?;
    }
    Ok(())
}
