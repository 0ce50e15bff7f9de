//! Tile coding without hashing, in RLPark's layout.
//!
//! The paper (Section V) uses "ten 10×10 tilings over the joint space of both
//! state variables, and a single constant feature": 1001 binary features of
//! which 11 are active. The robot (Section VI) uses five groups of ten
//! 10×10×10 tilings plus the constant: 50,001 features, 51 active. This module
//! implements both with the arithmetic of RLPark's `TileCodersNoHashing` over a
//! `BoundedBigPartitionFactory` without random shift (docs/departures.md):
//!
//! For one input with range `[lo, hi]`, resolution `r` and `n` tilings, tiling `k`:
//! ```text
//! offset = (hi − lo) / (r·n − n + 1)
//! min_k  = lo − k·offset
//! max_k  = min_k + (offset·n)·r
//! width  = (max_k − min_k) / r
//! margin = width · 0.0001
//! c      = trunc((clamp(x, min_k + margin, max_k − margin) − min_k) / width)
//! ```
//! The input is clamped per tiling (not to the problem's range), so any value,
//! however far outside the range, and NaN (which maps to the lowest tile) gets a
//! valid tile. The index of the active tile of tiling `k` in group `g` is
//! `base_g + k·Π r + c₀ + r₀·c₁ + r₀·r₁·c₂ + …` (first input fastest); the
//! constant feature, when present, is the last index. Active indices are listed
//! in group, then tiling order, the constant last — the order every sum over
//! active features runs in.

use crate::real::Real;

/// One joint tiling group: `n_tilings` offset tilings over the same inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct TilingGroup {
    /// Which entries of the observation this group tiles, in order (first fastest).
    pub inputs: Vec<usize>,
    /// Tiles per input dimension (the same in every dimension, as RLPark).
    pub resolution: u32,
    /// Number of offset tilings.
    pub n_tilings: u32,
}

/// Why a tile coder could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TileCoderError {
    /// A range with `hi ≤ lo` or a non-finite bound.
    BadRange {
        /// The input index.
        input: usize,
    },
    /// A group names an input that has no range.
    NoSuchInput {
        /// The group.
        group: usize,
        /// The missing input index.
        input: usize,
    },
    /// A group with no inputs, resolution 0 or no tilings.
    EmptyGroup {
        /// The group.
        group: usize,
    },
    /// A group's resolution is above 2³¹ − 1 (tile coordinates are `i32`).
    ResolutionTooLarge {
        /// The group.
        group: usize,
    },
    /// The features would not fit in a `u32` index.
    TooManyFeatures,
}

impl std::fmt::Display for TileCoderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::BadRange { input } => {
                write!(
                    f,
                    "tile coder input {input}: range must be finite with lo < hi"
                )
            }
            Self::NoSuchInput { group, input } => {
                write!(f, "tile coder group {group}: input {input} has no range")
            }
            Self::EmptyGroup { group } => write!(
                f,
                "tile coder group {group}: needs at least one input, resolution and tiling"
            ),
            Self::ResolutionTooLarge { group } => write!(
                f,
                "tile coder group {group}: resolution above 2^31 - 1 (tile coordinates are i32)"
            ),
            Self::TooManyFeatures => write!(f, "tile coder: more features than a u32 can index"),
        }
    }
}

impl std::error::Error for TileCoderError {}

/// The per-tiling, per-input partition bounds, precomputed in `R` exactly as
/// RLPark computes them.
#[derive(Clone, Debug)]
struct Partition<R> {
    min: R,
    max: R,
    width: R,
    margin: R,
}

impl<R: Real> Partition<R> {
    /// RLPark `BoundedBigPartitionFactory.createDiscretizer` (no random shift)
    /// and `AbstractPartition`'s interval width.
    fn new(lo: R, hi: R, resolution: u32, tiling: u32, n_tilings: u32) -> Self {
        let r = R::from_u32(resolution);
        let n = R::from_u32(n_tilings);
        let offset = (hi - lo) / R::from_u32(resolution * n_tilings - n_tilings + 1);
        let shift = R::from_u32(tiling) * offset;
        let span = (offset * n) * r;
        let min = lo - shift;
        let max = min + span;
        let width = (max - min) / r;
        let margin = width * R::from_f64(0.0001);
        Self {
            min,
            max,
            width,
            margin,
        }
    }

