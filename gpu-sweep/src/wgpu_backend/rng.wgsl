// rng.wgsl: the WGSL twin of reference/src/rng.rs: Threefry-2x32-20 and
// the Box–Muller Gaussian, in the same order.
//
// The 20 rounds are written out (five blocks of four rounds, each followed by
// its key injection) so that no loop counts against llvmpipe's limit.

const TF_PARITY32: u32 = 0x1bd11bdau;

fn tf_rotl(x: u32, n: u32) -> u32 {
    return (x << n) | (x >> (32u - n));
}

// Four rounds with rotations a, b, c, d, then key injection number s:
// x0 += ks[s % 3]; x1 += ks[(s + 1) % 3]; x1 += s.
fn tf_block(x: vec2<u32>, a: u32, b: u32, c: u32, d: u32, k0: u32, k1: u32, s: u32) -> vec2<u32> {
    var x0 = x.x;
    var x1 = x.y;
    x0 = x0 + x1; x1 = tf_rotl(x1, a); x1 = x1 ^ x0;
    x0 = x0 + x1; x1 = tf_rotl(x1, b); x1 = x1 ^ x0;
    x0 = x0 + x1; x1 = tf_rotl(x1, c); x1 = x1 ^ x0;
    x0 = x0 + x1; x1 = tf_rotl(x1, d); x1 = x1 ^ x0;
    x0 = x0 + k0;
    x1 = x1 + k1;
    x1 = x1 + s;
    return vec2<u32>(x0, x1);
}

// Threefry-2x32-20 of counter `ctr` under key `key` (rng::threefry2x32).
fn threefry2x32(ctr: vec2<u32>, key: vec2<u32>) -> vec2<u32> {
    let ks0 = key.x;
    let ks1 = key.y;
    let ks2 = TF_PARITY32 ^ key.x ^ key.y;
    var x = vec2<u32>(ctr.x + ks0, ctr.y + ks1);
    // ROT = [13, 15, 26, 6, 17, 29, 16, 24], round r uses ROT[r % 8].
    x = tf_block(x, 13u, 15u, 26u, 6u, ks1, ks2, 1u);
    x = tf_block(x, 17u, 29u, 16u, 24u, ks2, ks0, 2u);
    x = tf_block(x, 13u, 15u, 26u, 6u, ks0, ks1, 3u);
    x = tf_block(x, 17u, 29u, 16u, 24u, ks1, ks2, 4u);
    x = tf_block(x, 13u, 15u, 26u, 6u, ks2, ks0, 5u);
    return x;
}

// Real::unit_open for f32: ((bits >> 9) + 0.5) * 2^-23, exact.
fn unit_open(bits: u32) -> f32 {
    return (f32(bits >> 9u) + 0x1p-1f /* 0x3f000000 */) * 0x1p-23f /* 0x34000000 */;
}

// rng::gaussian::<f32>(DrawKey { seed, run, step, stream }).
fn gaussian(seed: u32, run: u32, step: u32, stream: u32) -> f32 {
    let w = threefry2x32(vec2<u32>(step, stream), vec2<u32>(seed, run));
    let u1 = unit_open(w.x);
    let u2 = unit_open(w.y);
    let l = det_ln(u1);
    let m = (-0x1p1f) /* 0xc0000000 */ * l;     // -2
    let rad = sqrt(m);
    let theta = 0x1.921fb6p2f /* 0x40c90fdb */ * u2; // TWO_PI as f32
    let c = det_cos(theta);
    return rad * c;
}
