//! Forward/backward equivalence (Section III-A, eq. 6–8): with every weight
//! held fixed through an episode, the summed backward-view increments of the
//! reference agent equal the summed forward-view (λ-return) increments, for
//! the critic and the actor, in both settings, for every algorithm.
//!
//! Offline mode applied: [`Agent::apply_pending`] adds the sums to the
//! weights (the weights after it equal the starting weights plus the forward
//! view's sums) and r̄ moves by Σ_t α_r·δ_t, the TD errors of Section III-A
//! written out here with the fixed weights; the pending sums are then zero.
//!
//! A failure means the agent's traces, TD error or update order disagree with
//! the λ-return algebra: print the failing case and compare
//! `acrl_reference::forward::forward_view` with the agent's pending sums.

use acrl_proofs_tests::{ALPHA_RANGE, N_FEATURES, episode, weights};
use acrl_reference::agent::{Agent, AgentConfig, Transition, UpdateMode, Weights};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::forward::{RecordedStep, forward_view};
use acrl_reference::policy::SigmaScaling;
use approx::relative_eq;
use proptest::prelude::*;

/// Each sum has at most a few hundred terms of size ≤ ~1e3: relative 1e-9 with
/// an absolute floor of 1e-9 is far above f64 rounding and far below any
/// algebraic mistake (a missing γλ factor changes sums at order 1).
const REL: f64 = 1e-9;
const ABS: f64 = 1e-9;

fn algorithm() -> impl Strategy<Value = Algorithm> {
    prop::sample::select(Algorithm::ALL.to_vec())
}

fn scaling() -> impl Strategy<Value = SigmaScaling> {
    prop::sample::select(vec![
        SigmaScaling::None,
        SigmaScaling::Both,
        SigmaScaling::MeanOnly,
    ])
}

#[derive(Debug, Clone)]
struct Case {
    cfg: AgentConfig<f64>,
    weights: Weights<f64>,
    steps: Vec<RecordedStep<f64>>,
}

fn case(setting: Setting) -> impl Strategy<Value = Case> {
    let gamma = match setting {
        Setting::AverageReward => Just(1.0).boxed(),
        Setting::StartingState => (0.0..=1.0f64).boxed(),
    };
    let terminal = setting == Setting::StartingState;
    (
        algorithm(),
        scaling(),
        gamma,
        0.0..=1.0f64,
        (ALPHA_RANGE, ALPHA_RANGE, ALPHA_RANGE, ALPHA_RANGE),
        (
            weights(),
            weights(),
            weights(),
            weights(),
            weights(),
            -1.0..1.0f64,
        ),
        prop_oneof![episode(30, terminal), episode(30, false)],
    )
        .prop_map(
            move |(algorithm, sigma_scaling, gamma, lambda, alphas, w, steps)| {
                let (alpha_v, alpha_u, alpha_r, alpha_w) = alphas;
                let mut cfg = AgentConfig::new(
                    algorithm,
                    setting,
                    N_FEATURES,
                    lambda,
                    alpha_v,
                    alpha_u,
                    if setting == Setting::AverageReward {
                        alpha_r
                    } else {
                        0.0
                    },
                );
                cfg.gamma = gamma;
                cfg.alpha_w = alpha_w;
                cfg.sigma_scaling = sigma_scaling;
                // u_σ scaled down so σ stays within [e^-1, e^1]: ψ stays moderate.
                let weights = Weights {
                    v: if algorithm.has_critic() {
                        w.0
                    } else {
                        vec![0.0; N_FEATURES]
                    },
                    u_mu: w.1,
                    u_sigma: w.2.iter().map(|u| u / 8.0).collect(),
                    w_mu: w.3,
                    w_sigma: w.4,
                    r_bar: if setting == Setting::AverageReward {
                        w.5
                    } else {
                        0.0
                    },
                };
                Case {
                    cfg,
                    weights,
                    steps,
                }
            },
        )
}

fn backward_sums(case: &Case) -> Weights<f64> {
    let mut agent = Agent::with_mode(case.cfg, UpdateMode::Offline).unwrap();
    agent.set_weights(case.weights.clone());
    agent.begin_episode();
    for s in &case.steps {
        let report = agent.update(&Transition {
            x: &s.x,
            a: s.a,
            r: s.r,
            x_next: s.x_next.as_deref(),
        });
        assert!(report.diverged.is_none());
    }
    agent.pending().unwrap().clone()
}

fn check(case: &Case) -> Result<(), TestCaseError> {
    let backward = backward_sums(case);
    let forward = forward_view(&case.cfg, &case.weights, &case.steps);
    let pairs = [
        ("v", &backward.v, &forward.v),
        ("u_mu", &backward.u_mu, &forward.u_mu),
        ("u_sigma", &backward.u_sigma, &forward.u_sigma),
        ("w_mu", &backward.w_mu, &forward.w_mu),
        ("w_sigma", &backward.w_sigma, &forward.w_sigma),
    ];
    for (name, b, f) in pairs {
        for i in 0..N_FEATURES {
            prop_assert!(
                relative_eq!(b[i], f[i], epsilon = ABS, max_relative = REL),
                "{name}[{i}]: backward view {:e}, forward view {:e}",
                b[i],
                f[i]
            );
        }
    }
    Ok(())
}

