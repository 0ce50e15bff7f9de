//! The paper's robot features (Section VI): ten 10×10×10 tilings over each
//! ⟨ẋ_{t−k}, i_{t−k}, a_{t−k−1}⟩, k = 0…4, plus a constant feature: 50,001
//! binary features of which exactly 51 are active.
//!
//! Group k tiles observation entries 3k, 3k+1, 3k+2 (ẋ fastest) with
//! [`acrl_reference::tiles::TileCoder`]'s RLPark layout: group k's tiles are
//! indices 10,000·k … 10,000·k + 9,999, the constant is index 50,000.

use acrl_reference::Real;
use acrl_reference::tiles::{TileCoder, TilingGroup};

use super::{HISTORY, Robot};
use crate::Environment;

/// Tilings per history offset.
pub const TILINGS: u32 = 10;
/// Tiles per dimension.
pub const RESOLUTION: u32 = 10;
/// The number of features, 5 × 10 × 10³ + 1.
pub const N_FEATURES: usize = 50_001;
/// The number of active features, 5 × 10 + 1.
pub const N_ACTIVE: usize = 51;

/// The robot's tile coder over `robot`'s observation ranges.
pub fn tile_coder<R: Real>(robot: &Robot<R>) -> TileCoder<R> {
    let groups = (0..HISTORY)
        .map(|k| TilingGroup {
            inputs: vec![3 * k, 3 * k + 1, 3 * k + 2],
            resolution: RESOLUTION,
            n_tilings: TILINGS,
        })
        .collect();
    TileCoder::new(&robot.observation_ranges(), groups, true)
        .expect("the robot's ranges are finite and ordered and its groups non-empty")
}
