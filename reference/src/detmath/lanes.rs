//! [`super::ln`], [`super::cos`] and [`super::sin_cos`] of [`LANES`] values
//! at once, bit for bit: each lane gets the scalar function's `f32`
//! operations in the scalar function's order, its branches turned into
//! selects between values computed both ways, so that a caller compiled for
//! AVX2 runs the eight lanes in one register (the action draws' Box–Muller
//! step, `rng::gaussian_block`, is the user).
//!
//! Why the bits cannot change: every lane computes the same IEEE-754
//! binary32 operations on the same operands as the scalar code (a vector
//! add, multiply, divide, square root or `floor` rounds each lane exactly as
//! the scalar instruction does; Rust never fuses `a*b + c`). A select only
//! picks which of two already-rounded values a lane keeps, and the
//! conditions are the scalar code's comparisons. The one place the scalar
//! code chooses between two *different* computations of the same value (in
//! the reduction by π/2: its shortcut below `SHORTCUT_MAX`, else its short
//! chain when kl = 0), each becomes one choice for all lanes: the shortcut
//! when every lane is below the bound, else the short chain when every lane
//! has kl = 0, else the full one. The full chain gives the short chain's
//! bits wherever kl = 0 (`exhaustive_reduction_chains` checks every such
//! input), and the chain gives the shortcut's sin and cos below the bound
//! (`exhaustive_reduction_shortcut`).
//!
//! The tests compare every lane with the scalar function over dense sweeps
//! of all bit patterns, the special values, and lanes mixing short and long
//! reductions; `rng`'s tests compare the draws over every input Box–Muller
//! can see.

use super::{
    ABS_MASK, FOUR, FRAC_2_PI, HALF, HALF_EXP_BITS, INF, INF_BITS, K_HIGH_MASK, KERNEL_MAX, LN_P0,
    LN_P1, LN_P2, LN_P3, LN2_HI, LN2_LO, MANT_MASK, MIN_NORMAL_BITS, NAN, NEG_INF, ONE_EXP_BITS,
    PIO2_1, PIO2_HI, PIO2_LO, QUARTER, SHORTCUT_MAX, SIGN_MASK, SQRT2_MANT, TWO_P25, cos_kernel,
    reduce_chain_full, reduce_chain_kh, reduce_shortcut, sin_kernel, two_sum,
};

/// The number of lanes.
pub const LANES: usize = 8;

/// Eight `f32`s, one per lane.
pub type Lanes = [f32; LANES];

/// `x.map(detmath::ln)`, bit for bit.
///
/// Written as one loop per stage over the lanes, each a few operations of
/// the same kind (the shape the compiler's vectoriser takes: one loop
/// holding all of `ln` stays scalar).
#[inline(always)]
pub fn ln(x: Lanes) -> Lanes {
    let ix0 = x.map(f32::to_bits);
    // Subnormal: scaled by 2²⁵ exactly, 25 taken off the exponent.
    let mut ix = [0u32; LANES];
    let mut e = [0i32; LANES];
    for l in 0..LANES {
        let subnormal = ix0[l] < MIN_NORMAL_BITS;
        ix[l] = pick(subnormal, x[l] * TWO_P25, x[l]).to_bits();
        e[l] = if subnormal { -25 } else { 0 };
    }
    // m > √2: m/2 and one more power of two.
    let mut m = [0.0f32; LANES];
    for l in 0..LANES {
        let mant = ix[l] & MANT_MASK;
        let above = mant > SQRT2_MANT;
        e[l] += (((ix[l] >> 23) as i32) - 127) + i32::from(above);
        m[l] = f32::from_bits(mant | pick_u32(above, HALF_EXP_BITS, ONE_EXP_BITS));
    }
    let mut f = [0.0f32; LANES];
    let mut s = [0.0f32; LANES];
    for l in 0..LANES {
        f[l] = m[l] - 1.0;
        s[l] = f[l] / (2.0 + f[l]);
    }
    let mut y = [0.0f32; LANES];
    for l in 0..LANES {
        let z = s[l] * s[l];
        let rz = z * (LN_P0 + (z * (LN_P1 + (z * (LN_P2 + (z * LN_P3))))));
        let hfsq = (HALF * f[l]) * f[l];
        let dk = e[l] as f32;
        let tail = (s[l] * (hfsq + rz)) + (dk * LN2_LO);
        let low = (hfsq - tail) - f[l];
        y[l] = (dk * LN2_HI) - low;
    }
    // The scalar code's early returns, in its order: ±0 → −∞, then
    // patterns above +∞'s (NaNs, negatives) → NaN, then +∞ → +∞.
    for l in 0..LANES {
        let b = ix0[l];
        let zero = b & ABS_MASK == 0;
        let special = pick(zero, NEG_INF, pick(b == INF_BITS, INF, NAN));
        y[l] = pick(zero | (b >= INF_BITS), special, y[l]);
    }
    y
}

