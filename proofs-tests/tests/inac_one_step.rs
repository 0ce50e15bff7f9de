//! INAC and INAC-S (Section III-B, the INAC listing) at λ = 0 with α_u > 0,
//! checked bit for bit against an independent one-step learner written here
//! from the listing, with μ, σ (Section IV), ψ (eq. 9–10, σ²-scaled per
//! variant) and every update computed by hand — no reference function is
//! called on the expected side.
//!
//! The claims: w ← w − α_w·ψ(ψᵀw) + α_w·δ·e_u, then u ← u + α_u·w with the w
//! **after** this step's update, in both σ² variants (`SigmaScaling::None`,
//! eq. 9–10 as written, and `Both`, INAC-S's default), and the critic and r̄
//! as in the TD(0) listing. The random starting weights have w ≠ 0, so the
//! w before the update and the w after it give different u.
//!
//! Seen to fail (each mutation applied to reference/src/agent.rs by hand,
//! the test run, the mutation reverted): u updated before w (old w); the
//! u update dropped; the Fisher term's sign flipped.

use acrl_proofs_tests::{N_FEATURES, active_features, weights};
use acrl_reference::agent::{Agent, AgentConfig, Transition, Weights};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::SigmaScaling;
use proptest::prelude::*;

/// The state of the hand-written learner: weights only (λ = 0, so the
/// traces hold just this step's x and ψ).
#[derive(Clone, Debug)]
struct Hand {
    v: Vec<f64>,
    u_mu: Vec<f64>,
    u_sigma: Vec<f64>,
    w_mu: Vec<f64>,
    w_sigma: Vec<f64>,
    r_bar: f64,
}

/// Σ_{i ∈ x} w_i, in the order of x, from 0 (binary features).
fn sum_at(w: &[f64], x: &[u32]) -> f64 {
    let mut s = 0.0;
    for &i in x {
        s += w[i as usize];
    }
    s
}

#[derive(Clone, Copy, Debug)]
struct Steps {
    gamma: f64,
    alpha_v: f64,
    alpha_u: f64,
    alpha_r: f64,
    alpha_w: f64,
}

