// tiles.wgsl: the paper's tile coder (reference/src/tiles.rs, `paper_2d`):
// ten 10×10 tilings over both inputs plus the constant feature, 1001
// features, 11 active, in tiling order with the constant last.
//
// The partition bounds (min, max, width, margin of every tiling and input)
// are computed on the host with the reference's own arithmetic and passed in
// `TaskConsts` (layout.rs); only `coordinate` runs here.

const TILINGS: u32 = 10u;
const RESOLUTION: u32 = 10u;
const TILES_PER_TILING: u32 = 100u;
const BIAS_FEATURE: u32 = 1000u;

// One tiling's partition of one input (tiles.rs `Partition`).
struct Partition {
    min: f32,
    max: f32,
    width: f32,
    margin: f32,
}

// `Partition::coordinate`: clamp inside the tiling, truncate, guard.
fn tile_coordinate(p: Partition, x: f32) -> u32 {
    let bounded = clamp_to(x, p.min + p.margin, p.max - p.margin);
    // Finite and within a few tiles of [0, 10): the cast truncates exactly
    // as Rust's `as i64` does; the guard is `c.clamp(0, r - 1)`.
    let c = i32((bounded - p.min) / p.width);
    let hi = select(c, i32(RESOLUTION) - 1, c > i32(RESOLUTION) - 1);
    return u32(select(hi, 0, c < 0));
}

// The active feature of tiling k for observation (o0, o1): first input fastest.
fn tile_index(p0: Partition, p1: Partition, k: u32, o0: f32, o1: f32) -> u32 {
    let c0 = tile_coordinate(p0, o0);
    let c1 = tile_coordinate(p1, o1);
    return k * TILES_PER_TILING + (c0 + RESOLUTION * c1);
}
