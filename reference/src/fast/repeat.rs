//! `u ← u + c`, rounded, `n` times, in a few steps instead of `n`: INAC's
//! `u ← u + α_u·w` for a feature whose w stays put (its traces are 0 and
//! it is not active), caught up when the feature is next read.
//!
//! Why a run of steps can be taken at once (IEEE round to nearest, ties to
//! even): the floats of one binade [2ᵉ, 2ᵉ⁺¹) are its lowest one plus the
//! multiples of one spacing q, and their bit patterns are consecutive
//! integers (the subnormals and the lowest normal binade share the smallest
//! spacing, from 0). While the exact sum |u| ± |c| stays inside the binade,
//! `fl(u + c)` moves |u| by the multiple of q nearest to |c|: the same
//! number s of patterns at every step, except at a tie (|c|/q an odd
//! number of halves), where the even of the two neighbours is taken. After
//! one tie step the pattern is even, and from then on s is the even one of
//! the two candidates at every step. So m steps that stay inside the binade
//! add m·s to the pattern; the loop takes each step that leaves a binade
//! (or meets 0) by the float addition itself. Negative u is the mirror
//! image: rounding to nearest is symmetric.

use crate::real::Real;
use std::cmp::Ordering;

/// `u` after `n` steps of `u = u + c` (each rounded as `u + c` is), bit for
/// bit, in about two float additions per binade crossed.
pub(crate) fn add_repeated<R: Real>(u: R, c: R, n: u64) -> R {
    add_repeated_counted(u, c, n).0
}

/// [`add_repeated`], with the number of float additions it made.
fn add_repeated_counted<R: Real>(mut u: R, c: R, mut n: u64) -> (R, u64) {
    let mut additions = 0;
    while n > 0 {
        let v = u + c;
        additions += 1;
        n -= 1;
        if v.bits() == u.bits() {
            // A fixed point: every later step is this one.
            break;
        }
        u = v;
        let (moved, steps) = run_in_binade(u, c, n);
        u = moved;
        n -= steps;
    }
    (u, additions)
}

