//! What a trace line may say (`acrl_crosscheck::names`): a name the checker
//! does not know is refused with the accepted ones, wherever it is (header,
//! `policy`, `initial`, `params`, steps of each kind, sparse features);
//! every documented extension is accepted; a producer's own fields begin
//! with `_` and are ignored; env traces name the environment as the project
//! does or by the Gymnasium id `import acrl` registers; and a trace that
//! compares nothing gets no verdict. (The malformed cases of each refusal
//! are in `malformed_cases/mod.rs`.)

use std::path::Path;

use acrl_crosscheck::{FileReport, Options, TraceError, check_reader};
use serde_json::Value;

fn vector(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vectors")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn check(text: &str) -> Result<FileReport, TraceError> {
    check_reader("t.jsonl", text.as_bytes(), &Options::default())
}

/// `text` with every line passed through `edit(line number, object)`.
fn edit(text: &str, edit: impl Fn(usize, &mut serde_json::Map<String, Value>)) -> String {
    let mut out = String::new();
    for (k, l) in text.lines().enumerate() {
        let mut v: Value = serde_json::from_str(l).expect("json");
        edit(k + 1, v.as_object_mut().expect("object"));
        out.push_str(&v.to_string());
        out.push('\n');
    }
    out
}

#[test]
fn a_misspelt_reported_value_is_refused_not_ignored() {
    // Before: `rbar` was ignored, r_bar never compared, and the trace held.
    let text = edit(&vector("agent-pendulum-AC-f64.jsonl"), |line, o| {
        if line == 5 {
            let v = o.remove("r_bar").expect("r_bar");
            o.insert("rbar".into(), v);
        }
    });
    let e = check(&text).unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.jsonl:5: field `rbar`: unknown field; accepted: t, episode_start, x, a, r, x_next, \
         truncated, v, mu, sigma, delta, r_bar, sum_v, sum_u_mu, sum_u_sigma, sum_w, sum_w_mu, \
         sum_w_sigma, reset, obs, obs_next (and any name beginning with `_`, a producer's own, \
         which is ignored); did you mean `r_bar`?"
    );
}

#[test]
fn a_producers_own_fields_begin_with_an_underscore_anywhere() {
    let text = edit(&vector("agent-mountain-car-INAC-S-f64.jsonl"), |line, o| {
        o.insert("_git".into(), "abc123".into());
        if line == 1 {
            let policy = o["policy"].as_object_mut().expect("policy");
            policy.insert("_note".into(), Value::Null);
            let initial = o["initial"].as_object_mut().expect("initial");
            initial.insert("_x".into(), 1.into());
        } else {
            o.insert("_rbar".into(), 0.5.into());
        }
    });
    let r = check(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.holds() && r.steps == 30);
    let env = edit(&vector("env-pendulum-f64.jsonl"), |line, o| {
        if line == 1 {
            o.insert("params".into(), serde_json::json!({"_g": 9.8}));
        }
    });
    assert!(check(&env).unwrap_or_else(|e| panic!("{e}")).holds());
}

#[test]
fn every_documented_extension_is_accepted() {
    // docs/crosscheck.md, "Extensions": what the checker reads, what the golden
    // vectors and RLPark's traces carry for readers.
    let agent = edit(&vector("agent-pendulum-AC-f64.jsonl"), |line, o| {
        if line == 1 {
            for (k, v) in [
                ("task", Value::from("pendulum")),
                ("env_params", serde_json::json!({"reset_period": 12})),
                ("seed", 2012.into()),
                ("run", 1.into()),
                ("env", "pendulum".into()),
                ("reset_period", 12.into()),
                ("max_episode_steps", 50.into()),
                ("steps", 30.into()),
                ("rlpark", "AverageRewardActorCritic(…)".into()),
            ] {
                o.insert(k.into(), v);
            }
        } else {
            o.insert("reset".into(), false.into());
            o.insert("obs".into(), serde_json::json!([0.5, -1.0]));
            o.insert("obs_next".into(), serde_json::json!([0.5, -1.0]));
        }
    });
    assert!(check(&agent).unwrap_or_else(|e| panic!("{e}")).holds());
    let env = edit(&vector("env-mountain-car-f64.jsonl"), |line, o| {
        if line == 1 {
            o.insert("rlpark_class".into(), "MountainCar".into());
            o.insert("action_source".into(), "java.util.Random".into());
            o.insert(
                "params".into(),
                serde_json::json!({"max_steps": 5000, "time_limit": "truncate"}),
            );
        } else {
            o.insert("t".into(), (line - 2).into());
            o.insert("truncated".into(), false.into());
        }
    });
    assert!(check(&env).unwrap_or_else(|e| panic!("{e}")).holds());
    let tiles = edit(&vector("tiles-3d-f64.jsonl"), |line, o| {
        if line == 1 {
            o.insert("rlpark_class".into(), "TileCodersNoHashing".into());
        }
    });
    assert!(check(&tiles).unwrap_or_else(|e| panic!("{e}")).holds());
}

