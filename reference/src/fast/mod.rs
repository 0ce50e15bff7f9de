//! [`FastAgent`]: the same update as [`crate::agent::Agent`], bit for bit,
//! computed faster.
//!
//! [`crate::agent`] is the readable definition; this module reorganises the
//! same per-element arithmetic without changing any element's operations or
//! their order. Two modes, chosen from the configuration:
//! - **compact** (every algorithm, with or without a trace threshold, but
//!   INAC and INAC-S with a threshold over [`SPARSE_MIN_FEATURES`] features;
//!   see `fast/compact.rs`): every feature's weights and traces stored
//!   permuted, the features whose traces may be non-zero first, so that a
//!   step is one vectorised pass over those few hundred (traces decay below
//!   θ, or below `Real::TRACE_FLOOR` = 2⁻¹⁰⁰ without a threshold, within
//!   tens to hundreds of steps). INAC's `u ← u + α_u·w` touches every
//!   feature whose w is non-zero, but the w of a feature outside the live
//!   ones stays put, so its u is caught up when it is read
//!   (`fast/repeat.rs`: the same rounded additions, taken a binade at a
//!   time). The learning loop's `policy(x)` followed by `update` at the
//!   same x computes π once. With γλ = 0 (τ = 1) and no natural actor the
//!   only non-zero traces are the current step's, and a step touches its
//!   own active features alone, with no pass.
//! - **sparse** (INAC and INAC-S with a threshold and at least
//!   [`SPARSE_MIN_FEATURES`] features): each trace keeps the
//!   list of its non-zero entries and only those are touched.
//!
//! Element-wise updates are exact under any vectorisation when each
//! element's operation order is kept. The passes are compiled for the
//! baseline x86-64 and for AVX2, picked at run time (`multiversion`). An
//! AVX-512 version of compact mode's pass was no faster on one core here and
//! made two cores scale worse (sweep_throughput: 1.36–1.65× one thread
//! against 1.92× with AVX2), so there is none. The bits are the same: rustc never contracts
//! `a·b + c` into a fused multiply-add, so widening the lanes changes no
//! operation (`proofs-tests/tests/fast_path.rs` checks whole runs against
//! [`crate::agent::Agent`] on whichever the machine has). Skipping a
//! feature is exact because its traces are
//! exactly 0: decaying gives 0, the threshold keeps it 0, and `w + c·0 = w`
//! for every weight the update can produce (no weight is ever −0: IEEE
//! round-to-nearest sums of opposite values give +0), and `c` is finite
//! whenever the update runs (the divergence rule refuses non-finite δ).
//!
//! Offline mode is not offered here; use [`crate::agent::Agent`].

mod compact;
mod repeat;

use crate::agent::{
    ActiveDots, AgentConfig, ConfigError, DivergenceCause, Prologue, StepReport, Traces,
    Transition, Weights, axpy, prologue_from, prologue_report, prune, report_from,
};
use crate::policy::{Gaussian, dot_active};
use crate::real::Real;
use compact::Compact;
use std::cell::{OnceCell, RefCell};

/// The policy [`FastAgent::policy`] last computed, at features `x`, with its
/// dot products: the update that follows a policy call at the same features
/// (the learning loop's pattern) reuses it instead of recomputing the same
/// sums and exp from the same weights (in both modes).
#[derive(Clone, Debug)]
struct CachedPolicy<R> {
    /// Whether the weights are still those it was computed with.
    valid: bool,
    x: Vec<u32>,
    /// vᵀx, for δ.
    v: R,
    /// u_σᵀx (the divergence rule checks it).
    u_sigma: R,
    pi: Gaussian<R>,
    /// w_μᵀx and w_σᵀx (compact mode's natural actor; else +0).
    w: (R, R),
    /// Compact mode's natural actor: (feature, u_μ, u_σ) caught up at the
    /// features of `x` that are not live (`Compact::active_dots_noting`).
    caught: Vec<(u32, R, R)>,
}

/// What a [`CachedPolicy`] knows: vᵀx, u_σᵀx, π, (w_μᵀx, w_σᵀx).
type Known<R> = (R, R, Gaussian<R>, (R, R));

impl<R: Real> CachedPolicy<R> {
    /// What it knows if it was computed at `x` with the current weights;
    /// invalid afterwards (the update about to run changes the weights).
    fn take_if_at(&mut self, x: &[u32]) -> Option<Known<R>> {
        let known = (self.valid && self.x == x).then_some((self.v, self.u_sigma, self.pi, self.w));
        self.valid = false;
        known
    }

