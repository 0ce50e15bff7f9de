//! Compatible features, eq. (9)–(10), against central finite differences of
//! log N(a; μ(s), σ(s)) with respect to u_μ and u_σ, and σ² scaling
//! (Section IV; RLPark `NormalDistributionScaled` / `Skewed`).
//!
//! With σ = σ0·exp(u_σ·x) + ε, eq. (10) is the derivative of log N with
//! respect to u_σ only when ε = 0; in general it is the derivative with
//! respect to log(σ − ε), so ∂ log N/∂u_σ = (10) · (σ − ε)/σ. The property
//! below checks exactly that relation, which reduces to eq. (10) at ε = 0.

use acrl_proofs_tests::{N_FEATURES, active_features, weights};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::{Gaussian, PolicyParams, SigmaScaling};
use approx::relative_eq;
use proptest::prelude::*;

/// Central differences with step h have truncation error ~h²·f‴/6 and
/// rounding error ~ε_f64·|f|/h. With h = 1e-5 both stay below ~1e-8 for the
/// moderate μ, σ drawn here; 1e-6 relative (with a 1e-7 absolute floor) is
/// well above that and well below any wrong formula (a wrong factor of σ or a
/// missing −1 changes the result at order 1).
const H: f64 = 1e-5;
const REL: f64 = 1e-6;
const ABS: f64 = 1e-7;

fn params() -> impl Strategy<Value = PolicyParams<f64>> {
    (
        -1.0..1.0f64,
        0.2..3.0f64,
        prop_oneof![Just(0.0), 0.0..0.2f64],
    )
        .prop_map(|(m, s, e)| PolicyParams {
            mean_offset: m,
            sigma_scale: s,
            sigma_epsilon: e,
            sigma_min: 0.0,
        })
}

fn log_density(u_mu: &[f64], u_sigma: &[f64], x: &[u32], p: &PolicyParams<f64>, a: f64) -> f64 {
    Gaussian::at(u_mu, u_sigma, x, p).log_density(a)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn prop_compatible_features_are_the_gradient_of_log_density(
        x in active_features(),
        u_mu in weights(),
        u_sigma in weights(),
        p in params(),
        z in -3.0..3.0f64,
    ) {
        let u_sigma: Vec<f64> = u_sigma.iter().map(|u| u / 8.0).collect();
        let pi = Gaussian::at(&u_mu, &u_sigma, &x, &p);
        let a = pi.sample(z);
        let psi = pi.compatible(a, SigmaScaling::None);
        for &i in &x {
            let i = i as usize;
            let shifted = |v: &[f64], d: f64| {
                let mut v = v.to_vec();
                v[i] += d;
                v
            };
            let fd_mu = (log_density(&shifted(&u_mu, H), &u_sigma, &x, &p, a)
                - log_density(&shifted(&u_mu, -H), &u_sigma, &x, &p, a))
                / (2.0 * H);
            let fd_sigma = (log_density(&u_mu, &shifted(&u_sigma, H), &x, &p, a)
                - log_density(&u_mu, &shifted(&u_sigma, -H), &x, &p, a))
                / (2.0 * H);
            // Eq. (9): x_i = 1 for an active binary feature.
            prop_assert!(relative_eq!(psi.mean, fd_mu, epsilon = ABS, max_relative = REL),
                "eq. (9) at feature {i}: {:e} vs finite difference {fd_mu:e}", psi.mean);
            // Eq. (10), times (σ − ε)/σ (1 when ε = 0).
            let chain = (pi.sigma - p.sigma_epsilon) / pi.sigma;
            prop_assert!(relative_eq!(psi.sigma * chain, fd_sigma, epsilon = ABS, max_relative = REL),
                "eq. (10) at feature {i}: {:e} vs finite difference {fd_sigma:e}", psi.sigma * chain);
        }
        // Inactive features: the density does not depend on their weights.
        let inactive = (0..N_FEATURES as u32).find(|i| !x.contains(i)).unwrap() as usize;
        let mut bumped = u_mu.clone();
        bumped[inactive] += 1.0;
        prop_assert_eq!(log_density(&bumped, &u_sigma, &x, &p, a), log_density(&u_mu, &u_sigma, &x, &p, a));
    }

    /// σ² scaling: the actor's first step of AC-S (both parts) is σ² times
    /// AC's, and with mean-only scaling only the mean's step is; the critic
    /// and δ are untouched.
    #[test]
    fn prop_sigma_squared_scaling_multiplies_the_actor_step(
        x in active_features(),
        x_next in active_features(),
        a in -3.0..3.0f64,
        r in -2.0..2.0f64,
        sigma_scale in 0.05..3.0f64,
        lambda in 0.0..=1.0f64,
    ) {
        let step = |scaling: SigmaScaling| {
            let mut cfg = AgentConfig::new(Algorithm::AC, Setting::AverageReward, N_FEATURES, lambda, 0.1, 0.05, 0.01);
            cfg.sigma_scaling = scaling;
            cfg.policy.sigma_scale = sigma_scale;
            let mut agent = Agent::new(cfg).unwrap();
            let report = agent.update(&Transition { x: &x, a, r, x_next: Some(&x_next) });
            (report, agent.weights().clone())
        };
        let (plain_report, plain) = step(SigmaScaling::None);
        let (_, both) = step(SigmaScaling::Both);
        let (_, mean_only) = step(SigmaScaling::MeanOnly);
        let sigma2 = plain_report.sigma * plain_report.sigma;
        for &i in &x {
            let i = i as usize;
            prop_assert!(relative_eq!(both.u_mu[i], sigma2 * plain.u_mu[i], epsilon = 1e-15, max_relative = 1e-12));
            prop_assert!(relative_eq!(both.u_sigma[i], sigma2 * plain.u_sigma[i], epsilon = 1e-15, max_relative = 1e-12));
            prop_assert!(relative_eq!(mean_only.u_mu[i], sigma2 * plain.u_mu[i], epsilon = 1e-15, max_relative = 1e-12));
            prop_assert_eq!(mean_only.u_sigma[i], plain.u_sigma[i]);
        }
        prop_assert_eq!(&both.v, &plain.v);
    }
}

/// As σ → 0 the unscaled mean step (a − μ)/σ² = z/σ grows without bound,
/// the scaled one (a − μ) = z·σ goes to 0 (Section IV's motivation).
#[test]
fn scaled_step_stays_bounded_as_sigma_vanishes_where_unscaled_explodes() {
    let z = 1.0;
    let mut previous_plain = 0.0;
    for k in 1..=12 {
        let sigma = 10f64.powi(-k);
        let pi = Gaussian { mu: 0.3, sigma };
        let a = pi.sample(z);
        let plain = pi.compatible(a, SigmaScaling::None).mean;
        let scaled = pi.compatible(a, SigmaScaling::Both).mean;
        assert!(
            plain.abs() >= 0.99 * z / sigma,
            "σ = {sigma:e}: unscaled {plain:e}"
        );
        assert!(
            plain.abs() > previous_plain,
            "unscaled step must grow as σ shrinks"
        );
        assert!(
            scaled.abs() <= 1.01 * z * sigma,
            "σ = {sigma:e}: scaled {scaled:e}"
        );
        previous_plain = plain.abs();
    }
}
