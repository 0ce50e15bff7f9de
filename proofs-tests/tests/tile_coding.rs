//! The tile coder's claims (Section V): exactly 11 of 1001 features active,
//! indices in range and one per tiling, constant norm, nearby points sharing
//! tiles in proportion to their distance, and clamping outside the ranges.
//! On ranges entirely below zero and entirely above zero, every index is
//! checked against the module's formula evaluated here in integer arithmetic
//! (ranges chosen so that the offset, the tiling shifts and the tile widths are
//! integers): the per-tiling clamp's bounds change sign with the range, and a
//! mutated clamp that is harmless on ranges straddling zero is not here.
//! On ranges so far from zero that the margin rounds away, the integer clamp
//! of the coordinate to [0, r) is what keeps indices in their tiling.
//!
//! Seen to fail (reference/src/tiles.rs mutated by hand, then reverted):
//! `max − margin` → `max / margin` (only the all-negative tests catch it),
//! `min + margin` → `min / margin` (only the all-positive test), `r − 1` →
//! `r + 1` or `r / 1` in the integer clamp (only the absurd-range test).
//! Equivalent, and so surviving: `max + margin`, `min − margin` and a lower
//! integer bound of −1 (truncation toward zero and the integer clamp give the
//! same edge tiles).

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

/// The paper's layout (ten 10×10 tilings, constant last) over `ranges`,
/// whose offsets (hi − lo)/(10·10 − 10 + 1) are integers.
fn integer_coder(ranges: [(f64, f64); 2]) -> TileCoder<f64> {
    TileCoder::paper_2d(ranges)
}

/// The active indices of (n0 + ½, n1 + ½), from the module's formula in
/// integer arithmetic, doubled so that the half-integers are integers:
/// min_k = lo − k·offset, width = 10·offset, c = clamp(⌊(x − min_k)/width⌋, 0, 9),
/// index = 100k + c₀ + 10·c₁, constant 1000. (x is a half-integer and every
/// tile boundary an integer, so no point lies within the margin of a
/// boundary, and the margin clamp gives the edge tile exactly when the
/// unclamped coordinate is out of [0, 9].)
fn expected(ranges: [(i64, i64); 2], n: [i64; 2]) -> Vec<u32> {
    let mut out = Vec::new();
    for k in 0..N_TILINGS as i64 {
        let mut index = 0;
        let mut stride = 1;
        for d in 0..2 {
            let (lo, hi) = ranges[d];
            let offset = (hi - lo) / 91;
            assert_eq!(offset * 91, hi - lo, "an integer offset");
            let twice_x = 2 * n[d] + 1;
            let twice_min = 2 * (lo - k * offset);
            let twice_width = 2 * 10 * offset;
            let c = (twice_x - twice_min).div_euclid(twice_width).clamp(0, 9);
            index += stride * c;
            stride *= 10;
        }
        out.push((100 * k + index) as u32);
    }
    out.push(1000);
    out
}

/// Offsets 1 and 2; every tiling's extent [min_k, max_k] lies below zero
/// (max_k = lo + 100·offset − k·offset ≤ −91).
const NEGATIVE: [(i64, i64); 2] = [(-191, -100), (-400, -218)];
/// The mirror image: every min_k = lo − k·offset ≥ 91 lies above zero.
const POSITIVE: [(i64, i64); 2] = [(100, 191), (218, 400)];

fn as_f64(r: [(i64, i64); 2]) -> [(f64, f64); 2] {
    r.map(|(lo, hi)| (lo as f64, hi as f64))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    /// All-negative ranges: points inside, near every tiling's ends and
    /// beyond either end (up to ~2.5 ranges outside, and up to 0).
    #[test]
    fn prop_indices_on_an_all_negative_range_follow_the_formula(
        n0 in -420i64..0,
        n1 in -850i64..0,
    ) {
        let tc = integer_coder(as_f64(NEGATIVE));
        let x = tc.active(&[n0 as f64 + 0.5, n1 as f64 + 0.5]);
        prop_assert_eq!(x, expected(NEGATIVE, [n0, n1]));
    }

    /// The mirror image: all-positive ranges.
    #[test]
    fn prop_indices_on_an_all_positive_range_follow_the_formula(
        n0 in 0i64..420,
        n1 in 0i64..850,
    ) {
        let tc = integer_coder(as_f64(POSITIVE));
        let x = tc.active(&[n0 as f64 + 0.5, n1 as f64 + 0.5]);
        prop_assert_eq!(x, expected(POSITIVE, [n0, n1]));
    }
}

/// Every tile of every tiling is reached on the all-negative range, and the
/// edge tiles hold beyond the ends (infinities included): the formula's
/// clamp, not an accident of the sampled points.
#[test]
fn all_negative_range_reaches_every_tile_and_clamps_at_both_ends() {
    let tc = integer_coder(as_f64(NEGATIVE));
    let mut seen = vec![false; 1000];
    for n0 in -202..-99 {
        for n1 in (-420..-217).step_by(2) {
            let x = tc.active(&[n0 as f64 + 0.5, n1 as f64 + 0.5]);
            assert_eq!(x, expected(NEGATIVE, [n0, n1]), "({n0}.5, {n1}.5)");
            for &i in &x[..N_TILINGS] {
                seen[i as usize] = true;
            }
        }
    }
    assert!(seen.iter().all(|&s| s), "some tile never active");
    let low = tc.active(&[f64::NEG_INFINITY, f64::NEG_INFINITY]);
    let high = tc.active(&[f64::INFINITY, f64::INFINITY]);
    for k in 0..N_TILINGS as u32 {
        assert_eq!(low[k as usize], 100 * k, "tiling {k}, −∞");
        assert_eq!(high[k as usize], 100 * k + 99, "tiling {k}, +∞");
    }
}

/// A range so far from zero that the margin is below half an ulp of the
/// bounds (RLPark's margin is 10⁻⁴ of a tile): the clamp to the tile
/// coordinates [0, r) is then all that keeps +∞ and huge inputs in their
/// tiling's block of indices.
#[test]
fn absurd_ranges_keep_every_index_in_its_tiling() {
    for (lo, hi) in [
        (1e20, 1e20 + 131072.0),
        (-1e20 - 131072.0, -1e20),
        (1e300, 1.0000001e300),
    ] {
        let tc = TileCoder::<f64>::paper_2d([(lo, hi), (lo, hi)]);
        for v in [
            f64::INFINITY,
            f64::NEG_INFINITY,
            hi,
            lo,
            f64::MAX,
            f64::MIN,
            hi + (hi - lo) * 10.0,
        ] {
            let x = tc.active(&[v, v]);
            for (k, &i) in x.iter().take(N_TILINGS).enumerate() {
                assert!(
                    (100 * k as u32..100 * k as u32 + 100).contains(&i),
                    "range ({lo:e}, {hi:e}), x = {v:e}, tiling {k}: index {i}"
                );
            }
        }
    }
}
