//! Malformed traces: each is refused with its line number and the reason,
//! never a panic, never a verdict.
//!
//! A table of named cases (broken JSON, a missing or mistyped field, a header
//! that contradicts itself, NaN, indices out of range, a truncated last
//! line, …), then two properties fuzzed with proptest: the reader survives
//! arbitrary bytes, and a mutated valid trace (bytes flipped, cut, inserted,
//! lines dropped or repeated) gives a report or an error naming a line of
//! the file. A failure of a property prints the input as a Rust byte string
//! literal: paste it into `cases()` as a regression.

use std::path::Path;

use acrl_crosscheck::{self, Options, TraceError};
use proptest::prelude::*;

fn vector(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vectors")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The first `n` lines of a golden vector (the header and n − 1 steps).
fn head(name: &str, n: usize) -> String {
    vector(name)
        .lines()
        .take(n)
        .map(|l| format!("{l}\n"))
        .collect()
}

fn check(bytes: &[u8]) -> Result<acrl_crosscheck::FileReport, TraceError> {
    acrl_crosscheck::check_reader("t.jsonl", bytes, &Options::default())
}

/// Replaces the first occurrence of `from` on line `line` (1-based) with `to`.
fn replace_on(text: &str, line: usize, from: &str, to: &str) -> String {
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

/// (name, trace, line, what the reason must contain).
fn cases() -> Vec<(&'static str, String, usize, &'static str)> {
    let agent = head("agent-pendulum-AC-f64.jsonl", 8);
    let agent32 = head("agent-pendulum-AC-S-f32.jsonl", 4);
    let tiles = head("tiles-pendulum-f64.jsonl", 5);
    let env = head("env-mountain-car-f64.jsonl", 5);
    let mut v = vec![
        ("empty file", String::new(), 1, "empty file"),
        (
            "broken JSON",
            replace_on(&agent, 5, "\"a\":", "\"a\""),
            5,
            "invalid JSON",
        ),
        (
            "not an object",
            format!("{agent}[1,2]\n"),
            9,
            "expected a JSON object",
        ),
        (
            "missing step field",
            replace_on(&agent, 3, "\"r\":", "\"reward\":"),
            3,
            "field `r`: missing",
        ),
        (
            "mistyped step field",
            replace_on(&agent, 4, "\"a\":", "\"a\":\"0.5\",\"old_a\":"),
            4,
            "field `a`: expected a number, got \"0.5\"",
        ),
        (
            "mistyped boolean",
            replace_on(&agent, 6, "\"episode_start\":false", "\"episode_start\":0"),
            6,
            "field `episode_start`: expected true or false",
        ),
        (
            "NaN",
            replace_on(&agent, 7, "\"r\":", "\"r\":NaN,\"old_r\":"),
            7,
            "`NaN` is not a JSON number",
        ),
        (
            "Infinity",
            replace_on(&env, 3, "\"a\":", "\"a\":-Infinity,\"old_a\":"),
            3,
            "`-Infinity` is not a JSON number",
        ),
        (
            "index out of range",
            replace_on(&agent, 4, "\"x\":[", "\"x\":[1001,"),
            4,
            "index 1001 out of range (n_features = 1001)",
        ),
        (
            "index repeated",
            replace_on(&agent, 4, "\"x_next\":[", "\"x_next\":[1000,"),
            4,
            "appears twice",
        ),
        (
            "negative index",
            replace_on(&tiles, 3, "\"x\":[", "\"x\":[-1,"),
            3,
            "expected a feature index",
        ),
        (
            "real-valued features",
            replace_on(
                &agent,
                2,
                "\"x\":[",
                "\"x\":{\"idx\":[5],\"val\":[0.5]},\"old_x\":[",
            ),
            2,
            "real-valued features are not supported",
        ),
        (
            "terminal and truncated",
            replace_on(
                &agent,
                3,
                "\"x_next\":[",
                "\"truncated\":true,\"x_next\":null,\"old\":[",
            ),
            3,
            "a step is cut or terminal, not both",
        ),
        (
            "number beyond f32",
            replace_on(&agent32, 3, "\"r\":", "\"r\":1e39,\"old_r\":"),
            3,
            "outside the f32 range",
        ),
        (
            "number beyond f64",
            replace_on(&agent, 3, "\"r\":", "\"r\":1e400,\"old_r\":"),
            3,
            "invalid JSON",
        ),
        (
            "blank line inside",
            replace_on(&agent, 4, "{", "\n{"),
            4,
            "empty line",
        ),
        (
            "truncated last line",
            agent[..agent.len() - 30].to_owned(),
            8,
            "truncated last line",
        ),
        (
            "wrong format",
            replace_on(&agent, 1, "\"acrl-trace\"", "\"acrl-trace2\""),
            1,
            "field `format`: expected \"acrl-trace\"",
        ),
        (
            "unsupported version",
            replace_on(&agent, 1, "\"version\":1", "\"version\":2"),
            1,
            "version 2 is not supported",
        ),
        (
            "unknown kind",
            replace_on(&agent, 1, "\"kind\":\"agent\"", "\"kind\":\"policy\""),
            1,
            "field `kind`",
        ),
        (
            "unknown algorithm",
            replace_on(&agent, 1, "\"algorithm\":\"AC\"", "\"algorithm\":\"PPO\""),
            1,
            "field `algorithm`",
        ),
        (
            "missing header field",
            replace_on(&agent, 1, "\"lambda\":", "\"lambda_\":"),
            1,
            "field `lambda`: missing",
        ),
        (
            "λ out of [0, 1]",
            replace_on(&agent, 1, "\"lambda\":0.75", "\"lambda\":1.5"),
            1,
            "lambda",
        ),
        (
            "too many features",
            replace_on(
                &agent,
                1,
                "\"n_features\":1001",
                "\"n_features\":99999999999",
            ),
            1,
            "field `n_features`: must be in 1..=",
        ),
        (
            "mistyped policy",
            replace_on(&agent, 1, "\"sigma_scale\":1.0", "\"sigma_scale\":\"one\""),
            1,
            "field `policy.sigma_scale`: expected a number",
        ),
        (
            "ranges ≠ resolutions",
            replace_on(
                &tiles,
                1,
                "\"resolution\":[10,10]",
                "\"resolution\":[10,10,10]",
            ),
            1,
            "contradicts itself",
        ),
        (
            "stated n_features ≠ the tiling's",
            replace_on(&tiles, 1, "\"n_features\":1001", "\"n_features\":1000"),
            1,
            "contradicts itself",
        ),
        (
            "empty range",
            replace_on(
                &tiles,
                1,
                "\"ranges\":[[",
                "\"ranges\":[[5,5],[0,1]],\"old\":[[",
            ),
            1,
            "expected lo < hi",
        ),
        (
            "unknown layout",
            replace_on(&tiles, 1, "\"layout\":\"rlpark\"", "\"layout\":\"tiles3\""),
            1,
            "unsupported layout",
        ),
        (
            "obs of the wrong length",
            replace_on(&tiles, 4, "\"obs\":[", "\"obs\":[0.5,"),
            4,
            "but the header has 2 inputs",
        ),
        (
            "env obs of the wrong length",
            replace_on(&env, 2, "\"obs\":[", "\"obs\":[0.5,"),
            2,
            "observation has 3 entries",
        ),
        (
            "unknown env",
            replace_on(&env, 1, "\"env\":\"mountain-car\"", "\"env\":\"acrobot\""),
            1,
            "unsupported environment",
        ),
        (
            "unknown env parameter",
            replace_on(&env, 1, "\"params\":{}", "\"params\":{\"gravity\":9.8}"),
            1,
            "`gravity` is not a parameter",
        ),
    ];
    // A header alone with nothing before: a step line where the header belongs.
    v.push((
        "steps without a header",
        agent.lines().skip(1).map(|l| format!("{l}\n")).collect(),
        1,
        "field `format`: missing",
    ));
    v
}

#[test]
fn every_malformed_case_names_its_line_and_reason() {
    let good = head("agent-pendulum-AC-f64.jsonl", 8);
    assert!(
        check(good.as_bytes())
            .expect("the base case is well formed")
            .holds()
    );
    let mut failures = Vec::new();
    for (name, text, line, reason) in cases() {
        match check(text.as_bytes()) {
            Ok(r) => failures.push(format!("{name}: accepted ({} steps)", r.steps)),
            Err(e) => {
                if e.line != line || !e.reason.contains(reason) || e.file != "t.jsonl" {
                    failures.push(format!(
                        "{name}: expected line {line} and {reason:?}, got {e}"
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn errors_read_file_colon_line_colon_reason() {
    let text = replace_on(
        &head("agent-pendulum-AC-f64.jsonl", 4),
        3,
        "\"r\":",
        "\"r\":true,\"old_r\":",
    );
    let e = check(text.as_bytes()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.jsonl:3: field `r`: expected a number, got true"
    );
    let mut bytes = head("tiles-pendulum-f64.jsonl", 3).into_bytes();
    bytes.extend_from_slice(b"{\"case\":\"\xff\"}\n");
    let e = check(&bytes).unwrap_err();
    assert_eq!(
        (e.line, e.reason.contains("not valid UTF-8")),
        (4, true),
        "{e}"
    );
}

/// Small valid traces of every kind, to mutate.
fn seeds() -> Vec<Vec<u8>> {
    [
        ("agent-pendulum-INAC-S-f64.jsonl", 6),
        ("agent-mountain-car-AC-f32.jsonl", 6),
        ("tiles-3d-f64.jsonl", 6),
        ("env-pendulum-f32.jsonl", 6),
    ]
    .iter()
    .map(|&(name, n)| head(name, n).into_bytes())
    .collect()
}

/// One edit of a byte string.
#[derive(Clone, Debug)]
enum Mutation {
    Flip { at: usize, bit: u8 },
    Set { at: usize, byte: u8 },
    Delete { at: usize, len: usize },
    Insert { at: usize, bytes: Vec<u8> },
    Truncate { at: usize },
    RepeatLine { line: usize },
    DropLine { line: usize },
}

/// Bytes a JSON mutation is most likely to break something with.
const INTERESTING: &[u8] = b"{}[],:\"\\-+.eE0123456789 \n\rtfnNIa\x00\xff";

fn mutation() -> impl Strategy<Value = Mutation> {
    let byte = prop_oneof![prop::sample::select(INTERESTING), any::<u8>()];
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Mutation::Flip { at, bit }),
        (any::<usize>(), byte.clone()).prop_map(|(at, byte)| Mutation::Set { at, byte }),
        (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), prop::collection::vec(byte, 1..12))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        any::<usize>().prop_map(|line| Mutation::RepeatLine { line }),
        any::<usize>().prop_map(|line| Mutation::DropLine { line }),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let n = bytes.len().max(1);
    match m {
        Mutation::Flip { at, bit } => {
            if !bytes.is_empty() {
                bytes[at % n] ^= 1 << bit;
            }
        }
        Mutation::Set { at, byte } => {
            if !bytes.is_empty() {
                bytes[at % n] = *byte;
            }
        }
        Mutation::Delete { at, len } => {
            let at = at % n;
            let end = (at + len).min(bytes.len());
            bytes.drain(at.min(end)..end);
        }
        Mutation::Insert { at, bytes: b } => {
            let at = at % (bytes.len() + 1);
            bytes.splice(at..at, b.iter().copied());
        }
        Mutation::Truncate { at } => bytes.truncate(at % n),
        Mutation::RepeatLine { line } | Mutation::DropLine { line } => {
            let mut lines: Vec<Vec<u8>> = bytes
                .split_inclusive(|&b| b == b'\n')
                .map(<[u8]>::to_vec)
                .collect();
            if lines.is_empty() {
                return;
            }
            let k = line % lines.len();
            if matches!(m, Mutation::RepeatLine { .. }) {
                let l = lines[k].clone();
                lines.insert(k, l);
            } else {
                lines.remove(k);
            }
            *bytes = lines.concat();
        }
    }
}

/// Whether the outcome is one the checker may give for `bytes`: a report,
/// or an error naming a line the file has (line 1 for an empty file).
fn sane(
    bytes: &[u8],
    outcome: &Result<acrl_crosscheck::FileReport, TraceError>,
) -> Result<(), String> {
    let lines = bytes.split_inclusive(|&b| b == b'\n').count().max(1);
    match outcome {
        Ok(r) => {
            // A verdict: rendering it must not panic either.
            let _ = acrl_crosscheck::report::render(r);
            Ok(())
        }
        Err(e) if (1..=lines).contains(&e.line) && !e.reason.is_empty() => Ok(()),
        Err(e) => Err(format!("error outside the file's {lines} lines: {e}")),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    /// Any bytes at all: a report or a line-numbered error, never a panic.
    #[test]
    fn prop_arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        let out = check(&bytes);
        prop_assert!(sane(&bytes, &out).is_ok(), "{:?} on input b{:?}", sane(&bytes, &out), String::from_utf8_lossy(&bytes));
    }

    /// A valid header followed by arbitrary bytes.
    #[test]
    fn prop_a_valid_header_then_garbage_never_panics(k in 0usize..4, tail in prop::collection::vec(any::<u8>(), 0..1024)) {
        let mut bytes: Vec<u8> = seeds()[k].split_inclusive(|&b| b == b'\n').next().unwrap_or_default().to_vec();
        bytes.extend_from_slice(&tail);
        let out = check(&bytes);
        prop_assert!(sane(&bytes, &out).is_ok(), "{:?}", sane(&bytes, &out));
    }

    /// Valid traces of every kind with up to four edits.
    #[test]
    fn prop_mutated_valid_traces_are_judged_or_refused_by_line(k in 0usize..4, edits in prop::collection::vec(mutation(), 1..5)) {
        let mut bytes = seeds()[k].clone();
        for m in &edits {
            apply(&mut bytes, m);
        }
        let out = check(&bytes);
        prop_assert!(sane(&bytes, &out).is_ok(), "{:?} after {:?}", sane(&bytes, &out), edits);
    }
}
