//! Compact traces: [`super::FastAgent`]'s mode for the algorithms without a
//! natural gradient (A, AC, AC-S), with or without a trace threshold.
//!
//! Only the features seen in the last few dozen steps have non-zero traces
//! (156 on average on the learning pendulum at λ = 0.5, θ = 1e-8, 232
//! without a threshold, where `Real::TRACE_FLOOR` = 2⁻¹⁰⁰ still zeroes the
//! oldest: `benches/examples/support_size.rs`). This mode stores
//! every feature's three weights (v, u_μ, u_σ) and three traces in
//! *permuted* order, the *live* features (those whose traces may be
//! non-zero) first: positions 0..len. A step is then one branch-free pass
//! over the live prefix, a few hundred contiguous elements the compiler
//! vectorises, instead of passes over every feature or gathers and scatters
//! through an index list; a feature's weights are always at its position,
//! so reading them takes no branch.
//!
//! Exactness, element by element against [`crate::agent::Agent::update`]:
//! - a live feature's traces and weights get the reference's operations in
//!   its order: e ← γλ·e, then + add where active, then pruned, then
//!   w ← w + c·e. The add is written `γλ·e + a·add` with a = 1 where active
//!   and 0 elsewhere, so the pass has no branch: a·add is then ±0 (add is
//!   finite, the divergence rule sees to it), and `y + ±0` is `y` for every
//!   y ≠ 0 while a zero y is pruned to +0 either way;
//! - a feature that is not live has three zero traces: the reference's
//!   decay and pruning keep them 0, and w + c·0 = w for every weight the
//!   update can produce (no weight is ever −0: round-to-nearest sums of
//!   opposite values give +0) with c finite (the divergence rule stops
//!   the agent before a non-finite δ reaches the update). The pass runs
//!   over whole blocks, so it meets some of these past the live prefix and
//!   leaves them as they are, by the same argument;
//! - a live feature whose three traces are 0 stops being live (every
//!   [`RETIRE_EVERY`] steps); until then the pass keeps its zeros zero.

use super::{prune_bound, prune_le};
use crate::agent::{ActiveDots, Traces, Transition, Weights};
use crate::policy::{Gaussian, PolicyParams};
use crate::real::Real;

/// Live features whose traces are all 0 stop being live every this many
/// steps. Finding them is a scan of the live prefix, and a feature that
/// stops being live and becomes active again soon after costs two swaps;
/// kept live, it costs one more element of the pass. On the learning
/// pendulum (λ = 0.5, θ = 1e-8) 64 steps measured fastest of 4–1024.
const RETIRE_EVERY: u32 = 64;

/// Positions per [`Block`]: the pass works on whole blocks (fixed-length
/// loops the compiler turns into vector instructions, no remainder).
const LANES: usize = 16;

/// [`LANES`] consecutive positions, each array one field of them.
#[derive(Clone, Debug)]
struct Block<R> {
    /// 1 where the position's feature is active in the current step, else 0.
    active: [R; LANES],
    e_v: [R; LANES],
    e_mu: [R; LANES],
    e_sigma: [R; LANES],
    v: [R; LANES],
    u_mu: [R; LANES],
    u_sigma: [R; LANES],
}

impl<R: Real> Block<R> {
    fn zeros() -> Self {
        let z = [R::ZERO; LANES];
        Self {
            active: z,
            e_v: z,
            e_mu: z,
            e_sigma: z,
            v: z,
            u_mu: z,
            u_sigma: z,
        }
    }

    /// The seven fields of lane `l`.
    fn lane(&self, l: usize) -> [R; 7] {
        [
            self.active[l],
            self.e_v[l],
            self.e_mu[l],
            self.e_sigma[l],
            self.v[l],
            self.u_mu[l],
            self.u_sigma[l],
        ]
    }

    fn set_lane(&mut self, l: usize, x: [R; 7]) {
        [
            self.active[l],
            self.e_v[l],
            self.e_mu[l],
            self.e_sigma[l],
            self.v[l],
            self.u_mu[l],
            self.u_sigma[l],
        ] = x;
    }
}

/// Every feature's weights and traces at its position (position p is lane
/// p mod [`LANES`] of block p / [`LANES`]), the live ones first.
#[derive(Clone, Debug)]
pub(super) struct Compact<R> {
    /// The number of live features: positions 0..len.
    len: usize,
    /// Steps since live features with zero traces were last retired.
    since_retire: u32,
    /// The feature at each position.
    feature: Vec<u32>,
    /// The position of each feature.
    position: Vec<u32>,
    blocks: Vec<Block<R>>,
}

