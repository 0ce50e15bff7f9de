//! `acrl._acrl.Agent`: the reference agent (`acrl_reference::agent::Agent`),
//! the readable definition of the paper's update, in f32 or f64.

use acrl_reference::agent::{
    Agent as RefAgent, AgentConfig, DivergenceCause, DivergenceRule, StepReport, Traces,
    Transition, Weights,
};
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Algorithm, PolicyParams, Real, Setting, SigmaScaling};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyMapping, PyTuple};

use crate::convert::{describe, finite, indices, key_word, numpy};
use crate::{guard, value_err};

#[derive(Clone)]
enum Inner {
    F32(RefAgent<f32>),
    F64(RefAgent<f64>),
}

macro_rules! with_agent {
    ($inner:expr, $a:ident => $body:expr) => {
        match $inner {
            Inner::F32($a) => $body,
            Inner::F64($a) => $body,
        }
    };
}

/// The reference agent of the paper (A, AC, AC-S, INAC, INAC-S, with
/// eligibility traces, a Gaussian policy over binary features), the same
/// bits as the Rust reference and `acrl run`.
///
/// Step sizes are as applied (`acrl run`'s factor divided by the number of
/// active features: `alpha_v=0.1/11`). `lambda_` (or `tau`, λ = 1 − 1/τ;
/// default λ = 0.75, τ = 4) is the trace decay. `sigma_scaling`
/// (`"none"`, `"both"`, `"mean"`) defaults to the algorithm's; `alpha_w`
/// to `alpha_v`. `precision="f32"` uses the deterministic f32 path that the
/// CLI's default `--precision f32` runs.
///
/// Features are lists (or NumPy arrays) of active indices in `0..n_features`,
/// of any integer type, each at most once.
/// `weights` and `traces` return copies (NumPy arrays), never views.
///
/// `state_dict()` is everything that decides the agent's next steps (its
/// configuration, weights, traces, r̄ and divergence) as NumPy arrays in
/// the agent's precision and plain values; `load_state_dict(d)` puts such a
/// state back into an agent of the same configuration, and
/// `Agent.from_state_dict(d)` makes a new one. `copy.deepcopy` and `pickle`
/// give copies that continue bit for bit as the original would.
#[pyclass(module = "acrl._acrl")]
#[derive(Clone)]
pub struct Agent {
    inner: Inner,
    n: usize,
}

fn report_dict<'py, R: Real>(py: Python<'py>, r: &StepReport<R>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("v", r.v.to_f64())?;
    d.set_item("v_next", r.v_next.to_f64())?;
    d.set_item("mu", r.mu.to_f64())?;
    d.set_item("sigma", r.sigma.to_f64())?;
    d.set_item("delta", r.delta.to_f64())?;
    d.set_item("r_bar", r.r_bar.to_f64())?;
    d.set_item("diverged", r.diverged.map(|c| c.name()))?;
    Ok(d)
}

/// The transition's four parts from a 4-tuple `(x, a, r, x_next)`, a
/// mapping with those keys, or an object with those attributes.
fn parts<'py>(t: &Bound<'py, PyAny>) -> PyResult<[Bound<'py, PyAny>; 4]> {
    const KEYS: [&str; 4] = ["x", "a", "r", "x_next"];
    if let Ok(tuple) = t.cast::<PyTuple>() {
        if tuple.len() != 4 {
            return Err(value_err(format!(
                "transition: expected (x, a, r, x_next), got a tuple of {} entries",
                tuple.len()
            )));
        }
        return Ok([
            tuple.get_item(0)?,
            tuple.get_item(1)?,
            tuple.get_item(2)?,
            tuple.get_item(3)?,
        ]);
    }
    let get = |k: &str| -> PyResult<Bound<'py, PyAny>> {
        if let Ok(m) = t.cast::<PyMapping>() {
            m.get_item(k)
                .map_err(|_| value_err(format!("transition: missing `{k}`")))
        } else if let Ok(l) = t.cast::<PyList>() {
            Err(value_err(format!(
                "transition: expected (x, a, r, x_next), a mapping or an object, got a list of {} entries",
                l.len()
            )))
        } else {
            t.getattr(k).map_err(|_| {
                value_err(format!(
                    "transition: {} has no attribute `{k}`",
                    describe(t)
                ))
            })
        }
    };
    Ok([get(KEYS[0])?, get(KEYS[1])?, get(KEYS[2])?, get(KEYS[3])?])
}

