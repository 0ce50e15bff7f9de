//! `docs/acrl-trace.schema.json` (JSON Schema 2020-12) against the reader:
//! every trace the repository ships or writes is valid for both; every
//! malformed case (`malformed_cases/mod.rs`) is refused by the reader and,
//! as that list classifies it, refused by the schema or beyond it (the lines
//! are valid JSON the schema accepts: a semantic check; or the file is not
//! JSON lines at all: the driver cannot parse it); and the schema names
//! exactly what the reader accepts.
//!
//! The schema runs in Python's `jsonschema` through `scripts/validate_trace.py`
//! (one process for all files). Needs a python3 with `jsonschema` ≥ 4.0
//! (Debian's `python3-jsonschema`, which `scripts/test.sh` installs when no
//! python3 has it, and NumPy for the example's traces); `ACRL_PYTHON` names
//! the interpreter. Without them the tests FAIL, unless
//! `ACRL_ALLOW_NO_JSONSCHEMA=1`, which makes them pass with a message
//! (the NumPy example's traces: `ACRL_ALLOW_NO_NUMPY=1`, as in `numpy.rs`).

mod malformed_cases;
mod robot_trace;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use acrl_crosscheck::header::EnvName;
use acrl_crosscheck::{Options, check_path, names};
use malformed_cases::{Case, Schema, cases};
use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn interpreter() -> String {
    std::env::var("ACRL_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// The interpreter, if it has `module` (else: fail, or skip with `allow=1`).
fn python_with(module: &str, import: &str, allow: &str) -> Option<String> {
    let py = interpreter();
    let ok = Command::new(&py)
        .args(["-c", import])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(py);
    }
    let why = format!(
        "`{py} -c \"{import}\"` failed: install {module} (Debian: `apt-get install python3-{module}`; \
         elsewhere `{py} -m pip install {module}`)"
    );
    if std::env::var(allow).as_deref() == Ok("1") {
        eprintln!("not run: {why} ({allow}=1)");
        None
    } else {
        panic!("{why}, or set {allow}=1 to let this test pass without running");
    }
}

fn jsonschema_python() -> Option<String> {
    python_with(
        "jsonschema",
        "from jsonschema import Draft202012Validator",
        "ACRL_ALLOW_NO_JSONSCHEMA",
    )
}

/// What the schema says of one file.
#[derive(Debug)]
struct Verdict {
    /// `valid`, `invalid` or `unparsable`.
    status: String,
    /// (line, path, message) per error; line `None` for the file as a whole.
    errors: Vec<(Option<usize>, String, String)>,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.status)?;
        for (line, path, message) in &self.errors {
            write!(f, "; line {line:?} `{path}`: {message}")?;
        }
        Ok(())
    }
}

/// The schema's verdict on each file, in order.
fn validate(py: &str, files: &[PathBuf]) -> Vec<Verdict> {
    let out = Command::new(py)
        .arg(repo().join("scripts/validate_trace.py"))
        .arg("--json")
        .args(files)
        .output()
        .expect("run scripts/validate_trace.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let verdicts: Vec<Verdict> = stdout
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"));
            Verdict {
                status: v["status"].as_str().expect("status").to_owned(),
                errors: v["errors"]
                    .as_array()
                    .expect("errors")
                    .iter()
                    .map(|e| {
                        (
                            e["line"].as_u64().map(|n| n as usize),
                            e["path"].as_str().unwrap_or("").to_owned(),
                            e["message"].as_str().unwrap_or("").to_owned(),
                        )
                    })
                    .collect(),
            }
        })
        .collect();
    assert_eq!(
        verdicts.len(),
        files.len(),
        "validate_trace.py: {}{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    verdicts
}

/// Every `.jsonl` under `dir`, recursively, sorted.
fn traces_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            traces_under(&p, out);
        } else if p.extension().is_some_and(|x| x == "jsonl") {
            out.push(p);
        }
    }
}

