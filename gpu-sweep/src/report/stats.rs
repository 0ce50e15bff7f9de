//! Statistics over runs: mean, standard error, and Welch's t-test with the
//! Student t distribution's CDF (through the regularized incomplete beta
//! function, Numerical Recipes' continued fraction and Lanczos' ln Γ).
//!
//! Nothing here returns NaN for finite input: degenerate cases (fewer than
//! two runs per side, zero variance on both sides) are spelled out.

/// Mean and standard error of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanSe {
    /// The sample mean (0 for an empty sample).
    pub mean: f64,
    /// The standard error of the mean: s / √n with the n − 1 variance (0 for
    /// fewer than two values).
    pub se: f64,
    /// The sample size.
    pub n: usize,
}

/// The sample mean; 0 for an empty slice.
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        0.0
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

/// The unbiased (n − 1) sample variance; 0 for fewer than two values.
pub fn variance(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return 0.0;
    }
    let m = mean(xs);
    xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64
}

/// Mean and standard error of `xs`.
pub fn mean_se(xs: &[f64]) -> MeanSe {
    let n = xs.len();
    let se = if n < 2 {
        0.0
    } else {
        (variance(xs) / n as f64).sqrt()
    };
    MeanSe {
        mean: mean(xs),
        se,
        n,
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error < 1e-14).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The continued fraction of the incomplete beta function (modified Lentz,
/// as Numerical Recipes' `betacf`); NaN if it has not converged to 1e-15
/// in 10,000 terms (never seen: on the side [`incomplete_beta`] picks it
/// takes O(√max(a, b)) terms).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const EPS: f64 = 1e-15;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / away_from_zero(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=10_000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / away_from_zero(1.0 + aa * d);
        c = away_from_zero(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / away_from_zero(1.0 + aa * d);
        c = away_from_zero(1.0 + aa / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            return h;
        }
    }
    f64::NAN
}

/// Lentz's guard: a partial denominator within 10⁻³⁰⁰ of 0 replaced by
/// 10⁻³⁰⁰, so that no step divides by zero.
fn away_from_zero(v: f64) -> f64 {
    const TINY: f64 = 1e-300;
    if v.abs() < TINY { TINY } else { v }
}

/// The regularized incomplete beta function I_x(a, b), for a, b > 0 and x
/// in [0, 1] (clamped).
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    // At x = 0 or 1 a·ln x or b·ln(1 − x) is −∞, the front factor 0, and
    // the value 0 or 1 − 0 = 1 without a case of its own.
    let x = x.clamp(0.0, 1.0);
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `df` > 0 degrees of freedom (df may be
/// fractional, as Welch's is).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    // t = ±∞: x = df/(df + ∞) = 0, so the tail is 0, the value 1 or 0.
    let tail = 0.5 * incomplete_beta(df / 2.0, 0.5, df / (df + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// A proportion's Wilson score interval: `k` of `n` at confidence 95 %
/// (Wilson 1927; z = 1.959964, the standard normal's 0.975 quantile), as
/// (k/n, lo, hi). It stays inside [0, 1] and is not degenerate at 0 or `n`,
/// unlike the Wald interval. `None` for `n = 0` or `k > n`.
pub fn wilson(k: usize, n: usize) -> Option<(f64, f64, f64)> {
    if n == 0 || k > n {
        return None;
    }
    let z = 1.959_963_984_540_054_f64;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    Some((p, (centre - half).max(0.0), (centre + half).min(1.0)))
}

/// Welch's two-sample t-test of the one-sided alternative "mean of `x` >
/// mean of `y`".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Welch {
    /// x's mean and standard error.
    pub x: MeanSe,
    /// y's mean and standard error.
    pub y: MeanSe,
    /// t = (x̄ − ȳ) / √(s²ₓ/nₓ + s²ᵧ/nᵧ); ±∞ when both variances are 0 and
    /// the means differ, 0 when they are equal.
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom (nₓ + nᵧ − 2 when both
    /// variances are 0).
    pub df: f64,
    /// The one-sided p-value P(T ≥ t) under "equal means".
    pub p_greater: f64,
}

impl Welch {
    /// The p-value of the opposite one-sided alternative (mean of x < mean of y).
    pub fn p_less(&self) -> f64 {
        t_cdf(self.t, self.df)
    }
}

/// Welch's t-test of "mean x > mean y"; `None` when either sample has fewer
/// than two values.
pub fn welch_greater(x: &[f64], y: &[f64]) -> Option<Welch> {
    if x.len() < 2 || y.len() < 2 {
        return None;
    }
    let (mx, my) = (mean_se(x), mean_se(y));
    let (vx, vy) = (variance(x) / x.len() as f64, variance(y) / y.len() as f64);
    let se2 = vx + vy;
    let diff = mx.mean - my.mean;
    if se2 == 0.0 {
        let t = if diff > 0.0 {
            f64::INFINITY
        } else if diff < 0.0 {
            f64::NEG_INFINITY
        } else {
            0.0
        };
        let p_greater = if diff > 0.0 {
            0.0
        } else if diff < 0.0 {
            1.0
        } else {
            0.5
        };
        let df = (x.len() + y.len() - 2) as f64;
        return Some(Welch {
            x: mx,
            y: my,
            t,
            df,
            p_greater,
        });
    }
    let t = diff / se2.sqrt();
    let df = se2 * se2 / (vx * vx / (x.len() - 1) as f64 + vy * vy / (y.len() - 1) as f64);
    let p_greater = t_cdf(-t, df);
    Some(Welch {
        x: mx,
        y: my,
        t,
        df,
        p_greater,
    })
}

/// The `p`-quantile of Student's t with `df` > 0 degrees of freedom, for p
/// in (0, 1): the t with [`t_cdf`]`(t, df) = p`, by 61 bisections of
/// [−10⁶, 10⁶], the fewest that narrow it below 1e-12 (2·10⁶ / 2⁶¹ ≈
/// 8.7e-13).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    let (mut lo, mut hi) = (-1e6, 1e6);
    for _ in 0..61 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lentz's guard replaces what is strictly within 10⁻³⁰⁰ of 0 (either
    /// sign) by +10⁻³⁰⁰ and leaves everything else, −10⁻³⁰⁰ included.
    #[test]
    fn the_guard_replaces_only_what_is_strictly_within_its_bound() {
        for v in [0.0, -0.0, 1e-301, -1e-301, 5e-324] {
            assert_eq!(away_from_zero(v).to_bits(), 1e-300f64.to_bits(), "{v:e}");
        }
        for v in [1e-300, -1e-300, 0.5, -2.0] {
            assert_eq!(away_from_zero(v).to_bits(), v.to_bits(), "{v:e}");
        }
    }

    #[test]
    fn gamma_of_integers() {
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
    }

    #[test]
    fn t_quantile_inverts_the_cdf() {
        // t₀.₉₅ for df = 18 (tables: 1.734064).
        assert!((t_quantile(0.95, 18.0) - 1.734_063_6).abs() < 1e-6);
        assert!((t_cdf(t_quantile(0.9, 7.5), 7.5) - 0.9).abs() < 1e-10);
    }
}
