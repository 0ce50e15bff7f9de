//! `acrl._acrl.VecEnv`: N instances of one of the paper's tasks (each the
//! [`Env`]'s own core, built by the same code), stepped in one call with
//! Python's GIL released, with Gymnasium 1.x's next-step autoreset. The
//! Gymnasium class `acrl.vector.AcrlVectorEnv` drives it and turns its
//! byte buffers into NumPy arrays.
//!
//! The buffers are native-endian: observations in the precision's float
//! (`float32` or `float64`), rewards `float64`, the terminated and truncated
//! flags one byte each (`bool`), the step counters and the features `int64`.

use acrl_envs::StepContext;
use acrl_reference::Real;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes};

use crate::envs::{Core, Env, Inner, Task, contact};
use crate::{guard, value_err};

/// A float type's bytes, for the observation buffer.
trait Bytes: Real {
    /// Appends `self`'s native-endian bytes to `out`.
    fn put(self, out: &mut Vec<u8>);
}

impl Bytes for f32 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_ne_bytes());
    }
}

impl Bytes for f64 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_ne_bytes());
    }
}

/// The instances in one precision.
enum Batch {
    F32(Vec<Core<f32>>),
    F64(Vec<Core<f64>>),
}

/// The random-number generator's key of one instance, as [`Env`] keeps it.
#[derive(Clone, Copy)]
struct Key {
    seed: u32,
    run: u32,
    t: u64,
}

/// What the last call produced, in the buffers' formats (see the module's
/// documentation); reused from call to call.
#[derive(Default)]
struct Buffers {
    obs: Vec<u8>,
    reward: Vec<u8>,
    terminated: Vec<u8>,
    truncated: Vec<u8>,
    t: Vec<u8>,
    features: Vec<u8>,
}

/// Every instance's state between calls: its key and whether its next
/// `step` is an autoreset (its last step ended the episode).
struct State {
    keys: Vec<Key>,
    autoreset: Vec<bool>,
    features: bool,
}

/// Writes instance `c`'s observation, and its active features when asked.
fn put_obs<R: Bytes>(c: &mut Core<R>, features: bool, out: &mut Buffers) {
    for &x in c.task.env().observation() {
        x.put(&mut out.obs);
    }
    if features {
        c.tiles.active_into(c.task.env().observation(), &mut c.x);
        for &i in &c.x {
            out.features.extend_from_slice(&i64::from(i).to_ne_bytes());
        }
    }
}

/// Steps every instance with its action (an autoreset instance is reset
/// instead, with reward 0 and both flags false, as Gymnasium's next-step
/// mode does), into `out`.
fn step_all<R: Bytes>(cores: &mut [Core<R>], st: &mut State, actions: &[f64], out: &mut Buffers) {
    for (i, c) in cores.iter_mut().enumerate() {
        let key = &mut st.keys[i];
        let (reward, terminal, truncated) = if st.autoreset[i] {
            c.task.env_mut().reset();
            (0.0, false, false)
        } else {
            let ctx = StepContext {
                seed: key.seed,
                run: key.run,
                step: key.t as u32,
            };
            let o = c.task.env_mut().step(R::from_f64(actions[i]), ctx);
            key.t += 1;
            (o.reward.to_f64(), o.terminal, o.truncated)
        };
        st.autoreset[i] = terminal || truncated;
        put_obs(c, st.features, out);
        out.reward.extend_from_slice(&reward.to_ne_bytes());
        out.terminated.push(u8::from(terminal));
        out.truncated.push(u8::from(truncated));
        out.t.extend_from_slice(&(key.t as i64).to_ne_bytes());
    }
}

/// Resets the instances `mask` selects (all without one), re-keying those
/// given a seed; writes every instance's observation (the others' current
/// one) into `out`.
fn reset_all<R: Bytes>(
    cores: &mut [Core<R>],
    st: &mut State,
    seeds: &[Option<u32>],
    mask: Option<&[bool]>,
    out: &mut Buffers,
) {
    for (i, c) in cores.iter_mut().enumerate() {
        if mask.is_none_or(|m| m[i]) {
            if let Some(seed) = seeds[i] {
                st.keys[i] = Key {
                    seed,
                    t: 0,
                    ..st.keys[i]
                };
            }
            c.task.env_mut().reset();
            st.autoreset[i] = false;
        }
        put_obs(c, st.features, out);
        out.t
            .extend_from_slice(&(st.keys[i].t as i64).to_ne_bytes());
    }
}

