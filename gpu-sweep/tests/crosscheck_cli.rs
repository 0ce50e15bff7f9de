//! `acrl crosscheck` on the command line: its exit statuses (0 holds, 1
//! mismatch, 2 malformed or unreadable), the failing step with its
//! neighbours, and `--json`.

use std::path::{Path, PathBuf};
use std::process::Command;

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

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

#[test]
fn the_command_exits_0_1_and_2_and_prints_the_failing_step_with_its_neighbours() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let good = vector("agent-pendulum-INAC-f64.jsonl");
    let ok = write(tmp.path(), "ok.jsonl", &good);
    let bad = write(
        tmp.path(),
        "bad.jsonl",
        &edit_line(&good, 12, |m| {
            let d = m["delta"].as_f64().expect("delta");
            m.insert("delta".into(), (d + 1e-3).into());
        }),
    );
    let broken = write(tmp.path(), "broken.jsonl", &good[..good.len() - 20]);
    let bin = env!("CARGO_BIN_EXE_acrl");
    let run = |files: &[&Path]| {
        let out = Command::new(bin)
            .arg("crosscheck")
            .args(files)
            .output()
            .expect("run");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned()
                + &String::from_utf8_lossy(&out.stderr),
        )
    };
    let (code, text) = run(&[&ok]);
    assert_eq!(code, Some(0), "{text}");
    let (code, text) = run(&[&ok, &bad]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("delta: first outside tolerance at t 10 (line 12)"),
        "{text}"
    );
    for t in 8..=12 {
        assert!(
            text.contains(&format!(" {t:>8} {:>8} ", t + 2)),
            "neighbour t {t} missing:\n{text}"
        );
    }
    let (code, text) = run(&[&ok, &bad, &broken]);
    assert_eq!(code, Some(2), "{text}");
    let last = good.lines().count();
    assert!(
        text.contains(&format!("broken.jsonl:{last}: truncated last line")),
        "{text}"
    );
    let (code, text) = run(&[&tmp.path().join("missing.jsonl")]);
    assert_eq!(code, Some(2), "{text}");
    // --json: one document with the same verdicts.
    let out = Command::new(bin)
        .arg("crosscheck")
        .arg("--json")
        .args([&ok, &bad])
        .output()
        .expect("run");
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["status"], 1);
    assert_eq!(v["files"][1]["holds"], false);
}

#[test]
fn bad_envelope_flags_exit_2_naming_the_flag() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let ok = write(
        tmp.path(),
        "ok.jsonl",
        &vector("agent-pendulum-AC-f64.jsonl"),
    );
    for (flag, value) in [
        ("--replays", "0"),
        ("--replays", "257"),
        ("--spreads", "-1"),
        ("--floor", "nan"),
        ("--drift", "-0.5"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_acrl"))
            .args(["crosscheck", flag, value])
            .arg(&ok)
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(flag), "{flag} {value}: {err}");
        assert!(
            out.stdout.is_empty(),
            "{flag} {value}: a report was printed"
        );
    }
}
