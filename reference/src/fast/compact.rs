//! Compact traces: [`super::FastAgent`]'s mode for every algorithm (INAC and
//! INAC-S with a threshold over `SPARSE_MIN_FEATURES` features excepted),
//! with or without a trace threshold.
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
//! so reading them takes no branch, and each feature keeps its *slot* in
//! the blocks' flat view, so reading one is one load.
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
//!
//! INAC and INAC-S also keep w_μ and w_σ here ([`Natural`]), updated in the
//! pass for the live features; a feature that is not live keeps its w
//! (zero traces, not active), so its `u ← u + α_u·w` is the same rounded
//! addition every step, and its u is caught up over the steps since it
//! stopped being live when it is read or made live again
//! ([`super::repeat::add_repeated`]: the same additions, bit for bit).
//!
//! With γλ = 0 and no natural actor ([`Compact::step_memoryless`]) no
//! feature is ever live: a step's traces are its own active features'
//! alone, and the step touches those alone.

use super::repeat::add_repeated;
use super::{prune_bound, prune_le};
use crate::agent::{ActiveDots, Traces, Transition, Weights};
use crate::policy::{Gaussian, PolicyParams};
use crate::real::Real;

/// Live features whose traces are all 0 stop being live every this many
/// steps. Finding them is a vector scan of the live blocks
/// ([`dead_masks`]), and a feature that stops being live and becomes active
/// again soon after costs two swaps; kept live, it costs one more element
/// of the pass. On the learning pendulum 64 measured fastest of 16, 64 and
/// 128 at λ = 0, 0.5 and 0.75 alike (callgrind; the scan then costs ~1 % of
/// a step), and retiring at a period adapted to the deaths found was
/// slower: at λ = 0 features die and come back within a few steps, and the
/// swaps cost more than the positions they save (λ = 0 has since its own
/// step, except for the natural actor).
const RETIRE_EVERY: u32 = 64;

/// Positions per [`Block`]: the pass works on whole blocks (fixed-length
/// loops the compiler turns into vector instructions, no remainder).
const LANES: usize = 16;

/// [`LANES`] consecutive positions, each array one field of them (indexed
/// by [`ACTIVE`], [`E_V`], …): an array of arrays, so that the blocks read
/// as one flat slice too (`as_flattened`), where a feature's field is one
/// load at its [`slot_of`] plus the field's offset.
type Block<R> = [[R; LANES]; FIELDS];

/// The fields of a [`Block`]. INAC's w_μ and w_σ are in [`WBlock`]s of
/// their own: in the blocks they would make every algorithm's pass stream
/// 9·64 bytes per 16 features, and a whole pendulum grid's (1001 features)
/// 36 KB, past this machine's 32 KB L1 data cache (callgrind's simulation
/// at λ = 0.97: 7.5× the L1 misses of seven fields).
const FIELDS: usize = 7;
/// 1 where the position's feature is active in the current step, else 0.
const ACTIVE: usize = 0;
const E_V: usize = 1;
const E_MU: usize = 2;
const E_SIGMA: usize = 3;
const V: usize = 4;
const U_MU: usize = 5;
const U_SIGMA: usize = 6;
// The passes take blocks apart with array patterns that list the fields in
// this order.
const _: () = assert!(
    ACTIVE == 0
        && E_V == 1
        && E_MU == 2
        && E_SIGMA == 3
        && V == 4
        && U_MU == 5
        && U_SIGMA == 6
        && W_MU == 0
        && W_SIGMA == 1
);

/// INAC's w_μ and w_σ of [`LANES`] consecutive positions (indexed by
/// [`W_MU`], [`W_SIGMA`]), parallel to the [`Block`]s.
type WBlock<R> = [[R; LANES]; 2];
const W_MU: usize = 0;
const W_SIGMA: usize = 1;

/// Position p's index in the blocks' flat view (field [`ACTIVE`]; field F
/// is F·[`LANES`] further).
fn slot_of(p: usize) -> u32 {
    ((p / LANES) * FIELDS * LANES + p % LANES) as u32
}