/// `x.map(detmath::cos)`, bit for bit: [`sin_cos`]'s cosines (the sines
/// it would compute are dead code the compiler drops).
#[inline(always)]
pub fn cos(x: Lanes) -> Lanes {
    sin_cos(x).1
}

/// `x.map(detmath::sin_cos)`, as (the sines, the cosines), bit for bit.
#[inline(always)]
pub fn sin_cos(x: Lanes) -> (Lanes, Lanes) {
    let (r, rlo, q) = reduce(x.map(|x| f32::from_bits(x.to_bits() & ABS_MASK)));
    let (mut sin, mut cos) = ([0.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        let (s, c) = (sin_kernel(r[l], rlo[l]), cos_kernel(r[l], rlo[l]));
        // As in `sin_cos`, by k mod 4.
        let sin_a = select4(q[l], s, c, -s, -c);
        let cos_a = select4(q[l], c, -s, -c, s);
        let sign = x[l].to_bits() & SIGN_MASK;
        let special = x[l].to_bits() & ABS_MASK >= INF_BITS;
        sin[l] = pick(special, NAN, f32::from_bits(sin_a.to_bits() ^ sign));
        cos[l] = pick(special, NAN, cos_a);
    }
    (sin, cos)
}

/// `if c { a } else { b }` through the bits: an all-ones or all-zeros
/// mask, the form the vectoriser takes (an `if` on floats it may leave
/// scalar).
#[inline(always)]
fn pick(c: bool, a: f32, b: f32) -> f32 {
    let mask = 0u32.wrapping_sub(u32::from(c));
    f32::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

/// `if c { a } else { b }` on u32, as [`pick`].
#[inline(always)]
fn pick_u32(c: bool, a: u32, b: u32) -> u32 {
    let mask = 0u32.wrapping_sub(u32::from(c));
    (a & mask) | (b & !mask)
}

/// `[v0, v1, v2, v3][q]` for q in 0..4, by [`pick`].
#[inline(always)]
fn select4(q: i32, v0: f32, v1: f32, v2: f32, v3: f32) -> f32 {
    let low = pick(q == 0, v0, v1);
    let high = pick(q == 2, v2, v3);
    pick(q < 2, low, high)
}

/// `detmath::reduce_pio2` of each lane (a ≥ 0): (r, rlo, q).
///
/// Its shortcut when every lane is below `SHORTCUT_MAX` (always, for the
/// Box–Muller cosine's 2πu), else the chain in every lane: where a lane
/// below the bound then takes the chain, its sin and cos are the
/// shortcut's bits (`exhaustive_reduction_shortcut`).
#[inline(always)]
fn reduce(a: Lanes) -> (Lanes, Lanes, [i32; LANES]) {
    if a.iter().all(|&x| x < SHORTCUT_MAX) {
        let (mut r, mut rlo, mut q) = ([0.0; LANES], [0.0; LANES], [0; LANES]);
        for l in 0..LANES {
            (r[l], rlo[l], q[l]) = reduce_shortcut(a[l]);
        }
        return (r, rlo, q);
    }
    reduce_chain(a)
}

/// `detmath::reduce_pio2_chain` of each lane (a ≥ 0): (r, rlo, q).
#[inline(always)]
fn reduce_chain(a: Lanes) -> (Lanes, Lanes, [i32; LANES]) {
    let (mut h, mut kh, mut kl, mut q) = ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0; LANES]);
    // `f32::floor` here, not `detmath::floor`: in an AVX2 caller it is one
    // `vroundps` for all lanes.
    for l in 0..LANES {
        let kf = ((a[l] * FRAC_2_PI) + HALF).floor();
        let qf = kf - (FOUR * (kf * QUARTER).floor());
        q[l] = qf as i32;
        kh[l] = f32::from_bits(kf.to_bits() & K_HIGH_MASK);
        kl[l] = kf - kh[l];
        h[l] = a[l] - (kh[l] * PIO2_1);
    }
    let mut lo = [0.0; LANES];
    // One chain for all lanes: the short one is the full one's bits where
    // kl = 0, so it may serve only when every lane has kl = 0.
    if kl.iter().all(|&k| k == 0.0) {
        for l in 0..LANES {
            (h[l], lo[l]) = reduce_chain_kh(h[l], kh[l]);
        }
    } else {
        for l in 0..LANES {
            (h[l], lo[l]) = reduce_chain_full(h[l], kh[l], kl[l]);
        }
    }
    let (mut r, mut rlo) = ([0.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        let mut rl = h[l] + lo[l];
        let mut rlol = lo[l] - (rl - h[l]);
        let mut ql = q[l];
        for _step in 0..2 {
            let (s_up, e_up) = two_sum(rl, -PIO2_HI);
            let (s_down, e_down) = two_sum(rl, PIO2_HI);
            let (up, down) = (rl > KERNEL_MAX, rl < -KERNEL_MAX);
            let rlo_up = (rlol + e_up) - PIO2_LO;
            let rlo_down = (rlol + e_down) + PIO2_LO;
            rl = pick(up, s_up, pick(down, s_down, rl));
            rlol = pick(up, rlo_up, pick(down, rlo_down, rlol));
            // up and down exclude each other (r > 0.8, r < −0.8).
            ql += i32::from(up) - i32::from(down);
        }
        let (high, low) = (rl > KERNEL_MAX, rl < -KERNEL_MAX);
        rl = pick(high, KERNEL_MAX, pick(low, -KERNEL_MAX, rl));
        rlol = pick(high | low, 0.0, rlol);
        (r[l], rlo[l], q[l]) = (rl, rlol, ql & 3);
    }
    (r, rlo, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks each lane of `lanes(x)` against `scalar` on every lane of
    /// `x`, by bits.
    fn check(name: &str, lanes: fn(Lanes) -> Lanes, scalar: fn(f32) -> f32, x: Lanes) {
        let got = lanes(x);
        for l in 0..LANES {
            assert_eq!(
                got[l].to_bits(),
                scalar(x[l]).to_bits(),
                "{name}(0x{:08x}) in lane {l} of {x:?}",
                x[l].to_bits()
            );
        }
    }

    fn sin_lanes(x: Lanes) -> Lanes {
        sin_cos(x).0
    }
    fn cos_of_sin_cos(x: Lanes) -> Lanes {
        sin_cos(x).1
    }

    /// A lane function, its name and its scalar twin.
    type Case = (&'static str, fn(Lanes) -> Lanes, fn(f32) -> f32);

    const CASES: [Case; 4] = [
        ("ln", ln, super::super::ln),
        ("cos", cos, super::super::cos),
        ("sin_cos.0", sin_lanes, super::super::sin),
        ("sin_cos.1", cos_of_sin_cos, super::super::cos),
    ];

    /// Every 509th bit pattern (both signs, NaNs, infinities and
    /// subnormals included), eight consecutive ones per call: lanes
    /// whose reductions take the short chain and the long one meet in
    /// the same call above 102,943.
    #[test]
    fn every_lane_is_the_scalar_function_over_all_bit_patterns() {
        for (name, lanes, scalar) in CASES {
            let mut b: u64 = 0;
            while b < 1 << 32 {
                let x: Lanes = std::array::from_fn(|l| {
                    f32::from_bits((b as u32).wrapping_add(509 * l as u32))
                });
                check(name, lanes, scalar, x);
                b += 509 * LANES as u64;
            }
        }
    }

    /// The inputs where the branches turn: special values, the
    /// reduction's corrections and clamp (large arguments), the π/2
    /// multiples' neighbours, ln's √2 mantissa and the subnormal edge;
    /// each alone among zeros and among large arguments, in every lane.
    #[test]
    fn every_lane_is_the_scalar_function_at_the_branches() {
        let mut special = vec![
            0.0f32,
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7f80_0001),
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            f32::from_bits(MIN_NORMAL_BITS - 1),
            f32::from_bits(ONE_EXP_BITS | SQRT2_MANT),
            f32::from_bits(ONE_EXP_BITS | (SQRT2_MANT + 1)),
            1.0,
            f32::MAX,
            102_943.0,
            2.6e7,
            3.0e7,
            1.0e30,
            52_516.434,
        ];
        for k in 1..200 {
            let m = k as f32 * std::f32::consts::FRAC_PI_2;
            special.extend([m, m.next_up(), m.next_down(), -m]);
        }
        for &v in &special {
            for l in 0..LANES {
                for fill in [0.0f32, 5.0e6] {
                    let mut x = [fill; LANES];
                    x[l] = v;
                    for (name, lanes, scalar) in CASES {
                        check(name, lanes, scalar, x);
                    }
                }
            }
        }
    }
}
