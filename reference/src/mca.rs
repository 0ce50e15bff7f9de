//! Monte Carlo arithmetic: [`Stochastic`], a [`Real`] whose every operation
//! is *stochastically rounded*, so the reference's own equations, run K
//! times, show how far rounding alone can move each value of a run.
//!
//! A correct implementation of the paper's algorithms written elsewhere (NumPy
//! summing pairwise, another libm's `exp`, `α·(δ·e)` instead of `(α·δ)·e`)
//! rounds differently from the reference, and learning amplifies those
//! differences: ψ's 1/σ² and δ feed every weight, so a run's values can drift
//! far from the reference's without any departure from the equations. How
//! far depends on the run. Replaying it with this type (the
//! cross-checker's envelope, `acrl-crosscheck`) measures that drift on the
//! very run being checked, with no second copy of the equations.
//!
//! ## The rounding
//! Each `+ − × ÷` and `sqrt` result is rounded to one of the two
//! representable neighbours of its exact value, the upper with probability
//! equal to its distance from the lower over the gap (stochastic rounding,
//! Verificarlo's `sr` mode; unbiased, and exact results stay exact). The
//! exact value's residual comes from error-free transformations without
//! fused multiply-add: Knuth's TwoSum for sums, Dekker's product for
//! products, the division's and the square root's remainder from that
//! product. In `f32` the operation is carried out in `f64` (exact for sums
//! and products of `f32` values, correct to 2⁻⁵³ for quotients and roots),
//! then stochastically rounded to `f32`. `exp`, `ln`, `sin` and `cos` give
//! the underlying type's result moved one unit in the last place up or
//! down with probability ½ each (different libms differ by about one ulp;
//! their error is not known exactly, so it cannot be rounded stochastically).
//! Comparisons, `abs`, `floor`, conversions and bit casts are exact, as in
//! [`Real`]'s contract.
//!
//! ## The random stream
//! One per thread ([`set_stream`]): a 64-bit salt. Each operation's draw is
//! the salt and the operation's operands, hashed (SplitMix64's mixer): a
//! pure function of the inputs, so the loops of the update keep no state
//! from one element to the next. A replay that sets the salt from its seed,
//! its replay number and the step before each step gets the same bits
//! whatever thread runs it.

use std::cell::Cell;
use std::fmt;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::real::Real;

thread_local! {
    static STATE: Cell<u64> = const { Cell::new(0x9e37_79b9_7f4a_7c15) };
    static MODE: Cell<Rounding> = const { Cell::new(Rounding::Stochastic) };
}

/// How [`Stochastic`]'s operations round on this thread ([`set_rounding`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Rounding {
    /// Stochastic rounding (the module docs): unbiased, errors accumulate
    /// like a random walk.
    #[default]
    Stochastic,
    /// Every inexact result rounded up (toward +∞), and `exp`, `ln`,
    /// `sin`, `cos` one ulp up: the largest drift a *systematic* rounding
    /// difference can build, which grows linearly with the number of
    /// operations where stochastic rounding's grows with its square root.
    Upward,
    /// Every inexact result rounded down (toward −∞); likewise.
    Downward,
}

/// Sets how this thread's [`Stochastic`] operations round.
pub fn set_rounding(mode: Rounding) {
    MODE.with(|m| m.set(mode));
}

/// Whether a result `s` whose exact value is `s + e` moves to its neighbour
/// on `e`'s side, `gap` away, under this thread's [`Rounding`].
#[inline(always)]
fn take_neighbour(e: f64, gap: f64, bits: u64) -> bool {
    match MODE.with(Cell::get) {
        Rounding::Stochastic => unit(bits) * gap < e.abs(),
        Rounding::Upward => e > 0.0,
        Rounding::Downward => e < 0.0,
    }
}

/// Sets this thread's salt to `state` (any value; [`mix`] spreads a counter).
pub fn set_stream(state: u64) {
    STATE.with(|s| s.set(state));
}