/// The fields of the position at `slot` in the blocks' flat view: field F
/// at F·[`LANES`] (one bounds check for all of them).
#[inline(always)]
fn fields_at<R>(flat: &[R], slot: usize) -> &[R; (FIELDS - 1) * LANES + 1] {
    flat[slot..slot + (FIELDS - 1) * LANES + 1]
        .try_into()
        .expect("a slice of the length asked for")
}

/// [`fields_at`], to write.
#[inline(always)]
fn fields_at_mut<R>(flat: &mut [R], slot: usize) -> &mut [R; (FIELDS - 1) * LANES + 1] {
    (&mut flat[slot..slot + (FIELDS - 1) * LANES + 1])
        .try_into()
        .expect("a slice of the length asked for")
}

/// The three traces of the `features` set to 0, in the blocks' flat view
/// (`slot`: [`Compact`]'s).
fn zero_traces<R: Real>(flat: &mut [R], slot: &[u32], features: &[u32]) {
    for &i in features {
        let f = fields_at_mut(flat, slot[i as usize] as usize);
        (f[E_V * LANES], f[E_MU * LANES], f[E_SIGMA * LANES]) = (R::ZERO, R::ZERO, R::ZERO);
    }
}

/// The fields of position `p`.
fn lane<R: Real>(blocks: &[Block<R>], p: usize) -> [R; FIELDS] {
    let k = &blocks[p / LANES];
    std::array::from_fn(|f| k[f][p % LANES])
}

/// Position `p`'s fields set to `x`.
fn set_lane<R: Real>(blocks: &mut [Block<R>], p: usize, x: [R; FIELDS]) {
    let k = &mut blocks[p / LANES];
    for (f, x) in x.into_iter().enumerate() {
        k[f][p % LANES] = x;
    }
}

/// The natural actor's part (INAC, INAC-S): w, and how far each feature's
/// u is current.
///
/// A feature that is not live has zero traces and is not active, so its w
/// stays put and `u ← u + α_u·w` adds the same rounded α_u·w every step:
/// its u is stored as of `stamp` updates and caught up by
/// [`add_repeated`] (exactly those n additions) when it is read or becomes
/// live, instead of being added to at every step.
#[derive(Clone, Debug)]
struct Natural<R> {
    /// Per feature: the updates its stored u has had, when it is not live.
    stamp: Vec<u64>,
    alpha_u: R,
    /// The updates made.
    now: u64,
    /// w at each position, blocks parallel to [`Compact`]'s.
    w: Vec<WBlock<R>>,
}

/// Every feature's weights and traces at its position (position p is lane
/// p mod [`LANES`] of block p / [`LANES`]), the live ones first.
#[derive(Clone, Debug)]
pub(super) struct Compact<R> {
    /// The number of live features: positions 0..len.
    len: usize,
    /// Steps since live features with zero traces were last retired.
    since_retire: u32,
    /// Per live block, the lanes [`dead_masks`] found dead (scratch space).
    dead: Vec<u32>,
    /// The feature at each position.
    feature: Vec<u32>,
    /// The position of each feature.
    position: Vec<u32>,
    /// The [`slot_of`] each feature's position: kept, not derived from
    /// `position` where read (deriving it there measured 5 % more
    /// instructions on pendulum AC-S: 245.9 M against 233.4 M).
    slot: Vec<u32>,
    blocks: Vec<Block<R>>,
    /// INAC and INAC-S.
    natural: Option<Natural<R>>,
    /// γλ = 0 (λ = 0, the sweeps' τ = 1) without the natural actor: the
    /// features of the last step, the only ones with non-zero traces. No
    /// feature is ever live, and a step touches its own features alone
    /// ([`Compact::step_memoryless`]).
    memoryless: Option<Vec<u32>>,
}