#[allow(clippy::too_many_arguments)]
fn config<R: Real>(
    algorithm: Algorithm,
    sigma_scaling: SigmaScaling,
    setting: Setting,
    n_features: usize,
    values: [f64; 11],
) -> PyResult<AgentConfig<R>> {
    let r = R::from_f64;
    let [
        gamma,
        lambda,
        alpha_v,
        alpha_u,
        alpha_r,
        alpha_w,
        mu0,
        sigma0,
        eps,
        sigma_min,
        theta,
    ] = values;
    let cfg = AgentConfig {
        algorithm,
        sigma_scaling,
        setting,
        gamma: r(gamma),
        lambda: r(lambda),
        alpha_v: r(alpha_v),
        alpha_u: r(alpha_u),
        alpha_r: r(alpha_r),
        alpha_w: r(alpha_w),
        policy: PolicyParams {
            mean_offset: r(mu0),
            sigma_scale: r(sigma0),
            sigma_epsilon: r(eps),
            sigma_min: r(sigma_min),
        },
        trace_threshold: r(theta),
        n_features,
        divergence: DivergenceRule::default(),
        r_bar0: R::ZERO,
    };
    cfg.validate()
        .map_err(|e| value_err(format!("{e} (in {} arithmetic)", R::NAME)))?;
    Ok(cfg)
}

