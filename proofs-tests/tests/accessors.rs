//! What the agents and the tile coder report about themselves, each against
//! its definition written out here: the weights' fingerprint (FNV-1a over
//! the bits), v·x, the divergence cause, the bias flag, and the tile coder's
//! refusals of bad ranges and groups.

use acrl_reference::agent::{Agent, AgentConfig, Learner, Transition, Weights};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::fast::FastAgent;
use acrl_reference::tiles::{TileCoder, TileCoderError, TilingGroup};
use proptest::prelude::*;

/// FNV-1a, 64 bits, over the little-endian bytes of r̄ and then of every
/// weight of v, u_μ, u_σ, w_μ, w_σ in order (the documented definition).
fn fnv1a(w: &Weights<f64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let values = std::iter::once(w.r_bar)
        .chain(w.v.iter().copied())
        .chain(w.u_mu.iter().copied())
        .chain(w.u_sigma.iter().copied())
        .chain(w.w_mu.iter().copied())
        .chain(w.w_sigma.iter().copied());
    for x in values {
        for b in x.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

fn weights(n: usize, values: &[f64], r_bar: f64) -> Weights<f64> {
    let part = |k: usize| (0..n).map(|i| values[(k * n + i) % values.len()]).collect();
    Weights {
        v: part(0),
        u_mu: part(1),
        u_sigma: part(2),
        w_mu: part(3),
        w_sigma: part(4),
        r_bar,
    }
}

fn config(algorithm: Algorithm, n: usize) -> AgentConfig<f64> {
    AgentConfig::new(algorithm, Setting::AverageReward, n, 0.5, 0.1, 0.05, 0.01)
}

/// A few transitions over `n` features, each with three active features.
fn transitions(n: u32, steps: u32) -> Vec<([u32; 3], f64, f64, [u32; 3])> {
    (0..steps)
        .map(|t| {
            let x = |s: u32| [s % n, (s * 7 + 1) % n, (s * 13 + 2) % n];
            let a = f64::from(t % 5) * 0.3 - 0.6;
            let r = f64::from(t % 3) - 1.0;
            (x(t), a, r, x(t + 1))
        })
        .collect()
}

fn feed(agent: &mut impl Learner<f64>, run: &[([u32; 3], f64, f64, [u32; 3])]) {
    for (x, a, r, xn) in run {
        agent.update(&Transition {
            x,
            a: *a,
            r: *r,
            x_next: Some(xn),
        });
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The fingerprint is FNV-1a over the bits, and so tells apart any two
    /// weight sets that differ in one value's bits (each FNV-1a step is a
    /// bijection of the state).
    #[test]
    fn prop_fingerprint_is_fnv1a_of_the_bits(
        n in 1usize..6,
        values in prop::collection::vec(any::<f64>(), 1..12),
        r_bar in any::<f64>(),
        which in 0usize..64,
        bit in 0u32..64,
    ) {
        let w = weights(n, &values, r_bar);
        prop_assert_eq!(w.fingerprint(), fnv1a(&w));
        let mut changed = w.clone();
        let k = which % (5 * n + 1);
        let slot = match k {
            0 => &mut changed.r_bar,
            k => {
                let (vector, i) = ((k - 1) / n, (k - 1) % n);
                let v = match vector {
                    0 => &mut changed.v,
                    1 => &mut changed.u_mu,
                    2 => &mut changed.u_sigma,
                    3 => &mut changed.w_mu,
                    _ => &mut changed.w_sigma,
                };
                &mut v[i]
            }
        };
        *slot = f64::from_bits(slot.to_bits() ^ (1 << bit));
        prop_assert_ne!(changed.fingerprint(), w.fingerprint());
    }
}

/// v·x is the sum of v over the active features, in their order, from 0;
/// both agents, in every mode (compact for AC and INAC).
#[test]
fn value_is_the_sum_of_the_active_critic_weights() {
    let run = transitions(40, 60);
    for algorithm in [Algorithm::AC, Algorithm::ACS, Algorithm::INAC] {
        let mut reference = Agent::new(config(algorithm, 40)).unwrap();
        let mut fast = FastAgent::new(config(algorithm, 40)).unwrap();
        feed(&mut reference, &run);
        feed(&mut fast, &run);
        let v = &reference.weights().v;
        assert!(
            v.iter().filter(|&&x| x != 0.0).count() > 10,
            "{algorithm:?}: the critic learned"
        );
        for x in [[0u32, 5, 9], [39, 1, 20], [3, 3, 3]] {
            let expected = x.iter().fold(0.0f64, |s, &i| s + v[i as usize]);
            assert_eq!(
                reference.value(&x).to_bits(),
                expected.to_bits(),
                "{algorithm:?} {x:?}"
            );
            assert_eq!(
                fast.value(&x).to_bits(),
                expected.to_bits(),
                "{algorithm:?} {x:?} (fast)"
            );
        }
    }
}

/// The fast agent reports the divergence the reference reports, at the same
/// step, and none before.
#[test]
fn fast_agent_reports_the_references_divergence() {
    for algorithm in [Algorithm::ACS, Algorithm::INAC] {
        let mut cfg = config(algorithm, 12);
        (cfg.alpha_v, cfg.alpha_u, cfg.alpha_w) = (40.0, 40.0, 40.0);
        let mut reference = Agent::new(cfg).unwrap();
        let mut fast = FastAgent::new(cfg).unwrap();
        let mut diverged_at = None;
        for (t, (x, a, r, xn)) in transitions(12, 400).iter().enumerate() {
            let step = Transition {
                x,
                a: *a,
                r: *r * 100.0,
                x_next: Some(xn),
            };
            reference.update(&step);
            fast.update(&step);
            assert_eq!(
                fast.diverged(),
                reference.diverged(),
                "{algorithm:?}, step {t}"
            );
            if diverged_at.is_none() && reference.diverged().is_some() {
                diverged_at = Some(t);
            }
        }
        assert!(diverged_at.is_some(), "{algorithm:?}: the run diverges");
    }
}

/// `restore` puts back everything that decides the next steps: an agent
/// restored from another's weights, traces and divergence, mid-run, then
/// fed the same transitions, ends with the same bits as the one that ran
/// through; restoring a diverged agent keeps it stopped. Restoring only
/// the weights (or weights and traces) does not, so each part matters.
#[test]
fn restore_continues_exactly_as_the_saved_agent() {
    let run = transitions(20, 80);
    for algorithm in [Algorithm::AC, Algorithm::ACS, Algorithm::INAC] {
        let mut through = Agent::new(config(algorithm, 20)).unwrap();
        feed(&mut through, &run[..40]);
        let (w, e, d) = (
            through.weights().clone(),
            through.traces().clone(),
            through.diverged(),
        );
        assert!(
            e.e_v.iter().any(|&x| x != 0.0),
            "{algorithm:?}: live traces to restore"
        );
        let mut restored = Agent::new(config(algorithm, 20)).unwrap();
        restored.restore(w.clone(), e.clone(), d);
        let mut weights_only = Agent::new(config(algorithm, 20)).unwrap();
        weights_only.set_weights(w);
        feed(&mut through, &run[40..]);
        feed(&mut restored, &run[40..]);
        feed(&mut weights_only, &run[40..]);
        assert_eq!(
            restored.weights().fingerprint(),
            through.weights().fingerprint(),
            "{algorithm:?}"
        );
        assert_eq!(restored.traces(), through.traces(), "{algorithm:?}");
        assert_ne!(
            weights_only.weights().fingerprint(),
            through.weights().fingerprint(),
            "{algorithm:?}: the traces matter"
        );
    }
    let mut cfg = config(Algorithm::ACS, 12);
    (cfg.alpha_v, cfg.alpha_u) = (40.0, 40.0);
    let mut stopped = Agent::new(cfg).unwrap();
    for (x, a, r, xn) in transitions(12, 400) {
        stopped.update(&Transition {
            x: &x,
            a,
            r: r * 100.0,
            x_next: Some(&xn),
        });
    }
    let cause = stopped.diverged().expect("the run diverges");
    let mut restored = Agent::new(cfg).unwrap();
    restored.restore(
        stopped.weights().clone(),
        stopped.traces().clone(),
        Some(cause),
    );
    assert_eq!(restored.diverged(), Some(cause));
    let before = restored.weights().fingerprint();
    feed(&mut restored, &transitions(12, 5));
    assert_eq!(
        restored.weights().fingerprint(),
        before,
        "a diverged agent stays stopped"
    );
}

/// `restore` refuses traces of the wrong length, as `set_weights` does weights.
#[test]
#[should_panic(expected = "trace vector length")]
fn restore_refuses_traces_of_another_length() {
    let mut agent = Agent::new(config(Algorithm::AC, 4)).unwrap();
    let mut traces = agent.traces().clone();
    traces.e_sigma.push(0.0);
    agent.restore(agent.weights().clone(), traces, None);
}

fn group(inputs: Vec<usize>, resolution: u32, n_tilings: u32) -> TilingGroup {
    TilingGroup {
        inputs,
        resolution,
        n_tilings,
    }
}

#[test]
fn has_bias_reports_the_constant_feature() {
    let ranges = [(-1.0f64, 1.0), (0.0, 2.0)];
    for bias in [false, true] {
        let coder = TileCoder::new(&ranges, vec![group(vec![0, 1], 4, 2)], bias).unwrap();
        assert_eq!(coder.has_bias(), bias);
        assert_eq!(coder.n_features(), 2 * 16 + usize::from(bias));
    }
}

/// Every bad range is refused at its input: a bound NaN or infinite, or
/// hi ≤ lo; the other input's range is good.
#[test]
fn bad_ranges_are_refused_at_their_input() {
    let good = (0.0f64, 1.0);
    let bad = [
        (f64::NAN, 1.0),
        (0.0, f64::NAN),
        (f64::NEG_INFINITY, 1.0),
        (0.0, f64::INFINITY),
        (1.0, 1.0),
        (2.0, 1.0),
    ];
    for range in bad {
        for input in 0..2 {
            let mut ranges = [good, good];
            ranges[input] = range;
            let got = TileCoder::new(&ranges, vec![group(vec![0, 1], 4, 2)], true).err();
            assert_eq!(
                got,
                Some(TileCoderError::BadRange { input }),
                "{range:?} at {input}"
            );
        }
    }
}

/// A group with no inputs, no resolution or no tilings is refused, each on
/// its own, naming the group.
#[test]
fn empty_groups_are_refused_by_index() {
    let ranges = [(0.0f64, 1.0), (0.0, 1.0)];
    for bad in [
        group(vec![], 4, 2),
        group(vec![0], 0, 2),
        group(vec![1], 4, 0),
    ] {
        let groups = vec![group(vec![0, 1], 4, 2), bad.clone()];
        let got = TileCoder::new(&ranges, groups, false).err();
        assert_eq!(
            got,
            Some(TileCoderError::EmptyGroup { group: 1 }),
            "{bad:?}"
        );
    }
}

/// The mode each configuration runs, by the rule of the fast agent's module
/// docs: sparse for INAC and INAC-S with a threshold and at least
/// `SPARSE_MIN_FEATURES` features, compact otherwise.
#[test]
fn each_configuration_runs_the_documented_mode() {
    use acrl_reference::fast::{Mode, SPARSE_MIN_FEATURES};
    for algorithm in Algorithm::ALL {
        for theta in [0.0, 1e-8] {
            for n in [1001, SPARSE_MIN_FEATURES - 1, SPARSE_MIN_FEATURES, 9001] {
                let mut cfg = config(algorithm, n);
                cfg.trace_threshold = theta;
                let natural = matches!(algorithm, Algorithm::INAC | Algorithm::INACS);
                let expected = if natural && theta > 0.0 && n >= SPARSE_MIN_FEATURES {
                    Mode::Sparse
                } else {
                    Mode::Compact
                };
                let agent = FastAgent::<f64>::new(cfg).unwrap();
                assert_eq!(
                    agent.mode(),
                    expected,
                    "{algorithm:?}, θ = {theta}, {n} features"
                );
            }
        }
    }
}

/// Compact mode's pass covers every feature with a non-zero trace, and dead
/// features leave it every 64 updates exactly (at the 64th, 128th, …), all
/// of them; in between the count never falls.
#[test]
fn compact_mode_retires_dead_features_every_64_updates() {
    let mut cfg = config(Algorithm::ACS, 1001);
    (cfg.trace_threshold, cfg.alpha_u) = (1e-8, 0.005);
    let mut agent = FastAgent::<f64>::new(cfg).unwrap();
    assert_eq!(agent.mode(), acrl_reference::fast::Mode::Compact);
    // Features 0..30 for 100 steps, then 500..530: the first set's traces
    // (γλ = ½) fall below 1e-8 about 27 steps after their last visit.
    let x = |t: u32| {
        let base = if t < 100 { 0 } else { 500 };
        [
            base + t % 10,
            base + 10 + (t * 3) % 10,
            base + 20 + (t * 7) % 10,
        ]
    };
    let mut previous = 0;
    let mut retired = 0;
    for k in 1..=400u32 {
        let (x0, x1) = (x(k - 1), x(k));
        let a = agent.policy(&x0).mu + (f64::from(k % 7) - 3.0) * 0.3;
        agent.update(&Transition {
            x: &x0,
            a,
            r: -0.5,
            x_next: Some(&x1),
        });
        let e = agent.traces();
        let non_zero = (0..1001)
            .filter(|&i| e.e_v[i] != 0.0 || e.e_mu[i] != 0.0 || e.e_sigma[i] != 0.0)
            .count();
        let live = agent.live_features();
        assert!(
            live >= non_zero,
            "update {k}: {live} live < {non_zero} non-zero"
        );
        if k % 64 == 0 {
            assert_eq!(live, non_zero, "update {k}: every dead feature leaves");
            retired += previous.max(live) - live;
        } else {
            assert!(
                live >= previous,
                "update {k}: {live} live after {previous}, off schedule"
            );
        }
        previous = live;
    }
    assert_eq!(agent.diverged(), None);
    assert!(
        retired >= 30,
        "the first 30 features were retired ({retired})"
    );
}

/// An episode start empties every trace's list in sparse mode and the live
/// prefix in compact mode.
#[test]
fn an_episode_start_leaves_no_feature_live() {
    for (algorithm, n) in [(Algorithm::INAC, 9001), (Algorithm::ACS, 1001)] {
        let mut cfg = config(algorithm, n);
        cfg.trace_threshold = 1e-8;
        let mut agent = FastAgent::<f64>::new(cfg).unwrap();
        let run = transitions(n as u32, 20);
        feed(&mut agent, &run);
        assert!(agent.live_features() > 0, "{algorithm:?}");
        agent.begin_episode();
        assert_eq!(agent.live_features(), 0, "{algorithm:?}");
    }
}

/// With γλ = 0 (τ = 1) and an actor that is not natural, compact mode
/// touches each step's own features alone, so no feature stays live
/// (`FastAgent::live_features`' docs: 0); the natural actor keeps its live
/// window. Either way a transition that repeats a feature is refused,
/// naming it, for every algorithm (A included: no critic trace to stand in
/// for the active flags).
#[test]
fn compact_mode_without_traces_keeps_no_feature_live_and_refuses_repeats() {
    use acrl_reference::fast::Mode;
    for algorithm in Algorithm::ALL {
        let mut cfg = config(algorithm, 1001);
        cfg.lambda = 0.0;
        let mut agent = FastAgent::<f64>::new(cfg).unwrap();
        assert_eq!(agent.mode(), Mode::Compact, "{algorithm:?}");
        let run = transitions(1001, 20);
        feed(&mut agent, &run);
        let natural = matches!(algorithm, Algorithm::INAC | Algorithm::INACS);
        if natural {
            assert!(agent.live_features() > 0, "{algorithm:?}: its live window");
        } else {
            assert_eq!(agent.live_features(), 0, "{algorithm:?}: memoryless");
        }
        for x in [[9u32, 3, 9], [3, 3, 5]] {
            let mut agent = FastAgent::<f64>::new(cfg).unwrap();
            feed(&mut agent, &run[..3]);
            let refused = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                agent.update(&Transition {
                    x: &x,
                    a: 0.5,
                    r: 1.0,
                    x_next: Some(&[40]),
                });
            }))
            .expect_err(&format!("{algorithm:?}: {x:?} repeats a feature"));
            let message = refused
                .downcast_ref::<String>()
                .expect("a formatted message");
            assert!(
                message.contains(&format!("feature {} is active more than once", x[0])),
                "{algorithm:?}: {message}"
            );
        }
    }
}