    /// Remembers π = `pi` with vᵀx = `v`, u_σᵀx = `u_sigma` and the w sums
    /// `w`, computed at `x` with the current weights.
    fn store(&mut self, x: &[u32], v: R, u_sigma: R, pi: Gaussian<R>, w: (R, R)) {
        self.x.clear();
        self.x.extend_from_slice(x);
        (self.valid, self.v, self.u_sigma, self.pi, self.w) = (true, v, u_sigma, pi, w);
    }
}

/// u_μᵀx, u_σᵀx and vᵀx, each summed in the order of `x` from 0 (the sums
/// of [`dot_active`], in one loop).
fn policy_dots<R: Real>(w: &Weights<R>, x: &[u32]) -> (R, R, R) {
    let (mut u_mu, mut u_sigma, mut v) = (R::ZERO, R::ZERO, R::ZERO);
    for &i in x {
        let i = i as usize;
        u_mu += w.u_mu[i];
        u_sigma += w.u_sigma[i];
        v += w.v[i];
    }
    (u_mu, u_sigma, v)
}

/// The dot products of [`crate::agent::ActiveDots::of`] for the natural
/// actor (the same sums, each in the order of `x` from 0), with vᵀx, u_σᵀx
/// and π taken from `known` when [`FastAgent::policy`] computed them at
/// these features and weights.
fn natural_dots<R: Real>(
    w: &Weights<R>,
    t: &Transition<'_, R>,
    policy: &crate::policy::PolicyParams<R>,
    known: Option<(R, R, Gaussian<R>)>,
) -> ActiveDots<R> {
    let (v, u_sigma, pi) = known.unwrap_or_else(|| {
        let (u_mu, u_sigma, v) = policy_dots(w, t.x);
        (v, u_sigma, Gaussian::from_dots(u_mu, u_sigma, policy))
    });
    let (mut w_mu, mut w_sigma) = (R::ZERO, R::ZERO);
    for &i in t.x {
        let i = i as usize;
        w_mu += w.w_mu[i];
        w_sigma += w.w_sigma[i];
    }
    ActiveDots {
        pi,
        u_sigma,
        v,
        v_next: t.x_next.map_or(R::ZERO, |xn| dot_active(&w.v, xn)),
        w_mu,
        w_sigma,
    }
}

/// INAC and INAC-S with a trace threshold: from this many features on
/// (the robot's 50,001) sparse mode, below it compact mode. The bound was
/// measured on the pendulum's 1001 features against the dense passes over
/// every feature that INAC ran before compact mode took it (a trace of
/// ~360 non-zero entries cost more to track than 1001 vector lanes to
/// sweep).
pub const SPARSE_MIN_FEATURES: usize = 4096;

/// Which of its two implementations a [`FastAgent`] runs (module docs):
/// fixed by the configuration, never changing the bits, only the speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Every algorithm but INAC and INAC-S with a threshold over
    /// [`SPARSE_MIN_FEATURES`] features: the live features first, in blocks
    /// (`compact.rs`).
    Compact,
    /// INAC and INAC-S with a threshold and at least
    /// [`SPARSE_MIN_FEATURES`] features: lists of the non-zero entries.
    Sparse,
}

/// The indices of a trace's non-zero entries, with a membership flag per
/// feature so that adding the active features stays O(active).
#[derive(Clone, Debug)]
struct Support {
    list: Vec<u32>,
    member: Vec<bool>,
}

impl Support {
    fn new(n: usize) -> Self {
        Self {
            list: Vec::new(),
            member: vec![false; n],
        }
    }

    fn insert_all(&mut self, x: &[u32]) {
        for &i in x {
            if !self.member[i as usize] {
                self.member[i as usize] = true;
                self.list.push(i);
            }
        }
    }

    fn clear(&mut self) {
        for &i in &self.list {
            self.member[i as usize] = false;
        }
        self.list.clear();
    }
}

/// A learning agent with the update of [`crate::agent::Agent`] (online),
/// computed with compact or sparse traces.
///
/// Its updates take distinct active features, as every tile coder gives
/// (one per tiling, and the bias): [`FastAgent::update`] panics on a
/// transition whose `x` repeats one. [`crate::agent::Agent`] takes any.
#[derive(Clone, Debug)]
pub struct FastAgent<R> {
    cfg: AgentConfig<R>,
    /// The weights; in compact mode only r̄ and INAC's w (zero) are current
    /// here, v, u_μ and u_σ being in `compact`.
    weights: Weights<R>,
    /// The traces (empty in compact mode).
    traces: Traces<R>,
    /// Sparse mode: the non-zero entries of e_v and of (e_μ, e_σ) jointly.
    support: Option<[Support; 2]>,
    /// Compact mode (A, AC, AC-S): v, u_μ, u_σ and the traces, the features
    /// with non-zero traces first.
    compact: Option<Compact<R>>,
    /// Compact mode: the weights and traces as [`FastAgent::weights`] and
    /// [`FastAgent::traces`] return them, assembled on demand.
    synced: OnceCell<(Weights<R>, Traces<R>)>,
    /// The last policy computed.
    cached: RefCell<CachedPolicy<R>>,
    /// `active[i]`: feature i is active in the current step (sparse mode).
    /// All `false` between steps.
    active: Vec<bool>,
    diverged: Option<DivergenceCause>,
}