/// SplitMix64's output function: `z` mixed into 64 well-spread bits.
#[inline(always)]
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// 64 random bits for the rounding of an operation on `a` and `b`: the
/// stream's state (fixed during an operation) hashed with the operands, so
/// each operation's draw is a pure function of its inputs and the stream,
/// with no state carried from one operation to the next (which would
/// serialise every loop of the update).
#[inline(always)]
fn draw(a: u64, b: u64) -> u64 {
    let salt = STATE.with(Cell::get);
    mix(salt ^ a ^ b.rotate_left(29).wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// A uniform variate in [0, 1) from the top 52 of `bits` (bit operations
/// only, so that loops of operations vectorise).
#[inline(always)]
fn unit(bits: u64) -> f64 {
    f64::from_bits(0x3ff0_0000_0000_0000 | (bits >> 12)) - 1.0
}

/// Knuth's TwoSum: `a + b = s + e` exactly, `s` the rounded sum.
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Veltkamp's split of `a` into two halves of 26 bits.
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// Dekker's product: `a · b = p + e` exactly (away from overflow and
/// underflow, where `e` is meaningless and the rounding below keeps `p`),
/// `p` the rounded product.
#[inline(always)]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// `s`, the nearest double to a value `s + e` (|e| ≤ half an ulp of `s`),
/// stochastically rounded: moved to its neighbour on `e`'s side with
/// probability |e| / gap, drawn from `bits`. Written without branches (the
/// neighbour is the bit pattern one up or down) so loops vectorise: when
/// `e` is 0 or NaN, or `s` is not finite, the comparison fails and `s` stays.
#[inline(always)]
fn round_f64(s: f64, e: f64, bits: u64) -> f64 {
    let away = (e > 0.0) == (s > 0.0);
    let sb = s.to_bits();
    let n = f64::from_bits(if away {
        sb.wrapping_add(1)
    } else {
        sb.wrapping_sub(1)
    });
    if take_neighbour(e, (n - s).abs(), bits) && s.is_finite() {
        n
    } else {
        s
    }
}

/// The exact `f64` value `v` stochastically rounded to `f32`, drawn from
/// `bits` (as [`round_f64`]).
#[inline(always)]
fn round_f32(v: f64, bits: u64) -> f32 {
    let s = v as f32;
    let e = v - s as f64; // exact: v has at most 53 bits, s is its nearest f32
    let away = (e > 0.0) == (s > 0.0);
    let sb = s.to_bits();
    let n = f32::from_bits(if away {
        sb.wrapping_add(1)
    } else {
        sb.wrapping_sub(1)
    });
    if take_neighbour(e, (n as f64 - s as f64).abs(), bits) && s.is_finite() {
        n
    } else {
        s
    }
}

/// One unit in the last place up or down, with probability ¼ each, or
/// unchanged (probability ½): another libm's result. `bits` are `x`'s.
#[inline]
fn ulp_jitter<F: Copy>(x: F, bits: u64, up: impl Fn(F) -> F, down: impl Fn(F) -> F) -> F {
    match MODE.with(Cell::get) {
        Rounding::Upward => up(x),
        Rounding::Downward => down(x),
        Rounding::Stochastic => match draw(bits, 0x6a09_e667_f3bc_c909) >> 62 {
            0 => up(x),
            1 => down(x),
            _ => x,
        },
    }
}

/// The arithmetic [`Stochastic`] needs of the type it wraps: the exact
/// residuals and the rounding, per type.
pub trait Base: Real {
    /// `a + b`, stochastically rounded.
    fn sr_add(a: Self, b: Self) -> Self;
    /// `a · b`, stochastically rounded.
    fn sr_mul(a: Self, b: Self) -> Self;
    /// `a / b`, stochastically rounded.
    fn sr_div(a: Self, b: Self) -> Self;
    /// `√a`, stochastically rounded.
    fn sr_sqrt(a: Self) -> Self;
    /// One ulp up or down with probability ½ each.
    fn jitter(self) -> Self;
}

impl Base for f64 {
    #[inline(always)]
    fn sr_add(a: f64, b: f64) -> f64 {
        let (s, e) = two_sum(a, b);
        round_f64(s, e, draw(a.to_bits(), b.to_bits()))
    }
    #[inline(always)]
    fn sr_mul(a: f64, b: f64) -> f64 {
        let (p, e) = two_product(a, b);
        round_f64(p, e, draw(a.to_bits(), !b.to_bits()))
    }
    #[inline]
    fn sr_div(a: f64, b: f64) -> f64 {
        let q = a / b;
        if !q.is_finite() || q == 0.0 {
            return q;
        }
        // a − q·b exactly: (a − p) is exact for p this close to a.
        let (p, pe) = two_product(q, b);
        let r = (a - p) - pe;
        round_f64(q, r / b, draw(a.to_bits(), b.to_bits().rotate_left(7)))
    }
    #[inline]
    fn sr_sqrt(a: f64) -> f64 {
        let s = a.sqrt();
        if !s.is_finite() || s == 0.0 {
            return s;
        }
        let (p, pe) = two_product(s, s);
        let r = (a - p) - pe;
        round_f64(s, r / (2.0 * s), draw(a.to_bits(), 0x5bd1_e995))
    }
    #[inline]
    fn jitter(self) -> f64 {
        if self == 0.0 || !self.is_finite() {
            return self;
        }
        ulp_jitter(self, self.to_bits(), f64::next_up, f64::next_down)
    }
}

impl Base for f32 {
    #[inline(always)]
    fn sr_add(a: f32, b: f32) -> f32 {
        round_f32(
            a as f64 + b as f64,
            draw(a.to_bits().into(), b.to_bits().into()),
        )
    }
    #[inline(always)]
    fn sr_mul(a: f32, b: f32) -> f32 {
        round_f32(
            a as f64 * b as f64,
            draw(a.to_bits().into(), (!b.to_bits()).into()),
        )
    }
    #[inline]
    fn sr_div(a: f32, b: f32) -> f32 {
        round_f32(
            a as f64 / b as f64,
            draw(a.to_bits().into(), b.to_bits().rotate_left(7).into()),
        )
    }
    #[inline]
    fn sr_sqrt(a: f32) -> f32 {
        round_f32((a as f64).sqrt(), draw(a.to_bits().into(), 0x5bd1_e995))
    }
    #[inline]
    fn jitter(self) -> f32 {
        if self == 0.0 || !self.is_finite() {
            return self;
        }
        ulp_jitter(self, self.to_bits().into(), f32::next_up, f32::next_down)
    }
}

/// A number of type `F` whose every operation is stochastically rounded
/// (the module docs). Its bits are `F`'s: [`Real::to_f64`] and
/// [`Real::bits`] read the value as it is.
#[derive(Clone, Copy, Default, PartialEq, PartialOrd)]
#[repr(transparent)]
pub struct Stochastic<F>(pub F);

impl<F: fmt::Debug> fmt::Debug for Stochastic<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<F: fmt::Display> fmt::Display for Stochastic<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<F: fmt::LowerExp> fmt::LowerExp for Stochastic<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<F: Base> Add for Stochastic<F> {
    type Output = Self;
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Self(F::sr_add(self.0, b.0))
    }
}

impl<F: Base> Sub for Stochastic<F> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Self(F::sr_add(self.0, -b.0))
    }
}

