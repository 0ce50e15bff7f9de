//! `acrl run` end to end: the built binary, small runs, into temporary directories.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU32, Ordering};

const ACTIVE_FEATURES: f64 = 11.0;

/// A fresh directory path under the system's temporary directory (not created).
fn temp_out(name: &str) -> PathBuf {
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("acrl-cli-run-{}-{name}-{n}", std::process::id()))
}

/// Removes the directory when dropped.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn acrl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_acrl"))
        .args(args)
        .output()
        .expect("the acrl binary runs")
}

/// Runs `acrl run ARGS --out DIR` and checks it succeeded.
fn run_ok(name: &str, args: &[&str]) -> TempDir {
    let dir = TempDir(temp_out(name));
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.0.to_str().unwrap()]);
    let out = acrl(&all);
    assert!(
        out.status.success(),
        "acrl {all:?} failed: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

fn read_json(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("run.json")).expect("run.json exists");
    serde_json::from_str(&text).expect("run.json parses")
}

fn csv_lines(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("curve.csv"))
        .expect("curve.csv exists")
        .lines()
        .map(str::to_owned)
        .collect()
}

fn check_plots(dir: &Path) {
    let png = std::fs::read(dir.join("curve.png")).expect("curve.png exists");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "curve.png is a PNG");
    let svg = std::fs::read_to_string(dir.join("curve.svg")).expect("curve.svg exists");
    assert!(svg.contains("<svg"), "curve.svg is an SVG");
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(
            !name.contains(".partial"),
            "staging file {name} left behind"
        );
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs().max(1e-12)
}

#[test]
fn pendulum_writes_binned_curve_plots_and_record() {
    let dir = run_ok(
        "pendulum",
        &[
            "--task",
            "pendulum",
            "--steps",
            "3000",
            "--bin",
            "1000",
            "--alpha-v",
            "0.2",
            "--alpha-u",
            "0.004",
        ],
    );
    let lines = csv_lines(&dir.0);
    assert_eq!(lines[0], "bin,end_step,mean_reward");
    assert_eq!(lines.len(), 1 + 3, "{lines:?}");
    assert!(lines[3].starts_with("3,3000,"));
    for line in &lines[1..] {
        let last: f64 = line
            .rsplit(',')
            .next()
            .unwrap()
            .parse()
            .expect("a plain number");
        assert!((-1.0..=1.0).contains(&last));
    }
    check_plots(&dir.0);

    let j = read_json(&dir.0);
    let c = &j["config"];
    assert_eq!(c["task"], "pendulum");
    assert_eq!(c["algorithm"], "AC-S");
    assert_eq!(c["precision"], "f32");
    assert_eq!(c["active_features"], 11);
    let steps = &c["step_sizes"];
    for (name, factor) in [("alpha_v", 0.2), ("alpha_u", 0.004), ("alpha_w", 0.2)] {
        assert_eq!(steps[name]["factor"].as_f64(), Some(factor), "{name}");
        let applied = steps[name]["applied"].as_f64().unwrap();
        assert!(
            close(applied, factor / ACTIVE_FEATURES),
            "{name}: {applied}"
        );
    }
    assert!(close(c["lambda"].as_f64().unwrap(), 0.75), "default τ = 4");
    let s = &j["summary"];
    assert_eq!(s["steps"], 3000);
    assert_eq!(s["curve_points"], 3);
    assert_eq!(s["diverged"], false);
    let fp = s["fingerprint"].as_str().unwrap();
    assert_eq!(fp.len(), 16);
    assert!(fp.chars().all(|ch| ch.is_ascii_hexdigit()));
}