    /// RLPark `BoundedBigPartition.discretize`: the tile coordinate of `x`,
    /// as the module's formulas read; `group_indices` computes it from
    /// columns, and the tests check the two agree.
    #[cfg(test)]
    fn coordinate(&self, x: R, resolution: u32) -> u32 {
        let bounded = x.clamp_to(self.min + self.margin, self.max - self.margin);
        let c = ((bounded - self.min) / self.width).trunc_to_i64();
        // The margin keeps c inside [0, r) in exact arithmetic; the guard below
        // only matters for absurd ranges where rounding eats the margin.
        c.clamp(0, resolution as i64 - 1) as u32
    }
}

/// One group's partitions as columns in [`CHUNK`]s of tilings,
/// input-major (`chunks[d·n_chunks + c]`: input d, tilings c·CHUNK ..
/// (c+1)·CHUNK, past the last tiling padding), for
/// [`TileCoder::active_into`]'s loops over tilings.
#[derive(Clone, Debug)]
struct GroupColumns<R> {
    chunks: Vec<ColumnChunk<R>>,
    /// Chunks per input.
    n_chunks: usize,
    /// Per chunk, each of its tilings' first index within the group:
    /// k·tiles_per_tiling (wrapping, in the padding lanes).
    offsets: Vec<[u32; CHUNK]>,
}

/// [`CHUNK`] tilings' partitions of one input, as columns.
#[derive(Clone, Copy, Debug)]
struct ColumnChunk<R> {
    /// `min_k + margin`, the clamp's lower bound.
    lo: [R; CHUNK],
    /// `max_k − margin`, its upper bound.
    hi: [R; CHUNK],
    min: [R; CHUNK],
    width: [R; CHUNK],
}

impl<R: Real> GroupColumns<R> {
    fn new(group: &TilingGroup, partitions: &[Vec<Partition<R>>]) -> Self {
        let n_chunks = partitions.len().div_ceil(CHUNK);
        // Padding tilings clamp into [0, 0] and divide by 1: coordinate 0,
        // computed and then dropped.
        let chunks = (0..group.inputs.len())
            .flat_map(|d| {
                (0..n_chunks).map(move |c| {
                    let at = |l: usize| partitions.get(c * CHUNK + l).map(|tiling| &tiling[d]);
                    ColumnChunk {
                        lo: std::array::from_fn(|l| at(l).map_or(R::ZERO, |p| p.min + p.margin)),
                        hi: std::array::from_fn(|l| at(l).map_or(R::ZERO, |p| p.max - p.margin)),
                        min: std::array::from_fn(|l| at(l).map_or(R::ZERO, |p| p.min)),
                        width: std::array::from_fn(|l| at(l).map_or(R::ONE, |p| p.width)),
                    }
                })
            })
            .collect();
        let tiles_per_tiling = group.resolution.pow(group.inputs.len() as u32);
        let offsets = (0..n_chunks)
            .map(|c| {
                std::array::from_fn(|l| ((c * CHUNK + l) as u32).wrapping_mul(tiles_per_tiling))
            })
            .collect();
        Self {
            chunks,
            n_chunks,
            offsets,
        }
    }
}

/// Resolutions up to which [`group_indices`] truncates with
/// [`Real::trunc_small`] (2²², where its f32 version is still exact).
const SMALL_RESOLUTION: u32 = 1 << 22;

/// Tilings per pass of [`group_indices`]'s loops: one AVX2 vector of f32
/// (two of f64), no remainder loop.
const CHUNK: usize = 8;