/// N instances of one of the paper's tasks, stepped together (the Gymnasium
/// vector environment `acrl.vector.AcrlVectorEnv` wraps it). The arguments
/// after `num_envs` are [`Env`]'s, with `features` (also return the active
/// features) and `run` (the generator's second key word, every instance's).
/// Instance i is bit for bit an [`Env`] driven as Gymnasium's
/// `SyncVectorEnv` drives one.
#[pyclass(module = "acrl._acrl")]
pub struct VecEnv {
    batch: Batch,
    state: State,
    task: &'static str,
    out: Buffers,
}

impl VecEnv {
    fn n(&self) -> usize {
        self.state.keys.len()
    }

    /// The buffers as Python `bytearray`s: (obs, t, features or None).
    fn obs_t_features<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
        Option<Bound<'py, PyByteArray>>,
    ) {
        (
            PyByteArray::new(py, &self.out.obs),
            PyByteArray::new(py, &self.out.t),
            self.state
                .features
                .then(|| PyByteArray::new(py, &self.out.features)),
        )
    }

    fn clear(&mut self) {
        let o = &mut self.out;
        for b in [
            &mut o.obs,
            &mut o.reward,
            &mut o.terminated,
            &mut o.truncated,
            &mut o.t,
            &mut o.features,
        ] {
            b.clear();
        }
    }
}

/// The observation's length and the active features per state of `c`.
fn shape<R: Real>(c: &Core<R>) -> (usize, usize) {
    (c.task.env().observation().len(), c.tiles.n_active())
}

/// The step's result: observations, rewards, terminated, truncated, step
/// counters, features (or None), as `bytearray`s.
type StepBuffers<'py> = (
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Option<Bound<'py, PyByteArray>>,
);

/// The reset's result: observations, step counters, features (or None).
type ResetBuffers<'py> = (
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Option<Bound<'py, PyByteArray>>,
);

