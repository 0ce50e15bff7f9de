//! Compatible features, eq. (9)–(10), against central finite differences of
//! log N(a; μ(s), σ(s)) with respect to u_μ and u_σ, and σ² scaling
//! (Section IV; RLPark `NormalDistributionScaled` / `Skewed`).
//!
//! With σ = σ0·exp(u_σ·x) + ε, eq. (10) is the derivative of log N with
//! respect to u_σ only when ε = 0; in general it is the derivative with
//! respect to log(σ − ε), so ∂ log N/∂u_σ = (10) · (σ − ε)/σ. The property
//! below checks exactly that relation, which reduces to eq. (10) at ε = 0.
//!
//! Independent of the crate's own formulas:
//! - `Gaussian::log_density` against the closed form
//!   ln(exp(−(a−μ)²/(2σ²)) / (σ√(2π))) written here, and ∫ exp(log_density) = 1
//!   by the trapezoidal rule (the constant ½·ln 2π cancels in a derivative, so
//!   the finite-difference property cannot see it);
//! - ψ, in every σ² variant, against central differences of a log-density
//!   of the weights written out here (μ, σ of Section IV from the weights,
//!   not `Gaussian::at`), both from `Gaussian::compatible` and as the
//!   reference agent applies it (its actor trace after one step from zero
//!   traces is e_u = ψ), so that a wrong ψ moves a test rather than both
//!   sides of a fast-versus-reference comparison.

use acrl_proofs_tests::{N_FEATURES, active_features, weights};
use acrl_reference::agent::{Agent, AgentConfig, Transition, Weights};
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

