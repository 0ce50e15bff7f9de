//! Sweeps and runs from Python: `sweep` (`acrl sweep --backend cpu`),
//! `sweep_tables` (what `acrl report` computes, as columns for pandas),
//! `run` (`acrl run`'s learning run, without its files) and `load_spec`.

use std::path::PathBuf;

use acrl_gpu_sweep::experiment::{self, Length};
use acrl_gpu_sweep::report::{self, read::ConfigRow};
use acrl_gpu_sweep::run_args::{Precision, RunArgs};
use acrl_gpu_sweep::sweep::args::{BackendChoice, SweepArgs};
use acrl_gpu_sweep::sweep::command::SpecSource;
use acrl_gpu_sweep::sweep::{configs, spec};
use acrl_reference::Real;
use clap::Parser;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};

use crate::convert::describe;
use crate::{SpecError, cli_err, guard, value_err};

/// Columns of one table: name → values, in order.
struct Table<'py> {
    py: Python<'py>,
    columns: Vec<(&'static str, Bound<'py, PyList>)>,
}

impl<'py> Table<'py> {
    fn new(py: Python<'py>, names: &[&'static str]) -> Self {
        Self {
            py,
            columns: names.iter().map(|&n| (n, PyList::empty(py))).collect(),
        }
    }

    fn push(&self, column: &str, v: impl IntoPyObject<'py>) -> PyResult<()> {
        let (_, list) = self
            .columns
            .iter()
            .find(|(n, _)| *n == column)
            .ok_or_else(|| value_err(format!("no column {column}")))?;
        list.append(v)
    }

    /// The configuration's columns (factors; NaN on an axis the algorithm
    /// does not use, so that every column is float64).
    fn config(&self, c: &ConfigRow) -> PyResult<()> {
        let unused = |x: Option<f64>| x.unwrap_or(f64::NAN);
        self.push("config", c.id)?;
        self.push("algorithm", c.algorithm.name())?;
        self.push("tau", c.tau)?;
        self.push("alpha_v", unused(c.alpha_v))?;
        self.push("alpha_u", c.alpha_u)?;
        self.push("alpha_r", unused(c.alpha_r))?;
        self.push("alpha_w", unused(c.alpha_w))?;
        Ok(())
    }

    fn into_dict(self) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(self.py);
        for (n, l) in self.columns {
            d.set_item(n, l)?;
        }
        Ok(d)
    }
}

const CONFIG_COLUMNS: [&str; 7] = [
    "config",
    "algorithm",
    "tau",
    "alpha_v",
    "alpha_u",
    "alpha_r",
    "alpha_w",
];

