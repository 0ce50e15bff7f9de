//! RLPark compatibility: traces computed by RLPark's own Java classes
//! (`data/rlpark/` and `data/rlpark/variants/`, see their READMEs) replayed
//! through the f64 reference.
//!
//! - tiles: every active index equal, including observations on tile edges
//!   (exactly and one ulp either side) and far outside the ranges;
//! - env: the pendulum's dynamics and reward, within a few ulps (Java's
//!   `Math.sin`/`cos` and Rust's std may differ in the last bit);
//! - agent: AC on the pendulum with RLPark's policy (ε = 1e-7) and trace
//!   threshold (1e-8): v, δ, r̄, `sum_v` bit for bit, μ, σ and the actor's
//!   sums within 1e-9 relative over 3000 steps, three pendulum
//!   re-initialisations included;
//! - more agent runs (`NormalDistributionScaled`: AC-S; `NormalDistributionSkewed`:
//!   mean-only σ² scaling; `ActorCritic` in the starting-state setting on the
//!   pendulum and on mountain car, goals and time limits included), the
//!   mountain car's dynamics and its tile indices ([`agent_replay`] says which
//!   fields are bit for bit and why the others are within 1e-9).

use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::{PolicyParams, SigmaScaling};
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

/// The reported values of an agent step, in the trace format's names.
const AGENT_FIELDS: [&str; 8] = [
    "v",
    "mu",
    "sigma",
    "delta",
    "r_bar",
    "sum_v",
    "sum_u_mu",
    "sum_u_sigma",
];

/// What a replay met, for the coverage assertions.
#[derive(Debug, Default)]
struct Replayed {
    steps: usize,
    episode_starts: usize,
    terminal: usize,
    truncated: usize,
    resets: usize,
}

/// The configuration an agent trace's header states (RLPark's constants:
/// ε = 1e-7, θ = 1e-8, μ0 = 0, σ0 = 1).
fn agent_config(h: &Value) -> AgentConfig<f64> {
    let algorithm = Algorithm::from_name(h["algorithm"].as_str().unwrap()).unwrap();
    let setting = Setting::from_name(h["setting"].as_str().unwrap()).unwrap();
    let mut cfg = AgentConfig::new(
        algorithm,
        setting,
        h["n_features"].as_u64().unwrap() as usize,
        f(&h["lambda"]),
        f(&h["alpha_v"]),
        f(&h["alpha_u"]),
        f(&h["alpha_r"]),
    );
    cfg.sigma_scaling = SigmaScaling::from_name(h["sigma_scaling"].as_str().unwrap()).unwrap();
    cfg.gamma = f(&h["gamma"]);
    cfg.trace_threshold = f(&h["trace_threshold"]);
    cfg.policy = PolicyParams {
        mean_offset: f(&h["policy"]["mean_offset"]),
        sigma_scale: f(&h["policy"]["sigma_scale"]),
        sigma_epsilon: f(&h["policy"]["sigma_epsilon"]),
        sigma_min: f(&h["policy"]["sigma_min"]),
    };
    assert_eq!(cfg.policy, PolicyParams::rlpark());
    assert_eq!(cfg.trace_threshold, 1e-8);
    assert_eq!(f(&h["initial"]["r_bar"]), 0.0);
    cfg
}

