//! The learning agent: A, AC, AC-S, INAC and INAC-S with eligibility traces
//! (Section III-B), in both settings, exactly as specified below.
//!
//! One call of [`Agent::update`] processes one transition (s, a, r, s′) with
//! binary features x = x(s), x′ = x(s′) (none when s′ is terminal), in the
//! paper's order (its listings; RLPark agrees):
//! ```text
//! μ, σ  ← policy at s, with the weights before this step        (Section IV)
//! δ     ← ((r − r̄) + γ·(v·x′)) − v·x                             TD error, Section III-A
//! r̄     ← r̄ + α_r·δ
//! e_v   ← (γλ)·e_v ; e_v[x] += 1                                  TD(λ) trace
//! v     ← v + (α_v·δ)·e_v                                         (skipped for A)
//! ψ     ← compatible features at (s, a)                          eq. (9)–(10), σ²-scaled per variant
//! e_u   ← (γλ)·e_u ; e_u[x] += ψ                                  the trace of eq. (8)
//! AC:     u ← u + (α_u·δ)·e_u                                     eq. (8)
//! INAC:   w ← w − (α_w·(ψ·w))·ψ + (α_w·δ)·e_u ;  u ← u + α_u·w     INAC listing
//! ```
//! Pinned details, each a choice where the paper is silent:
//! 1. Products in parentheses are formed first (RLPark does the same).
//! 2. Traces decay then add: every entry is multiplied by γλ, then the active
//!    entries get their feature added. Then every entry with |e_i| ≤ θ (the
//!    trace threshold; RLPark's `ATraces` uses θ = 1e-8 in all three traces)
//!    or with |e_i| < [`Real::TRACE_FLOOR`] (f32: 2⁻¹⁰⁰ ≈ 7.9e-31, f64:
//!    2⁻⁹⁶⁰) is set to 0. θ = 0 gives the paper's dense equations up to that
//!    floor. Why the floor: once γλ ≥ 0.5 an f32 trace entry never reaches 0
//!    (γλ × the smallest subnormal rounds back to itself), so every feature
//!    ever visited would keep a subnormal entry, and entries just above the
//!    subnormal range give subnormal products (α·δ)·e; x86 CPUs (and lavapipe
//!    on them) take about 140× longer for arithmetic on subnormals (measured
//!    here: 13 ns instead of 0.1 ns per element). An entry below the floor
//!    changes a weight only if that weight is itself below ~2⁻⁷⁶.
//! 3. ψ = (c_μ·x, c_σ·x) for binary x, with the coefficients of
//!    [`Gaussian::compatible`]; so ψ·w = c_μ·(w_μ·x) + c_σ·(w_σ·x), and
//!    the w update is, for active i, `w_i ← (w_i − (α_w·(ψ·w))·c) + (α_w·δ)·e_i`
//!    and for inactive i, `w_i ← w_i + (α_w·δ)·e_i` (the ψ_i = 0 term omitted).
//!    INAC-S uses the σ²-scaled ψ in both places ψ appears.
//! 4. A never touches v or e_v: its baseline is 0 (v stays 0).
//! 5. [`Agent::begin_episode`] clears all traces (starting-state setting);
//!    r̄ and the weights carry over.
//! 6. Divergence (see [`DivergenceRule`]) is checked before any update: a step
//!    that would update with a non-finite or huge δ, v(s), v(s′), μ, or a
//!    non-finite u_σ·x, ψ or ψᵀw is refused; the agent is marked diverged
//!    and refuses every later step.
//!
//! Offline mode ([`UpdateMode::Offline`]) holds every weight (and r̄) fixed
//! and accumulates the same increments into a pending buffer, applied at
//! [`Agent::apply_pending`]: the backward view whose sum equals the
//! forward view of eq. (7) (see [`crate::forward`]).

use crate::algorithm::{Algorithm, Setting};
use crate::policy::{Gaussian, PolicyParams, SigmaScaling, dot_active};
use crate::real::Real;

/// When a run is declared diverged. Every backend applies the same rule.
///
/// A step diverges when any of δ, v(s), v(s′), μ(s) is non-finite or has
/// magnitude above `max_abs`, or u_σ·x(s), the compatible features' two
/// coefficients or (INAC) ψᵀw is non-finite. Rewards in the
/// paper's tasks are bounded by a few units per step, so with the default
/// 1e6 only runaway weights trip it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceRule<R> {
    /// The largest magnitude δ, v(s), v(s′) and μ may have.
    pub max_abs: R,
}

