//! `AgentConfig::validate` accepts exactly the configurations its
//! documentation allows, and names the field it refuses.
//!
//! The rule is written out here from the documentation: γ, λ ∈ [0, 1]; the
//! step sizes, the trace threshold, ε and σ_min finite and ≥ 0; σ0 finite and
//! positive; μ's offset and the initial r̄ finite; the divergence bound > 0; at
//! least one feature. Each case spoils one field of a valid configuration
//! with a value drawn from the edges (NaN, ±∞, −0, the smallest
//! subnormals, 1 ± one ulp) or anywhere in f64, and compares the verdict and
//! the field named with the rule's.

use acrl_reference::agent::{Agent, AgentConfig};
use acrl_reference::algorithm::{Algorithm, Setting};
use proptest::prelude::*;

/// The fields that take a number, and what the documentation asks of them.
#[derive(Clone, Copy, Debug)]
enum Rule {
    /// Finite and in [0, 1].
    Unit,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
    /// Finite.
    Finite,
    /// > 0 (NaN refused).
    Greater,
}

const FIELDS: [(&str, Rule); 14] = [
    ("gamma", Rule::Unit),
    ("lambda", Rule::Unit),
    ("alpha_v", Rule::NonNegative),
    ("alpha_u", Rule::NonNegative),
    ("alpha_r", Rule::NonNegative),
    ("alpha_w", Rule::NonNegative),
    ("trace_threshold", Rule::NonNegative),
    ("sigma_epsilon", Rule::NonNegative),
    ("sigma_min", Rule::NonNegative),
    ("sigma_scale", Rule::Positive),
    ("mean_offset", Rule::Finite),
    ("r_bar0", Rule::Finite),
    ("divergence", Rule::Greater),
    ("n_features", Rule::Greater),
];

fn allowed(rule: Rule, x: f64) -> bool {
    let finite = !x.is_nan() && x != f64::INFINITY && x != f64::NEG_INFINITY;
    match rule {
        Rule::Unit => finite && (0.0..=1.0).contains(&x),
        Rule::NonNegative => finite && x >= 0.0,
        Rule::Positive => finite && x > 0.0,
        Rule::Finite => finite,
        Rule::Greater => x > 0.0,
    }
}

fn valid() -> AgentConfig<f64> {
    let mut c = AgentConfig::new(
        Algorithm::INACS,
        Setting::AverageReward,
        9,
        0.5,
        0.1,
        0.01,
        0.001,
    );
    c.gamma = 0.9;
    c.trace_threshold = 1e-8;
    c
}

fn spoil(c: &mut AgentConfig<f64>, field: &str, x: f64) {
    match field {
        "gamma" => c.gamma = x,
        "lambda" => c.lambda = x,
        "alpha_v" => c.alpha_v = x,
        "alpha_u" => c.alpha_u = x,
        "alpha_r" => c.alpha_r = x,
        "alpha_w" => c.alpha_w = x,
        "trace_threshold" => c.trace_threshold = x,
        "sigma_epsilon" => c.policy.sigma_epsilon = x,
        "sigma_min" => c.policy.sigma_min = x,
        "sigma_scale" => c.policy.sigma_scale = x,
        "mean_offset" => c.policy.mean_offset = x,
        "r_bar0" => c.r_bar0 = x,
        "divergence" => c.divergence.max_abs = x,
        // A count: the value's integer part, negative and NaN as 0.
        "n_features" => c.n_features = if x >= 1.0 { x.min(1e6) as usize } else { 0 },
        _ => unreachable!("{field}"),
    }
}

fn edge_or_any() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::MIN_POSITIVE,
            -1.0,
            0.5,
            1.0,
            1.0 - f64::EPSILON / 2.0,
            1.0 + f64::EPSILON,
            2.0,
            f64::MAX,
            f64::MIN,
        ]),
        any::<f64>(),
        -2.0..2.0f64,
    ]
}

#[test]
fn the_valid_configuration_is_valid() {
    valid().validate().unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn prop_validate_applies_the_documented_rule_to_each_field(
        which in 0..FIELDS.len(),
        x in edge_or_any(),
    ) {
        let (field, rule) = FIELDS[which];
        let mut c = valid();
        spoil(&mut c, field, x);
        let expected = if field == "n_features" { c.n_features >= 1 } else { allowed(rule, x) };
        match c.validate() {
            Ok(()) => prop_assert!(expected, "{field} = {x} accepted"),
            Err(e) => {
                prop_assert!(!expected, "{field} = {x} refused: {e}");
                prop_assert_eq!(e.field, field);
                // The agent refuses what validate refuses.
                prop_assert!(Agent::new(c).is_err());
            }
        }
    }
}
