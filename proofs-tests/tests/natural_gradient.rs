//! Policy gradient and natural gradient, computed exactly (Sections II–IV of
//! Degris, Pilarski & Sutton 2012).
//!
//! # The MDP
//!
//! [`N`] = 3 states with tabular features x(s) = e_s, so the paper's policy
//! (μ0 = 0, σ0 = 1, ε = 0, no σ bound) has 2N parameters
//! θ = (u_μ, u_σ): μ(s) = u_μ[s], σ(s) = exp(u_σ[s]). A continuous action
//! a ∈ ℝ with
//!
//! - reward r(s, a) = −(a − c_s)², so r̄(s) = E_a[r] = −((μ − c_s)² + σ²);
//! - transitions that depend smoothly on the action,
//!   P(s′ | s, a) = (1 − q_s(a))·P0[s][s′] + q_s(a)·P1[s][s′] with the
//!   Gaussian bump q_s(a) = exp(−(a − m_s)²/(2ℓ²)) ∈ (0, 1], whose mean under
//!   N(μ, σ²) is exact: E_a[q_s] = ℓ/√(ℓ² + σ²)·exp(−(μ − m_s)²/(2(ℓ² + σ²))).
//!
//! P0 and P1 have all entries positive, so every policy's chain is ergodic.
//! Everything about the policy's own chain (P^π, r̄) is in closed form, and
//! d^π, v^π and J follow by linear solves (faer):
//!
//! - average reward: dᵀ(I − P^π) = 0, Σd = 1, solved as
//!   (I − P^πᵀ + 11ᵀ)d = 1; J = d·r̄; the differential values from the
//!   Poisson equation (I − P^π)v = r̄ − J·1 normalised by d·v = 0, solved as
//!   (I − P^π + 1dᵀ)v = r̄ − J·1;
//! - starting state s0 with γ < 1: v = (I − γP^π)⁻¹r̄, J = v(s0) and the
//!   discounted occupancy dᵀ = e_{s0}ᵀ(I − γP^π)⁻¹ (the paper's Σ_t γᵗ P(s_t = s)).
//!
//! Integrals over the action of anything that is not in closed form use a
//! [`GH_NODES`]-node Gauss–Hermite rule, with the compatible features
//! evaluated **by the reference** (`Gaussian::compatible`, `SigmaScaling::None`,
//! eq. (9)–(10)) at the nodes.
//!
//! # The claims
//!
//! 1. The policy-gradient theorem, eq. (2)–(4), with
//!    Q(s, a) = r(s, a) − r̄(π) + γ·Σ_s′ P(s′|s, a) v(s′), equals a central
//!    finite difference of the exact J in each of the 2N parameters, at random
//!    θ, in both settings; a baseline b(s) does not change it.
//! 2. The reference's INAC agent, run on the simulated MDP with the policy
//!    fixed (α_u = 0) and the critic fixed at the exact v^π and r̄ = J
//!    (α_v = α_r = 0), drives w to the natural gradient G(u)⁻¹∇J, with G the
//!    Fisher matrix of Section III-B, for λ = 0 and for λ > 0 (with an exact
//!    critic E[δ_t ψ_{t−k}] = 0 for k ≥ 1, so the trace adds no bias). The
//!    plain gradient ∇J is far from w, so the comparison is not vacuous.
//!
//! Seen to fail (each broken on purpose once, then restored):
//! - ψ_σ's sign flipped in the policy-gradient sum here: both FD tests fail
//!   at the first case (|PGT − FD|∞ ≈ 1.6 and 15 against tolerances ~1e-6 and
//!   ~1e-5), and so do the INAC tests (they re-check ∇J against FD);
//! - INAC's w compared to ∇J instead of G⁻¹∇J: relative error 1.13 against
//!   0.02 (kept below as an asserted negative control, with two wrong Fisher
//!   matrices);
//! - in a scratch copy of the reference (not in reference/): the Fisher term
//!   of the w update with a + sign makes w overflow and the run diverge near
//!   step 5e5; ψ_σ's sign flipped in `Gaussian::compatible` fails both FD
//!   tests and the INAC tests; the actor trace adding ψ before decaying
//!   (e ← γλ(e + ψ)) moves w's fixed point to λ·G⁻¹∇J: w̄ = 0 for λ = 0 and
//!   relative error 0.40 for λ = 0.6.