/// Replays an RLPark agent trace through the f64 reference agent, feeding
/// the recorded `episode_start`, `x`, `a`, `r` and `x_next` (`null`: the goal,
/// absorbing), and compares every reported value: those named in `bits`
/// bit for bit, the others within 1e-9 relative (the trace format's f64
/// default). The sums get an absolute floor of 1001 roundings on the weights'
/// scale, since a sum near 0 by cancellation has no relative precision.
///
/// Why only some are bit for bit: the critic's values (v, δ, r̄, `sum_v`)
/// are formed from recorded inputs by the same operations in the same order
/// in RLPark and here (δ = ((r − r̄) + γ·v′) − v, dot products in the order of
/// x from 0, e ← (γλ)·e + x then the 1e-8 threshold, v_i += (α_v·δ)·e_i) and
/// involve no transcendental function. σ = exp(u_σ·x)·σ0 + ε goes through
/// Java's `Math.exp`, which is allowed 1 ulp of error and need not agree with
/// Rust's `f64::exp` in the last bit; that bit reaches u_σ through σ's
/// compatible feature and, without σ² scaling of the mean, u_μ through
/// (a − μ)/σ². With the mean scaled (`NormalDistributionScaled`,
/// `NormalDistributionSkewed`) the mean's feature is (a − μ), no σ in it, so
/// μ and `sum_u_mu` are bit for bit too.
fn agent_replay(name: &str, bits: &[&str]) -> Replayed {
    let trace = lines(name);
    let h = &trace[0];
    let mut agent = Agent::new(agent_config(h)).unwrap();
    let mut seen = Replayed::default();
    let mut worst = [0.0f64; 8];
    let mut equal = [0usize; 8];
    let mut episode_over = false;
    for (line, step) in trace.iter().enumerate().skip(1) {
        let at = || format!("{name}:{}: step {}", line + 1, step["t"]);
        let start = step["episode_start"].as_bool().unwrap();
        // A new episode follows the goal or a time limit, and only those.
        assert_eq!(start, episode_over || line == 1, "{}", at());
        if start {
            agent.begin_episode();
            seen.episode_starts += 1;
        }
        let x = indices(&step["x"]);
        let x_next = (!step["x_next"].is_null()).then(|| indices(&step["x_next"]));
        let truncated = step["truncated"].as_bool().unwrap_or(false);
        assert!(!(truncated && x_next.is_none()), "{}", at());
        seen.terminal += x_next.is_none() as usize;
        seen.truncated += truncated as usize;
        seen.resets += step["reset"].as_bool().unwrap_or(false) as usize;
        episode_over = truncated || x_next.is_none();
        let report = agent.update(&Transition {
            x: &x,
            a: f(&step["a"]),
            r: f(&step["r"]),
            x_next: x_next.as_deref(),
        });
        assert!(report.diverged.is_none(), "{}", at());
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
        for (k, field) in AGENT_FIELDS.iter().enumerate() {
            let theirs = f(&step[*field]);
            if bits.contains(field) {
                assert_eq!(
                    ours[k].to_bits(),
                    theirs.to_bits(),
                    "{}: {field}: ours {:e}, RLPark {theirs:e} (expected bit for bit)",
                    at(),
                    ours[k]
                );
            } else {
                let abs = if field.starts_with("sum") {
                    1e-15 * 1001.0
                } else {
                    1e-300
                };
                assert!(
                    close(ours[k], theirs, 1e-9, abs),
                    "{}: {field}: ours {:e}, RLPark {theirs:e}",
                    at(),
                    ours[k]
                );
            }
            worst[k] = worst[k].max((ours[k] - theirs).abs() / theirs.abs().max(1e-300));
            equal[k] += (ours[k].to_bits() == theirs.to_bits()) as usize;
        }
        seen.steps += 1;
    }
    for (k, field) in AGENT_FIELDS.iter().enumerate() {
        println!(
            "{name}: {field}: {} of {} bit-equal, worst relative error {:e}",
            equal[k], seen.steps, worst[k]
        );
    }
    println!("{name}: {seen:?}");
    seen
}

/// The critic's values: bit for bit in every trace (see [`agent_replay`]).
const CRITIC: [&str; 4] = ["v", "delta", "r_bar", "sum_v"];

#[test]
fn average_reward_ac_replays_rlparks_run_within_1e_9() {
    let h = &lines("agent-pendulum-ac.jsonl")[0];
    assert_eq!(h["algorithm"], "AC");
    assert_eq!(h["sigma_scaling"], "none");
    let seen = agent_replay("agent-pendulum-ac.jsonl", &CRITIC);
    assert_eq!(seen.steps, 3000);
    assert_eq!(seen.resets, 3);
}

#[test]
fn ac_s_replays_rlparks_normal_distribution_scaled() {
    let h = &lines("variants/agent-pendulum-ac-s-scaled.jsonl")[0];
    assert_eq!(h["algorithm"], "AC-S");
    assert_eq!(h["sigma_scaling"], "both");
    assert_eq!(h["setting"], "average-reward");
    assert!(
        h["rlpark"]
            .as_str()
            .unwrap()
            .contains("NormalDistributionScaled(")
    );
    let bits = [&CRITIC[..], &["mu", "sum_u_mu"]].concat();
    let seen = agent_replay("variants/agent-pendulum-ac-s-scaled.jsonl", &bits);
    assert_eq!((seen.steps, seen.resets, seen.episode_starts), (200, 2, 1));
}

#[test]
fn mean_only_scaling_replays_rlparks_normal_distribution_skewed() {
    let h = &lines("variants/agent-pendulum-ac-s-skewed.jsonl")[0];
    assert_eq!(h["algorithm"], "AC");
    assert_eq!(h["sigma_scaling"], "mean");
    assert_eq!(h["setting"], "average-reward");
    assert!(
        h["rlpark"]
            .as_str()
            .unwrap()
            .contains("NormalDistributionSkewed(")
    );
    let bits = [&CRITIC[..], &["mu", "sum_u_mu"]].concat();
    let seen = agent_replay("variants/agent-pendulum-ac-s-skewed.jsonl", &bits);
    assert_eq!((seen.steps, seen.resets, seen.episode_starts), (200, 2, 1));
}

