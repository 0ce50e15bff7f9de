//! The fast agent (`acrl_reference::fast`) gives the reference agent's bits:
//! whole learning runs of all five algorithms, on both Section V tasks (so
//! both settings) and the robot, in f32 and f64, dense and with RLPark's 1e-8 trace threshold
//! (sparse traces), with step sizes that learn and step sizes that diverge,
//! at λ = 0.75 and at λ = 0 (where the fast agent takes its memoryless
//! step).
//! Equality is `RunResult`'s bitwise equality: every curve value, the
//! divergence step and the FNV fingerprint of every final weight.

use acrl_envs::robot::Contact;
use acrl_gpu_sweep::experiment::{
    Implementation, Length, Recording, RobotTask, RunSpec, Task, run_with_progress,
};
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::Algorithm;
use acrl_reference::{Real, TileCoder};

fn spec<R: Real>(
    task: Task,
    algorithm: Algorithm,
    (lambda, threshold): (f64, f64),
    factors: (f64, f64),
) -> RunSpec<R> {
    let tiles: TileCoder<R> = task.tile_coder();
    let m = tiles.n_active() as f64;
    let (alpha_v, alpha_u) = factors;
    let mut agent = AgentConfig::new(
        algorithm,
        task.setting(),
        tiles.n_features(),
        R::from_f64(lambda),
        R::from_f64(alpha_v / m),
        R::from_f64(alpha_u / m),
        R::from_f64(if task == Task::Pendulum {
            0.01 / m
        } else {
            0.0
        }),
    );
    agent.trace_threshold = R::from_f64(threshold);
    let length = match task {
        Task::Pendulum => Length::Steps(30_000),
        Task::MountainCar => Length::Episodes(3),
        Task::Robot(_) => Length::Episodes(6),
    };
    RunSpec {
        task,
        agent,
        seed: 2012,
        run: 5,
        length,
        recording: Recording { bin_steps: 1000 },
    }
}

fn check<R: Real>(lambda: f64) {
    let (mut compared, mut diverged) = (0, 0);
    // The robot (50,001 features: the sparse path with the threshold),
    // switched to the ground after two episodes.
    let robot = Task::Robot(RobotTask {
        cycle_ms: 10,
        contact: Contact::Suspended,
        ground_after: Some(2),
    });
    for task in [Task::MountainCar, Task::Pendulum, robot] {
        for algorithm in Algorithm::ALL {
            for threshold in [0.0, 1e-8] {
                for factors in [(0.1, 0.01), (1.0, 1.0)] {
                    let s = spec::<R>(task, algorithm, (lambda, threshold), factors);
                    let reference =
                        run_with_progress(&s, Implementation::Reference, &mut |_| {}).unwrap();
                    let fast = run_with_progress(&s, Implementation::Fast, &mut |_| {}).unwrap();
                    assert_eq!(
                        reference,
                        fast,
                        "{} {} {} λ {lambda} threshold {threshold} factors {factors:?}: fast path differs",
                        R::NAME,
                        task.name(),
                        algorithm
                    );
                    compared += 1;
                    diverged += reference.diverged.is_some() as usize;
                }
            }
        }
    }
    println!(
        "{} λ {lambda}: {compared} runs bit-identical, {diverged} of them diverged",
        R::NAME
    );
    assert!(
        diverged > 0 && diverged < compared,
        "both learning and diverging runs are covered"
    );
}

#[test]
fn fast_agent_equals_reference_bit_for_bit_f32() {
    check::<f32>(0.75);
}

#[test]
fn fast_agent_equals_reference_bit_for_bit_f64() {
    check::<f64>(0.75);
}

/// γλ = 0 (the sweeps' τ = 1), where the fast agent updates only each
/// step's own features.
#[test]
fn memoryless_fast_agent_equals_reference_bit_for_bit() {
    check::<f32>(0.0);
    check::<f64>(0.0);
}

