//! Malformed traces: each is refused with its line number and the reason,
//! never a panic, never a verdict.
//!
//! A table of named cases (`malformed_cases/mod.rs`, shared with
//! `schema.rs`: broken JSON, a missing, mistyped or unknown field, a header
//! that contradicts itself, NaN, indices out of range, a truncated last
//! line, nothing to compare, …), then two properties fuzzed with proptest: the reader survives
//! arbitrary bytes, and a mutated valid trace (bytes flipped, cut, inserted,
//! lines dropped or repeated) gives a report or an error naming a line of
//! the file. A failure of a property prints the input as a Rust byte string
//! literal: paste it into `malformed_cases::cases()` as a regression.

mod malformed_cases;
mod robot_trace;

use acrl_crosscheck::{self, Options, TraceError};
use malformed_cases::{Case, cases, head, replace_on};
use proptest::prelude::*;

fn check(bytes: &[u8]) -> Result<acrl_crosscheck::FileReport, TraceError> {
    acrl_crosscheck::check_reader("t.jsonl", bytes, &Options::default())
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
    for Case {
        name,
        trace,
        line,
        reason,
        ..
    } in cases()
    {
        match check(&trace) {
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
        "\"r\":true,\"_old_r\":",
    );
    let e = check(text.as_bytes()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.jsonl:3: field `r`: expected a number, got true"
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
    .chain([robot_trace::record::<f32>(robot_trace::Recording {
        steps: 5,
        ..robot_trace::Recording::transition("acrl/Robot-f32-v0")
    })
    .into_bytes()])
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
    fn prop_a_valid_header_then_garbage_never_panics(k in 0usize..5, tail in prop::collection::vec(any::<u8>(), 0..1024)) {
        let mut bytes: Vec<u8> = seeds()[k].split_inclusive(|&b| b == b'\n').next().unwrap_or_default().to_vec();
        bytes.extend_from_slice(&tail);
        let out = check(&bytes);
        prop_assert!(sane(&bytes, &out).is_ok(), "{:?}", sane(&bytes, &out));
    }

    /// Valid traces of every kind with up to four edits.
    #[test]
    fn prop_mutated_valid_traces_are_judged_or_refused_by_line(k in 0usize..5, edits in prop::collection::vec(mutation(), 1..5)) {
        let mut bytes = seeds()[k].clone();
        for m in &edits {
            apply(&mut bytes, m);
        }
        let out = check(&bytes);
        prop_assert!(sane(&bytes, &out).is_ok(), "{:?} after {:?}", sane(&bytes, &out), edits);
    }
}
