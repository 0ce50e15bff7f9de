//! The malformed traces, one list for two tests: `malformed.rs` requires the
//! reader to refuse each with its line and reason, `schema.rs` requires
//! `docs/acrl-trace.schema.json` to refuse those it can express and states,
//! case by case, why the others are beyond it. A new case needs both
//! answers; moving a case from one class to the other is an edit here.
//!
//! Each case is a small edit of a golden vector (or of a robot trace of the
//! reference's own robot), so the rest of the file is valid.

// Each test binary uses part of this module.
#![allow(dead_code)]

use std::path::Path;

use crate::robot_trace::{self, Recording};

/// What the JSON Schema makes of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Schema {
    /// The schema refuses it.
    Refuses,
    /// Beyond the schema: the lines are JSON and the schema accepts them;
    /// the reason is a semantic check (`docs/trace-format.md`, "What the
    /// schema cannot say").
    Accepts(&'static str),
    /// Beyond the schema: the file is not a sequence of JSON objects, one
    /// per line, so there is nothing to validate (the driver says so).
    CannotParse(&'static str),
}

/// One malformed trace and what is said about it.
pub struct Case {
    /// Its name in failure messages.
    pub name: &'static str,
    /// The file's bytes.
    pub trace: Vec<u8>,
    /// The line the reader's error names.
    pub line: usize,
    /// What the reader's reason contains.
    pub reason: &'static str,
    /// The schema's verdict.
    pub schema: Schema,
}

/// A golden vector's text.
pub fn vector(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vectors")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The first `n` lines of a golden vector (the header and n − 1 steps).
pub fn head(name: &str, n: usize) -> String {
    first_lines(&vector(name), n)
}

fn first_lines(text: &str, n: usize) -> String {
    text.lines().take(n).map(|l| format!("{l}\n")).collect()
}

/// Replaces the first occurrence of `from` on line `line` (1-based) with `to`.
pub fn replace_on(text: &str, line: usize, from: &str, to: &str) -> String {
    let mut out = String::new();
    for (k, l) in text.lines().enumerate() {
        if k + 1 == line {
            assert!(l.contains(from), "line {line} has no {from:?}: {l}");
            out.push_str(&l.replacen(from, to, 1));
        } else {
            out.push_str(l);
        }
        out.push('\n');
    }
    out
}

/// `text` with `keys` removed from every step line.
fn without(text: &str, keys: &[&str]) -> String {
    let mut out = String::new();
    for (k, l) in text.lines().enumerate() {
        let mut v: serde_json::Value = serde_json::from_str(l).expect("json");
        if k > 0 {
            let o = v.as_object_mut().expect("an object");
            o.retain(|key, _| !keys.contains(&key.as_str()));
        }
        out.push_str(&v.to_string());
        out.push('\n');
    }
    out
}

fn case(
    name: &'static str,
    trace: impl Into<Vec<u8>>,
    line: usize,
    reason: &'static str,
    schema: Schema,
) -> Case {
    Case {
        name,
        trace: trace.into(),
        line,
        reason,
        schema,
    }
}

use Schema::{Accepts, CannotParse, Refuses};

/// Every malformed case.
pub fn cases() -> Vec<Case> {
    let agent = head("agent-pendulum-AC-f64.jsonl", 8);
    let agent32 = head("agent-pendulum-AC-S-f32.jsonl", 4);
    let tiles = head("tiles-pendulum-f64.jsonl", 5);
    let env = head("env-mountain-car-f64.jsonl", 5);
    let pendulum = head("env-pendulum-f64.jsonl", 4);
    let robot = first_lines(
        &robot_trace::record::<f64>(Recording::transition("robot")),
        6,
    );
    let mut invalid_utf8 = head("tiles-pendulum-f64.jsonl", 3).into_bytes();
    invalid_utf8.extend_from_slice(b"{\"case\":\"\xff\"}\n");
    vec![
        // The file and its lines.
        case("empty file", "", 1, "empty file", Refuses),
        case(
            "broken JSON",
            replace_on(&agent, 5, "\"a\":", "\"a\""),
            5,
            "invalid JSON",
            CannotParse("JSON syntax"),
        ),
        case(
            "not an object",
            format!("{agent}[1,2]\n"),
            9,
            "expected a JSON object",
            Refuses,
        ),
        case(
            "NaN",
            replace_on(&agent, 7, "\"r\":", "\"r\":NaN,\"_old_r\":"),
            7,
            "`NaN` is not a JSON number",
            CannotParse("NaN is not JSON"),
        ),
        case(
            "Infinity",
            replace_on(&env, 3, "\"a\":", "\"a\":-Infinity,\"_old_a\":"),
            3,
            "`-Infinity` is not a JSON number",
            CannotParse("Infinity is not JSON"),
        ),
        case(
            "number beyond f64",
            replace_on(&agent, 3, "\"r\":", "\"r\":1e400,\"_old_r\":"),
            3,
            "invalid JSON",
            CannotParse(
                "1e400 is JSON, but no finite double: the schema sees mathematical numbers, \
                 the reader IEEE doubles, and the driver refuses it when parsing, as the reader does",
            ),
        ),
        case(
            "blank line inside",
            replace_on(&agent, 4, "{", "\n{"),
            4,
            "empty line",
            CannotParse("JSON Lines' line structure: the schema sees parsed lines"),
        ),
        case(
            "truncated last line",
            agent[..agent.len() - 30].to_owned(),
            8,
            "truncated last line",
            CannotParse("an incomplete last line is not JSON"),
        ),
        case(
            "invalid UTF-8",
            invalid_utf8,
            4,
            "not valid UTF-8",
            CannotParse("the file's encoding: the schema sees decoded text"),
        ),
        case(
            "steps without a header",
            agent
                .lines()
                .skip(1)
                .map(|l| format!("{l}\n"))
                .collect::<String>(),
            1,
            "field `format`: missing",
            Refuses,
        ),
        // Step lines.
        case(
            "missing step field",
            replace_on(&agent, 3, "\"r\":", "\"_r\":"),
            3,
            "field `r`: missing",
            Refuses,
        ),
        case(
            "mistyped step field",
            replace_on(&agent, 4, "\"a\":", "\"a\":\"0.5\",\"_old_a\":"),
            4,
            "field `a`: expected a number, got \"0.5\"",
            Refuses,
        ),
        case(
            "mistyped boolean",
            replace_on(&agent, 6, "\"episode_start\":false", "\"episode_start\":0"),
            6,
            "field `episode_start`: expected true or false",
            Refuses,
        ),
        case(
            "null reported value",
            replace_on(&agent, 2, "\"v\":0.0", "\"v\":null"),
            2,
            "field `v`: expected a number, got null",
            Refuses,
        ),
        case(
            "unknown step field",
            replace_on(&agent, 3, "\"r_bar\":", "\"rbar\":"),
            3,
            "field `rbar`: unknown field; accepted: t, episode_start, x, a, r, x_next",
            Refuses,
        ),
        case(
            "unknown env step field",
            replace_on(&env, 2, "\"terminal\":", "\"done\":"),
            2,
            "field `done`: unknown field; accepted: obs, a, r, obs_next, terminal",
            Refuses,
        ),
        case(
            "unknown key of sparse features",
            replace_on(
                &agent,
                2,
                "\"x\":[",
                "\"x\":{\"idx\":[5],\"val\":[1],\"weight\":[1]},\"_old_x\":[",
            ),
            2,
            "field `x.weight`: unknown field; accepted: idx, val",
            Refuses,
        ),
        case(
            "extension of the wrong type",
            replace_on(&tiles, 2, "\"case\":\"", "\"case\":7,\"_old\":\""),
            2,
            "field `case`: expected a string, got 7 (an extension",
            Refuses,
        ),
        case(
            "index out of range",
            replace_on(&agent, 4, "\"x\":[", "\"x\":[1001,"),
            4,
            "index 1001 out of range (n_features = 1001)",
            Accepts("the bound, n_features, is a value in the header"),
        ),
        case(
            "index repeated",
            replace_on(&agent, 4, "\"x_next\":[", "\"x_next\":[1000,"),
            4,
            "appears twice",
            Refuses,
        ),
        case(
            "negative index",
            replace_on(&tiles, 3, "\"x\":[", "\"x\":[-1,"),
            3,
            "expected a feature index",
            Refuses,
        ),
        case(
            "real-valued features",
            replace_on(
                &agent,
                2,
                "\"x\":[",
                "\"x\":{\"idx\":[5],\"val\":[0.5]},\"_old_x\":[",
            ),
            2,
            "real-valued features are not supported",
            Refuses,
        ),
        case(
            "terminal and truncated",
            replace_on(
                &agent,
                3,
                "\"x_next\":[",
                "\"truncated\":true,\"x_next\":null,\"_old\":[",
            ),
            3,
            "a step is cut or terminal, not both",
            Refuses,
        ),
        case(
            "number beyond f32",
            replace_on(&agent32, 3, "\"r\":", "\"r\":1e39,\"_old_r\":"),
            3,
            "outside the f32 range",
            Accepts("the range is the header's precision's (f32: about ±3.4e38)"),
        ),
        case(
            "obs of the wrong length",
            replace_on(&tiles, 4, "\"obs\":[", "\"obs\":[0.5,"),
            4,
            "but the header has 2 inputs",
            Accepts("the length is the header's number of `ranges`"),
        ),
        case(
            "env obs of the wrong length",
            replace_on(&env, 2, "\"obs\":[", "\"obs\":[0.5,"),
            2,
            "observation has 3 entries",
            Refuses,
        ),
        // Nothing to compare.
        case(
            "a header and no steps",
            head("agent-pendulum-AC-f64.jsonl", 1),
            1,
            "no steps after the header: nothing to compare",
            Refuses,
        ),
        case(
            "steps that report nothing",
            without(
                &head("agent-pendulum-AC-f64.jsonl", 4),
                &[
                    "v",
                    "mu",
                    "sigma",
                    "delta",
                    "r_bar",
                    "sum_v",
                    "sum_u_mu",
                    "sum_u_sigma",
                    "sum_w",
                    "sum_w_mu",
                    "sum_w_sigma",
                ],
            ),
            2,
            "none of the 3 steps reports a value to compare",
            Refuses,
        ),
        // Headers.
        case(
            "wrong format",
            replace_on(&agent, 1, "\"acrl-trace\"", "\"acrl-trace2\""),
            1,
            "field `format`: expected \"acrl-trace\"",
            Refuses,
        ),
        case(
            "unsupported version",
            replace_on(&agent, 1, "\"version\":1", "\"version\":2"),
            1,
            "version 2 is not supported",
            Refuses,
        ),
        case(
            "unknown kind",
            replace_on(&agent, 1, "\"kind\":\"agent\"", "\"kind\":\"policy\""),
            1,
            "field `kind`",
            Refuses,
        ),
        case(
            "unknown algorithm",
            replace_on(&agent, 1, "\"algorithm\":\"AC\"", "\"algorithm\":\"PPO\""),
            1,
            "field `algorithm`",
            Refuses,
        ),
        case(
            "missing header field",
            replace_on(&agent, 1, "\"lambda\":", "\"_lambda\":"),
            1,
            "field `lambda`: missing",
            Refuses,
        ),
        case(
            "unknown header field",
            replace_on(&agent, 1, "\"lambda\":", "\"lambda_\":"),
            1,
            "field `lambda_`: unknown field; accepted: format, version, kind, producer, precision, algorithm",
            Refuses,
        ),
        case(
            "unknown policy field",
            replace_on(&agent, 1, "\"sigma_min\":", "\"sigma_minimum\":"),
            1,
            "field `policy.sigma_minimum`: unknown field; accepted: mean_offset, sigma_scale, sigma_epsilon, sigma_min",
            Refuses,
        ),
        case(
            "λ out of [0, 1]",
            replace_on(&agent, 1, "\"lambda\":0.75", "\"lambda\":1.5"),
            1,
            "lambda",
            Refuses,
        ),
        case(
            "too many features",
            replace_on(
                &agent,
                1,
                "\"n_features\":1001",
                "\"n_features\":99999999999",
            ),
            1,
            "field `n_features`: must be in 1..=",
            Refuses,
        ),
        case(
            "mistyped policy",
            replace_on(&agent, 1, "\"sigma_scale\":1.0", "\"sigma_scale\":\"one\""),
            1,
            "field `policy.sigma_scale`: expected a number",
            Refuses,
        ),
        case(
            "ranges ≠ resolutions",
            replace_on(
                &tiles,
                1,
                "\"resolution\":[10,10]",
                "\"resolution\":[10,10,10]",
            ),
            1,
            "contradicts itself",
            Accepts("two arrays of the same length"),
        ),
        case(
            "stated n_features ≠ the tiling's",
            replace_on(&tiles, 1, "\"n_features\":1001", "\"n_features\":1000"),
            1,
            "contradicts itself",
            Accepts("n_features = tilings × resolution^inputs + bias is arithmetic"),
        ),
        case(
            "empty range",
            replace_on(
                &tiles,
                1,
                "\"ranges\":[[",
                "\"ranges\":[[5,5],[0,1]],\"_old\":[[",
            ),
            1,
            "expected lo < hi",
            Accepts("lo < hi compares two values"),
        ),
        case(
            "unknown layout",
            replace_on(&tiles, 1, "\"layout\":\"rlpark\"", "\"layout\":\"tiles3\""),
            1,
            "unsupported layout",
            Refuses,
        ),
        case(
            "unknown env",
            replace_on(&env, 1, "\"env\":\"mountain-car\"", "\"env\":\"acrobot\""),
            1,
            "unsupported environment \"acrobot\"; accepted: \"pendulum\", \"mountain-car\", \"robot\", \"acrl/Pendulum-v0\"",
            Refuses,
        ),
        case(
            "Gymnasium's Pendulum-v1",
            replace_on(
                &pendulum,
                1,
                "\"env\":\"pendulum\"",
                "\"env\":\"Pendulum-v1\"",
            ),
            1,
            "Gymnasium's own \"Pendulum-v1\" is a different pendulum",
            Refuses,
        ),
        case(
            "an f32 Gymnasium id in an f64 trace",
            replace_on(
                &env,
                1,
                "\"env\":\"mountain-car\"",
                "\"env\":\"acrl/MountainCar-f32-v0\"",
            ),
            1,
            "is the f32 mountain-car, but `precision` is \"f64\"",
            Refuses,
        ),
        case(
            "unknown env parameter",
            replace_on(&env, 1, "\"params\":{}", "\"params\":{\"gravity\":9.8}"),
            1,
            "`gravity` is not a parameter",
            Refuses,
        ),
        // The robot.
        case(
            "robot without its cycle",
            replace_on(&robot, 1, "\"cycle_ms\":10,", ""),
            1,
            "field `params.cycle_ms`: missing",
            Refuses,
        ),
        case(
            "robot cycle out of range",
            replace_on(&robot, 1, "\"cycle_ms\":10", "\"cycle_ms\":0"),
            1,
            "field `params.cycle_ms`: must be in 1..=1000",
            Refuses,
        ),
        case(
            "robot obs of the wrong length",
            replace_on(&robot, 2, "\"obs\":[", "\"obs\":[0.5,"),
            2,
            "robot: observation has 16 entries, expected 15",
            Refuses,
        ),
        case(
            "robot state of the wrong length",
            replace_on(&robot, 3, "\"state\":[", "\"state\":[0.5,"),
            3,
            "field `state`: 4 entries, expected 3",
            Refuses,
        ),
        case(
            "robot encoder phase outside [0, 1]",
            replace_on(
                &robot,
                2,
                "\"state\":[0.0,0.0,0.0]",
                "\"state\":[0.0,0.0,1.5]",
            ),
            2,
            "the encoder phase, must be in [0, 1]",
            Refuses,
        ),
        case(
            "robot step without its noise draw",
            replace_on(&robot, 4, "\"noise\":", "\"_noise\":"),
            4,
            "field `noise`: missing",
            Refuses,
        ),
        case(
            "a robot field in a pendulum trace",
            replace_on(&pendulum, 2, "\"a\":", "\"noise\":0.5,\"a\":"),
            2,
            "field `noise`: unknown field",
            Refuses,
        ),
    ]
}
