//! The Gaussian policy of Section IV and its compatible features, eq. (9)–(10).
//!
//! With binary features x(s) shared by the mean and the standard deviation:
//! ```text
//! μ(s) = u_μ·x(s) + μ0
//! σ(s) = max(σ_min, σ0·exp(clamp(u_σ·x(s), −G, G)) + ε)
//! ```
//! The paper has μ0 = 0, σ0 = 1, ε = 0, σ_min = 0 and no guard; RLPark adds
//! ε = 1e-7 (`Utils.EPSILON`) and μ0, σ0 (`NormalDistribution(random, μ0, σ0)`);
//! the robot (Section VI) bounds σ ≥ 1. The guard G = [`Real::EXP_GUARD`] keeps
//! `exp` finite so a diverging u_σ is caught by the divergence rule rather than
//! producing an infinity inside the update.
//!
//! Compatible features are scalar coefficients times x(s), computed from the
//! sampled action a **before clipping** and the μ, σ that sampled it. The three
//! variants of σ² scaling ([`SigmaScaling`]):
//!
//! | variant | mean coefficient | σ coefficient | where |
//! |---|---|---|---|
//! | `None` | (a−μ)/σ² — eq. (9) | (a−μ)²/σ² − 1 — eq. (10) | AC, INAC; RLPark `NormalDistribution` |
//! | `Both` | (a−μ) = σ²·(9) | (a−μ)² − σ² = σ²·(10) | AC-S, INAC-S of Section V; RLPark `NormalDistributionScaled` |
//! | `MeanOnly` | (a−μ) | (a−μ)²/σ² − 1 | the robot, Section VI; RLPark `NormalDistributionSkewed` |
//!
//! The scaled coefficients are computed in closed form (as RLPark does), not as
//! σ²·((a−μ)/σ²), which would round differently.

use crate::real::Real;

/// Which compatible features are multiplied by σ² (Williams' step size α·σ²).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SigmaScaling {
    /// Eq. (9) and (10) as written.
    None,
    /// Both the mean's and σ's features × σ² (Section V's AC-S and INAC-S).
    Both,
    /// Only the mean's features × σ² (Section VI's robot).
    MeanOnly,
}

impl SigmaScaling {
    /// The name used by the trace format and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Both => "both",
            Self::MeanOnly => "mean",
        }
    }

    /// Parses [`SigmaScaling::name`]'s spelling.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Self::None),
            "both" => Some(Self::Both),
            "mean" => Some(Self::MeanOnly),
            _ => None,
        }
    }
}

/// The constants of the policy's parameterisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolicyParams<R> {
    /// μ0, added to u_μ·x.
    pub mean_offset: R,
    /// σ0, multiplying exp(u_σ·x).
    pub sigma_scale: R,
    /// ε, added to σ0·exp(u_σ·x).
    pub sigma_epsilon: R,
    /// σ_min, a lower bound on σ (0: none).
    pub sigma_min: R,
}

impl<R: Real> PolicyParams<R> {
    /// The paper's policy: μ0 = 0, σ0 = 1, ε = 0, no lower bound.
    pub fn paper() -> Self {
        Self {
            mean_offset: R::ZERO,
            sigma_scale: R::ONE,
            sigma_epsilon: R::ZERO,
            sigma_min: R::ZERO,
        }
    }

    /// RLPark's `NormalDistribution(random, 0, 1)`: ε = 1e-7 (`Utils.EPSILON`).
    pub fn rlpark() -> Self {
        Self {
            sigma_epsilon: R::from_f64(1e-7),
            ..Self::paper()
        }
    }
}

/// μ(s) and σ(s) at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian<R> {
    /// The mean μ(s).
    pub mu: R,
    /// The standard deviation σ(s).
    pub sigma: R,
}

/// The coefficients of the compatible features: ∇_{u_μ} log π = `mean`·x(s) and
/// ∇_{u_σ} log π = `sigma`·x(s) (scaled per [`SigmaScaling`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compatible<R> {
    /// Coefficient of x(s) in the mean's compatible features.
    pub mean: R,
    /// Coefficient of x(s) in σ's compatible features.
    pub sigma: R,
}

