// Method after FreeBSD msun e_expf.c, e_logf.c, k_sinf.c and k_cosf.c (Cody–Waite
// range reduction, atanh series for ln); code and Remez-fitted coefficients are this
// crate's own (fitting script at the end of this file).

//! Deterministic `f32` elementary functions: [`exp`], [`ln`], [`sin`], [`cos`].
//!
//! Methods: Cody–Waite additive range reduction (W. J. Cody & W. Waite,
//! *Software Manual for the Elementary Functions*, 1980) in the arrangement of
//! FreeBSD msun `e_expf.c`, `e_logf.c`, `k_sinf.c`/`k_cosf.c` (ln via the
//! `s = f/(2+f)` atanh series; sin/cos via a reduction by π/2 carried as a
//! double-`f32` remainder); every polynomial coefficient was fitted here by a
//! weighted Remez exchange in 160-bit arithmetic (mpmath), rounding the
//! coefficients to `f32` one at a time from the lowest order up and refitting
//! the higher ones after each rounding (script at the end of this file).
//!
//! # Why this module exists
//!
//! The same four functions are transliterated line for line into WGSL, where
//! they must produce the same bits as here. Therefore the code uses only
//! `+ − × ÷` on `f32`, `f32::floor`, `to_bits`/`from_bits`, integer
//! arithmetic, comparisons and `if`, and `f32 ↔ i32` casts of small in-range
//! values; no `mul_add`, no `f64`, no library transcendental, no table.
//! One CPU-only exception has no twin: the reduction by π/2 of arguments
//! below 64 in `f64` (`reduce_shortcut`), which the tests check, at every
//! such float, gives the twin's chain's sin and cos bit for bit.
//! Every expression is written in the order it must be evaluated (explicit
//! parentheses in every Horner scheme). IEEE-754 binary32 round-to-nearest-even
//! with gradual underflow (no flush-to-zero) and **no contraction of `a*b + c`
//! into a fused multiply–add** is assumed on both sides.
//!
//! # Measured accuracy
//!
//! Error is measured in ULP as the distance, in the ordered integer
//! representation of the bit patterns, between the result and the correctly
//! rounded value (`(x as f64).f() as f32`); on the subnormal grid this counts
//! subnormal steps. "Dense" numbers are printed by `cargo test detmath --
//! --nocapture` (tests `exp_precision`, `ln_precision`, `sin_precision`,
//! `cos_precision`); "exhaustive" numbers by the ignored tests
//! `exhaustive_exp`, `exhaustive_ln`, `exhaustive_sin_cos`, run in release mode
//! (`cargo test --release detmath::tests::exhaustive -- --ignored --nocapture`).
//!
//! | function | domain | dense test: max error, inputs | exhaustive: max error, inputs | not correctly rounded (exhaustive) |
//! |---|---|---|---|---|
//! | `exp` | [−103.97208, 88.72283] (every finite non-zero result) | 1 ULP, 2 893 955 | 1 ULP, 2 239 849 421 | 0.19 % |
//! | `ln`  | all positive finite `f32`, subnormals included | 1 ULP, 2 796 694 | 1 ULP, 2 139 095 039 | 0.63 % |
//! | `sin` | [−1e5, 1e5] | 1 ULP, 9 970 008 | 1 ULP, 2 407 964 674 | 0.39 % |
//! | `cos` | [−1e5, 1e5] | 1 ULP, 9 970 008 | 1 ULP, 2 407 964 674 | 0.40 % |
//! | `sin`, `cos` | 1e5 < \|x\| ≤ 2²⁴·π/2 ≈ 2.6e7 | 1 ULP, 239 995 | 1 ULP, 134 971 316 | 2.9 % |
//!
//! The dense inputs (every 997th bit pattern of the domain, denser sweeps
//! of the subnormal-result range of `exp`, of [0.99, 1.01] and the
//! subnormals for `ln`, of [−4π, 4π] for `sin`/`cos`, the neighbourhoods of
//! the reduction boundaries, the five floats nearest each k·π/2 for
//! k ≤ 63662, and 300 000 LCG points) include the hardest case of the
//! reduction by π/2 in [−1e5, 1e5]: x = 52516.434, 1.6e-8 from 33433·π/2.
//! The dense tests take about 1 s (debug build, opt-level 1); the three
//! exhaustive ones about 10 minutes together (release build, one core).
//!
//! Beyond 1e5, `sin`/`cos` keep that error up to |x| = 2²⁴·π/2 ≈ 2.6e7
//! (printed by `sin_cos_large_arguments` and `exhaustive_sin_cos`); above
//! that they are deterministic and in [−1, 1] but meaningless (no
//! Payne–Hanek reduction).
//!
//! # Special values
//!
//! Every NaN result is the canonical quiet NaN `0x7fc00000`, whatever the
//! input NaN's payload or sign; special inputs are recognised from their bit
//! patterns, never by float comparisons with NaN or ∞.
//!
//! | input | `exp` | `ln` | `sin` | `cos` |
//! |---|---|---|---|---|
//! | NaN | NaN | NaN | NaN | NaN |
//! | +∞ | +∞ | +∞ | NaN | NaN |
//! | −∞ | +0 | NaN | NaN | NaN |
//! | ±0 | 1 | −∞ | ±0 | 1 |
//! | x < 0 | — | NaN | — | — |
//! | x > 88.72283 | +∞ | — | — | — |
//! | x < −103.97208 | +0 | — | — | — |
//!
//! # Notes for the WGSL twin
//!
//! * Bit operations: `to_bits`/`from_bits` are `bitcast<u32>`/`bitcast<f32>`;
//!   shifts are by 23 only; masks as listed with the constants.
//! * Every cast is of an in-range, exactly representable value: `exp`: `kf as i32`
//!   (kf an integer in [−150, 128]) and `(n + 127) as u32` (in [1, 254]);
//!   `ln`: `(ix >> 23) as i32` (≤ 254) and `e as f32` (e in [−149, 128]);
//!   `sin`/`cos`: `qf as i32` (qf in {0, 1, 2, 3}), then `q & 3` on an `i32`
//!   in [−2, 5] (two's complement). No cast truncates or saturates.
//! * One division (`ln`: `f / (2 + f)`), no `sqrt`: the WGSL spec allows
//!   2.5 ULP for `/`, so bit equality needs a driver whose division is
//!   IEEE-correct (a CPU driver's `fdiv`, not a reciprocal-and-multiply).
//! * No fused multiply–add anywhere: a compiler that contracts `a*b + c`
//!   changes the bits of every Horner step (the products in the reduction by
//!   π/2 are exact, so only the kernels would change there).
//! * NaN and ±∞ results are returned from constants; WGSL rejects non-finite
//!   const-expressions (build them from a `let` u32) and allows
//!   implementations to assume no NaN/∞ at run time, so only finite results
//!   can be relied on to match there.
//! * Gradual underflow is needed for `exp`'s subnormal results and `ln`'s
//!   subnormal inputs.
//! * Tuples returned by the private helpers become small structs; the
//!   two-iteration `for` in `reduce_pio2` may be unrolled.

/// Canonical quiet NaN returned for every NaN result.
const NAN: f32 = f32::from_bits(0x7fc0_0000);
/// +∞.
const INF: f32 = f32::from_bits(0x7f80_0000);
/// −∞.
const NEG_INF: f32 = f32::from_bits(0xff80_0000);

/// `f32::abs` as a bit operation, `(bits & 0x7fffffff)`.
const ABS_MASK: u32 = 0x7fff_ffff;
/// Sign bit.
const SIGN_MASK: u32 = 0x8000_0000;
/// Bit pattern of +∞; an absolute bit pattern above it is a NaN.
const INF_BITS: u32 = 0x7f80_0000;

// ---------------------------------------------------------------------------
// Shared constants
// ---------------------------------------------------------------------------

/// ln 2, high part: 15 significant bits, so `k * LN2_HI` is exact for
/// |k| < 2⁹ (exp needs |k| ≤ 150, ln needs |k| ≤ 150).
const LN2_HI: f32 = 0.69314575; /* 0x3f317200 */
/// ln 2 − `LN2_HI`, rounded to `f32` (|error| < 5.5e-14).
const LN2_LO: f32 = 1.4286068e-6; /* 0x35bfbe8e */
/// 0.5.
const HALF: f32 = 0.5; /* 0x3f000000 */

/// 2^n for an integer n in [−126, 127], built from its bit pattern.
fn pow2i(n: i32) -> f32 {
    // The biased exponent n + 127 lies in [1, 254]: a normal number with an
    // all-zero mantissa.
    f32::from_bits(((n + 127) as u32) << 23)
}