/// Appends `group`'s active indices for `obs` to `out`, tiling by tiling:
/// `base + k·Π r + Σ_d stride_d·c_{k,d}`, c being [`Partition::coordinate`]'s
/// tile coordinate computed from the columns (the same clamp, subtraction,
/// division and truncation), [`CHUNK`] tilings at a time in loops the
/// compiler vectorises (with AVX2 where the machine has it). The sums are in
/// u32, exact because every index fits (wrapping only in the padding
/// lanes, which are dropped). The truncation goes to i32 (`trunc_to_i32`)
/// for huge resolutions, which clamped into `[0, r)` equals the i64
/// truncation clamped into it for every value; else through `trunc_small`:
/// the clamp maps every x (±∞ and NaN included) into the finite
/// [lo_k, hi_k] ⊂ [min_k, max_k], so the quotient lies in [0, r] up to
/// rounding, inside `trunc_small`'s exact range, whose truncation then
/// equals the i32 one.
// One lane index into five arrays reads plainer than a five-way zip.
#[allow(clippy::needless_range_loop)]
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn group_indices<R: Real>(
    out: &mut Vec<u32>,
    obs: &[R],
    group: &TilingGroup,
    columns: &GroupColumns<R>,
    base: u32,
) {
    let n = group.n_tilings as usize;
    let resolution = group.resolution;
    // Truncations in i32: |c| ≤ r + 1 < 2³¹ for the small resolutions,
    // where the i32 clamp is the i64 one and vectorises where i64
    // comparisons do not.
    let top = resolution as i32 - 1;
    for chunk in 0..columns.n_chunks {
        let start = chunk * CHUNK;
        let mut index = columns.offsets[chunk].map(|o| base.wrapping_add(o));
        let mut stride = 1u32;
        for (d, &input) in group.inputs.iter().enumerate() {
            let x = obs[input];
            let k = &columns.chunks[d * columns.n_chunks + chunk];
            if resolution > SMALL_RESOLUTION {
                for l in 0..CHUNK {
                    let bounded = x.clamp_to(k.lo[l], k.hi[l]);
                    let c = ((bounded - k.min[l]) / k.width[l]).trunc_to_i32();
                    index[l] = index[l].wrapping_add(stride.wrapping_mul(c.clamp(0, top) as u32));
                }
            } else {
                for l in 0..CHUNK {
                    let bounded = x.clamp_to(k.lo[l], k.hi[l]);
                    let c = ((bounded - k.min[l]) / k.width[l]).trunc_small() as i32;
                    index[l] = index[l].wrapping_add(stride.wrapping_mul(c.clamp(0, top) as u32));
                }
            }
            stride = stride.wrapping_mul(resolution);
        }
        // The whole chunk, then the padding lanes dropped: a copy of fixed
        // length, not a call to memcpy.
        out.extend_from_slice(&index);
        out.truncate(out.len() - (CHUNK - (n - start).min(CHUNK)));
    }
}

/// A tile coder: groups of joint tilings plus an optional constant feature.
#[derive(Clone, Debug)]
pub struct TileCoder<R> {
    groups: Vec<TilingGroup>,
    /// `partitions[g][k][d]`: group g, tiling k, d-th input of the group.
    partitions: Vec<Vec<Vec<Partition<R>>>>,
    /// The same partitions as columns, per group.
    columns: Vec<GroupColumns<R>>,
    /// First feature index of each group.
    bases: Vec<u32>,
    n_features: u32,
    bias: bool,
}