/// Each file accepted by the reader and, with an interpreter, valid for the schema.
fn valid_for_both(py: Option<&str>, files: &[PathBuf]) {
    let mut failures: Vec<String> = files
        .iter()
        .filter_map(|path| check_path(path, &Options::default()).err())
        .map(|e| format!("reader: {e}"))
        .collect();
    if let Some(py) = py {
        for (path, verdict) in files.iter().zip(validate(py, files)) {
            if verdict.status != "valid" {
                failures.push(format!("{}: schema: {verdict}", path.display()));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_shipped_trace_is_valid_for_the_schema_and_the_reader() {
    let mut files = Vec::new();
    traces_under(&repo().join("vectors"), &mut files);
    let vectors = files.len();
    traces_under(&repo().join("proofs-tests/data"), &mut files);
    assert!(vectors >= 34 && files.len() >= vectors + 9, "{files:?}");
    // And the robot's env traces as the reference's own robot writes them.
    let tmp = tempfile::tempdir().expect("tempdir");
    for (name, text) in [
        (
            "robot-f64.jsonl",
            robot_trace::record::<f64>(robot_trace::Recording::transition("robot")),
        ),
        (
            "robot-f32.jsonl",
            robot_trace::record::<f32>(robot_trace::Recording::transition("acrl/Robot-f32-v0")),
        ),
    ] {
        let path = tmp.path().join(name);
        std::fs::write(&path, text).expect("write");
        files.push(path);
    }
    valid_for_both(jsonschema_python().as_deref(), &files);
}

#[test]
fn the_numpy_examples_traces_are_valid_for_the_schema_and_the_reader() {
    let Some(_) = jsonschema_python() else { return };
    let Some(py) = python_with("numpy", "import numpy", "ACRL_ALLOW_NO_NUMPY") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("tempdir");
    let script = repo().join("examples/numpy_ac.py");
    let runs: [(&str, &[&str]); 7] = [
        (
            "ac.jsonl",
            &[
                "--algorithm",
                "AC",
                "--task",
                "pendulum",
                "--steps",
                "300",
                "--reset-period",
                "100",
            ],
        ),
        (
            "a.jsonl",
            &[
                "--algorithm",
                "A",
                "--task",
                "mountain-car",
                "--steps",
                "300",
                "--max-steps",
                "100",
            ],
        ),
        (
            "inac-s.jsonl",
            &[
                "--algorithm",
                "INAC-S",
                "--task",
                "mountain-car",
                "--steps",
                "300",
                "--max-steps",
                "100",
                "--time-limit",
                "terminate",
            ],
        ),
        (
            "f32.jsonl",
            &[
                "--precision",
                "f32",
                "--algorithm",
                "INAC",
                "--task",
                "pendulum",
                "--steps",
                "300",
            ],
        ),
        (
            "env.jsonl",
            &["--kind", "env", "--task", "mountain-car", "--steps", "300"],
        ),
        (
            "env-pendulum.jsonl",
            &["--kind", "env", "--task", "pendulum", "--steps", "300"],
        ),
        (
            "tiles.jsonl",
            &["--kind", "tiles", "--task", "pendulum", "--steps", "300"],
        ),
    ];
    let mut files = Vec::new();
    for (name, args) in runs {
        let out = tmp.path().join(name);
        let o = Command::new(&py)
            .arg(&script)
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("run python");
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        files.push(out);
    }
    valid_for_both(Some(&py), &files);
}

#[test]
fn every_malformed_case_is_refused_by_the_reader_and_classified_against_the_schema() {
    let all = cases();
    let tmp = tempfile::tempdir().expect("tempdir");
    let mut files = Vec::new();
    let mut failures = Vec::new();
    for (k, Case { name, trace, .. }) in all.iter().enumerate() {
        let path = tmp.path().join(format!("{k:02}.jsonl"));
        std::fs::write(&path, trace).expect("write");
        if check_path(&path, &Options::default()).is_ok() {
            failures.push(format!("{name}: accepted by the reader"));
        }
        files.push(path);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let Some(py) = jsonschema_python() else {
        return;
    };
    for (case, verdict) in all.iter().zip(validate(&py, &files)) {
        let expected = match case.schema {
            Schema::Refuses => "invalid",
            Schema::Accepts(_) => "valid",
            Schema::CannotParse(_) => "unparsable",
        };
        if verdict.status != expected {
            failures.push(format!(
                "{}: classified {:?}, but the schema says {verdict}",
                case.name, case.schema
            ));
            continue;
        }
        // Where the schema points at lines, it points at the reader's.
        let lines: BTreeSet<usize> = verdict.errors.iter().filter_map(|e| e.0).collect();
        if case.schema == Schema::Refuses && !lines.is_empty() && !lines.contains(&case.line) {
            failures.push(format!(
                "{}: the reader refuses line {}, the schema lines {lines:?}: {verdict}",
                case.name, case.line
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The property names of the schema's def `name`.
fn properties(schema: &Value, name: &str) -> BTreeSet<String> {
    schema["$defs"][name]["properties"]
        .as_object()
        .unwrap_or_else(|| panic!("no $defs/{name}/properties"))
        .keys()
        .cloned()
        .collect()
}

fn set(names: impl IntoIterator<Item = &'static str>) -> BTreeSet<String> {
    names.into_iter().map(str::to_owned).collect()
}

#[test]
fn the_schema_names_what_the_reader_accepts() {
    // Runs without Python: the schema's vocabulary is the reader's
    // (`acrl_crosscheck::names`), def by def, and its env names the header's.
    let path = repo().join("docs/acrl-trace.schema.json");
    let schema: Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("schema"))
        .expect("the schema is JSON");
    assert_eq!(
        schema["$schema"],
        "https://json-schema.org/draft/2020-12/schema"
    );
    for (def, names) in [
        ("agent_header", &names::AGENT_HEADER),
        ("env_header", &names::ENV_HEADER),
        ("tiles_header", &names::TILES_HEADER),
        ("agent_step", &names::AGENT_STEP),
        ("pendulum_step", &names::PENDULUM_STEP),
        ("mountain_car_step", &names::MOUNTAIN_CAR_STEP),
        ("robot_step", &names::ROBOT_STEP),
        ("tiles_step", &names::TILES_STEP),
    ] {
        assert_eq!(
            properties(&schema, def),
            set(names.accepted()),
            "$defs/{def}"
        );
        assert_eq!(
            schema["$defs"][def]["additionalProperties"], false,
            "$defs/{def} must refuse unknown names"
        );
    }
    let agent = &schema["$defs"]["agent_header"]["properties"];
    for (key, names) in [("policy", &names::POLICY), ("initial", &names::INITIAL)] {
        let got: BTreeSet<String> = agent[key]["properties"]
            .as_object()
            .expect("properties")
            .keys()
            .cloned()
            .collect();
        assert_eq!(got, set(names.accepted()), "{key}");
    }
    let sparse: BTreeSet<String> = schema["$defs"]["features"]["oneOf"][1]["properties"]
        .as_object()
        .expect("sparse features")
        .keys()
        .cloned()
        .collect();
    assert_eq!(sparse, set(names::SPARSE.accepted()));
    let envs: BTreeSet<String> = schema["$defs"]["env_header"]["properties"]["env"]["enum"]
        .as_array()
        .expect("env enum")
        .iter()
        .map(|v| v.as_str().expect("a name").to_owned())
        .collect();
    assert_eq!(envs, set(EnvName::NAMES.map(|(n, _, _)| n)));
    // The reported values an agent trace needs one of are the compared ones.
    let reported: BTreeSet<String> = schema["$defs"]["reports_a_value"]["anyOf"]
        .as_array()
        .expect("anyOf")
        .iter()
        .map(|r| r["required"][0].as_str().expect("a name").to_owned())
        .collect();
    assert_eq!(reported, set(acrl_crosscheck::replay_agent::FIELDS));
}
