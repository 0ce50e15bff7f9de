//! Bad specs are refused with `FILE:LINE: key `KEY`: …`, exit status 2, and
//! nothing written.

mod sweep_support;

use sweep_support::*;

/// Runs the sweep of `text` (written as `bad.toml`) and returns stderr,
/// checking exit status 2 and that no results directory appeared.
fn refused(text: &str) -> String {
    let dir = temp();
    let spec = write_spec(dir.path(), "bad.toml", text);
    let out_dir = dir.path().join("out");
    let out = acrl(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        !out_dir.exists(),
        "a refused spec wrote {}",
        out_dir.display()
    );
    assert!(out.stdout.is_empty());
    stderr
}

/// `small_spec` with `from` replaced by `to` (which must occur).
fn edited(from: &str, to: &str) -> String {
    let s = small_spec(1000);
    assert!(s.contains(from), "{from}");
    s.replacen(from, to, 1)
}

fn assert_names(stderr: &str, line: usize, key: &str, words: &str) {
    let want = format!("bad.toml:{line}: key `{key}`: ");
    assert!(stderr.contains(&want), "want `{want}` in: {stderr}");
    assert!(stderr.contains(words), "want `{words}` in: {stderr}");
}

#[test]
fn unknown_key_names_its_table_and_line() {
    let e = refused(&edited("tau = [1, 4]", "tau = [1, 4]\nalpha_x = [1]"));
    assert_names(&e, 14, "grid.alpha_x", "unknown key");
}

#[test]
fn unknown_top_level_key() {
    let e = refused(&edited("seed = 7", "seed = 7\nseeds = 8"));
    assert_names(&e, 5, "seeds", "unknown key");
}

#[test]
fn empty_grid() {
    let e = refused(&edited("alpha_u = [0.005, 0.5]", "alpha_u = []"));
    assert_names(&e, 11, "grid.alpha_u", "must not be empty");
}

#[test]
fn negative_factor() {
    let e = refused(&edited("alpha_v = [0.1, 0.5]", "alpha_v = [0.1, -1]"));
    assert_names(
        &e,
        10,
        "grid.alpha_v",
        "step-size factors must be finite and ≥ 0, got -1",
    );
}

#[test]
fn negative_factor_in_a_multiline_list_names_its_own_line() {
    let e = refused(&edited(
        "alpha_v = [0.1, 0.5]",
        "alpha_v = [\n  0.1,\n  -1,\n]",
    ));
    assert_names(&e, 12, "grid.alpha_v", "got -1");
}

#[test]
fn lambda_above_one() {
    let e = refused(&edited("tau = [1, 4]", "lambda = [0.5, 1.5]"));
    assert_names(&e, 13, "grid.lambda", "λ must be in [0, 1], got 1.5");
}

#[test]
fn tau_below_one() {
    let e = refused(&edited("tau = [1, 4]", "tau = [0.5]"));
    assert_names(&e, 13, "grid.tau", "τ must be finite and ≥ 1");
}

#[test]
fn bad_task() {
    let e = refused(&edited("task = \"pendulum\"", "task = \"acrobot\""));
    assert_names(&e, 1, "task", "unknown task `acrobot`");
}

#[test]
fn bad_algorithm() {
    let e = refused(&edited("\"INAC\"]", "\"NAC\"]"));
    assert_names(&e, 2, "algorithms", "unknown algorithm `NAC`");
}

#[test]
fn missing_key() {
    let e = refused(&edited("runs = 3\n", ""));
    assert!(e.contains("key `runs`: missing"), "{e}");
}

#[test]
fn wrong_type() {
    let e = refused(&edited("runs = 3", "runs = \"three\""));
    assert_names(&e, 3, "runs", "invalid type");
}

#[test]
fn episodes_on_the_pendulum() {
    let e = refused(&edited("steps = 1000", "episodes = 10"));
    assert_names(&e, 7, "length.episodes", "continuing task");
}

#[test]
fn bin_must_divide_steps() {
    let e = refused(&edited("steps = 1000", "steps = 1200"));
    assert_names(&e, 16, "record.bin_steps", "must divide");
}

