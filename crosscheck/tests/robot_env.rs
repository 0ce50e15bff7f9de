//! Robot env traces (`docs/trace-format.md`, kind `env`, the robot): the
//! reference's own robot, recorded with its hidden state and noise draws,
//! replays with zero error in every field, in f64 and f32, at both of the
//! paper's control cycles and across the suspended-to-ground switch; one
//! altered value is reported at its step and field; and the observation
//! alone (the measured values standing in for the true state) would not do.

mod robot_trace;

use acrl_crosscheck::{FileReport, Options, check_reader};
use acrl_envs::robot::Contact;
use robot_trace::{Recording, record};
use serde_json::Value;

fn check(text: &str) -> FileReport {
    check_reader("robot.jsonl", text.as_bytes(), &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// `text` with step line `line` (1-based) passed through `edit`.
fn edit_line(
    text: &str,
    line: usize,
    edit: impl Fn(&mut serde_json::Map<String, Value>),
) -> String {
    let mut out = String::new();
    for (k, l) in text.lines().enumerate() {
        if k + 1 == line {
            let mut v: Value = serde_json::from_str(l).expect("json");
            edit(v.as_object_mut().expect("object"));
            out.push_str(&v.to_string());
        } else {
            out.push_str(l);
        }
        out.push('\n');
    }
    out
}

fn exact(r: &FileReport, steps: u64) {
    assert!(r.holds(), "{}", acrl_crosscheck::report::render(r));
    assert_eq!(r.steps, steps);
    for f in &r.fields {
        assert_eq!((f.compared, f.max_abs), (steps, 0.0), "`{}`", f.name);
    }
}

#[test]
fn the_reference_robot_replays_exactly_in_both_precisions_cycles_and_contacts() {
    let transition = Recording::transition("robot");
    let r = check(&record::<f64>(transition));
    exact(&r, 40);
    assert_eq!(r.kind, "env");
    assert_eq!(r.summary, "env trace, robot, 10 ms cycle, suspended");
    assert_eq!(r.fields.len(), 9);
    exact(
        &check(&record::<f32>(Recording::transition("acrl/Robot-f32-v0"))),
        40,
    );
    for (cycle_ms, contact) in [(250, Contact::Ground), (10, Contact::Ground)] {
        let rec = Recording {
            env: "acrl/Robot-v0",
            cycle_ms,
            contact,
            ground_at: None,
            steps: 60,
        };
        exact(&check(&record::<f64>(rec)), 60);
        exact(
            &check(&record::<f32>(Recording {
                env: "robot",
                ..rec
            })),
            60,
        );
    }
}

#[test]
fn the_episodes_of_the_recording_reach_the_target() {
    // So that `terminal` is compared both ways, not only as false.
    let text = record::<f64>(Recording::transition("robot"));
    let terminals = text
        .lines()
        .filter(|l| l.contains("\"terminal\":true"))
        .count();
    assert!(terminals >= 2, "{terminals} terminal steps");
}

#[test]
fn one_altered_value_is_reported_at_its_step_and_field_only() {
    let text = record::<f64>(Recording::transition("robot"));
    let cases: [(&str, &str, usize); 4] = [
        ("state_next", "state_next[1]", 1),
        ("obs_next", "obs_next[1]", 1),
        ("obs_next", "obs_next[3..]", 7),
        ("r", "r", usize::MAX),
    ];
    for (key, field, entry) in cases {
        let bad = edit_line(&text, 9, |o| {
            let v = if entry == usize::MAX {
                o.get_mut(key).unwrap()
            } else {
                &mut o.get_mut(key).unwrap()[entry]
            };
            *v = Value::from(v.as_f64().unwrap() + 1e-6);
        });
        let r = check(&bad);
        assert!(!r.holds(), "{field}");
        for f in &r.fields {
            if f.name == field {
                let fail = f.first_failure.as_ref().expect("a failure");
                assert_eq!((f.failures, fail.line, fail.t), (1, 9, 7), "{field}");
            } else {
                assert!(f.holds(), "{field} altered, but `{}` fails", f.name);
            }
        }
    }
}

#[test]
fn a_step_on_the_wrong_contact_is_found_at_that_step() {
    let text = record::<f64>(Recording::transition("robot"));
    // Step 25 (line 27) was on the ground; say it was suspended.
    let bad = edit_line(&text, 27, |o| {
        o.insert("contact".into(), "suspended".into());
    });
    let r = check(&bad);
    let first = r
        .fields
        .iter()
        .filter_map(|f| f.first_failure.as_ref())
        .map(|f| f.line)
        .min();
    assert_eq!(first, Some(27), "{}", acrl_crosscheck::report::render(&r));
}

#[test]
fn the_observation_alone_does_not_determine_the_next_one() {
    // A producer that records the measured speed and current as the state
    // (no encoder phase) is refuted: the hidden state is needed.
    let text = record::<f64>(Recording::transition("robot"));
    let mut guessed = String::new();
    for (k, l) in text.lines().enumerate() {
        let mut v: Value = serde_json::from_str(l).expect("json");
        if k > 0 {
            let o = v.as_object_mut().expect("object");
            let obs = o["obs"].clone();
            o.insert(
                "state".into(),
                Value::from(vec![obs[1].clone(), obs[0].clone(), 0.0.into()]),
            );
        }
        guessed.push_str(&v.to_string());
        guessed.push('\n');
    }
    let r = check(&guessed);
    assert!(!r.holds());
    assert!(
        r.fields
            .iter()
            .any(|f| f.name == "state_next[1]" && f.failures > 10),
        "{}",
        acrl_crosscheck::report::render(&r)
    );
}