/// 2²³: every `f32` of at least this magnitude is an integer.
const TWO_P23: f32 = 8388608.0; /* 0x4b000000 */

/// ⌊y⌋, the same bits as `f32::floor` for every input but signalling NaNs
/// (which no arithmetic result is; `floor_is_f32_floor` and the ignored
/// `exhaustive_floor` check the rest), from SSE2 operations: without
/// SSE4.1's `roundss`, which x86-64's baseline lacks, `f32::floor` is a
/// call into a software routine, and the reduction by π/2 makes two of
/// them, exp one. (The WGSL twin keeps `floor`: the values are the same.)
///
/// For |y| < 2²³ the truncation `y as i32` is exact, t > y only for a
/// negative non-integer, and the sign of y restores −0 for y = −0 (a
/// negative y otherwise gives t ≤ −1 already, a positive one a positive
/// t); every other y (larger, ±∞, NaN) is an integer or its own floor.
#[inline(always)]
fn floor(y: f32) -> f32 {
    // |y| ≥ 2²³, ±∞ and NaN: patterns from 2²³'s up.
    if y.to_bits() & ABS_MASK >= TWO_P23.to_bits() {
        return y;
    }
    let t = (y as i32) as f32;
    let t = t - if t > y { 1.0 } else { 0.0 };
    f32::from_bits(t.to_bits() | (y.to_bits() & SIGN_MASK))
}

// ---------------------------------------------------------------------------
// exp
// ---------------------------------------------------------------------------

/// Largest `f32` whose exp rounds to a finite value: 88.72283 (exp ≈ 3.40282e38).
const EXP_OVER_BITS: u32 = 0x42b1_7217;
/// Most negative `f32` whose exp rounds to a non-zero value: −103.97208
/// (exp ≈ 1.4013e-45 = 2⁻¹⁴⁹ after rounding; below it exp < 2⁻¹⁵⁰ rounds to 0).
const EXP_UNDER_BITS: u32 = 0xc2cf_f1b4;
/// log₂ e (written out, not `core::f32::consts::LOG2_E`, like every
/// constant here, for the WGSL twin).
#[allow(clippy::approx_constant)]
const LOG2E: f32 = 1.442695; /* 0x3fb8aa3b */
/// 2¹²⁷, first factor of the scale 2¹²⁸.
const TWO_P127: f32 = 1.7014118e38; /* 0x7f000000 */
/// 2.
const TWO: f32 = 2.0; /* 0x40000000 */
/// 2⁻²⁴, last factor of a subnormal scale 2^k = 2^(k+24) · 2⁻²⁴.
const TWO_M24: f32 = 5.9604645e-8; /* 0x33800000 */

// Q(r) ≈ (eʳ − 1 − r)/r² on |r| ≤ ln2/2 + 1e-4 = 0.34667, minimising
// max |r²·(Q(r) − Q*(r))/eʳ| (the error it causes relative to eʳ):
// that weighted error is ≤ 3.2e-9 = 2^-28.2 (≈ 0.05 ULP) with these
// f32 coefficients.
const EXP_Q0: f32 = 0.49999994; /* 0x3efffffe */
const EXP_Q1: f32 = 0.16666517; /* 0x3e2aaa46 */
const EXP_Q2: f32 = 0.041668102; /* 0x3d2aac2c */
const EXP_Q3: f32 = 0.008369191; /* 0x3c091eee */
const EXP_Q4: f32 = 0.0013838841; /* 0x3ab56372 */

/// eˣ.
///
/// Max error 1 ULP (see the module table). NaN → NaN; x > 88.72283 → +∞,
/// +∞ included; x < −103.97208 → +0, −∞ included; results below 2⁻¹²⁶ are
/// subnormal and rounded once.
///
/// Method: x = k·ln2 + r with k = round(x·log₂e) and |r| ≲ ln2/2;
/// eˣ = 2ᵏ · (1 + r + r²·Q(r)).
pub fn exp(x: f32) -> f32 {
    let ix = x.to_bits();
    let ax = ix & ABS_MASK;
    // NaN: absolute bit pattern above that of +∞.
    if ax > INF_BITS {
        return NAN;
    }
    // Positive and above 88.72283 (+∞ included): the result overflows.
    if ix < SIGN_MASK && ix > EXP_OVER_BITS {
        return INF;
    }
    // Negative and below −103.97208 (−∞ included; negative bit patterns grow
    // with the magnitude): the result rounds to +0.
    if ix > EXP_UNDER_BITS {
        return 0.0;
    }

    // k = round(x / ln2), as a float holding an integer in [−150, 128].
    let kf = floor((x * LOG2E) + HALF);
    // hi = x − k·ln2_hi is exact: k·LN2_HI has ≤ 8 + 15 bits, and x is
    // within a factor 2 of it whenever k ≠ 0 (Sterbenz).
    let hi = x - (kf * LN2_HI);
    let lo = kf * LN2_LO;
    // r = hi − lo rounded; rc is the part of hi − lo that r lost
    // (|rc| ≤ half an ULP of r, |r| ≤ 0.3467 + slack).
    let r = hi - lo;
    let rc = (hi - r) - lo;

    // e^(r+rc) = 1 + r + r²·Q(r) + rc·(1 + r) to first order in rc.
    let q = EXP_Q0 + (r * (EXP_Q1 + (r * (EXP_Q2 + (r * (EXP_Q3 + (r * EXP_Q4)))))));
    let rr = r * r;
    let small = rc + ((rc * r) + (rr * q));
    // 1 + r = one + one_err exactly (fast two-sum, |r| < 1); the small terms
    // join the error part, and the leading part is added last.
    let one = 1.0 + r;
    let one_err = r - (one - 1.0);
    let y = one + (one_err + small);

    // Scale by 2^k; y is in [0.70, 1.42].
    let k = kf as i32;
    if k > 127 {
        // k = 128 (only for x ≥ 88.376): y < 1 there, y·2¹²⁷ is exact and
        // the last doubling overflows to +∞ only if the result does.
        return (y * TWO_P127) * TWO;
    }
    if k < -126 {
        // Subnormal result (k in [−150, −127]): y·2^(k+24) is normal and
        // exact, the final ×2⁻²⁴ rounds once onto the subnormal grid.
        return (y * pow2i(k + 24)) * TWO_M24;
    }
    y * pow2i(k)
}

// ---------------------------------------------------------------------------
// ln
// ---------------------------------------------------------------------------

/// 2²⁵: multiplies a subnormal input into the normal range exactly.
const TWO_P25: f32 = 33554432.0; /* 0x4c000000 */
/// Smallest normal bit pattern, 2⁻¹²⁶.
const MIN_NORMAL_BITS: u32 = 0x0080_0000;
/// Mantissa field of √2 rounded down to `f32` (1.4142135 = 0x3fb504f3).
/// A mantissa above it means m > √2, and the input is renormalised to m/2.
const SQRT2_MANT: u32 = 0x0035_04f3;
/// Mantissa field mask.
const MANT_MASK: u32 = 0x007f_ffff;
/// Exponent field of 1.0 (biased 127), for m in [1, 2).
const ONE_EXP_BITS: u32 = 0x3f80_0000;
/// Exponent field of 0.5 (biased 126), for m in [0.5, 1).
const HALF_EXP_BITS: u32 = 0x3f00_0000;

// With f = m − 1 and s = f/(2+f): ln(1+f) = 2·atanh(s) = 2s + s·R(z),
// z = s², R(z) = z·P(z) ≈ 2z/3 + 2z²/5 + 2z³/7 + 2z⁴/9 + …
// P is fitted on z in [0, 0.029437] (|s| ≤ (√2−1)/(√2+1) = 0.171573),
// minimising max |z·(P − P*)/2| (≈ the error relative to ln(1+f)):
// ≤ 2.5e-11 = 2^-35.2 with these f32 coefficients.
const LN_P0: f32 = 0.6666666; /* 0x3f2aaaaa */
const LN_P1: f32 = 0.40000972; /* 0x3eccce13 */
const LN_P2: f32 = 0.28498793; /* 0x3e91e9f0 */
const LN_P3: f32 = 0.24278857; /* 0x3e789d91 */