#[test]
fn mountain_car_has_no_alpha_r() {
    let text = edited("task = \"pendulum\"", "task = \"mountain-car\"")
        .replace("[record]\nbin_steps = 500\n", "");
    let e = refused(&text);
    assert_names(&e, 12, "grid.alpha_r", "starting-state");
}

#[test]
fn step_size_that_overflows_f32_is_caught_by_the_agent_check() {
    let e = refused(&edited("alpha_v = [0.1, 0.5]", "alpha_v = [0.1, 1e300]"));
    assert_names(&e, 10, "grid.alpha_v", "f32 arithmetic");
}

#[test]
fn duplicate_values() {
    let e = refused(&edited("alpha_v = [0.1, 0.5]", "alpha_v = [0.1, 0.1]"));
    assert_names(&e, 10, "grid.alpha_v", "listed twice");
}

#[test]
fn zero_and_minus_zero_are_the_same_value() {
    // `==` holds 0 and −0 equal; the duplicate check keeps that meaning.
    let e = refused(&edited("alpha_v = [0.1, 0.5]", "alpha_v = [0.0, -0.0]"));
    assert_names(&e, 10, "grid.alpha_v", "is listed twice");
    let e = refused(&edited("tau = [1, 4]", "lambda = [-0.0, 0.5, 0.0]"));
    assert_names(&e, 13, "grid.lambda", "is listed twice");
}

/// A million-value axis whose last value repeats the first: refused, by the
/// duplicate check, at the last line. The check was a list search (10¹²
/// comparisons, minutes); a hash set makes it linear, and this test runs in
/// about a second (release). The τ axis goes through its own check.
#[test]
fn a_million_value_axis_is_checked_in_linear_time() {
    let values = |scale: f64, offset: f64| -> String {
        let mut v: Vec<String> = (0..1_000_000)
            .map(|i| format!("{:?}", offset + f64::from(i) * scale))
            .collect();
        v.push(v[0].clone());
        v.join(",\n")
    };
    let text = edited(
        "alpha_v = [0.1, 0.5]",
        &format!("alpha_v = [\n{}]", values(1e-7, 0.0)),
    );
    let e = refused(&text);
    assert_names(
        &e,
        10 + 1_000_001,
        "grid.alpha_v",
        "`grid.alpha_v`: 0 is listed twice",
    );

    let text = edited("tau = [1, 4]", &format!("tau = [\n{}]", values(1e-3, 1.0)));
    let e = refused(&text);
    assert_names(
        &e,
        13 + 1_000_001,
        "grid.tau",
        "`grid.tau`: 1 is listed twice",
    );
}

#[test]
fn bad_shard_flag() {
    let dir = temp();
    let spec = write_spec(dir.path(), "ok.toml", &small_spec(1000));
    let out_dir = dir.path().join("out");
    let out = acrl(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &["--shard", "3/3"],
    ));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--shard"));
    assert!(!out_dir.exists());
}

#[test]
fn wgpu_with_f64_is_refused() {
    let dir = temp();
    let spec = write_spec(
        dir.path(),
        "f64.toml",
        &small_spec(1000).replace("seed = 7", "seed = 7\nprecision = \"f64\""),
    );
    let out_dir = dir.path().join("out");
    let mut args = sweep_args(spec.to_str().unwrap(), out_dir.to_str().unwrap(), &[]);
    args[3] = "wgpu";
    let out = acrl(&args);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("f32 only"));
    assert!(!out_dir.exists());
}

#[test]
fn unknown_adapter_is_refused() {
    let dir = temp();
    let spec = write_spec(dir.path(), "ok.toml", &small_spec(1000));
    let out_dir = dir.path().join("out");
    let mut args = sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &["--adapter", "bogus"],
    );
    args[3] = "wgpu";
    let out = acrl(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(
        stderr.contains("unknown adapter `bogus`"),
        "stderr: {stderr}"
    );
    assert!(!out_dir.exists());
}

#[test]
fn adapter_with_the_cpu_backend_is_refused() {
    let dir = temp();
    let spec = write_spec(dir.path(), "ok.toml", &small_spec(1000));
    let out_dir = dir.path().join("out");
    let out = acrl(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &["--adapter", "fallback"],
    ));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.contains("--adapter"), "stderr: {stderr}");
    assert!(!out_dir.exists());
}