/// The scalars of one step's update.
pub(super) struct Step<R> {
    /// γλ.
    pub(super) gl: R,
    /// The trace threshold θ.
    pub(super) theta: R,
    /// α_v·δ, or `None` without a critic (algorithm A).
    pub(super) critic_step: Option<R>,
    /// α_u·δ.
    pub(super) actor_step: R,
    /// ψ's mean and σ coefficients.
    pub(super) psi_mean: R,
    pub(super) psi_sigma: R,
}

impl<R: Real> Compact<R> {
    /// The weights `w` (v, u_μ, u_σ; INAC's w stays where it is), no live
    /// feature, every trace 0.
    pub(super) fn new(w: &Weights<R>) -> Self {
        let n = w.v.len();
        let mut blocks = vec![Block::zeros(); n.div_ceil(LANES)];
        for i in 0..n {
            let k = &mut blocks[i / LANES];
            let l = i % LANES;
            (k.v[l], k.u_mu[l], k.u_sigma[l]) = (w.v[i], w.u_mu[i], w.u_sigma[i]);
        }
        Self {
            len: 0,
            since_retire: 0,
            feature: (0..n as u32).collect(),
            position: (0..n as u32).collect(),
            blocks,
        }
    }

    /// Block and lane of feature `i`.
    #[inline]
    fn at(&self, i: usize) -> (&Block<R>, usize) {
        let p = self.position[i] as usize;
        (&self.blocks[p / LANES], p % LANES)
    }

    /// vᵀx, summed in the order of `x` from 0.
    pub(super) fn value(&self, x: &[u32]) -> R {
        let mut sum = R::ZERO;
        for &i in x {
            let (k, l) = self.at(i as usize);
            sum += k.v[l];
        }
        sum
    }

    /// u_μᵀx, u_σᵀx and vᵀx, each summed in the order of `x` from 0.
    pub(super) fn active_dots(&self, x: &[u32]) -> (R, R, R) {
        let (mut u_mu, mut u_sigma, mut v) = (R::ZERO, R::ZERO, R::ZERO);
        for &i in x {
            let (k, l) = self.at(i as usize);
            u_mu += k.u_mu[l];
            u_sigma += k.u_sigma[l];
            v += k.v[l];
        }
        (u_mu, u_sigma, v)
    }

    /// The prologue's dot products for `t` under `policy`, or with vᵀx,
    /// u_σᵀx and π already `known` from the same weights. INAC's w is 0 in
    /// this mode (never updated), so its dots are the +0 that summing its
    /// zeros gives.
    pub(super) fn dots(
        &self,
        t: &Transition<'_, R>,
        policy: &PolicyParams<R>,
        known: Option<(R, R, Gaussian<R>)>,
    ) -> ActiveDots<R> {
        let v_next = t.x_next.map_or(R::ZERO, |xn| self.value(xn));
        let (v, u_sigma, pi) = known.unwrap_or_else(|| {
            let (u_mu, u_sigma, v) = self.active_dots(t.x);
            (v, u_sigma, Gaussian::from_dots(u_mu, u_sigma, policy))
        });
        ActiveDots {
            pi,
            u_sigma,
            v,
            v_next,
            w_mu: R::ZERO,
            w_sigma: R::ZERO,
        }
    }

    /// One step's update of the traces and weights (`x`: the active
    /// features of s; panics when one repeats).
    pub(super) fn step(&mut self, x: &[u32], s: &Step<R>) {
        // An a already 1 is a repeat: the sum of the a found (each 0 or 1)
        // is then not 0, one test after the loop.
        let mut set = R::ZERO;
        for &i in x {
            let p = self.make_live(i as usize);
            let a = &mut self.blocks[p / LANES].active[p % LANES];
            set += *a;
            *a = R::ONE;
        }
        if set != R::ZERO {
            super::refuse_repeats(x);
        }
        let used = self.len.div_ceil(LANES);
        pass(&mut self.blocks[..used], s);
        self.since_retire += 1;
        if self.since_retire == RETIRE_EVERY {
            self.since_retire = 0;
            self.retire_dead();
        }
    }

    /// How many features are live (the pass covers them).
    pub(super) fn live(&self) -> usize {
        self.len
    }