use acrl_reference::agent::Weights;
use acrl_reference::rng::{DrawKey, Stream, gaussian, uniform};
use acrl_reference::{
    Agent, AgentConfig, Algorithm, Gaussian, PolicyParams, Setting, SigmaScaling, Transition,
};
use faer::Mat;
use faer::linalg::solvers::Solve;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::sync::OnceLock;

/// Number of states.
const N: usize = 3;
/// Number of policy parameters, θ = (u_μ, u_σ).
const NP: usize = 2 * N;
/// Reward targets c_s: r(s, a) = −(a − c_s)².
const C: [f64; N] = [0.5, -1.0, 1.5];
/// Centres m_s of the bump q_s(a) that mixes P1 into P0.
const M: [f64; N] = [0.8, -0.3, 0.0];
/// Width ℓ of the bump q_s.
const ELL: f64 = 1.0;
/// Transition matrix when q = 0 (rows sum to 1, all entries > 0).
const P0: [[f64; N]; N] = [[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.2, 0.7]];
/// Transition matrix when q = 1 (rows sum to 1, all entries > 0).
const P1: [[f64; N]; N] = [[0.1, 0.2, 0.7], [0.6, 0.1, 0.3], [0.3, 0.6, 0.1]];
/// Discount rate and start state of the starting-state setting.
const GAMMA: f64 = 0.9;
const S0: usize = 0;

/// Gauss–Hermite nodes. The integrands are polynomials (degree ≤ 4) times
/// q_s(μ + √2σt), an entire function with |f(x + iy)| ≤ e^{σ²y²}; the rule's
/// error for such f is ~exp(−2K/σ²) (optimising the strip width in the
/// standard strip-analyticity bound), which for σ ≤ e^{0.7} ≈ 2.01 and K = 100
/// is ~1e-22: far below f64 rounding. Checked in
/// `gauss_hermite_rule_reproduces_closed_forms`.
const GH_NODES: usize = 100;

/// Parameter ranges of the random policies: |μ| ≤ 1.5 puts the means away
/// from the reward targets (a sizeable gradient), and |u_σ| ≤ 0.7 keeps
/// σ ∈ [0.50, 2.01], inside the range the quadrature bound above covers.
const U_MU_MAX: f64 = 1.5;
const U_SIGMA_MAX: f64 = 0.7;

/// The central difference step h. The central difference's error is
/// h²/6·|J‴| (truncation) + ~ε_J/h (rounding of J, ε_J ≈ a few ulp of |J| ≲ 1e-14
/// after 3×3 solves): with J‴ = O(10) on these ranges, about 2e-10 + 1e-9.
const FD_STEP: f64 = 1e-5;
/// Tolerance of |∇J_PGT − ∇J_FD|_∞, relative to max(1, |∇J|_∞): the error
/// budget above is ~1e-9, so 1e-6 leaves three orders of margin, while any
/// mistake in the theorem's ingredients (ψ's sign or scale, a missing d(s),
/// the action dependence of P) changes the gradient at order 1e-1 or more.
const FD_TOL: f64 = 1e-6;
/// Baseline independence: Σ_k ω_k ψ(a_k) = 0 exactly for a rule exact on
/// polynomials of degree ≤ 2, so b only enters through rounding: sums of ~100
/// terms of size ≲ 10·|b| ≈ 1e2, i.e. ~1e-12.
const BASELINE_TOL: f64 = 1e-10;

/// A fixed seed for proptest, so every run draws the same cases.
const PROPTEST_SEED: u64 = 2012;
/// Cases per proptest (each costs ~13 exact solves and a few thousand
/// quadrature terms; a handful covers the parameter box).
const PROPTEST_CASES: u32 = 12;

/// The seed of the simulated INAC runs (actions and transitions are
/// counter-based draws addressed by (seed, run, step, stream)).
const SIM_SEED: u32 = 2012;