fn with_config(extra: &[&'static str]) -> Vec<&'static str> {
    let mut v = CONFIG_COLUMNS.to_vec();
    v.extend_from_slice(extra);
    v
}

/// What `acrl report DIR` computes from a finished sweep, as columns:
/// `configs` (each configuration's performance: mean and standard error
/// over its runs of the run's score, diverged runs, and whether it is its
/// algorithm's best), `runs` (each run's score), `curves` (each run's
/// curve, padded by the report's divergence rule), `best` (the report's
/// table of best configurations), and `meta` (the task and the scoring).
/// Every row carries its configuration's columns. `dir` may also hold
/// compact results (`acrl compact`): the report's reruns then give the
/// curves of each algorithm's best configuration only. Errors are the
/// report's. `quiet` silences the report's notes on stderr.
#[pyfunction]
#[pyo3(signature = (dir, quiet = false))]
pub fn sweep_tables<'py>(
    py: Python<'py>,
    dir: PathBuf,
    quiet: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let report = py
        .detach(|| {
            std::panic::catch_unwind(|| {
                acrl_gpu_sweep::notes::quiet_if(quiet, || report::load(&dir, None, false))
            })
        })
        .map_err(|_| {
            pyo3::exceptions::PyRuntimeError::new_err(
                "internal error in acrl's report (please report it)",
            )
        })?
        .map_err(cli_err)?;
    guard(|| {
        let configs = &report.results.configs;
        let best_of: Vec<Option<usize>> = report.best.iter().map(|b| b.config).collect();

        let ct = Table::new(
            py,
            &with_config(&["score_mean", "score_se", "runs", "diverged_runs", "best"]),
        );
        for s in &report.stats {
            let c = &configs[s.config];
            ct.config(c)?;
            ct.push("score_mean", s.perf.mean)?;
            ct.push("score_se", s.perf.se)?;
            ct.push("runs", s.scores.len())?;
            ct.push("diverged_runs", s.diverged)?;
            ct.push("best", best_of.contains(&Some(s.config)))?;
        }

        let rt = Table::new(
            py,
            &with_config(&["run", "score", "diverged", "completed_points"]),
        );
        for (k, runs) in report.runs.iter().enumerate() {
            for r in runs {
                rt.config(&configs[k])?;
                rt.push("run", r.run)?;
                rt.push("score", r.score)?;
                rt.push("diverged", r.diverged)?;
                rt.push("completed_points", r.completed)?;
            }
        }

        let cv = Table::new(py, &with_config(&["run", "point", "value", "padded"]));
        for (k, runs) in report.runs.iter().enumerate() {
            for r in runs {
                for (p, &v) in r.curve.iter().enumerate() {
                    cv.config(&configs[k])?;
                    cv.push("run", r.run)?;
                    cv.push("point", p)?;
                    cv.push("value", v)?;
                    cv.push("padded", p >= r.completed)?;
                }
            }
        }

        let bt = Table::new(
            py,
            &with_config(&[
                "score_mean",
                "score_se",
                "diverged_runs",
                "runs",
                "diverged_runs_all_configs",
                "runs_all_configs",
            ]),
        );
        for b in &report.best {
            let Some(c) = b.config else { continue };
            let s = &report.stats[c];
            bt.config(&configs[c])?;
            bt.push("score_mean", s.perf.mean)?;
            bt.push("score_se", s.perf.se)?;
            bt.push("diverged_runs", s.diverged)?;
            bt.push("runs", s.scores.len())?;
            bt.push("diverged_runs_all_configs", b.diverged_runs)?;
            bt.push("runs_all_configs", b.runs)?;
        }

        let meta = PyDict::new(py);
        let sc = &report.scoring;
        meta.set_item("task", sc.task.name())?;
        meta.set_item("point", sc.point_name())?;
        meta.set_item("score", sc.score_name())?;
        meta.set_item("planned_points", sc.planned)?;
        meta.set_item("worst", sc.worst)?;
        meta.set_item("bin_steps", sc.bin_steps)?;
        meta.set_item("runs_per_config", report.results.spec.runs)?;
        meta.set_item("spec", report.results.spec_text.as_str())?;

        let out = PyDict::new(py);
        out.set_item("configs", ct.into_dict()?)?;
        out.set_item("runs", rt.into_dict()?)?;
        out.set_item("curves", cv.into_dict()?)?;
        out.set_item("best", bt.into_dict()?)?;
        out.set_item("meta", meta)?;
        Ok(out)
    })
}

/// Runs `acrl sweep SPEC --backend cpu --out OUT` (the built-in default
/// spec when `spec` is None; `out` defaults as the command's does, to
/// `sweeps/<spec file stem>`); returns the results directory. Resumes
/// like the command. Spec errors raise `SpecError` with the command's
/// message, I/O errors `OSError`. `progress=True` shows the command's
/// progress bar; `quiet=True` silences its notes (`resuming: …`). Ctrl-C
/// stops it within a fraction of a second (`KeyboardInterrupt`): the
/// instances that finished are kept, and the same call resumes.
#[pyfunction]
#[pyo3(signature = (spec = None, out = None, *, threads = None, progress = false, quiet = false))]
pub fn sweep(
    py: Python<'_>,
    spec: Option<PathBuf>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    progress: bool,
    quiet: bool,
) -> PyResult<PathBuf> {
    let source = SpecSource::read(spec.as_deref()).map_err(cli_err)?;
    let out = out.unwrap_or_else(|| PathBuf::from("sweeps").join(&source.stem));
    let args = SweepArgs {
        spec,
        backend: BackendChoice::Cpu,
        adapter: None,
        threads,
        out: Some(out.clone()),
        shard: None,
        no_progress: !progress,
        plan: false,
        pilot_seconds: 20.0,
        pilot_instances: None,
    };
    acrl_gpu_sweep::notes::quiet_if(quiet, || {
        crate::interrupt::interruptible(py, || acrl_gpu_sweep::sweep::command::main(&args))
    })?
    .map_err(cli_err)?;
    Ok(out)
}

/// Reads and checks a sweep spec as `acrl sweep` does (every error is the
/// command's, `FILE:LINE: key `KEY`: …`, raised as `SpecError`) and returns
/// what it describes: task, algorithms, runs, seed, precision, length,
/// configurations and instances.
#[pyfunction]
pub fn load_spec<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let source = SpecSource::read(Some(&path)).map_err(cli_err)?;
    let s = guard(|| spec::parse(&source.file, &source.text).map_err(cli_err))?;
    let n_configs = guard(|| configs::enumerate(&s).map_err(cli_err))?.len();
    let d = PyDict::new(py);
    d.set_item("task", s.task.name())?;
    d.set_item(
        "algorithms",
        s.algorithms.iter().map(|a| a.name()).collect::<Vec<_>>(),
    )?;
    d.set_item("runs", s.runs)?;
    d.set_item("seed", s.seed)?;
    d.set_item("precision", s.precision.name())?;
    match s.length {
        Length::Steps(n) => d.set_item("steps", n)?,
        Length::Episodes(n) => d.set_item("episodes", n)?,
    }
    d.set_item("bin_steps", s.bin_steps)?;
    d.set_item("configs", n_configs)?;
    d.set_item("instances", n_configs as u64 * u64::from(s.runs))?;
    Ok(d)
}