#[pymethods]
impl Agent {
    /// See the class's documentation.
    #[new]
    #[pyo3(signature = (algorithm, *, alpha_u, alpha_v = 0.0, alpha_r = 0.0, alpha_w = None, lambda_ = None, tau = None, gamma = 1.0, setting = "average-reward", n_features = 1001, sigma_scaling = None, precision = "f64", mean_offset = 0.0, sigma_scale = 1.0, sigma_epsilon = 0.0, sigma_min = 0.0, trace_threshold = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        algorithm: &str,
        alpha_u: f64,
        alpha_v: f64,
        alpha_r: f64,
        alpha_w: Option<f64>,
        lambda_: Option<f64>,
        tau: Option<f64>,
        gamma: f64,
        setting: &str,
        n_features: i64,
        sigma_scaling: Option<&str>,
        precision: &str,
        mean_offset: f64,
        sigma_scale: f64,
        sigma_epsilon: f64,
        sigma_min: f64,
        trace_threshold: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let alg = Algorithm::from_name(algorithm).ok_or_else(|| {
                let names = Algorithm::NAMES.map(|n| format!("{n:?}")).join(", ");
                value_err(format!(
                    "algorithm: expected one of {names}, got {algorithm:?}"
                ))
            })?;
            let setting = Setting::from_name(setting).ok_or_else(|| {
                value_err(format!(
                    "setting: expected \"average-reward\" or \"starting-state\", got {setting:?}"
                ))
            })?;
            let scaling = match sigma_scaling {
                None => alg.default_sigma_scaling(),
                Some(s) => SigmaScaling::from_name(s).ok_or_else(|| {
                    value_err(format!(
                        "sigma_scaling: expected \"none\", \"both\" or \"mean\", got {s:?}"
                    ))
                })?,
            };
            let lambda = match (lambda_, tau) {
                (Some(_), Some(_)) => return Err(value_err("tau: cannot be given with lambda_")),
                (Some(l), None) => l,
                (None, Some(t)) => {
                    if !(t.is_finite() && t >= 1.0) {
                        return Err(value_err(format!("tau: must be finite and ≥ 1, got {t}")));
                    }
                    1.0 - 1.0 / t
                }
                (None, None) => 0.75,
            };
            let max = acrl_crosscheck::header::MAX_FEATURES as i64;
            if !(1..=max).contains(&n_features) {
                return Err(value_err(format!(
                    "n_features: must be in 1..={max}, got {n_features}"
                )));
            }
            let n = n_features as usize;
            let values = [
                gamma,
                lambda,
                alpha_v,
                alpha_u,
                alpha_r,
                alpha_w.unwrap_or(alpha_v),
                mean_offset,
                sigma_scale,
                sigma_epsilon,
                sigma_min,
                trace_threshold,
            ];
            let inner = match precision {
                "f32" => Inner::F32(
                    RefAgent::new(config(alg, scaling, setting, n, values)?)
                        .map_err(|e| value_err(e.to_string()))?,
                ),
                "f64" => Inner::F64(
                    RefAgent::new(config(alg, scaling, setting, n, values)?)
                        .map_err(|e| value_err(e.to_string()))?,
                ),
                other => {
                    return Err(value_err(format!(
                        "precision: expected \"f32\" or \"f64\", got {other:?}"
                    )));
                }
            };
            Ok(Self { inner, n })
        })
    }

    /// An independent copy (nothing is shared).
    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// An independent copy that continues bit for bit as this one would.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickle support: `(Agent.from_state_dict, (self.state_dict(),))`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let state = slf.borrow().state_dict(slf.py())?;
        Ok((slf.get_type().getattr("from_state_dict")?, (state,)))
    }

    fn __repr__(&self) -> String {
        with_agent!(&self.inner, a => {
            let c = a.config();
            format!(
                "Agent({:?}, alpha_v={}, alpha_u={}, alpha_r={}, alpha_w={}, lambda_={}, gamma={}, \
                 setting={:?}, sigma_scaling={:?}, n_features={}, precision={:?}{})",
                c.algorithm.name(),
                c.alpha_v.to_f64(),
                c.alpha_u.to_f64(),
                c.alpha_r.to_f64(),
                c.alpha_w.to_f64(),
                c.lambda.to_f64(),
                c.gamma.to_f64(),
                c.setting.name(),
                c.sigma_scaling.name(),
                c.n_features,
                self.precision(),
                a.diverged().map_or(String::new(), |d| format!("; diverged: {}", d.name())),
            )
        })
    }

    /// The agent's whole state: `format` (`"acrl.Agent/1"`), `config` (the
    /// keyword arguments that make an agent of this configuration, as
    /// applied), `weights` (`v`, `u_mu`, `u_sigma`, `w_mu`, `w_sigma`: NumPy
    /// arrays in the agent's precision), `r_bar`, `traces` (`e_v`, `e_mu`,
    /// `e_sigma`) and `diverged` (`None` or the cause). Copies, never views.
    fn state_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("format", STATE_FORMAT)?;
        d.set_item("config", self.constructor_kwargs(py)?)?;
        let weights = self.weights(py)?;
        let r_bar = weights
            .get_item("r_bar")?
            .ok_or_else(|| value_err("r_bar"))?;
        weights.del_item("r_bar")?;
        d.set_item("weights", weights)?;
        d.set_item("r_bar", r_bar)?;
        d.set_item("traces", self.traces(py)?)?;
        d.set_item("diverged", self.diverged())?;
        Ok(d)
    }

    /// A new agent from a [`state_dict`](Agent::state_dict): its
    /// configuration, weights, traces, r̄ and divergence.
    #[staticmethod]
    fn from_state_dict(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        let state = state_mapping(state)?;
        let config = state
            .get_item("config")
            .map_err(|_| value_err("state_dict: `config` missing"))?;
        let config = config
            .cast::<PyDict>()
            .map_err(|_| value_err("state_dict: `config` is not a dict"))?;
        let algorithm: String = config
            .get_item("algorithm")?
            .ok_or_else(|| value_err("state_dict: `config.algorithm` missing"))?
            .extract()?;
        let kwargs = config.copy()?;
        kwargs.del_item("algorithm")?;
        let class = state.py().get_type::<Agent>();
        let agent = class.call((algorithm,), Some(&kwargs)).map_err(|e| {
            value_err(format!(
                "state_dict: its `config` makes no agent: {}",
                e.value(state.py())
            ))
        })?;
        let mut agent: Agent = agent.cast::<Agent>()?.borrow().clone();
        agent.put_state(&state)?;
        Ok(agent)
    }

    /// Puts back a [`state_dict`](Agent::state_dict) of an agent with this
    /// configuration (a different configuration is refused, naming the
    /// keys that differ: make a new agent with `Agent.from_state_dict`).
    fn load_state_dict(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let state = state_mapping(state)?;
        let py = state.py();
        let theirs = state
            .get_item("config")
            .map_err(|_| value_err("state_dict: `config` missing"))?;
        let theirs = theirs
            .cast::<PyDict>()
            .map_err(|_| value_err("state_dict: `config` is not a dict"))?;
        let mine = self.constructor_kwargs(py)?;
        let mut differ = Vec::new();
        for (k, v) in mine.iter() {
            let other = theirs.get_item(&k)?;
            if other.as_ref().is_none_or(|o| !o.eq(&v).unwrap_or(false)) {
                differ.push(format!(
                    "{}: {} here, {} in the state",
                    k,
                    v.repr()?,
                    other.map_or_else(
                        || Ok("missing".to_owned()),
                        |o| o.repr().map(|r| r.to_string())
                    )?
                ));
            }
        }
        for (k, _) in theirs.iter() {
            if mine.get_item(&k)?.is_none() {
                differ.push(format!("{k}: unknown key in the state"));
            }
        }
        if !differ.is_empty() {
            return Err(value_err(format!(
                "load_state_dict: the state is of another configuration ({}); \
                 Agent.from_state_dict makes an agent of its own",
                differ.join("; ")
            )));
        }
        self.put_state(&state)
    }

    /// Saves [`state_dict`](Agent::state_dict) to `path`, a NumPy `.npz`
    /// archive (`numpy.savez`, which adds `.npz` to a path without it; no
    /// pickled objects inside). Returns the path written.
    fn save<'py>(&self, py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        py.import("acrl._state")?
            .call_method1("save", (self.state_dict(py)?, path))
    }

    /// The agent saved at `path` by [`save`](Agent::save).
    #[staticmethod]
    fn load(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let state = py.import("acrl._state")?.call_method1("load", (path,))?;
        Self::from_state_dict(&state)
    }

    /// Length of x(s).
    #[getter]
    fn n_features(&self) -> usize {
        self.n
    }

    /// `"f32"` or `"f64"`.
    #[getter]
    fn precision(&self) -> &'static str {
        match self.inner {
            Inner::F32(_) => "f32",
            Inner::F64(_) => "f64",
        }
    }

    /// The configuration as applied (in the agent's precision, widened to
    /// float), as a dict with the trace header's names.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        with_agent!(&self.inner, a => {
            let c = a.config();
            d.set_item("algorithm", c.algorithm.name())?;
            d.set_item("sigma_scaling", c.sigma_scaling.name())?;
            d.set_item("setting", c.setting.name())?;
            d.set_item("gamma", c.gamma.to_f64())?;
            d.set_item("lambda", c.lambda.to_f64())?;
            d.set_item("alpha_v", c.alpha_v.to_f64())?;
            d.set_item("alpha_u", c.alpha_u.to_f64())?;
            d.set_item("alpha_r", c.alpha_r.to_f64())?;
            d.set_item("alpha_w", c.alpha_w.to_f64())?;
            d.set_item("n_features", c.n_features)?;
            let p = PyDict::new(py);
            p.set_item("mean_offset", c.policy.mean_offset.to_f64())?;
            p.set_item("sigma_scale", c.policy.sigma_scale.to_f64())?;
            p.set_item("sigma_epsilon", c.policy.sigma_epsilon.to_f64())?;
            p.set_item("sigma_min", c.policy.sigma_min.to_f64())?;
            d.set_item("policy", p)?;
            d.set_item("trace_threshold", c.trace_threshold.to_f64())?;
        });
        Ok(d)
    }

    /// μ(s) and σ(s) at the state with active features `x`.
    fn policy(&self, x: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let x = indices(x, self.n, "x")?;
        Ok(with_agent!(&self.inner, a => {
            let g = a.policy(&x);
            (g.mu.to_f64(), g.sigma.to_f64())
        }))
    }

    /// v(s) = v·x(s).
    fn value(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = indices(x, self.n, "x")?;
        Ok(with_agent!(&self.inner, a => a.value(&x).to_f64()))
    }

    /// The action `acrl run` draws at step `t` of run (`seed`, `run`) from
    /// the policy at `x`: a = z·σ + μ with z the reference's Gaussian draw
    /// (Threefry-2x32-20, Box–Muller on detmath), unclipped.
    #[pyo3(signature = (x, *, seed, run, t))]
    fn sample(
        &self,
        x: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        run: &Bound<'_, PyAny>,
        t: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let (seed, run, t) = (
            key_word(seed, "seed")?,
            key_word(run, "run")?,
            key_word(t, "t")?,
        );
        let x = indices(x, self.n, "x")?;
        let key = DrawKey::new(seed, run, t, Stream::Action);
        Ok(with_agent!(&self.inner, a => a.policy(&x).sample(gaussian(key)).to_f64()))
    }

    /// Clears the eligibility traces (the start of an episode); r̄ and the
    /// weights are kept.
    fn begin_episode(&mut self) {
        with_agent!(&mut self.inner, a => a.begin_episode());
    }

    /// One learning step on `transition`: `(x, a, r, x_next)`, a mapping
    /// with those keys, or an object with those attributes; `x_next` is
    /// `None` where s′ is terminal. `a` is the action the policy sampled,
    /// unclipped. Returns the step's report: `v`, `v_next`, `mu`, `sigma`,
    /// `delta` (before the update), `r_bar` (after), and `diverged` (`None`,
    /// or the cause, when the agent refused the step and left its weights
    /// as they were).
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        transition: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let [x, a, r, x_next] = parts(transition)?;
        let x = indices(&x, self.n, "x")?;
        let a = finite(&a, "a")?;
        let r = finite(&r, "r")?;
        let x_next = if x_next.is_none() {
            None
        } else {
            Some(indices(&x_next, self.n, "x_next")?)
        };
        guard(|| {
            with_agent!(&mut self.inner, ag => {
                let t = Transition {
                    x: &x,
                    a: Real::from_f64(a),
                    r: Real::from_f64(r),
                    x_next: x_next.as_deref(),
                };
                report_dict(py, &ag.update(&t))
            })
        })
    }

    /// The weights, copies as NumPy arrays: `v`, `u_mu`, `u_sigma`, `w_mu`,
    /// `w_sigma` (float32 or float64, the agent's precision), and `r_bar`.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        with_agent!(&self.inner, a => {
            let w = a.weights();
            let dtype = if matches!(self.inner, Inner::F32(_)) { "float32" } else { "float64" };
            for (name, v) in ["v", "u_mu", "u_sigma", "w_mu", "w_sigma"].into_iter().zip(w.vectors()) {
                let wide: Vec<f64> = v.iter().map(|x| x.to_f64()).collect();
                d.set_item(name, numpy(py, &wide, dtype)?)?;
            }
            d.set_item("r_bar", w.r_bar.to_f64())?;
        });
        Ok(d)
    }

    /// The eligibility traces, copies as NumPy arrays: `e_v`, `e_mu`, `e_sigma`.
    #[getter]
    fn traces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        with_agent!(&self.inner, a => {
            let t = a.traces();
            let dtype = if matches!(self.inner, Inner::F32(_)) { "float32" } else { "float64" };
            for (name, v) in [("e_v", &t.e_v), ("e_mu", &t.e_mu), ("e_sigma", &t.e_sigma)] {
                let wide: Vec<f64> = v.iter().map(|x| x.to_f64()).collect();
                d.set_item(name, numpy(py, &wide, dtype)?)?;
            }
        });
        Ok(d)
    }

    /// The plain sums of v, u_μ, u_σ, w_μ, w_σ (the trace format's
    /// `sum_*` fields) and r̄.
    fn sums(&self) -> (f64, f64, f64, f64, f64, f64) {
        with_agent!(&self.inner, a => {
            let w = a.weights();
            let s = w.sums();
            (s[0].to_f64(), s[1].to_f64(), s[2].to_f64(), s[3].to_f64(), s[4].to_f64(), w.r_bar.to_f64())
        })
    }

    /// The final weights' fingerprint as `acrl run` (`run.json`) and sweeps
    /// (`instances.csv`) write it: 16 hex digits.
    fn fingerprint(&self) -> String {
        with_agent!(&self.inner, a => format!("{:016x}", a.weights().fingerprint()))
    }

    /// `None`, or the cause of the divergence that stopped the agent.
    #[getter]
    fn diverged(&self) -> Option<&'static str> {
        with_agent!(&self.inner, a => a.diverged().map(|c| c.name()))
    }
}

