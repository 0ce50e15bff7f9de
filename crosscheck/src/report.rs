//! A [`FileReport`] for a terminal, or as JSON for machines.

use std::fmt::Write;

use serde_json::json;

use crate::compare::{FieldStats, Val};
use crate::{FileReport, TraceError};

/// The report of one file as text (ends with a blank line).
pub fn render(r: &FileReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "== {}", r.file);
    let _ = writeln!(s, "   {}", r.summary);
    if !r.producer.is_empty() {
        let short: String = r.producer.chars().take(100).collect();
        let ell = if short.len() < r.producer.len() {
            "…"
        } else {
            ""
        };
        let _ = writeln!(s, "   producer: {short}{ell}");
    }
    let lines = if r.steps == 0 {
        String::new()
    } else {
        format!(" (lines {}–{})", r.first_line, r.last_line)
    };
    let _ = writeln!(
        s,
        "   precision {p}, replayed in {p}; {} steps{lines}",
        r.steps,
        p = r.precision
    );
    if r.kind == "tiles" {
        let _ = writeln!(s, "   tolerance: feature indices compared exactly");
    } else {
        let _ = writeln!(s, "   tolerance: {} (booleans exactly)", r.rule);
    }
    for w in &r.warnings {
        let times = if w.count > 1 {
            format!(" ({} times)", w.count)
        } else {
            String::new()
        };
        let _ = writeln!(s, "   warning: line {}: {}{times}", w.line, w.message);
    }
    let _ = writeln!(
        s,
        "   {:<13} {:>9} {:>11} {:>11} {:>11}  first outside tolerance",
        "field", "compared", "max abs", "max rel", "err/tol"
    );
    for f in &r.fields {
        if f.compared == 0 {
            let _ = writeln!(s, "   {:<13} {:>9}  (not in the trace)", f.name, 0);
            continue;
        }
        let first = match &f.first_failure {
            None => "—".to_owned(),
            Some(fail) => format!(
                "step {} (line {}), {} step{} outside",
                fail.t,
                fail.line,
                f.failures,
                if f.failures == 1 { "" } else { "s" }
            ),
        };
        let _ = writeln!(
            s,
            "   {:<13} {:>9} {:>11} {:>11} {:>11}  {first}",
            f.name,
            f.compared,
            num(f.max_abs),
            num(f.max_rel),
            num(f.max_err_over_tol)
        );
    }
    for f in r.fields.iter().filter(|f| f.first_failure.is_some()) {
        neighbours(&mut s, f, r.kind == "agent");
    }
    for n in &r.notes {
        let _ = writeln!(s, "   note: {n}");
    }
    if let Some(u) = &r.unjudged {
        let _ = writeln!(s, "   not judged: {u}");
    }
    if let Some(stop) = &r.stopped {
        let _ = writeln!(s, "   stopped: {stop}");
    }
    if r.holds() {
        let _ = writeln!(s, "   OK: every compared value is within tolerance");
    } else {
        let bad: Vec<&str> = r
            .fields
            .iter()
            .filter(|f| !f.holds())
            .map(|f| f.name.as_str())
            .collect();
        let what = if bad.is_empty() {
            "the replay stopped".to_owned()
        } else {
            format!("outside tolerance: {}", bad.join(", "))
        };
        let _ = writeln!(s, "   MISMATCH: {what}");
    }
    s.push('\n');
    s
}

fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_infinite() {
        "inf".into()
    } else {
        format!("{x:.2e}")
    }
}

fn neighbours(s: &mut String, f: &FieldStats, agent: bool) {
    let Some(fail) = &f.first_failure else { return };
    let label = if agent { "t" } else { "step" };
    let at = fail
        .rows
        .iter()
        .find(|r| r.t == fail.t && r.line == fail.line);
    let margin = match at {
        Some(row) if matches!(row.ours, Val::Num(_)) => match row.envelope {
            Some(w) => format!(
                " envelope width {}, allowance {} (the width plus the floor)",
                num(w),
                num(row.allowance)
            ),
            None => format!(" allowance {}", num(row.allowance)),
        },
        _ => String::new(),
    };
    let _ = writeln!(
        s,
        "\n   {}: first outside tolerance at {label} {} (line {}):{margin}",
        f.name, fail.t, fail.line
    );
    let indices = fail.rows.iter().any(|r| matches!(r.ours, Val::Indices(_)));
    if indices {
        for row in &fail.rows {
            let mark = if row.t == fail.t { ">" } else { " " };
            let _ = writeln!(
                s,
                "   {mark} {label} {:<8} line {:<8} ours   {}",
                row.t, row.line, row.ours
            );
            let _ = writeln!(
                s,
                "     {:<width$}               theirs {}",
                "",
                row.theirs,
                width = label.len() + 8
            );
            if let (Val::Indices(ours), Val::Indices(theirs)) = (&row.ours, &row.theirs)
                && let Some(k) =
                    (0..ours.len().max(theirs.len())).find(|&k| ours.get(k) != theirs.get(k))
            {
                let at = |v: &[u32]| v.get(k).map_or("none".to_owned(), u32::to_string);
                let _ = writeln!(
                    s,
                    "     {:<width$}               first difference: entry {k}: ours {}, theirs {}",
                    "",
                    at(ours),
                    at(theirs),
                    width = label.len() + 8
                );
            }
        }
    } else {
        let _ = writeln!(
            s,
            "     {:>8} {:>8} {:>24} {:>24} {:>10} {:>10}",
            label, "line", "ours", "theirs", "abs err", "allowed"
        );
        for row in &fail.rows {
            let mark = if row.t == fail.t && row.line == fail.line {
                ">"
            } else if row.ok {
                " "
            } else {
                "!"
            };
            let _ = writeln!(
                s,
                "   {mark} {:>8} {:>8} {:>24} {:>24} {:>10} {:>10}",
                row.t,
                row.line,
                row.ours.to_string(),
                row.theirs.to_string(),
                num(row.abs_err),
                num(row.allowance)
            );
        }
    }
    s.push('\n');
}

/// Every file's report (or error) as one JSON document:
/// `{"status": 0|1|2, "files": [{...report...} | {"file", "error": {"line", "reason"}}]}`.
pub fn render_json(results: &[Result<FileReport, TraceError>]) -> String {
    let mut status = 0;
    let files: Vec<serde_json::Value> = results
        .iter()
        .map(|r| match r {
            Ok(rep) => {
                let holds = rep.holds();
                status = status.max(if holds { 0 } else { 1 });
                let mut v = serde_json::to_value(rep).unwrap_or(serde_json::Value::Null);
                if let Some(o) = v.as_object_mut() {
                    o.insert("holds".into(), json!(holds));
                }
                v
            }
            Err(e) => {
                status = 2;
                json!({"file": e.file, "error": {"line": e.line, "reason": e.reason}})
            }
        })
        .collect();
    serde_json::to_string_pretty(&json!({"status": status, "files": files})).unwrap_or_default()
}