impl<R: Real> Default for DivergenceRule<R> {
    fn default() -> Self {
        Self {
            max_abs: R::from_f64(1e6),
        }
    }
}

/// Which quantity tripped the [`DivergenceRule`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DivergenceCause {
    /// The TD error.
    Delta,
    /// The value of s or of s′.
    Value,
    /// The policy mean.
    Mean,
    /// The argument of σ's exponential.
    LogSigma,
    /// The compatible features (σ² underflowed, or a − μ overflowed).
    Compatible,
    /// INAC's ψᵀw.
    NaturalGradient,
}

impl DivergenceCause {
    /// A short name for results files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Delta => "delta",
            Self::Value => "value",
            Self::Mean => "mean",
            Self::LogSigma => "log-sigma",
            Self::Compatible => "compatible-features",
            Self::NaturalGradient => "natural-gradient",
        }
    }
}

/// Online (the paper) or offline (increments summed, weights held fixed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpdateMode {
    /// Every step updates the weights it reads next step.
    Online,
    /// Weights and r̄ stay fixed; increments accumulate until [`Agent::apply_pending`].
    Offline,
}

/// Everything that defines an agent, step sizes as applied (already divided by
/// the number of active features, if that is how they were chosen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentConfig<R> {
    /// Which algorithm.
    pub algorithm: Algorithm,
    /// Which compatible features are scaled by σ².
    pub sigma_scaling: SigmaScaling,
    /// Average reward or starting state.
    pub setting: Setting,
    /// Discount rate γ ∈ [0, 1] (1 in the average-reward setting).
    pub gamma: R,
    /// Trace decay λ ∈ [0, 1]; τ = 1/(1 − λ).
    pub lambda: R,
    /// Critic step size α_v (ignored by A).
    pub alpha_v: R,
    /// Actor step size α_u.
    pub alpha_u: R,
    /// Average-reward step size α_r (0 in the starting-state setting).
    pub alpha_r: R,
    /// INAC's natural-gradient step size α_w (the paper uses α_v).
    pub alpha_w: R,
    /// The policy's constants.
    pub policy: PolicyParams<R>,
    /// Trace entries with |e| ≤ this are zeroed after each update (0: none).
    pub trace_threshold: R,
    /// Length of x(s).
    pub n_features: usize,
    /// When to stop.
    pub divergence: DivergenceRule<R>,
    /// r̄'s initial value.
    pub r_bar0: R,
}

/// A configuration that cannot run, naming the field.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The field, as [`AgentConfig`] names it.
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: String,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "agent `{}`: {}", self.field, self.reason)
    }
}

impl std::error::Error for ConfigError {}

impl<R: Real> AgentConfig<R> {
    /// A configuration with the paper's conventions for `algorithm` in
    /// `setting`: σ² scaling per [`Algorithm::default_sigma_scaling`],
    /// α_w = α_v, the paper's policy, no threshold, r̄ = 0; γ = 1.
    pub fn new(
        algorithm: Algorithm,
        setting: Setting,
        n_features: usize,
        lambda: R,
        alpha_v: R,
        alpha_u: R,
        alpha_r: R,
    ) -> Self {
        Self {
            algorithm,
            sigma_scaling: algorithm.default_sigma_scaling(),
            setting,
            gamma: R::ONE,
            lambda,
            alpha_v,
            alpha_u,
            alpha_r,
            alpha_w: alpha_v,
            policy: PolicyParams::paper(),
            trace_threshold: R::ZERO,
            n_features,
            divergence: DivergenceRule::default(),
            r_bar0: R::ZERO,
        }
    }