/// The format of [`Agent::state_dict`]'s state (its `format` entry).
const STATE_FORMAT: &str = "acrl.Agent/1";

/// Every divergence cause, to read one back by name.
const CAUSES: [DivergenceCause; 6] = [
    DivergenceCause::Delta,
    DivergenceCause::Value,
    DivergenceCause::Mean,
    DivergenceCause::LogSigma,
    DivergenceCause::Compatible,
    DivergenceCause::NaturalGradient,
];

/// `state` as a mapping of the right format (a dict, or NumPy's `NpzFile`
/// read back by `acrl.Agent.load`, which the Python layer turns into a dict).
fn state_mapping<'py>(state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyMapping>> {
    let m = state
        .cast::<PyMapping>()
        .map_err(|_| {
            value_err(format!(
                "state_dict: expected a dict, got {}",
                describe(state)
            ))
        })?
        .clone();
    let format: Option<String> = m.get_item("format").ok().and_then(|f| f.extract().ok());
    if format.as_deref() != Some(STATE_FORMAT) {
        return Err(value_err(format!(
            "state_dict: `format` is {format:?}, expected {STATE_FORMAT:?} (a state from \
             Agent.state_dict)"
        )));
    }
    Ok(m)
}

/// The NumPy array (or sequence) at `state[group][name]`, as `n` values of
/// `R`, each exactly representable (a float64 array of an f32 agent must
/// hold f32 values).
fn vector<R: Real>(
    state: &Bound<'_, PyMapping>,
    group: &str,
    name: &str,
    n: usize,
) -> PyResult<Vec<R>> {
    let g = state
        .get_item(group)
        .map_err(|_| value_err(format!("state_dict: `{group}` missing")))?;
    let v = g
        .get_item(name)
        .map_err(|_| value_err(format!("state_dict: `{group}.{name}` missing")))?;
    let values = floats_any(&v, &format!("state_dict: {group}.{name}"))?;
    if values.len() != n {
        return Err(value_err(format!(
            "state_dict: {group}.{name} has {} entries, the agent {n} features",
            values.len()
        )));
    }
    values
        .into_iter()
        .enumerate()
        .map(|(i, x)| {
            let r = R::from_f64(x);
            if r.to_f64().to_bits() == x.to_bits() || x.is_nan() {
                Ok(r)
            } else {
                Err(value_err(format!(
                    "state_dict: {group}.{name}[{i}] = {x} is not an {} value",
                    R::NAME
                )))
            }
        })
        .collect()
}

