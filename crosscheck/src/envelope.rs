//! The envelope: how far rounding alone can move each reported value of an
//! agent trace, measured on that trace.
//!
//! A correct implementation rounds differently from the reference (another
//! summation order, another libm), and learning amplifies the differences:
//! ψ's 1/σ² and δ feed every weight, so on a long run a correct
//! implementation's values drift from the reference's by an amount that
//! depends on the run, and no fixed tolerance fits every run. The envelope
//! replays the trace K more times through the same reference equations
//! with every operation stochastically rounded
//! ([`acrl_reference::mca::Stochastic`]), fed the same recorded inputs. At
//! each step and for each field, the *spread* s is the root mean square of
//! the K replays' departures from the round-to-nearest replay ("ours"), and
//! a third party's value passes when
//! ```text
//! |ours − theirs| ≤ k·s + floor·ε·max(|theirs|, S)
//! ```
//! with ε = 2⁻⁵² (f64) or 2⁻²³ (f32) and S the field's scale (the magnitudes
//! summed to form it, [`crate::compare`]). The floor covers steps where the K
//! replays happen to agree with ours (s = 0) but another implementation's
//! rounding of the same operations does not. Defaults: K = 8, k = 10,
//! floor = 64 (docs/crosscheck.md says how they were chosen).
//!
//! The replays are independent: each holds its own agent, and its random
//! stream is set from (seed, replay, step) before every step, so a report
//! is the same whatever the number of threads. They run in batches of
//! steps over the available cores.

use acrl_reference::Real;
use acrl_reference::agent::{Agent, AgentConfig, Learner, Transition};
use acrl_reference::fast::FastAgent;
use acrl_reference::mca::{self, Base, Rounding, Stochastic};
use serde::Serialize;

use crate::replay_agent::{FIELDS, Input, Wanted, reported_values};

/// The envelope's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Envelope {
    /// K, the number of randomised-rounding replays.
    pub replays: usize,
    /// The seed of their random streams.
    pub seed: u64,
    /// k: how many spreads a value may lie from ours.
    pub k: f64,
    /// The floor, in units of ε·max(|theirs|, S).
    pub floor_ulps: f64,
    /// b: how many times the directed-rounding replays' drift a value may
    /// lie from ours, beyond the spread (0: no directed replays).
    pub drift: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            replays: 8,
            seed: 1,
            k: 10.0,
            floor_ulps: 64.0,
            drift: 2.0,
        }
    }
}

impl Envelope {
    /// The allowance for a value `theirs` of scale `scale` where the
    /// stochastic replays' spread is `spread` and the directed ones' drift
    /// `drift`, in a precision whose ε is `eps`.
    pub fn allowance(&self, spread: f64, drift: f64, theirs: f64, scale: f64, eps: f64) -> f64 {
        self.k * spread + self.drift * drift + self.floor_ulps * eps * theirs.abs().max(scale.abs())
    }

    /// The rule in words, for reports.
    pub fn describe(&self) -> String {
        if self.drift > 0.0 {
            format!(
                "|ours − theirs| ≤ {k}·s + {b}·d + {f}·ε·max(|theirs|, S), s = the spread of {n} stochastically rounded replays (seed {seed}), d = the drift of the replays rounded up and rounded down, S = the magnitudes summed to form the value",
                k = self.k,
                b = self.drift,
                f = self.floor_ulps,
                n = self.replays,
                seed = self.seed
            )
        } else {
            format!(
                "|ours − theirs| ≤ {k}·s + {f}·ε·max(|theirs|, S), s = the spread of {n} stochastically rounded replays (seed {seed}), S = the magnitudes summed to form the value",
                k = self.k,
                f = self.floor_ulps,
                n = self.replays,
                seed = self.seed
            )
        }
    }
}

/// One randomised-rounding replay.
struct Replay<R: Base> {
    index: u64,
    /// Stochastic, or directed (the drift's replays).
    rounding: Rounding,
    /// The fast agent for A, AC and AC-S, the same process as the
    /// reference's (`acrl_reference::mca`'s tests); the reference agent for
    /// INAC and INAC-S, whose fast catch-up of u is not.
    agent: Box<dyn Learner<Stochastic<R>> + Send>,
    /// The step position at which its update stopped being finite.
    diverged: Option<u64>,
    /// Its reported values at each step of the current batch (NaN once diverged).
    values: Vec<[f64; FIELDS.len()]>,
}