/// The Gauss–Hermite rule: ∫ e^{−t²} f(t) dt ≈ Σ w_k f(t_k).
struct GaussHermite {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

/// The rule for weight e^{−t²} with `n` nodes, by Newton's method on the
/// orthonormal Hermite recurrence (Numerical Recipes' `gauher`).
fn gauss_hermite(n: usize) -> GaussHermite {
    let pim4 = std::f64::consts::PI.powf(-0.25);
    let nf = n as f64;
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut z: f64 = 0.0;
    for i in 0..n.div_ceil(2) {
        // Initial guesses of the i-th largest root (Numerical Recipes).
        z = match i {
            0 => (2.0 * nf + 1.0).sqrt() - 1.85575 * (2.0 * nf + 1.0).powf(-0.16667),
            1 => z - 1.14 * nf.powf(0.426) / z,
            2 => 1.86 * z - 0.86 * x[0],
            3 => 1.91 * z - 0.91 * x[1],
            _ => 2.0 * z - x[i - 2],
        };
        let mut pp = 0.0;
        let mut converged = false;
        for _ in 0..100 {
            let (mut p1, mut p2) = (pim4, 0.0);
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                let jf = j as f64;
                p1 = z * (2.0 / (jf + 1.0)).sqrt() * p2 - (jf / (jf + 1.0)).sqrt() * p3;
            }
            pp = (2.0 * nf).sqrt() * p2;
            let z1 = z;
            z = z1 - p1 / pp;
            if (z - z1).abs() <= 1e-15 * z.abs().max(1.0) {
                converged = true;
                break;
            }
        }
        assert!(converged, "Gauss–Hermite root {i} of {n} did not converge");
        x[i] = z;
        x[n - 1 - i] = -z;
        w[i] = 2.0 / (pp * pp);
        w[n - 1 - i] = w[i];
    }
    GaussHermite {
        nodes: x,
        weights: w,
    }
}

fn gh() -> &'static GaussHermite {
    static RULE: OnceLock<GaussHermite> = OnceLock::new();
    RULE.get_or_init(|| gauss_hermite(GH_NODES))
}

/// E[f(a)] for a ~ N(μ, σ²): Σ_k (w_k/√π) f(μ + √2σ t_k).
fn expect(g: Gaussian<f64>, mut f: impl FnMut(f64) -> f64) -> f64 {
    let rule = gh();
    let scale = std::f64::consts::SQRT_2 * g.sigma;
    let norm = std::f64::consts::PI.sqrt().recip();
    rule.nodes
        .iter()
        .zip(&rule.weights)
        .map(|(&t, &w)| w * norm * f(g.mu + scale * t))
        .sum()
}

/// r(s, a).
fn reward(s: usize, a: f64) -> f64 {
    -(a - C[s]).powi(2)
}

/// q_s(a), the weight of P1 in P(·|s, a).
fn q(s: usize, a: f64) -> f64 {
    (-(a - M[s]).powi(2) / (2.0 * ELL * ELL)).exp()
}

/// E_a[r(s, a)] under N(μ, σ²), exact.
fn reward_mean(s: usize, g: Gaussian<f64>) -> f64 {
    -((g.mu - C[s]).powi(2) + g.sigma * g.sigma)
}

/// E_a[q_s(a)] under N(μ, σ²), exact (a Gaussian convolved with a Gaussian).
fn q_mean(s: usize, g: Gaussian<f64>) -> f64 {
    let var = ELL * ELL + g.sigma * g.sigma;
    (ELL * ELL / var).sqrt() * (-(g.mu - M[s]).powi(2) / (2.0 * var)).exp()
}

/// The row P(·|s) for mixing weight `qv`.
fn p_row(s: usize, qv: f64) -> [f64; N] {
    std::array::from_fn(|t| (1.0 - qv) * P0[s][t] + qv * P1[s][t])
}

/// The objective's setting.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Objective {
    AverageReward,
    StartingState,
}

/// A policy θ = (u_μ, u_σ).
type Theta = [f64; NP];

/// The reference's Gaussian at state s for θ (tabular features x(s) = e_s).
fn policy_at(theta: &Theta, s: usize) -> Gaussian<f64> {
    Gaussian::at(
        &theta[..N],
        &theta[N..],
        &[s as u32],
        &PolicyParams::paper(),
    )
}

/// Everything exact about one policy.
#[derive(Clone, Debug)]
struct Exact {
    objective: Objective,
    pi: [Gaussian<f64>; N],
    /// d^π: stationary distribution or discounted occupancy from S0.
    d: [f64; N],
    /// v^π: differential values (d·v = 0) or discounted values.
    v: [f64; N],
    /// J(π).
    j: f64,
}

impl Exact {
    /// γ of the objective (1 in the average-reward setting).
    fn gamma(&self) -> f64 {
        match self.objective {
            Objective::AverageReward => 1.0,
            Objective::StartingState => GAMMA,
        }
    }

    /// r̄(π) subtracted from every reward: J, or 0 in the starting-state setting.
    fn r_ref(&self) -> f64 {
        match self.objective {
            Objective::AverageReward => self.j,
            Objective::StartingState => 0.0,
        }
    }

