//! Identities between the algorithms (Section III-B):
//! - AC with α_v = 0 is A, bit for bit, on whole learning runs of both tasks,
//!   with the fast agent (`experiment::run`) and with the reference
//!   [`Agent`] itself (`Implementation::Reference`), so that the identity is
//!   shown for the definition and not only for the implementation checked
//!   against it;
//! - λ = 0 is one-step actor–critic, checked against an independent
//!   one-step implementation written here from the paper's listing;
//! - in the starting-state setting, traces reset: an episode's updates do not
//!   depend on the episodes before it, given the same weights.

use acrl_gpu_sweep::experiment::{
    Implementation, Length, Recording, RunSpec, Task, run_with_progress,
};
use acrl_proofs_tests::{N_FEATURES, active_features};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::{Gaussian, SigmaScaling, dot_active};
use acrl_reference::{Real, TileCoder};
use proptest::prelude::*;

fn spec<R: Real>(task: Task, algorithm: Algorithm, alpha_v: f64) -> RunSpec<R> {
    let tiles: TileCoder<R> = task.tile_coder();
    let m = tiles.n_active() as f64;
    let mut agent = AgentConfig::new(
        algorithm,
        task.setting(),
        tiles.n_features(),
        R::from_f64(0.75),
        R::from_f64(alpha_v / m),
        R::from_f64(0.05 / m),
        R::from_f64(if task == Task::Pendulum {
            0.01 / m
        } else {
            0.0
        }),
    );
    agent.alpha_w = R::from_f64(0.1 / m);
    let length = match task {
        Task::Pendulum => Length::Steps(20_000),
        Task::MountainCar => Length::Episodes(2),
        Task::Robot(_) => unreachable!("the identities are checked on the Section V tasks"),
    };
    RunSpec {
        task,
        agent,
        seed: 7,
        run: 3,
        length,
        recording: Recording { bin_steps: 1000 },
    }
}

fn a_equals_ac_without_critic<R: Real>(implementation: Implementation) {
    let run = |spec: &RunSpec<R>| run_with_progress(spec, implementation, &mut |_| {});
    for task in Task::ALL {
        let a = run(&spec::<R>(task, Algorithm::A, 0.0)).unwrap();
        let ac = run(&spec::<R>(task, Algorithm::AC, 0.0)).unwrap();
        assert_eq!(
            a,
            ac,
            "{} in {} ({implementation:?}): A differs from AC with α_v = 0",
            task.name(),
            R::NAME
        );
        assert!(a.steps > 1000);
        // …and the critic matters: AC with α_v > 0 is a different run.
        let critic = run(&spec::<R>(task, Algorithm::AC, 0.1)).unwrap();
        assert_ne!(a.fingerprint, critic.fingerprint);
    }
}

#[test]
fn ac_with_zero_critic_step_is_a_bit_for_bit_f32() {
    a_equals_ac_without_critic::<f32>(Implementation::Fast);
}

#[test]
fn ac_with_zero_critic_step_is_a_bit_for_bit_f64() {
    a_equals_ac_without_critic::<f64>(Implementation::Fast);
}

/// The same identity on the reference [`Agent`], the definition: a mistake
/// in its critic (say, stepping v with α_u) would pass the fast-agent test
/// above.
#[test]
fn reference_ac_with_zero_critic_step_is_a_bit_for_bit_f32() {
    a_equals_ac_without_critic::<f32>(Implementation::Reference);
}

#[test]
fn reference_ac_with_zero_critic_step_is_a_bit_for_bit_f64() {
    a_equals_ac_without_critic::<f64>(Implementation::Reference);
}

/// One-step actor–critic from the paper's listing with λ = 0, sparse:
/// δ = r − r̄ + γ v·x′ − v·x; r̄ += α_r δ; v[x] += α_v δ; u[x] += α_u δ ψ,
/// ψ's entries below the trace floor taken as 0 (departures #14).
#[derive(Clone)]
struct OneStep {
    v: Vec<f64>,
    u_mu: Vec<f64>,
    u_sigma: Vec<f64>,
    r_bar: f64,
}

