//! The episodic pendulum (`acrl run --episode-steps N`,
//! [`RunOptions::pendulum_episode_steps`]): against a loop written here from
//! its definition (episodes of N steps from the start state, never
//! re-initialised inside one, traces cleared at each start, r̄ and the
//! weights carried on), and the flag's errors.

use std::process::Command;

use acrl_envs::{Environment, Pendulum, StepContext};
use acrl_gpu_sweep::experiment::{
    Implementation, Length, Recording, RunOptions, RunSpec, Task, run_with_options,
};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Algorithm, Setting};

fn spec(steps: u64) -> RunSpec<f32> {
    let n = 1001;
    let cfg = AgentConfig::new(
        Algorithm::ACS,
        Setting::AverageReward,
        n,
        0.75f32,
        0.1 / 11.0,
        0.005 / 11.0,
        0.001 / 11.0,
    );
    RunSpec {
        task: Task::Pendulum,
        agent: cfg,
        seed: 3,
        run: 1,
        length: Length::Steps(steps),
        recording: Recording { bin_steps: 1000 },
    }
}

/// The definition, step by step, with the reference agent.
fn by_hand(spec: &RunSpec<f32>, episode_steps: u64) -> (u64, Vec<u64>) {
    let tiles = Task::Pendulum.tile_coder::<f32>();
    let mut agent = Agent::new(spec.agent).unwrap();
    let mut env = Pendulum::<f32>::new(None);
    let Length::Steps(steps) = spec.length else {
        unreachable!()
    };
    let mut lengths = Vec::new();
    let mut in_episode = 0;
    for t in 0..steps {
        if t % episode_steps == 0 {
            env.reset();
            agent.begin_episode();
            in_episode = 0;
        }
        let x = tiles.active(env.observation());
        let pi = agent.policy(&x);
        let a = pi.sample(gaussian::<f32>(DrawKey::new(
            spec.seed,
            spec.run,
            t as u32,
            Stream::Action,
        )));
        let o = env.step(
            a,
            StepContext {
                seed: spec.seed,
                run: spec.run,
                step: t as u32,
            },
        );
        let x_next = tiles.active(env.observation());
        let report = agent.update(&Transition {
            x: &x,
            a,
            r: o.reward,
            x_next: Some(&x_next),
        });
        assert!(report.diverged.is_none(), "step {t} diverged");
        in_episode += 1;
        if in_episode == episode_steps {
            lengths.push(in_episode);
        }
    }
    (agent.weights().fingerprint(), lengths)
}

#[test]
fn episodes_restart_from_the_start_state_with_cleared_traces() {
    let spec = spec(6000);
    let options = RunOptions {
        pendulum_episode_steps: Some(1500),
    };
    for implementation in [Implementation::Reference, Implementation::Fast] {
        let got = run_with_options(&spec, implementation, &options, &mut |_| {}).unwrap();
        let (fingerprint, lengths) = by_hand(&spec, 1500);
        assert_eq!(got.fingerprint, fingerprint, "{implementation:?}");
        let steps: Vec<u64> = got.episodes.iter().map(|e| e.steps).collect();
        assert_eq!(steps, lengths);
        assert!(got.episodes.iter().all(|e| !e.reached_terminal));
        assert_eq!(got.reward_bins.len(), 6);
    }
    // Not the paper's continuing pendulum, nor episodes without the clearing.
    let paper = run_with_options(
        &spec,
        Implementation::Fast,
        &RunOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    assert_ne!(paper.fingerprint, by_hand(&spec, 1500).0);
    assert!(paper.episodes.is_empty());
}

#[test]
fn episodes_of_other_tasks_or_of_zero_steps_are_refused() {
    let mut s = spec(100);
    let zero = RunOptions {
        pendulum_episode_steps: Some(0),
    };
    let e = run_with_options(&s, Implementation::Fast, &zero, &mut |_| {}).unwrap_err();
    assert_eq!(e.field, "pendulum_episode_steps");
    assert!(e.reason.contains("at least 1"), "{e}");
    s.task = Task::MountainCar;
    let some = RunOptions {
        pendulum_episode_steps: Some(10),
    };
    let e = run_with_options(&s, Implementation::Fast, &some, &mut |_| {}).unwrap_err();
    assert!(e.reason.contains("pendulum only"), "{e}");
}

fn acrl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_acrl"))
        .args(args)
        .output()
        .expect("the acrl binary runs")
}

#[test]
fn the_flag_runs_episodes_and_names_itself_in_its_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = acrl(&[
        "run",
        "--steps",
        "20000",
        "--episode-steps",
        "5000",
        "--no-progress",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(json["config"]["episode_steps"], 5000);
    assert_eq!(json["summary"]["episodes"], 4);
    for (args, message) in [
        (
            &["--episode-steps", "0"][..],
            "error: --episode-steps: must be at least 1, got 0",
        ),
        (
            &["--task", "mountain-car", "--episode-steps", "10"][..],
            "error: --episode-steps: applies to the pendulum only",
        ),
    ] {
        let mut all = vec!["run", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let o = acrl(&all);
        assert_eq!(o.status.code(), Some(2));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.starts_with(message), "{e}");
    }
}