impl<F: Base> Mul for Stochastic<F> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Self(F::sr_mul(self.0, b.0))
    }
}

impl<F: Base> Div for Stochastic<F> {
    type Output = Self;
    #[inline]
    fn div(self, b: Self) -> Self {
        Self(F::sr_div(self.0, b.0))
    }
}

impl<F: Base> Neg for Stochastic<F> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self(-self.0)
    }
}

impl<F: Base> AddAssign for Stochastic<F> {
    #[inline(always)]
    fn add_assign(&mut self, b: Self) {
        *self = *self + b;
    }
}

impl<F: Base> SubAssign for Stochastic<F> {
    #[inline(always)]
    fn sub_assign(&mut self, b: Self) {
        *self = *self - b;
    }
}

impl<F: Base> MulAssign for Stochastic<F> {
    #[inline(always)]
    fn mul_assign(&mut self, b: Self) {
        *self = *self * b;
    }
}

impl<F: Base> Real for Stochastic<F> {
    const ZERO: Self = Self(F::ZERO);
    const ONE: Self = Self(F::ONE);
    const EXP_GUARD: Self = Self(F::EXP_GUARD);
    const NAME: &'static str = F::NAME;
    const TRACE_FLOOR: Self = Self(F::TRACE_FLOOR);
    const BELOW_TRACE_FLOOR: Self = Self(F::BELOW_TRACE_FLOOR);
    const FRACTION_BITS: u32 = F::FRACTION_BITS;

