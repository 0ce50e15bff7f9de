//! `acrl._acrl.TraceWriter` and `crosscheck`: acrl-trace written from a
//! user's own loop, each line checked by the reader `acrl crosscheck` uses
//! before it is written, and traces replayed through the reference.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::PathBuf;

use acrl_crosscheck::header::{self, Body, Header, Precision};
use acrl_crosscheck::reader::{Fields, TraceError};
use acrl_crosscheck::{
    Envelope, Options, check_path, names, replay_agent, replay_env, replay_tiles,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{Map, Value};

use crate::convert::to_json;
use crate::{TraceFormatError, guard, value_err};

fn trace_err(e: TraceError) -> PyErr {
    TraceFormatError::new_err(e.to_string())
}

/// Writes an acrl-trace (`docs/trace-format.md`) from your own loop: the
/// header from the keyword arguments, then one line per call of
/// `step`. Every line is checked by the same reader `acrl
/// crosscheck` uses before it is written, so a mistake raises
/// `TraceFormatError` at the step that makes it (`FILE:LINE: field `x`:
/// …`), and a file it writes is never malformed.
///
/// `kind`: `"agent"`, `"env"` or `"tiles"`; `precision`: your arithmetic
/// (`"f64"` or `"f32"`); `producer`: free text naming your implementation.
/// The other keyword arguments are the kind's header fields, with the
/// format's names (`algorithm`, `setting`, `gamma`, `lambda_` or `lambda`
/// through `**{"lambda": …}`, `alpha_v`, …, `n_features`; `env`; `tilings`,
/// `resolution`, `ranges`, `bias`, `layout`); `env` may be a Gymnasium id
/// (`"acrl/Pendulum-v0"`), and the robot's header needs
/// `params={"cycle_ms": …, "contact": …}`. An unknown keyword is refused
/// (the message lists the accepted ones); your own fields begin with `_`.
/// `format` and `version` are filled in. Use it as a context manager, or
/// call `close()`.
#[pyclass(module = "acrl._acrl")]
pub struct TraceWriter {
    path: PathBuf,
    name: String,
    out: Option<BufWriter<File>>,
    header: Header,
    /// Lines written, the header included.
    lines: usize,
    /// Step lines written.
    steps: u64,
}

impl TraceWriter {
    fn check_step(&self, map: &Map<String, Value>) -> Result<(), TraceError> {
        let f = Fields::new(map, &self.name, self.lines + 1);
        // The names `acrl crosscheck` accepts on a step line: a misspelt
        // keyword (`rbar=`) is refused, not written and never compared.
        names::step(&self.header.body).check(&f)?;
        let f64p = self.header.precision == Precision::F64;
        match &self.header.body {
            Body::Agent(h) => {
                let (mut x, mut x_next) = (Vec::new(), Vec::new());
                let mut reported = [None; replay_agent::FIELDS.len()];
                if f64p {
                    replay_agent::read_step::<f64>(
                        &f,
                        h.n_features,
                        self.steps,
                        &mut x,
                        &mut x_next,
                        &mut reported,
                    )
                    .map(drop)
                } else {
                    replay_agent::read_step::<f32>(
                        &f,
                        h.n_features,
                        self.steps,
                        &mut x,
                        &mut x_next,
                        &mut reported,
                    )
                    .map(drop)
                }
            }
            Body::Env(h) => {
                let (mut o, mut n) = (Vec::new(), Vec::new());
                if f64p {
                    let (mut or, mut nr) = (Vec::<f64>::new(), Vec::<f64>::new());
                    replay_env::read_step(h, &f, (&mut o, &mut or), (&mut n, &mut nr)).map(drop)
                } else {
                    let (mut or, mut nr) = (Vec::<f32>::new(), Vec::<f32>::new());
                    replay_env::read_step(h, &f, (&mut o, &mut or), (&mut n, &mut nr)).map(drop)
                }
            }
            Body::Tiles(h) => {
                let (mut o, mut x) = (Vec::new(), Vec::new());
                if f64p {
                    replay_tiles::read_step(h, &f, &mut o, &mut Vec::<f64>::new(), &mut x)
                } else {
                    replay_tiles::read_step(h, &f, &mut o, &mut Vec::<f32>::new(), &mut x)
                }
            }
        }
    }

    fn write_line(&mut self, map: Map<String, Value>) -> PyResult<()> {
        let out = self
            .out
            .as_mut()
            .ok_or_else(|| PyValueError::new_err(format!("{}: the writer is closed", self.name)))?;
        let mut text = Value::Object(map).to_string();
        text.push('\n');
        out.write_all(text.as_bytes()).map_err(|e| {
            PyOSError::new_err(format!("cannot write `{}`: {e}", self.path.display()))
        })?;
        self.lines += 1;
        Ok(())
    }
}

/// Header keys whose Python spelling differs from the format's.
fn header_key(k: &str) -> &str {
    match k {
        "lambda_" => "lambda",
        other => other,
    }
}

#[pymethods]
impl TraceWriter {
    /// Opens `path` (created or truncated) and writes the header; see the class.
    #[new]
    #[pyo3(signature = (path, kind, *, precision = "f64", producer = None, **fields))]
    fn new(
        path: PathBuf,
        kind: &str,
        precision: &str,
        producer: Option<&str>,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let name = path.display().to_string();
        let mut map = Map::new();
        map.insert("format".into(), "acrl-trace".into());
        map.insert("version".into(), 1.into());
        map.insert("kind".into(), kind.into());
        let producer = producer
            .map(str::to_owned)
            .unwrap_or_else(|| format!("acrl Python TraceWriter {}", env!("CARGO_PKG_VERSION")));
        map.insert("producer".into(), producer.into());
        map.insert("precision".into(), precision.into());
        if let Some(fields) = fields {
            for (k, v) in fields.iter() {
                let k: String = k.extract()?;
                let key = header_key(&k).to_owned();
                let value = to_json(&v, &format!("{name}:1: field `{key}`"))?;
                map.insert(key, value);
            }
        }
        guard(|| {
            let header = header::parse(&map, &name).map_err(trace_err)?;
            if let Body::Agent(a) = &header.body {
                let checked = match header.precision {
                    Precision::F64 => a.config::<f64>().map(drop),
                    Precision::F32 => a.config::<f32>().map(drop),
                };
                checked.map_err(|e| {
                    TraceFormatError::new_err(format!(
                        "{name}:1: {e} (in {})",
                        header.precision.name()
                    ))
                })?;
            }
            if let Body::Tiles(t) = &header.body {
                let coder = match header.precision {
                    Precision::F64 => t.coder::<f64>().map(drop),
                    Precision::F32 => t.coder::<f32>().map(drop),
                };
                coder.map_err(|e| TraceFormatError::new_err(format!("{name}:1: {e}")))?;
            }
            let file = File::create(&path)
                .map_err(|e| PyOSError::new_err(format!("cannot create `{name}`: {e}")))?;
            let mut w = Self {
                path: path.clone(),
                name: name.clone(),
                out: Some(BufWriter::new(file)),
                header,
                lines: 0,
                steps: 0,
            };
            w.write_line(map)?;
            Ok(w)
        })
    }

    /// Writes one step. Agent steps: `episode_start`, `x`, `a`, `r`,
    /// `x_next` (None where s′ is terminal), optional `truncated` and the
    /// reported values (`v`, `mu`, `sigma`, `delta`, `r_bar`, `sum_v`,
    /// `sum_u_mu`, `sum_u_sigma`, `sum_w`); `t` is filled in (0, 1, …)
    /// unless given. Env steps: `obs`, `a`, `r`, `obs_next`, `terminal`
    /// (the robot's also `state`, `noise`, `state_next`, optional
    /// `contact`). Tiles steps: `obs`, `x`. NumPy arrays and scalars are
    /// accepted. Raises `TraceFormatError` (nothing written) for a line `acrl
    /// crosscheck` would refuse, an unknown keyword included (`rbar=` for
    /// `r_bar=`: the message lists the accepted names; your own fields
    /// begin with `_`).
    #[pyo3(signature = (**fields))]
    fn step(&mut self, fields: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let line = self.lines + 1;
        let mut map = Map::new();
        if matches!(self.header.body, Body::Agent(_)) {
            map.insert("t".into(), self.steps.into());
        }
        if let Some(fields) = fields {
            for (k, v) in fields.iter() {
                let k: String = k.extract()?;
                let value = to_json(&v, &format!("{}:{line}: field `{k}`", self.name))?;
                map.insert(k, value);
            }
        }
        guard(|| self.check_step(&map).map_err(trace_err))?;
        self.write_line(map)?;
        self.steps += 1;
        Ok(())
    }

    /// Step lines written so far.
    #[getter]
    fn steps(&self) -> u64 {
        self.steps
    }

    /// The file's path.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Flushes and closes the file (again: nothing happens).
    fn close(&mut self) -> PyResult<()> {
        if let Some(mut out) = self.out.take() {
            out.flush().map_err(|e| {
                PyOSError::new_err(format!("cannot write `{}`: {e}", self.path.display()))
            })?;
        }
        Ok(())
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.close()?;
        Ok(false)
    }
}

/// The step line `line` of the file at `path`, parsed (the inputs of a
/// failing step, for the report), or `None` if it cannot be read.
fn line_at(path: &std::path::Path, line: usize) -> Option<Value> {
    let file = File::open(path).ok()?;
    let text = BufReader::new(file)
        .lines()
        .nth(line.checked_sub(1)?)?
        .ok()?;
    serde_json::from_str(&text).ok()
}

/// Replays the trace at `path` through the reference, as `acrl crosscheck
/// --json` does, and returns its report as JSON text with, per field's first
/// failure, the failing step's line as recorded (`inputs`), and `status`
/// (0: every field holds; 1: a mismatch). Agent traces are judged against
/// the envelope of `replays` randomised-rounding replays (seed
/// `envelope_seed`), or with `fixed` (implied by `rtol`/`atol`) by the fixed
/// tolerance, as the command's flags. A malformed file raises
/// `TraceFormatError` with the command's message; an unreadable one `OSError`.
#[pyfunction]
#[pyo3(signature = (path, *, fixed = false, rtol = None, atol = None, replays = Envelope::default().replays, envelope_seed = Envelope::default().seed))]
pub fn crosscheck(
    py: Python<'_>,
    path: PathBuf,
    fixed: bool,
    rtol: Option<f64>,
    atol: Option<f64>,
    replays: usize,
    envelope_seed: u64,
) -> PyResult<String> {
    for (name, v) in [("rtol", rtol), ("atol", atol)] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(value_err(format!(
                "{name}: must be finite and ≥ 0, got {v}"
            )));
        }
    }
    if !(1..=256).contains(&replays) {
        return Err(value_err(format!(
            "replays: must be 1 to 256, got {replays}"
        )));
    }
    let opts = Options {
        fixed,
        rtol,
        atol,
        envelope: Envelope {
            replays,
            seed: envelope_seed,
            ..Envelope::default()
        },
    };
    if path.is_dir() {
        return Err(pyo3::exceptions::PyIsADirectoryError::new_err(format!(
            "{}: is a directory, not an acrl-trace file",
            path.display()
        )));
    }
    let result = py.detach(|| std::panic::catch_unwind(|| check_path(&path, &opts)));
    let report = match result {
        Ok(Ok(r)) => r,
        Ok(Err(e)) if e.line == 0 && e.reason.starts_with("cannot open") => {
            return Err(PyOSError::new_err(e.to_string()));
        }
        Ok(Err(e)) => return Err(trace_err(e)),
        Err(_) => {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "internal error in acrl's crosscheck (please report it)",
            ));
        }
    };
    let holds = report.holds();
    let mut v = serde_json::to_value(&report)
        .map_err(|e| value_err(format!("cannot serialise the report: {e}")))?;
    if let Some(o) = v.as_object_mut() {
        o.insert("holds".into(), holds.into());
        o.insert("status".into(), u8::from(!holds).into());
        if let Some(Value::Array(fields)) = o.get_mut("fields") {
            for f in fields {
                if let Some(first) = f.get_mut("first_failure")
                    && let Some(line) = first.get("line").and_then(Value::as_u64)
                    && let Some(obj) = first.as_object_mut()
                {
                    obj.insert(
                        "inputs".into(),
                        line_at(&path, line as usize).unwrap_or(Value::Null),
                    );
                }
            }
        }
    }
    Ok(v.to_string())
}