#[pymethods]
impl VecEnv {
    /// See the class's documentation.
    #[new]
    #[pyo3(signature = (num_envs, task, precision = "f64", *, features = false, episode_steps = None, max_steps = 5000, time_limit = "truncate", cycle_ms = 10, contact = "ground", run = 0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: i64,
        task: &str,
        precision: &str,
        features: bool,
        episode_steps: Option<i64>,
        max_steps: i64,
        time_limit: &str,
        cycle_ms: i64,
        contact: &str,
        run: i64,
    ) -> PyResult<Self> {
        guard(|| {
            if num_envs < 1 {
                return Err(value_err(format!(
                    "num_envs: must be at least 1, got {num_envs}"
                )));
            }
            if !(0..=i64::from(u32::MAX)).contains(&run) {
                return Err(value_err(format!(
                    "run: must be in 0..2**32 (0 to {}), got {run}",
                    u32::MAX
                )));
            }
            let n = num_envs as usize;
            let make = || {
                Env::new(
                    task,
                    precision,
                    episode_steps,
                    max_steps,
                    time_limit,
                    cycle_ms,
                    contact,
                )
            };
            let first = make()?;
            // `Env::new` accepted `task`: one of the three.
            let task_name = match task {
                "pendulum" => "pendulum",
                "mountain-car" => "mountain-car",
                _ => "robot",
            };
            let batch = match first.inner {
                Inner::F32(c) => {
                    let mut v = vec![c];
                    for _ in 1..n {
                        match make()?.inner {
                            Inner::F32(c) => v.push(c),
                            Inner::F64(_) => unreachable!("one precision"),
                        }
                    }
                    Batch::F32(v)
                }
                Inner::F64(c) => {
                    let mut v = vec![c];
                    for _ in 1..n {
                        match make()?.inner {
                            Inner::F64(c) => v.push(c),
                            Inner::F32(_) => unreachable!("one precision"),
                        }
                    }
                    Batch::F64(v)
                }
            };
            Ok(Self {
                batch,
                state: State {
                    keys: vec![
                        Key {
                            seed: 0,
                            run: run as u32,
                            t: 0,
                        };
                        n
                    ],
                    autoreset: vec![false; n],
                    features,
                },
                task: task_name,
                out: Buffers::default(),
            })
        })
    }

    /// The number of instances.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n()
    }

    /// The task's name (`"pendulum"`, `"mountain-car"`, `"robot"`).
    #[getter]
    fn task(&self) -> &'static str {
        self.task
    }

    /// `"f32"` or `"f64"`.
    #[getter]
    fn precision(&self) -> &'static str {
        match self.batch {
            Batch::F32(_) => "f32",
            Batch::F64(_) => "f64",
        }
    }

    /// Whether the calls also return the active features.
    #[getter]
    fn features(&self) -> bool {
        self.state.features
    }

    /// The observation's length.
    #[getter]
    fn obs_dim(&self) -> usize {
        match &self.batch {
            Batch::F32(v) => shape(&v[0]).0,
            Batch::F64(v) => shape(&v[0]).0,
        }
    }

    /// Active features per state.
    #[getter]
    fn n_active(&self) -> usize {
        match &self.batch {
            Batch::F32(v) => shape(&v[0]).1,
            Batch::F64(v) => shape(&v[0]).1,
        }
    }

    /// Whether each instance's next `step` is an autoreset (its last step
    /// ended its episode).
    fn autoreset(&self) -> Vec<bool> {
        self.state.autoreset.clone()
    }

    /// Resets the instances `mask` selects (every one when `None`), each
    /// with `seeds[i]` (`None`: keep its key; a seed: key (seed, run, step
    /// 0)), and returns `(obs, t, features or None)` for every instance.
    #[pyo3(signature = (seeds, mask = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u32>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<ResetBuffers<'py>> {
        let n = self.n();
        if seeds.len() != n {
            return Err(value_err(format!(
                "seeds: {} entries, but there are {n} environments",
                seeds.len()
            )));
        }
        if let Some(m) = &mask
            && m.len() != n
        {
            return Err(value_err(format!(
                "reset_mask: {} entries, but there are {n} environments",
                m.len()
            )));
        }
        guard(|| {
            self.clear();
            let (batch, st, out) = (&mut self.batch, &mut self.state, &mut self.out);
            let mask = mask.as_deref();
            py.detach(|| match batch {
                Batch::F32(v) => reset_all(v, st, &seeds, mask, out),
                Batch::F64(v) => reset_all(v, st, &seeds, mask, out),
            });
            Ok(self.obs_t_features(py))
        })
    }

    /// Steps every instance: `actions` holds one native-endian float64 per
    /// instance (unclipped; each environment clips it). An instance whose
    /// last step ended its episode is reset instead (reward 0, neither
    /// flag). Returns `(obs, reward, terminated, truncated, t, features or
    /// None)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyBytes>,
    ) -> PyResult<StepBuffers<'py>> {
        let n = self.n();
        let bytes = actions.as_bytes();
        if bytes.len() != 8 * n {
            return Err(value_err(format!(
                "actions: {} bytes, expected {} (one float64 for each of the {n} environments)",
                bytes.len(),
                8 * n
            )));
        }
        let actions: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|b| f64::from_ne_bytes(b.try_into().expect("8 bytes")))
            .collect();
        if let Some((i, a)) = actions.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(value_err(format!("actions[{i}]: must be finite, got {a}")));
        }
        guard(|| {
            self.clear();
            let (batch, st, out) = (&mut self.batch, &mut self.state, &mut self.out);
            py.detach(|| match batch {
                Batch::F32(v) => step_all(v, st, &actions, out),
                Batch::F64(v) => step_all(v, st, &actions, out),
            });
            let (obs, t, features) = self.obs_t_features(py);
            Ok((
                obs,
                PyByteArray::new(py, &self.out.reward),
                PyByteArray::new(py, &self.out.terminated),
                PyByteArray::new(py, &self.out.truncated),
                t,
                features,
            ))
        })
    }

    /// The robot only: puts every instance `"ground"` or `"suspended"`
    /// from its next step on.
    fn set_contact(&mut self, contact: &str) -> PyResult<()> {
        let mode = self::contact(contact)?;
        let task = self.task;
        let not_robot = || {
            value_err(format!(
                "set_contact: applies to the robot only, not the {task}"
            ))
        };
        match &mut self.batch {
            Batch::F32(v) => {
                for c in v {
                    match &mut c.task {
                        Task::Robot(r) => r.set_contact(mode),
                        _ => return Err(not_robot()),
                    }
                }
            }
            Batch::F64(v) => {
                for c in v {
                    match &mut c.task {
                        Task::Robot(r) => r.set_contact(mode),
                        _ => return Err(not_robot()),
                    }
                }
            }
        }
        Ok(())
    }
}