/// `acrl run`'s flags, parsed by the command's own parser.
#[derive(Parser)]
#[command(name = "acrl run")]
struct RunCli {
    #[command(flatten)]
    args: RunArgs,
}

/// The step sizes `acrl.run` takes as applied (the command takes factors).
const STEP_SIZES: [&str; 4] = ["alpha_v", "alpha_u", "alpha_r", "alpha_w"];

/// The Python keyword of an `acrl run` flag (`--bin` is the spec's
/// `bin_steps`; the others are the flag's name with `_` for `-`).
fn keyword(flag: &str) -> String {
    match flag {
        "bin" => "bin_steps".into(),
        f => f.replace('-', "_"),
    }
}

/// `message` with every `--flag` of `acrl run` written as its Python keyword.
fn keywords_in(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find("--") {
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        let len = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .unwrap_or(after.len());
        if len == 0 {
            out.push_str("--");
        } else {
            out.push_str(&keyword(&after[..len]));
        }
        rest = &after[len..];
    }
    out.push_str(rest);
    out
}

/// One learning run as `acrl run` makes it (its flags given as keywords:
/// `steps=200_000` is `--steps 200000`; `bin_steps` is `--bin`; a `True`
/// flag such as `rlpark=True` is given, `False` or `None` omitted), without
/// writing files. **Step sizes are as applied**, as everywhere in Python:
/// `alpha_v=0.1 / 11` applies α_v = 0.1/11 (the command's `--alpha-v 0.1`);
/// unset, the command's defaults (factors / 11) apply. Returns the run's
/// result: `steps`, `episodes` (each `steps`, `total_reward`,
/// `reached_terminal`), `reward_bins`, `diverged` (`None` or `{step,
/// cause}`), `fingerprint` and the final weight sums, with the configuration
/// as applied. Bad keywords raise `SpecError` naming the keyword (`alpha_v:
/// …`). Ctrl-C stops the run within 4,096 steps (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (**flags))]
pub fn run<'py>(
    py: Python<'py>,
    flags: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut argv = vec!["acrl run".to_owned()];
    let mut applied: [Option<f64>; 4] = [None; 4];
    if let Some(flags) = flags {
        for (k, v) in flags.iter() {
            let k: String = k.extract()?;
            match k.as_str() {
                "out" | "no_progress" => {
                    return Err(value_err(format!(
                        "{k}: acrl.run writes no files and shows no progress bar"
                    )));
                }
                "bin" => {
                    return Err(SpecError::new_err(
                        "bin: the keyword is bin_steps (the spec's name; the command's --bin)",
                    ));
                }
                _ => {}
            }
            if v.is_none() {
                continue;
            }
            if let Some(i) = STEP_SIZES.iter().position(|&n| n == k) {
                let x: f64 = v
                    .extract()
                    .ok()
                    .filter(|_| !v.is_instance_of::<PyBool>())
                    .ok_or_else(|| {
                        SpecError::new_err(format!("{k}: expected a number, got {}", describe(&v)))
                    })?;
                if !(x.is_finite() && x >= 0.0) {
                    return Err(SpecError::new_err(format!(
                        "{k}: must be finite and ≥ 0, got {x}"
                    )));
                }
                applied[i] = Some(x);
                continue;
            }
            let flag = match k.as_str() {
                "bin_steps" => "--bin".to_owned(),
                _ => format!("--{}", k.replace('_', "-")),
            };
            if v.is_instance_of::<PyBool>() {
                if v.extract::<bool>()? {
                    argv.push(flag);
                }
                continue;
            }
            let text = if v.is_instance_of::<pyo3::types::PyString>() {
                v.extract::<String>()?
            } else if v.is_instance_of::<pyo3::types::PyInt>()
                || v.is_instance_of::<pyo3::types::PyFloat>()
            {
                v.repr()?.to_string()
            } else {
                return Err(value_err(format!(
                    "{k}: expected a number, string or bool, got {}",
                    describe(&v)
                )));
            };
            argv.push(flag);
            argv.push(text);
        }
    }
    argv.push("--no-progress".into());
    let plan_of = |argv: &[String]| {
        let cli = RunCli::try_parse_from(argv).map_err(|e| {
            let text = e.to_string();
            let first = text
                .lines()
                .next()
                .unwrap_or("")
                .trim_start_matches("error: ");
            SpecError::new_err(keywords_in(first))
        })?;
        cli.args
            .plan()
            .map_err(|e| SpecError::new_err(keywords_in(&e.to_string())))
    };
    // The command checks the step sizes given (as factors: α × the task's
    // active features), and then they apply exactly as given.
    let divisor = plan_of(&argv)?.active_features as f64;
    for (name, given) in STEP_SIZES.iter().zip(applied) {
        if let Some(x) = given {
            argv.push(format!("--{}", name.replace('_', "-")));
            argv.push(format!("{:?}", x * divisor));
        }
    }
    let mut plan = plan_of(&argv)?;
    let alpha_w = applied[3].or(applied[0]);
    for (slot, given) in [
        (&mut plan.alpha_v, applied[0]),
        (&mut plan.alpha_u, applied[1]),
        (&mut plan.alpha_r, applied[2]),
        (&mut plan.alpha_w, alpha_w),
    ] {
        if let Some(x) = given {
            *slot = acrl_gpu_sweep::run_args::StepSize {
                factor: x * divisor,
                applied: x,
            };
        }
    }
    let d = PyDict::new(py);
    match plan.precision {
        Precision::F32 => execute::<f32>(py, &plan, &d)?,
        Precision::F64 => execute::<f64>(py, &plan, &d)?,
    }
    Ok(d)
}