    /// Checks every field: γ, λ ∈ [0, 1]; step sizes, ε, σ_min and the
    /// threshold finite and ≥ 0; σ0 finite and > 0; μ's offset and r̄0
    /// finite; the divergence bound > 0; at least one feature.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let unit = |field, x: R| {
            if x.is_finite() && x >= R::ZERO && x <= R::ONE {
                Ok(())
            } else {
                Err(ConfigError {
                    field,
                    reason: format!("must be in [0, 1], got {x}"),
                })
            }
        };
        let nonneg = |field, x: R| {
            if x.is_finite() && x >= R::ZERO {
                Ok(())
            } else {
                Err(ConfigError {
                    field,
                    reason: format!("must be finite and ≥ 0, got {x}"),
                })
            }
        };
        unit("gamma", self.gamma)?;
        unit("lambda", self.lambda)?;
        nonneg("alpha_v", self.alpha_v)?;
        nonneg("alpha_u", self.alpha_u)?;
        nonneg("alpha_r", self.alpha_r)?;
        nonneg("alpha_w", self.alpha_w)?;
        nonneg("trace_threshold", self.trace_threshold)?;
        nonneg("sigma_epsilon", self.policy.sigma_epsilon)?;
        nonneg("sigma_min", self.policy.sigma_min)?;
        if !(self.policy.sigma_scale.is_finite() && self.policy.sigma_scale > R::ZERO) {
            return Err(ConfigError {
                field: "sigma_scale",
                reason: format!("must be finite and > 0, got {}", self.policy.sigma_scale),
            });
        }
        if !self.policy.mean_offset.is_finite() {
            return Err(ConfigError {
                field: "mean_offset",
                reason: "must be finite".into(),
            });
        }
        if !self.r_bar0.is_finite() {
            return Err(ConfigError {
                field: "r_bar0",
                reason: "must be finite".into(),
            });
        }
        if self.divergence.max_abs.partial_cmp(&R::ZERO) != Some(std::cmp::Ordering::Greater) {
            return Err(ConfigError {
                field: "divergence",
                reason: "max_abs must be > 0".into(),
            });
        }
        if self.n_features == 0 {
            return Err(ConfigError {
                field: "n_features",
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}

/// One transition as the agent sees it.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a, R> {
    /// Active features of s, in tiling order.
    pub x: &'a [u32],
    /// The sampled action, unclipped.
    pub a: R,
    /// The reward r.
    pub r: R,
    /// Active features of s′; `None` when s′ is terminal (zero features).
    pub x_next: Option<&'a [u32]>,
}

/// What one update computed (all before the step's updates, except `r_bar`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport<R> {
    /// v·x(s).
    pub v: R,
    /// v·x(s′) (0 when terminal).
    pub v_next: R,
    /// μ(s).
    pub mu: R,
    /// σ(s).
    pub sigma: R,
    /// The TD error δ.
    pub delta: R,
    /// r̄ after this step's update.
    pub r_bar: R,
    /// Set when this step tripped the divergence rule (then nothing was updated).
    pub diverged: Option<DivergenceCause>,
}

/// The learned parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Weights<R> {
    /// Critic weights v.
    pub v: Vec<R>,
    /// Actor weights of the mean, u_μ.
    pub u_mu: Vec<R>,
    /// Actor weights of σ, u_σ.
    pub u_sigma: Vec<R>,
    /// INAC's natural-gradient estimate, mean part (unused otherwise).
    pub w_mu: Vec<R>,
    /// INAC's natural-gradient estimate, σ part (unused otherwise).
    pub w_sigma: Vec<R>,
    /// The average-reward estimate r̄.
    pub r_bar: R,
}

impl<R: Real> Weights<R> {
    fn zeros(n: usize, r_bar: R) -> Self {
        Self {
            v: vec![R::ZERO; n],
            u_mu: vec![R::ZERO; n],
            u_sigma: vec![R::ZERO; n],
            w_mu: vec![R::ZERO; n],
            w_sigma: vec![R::ZERO; n],
            r_bar,
        }
    }

    /// Every weight vector in a fixed order: v, u_μ, u_σ, w_μ, w_σ.
    pub fn vectors(&self) -> [&[R]; 5] {
        [
            &self.v,
            &self.u_mu,
            &self.u_sigma,
            &self.w_mu,
            &self.w_sigma,
        ]
    }

    /// Plain sums of each vector (the trace format's `sum_*` fingerprint),
    /// summed in index order.
    pub fn sums(&self) -> [R; 5] {
        self.vectors()
            .map(|w| w.iter().fold(R::ZERO, |s, &x| s + x))
    }