/// The scalars of one step's update.
pub(super) struct Step<R> {
    /// γλ.
    pub(super) gl: R,
    /// The trace threshold θ.
    pub(super) theta: R,
    /// α_v·δ, or `None` without a critic (algorithm A).
    pub(super) critic_step: Option<R>,
    /// α_u·δ (not used by the natural actor).
    pub(super) actor_step: R,
    /// The natural actor's α_w·ψᵀw and α_w·δ (INAC, INAC-S).
    pub(super) natural: Option<(R, R)>,
    /// ψ's mean and σ coefficients.
    pub(super) psi_mean: R,
    pub(super) psi_sigma: R,
}

impl<R: Real> Compact<R> {
    /// The weights `w` (v, u_μ, u_σ, and w_μ, w_σ with the natural actor's
    /// `alpha_u`; else w stays where it is), no live feature, every trace 0;
    /// `memoryless` when every step's γλ will be 0 (not with the natural
    /// actor).
    pub(super) fn new(w: &Weights<R>, natural_alpha_u: Option<R>, memoryless: bool) -> Self {
        let n = w.v.len();
        assert!(
            u32::try_from(n.div_ceil(LANES) * FIELDS * LANES).is_ok(),
            "compact mode indexes its {n} features' fields with u32"
        );
        let mut blocks: Vec<Block<R>> = vec![[[R::ZERO; LANES]; FIELDS]; n.div_ceil(LANES)];
        for i in 0..n {
            let k = &mut blocks[i / LANES];
            let l = i % LANES;
            (k[V][l], k[U_MU][l], k[U_SIGMA][l]) = (w.v[i], w.u_mu[i], w.u_sigma[i]);
        }
        let natural = natural_alpha_u.map(|alpha_u| {
            let mut wb: Vec<WBlock<R>> = vec![[[R::ZERO; LANES]; 2]; n.div_ceil(LANES)];
            for i in 0..n {
                let k = &mut wb[i / LANES];
                (k[W_MU][i % LANES], k[W_SIGMA][i % LANES]) = (w.w_mu[i], w.w_sigma[i]);
            }
            Natural {
                stamp: vec![0; n],
                alpha_u,
                now: 0,
                w: wb,
            }
        });
        Self {
            len: 0,
            since_retire: 0,
            dead: vec![0; n.div_ceil(LANES)],
            feature: (0..n as u32).collect(),
            position: (0..n as u32).collect(),
            slot: (0..n).map(slot_of).collect(),
            blocks,
            natural,
            memoryless: memoryless.then(Vec::new),
        }
    }

    /// Feature `i`'s (u_μ, u_σ) now, from its position `p`: the stored
    /// ones, caught up over the updates since its stamp when it is not live
    /// (natural actor).
    #[inline]
    fn u_now(&self, i: usize, p: usize) -> (R, R) {
        let (k, l) = (&self.blocks[p / LANES], p % LANES);
        let (u_mu, u_sigma) = (k[U_MU][l], k[U_SIGMA][l]);
        match &self.natural {
            Some(nat) if p >= self.len => {
                let (n, wk) = (nat.now - nat.stamp[i], &nat.w[p / LANES]);
                (
                    add_repeated(u_mu, nat.alpha_u * wk[W_MU][l], n),
                    add_repeated(u_sigma, nat.alpha_u * wk[W_SIGMA][l], n),
                )
            }
            _ => (u_mu, u_sigma),
        }
    }

    /// vᵀx, summed in the order of `x` from 0.
    pub(super) fn value(&self, x: &[u32]) -> R {
        let (slot, flat) = (&self.slot[..], self.blocks.as_flattened().as_flattened());
        let mut sum = R::ZERO;
        for &i in x {
            sum += flat[slot[i as usize] as usize + V * LANES];
        }
        sum
    }