#[test]
fn mountain_car_writes_one_row_per_episode() {
    let dir = run_ok(
        "mountain-car",
        &[
            "--task",
            "mountain-car",
            "--algorithm",
            "AC",
            "--episodes",
            "2",
            "--precision",
            "f64",
        ],
    );
    let lines = csv_lines(&dir.0);
    assert_eq!(lines[0], "episode,total_reward,steps,reached_terminal");
    assert_eq!(lines.len(), 1 + 2, "{lines:?}");
    let fields: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(fields[0], "1");
    let steps: u64 = fields[2].parse().unwrap();
    assert_eq!(
        fields[1].parse::<f64>().unwrap(),
        -(steps as f64),
        "reward −1 per step"
    );
    assert!(fields[3] == "true" || fields[3] == "false");
    check_plots(&dir.0);

    let j = read_json(&dir.0);
    assert_eq!(j["config"]["setting"], "starting-state");
    assert_eq!(j["config"]["sigma_scaling"], "none");
    assert_eq!(j["config"]["precision"], "f64");
    assert_eq!(
        j["config"]["step_sizes"]["alpha_r"]["applied"].as_f64(),
        Some(0.0)
    );
    let applied_v = j["config"]["step_sizes"]["alpha_v"]["applied"]
        .as_f64()
        .unwrap();
    assert_eq!(
        applied_v,
        0.1 / ACTIVE_FEATURES,
        "f64 applies factor/11 exactly"
    );
    assert_eq!(j["summary"]["episodes"], 2);
}

#[test]
fn same_command_same_curve_in_both_precisions() {
    for precision in ["f32", "f64"] {
        let args = [
            "--steps",
            "2000",
            "--bin",
            "500",
            "--seed",
            "7",
            "--run",
            "3",
            "--precision",
            precision,
        ];
        let a = run_ok("det-a", &args);
        let b = run_ok("det-b", &args);
        let (ca, cb) = (
            std::fs::read(a.0.join("curve.csv")).unwrap(),
            std::fs::read(b.0.join("curve.csv")).unwrap(),
        );
        assert_eq!(
            ca, cb,
            "{precision}: curve.csv differs between identical runs"
        );
        assert_eq!(read_json(&a.0)["summary"], read_json(&b.0)["summary"]);
        let r = run_ok(
            "det-ref",
            &[&args[..], &["--implementation", "reference"]].concat(),
        );
        let cr = std::fs::read(r.0.join("curve.csv")).unwrap();
        assert_eq!(
            ca, cr,
            "{precision}: the reference implementation gives another curve"
        );
        assert_eq!(read_json(&r.0)["config"]["implementation"], "reference");
        assert_eq!(
            read_json(&a.0)["summary"]["fingerprint"],
            read_json(&r.0)["summary"]["fingerprint"]
        );
    }
}

#[test]
fn rlpark_preset_is_recorded() {
    let dir = run_ok(
        "rlpark",
        &[
            "--steps", "1000", "--bin", "500", "--rlpark", "--lambda", "0.5",
        ],
    );
    let c = &read_json(&dir.0)["config"];
    assert_eq!(c["rlpark"], true);
    assert!(close(c["policy"]["sigma_epsilon"].as_f64().unwrap(), 1e-7));
    assert!(close(c["trace_threshold"].as_f64().unwrap(), 1e-8));
    assert_eq!(c["lambda"].as_f64(), Some(0.5));
    assert_eq!(c["tau"].as_f64(), Some(2.0));
}

/// `acrl run ARGS --out DIR` must exit 2, name `flag` on stderr, and create nothing.
fn rejects(args: &[&str], flag: &str) {
    let dir = temp_out("bad");
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let out = acrl(&all);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "acrl {all:?}: {stderr}");
    assert!(
        stderr.contains(flag),
        "acrl {all:?}: stderr does not name {flag}: {stderr}"
    );
    assert!(stderr.starts_with("error:"), "{stderr}");
    assert!(!dir.exists(), "acrl {all:?} created {}", dir.display());
    assert!(
        out.stdout.is_empty(),
        "acrl {all:?} printed {:?}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn negative_step_size_is_rejected() {
    rejects(&["--alpha-v", "-1"], "--alpha-v");
    rejects(&["--alpha-u=-0.5"], "--alpha-u");
    rejects(&["--alpha-r", "NaN"], "--alpha-r");
    rejects(&["--alpha-w", "inf"], "--alpha-w");
}