#[test]
fn env_traces_name_the_environment_by_its_gymnasium_id_too() {
    for (file, precision, ids) in [
        (
            "env-pendulum-f64.jsonl",
            "f64",
            ["pendulum", "acrl/Pendulum-v0"],
        ),
        (
            "env-pendulum-f32.jsonl",
            "f32",
            ["pendulum", "acrl/Pendulum-f32-v0"],
        ),
        (
            "env-mountain-car-f64.jsonl",
            "f64",
            ["mountain-car", "acrl/MountainCar-v0"],
        ),
        (
            "env-mountain-car-f32.jsonl",
            "f32",
            ["mountain-car", "acrl/MountainCar-f32-v0"],
        ),
    ] {
        for id in ids {
            let text = edit(&vector(file), |line, o| {
                if line == 1 {
                    o.insert("env".into(), id.into());
                }
            });
            let r = check(&text).unwrap_or_else(|e| panic!("{id}: {e}"));
            assert!(r.holds() && r.precision == precision, "{id}");
        }
    }
}

#[test]
fn an_unknown_environment_lists_the_accepted_ones_and_names_gymnasiums() {
    let text = edit(&vector("env-pendulum-f64.jsonl"), |line, o| {
        if line == 1 {
            o.insert("env".into(), "Pendulum-v1".into());
        }
    });
    assert_eq!(
        check(&text).unwrap_err().to_string(),
        "t.jsonl:1: field `env`: unsupported environment \"Pendulum-v1\"; accepted: \
         \"pendulum\", \"mountain-car\", \"robot\", \"acrl/Pendulum-v0\", \"acrl/Pendulum-f32-v0\", \
         \"acrl/MountainCar-v0\", \"acrl/MountainCar-f32-v0\", \"acrl/Robot-v0\", \
         \"acrl/Robot-f32-v0\" (Gymnasium's own \"Pendulum-v1\" is a different pendulum and its \
         \"MountainCarContinuous-v0\" a different mountain car: other dynamics, rewards and start \
         states; `docs/crosscheck.md`)"
    );
}

#[test]
fn a_trace_that_compares_nothing_gets_no_verdict() {
    // Before: a header alone held (status 0), with a note.
    let header = vector("tiles-pendulum-f64.jsonl")
        .lines()
        .next()
        .map(|l| format!("{l}\n"))
        .expect("a header");
    assert_eq!(
        check(&header).unwrap_err().to_string(),
        "t.jsonl:1: no steps after the header: nothing to compare (a trace needs at least one step)"
    );
    // A report of one value on one step is a comparison.
    let inputs_only = edit(&vector("agent-mountain-car-AC-f64.jsonl"), |line, o| {
        if line > 1 {
            let keep = ["t", "episode_start", "x", "a", "r", "x_next", "truncated"];
            o.retain(|k, _| keep.contains(&k.as_str()) || (line == 31 && k == "sum_v"));
        }
    });
    let r = check(&inputs_only).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.holds());
    assert_eq!(
        r.fields.iter().map(|f| f.compared).sum::<u64>(),
        1,
        "one comparison"
    );
}