impl<R: Real> FastAgent<R> {
    /// A new agent with all weights and traces 0 and r̄ = `r_bar0`, in the
    /// mode its configuration calls for (module docs).
    pub fn new(cfg: AgentConfig<R>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let n = cfg.n_features;
        let zeros = || vec![R::ZERO; n];
        let natural = cfg.algorithm.is_natural();
        let sparse = cfg.trace_threshold > R::ZERO && n >= SPARSE_MIN_FEATURES && natural;
        let compact = !sparse;
        let weights = Weights {
            v: zeros(),
            u_mu: zeros(),
            u_sigma: zeros(),
            w_mu: zeros(),
            w_sigma: zeros(),
            r_bar: cfg.r_bar0,
        };
        Ok(Self {
            compact: compact.then(|| {
                // γλ = 0 (τ = 1): each step's traces are its features' alone.
                let memoryless = cfg.gamma * cfg.lambda == R::ZERO && !natural;
                Compact::new(&weights, natural.then_some(cfg.alpha_u), memoryless)
            }),
            weights,
            // Compact mode keeps the traces in `compact`.
            traces: if compact {
                Traces {
                    e_v: Vec::new(),
                    e_mu: Vec::new(),
                    e_sigma: Vec::new(),
                }
            } else {
                Traces {
                    e_v: zeros(),
                    e_mu: zeros(),
                    e_sigma: zeros(),
                }
            },
            support: sparse.then(|| [Support::new(n), Support::new(n)]),
            synced: OnceCell::new(),
            cached: RefCell::new(CachedPolicy {
                valid: false,
                x: Vec::new(),
                v: R::ZERO,
                u_sigma: R::ZERO,
                pi: Gaussian {
                    mu: R::ZERO,
                    sigma: R::ONE,
                },
                w: (R::ZERO, R::ZERO),
                caught: Vec::new(),
            }),
            active: vec![false; n],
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
        match &self.compact {
            None => &self.weights,
            Some(_) => &self.synced().0,
        }
    }

    /// The traces.
    pub fn traces(&self) -> &Traces<R> {
        match &self.compact {
            None => &self.traces,
            Some(_) => &self.synced().1,
        }
    }

    /// Compact mode: the weights with the checked-out ones written in, and
    /// every trace, until the next update or episode start.
    fn synced(&self) -> &(Weights<R>, Traces<R>) {
        self.synced.get_or_init(|| {
            let c = self.compact.as_ref().expect("compact mode");
            (c.weights(&self.weights), c.traces())
        })
    }

    /// The implementation this configuration runs.
    pub fn mode(&self) -> Mode {
        match &self.compact {
            Some(_) => Mode::Compact,
            None => Mode::Sparse,
        }
    }

    /// How many features each step's passes cover. Compact mode: every
    /// feature with a non-zero trace, and those whose traces have been 0 for
    /// fewer than 64 steps (dead features leave every 64 steps), or 0 when
    /// γλ = 0 without the natural actor (each step touches its own active
    /// features alone); sparse: how many the traces' lists hold.
    pub fn live_features(&self) -> usize {
        match (&self.compact, &self.support) {
            (Some(c), _) => c.live(),
            (None, Some([critic, actor])) => critic.list.len().max(actor.list.len()),
            (None, None) => unreachable!("a fast agent is compact or sparse"),
        }
    }

    /// Why the agent stopped learning, if it did.
    pub fn diverged(&self) -> Option<DivergenceCause> {
        self.diverged
    }

    /// The policy at features `x`.
    pub fn policy(&self, x: &[u32]) -> Gaussian<R> {
        if let Some(c) = &self.compact {
            let mut cache = self.cached.borrow_mut();
            let (u_mu, u_sigma, v, w) = c.active_dots_noting(x, &mut cache.caught);
            let pi = Gaussian::from_dots(u_mu, u_sigma, &self.cfg.policy);
            cache.store(x, v, u_sigma, pi, w);
            return pi;
        }
        let (u_mu, u_sigma, v) = policy_dots(&self.weights, x);
        let pi = Gaussian::from_dots(u_mu, u_sigma, &self.cfg.policy);
        // Sparse mode sums w in the update itself.
        self.cached
            .borrow_mut()
            .store(x, v, u_sigma, pi, (R::ZERO, R::ZERO));
        pi
    }

    /// v·x.
    pub fn value(&self, x: &[u32]) -> R {
        match &self.compact {
            Some(c) => c.value(x),
            None => dot_active(&self.weights.v, x),
        }
    }

    /// Clears every trace (the start of an episode in the starting-state setting).
    pub fn begin_episode(&mut self) {
        self.cached.get_mut().valid = false;
        if let Some(c) = &mut self.compact {
            self.synced = OnceCell::new();
            c.clear();
            return;
        }
        let supports = self.support.as_mut().expect("sparse mode");
        for &i in &supports[0].list {
            self.traces.e_v[i as usize] = R::ZERO;
        }
        for &i in &supports[1].list {
            self.traces.e_mu[i as usize] = R::ZERO;
            self.traces.e_sigma[i as usize] = R::ZERO;
        }
        supports.iter_mut().for_each(Support::clear);
    }

    /// One transition; the same result as [`crate::agent::Agent::update`], bit for bit.
    ///
    /// # Panics
    /// When a feature index is `≥ n_features`, or when `t.x` holds a
    /// feature more than once. The agent is then left part-way through the
    /// update (r̄ may have moved): do not use it further.
    pub fn update(&mut self, t: &Transition<'_, R>) -> StepReport<R> {
        if self.compact.is_some() {
            return self.update_compact(t);
        }
        let cfg = self.cfg;
        let known = self.cached.get_mut().take_if_at(t.x);
        let prologue = match self.diverged {
            Some(_) => None,
            None => {
                let known = known.map(|(v, u_sigma, pi, _)| (v, u_sigma, pi));
                let dots = natural_dots(&self.weights, t, &cfg.policy, known);
                prologue_from(&cfg, self.weights.r_bar, t, &dots, &mut self.diverged)
            }
        };
        let Some(Prologue { report, psi, psi_w }) = prologue else {
            return StepReport {
                diverged: self.diverged,
                ..prologue_report(&cfg, &self.weights, t)
            };
        };
        let delta = report.delta;
        let gl = cfg.gamma * cfg.lambda;
        let w = &mut self.weights;
        let e = &mut self.traces;
        w.r_bar += cfg.alpha_r * delta;
        let mut report = report;
        report.r_bar = w.r_bar;

        // Sparse mode: INAC or INAC-S (module docs), a critic and the
        // natural actor, eq. (13)–(14).
        debug_assert!(cfg.algorithm.is_natural());
        let critic_step = cfg.alpha_v * delta;
        let (fisher_step, td_step) = (cfg.alpha_w * psi_w, cfg.alpha_w * delta);
        let theta = cfg.trace_threshold;

        let [critic, actor] = self.support.as_mut().expect("sparse mode");
        for &i in t.x {
            if std::mem::replace(&mut self.active[i as usize], true) {
                repeated_feature(i);
            }
        }
        critic.insert_all(t.x);
        let mut k = 0;
        while k < critic.list.len() {
            let i = critic.list[k] as usize;
            let mut ei = gl * e.e_v[i];
            if self.active[i] {
                ei += R::ONE;
            }
            ei = prune(ei, theta);
            e.e_v[i] = ei;
            w.v[i] += critic_step * ei;
            if ei == R::ZERO {
                critic.member[i] = false;
                critic.list.swap_remove(k);
            } else {
                k += 1;
            }
        }
        actor.insert_all(t.x);
        let mut k = 0;
        while k < actor.list.len() {
            let i = actor.list[k] as usize;
            let (mut em, mut es) = (gl * e.e_mu[i], gl * e.e_sigma[i]);
            let is_active = self.active[i];
            if is_active {
                em += psi.mean;
                es += psi.sigma;
            }
            em = prune(em, theta);
            es = prune(es, theta);
            e.e_mu[i] = em;
            e.e_sigma[i] = es;
            if is_active {
                w.w_mu[i] -= fisher_step * psi.mean;
                w.w_sigma[i] -= fisher_step * psi.sigma;
            }
            w.w_mu[i] += td_step * em;
            w.w_sigma[i] += td_step * es;
            if em == R::ZERO && es == R::ZERO {
                actor.member[i] = false;
                actor.list.swap_remove(k);
            } else {
                k += 1;
            }
        }
        axpy(&mut w.u_mu, cfg.alpha_u, &w.w_mu);
        axpy(&mut w.u_sigma, cfg.alpha_u, &w.w_sigma);
        for &i in t.x {
            self.active[i as usize] = false;
        }
        report
    }

    /// [`FastAgent::update`] in compact mode.
    fn update_compact(&mut self, t: &Transition<'_, R>) -> StepReport<R> {
        self.synced = OnceCell::new();
        let cfg = self.cfg;
        let c = self.compact.as_mut().expect("compact mode");
        let w = &mut self.weights;
        let cache = self.cached.get_mut();
        let known = cache.take_if_at(t.x);
        // The caught-up u hold for the weights the policy saw, as `known`.
        let caught: &[_] = if known.is_some() { &cache.caught } else { &[] };
        let dots = c.dots(t, &cfg.policy, known);
        let prologue = match self.diverged {
            Some(_) => None,
            None => prologue_from(&cfg, w.r_bar, t, &dots, &mut self.diverged),
        };
        let Some(Prologue {
            mut report,
            psi,
            psi_w,
        }) = prologue
        else {
            return StepReport {
                diverged: self.diverged,
                ..report_from(&cfg, w.r_bar, t, &dots)
            };
        };
        let delta = report.delta;
        w.r_bar += cfg.alpha_r * delta;
        report.r_bar = w.r_bar;
        let step = compact::Step {
            gl: cfg.gamma * cfg.lambda,
            theta: cfg.trace_threshold,
            critic_step: cfg.algorithm.has_critic().then(|| cfg.alpha_v * delta),
            actor_step: cfg.alpha_u * delta,
            natural: cfg
                .algorithm
                .is_natural()
                .then(|| (cfg.alpha_w * psi_w, cfg.alpha_w * delta)),
            psi_mean: psi.mean,
            psi_sigma: psi.sigma,
        };
        c.step(t.x, &step, caught);
        report
    }
}

/// The panic of [`FastAgent::update`] on `x`, which holds a feature more
/// than once (the first found, by index).
#[cold]
#[inline(never)]
fn refuse_repeats(x: &[u32]) -> ! {
    let mut sorted = x.to_vec();
    sorted.sort_unstable();
    repeated_feature(first_repeat(&sorted).expect("x repeats a feature"))
}

/// The first index that `sorted` (ascending) holds twice, if any.
fn first_repeat(sorted: &[u32]) -> Option<u32> {
    sorted.windows(2).find(|p| p[0] == p[1]).map(|p| p[0])
}

/// The panic of [`FastAgent::update`] on a transition that holds feature
/// `i` more than once.
#[cold]
#[inline(never)]
fn repeated_feature(i: u32) -> ! {
    panic!(
        "FastAgent::update: feature {i} is active more than once in one transition; \
         the fast agent takes distinct features (as a tile coder gives), \
         acrl_reference::agent::Agent takes repeats"
    )
}

/// The one bound compact mode's trace passes
/// compare |e| with: [`prune`]`(e, θ)` is [`prune_le`]`(e, prune_bound(θ))`
/// for every e and θ, bit for bit.
/// `prune` drops |e| ≤ θ or |e| < floor; for θ ≥ floor the first
/// comparison decides every e (|e| < floor implies |e| ≤ θ), below it the
/// second (|e| ≤ θ implies |e| < floor), and |e| < floor exactly when |e|
/// ≤ the float just below the floor. A NaN θ takes the second branch, as
/// `prune`'s `|e| ≤ NaN` is false; a NaN e is kept by both.
#[inline(always)]
fn prune_bound<R: Real>(theta: R) -> R {
    if theta >= R::TRACE_FLOOR {
        theta
    } else {
        R::BELOW_TRACE_FLOOR
    }
}

/// e, or 0 when |e| ≤ `bound`: one comparison per element where [`prune`]
/// makes two (see [`prune_bound`]).
#[inline(always)]
fn prune_le<R: Real>(e: R, bound: R) -> R {
    if e.abs() <= bound { R::ZERO } else { e }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::{Algorithm, Setting};

    /// Compact mode's one comparison is `prune` bit for bit: every
    /// threshold the configuration checks allow and more (0, the floor and
    /// its neighbours, the usual 1e-8, NaN) against trace values at and
    /// beside each of those bounds, of both signs, and ±0, ±∞, NaN.
    fn prune_le_is_prune_for<R: Real>(next: impl Fn(R, bool) -> R, nan: R, inf: R) {
        let floor = R::TRACE_FLOOR;
        let thetas = [
            R::ZERO,
            R::BELOW_TRACE_FLOOR,
            floor,
            next(floor, true),
            R::from_f64(1e-8),
            R::from_f64(0.5),
            nan,
        ];
        let mut values = vec![R::ZERO, -R::ZERO, R::ONE, inf, -inf, nan];
        for &t in &thetas {
            for b in [t, floor, R::BELOW_TRACE_FLOOR] {
                values.extend([b, next(b, true), next(b, false)]);
            }
        }
        let negated: Vec<R> = values.iter().map(|&v| -v).collect();
        values.extend(negated);
        for &theta in &thetas {
            for &e in &values {
                let (want, got) = (prune(e, theta), prune_le(e, prune_bound(theta)));
                assert_eq!(
                    got.to_f64().to_bits(),
                    want.to_f64().to_bits(),
                    "e = {e:?}, θ = {theta:?}"
                );
            }
        }
    }

    #[test]
    fn one_comparison_pruning_is_prune() {
        prune_le_is_prune_for::<f32>(
            |x, up| if up { x.next_up() } else { x.next_down() },
            f32::NAN,
            f32::INFINITY,
        );
        prune_le_is_prune_for::<f64>(
            |x, up| if up { x.next_up() } else { x.next_down() },
            f64::NAN,
            f64::INFINITY,
        );
    }

    /// Compact mode's policy cache must never answer for other weights or
    /// other features: updates with and without a policy call before them,
    /// at the called features and elsewhere, an update repeated, and
    /// episode starts, against the reference agent, bit for bit.
    /// The natural actor's caught-up u never shows through: the policy,
    /// the value, the weights and the traces, asked at features that have
    /// been active and at features that never were, step by step and across
    /// episode starts (which take every feature out of the live ones, so
    /// that each is then read and made live again from its stamp), equal
    /// the reference agent's bit for bit.
    #[test]
    fn natural_u_caught_up_is_invisible_from_outside() {
        let n = 96;
        let cfg = AgentConfig::new(
            Algorithm::INACS,
            Setting::StartingState,
            n,
            0.9f32,
            0.05,
            0.02,
            0.0,
        );
        let mut fast = FastAgent::new(cfg).unwrap();
        let mut reference = crate::agent::Agent::new(cfg).unwrap();
        assert_eq!(fast.mode(), Mode::Compact);
        let bits = |v: &[&[f32]]| -> Vec<u32> {
            v.iter()
                .flat_map(|v| v.iter().map(|x| x.to_bits()))
                .collect()
        };
        let mut seen = vec![false; n];
        // States over ever more features, out of index order, the constant
        // feature 95 in all of them.
        let state = |t: usize| -> Vec<u32> {
            let k = (t / 40 + 1).min(8) as u32;
            let s = (t as u32 * 7) % k;
            vec![(s * 11) % 90, 90 - s, ((s + 3) * 17) % 90, 95]
        };
        for t in 0..500usize {
            let (x, x_next) = (state(t), state(t + 1));
            let never: Vec<u32> = (0..n as u32)
                .filter(|&i| !seen[i as usize])
                .take(4)
                .collect();
            for at in [&x, &x_next, &never] {
                assert_eq!(
                    format!("{:?}", fast.policy(at)),
                    format!("{:?}", reference.policy(at)),
                    "step {t}, policy at {at:?}"
                );
                assert_eq!(
                    fast.value(at).to_bits(),
                    reference.value(at).to_bits(),
                    "step {t}, value at {at:?}"
                );
            }
            let tr = Transition {
                x: &x,
                a: ((t * 37) % 11) as f32 / 5.0 - 1.0,
                r: if t % 4 == 0 { 1.0 } else { -0.5 },
                x_next: (t % 29 != 28).then_some(x_next.as_slice()),
            };
            assert_eq!(
                format!("{:?}", fast.update(&tr)),
                format!("{:?}", reference.update(&tr)),
                "step {t}"
            );
            for &i in &x {
                seen[i as usize] = true;
            }
            if t % 29 == 28 {
                fast.begin_episode();
                reference.begin_episode();
                assert_eq!(fast.live_features(), 0, "step {t}: an episode starts");
            }
            let (fw, rw) = (fast.weights(), reference.weights());
            assert_eq!(bits(&fw.vectors()), bits(&rw.vectors()), "step {t}");
            let (ft, rt) = (fast.traces(), reference.traces());
            assert_eq!(
                bits(&[&ft.e_v, &ft.e_mu, &ft.e_sigma]),
                bits(&[&rt.e_v, &rt.e_mu, &rt.e_sigma]),
                "step {t}"
            );
        }
        assert!(
            seen.iter().filter(|&&s| s).count() < n,
            "some features were never active"
        );
    }

    /// Transitions with 70 and 73 active features (more than the 64 that
    /// INAC's dense passes, which compact mode replaced, fixed up), between
    /// ordinary ones, in both modes:
    /// updates, weights and traces against the reference agent, bit for
    /// bit, step by step. Then a transition that repeats a feature, which
    /// every mode refuses, naming the feature.
    #[test]
    fn many_active_features_match_the_reference_and_repeats_are_refused() {
        let n = 4200;
        let many: Vec<u32> = (0..70).map(|i| (i * 13 + 5) % 150).collect();
        let mut more = many.clone();
        more.extend([4100, 151, 4199]);
        let states: [&[u32]; 5] = [&[3, 40, 77, 159], &many, &[150, 151, 152, 3], &more, &[77]];
        for algorithm in Algorithm::ALL {
            for theta in [0.0, 1e-8] {
                let mut cfg = AgentConfig::new(
                    algorithm,
                    Setting::AverageReward,
                    n,
                    0.9f32,
                    0.05 / 70.0,
                    0.02 / 70.0,
                    0.01 / 70.0,
                );
                cfg.trace_threshold = theta;
                let mut fast = FastAgent::new(cfg).unwrap();
                let mut reference = crate::agent::Agent::new(cfg).unwrap();
                let case = format!("{algorithm} θ = {theta} ({:?} mode)", fast.mode());
                let bits = |v: Vec<&[f32]>| -> Vec<u32> {
                    v.iter()
                        .flat_map(|v| v.iter().map(|x| x.to_bits()))
                        .collect()
                };
                for t in 0..100usize {
                    let (x, x_next) = (states[t % 5], states[(t * 3 + 1) % 5]);
                    let tr = Transition {
                        x,
                        a: ((t * 37) % 11) as f32 / 5.0 - 1.0,
                        r: if t % 4 == 0 { 1.0 } else { -0.5 },
                        x_next: Some(x_next),
                    };
                    let _ = fast.policy(x);
                    assert_eq!(
                        format!("{:?}", fast.update(&tr)),
                        format!("{:?}", reference.update(&tr)),
                        "{case}, step {t}"
                    );
                    let (fw, rw) = (fast.weights(), reference.weights());
                    assert_eq!(
                        bits(fw.vectors().to_vec()),
                        bits(rw.vectors().to_vec()),
                        "{case}, weights after step {t}"
                    );
                    let (ft, rt) = (fast.traces(), reference.traces());
                    assert_eq!(
                        bits(vec![&ft.e_v, &ft.e_mu, &ft.e_sigma]),
                        bits(vec![&rt.e_v, &rt.e_mu, &rt.e_sigma]),
                        "{case}, traces after step {t}"
                    );
                }
                assert_eq!(fast.diverged(), None, "{case}: every step updates");
                for x in [&[9, 3, 77, 9][..], &[3, 3]] {
                    let tr = Transition {
                        x,
                        a: 0.5,
                        r: 1.0,
                        x_next: Some(&[40]),
                    };
                    let mut agent = FastAgent::new(cfg).unwrap();
                    let refused = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        agent.update(&tr);
                    }))
                    .expect_err(&format!("{case}: a repeated feature is refused"));
                    let message = refused
                        .downcast_ref::<String>()
                        .expect("a formatted message");
                    assert!(
                        message.contains(&format!("feature {} is active more than once", x[0])),
                        "{case}: {message}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_policy_cache_never_serves_stale_weights() {
        // Compact mode (AC-S, and INAC-S with its caught-up u) and sparse
        // mode (INAC with a threshold over 4096 features).
        // And γλ = 0, compact mode's memoryless step.
        for lambda in [0.9, 0.0] {
            let stale = the_policy_cache_never_serves_stale_weights_in;
            stale(Algorithm::ACS, 64, Mode::Compact, lambda);
            stale(Algorithm::INACS, 64, Mode::Compact, lambda);
            stale(Algorithm::INAC, SPARSE_MIN_FEATURES, Mode::Sparse, lambda);
        }
    }

    /// Every weight's bits, vector after vector.
    fn weight_bits(w: &Weights<f32>) -> Vec<u32> {
        w.vectors()
            .iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .collect()
    }

    /// Every trace's bits, e_v, e_μ, then e_σ.
    fn trace_bits(t: &Traces<f32>) -> Vec<u32> {
        [&t.e_v, &t.e_mu, &t.e_sigma]
            .iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .collect()
    }

    /// The natural actor's u caught up by `policy(y)` serve only the update
    /// right after it: an update at other features in between, or none
    /// with an update at x ≠ y, must catch up again (one more addition of
    /// α_u·w each update, so a reused value would be one short).
    #[test]
    fn caught_up_u_serve_only_the_next_update() {
        let n = 40;
        let mut cfg = AgentConfig::new(
            Algorithm::INACS,
            Setting::StartingState,
            n,
            0.5f32,
            0.05,
            0.02,
            0.0,
        );
        cfg.alpha_w = 0.03;
        let mut fast = FastAgent::new(cfg).unwrap();
        let mut reference = crate::agent::Agent::new(cfg).unwrap();
        assert_eq!(fast.mode(), Mode::Compact);
        let step = |fast: &mut FastAgent<f32>,
                    reference: &mut crate::agent::Agent<f32>,
                    x: &[u32],
                    t: usize| {
            let tr = Transition {
                x,
                a: ((t * 37) % 11) as f32 / 5.0 - 1.0,
                r: if t.is_multiple_of(3) { 1.0 } else { -0.5 },
                x_next: Some(x),
            };
            assert_eq!(
                format!("{:?}", fast.update(&tr)),
                format!("{:?}", reference.update(&tr)),
                "step {t}"
            );
        };
        // w ≠ 0 at features 0..12, then no feature live.
        for t in 0..30 {
            let x: Vec<u32> = (0..4).map(|k| ((t + 3 * k) % 12) as u32).collect();
            let _ = (fast.policy(&x), reference.policy(&x));
            step(&mut fast, &mut reference, &x, t);
        }
        fast.begin_episode();
        reference.begin_episode();
        // The policy at y catches up 0..4; the updates at x1 (without them)
        // and then at y without a policy call must not use those values.
        let (y, x1) = ([0u32, 1, 2, 3], [20u32, 21, 22, 23]);
        let _ = (fast.policy(&y), reference.policy(&y));
        step(&mut fast, &mut reference, &x1, 30);
        step(&mut fast, &mut reference, &y, 31);
        // And with no update in between, a policy at y then the update at
        // x2 ∋ 4..8 (not caught up at y) then at y again.
        fast.begin_episode();
        reference.begin_episode();
        let _ = (fast.policy(&y), reference.policy(&y));
        step(&mut fast, &mut reference, &[4, 5, 6, 7], 32);
        step(&mut fast, &mut reference, &y, 33);
        assert_eq!(
            weight_bits(fast.weights()),
            weight_bits(reference.weights())
        );
    }

    fn the_policy_cache_never_serves_stale_weights_in(
        algorithm: Algorithm,
        n: usize,
        mode: Mode,
        lambda: f32,
    ) {
        let mut cfg = AgentConfig::new(
            algorithm,
            Setting::StartingState,
            n,
            lambda,
            0.05,
            0.02,
            0.0,
        );
        cfg.alpha_w = 0.03;
        cfg.trace_threshold = 1e-6;
        let mut fast = FastAgent::new(cfg).unwrap();
        let mut reference = crate::agent::Agent::new(cfg).unwrap();
        assert_eq!(fast.mode(), mode);
        let states: Vec<Vec<u32>> = (0..7u32)
            .map(|s| vec![s % 8, 8 + (3 * s) % 8, 16 + (5 * s) % 8, n as u32 - 1])
            .collect();
        for t in 0..400usize {
            let x = &states[t % 7];
            let x_next = &states[(t * 3 + 1) % 7];
            // Every third step asks for the policy at other features, every
            // fifth not at all; two in fifteen at x less its last feature (a
            // prefix of x) or at features that all differ from x's; the rest
            // at x, as the learning loop does.
            let prefix = x[..x.len() - 1].to_vec();
            let disjoint: Vec<u32> = x.iter().map(|&i| (i + 1) % n as u32).collect();
            match t % 15 {
                0 | 5 | 10 => {}
                3 | 6 | 9 | 12 | 1 | 2 => {
                    let other = match t % 15 {
                        1 => &prefix,
                        2 => &disjoint,
                        _ => &states[(t + 2) % 7],
                    };
                    assert_eq!(
                        format!("{:?}", fast.policy(other)),
                        format!("{:?}", reference.policy(other))
                    );
                }
                _ => {
                    assert_eq!(
                        format!("{:?}", fast.policy(x)),
                        format!("{:?}", reference.policy(x))
                    );
                }
            }
            let a = ((t * 37) % 11) as f32 / 5.0 - 1.0;
            let r = if t % 4 == 0 { 1.0 } else { -0.5 };
            let tr = Transition {
                x,
                a,
                r,
                x_next: (t % 13 != 12).then_some(x_next.as_slice()),
            };
            let repeats = if t % 7 == 3 { 2 } else { 1 };
            for _ in 0..repeats {
                assert_eq!(
                    format!("{:?}", fast.update(&tr)),
                    format!("{:?}", reference.update(&tr)),
                    "{algorithm} λ {lambda}, step {t}"
                );
            }
            assert_eq!(
                trace_bits(fast.traces()),
                trace_bits(reference.traces()),
                "{algorithm} λ {lambda}, step {t}"
            );
            if t % 13 == 12 {
                fast.begin_episode();
                reference.begin_episode();
            }
        }
        assert_eq!(
            weight_bits(fast.weights()),
            weight_bits(reference.weights())
        );
    }
}
