//! [`Real`]: one algorithm, two arithmetics.
//!
//! Every equation in this crate is written once, generic over `R: Real`:
//! - `f32` uses [`crate::detmath`] for `exp`, `ln`, `sin`, `cos` — built from
//!   `+ − × ÷`, `sqrt`, `floor` and bit casts only, so that a WGSL twin can match
//!   it bit for bit (the arithmetic contract of DETERMINISM.md);
//! - `f64` uses the standard library's math, for cross-checking f64
//!   implementations such as RLPark. It is never compared against a GPU.
//!
//! Comparisons that IEEE 754 and WGSL disagree on (min/max on ±0 and NaN) are
//! written out explicitly as [`Real::max_of`] and [`Real::min_of`], and NaN
//! tests as [`Real::is_finite`], so that both languages evaluate the same
//! expression.

use crate::detmath::lanes::LANES;
use std::fmt::{Debug, Display, LowerExp};
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A floating-point type the reference can compute in: `f32` (deterministic,
/// GPU-matchable) or `f64` (std math).
pub trait Real:
    Copy
    + Debug
    + Display
    + LowerExp
    + Default
    + PartialEq
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// The largest argument [`Real::exp`] is given by the policy's exponent
    /// guard: `exp(EXP_GUARD)` is finite with room to spare (f32: 80, f64: 700).
    const EXP_GUARD: Self;
    /// The type's name as the trace format spells it: `"f32"` or `"f64"`.
    const NAME: &'static str;
    /// Trace entries smaller in magnitude than this are set to 0 (see
    /// `agent`, point 2): f32 2⁻¹⁰⁰ ≈ 7.9e-31, f64 2⁻⁹⁶⁰ ≈ 1.1e-289. It sits
    /// far enough above the smallest normal number (2⁻¹²⁶, 2⁻¹⁰²²) that a
    /// trace entry times any step factor ≥ 2⁻²⁶ (f32) or 2⁻⁶² (f64) is still a
    /// normal number, so the update loops never compute with subnormals.
    const TRACE_FLOOR: Self;
    /// The largest value below [`Real::TRACE_FLOOR`]: |e| < floor exactly
    /// when |e| ≤ this, so one `≤` comparison can stand for the floor's `<`.
    const BELOW_TRACE_FLOOR: Self;
    /// The stored fraction bits of the format (f32: 23, f64: 52).
    const FRACTION_BITS: u32;

    /// The nearest value of this type to `x` (round to nearest, ties to even).
    fn from_f64(x: f64) -> Self;
    /// The exact value as an f64.
    fn to_f64(self) -> f64;
    /// `x` converted exactly (callers keep |x| < 2^24 for f32).
    fn from_u32(x: u32) -> Self;
    /// A uniform variate strictly inside (0, 1) from 32 random bits.
    ///
    /// f32: `((bits >> 9) + 0.5) · 2⁻²³`; f64: `(bits + 0.5) · 2⁻³²`. Both are
    /// exact (the f32 sum needs 24 significant bits), never 0 and never 1.
    fn unit_open(bits: u32) -> Self;
    /// eˣ (f32: [`crate::detmath::exp`]).
    fn exp(self) -> Self;
    /// ln x (f32: [`crate::detmath::ln`]).
    fn ln(self) -> Self;
    /// sin x (f32: [`crate::detmath::sin`]).
    fn sin(self) -> Self;
    /// cos x (f32: [`crate::detmath::cos`]).
    fn cos(self) -> Self;
    /// (sin x, cos x), the same bits as [`Real::sin`] and [`Real::cos`]
    /// (f32: [`crate::detmath::sin_cos`], one argument reduction for both).
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// [`Real::ln`] of [`LANES`] values, the same bits (f32:
    /// [`crate::detmath::lanes::ln`], which vectorises).
    #[inline(always)]
    fn ln_lanes(x: [Self; LANES]) -> [Self; LANES] {
        x.map(Self::ln)
    }
    /// [`Real::cos`] of [`LANES`] values, the same bits (f32:
    /// [`crate::detmath::lanes::cos`], which vectorises).
    #[inline(always)]
    fn cos_lanes(x: [Self; LANES]) -> [Self; LANES] {
        x.map(Self::cos)
    }
    /// √x, correctly rounded (IEEE 754; WGSL's `sqrt` on lavapipe agrees).
    fn sqrt(self) -> Self;
    /// ⌊x⌋.
    fn floor(self) -> Self;
    /// |x| (clears the sign bit).
    fn abs(self) -> Self;
    /// True when x is neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// The bits, widened to u64 (f32: `to_bits() as u64`).
    fn bits(self) -> u64;
    /// The value whose bit pattern is `bits` (the low 32 bits for f32):
    /// [`Real::bits`]'s inverse.
    fn from_bits(bits: u64) -> Self;
    /// Truncation toward zero to an integer, for in-range, finite inputs.
    fn trunc_to_i64(self) -> i64;
    /// Truncation toward zero to an `i32`, saturating at its bounds, NaN to
    /// 0 (Rust's `as`): clamped into any range inside `i32`, the same as
    /// [`Real::trunc_to_i64`] clamped into it, for every input; and it
    /// vectorises on AVX2, where the conversion to i64 does not.
    fn trunc_to_i32(self) -> i32;
    /// `trunc(x)` as an integer for x in [0, 2²²] (f32; [0, 2⁵¹] for f64),
    /// by float operations that vectorise: truncate, add 2²³ (2⁵²), read
    /// the integer from the low bits of the sum. Every x in (−1, 0) gives 0
    /// and every x in (−2²³, −1] a negative value (so clamping into [0, r)
    /// gives 0, as for `trunc_to_i32`), every x from 2²³ on, +∞ included,
    /// one at least 2²³. NaN and x ≤ −2²³ give meaningless values: callers exclude them
    /// (the tile coder clamps its input into a finite range first).
    fn trunc_small(self) -> i64;

    /// `if a > b { a } else { b }`: the larger of two values, written out so that
    /// WGSL evaluates the same thing (`b` when either is NaN, `b` on a tie).
    #[inline]
    fn max_of(self, b: Self) -> Self {
        if self > b { self } else { b }
    }
    /// `if a < b { a } else { b }`: the smaller of two values, written out
    /// (`b` when either is NaN, `b` on a tie).
    #[inline]
    fn min_of(self, b: Self) -> Self {
        if self < b { self } else { b }
    }
    /// `x` clamped to `[lo, hi]` as `min_of(max_of(x, lo), hi)`: NaN maps to `lo`.
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        self.max_of(lo).min_of(hi)
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const EXP_GUARD: Self = 80.0;
    const NAME: &'static str = "f32";
    const TRACE_FLOOR: Self = f32::from_bits(0x0d80_0000); // 2^-100
    const BELOW_TRACE_FLOOR: Self = f32::from_bits(0x0d7f_ffff);
    const FRACTION_BITS: u32 = 23;

    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn from_u32(x: u32) -> Self {
        x as f32
    }
    #[inline]
    fn unit_open(bits: u32) -> Self {
        // 23 bits plus the half fit f32's 24-bit significand exactly; the
        // half keeps the value off 0 and off 1.
        ((bits >> 9) as f32 + 0.5) * (1.0 / 8_388_608.0)
    }
    #[inline]
    fn exp(self) -> Self {
        crate::detmath::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        crate::detmath::ln(self)
    }
    #[inline]
    fn sin(self) -> Self {
        crate::detmath::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        crate::detmath::cos(self)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        crate::detmath::sin_cos(self)
    }
    #[inline(always)]
    fn ln_lanes(x: [Self; LANES]) -> [Self; LANES] {
        crate::detmath::lanes::ln(x)
    }
    #[inline(always)]
    fn cos_lanes(x: [Self; LANES]) -> [Self; LANES] {
        crate::detmath::lanes::cos(x)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline]
    fn floor(self) -> Self {
        f32::floor(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    fn bits(self) -> u64 {
        self.to_bits() as u64
    }
    #[inline]
    fn from_bits(bits: u64) -> Self {
        f32::from_bits(bits as u32)
    }
    #[inline]
    fn trunc_to_i64(self) -> i64 {
        self as i64
    }
    #[inline]
    fn trunc_to_i32(self) -> i32 {
        self as i32
    }
    #[inline]
    fn trunc_small(self) -> i64 {
        let shifted = self.trunc() + 8_388_608.0;
        i64::from((shifted.to_bits() as i32).wrapping_sub(0x4b00_0000))
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const EXP_GUARD: Self = 700.0;
    const NAME: &'static str = "f64";
    const TRACE_FLOOR: Self = f64::from_bits(0x03f0_0000_0000_0000); // 2^-960
    const BELOW_TRACE_FLOOR: Self = f64::from_bits(0x03ef_ffff_ffff_ffff);
    const FRACTION_BITS: u32 = 52;

    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn from_u32(x: u32) -> Self {
        x as f64
    }
    #[inline]
    fn unit_open(bits: u32) -> Self {
        (bits as f64 + 0.5) * (1.0 / 4_294_967_296.0)
    }
    #[inline]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn floor(self) -> Self {
        f64::floor(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn bits(self) -> u64 {
        self.to_bits()
    }
    #[inline]
    fn from_bits(bits: u64) -> Self {
        f64::from_bits(bits)
    }
    #[inline]
    fn trunc_to_i64(self) -> i64 {
        self as i64
    }
    #[inline]
    fn trunc_to_i32(self) -> i32 {
        self as i32
    }
    #[inline]
    fn trunc_small(self) -> i64 {
        let shifted = self.trunc() + 4_503_599_627_370_496.0;
        (shifted.to_bits() as i64).wrapping_sub(0x4330_0000_0000_0000)
    }
}

#[cfg(test)]
mod tests {
    use super::Real;

    /// `trunc_small` is the truncation on its range, and on the values
    /// around it as documented, for both types.
    #[test]
    fn trunc_small_truncates_where_documented() {
        let top = (1u32 << 22) as f32;
        for b in (0..=top.to_bits())
            .step_by(101)
            .chain([0, 1, top.to_bits()])
        {
            let x = f32::from_bits(b);
            assert_eq!(x.trunc_small(), i64::from(x.trunc_to_i32()), "{x:e}");
        }
        for x in [-0.0f32, -1e-30, -0.5, -0.999_999_94] {
            assert_eq!(x.trunc_small(), 0, "{x:e}");
        }
        for x in [-1.0f32, -1.5, -1000.0, -8_388_607.0] {
            assert!(x.trunc_small() < 0, "{x:e}");
        }
        for x in [8_388_608.0f32, 1e9, f32::MAX, f32::INFINITY] {
            assert!(x.trunc_small() >= 1 << 23, "{x:e}");
        }
        for x in [0.0f64, 0.5, 1.0, 2.999, 1e6 + 0.25, (1u64 << 51) as f64] {
            assert_eq!(x.trunc_small(), x.trunc_to_i64(), "{x:e}");
        }
        for x in [-0.0f64, -0.75] {
            assert_eq!(x.trunc_small(), 0);
        }
        for x in [-1.0f64, -1e12] {
            assert!(x.trunc_small() < 0);
        }
        assert!(f64::INFINITY.trunc_small() >= 1 << 52);
    }

    #[test]
    fn unit_open_never_reaches_zero_or_one() {
        for bits in [0u32, 1, 255, 256, u32::MAX - 1, u32::MAX] {
            let a = <f32 as Real>::unit_open(bits);
            let b = <f64 as Real>::unit_open(bits);
            assert!(a > 0.0 && a < 1.0, "f32 unit_open({bits:#x}) = {a}");
            assert!(b > 0.0 && b < 1.0, "f64 unit_open({bits:#x}) = {b}");
        }
    }

    #[test]
    fn trace_floors_are_the_documented_powers_of_two() {
        assert_eq!(<f32 as Real>::TRACE_FLOOR, 2f32.powi(-100));
        assert_eq!(<f64 as Real>::TRACE_FLOOR, 2f64.powi(-960));
    }

    #[test]
    fn below_trace_floor_is_the_float_just_below_it() {
        assert_eq!(<f32 as Real>::BELOW_TRACE_FLOOR.next_up(), f32::TRACE_FLOOR);
        assert_eq!(<f64 as Real>::BELOW_TRACE_FLOOR.next_up(), f64::TRACE_FLOOR);
    }

    #[test]
    fn max_of_and_min_of_pick_the_second_on_nan_and_ties() {
        assert_eq!(f32::NAN.max_of(1.0), 1.0);
        assert_eq!(f32::NAN.min_of(1.0), 1.0);
        assert_eq!(0.0f32.max_of(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(f64::NAN.clamp_to(-1.0, 1.0), -1.0);
    }
}