fn execute<'py, R: Real>(
    py: Python<'py>,
    plan: &acrl_gpu_sweep::run_args::RunPlan,
    d: &Bound<'py, PyDict>,
) -> PyResult<()> {
    let agent = plan
        .agent_config::<R>()
        .map_err(|e| SpecError::new_err(keywords_in(&e.to_string())))?;
    let spec = experiment::RunSpec {
        task: plan.task,
        agent,
        seed: plan.seed,
        run: plan.run,
        length: plan.length,
        recording: plan.recording(),
    };
    let options = plan.options();
    let implementation = plan.implementation.into();
    let result = crate::interrupt::interruptible(py, || {
        experiment::run_with_options(&spec, implementation, &options, &mut |_| {})
    })?
    .map_err(|e| SpecError::new_err(e.to_string()))?;
    d.set_item("task", plan.task.name())?;
    d.set_item("algorithm", plan.algorithm.name())?;
    d.set_item("precision", plan.precision.name())?;
    d.set_item("seed", plan.seed)?;
    d.set_item("run", plan.run)?;
    d.set_item("episode_steps", plan.episode_steps)?;
    let applied = PyDict::new(py);
    applied.set_item("alpha_v", agent.alpha_v.to_f64())?;
    applied.set_item("alpha_u", agent.alpha_u.to_f64())?;
    applied.set_item("alpha_r", agent.alpha_r.to_f64())?;
    applied.set_item("alpha_w", agent.alpha_w.to_f64())?;
    applied.set_item("lambda", agent.lambda.to_f64())?;
    applied.set_item("gamma", agent.gamma.to_f64())?;
    applied.set_item("sigma_scaling", agent.sigma_scaling.name())?;
    applied.set_item("setting", agent.setting.name())?;
    d.set_item("applied", applied)?;
    d.set_item("steps", result.steps)?;
    let episodes = PyList::empty(py);
    for e in &result.episodes {
        let ed = PyDict::new(py);
        ed.set_item("steps", e.steps)?;
        ed.set_item("total_reward", e.total_reward)?;
        ed.set_item("reached_terminal", e.reached_terminal)?;
        episodes.append(ed)?;
    }
    d.set_item("episodes", episodes)?;
    d.set_item("reward_bins", result.reward_bins.clone())?;
    match result.diverged {
        None => d.set_item("diverged", py.None())?,
        Some(dv) => {
            let x = PyDict::new(py);
            x.set_item("step", dv.step)?;
            x.set_item("cause", dv.cause.name())?;
            d.set_item("diverged", x)?;
        }
    }
    d.set_item("fingerprint", format!("{:016x}", result.fingerprint))?;
    let s = result.weight_sums;
    let sums = PyDict::new(py);
    for (k, name) in ["v", "u_mu", "u_sigma", "w_mu", "w_sigma", "r_bar"]
        .iter()
        .enumerate()
    {
        sums.set_item(*name, s[k])?;
    }
    d.set_item("weight_sums", sums)?;
    Ok(())
}
