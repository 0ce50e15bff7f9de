//! `acrl._acrl.Env`: one of the paper's tasks (the envs crate's own types)
//! with its tile coder, in f32 or f64. The Gymnasium classes
//! (`acrl.envs`) drive it.

use acrl_envs::robot::{Contact, Robot, RobotConfig};
use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};
use acrl_gpu_sweep::experiment::{EpisodicPendulum, RobotTask};
use acrl_reference::{Real, TileCoder};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert::{finite, floats, numpy};
use crate::{guard, value_err};

/// The environments, by type (the robot's contact can be switched).
#[derive(Clone)]
pub(crate) enum Task<R> {
    Pendulum(Pendulum<R>),
    Episodic(EpisodicPendulum<R>),
    Car(MountainCar<R>),
    Robot(Box<Robot<R>>),
}

impl<R: Real> Task<R> {
    pub(crate) fn env(&self) -> &dyn Environment<R> {
        match self {
            Self::Pendulum(e) => e,
            Self::Episodic(e) => e,
            Self::Car(e) => e,
            Self::Robot(e) => e.as_ref(),
        }
    }
    pub(crate) fn env_mut(&mut self) -> &mut dyn Environment<R> {
        match self {
            Self::Pendulum(e) => e,
            Self::Episodic(e) => e,
            Self::Car(e) => e,
            Self::Robot(e) => e.as_mut(),
        }
    }
}

/// An environment and its tile coder in one precision.
#[derive(Clone)]
pub(crate) struct Core<R> {
    pub(crate) task: Task<R>,
    pub(crate) tiles: TileCoder<R>,
    pub(crate) x: Vec<u32>,
}

impl<R: Real> Core<R> {
    fn observation(&self) -> Vec<f64> {
        self.task
            .env()
            .observation()
            .iter()
            .map(|x| x.to_f64())
            .collect()
    }
}

/// A [`Core`] in f32 or f64.
#[derive(Clone)]
pub(crate) enum Inner {
    F32(Core<f32>),
    F64(Core<f64>),
}

/// The constructor's arguments, as given (checked), kept for pickling.
#[derive(Clone)]
struct Args {
    task: String,
    precision: String,
    episode_steps: Option<i64>,
    max_steps: i64,
    time_limit: String,
    cycle_ms: i64,
    contact: String,
}

/// What changed the environment since its last reset (or construction):
/// replayed, in order, by an unpickled copy, which so reaches the same bits
/// by the same code (the environments' states hold more than their
/// observations: step counters, the robot's drive and encoder phase).
#[derive(Clone)]
enum Event {
    Step(f64),
    Observation(Vec<f64>),
    Contact(String),
    Key(u32, u32, u64),
}

/// The format of a pickled `Env`'s state (its first entry).
const PICKLE_FORMAT: &str = "acrl.Env/1";

/// Runs `$body` with `$c` bound to the [`Core`] of either precision.
macro_rules! with_core {
    ($inner:expr, $c:ident => $body:expr) => {
        match $inner {
            Inner::F32($c) => $body,
            Inner::F64($c) => $body,
        }
    };
}

/// One of the paper's tasks, exactly as the reference defines it, with the
/// paper's tile coder. `task`: `"pendulum"`, `"mountain-car"` or `"robot"`;
/// `precision`: `"f64"` (std math, RLPark's arithmetic) or `"f32"` (the
/// deterministic detmath, bit for bit the GPU's).
///
/// - pendulum: `episode_steps=None` is the paper's continuing pendulum
///   (re-initialised every 1,000 steps inside one episode, never cut);
///   `episode_steps=N` cuts it into episodes of N steps from the start
///   state, the last step of each truncated.
/// - mountain car: episodes cut after `max_steps` steps (the paper: 5,000),
///   the cut a truncation (`time_limit="truncate"`, RLPark's) or a terminal
///   state (`"terminate"`).
/// - robot: control cycle `cycle_ms` (1..=1000 ms), starting `contact`
///   (`"ground"` or `"suspended"`); episodes cut at 20 s of simulated time.
///
/// `copy.copy`, `copy.deepcopy` and `pickle` give an independent copy that
/// continues bit for bit as the original would, its generator key
/// included: a pickle holds the constructor's arguments, the key at the last
/// reset and every step, `set_observation`, `set_contact` and `set_key` since,
/// which unpickling replays (the continuing pendulum, never reset, replays
/// every step it took).
#[pyclass(module = "acrl._acrl")]
#[derive(Clone)]
pub struct Env {
    pub(crate) inner: Inner,
    task: &'static str,
    seed: u32,
    run: u32,
    t: u64,
    args: Args,
    /// The key when the log starts, and whether it starts with a reset.
    base: (u32, u32, u64, bool),
    log: Vec<Event>,
}