impl<R: Base> Replay<R> {
    fn run(&mut self, seed: u64, batch: &[Input], wanted: &Wanted) {
        mca::set_rounding(self.rounding);
        self.values.clear();
        for step in batch {
            if self.diverged.is_some() {
                self.values.push([f64::NAN; FIELDS.len()]);
                continue;
            }
            mca::set_stream(replay_stream(seed, self.index, step.position));
            if step.episode_start {
                self.agent.begin_episode();
            }
            let report = self.agent.update(&Transition {
                x: &step.x,
                a: Stochastic(R::from_f64(step.a)),
                r: Stochastic(R::from_f64(step.r)),
                x_next: step.x_next.as_deref(),
            });
            if report.diverged.is_some() {
                self.diverged = Some(step.position);
                self.values.push([f64::NAN; FIELDS.len()]);
            } else {
                // The weight sums in `R`, rounded to nearest: another
                // implementation's summation order is the floor's to cover;
                // the spread of a sum is its weights' spread (and a
                // stochastically rounded sum of every weight at every step
                // would cost more than the update).
                self.values.push(reported_values(
                    self.agent.as_ref(),
                    &report,
                    wanted,
                    |w: &[Stochastic<R>], start| Stochastic(w.iter().fold(start.0, |s, x| s + x.0)),
                ));
            }
        }
        mca::set_rounding(Rounding::Stochastic);
    }
}

/// The random stream of replay `replay` at step `position`:
/// mix(mix(seed ⊕ replay·2⁴⁰) ⊕ position), mix a bijection, so every step of
/// a replay has a stream of its own, and (with overwhelming odds, checked
/// for the first 4,096 steps of 10 replays) so does every replay.
fn replay_stream(seed: u64, replay: u64, position: u64) -> u64 {
    mca::mix(mca::mix(seed ^ (replay << 40)) ^ position)
}

/// The K replays of one trace.
pub(crate) struct Ensemble<R: Base> {
    envelope: Envelope,
    replays: Vec<Replay<R>>,
}

impl<R: Base> Ensemble<R> {
    /// K agents of configuration `cfg` (in `R`), all weights 0.
    pub(crate) fn new(envelope: Envelope, cfg: &AgentConfig<R>) -> Result<Self, String> {
        let cfg = stochastic_config(cfg);
        let directed: &[Rounding] = if envelope.drift > 0.0 {
            &[Rounding::Upward, Rounding::Downward]
        } else {
            &[]
        };
        let roundings = std::iter::repeat_n(Rounding::Stochastic, envelope.replays)
            .chain(directed.iter().copied());
        let replays = roundings
            .zip(0u64..)
            .map(|(rounding, index)| {
                Ok(Replay {
                    index,
                    rounding,
                    agent: if cfg.algorithm.is_natural() {
                        Box::new(Agent::new(cfg).map_err(|e| e.to_string())?)
                    } else {
                        Box::new(FastAgent::new(cfg).map_err(|e| e.to_string())?)
                    },
                    diverged: None,
                    values: Vec::new(),
                })
            })
            .collect::<Result<_, String>>()?;
        Ok(Self { envelope, replays })
    }

    /// Runs every replay over `batch`, on up to as many threads as cores.
    pub(crate) fn run(&mut self, batch: &[Input], wanted: &Wanted) {
        let seed = self.envelope.seed;
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(self.replays.len())
            .max(1);
        if threads == 1 {
            self.replays
                .iter_mut()
                .for_each(|r| r.run(seed, batch, wanted));
            return;
        }
        let per = self.replays.len().div_ceil(threads);
        std::thread::scope(|s| {
            for chunk in self.replays.chunks_mut(per) {
                s.spawn(move || chunk.iter_mut().for_each(|r| r.run(seed, batch, wanted)));
            }
        });
    }

