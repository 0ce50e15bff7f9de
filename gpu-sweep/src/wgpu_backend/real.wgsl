// real.wgsl: the comparisons of reference/src/real.rs, written out.
//
// WGSL's min/max/clamp differ from Rust's on ±0 and NaN, and `!=` is ordered,
// so these are spelled exactly as `Real::max_of`, `min_of`, `clamp_to` and
// `is_finite` are, with `select` and explicit comparisons.

// `if a > b { a } else { b }`: b when either is NaN, b on a tie.
fn max_of(a: f32, b: f32) -> f32 {
    return select(b, a, a > b);
}

// `if a < b { a } else { b }`: b when either is NaN, b on a tie.
fn min_of(a: f32, b: f32) -> f32 {
    return select(b, a, a < b);
}

// `min_of(max_of(x, lo), hi)`: NaN maps to lo.
fn clamp_to(x: f32, lo: f32, hi: f32) -> f32 {
    return min_of(max_of(x, lo), hi);
}

// Neither infinite nor NaN, from the bits (never a float comparison).
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

// A float from its bits at run time: non-finite values may not be written as
// WGSL const-expressions, so NaN and ±∞ come through this parameter.
fn from_bits(b: u32) -> f32 {
    return bitcast<f32>(b);
}