    /// Every trace 0, no feature live (an episode start in the
    /// starting-state setting).
    pub(super) fn clear(&mut self) {
        for p in 0..self.len {
            let k = &mut self.blocks[p / LANES];
            let l = p % LANES;
            (k.e_v[l], k.e_mu[l], k.e_sigma[l]) = (R::ZERO, R::ZERO, R::ZERO);
        }
        self.len = 0;
    }

    /// `w` with v, u_μ and u_σ taken from here.
    pub(super) fn weights(&self, w: &Weights<R>) -> Weights<R> {
        let mut out = w.clone();
        for i in 0..self.position.len() {
            let (k, l) = self.at(i);
            (out.v[i], out.u_mu[i], out.u_sigma[i]) = (k.v[l], k.u_mu[l], k.u_sigma[l]);
        }
        out
    }

    /// The traces of every feature.
    pub(super) fn traces(&self) -> Traces<R> {
        let n = self.position.len();
        let mut t = Traces {
            e_v: vec![R::ZERO; n],
            e_mu: vec![R::ZERO; n],
            e_sigma: vec![R::ZERO; n],
        };
        for i in 0..n {
            let (k, l) = self.at(i);
            (t.e_v[i], t.e_mu[i], t.e_sigma[i]) = (k.e_v[l], k.e_mu[l], k.e_sigma[l]);
        }
        t
    }

    /// Feature `i` made live (moved to position len if it was not); its
    /// position.
    fn make_live(&mut self, i: usize) -> usize {
        let p = self.position[i] as usize;
        if p < self.len {
            return p;
        }
        let q = self.len;
        self.swap(p, q);
        self.len += 1;
        q
    }

    /// Live features with zero traces stop being live, from the last
    /// position down (each swapped with the last live one, which by then
    /// has a non-zero trace).
    fn retire_dead(&mut self) {
        for p in (0..self.len).rev() {
            let (k, l) = (&self.blocks[p / LANES], p % LANES);
            if k.e_v[l] == R::ZERO && k.e_mu[l] == R::ZERO && k.e_sigma[l] == R::ZERO {
                self.len -= 1;
                self.swap(p, self.len);
            }
        }
    }

    /// Exchanges the features at positions p and q, with their weights and
    /// traces.
    fn swap(&mut self, p: usize, q: usize) {
        if p == q {
            return;
        }
        let (a, b) = (self.feature[p], self.feature[q]);
        (self.feature[p], self.feature[q]) = (b, a);
        (self.position[a as usize], self.position[b as usize]) = (q as u32, p as u32);
        let x = self.blocks[p / LANES].lane(p % LANES);
        let y = self.blocks[q / LANES].lane(q % LANES);
        self.blocks[p / LANES].set_lane(p % LANES, y);
        self.blocks[q / LANES].set_lane(q % LANES, x);
    }
}

/// Every position of `blocks`, branch-free (a = 1 where active, else 0):
/// e_v ← prune(γλ·e_v + a·1), v ← v + (α_v δ)·e_v (with a critic);
/// e_μ ← prune(γλ·e_μ + a·ψ_μ), u_μ ← u_μ + (α_u δ)·e_μ; the same for σ;
/// then a ← 0 for the next step.
///
/// `prune` drops |e| ≤ θ and |e| < 2⁻¹⁰⁰ (agent.rs); the pass makes one
/// comparison per element instead, against [`prune_bound`]`(θ)` (the
/// argument is there).
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn pass<R: Real>(blocks: &mut [Block<R>], s: &Step<R>) {
    let bound = prune_bound(s.theta);
    let prune = |e: R| prune_le(e, bound);
    let (gl, c) = (s.gl, s.actor_step);
    let (pm, ps) = (s.psi_mean, s.psi_sigma);
    let actor = |k: &mut Block<R>| {
        for l in 0..LANES {
            let a = k.active[l];
            let m = prune(gl * k.e_mu[l] + a * pm);
            let s = prune(gl * k.e_sigma[l] + a * ps);
            k.e_mu[l] = m;
            k.e_sigma[l] = s;
            k.u_mu[l] += c * m;
            k.u_sigma[l] += c * s;
        }
    };
    match s.critic_step {
        Some(cv) => {
            for k in blocks {
                actor(k);
                for l in 0..LANES {
                    let e = prune(gl * k.e_v[l] + k.active[l]);
                    k.e_v[l] = e;
                    k.v[l] += cv * e;
                }
                k.active = [R::ZERO; LANES];
            }
        }
        None => {
            for k in blocks {
                actor(k);
                k.active = [R::ZERO; LANES];
            }
        }
    }
}
