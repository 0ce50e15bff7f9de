//! `acrl sweep --backend wgpu --adapter fallback` (lavapipe) writes the CPU
//! backend's result files byte for byte; with passthrough forbidden it says
//! it cannot promise that and records the measured gap in `timing.json`.
//! `ACRL_TEST_ADAPTER` (`--adapter`'s spelling) runs them on another adapter
//! (scripts/device-check.sh).

mod sweep_support;
mod wgpu_support;

use sweep_support::*;

fn wgpu_args<'a>(spec: &'a str, out: &'a str, adapter: &'a str) -> Vec<&'a str> {
    let mut args = sweep_args(spec, out, &["--adapter", adapter]);
    args[3] = "wgpu";
    args
}

/// Sweeps `spec` on the CPU backend into `dir/cpu` and on the test adapter
/// (lavapipe unless `ACRL_TEST_ADAPTER` names another) into `dir/gpu`,
/// checks that the result files are byte-identical, and returns the wgpu
/// directory. `env` is set for the wgpu sweep.
fn lavapipe_equals_cpu_with(
    dir: &std::path::Path,
    spec: &std::path::Path,
    env: &[(&str, &str)],
) -> std::path::PathBuf {
    let name = wgpu_support::test_device()
        .expect("the caller checked the device")
        .info
        .name;
    let (adapter, _) = wgpu_support::test_adapter();
    let (cpu, gpu) = (dir.join("cpu"), dir.join("gpu"));
    acrl_ok(&sweep_args(
        spec.to_str().unwrap(),
        cpu.to_str().unwrap(),
        &[],
    ));
    let args = wgpu_args(spec.to_str().unwrap(), gpu.to_str().unwrap(), &adapter);
    let out = acrl_command(&args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(&name), "`{name}` not in stdout: {stdout}");
    assert_same_results(&cpu, &gpu);
    gpu
}

fn lavapipe_equals_cpu(dir: &std::path::Path, spec: &std::path::Path) -> std::path::PathBuf {
    lavapipe_equals_cpu_with(dir, spec, &[])
}

#[test]
fn lavapipe_sweep_files_equal_the_cpu_sweep_files() {
    if wgpu_support::test_device().is_none() {
        return;
    }
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(3000));
    let gpu = lavapipe_equals_cpu(dir.path(), &spec);
    let timing = std::fs::read_to_string(gpu.join("timing.json")).unwrap();
    assert!(timing.contains("\"measured_gap_vs_cpu\": null"), "{timing}");
}

/// The hardware layout (layout D of docs/gpu.md: 32 invocations per
/// instance), forced on the test adapter with its workgroup-memory gather,
/// writes the CPU backend's files byte for byte; `acrl devices` names it.
#[test]
fn the_hardware_layout_forced_on_lavapipe_writes_the_cpu_sweep_files() {
    if wgpu_support::test_device().is_none() {
        return;
    }
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(3000));
    lavapipe_equals_cpu_with(dir.path(), &spec, &[("ACRL_WGPU_LAYOUT", "32-workgroup")]);
    let (adapter, _) = wgpu_support::test_adapter();
    let run = |args: &[&str]| {
        let out = acrl_command(args)
            .env("ACRL_WGPU_LAYOUT", "32-workgroup")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let devices = run(&["devices"]);
    assert!(
        devices.contains("layout 32-workgroup, 32 invocations per instance, 8 slots each"),
        "{devices}"
    );
    // A shuffle layout wider than lavapipe's subgroups is refused, naming why.
    let out = acrl_command(&wgpu_args(
        spec.to_str().unwrap(),
        dir.path().join("refused").to_str().unwrap(),
        &adapter,
    ))
    .env("ACRL_WGPU_LAYOUT", "32")
    .output()
    .unwrap();
    if wgpu_support::test_adapter().0 == "fallback" {
        assert_refused(&out, "the layout 32 needs at least 32");
    }
}

#[test]
fn without_passthrough_the_gap_is_measured_and_reported() {
    if wgpu_support::test_device().is_none() {
        return;
    }
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(3000));
    let gpu = dir.path().join("gpu");
    let (adapter, _) = wgpu_support::test_adapter();
    let mut cmd = acrl_command(&wgpu_args(
        spec.to_str().unwrap(),
        gpu.to_str().unwrap(),
        &adapter,
    ));
    let out = cmd.env("ACRL_WGPU_NO_PASSTHROUGH", "1").output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(stderr.contains("cannot promise"), "stderr: {stderr}");
    // It says which threat broke the promise: passthrough forbidden, and on
    // lavapipe Mesa's rewrite of (a + b) − a, named by its check.
    assert!(
        stderr.contains("SPIR-V passthrough forbidden (ACRL_WGPU_NO_PASSTHROUGH=1)"),
        "stderr: {stderr}"
    );
    if wgpu_support::test_adapter().0 == "fallback" {
        assert!(
            stderr.contains("`no reassociation ((a + b) − a as written)` (input "),
            "stderr: {stderr}"
        );
    }
    assert!(
        stderr.contains("sampled instances rerun on the CPU"),
        "stderr: {stderr}"
    );
    let timing: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(gpu.join("timing.json")).unwrap()).unwrap();
    let gap = &timing["measured_gap_vs_cpu"];
    assert!(!gap["sampled"].as_array().unwrap().is_empty(), "{timing}");
    let summary = std::fs::read_to_string(gpu.join("summary.json")).unwrap();
    assert!(summary.contains("\"bit_exact\": false"), "{summary}");
}

/// The shipped robot transition spec with `runs`, `ground_after` and
/// `episodes` replaced.
fn robot_spec(runs: u32, ground_after: u64, episodes: u32) -> String {
    let text = include_str!("../../specs/robot-transition.toml")
        .replace("runs = 20", &format!("runs = {runs}"))
        .replace(
            "ground_after = 200",
            &format!("ground_after = {ground_after}"),
        )
        .replace("episodes = 800", &format!("episodes = {episodes}"));
    for key in [
        format!("runs = {runs}"),
        format!("ground_after = {ground_after}"),
        format!("episodes = {episodes}"),
    ] {
        assert!(text.contains(&key), "the spec no longer has `{key}`");
    }
    text
}

#[test]
fn lavapipe_robot_sweep_files_equal_the_cpu_sweep_files() {
    if wgpu_support::test_device().is_none() {
        return;
    }
    let dir = temp();
    let text = robot_spec(3, 10, 25);
    let spec = write_spec(dir.path(), "robot.toml", &text);
    lavapipe_equals_cpu(dir.path(), &spec);
}

#[test]
fn a_robot_switch_beyond_the_kernels_counters_is_refused_naming_the_instance() {
    if wgpu_support::test_device().is_none() {
        return;
    }
    let dir = temp();
    let text = robot_spec(1, 5_000_000_000, 3);
    let spec = write_spec(dir.path(), "robot.toml", &text);
    let gpu = dir.path().join("gpu");
    let (adapter, _) = wgpu_support::test_adapter();
    let out = acrl(&wgpu_args(
        spec.to_str().unwrap(),
        gpu.to_str().unwrap(),
        &adapter,
    ));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(
        stderr.contains(
            "instance 0: ground_after 5000000000 does not fit the kernel's 32-bit counter"
        ),
        "stderr: {stderr}"
    );
    assert!(
        !gpu.join("summary.json").exists(),
        "no summary for a failed sweep"
    );
}
