//! Counter-based random numbers: Threefry-2x32 with 20 rounds.
//!
//! Every random number in the reference is a pure function of its address, a
//! [`DrawKey`] `(seed, run, step, stream)`: there is no generator state to carry,
//! split or synchronise, so a GPU thread computing run `r` at step `t` draws
//! exactly the numbers the CPU reference draws there.
//!
//! # The generator
//!
//! Threefry-2x32-20 (Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as
//! easy as 1, 2, 3", SC 2011; the Random123 library), written from the paper's
//! description with 32-bit wrapping addition, exclusive or and rotation only, so
//! that its WGSL twin is a line-by-line transliteration:
//!
//! - key `k = [seed, run]`, counter `c = [step, stream]`;
//! - key schedule `ks = [k0, k1, 0x1BD11BDA ^ k0 ^ k1]`;
//! - start: `x0 = c0 + ks[0]`, `x1 = c1 + ks[1]`;
//! - round `r = 0, 1, …, 19`: `x0 += x1; x1 = rotl(x1, ROT[r % 8]); x1 ^= x0`,
//!   with `ROT = [13, 15, 26, 6, 17, 29, 16, 24]`;
//! - after every fourth round (`s = (r + 1) / 4 = 1, …, 5`): key injection
//!   `x0 += ks[s % 3]; x1 += ks[(s + 1) % 3]; x1 += s`;
//! - output `[x0, x1]`.
//!
//! (`rotl(x, n) = (x << n) | (x >> (32 − n))`, `0 < n < 32`, in WGSL.)
//!
//! It is checked against the known-answer vectors of Random123 (13 and 20
//! rounds, see the tests).
//!
//! # Variates
//!
//! - [`uniform`]: `R::unit_open(w0)`, strictly inside (0, 1).
//! - [`gaussian`]: Box–Muller on the type's own math (see its documentation for
//!   the exact evaluation order, which the WGSL twin repeats).
//!
//! # rand_core
//!
//! [`ThreefryRng`] walks the same function as a sequential generator, so that
//! `rand`/`rand_distr` distributions can be sampled from it and compared with
//! ours.

use crate::real::Real;
use rand_core::{Infallible, SeedableRng, TryRng, utils};

/// Which independent sequence a draw belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// The Gaussian exploration noise of the policy's action.
    Action = 0,
    /// Environment noise (sensor noise of the robot).
    Env = 1,
}

/// The address of one draw: a pure function of (seed, run, step, stream).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawKey {
    /// The sweep's seed.
    pub seed: u32,
    /// The run (repetition) number.
    pub run: u32,
    /// The time step within the run.
    pub step: u32,
    /// Which stream.
    pub stream: u32,
}

impl DrawKey {
    /// The key of draw `step` of `stream` in run `run` of the sweep `seed`.
    pub const fn new(seed: u32, run: u32, step: u32, stream: Stream) -> Self {
        Self {
            seed,
            run,
            step,
            stream: stream as u32,
        }
    }
}

/// The Threefry key-schedule parity constant (Threefish's C240 for 32-bit words).
pub const THREEFRY_PARITY32: u32 = 0x1BD1_1BDA;

/// The rotation constants of Threefry-2x32, round `r` using `ROTATIONS_2X32[r % 8]`.
pub const ROTATIONS_2X32: [u32; 8] = [13, 15, 26, 6, 17, 29, 16, 24];

/// The number of rounds the reference uses.
pub const ROUNDS: u32 = 20;

/// Threefry-2x32 with `rounds` rounds (Random123 `threefry2x32_R(rounds, ctr, key)`).
///
/// Key injections follow rounds 4, 8, 12, …; a round count that is not a
/// multiple of 4 ends with rounds that have no injection after them (as in
/// Random123, whose 13-round variant injects after rounds 4, 8 and 12 only).
#[inline]
fn threefry2x32_rounds(rounds: u32, ctr: [u32; 2], key: [u32; 2]) -> [u32; 2] {
    let ks = [key[0], key[1], THREEFRY_PARITY32 ^ key[0] ^ key[1]];
    let mut x0 = ctr[0].wrapping_add(ks[0]);
    let mut x1 = ctr[1].wrapping_add(ks[1]);
    let mut r = 0;
    while r < rounds {
        x0 = x0.wrapping_add(x1);
        x1 = x1.rotate_left(ROTATIONS_2X32[(r % 8) as usize]);
        x1 ^= x0;
        r += 1;
        if r % 4 == 0 {
            let s = r / 4;
            x0 = x0.wrapping_add(ks[(s % 3) as usize]);
            x1 = x1.wrapping_add(ks[((s + 1) % 3) as usize]);
            x1 = x1.wrapping_add(s);
        }
    }
    [x0, x1]
}