    /// Q^π(s, a) = r(s, a) − r̄(π) + γ Σ_s′ P(s′|s, a) v(s′).
    fn q_value(&self, s: usize, a: f64, transitions: Transitions) -> f64 {
        let qv = match transitions {
            Transitions::ActionDependent => q(s, a),
            Transitions::Frozen => q_mean(s, self.pi[s]),
        };
        let row = p_row(s, qv);
        let next: f64 = row.iter().zip(&self.v).map(|(p, v)| p * v).sum();
        reward(s, a) - self.r_ref() + self.gamma() * next
    }
}

/// How Q sees the transitions: the true P(·|s, a), or (a deliberately wrong
/// negative control) P^π(·|s) with the action's influence on s′ dropped.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Transitions {
    ActionDependent,
    Frozen,
}

fn solve(a: &Mat<f64>, b: &[f64; N]) -> [f64; N] {
    let rhs = Mat::from_fn(N, 1, |i, _| b[i]);
    let x = a.partial_piv_lu().solve(&rhs);
    std::array::from_fn(|i| x[(i, 0)])
}

/// d^π, v^π and J for θ, by linear solves.
fn exact(theta: &Theta, objective: Objective) -> Exact {
    let pi: [Gaussian<f64>; N] = std::array::from_fn(|s| policy_at(theta, s));
    let p: [[f64; N]; N] = std::array::from_fn(|s| p_row(s, q_mean(s, pi[s])));
    let r: [f64; N] = std::array::from_fn(|s| reward_mean(s, pi[s]));
    let eye = |i: usize, k: usize| if i == k { 1.0 } else { 0.0 };
    let (d, v, j) = match objective {
        Objective::AverageReward => {
            // (I − Pᵀ + 11ᵀ) d = 1.
            let a = Mat::from_fn(N, N, |i, k| eye(i, k) - p[k][i] + 1.0);
            let d = solve(&a, &[1.0; N]);
            let j: f64 = d.iter().zip(&r).map(|(d, r)| d * r).sum();
            // (I − P + 1dᵀ) v = r̄ − J·1.
            let a = Mat::from_fn(N, N, |i, k| eye(i, k) - p[i][k] + d[k]);
            let v = solve(&a, &std::array::from_fn(|s| r[s] - j));
            (d, v, j)
        }
        Objective::StartingState => {
            let v = solve(&Mat::from_fn(N, N, |i, k| eye(i, k) - GAMMA * p[i][k]), &r);
            let at = Mat::from_fn(N, N, |i, k| eye(i, k) - GAMMA * p[k][i]);
            let d = solve(&at, &std::array::from_fn(|s| eye(s, S0)));
            (d, v, v[S0])
        }
    };
    Exact {
        objective,
        pi,
        d,
        v,
        j,
    }
}

/// ∇J by the policy-gradient theorem, eq. (3)/(4):
/// Σ_s d(s) E_{a∼π}[ψ(s, a)(Q(s, a) − b(s))], ψ from the reference.
fn pgt_gradient(ex: &Exact, baseline: &[f64; N], transitions: Transitions) -> Theta {
    let mut grad = [0.0; NP];
    for s in 0..N {
        let g = ex.pi[s];
        let adv = |a: f64| ex.q_value(s, a, transitions) - baseline[s];
        let psi = |a: f64| g.compatible(a, SigmaScaling::None);
        grad[s] = ex.d[s] * expect(g, |a| psi(a).mean * adv(a));
        grad[N + s] = ex.d[s] * expect(g, |a| psi(a).sigma * adv(a));
    }
    grad
}

/// The central difference (J(θ + h e_i) − J(θ − h e_i))/(2h) in each parameter.
fn fd_gradient(theta: &Theta, objective: Objective) -> Theta {
    std::array::from_fn(|i| {
        let (mut plus, mut minus) = (*theta, *theta);
        plus[i] += FD_STEP;
        minus[i] -= FD_STEP;
        (exact(&plus, objective).j - exact(&minus, objective).j) / (2.0 * FD_STEP)
    })
}

/// G(u) = Σ_s d(s) E_a[ψψᵀ], ψ from the reference, by quadrature.
fn fisher(ex: &Exact) -> Mat<f64> {
    let mut g = Mat::<f64>::zeros(NP, NP);
    for s in 0..N {
        let pi = ex.pi[s];
        let psi = |a: f64| pi.compatible(a, SigmaScaling::None);
        g[(s, s)] = ex.d[s] * expect(pi, |a| psi(a).mean.powi(2));
        g[(N + s, N + s)] = ex.d[s] * expect(pi, |a| psi(a).sigma.powi(2));
        let cross = ex.d[s] * expect(pi, |a| psi(a).mean * psi(a).sigma);
        g[(s, N + s)] = cross;
        g[(N + s, s)] = cross;
    }
    g
}

