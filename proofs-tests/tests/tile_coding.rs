//! The tile coder's claims (Section V): exactly 11 of 1001 features active,
//! indices in range and one per tiling, constant norm, nearby points sharing
//! tiles in proportion to their distance, and clamping outside the ranges.

use acrl_reference::tiles::{TileCoder, TilingGroup};
use proptest::prelude::*;

const CAR: [(f64, f64); 2] = [(-1.2, 0.6), (-0.07, 0.07)];
const N_TILINGS: usize = 10;
const RESOLUTION: f64 = 10.0;

fn coder() -> TileCoder<f64> {
    TileCoder::paper_2d(CAR)
}

/// A point well inside both ranges (away from the clamping margins).
fn inside() -> impl Strategy<Value = [f64; 2]> {
    (-1.1..0.5f64, -0.06..0.06f64).prop_map(|(p, v)| [p, v])
}

fn shared(a: &[u32], b: &[u32]) -> usize {
    // Tiling k's index lies in [100k, 100k + 100): compare tiling by tiling.
    a.iter()
        .zip(b)
        .take(N_TILINGS)
        .filter(|(x, y)| x == y)
        .count()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn prop_exactly_one_tile_per_tiling_plus_bias(p in -10.0..10.0f64, v in -1.0..1.0f64) {
        let tc = coder();
        let x = tc.active(&[p, v]);
        prop_assert_eq!(x.len(), 11);
        for (k, &i) in x.iter().take(N_TILINGS).enumerate() {
            prop_assert!((100 * k as u32..100 * k as u32 + 100).contains(&i), "tiling {k}: index {i}");
        }
        prop_assert_eq!(x[10], 1000);
        // Binary features, all distinct: ‖x‖² = 11 whatever the state.
        let mut sorted = x.clone();
        sorted.dedup();
        prop_assert_eq!(sorted.len(), 11);
    }

    /// The tilings' boundaries along one input together form a grid of
    /// spacing w/n (w the tile width), one boundary per tiling per tile: two
    /// points d apart along that input (d < w) straddle ⌊d/(w/n)⌋ or
    /// ⌈d/(w/n)⌉ boundaries, each in a different tiling, and share every other
    /// tiling's tile.
    #[test]
    fn prop_nearby_points_share_tiles_in_proportion_to_distance(
        s in inside(),
        axis in 0usize..2,
        frac in 0.0..0.99f64,
    ) {
        let tc = coder();
        let (lo, hi) = CAR[axis];
        let offset = (hi - lo) / (RESOLUTION * N_TILINGS as f64 - N_TILINGS as f64 + 1.0);
        let width = offset * N_TILINGS as f64;
        let d = frac * width;
        let mut t = s;
        t[axis] += d;
        prop_assume!(t[axis] < hi - 0.05 * (hi - lo));
        let n_shared = shared(&tc.active(&s), &tc.active(&t));
        let crossings = d / offset;
        let lo_shared = N_TILINGS as f64 - crossings.ceil();
        let hi_shared = N_TILINGS as f64 - crossings.floor();
        prop_assert!(
            (lo_shared..=hi_shared).contains(&(n_shared as f64)),
            "d = {d:e} ({crossings:.3} spacings): {n_shared} shared tilings, expected {lo_shared}..={hi_shared}"
        );
    }

    /// Far outside the ranges every tiling clamps to its edge tile: any two
    /// points beyond every tiling's extent on the same side share all tiles.
    #[test]
    fn prop_points_beyond_the_ranges_clamp_to_the_edge_tiles(
        far in 1.0..1e12f64,
        farther in 1.0..1e12f64,
        v in -0.07..0.07f64,
    ) {
        let tc = coder();
        let beyond = |k: f64| [0.6 + 1.8 + k, v];
        prop_assert_eq!(tc.active(&beyond(far)), tc.active(&beyond(farther)));
        let below = |k: f64| [-1.2 - 1.8 - k, v];
        prop_assert_eq!(tc.active(&below(far)), tc.active(&below(farther)));
    }
}

#[test]
fn nan_and_infinities_get_valid_tiles() {
    let tc = coder();
    for obs in [
        [f64::NAN, 0.0],
        [f64::INFINITY, f64::NEG_INFINITY],
        [0.0, f64::NAN],
    ] {
        let x = tc.active(&obs);
        assert_eq!(x.len(), 11);
        assert!(x.iter().all(|&i| (i as usize) < tc.n_features()));
    }
}

#[test]
fn robot_layout_has_50001_features_51_active() {
    // Five groups of ten 10×10×10 tilings over (ẋ, i, a) at lags 0…4 (Section VI).
    let ranges: Vec<(f32, f32)> = (0..15).map(|_| (-1.0, 1.0)).collect();
    let groups = (0..5)
        .map(|k| TilingGroup {
            inputs: vec![3 * k, 3 * k + 1, 3 * k + 2],
            resolution: 10,
            n_tilings: 10,
        })
        .collect();
    let tc = TileCoder::new(&ranges, groups, true).unwrap();
    assert_eq!(tc.n_features(), 50_001);
    assert_eq!(tc.n_active(), 51);
    let obs: Vec<f32> = (0..15).map(|i| (i as f32 * 0.37).sin()).collect();
    let x = tc.active(&obs);
    assert_eq!(x.len(), 51);
    for (j, &i) in x.iter().take(50).enumerate() {
        assert!(
            (1000 * j as u32..1000 * j as u32 + 1000).contains(&i),
            "tiling {j}: index {i}"
        );
    }
    assert_eq!(x[50], 50_000);
}