/// `w·x` for binary features: the sum of the active entries of `w`, in the
/// order of `x` (tiling order, constant last), starting from 0.
#[inline]
pub fn dot_active<R: Real>(w: &[R], x: &[u32]) -> R {
    let mut sum = R::ZERO;
    for &i in x {
        sum += w[i as usize];
    }
    sum
}

impl<R: Real> Gaussian<R> {
    /// μ(s) = u_μ·x + μ0 and σ(s) = max(σ_min, σ0·exp(clamp(u_σ·x, ±G)) + ε).
    pub fn at(u_mu: &[R], u_sigma: &[R], x: &[u32], p: &PolicyParams<R>) -> Self {
        Self::from_dots(dot_active(u_mu, x), dot_active(u_sigma, x), p)
    }

    /// The policy from the dot products u_μᵀx (`mean_dot`) and u_σᵀx
    /// (`sigma_dot`), for implementations that keep the weights elsewhere.
    pub fn from_dots(mean_dot: R, sigma_dot: R, p: &PolicyParams<R>) -> Self {
        let mu = mean_dot + p.mean_offset;
        let s = sigma_dot.clamp_to(-R::EXP_GUARD, R::EXP_GUARD);
        let sigma = (s.exp() * p.sigma_scale + p.sigma_epsilon).max_of(p.sigma_min);
        Self { mu, sigma }
    }

    /// The action `z·σ + μ` for a standard normal draw `z` (unclipped).
    #[inline]
    pub fn sample(&self, z: R) -> R {
        z * self.sigma + self.mu
    }

    /// The compatible features' coefficients for action `a`, eq. (9)–(10),
    /// scaled per `scaling`.
    pub fn compatible(&self, a: R, scaling: SigmaScaling) -> Compatible<R> {
        let d = a - self.mu;
        let sigma2 = self.sigma * self.sigma;
        match scaling {
            SigmaScaling::None => Compatible {
                mean: d / sigma2,
                sigma: (d * d) / sigma2 - R::ONE,
            },
            SigmaScaling::Both => Compatible {
                mean: d,
                sigma: d * d - sigma2,
            },
            SigmaScaling::MeanOnly => Compatible {
                mean: d,
                sigma: (d * d) / sigma2 - R::ONE,
            },
        }
    }

    /// ln N(a; μ, σ²) = −(a−μ)²/(2σ²) − ln σ − ½ ln 2π, for tests and reports.
    pub fn log_density(&self, a: R) -> R {
        let d = a - self.mu;
        let half_ln_two_pi = R::from_f64(0.5 * std::f64::consts::TAU.ln());
        -(d * d) / (R::from_f64(2.0) * self.sigma * self.sigma) - self.sigma.ln() - half_ln_two_pi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_coefficients_are_sigma_squared_times_unscaled() {
        let g = Gaussian {
            mu: 0.25f64,
            sigma: 0.5,
        };
        let a = 1.0;
        let plain = g.compatible(a, SigmaScaling::None);
        let both = g.compatible(a, SigmaScaling::Both);
        let mean_only = g.compatible(a, SigmaScaling::MeanOnly);
        assert!((both.mean - 0.25 * plain.mean).abs() < 1e-15);
        assert!((both.sigma - 0.25 * plain.sigma).abs() < 1e-15);
        assert_eq!(mean_only.sigma, plain.sigma);
        assert_eq!(mean_only.mean, both.mean);
    }

    #[test]
    fn sigma_is_bounded_below_and_the_exponent_guarded() {
        let x = [0u32];
        let p = PolicyParams {
            sigma_min: 1.0f32,
            ..PolicyParams::paper()
        };
        assert_eq!(Gaussian::at(&[0.0], &[-50.0], &x, &p).sigma, 1.0);
        let g = Gaussian::at(&[0.0], &[1e30f32], &x, &PolicyParams::paper());
        assert!(g.sigma.is_finite());
    }
}