/// Threefry-2x32-20 of counter `ctr` under key `key` (Random123's
/// `threefry2x32(ctr, key)`; its known-answer vectors list `ctr` before `key`).
#[inline]
pub fn threefry2x32(ctr: [u32; 2], key: [u32; 2]) -> [u32; 2] {
    threefry2x32_rounds(ROUNDS, ctr, key)
}

/// The two 32-bit words of one draw: Threefry-2x32-20 with key `[seed, run]`
/// and counter `[step, stream]`.
#[inline]
pub fn draw_u32x2(key: DrawKey) -> [u32; 2] {
    threefry2x32([key.step, key.stream], [key.seed, key.run])
}

/// A uniform variate strictly inside (0, 1): `R::unit_open(w0)`, with `w0` the
/// first word of [`draw_u32x2`] (the second word is unused).
#[inline]
pub fn uniform<R: Real>(key: DrawKey) -> R {
    let [w0, _] = draw_u32x2(key);
    R::unit_open(w0)
}

/// 2π, the nearest f64 (`std::f64::consts::TAU`); each type rounds it once with
/// `R::from_f64` (f32: `6.2831855`, the nearest f32).
pub const TWO_PI: f64 = std::f64::consts::TAU;

/// A standard normal variate for `key`, by Box–Muller (the cosine branch).
///
/// With `[w0, w1] = draw_u32x2(key)`, in the type's own arithmetic (f32:
/// [`crate::detmath`]), each line one rounding:
///
/// ```text
/// u1    = unit_open(w0)          // in (0, 1), exact
/// u2    = unit_open(w1)          // in (0, 1), exact
/// l     = ln(u1)                 // < 0
/// m     = -2 * l                 // exact (scaling by a power of two)
/// rad   = sqrt(m)                // correctly rounded
/// theta = TWO_PI * u2            // TWO_PI = from_f64(2π); 0 < theta ≤ TWO_PI
/// c     = cos(theta)
/// z     = rad * c
/// ```
///
/// `u1 > 0` keeps `ln` finite: |z| ≤ √(−2 ln 2⁻²⁵) ≈ 5.9 for f32 and
/// √(−2 ln 2⁻³³) ≈ 6.8 for f64. The sine branch is not used: one key, one
/// variate.
#[inline]
pub fn gaussian<R: Real>(key: DrawKey) -> R {
    let [w0, w1] = draw_u32x2(key);
    box_muller(w0, w1)
}

/// The steps a [`gaussian_block`] covers.
pub const BLOCK: usize = 8;

/// `[gaussian(DrawKey { seed, run, step: step + l, stream }) for l in
/// 0..BLOCK]` (the step wrapping as a u32), bit for bit: the Threefry rounds
/// run in lanes, one per step (vectorised with AVX2 where the machine has
/// it: each lane's integer operations are those of [`threefry2x32`]), then
/// Box–Muller in lanes too (ln and cos through [`Real::ln_lanes`] and
/// [`Real::cos_lanes`], vectorised for f32 by [`crate::detmath::lanes`]).
/// The learning loop draws its actions a block ahead with it.
#[multiversion::multiversion(targets("x86_64+avx2"))]
pub fn gaussian_block<R: Real>(seed: u32, run: u32, step: u32, stream: Stream) -> [R; BLOCK] {
    let ks = [seed, run, THREEFRY_PARITY32 ^ seed ^ run];
    let mut x0 = [0u32; BLOCK];
    let mut x1 = [0u32; BLOCK];
    for l in 0..BLOCK {
        x0[l] = step.wrapping_add(l as u32).wrapping_add(ks[0]);
        x1[l] = (stream as u32).wrapping_add(ks[1]);
    }
    // The 20 rounds written out, each group of four with its rotations as
    // constants (a loop over r kept the rotations variable and the rounds
    // a loop), then the injection after it (s = 1 … 5).
    const _: () = assert!(ROUNDS == 20 && ROTATIONS_2X32.len() == 8);
    let [a, b, c, d, e, f, g, h] = ROTATIONS_2X32;
    for s in 1..=5u32 {
        let rotations = if s % 2 == 1 {
            [a, b, c, d]
        } else {
            [e, f, g, h]
        };
        for rot in rotations {
            for l in 0..BLOCK {
                x0[l] = x0[l].wrapping_add(x1[l]);
                x1[l] = x1[l].rotate_left(rot) ^ x0[l];
            }
        }
        let (ka, kb) = (ks[(s % 3) as usize], ks[((s + 1) % 3) as usize]);
        for l in 0..BLOCK {
            x0[l] = x0[l].wrapping_add(ka);
            x1[l] = x1[l].wrapping_add(kb).wrapping_add(s);
        }
    }
    box_muller_lanes(x0, x1)
}

