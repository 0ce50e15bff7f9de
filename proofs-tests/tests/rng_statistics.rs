//! Statistics of the reference's random variates (`acrl_reference::rng`).
//!
//! - moments of the f32 and f64 Gaussians and uniforms against their exact
//!   values, with tolerances of [`K_SE`] standard errors for the sample size
//!   (the standard errors are the delta-method ones, computed from the exact
//!   central moments of the target distribution);
//! - two-sample Kolmogorov–Smirnov tests of our Gaussian against
//!   `rand_distr::StandardNormal`, sampled both from a seeded `rand::rngs::StdRng`
//!   and from our own `ThreefryRng` (which exercises its rand_core impl);
//! - one-sample Kolmogorov–Smirnov tests against the exact normal CDF Φ.
//!
//! All KS tests use α = 0.001 and the asymptotic critical value
//! `c(α)·√((n + m)/(n·m))`, `c(α) = √(−ln(α/2)/2)` (`m → ∞` for one sample).
//!
//! Each test was seen to fail on a deliberately broken Gaussian (dropping the
//! −2 under the square root; taking u1 and u2 from the same word) and uniform.

use acrl_reference::rng::{DrawKey, Stream, ThreefryRng, gaussian, uniform};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

/// Tolerance of the moment tests, in standard errors.
const K_SE: f64 = 5.0;
/// The significance level of the KS tests.
const ALPHA: f64 = 0.001;
/// The sweep seed all draws here use.
const SEED: u32 = 2012;

/// `n` keys varying in step: `(SEED, run 3, step i, stream)`.
fn keys_by_step(n: u32, stream: Stream) -> impl Iterator<Item = DrawKey> {
    (0..n).map(move |step| DrawKey::new(SEED, 3, step, stream))
}

/// `n` keys varying in run: `(SEED, run i, step 17, stream)`.
fn keys_by_run(n: u32, stream: Stream) -> impl Iterator<Item = DrawKey> {
    (0..n).map(move |run| DrawKey::new(SEED, run, 17, stream))
}

/// Sample mean, variance, skewness and excess kurtosis (population moments,
/// two passes, in f64).
#[derive(Debug, Clone, Copy)]
struct Moments {
    mean: f64,
    var: f64,
    skew: f64,
    kurt: f64,
}

fn moments(xs: &[f64]) -> Moments {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let (mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0);
    for &x in xs {
        let d = x - mean;
        let d2 = d * d;
        m2 += d2;
        m3 += d2 * d;
        m4 += d2 * d2;
    }
    let (m2, m3, m4) = (m2 / n, m3 / n, m4 / n);
    Moments {
        mean,
        var: m2,
        skew: m3 / m2.powf(1.5),
        kurt: m4 / (m2 * m2) - 3.0,
    }
}

/// The exact moments of a symmetric distribution with central moments
/// `mu = [μ2, μ4, μ6, μ8]` and mean `mean`, with the delta-method standard
/// errors of the four sample statistics for `n` draws:
///
/// - mean: √(μ2/n);
/// - variance: √((μ4 − μ2²)/n);
/// - skewness: √((μ6 − 6μ4μ2 + 9μ2³)/(n μ2³));
/// - kurtosis: √(Var(m4)/μ2⁴ − 4μ4 Cov(m2, m4)/μ2⁵ + 4μ4² Var(m2)/μ2⁶) with
///   `n Var(m4) = μ8 − μ4²`, `n Cov = μ6 − μ2μ4`, `n Var(m2) = μ4 − μ2²`.
///
/// (Normal: √(2/n), √(6/n), √(24/n) for the last three.)
fn target_and_se(mean: f64, mu: [f64; 4], n: usize) -> (Moments, Moments) {
    let [m2, m4, m6, m8] = mu;
    let n = n as f64;
    let target = Moments {
        mean,
        var: m2,
        skew: 0.0,
        kurt: m4 / (m2 * m2) - 3.0,
    };
    let var_m2 = m4 - m2 * m2;
    let var_m4 = m8 - m4 * m4;
    let cov = m6 - m2 * m4;
    let kurt_var =
        var_m4 / m2.powi(4) - 4.0 * m4 * cov / m2.powi(5) + 4.0 * m4 * m4 * var_m2 / m2.powi(6);
    let se = Moments {
        mean: (m2 / n).sqrt(),
        var: (var_m2 / n).sqrt(),
        skew: ((m6 - 6.0 * m4 * m2 + 9.0 * m2.powi(3)) / (n * m2.powi(3))).sqrt(),
        kurt: (kurt_var / n).sqrt(),
    };
    (target, se)
}