    /// u_μᵀx, u_σᵀx and vᵀx, and the natural actor's w_μᵀx and w_σᵀx (else
    /// the +0 that summing the zero w the agent keeps gives), each summed
    /// in the order of `x` from 0.
    pub(super) fn active_dots(&self, x: &[u32]) -> (R, R, R, (R, R)) {
        if self.natural.is_some() {
            return self.active_dots_caught_up(x, None);
        }
        let (slot, flat) = (&self.slot[..], self.blocks.as_flattened().as_flattened());
        let (mut u_mu, mut u_sigma, mut v) = (R::ZERO, R::ZERO, R::ZERO);
        for &i in x {
            let f = fields_at(flat, slot[i as usize] as usize);
            u_mu += f[U_MU * LANES];
            u_sigma += f[U_SIGMA * LANES];
            v += f[V * LANES];
        }
        (u_mu, u_sigma, v, (R::ZERO, R::ZERO))
    }

    /// [`Compact::active_dots`], and in `caught` (cleared first) the
    /// natural actor's (feature, u_μ, u_σ) caught up at the features of `x`
    /// that are not live: what [`Compact::step`] at the same `x` and
    /// weights would compute again.
    pub(super) fn active_dots_noting(
        &self,
        x: &[u32],
        caught: &mut Vec<(u32, R, R)>,
    ) -> (R, R, R, (R, R)) {
        caught.clear();
        match self.natural {
            Some(_) => self.active_dots_caught_up(x, Some(caught)),
            None => self.active_dots(x),
        }
    }

    /// [`Compact::active_dots`] for the natural actor, each u caught up
    /// (and noted in `caught`; kept out of line, away from the other
    /// algorithms' loop).
    #[inline(never)]
    fn active_dots_caught_up(
        &self,
        x: &[u32],
        mut caught: Option<&mut Vec<(u32, R, R)>>,
    ) -> (R, R, R, (R, R)) {
        let nat = self.natural.as_ref().expect("the natural actor");
        let flat = self.blocks.as_flattened().as_flattened();
        let (mut u_mu, mut u_sigma, mut v) = (R::ZERO, R::ZERO, R::ZERO);
        let (mut w_mu, mut w_sigma) = (R::ZERO, R::ZERO);
        for &i in x {
            let p = self.position[i as usize] as usize;
            let f = fields_at(flat, self.slot[i as usize] as usize);
            let (um, us) = if p < self.len {
                (f[U_MU * LANES], f[U_SIGMA * LANES])
            } else {
                let (um, us) = self.u_now(i as usize, p);
                if let Some(c) = caught.as_deref_mut() {
                    c.push((i, um, us));
                }
                (um, us)
            };
            u_mu += um;
            u_sigma += us;
            v += f[V * LANES];
            let wk = &nat.w[p / LANES];
            w_mu += wk[W_MU][p % LANES];
            w_sigma += wk[W_SIGMA][p % LANES];
        }
        (u_mu, u_sigma, v, (w_mu, w_sigma))
    }

    /// The prologue's dot products for `t` under `policy`, or with vᵀx,
    /// u_σᵀx, π and the w sums already `known` from the same weights.
    #[inline(always)]
    pub(super) fn dots(
        &self,
        t: &Transition<'_, R>,
        policy: &PolicyParams<R>,
        known: Option<super::Known<R>>,
    ) -> ActiveDots<R> {
        let v_next = t.x_next.map_or(R::ZERO, |xn| self.value(xn));
        let (v, u_sigma, pi, (w_mu, w_sigma)) = known.unwrap_or_else(|| {
            let (u_mu, u_sigma, v, w) = self.active_dots(t.x);
            (v, u_sigma, Gaussian::from_dots(u_mu, u_sigma, policy), w)
        });
        ActiveDots {
            pi,
            u_sigma,
            v,
            v_next,
            w_mu,
            w_sigma,
        }
    }