/// [`box_muller`] of each lane: the same operations on each, with ln and
/// cos through [`Real::ln_lanes`] and [`Real::cos_lanes`] (vectorised for
/// f32: the same bits, `detmath::lanes`).
#[inline(always)]
fn box_muller_lanes<R: Real>(w0: [u32; BLOCK], w1: [u32; BLOCK]) -> [R; BLOCK] {
    let l = R::ln_lanes(w0.map(R::unit_open));
    let theta = w1.map(|w| R::from_f64(TWO_PI) * R::unit_open(w));
    let c = R::cos_lanes(theta);
    let mut z = [R::ZERO; BLOCK];
    for i in 0..BLOCK {
        let m = R::from_f64(-2.0) * l[i];
        z[i] = m.sqrt() * c[i];
    }
    z
}

/// [`gaussian`]'s Box–Muller step from the draw's two words.
#[inline]
fn box_muller<R: Real>(w0: u32, w1: u32) -> R {
    let u1 = R::unit_open(w0);
    let u2 = R::unit_open(w1);
    let l = u1.ln();
    let m = R::from_f64(-2.0) * l;
    let rad = m.sqrt();
    let theta = R::from_f64(TWO_PI) * u2;
    let c = theta.cos();
    rad * c
}

/// Threefry-2x32-20 as a sequential [`rand_core`] generator.
///
/// Key `[seed, run]`; a 64-bit block counter `b`, split as counter words
/// `[b mod 2³², b div 2³²]` (incremented with a carry from the low word into the
/// high one). Block `b` is therefore
///
/// ```text
/// draw_u32x2(DrawKey { seed, run, step: b mod 2³², stream: b div 2³² })
/// ```
///
/// and the generator's `u32` outputs are the blocks' words in order: block `b₀`
/// word 0, block `b₀` word 1 (buffered), block `b₀ + 1` word 0, …. A `u64` is
/// two consecutive `u32` outputs, the first one low (rand_core's
/// little-endian convention); bytes are the `u32` outputs in little-endian
/// order, the unused bytes of a last, partly used word being discarded.
///
/// Blocks with `b div 2³² = 0` and `1` are the [`Stream::Action`] and
/// [`Stream::Env`] draws of the same `(seed, run)`: [`ThreefryRng::for_stream`]
/// with a stream number of 2 or more gives numbers independent of both.
///
/// After 2⁶⁴ blocks the counter wraps around to block 0.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ThreefryRng {
    key: [u32; 2],
    /// The counter of the next block to compute.
    ctr: [u32; 2],
    /// The second word of the last block, while it has not been handed out.
    buffered: Option<u32>,
}

impl ThreefryRng {
    /// The generator with key `[seed, run]` at block 0.
    pub const fn new(seed: u32, run: u32) -> Self {
        Self::at_block(seed, run, 0)
    }

    /// The generator with key `[seed, run]` at block `block`.
    pub const fn at_block(seed: u32, run: u32, block: u64) -> Self {
        Self {
            key: [seed, run],
            ctr: [block as u32, (block >> 32) as u32],
            buffered: None,
        }
    }

    /// The generator whose block `n` is the draw at step `n` of `stream`:
    /// `at_block(seed, run, stream · 2³²)`.
    pub const fn for_stream(seed: u32, run: u32, stream: u32) -> Self {
        Self::at_block(seed, run, (stream as u64) << 32)
    }

    /// The index of the next block to be computed (a buffered second word
    /// belongs to the block before it).
    pub const fn next_block(&self) -> u64 {
        ((self.ctr[1] as u64) << 32) | self.ctr[0] as u64
    }

    /// Computes the block at the counter and advances the counter by one.
    #[inline]
    fn next_block_words(&mut self) -> [u32; 2] {
        let out = threefry2x32(self.ctr, self.key);
        let (lo, carry) = self.ctr[0].overflowing_add(1);
        self.ctr[0] = lo;
        if carry {
            self.ctr[1] = self.ctr[1].wrapping_add(1);
        }
        out
    }
}

