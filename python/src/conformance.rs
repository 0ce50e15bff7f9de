//! `acrl._acrl.conformance`: [`acrl_crosscheck::conformance`] driving an
//! agent written in Python.
//!
//! The protocol: `factory(config)` (a dict: `algorithm`, `sigma_scaling`,
//! `setting`, `gamma`, `lambda`, `alpha_v`, `alpha_u`, `alpha_r`,
//! `alpha_w`, `n_features`; step sizes as applied) returns an agent with
//! all weights 0 and r̄ = 0, whose `step(x, a, r, x_next, episode_start)`
//! (`x`, `x_next`: lists of active feature indices, `x_next` `None` when s′
//! is terminal; `episode_start`: clear the traces first) returns a dict of
//! what it computed: any of `v`, `mu`, `sigma`, `delta` (before the update),
//! `r_bar`, `sum_v`, `sum_u_mu`, `sum_u_sigma`, `sum_w` (after it).

use std::path::PathBuf;

use acrl_crosscheck::conformance::{CaseConfig, CaseStep, Implementation, Reported};
use acrl_crosscheck::{Options, report};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::json;

use crate::value_err;

/// The keys a step's dict may hold.
const KEYS: [&str; 9] = [
    "v",
    "mu",
    "sigma",
    "delta",
    "r_bar",
    "sum_v",
    "sum_u_mu",
    "sum_u_sigma",
    "sum_w",
];

/// A Python agent behind the protocol; the first Python exception is kept
/// to be raised when the run stops.
struct PyAgent<'py> {
    agent: Bound<'py, PyAny>,
    error: &'py std::cell::RefCell<Option<PyErr>>,
}

impl PyAgent<'_> {
    fn fail(&self, e: PyErr) -> String {
        let text = e.to_string();
        self.error.borrow_mut().get_or_insert(e);
        text
    }
}

impl Implementation for PyAgent<'_> {
    fn step(&mut self, s: &CaseStep) -> Result<Reported, String> {
        let py = self.agent.py();
        let call = || -> PyResult<Reported> {
            let x = PyList::new(py, &s.x)?;
            let x_next = match &s.x_next {
                Some(xn) => PyList::new(py, xn)?.into_any(),
                None => py.None().into_bound(py),
            };
            let out = self
                .agent
                .call_method1("step", (x, s.a, s.r, x_next, s.episode_start))?;
            let dict = out.cast::<PyDict>().map_err(|_| {
                value_err(format!(
                    "step(...) must return a dict of the values it computed, got {}",
                    out.get_type().name().map_or("?".into(), |n| n.to_string())
                ))
            })?;
            let mut rep = Reported::default();
            for (k, v) in dict.iter() {
                let key: String = k.extract()?;
                let value: f64 = v
                    .extract()
                    .map_err(|_| value_err(format!("step(...)[{key:?}]: expected a number")))?;
                let slot = match key.as_str() {
                    "v" => &mut rep.v,
                    "mu" => &mut rep.mu,
                    "sigma" => &mut rep.sigma,
                    "delta" => &mut rep.delta,
                    "r_bar" => &mut rep.r_bar,
                    "sum_v" => &mut rep.sum_v,
                    "sum_u_mu" => &mut rep.sum_u_mu,
                    "sum_u_sigma" => &mut rep.sum_u_sigma,
                    "sum_w" => &mut rep.sum_w,
                    other => {
                        return Err(value_err(format!(
                            "step(...) returned an unknown key {other:?}; accepted: {}",
                            KEYS.join(", ")
                        )));
                    }
                };
                *slot = Some(value);
            }
            Ok(rep)
        };
        call().map_err(|e| self.fail(e))
    }
}

fn config_dict<'py>(py: Python<'py>, c: &CaseConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("algorithm", c.algorithm.name())?;
    d.set_item("sigma_scaling", c.sigma_scaling.name())?;
    d.set_item("setting", c.setting.name())?;
    d.set_item("gamma", c.gamma)?;
    d.set_item("lambda", c.lambda)?;
    d.set_item("alpha_v", c.alpha_v)?;
    d.set_item("alpha_u", c.alpha_u)?;
    d.set_item("alpha_r", c.alpha_r)?;
    d.set_item("alpha_w", c.alpha_w)?;
    d.set_item("n_features", c.n_features)?;
    Ok(d)
}

/// Runs the conformance driver on the agents `factory` builds (module docs)
/// and returns its findings as JSON text: `cases`, `steps`, and per failing
/// case, shrunk, `case_index`, `original_steps`, `steps`, `config`,
/// `first_step`, `fields` (those departing), `non_finite_step`, `trace`
/// (the file written under `out`, when given) and `report` (the text
/// report). An exception raised by `factory` or `step` is raised again.
#[pyfunction]
#[pyo3(signature = (factory, *, cases = 50, steps = 60, seed = 0, out = None, producer = "a Python agent (acrl.conformance)"))]
pub fn conformance(
    py: Python<'_>,
    factory: Bound<'_, PyAny>,
    cases: usize,
    steps: usize,
    seed: u64,
    out: Option<PathBuf>,
    producer: &str,
) -> PyResult<String> {
    if !(1..=100_000).contains(&cases) {
        return Err(value_err(format!(
            "cases: must be 1 to 100000, got {cases}"
        )));
    }
    if !(1..=100_000).contains(&steps) {
        return Err(value_err(format!(
            "steps: must be 1 to 100000, got {steps}"
        )));
    }
    let error = std::cell::RefCell::new(None);
    let found = acrl_crosscheck::conformance::run(
        |c: &CaseConfig| {
            let made = config_dict(py, c).and_then(|d| factory.call1((d,)));
            match made {
                Ok(agent) => Ok(PyAgent {
                    agent,
                    error: &error,
                }),
                Err(e) => {
                    let text = e.to_string();
                    error.borrow_mut().get_or_insert(e);
                    Err(text)
                }
            }
        },
        cases,
        steps,
        seed,
        &Options::default(),
        producer,
    );
    let found = match found {
        Ok(f) => f,
        Err(text) => {
            return Err(error
                .into_inner()
                .unwrap_or_else(|| pyo3::exceptions::PyRuntimeError::new_err(text)));
        }
    };
    if let Some(dir) = &out {
        std::fs::create_dir_all(dir)
            .map_err(|e| PyOSError::new_err(format!("{}: {e}", dir.display())))?;
    }
    let mut departures = Vec::new();
    for d in &found.departures {
        let path = match &out {
            Some(dir) => {
                let p = dir.join(format!("conformance-case-{}.jsonl", d.case_index));
                std::fs::write(&p, &d.trace)
                    .map_err(|e| PyOSError::new_err(format!("{}: {e}", p.display())))?;
                Some(p.display().to_string())
            }
            None => None,
        };
        let fields: Vec<&str> = d
            .report
            .fields
            .iter()
            .filter(|f| !f.holds())
            .map(|f| f.name.as_str())
            .collect();
        let first_step = d
            .report
            .fields
            .iter()
            .filter_map(|f| f.first_failure.as_ref().map(|ff| ff.t))
            .min()
            .or(d.non_finite_step.map(|t| t as u64));
        departures.push(json!({
            "case_index": d.case_index,
            "original_steps": d.original_steps,
            "steps": d.case.steps.len(),
            "config": d.case.config.describe(),
            "first_step": first_step,
            "fields": fields,
            "non_finite_step": d.non_finite_step,
            "trace": path,
            "report": report::render(&d.report),
        }));
    }
    Ok(json!({
        "cases": found.cases,
        "steps": found.steps,
        "departures": departures,
    })
    .to_string())
}