pub(crate) fn contact(name: &str) -> PyResult<Contact> {
    match name {
        "ground" => Ok(Contact::Ground),
        "suspended" => Ok(Contact::Suspended),
        other => Err(value_err(format!(
            "contact: expected \"ground\" or \"suspended\", got {other:?}"
        ))),
    }
}

fn build<R: Real>(
    task: &str,
    episode_steps: Option<u64>,
    max_steps: u32,
    time_limit: TimeLimit,
    robot: Option<RobotConfig>,
) -> PyResult<Core<R>> {
    let env: Task<R> = match task {
        "pendulum" => match episode_steps {
            None => Task::Pendulum(Pendulum::paper()),
            Some(n) => Task::Episodic(EpisodicPendulum::new(n)),
        },
        "mountain-car" => Task::Car(MountainCar::new(max_steps, time_limit)),
        "robot" => {
            let cfg = robot.ok_or_else(|| value_err("robot: no configuration"))?;
            Task::Robot(Box::new(
                Robot::new(cfg).map_err(|e| value_err(e.to_string()))?,
            ))
        }
        other => {
            return Err(value_err(format!(
                "task: expected \"pendulum\", \"mountain-car\" or \"robot\", got {other:?}"
            )));
        }
    };
    let tiles = match &env {
        Task::Robot(r) => acrl_envs::robot::tile_coder(r.as_ref()),
        other => {
            let r = other.env().observation_ranges();
            TileCoder::paper_2d([r[0], r[1]])
        }
    };
    let x = tiles.active(env.env().observation());
    Ok(Core {
        task: env,
        tiles,
        x,
    })
}

#[pymethods]
impl Env {
    /// See the class's documentation.
    #[new]
    #[pyo3(signature = (task, precision = "f64", *, episode_steps = None, max_steps = 5000, time_limit = "truncate", cycle_ms = 10, contact = "ground"))]
    pub(crate) fn new(
        task: &str,
        precision: &str,
        episode_steps: Option<i64>,
        max_steps: i64,
        time_limit: &str,
        cycle_ms: i64,
        contact: &str,
    ) -> PyResult<Self> {
        let args = Args {
            task: task.to_owned(),
            precision: precision.to_owned(),
            episode_steps,
            max_steps,
            time_limit: time_limit.to_owned(),
            cycle_ms,
            contact: contact.to_owned(),
        };
        guard(|| {
            let episode_steps = match episode_steps {
                None => None,
                Some(n) if task != "pendulum" => {
                    return Err(value_err(format!(
                        "episode_steps: applies to the pendulum only ({task}'s episodes end by themselves), got {n}"
                    )));
                }
                Some(n) if n < 1 => {
                    return Err(value_err(format!(
                        "episode_steps: must be at least 1, got {n}"
                    )));
                }
                Some(n) => Some(n as u64),
            };
            if !(1..=i64::from(u32::MAX)).contains(&max_steps) {
                return Err(value_err(format!(
                    "max_steps: must be in 1..={}, got {max_steps}",
                    u32::MAX
                )));
            }
            let time_limit = match time_limit {
                "truncate" => TimeLimit::Truncate,
                "terminate" => TimeLimit::Terminate,
                other => {
                    return Err(value_err(format!(
                        "time_limit: expected \"truncate\" or \"terminate\", got {other:?}"
                    )));
                }
            };
            let robot = if task == "robot" {
                let max = i64::from(RobotTask::MAX_CYCLE_MS);
                if !(1..=max).contains(&cycle_ms) {
                    return Err(value_err(format!(
                        "cycle_ms: must be in 1..={max}, got {cycle_ms}"
                    )));
                }
                Some(RobotConfig::new(cycle_ms as u32, self::contact(contact)?))
            } else {
                None
            };
            let max_steps = max_steps as u32;
            let inner = match precision {
                "f32" => Inner::F32(build(task, episode_steps, max_steps, time_limit, robot)?),
                "f64" => Inner::F64(build(task, episode_steps, max_steps, time_limit, robot)?),
                other => {
                    return Err(value_err(format!(
                        "precision: expected \"f32\" or \"f64\", got {other:?}"
                    )));
                }
            };
            let task = match task {
                "pendulum" => "pendulum",
                "mountain-car" => "mountain-car",
                _ => "robot",
            };
            Ok(Self {
                inner,
                task,
                seed: 0,
                run: 0,
                t: 0,
                args,
                base: (0, 0, 0, false),
                log: Vec::new(),
            })
        })
    }