/// Natural logarithm.
///
/// Max error 1 ULP over all positive finite inputs (see the module table):
/// ln(±0) = −∞, ln(x < 0) = NaN (−∞ included), ln(+∞) = +∞, ln(NaN) = NaN,
/// ln(1) = +0; subnormal inputs are exact-scaled by 2²⁵ first.
///
/// Method: x = 2ᵉ·m with m in [√2/2, √2]; ln x = e·ln2 + ln(1+f), f = m − 1,
/// ln(1+f) = f − f²/2 + s·(f²/2 + R(z)).
pub fn ln(x: f32) -> f32 {
    let mut ix = x.to_bits();
    // ±0 → −∞.
    if ix & ABS_MASK == 0 {
        return NEG_INF;
    }
    // Above +∞'s pattern: a positive NaN, or anything with the sign bit set
    // (negative numbers, −∞, negative NaNs) → NaN.
    if ix > INF_BITS {
        return NAN;
    }
    // +∞ → +∞.
    if ix == INF_BITS {
        return INF;
    }
    // Subnormal (pattern below 2⁻¹²⁶'s): scale by 2²⁵, exactly, and
    // remember the 25 in the exponent.
    let mut e: i32 = 0;
    if ix < MIN_NORMAL_BITS {
        ix = (x * TWO_P25).to_bits();
        e = -25;
    }
    // Unbiased exponent; mantissa in [1, 2) from the fraction field.
    e += ((ix >> 23) as i32) - 127;
    let mant = ix & MANT_MASK;
    let m = if mant > SQRT2_MANT {
        // m > √2: use m/2 in (0.7071, 1) and one more power of two.
        e += 1;
        f32::from_bits(mant | HALF_EXP_BITS)
    } else {
        f32::from_bits(mant | ONE_EXP_BITS)
    };

    // f = m − 1 is exact (Sterbenz), f in [−0.29289, 0.41422].
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let rz = z * (LN_P0 + (z * (LN_P1 + (z * (LN_P2 + (z * LN_P3))))));
    let hfsq = (HALF * f) * f;
    let dk = e as f32;
    // e·LN2_HI is exact (|e| ≤ 150 has 8 bits); the small terms are summed
    // first, f next, the exact e·LN2_HI last.
    let tail = (s * (hfsq + rz)) + (dk * LN2_LO);
    let low = (hfsq - tail) - f;
    (dk * LN2_HI) - low
}

// ---------------------------------------------------------------------------
// sin, cos
// ---------------------------------------------------------------------------

/// 2/π.
const FRAC_2_PI: f32 = 0.63661975; /* 0x3f22f983 */
/// 0.25, for the quadrant k mod 4 = k − 4·floor(k/4).
const QUARTER: f32 = 0.25; /* 0x3e800000 */
/// 4.
const FOUR: f32 = 4.0; /* 0x40800000 */

// π/2 cut into byte-aligned chunks: PIO2_j holds the bits of π/2 of weight
// 2^−(8j−8) … 2^−(8j−1), so each chunk has ≤ 8 significant bits and k·PIO2_j
// is exact for every integer k < 2¹⁶ (for every k once k is split as in
// `reduce_pio2`). Their sum is π/2 truncated after bit 2⁻⁷¹ (remainder
// 3.3e-22).
const PIO2_1: f32 = 1.5703125; /* 0x3fc90000 */
const PIO2_2: f32 = 0.00045776367; /* 0x39f00000 */
const PIO2_3: f32 = 2.5987625e-5; /* 0x37da0000 */
const PIO2_4: f32 = 7.543713e-8; /* 0x33a20000 */
const PIO2_5: f32 = 6.002665e-11; /* 0x2e840000 */
const PIO2_6: f32 = 7.3896445e-13; /* 0x2b500000 */
const PIO2_7: f32 = 5.3845817e-15; /* 0x27c20000 */
const PIO2_8: f32 = 5.6378513e-18; /* 0x22d00000 */
const PIO2_9: f32 = 8.300923e-20; /* 0x1fc40000 */
/// π/2 rounded to `f32`, for the final ±π/2 corrections.
const PIO2_HI: f32 = 1.5707964; /* 0x3fc90fdb */
/// π/2 − `PIO2_HI`, rounded to `f32`.
const PIO2_LO: f32 = -4.371139e-8; /* 0xb33bbd2e */
/// Clears the low 8 of the 24 significand bits of k (kh = the top 16).
const K_HIGH_MASK: u32 = 0xffff_ff00;
/// Largest |r| the kernels are fitted for.
const KERNEL_MAX: f32 = 0.8; /* 0x3f4ccccd */

// S(z) ≈ (sin r − r)/r³, z = r², on |r| ≤ 0.8 (z ≤ 0.64), minimising
// max |r³·(S − S*)/sin r|: ≤ 1.7e-10 = 2^-32.5 with these f32 coefficients.
const SIN_S0: f32 = -0.16666667; /* 0xbe2aaaab */
const SIN_S1: f32 = 0.008333378; /* 0x3c0888b8 */
const SIN_S2: f32 = -0.00019852068; /* 0xb95029fd */
const SIN_S3: f32 = 2.8203547e-6; /* 0x363d4553 */

// C(z) ≈ (cos r − 1 + z/2)/z², z = r², on |r| ≤ 0.8, minimising
// max |z²·(C − C*)/cos r|: ≤ 7.9e-12 = 2^-36.9 with these f32 coefficients.
const COS_C0: f32 = 0.041666668; /* 0x3d2aaaab */
const COS_C1: f32 = -0.0013888977; /* 0xbab60bac */
const COS_C2: f32 = 2.482041e-5; /* 0x37d0356d */
const COS_C3: f32 = -2.8704312e-7; /* 0xb49a1ae8 */

/// Knuth's error-free sum: returns (s, e) with s = fl(a + b) and
/// s + e = a + b exactly, for any a, b (no overflow).
fn two_sum(a: f32, b: f32) -> (f32, f32) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// (h, lo) − p with p exact: h takes the rounded difference, lo collects the
/// rounding error (error-free by [`two_sum`], then one plain addition).
fn sub_carry(h: f32, lo: f32, p: f32) -> (f32, f32) {
    let (s, e) = two_sum(h, -p);
    (s, lo + e)
}

/// Reduction of a ≥ 0 by π/2: returns (r, rlo, q) with
/// a ≈ k·π/2 + r + rlo, q = k mod 4, |r| ≤ 0.8 and |rlo| ≤ ½ ULP(r).
///
/// k = round(a·2/π) is split as kh + kl by masking its significand (kh: the
/// top 16 of its 24 bits, kl: the rest, ≤ 8 bits), so every product kh·PIO2_j
/// and kl·PIO2_j is exact for every finite a. The products are subtracted in
/// decreasing order of size, the first exactly (Sterbenz), the others through
/// error-free [`two_sum`]s whose errors are collected in lo. For k < 2¹⁶
/// (a < 102943) kl = 0, and r + rlo equals a − k·π/2 to within
/// k·3.3e-22 + 2⁻⁷⁰: a relative error ≤ 2⁻²⁹ even at the float closest to a
/// multiple of π/2 in that range (a = 52516.434, r = 1.6e-8).
///
/// For larger a the error grows as k·3.3e-22 (π/2 is carried to 71 bits), and
/// k itself may be off by up to ±2.5 (a·2/π is rounded before the rounding
/// to an integer): two conditional steps of ∓π/2 bring r back into
/// [−0.8, 0.8] for a < 2²⁴·π/2 ≈ 2.6e7. Above that, where k can be off by
/// more, r is clamped into [−0.8, 0.8] (and rlo zeroed): deterministic,
/// finite, but no longer related to sin a / cos a.
///
/// Below [`SHORTCUT_MAX`] the chain's place is taken by [`reduce_shortcut`],
/// whose (r, rlo) differ from the chain's in some last bits of rlo (and
/// rarely of r) but give [`sin_kernel`] and [`cos_kernel`] the same results
/// for every such a: `sin`, `cos` and `sin_cos` keep their bits
/// (`exhaustive_reduction_shortcut` checks every float below the bound,
/// `reduction_shortcut_agrees` every one from π/4 up and a stride below).
fn reduce_pio2(a: f32) -> (f32, f32, i32) {
    if a < SHORTCUT_MAX {
        reduce_shortcut(a)
    } else {
        reduce_pio2_chain(a, true)
    }
}

/// Arguments below this take [`reduce_shortcut`]: every angle the paper's
/// tasks give (the pendulum's |θ| ≤ π, mountain car's |3x| ≤ 3.6, the
/// Box–Muller cosine's 2πu < 2π). Its first mismatch with the chain's
/// sin/cos is at a = 82.97144.
const SHORTCUT_MAX: f32 = 64.0; /* 0x42800000 */