    /// FNV-1a over the bits of r̄ and every weight (little-endian, in
    /// [`Weights::vectors`] order): equal fingerprints mean equal bits.
    pub fn fingerprint(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: R| {
            for byte in x.bits().to_le_bytes() {
                h ^= byte as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        eat(self.r_bar);
        for w in self.vectors() {
            w.iter().for_each(|&x| eat(x));
        }
        h
    }
}

/// The eligibility traces.
#[derive(Clone, Debug, PartialEq)]
pub struct Traces<R> {
    /// The critic's trace e_v.
    pub e_v: Vec<R>,
    /// The actor's trace, mean part.
    pub e_mu: Vec<R>,
    /// The actor's trace, σ part.
    pub e_sigma: Vec<R>,
}

/// A learning agent: configuration, weights, traces.
#[derive(Clone, Debug)]
pub struct Agent<R> {
    cfg: AgentConfig<R>,
    weights: Weights<R>,
    traces: Traces<R>,
    pending: Option<Weights<R>>,
    diverged: Option<DivergenceCause>,
}

impl<R: Real> Agent<R> {
    /// A new online agent with all weights and traces 0 and r̄ = `r_bar0`.
    pub fn new(cfg: AgentConfig<R>) -> Result<Self, ConfigError> {
        Self::with_mode(cfg, UpdateMode::Online)
    }

    /// A new agent in the given update mode.
    pub fn with_mode(cfg: AgentConfig<R>, mode: UpdateMode) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let n = cfg.n_features;
        let pending = match mode {
            UpdateMode::Online => None,
            UpdateMode::Offline => Some(Weights::zeros(n, R::ZERO)),
        };
        Ok(Self {
            weights: Weights::zeros(n, cfg.r_bar0),
            traces: Traces {
                e_v: vec![R::ZERO; n],
                e_mu: vec![R::ZERO; n],
                e_sigma: vec![R::ZERO; n],
            },
            pending,
            cfg,
            diverged: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &AgentConfig<R> {
        &self.cfg
    }

    /// The current weights.
    pub fn weights(&self) -> &Weights<R> {
        &self.weights
    }

    /// Replaces the weights (e.g. to start from a known critic in a test).
    ///
    /// # Panics
    /// When a vector's length is not the configuration's `n_features`.
    pub fn set_weights(&mut self, weights: Weights<R>) {
        for w in weights.vectors() {
            assert_eq!(w.len(), self.cfg.n_features, "weight vector length");
        }
        self.weights = weights;
    }

    /// Puts back a saved state, as [`Agent::weights`], [`Agent::traces`] and
    /// [`Agent::diverged`] returned it (of an agent with this configuration):
    /// the agent then continues exactly as the one saved would have (the
    /// Python package's pickles and `load_state_dict`).
    ///
    /// # Panics
    /// When a vector's length is not the configuration's `n_features`.
    pub fn restore(
        &mut self,
        weights: Weights<R>,
        traces: Traces<R>,
        diverged: Option<DivergenceCause>,
    ) {
        for e in [&traces.e_v, &traces.e_mu, &traces.e_sigma] {
            assert_eq!(e.len(), self.cfg.n_features, "trace vector length");
        }
        self.set_weights(weights);
        self.traces = traces;
        self.diverged = diverged;
    }

    /// The traces.
    pub fn traces(&self) -> &Traces<R> {
        &self.traces
    }

    /// Why the agent stopped learning, if it did.
    pub fn diverged(&self) -> Option<DivergenceCause> {
        self.diverged
    }

    /// The policy at features `x`, with the current weights.
    pub fn policy(&self, x: &[u32]) -> Gaussian<R> {
        Gaussian::at(
            &self.weights.u_mu,
            &self.weights.u_sigma,
            x,
            &self.cfg.policy,
        )
    }

    /// v·x, the critic's value of features `x`.
    pub fn value(&self, x: &[u32]) -> R {
        dot_active(&self.weights.v, x)
    }

    /// Clears every trace: the start of an episode in the starting-state setting.
    pub fn begin_episode(&mut self) {
        for e in [
            &mut self.traces.e_v,
            &mut self.traces.e_mu,
            &mut self.traces.e_sigma,
        ] {
            e.iter_mut().for_each(|x| *x = R::ZERO);
        }
    }

    /// The increments accumulated in offline mode (`None` when online).
    pub fn pending(&self) -> Option<&Weights<R>> {
        self.pending.as_ref()
    }

    /// Offline mode: adds the accumulated increments to the weights and
    /// clears them. Does nothing online.
    pub fn apply_pending(&mut self) {
        if let Some(p) = &mut self.pending {
            let w = &mut self.weights;
            for (dst, src) in [
                (&mut w.v, &mut p.v),
                (&mut w.u_mu, &mut p.u_mu),
                (&mut w.u_sigma, &mut p.u_sigma),
                (&mut w.w_mu, &mut p.w_mu),
                (&mut w.w_sigma, &mut p.w_sigma),
            ] {
                for (d, s) in dst.iter_mut().zip(src.iter_mut()) {
                    *d += *s;
                    *s = R::ZERO;
                }
            }
            w.r_bar += p.r_bar;
            p.r_bar = R::ZERO;
        }
    }

    /// Processes one transition in the order given in the module docs.
    ///
    /// Returns what was computed; after a divergence every call returns the
    /// cause and changes nothing.
    ///
    /// # Panics
    /// When a feature index is `≥ n_features`.
    pub fn update(&mut self, t: &Transition<'_, R>) -> StepReport<R> {
        let cfg = self.cfg;
        let Self {
            weights,
            traces,
            pending,
            diverged,
            ..
        } = self;

        let Some(Prologue {
            mut report,
            psi,
            psi_w,
        }) = prologue(&cfg, weights, t, diverged)
        else {
            return StepReport {
                diverged: *diverged,
                ..prologue_report(&cfg, weights, t)
            };
        };
        let delta = report.delta;

        // Online, the updates go to the weights; offline, to the pending sums,
        // and `fixed` keeps the weights the whole episode reads.
        let (out, fixed): (&mut Weights<R>, Option<&Weights<R>>) = match pending {
            Some(p) => (p, Some(&*weights)),
            None => (weights, None),
        };
        let gamma_lambda = cfg.gamma * cfg.lambda;

        // r̄ ← r̄ + α_r δ.
        out.r_bar += cfg.alpha_r * delta;

        // Critic, TD(λ): e_v ← γλ e_v + x; v ← v + α_v δ e_v.
        if cfg.algorithm.has_critic() {
            decay(&mut traces.e_v, gamma_lambda);
            for &i in t.x {
                traces.e_v[i as usize] += R::ONE;
            }
            threshold(&mut traces.e_v, cfg.trace_threshold);
            let step = cfg.alpha_v * delta;
            axpy(&mut out.v, step, &traces.e_v);
        }

        // Actor trace of the compatible features, eq. (8)–(10).
        decay(&mut traces.e_mu, gamma_lambda);
        decay(&mut traces.e_sigma, gamma_lambda);
        for &i in t.x {
            traces.e_mu[i as usize] += psi.mean;
            traces.e_sigma[i as usize] += psi.sigma;
        }
        threshold(&mut traces.e_mu, cfg.trace_threshold);
        threshold(&mut traces.e_sigma, cfg.trace_threshold);

        if !cfg.algorithm.is_natural() {
            // AC: u ← u + α_u δ e_u, eq. (8).
            let step = cfg.alpha_u * delta;
            axpy(&mut out.u_mu, step, &traces.e_mu);
            axpy(&mut out.u_sigma, step, &traces.e_sigma);
        } else {
            // INAC: w ← w − α_w ψ ψᵀw + α_w δ e_u; u ← u + α_u w.
            let fisher_step = cfg.alpha_w * psi_w;
            let td_step = cfg.alpha_w * delta;
            for &i in t.x {
                let i = i as usize;
                out.w_mu[i] -= fisher_step * psi.mean;
                out.w_sigma[i] -= fisher_step * psi.sigma;
            }
            axpy(&mut out.w_mu, td_step, &traces.e_mu);
            axpy(&mut out.w_sigma, td_step, &traces.e_sigma);
            match fixed {
                Some(fixed) => {
                    axpy(&mut out.u_mu, cfg.alpha_u, &fixed.w_mu);
                    axpy(&mut out.u_sigma, cfg.alpha_u, &fixed.w_sigma);
                }
                None => {
                    let Weights {
                        u_mu,
                        u_sigma,
                        w_mu,
                        w_sigma,
                        ..
                    } = &mut *out;
                    axpy(u_mu, cfg.alpha_u, w_mu);
                    axpy(u_sigma, cfg.alpha_u, w_sigma);
                }
            }
        }
        report.r_bar = fixed.map_or(out.r_bar, |f| f.r_bar);
        report
    }
}

/// What every implementation of the update computes before touching a
/// weight: the report (μ, σ, v, δ, with `diverged` unset), ψ and ψᵀw.
pub(crate) struct Prologue<R> {
    pub(crate) report: StepReport<R>,
    pub(crate) psi: crate::policy::Compatible<R>,
    pub(crate) psi_w: R,
}

/// The dot products of a step's prologue: the weights before this step at
/// the active features of s (and v at those of s′), each summed in the order
/// of `x` from 0 ([`dot_active`]), and the policy they give.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ActiveDots<R> {
    /// π(·|s) = [`Gaussian::from_dots`]`(u_μᵀx, u_σᵀx)`.
    pub(crate) pi: Gaussian<R>,
    pub(crate) u_sigma: R,
    pub(crate) v: R,
    /// v(s′), 0 when s′ is terminal.
    pub(crate) v_next: R,
    pub(crate) w_mu: R,
    pub(crate) w_sigma: R,
}

impl<R: Real> ActiveDots<R> {
    /// The dot products with `weights` for transition `t`, under `policy`.
    pub(crate) fn of(
        weights: &Weights<R>,
        t: &Transition<'_, R>,
        policy: &PolicyParams<R>,
    ) -> Self {
        let (u_mu, u_sigma) = (
            dot_active(&weights.u_mu, t.x),
            dot_active(&weights.u_sigma, t.x),
        );
        Self {
            pi: Gaussian::from_dots(u_mu, u_sigma, policy),
            u_sigma,
            v: dot_active(&weights.v, t.x),
            v_next: t.x_next.map_or(R::ZERO, |xn| dot_active(&weights.v, xn)),
            w_mu: dot_active(&weights.w_mu, t.x),
            w_sigma: dot_active(&weights.w_sigma, t.x),
        }
    }
}

/// μ, σ, v(s), v(s′) and δ with the weights before this step.
pub(crate) fn prologue_report<R: Real>(
    cfg: &AgentConfig<R>,
    weights: &Weights<R>,
    t: &Transition<'_, R>,
) -> StepReport<R> {
    report_from(
        cfg,
        weights.r_bar,
        t,
        &ActiveDots::of(weights, t, &cfg.policy),
    )
}

/// [`prologue_report`] from the dot products and r̄.
pub(crate) fn report_from<R: Real>(
    cfg: &AgentConfig<R>,
    r_bar: R,
    t: &Transition<'_, R>,
    d: &ActiveDots<R>,
) -> StepReport<R> {
    // Policy at s with the weights that sampled a (Section IV).
    let pi = d.pi;
    // TD error (Section III-A): δ = r − r̄ + γ v(s′) − v(s).
    let delta = ((t.r - r_bar) + cfg.gamma * d.v_next) - d.v;
    StepReport {
        v: d.v,
        v_next: d.v_next,
        mu: pi.mu,
        sigma: pi.sigma,
        delta,
        r_bar,
        diverged: None,
    }
}

/// The prologue of a step, or `None` when the agent has diverged before or
/// diverges now (then `diverged` is set).
pub(crate) fn prologue<R: Real>(
    cfg: &AgentConfig<R>,
    weights: &Weights<R>,
    t: &Transition<'_, R>,
    diverged: &mut Option<DivergenceCause>,
) -> Option<Prologue<R>> {
    if diverged.is_some() {
        return None;
    }
    let dots = ActiveDots::of(weights, t, &cfg.policy);
    prologue_from(cfg, weights.r_bar, t, &dots, diverged)
}

/// [`prologue`] from the dot products and r̄ (for an agent that has not
/// diverged).
pub(crate) fn prologue_from<R: Real>(
    cfg: &AgentConfig<R>,
    r_bar: R,
    t: &Transition<'_, R>,
    d: &ActiveDots<R>,
    diverged: &mut Option<DivergenceCause>,
) -> Option<Prologue<R>> {
    let report = report_from(cfg, r_bar, t, d);
    let StepReport {
        v,
        v_next,
        mu,
        delta,
        ..
    } = report;
    // ψ (eq. 9–10, σ²-scaled per variant) and ψᵀw for INAC, with the w this
    // step starts from.
    let psi = Gaussian {
        mu,
        sigma: report.sigma,
    }
    .compatible(t.a, cfg.sigma_scaling);
    let psi_w = psi.mean * d.w_mu + psi.sigma * d.w_sigma;
    let quantities = StepQuantities {
        delta,
        v,
        v_next,
        mu,
        log_sigma_arg: d.u_sigma,
        psi,
        psi_w,
    };
    if let Some(cause) = check_divergence(&cfg.divergence, &quantities) {
        *diverged = Some(cause);
        return None;
    }
    Some(Prologue { report, psi, psi_w })
}

/// The quantities of one step the [`DivergenceRule`] looks at.
pub(crate) struct StepQuantities<R> {
    pub(crate) delta: R,
    pub(crate) v: R,
    pub(crate) v_next: R,
    pub(crate) mu: R,
    pub(crate) log_sigma_arg: R,
    pub(crate) psi: crate::policy::Compatible<R>,
    pub(crate) psi_w: R,
}

/// The [`DivergenceRule`] applied to one step's quantities, in this order:
/// δ, the values, μ, u_σ·x, ψ, ψᵀw.
pub(crate) fn check_divergence<R: Real>(
    rule: &DivergenceRule<R>,
    q: &StepQuantities<R>,
) -> Option<DivergenceCause> {
    // Written as "not within" so that NaN counts as out of bounds.
    let within = |x: R| x.abs() <= rule.max_abs;
    if !within(q.delta) {
        Some(DivergenceCause::Delta)
    } else if !within(q.v) || !within(q.v_next) {
        Some(DivergenceCause::Value)
    } else if !within(q.mu) {
        Some(DivergenceCause::Mean)
    } else if !q.log_sigma_arg.is_finite() {
        Some(DivergenceCause::LogSigma)
    } else if !q.psi.mean.is_finite() || !q.psi.sigma.is_finite() {
        Some(DivergenceCause::Compatible)
    } else if !q.psi_w.is_finite() {
        Some(DivergenceCause::NaturalGradient)
    } else {
        None
    }
}

/// e ← c·e, element-wise.
#[inline]
pub(crate) fn decay<R: Real>(e: &mut [R], c: R) {
    e.iter_mut().for_each(|x| *x = c * *x);
}

/// e_i ← 0 where |e_i| ≤ θ or |e_i| < [`Real::TRACE_FLOOR`].
#[inline]
pub(crate) fn threshold<R: Real>(e: &mut [R], theta: R) {
    e.iter_mut().for_each(|x| *x = prune(*x, theta));
}

/// A trace entry after pruning: 0 when |e| ≤ θ or |e| < [`Real::TRACE_FLOOR`],
/// else e. (Module docs, point 2.)
#[inline]
pub(crate) fn prune<R: Real>(e: R, theta: R) -> R {
    let a = e.abs();
    // `|`, not `||`: both comparisons always run, so loops over traces stay
    // branch-free and vectorise.
    let drop = (a <= theta) | (a < R::TRACE_FLOOR);
    if drop { R::ZERO } else { e }
}

/// y ← y + a·x, element-wise.
#[inline]
pub(crate) fn axpy<R: Real>(y: &mut [R], a: R, x: &[R]) {
    y.iter_mut().zip(x).for_each(|(y, &x)| *y += a * x);
}

/// What the learning loop needs of an agent: [`Agent`] (the definition) and
/// [`crate::fast::FastAgent`] (the same bits, faster) both provide it.
pub trait Learner<R: Real> {
    /// The policy at features `x`, with the current weights.
    fn policy(&self, x: &[u32]) -> Gaussian<R>;
    /// Processes one transition.
    fn update(&mut self, t: &Transition<'_, R>) -> StepReport<R>;
    /// Clears the traces at an episode start.
    fn begin_episode(&mut self);
    /// The current weights.
    fn weights(&self) -> &Weights<R>;
}

impl<R: Real> Learner<R> for Agent<R> {
    fn policy(&self, x: &[u32]) -> Gaussian<R> {
        Agent::policy(self, x)
    }
    fn update(&mut self, t: &Transition<'_, R>) -> StepReport<R> {
        Agent::update(self, t)
    }
    fn begin_episode(&mut self) {
        Agent::begin_episode(self)
    }
    fn weights(&self) -> &Weights<R> {
        Agent::weights(self)
    }
}

impl<R: Real> Learner<R> for crate::fast::FastAgent<R> {
    fn policy(&self, x: &[u32]) -> Gaussian<R> {
        crate::fast::FastAgent::policy(self, x)
    }
    fn update(&mut self, t: &Transition<'_, R>) -> StepReport<R> {
        crate::fast::FastAgent::update(self, t)
    }
    fn begin_episode(&mut self) {
        crate::fast::FastAgent::begin_episode(self)
    }
    fn weights(&self) -> &Weights<R> {
        crate::fast::FastAgent::weights(self)
    }
}