    /// An independent copy (the same as `copy.deepcopy`: nothing is shared).
    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// An independent copy that continues bit for bit as this one would.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickle support: `(Env._from_state, (state,))`; see the class's
    /// documentation.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyTuple>,))> {
        let py = slf.py();
        let me = slf.borrow();
        let a = &me.args;
        let args = PyDict::new(py);
        args.set_item("task", &a.task)?;
        args.set_item("precision", &a.precision)?;
        args.set_item("episode_steps", a.episode_steps)?;
        args.set_item("max_steps", a.max_steps)?;
        args.set_item("time_limit", &a.time_limit)?;
        args.set_item("cycle_ms", a.cycle_ms)?;
        args.set_item("contact", &a.contact)?;
        let log = PyList::empty(py);
        for e in &me.log {
            match e {
                Event::Step(x) => log.append(("step", *x))?,
                Event::Observation(o) => log.append(("observation", o.clone()))?,
                Event::Contact(c) => log.append(("contact", c.clone()))?,
                Event::Key(s, r, t) => log.append(("key", (*s, *r, *t)))?,
            }
        }
        let state = PyTuple::new(
            py,
            [
                PICKLE_FORMAT.into_pyobject(py)?.into_any(),
                args.into_any(),
                me.base.into_pyobject(py)?.into_any(),
                log.into_any(),
            ],
        )?;
        Ok((slf.get_type().getattr("_from_state")?, (state,)))
    }

    /// The environment a pickle's state describes (see `__reduce__`).
    #[staticmethod]
    fn _from_state(py: Python<'_>, state: &Bound<'_, PyTuple>) -> PyResult<Self> {
        let bad = |what: &str| value_err(format!("Env state: {what} (not a pickle of acrl.Env?)"));
        if state.len() != 4
            || state.get_item(0)?.extract::<String>().ok().as_deref() != Some(PICKLE_FORMAT)
        {
            return Err(bad(&format!(
                "expected a state of format {PICKLE_FORMAT:?}"
            )));
        }
        let args = state.get_item(1)?;
        let args = args
            .cast::<PyDict>()
            .map_err(|_| bad("arguments are not a dict"))?;
        let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            args.get_item(k)?
                .ok_or_else(|| bad(&format!("argument `{k}` missing")))
        };
        let mut env = Env::new(
            &get("task")?.extract::<String>()?,
            &get("precision")?.extract::<String>()?,
            get("episode_steps")?.extract()?,
            get("max_steps")?.extract()?,
            &get("time_limit")?.extract::<String>()?,
            get("cycle_ms")?.extract()?,
            &get("contact")?.extract::<String>()?,
        )?;
        let (seed, run, t, reset): (u32, u32, u64, bool) = state.get_item(2)?.extract()?;
        env.set_key(seed, run, t);
        if reset {
            env.reset();
        }
        for item in state.get_item(3)?.try_iter()? {
            let item = item?;
            let (kind, value): (String, Bound<'_, PyAny>) = item.extract()?;
            match kind.as_str() {
                "step" => {
                    env.step(&value)?;
                }
                "observation" => env.set_observation(&value)?,
                "contact" => env.set_contact(&value.extract::<String>()?)?,
                "key" => {
                    let (s, r, t): (u32, u32, u64) = value.extract()?;
                    env.set_key(s, r, t);
                }
                other => return Err(bad(&format!("unknown event {other:?}"))),
            }
        }
        let _ = py;
        Ok(env)
    }

    /// The task's name (`"pendulum"`, `"mountain-car"`, `"robot"`).
    #[getter]
    fn task(&self) -> &'static str {
        self.task
    }

    /// `"f32"` or `"f64"`.
    #[getter]
    fn precision(&self) -> &'static str {
        match self.inner {
            Inner::F32(_) => "f32",
            Inner::F64(_) => "f64",
        }
    }

    /// The observation's `[lo, hi]` ranges the tile coder uses, per entry.
    fn observation_ranges(&self) -> Vec<(f64, f64)> {
        with_core!(&self.inner, c => c
            .task
            .env()
            .observation_ranges()
            .iter()
            .map(|&(lo, hi)| (lo.to_f64(), hi.to_f64()))
            .collect())
    }

    /// The interval the environment clips the action to.
    fn action_range(&self) -> (f64, f64) {
        with_core!(&self.inner, c => {
            let (lo, hi) = c.task.env().action_range();
            (lo.to_f64(), hi.to_f64())
        })
    }

    /// The task's setting, `"average-reward"` or `"starting-state"`.
    fn setting(&self) -> &'static str {
        with_core!(&self.inner, c => c.task.env().setting().name())
    }

    /// The step at which every episode is cut (truncated, or terminated
    /// with `time_limit="terminate"`), or `None` for the continuing pendulum.
    #[getter]
    fn max_episode_steps(&self) -> Option<u64> {
        with_core!(&self.inner, c => match &c.task {
            Task::Pendulum(_) => None,
            Task::Episodic(_) => self.args.episode_steps.map(|n| n as u64),
            Task::Car(_) => Some(self.args.max_steps as u64),
            Task::Robot(r) => Some(r.config().max_episode_steps),
        })
    }

    /// Length of the feature vector x(s).
    #[getter]
    fn n_features(&self) -> usize {
        with_core!(&self.inner, c => c.tiles.n_features())
    }

    /// Active features per state (the step sizes' divisor in the paper).
    #[getter]
    fn n_active(&self) -> usize {
        with_core!(&self.inner, c => c.tiles.n_active())
    }

    /// The random-number generator's key words for the environment's own
    /// draws (the robot's sensor noise): `seed`, `run`, and the step counter
    /// `t` (counted across episodes, as `acrl run` does).
    fn set_key(&mut self, seed: u32, run: u32, t: u64) {
        self.seed = seed;
        self.run = run;
        self.t = t;
        self.log.push(Event::Key(seed, run, t));
    }

    /// The step counter of the generator's key (steps since `set_key`).
    #[getter]
    fn t(&self) -> u64 {
        self.t
    }

    /// Starts a new episode from the start state; returns the observation.
    fn reset(&mut self) -> Vec<f64> {
        self.base = (self.seed, self.run, self.t, true);
        self.log.clear();
        with_core!(&mut self.inner, c => {
            c.task.env_mut().reset();
            c.tiles.active_into(c.task.env().observation(), &mut c.x);
            c.observation()
        })
    }

    /// The current observation.
    fn observation(&self) -> Vec<f64> {
        with_core!(&self.inner, c => c.observation())
    }

    /// The active features of the current observation (tiling order, the
    /// constant feature last), as a NumPy int64 array (a copy).
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let x: Vec<i64> = with_core!(&self.inner, c => c.x.iter().map(|&i| i64::from(i)).collect());
        numpy(py, &x, "int64")
    }

    /// The active features of any observation `obs` (clamped to the
    /// ranges, as the tile coder does), as a NumPy int64 array.
    fn features_of<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let obs = floats(obs, "obs")?;
        let x: Vec<i64> = with_core!(&self.inner, c => {
            let n = c.task.env().observation().len();
            if obs.len() != n {
                return Err(value_err(format!(
                    "obs: {} entries, but the {} observation has {n}",
                    obs.len(),
                    self.task
                )));
            }
            let o: Vec<_> = obs.iter().map(|&v| Real::from_f64(v)).collect();
            c.tiles.active(&o).into_iter().map(i64::from).collect()
        });
        numpy(py, &x, "int64")
    }

    /// Applies action `a` (unclipped; the environment clips it, as the
    /// reference does) and returns `(observation, reward, terminal,
    /// truncated)`. The generator's step counter advances by one.
    fn step(&mut self, a: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, f64, bool, bool)> {
        let a = finite(a, "action")?;
        let ctx = StepContext {
            seed: self.seed,
            run: self.run,
            step: self.t as u32,
        };
        let out = with_core!(&mut self.inner, c => {
            let o = c.task.env_mut().step(Real::from_f64(a), ctx);
            c.tiles.active_into(c.task.env().observation(), &mut c.x);
            (c.observation(), o.reward.to_f64(), o.terminal, o.truncated)
        });
        self.t += 1;
        self.log.push(Event::Step(a));
        Ok(out)
    }

    /// Puts the environment in the state whose observation is `obs` (for
    /// replaying recorded transitions); errors name what is wrong.
    fn set_observation(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<()> {
        let obs = floats(obs, "obs")?;
        with_core!(&mut self.inner, c => {
            let o: Vec<_> = obs.iter().map(|&v| Real::from_f64(v)).collect();
            if o.iter().any(|v: &_| !Real::is_finite(*v)) {
                return Err(value_err(format!("obs: a value is outside the {} range", self.precision())));
            }
            c.task.env_mut().set_observation(&o).map_err(value_err)?;
            c.tiles.active_into(c.task.env().observation(), &mut c.x);
            Ok::<_, PyErr>(())
        })?;
        self.log.push(Event::Observation(obs));
        Ok(())
    }

    /// The robot only: puts it `"ground"` or `"suspended"` (the transition
    /// experiment of Section VI).
    fn set_contact(&mut self, contact: &str) -> PyResult<()> {
        let mode = self::contact(contact)?;
        with_core!(&mut self.inner, c => match &mut c.task {
            Task::Robot(r) => {
                r.set_contact(mode);
                Ok(())
            }
            _ => Err(value_err(format!(
                "set_contact: applies to the robot only, not the {}",
                self.task
            ))),
        })?;
        self.log.push(Event::Contact(contact.to_owned()));
        Ok(())
    }
}