/// The chain's π/2 in two `f64` parts: bits 2⁰ … 2⁻³¹ (PIO2_1 … PIO2_4, 32
/// bits, so k·[`PIO2_HEAD`] is exact for k < 2²¹) and 2⁻³² … 2⁻⁷¹ (PIO2_5
/// … PIO2_9, 40 bits); each sum is exact.
const PIO2_HEAD: f64 = PIO2_1 as f64 + PIO2_2 as f64 + PIO2_3 as f64 + PIO2_4 as f64;
const PIO2_TAIL: f64 =
    PIO2_5 as f64 + PIO2_6 as f64 + PIO2_7 as f64 + PIO2_8 as f64 + PIO2_9 as f64;

/// [`reduce_pio2`] for 0 ≤ a < [`SHORTCUT_MAX`], in `f64`: CPU only (the
/// WGSL twin keeps the chain, whose sin/cos these are bit for bit; see
/// `reduce_pio2`), about a fifth of the chain's instructions.
///
/// k and q are the chain's: its floor of a·2/π + ½ > 0 is the truncation,
/// and k mod 4 of k ≥ 0 is k & 3. a − k·PIO2_HEAD is exact (the product is,
/// and Sterbenz: a/(k·PIO2_HEAD) ∈ [½, 2] for k ≥ 1), so the one rounding
/// is the tail's subtraction, then r + rlo is that `f64` split into two
/// `f32`s (d − r is exact).
#[inline]
fn reduce_shortcut(a: f32) -> (f32, f32, i32) {
    let k = ((a * FRAC_2_PI) + HALF) as i32;
    let kd = f64::from(k);
    let d = (f64::from(a) - (kd * PIO2_HEAD)) - (kd * PIO2_TAIL);
    let r = d as f32;
    let rlo = (d - f64::from(r)) as f32;
    (r, rlo, k & 3)
}

/// [`reduce_pio2`], taking [`reduce_chain_kh`] when kl = 0 if `short`, else
/// always [`reduce_chain_full`] (the tests compare the two).
#[inline(always)]
fn reduce_pio2_chain(a: f32, short: bool) -> (f32, f32, i32) {
    // k = round(a·2/π), an integer-valued float.
    let kf = floor((a * FRAC_2_PI) + HALF);
    // Quadrant k mod 4, computed in floats without overflow for any a:
    // k·0.25 and ·4 are exact, floor of an integer/4 is exact.
    let qf = kf - (FOUR * floor(kf * QUARTER));
    let mut q = qf as i32;
    // kf = kh + kl exactly; kh has ≤ 16 significant bits, kl ≤ 8.
    let kh = f32::from_bits(kf.to_bits() & K_HIGH_MASK);
    let kl = kf - kh;

    // a − kh·PIO2_1 is exact: kh·PIO2_1 is within a factor 2 of a for k ≥ 1.
    let h = a - (kh * PIO2_1);
    let (h, lo) = if short && kl == 0.0 {
        reduce_chain_kh(h, kh)
    } else {
        reduce_chain_full(h, kh, kl)
    };
    // Renormalise (h, lo) into r + rlo with |rlo| ≤ ½ ULP(r) (fast two-sum:
    // |h| ≥ |lo|, since lo only holds rounding errors of earlier, larger h;
    // when the remainder is tiny every step above was exact and lo = 0).
    let mut r = h + lo;
    let mut rlo = lo - (r - h);

    // Only for a ≥ 102943: k may be off by up to 2.5 there.
    for _step in 0..2 {
        if r > KERNEL_MAX {
            let (s, e) = two_sum(r, -PIO2_HI);
            r = s;
            rlo = (rlo + e) - PIO2_LO;
            q += 1;
        } else if r < -KERNEL_MAX {
            let (s, e) = two_sum(r, PIO2_HI);
            r = s;
            rlo = (rlo + e) + PIO2_LO;
            q -= 1;
        }
    }
    // Only for a ≳ 2.6e7: give up on accuracy, keep the kernels in their
    // domain.
    if r > KERNEL_MAX {
        r = KERNEL_MAX;
        rlo = 0.0;
    } else if r < -KERNEL_MAX {
        r = -KERNEL_MAX;
        rlo = 0.0;
    }
    // q & 3 is k mod 4 also after the corrections made q negative.
    (r, rlo, q & 3)
}

/// The reduction's subtractions after the first, for any kl: the products
/// kh·PIO2_j and kl·PIO2_j in decreasing order of size (`reduce_pio2`).
#[inline]
fn reduce_chain_full(h: f32, kh: f32, kl: f32) -> (f32, f32) {
    let lo = 0.0;
    let (h, lo) = sub_carry(h, lo, kh * PIO2_2);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_3);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_1);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_4);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_2);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_3);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_5);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_4);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_6);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_5);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_7);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_6);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_8);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_7);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_9);
    let (h, lo) = sub_carry(h, lo, kl * PIO2_8);
    sub_carry(h, lo, kl * PIO2_9)
}

/// [`reduce_chain_full`] for kl = 0 (k < 2¹⁶, a < 102943: every input the
/// paper's tasks give), the same bits with half the work: each kl step is
/// then `sub_carry(h, lo, 0)`, which returns (h, lo) unchanged. Its
/// `two_sum(h, −0)` gives s = h exactly (h + −0 = h for every finite h, ±0
/// included) and e = (h − h) + (−0 − 0) = +0, and lo + 0 = lo because lo is
/// never −0 (it starts at +0, and a round-to-nearest sum is −0 only when
/// both terms are). `exhaustive_reduction_chains` checks every such a.
#[inline]
fn reduce_chain_kh(h: f32, kh: f32) -> (f32, f32) {
    let lo = 0.0;
    let (h, lo) = sub_carry(h, lo, kh * PIO2_2);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_3);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_4);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_5);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_6);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_7);
    let (h, lo) = sub_carry(h, lo, kh * PIO2_8);
    sub_carry(h, lo, kh * PIO2_9)
}

/// sin(r + rlo) for |r| ≤ 0.8, |rlo| ≤ ½ ULP(r):
/// r + r³·S(r²) + rlo·(1 − r²/2).
fn sin_kernel(r: f32, rlo: f32) -> f32 {
    let z = r * r;
    let s = SIN_S0 + (z * (SIN_S1 + (z * (SIN_S2 + (z * SIN_S3)))));
    let r3 = z * r;
    let corr = rlo * (1.0 - (HALF * z));
    r + ((r3 * s) + corr)
}

/// cos(r + rlo) for |r| ≤ 0.8, |rlo| ≤ ½ ULP(r):
/// 1 − r²/2 + r⁴·C(r²) − r·rlo, with the rounding error of 1 − r²/2
/// recovered exactly and added back.
fn cos_kernel(r: f32, rlo: f32) -> f32 {
    let z = r * r;
    let c = COS_C0 + (z * (COS_C1 + (z * (COS_C2 + (z * COS_C3)))));
    let hz = HALF * z;
    let w = 1.0 - hz;
    // (1 − w) is exact (Sterbenz), and so is (1 − w) − hz: it is the
    // rounding error of w.
    let werr = (1.0 - w) - hz;
    let tail = ((z * z) * c) - (r * rlo);
    w + (werr + tail)
}

/// sin x.
///
/// Max error 1 ULP for |x| ≤ 2²⁴·π/2 ≈ 2.6e7 (measured exhaustively, see
/// the module table; 1e5 is the range the tests assert). sin(±0) = ±0:
/// the sign of x is reattached to sin|x| by a bit operation, so
/// sin(−x) = −sin(x) bit for bit. NaN and ±∞ → NaN.
///
/// Method: |x| = k·π/2 + r by Cody–Waite with π/2 in 9 byte-aligned chunks
/// (71 bits), then the sin or cos kernel on r according to k mod 4.
///
/// Above 2.6e7 the result is deterministic and in [−1, 1] but meaningless
/// (k = round(|x|·2/π) is no longer found; no Payne–Hanek reduction).
/// Between 1e5 and 2.6e7 the reduction's margin shrinks (its error grows as
/// k·3.3e-22, see `reduce_pio2`) but the measured error stays 1 ULP.
pub fn sin(x: f32) -> f32 {
    let ix = x.to_bits();
    let ia = ix & ABS_MASK;
    // NaN or ±∞.
    if ia >= INF_BITS {
        return NAN;
    }
    let sign = ix & SIGN_MASK;
    let a = f32::from_bits(ia);
    let (r, rlo, q) = reduce_pio2(a);
    // sin(k·π/2 + r) for k mod 4 = 0, 1, 2, 3: sin r, cos r, −sin r, −cos r.
    let v = if q == 0 {
        sin_kernel(r, rlo)
    } else if q == 1 {
        cos_kernel(r, rlo)
    } else if q == 2 {
        -sin_kernel(r, rlo)
    } else {
        -cos_kernel(r, rlo)
    };
    // sin is odd: flip the sign bit for negative x (keeps sin(−0) = −0).
    f32::from_bits(v.to_bits() ^ sign)
}