/// Up to `n` steps of `u + c` taken at once, as many as certainly keep the
/// exact sums inside u's binade (see the module docs): the value after them
/// and how many (0 where none can be taken this way).
fn run_in_binade<R: Real>(u: R, c: R, n: u64) -> (R, u64) {
    if n == 0 || !(u.is_finite() && c.is_finite()) {
        return (u, 0);
    }
    let frac = R::FRACTION_BITS;
    let sign = (-R::ZERO).bits();
    let (ub, cb) = (u.bits(), c.bits());
    let (a, ca) = (ub & !sign, cb & !sign);
    if ca == 0 {
        return (u, 0);
    }
    let grows = (ub ^ cb) & sign == 0;
    // |u|'s binade: patterns [lo, hi), spacing 2^(field − bias − frac) with
    // field = max(exponent field, 1).
    let field = a >> frac;
    let (lo, hi) = if field <= 1 {
        (0, 2 << frac)
    } else {
        (field << frac, (field + 1) << frac)
    };
    // |c| = mc·2^(c_field − bias − frac), so t = |c|/q = mc·2^(c_field − field).
    let c_field = ca >> frac;
    let mc = if c_field == 0 {
        ca
    } else {
        (ca & ((1 << frac) - 1)) | (1 << frac)
    };
    let shift = c_field.max(1) as i64 - field.max(1) as i64;
    // ⌊t⌋, and the rest of t against ½.
    let (t_floor, rest) = if shift >= 0 {
        // shift ≥ 2 puts t ≥ 2^(frac+2) beyond the binade's 2^(frac+1)
        // patterns.
        if shift >= 2 {
            return (u, 0);
        }
        (mc << shift, Ordering::Less)
    } else {
        let s = (-shift) as u32;
        if s >= 64 {
            (0, Ordering::Less)
        } else {
            let rest = mc & ((1 << s) - 1);
            (mc >> s, rest.cmp(&(1 << (s - 1))))
        }
    };
    let step = match rest {
        Ordering::Less => t_floor,
        Ordering::Greater => t_floor + 1,
        // A tie: from an odd pattern the first step differs from the next
        // ones; the caller's float addition takes it.
        Ordering::Equal if a & 1 == 1 => return (u, 0),
        Ordering::Equal => t_floor + (t_floor & 1),
    };
    if step == 0 {
        return (u, 0);
    }
    // Step j (from 0) starts at a ± j·step; its exact sum is inside the
    // binade when a + j·step + ⌊t⌋ + 1 ≤ hi (growing) or
    // a − j·step − ⌊t⌋ − 1 ≥ lo (shrinking), since t < ⌊t⌋ + 1.
    let room = if grows {
        hi.checked_sub(a + t_floor + 1)
    } else {
        (a - lo).checked_sub(t_floor + 1)
    };
    let Some(room) = room else {
        return (u, 0);
    };
    let m = (room / step + 1).min(n);
    let moved = if grows { a + m * step } else { a - m * step };
    (R::from_bits(moved | (ub & sign)), m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: n rounded additions.
    fn naive<R: Real>(mut u: R, c: R, n: u64) -> R {
        for _ in 0..n {
            u += c;
        }
        u
    }

    /// SplitMix64.
    struct Mix(u64);
    impl Mix {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// NaN, by its bits (Rust promises no NaN's payload or sign: an
    /// addition of two NaNs may give either's).
    fn is_nan<R: Real>(x: R) -> bool {
        x.bits() & !(-R::ZERO).bits() > (R::ONE / R::ZERO).bits()
    }

    fn check<R: Real>(u: R, c: R, n: u64) {
        let (want, got) = (naive(u, c, n), add_repeated(u, c, n));
        assert!(
            want.bits() == got.bits() || (is_nan(want) && is_nan(got)),
            "{} steps of {u:e} + {c:e}: {want:e} by the definition, {got:e} here",
            n
        );
    }

    /// u and c drawn to meet every case the jumps distinguish: c a small
    /// multiple of half u's spacing (ties, both parities, both signs), c
    /// at random scales below u, u at and around binade edges, 0 and the
    /// subnormals, crossings of 0, overflow to ∞, and non-finite values.
    fn cases<R: Real>(seed: u64, count: usize, max_n: u64) {
        let mut g = Mix(seed);
        let frac = R::FRACTION_BITS;
        let sign = (-R::ZERO).bits();
        let inf = (R::ONE / R::ZERO).bits();
        for i in 0..count {
            let kind = i % 8;
            // u: a random pattern, or a binade edge ± a few patterns.
            let mut ub = match kind {
                0..=2 => g.next() & (inf - 1),
                3 => (g.below(inf >> frac) << frac)
                    .wrapping_add(g.below(9))
                    .wrapping_sub(4),
                4 => g.below(1 << (frac + 2)),
                5 => inf - 1 - g.below(1 << 12),
                _ => g.next() & (inf - 1),
            } & (inf - 1);
            if kind == 7 && g.below(3) == 0 {
                // ±∞ or a NaN.
                ub = inf | g.below(2) << (frac - 1);
            }
            if g.below(2) == 0 {
                ub |= sign;
            }
            let u = R::from_bits(ub);
            // c: half-spacings of u, or u scaled down by a random power of
            // two times a random significand.
            let field = ((ub & !sign) >> frac).max(1);
            let c = match kind {
                0 | 3 | 5 => {
                    let halves = g.below(9);
                    let q_half_field = field.saturating_sub(frac as u64 + 1);
                    if q_half_field == 0 {
                        R::from_bits(halves)
                    } else {
                        R::from_u32(halves as u32) * R::from_bits(q_half_field << frac)
                    }
                }
                1 | 4 => {
                    let down = g.below(frac as u64 + 30);
                    let f = field.saturating_sub(down).max(1);
                    R::from_bits((f << frac) | g.below(1 << frac))
                }
                2 => R::from_bits(g.next() & (inf - 1)),
                6 => u * R::from_f64(-1.0 / (1.0 + g.below(200) as f64)),
                _ => [
                    R::ZERO,
                    -R::ZERO,
                    R::from_bits(inf),
                    R::from_bits(inf | 1 << (frac - 1)),
                ][g.below(4) as usize],
            };
            let c = if g.below(2) == 0 { -c } else { c };
            check(u, c, 1 + g.below(max_n));
        }
    }

    #[test]
    fn repeated_addition_is_the_definition_f32() {
        cases::<f32>(1, 40_000, 3_000);
        cases::<f32>(2, 400, 100_000);
    }

    #[test]
    fn repeated_addition_is_the_definition_f64() {
        cases::<f64>(3, 40_000, 3_000);
        cases::<f64>(4, 400, 100_000);
    }

    /// The runs are taken at once: growing from 0 by c, or from 1 by a
    /// thousandth, over 100,000 steps, costs a few additions per binade
    /// crossed (17 and 7), and shrinking through 0 and out again as many.
    #[test]
    fn repeated_addition_takes_few_steps() {
        for (u, c, binades) in [
            (0.0f32, 3.0e-5f32, 17),
            (1.0, 1.0e-3, 7),
            (1.0, -1.0e-3, 2 * 17),
            (-2.5, 0.7e-4, 4 + 16),
        ] {
            let (got, additions) = add_repeated_counted(u, c, 100_000);
            assert_eq!(got.to_bits(), naive(u, c, 100_000).to_bits());
            assert!(
                additions <= 3 * binades + 3,
                "{u} + {c}: {additions} additions for about {binades} binades"
            );
        }
    }

    /// Every u and c of a small grid around 1 and around 0, 1 to 300 steps:
    /// all ties and near-ties at the scale of u's spacing.
    #[test]
    fn repeated_addition_near_one_and_zero() {
        let one = 1.0f32.to_bits();
        for ub in (one - 40..one + 40).chain(0..40) {
            for cb in (0..40u32).chain((0..40).map(|k| 0x3380_0000 + k * 0x40_0000)) {
                for c in [f32::from_bits(cb), -f32::from_bits(cb)] {
                    for n in [1, 2, 3, 7, 64, 300] {
                        check(f32::from_bits(ub), c, n);
                        check(-f32::from_bits(ub), c, n);
                    }
                }
            }
        }
    }
}