/// Offline mode, applied: weights = w0 + forward-view sums (up to rounding:
/// the backward and forward views sum the same terms in different orders),
/// and bit for bit w0 + the pending sums; r̄ = r̄0 + Σ_t α_r·δ_t with δ_t by
/// hand; afterwards nothing is pending, so a second apply changes nothing.
fn check_applied(case: &Case) -> Result<(), TestCaseError> {
    let mut agent = Agent::with_mode(case.cfg, UpdateMode::Offline).unwrap();
    agent.set_weights(case.weights.clone());
    agent.begin_episode();
    for s in &case.steps {
        let report = agent.update(&Transition {
            x: &s.x,
            a: s.a,
            r: s.r,
            x_next: s.x_next.as_deref(),
        });
        prop_assert!(report.diverged.is_none());
    }
    // Offline, nothing moves until the apply.
    prop_assert_eq!(agent.weights(), &case.weights);
    let pending = agent.pending().unwrap().clone();
    agent.apply_pending();
    let w0 = &case.weights;
    let applied = agent.weights().clone();
    let forward = forward_view(&case.cfg, w0, &case.steps);
    let triples = [
        ("v", &applied.v, &w0.v, &pending.v, &forward.v),
        (
            "u_mu",
            &applied.u_mu,
            &w0.u_mu,
            &pending.u_mu,
            &forward.u_mu,
        ),
        (
            "u_sigma",
            &applied.u_sigma,
            &w0.u_sigma,
            &pending.u_sigma,
            &forward.u_sigma,
        ),
        (
            "w_mu",
            &applied.w_mu,
            &w0.w_mu,
            &pending.w_mu,
            &forward.w_mu,
        ),
        (
            "w_sigma",
            &applied.w_sigma,
            &w0.w_sigma,
            &pending.w_sigma,
            &forward.w_sigma,
        ),
    ];
    for (name, got, start, p, f) in triples {
        for i in 0..N_FEATURES {
            prop_assert_eq!(
                got[i].to_bits(),
                (start[i] + p[i]).to_bits(),
                "{}[{}]",
                name,
                i
            );
            prop_assert!(
                relative_eq!(got[i], start[i] + f[i], epsilon = ABS, max_relative = REL),
                "{name}[{i}]: applied {:e}, w0 + forward view {:e}",
                got[i],
                start[i] + f[i]
            );
        }
    }
    // δ_t = ((r − r̄) + γ·v(s′)) − v(s), every weight and r̄ fixed at w0's.
    let dot = |x: &[u32]| x.iter().fold(0.0, |s, &i| s + w0.v[i as usize]);
    let mut r_bar_sum = 0.0;
    for s in &case.steps {
        let v_next = s.x_next.as_deref().map_or(0.0, dot);
        let delta = ((s.r - w0.r_bar) + case.cfg.gamma * v_next) - dot(&s.x);
        r_bar_sum += case.cfg.alpha_r * delta;
    }
    prop_assert_eq!(applied.r_bar.to_bits(), (w0.r_bar + r_bar_sum).to_bits());
    // Cleared: a second apply is a no-op.
    let cleared = agent.pending().unwrap();
    for v in cleared.vectors() {
        prop_assert!(v.iter().all(|&x| x == 0.0));
    }
    prop_assert_eq!(cleared.r_bar, 0.0);
    agent.apply_pending();
    prop_assert_eq!(agent.weights(), &applied);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn prop_offline_apply_adds_the_forward_view_and_moves_r_bar_average_reward(c in case(Setting::AverageReward)) {
        check_applied(&c)?;
    }

    #[test]
    fn prop_offline_apply_adds_the_forward_view_starting_state(c in case(Setting::StartingState)) {
        check_applied(&c)?;
    }

    #[test]
    fn prop_backward_view_sums_to_forward_view_average_reward(c in case(Setting::AverageReward)) {
        check(&c)?;
    }

    #[test]
    fn prop_backward_view_sums_to_forward_view_starting_state(c in case(Setting::StartingState)) {
        check(&c)?;
    }
}

/// The property is not vacuous: the increments are far from zero, and a
/// forward view with the wrong λ disagrees.
#[test]
fn forward_view_with_another_lambda_disagrees() {
    let steps: Vec<RecordedStep<f64>> = (0..20u32)
        .map(|t| RecordedStep {
            x: vec![t % 7, 7 + t % 5, 12 + t % 3, 23],
            a: (t as f64 * 0.37).sin(),
            r: (t as f64 * 0.91).cos(),
            x_next: Some(vec![(t + 1) % 7, 7 + (t + 1) % 5, 12 + (t + 1) % 3, 23]),
        })
        .collect();
    let mut cfg = AgentConfig::new(
        Algorithm::AC,
        Setting::AverageReward,
        N_FEATURES,
        0.7,
        0.1,
        0.1,
        0.01,
    );
    let weights = Weights {
        v: (0..N_FEATURES).map(|i| (i as f64).sin()).collect(),
        u_mu: vec![0.1; N_FEATURES],
        u_sigma: vec![0.0; N_FEATURES],
        w_mu: vec![0.0; N_FEATURES],
        w_sigma: vec![0.0; N_FEATURES],
        r_bar: 0.2,
    };
    let case = Case {
        cfg,
        weights: weights.clone(),
        steps: steps.clone(),
    };
    let backward = backward_sums(&case);
    assert!(backward.v.iter().any(|x| x.abs() > 1e-2));
    assert!(check(&case).is_ok());
    cfg.lambda = 0.6;
    let forward = forward_view(&cfg, &weights, &steps);
    assert!(
        backward
            .v
            .iter()
            .zip(&forward.v)
            .any(|(b, f)| (b - f).abs() > 1e-6)
    );
}