    #[inline]
    fn from_f64(x: f64) -> Self {
        Self(F::from_f64(x))
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self.0.to_f64()
    }
    #[inline]
    fn from_u32(x: u32) -> Self {
        Self(F::from_u32(x))
    }
    #[inline]
    fn unit_open(bits: u32) -> Self {
        Self(F::unit_open(bits))
    }
    #[inline]
    fn exp(self) -> Self {
        Self(self.0.exp().jitter())
    }
    #[inline]
    fn ln(self) -> Self {
        Self(self.0.ln().jitter())
    }
    #[inline]
    fn sin(self) -> Self {
        Self(self.0.sin().jitter())
    }
    #[inline]
    fn cos(self) -> Self {
        Self(self.0.cos().jitter())
    }
    #[inline]
    fn sqrt(self) -> Self {
        Self(F::sr_sqrt(self.0))
    }
    #[inline]
    fn floor(self) -> Self {
        Self(self.0.floor())
    }
    #[inline]
    fn abs(self) -> Self {
        Self(self.0.abs())
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    #[inline]
    fn bits(self) -> u64 {
        self.0.bits()
    }
    #[inline]
    fn from_bits(bits: u64) -> Self {
        Self(F::from_bits(bits))
    }
    #[inline]
    fn trunc_to_i64(self) -> i64 {
        self.0.trunc_to_i64()
    }
    #[inline]
    fn trunc_to_i32(self) -> i32 {
        self.0.trunc_to_i32()
    }
    #[inline]
    fn trunc_small(self) -> i64 {
        self.0.trunc_small()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact value of a + b as a (hi, lo) pair, for checking roundings.
    fn exact_sum(a: f64, b: f64) -> (f64, f64) {
        two_sum(a, b)
    }

    #[test]
    fn error_free_transformations_are_exact() {
        // 1 + 2^-60 is not a double; TwoSum keeps the 2^-60.
        let (s, e) = two_sum(1.0, 2f64.powi(-60));
        assert_eq!((s, e), (1.0, 2f64.powi(-60)));
        // (1 + 2^-30)^2 = 1 + 2^-29 + 2^-60: the product loses 2^-60.
        let a = 1.0 + 2f64.powi(-30);
        let (p, e) = two_product(a, a);
        assert_eq!((p, e), (1.0 + 2f64.powi(-29), 2f64.powi(-60)));
    }

    #[test]
    fn exact_results_stay_exact() {
        set_stream(1);
        for (a, b) in [(1.0, 2.0), (0.5, 0.25), (3.0, -3.0), (1e10, 1.0)] {
            let (x, y) = (Stochastic(a), Stochastic(b));
            assert_eq!((x + y).0, a + b);
            assert_eq!((x * y).0, a * b);
        }
        assert_eq!((Stochastic(1.0f64) / Stochastic(4.0)).0, 0.25);
        assert_eq!(Stochastic(9.0f64).sqrt().0, 3.0);
        assert_eq!((Stochastic(1.5f32) * Stochastic(2.0)).0, 3.0);
    }

    /// Stochastic rounding is unbiased: 1 + 2^-60 rounds up to 1 + 2^-52
    /// with probability 2^-8 (= 2^-60 / 2^-52), so the mean of many
    /// roundings is the exact value, where round-to-nearest always gives 1.
    #[test]
    fn rounding_up_happens_with_the_residual_s_probability() {
        let n = 1 << 16;
        let ups = (0..n)
            .filter(|&i| {
                set_stream(mix(i));
                (Stochastic(1.0f64) + Stochastic(2f64.powi(-60))).0 > 1.0
            })
            .count();
        let expected = n as f64 / 256.0; // 256
        let sd = (expected * (1.0 - 1.0 / 256.0)).sqrt(); // 16
        assert!(
            (ups as f64 - expected).abs() < 5.0 * sd,
            "{ups} ups in {n}, expected {expected} ± {sd}"
        );
        let (s, e) = exact_sum(1.0, 2f64.powi(-60));
        assert!(e > 0.0 && s == 1.0);
    }

    /// Each result is one of the two neighbours of the exact value, for
    /// every operation and both types.
    #[test]
    fn results_are_neighbours_of_the_exact_value() {
        let (a, b) = (0.1f64, 0.7f64);
        for i in 0..1000 {
            set_stream(mix(i));
            for (got, nearest) in [
                ((Stochastic(a) + Stochastic(b)).0, a + b),
                ((Stochastic(a) * Stochastic(b)).0, a * b),
                ((Stochastic(a) / Stochastic(b)).0, a / b),
                (Stochastic(b).sqrt().0, b.sqrt()),
                (Stochastic(b).exp().0, b.exp()),
            ] {
                assert!(
                    got == nearest || got == nearest.next_up() || got == nearest.next_down(),
                    "{got:e} vs {nearest:e}"
                );
            }
            let (c, d) = (0.1f32, 0.7f32);
            for (got, nearest) in [
                ((Stochastic(c) + Stochastic(d)).0, c + d),
                ((Stochastic(c) * Stochastic(d)).0, c * d),
                ((Stochastic(c) / Stochastic(d)).0, c / d),
            ] {
                assert!(
                    got == nearest || got == nearest.next_up() || got == nearest.next_down(),
                    "{got:e} vs {nearest:e}"
                );
            }
        }
    }

    #[test]
    fn the_stream_is_reproducible() {
        let run = |seed| {
            set_stream(seed);
            (0..100)
                .map(|i| {
                    (Stochastic(0.1f64) * Stochastic(i as f64 + 0.3))
                        .0
                        .to_bits()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    /// For A, AC and AC-S the fast agent performs the reference's
    /// per-element operations in the same order, and each draw depends only
    /// on an operation's operands and the salt, so under stochastic rounding
    /// the two agents still give the same bits (the cross-checker's envelope
    /// runs the fast one for them). INAC's is not the same process: its
    /// catch-up of u outside the live features (`fast/repeat.rs`) takes
    /// repeated round-to-nearest additions a binade at a time, which
    /// stochastic rounding does not repeat, so the envelope runs the
    /// reference agent for INAC and INAC-S.
    #[test]
    fn the_fast_agent_rounds_as_the_reference_does_without_a_natural_actor() {
        use crate::agent::{Agent, AgentConfig, Transition};
        use crate::algorithm::{Algorithm, Setting};
        use crate::fast::FastAgent;
        type S = Stochastic<f64>;
        let n = 64;
        for alg in [Algorithm::A, Algorithm::AC, Algorithm::ACS] {
            let cfg = AgentConfig::<S>::new(
                alg,
                Setting::StartingState,
                n,
                Stochastic(0.9),
                Stochastic(0.1 / 5.0),
                Stochastic(0.01 / 5.0),
                Stochastic(0.0),
            );
            let mut slow = Agent::new(cfg).unwrap();
            let mut fast = FastAgent::new(cfg).unwrap();
            for t in 0..400u32 {
                let x: Vec<u32> = (0..5).map(|k| (t * 7 + k * 13) % n as u32).collect();
                let x_next: Vec<u32> = (0..5).map(|k| (t * 7 + 3 + k * 13) % n as u32).collect();
                let a = Stochastic((f64::from(t) * 0.37).sin());
                let step = Transition {
                    x: &x,
                    a,
                    r: Stochastic(-1.0),
                    x_next: (t % 50 != 49).then_some(x_next.as_slice()),
                };
                if t % 50 == 0 {
                    slow.begin_episode();
                    fast.begin_episode();
                }
                set_stream(mix(u64::from(t)));
                let a = slow.update(&step);
                set_stream(mix(u64::from(t)));
                let b = fast.update(&step);
                assert_eq!(a.delta.bits(), b.delta.bits(), "{alg:?} t {t}");
                assert_eq!(
                    slow.weights().fingerprint(),
                    fast.weights().fingerprint(),
                    "{alg:?} t {t}"
                );
            }
        }
    }

    /// Directed rounding takes the upper (lower) neighbour of every inexact
    /// result and keeps exact ones.
    #[test]
    fn directed_rounding_rounds_every_inexact_result_one_way() {
        let third = |mode| {
            set_rounding(mode);
            let q = (Stochastic(1.0f64) / Stochastic(3.0)).0;
            let exact = (Stochastic(1.0f64) + Stochastic(2.0)).0;
            set_rounding(Rounding::Stochastic);
            (q, exact)
        };
        let nearest = 1.0f64 / 3.0; // below 1/3
        assert_eq!(third(Rounding::Upward), (nearest.next_up(), 3.0));
        assert_eq!(third(Rounding::Downward), (nearest, 3.0));
        set_rounding(Rounding::Upward);
        let sum = (0..1000)
            .fold(Stochastic(0.0f64), |s, _| s + Stochastic(0.1))
            .0;
        set_rounding(Rounding::Downward);
        let low = (0..1000)
            .fold(Stochastic(0.0f64), |s, _| s + Stochastic(0.1))
            .0;
        set_rounding(Rounding::Stochastic);
        let near = (0..1000).fold(0.0f64, |s, _| s + 0.1);
        assert!(low < near && near < sum, "{low} {near} {sum}");
    }
}
