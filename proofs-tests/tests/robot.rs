//! The robot experiments of Section VI (`acrl_gpu_sweep::robot`): the sparse
//! trace path equals the dense definition bit for bit on the real robot
//! features, runs are reproducible, and a CI-sized transition experiment
//! shows the paper's Fig. 2 (right) pattern: σ rises after the robot is put on
//! the ground and the return then recovers.

use acrl_envs::robot::{Contact, RobotConfig};
use acrl_gpu_sweep::experiment::Implementation;
use acrl_gpu_sweep::robot::learn::{self, EpisodeRecord, RobotRunResult, RobotRunSpec};

fn transition_spec(run: u32, episodes: u64, switch: u64) -> RobotRunSpec<f32> {
    RobotRunSpec {
        robot: RobotConfig::new(10, Contact::Suspended),
        agent: learn::paper_agent(),
        switch_after: Some(switch),
        episodes,
        seed: 1,
        run,
    }
}

fn go(spec: &RobotRunSpec<f32>, implementation: Implementation) -> RobotRunResult {
    learn::run(spec, implementation, None, &mut |_| {}).expect("the paper's robot run starts")
}

fn bits(e: &EpisodeRecord) -> [u64; 6] {
    [
        e.steps,
        e.total_reward.to_bits(),
        e.sum_current_sq.to_bits(),
        e.sigma_start.to_bits(),
        e.sigma_mean.to_bits(),
        e.energy.to_bits(),
    ]
}

/// The reference agent (dense traces, threshold applied element by element)
/// and the fast agent's sparse path (only non-zero trace entries touched)
/// give the same episodes and final weights, bit for bit, over a transition
/// run of 1,500 steps (300 episodes) on the 50,001 robot features.
#[test]
fn dense_and_sparse_traces_agree_bit_for_bit_on_the_robot() {
    let spec = transition_spec(0, 300, 150);
    let dense = go(&spec, Implementation::Reference);
    let sparse = go(&spec, Implementation::Fast);
    assert!(
        dense.steps >= 1500,
        "too short to mean much: {} steps",
        dense.steps
    );
    assert_eq!(dense.episodes.len(), sparse.episodes.len());
    for (k, (d, s)) in dense.episodes.iter().zip(&sparse.episodes).enumerate() {
        assert_eq!(bits(d), bits(s), "episode {k}: dense {d:?}, sparse {s:?}");
    }
    assert_eq!(
        dense.fingerprint, sparse.fingerprint,
        "final weights differ: {:016x} vs {:016x}",
        dense.fingerprint, sparse.fingerprint
    );
    assert_eq!(dense.steps, sparse.steps);
}

/// The same spec twice gives the same result; another run number another.
#[test]
fn robot_runs_are_reproducible() {
    let a = go(&transition_spec(3, 40, 20), Implementation::Fast);
    let b = go(&transition_spec(3, 40, 20), Implementation::Fast);
    let c = go(&transition_spec(4, 40, 20), Implementation::Fast);
    assert_eq!(a, b);
    assert_ne!(a.fingerprint, c.fingerprint);
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Fig. 2 (right) in small: 20 runs of 400 episodes, on the ground after
/// episode 200. Over the runs that did not diverge (the median, since a few
/// runs park the mean beyond the command bound where σ drifts freely): the
/// mean σ of an episode is larger in the 5 episodes after the switch than in
/// the 20 before, the return drops, and in episodes 301–400 it is better than
/// just after the switch by more than 10%. (`docs/robot.md` has the full 800-episode numbers.)
#[test]
fn sigma_rises_after_the_switch_and_the_return_recovers() {
    let results: Vec<RobotRunResult> = (0..20)
        .map(|run| go(&transition_spec(run, 400, 200), Implementation::Fast))
        .filter(|r| r.episodes.len() == 400)
        .collect();
    assert!(results.len() >= 15, "{} of 20 runs finished", results.len());
    let window = |lo: usize, hi: usize, f: fn(&EpisodeRecord) -> f64| {
        median(
            results
                .iter()
                .map(|r| r.episodes[lo..hi].iter().map(f).sum::<f64>() / (hi - lo) as f64)
                .collect(),
        )
    };
    let sigma = |e: &EpisodeRecord| e.sigma_mean;
    let ret = |e: &EpisodeRecord| e.total_reward;
    let (sigma_before, sigma_after) = (window(180, 200, sigma), window(200, 205, sigma));
    assert!(
        sigma_after > 2.0 * sigma_before,
        "σ before the switch {sigma_before}, after {sigma_after}"
    );
    let (before, after, late) = (
        window(180, 200, ret),
        window(200, 205, ret),
        window(300, 400, ret),
    );
    assert!(after < before, "return before {before}, just after {after}");
    assert!(
        late - after > 0.1 * after.abs(),
        "return just after {after}, episodes 301–400 {late} (before {before})"
    );
}
