//! Counter-based random numbers (PLACEHOLDER: being replaced by Threefry-2x32-20).

use crate::real::Real;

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

/// Two 32-bit words for one key (placeholder mixing).
pub fn draw_u32x2(key: DrawKey) -> [u32; 2] {
    let mut z = (key.seed as u64) << 32 | key.run as u64;
    z ^= ((key.step as u64) << 32 | key.stream as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    [z as u32, (z >> 32) as u32]
}

/// A standard normal variate for `key`, by Box–Muller.
pub fn gaussian<R: Real>(key: DrawKey) -> R {
    let [a, b] = draw_u32x2(key);
    let u1 = R::unit_open(a);
    let u2 = R::unit_open(b);
    let two_pi = R::from_f64(std::f64::consts::TAU);
    (-(R::from_f64(2.0) * u1.ln())).sqrt() * (two_pi * u2).cos()
}
