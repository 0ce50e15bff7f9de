//! A checker is only as good as the departures it finds: golden traces with
//! one value deliberately altered must be reported at exactly that step, in
//! exactly that field, and nowhere else (the replay injects the recorded
//! inputs, so one wrong output does not spread).

use std::path::Path;

use acrl_crosscheck::{self, FileReport, Options};
use serde_json::Value;

fn vector(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vectors")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `text` with line `line` (1-based) passed through `edit`.
fn edit_line(
    text: &str,
    line: usize,
    edit: impl FnOnce(&mut serde_json::Map<String, Value>),
) -> String {
    let mut out = String::new();
    let mut edit = Some(edit);
    for (k, l) in text.lines().enumerate() {
        if let Some(edit) = edit.take_if(|_| k + 1 == line) {
            let mut v: Value = serde_json::from_str(l).expect("json");
            edit(v.as_object_mut().expect("object"));
            out.push_str(&serde_json::to_string(&v).expect("json"));
        } else {
            out.push_str(l);
        }
        out.push('\n');
    }
    out
}

fn check(text: &str) -> FileReport {
    acrl_crosscheck::check_reader("t.jsonl", text.as_bytes(), &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The only failing field is `field`, once, at step `t` / line `line`.
fn assert_only_failure(r: &FileReport, field: &str, t: u64, line: usize) {
    let text = acrl_crosscheck::report::render(r);
    assert!(!r.holds(), "{text}");
    for f in &r.fields {
        if f.name == field {
            let first = f
                .first_failure
                .as_ref()
                .unwrap_or_else(|| panic!("`{field}` holds:\n{text}"));
            assert_eq!((first.t, first.line, f.failures), (t, line, 1), "{text}");
            // The neighbours: two steps either side, where they exist.
            let ts: Vec<u64> = first.rows.iter().map(|row| row.t).collect();
            let want: Vec<u64> = (t.saturating_sub(2)..=(t + 2).min(r.steps - 1)).collect();
            assert_eq!(ts, want, "{text}");
        } else {
            assert!(f.holds(), "`{}` fails too:\n{text}", f.name);
        }
    }
}

#[test]
fn an_altered_delta_is_reported_at_exactly_that_step() {
    for name in [
        "agent-pendulum-AC-f64.jsonl",
        "agent-mountain-car-INAC-S-f64.jsonl",
        "agent-pendulum-AC-S-f32.jsonl",
    ] {
        let good = vector(name);
        let steps = good.lines().count() - 1;
        for t in [0, 7, steps - 1] {
            let line = t + 2;
            // A relative change of 1e-6 (f64) / 1e-3 (f32): far below what a
            // plot shows, far above the tolerance.
            let factor = if name.ends_with("f32.jsonl") {
                1.0 + 1e-3
            } else {
                1.0 + 1e-6
            };
            let bad = edit_line(&good, line, |m| {
                let d = m["delta"].as_f64().expect("delta");
                let d = if d == 0.0 { 1e-3 } else { d * factor };
                m.insert("delta".into(), d.into());
            });
            let r = check(&bad);
            assert_only_failure(&r, "delta", t as u64, line);
        }
    }
}

#[test]
fn a_wrong_tile_index_is_reported_at_exactly_that_observation() {
    for name in [
        "tiles-pendulum-f64.jsonl",
        "tiles-mountain-car-f32.jsonl",
        "tiles-3d-f64.jsonl",
    ] {
        let good = vector(name);
        let steps = good.lines().count() - 1;
        for obs in [0, steps / 2, steps - 1] {
            let line = obs + 2;
            let bad = edit_line(&good, line, |m| {
                let x = m["x"].as_array_mut().expect("x");
                // The first tiling's tile, moved to its neighbour (in range, not
                // repeated: only the comparison can catch it).
                let i = x[0].as_u64().expect("index");
                x[0] = (if i == 0 { 1 } else { i - 1 }).into();
            });
            let r = check(&bad);
            assert_only_failure(&r, "x", obs as u64, line);
        }
    }
}

#[test]
fn an_altered_env_step_is_reported_there_and_only_there() {
    let good = vector("env-pendulum-f64.jsonl");
    let bad = edit_line(&good, 12, |m| {
        let v = m["obs_next"][1].as_f64().expect("ω");
        m["obs_next"][1] = (v + 1e-6).into();
    });
    assert_only_failure(&check(&bad), "obs_next[1]", 10, 12);
    let good = vector("env-mountain-car-f64.jsonl");
    let bad = edit_line(&good, 5, |m| {
        m.insert("terminal".into(), true.into());
    });
    assert_only_failure(&check(&bad), "terminal", 3, 5);
}

#[test]
fn a_wrong_trace_threshold_in_the_header_shows_as_drift_not_as_a_crash() {
    // RLPark's θ = 1e-8 replayed as θ = 0: the weights part at ~1e-9 relative
    // after a few steps (reference-notes: ~1e-5 within 60 steps).
    // (RLPark's own 3000-step trace: the 30-step golden vectors are too short
    // for any trace entry to fall below 1e-8.)
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../proofs-tests/data/rlpark/agent-pendulum-ac.jsonl");
    let good = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(check(&good).holds());
    let bad = edit_line(&good, 1, |m| {
        m.insert("trace_threshold".into(), 0.0.into());
    });
    let r = check(&bad);
    assert!(!r.holds(), "{}", acrl_crosscheck::report::render(&r));
}

/// The text report, pinned: a change of layout shows here (update the
/// expected text when it is intended).
#[test]
fn the_text_report_of_a_wrong_tile_index_reads_so() {
    let good = head_lines(&vector("tiles-pendulum-f64.jsonl"), 4);
    let bad = edit_line(&good, 3, |m| {
        let x = m["x"].as_array_mut().expect("x");
        x[3] = (x[3].as_u64().expect("index") + 1).into();
    });
    let expected = "\
== t.jsonl
   tiles trace, 10 tilings of 10^2 + bias, 1001 features, layout rlpark
   producer: acrl-reference (acrl vectors)
   precision f64, replayed in f64; 3 steps (lines 2–4)
   tolerance: feature indices compared exactly
   field          compared     max abs     max rel     err/tol  first outside tolerance
   x                     3      1.00e0      1.00e0         inf  step 1 (line 3), 1 step outside

   x: first outside tolerance at step 1 (line 3):
     step 0        line 2        ours   [0,100,200,300,400,500,600,700,800,900,1000]
                                theirs [0,100,200,300,400,500,600,700,800,900,1000]
   > step 1        line 3        ours   [4,104,204,304,404,505,605,705,805,905,1000]
                                theirs [4,104,204,305,404,505,605,705,805,905,1000]
                                first difference: entry 3: ours 304, theirs 305
     step 2        line 4        ours   [9,109,209,309,409,509,609,709,809,909,1000]
                                theirs [9,109,209,309,409,509,609,709,809,909,1000]

   MISMATCH: outside tolerance: x

";
    assert_eq!(acrl_crosscheck::report::render(&check(&bad)), expected);
}

fn head_lines(text: &str, n: usize) -> String {
    text.lines().take(n).map(|l| format!("{l}\n")).collect()
}