    /// The spread of field `field` at batch step `i` about `ours`: the root
    /// mean square of the live replays' departures (0 when none is live).
    pub(crate) fn spread(&self, i: usize, field: usize, ours: f64) -> f64 {
        let (mut sum, mut n) = (0.0, 0u32);
        for r in self
            .replays
            .iter()
            .filter(|r| r.rounding == Rounding::Stochastic)
        {
            let v = r.values[i][field];
            if !v.is_nan() {
                sum += (v - ours) * (v - ours);
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            (sum / f64::from(n)).sqrt()
        }
    }

    /// The drift of field `field` at batch step `i` from `ours`: the largest
    /// departure of a live directed-rounding replay (0 when there is none).
    pub(crate) fn drift(&self, i: usize, field: usize, ours: f64) -> f64 {
        self.replays
            .iter()
            .filter(|r| r.rounding != Rounding::Stochastic)
            .map(|r| r.values[i][field])
            .filter(|v| !v.is_nan())
            .fold(0.0, |d, v| d.max((v - ours).abs()))
    }

    /// The first step position at which a replay's update stopped being
    /// finite: from there on rounding alone can make the run diverge.
    pub(crate) fn first_stop(&self) -> Option<u64> {
        self.replays.iter().filter_map(|r| r.diverged).min()
    }

    /// The parameters.
    pub(crate) fn envelope(&self) -> &Envelope {
        &self.envelope
    }

    /// Replays whose update stopped being finite, with the step position.
    pub(crate) fn diverged(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        self.replays
            .iter()
            .filter_map(|r| r.diverged.map(|p| (r.index, p)))
    }
}

/// `cfg` with every number the same value in [`Stochastic`] arithmetic.
fn stochastic_config<R: Base>(cfg: &AgentConfig<R>) -> AgentConfig<Stochastic<R>> {
    let s = Stochastic;
    AgentConfig {
        algorithm: cfg.algorithm,
        sigma_scaling: cfg.sigma_scaling,
        setting: cfg.setting,
        n_features: cfg.n_features,
        gamma: s(cfg.gamma),
        lambda: s(cfg.lambda),
        alpha_v: s(cfg.alpha_v),
        alpha_u: s(cfg.alpha_u),
        alpha_w: s(cfg.alpha_w),
        alpha_r: s(cfg.alpha_r),
        r_bar0: s(cfg.r_bar0),
        trace_threshold: s(cfg.trace_threshold),
        policy: acrl_reference::policy::PolicyParams {
            mean_offset: s(cfg.policy.mean_offset),
            sigma_scale: s(cfg.policy.sigma_scale),
            sigma_epsilon: s(cfg.policy.sigma_epsilon),
            sigma_min: s(cfg.policy.sigma_min),
        },
        divergence: acrl_reference::agent::DivergenceRule {
            max_abs: s(cfg.divergence.max_abs),
        },
    }
}

/// ε of `R`: 2⁻⁵² for f64, 2⁻²³ for f32.
pub(crate) fn epsilon<R: Real>() -> f64 {
    (-(R::FRACTION_BITS as f64)).exp2()
}

#[cfg(test)]
mod tests {
    use super::*;
    use acrl_reference::algorithm::{Algorithm, Setting};

    fn ensemble(envelope: Envelope) -> Ensemble<f64> {
        let cfg = AgentConfig::<f64>::new(
            Algorithm::AC,
            Setting::AverageReward,
            8,
            0.5,
            0.1,
            0.01,
            0.01,
        );
        Ensemble::new(envelope, &cfg).unwrap()
    }

    /// Twenty steps over 8 features, the action and reward inexact in
    /// binary, so every update rounds.
    fn steps() -> Vec<Input> {
        (0..20u64)
            .map(|p| Input {
                position: p,
                episode_start: p == 0,
                x: vec![(p % 8) as u32, ((p + 3) % 8) as u32],
                x_next: Some(vec![((p + 1) % 8) as u32, ((p + 4) % 8) as u32]),
                a: 0.1 * p as f64 - 0.3,
                r: -1.0 + 0.01 * p as f64,
            })
            .collect()
    }