/// G⁻¹∇J.
fn natural_gradient(g: &Mat<f64>, grad: &Theta) -> Theta {
    let rhs = Mat::from_fn(NP, 1, |i, _| grad[i]);
    let x = g.partial_piv_lu().solve(&rhs);
    std::array::from_fn(|i| x[(i, 0)])
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn dist(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn theta_strategy() -> impl Strategy<Value = Theta> {
    (
        prop::array::uniform3(-U_MU_MAX..U_MU_MAX),
        prop::array::uniform3(-U_SIGMA_MAX..U_SIGMA_MAX),
    )
        .prop_map(|(mu, sigma)| std::array::from_fn(|i| if i < N { mu[i] } else { sigma[i - N] }))
}

fn proptest_config() -> ProptestConfig {
    ProptestConfig {
        cases: PROPTEST_CASES,
        rng_seed: RngSeed::Fixed(PROPTEST_SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// The policy-gradient theorem against the finite difference, at θ.
fn check_pgt_against_fd(theta: &Theta, objective: Objective) -> Result<(), TestCaseError> {
    let ex = exact(theta, objective);
    let pgt = pgt_gradient(&ex, &ex.v, Transitions::ActionDependent);
    let fd = fd_gradient(theta, objective);
    let scale = max_abs(&pgt).max(1.0);
    let err = max_abs(&std::array::from_fn::<f64, NP, _>(|i| pgt[i] - fd[i]));
    println!(
        "{objective:?}: J = {:.6}, |∇J|∞ = {:.4}, |PGT − FD|∞ = {err:.2e} (tol {:.1e})",
        ex.j,
        max_abs(&pgt),
        FD_TOL * scale
    );
    prop_assert!(
        err <= FD_TOL * scale,
        "θ = {theta:?}: PGT {pgt:?} vs FD {fd:?}, error {err:e}"
    );
    // Negative control: dropping the action's effect on s′ from Q must be
    // caught by the same comparison, so the test sees more than the reward term.
    let frozen = pgt_gradient(&ex, &ex.v, Transitions::Frozen);
    let frozen_err = max_abs(&std::array::from_fn::<f64, NP, _>(|i| frozen[i] - fd[i]));
    prop_assert!(
        frozen_err > 100.0 * FD_TOL * scale,
        "θ = {theta:?}: the frozen-transition gradient is within {frozen_err:e} of FD"
    );
    Ok(())
}

proptest! {
    #![proptest_config(proptest_config())]

    #[test]
    fn prop_policy_gradient_theorem_matches_finite_difference_of_j(theta in theta_strategy()) {
        check_pgt_against_fd(&theta, Objective::AverageReward)?;
    }

    #[test]
    fn prop_policy_gradient_theorem_matches_finite_difference_of_j_starting_state(
        theta in theta_strategy()
    ) {
        check_pgt_against_fd(&theta, Objective::StartingState)?;
    }

    #[test]
    fn prop_baseline_does_not_change_the_policy_gradient(
        theta in theta_strategy(),
        b in prop::array::uniform3(-10.0..10.0f64),
    ) {
        for objective in [Objective::AverageReward, Objective::StartingState] {
            let ex = exact(&theta, objective);
            let with_v = pgt_gradient(&ex, &ex.v, Transitions::ActionDependent);
            let with_0 = pgt_gradient(&ex, &[0.0; N], Transitions::ActionDependent);
            let with_b = pgt_gradient(&ex, &b, Transitions::ActionDependent);
            for other in [with_0, with_b] {
                let err = max_abs(&std::array::from_fn::<f64, NP, _>(|i| with_v[i] - other[i]));
                prop_assert!(err <= BASELINE_TOL, "{objective:?} θ = {theta:?}: {err:e}");
            }
        }
    }
}

/// Quadrature sanity: the rule integrates the closed forms it stands beside.
#[test]
fn gauss_hermite_rule_reproduces_closed_forms() {
    let rule = gh();
    let total: f64 = rule.weights.iter().sum();
    assert!(
        (total - std::f64::consts::PI.sqrt()).abs() < 1e-14,
        "Σw = {total}"
    );
    // Exact values ~1, sums of 100 positive-weight terms: 1e-13 is ~500 ulp.
    let tol = 1e-13;
    for (mu, sigma) in [(0.0, 1.0), (1.5, 2.01), (-1.5, 0.5), (0.3, 1.7)] {
        let g = Gaussian { mu, sigma };
        for s in 0..N {
            let e_q = expect(g, |a| q(s, a));
            assert!((e_q - q_mean(s, g)).abs() < tol, "E[q_{s}] at {g:?}: {e_q}");
            let e_r = expect(g, |a| reward(s, a));
            assert!((e_r - reward_mean(s, g)).abs() < tol * (1.0 + e_r.abs()));
        }
        // The Fisher blocks of one state: E[ψ_μ²] = 1/σ², E[ψ_σ²] = 2, E[ψ_μψ_σ] = 0.
        let psi = |a: f64| g.compatible(a, SigmaScaling::None);
        let mm = expect(g, |a| psi(a).mean.powi(2));
        let ss = expect(g, |a| psi(a).sigma.powi(2));
        let ms = expect(g, |a| psi(a).mean * psi(a).sigma);
        assert!((mm * sigma * sigma - 1.0).abs() < tol, "E[ψ_μ²] = {mm}");
        assert!((ss - 2.0).abs() < tol, "E[ψ_σ²] = {ss}");
        assert!(ms.abs() < tol, "E[ψ_μψ_σ] = {ms}");
    }
}

/// The exact solutions satisfy their defining equations (so the FD test is
/// about the gradient, not about the solver).
#[test]
fn exact_solutions_satisfy_their_equations() {
    let theta = INAC_THETA;
    for objective in [Objective::AverageReward, Objective::StartingState] {
        let ex = exact(&theta, objective);
        let p: [[f64; N]; N] = std::array::from_fn(|s| p_row(s, q_mean(s, ex.pi[s])));
        let r: [f64; N] = std::array::from_fn(|s| reward_mean(s, ex.pi[s]));
        let gamma = ex.gamma();
        for s in 0..N {
            // Bellman / Poisson: v(s) = r̄(s) − r̄(π) + γ Σ P v, i.e. E_a[Q(s, a)] = v(s).
            let pv: f64 = (0..N).map(|t| p[s][t] * ex.v[t]).sum();
            assert!((ex.v[s] - (r[s] - ex.r_ref() + gamma * pv)).abs() < 1e-12);
            let eq = expect(ex.pi[s], |a| ex.q_value(s, a, Transitions::ActionDependent));
            assert!(
                (eq - ex.v[s]).abs() < 1e-12,
                "{objective:?} E[Q(s, ·)] = {eq} vs v = {}",
                ex.v[s]
            );
            // d: stationary (dᵀP = dᵀ) or occupancy (dᵀ = e_{s0}ᵀ + γ dᵀP).
            let dp: f64 = (0..N).map(|t| ex.d[t] * p[t][s]).sum();
            let start = if objective == Objective::StartingState && s == S0 {
                1.0
            } else {
                0.0
            };
            assert!((ex.d[s] - (start + gamma * dp)).abs() < 1e-12);
        }
        match objective {
            Objective::AverageReward => {
                assert!((ex.d.iter().sum::<f64>() - 1.0).abs() < 1e-14);
                assert!(
                    ex.d.iter()
                        .zip(&ex.v)
                        .map(|(d, v)| d * v)
                        .sum::<f64>()
                        .abs()
                        < 1e-12
                );
            }
            Objective::StartingState => {
                // Σ_s d(s) = Σ_t γᵗ = 1/(1 − γ).
                assert!((ex.d.iter().sum::<f64>() * (1.0 - GAMMA) - 1.0).abs() < 1e-12);
            }
        }
    }
}

/// The policy of the INAC runs: σ = e^{u_σ} ∈ {1.65, 0.67, 1.35} ≠ 1 and means
/// away from the reward targets, so G is far from the identity and ∇J sizeable.
const INAC_THETA: Theta = [0.4, -0.2, 0.6, 0.5, -0.4, 0.3];
/// INAC's step size α_w. w forgets its start in ~1/(α_w·λ_min(G)) steps;
/// here λ_min(G) = d(0)/σ(0)² ≈ 0.13, so ~4e3 steps, far inside the discarded
/// first half. The Polyak average of constant-step linear stochastic
/// approximation with Markov noise is biased by O(α_w) (relative ~1e-3 here).
const INAC_ALPHA_W: f64 = 2e-3;
/// Steps per run (~0.7 s each in the dev build); w is averaged over the
/// second half.
const INAC_STEPS: u32 = 4_000_000;
/// Batches of the batch-means standard error of the average (100 000 steps
/// each, ≫ the ~4e3-step correlation time of w).
const INAC_BATCHES: usize = 20;
/// Bound on |w̄ − G⁻¹∇J| / |G⁻¹∇J|. The statistical error of the average is
/// measured by batch means (printed: ~0.05% for λ = 0, ~0.2% for λ = 0.6, the
/// trace correlating successive updates) and asserted to be ≤ 1/4 of this, so
/// the bound is a ≥ 4σ statement; the O(α_w) bias is ~0.1%. The fixed points
/// of plausible mistakes are much farther (negative controls, asserted to be
/// more than 4× this away): ∇J itself (G = I) by 113%, a Fisher matrix without the
/// d(s) weighting by 180%, one with E[ψ_σ²] = 1 instead of 2 by 45%.
const INAC_REL_TOL: f64 = 0.02;
/// Bound on each component's error in batch-means standard errors. With 20
/// batches the standard error is itself known to ±16%, and the O(α_w) bias is
/// below one standard error here; 6 keeps a deterministic run far from the
/// edge while catching a single wrong component the norm above could hide.
const INAC_Z_MAX: f64 = 6.0;

struct InacRun {
    mean_w: Theta,
    /// Batch-means standard error of each component of the average.
    se: Theta,
}

/// Runs the reference INAC agent on the simulated MDP with the policy and
/// the critic fixed at θ's exact solution; returns the average of w over the
/// second half.
fn run_inac(theta: &Theta, ex: &Exact, lambda: f64, run: u32) -> InacRun {
    let mut cfg = AgentConfig::new(
        Algorithm::INAC,
        Setting::AverageReward,
        N,
        lambda,
        0.0, // α_v: the critic stays at the exact v^π
        0.0, // α_u: the policy stays at θ
        0.0, // α_r: r̄ stays at J
    );
    cfg.alpha_w = INAC_ALPHA_W;
    cfg.sigma_scaling = SigmaScaling::None;
    cfg.policy = PolicyParams::paper();
    cfg.r_bar0 = ex.j;
    assert_eq!(cfg.gamma, 1.0);
    let mut agent = Agent::new(cfg).expect("valid configuration");
    let start = Weights {
        v: ex.v.to_vec(),
        u_mu: theta[..N].to_vec(),
        u_sigma: theta[N..].to_vec(),
        w_mu: vec![0.0; N],
        w_sigma: vec![0.0; N],
        r_bar: ex.j,
    };
    agent.set_weights(start.clone());

    let half = INAC_STEPS / 2;
    let batch_len = half as usize / INAC_BATCHES;
    let mut batch_sums = vec![[0.0; NP]; INAC_BATCHES];
    let mut s = S0;
    for step in 0..INAC_STEPS {
        let x = [s as u32];
        let pi = agent.policy(&x);
        let a = pi.sample(gaussian::<f64>(DrawKey::new(
            SIM_SEED,
            run,
            step,
            Stream::Action,
        )));
        let r = reward(s, a);
        let row = p_row(s, q(s, a));
        let u: f64 = uniform(DrawKey::new(SIM_SEED, run, step, Stream::Env));
        let mut next = N - 1;
        let mut cum = 0.0;
        for (t, p) in row.iter().enumerate() {
            cum += p;
            if u < cum {
                next = t;
                break;
            }
        }
        let report = agent.update(&Transition {
            x: &x,
            a,
            r,
            x_next: Some(&[next as u32]),
        });
        assert!(
            report.diverged.is_none(),
            "diverged at step {step}: {report:?}"
        );
        if step >= half {
            let w = agent.weights();
            let b = ((step - half) as usize / batch_len).min(INAC_BATCHES - 1);
            for i in 0..N {
                batch_sums[b][i] += w.w_mu[i];
                batch_sums[b][N + i] += w.w_sigma[i];
            }
        }
        s = next;
    }
    // The fixed parts really stayed fixed.
    let end = agent.weights();
    assert_eq!(
        (&end.v, &end.u_mu, &end.u_sigma, end.r_bar),
        (&start.v, &start.u_mu, &start.u_sigma, start.r_bar)
    );
    assert!(
        end.w_mu.iter().chain(&end.w_sigma).all(|w| w.is_finite()),
        "w = {end:?}"
    );

    let batch_means: Vec<Theta> = batch_sums
        .iter()
        .map(|b| b.map(|x| x / batch_len as f64))
        .collect();
    let nb = INAC_BATCHES as f64;
    let mean_w: Theta = std::array::from_fn(|i| batch_means.iter().map(|b| b[i]).sum::<f64>() / nb);
    let se: Theta = std::array::from_fn(|i| {
        let var = batch_means
            .iter()
            .map(|b| (b[i] - mean_w[i]).powi(2))
            .sum::<f64>()
            / (nb - 1.0);
        (var / nb).sqrt()
    });
    InacRun { mean_w, se }
}

fn check_inac_converges_to_natural_gradient(lambda: f64, run: u32) {
    let theta = INAC_THETA;
    let ex = exact(&theta, Objective::AverageReward);
    let grad = pgt_gradient(&ex, &ex.v, Transitions::ActionDependent);
    // The exact gradient is the one the FD test validates; re-check it here.
    let fd = fd_gradient(&theta, Objective::AverageReward);
    let fd_err = max_abs(&std::array::from_fn::<f64, NP, _>(|i| grad[i] - fd[i]));
    assert!(
        fd_err <= FD_TOL * max_abs(&grad).max(1.0),
        "PGT vs FD: {fd_err:e}"
    );
    let g = fisher(&ex);
    let natural = natural_gradient(&g, &grad);

    let InacRun { mean_w, se } = run_inac(&theta, &ex, lambda, run);
    let rel_err = dist(&mean_w, &natural) / norm(&natural);
    let rel_se = norm(&se) / norm(&natural);
    let z_max = max_abs(&std::array::from_fn::<f64, NP, _>(|i| {
        (mean_w[i] - natural[i]) / se[i]
    }));
    // Negative controls: the fixed points of plausible mistakes must all be
    // far outside the bound, so passing it means INAC found G⁻¹∇J and nothing
    // else.
    let mut g_without_d = g.clone(); // Σ_s E[ψψᵀ], the d(s) weighting dropped
    let mut g_half_sigma = g.clone(); // E[ψ_σ²] = 1 instead of 2
    for s in 0..N {
        for k in 0..NP {
            for row in [s, N + s] {
                g_without_d[(row, k)] /= ex.d[s];
            }
        }
        g_half_sigma[(N + s, N + s)] /= 2.0;
    }
    let controls = [
        ("∇J (G = I)", grad),
        ("G without d(s)", natural_gradient(&g_without_d, &grad)),
        ("G with E[ψ_σ²] = 1", natural_gradient(&g_half_sigma, &grad)),
    ]
    .map(|(name, wrong)| (name, dist(&mean_w, &wrong) / norm(&wrong)));

    // One println, so the two tests' reports do not interleave.
    let mut report = format!(
        "INAC λ = {lambda}: J = {:.6}, d = {:.4?}, σ = {:.3?}\n  \
         ∇J       = {grad:.4?} (|∇J| = {:.4})\n  \
         G⁻¹∇J    = {natural:.4?}\n  \
         w̄ (INAC) = {mean_w:.4?}\n  \
         |w̄ − G⁻¹∇J|/|G⁻¹∇J| = {rel_err:.4} (tol {INAC_REL_TOL}), batch-means SE {rel_se:.4}, \
         max_i |w̄_i − (G⁻¹∇J)_i|/SE_i = {z_max:.2} (tol {INAC_Z_MAX})",
        ex.j,
        ex.d,
        ex.pi.map(|g| g.sigma),
        norm(&grad),
    );
    for (name, rel) in controls {
        report += &format!("\n  negative control, {name}: |w̄ − w_wrong|/|w_wrong| = {rel:.3}");
    }
    println!("{report}");

    assert!(
        rel_se <= INAC_REL_TOL / 4.0,
        "the average is too noisy for the bound to mean anything: SE {rel_se}"
    );
    assert!(
        rel_err <= INAC_REL_TOL,
        "w̄ {mean_w:?} vs G⁻¹∇J {natural:?}: {rel_err}"
    );
    assert!(
        z_max <= INAC_Z_MAX,
        "w̄ {mean_w:?} vs G⁻¹∇J {natural:?}, SE {se:?}"
    );
    for (name, rel) in controls {
        assert!(
            rel > 4.0 * INAC_REL_TOL,
            "w̄ is within {rel} of the fixed point with {name}: the test cannot tell them apart"
        );
    }
}

#[test]
fn inac_w_converges_to_natural_gradient() {
    check_inac_converges_to_natural_gradient(0.0, 0);
}

#[test]
fn inac_w_converges_to_natural_gradient_with_traces() {
    check_inac_converges_to_natural_gradient(0.6, 1);
}
