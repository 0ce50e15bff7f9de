//! The robot task in `acrl sweep`: the shipped transition spec runs exactly
//! the runs of `acrl robot transition` (the paper's agent), episode for
//! episode, and bad `[robot]` tables are refused naming the key and line.

mod sweep_support;

use acrl_envs::robot::{Contact, RobotConfig};
use acrl_gpu_sweep::experiment::{self, Implementation, RobotTask, Task};
use acrl_gpu_sweep::robot::learn::{self, RobotRunSpec};
use acrl_gpu_sweep::sweep::{configs, spec};
use acrl_reference::agent::AgentConfig;
use sweep_support::*;

const TRANSITION: &str = include_str!("../../specs/robot-transition.toml");

#[test]
fn the_transition_spec_is_the_papers_agent_and_experiment() {
    let s = spec::parse("robot-transition.toml", TRANSITION).unwrap();
    assert_eq!(
        s.task,
        Task::Robot(RobotTask {
            cycle_ms: 10,
            contact: Contact::Suspended,
            ground_after: Some(200),
        })
    );
    let cfgs = configs::enumerate(&s).unwrap();
    assert_eq!(cfgs.len(), 1);
    // Every constant of the agent, bit for bit (AgentConfig compares floats
    // by value; the paper's agent has no NaN).
    // AC-S has no w: the sweep leaves α_w at 0 where `paper_agent` ties it
    // to α_v, and neither is ever read.
    let run0 = cfgs[0].run_spec::<f32>(&s, 0);
    let paper = learn::paper_agent::<f32>();
    assert_eq!(
        run0.agent,
        AgentConfig {
            alpha_w: run0.agent.alpha_w,
            ..paper
        }
    );
}

/// Sweep runs (the CPU backend's `experiment::run`) against `acrl robot
/// transition`'s runs, and the reference implementation against both.
#[test]
fn sweep_runs_equal_robot_transition_runs_bit_for_bit() {
    let s = spec::parse("robot-transition.toml", TRANSITION).unwrap();
    let cfg = configs::enumerate(&s).unwrap().remove(0);
    let mut diverged = 0;
    for run in 0..8 {
        let mut run_spec = cfg.run_spec::<f32>(&s, run);
        run_spec.length = experiment::Length::Episodes(400);
        let swept = experiment::run(&run_spec).unwrap();
        let robot = learn::run::<f32>(
            &RobotRunSpec {
                robot: RobotConfig::new(10, Contact::Suspended),
                agent: learn::paper_agent(),
                switch_after: Some(200),
                episodes: 400,
                seed: 1,
                run,
            },
            Implementation::Fast,
            None,
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(swept.episodes.len(), robot.episodes.len(), "run {run}");
        for (k, (a, b)) in swept.episodes.iter().zip(&robot.episodes).enumerate() {
            assert_eq!(
                (a.total_reward.to_bits(), a.steps, a.reached_terminal),
                (b.total_reward.to_bits(), b.steps, b.reached),
                "run {run}, episode {k}"
            );
        }
        assert_eq!(swept.steps, robot.steps, "run {run}");
        assert_eq!(
            swept.diverged.map(|d| d.step),
            robot.diverged_at,
            "run {run}"
        );
        assert_eq!(swept.fingerprint, robot.fingerprint, "run {run}");
        diverged += usize::from(swept.diverged.is_some());
        if run < 2 {
            let reference =
                experiment::run_with_progress(&run_spec, Implementation::Reference, &mut |_| {})
                    .unwrap();
            assert_eq!(reference, swept, "run {run}: reference against fast");
        }
    }
    // The contact switch matters: without it the runs differ after episode 200.
    let mut ground = cfg.run_spec::<f32>(&s, 1);
    ground.length = experiment::Length::Episodes(220);
    let with_switch = experiment::run(&ground).unwrap();
    if let Task::Robot(r) = &mut ground.task {
        r.ground_after = None;
    }
    let without = experiment::run(&ground).unwrap();
    assert_eq!(with_switch.episodes[..200], without.episodes[..200]);
    assert_ne!(with_switch.episodes[200..], without.episodes[200..]);
    assert!(diverged < 8, "every run diverged");
}

fn robot_spec(robot_table: &str) -> String {
    format!(
        r#"task = "robot"
algorithms = ["AC-S"]
runs = 2
seed = 1

[length]
episodes = 3

[grid]
alpha_v = [1]
alpha_u = [0.1]
lambda = [0.7]
{robot_table}"#
    )
}

fn refused(text: &str, line: usize, key: &str, words: &str) {
    let dir = temp();
    let path = write_spec(dir.path(), "bad.toml", text);
    let out_dir = dir.path().join("out");
    let out = acrl(&sweep_args(
        path.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(!out_dir.exists());
    let want = format!("bad.toml:{line}: key `{key}`: ");
    assert!(stderr.contains(&want), "want `{want}` in: {stderr}");
    assert!(stderr.contains(words), "want `{words}` in: {stderr}");
}

#[test]
fn bad_robot_tables_are_refused_naming_key_and_line() {
    refused(
        &robot_spec("[robot]\ncycle_ms = 0\n"),
        14,
        "robot.cycle_ms",
        "must be in 1..=1000, got 0",
    );
    refused(
        &robot_spec("[robot]\ncontact = \"floor\"\n"),
        14,
        "robot.contact",
        "unknown contact `floor`",
    );
    refused(
        &robot_spec("[robot]\nground_after = 5\n"),
        14,
        "robot.ground_after",
        "starts on the ground",
    );
    refused(
        &robot_spec("[robot]\ncontact = \"suspended\"\nground_after = 0\n"),
        15,
        "robot.ground_after",
        "must be at least 1 episode",
    );
    refused(
        &robot_spec("[robot]\nspeed = 3\n"),
        14,
        "robot.speed",
        "unknown key",
    );
    refused(
        &robot_spec("[record]\nbin_steps = 10\n"),
        14,
        "record.bin_steps",
        "applies to the pendulum only (robot's curve is per episode)",
    );
    refused(
        &robot_spec("").replace("lambda = [0.7]", "lambda = [0.7]\nalpha_r = [0.1]"),
        13,
        "grid.alpha_r",
        "robot is a starting-state task",
    );
    let pendulum = small_spec(1000) + "\n[robot]\ncycle_ms = 10\n";
    refused(&pendulum, 18, "robot", "applies to `task = \"robot\"` only");
}

#[test]
fn a_robot_sweep_writes_its_results() {
    let dir = temp();
    let path = write_spec(
        dir.path(),
        "robot.toml",
        &robot_spec(
            "[robot]\ncycle_ms = 250\n\n[options]\ngamma = 0.99\nsigma_scaling = \"mean\"\n\
             sigma0 = 40\nsigma_min = 1\ntrace_threshold = 1e-8\n",
        ),
    );
    let out_dir = dir.path().join("out");
    let out = acrl(&sweep_args(
        path.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The robot's best configuration is chosen by return (the reward
    // charges the current), not by steps as mountain car's.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("best AC-S: config 0") && stdout.contains("mean return per episode -"),
        "{stdout}"
    );
    let instances = std::fs::read_to_string(out_dir.join("instances.csv")).unwrap();
    assert_eq!(instances.lines().count(), 3, "{instances}");
    let summary = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"task\": \"robot\""), "{summary}");
}
