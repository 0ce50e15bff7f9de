//! RLPark compatibility: traces computed by RLPark's own Java classes
//! (`data/rlpark/`, see its README) replayed through the f64 reference.
//!
//! - tiles: every active index equal, including observations on tile edges
//!   (exactly and one ulp either side) and far outside the ranges;
//! - env: the pendulum's dynamics and reward, within a few ulps (Java's
//!   `Math.sin`/`cos` and Rust's std may differ in the last bit);
//! - agent: AC on the pendulum with RLPark's policy (ε = 1e-7) and trace
//!   threshold (1e-8): v, μ, σ, δ, r̄ and the weight sums within 1e-9 relative
//!   over 3000 steps, three pendulum re-initialisations included.

use acrl_envs::{Environment, Pendulum, StepContext};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::PolicyParams;
use acrl_reference::tiles::TileCoder;
use serde_json::Value;

fn lines(name: &str) -> Vec<Value> {
    let path = format!("{}/data/rlpark/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .enumerate()
        .map(|(i, l)| serde_json::from_str(l).unwrap_or_else(|e| panic!("{path}:{}: {e}", i + 1)))
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(f).collect()
}

fn indices(v: &Value) -> Vec<u32> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|i| i.as_u64().expect("index") as u32)
        .collect()
}

/// |a − b| ≤ rel·|b| + abs.
fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * b.abs() + abs
}

#[test]
fn tile_indices_equal_rlparks_on_edges_and_outside_the_ranges() {
    let trace = lines("tiles-pendulum.jsonl");
    let header = &trace[0];
    let ranges: Vec<(f64, f64)> = header["ranges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (f(&r[0]), f(&r[1])))
        .collect();
    let tc = TileCoder::paper_2d([ranges[0], ranges[1]]);
    assert_eq!(
        tc.n_features() as u64,
        header["n_features"].as_u64().unwrap()
    );
    let mut checked = 0;
    for (line, step) in trace.iter().enumerate().skip(1) {
        let obs = floats(&step["obs"]);
        let ours = tc.active(&obs);
        let theirs = indices(&step["x"]);
        assert_eq!(
            ours,
            theirs,
            "line {}: obs {obs:?} ({})",
            line + 1,
            step["case"]
        );
        checked += 1;
    }
    assert_eq!(checked, 1000);
}

#[test]
fn pendulum_dynamics_equal_rlparks_to_a_few_ulps() {
    let trace = lines("env-pendulum.jsonl");
    let mut env = Pendulum::<f64>::new(None);
    let ctx = StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let mut exact = 0;
    let mut worst = 0.0f64;
    for (line, step) in trace.iter().enumerate().skip(1) {
        env.set_observation(&floats(&step["obs"])).unwrap();
        let out = env.step(f(&step["a"]), ctx);
        let next = floats(&step["obs_next"]);
        let ours = env.observation();
        let r = f(&step["r"]);
        for (a, b) in ours.iter().zip(&next).chain([(&out.reward, &r)]) {
            assert!(
                close(*a, *b, 1e-12, 1e-15),
                "line {}: ours {a:e}, RLPark {b:e}",
                line + 1
            );
            worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            exact += (a.to_bits() == b.to_bits()) as usize;
        }
        assert!(!out.terminal);
    }
    println!(
        "pendulum: {exact} of {} values bit-equal, worst relative error {worst:e}",
        3 * 2000
    );
}

#[test]
fn average_reward_ac_replays_rlparks_run_within_1e_9() {
    let trace = lines("agent-pendulum-ac.jsonl");
    let h = &trace[0];
    assert_eq!(h["algorithm"], "AC");
    let mut cfg = AgentConfig::new(
        Algorithm::AC,
        Setting::AverageReward,
        h["n_features"].as_u64().unwrap() as usize,
        f(&h["lambda"]),
        f(&h["alpha_v"]),
        f(&h["alpha_u"]),
        f(&h["alpha_r"]),
    );
    cfg.gamma = f(&h["gamma"]);
    cfg.trace_threshold = f(&h["trace_threshold"]);
    cfg.policy = PolicyParams {
        mean_offset: f(&h["policy"]["mean_offset"]),
        sigma_scale: f(&h["policy"]["sigma_scale"]),
        sigma_epsilon: f(&h["policy"]["sigma_epsilon"]),
        sigma_min: f(&h["policy"]["sigma_min"]),
    };
    assert_eq!(cfg.policy, PolicyParams::rlpark());
    let mut agent = Agent::new(cfg).unwrap();
    let mut worst = [0.0f64; 8];
    let names = [
        "v",
        "mu",
        "sigma",
        "delta",
        "r_bar",
        "sum_v",
        "sum_u_mu",
        "sum_u_sigma",
    ];
    for (line, step) in trace.iter().enumerate().skip(1) {
        if step["episode_start"].as_bool().unwrap() {
            agent.begin_episode();
        }
        let x = indices(&step["x"]);
        let x_next = indices(&step["x_next"]);
        let report = agent.update(&Transition {
            x: &x,
            a: f(&step["a"]),
            r: f(&step["r"]),
            x_next: Some(&x_next),
        });
        assert!(report.diverged.is_none());
        let sums = agent.weights().sums();
        let ours = [
            report.v,
            report.mu,
            report.sigma,
            report.delta,
            report.r_bar,
            sums[0],
            sums[1],
            sums[2],
        ];
        for (k, name) in names.iter().enumerate() {
            let theirs = f(&step[*name]);
            // Sums are over 1001 weights in a different order: allow the
            // rounding of that many additions on the largest weight's scale.
            let abs = if name.starts_with("sum") {
                1e-15 * 1001.0
            } else {
                1e-300
            };
            assert!(
                close(ours[k], theirs, 1e-9, abs),
                "line {}: step {}: {name}: ours {:e}, RLPark {theirs:e}",
                line + 1,
                step["t"],
                ours[k]
            );
            worst[k] = worst[k].max((ours[k] - theirs).abs() / theirs.abs().max(1e-300));
        }
    }
    for (name, w) in names.iter().zip(worst) {
        println!("{name}: worst relative error {w:e}");
    }
}