impl Hand {
    /// One INAC step at λ = 0 from the paper's listing; returns a.
    fn step(
        &mut self,
        k: &Steps,
        scaling: SigmaScaling,
        x: &[u32],
        z: f64,
        r: f64,
        x_next: &[u32],
    ) -> f64 {
        // Section IV with μ0 = 0, σ0 = 1, ε = 0: μ = u_μ·x, σ = exp(u_σ·x).
        let mu = sum_at(&self.u_mu, x) + 0.0;
        let sigma = f64::exp(sum_at(&self.u_sigma, x)) * 1.0 + 0.0;
        let a = z * sigma + mu;
        // Eq. (9)–(10), and their σ² multiples in closed form.
        let d = a - mu;
        let s2 = sigma * sigma;
        let (c_mu, c_sigma) = match scaling {
            SigmaScaling::None => (d / s2, (d * d) / s2 - 1.0),
            SigmaScaling::Both => (d, d * d - s2),
            SigmaScaling::MeanOnly => (d, (d * d) / s2 - 1.0),
        };
        // ψᵀw with the w this step starts from.
        let psi_w = c_mu * sum_at(&self.w_mu, x) + c_sigma * sum_at(&self.w_sigma, x);
        // TD error (Section III-A), r̄, TD(0) critic: e_v = x.
        let delta = ((r - self.r_bar) + k.gamma * sum_at(&self.v, x_next)) - sum_at(&self.v, x);
        self.r_bar += k.alpha_r * delta;
        for &i in x {
            self.v[i as usize] += (k.alpha_v * delta) * 1.0;
        }
        // λ = 0: e_u = ψ = (c_μ·x, c_σ·x). The natural-gradient estimate,
        // active entries only (ψ_i = 0 elsewhere).
        let fisher = k.alpha_w * psi_w;
        let td = k.alpha_w * delta;
        for &i in x {
            let i = i as usize;
            self.w_mu[i] = (self.w_mu[i] - fisher * c_mu) + td * c_mu;
            self.w_sigma[i] = (self.w_sigma[i] - fisher * c_sigma) + td * c_sigma;
        }
        // …and then the actor, with the new w, every entry.
        for i in 0..self.u_mu.len() {
            self.u_mu[i] += k.alpha_u * self.w_mu[i];
            self.u_sigma[i] += k.alpha_u * self.w_sigma[i];
        }
        a
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Runs the reference agent and the hand learner side by side from `w0`
/// over `states` (features, z, r); returns how many steps were compared.
fn compare(
    algorithm: Algorithm,
    scaling: SigmaScaling,
    k: Steps,
    w0: Weights<f64>,
    states: &[(Vec<u32>, f64, f64)],
) -> Result<usize, TestCaseError> {
    let mut cfg = AgentConfig::new(
        algorithm,
        Setting::AverageReward,
        N_FEATURES,
        0.0,
        k.alpha_v,
        k.alpha_u,
        k.alpha_r,
    );
    cfg.gamma = k.gamma;
    cfg.alpha_w = k.alpha_w;
    cfg.sigma_scaling = scaling;
    let mut agent = Agent::new(cfg).unwrap();
    agent.set_weights(w0.clone());
    let mut hand = Hand {
        v: w0.v,
        u_mu: w0.u_mu,
        u_sigma: w0.u_sigma,
        w_mu: w0.w_mu,
        w_sigma: w0.w_sigma,
        r_bar: w0.r_bar,
    };
    let mut compared = 0;
    for t in 0..states.len() - 1 {
        let (x, z, r) = (&states[t].0, states[t].1, states[t].2);
        let x_next = &states[t + 1].0;
        let a = hand.step(&k, scaling, x, z, r, x_next);
        let report = agent.update(&Transition {
            x,
            a,
            r,
            x_next: Some(x_next),
        });
        if report.diverged.is_some() {
            // σ collapsed or ψ blew up; the hand learner has no such rule,
            // so compare up to here (the agent changed nothing this step).
            break;
        }
        compared += 1;
        let w = agent.weights();
        for (name, got, want) in [
            ("v", &w.v, &hand.v),
            ("u_mu", &w.u_mu, &hand.u_mu),
            ("u_sigma", &w.u_sigma, &hand.u_sigma),
            ("w_mu", &w.w_mu, &hand.w_mu),
            ("w_sigma", &w.w_sigma, &hand.w_sigma),
        ] {
            prop_assert_eq!(bits(got), bits(want), "{} after step {}", name, t);
        }
        prop_assert_eq!(w.r_bar.to_bits(), hand.r_bar.to_bits());
    }
    Ok(compared)
}

fn start() -> impl Strategy<Value = Weights<f64>> {
    (
        weights(),
        weights(),
        weights(),
        weights(),
        weights(),
        -1.0..1.0f64,
    )
        .prop_map(|(v, u_mu, u_sigma, w_mu, w_sigma, r_bar)| Weights {
            v,
            u_mu,
            // σ within [e^-1, e^1] at the start: ψ stays moderate.
            u_sigma: u_sigma.iter().map(|u| u / 8.0).collect(),
            w_mu,
            w_sigma,
            r_bar,
        })
}

fn steps() -> impl Strategy<Value = Steps> {
    (
        0.0..=1.0f64,
        0.0..0.5f64,
        0.01..0.5f64,
        0.0..0.5f64,
        0.0..0.5f64,
    )
        .prop_map(|(gamma, alpha_v, alpha_u, alpha_r, alpha_w)| Steps {
            gamma,
            alpha_v,
            alpha_u,
            alpha_r,
            alpha_w,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn prop_inac_lambda_zero_is_the_one_step_listing(
        algorithm in prop::sample::select(vec![Algorithm::INAC, Algorithm::INACS]),
        scaling in prop::sample::select(vec![SigmaScaling::None, SigmaScaling::Both, SigmaScaling::MeanOnly]),
        k in steps(),
        w0 in start(),
        states in proptest::collection::vec((active_features(), -2.0..2.0f64, -2.0..2.0f64), 2..12),
    ) {
        compare(algorithm, scaling, k, w0, &states)?;
    }
}

/// The two variants the paper runs, INAC (eq. 9–10 as written) and INAC-S
/// (σ²-scaled, its default), from fixed weights, each compared for at least
/// one step, and the two differ (the scaling is not vacuous here).
#[test]
fn inac_and_inac_s_one_step_with_their_default_scaling() {
    let n = N_FEATURES;
    let w0 = Weights {
        v: (0..n).map(|i| (i as f64 * 0.7).sin()).collect(),
        u_mu: (0..n).map(|i| (i as f64 * 0.3).cos() * 0.5).collect(),
        u_sigma: (0..n).map(|i| (i as f64 * 1.1).sin() * 0.2).collect(),
        w_mu: (0..n).map(|i| (i as f64 * 0.9).cos()).collect(),
        w_sigma: (0..n).map(|i| (i as f64 * 0.4).sin()).collect(),
        r_bar: 0.3,
    };
    let k = Steps {
        gamma: 1.0,
        alpha_v: 0.1,
        alpha_u: 0.05,
        alpha_r: 0.01,
        alpha_w: 0.1,
    };
    let states: Vec<(Vec<u32>, f64, f64)> = (0..8u32)
        .map(|t| {
            let x = vec![t % 5, 5 + t % 7, 12 + t % 3, 23];
            (
                x,
                (t as f64 * 0.77 + 0.5).sin() * 1.5,
                (t as f64 * 0.31).cos(),
            )
        })
        .collect();
    let mut finals = Vec::new();
    for algorithm in [Algorithm::INAC, Algorithm::INACS] {
        let scaling = algorithm.default_sigma_scaling();
        let compared = compare(algorithm, scaling, k, w0.clone(), &states).unwrap();
        assert_eq!(compared, states.len() - 1, "{algorithm}");
        let mut cfg = AgentConfig::new(
            algorithm,
            Setting::AverageReward,
            n,
            0.0,
            k.alpha_v,
            k.alpha_u,
            k.alpha_r,
        );
        cfg.alpha_w = k.alpha_w;
        let mut agent = Agent::new(cfg).unwrap();
        agent.set_weights(w0.clone());
        let x = &states[0].0;
        let a = agent.policy(x).sample(states[0].1);
        agent.update(&Transition {
            x,
            a,
            r: states[0].2,
            x_next: Some(&states[1].0),
        });
        finals.push(agent.weights().u_mu.clone());
    }
    assert_ne!(bits(&finals[0]), bits(&finals[1]));
}
