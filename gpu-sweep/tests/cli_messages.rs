//! Messages and consistency (issue 12): bad input is refused with exit
//! status 2 and a message that names what is actually wrong (the text on the
//! line, the flag, the limit and why), echoed values are cut to a readable
//! length, the command line and the spec agree on their limits, flags that do
//! not apply are refused, and nothing but the tool's own output reaches
//! stderr.

mod sweep_support;

use std::path::Path;
use std::process::Output;

use sweep_support::*;

/// stderr as text.
fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs `acrl ARGS`, checks exit status 2, an `error:` line and nothing on
/// stdout, and returns stderr.
fn usage_error(args: &[&str]) -> String {
    let out = acrl(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "acrl {args:?}: {err}");
    assert!(err.starts_with("error:"), "acrl {args:?}: {err}");
    assert!(
        out.stdout.is_empty(),
        "acrl {args:?} printed {}",
        String::from_utf8_lossy(&out.stdout)
    );
    err
}

/// Runs the sweep of the spec file `bytes` (as `bad.toml`) and returns stderr,
/// checking exit status 2 and that no results directory appeared.
fn spec_refused(bytes: &[u8]) -> String {
    let dir = temp();
    let spec = dir.path().join("bad.toml");
    std::fs::write(&spec, bytes).unwrap();
    let out_dir = dir.path().join("out");
    let err = usage_error(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    assert!(
        !out_dir.exists(),
        "a refused spec wrote {}",
        out_dir.display()
    );
    err
}

/// `small_spec` with `from` replaced by `to` (which must occur).
fn edited(from: &str, to: &str) -> String {
    let s = small_spec(1000);
    assert!(s.contains(from), "{from}");
    s.replacen(from, to, 1)
}

/// The longest line of `text`, in characters.
fn longest_line(text: &str) -> usize {
    text.lines().map(|l| l.chars().count()).max().unwrap_or(0)
}

// ---- Item 1: an invalid key name is reported as itself. ----

#[test]
fn an_invalid_key_name_is_reported_as_itself_not_as_the_key_before_it() {
    let e = spec_refused(edited("runs = 3", "runsé = 10\nruns = 3").as_bytes());
    assert!(e.contains("bad.toml:3: key `runsé`: "), "{e}");
    assert!(!e.contains("`algorithms`"), "{e}");
    let e = spec_refused(edited("tau = [1, 4]", "tau = [1, 4]\nal pha = [1]").as_bytes());
    assert!(e.contains("bad.toml:14: key `grid.al pha`: "), "{e}");
}

// ---- Item 2: a spec that is not UTF-8 is a usage error with its line. ----

#[test]
fn a_spec_that_is_not_utf8_is_refused_with_the_line_of_the_first_bad_byte() {
    let mut bytes = small_spec(1000).into_bytes();
    let at = bytes.windows(8).position(|w| w == b"seed = 7").unwrap();
    bytes.splice(at..at, b"# caf\xe9\n".iter().copied());
    let e = spec_refused(&bytes);
    assert!(e.contains("bad.toml:4: not valid UTF-8"), "{e}");
}

// ---- Item 3: echoed values are cut to a readable length. ----

#[test]
fn a_huge_bad_value_is_not_echoed_whole() {
    let huge = "x".repeat(1_000_000);
    for spec in [
        edited("task = \"pendulum\"", &format!("task = \"{huge}\"")),
        edited("runs = 3", &format!("runs = \"{huge}\"")),
        edited("runs = 3", &format!("runs = 3\n{huge} = 1")),
        edited(
            "algorithms = [\"A\", ",
            &format!("algorithms = [\"{huge}\", "),
        ),
        edited("alpha_u = [0.005, 0.5]", "alpha_u = [-1e300]"),
    ] {
        let e = spec_refused(spec.as_bytes());
        assert!(longest_line(&e) < 300, "{} chars: {}", e.len(), &e[..300]);
    }
    let e = spec_refused(edited("task = \"pendulum\"", &format!("task = \"{huge}\"")).as_bytes());
    assert!(e.contains("1000000 characters"), "{e}");
}

// ---- Item 4: negative numbers reach the tool's own checks. ----

#[test]
fn negative_numbers_are_values_refused_by_the_tools_own_checks() {
    let dir = temp();
    let trace = dir.path().join("t.jsonl");
    std::fs::write(&trace, vector("agent-pendulum-AC-f64.jsonl")).unwrap();
    let trace = trace.to_str().unwrap();
    for flag in ["--rtol", "--atol"] {
        let e = usage_error(&["crosscheck", trace, flag, "-1"]);
        assert!(
            e.contains(&format!("{flag}: must be finite and ≥ 0, got -1")),
            "{e}"
        );
    }
    let out = dir.path().join("r");
    let out = out.to_str().unwrap();
    for (args, flag) in [
        (&["transition", "--runs", "-1"][..], "--runs"),
        (&["transition", "--episodes", "-5"], "--episodes"),
        (&["transition", "--switch-at", "-1"], "--switch-at"),
        (&["transition", "--cycle", "-10"], "--cycle"),
        (&["transition", "--seed", "-1"], "--seed"),
        (&["cycle", "--cycles", "-10"], "--cycles"),
    ] {
        let mut all = vec!["robot"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--no-progress", "--out", out]);
        let e = usage_error(&all);
        assert!(e.contains(flag), "{e}");
        assert!(e.contains("must be ≥ 0, got -"), "{e}");
    }
    for flag in ["--steps", "--episodes", "--bin", "--seed", "--run"] {
        let e = usage_error(&["run", flag, "-1", "--out", out]);
        assert!(e.contains(flag) && e.contains("must be ≥ 0, got -1"), "{e}");
    }
    let e = usage_error(&["vectors", out, "--agent-steps", "-1"]);
    assert!(e.contains("must be ≥ 0, got -1"), "{e}");
}

/// A golden vector's text.
fn vector(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vectors")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

// ---- Item 5: the robot's limits, on the command line as in the spec. ----

/// `acrl robot EXPERIMENT ARGS --no-progress --out TEMP`: the usage error.
fn robot_refused(args: &[&str]) -> String {
    let dir = temp();
    let out = dir.path().join("r");
    let mut all = vec!["robot"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--no-progress", "--out", out.to_str().unwrap()]);
    let e = usage_error(&all);
    assert!(!out.exists(), "acrl {all:?} wrote {}", out.display());
    e
}

#[test]
fn the_robot_command_line_and_spec_share_their_limits() {
    let e = robot_refused(&["transition", "--switch-at", "0"]);
    assert!(e.contains("--switch-at: must be at least 1 episode"), "{e}");
    let e = robot_refused(&["cycle", "--cycles", "10,1001"]);
    assert!(e.contains("--cycles: must be in 1..=1000"), "{e}");
    let e = robot_refused(&["transition", "--cycle", "5000"]);
    assert!(e.contains("--cycle: must be in 1..=1000"), "{e}");
    // The spec says the same, in the same words.
    let robot = "task = \"robot\"\nalgorithms = [\"AC-S\"]\nruns = 1\nseed = 1\n\
                 [length]\nepisodes = 2\n[grid]\nalpha_v = [0.1]\nalpha_u = [0.1]\n";
    let e = spec_refused(format!("{robot}[robot]\ncycle_ms = 1001\n").as_bytes());
    assert!(
        e.contains("key `robot.cycle_ms`: must be in 1..=1000"),
        "{e}"
    );
    let e = spec_refused(
        format!("{robot}[robot]\ncontact = \"suspended\"\nground_after = 0\n").as_bytes(),
    );
    assert!(
        e.contains("key `robot.ground_after`: must be at least 1 episode"),
        "{e}"
    );
}

#[test]
fn robot_runs_and_episodes_beyond_the_limits_are_refused_up_front() {
    for experiment in ["transition", "cycle"] {
        let e = robot_refused(&[experiment, "--episodes", "99999999999"]);
        assert!(e.contains("--episodes: must be in 1..="), "{e}");
        assert!(e.contains("32 bits"), "{e}");
        let e = robot_refused(&[experiment, "--runs", "4000000000"]);
        assert!(e.contains("--runs: "), "{e}");
        assert!(e.contains("at most"), "{e}");
    }
}

// ---- Item 6: flags that do not apply, and exact algorithm names. ----

/// `acrl run ARGS --out TEMP`: the usage error.
fn run_refused(args: &[&str]) -> String {
    let dir = temp();
    let out = dir.path().join("r");
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--no-progress", "--out", out.to_str().unwrap()]);
    let e = usage_error(&all);
    assert!(!out.exists(), "acrl {all:?} wrote {}", out.display());
    e
}

#[test]
fn run_flags_that_do_not_apply_are_refused() {
    let e = run_refused(&["--task", "mountain-car", "--alpha-r", "0.01"]);
    assert!(
        e.contains("--alpha-r: ") && e.contains("average-reward"),
        "{e}"
    );
    let e = run_refused(&[
        "--task",
        "pendulum",
        "--setting",
        "starting-state",
        "--alpha-r",
        "0.01",
    ]);
    assert!(e.contains("--alpha-r: "), "{e}");
    for alg in ["A", "AC", "AC-S"] {
        let e = run_refused(&["--algorithm", alg, "--alpha-w", "0.1"]);
        assert!(e.contains("--alpha-w: ") && e.contains("INAC"), "{e}");
    }
    let e = run_refused(&["--algorithm", "A", "--alpha-v", "0.1"]);
    assert!(e.contains("--alpha-v: ") && e.contains("critic"), "{e}");
}

#[test]
fn algorithm_names_are_exact_and_refusals_list_them() {
    for name in ["INACS", "ACS", "ac", "inac-s"] {
        let e = run_refused(&["--algorithm", name]);
        assert!(e.contains("AC-S") && e.contains("INAC-S"), "{e}");
        let e =
            spec_refused(edited("[\"A\", \"AC\", \"INAC\"]", &format!("[\"{name}\"]")).as_bytes());
        assert!(e.contains("key `algorithms`"), "{e}");
        assert!(e.contains("AC-S") && e.contains("INAC-S"), "{e}");
    }
}

// ---- Item 7: a trace step without `episode_start` is malformed. ----

#[test]
fn an_agent_step_without_episode_start_is_malformed() {
    let dir = temp();
    let text: String = vector("agent-pendulum-AC-f64.jsonl")
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 2 {
                format!("{}\n", l.replacen("\"episode_start\":false,", "", 1))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let path = dir.path().join("t.jsonl");
    std::fs::write(&path, text).unwrap();
    let out = acrl(&["crosscheck", path.to_str().unwrap()]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(
        e.contains("t.jsonl:3: field `episode_start`: missing"),
        "{e}"
    );
}

// ---- Item 8: Mesa's loader messages do not reach the user. ----

#[test]
fn no_xdg_runtime_dir_message_without_a_runtime_dir() {
    let out = acrl_command(&["devices"])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("the acrl binary runs");
    let e = stderr(&out);
    if e.contains("no Vulkan adapter found") {
        eprintln!("note: no Vulkan adapter here; the check of the loader's messages is vacuous");
    }
    assert!(!e.contains("XDG_RUNTIME_DIR"), "{e}");
}

#[test]
fn sweep_flags_are_named_in_their_own_errors() {
    let dir = temp();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    // An adapter's error was attributed to --backend; under `auto`, an
    // adapter named but not found ran the sweep on the CPU instead.
    for backend in ["wgpu", "auto"] {
        for adapter in ["name:no-such-adapter-anywhere", "bogus"] {
            let e = usage_error(&[
                "sweep",
                "--backend",
                backend,
                "--adapter",
                adapter,
                "--out",
                out,
            ]);
            assert!(
                e.starts_with("error: --adapter: "),
                "{backend} {adapter}: {e}"
            );
        }
    }
    // Negative numbers reach the sweep's own checks.
    let e = usage_error(&["sweep", "--backend", "cpu", "--threads", "-1", "--out", out]);
    assert!(
        e.contains("--threads") && e.contains("must be ≥ 0, got -1"),
        "{e}"
    );
    let e = usage_error(&["sweep", "--backend", "cpu", "--shard", "-1/2", "--out", out]);
    assert!(
        e.contains("--shard: K must be a whole number, got `-1/2`"),
        "{e}"
    );
    assert!(!dir.path().join("out").exists());
}