impl<R: Real> TileCoder<R> {
    /// A coder over inputs with the given `ranges` (`[lo, hi]` per input).
    pub fn new(
        ranges: &[(R, R)],
        groups: Vec<TilingGroup>,
        bias: bool,
    ) -> Result<Self, TileCoderError> {
        for (input, &(lo, hi)) in ranges.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(TileCoderError::BadRange { input });
            }
        }
        let mut partitions = Vec::with_capacity(groups.len());
        let mut bases = Vec::with_capacity(groups.len());
        let mut next: u64 = 0;
        for (g, group) in groups.iter().enumerate() {
            if group.inputs.is_empty() || group.resolution == 0 || group.n_tilings == 0 {
                return Err(TileCoderError::EmptyGroup { group: g });
            }
            if i32::try_from(group.resolution).is_err() {
                return Err(TileCoderError::ResolutionTooLarge { group: g });
            }
            // Before the partitions: their offsets take resolution × tilings
            // in u32, which fits when the features do.
            let tiles = (group.resolution as u64)
                .checked_pow(group.inputs.len() as u32)
                .and_then(|t| t.checked_mul(group.n_tilings as u64))
                .filter(|&t| t <= u64::from(u32::MAX))
                .ok_or(TileCoderError::TooManyFeatures)?;
            let mut per_tiling = Vec::with_capacity(group.n_tilings as usize);
            for k in 0..group.n_tilings {
                let mut per_input = Vec::with_capacity(group.inputs.len());
                for &input in &group.inputs {
                    let &(lo, hi) = ranges
                        .get(input)
                        .ok_or(TileCoderError::NoSuchInput { group: g, input })?;
                    per_input.push(Partition::new(lo, hi, group.resolution, k, group.n_tilings));
                }
                per_tiling.push(per_input);
            }
            partitions.push(per_tiling);
            bases.push(u32::try_from(next).map_err(|_| TileCoderError::TooManyFeatures)?);
            next += tiles;
        }
        let n_features = next + bias as u64;
        let n_features = u32::try_from(n_features).map_err(|_| TileCoderError::TooManyFeatures)?;
        let columns = groups
            .iter()
            .zip(&partitions)
            .map(|(group, p)| GroupColumns::new(group, p))
            .collect();
        Ok(Self {
            groups,
            partitions,
            columns,
            bases,
            n_features,
            bias,
        })
    }

    /// The paper's coder for a two-variable task: ten 10×10 tilings over both
    /// inputs jointly plus the constant feature (1001 features, 11 active).
    pub fn paper_2d(ranges: [(R, R); 2]) -> Self {
        let group = TilingGroup {
            inputs: vec![0, 1],
            resolution: 10,
            n_tilings: 10,
        };
        Self::new(&ranges, vec![group], true).expect("the paper's layout is valid")
    }

    /// The partition of input `input` (its position in the group) in tiling
    /// `tiling` of group `group`: `[min_k, max_k, width, margin]` of the
    /// module's formulas, for other implementations of the same arithmetic
    /// (the wgpu kernels).
    ///
    /// # Panics
    /// When an index is out of range.
    pub fn partition(&self, group: usize, tiling: usize, input: usize) -> [R; 4] {
        let p = &self.partitions[group][tiling][input];
        [p.min, p.max, p.width, p.margin]
    }

    /// Length of the feature vector.
    pub fn n_features(&self) -> usize {
        self.n_features as usize
    }

    /// Number of active features in every vector (tilings, plus 1 for the constant).
    pub fn n_active(&self) -> usize {
        self.groups
            .iter()
            .map(|g| g.n_tilings as usize)
            .sum::<usize>()
            + self.bias as usize
    }

    /// The groups this coder was built from.
    pub fn groups(&self) -> &[TilingGroup] {
        &self.groups
    }

    /// Whether the constant feature (last index) is included.
    pub fn has_bias(&self) -> bool {
        self.bias
    }

    /// Writes the active feature indices of `obs` into `out` (cleared first), in
    /// group, tiling order, the constant last.
    ///
    /// # Panics
    /// When `obs` is shorter than an input index a group uses.
    pub fn active_into(&self, obs: &[R], out: &mut Vec<u32>) {
        out.clear();
        for ((group, columns), &base) in self.groups.iter().zip(&self.columns).zip(&self.bases) {
            group_indices(out, obs, group, columns, base);
        }
        if self.bias {
            out.push(self.n_features - 1);
        }
    }

    /// [`TileCoder::active_into`] as the module's formulas read, one
    /// partition at a time (the tests compare the two).
    #[cfg(test)]
    fn active_by_definition(&self, obs: &[R]) -> Vec<u32> {
        let mut out = Vec::new();
        for (g, group) in self.groups.iter().enumerate() {
            let tiles_per_tiling = group.resolution.pow(group.inputs.len() as u32);
            for (k, parts) in self.partitions[g].iter().enumerate() {
                let mut index = 0u32;
                let mut stride = 1u32;
                for (d, &input) in group.inputs.iter().enumerate() {
                    index += stride * parts[d].coordinate(obs[input], group.resolution);
                    stride *= group.resolution;
                }
                out.push(self.bases[g] + k as u32 * tiles_per_tiling + index);
            }
        }
        if self.bias {
            out.push(self.n_features - 1);
        }
        out
    }

    /// The active feature indices of `obs`, as a new vector.
    pub fn active(&self, obs: &[R]) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.n_active());
        self.active_into(obs, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The column loops give the definition's indices: for the paper's
    /// coders (f32 and f64) and a 3-input group of odd sizes, at random bit
    /// patterns (NaN, ±∞, subnormals, huge values included), at values
    /// spread over and around each range, and at every tile boundary of
    /// every tiling and the floats next to it.
    #[test]
    fn column_loops_equal_the_definition() {
        fn check<R: Real>(coder: &TileCoder<R>, obs: &[R]) {
            let mut fast = Vec::new();
            coder.active_into(obs, &mut fast);
            assert_eq!(fast, coder.active_by_definition(obs), "at {obs:?}");
        }
        // SplitMix64.
        let mut state = 17u64;
        let mut next = move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let ranges = [(-1.2f32, 0.6), (-0.07, 0.07), (-3.0, 5.0)];
        let coders = [
            TileCoder::<f32>::paper_2d([ranges[0], ranges[1]]),
            TileCoder::new(
                &ranges,
                vec![TilingGroup {
                    inputs: vec![2, 0, 1],
                    resolution: 7,
                    n_tilings: 13,
                }],
                false,
            )
            .unwrap(),
            // Several groups, chunks of exactly 8 and of 1 tiling, and a
            // resolution above `SMALL_RESOLUTION` (the i32 truncation).
            TileCoder::new(
                &ranges,
                vec![
                    TilingGroup {
                        inputs: vec![1],
                        resolution: 5,
                        n_tilings: 1,
                    },
                    TilingGroup {
                        inputs: vec![0, 2],
                        resolution: 3,
                        n_tilings: 8,
                    },
                    TilingGroup {
                        inputs: vec![2],
                        resolution: 5_000_000,
                        n_tilings: 3,
                    },
                ],
                true,
            )
            .unwrap(),
        ];
        for coder in &coders {
            for _ in 0..20_000 {
                let obs: Vec<f32> = (0..3).map(|_| f32::from_bits(next() as u32)).collect();
                check(coder, &obs);
                let obs: Vec<f32> = ranges
                    .iter()
                    .map(|&(lo, hi)| {
                        lo + (hi - lo) * ((next() >> 40) as f32 / (1u64 << 24) as f32 * 1.4 - 0.2)
                    })
                    .collect();
                check(coder, &obs);
            }
            for (g, group) in coder.groups().iter().enumerate() {
                for k in 0..group.n_tilings as usize {
                    for (d, &input) in group.inputs.iter().enumerate() {
                        let [min, _, width, _] = coder.partition(g, k, d);
                        // Every boundary, or 200 of them for huge resolutions.
                        let step = (group.resolution / 200).max(1) as usize;
                        for c in (0..=group.resolution).step_by(step) {
                            let edge = min + width * c as f32;
                            for b in edge.to_bits().saturating_sub(2)..=edge.to_bits() + 2 {
                                let mut obs = [0.0f32, 0.0, 1.0];
                                obs[input] = f32::from_bits(b);
                                check(coder, &obs);
                            }
                        }
                    }
                }
            }
        }
        let coder = TileCoder::<f64>::paper_2d([(-1.2, 0.6), (-0.07, 0.07)]);
        for _ in 0..20_000 {
            let obs: Vec<f64> = (0..2).map(|_| f64::from_bits(next())).collect();
            check(&coder, &obs);
        }
    }

    #[test]
    fn paper_layout_has_1001_features_11_active() {
        let tc = TileCoder::<f64>::paper_2d([(-1.2, 0.6), (-0.07, 0.07)]);
        assert_eq!(tc.n_features(), 1001);
        assert_eq!(tc.n_active(), 11);
        let x = tc.active(&[-0.5, 0.0]);
        assert_eq!(x.len(), 11);
        assert_eq!(*x.last().unwrap(), 1000);
    }

    #[test]
    fn bad_ranges_and_groups_are_rejected() {
        let g = || TilingGroup {
            inputs: vec![0],
            resolution: 10,
            n_tilings: 10,
        };
        assert_eq!(
            TileCoder::<f32>::new(&[(1.0, 1.0)], vec![g()], true).unwrap_err(),
            TileCoderError::BadRange { input: 0 }
        );
        let missing = TilingGroup {
            inputs: vec![3],
            ..g()
        };
        assert_eq!(
            TileCoder::<f32>::new(&[(0.0, 1.0)], vec![missing], false).unwrap_err(),
            TileCoderError::NoSuchInput { group: 0, input: 3 }
        );
        let empty = TilingGroup {
            n_tilings: 0,
            ..g()
        };
        assert_eq!(
            TileCoder::<f32>::new(&[(0.0, 1.0)], vec![empty], false).unwrap_err(),
            TileCoderError::EmptyGroup { group: 0 }
        );
        // Resolutions past i32 are refused, not a panic in the clamp; the
        // largest one allowed codes both ends of the range.
        let at = |resolution, n_tilings| TilingGroup {
            inputs: vec![0],
            resolution,
            n_tilings,
        };
        assert_eq!(
            TileCoder::<f32>::new(&[(0.0, 1.0)], vec![g(), at(1 << 31, 1)], false).unwrap_err(),
            TileCoderError::ResolutionTooLarge { group: 1 }
        );
        let widest = TileCoder::<f32>::new(&[(0.0, 1.0)], vec![at(i32::MAX as u32, 1)], false)
            .expect("2^31 - 1 fits");
        assert_eq!(widest.active(&[0.0]), vec![0]);
        assert_eq!(widest.active(&[1.0]), vec![i32::MAX as u32 - 1]);
        // Resolution × tilings past u32 is too many features, found before
        // any u32 product of the two could overflow.
        assert_eq!(
            TileCoder::<f32>::new(&[(0.0, 1.0)], vec![at(70_000, 70_000)], false).unwrap_err(),
            TileCoderError::TooManyFeatures
        );
    }
}