    /// One step's update of the traces and weights (`x`: the active
    /// features of s; panics when one repeats). `caught`: what
    /// [`Compact::active_dots_noting`] noted at `x` with these weights, or
    /// nothing.
    #[inline(always)]
    pub(super) fn step(&mut self, x: &[u32], s: &Step<R>, caught: &[(u32, R, R)]) {
        if self.memoryless.is_some() {
            self.step_memoryless(x, s);
            return;
        }
        // An a already 1 is a repeat: the sum of the a found (each 0 or 1)
        // is then not 0, one test after the loop. A slot at or past the
        // live prefix's end is a feature not live (slots grow with the
        // position); those are made live after the loop (rare: features
        // are mostly live already), their a moving with them, so that the
        // loop has no swap and its slices stay in registers.
        let mut set = R::ZERO;
        let live_end = slot_of(self.len);
        let mut all_live = true;
        let (slot, flat) = (
            &self.slot[..],
            self.blocks.as_flattened_mut().as_flattened_mut(),
        );
        for &i in x {
            let s = slot[i as usize];
            all_live &= s < live_end;
            let a = &mut flat[s as usize + ACTIVE * LANES];
            set += *a;
            *a = R::ONE;
        }
        if !all_live {
            self.make_all_live(x, caught);
        }
        if set != R::ZERO {
            super::refuse_repeats(x);
        }
        let used = self.len.div_ceil(LANES);
        match &mut self.natural {
            Some(nat) => {
                let scalars = s.natural.expect("a natural actor's step has its scalars");
                natural_step(&mut self.blocks, nat, self.len, s, scalars);
            }
            None => pass(&mut self.blocks[..used], s),
        }
        self.since_retire += 1;
        if self.since_retire == RETIRE_EVERY {
            self.since_retire = 0;
            self.retire_dead();
        }
    }

    /// [`Compact::step`] when γλ = 0, touching the features of `x` alone
    /// (not for the natural actor: its u ← u + α_u·w would then be caught
    /// up at every feature read, where the live window spares it most of
    /// that): the pass's formulas with γλ = 0 give every trace outside `x`
    /// prune(0·e + 0) = 0 and leave its weights as they are (w + c·0 = w); at
    /// `x` they give prune(0·e + 1·add), which is prune(add) bit for bit
    /// whatever e was (0·e is ±0 for a finite e; ±0 + add is add, or ±0,
    /// which the pruning bound, never below the trace floor, makes +0 as it
    /// does add itself). So the last step's traces are zeroed, and every
    /// feature of `x` gets the same three traces, prune(1), prune(ψ_μ) and
    /// prune(ψ_σ), and the same three weight increments, computed once.
    #[inline(never)]
    fn step_memoryless(&mut self, x: &[u32], s: &Step<R>) {
        assert!(s.gl == R::ZERO, "a memoryless step needs γλ = 0");
        assert!(
            self.natural.is_none(),
            "the natural actor keeps its live window"
        );
        let last = self.memoryless.as_mut().expect("memoryless mode");
        let slot = &self.slot[..];
        let flat = self.blocks.as_flattened_mut().as_flattened_mut();
        zero_traces(flat, slot, last);
        let bound = prune_bound(s.theta);
        let critic = s.critic_step.map(|cv| {
            let e = prune_le(R::ONE, bound);
            (e, cv * e)
        });
        let m = prune_le(s.psi_mean, bound);
        let g = prune_le(s.psi_sigma, bound);
        let (dm, dg) = (s.actor_step * m, s.actor_step * g);
        // A repeat is refused as in the pass (the a found already 1), after
        // the loop: the agent is not used after the panic.
        let mut set = R::ZERO;
        for &i in x {
            let f = fields_at_mut(flat, slot[i as usize] as usize);
            set += f[ACTIVE * LANES];
            f[ACTIVE * LANES] = R::ONE;
            if let Some((e, dv)) = critic {
                f[E_V * LANES] = e;
                f[V * LANES] += dv;
            }
            (f[E_MU * LANES], f[E_SIGMA * LANES]) = (m, g);
            f[U_MU * LANES] += dm;
            f[U_SIGMA * LANES] += dg;
        }
        for &i in x {
            flat[slot[i as usize] as usize + ACTIVE * LANES] = R::ZERO;
        }
        if set != R::ZERO {
            super::refuse_repeats(x);
        }
        last.clear();
        last.extend_from_slice(x);
    }