impl TryRng for ThreefryRng {
    type Error = Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        if let Some(w1) = self.buffered.take() {
            return Ok(w1);
        }
        let [w0, w1] = self.next_block_words();
        self.buffered = Some(w1);
        Ok(w0)
    }

    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        utils::next_u64_via_u32(self)
    }

    #[inline]
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        utils::fill_bytes_via_next_word(dst, || self.try_next_u32())
    }
}

impl SeedableRng for ThreefryRng {
    /// `seed` (4 bytes, little-endian) then `run` (4 bytes, little-endian).
    type Seed = [u8; 8];

    /// The generator with key `[seed, run]` read from the bytes, at block 0.
    fn from_seed(seed: [u8; 8]) -> Self {
        let [s, r]: [u32; 2] = utils::read_words(&seed);
        Self::new(s, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::Rng;

    /// A block of draws is the draws one by one, bit for bit: f32 and f64,
    /// both streams, seeds and runs with high bits set, blocks at step 0, in
    /// the middle, and across the u32 wrap.
    #[test]
    fn a_gaussian_block_is_the_draws_one_by_one() {
        fn check<R: Real>(seed: u32, run: u32, step: u32, stream: Stream) {
            let block = gaussian_block::<R>(seed, run, step, stream);
            for (l, z) in block.iter().enumerate() {
                let key = DrawKey::new(seed, run, step.wrapping_add(l as u32), stream);
                assert_eq!(
                    z.bits(),
                    gaussian::<R>(key).bits(),
                    "seed {seed}, run {run}, step {step} + {l}, {stream:?}"
                );
            }
        }
        for (seed, run) in [
            (0, 0),
            (1, 7),
            (0xdead_beef, 0x8000_0001),
            (u32::MAX, u32::MAX),
        ] {
            for step in (0..4000)
                .step_by(37)
                .chain([u32::MAX - 3, u32::MAX, 1 << 31])
            {
                for stream in [Stream::Action, Stream::Env] {
                    check::<f32>(seed, run, step, stream);
                    check::<f64>(seed, run, step, stream);
                }
            }
        }
    }

    /// Box–Muller in lanes is the scalar step bit for bit on every input
    /// an f32 draw can give it: `unit_open` keeps 23 of a word's bits, so
    /// 2²³ values of u₁ (ln's argument) and of u₂ (2π·u₂ is cos's); each
    /// value meets both, paired with a different partner in each.
    #[test]
    fn box_muller_in_lanes_is_the_scalar_step_on_every_f32_input() {
        const VALUES: u32 = 1 << 23;
        for start in (0..VALUES).step_by(BLOCK) {
            let w0: [u32; BLOCK] = std::array::from_fn(|l| (start + l as u32) << 9);
            // An odd multiplier permutes the 2²³ values.
            let w1: [u32; BLOCK] = std::array::from_fn(|l| {
                ((start + l as u32).wrapping_mul(0x9e37_79b1) % VALUES) << 9
            });
            for (a, b) in [(w0, w1), (w1, w0)] {
                let z = box_muller_lanes::<f32>(a, b);
                for l in 0..BLOCK {
                    assert_eq!(
                        z[l].to_bits(),
                        box_muller::<f32>(a[l], b[l]).to_bits(),
                        "words 0x{:08x}, 0x{:08x}",
                        a[l],
                        b[l]
                    );
                }
            }
        }
    }

    /// Random123's known-answer vectors, the `threefry2x32` lines of
    /// `examples/kat_vectors` in Random123 1.07 (lines 45–50 there), as
    /// mirrored at github.com/girving/random123-manual, commit
    /// 35ff9a55323e6de5d4284895f44721366e535e55. Format:
    /// `name rounds ctr0 ctr1 key0 key1 out0 out1` (hex): zero, all ones, and
    /// counter and key = the first hex digits of π.
    const KAT_VECTORS: &str = "\
threefry2x32 13 00000000 00000000 00000000 00000000 9d1c5ec6 8bd50731
threefry2x32 13 ffffffff ffffffff ffffffff ffffffff fd36d048 2d17272c
threefry2x32 13 243f6a88 85a308d3 13198a2e 03707344 ba3e4725 f27d669e
threefry2x32 20 00000000 00000000 00000000 00000000   6b200159 99ba4efe
threefry2x32 20 ffffffff ffffffff ffffffff ffffffff   1cb996fc bb002be7
threefry2x32 20 243f6a88 85a308d3 13198a2e 03707344   c4923a9c 483df7a0
";

    /// One known answer: `(rounds, ctr, key, expected)`.
    type Kat = (u32, [u32; 2], [u32; 2], [u32; 2]);

    /// The vectors of [`KAT_VECTORS`], parsed.
    fn kat() -> Vec<Kat> {
        KAT_VECTORS
            .lines()
            .map(|line| {
                let f: Vec<&str> = line.split_whitespace().collect();
                assert_eq!((f.len(), f[0]), (8, "threefry2x32"), "{line}");
                let h = |i: usize| u32::from_str_radix(f[i], 16).unwrap();
                (
                    f[1].parse().unwrap(),
                    [h(2), h(3)],
                    [h(4), h(5)],
                    [h(6), h(7)],
                )
            })
            .collect()
    }

    #[test]
    fn known_answer_vectors() {
        let vectors = kat();
        assert_eq!(vectors.len(), 6);
        assert_eq!(vectors.iter().filter(|v| v.0 == ROUNDS).count(), 3);
        for (rounds, ctr, key, expected) in vectors {
            let got = threefry2x32_rounds(rounds, ctr, key);
            assert_eq!(
                got, expected,
                "threefry2x32_{rounds}(ctr {ctr:08x?}, key {key:08x?}) = {got:08x?}, Random123 says {expected:08x?}"
            );
            if rounds == ROUNDS {
                assert_eq!(threefry2x32(ctr, key), expected);
                let k = DrawKey {
                    seed: key[0],
                    run: key[1],
                    step: ctr[0],
                    stream: ctr[1],
                };
                assert_eq!(draw_u32x2(k), expected);
            }
        }
    }

    fn keys() -> Vec<DrawKey> {
        let mut v = Vec::new();
        for seed in [0u32, 1, 0xdead_beef] {
            for run in [0u32, 1, 7] {
                for step in [0u32, 1, 2, 1000, u32::MAX] {
                    for stream in [Stream::Action, Stream::Env] {
                        v.push(DrawKey::new(seed, run, step, stream));
                    }
                }
            }
        }
        v
    }

    #[test]
    fn draws_are_pure_functions_of_the_key() {
        let keys = keys();
        let forward: Vec<_> = keys.iter().map(|&k| draw_u32x2(k)).collect();
        let backward: Vec<_> = keys.iter().rev().map(|&k| draw_u32x2(k)).collect();
        let mut interleaved = Vec::new();
        for &k in &keys {
            interleaved.push(draw_u32x2(k));
            let _ = gaussian::<f32>(k);
            let _ = draw_u32x2(DrawKey {
                step: k.step ^ 1,
                ..k
            });
        }
        for (i, &k) in keys.iter().enumerate() {
            assert_eq!(forward[i], backward[keys.len() - 1 - i], "{k:?}");
            assert_eq!(forward[i], interleaved[i], "{k:?}");
            assert_eq!(gaussian::<f64>(k).to_bits(), gaussian::<f64>(k).to_bits());
            assert_eq!(uniform::<f32>(k).to_bits(), uniform::<f32>(k).to_bits());
        }
    }

    #[test]
    fn every_field_of_the_key_changes_the_draw() {
        let keys = keys();
        let mut seen = std::collections::HashMap::new();
        for &k in &keys {
            let w = draw_u32x2(k);
            if let Some(other) = seen.insert(w, k) {
                panic!("{k:?} and {other:?} both give {w:08x?}");
            }
            // No single field can be changed without changing both words.
            for k2 in [
                DrawKey {
                    seed: k.seed ^ 1,
                    ..k
                },
                DrawKey {
                    run: k.run.wrapping_add(1),
                    ..k
                },
                DrawKey {
                    step: k.step.wrapping_add(1),
                    ..k
                },
                DrawKey {
                    stream: k.stream ^ 1,
                    ..k
                },
            ] {
                let w2 = draw_u32x2(k2);
                assert!(
                    w[0] != w2[0] && w[1] != w2[1],
                    "{k:?} {w:08x?} vs {k2:?} {w2:08x?}"
                );
            }
        }
        assert_eq!(seen.len(), keys.len());
    }

    #[test]
    fn streams_differ_step_by_step() {
        // Over many steps the Action and Env words never coincide (a collision
        // of 64-bit blocks would have probability ~2⁻⁵², so this is a bug
        // detector, not a statistical claim).
        for step in 0..10_000 {
            let a = draw_u32x2(DrawKey::new(3, 4, step, Stream::Action));
            let e = draw_u32x2(DrawKey::new(3, 4, step, Stream::Env));
            let next = draw_u32x2(DrawKey::new(3, 4, step + 1, Stream::Action));
            let other_run = draw_u32x2(DrawKey::new(3, 5, step, Stream::Action));
            assert_ne!(a, e);
            assert_ne!(a, next);
            assert_ne!(a, other_run);
        }
    }

    #[test]
    fn threefry_rng_reproduces_draw_blocks() {
        let (seed, run) = (0x1234_5678, 9);
        let mut rng = ThreefryRng::new(seed, run);
        for step in 0..1000u32 {
            let expected = draw_u32x2(DrawKey::new(seed, run, step, Stream::Action));
            assert_eq!([rng.next_u32(), rng.next_u32()], expected, "block {step}");
        }
        assert_eq!(rng.next_block(), 1000);

        // A stream: block n is step n of that stream; u64 = (w1 << 32) | w0.
        let mut rng = ThreefryRng::for_stream(seed, run, Stream::Env as u32);
        for step in 0..100u32 {
            let [w0, w1] = draw_u32x2(DrawKey::new(seed, run, step, Stream::Env));
            assert_eq!(rng.next_u64(), ((w1 as u64) << 32) | w0 as u64);
        }

        // The carry from the low counter word into the high one.
        let mut rng = ThreefryRng::at_block(seed, run, u32::MAX as u64);
        let last = draw_u32x2(DrawKey {
            seed,
            run,
            step: u32::MAX,
            stream: 0,
        });
        let first = draw_u32x2(DrawKey {
            seed,
            run,
            step: 0,
            stream: 1,
        });
        let words: Vec<u32> = (0..4).map(|_| rng.next_u32()).collect();
        assert_eq!(words, [last[0], last[1], first[0], first[1]]);

        // Bytes: the u32 words, little-endian; a partial word discards the rest.
        let mut rng = ThreefryRng::new(seed, run);
        let mut bytes = [0u8; 10];
        rng.fill_bytes(&mut bytes);
        let b0 = draw_u32x2(DrawKey::new(seed, run, 0, Stream::Action));
        let b1 = draw_u32x2(DrawKey::new(seed, run, 1, Stream::Action));
        assert_eq!(bytes[0..4], b0[0].to_le_bytes());
        assert_eq!(bytes[4..8], b0[1].to_le_bytes());
        assert_eq!(bytes[8..10], b1[0].to_le_bytes()[..2]);
        assert_eq!(rng.next_u32(), b1[1]);

        // SeedableRng: seed then run, little-endian.
        let mut seed_bytes = [0u8; 8];
        seed_bytes[..4].copy_from_slice(&seed.to_le_bytes());
        seed_bytes[4..].copy_from_slice(&run.to_le_bytes());
        assert_eq!(
            ThreefryRng::from_seed(seed_bytes),
            ThreefryRng::new(seed, run)
        );
    }

    #[test]
    fn uniforms_are_strictly_inside_the_unit_interval() {
        for step in 0..100_000 {
            let k = DrawKey::new(11, 2, step, Stream::Env);
            let a: f32 = uniform(k);
            let b: f64 = uniform(k);
            assert!(a > 0.0 && a < 1.0, "{k:?}: {a}");
            assert!(b > 0.0 && b < 1.0, "{k:?}: {b}");
            let za: f32 = gaussian(k);
            let zb: f64 = gaussian(k);
            assert!(za.is_finite() && za.abs() < 6.0, "{k:?}: {za}");
            assert!(zb.is_finite() && zb.abs() < 7.0, "{k:?}: {zb}");
        }
    }

    #[test]
    fn gaussian_follows_the_documented_expression() {
        for step in 0..1000 {
            let k = DrawKey::new(5, 6, step, Stream::Action);
            let [w0, w1] = draw_u32x2(k);
            let u1 = f64::unit_open(w0);
            let u2 = f64::unit_open(w1);
            let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            assert_eq!(gaussian::<f64>(k).to_bits(), z.to_bits());
            let u1 = f32::unit_open(w0);
            let u2 = f32::unit_open(w1);
            let z = (-2.0 * crate::detmath::ln(u1)).sqrt()
                * crate::detmath::cos(std::f32::consts::TAU * u2);
            assert_eq!(gaussian::<f32>(k).to_bits(), z.to_bits());
        }
    }
}