proptest! {
    #[test]
    fn prop_lambda_zero_is_one_step_actor_critic(
        states in proptest::collection::vec((active_features(), -2.0..2.0f64, -2.0..2.0f64), 2..40),
        gamma in 0.0..=1.0f64,
        scaling in prop::sample::select(vec![SigmaScaling::None, SigmaScaling::Both, SigmaScaling::MeanOnly]),
    ) {
        let (alpha_v, alpha_u, alpha_r) = (0.2, 0.05, 0.01);
        let mut cfg = AgentConfig::new(Algorithm::AC, Setting::AverageReward, N_FEATURES, 0.0, alpha_v, alpha_u, alpha_r);
        cfg.gamma = gamma;
        cfg.sigma_scaling = scaling;
        let mut agent = Agent::new(cfg).unwrap();
        let mut one = OneStep { v: vec![0.0; N_FEATURES], u_mu: vec![0.0; N_FEATURES], u_sigma: vec![0.0; N_FEATURES], r_bar: 0.0 };
        for t in 0..states.len() - 1 {
            // The action is sampled from the policy (z the standard normal draw).
            let (x, z, r) = (&states[t].0, states[t].1, states[t].2);
            let x_next = &states[t + 1].0;
            let pi = Gaussian::at(&one.u_mu, &one.u_sigma, x, &cfg.policy);
            let a = pi.sample(z);
            let report = agent.update(&Transition { x, a, r, x_next: Some(x_next) });
            if report.diverged.is_some() {
                // σ collapsed and the agent stopped; the one-step learner
                // has no such rule, so compare up to here.
                break;
            }

            // With λ = 0 the actor's traces are ψ at x, less the entries
            // below the trace floor (departures #14): ψ_σ = σ²(z² − 1) under
            // σ² scaling is subnormal once σ has collapsed.
            let floored = |e: f64| if e.abs() < <f64 as Real>::TRACE_FLOOR { 0.0 } else { e };
            let psi = pi.compatible(a, scaling);
            let (psi_mean, psi_sigma) = (floored(psi.mean), floored(psi.sigma));
            let delta = ((r - one.r_bar) + gamma * dot_active(&one.v, x_next)) - dot_active(&one.v, x);
            one.r_bar += alpha_r * delta;
            for &i in x {
                let i = i as usize;
                one.v[i] += alpha_v * delta;
                one.u_mu[i] += (alpha_u * delta) * psi_mean;
                one.u_sigma[i] += (alpha_u * delta) * psi_sigma;
            }
        }
        let w = agent.weights();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(&w.v), bits(&one.v));
        prop_assert_eq!(bits(&w.u_mu), bits(&one.u_mu));
        prop_assert_eq!(bits(&w.u_sigma), bits(&one.u_sigma));
        prop_assert_eq!(w.r_bar.to_bits(), one.r_bar.to_bits());
    }

    #[test]
    fn prop_starting_state_traces_reset_at_episode_start(
        first in proptest::collection::vec((active_features(), -2.0..2.0f64, -2.0..2.0f64), 2..20),
        second in proptest::collection::vec((active_features(), -2.0..2.0f64, -2.0..2.0f64), 2..20),
        algorithm in prop::sample::select(Algorithm::ALL.to_vec()),
    ) {
        let mut cfg = AgentConfig::new(algorithm, Setting::StartingState, N_FEATURES, 0.9, 0.1, 0.05, 0.0);
        cfg.gamma = 0.95;
        let episode = |agent: &mut Agent<f64>, states: &[(Vec<u32>, f64, f64)]| {
            agent.begin_episode();
            for t in 0..states.len() {
                let x_next = states.get(t + 1).map(|s| s.0.as_slice());
                let a = agent.policy(&states[t].0).sample(states[t].1);
                agent.update(&Transition { x: &states[t].0, a, r: states[t].2, x_next });
            }
        };
        let bits = |agent: &Agent<f64>| {
            let w = agent.weights();
            let t = agent.traces();
            let mut all: Vec<u64> = w.vectors().iter().flat_map(|v| v.iter().map(|x| x.to_bits())).collect();
            all.push(w.r_bar.to_bits());
            for e in [&t.e_v, &t.e_mu, &t.e_sigma] {
                all.extend(e.iter().map(|x| x.to_bits()));
            }
            all
        };
        let mut seasoned = Agent::new(cfg).unwrap();
        episode(&mut seasoned, &first);
        // A run that diverged has stopped for good; a fresh agent given its
        // weights has not, so the claim is about runs that did not diverge.
        prop_assume!(seasoned.diverged().is_none());
        let mut fresh = Agent::new(cfg).unwrap();
        fresh.set_weights(seasoned.weights().clone());
        episode(&mut seasoned, &second);
        episode(&mut fresh, &second);
        prop_assert_eq!(bits(&seasoned), bits(&fresh));
    }
}
