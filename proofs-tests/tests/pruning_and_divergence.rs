//! The trace-pruning rule and the divergence rule of the reference agent
//! (reference/src/agent.rs, module docs points 2 and 6), against their
//! definitions written out here — not against the fast agent, which shares
//! `prune` and `check_divergence` with the reference, so that a wrong rule
//! moves a test rather than both sides of a comparison.
//!
//! - Pruning: after e ← γλ·e and e[x] += 1 (the TD(λ) trace of Section
//!   III-A), every entry with |e| ≤ θ or |e| < TRACE_FLOOR (f64 2⁻⁹⁶⁰, f32
//!   2⁻¹⁰⁰) is 0 — checked bit for bit on random sequences, and at the two
//!   boundaries (|e| = θ dropped, |e| = TRACE_FLOOR kept) exactly; the
//!   boundaries also for the fast agent, whose compact pass has its own copy
//!   of the rule (a `<` → `<=` there changes a trace for one step only, and
//!   no weight, so the comparisons of whole runs miss it).
//! - Divergence: a step is refused, with the first cause in the order δ, v(s)
//!   or v(s′), μ, u_σ·x, ψ, ψᵀw, when δ, v(s), v(s′) or μ is NaN or above
//!   `max_abs` in magnitude (= `max_abs` is within), or u_σ·x, ψ or ψᵀw is
//!   non-finite; the refusing step and every later one change nothing.
//!
//! Seen to fail (reference/src/agent.rs mutated by hand, then reverted):
//! `a <= theta` → `a < theta`, `a < TRACE_FLOOR` → `a <= TRACE_FLOOR`, the
//! `|` of the two → `&`; `x.abs() <= max_abs` → `<`, v(s′)'s check dropped,
//! the δ and value checks swapped, the ψ check's `||` → `&&`.

use acrl_reference::agent::{
    Agent, AgentConfig, DivergenceCause, DivergenceRule, Learner, Transition, Weights,
};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::fast::FastAgent;
use acrl_reference::{Real, SigmaScaling};
use proptest::prelude::*;

const N: usize = 8;

fn config<R: Real>(lambda: R, theta: R) -> AgentConfig<R> {
    let mut cfg = AgentConfig::new(
        Algorithm::AC,
        Setting::AverageReward,
        N,
        lambda,
        R::from_f64(0.1),
        R::from_f64(0.05),
        R::from_f64(0.01),
    );
    cfg.trace_threshold = theta;
    cfg
}

/// One TD(λ) trace step by the definition: decay, add, prune.
fn trace_step(e: &mut [f64], gamma_lambda: f64, x: &[u32], theta: f64) {
    let floor = 2f64.powi(-960);
    for v in e.iter_mut() {
        *v *= gamma_lambda;
    }
    for &i in x {
        e[i as usize] += 1.0;
    }
    for v in e.iter_mut() {
        if v.abs() <= theta || v.abs() < floor {
            *v = 0.0;
        }
    }
}

fn features() -> impl Strategy<Value = Vec<u32>> {
    proptest::sample::subsequence((0..N as u32).collect::<Vec<_>>(), 1..=3)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn prop_critic_trace_is_pruned_by_the_rule(
        states in proptest::collection::vec(features(), 2..60),
        lambda in prop_oneof![Just(0.5), 0.0..=1.0f64],
        theta in prop_oneof![Just(0.0), Just(0.125), 0.0..0.5f64],
    ) {
        // Zero step sizes: the traces do not depend on the weights, and with
        // λ near 1 a learning critic could diverge over 60 steps.
        let mut cfg = config(lambda, theta);
        (cfg.alpha_v, cfg.alpha_u, cfg.alpha_r) = (0.0, 0.0, 0.0);
        let mut agent = Agent::new(cfg).unwrap();
        let mut e = vec![0.0; N];
        for t in 0..states.len() - 1 {
            let a = agent.policy(&states[t]).mu;
            let report = agent.update(&Transition { x: &states[t], a, r: 0.5, x_next: Some(&states[t + 1]) });
            prop_assert!(report.diverged.is_none());
            trace_step(&mut e, 1.0 * lambda, &states[t], theta);
            let got: Vec<u64> = agent.traces().e_v.iter().map(|x| x.to_bits()).collect();
            let want: Vec<u64> = e.iter().map(|x| x.to_bits()).collect();
            prop_assert_eq!(got, want, "after step {}", t);
        }
    }
}

/// Feature 0 once, then feature 1 for `steps` steps; the critic trace of
/// feature 0 after each step (γλ = ½, so e_0 = 2⁻ᵏ exactly after k decays),
/// from the reference agent; `decay_of_one_entry_fast`: from the fast
/// agent, whose compact pass has its own copy of the pruning rule.
fn decay_of_one_entry<R: Real>(theta: R, steps: usize) -> Vec<R> {
    decay_with(
        Agent::new(config(R::from_f64(0.5), theta)).unwrap(),
        |a| a.traces().e_v[0],
        steps,
    )
}