/// Asserts every statistic is within [`K_SE`] standard errors of its target.
fn check_moments(what: &str, xs: &[f64], target: Moments, se: Moments) {
    let got = moments(xs);
    let rows = [
        ("mean", got.mean, target.mean, se.mean),
        ("variance", got.var, target.var, se.var),
        ("skewness", got.skew, target.skew, se.skew),
        ("excess kurtosis", got.kurt, target.kurt, se.kurt),
    ];
    let mut failures = Vec::new();
    for (name, g, t, s) in rows {
        let z = (g - t) / s;
        println!("{what}: {name} = {g:+.6} (target {t:+.6}, SE {s:.6}, {z:+.2} SE)");
        if z.abs() > K_SE {
            failures.push(format!("{name} {g:+.6} is {z:+.2} SE from {t:+.6}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{what} (n = {}): {failures:?}",
        xs.len()
    );
}

/// The normal's central moments μ2, μ4, μ6, μ8.
const NORMAL_MU: [f64; 4] = [1.0, 3.0, 15.0, 105.0];
/// The central moments of U(0, 1): μ_{2k} = 1/((2k + 1)·2^{2k}).
const UNIFORM_MU: [f64; 4] = [1.0 / 12.0, 1.0 / 80.0, 1.0 / 448.0, 1.0 / 2304.0];

const N_MOMENTS: u32 = 1_000_000;

#[test]
fn gaussian_moments_f32_and_f64() {
    let n = N_MOMENTS as usize;
    let (target, se) = target_and_se(0.0, NORMAL_MU, n);
    for (label, keys) in [
        (
            "by step",
            keys_by_step(N_MOMENTS, Stream::Action).collect::<Vec<_>>(),
        ),
        (
            "by run",
            keys_by_run(N_MOMENTS, Stream::Env).collect::<Vec<_>>(),
        ),
    ] {
        let z32: Vec<f64> = keys.iter().map(|&k| gaussian::<f32>(k) as f64).collect();
        let z64: Vec<f64> = keys.iter().map(|&k| gaussian::<f64>(k)).collect();
        check_moments(&format!("gaussian f32, {label}"), &z32, target, se);
        check_moments(&format!("gaussian f64, {label}"), &z64, target, se);
    }
}

#[test]
fn uniform_moments_f32_and_f64() {
    let n = N_MOMENTS as usize;
    let (target, se) = target_and_se(0.5, UNIFORM_MU, n);
    let keys: Vec<_> = keys_by_step(N_MOMENTS, Stream::Env).collect();
    let u32s: Vec<f64> = keys.iter().map(|&k| uniform::<f32>(k) as f64).collect();
    let u64s: Vec<f64> = keys.iter().map(|&k| uniform::<f64>(k)).collect();
    assert!(u32s.iter().chain(&u64s).all(|&u| u > 0.0 && u < 1.0));
    check_moments("uniform f32", &u32s, target, se);
    check_moments("uniform f64", &u64s, target, se);
}

/// Kolmogorov's c(α) = √(−ln(α/2)/2).
fn ks_c(alpha: f64) -> f64 {
    (-(alpha / 2.0).ln() / 2.0).sqrt()
}

/// The two-sample KS statistic sup |F_a − F_b| (ties handled by stepping
/// over equal values in both samples together).
fn ks_two_sample(mut a: Vec<f64>, mut b: Vec<f64>) -> f64 {
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] == x {
            i += 1;
        }
        while j < b.len() && b[j] == x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    d
}

const N_KS2: u32 = 200_000;

fn check_two_sample(what: &str, ours: Vec<f64>, reference: Vec<f64>) {
    let (n, m) = (ours.len() as f64, reference.len() as f64);
    let crit = ks_c(ALPHA) * ((n + m) / (n * m)).sqrt();
    let d = ks_two_sample(ours, reference);
    println!("two-sample KS, {what}: D = {d:.6}, critical value (α = {ALPHA}) {crit:.6}");
    assert!(d < crit, "{what}: D = {d} ≥ {crit}");
}

#[test]
fn gaussian_two_sample_ks_against_rand_distr_std_rng() {
    let mut rng = StdRng::seed_from_u64(0x5eed_2012);
    let reference: Vec<f64> = (0..N_KS2)
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    let keys: Vec<_> = keys_by_step(N_KS2, Stream::Action).collect();
    let z32: Vec<f64> = keys.iter().map(|&k| gaussian::<f32>(k) as f64).collect();
    let z64: Vec<f64> = keys.iter().map(|&k| gaussian::<f64>(k)).collect();
    check_two_sample("f32 vs StandardNormal(StdRng)", z32, reference.clone());
    check_two_sample("f64 vs StandardNormal(StdRng)", z64, reference);
}

#[test]
fn gaussian_two_sample_ks_against_rand_distr_threefry_rng() {
    // Stream 2 of the same (seed, run): blocks disjoint from the Action and Env
    // draws compared against.
    let mut rng = ThreefryRng::for_stream(SEED, 3, 2);
    let reference: Vec<f64> = (0..N_KS2)
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    let reference32: Vec<f64> = (0..N_KS2)
        .map(|_| StandardNormal.sample(&mut rng))
        .map(|z: f32| z as f64)
        .collect();
    let keys: Vec<_> = keys_by_step(N_KS2, Stream::Env).collect();
    let z32: Vec<f64> = keys.iter().map(|&k| gaussian::<f32>(k) as f64).collect();
    let z64: Vec<f64> = keys.iter().map(|&k| gaussian::<f64>(k)).collect();
    check_two_sample(
        "f32 vs StandardNormal::<f32>(ThreefryRng)",
        z32,
        reference32,
    );
    check_two_sample("f64 vs StandardNormal::<f64>(ThreefryRng)", z64, reference);
}

/// Φ(x) by its everywhere-convergent series
/// `Φ(x) = 1/2 + φ(x) Σ_{k≥0} x^{2k+1} / (1·3·5···(2k+1))`,
/// whose terms all have the sign of x (no cancellation): absolute error
/// ~1e-16 for |x| ≤ 8. Beyond, Φ is 0 or 1 to within 1e-15.
fn normal_cdf(x: f64) -> f64 {
    if x > 8.0 {
        return 1.0;
    }
    if x < -8.0 {
        return 0.0;
    }
    let x2 = x * x;
    let (mut term, mut sum, mut k) = (x, x, 0.0);
    while term.abs() > 1e-17 * sum.abs() {
        k += 1.0;
        term *= x2 / (2.0 * k + 1.0);
        sum += term;
    }
    let phi = (-0.5 * x2).exp() / (2.0 * std::f64::consts::PI).sqrt();
    0.5 + phi * sum
}

#[test]
fn normal_cdf_is_accurate() {
    // Tabulated values of Φ to 16–17 significant digits.
    for (x, p) in [
        (0.0, 0.5),
        (1.0, 0.841_344_746_068_542_9),
        (-1.0, 0.158_655_253_931_457_05),
        (1.959_963_984_540_054, 0.975),
        (-3.0, 0.001_349_898_031_630_094_6),
        (5.0, 0.999_999_713_348_428_1),
    ] {
        let got = normal_cdf(x);
        assert!((got - p).abs() < 1e-14, "Φ({x}) = {got}, expected {p}");
    }
}

/// The one-sample KS statistic sup |F_n − F| against a continuous CDF.
fn ks_one_sample(mut xs: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter().enumerate().fold(0.0f64, |d, (i, &x)| {
        let f = cdf(x);
        d.max((i + 1) as f64 / n - f).max(f - i as f64 / n)
    })
}

const N_KS1: u32 = 1_000_000;

#[test]
fn gaussian_one_sample_ks_against_the_normal_cdf() {
    let crit = ks_c(ALPHA) / (N_KS1 as f64).sqrt();
    let keys: Vec<_> = keys_by_step(N_KS1, Stream::Action).collect();
    let z32: Vec<f64> = keys.iter().map(|&k| gaussian::<f32>(k) as f64).collect();
    let z64: Vec<f64> = keys.iter().map(|&k| gaussian::<f64>(k)).collect();
    let d32 = ks_one_sample(z32, normal_cdf);
    let d64 = ks_one_sample(z64, normal_cdf);
    println!("one-sample KS vs Φ: f32 D = {d32:.6}, f64 D = {d64:.6}, critical value {crit:.6}");
    assert!(d32 < crit, "f32: D = {d32} ≥ {crit}");
    assert!(d64 < crit, "f64: D = {d64} ≥ {crit}");
}

#[test]
fn uniform_one_sample_ks() {
    let crit = ks_c(ALPHA) / (N_KS1 as f64).sqrt();
    let keys: Vec<_> = keys_by_run(N_KS1, Stream::Action).collect();
    let u32s: Vec<f64> = keys.iter().map(|&k| uniform::<f32>(k) as f64).collect();
    let u64s: Vec<f64> = keys.iter().map(|&k| uniform::<f64>(k)).collect();
    let d32 = ks_one_sample(u32s, |u| u.clamp(0.0, 1.0));
    let d64 = ks_one_sample(u64s, |u| u.clamp(0.0, 1.0));
    println!(
        "one-sample KS vs U(0,1): f32 D = {d32:.6}, f64 D = {d64:.6}, critical value {crit:.6}"
    );
    assert!(d32 < crit, "f32: D = {d32} ≥ {crit}");
    assert!(d64 < crit, "f64: D = {d64} ≥ {crit}");
}