    /// How many features are live (the pass covers them).
    pub(super) fn live(&self) -> usize {
        self.len
    }

    /// Every trace 0, no feature live (an episode start in the
    /// starting-state setting).
    pub(super) fn clear(&mut self) {
        if let Some(last) = &mut self.memoryless {
            let flat = self.blocks.as_flattened_mut().as_flattened_mut();
            zero_traces(flat, &self.slot, last);
            last.clear();
        }
        if let Some(nat) = &mut self.natural {
            for &i in &self.feature[..self.len] {
                nat.stamp[i as usize] = nat.now;
            }
        }
        for p in 0..self.len {
            let k = &mut self.blocks[p / LANES];
            let l = p % LANES;
            (k[E_V][l], k[E_MU][l], k[E_SIGMA][l]) = (R::ZERO, R::ZERO, R::ZERO);
        }
        self.len = 0;
    }

    /// `w` with v, u_μ and u_σ (and the natural actor's w) taken from
    /// here.
    pub(super) fn weights(&self, w: &Weights<R>) -> Weights<R> {
        let mut out = w.clone();
        for (i, &p) in self.position.iter().enumerate() {
            let (p, l) = (p as usize, p as usize % LANES);
            out.v[i] = self.blocks[p / LANES][V][l];
            (out.u_mu[i], out.u_sigma[i]) = self.u_now(i, p);
            if let Some(nat) = &self.natural {
                let wk = &nat.w[p / LANES];
                (out.w_mu[i], out.w_sigma[i]) = (wk[W_MU][l], wk[W_SIGMA][l]);
            }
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
        for (i, &p) in self.position.iter().enumerate() {
            let (k, l) = (&self.blocks[p as usize / LANES], p as usize % LANES);
            (t.e_v[i], t.e_mu[i], t.e_sigma[i]) = (k[E_V][l], k[E_MU][l], k[E_SIGMA][l]);
        }
        t
    }

    /// The features `x` made live (each moved to position len if it was
    /// not).
    #[cold]
    #[inline(never)]
    fn make_all_live(&mut self, x: &[u32], caught: &[(u32, R, R)]) {
        for &i in x {
            let (i, p) = (i as usize, self.position[i as usize] as usize);
            if p >= self.len {
                if self.natural.is_some() {
                    // Its stored u caught up to now: as the policy noted
                    // it, or computed here.
                    let u = match caught.iter().find(|c| c.0 as usize == i) {
                        Some(&(_, u_mu, u_sigma)) => (u_mu, u_sigma),
                        None => self.u_now(i, p),
                    };
                    let k = &mut self.blocks[p / LANES];
                    (k[U_MU][p % LANES], k[U_SIGMA][p % LANES]) = u;
                }
                self.swap(p, self.len);
                self.len += 1;
            }
        }
    }

    /// Live features with zero traces stop being live, from the last
    /// position down (each swapped with the last live one, which by then
    /// has a non-zero trace).
    fn retire_dead(&mut self) {
        let used = self.len.div_ceil(LANES);
        dead_masks(&self.blocks[..used], &mut self.dead[..used]);
        for b in (0..used).rev() {
            // Swaps only move positions above p, so the masks below stay
            // true; positions past the live prefix are left out.
            let live_lanes = (self.len - b * LANES).min(LANES);
            let mut dead = self.dead[b] & ((1u32 << live_lanes) - 1);
            while dead != 0 {
                let l = 31 - dead.leading_zeros() as usize;
                dead &= !(1 << l);
                let p = b * LANES + l;
                if let Some(nat) = &mut self.natural {
                    nat.stamp[self.feature[p] as usize] = nat.now;
                }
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
        (self.slot[a as usize], self.slot[b as usize]) = (slot_of(q), slot_of(p));
        let x = lane(&self.blocks, p);
        let y = lane(&self.blocks, q);
        set_lane(&mut self.blocks, p, y);
        set_lane(&mut self.blocks, q, x);
        if let Some(nat) = &mut self.natural {
            let (kp, lp, kq, lq) = (p / LANES, p % LANES, q / LANES, q % LANES);
            for f in [W_MU, W_SIGMA] {
                let (x, y) = (nat.w[kp][f][lp], nat.w[kq][f][lq]);
                (nat.w[kp][f][lp], nat.w[kq][f][lq]) = (y, x);
            }
        }
    }
}

/// For each block, bit l set where lane l's three traces are all 0.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn dead_masks<R: Real>(blocks: &[Block<R>], masks: &mut [u32]) {
    for (k, m) in blocks.iter().zip(masks.iter_mut()) {
        let (e_v, e_mu, e_sigma) = (&k[E_V], &k[E_MU], &k[E_SIGMA]);
        let mut bits = 0u32;
        for l in 0..LANES {
            let zero = (e_v[l] == R::ZERO) & (e_mu[l] == R::ZERO) & (e_sigma[l] == R::ZERO);
            bits |= u32::from(zero) << l;
        }
        *m = bits;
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
        let [a, _, e_mu, e_sigma, _, u_mu, u_sigma] = k;
        for l in 0..LANES {
            let m = prune(gl * e_mu[l] + a[l] * pm);
            let s = prune(gl * e_sigma[l] + a[l] * ps);
            e_mu[l] = m;
            e_sigma[l] = s;
            u_mu[l] += c * m;
            u_sigma[l] += c * s;
        }
    };
    match s.critic_step {
        Some(cv) => {
            for k in blocks {
                actor(k);
                let [a, e_v, _, _, v, _, _] = k;
                critic_lanes(a, e_v, v, (gl, cv, bound));
                *a = [R::ZERO; LANES];
            }
        }
        None => {
            for k in blocks {
                actor(k);
                k[ACTIVE] = [R::ZERO; LANES];
            }
        }
    }
}

/// One block of the critic, [`pass`]'s and [`pass_natural`]'s: e_v ←
/// prune(γλ·e_v + a), v ← v + (α_v δ)·e_v (`gl_cv_bound`: γλ, α_v δ, the
/// prune bound).
#[inline(always)]
fn critic_lanes<R: Real>(
    a: &[R; LANES],
    e_v: &mut [R; LANES],
    v: &mut [R; LANES],
    (gl, cv, bound): (R, R, R),
) {
    for l in 0..LANES {
        let e = prune_le(gl * e_v[l] + a[l], bound);
        e_v[l] = e;
        v[l] += cv * e;
    }
}

/// The natural actor's pass over the blocks of the `len` live positions
/// (`fisher_step`, `td_step`: α_w·ψᵀw, α_w·δ), one update counted (out of
/// line, away from the other algorithms' step).
#[inline(never)]
fn natural_step<R: Real>(
    blocks: &mut [Block<R>],
    nat: &mut Natural<R>,
    len: usize,
    s: &Step<R>,
    (fisher_step, td_step): (R, R),
) {
    let used = len.div_ceil(LANES);
    // The last block's positions past the live ones keep their u: it is
    // caught up when they are read.
    let (last, from) = (used.saturating_sub(1), len % LANES);
    let kept = (used > 0 && from > 0).then(|| {
        let k = &blocks[last];
        (k[U_MU], k[U_SIGMA])
    });
    let p = NaturalStep {
        fisher_mean: fisher_step * s.psi_mean,
        fisher_sigma: fisher_step * s.psi_sigma,
        td_step,
        alpha_u: nat.alpha_u,
    };
    pass_natural(&mut blocks[..used], &mut nat.w[..used], s, &p);
    if let Some((u_mu, u_sigma)) = kept {
        let k = &mut blocks[last];
        k[U_MU][from..].copy_from_slice(&u_mu[from..]);
        k[U_SIGMA][from..].copy_from_slice(&u_sigma[from..]);
    }
    nat.now += 1;
}

/// The natural actor's scalars of one step: α_w·ψᵀw times ψ's two
/// coefficients, α_w·δ, α_u.
struct NaturalStep<R> {
    fisher_mean: R,
    fisher_sigma: R,
    td_step: R,
    alpha_u: R,
}

/// [`pass`] for INAC and INAC-S, branch-free (a = 1 where active, else
/// 0): the critic as there; e_μ ← prune(γλ·e_μ + a·ψ_μ), w_μ ← (w_μ −
/// a·(α_w ψᵀw·ψ_μ)) + (α_w δ)·e_μ, u_μ ← u_μ + α_u·w_μ; the same for σ.
///
/// Each element gets [`crate::agent::Agent::update`]'s operations in its
/// order: an active feature's w − f·ψ, then + d·e; an inactive one's
/// `w − a·f·ψ` is w − (±0) = w (no weight is −0) while f·ψ is finite (else
/// the subtraction takes a branch), then + d·e; then u + α_u·w with the w
/// just made.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn pass_natural<R: Real>(
    blocks: &mut [Block<R>],
    w: &mut [WBlock<R>],
    s: &Step<R>,
    p: &NaturalStep<R>,
) {
    let (fm, fs) = (p.fisher_mean, p.fisher_sigma);
    if fm.is_finite() && fs.is_finite() {
        natural_blocks(blocks, w, s, p, (|a| a * fm, |a| a * fs));
    } else {
        // 0·∞ would make the inactive ones' w NaN: the subtraction only
        // where active (a diverging run's last steps), where a·f is f;
        // elsewhere w − (+0) is w for every w, as w − a·f is for a finite f.
        let only_active = |f: R| move |a: R| if a != R::ZERO { f } else { R::ZERO };
        natural_blocks(blocks, w, s, p, (only_active(fm), only_active(fs)));
    }
}

/// [`pass_natural`]'s loop, `fisher` giving the subtraction from w_μ and
/// w_σ at a position with activity a (one loop for each, so that the test
/// of which is out of the loop).
#[inline(always)]
fn natural_blocks<R: Real>(
    blocks: &mut [Block<R>],
    w: &mut [WBlock<R>],
    s: &Step<R>,
    p: &NaturalStep<R>,
    (fisher_mean, fisher_sigma): (impl Fn(R) -> R, impl Fn(R) -> R),
) {
    let bound = prune_bound(s.theta);
    let gl = s.gl;
    let cv = s.critic_step.expect("INAC and INAC-S have a critic");
    for (k, wk) in blocks.iter_mut().zip(w) {
        let [active, e_v, e_mu, e_sigma, v, u_mu, u_sigma] = k;
        let [w_mu, w_sigma] = wk;
        critic_lanes(active, e_v, v, (gl, cv, bound));
        let mean = (gl, s.psi_mean, bound);
        natural_lanes(e_mu, w_mu, u_mu, active, mean, p, &fisher_mean);
        let sigma = (gl, s.psi_sigma, bound);
        natural_lanes(e_sigma, w_sigma, u_sigma, active, sigma, p, &fisher_sigma);
        *active = [R::ZERO; LANES];
    }
}

/// One half of [`pass_natural`] over one block's lanes (`gl_psi_bound`: γλ,
/// ψ's coefficient, the prune bound): e ← prune(γλ·e + a·ψ),
/// w ← (w − `fisher`(a)) + (α_w δ)·e, u ← u + α_u·w.
#[inline(always)]
fn natural_lanes<R: Real>(
    e: &mut [R; LANES],
    w: &mut [R; LANES],
    u: &mut [R; LANES],
    active: &[R; LANES],
    (gl, psi, bound): (R, R, R),
    p: &NaturalStep<R>,
    fisher: impl Fn(R) -> R,
) {
    for l in 0..LANES {
        let a = active[l];
        let m = prune_le(gl * e[l] + a * psi, bound);
        e[l] = m;
        let wl = (w[l] - fisher(a)) + p.td_step * m;
        w[l] = wl;
        u[l] += p.alpha_u * wl;
    }
}
