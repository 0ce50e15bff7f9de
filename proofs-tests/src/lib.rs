//! Shared strategies for the property tests: random sparse binary features,
//! episodes and agent configurations, with their domains named.
//!
//! Failing inputs print as Rust (`Debug` of plain structs) so they can be
//! pasted into a regression test.

#![warn(missing_docs)]

use acrl_reference::forward::RecordedStep;
use proptest::prelude::*;

/// Feature-vector length used by the algebraic properties (small, so dense
/// sums are cheap, large enough for overlapping features).
pub const N_FEATURES: usize = 24;
/// Active features per state in the algebraic properties.
pub const N_ACTIVE: usize = 4;
/// Rewards, actions and weights are drawn from this range.
pub const VALUE_RANGE: std::ops::RangeInclusive<f64> = -2.0..=2.0;
/// Step sizes (already divided by the number of active features).
pub const ALPHA_RANGE: std::ops::RangeInclusive<f64> = 0.0..=0.5;
/// The paper's step-size factors (Section V).
pub const ALPHA_FACTORS: [f64; 9] = [1e-4, 5e-4, 1e-3, 5e-3, 1e-2, 5e-2, 0.1, 0.5, 1.0];
/// The paper's trace lengths τ = 1/(1 − λ) (Section V).
pub const TAU_GRID: [f64; 6] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];

/// Distinct active indices in `0..N_FEATURES`, sorted.
pub fn active_features() -> impl Strategy<Value = Vec<u32>> {
    proptest::sample::subsequence((0..N_FEATURES as u32).collect::<Vec<_>>(), N_ACTIVE)
}

/// A weight vector of length [`N_FEATURES`].
pub fn weights() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(VALUE_RANGE, N_FEATURES)
}

/// An episode of 1 to `max_len` transitions; the last s′ is terminal when
/// `terminal_end` is true, and no other is.
pub fn episode(
    max_len: usize,
    terminal_end: bool,
) -> impl Strategy<Value = Vec<RecordedStep<f64>>> {
    proptest::collection::vec(
        (active_features(), VALUE_RANGE, VALUE_RANGE),
        2..=max_len + 1,
    )
    .prop_map(move |states| {
        let n = states.len() - 1;
        (0..n)
            .map(|t| RecordedStep {
                x: states[t].0.clone(),
                a: states[t].1,
                r: states[t].2,
                x_next: if terminal_end && t == n - 1 {
                    None
                } else {
                    Some(states[t + 1].0.clone())
                },
            })
            .collect()
    })
}