#[test]
fn starting_state_ac_replays_rlparks_actor_critic_on_the_pendulum() {
    let h = &lines("variants/agent-pendulum-ac-starting-state.jsonl")[0];
    assert_eq!(h["algorithm"], "AC");
    assert_eq!(h["setting"], "starting-state");
    assert!(f(&h["gamma"]) < 1.0 && f(&h["alpha_r"]) == 0.0);
    assert!(
        h["rlpark"]
            .as_str()
            .unwrap()
            .contains("ActorCritic(critic, actor)")
    );
    let seen = agent_replay("variants/agent-pendulum-ac-starting-state.jsonl", &CRITIC);
    // Four 50-step episodes, each cut by Runner's time limit (bootstrapped).
    assert_eq!((seen.steps, seen.episode_starts), (200, 4));
    assert_eq!((seen.truncated, seen.terminal), (4, 0));
}

#[test]
fn mountain_car_ac_replays_rlparks_run_with_goals_and_time_limits() {
    let h = &lines("variants/agent-mountain-car-ac.jsonl")[0];
    assert_eq!(h["algorithm"], "AC");
    assert_eq!(h["setting"], "starting-state");
    assert_eq!(h["env"], "mountain-car");
    assert!(
        h["rlpark"]
            .as_str()
            .unwrap()
            .contains("ActorCritic(critic, actor)")
    );
    let seen = agent_replay("variants/agent-mountain-car-ac.jsonl", &CRITIC);
    assert_eq!(seen.steps, 300);
    // Episodes ending at the goal (x_next null) and at the time limit.
    assert!(seen.terminal >= 2 && seen.truncated >= 2, "{seen:?}");
}

#[test]
fn mountain_car_dynamics_equal_rlparks_to_a_few_ulps() {
    let trace = lines("variants/env-mountain-car.jsonl");
    assert_eq!(trace[0]["env"], "mountain-car");
    // No time limit: the trace holds RLPark's MountainCar without one.
    let mut env = MountainCar::<f64>::new(u32::MAX, TimeLimit::Truncate);
    let ctx = StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let (mut exact, mut worst, mut terminal, mut wall, mut v_bound, mut clipped) =
        (0, 0.0f64, 0, 0, 0, 0);
    for (line, step) in trace.iter().enumerate().skip(1) {
        env.set_observation(&floats(&step["obs"])).unwrap();
        let a = f(&step["a"]);
        let out = env.step(a, ctx);
        let next = floats(&step["obs_next"]);
        let ours = env.observation();
        // The reward is −1 on every step, the goal's included: exact.
        assert_eq!(
            out.reward.to_bits(),
            f(&step["r"]).to_bits(),
            "line {}",
            line + 1
        );
        assert_eq!(
            out.terminal,
            step["terminal"].as_bool().unwrap(),
            "line {}",
            line + 1
        );
        assert!(!out.truncated);
        // Java's Math.cos and Rust's may differ in the last bit.
        for (a, b) in ours.iter().zip(&next) {
            assert!(
                close(*a, *b, 1e-12, 1e-15),
                "line {}: ours {a:e}, RLPark {b:e}",
                line + 1
            );
            worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            exact += (a.to_bits() == b.to_bits()) as usize;
        }
        terminal += out.terminal as usize;
        wall += (next[0] == -1.2 && next[1] == 0.0) as usize;
        v_bound += (next[1].abs() == 0.07) as usize;
        clipped += (a.abs() > 1.0) as usize;
    }
    let n = trace.len() - 1;
    println!(
        "mountain car: {exact} of {} values bit-equal, worst relative error {worst:e}",
        2 * n
    );
    println!(
        "{n} steps: {terminal} at the goal, {wall} at the left wall, {v_bound} at the velocity bound, {clipped} actions clipped"
    );
    assert!(terminal >= 1 && wall >= 1 && v_bound >= 1 && clipped >= 1);
}

#[test]
fn tile_indices_over_mountain_car_ranges_equal_rlparks() {
    let trace = lines("variants/tiles-mountain-car.jsonl");
    let header = &trace[0];
    let ranges: Vec<(f64, f64)> = header["ranges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (f(&r[0]), f(&r[1])))
        .collect();
    let env = MountainCar::<f64>::paper();
    assert_eq!(ranges, env.observation_ranges());
    let tc = TileCoder::paper_2d([ranges[0], ranges[1]]);
    assert_eq!(
        tc.n_features() as u64,
        header["n_features"].as_u64().unwrap()
    );
    for (line, step) in trace.iter().enumerate().skip(1) {
        let obs = floats(&step["obs"]);
        assert_eq!(
            tc.active(&obs),
            indices(&step["x"]),
            "line {}: obs {obs:?} ({})",
            line + 1,
            step["case"]
        );
    }
    assert_eq!(trace.len() - 1, 300);
}