#[test]
fn lambda_outside_unit_interval_is_rejected() {
    rejects(&["--lambda", "1.5"], "--lambda");
    rejects(&["--lambda", "-0.1"], "--lambda");
}

#[test]
fn tau_below_one_is_rejected() {
    rejects(&["--tau", "0.5"], "--tau");
}

#[test]
fn unknown_algorithm_is_rejected() {
    rejects(&["--algorithm", "SARSA"], "--algorithm");
}

#[test]
fn unknown_task_is_rejected() {
    rejects(&["--task", "cartpole"], "--task");
}

#[test]
fn zero_steps_is_rejected() {
    rejects(&["--steps", "0"], "--steps");
}

#[test]
fn other_bad_flags_are_rejected() {
    rejects(&["--gamma", "1.01"], "--gamma");
    rejects(&["--sigma0", "0"], "--sigma0");
    rejects(&["--sigma-min", "-1"], "--sigma-min");
    rejects(&["--steps", "3000", "--bin", "0"], "--bin");
    rejects(&["--steps", "3000", "--bin", "2000"], "--bin");
    rejects(&["--steps", "3000"], "--bin"); // the default bin of 10000 does not divide 3000
    rejects(&["--task", "mountain-car", "--bin", "100"], "--bin");
    rejects(&["--task", "pendulum", "--episodes", "3"], "--episodes");
    rejects(&["--task", "mountain-car", "--episodes", "0"], "--episodes");
    rejects(&["--steps", "1000", "--episodes", "3"], "--steps");
    rejects(&["--tau", "2", "--lambda", "0.5"], "--tau");
    rejects(&["--setting", "discounted"], "--setting");
    rejects(&["--sigma-scaling", "half"], "--sigma-scaling");
    rejects(&["--precision", "f16"], "--precision");
    rejects(&["--seed", "-1"], "--seed");
    // Finite in f64 but not in f32: caught by the agent's own check.
    rejects(&["--alpha-v", "1e40"], "--alpha-v");
}

/// A curve of more points than a sweep's run may have is refused at once:
/// `--steps 4294967295 --bin 1` grew by about 45 MB/s until the allocator
/// aborted the process.
#[test]
fn curves_beyond_the_points_limit_are_refused() {
    rejects(
        &["--steps", "4294967295", "--bin", "1"],
        "error: --steps 4294967295 / --bin 1 is 4294967295 curve points per run, more than 1000000",
    );
    rejects(
        &[
            "--steps",
            "4294967295",
            "--bin",
            "4294967295",
            "--episode-steps",
            "1",
        ],
        "--steps 4294967295 / --episode-steps 1 is 4294967296 curve points per run",
    );
    rejects(
        &["--task", "mountain-car", "--steps", "4294967295"],
        "--steps 4294967295 is up to 268864952 curve points per run",
    );
    // The most episodes the 32-bit step key allows (858993 of up to 5000
    // steps) is still more points than the limit, by the sweep's count.
    rejects(
        &["--task", "mountain-car", "--episodes", "858993"],
        "--episodes 858993 is up to 1288489 curve points per run",
    );
}

#[test]
fn unwritable_output_is_an_io_error() {
    let file = temp_out("file");
    std::fs::write(&file, b"not a directory").unwrap();
    let out = acrl(&[
        "run",
        "--steps",
        "1000",
        "--bin",
        "500",
        "--out",
        file.to_str().unwrap(),
    ]);
    let _ = std::fs::remove_file(&file);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(file.to_str().unwrap()),
        "names the path: {stderr}"
    );
}

#[test]
fn bare_command_describes_itself() {
    let out = acrl(&[]);
    assert_eq!(out.status.code(), Some(2));
    let help = String::from_utf8_lossy(&out.stderr);
    assert!(help.contains("actor–critic"), "{help}");
    assert!(help.contains("run"), "{help}");
    let out = acrl(&["run", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("--alpha-v"));
    assert!(help.contains("run.json"));
}