/// `obj` (a NumPy array, a sequence) as floats, non-finite values allowed
/// (a diverged agent's weights may hold them).
fn floats_any(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let list = if obj.hasattr("tolist")? {
        obj.call_method0("tolist")?
    } else {
        obj.clone()
    };
    list.extract::<Vec<f64>>().map_err(|_| {
        value_err(format!(
            "{what}: expected a sequence of numbers, got {}",
            describe(obj)
        ))
    })
}

fn restore<R: Real>(a: &mut RefAgent<R>, state: &Bound<'_, PyMapping>) -> PyResult<()> {
    let n = a.config().n_features;
    let w = |name: &str| vector::<R>(state, "weights", name, n);
    let r_bar = state
        .get_item("r_bar")
        .map_err(|_| value_err("state_dict: `r_bar` missing"))?;
    let r_bar = floats_any(
        &pyo3::types::PyList::new(state.py(), [r_bar])?.into_any(),
        "state_dict: r_bar",
    )?[0];
    let weights = Weights {
        v: w("v")?,
        u_mu: w("u_mu")?,
        u_sigma: w("u_sigma")?,
        w_mu: w("w_mu")?,
        w_sigma: w("w_sigma")?,
        r_bar: R::from_f64(r_bar),
    };
    let e = |name: &str| vector::<R>(state, "traces", name, n);
    let traces = Traces {
        e_v: e("e_v")?,
        e_mu: e("e_mu")?,
        e_sigma: e("e_sigma")?,
    };
    let diverged = state
        .get_item("diverged")
        .map_err(|_| value_err("state_dict: `diverged` missing"))?;
    let diverged = if diverged.is_none() {
        None
    } else {
        let name: String = diverged
            .extract()
            .map_err(|_| value_err("state_dict: `diverged` is not a name"))?;
        Some(
            CAUSES
                .into_iter()
                .find(|c| c.name() == name)
                .ok_or_else(|| {
                    let names = CAUSES.map(|c| format!("{:?}", c.name())).join(", ");
                    value_err(format!(
                        "state_dict: diverged: expected None or one of {names}, got {name:?}"
                    ))
                })?,
        )
    };
    a.restore(weights, traces, diverged);
    Ok(())
}