/// cos x.
///
/// Max error 1 ULP for |x| ≤ 2²⁴·π/2 ≈ 2.6e7 (measured exhaustively, see
/// the module table). cos(±0) = 1; cos(−x) = cos(x) bit for bit (it is
/// computed from |x|). NaN and ±∞ → NaN.
///
/// Method and behaviour above 2.6e7: as for [`sin`].
pub fn cos(x: f32) -> f32 {
    let ix = x.to_bits();
    let ia = ix & ABS_MASK;
    // NaN or ±∞.
    if ia >= INF_BITS {
        return NAN;
    }
    let a = f32::from_bits(ia);
    let (r, rlo, q) = reduce_pio2(a);
    // cos(k·π/2 + r) for k mod 4 = 0, 1, 2, 3: cos r, −sin r, −cos r, sin r.
    if q == 0 {
        cos_kernel(r, rlo)
    } else if q == 1 {
        -sin_kernel(r, rlo)
    } else if q == 2 {
        -cos_kernel(r, rlo)
    } else {
        sin_kernel(r, rlo)
    }
}

/// (sin x, cos x): [`sin`] and [`cos`] bit for bit, from one argument
/// reduction (the pendulum needs cos θ for its reward and sin θ for the next
/// step's dynamics).
pub fn sin_cos(x: f32) -> (f32, f32) {
    let ix = x.to_bits();
    let ia = ix & ABS_MASK;
    if ia >= INF_BITS {
        return (NAN, NAN);
    }
    let sign = ix & SIGN_MASK;
    let (r, rlo, q) = reduce_pio2(f32::from_bits(ia));
    let (s, c) = (sin_kernel(r, rlo), cos_kernel(r, rlo));
    // As in `sin` and `cos`, by k mod 4.
    let (sin_a, cos_a) = if q == 0 {
        (s, c)
    } else if q == 1 {
        (c, -s)
    } else if q == 2 {
        (-s, -c)
    } else {
        (-c, s)
    };
    (f32::from_bits(sin_a.to_bits() ^ sign), cos_a)
}

pub mod lanes;

#[cfg(test)]
mod tests {
    use super::*;

    /// Position of a bit pattern on the ordered line of floats (−0 and +0 at 0).
    fn ord(bits: u32) -> i64 {
        if bits & SIGN_MASK != 0 {
            -((bits & ABS_MASK) as i64)
        } else {
            bits as i64
        }
    }

    /// ULP distance: number of representable floats between a and b
    /// (0 for two NaNs, u64::MAX for exactly one NaN).
    fn ulps(a: f32, b: f32) -> u64 {
        match (a.is_nan(), b.is_nan()) {
            (true, true) => 0,
            (false, false) => (ord(a.to_bits()) - ord(b.to_bits())).unsigned_abs(),
            _ => u64::MAX,
        }
    }

    /// Correctly rounded references (f64 libm, < 1 f64 ULP, then one rounding).
    fn ref_exp(x: f32) -> f32 {
        (x as f64).exp() as f32
    }
    fn ref_ln(x: f32) -> f32 {
        (x as f64).ln() as f32
    }
    fn ref_sin(x: f32) -> f32 {
        (x as f64).sin() as f32
    }
    fn ref_cos(x: f32) -> f32 {
        (x as f64).cos() as f32
    }