    #[test]
    fn the_rule_names_the_drift_exactly_when_there_are_directed_replays() {
        let with = Envelope::default();
        assert!(with.drift > 0.0);
        assert!(with.describe().contains("+ 2·d +"), "{}", with.describe());
        let without = Envelope { drift: 0.0, ..with };
        assert!(!without.describe().contains("·d"), "{}", without.describe());
        assert!(
            without
                .describe()
                .starts_with("|ours − theirs| ≤ 10·s + 64·ε")
        );
    }

    #[test]
    fn the_directed_replays_exist_exactly_when_the_drift_counts() {
        let k = Envelope::default().replays;
        let roundings =
            |e: &Ensemble<f64>| e.replays.iter().map(|r| r.rounding).collect::<Vec<_>>();
        let mut want = vec![Rounding::Stochastic; k];
        assert_eq!(
            roundings(&ensemble(Envelope {
                drift: 0.0,
                ..Envelope::default()
            })),
            want
        );
        want.extend([Rounding::Upward, Rounding::Downward]);
        assert_eq!(roundings(&ensemble(Envelope::default())), want);
    }

    /// Each replay has its own random stream at every step, the first
    /// included, whatever the seed's bits: at no step do all replays report
    /// the same values.
    #[test]
    fn no_two_replays_share_a_stream_at_any_step() {
        let batch = steps();
        for seed in [1, u64::MAX, 1 << 40] {
            let mut e = ensemble(Envelope {
                replays: 4,
                seed,
                drift: 0.0,
                ..Envelope::default()
            });
            e.run(&batch, &[true; FIELDS.len()]);
            for i in 0..batch.len() {
                let rows: Vec<_> = e
                    .replays
                    .iter()
                    .map(|r| r.values[i].map(f64::to_bits))
                    .collect();
                assert!(
                    rows.iter().any(|row| *row != rows[0]),
                    "seed {seed}: every replay reports the same values at step {i}"
                );
            }
        }
    }

    #[test]
    fn every_step_of_every_replay_has_a_stream_of_its_own() {
        for seed in [1, u64::MAX] {
            let mut seen = std::collections::HashSet::new();
            for replay in 0..10 {
                for position in 0..4096 {
                    assert!(
                        seen.insert(replay_stream(seed, replay, position)),
                        "seed {seed}: replay {replay} step {position} shares a stream"
                    );
                }
            }
        }
    }

    /// The spread over hand-set values: departures 1, 1, 1, 5, −1, −1 from
    /// ours of the live stochastic replays (two more NaN, the directed ones
    /// far off) give the root mean square √(30/6) = √5.
    #[test]
    fn the_spread_is_the_rms_departure_of_the_live_stochastic_replays() {
        let mut e = ensemble(Envelope::default());
        let ours = 1.0;
        let values = [
            2.0,
            2.0,
            2.0,
            6.0,
            f64::NAN,
            f64::NAN,
            0.0,
            0.0,
            100.0,
            -100.0,
        ];
        assert_eq!(e.replays.len(), values.len());
        for (r, v) in e.replays.iter_mut().zip(values) {
            r.values = vec![[v; FIELDS.len()]];
        }
        assert_eq!(e.spread(0, 3, ours), 5f64.sqrt());
        assert_eq!(e.drift(0, 3, ours), 101.0);
        for r in &mut e.replays {
            r.values = vec![[f64::NAN; FIELDS.len()]];
        }
        assert_eq!(e.spread(0, 3, ours).to_bits(), 0f64.to_bits());
        assert_eq!(e.drift(0, 3, ours).to_bits(), 0f64.to_bits());
    }

    #[test]
    fn the_first_stop_is_the_earliest_divergence_of_any_replay() {
        let mut e = ensemble(Envelope::default());
        assert_eq!(e.first_stop(), None);
        e.replays[2].diverged = Some(7);
        e.replays[9].diverged = Some(3);
        e.replays[5].diverged = Some(11);
        assert_eq!(e.first_stop(), Some(3));
        assert_eq!(e.diverged().collect::<Vec<_>>(), [(2, 7), (5, 11), (9, 3)]);
    }
}