impl Agent {
    /// The keyword arguments that make an agent of this configuration.
    fn constructor_kwargs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        with_agent!(&self.inner, a => {
            let c = a.config();
            d.set_item("algorithm", c.algorithm.name())?;
            d.set_item("alpha_v", c.alpha_v.to_f64())?;
            d.set_item("alpha_u", c.alpha_u.to_f64())?;
            d.set_item("alpha_r", c.alpha_r.to_f64())?;
            d.set_item("alpha_w", c.alpha_w.to_f64())?;
            d.set_item("lambda_", c.lambda.to_f64())?;
            d.set_item("gamma", c.gamma.to_f64())?;
            d.set_item("setting", c.setting.name())?;
            d.set_item("n_features", c.n_features)?;
            d.set_item("sigma_scaling", c.sigma_scaling.name())?;
            d.set_item("precision", self.precision())?;
            d.set_item("mean_offset", c.policy.mean_offset.to_f64())?;
            d.set_item("sigma_scale", c.policy.sigma_scale.to_f64())?;
            d.set_item("sigma_epsilon", c.policy.sigma_epsilon.to_f64())?;
            d.set_item("sigma_min", c.policy.sigma_min.to_f64())?;
            d.set_item("trace_threshold", c.trace_threshold.to_f64())?;
        });
        Ok(d)
    }

    /// Puts `state`'s weights, traces and divergence into this agent.
    fn put_state(&mut self, state: &Bound<'_, PyMapping>) -> PyResult<()> {
        // Everything is read and checked before anything changes.
        let mut copy = self.inner.clone();
        guard(|| with_agent!(&mut copy, a => restore(a, state)))?;
        self.inner = copy;
        Ok(())
    }
}

/// z, the reference's standard normal draw for step `t` of run (`seed`,
/// `run`) on the action stream, in `precision`: the action is z·σ + μ.
#[pyfunction]
#[pyo3(signature = (seed, run, t, precision = "f64"))]
pub fn action_noise(
    seed: &Bound<'_, PyAny>,
    run: &Bound<'_, PyAny>,
    t: &Bound<'_, PyAny>,
    precision: &str,
) -> PyResult<f64> {
    let (seed, run, t) = (
        key_word(seed, "seed")?,
        key_word(run, "run")?,
        key_word(t, "t")?,
    );
    let key = DrawKey::new(seed, run, t, Stream::Action);
    match precision {
        "f32" => Ok(gaussian::<f32>(key).to_f64()),
        "f64" => Ok(gaussian::<f64>(key)),
        other => Err(value_err(format!(
            "precision: expected \"f32\" or \"f64\", got {other:?}"
        ))),
    }
}