fn decay_of_one_entry_fast<R: Real>(theta: R, steps: usize) -> Vec<R> {
    decay_with(
        FastAgent::new(config(R::from_f64(0.5), theta)).unwrap(),
        |a| a.traces().e_v[0],
        steps,
    )
}

fn decay_with<R: Real, L: Learner<R>>(mut agent: L, e0: impl Fn(&L) -> R, steps: usize) -> Vec<R> {
    let (x0, x1) = ([0u32], [1u32]);
    let mut out = Vec::new();
    for t in 0..=steps {
        let x: &[u32] = if t == 0 { &x0 } else { &x1 };
        let a = agent.policy(x).mu;
        agent.update(&Transition {
            x,
            a,
            r: R::ZERO,
            x_next: Some(&x1),
        });
        out.push(e0(&agent));
    }
    out
}

/// |e| = θ is dropped (the rule says ≤), just above it is kept.
#[test]
fn an_entry_equal_to_the_threshold_is_dropped() {
    for e in [
        decay_of_one_entry(0.25f64, 3),
        decay_of_one_entry_fast(0.25f64, 3),
    ] {
        assert_eq!(e, [1.0, 0.5, 0.0, 0.0]);
    }
    let below = 0.25f64.next_down();
    for e in [
        decay_of_one_entry(below, 3),
        decay_of_one_entry_fast(below, 3),
    ] {
        assert_eq!(e, [1.0, 0.5, 0.25, 0.0]);
    }
}

/// With θ = 0, an entry halving each step is kept down to TRACE_FLOOR itself
/// (the rule says <) and dropped at the next step: f64 2⁻⁹⁶⁰, f32 2⁻¹⁰⁰.
#[test]
fn an_entry_equal_to_the_floor_is_kept_and_the_next_dropped() {
    for (who, e) in [
        ("reference", decay_of_one_entry(0.0f64, 962)),
        ("fast", decay_of_one_entry_fast(0.0f64, 962)),
    ] {
        for (k, &v) in e.iter().enumerate() {
            let want = if k <= 960 {
                2f64.powi(-(k as i32))
            } else {
                0.0
            };
            assert_eq!(v.to_bits(), want.to_bits(), "{who}, f64 after {k} decays");
        }
    }
    for (who, e) in [
        ("reference", decay_of_one_entry(0.0f32, 102)),
        ("fast", decay_of_one_entry_fast(0.0f32, 102)),
    ] {
        for (k, &v) in e.iter().enumerate() {
            let want = if k <= 100 {
                2f32.powi(-(k as i32))
            } else {
                0.0
            };
            assert_eq!(v.to_bits(), want.to_bits(), "{who}, f32 after {k} decays");
        }
    }
}

/// The agent for the divergence cases: x = [0, 1], x′ = [2, 3], max_abs = 8,
/// weights as given (zeros elsewhere).
struct Case {
    algorithm: Algorithm,
    gamma: f64,
    weights: Weights<f64>,
    a: f64,
    r: f64,
}

fn case() -> Case {
    Case {
        algorithm: Algorithm::AC,
        gamma: 1.0,
        weights: Weights {
            v: vec![0.0; N],
            u_mu: vec![0.0; N],
            u_sigma: vec![0.0; N],
            w_mu: vec![0.0; N],
            w_sigma: vec![0.0; N],
            r_bar: 0.0,
        },
        a: 0.5,
        r: 0.0,
    }
}

/// Runs one step of `c` and returns the cause; checks the refusing step
/// changed nothing and a second step is refused with the same cause.
fn cause(c: &Case, x_next: &[u32]) -> Option<DivergenceCause> {
    let mut cfg = config(0.9, 0.0);
    cfg.algorithm = c.algorithm;
    cfg.sigma_scaling = SigmaScaling::None;
    cfg.gamma = c.gamma;
    cfg.divergence = DivergenceRule { max_abs: 8.0 };
    let mut agent = Agent::new(cfg).unwrap();
    agent.set_weights(c.weights.clone());
    let x = [0u32, 1];
    let t = Transition {
        x: &x,
        a: c.a,
        r: c.r,
        x_next: Some(x_next),
    };
    let report = agent.update(&t);
    if let Some(why) = report.diverged {
        let bits = |w: &Weights<f64>| {
            let mut b: Vec<u64> = w
                .vectors()
                .iter()
                .flat_map(|v| v.iter().map(|x| x.to_bits()))
                .collect();
            b.push(w.r_bar.to_bits());
            b
        };
        assert_eq!(bits(agent.weights()), bits(&c.weights), "{why:?} step");
        assert!(agent.traces().e_v.iter().all(|&e| e == 0.0));
        assert_eq!(agent.diverged(), Some(why));
        // Every later step is refused, even a harmless one.
        let harmless = Transition {
            x: &[4, 5],
            a: 0.0,
            r: 0.0,
            x_next: Some(&[6, 7]),
        };
        assert_eq!(agent.update(&harmless).diverged, Some(why));
        assert_eq!(bits(agent.weights()), bits(&c.weights));
    }
    report.diverged
}

