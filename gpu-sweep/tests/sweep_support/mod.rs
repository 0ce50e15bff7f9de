//! Helpers shared by the `sweep_*` tests: temporary directories, the built
//! binary, small specs, and comparing results directories.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The files that must be byte-identical between two runs of one sweep.
pub const RESULT_FILES: [&str; 5] = [
    "spec.toml",
    "configs.csv",
    "instances.csv",
    "curves.csv",
    "summary.json",
];

/// A small pendulum sweep: A, AC, INAC × τ {1, 4} × α_v {0.1, 0.5} × α_u
/// {0.005, 0.5}: 4 + 8 + 8 = 20 configurations × 3 runs, some diverging.
pub fn small_spec(steps: u64) -> String {
    format!(
        r#"task = "pendulum"
algorithms = ["A", "AC", "INAC"]
runs = 3
seed = 7

[length]
steps = {steps}

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.005, 0.5]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#
    )
}

/// A tiny pendulum sweep of all five algorithms (4 runs of 2,000 steps,
/// 500-step bins), α_u = 5 diverging: the report tests' sweep.
pub const FIVE_ALGORITHMS: &str = r#"task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 4
seed = 7
precision = "f32"

[length]
steps = 2000

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.005, 5.0]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 500
"#;

/// A fresh temporary directory, removed when dropped.
pub fn temp() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("acrl-sweep-test-")
        .tempdir()
        .expect("a temporary directory")
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write_spec(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("spec written");
    path
}

/// The `acrl` command with `args`.
pub fn acrl_command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_acrl"));
    c.args(args);
    c
}

/// Runs `acrl ARGS`.
pub fn acrl(args: &[&str]) -> Output {
    acrl_command(args).output().expect("the acrl binary runs")
}

/// Runs `acrl ARGS` and checks it succeeded.
pub fn acrl_ok(args: &[&str]) -> Output {
    let out = acrl(args);
    assert!(
        out.status.success(),
        "acrl {args:?} failed: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `acrl sweep SPEC --backend cpu --no-progress --out OUT EXTRA…`.
pub fn sweep_args<'a>(spec: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "sweep",
        spec,
        "--backend",
        "cpu",
        "--no-progress",
        "--out",
        out,
    ];
    v.extend_from_slice(extra);
    v
}

/// Asserts that the result files of `a` and `b` are byte for byte the same.
pub fn assert_same_results(a: &Path, b: &Path) {
    for name in RESULT_FILES {
        let x =
            std::fs::read(a.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", a.display()));
        let y =
            std::fs::read(b.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", b.display()));
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// The number of lines of `path` (0 if absent).
pub fn line_count(path: &Path) -> usize {
    std::fs::read(path).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// FNV-1a 64, written out here (not taken from the crate) for forging
/// journal lines whose checksum holds.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A journal line holding `record` with a checksum that holds.
pub fn journal_line(record: &serde_json::Value) -> String {
    let json = record.to_string();
    format!("{:016x} {json}\n", fnv1a64(json.as_bytes()))
}

/// The records of the journal at `path`, parsed (every line whole).
pub fn journal_records(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| serde_json::from_str(l.split_once(' ').expect("checksum, space, JSON").1).unwrap())
        .collect()
}

/// Writes `records` as the journal at `path`, every checksum holding.
pub fn write_journal(path: &Path, records: &[serde_json::Value]) {
    let text: String = records.iter().map(journal_line).collect();
    std::fs::write(path, text).unwrap();
}

/// Copies the directory tree `from` to `to`.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// Flips bit `bit` of byte `at(len)` of the file `path` (nothing if it is
/// absent or empty): a bad disk, for the mutation properties.
pub fn flip_bit(path: &Path, at: impl FnOnce(usize) -> usize, bit: u8) {
    if let Ok(mut bytes) = std::fs::read(path)
        && !bytes.is_empty()
    {
        let at = at(bytes.len());
        bytes[at] ^= 1 << bit;
        std::fs::write(path, bytes).unwrap();
    }
}

/// Cuts the file `path` to its first `at(len)` bytes (nothing if it is
/// absent or empty): a torn write, for the mutation properties.
pub fn truncate(path: &Path, at: impl FnOnce(usize) -> usize) {
    if let Ok(bytes) = std::fs::read(path)
        && !bytes.is_empty()
    {
        std::fs::write(path, &bytes[..at(bytes.len())]).unwrap();
    }
}

/// Sweeps `spec` whole into `dir/NAME` (CPU backend, two threads), after
/// writing it to `dir/NAME.toml`; returns the spec's path and the directory.
pub fn sweep_whole(dir: &Path, name: &str, spec: &str) -> (PathBuf, PathBuf) {
    let spec_path = write_spec(dir, &format!("{name}.toml"), spec);
    let out = dir.join(name);
    acrl_ok(&sweep_args(
        spec_path.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--threads", "2"],
    ));
    (spec_path, out)
}

/// Asserts that `out` failed cleanly: a non-zero exit that is not a panic,
/// with `needle` in its message; returns the message.
pub fn assert_refused(out: &Output, needle: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !out.status.success() && out.status.code() != Some(101) && !stderr.contains("panicked"),
        "expected a clean refusal, got {}: {stderr}",
        out.status
    );
    assert!(stderr.contains(needle), "no `{needle}` in: {stderr}");
    stderr
}

/// The fingerprint `summary.json` records for the spec `text` (the crate's
/// [`acrl_gpu_sweep::sweep::fingerprint::spec_fingerprint`] of it parsed;
/// `tests/sweep_fingerprint.rs` checks that function against forms written
/// by hand), for forging a `summary.json` that matches an edited spec.
pub fn spec_fingerprint(text: &str) -> String {
    spec_fingerprint_of(text).expect("a valid spec")
}

/// [`spec_fingerprint`], or `None` if `text` is not a valid spec.
pub fn spec_fingerprint_of(text: &str) -> Option<String> {
    let spec = acrl_gpu_sweep::sweep::spec::parse("spec.toml", text).ok()?;
    Some(acrl_gpu_sweep::sweep::fingerprint::spec_fingerprint(&spec))
}
