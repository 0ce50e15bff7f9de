//! Specs and flags that would exhaust memory or threads are refused before
//! anything is written (exit status 2, naming the limit and why); λ = 1 runs
//! and reports.

mod sweep_support;

use sweep_support::*;

/// Runs `acrl sweep` on `text` into a fresh directory and checks that it was
/// refused with exit status 2, `needle` in the message, and no directory made.
fn refused(text: &str, extra: &[&str], needle: &str) -> String {
    let dir = temp();
    let spec = write_spec(dir.path(), "big.toml", text);
    let out = dir.path().join("out");
    let result = acrl(&sweep_args(
        spec.to_str().unwrap(),
        out.to_str().unwrap(),
        extra,
    ));
    let stderr = assert_refused(&result, needle);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(!out.exists(), "a refused sweep wrote {}", out.display());
    stderr
}

#[test]
fn runs_beyond_memory_are_refused_before_writing() {
    let text = small_spec(1000).replace("runs = 3", "runs = 4294967295");
    let stderr = refused(&text, &[], "big.toml:3: key `runs`");
    assert!(stderr.contains("at most 8 GiB"), "{stderr}");
}

#[test]
fn a_grid_of_ten_million_configurations_is_refused_before_building_it() {
    let axis: Vec<String> = (1..=100)
        .map(|i| format!("{}", f64::from(i) * 1e-3))
        .collect();
    let axis = axis.join(", ");
    let text = small_spec(1000)
        .replace("alpha_v = [0.1, 0.5]", &format!("alpha_v = [{axis}]"))
        .replace("alpha_u = [0.005, 0.5]", &format!("alpha_u = [{axis}]"))
        .replace("alpha_r = [0.001]", &format!("alpha_r = [{axis}]"))
        .replace(
            "tau = [1, 4]",
            "tau = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512]",
        );
    let stderr = refused(&text, &[], "configurations; at most 1000000");
    // A: 10·100·100 + AC, INAC: 10·100·100·100 each.
    assert!(stderr.contains("20100000 configurations"), "{stderr}");
}

#[test]
fn a_curve_without_bound_is_refused() {
    let text = small_spec(1000)
        .replace("steps = 1000", "steps = 4294967295")
        .replace("bin_steps = 500", "bin_steps = 1");
    refused(
        &text,
        &[],
        "key `record.bin_steps`: a run would record up to 4294967295",
    );
}

#[test]
fn thread_counts_far_beyond_the_cores_are_refused() {
    let stderr = refused(
        &small_spec(1000),
        &["--threads", "100000"],
        "--threads: at most",
    );
    assert!(stderr.contains("got 100000"), "{stderr}");
}

#[test]
fn lambda_one_sweeps_and_reports() {
    // τ = ∞ was written as an empty cell, which `acrl report` then refused.
    let dir = temp();
    let text = small_spec(1000).replace("tau = [1, 4]", "lambda = [0.5, 1.0]");
    let spec = write_spec(dir.path(), "l.toml", &text);
    let out = dir.path().join("out");
    acrl_ok(&sweep_args(
        spec.to_str().unwrap(),
        out.to_str().unwrap(),
        &[],
    ));
    let configs = std::fs::read_to_string(out.join("configs.csv")).unwrap();
    assert!(configs.lines().any(|l| l.contains(",inf,1,")), "{configs}");
    acrl_ok(&[
        "report",
        out.to_str().unwrap(),
        "--out",
        dir.path().join("report").to_str().unwrap(),
    ]);
}