#[test]
fn delta_at_max_abs_is_within_and_above_it_diverges() {
    let next = [2u32, 3];
    let at = Case { r: 8.0, ..case() };
    assert_eq!(cause(&at, &next), None);
    let at = Case { r: -8.0, ..case() };
    assert_eq!(cause(&at, &next), None);
    let above = Case {
        r: 8f64.next_up(),
        ..case()
    };
    assert_eq!(cause(&above, &next), Some(DivergenceCause::Delta));
    let nan = Case {
        r: f64::NAN,
        ..case()
    };
    assert_eq!(cause(&nan, &next), Some(DivergenceCause::Delta));
}

#[test]
fn values_of_s_and_of_s_next_are_each_bounded() {
    // v(s) = v(s′) = 10 > 8, δ = 0: the value, not δ.
    let mut c = case();
    c.weights.v[0] = 5.0;
    c.weights.v[1] = 5.0;
    assert_eq!(cause(&c, &[0, 1]), Some(DivergenceCause::Value));
    // v(s) = 0, v(s′) = 10 with γ = ½: δ = 5 within, v(s′) not.
    let mut c = case();
    c.gamma = 0.5;
    c.weights.v[2] = 5.0;
    c.weights.v[3] = 5.0;
    assert_eq!(cause(&c, &[2, 3]), Some(DivergenceCause::Value));
    // v(s′) = 8 exactly is within.
    c.weights.v[3] = 3.0;
    assert_eq!(cause(&c, &[2, 3]), None);
}

#[test]
fn the_first_cause_in_the_rule_order_is_reported() {
    // δ = 10 − 0 and v(s′) = 10: δ first.
    let mut c = case();
    c.weights.v[2] = 5.0;
    c.weights.v[3] = 5.0;
    assert_eq!(cause(&c, &[2, 3]), Some(DivergenceCause::Delta));
    // v(s) = v(s′) = 10 and μ = 10: the value first.
    let mut c = case();
    c.weights.v[0] = 5.0;
    c.weights.v[1] = 5.0;
    c.weights.u_mu[0] = 5.0;
    c.weights.u_mu[1] = 5.0;
    c.a = 10.0;
    assert_eq!(cause(&c, &[0, 1]), Some(DivergenceCause::Value));
    // μ = 10 and u_σ·x = ∞: μ first.
    c.weights.v = vec![0.0; N];
    c.weights.u_sigma[0] = f64::INFINITY;
    assert_eq!(cause(&c, &[2, 3]), Some(DivergenceCause::Mean));
}

#[test]
fn mean_log_sigma_compatible_features_and_natural_gradient() {
    let next = [2u32, 3];
    // μ = −8 is within, −8 − ulp is not.
    let mut c = case();
    c.weights.u_mu[0] = -4.0;
    c.weights.u_mu[1] = -4.0;
    c.a = -8.0;
    assert_eq!(cause(&c, &next), None);
    c.weights.u_mu[0] = (-8f64).next_down();
    c.weights.u_mu[1] = 0.0;
    assert_eq!(cause(&c, &next), Some(DivergenceCause::Mean));
    // u_σ·x = +∞ (σ itself stays finite through the exponent guard).
    let mut c = case();
    c.weights.u_sigma[0] = f64::INFINITY;
    assert_eq!(cause(&c, &next), Some(DivergenceCause::LogSigma));
    // u_σ·x = −700: σ = e^−700 and σ² underflows to 0, so ψ_μ = (a − μ)/σ²
    // is infinite.
    let mut c = case();
    c.weights.u_sigma[0] = -350.0;
    c.weights.u_sigma[1] = -350.0;
    assert_eq!(cause(&c, &next), Some(DivergenceCause::Compatible));
    // Only ψ_σ non-finite: a − μ = 1e200 so (a − μ)² overflows while
    // (a − μ)/σ² = 1e200 (σ = 1) stays finite. μ is within, δ is 0.
    let mut c = case();
    c.a = 1e200;
    assert_eq!(cause(&c, &next), Some(DivergenceCause::Compatible));
    // INAC with w_μ·x = ∞: ψᵀw is infinite (ψ_μ = a − μ = ½ ≠ 0).
    let mut c = case();
    c.algorithm = Algorithm::INAC;
    c.weights.w_mu[0] = f64::MAX;
    c.weights.w_mu[1] = f64::MAX;
    assert_eq!(cause(&c, &next), Some(DivergenceCause::NaturalGradient));
    // …and finite w is fine.
    c.weights.w_mu[1] = -f64::MAX;
    assert_eq!(cause(&c, &next), None);
}
