//! The forward view (Section II-B, III): λ-returns, eq. (6), and the
//! forward-view updates, eq. (7), for offline use — in tests, and to check
//! another implementation's backward view.
//!
//! With all weights held fixed through a sequence of transitions, the summed
//! backward-view increments of [`crate::agent`] (eq. 8, computed by an agent
//! in [`crate::agent::UpdateMode::Offline`]) equal the summed forward-view
//! increments computed here, in exact arithmetic. The sequence is one episode
//! (it may end in a terminal s′) or a stretch of a continuing task; either way
//! the λ-return of the last step bootstraps fully from v(s_T):
//! R^λ_{T−1} = r_T − r̄ + γ·v(s_T), i.e. R^λ_T := v(s_T) (0 when terminal).

use crate::agent::{AgentConfig, Weights};
use crate::policy::{Gaussian, dot_active};
use crate::real::Real;

/// One recorded transition (s, a, r, s′) with binary features.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedStep<R> {
    /// Active features of s.
    pub x: Vec<u32>,
    /// The sampled, unclipped action.
    pub a: R,
    /// The reward.
    pub r: R,
    /// Active features of s′; `None` when s′ is terminal.
    pub x_next: Option<Vec<u32>>,
}

/// The λ-returns R^λ_t of eq. (6) for every step, under fixed critic weights
/// `v` and fixed r̄ (0 in the starting-state setting):
/// R^λ_t = r_{t+1} − r̄ + γ(1−λ)·v(s_{t+1}) + γλ·R^λ_{t+1}.
pub fn lambda_returns<R: Real>(
    v: &[R],
    steps: &[RecordedStep<R>],
    gamma: R,
    lambda: R,
    r_bar: R,
) -> Vec<R> {
    let mut out = vec![R::ZERO; steps.len()];
    // R^λ_{t+1}, starting from R^λ_T := v(s_T).
    let mut next_return = match steps.last() {
        Some(last) => last
            .x_next
            .as_deref()
            .map_or(R::ZERO, |xn| dot_active(v, xn)),
        None => return out,
    };
    for (t, step) in steps.iter().enumerate().rev() {
        let v_next = step
            .x_next
            .as_deref()
            .map_or(R::ZERO, |xn| dot_active(v, xn));
        let ret =
            (step.r - r_bar) + gamma * (R::ONE - lambda) * v_next + gamma * lambda * next_return;
        out[t] = ret;
        next_return = ret;
    }
    out
}

/// The forward-view increments summed over a sequence, each weight vector
/// laid out like [`Weights`].
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardSums<R> {
    /// Σ_t α_v·δ^λ_t·x(s_t): the λ-return critic update (0 for A).
    pub v: Vec<R>,
    /// Σ_t α_u·δ^λ_t·ψ_μ,t, eq. (7) (AC family); Σ_t α_u·w_μ for INAC.
    pub u_mu: Vec<R>,
    /// Σ_t α_u·δ^λ_t·ψ_σ,t, eq. (7) (AC family); Σ_t α_u·w_σ for INAC.
    pub u_sigma: Vec<R>,
    /// INAC: Σ_t α_w·(δ^λ_t − ψ_tᵀw)·ψ_μ,t (0 otherwise).
    pub w_mu: Vec<R>,
    /// INAC: Σ_t α_w·(δ^λ_t − ψ_tᵀw)·ψ_σ,t (0 otherwise).
    pub w_sigma: Vec<R>,
    /// The λ-errors δ^λ_t = R^λ_t − v(s_t), one per step.
    pub delta_lambda: Vec<R>,
}

/// The forward view of `cfg`'s algorithm over `steps` with `weights` fixed:
/// δ^λ_t = R^λ_t − v(s_t) (eq. 7, baseline b = v), the compatible features ψ_t
/// of eq. (9)–(10) (σ²-scaled per `cfg.sigma_scaling`) at the fixed policy.
pub fn forward_view<R: Real>(
    cfg: &AgentConfig<R>,
    weights: &Weights<R>,
    steps: &[RecordedStep<R>],
) -> ForwardSums<R> {
    let n = cfg.n_features;
    let returns = lambda_returns(&weights.v, steps, cfg.gamma, cfg.lambda, weights.r_bar);
    let mut sums = ForwardSums {
        v: vec![R::ZERO; n],
        u_mu: vec![R::ZERO; n],
        u_sigma: vec![R::ZERO; n],
        w_mu: vec![R::ZERO; n],
        w_sigma: vec![R::ZERO; n],
        delta_lambda: Vec::with_capacity(steps.len()),
    };
    for (step, &ret) in steps.iter().zip(&returns) {
        let delta_lambda = ret - dot_active(&weights.v, &step.x);
        sums.delta_lambda.push(delta_lambda);
        if cfg.algorithm.has_critic() {
            for &i in &step.x {
                sums.v[i as usize] += cfg.alpha_v * delta_lambda;
            }
        }
        let pi = Gaussian::at(&weights.u_mu, &weights.u_sigma, &step.x, &cfg.policy);
        let psi = pi.compatible(step.a, cfg.sigma_scaling);
        if cfg.algorithm.is_natural() {
            let psi_w = psi.mean * dot_active(&weights.w_mu, &step.x)
                + psi.sigma * dot_active(&weights.w_sigma, &step.x);
            for &i in &step.x {
                let i = i as usize;
                sums.w_mu[i] += cfg.alpha_w * (delta_lambda - psi_w) * psi.mean;
                sums.w_sigma[i] += cfg.alpha_w * (delta_lambda - psi_w) * psi.sigma;
            }
            for i in 0..n {
                sums.u_mu[i] += cfg.alpha_u * weights.w_mu[i];
                sums.u_sigma[i] += cfg.alpha_u * weights.w_sigma[i];
            }
        } else {
            for &i in &step.x {
                let i = i as usize;
                sums.u_mu[i] += cfg.alpha_u * delta_lambda * psi.mean;
                sums.u_sigma[i] += cfg.alpha_u * delta_lambda * psi.sigma;
            }
        }
    }
    sums
}