    /// 64-bit LCG (Knuth's MMIX constants); returns the top 32 bits.
    struct Lcg(u64);
    impl Lcg {
        fn next_u32(&mut self) -> u32 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 32) as u32
        }
        /// Uniform in [lo, hi] (as far as f32 resolution goes).
        fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
            let u = self.next_u32() as f32 * (1.0 / 4_294_967_296.0);
            lo + (hi - lo) * u
        }
    }

    /// Running maximum of the ULP error.
    struct Stats {
        max: u64,
        worst: f32,
        n: u64,
        /// Inputs whose result is not the correctly rounded one.
        inexact: u64,
        lo: f32,
        hi: f32,
    }
    impl Stats {
        fn new() -> Self {
            Stats {
                max: 0,
                worst: f32::NAN,
                n: 0,
                inexact: 0,
                lo: f32::INFINITY,
                hi: f32::NEG_INFINITY,
            }
        }
        fn check(&mut self, f: fn(f32) -> f32, reference: fn(f32) -> f32, x: f32) {
            let d = ulps(f(x), reference(x));
            if d != 0 {
                self.inexact += 1;
            }
            if d > self.max || self.n == 0 {
                self.max = d;
                self.worst = x;
            }
            if x < self.lo {
                self.lo = x;
            }
            if x > self.hi {
                self.hi = x;
            }
            self.n += 1;
        }
        /// Every `step`-th bit pattern of [first, last], and last.
        fn sweep(
            &mut self,
            f: fn(f32) -> f32,
            r: fn(f32) -> f32,
            first: u32,
            last: u32,
            step: usize,
        ) {
            for b in (first..=last).step_by(step) {
                self.check(f, r, f32::from_bits(b));
            }
            if !((last - first) as usize).is_multiple_of(step) {
                self.check(f, r, f32::from_bits(last));
            }
        }
        fn report(&self, name: &str, bound: u64) {
            println!(
                "{name}: max {} ulp over {} inputs in [{:e}, {:e}], worst at x = {:e} (0x{:08x}); {:.3}% not correctly rounded",
                self.max,
                self.n,
                self.lo,
                self.hi,
                self.worst,
                self.worst.to_bits(),
                100.0 * self.inexact as f64 / self.n as f64
            );
            assert!(
                self.max <= bound,
                "{name}: max error {} ulp > documented bound {bound}",
                self.max
            );
        }
    }

    /// Odd strides so the sampled low mantissa bits vary.
    const STRIDE: usize = 997;

    #[test]
    fn exp_precision() {
        let mut st = Stats::new();
        // x in [0, 88.72283] and [−103.97208, −0], every STRIDE-th pattern.
        st.sweep(exp, ref_exp, 0, EXP_OVER_BITS, STRIDE);
        st.sweep(exp, ref_exp, SIGN_MASK, EXP_UNDER_BITS, STRIDE);
        // The subnormal-result range x in [−103.97208, −87.33655], densely.
        st.sweep(exp, ref_exp, 0xc2ae_ac50, EXP_UNDER_BITS, 7);
        // Around every reduction boundary x = (j + ½)·ln 2.
        for j in -150..=128 {
            let c = ((j as f64 + 0.5) * core::f64::consts::LN_2) as f32;
            for d in -64i32..=64 {
                let x = f32::from_bits((c.to_bits() as i32 + d) as u32);
                if x >= f32::from_bits(EXP_UNDER_BITS) && x <= f32::from_bits(EXP_OVER_BITS) {
                    st.check(exp, ref_exp, x);
                }
            }
        }
        let mut g = Lcg(1);
        for _ in 0..300_000 {
            st.check(exp, ref_exp, g.uniform(-103.972, 88.7228));
        }
        for x in [
            f32::from_bits(EXP_OVER_BITS),
            f32::from_bits(EXP_UNDER_BITS),
            1e-30,
            -1e-30,
            1.0,
            -1.0,
        ] {
            st.check(exp, ref_exp, x);
        }
        st.report("exp", 1);
    }

    #[test]
    fn ln_precision() {
        let mut st = Stats::new();
        // Every positive finite float, subnormals included.
        st.sweep(ln, ref_ln, 1, 0x7f7f_ffff, STRIDE);
        // Subnormals more densely, and every float in [0.99, 1.01].
        st.sweep(ln, ref_ln, 1, 0x007f_ffff, 101);
        st.sweep(ln, ref_ln, 0.99f32.to_bits(), 1.01f32.to_bits(), 1);
        // Around the renormalisation threshold m = √2 in every binade.
        for e in 1..254u32 {
            for d in -32i32..=32 {
                st.check(
                    ln,
                    ref_ln,
                    f32::from_bits((e << 23) | (SQRT2_MANT as i32 + d) as u32),
                );
            }
        }
        let mut g = Lcg(2);
        for _ in 0..300_000 {
            // Log-uniform over the positive finite floats.
            st.check(ln, ref_ln, f32::from_bits(1 + g.next_u32() % 0x7f7f_ffff));
        }
        st.report("ln", 1);
    }

    /// Inputs for sin and cos: [−1e5, 1e5] sampled by bit pattern, [0, 4π]
    /// more densely, the two floats nearest each k·π/2 (k < 63662) and their
    /// neighbours, and uniform random values; each also negated.
    fn trig_precision(name: &str, f: fn(f32) -> f32, r: fn(f32) -> f32) {
        let mut st = Stats::new();
        let top = 1e5f32.to_bits();
        st.sweep(f, r, 0, top, STRIDE);
        st.sweep(f, r, SIGN_MASK, SIGN_MASK | top, STRIDE);
        // [0, 4π] and [−4π, 0] three times as densely.
        let four_pi = (4.0 * core::f64::consts::PI) as f32;
        st.sweep(f, r, 0, four_pi.to_bits(), 331);
        st.sweep(f, r, SIGN_MASK, SIGN_MASK | four_pi.to_bits(), 331);
        // The hardest cases of the reduction: floats next to multiples of π/2
        // (closest one: 52516.434, 1.6e-8 from 33433·π/2).
        for k in 1..=63_662u32 {
            let c = (k as f64 * core::f64::consts::FRAC_PI_2) as f32;
            for d in -2i32..=2 {
                let x = f32::from_bits((c.to_bits() as i32 + d) as u32);
                st.check(f, r, x);
                st.check(f, r, -x);
            }
        }
        let mut g = Lcg(3);
        for _ in 0..300_000 {
            st.check(f, r, g.uniform(-1e5, 1e5));
        }
        st.report(name, 1);
    }

    #[test]
    fn sin_precision() {
        trig_precision("sin", sin, ref_sin);
    }

    #[test]
    fn cos_precision() {
        trig_precision("cos", cos, ref_cos);
    }

    /// (input bits, expected output bits).
    fn check_bits(name: &str, f: fn(f32) -> f32, cases: &[(u32, u32)]) {
        let mut bad = Vec::new();
        for &(xb, want) in cases {
            let got = f(f32::from_bits(xb)).to_bits();
            if got != want {
                bad.push(format!(
                    "{name}(0x{xb:08x}) = 0x{got:08x}, want 0x{want:08x}"
                ));
            }
        }
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    const QNAN: u32 = 0x7fc0_0000;
    const ONE: u32 = 0x3f80_0000;

    #[test]
    fn exp_special_values() {
        check_bits(
            "exp",
            exp,
            &[
                (0x7fc0_0000, QNAN),
                (0xffc0_0000, QNAN),
                (0x7f80_0001, QNAN),        // signalling-NaN pattern
                (0x7f80_0000, 0x7f80_0000), // +inf
                (0xff80_0000, 0x0000_0000), // -inf
                (0x0000_0000, ONE),
                (0x8000_0000, ONE),
                (0x0000_0001, ONE), // 2^-149
                (0x8000_0001, ONE),
                (
                    EXP_OVER_BITS,
                    ref_exp(f32::from_bits(EXP_OVER_BITS)).to_bits(),
                ),
                (EXP_OVER_BITS + 1, 0x7f80_0000),
                (0x7f7f_ffff, 0x7f80_0000),
                (EXP_UNDER_BITS, 0x0000_0001),
                (EXP_UNDER_BITS + 1, 0x0000_0000),
                (0xff7f_ffff, 0x0000_0000),
                (ONE, 0x402d_f854), // e
            ],
        );
        assert_eq!(f32::from_bits(EXP_OVER_BITS), 88.72283);
        assert_eq!(f32::from_bits(EXP_UNDER_BITS), -103.97208);
        assert!(ref_exp(f32::from_bits(EXP_OVER_BITS)).is_finite());
        assert!(ref_exp(f32::from_bits(EXP_OVER_BITS + 1)).is_infinite());
        assert_eq!(ref_exp(f32::from_bits(EXP_UNDER_BITS)).to_bits(), 1);
        assert_eq!(ref_exp(f32::from_bits(EXP_UNDER_BITS + 1)).to_bits(), 0);
    }

    #[test]
    fn ln_special_values() {
        check_bits(
            "ln",
            ln,
            &[
                (0x0000_0000, 0xff80_0000), // ln(+0) = -inf
                (0x8000_0000, 0xff80_0000), // ln(-0) = -inf
                (0x7f80_0000, 0x7f80_0000), // ln(+inf) = +inf
                (0xff80_0000, QNAN),        // ln(-inf)
                (0xbf80_0000, QNAN),        // ln(-1)
                (0x8000_0001, QNAN),        // ln(-2^-149)
                (0x7fc0_0000, QNAN),
                (0xffc0_0000, QNAN),
                (0x7f80_0001, QNAN),
                (ONE, 0x0000_0000),                                 // ln 1 = +0
                (0x0000_0001, ref_ln(f32::from_bits(1)).to_bits()), // 2^-149
                (0x007f_ffff, ref_ln(f32::from_bits(0x007f_ffff)).to_bits()),
                (0x0080_0000, ref_ln(f32::from_bits(0x0080_0000)).to_bits()),
                (0x7f7f_ffff, ref_ln(f32::MAX).to_bits()),
                (0x402d_f854, ONE),         // ln(e) = 1
                (0x4000_0000, 0x3f31_7218), // ln 2
            ],
        );
    }

    #[test]
    fn sin_cos_special_values() {
        let nonfinite = [
            0x7fc0_0000u32,
            0xffc0_0000,
            0x7f80_0001,
            0x7f80_0000,
            0xff80_0000,
        ];
        for f in [sin as fn(f32) -> f32, cos] {
            for &b in &nonfinite {
                let got = f(f32::from_bits(b)).to_bits();
                assert_eq!(got, QNAN, "input 0x{b:08x}: got 0x{got:08x}");
            }
        }
        check_bits(
            "sin",
            sin,
            &[
                (0x0000_0000, 0x0000_0000),
                (0x8000_0000, 0x8000_0000), // sin(-0) = -0
                (0x0000_0001, 0x0000_0001), // sin(2^-149) = 2^-149
                (0x8000_0001, 0x8000_0001),
                (0x3980_0000, 0x3980_0000), // sin(2^-12) rounds to 2^-12
                (0x3fc9_0fdb, ONE),         // sin(f32 π/2) = 1
            ],
        );
        check_bits(
            "cos",
            cos,
            &[
                (0x0000_0000, ONE),
                (0x8000_0000, ONE),
                (0x0000_0001, ONE),
                (0x3980_0000, ONE),         // cos(2^-12) rounds to 1
                (0x4049_0fdb, 0xbf80_0000), // cos(f32 π) = -1
            ],
        );
    }

    #[test]
    fn symmetry_bitwise() {
        let mut g = Lcg(4);
        for _ in 0..100_000 {
            let x = f32::from_bits(g.next_u32() & ABS_MASK);
            if !x.is_finite() {
                continue;
            }
            assert_eq!(sin(-x).to_bits(), (-sin(x)).to_bits(), "sin(-x) at {x:e}");
            assert_eq!(cos(-x).to_bits(), cos(x).to_bits(), "cos(-x) at {x:e}");
        }
    }

    /// 2²⁴·π/2 ≈ 2.6353e7: up to here k = round(|x|·2/π) is off by at most
    /// 2.5 and the reduction still works.
    const TRIG_SANE_MAX: f32 = 26353588.0;

    /// Beyond 1e5: the error measured in bands (printed for the
    /// documentation), and above 2.6e7 only finite results in [−1, 1].
    #[test]
    fn sin_cos_large_arguments() {
        for (lo, hi) in [
            (1e5f32, 1e6f32),
            (1e6, TRIG_SANE_MAX),
            (TRIG_SANE_MAX, f32::MAX),
        ] {
            let mut s = Stats::new();
            let mut c = Stats::new();
            let mut abs_err = 0.0f64;
            let mut one = |x: f32| {
                let (vs, vc) = (sin(x), cos(x));
                assert!(
                    (-1.0..=1.0).contains(&vs) && (-1.0..=1.0).contains(&vc),
                    "x = {x:e}"
                );
                s.check(sin, ref_sin, x);
                c.check(cos, ref_cos, x);
                abs_err = abs_err
                    .max((vs as f64 - (x as f64).sin()).abs())
                    .max((vc as f64 - (x as f64).cos()).abs());
            };
            for b in (lo.to_bits()..=hi.to_bits()).step_by(STRIDE) {
                one(f32::from_bits(b));
            }
            // Floats nearest to k·π/2 (every 97th k) in the band.
            let (k0, k1) = (
                (lo as f64 / core::f64::consts::FRAC_PI_2) as u64,
                (hi as f64 / core::f64::consts::FRAC_PI_2) as u64,
            );
            if hi <= TRIG_SANE_MAX {
                for k in (k0..k1).step_by(97) {
                    one((k as f64 * core::f64::consts::FRAC_PI_2) as f32);
                }
            }
            if hi <= TRIG_SANE_MAX {
                println!(
                    "beyond 1e5, |x| in [{lo:e}, {hi:e}]: sin max {} ulp (at {:e}), cos max {} ulp (at {:e}), max abs error {abs_err:.2e}, {} inputs",
                    s.max, s.worst, c.max, c.worst, s.n
                );
            } else {
                println!(
                    "beyond 1e5, |x| in [{lo:e}, {hi:e}]: results in [-1, 1] but meaningless, max abs error {abs_err:.2e}, {} inputs",
                    s.n
                );
            }
        }
    }

    /// Every `const NAME: f32 = literal; /* 0x........ */` line of this file:
    /// the literal must round to exactly the documented bits.
    #[test]
    fn constants_match_documented_bits() {
        let src = include_str!("detmath.rs");
        let mut n = 0;
        for line in src.lines() {
            let line = line.trim();
            if !line.starts_with("const ") || !line.contains(": f32 = ") || !line.contains("/* 0x")
            {
                continue;
            }
            let lit = line.split(" = ").nth(1).unwrap().split(';').next().unwrap();
            let hex = line
                .split("/* 0x")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap();
            let want = u32::from_str_radix(hex, 16).unwrap();
            let got = lit.parse::<f32>().unwrap().to_bits();
            assert_eq!(got, want, "{line}: literal is 0x{got:08x}");
            n += 1;
        }
        assert!(n >= 30, "only {n} documented constants found");
    }

    /// Every finite-result input of exp, release mode only (a few minutes):
    /// `cargo test --release detmath::tests::exhaustive -- --ignored --nocapture`
    /// runs this and the two below.
    #[test]
    #[ignore]
    fn exhaustive_exp() {
        let mut e = Stats::new();
        e.sweep(exp, ref_exp, 0, EXP_OVER_BITS, 1);
        e.sweep(exp, ref_exp, SIGN_MASK, EXP_UNDER_BITS, 1);
        e.report("exhaustive exp", 1);
        for b in (EXP_OVER_BITS + 1..SIGN_MASK).chain(EXP_UNDER_BITS + 1..=u32::MAX) {
            let want = if b & ABS_MASK > INF_BITS {
                QNAN
            } else if b < SIGN_MASK {
                0x7f80_0000
            } else {
                0
            };
            assert_eq!(exp(f32::from_bits(b)).to_bits(), want, "exp(0x{b:08x})");
        }
    }

    /// `sin_cos` is `sin` and `cos` bit for bit: on a stride of every bit
    /// pattern (NaN, ±∞, ±0 included) and at every float of [−2π, 2π] on a
    /// finer one.
    #[test]
    fn sin_cos_is_sin_and_cos() {
        let check = |b: u32| {
            let x = f32::from_bits(b);
            let (s, c) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits()),
                "sin_cos(0x{b:08x})"
            );
        };
        for b in (0..=u32::MAX)
            .step_by(1009)
            .chain([0, SIGN_MASK, INF_BITS, QNAN])
        {
            check(b);
        }
        let two_pi = core::f32::consts::TAU.to_bits();
        for b in (0..two_pi).step_by(13) {
            check(b);
            check(b | SIGN_MASK);
        }
    }

    /// The reduction's short chain (kl = 0) gives the full chain's bits: on
    /// a stride of every finite float, and at the nine floats around each
    /// multiple of π/4 up to 2¹⁷·π/4 (where k changes, and past 2¹⁶·π/2
    /// where the short chain stops being taken).
    #[test]
    fn reduction_chains_agree_sampled() {
        let same = |a: f32| {
            let (r0, lo0, q0) = reduce_pio2_chain(a, true);
            let (r1, lo1, q1) = reduce_pio2_chain(a, false);
            assert_eq!(
                (r0.to_bits(), lo0.to_bits(), q0),
                (r1.to_bits(), lo1.to_bits(), q1),
                "reduce_pio2({a:e}) (0x{:08x})",
                a.to_bits()
            );
        };
        for b in (0..0x7f80_0000u32).step_by(997) {
            same(f32::from_bits(b));
        }
        for k in 0..(1u32 << 17) {
            let edge = (k as f32) * core::f32::consts::FRAC_PI_4;
            let lo = edge.to_bits().saturating_sub(4);
            for b in lo..lo + 9 {
                same(f32::from_bits(b));
            }
        }
    }

    /// The same over every finite input (release mode only, about a
    /// minute): `reduce_pio2` is the full chain's reduction bit for bit.
    #[test]
    #[ignore]
    fn exhaustive_reduction_chains() {
        for b in 0..0x7f80_0000u32 {
            let a = f32::from_bits(b);
            let (r0, lo0, q0) = reduce_pio2_chain(a, true);
            let (r1, lo1, q1) = reduce_pio2_chain(a, false);
            assert!(
                r0.to_bits() == r1.to_bits() && lo0.to_bits() == lo1.to_bits() && q0 == q1,
                "reduce_pio2(0x{b:08x})"
            );
        }
    }

    /// a's reductions by the shortcut and by the chain give the same
    /// quadrant and the same [`sin_kernel`] and [`cos_kernel`] bits, so
    /// `sin`, `cos` and `sin_cos` (functions of those and of x's sign) are
    /// the same either way.
    fn shortcut_agrees(a: f32) {
        let (r0, lo0, q0) = reduce_pio2_chain(a, true);
        let (r1, lo1, q1) = reduce_shortcut(a);
        assert!(
            q0 == q1
                && sin_kernel(r0, lo0).to_bits() == sin_kernel(r1, lo1).to_bits()
                && cos_kernel(r0, lo0).to_bits() == cos_kernel(r1, lo1).to_bits(),
            "reduction shortcut at {a:e} (0x{:08x}): chain ({r0:e}, {lo0:e}, {q0}), \
             shortcut ({r1:e}, {lo1:e}, {q1})",
            a.to_bits()
        );
    }

    /// The shortcut gives the chain's sin and cos at every float from
    /// 0.75 (below π/4, where k becomes 1) up to [`SHORTCUT_MAX`]
    /// (53 million, where the two reductions differ), on a stride below
    /// (where k = 0 and both return (a, 0)), and `reduce_pio2` takes it
    /// exactly below the bound.
    #[test]
    fn reduction_shortcut_agrees() {
        let from = 0.75f32.to_bits();
        for b in (0..from).step_by(101) {
            shortcut_agrees(f32::from_bits(b));
        }
        for b in from..SHORTCUT_MAX.to_bits() {
            shortcut_agrees(f32::from_bits(b));
        }
        let below = f32::from_bits(SHORTCUT_MAX.to_bits() - 1);
        assert_eq!(reduce_pio2(below), reduce_shortcut(below));
        assert_eq!(
            reduce_pio2(SHORTCUT_MAX),
            reduce_pio2_chain(SHORTCUT_MAX, true)
        );
    }

    /// The same at every float below [`SHORTCUT_MAX`] (release mode only,
    /// about a minute).
    #[test]
    #[ignore]
    fn exhaustive_reduction_shortcut() {
        for b in 0..SHORTCUT_MAX.to_bits() {
            shortcut_agrees(f32::from_bits(b));
        }
    }

    /// True for a signalling NaN (quiet bit clear).
    fn signalling(b: u32) -> bool {
        b & 0x7f80_0000 == 0x7f80_0000 && b & 0x007f_ffff != 0 && b & 0x0040_0000 == 0
    }

    /// `floor` is `f32::floor` on every 251st bit pattern and around every
    /// power of two and integer boundary that matters: ±0, ±½, ±1, 2²³
    /// and its neighbours, ±∞, quiet NaNs.
    #[test]
    fn floor_is_f32_floor() {
        let mut bits: Vec<u32> = (0..=u32::MAX).step_by(251).collect();
        for v in [
            0.0f32,
            0.5,
            1.0,
            1.5,
            2.0,
            8388607.5,
            8388608.0,
            16777216.0,
            f32::MAX,
        ] {
            for w in [v, -v] {
                let b = w.to_bits();
                bits.extend(b.saturating_sub(3)..=b.saturating_add(3));
            }
        }
        bits.extend([
            f32::INFINITY.to_bits(),
            f32::NEG_INFINITY.to_bits(),
            0x7fc0_0000,
            0xffc0_0001,
        ]);
        for b in bits.into_iter().filter(|&b| !signalling(b)) {
            let y = f32::from_bits(b);
            assert_eq!(floor(y).to_bits(), y.floor().to_bits(), "floor(0x{b:08x})");
        }
    }

    /// Every bit pattern but the signalling NaNs (release build: a few
    /// seconds): `floor` is `f32::floor`.
    #[test]
    #[ignore]
    fn exhaustive_floor() {
        for b in (0..=u32::MAX).filter(|&b| !signalling(b)) {
            let y = f32::from_bits(b);
            assert!(
                floor(y).to_bits() == y.floor().to_bits(),
                "floor(0x{b:08x})"
            );
        }
    }

    /// Every positive finite input of ln (release mode only).
    #[test]
    #[ignore]
    fn exhaustive_ln() {
        let mut l = Stats::new();
        l.sweep(ln, ref_ln, 1, 0x7f7f_ffff, 1);
        l.report("exhaustive ln", 1);
        for b in (0x7f80_0001..=u32::MAX).chain([0, 0x7f80_0000]) {
            let want = match b {
                0 | 0x8000_0000 => 0xff80_0000,
                0x7f80_0000 => 0x7f80_0000,
                _ => QNAN,
            };
            assert_eq!(ln(f32::from_bits(b)).to_bits(), want, "ln(0x{b:08x})");
        }
    }

    /// Every input of sin and cos (release mode only): ≤ 1 ULP on [−1e5, 1e5],
    /// the error printed up to 2.6e7, results in [−1, 1] for every finite
    /// input and NaN for the others.
    #[test]
    #[ignore]
    fn exhaustive_sin_cos() {
        let top = 1e5f32.to_bits();
        let sane = TRIG_SANE_MAX.to_bits();
        let (mut s, mut c) = (Stats::new(), Stats::new());
        let (mut s_mid, mut c_mid) = (Stats::new(), Stats::new());
        for b in 0..=u32::MAX {
            let x = f32::from_bits(b);
            let a = b & ABS_MASK;
            if a <= top {
                s.check(sin, ref_sin, x);
                c.check(cos, ref_cos, x);
            } else if a <= sane {
                s_mid.check(sin, ref_sin, x);
                c_mid.check(cos, ref_cos, x);
            } else if a < INF_BITS {
                let (vs, vc) = (sin(x), cos(x));
                assert!(
                    (-1.0..=1.0).contains(&vs) && (-1.0..=1.0).contains(&vc),
                    "x = {x:e}"
                );
            } else {
                assert_eq!(sin(x).to_bits(), QNAN);
                assert_eq!(cos(x).to_bits(), QNAN);
            }
        }
        s.report("exhaustive sin", 1);
        c.report("exhaustive cos", 1);
        s_mid.report("exhaustive sin, 1e5 < |x| <= 2.6e7", u64::MAX);
        c_mid.report("exhaustive cos, 1e5 < |x| <= 2.6e7", u64::MAX);
    }
}