/// ln N(a; μ, σ²) as the log of the density, written here from scratch
/// (not the crate's `log_density`), with μ and σ from the weights by
/// Section IV's parameterisation: μ = u_μ·x + μ0, σ = σ0·exp(u_σ·x) + ε.
fn log_density_here(
    u_mu: &[f64],
    u_sigma: &[f64],
    x: &[u32],
    p: &PolicyParams<f64>,
    a: f64,
) -> f64 {
    let mu: f64 = x.iter().map(|&i| u_mu[i as usize]).sum::<f64>() + p.mean_offset;
    let sigma =
        p.sigma_scale * x.iter().map(|&i| u_sigma[i as usize]).sum::<f64>().exp() + p.sigma_epsilon;
    let density = (-(a - mu).powi(2) / (2.0 * sigma.powi(2))).exp()
        / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    density.ln()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The Gaussian's log-density against its closed form. Approximate: the
    /// two are the same number computed in different orders (log of the
    /// density here, sum of logs in the crate), a few ulp apart for
    /// |z| ≤ 6; a wrong constant moves it by ≥ 0.5.
    #[test]
    fn prop_log_density_is_the_closed_form(
        mu in -3.0..3.0f64,
        sigma in 0.05..5.0f64,
        z in -6.0..6.0f64,
    ) {
        let g = Gaussian { mu, sigma };
        let a = mu + z * sigma;
        let closed = ((-(a - mu) * (a - mu) / (2.0 * sigma * sigma)).exp()
            / (sigma * (2.0 * std::f64::consts::PI).sqrt()))
        .ln();
        prop_assert!(relative_eq!(g.log_density(a), closed, epsilon = 1e-13, max_relative = 1e-12),
            "log N({a}; {mu}, {sigma}²) = {:e}, closed form {closed:e}", g.log_density(a));
    }

    /// ψ in every σ² variant, from `Gaussian::compatible` and from the
    /// agent's first-step trace, against central differences of
    /// [`log_density_here`]: `None` is ∇ log π (times (σ − ε)/σ for u_σ, see
    /// the module docs), `Both` σ² times it, `MeanOnly` σ² times the mean's
    /// part. Tolerances as for the property above.
    #[test]
    fn prop_compatible_features_are_the_gradient_of_a_log_density_written_here(
        x in active_features(),
        x_next in active_features(),
        u_mu in weights(),
        u_sigma in weights(),
        p in params(),
        z in -3.0..3.0f64,
        r in -2.0..2.0f64,
        lambda in 0.0..=1.0f64,
    ) {
        let u_sigma: Vec<f64> = u_sigma.iter().map(|u| u / 8.0).collect();
        let mu: f64 = x.iter().map(|&i| u_mu[i as usize]).sum::<f64>() + p.mean_offset;
        let sigma = p.sigma_scale * x.iter().map(|&i| u_sigma[i as usize]).sum::<f64>().exp()
            + p.sigma_epsilon;
        let a = mu + z * sigma;
        let i = x[0] as usize;
        let shifted = |v: &[f64], d: f64| {
            let mut v = v.to_vec();
            v[i] += d;
            v
        };
        let fd_mu = (log_density_here(&shifted(&u_mu, H), &u_sigma, &x, &p, a)
            - log_density_here(&shifted(&u_mu, -H), &u_sigma, &x, &p, a))
            / (2.0 * H);
        // ∂/∂u_σ = ∂/∂ log(σ − ε) = (10)·(σ − ε)/σ: divide it back out.
        let chain = (sigma - p.sigma_epsilon) / sigma;
        let fd_sigma = (log_density_here(&u_mu, &shifted(&u_sigma, H), &x, &p, a)
            - log_density_here(&u_mu, &shifted(&u_sigma, -H), &x, &p, a))
            / (2.0 * H)
            / chain;
        let s2 = sigma * sigma;
        for (scaling, want_mu, want_sigma) in [
            (SigmaScaling::None, fd_mu, fd_sigma),
            (SigmaScaling::Both, s2 * fd_mu, s2 * fd_sigma),
            (SigmaScaling::MeanOnly, s2 * fd_mu, fd_sigma),
        ] {
            let pi = Gaussian { mu, sigma };
            let psi = pi.compatible(a, scaling);
            // The agent's ψ: one step from zero traces leaves e_u[x] = ψ.
            let mut cfg = AgentConfig::new(Algorithm::AC, Setting::AverageReward, N_FEATURES, lambda, 0.1, 0.05, 0.01);
            cfg.sigma_scaling = scaling;
            cfg.policy = p;
            let mut agent = Agent::new(cfg).unwrap();
            agent.set_weights(Weights {
                v: vec![0.0; N_FEATURES],
                u_mu: u_mu.clone(),
                u_sigma: u_sigma.clone(),
                w_mu: vec![0.0; N_FEATURES],
                w_sigma: vec![0.0; N_FEATURES],
                r_bar: 0.0,
            });
            let report = agent.update(&Transition { x: &x, a, r, x_next: Some(&x_next) });
            prop_assert!(report.diverged.is_none());
            let traces = agent.traces();
            for (who, got_mu, got_sigma) in [
                ("Gaussian::compatible", psi.mean, psi.sigma),
                ("the agent's trace", traces.e_mu[i], traces.e_sigma[i]),
            ] {
                prop_assert!(relative_eq!(got_mu, want_mu, epsilon = ABS, max_relative = REL),
                    "{scaling:?}, {who}: ψ_μ = {got_mu:e}, from the density {want_mu:e}");
                prop_assert!(relative_eq!(got_sigma, want_sigma, epsilon = ABS, max_relative = REL),
                    "{scaling:?}, {who}: ψ_σ = {got_sigma:e}, from the density {want_sigma:e}");
            }
        }
    }
}

/// −½·ln 2π at the mean of the standard normal, as a literal.
#[test]
fn standard_normal_log_density_at_its_mean() {
    let g: Gaussian<f64> = Gaussian {
        mu: 0.0,
        sigma: 1.0,
    };
    // ½·ln(2π) = 0.918938533204672741780329736…
    assert!((g.log_density(0.0) + 0.918_938_533_204_672_7).abs() < 1e-15);
}

/// ∫ exp(log_density(a)) da = 1, by the trapezoidal rule with step σ/32 on
/// μ ± 12σ: for a Gaussian the rule's error is ~exp(−2π²·32²), the tails
/// beyond 12σ ~1e-32, so only rounding remains (~1e-15 for ~800 terms).
#[test]
fn density_integrates_to_one() {
    for (mu, sigma) in [(0.0f64, 1.0f64), (1.5, 0.05), (-2.0, 3.0), (0.3, 0.7)] {
        let g = Gaussian { mu, sigma };
        let h = sigma / 32.0;
        let n: i32 = 12 * 32;
        let integral: f64 = (-n..=n)
            .map(|k| {
                let f = g.log_density(mu + k as f64 * h).exp();
                if k.abs() == n { 0.5 * f } else { f }
            })
            .sum::<f64>()
            * h;
        assert!(
            (integral - 1.0).abs() < 1e-12,
            "μ = {mu}, σ = {sigma}: ∫ exp(log_density) = {integral}"
        );
    }
}