/// γλ = 0 with a pruning threshold of 1, which prunes the critic's trace
/// (γλ·e + 1 = 1) to 0 at every step: the fast agent's critic then learns
/// nothing, as the reference's does, its step scaled by that 0 trace.
#[test]
fn memoryless_fast_agent_prunes_a_trace_of_one_as_the_reference_does() {
    for algorithm in [Algorithm::AC, Algorithm::ACS] {
        let s = spec::<f64>(Task::Pendulum, algorithm, (0.0, 1.0), (1.0, 1.0));
        let reference = run_with_progress(&s, Implementation::Reference, &mut |_| {}).unwrap();
        let fast = run_with_progress(&s, Implementation::Fast, &mut |_| {}).unwrap();
        assert_eq!(reference, fast, "{algorithm}: fast path differs");
    }
}

/// The sparse path (threshold > 0 and at least `SPARSE_MIN_FEATURES`
/// features) against the reference: the pendulum with ten 30×30 tilings
/// (9,001 features), every algorithm, 20,000 steps, comparing every weight
/// and trace entry's bits.
#[test]
fn sparse_fast_agent_equals_reference_bit_for_bit() {
    use acrl_envs::{Environment, Pendulum, StepContext};
    use acrl_reference::agent::{Agent, Learner, Transition};
    use acrl_reference::fast::{FastAgent, SPARSE_MIN_FEATURES};
    use acrl_reference::rng::{DrawKey, gaussian};
    use acrl_reference::tiles::TilingGroup;

    let env0 = Pendulum::<f32>::paper();
    let group = TilingGroup {
        inputs: vec![0, 1],
        resolution: 30,
        n_tilings: 10,
    };
    let tiles = TileCoder::new(&env0.observation_ranges(), vec![group], true).unwrap();
    assert!(tiles.n_features() >= SPARSE_MIN_FEATURES);
    let m = tiles.n_active() as f32;
    for algorithm in Algorithm::ALL {
        for (lambda, theta) in [(0.75f32, 1e-8f32), (0.97, 1e-6)] {
            let mut cfg = AgentConfig::new(
                algorithm,
                env0.setting(),
                tiles.n_features(),
                lambda,
                0.1 / m,
                0.005 / m,
                0.001 / m,
            );
            cfg.trace_threshold = theta;
            let mut reference = Agent::new(cfg).unwrap();
            let mut fast = FastAgent::new(cfg).unwrap();
            let mut env = env0.clone();
            let mut x = tiles.active(env.observation());
            let mut diverged = None;
            for t in 0..20_000u32 {
                let z = gaussian::<f32>(DrawKey {
                    seed: 3,
                    run: 1,
                    step: t,
                    stream: 0,
                });
                let a = Learner::policy(&reference, &x).sample(z);
                let out = env.step(
                    a,
                    StepContext {
                        seed: 3,
                        run: 1,
                        step: t,
                    },
                );
                let x_next = tiles.active(env.observation());
                let tr = Transition {
                    x: &x,
                    a,
                    r: out.reward,
                    x_next: Some(&x_next),
                };
                let (r1, r2) = (reference.update(&tr), fast.update(&tr));
                assert_eq!(
                    format!("{r1:?}"),
                    format!("{r2:?}"),
                    "{algorithm} step {t}: reports differ"
                );
                if r1.diverged.is_some() {
                    diverged = Some(t);
                    break;
                }
                x = x_next;
            }
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            for (a, b) in reference
                .weights()
                .vectors()
                .iter()
                .zip(fast.weights().vectors())
            {
                assert_eq!(bits(a), bits(b), "{algorithm} λ {lambda}: weights differ");
            }
            let (ta, tb) = (reference.traces(), fast.traces());
            for (a, b) in [
                (&ta.e_v, &tb.e_v),
                (&ta.e_mu, &tb.e_mu),
                (&ta.e_sigma, &tb.e_sigma),
            ] {
                assert_eq!(bits(a), bits(b), "{algorithm} λ {lambda}: traces differ");
            }
            println!(
                "{algorithm} λ {lambda} θ {theta:e}: bit-identical (diverged at {diverged:?})"
            );
        }
    }
}