// ---------------------------------------------------------------------------
// Fitting script (Python 3 + mpmath). It reproduces every EXP_Q*, LN_P*,
// SIN_S*, COS_C* and PIO2_* bit pattern above, and the weighted errors quoted.
// ---------------------------------------------------------------------------
//
// # python3 fit.py   (needs mpmath; about 15 s)
// from mpmath import mp, mpf, matrix, lu_solve
// import struct
// mp.prec = 160
//
// def f32(x):  # nearest f32 and its bits
//     with mp.workprec(24):
//         v = float(+mpf(x))
//     return mpf(v), struct.unpack('<I', struct.pack('<f', v))[0]
//
// def remez(f, w, a, b, pw, grid=3000):
//     # minimise max |w(x)·(Σ c_i x^pw_i − f(x))| on [a, b]
//     n = len(pw) + 1
//     xs = [(a+b)/2 - (b-a)/2*mp.cos(mp.pi*j/(n-1)) for j in range(n)]
//     xs = [x if abs(w(x)) > mpf('1e-30') else x + (b-a)/1000*(1 if x < b else -1) for x in xs]
//     gx = [a + (b-a)*mpf(i)/grid for i in range(grid+1)]
//     fg, wg, last = [f(x) for x in gx], [w(x) for x in gx], None
//     for _ in range(25):
//         A, y = matrix(n, n), matrix(n, 1)
//         for j, x in enumerate(xs):
//             for i, p in enumerate(pw): A[j, i] = x**p
//             A[j, n-1], y[j] = (-1)**j / w(x), f(x)
//         c = list(lu_solve(A, y))[:n-1]
//         ge = [wg[k]*(sum(ci*gx[k]**p for ci, p in zip(c, pw)) - fg[k]) for k in range(len(gx))]
//         ext, k = [], 0          # one extremum per run of constant sign
//         while k < len(gx):
//             if ge[k] == 0: k += 1; continue
//             s, best = ge[k] > 0, k
//             while k < len(gx) and (ge[k] == 0 or (ge[k] > 0) == s):
//                 if abs(ge[k]) > abs(ge[best]): best = k
//                 k += 1
//             ext.append(best)
//         while len(ext) > n:
//             ext.pop(0 if abs(ge[ext[0]]) < abs(ge[ext[-1]]) else -1)
//         if len(ext) < n: break
//         xs, m = [gx[i] for i in ext], max(abs(ge[i]) for i in ext)
//         if last is not None and abs(m - last) < m*mpf('1e-6'): break
//         last = m
//     return c
//
// def fit(name, f, w, a, b, pw):
//     fixed = []   # round the lowest-order coefficient, refit the rest, repeat
//     for i in range(len(pw)):
//         g = lambda x: f(x) - sum(cv*x**p for (cv, _), p in zip(fixed, pw))
//         fixed.append(f32(remez(g, w, a, b, pw[i:])[0]))
//     err = max(abs(w(x)*(sum(cv*x**p for (cv, _), p in zip(fixed, pw)) - f(x)))
//               for x in [a + (b-a)*mpf(i)/20000 for i in range(20001)])
//     print(name, 'weighted error 2^%.1f' % float(mp.log(err, 2)))
//     for (cv, bits), p in zip(fixed, pw): print('   x^%d: %-16s /* 0x%08x */' % (p, mp.nstr(cv, 8), bits))
//
// lim = lambda v0, F: (lambda x: v0 if x == 0 else F(x))
// R = mp.log(2)/2 + mpf('1e-4')
// fit('EXP_Q', lim(mpf(1)/2, lambda r: (mp.exp(r) - 1 - r)/r**2), lambda r: r**2/mp.exp(r), -R, R, [0, 1, 2, 3, 4])
// Z = ((mp.sqrt(2) - 1)/(mp.sqrt(2) + 1))**2 * (1 + mpf('1e-6'))
// fit('LN_P', lim(mpf(2)/3, lambda z: (2*mp.atanh(mp.sqrt(z))/mp.sqrt(z) - 2)/z), lambda z: z/2, mpf(0), Z, [0, 1, 2, 3])
// Z = mpf('0.8')**2
// fit('SIN_S', lim(-mpf(1)/6, lambda z: (mp.sin(mp.sqrt(z)) - mp.sqrt(z))/(mp.sqrt(z)*z)),
//     lim(mpf(0), lambda z: z*mp.sqrt(z)/mp.sin(mp.sqrt(z))), mpf(0), Z, [0, 1, 2, 3])
// fit('COS_C', lim(mpf(1)/24, lambda z: (mp.cos(mp.sqrt(z)) - 1 + z/2)/z**2), lambda z: z**2/mp.cos(mp.sqrt(z)), mpf(0), Z, [0, 1, 2, 3])
// # π/2 in byte-aligned chunks PIO2_1..PIO2_9 (bits of weight 2^-(8j-8) .. 2^-(8j-1))
// rem = mp.pi/2
// for j in range(1, 10):
//     q = mpf(2)**(1 - 8*j); c = mp.floor(rem/q)*q; rem -= c
//     print('PIO2_%d: %s /* 0x%08x */' % (j, mp.nstr(c, 8), f32(c)[1]))
// print('remainder', mp.nstr(rem, 3))
