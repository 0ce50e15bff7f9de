//! One finished instance as the journal stores it: the whole [`RunResult`],
//! every float exact (finite ones as JSON numbers, which round-trip; others
//! as their bit pattern in hex, so NaN payloads survive too).

use acrl_reference::agent::DivergenceCause;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::experiment::{Divergence, Episode, RunResult};

/// An f64 that serialises exactly, NaN and infinities included.
#[derive(Clone, Copy, Debug)]
pub struct ExactF64(pub f64);

impl PartialEq for ExactF64 {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_bits() == other.0.to_bits()
    }
}

impl Serialize for ExactF64 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_str(&format!("{:016x}", self.0.to_bits()))
        }
    }
}

impl<'de> Deserialize<'de> for ExactF64 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Form {
            Number(f64),
            Bits(String),
        }
        match Form::deserialize(d)? {
            Form::Number(x) => Ok(Self(x)),
            Form::Bits(s) => u64::from_str_radix(&s, 16)
                .map(|b| Self(f64::from_bits(b)))
                .map_err(serde::de::Error::custom),
        }
    }
}

/// Every [`DivergenceCause`], for parsing names back.
const CAUSES: [DivergenceCause; 6] = [
    DivergenceCause::Delta,
    DivergenceCause::Value,
    DivergenceCause::Mean,
    DivergenceCause::LogSigma,
    DivergenceCause::Compatible,
    DivergenceCause::NaturalGradient,
];

/// Parses [`DivergenceCause::name`]'s spelling.
pub fn cause_from_name(name: &str) -> Option<DivergenceCause> {
    CAUSES.into_iter().find(|c| c.name() == name)
}

/// A finished instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceRecord {
    /// The sweep it belongs to: the spec's fingerprint
    /// ([`super::fingerprint::spec_fingerprint`], 16 hex digits), so that a
    /// line of another sweep's journal, or a journal under a `spec.toml`
    /// changed in a value, is refused instead of being taken for this
    /// sweep's result.
    pub sweep: String,
    /// The instance index.
    pub index: u64,
    /// Whether the backend that ran it promised bit-exact results.
    pub bit_exact: bool,
    /// Steps taken.
    pub steps: u64,
    /// Episodes: (total reward, steps, reached terminal).
    pub episodes: Vec<(ExactF64, u64, bool)>,
    /// Mean reward of each completed bin.
    pub bins: Vec<ExactF64>,
    /// (step, cause name) when the run diverged.
    pub diverged: Option<(u64, String)>,
    /// The final weights' fingerprint.
    pub fingerprint: u64,
    /// The final weight sums and r̄.
    pub sums: [ExactF64; 6],
}

impl InstanceRecord {
    /// The record of `result`, instance `index` of the sweep whose spec
    /// fingerprint is `sweep`.
    pub fn new(sweep: &str, index: u64, bit_exact: bool, result: &RunResult) -> Self {
        Self {
            sweep: sweep.to_owned(),
            index,
            bit_exact,
            steps: result.steps,
            episodes: result
                .episodes
                .iter()
                .map(|e| (ExactF64(e.total_reward), e.steps, e.reached_terminal))
                .collect(),
            bins: result.reward_bins.iter().copied().map(ExactF64).collect(),
            diverged: result.diverged.map(|d| (d.step, d.cause.name().to_owned())),
            fingerprint: result.fingerprint,
            sums: result.weight_sums.map(ExactF64),
        }
    }

    /// The result back; `None` if the divergence cause is unknown.
    pub fn result(&self) -> Option<RunResult> {
        let diverged = match &self.diverged {
            None => None,
            Some((step, name)) => Some(Divergence {
                step: *step,
                cause: cause_from_name(name)?,
            }),
        };
        Some(RunResult {
            episodes: self
                .episodes
                .iter()
                .map(|&(r, steps, reached_terminal)| Episode {
                    total_reward: r.0,
                    steps,
                    reached_terminal,
                })
                .collect(),
            reward_bins: self.bins.iter().map(|b| b.0).collect(),
            steps: self.steps,
            diverged,
            fingerprint: self.fingerprint,
            weight_sums: self.sums.map(|s| s.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_exactly() {
        for x in [
            0.1,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::from_bits(0x7ff8_0000_0000_1234),
            1e-310,
        ] {
            let json = serde_json::to_string(&ExactF64(x)).unwrap();
            let back: ExactF64 = serde_json::from_str(&json).unwrap();
            assert_eq!(back, ExactF64(x), "{x} via {json}");
        }
    }

    #[test]
    fn every_cause_parses_back() {
        for c in CAUSES {
            assert_eq!(cause_from_name(c.name()), Some(c));
        }
    }
}
