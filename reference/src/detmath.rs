//! Deterministic f32 math (PLACEHOLDER: being replaced by the detmath implementation).
//!
//! exp, ln, sin, cos written with `+ − × ÷`, `sqrt`, `floor` and bit casts only.

/// eˣ.
pub fn exp(x: f32) -> f32 {
    (x as f64).exp() as f32
}
/// ln x.
pub fn ln(x: f32) -> f32 {
    (x as f64).ln() as f32
}
/// sin x.
pub fn sin(x: f32) -> f32 {
    (x as f64).sin() as f32
}
/// cos x.
pub fn cos(x: f32) -> f32 {
    (x as f64).cos() as f32
}
