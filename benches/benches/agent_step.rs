//! Per-step cost of the agent's update, and whole runs.
//!
//! - `pendulum_step_{f32,f64}/<algorithm>/<mode>`: one update on the paper's
//!   pendulum features (1001, 11 active, λ = 0.5), replaying recorded
//!   transitions, for the reference [`Agent`] and the [`FastAgent`], dense
//!   (threshold 0) and RLPark's configuration (threshold 1e-8, σ0 = 1,
//!   ε = 1e-7).
//! - `feature_scaling/<impl>/<n>`: AC-S with 11 active of n = 10³, 10⁴, 10⁵
//!   features, dense: the per-step cost grows linearly in n.
//! - `robot_step/<mode>`: the robot's agent (50,001 features, 51 active,
//!   AC-S mean-only, γ = 0.99, λ = 0.7), dense and with a 1e-8 threshold.
//! - `robot_real_step/<impl>/<mode>`: the same agent on the real robot
//!   features (the simulated robot of `acrl_envs::robot`, transitions
//!   recorded from a learning run, terminal steps included): the fast agent
//!   dense (threshold 0) and sparse (threshold 1e-8), the reference agent
//!   (dense with the threshold), and `cycle/sparse`: a whole control cycle
//!   (policy, 100 physics substeps, sensing, 50 3-D tilings, update).
//! - `pendulum_run_10k_steps`: a whole run through the learning loop.
//!
//! `cargo bench -p acrl-benches --bench agent_step`

use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task, run};
use acrl_reference::agent::{Agent, AgentConfig, Learner, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::fast::FastAgent;
use acrl_reference::policy::{PolicyParams, SigmaScaling};
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Real, TileCoder};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

/// (x, z, r, x′) transitions to replay, stored flat: transition k's s and
/// s′ features are `features[2mk..2mk + m]` and `[2mk + m..2mk + 2m]` (m
/// active features each), its noise draw and reward `zr[k]`. Contiguous, so
/// that replaying streams through memory instead of chasing one heap
/// allocation per state into cache misses a learning loop, whose tile
/// buffers stay in L1, does not have (with a `Vec` per state they added
/// ~40 ns to a 0.24 µs step).
struct Recorded<R> {
    m: usize,
    features: Vec<u32>,
    zr: Vec<(R, R)>,
}

impl<R: Real> Recorded<R> {
    fn new(m: usize) -> Self {
        Self {
            m,
            features: Vec::new(),
            zr: Vec::new(),
        }
    }

    fn push(&mut self, x: &[u32], z: R, r: R, x_next: &[u32]) {
        assert!(x.len() == self.m && x_next.len() == self.m);
        self.features.extend_from_slice(x);
        self.features.extend_from_slice(x_next);
        self.zr.push((z, r));
    }

    fn len(&self) -> usize {
        self.zr.len()
    }

    /// Transition k: (x, z, r, x′).
    fn get(&self, k: usize) -> (&[u32], R, R, &[u32]) {
        let f = &self.features[2 * self.m * k..2 * self.m * (k + 1)];
        let (z, r) = self.zr[k];
        (&f[..self.m], z, r, &f[self.m..])
    }
}

fn pendulum_config<R: Real>(algorithm: Algorithm, rlpark: bool) -> AgentConfig<R> {
    let tiles: TileCoder<R> = Task::Pendulum.tile_coder();
    let m = tiles.n_active() as f64;
    let mut cfg = AgentConfig::new(
        algorithm,
        Task::Pendulum.setting(),
        tiles.n_features(),
        R::from_f64(0.5),
        R::from_f64(0.1 / m),
        R::from_f64(0.005 / m),
        R::from_f64(0.001 / m),
    );
    if algorithm.is_natural() {
        // INAC with α_w = α_v diverges on this task; these learn.
        cfg.alpha_w = R::from_f64(0.01 / m);
        cfg.alpha_u = R::from_f64(0.0005 / m);
    }
    if rlpark {
        cfg.policy = PolicyParams::rlpark();
        cfg.trace_threshold = R::from_f64(1e-8);
    }
    cfg
}

/// Transitions of a learning run of `cfg`'s agent on the pendulum, recorded
/// with their noise draws z, so that replaying them times the update alone
/// while the benchmarked agent (same configuration, same start) follows the
/// same trajectory.
fn pendulum_transitions<R: Real>(cfg: AgentConfig<R>, n: usize) -> Recorded<R> {
    let tiles: TileCoder<R> = Task::Pendulum.tile_coder();
    let mut env = Task::Pendulum.environment::<R>();
    let mut agent = FastAgent::new(cfg).unwrap();
    let ctx = acrl_envs::StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let mut x = tiles.active(env.observation());
    let mut out = Recorded::new(x.len());
    for t in 0..n {
        let key = DrawKey {
            seed: 1,
            run: 0,
            step: t as u32,
            stream: Stream::Action as u32,
        };
        let z = gaussian::<R>(key);
        let a = agent.policy(&x).sample(z);
        let step = env.step(a, ctx);
        let x_next = tiles.active(env.observation());
        let report = agent.update(&Transition {
            x: &x,
            a,
            r: step.reward,
            x_next: Some(&x_next),
        });
        assert!(report.diverged.is_none(), "the recorded run diverged");
        out.push(&x, z, step.reward, &x_next);
        x = x_next;
    }
    out
}

/// Transitions over `n_features` with `n_active` active features per state,
/// moving slowly like tile-coded trajectories do.
fn synthetic_transitions(n_features: usize, n_active: usize, n: usize) -> Recorded<f32> {
    let block = (n_features - 1) / (n_active - 1);
    let state = |t: usize| -> Vec<u32> {
        let mut x: Vec<u32> = (0..n_active - 1)
            .map(|k| (k * block + (t / 7 + k * 13) % block) as u32)
            .collect();
        x.push(n_features as u32 - 1);
        x
    };
    let mut out = Recorded::new(n_active);
    for t in 0..n {
        let z = gaussian::<f32>(DrawKey {
            seed: 2,
            run: 0,
            step: t as u32,
            stream: 0,
        });
        out.push(&state(t), z, -1.0, &state(t + 1));
    }
    out
}

fn bench_updates<R: Real, L: Learner<R>>(
    b: &mut criterion::Bencher<'_>,
    mut agent: L,
    data: &Recorded<R>,
) {
    let mut i = 0;
    b.iter(|| {
        let (x, z, r, x_next) = data.get(i % data.len());
        i += 1;
        let a = agent.policy(x).sample(z);
        black_box(agent.update(&Transition {
            x,
            a,
            r,
            x_next: Some(x_next),
        }))
    });
}

fn pendulum_steps<R: Real>(c: &mut Criterion) {
    let mut group = c.benchmark_group(format!("pendulum_step_{}", R::NAME));
    for rlpark in [false, true] {
        let mode = if rlpark { "rlpark-threshold" } else { "dense" };
        for algorithm in Algorithm::ALL {
            let cfg = pendulum_config::<R>(algorithm, rlpark);
            let data = pendulum_transitions(cfg, 1 << 17);
            group.bench_function(
                BenchmarkId::new(format!("{algorithm}/reference"), mode),
                |b| bench_updates(b, Agent::new(cfg).unwrap(), &data),
            );
            group.bench_function(BenchmarkId::new(format!("{algorithm}/fast"), mode), |b| {
                bench_updates(b, FastAgent::new(cfg).unwrap(), &data)
            });
        }
    }
    group.finish();
}

fn feature_scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("feature_scaling");
    for n in [1_001usize, 10_001, 100_001] {
        let data = synthetic_transitions(n, 11, 4096);
        let cfg = AgentConfig::new(
            Algorithm::ACS,
            Setting::AverageReward,
            n,
            0.5f32,
            0.1 / 11.0,
            0.01 / 11.0,
            0.001,
        );
        group.bench_function(BenchmarkId::new("reference", n), |b| {
            bench_updates(b, Agent::new(cfg).unwrap(), &data)
        });
        group.bench_function(BenchmarkId::new("fast", n), |b| {
            bench_updates(b, FastAgent::new(cfg).unwrap(), &data)
        });
    }
    group.finish();
}

fn robot_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("robot_step");
    let n = 50_001;
    let data = synthetic_transitions(n, 51, 4096);
    for threshold in [0.0f32, 1e-8] {
        let mut cfg = AgentConfig::new(
            Algorithm::ACS,
            Setting::StartingState,
            n,
            0.7f32,
            1.0 / 51.0,
            0.1 / 51.0,
            0.0,
        );
        cfg.gamma = 0.99;
        cfg.sigma_scaling = SigmaScaling::MeanOnly;
        cfg.policy.sigma_scale = 40.0;
        cfg.policy.sigma_min = 1.0;
        cfg.trace_threshold = threshold;
        let mode = if threshold > 0.0 {
            "threshold-1e-8"
        } else {
            "dense"
        };
        group.bench_function(BenchmarkId::new("fast", mode), |b| {
            bench_updates(b, FastAgent::new(cfg).unwrap(), &data)
        });
    }
    group.finish();
}

/// (x, z, r, x′ or terminal) transitions of the paper's robot agent learning
/// on the simulated robot (10 ms cycle, on the ground).
type RobotRecorded = Vec<(Vec<u32>, f32, f32, Option<Vec<u32>>)>;

fn robot_transitions(n: usize) -> RobotRecorded {
    use acrl_envs::Environment;
    use acrl_envs::robot::{Contact, Robot, RobotConfig, tile_coder};
    let cfg = acrl_gpu_sweep::robot::learn::paper_agent::<f32>();
    let mut env = Robot::<f32>::new(RobotConfig::new(10, Contact::Ground)).unwrap();
    let tiles = tile_coder(&env);
    let mut agent = FastAgent::new(cfg).unwrap();
    let mut x = tiles.active(env.observation());
    let mut out = Vec::with_capacity(n);
    for t in 0..n as u32 {
        let z = gaussian::<f32>(DrawKey::new(1, 0, t, Stream::Action));
        let a = agent.policy(&x).sample(z);
        let o = env.step(
            a,
            acrl_envs::StepContext {
                seed: 1,
                run: 0,
                step: t,
            },
        );
        let x_next = (!o.terminal).then(|| tiles.active(env.observation()));
        let report = agent.update(&Transition {
            x: &x,
            a,
            r: o.reward,
            x_next: x_next.as_deref(),
        });
        assert!(report.diverged.is_none(), "the recorded robot run diverged");
        out.push((x.clone(), z, o.reward, x_next.clone()));
        if o.terminal || o.truncated {
            env.reset();
            agent.begin_episode();
            x = tiles.active(env.observation());
        } else {
            x = x_next.unwrap_or_default();
        }
    }
    out
}

fn bench_robot_updates<L: Learner<f32>>(
    b: &mut criterion::Bencher<'_>,
    mut agent: L,
    data: &RobotRecorded,
) {
    let mut i = 0;
    b.iter(|| {
        let (x, z, r, x_next) = &data[i % data.len()];
        i += 1;
        if x_next.is_none() {
            agent.begin_episode();
        }
        let a = agent.policy(x).sample(*z);
        black_box(agent.update(&Transition {
            x,
            a,
            r: *r,
            x_next: x_next.as_deref(),
        }))
    });
}

fn robot_real_step(c: &mut Criterion) {
    use acrl_envs::Environment;
    use acrl_envs::robot::{Contact, Robot, RobotConfig, tile_coder};
    let mut group = c.benchmark_group("robot_real_step");
    let data = robot_transitions(1 << 14);
    let sparse = acrl_gpu_sweep::robot::learn::paper_agent::<f32>();
    let dense = AgentConfig {
        trace_threshold: 0.0,
        ..sparse
    };
    group.bench_function(BenchmarkId::new("fast", "dense"), |b| {
        bench_robot_updates(b, FastAgent::new(dense).unwrap(), &data)
    });
    group.bench_function(BenchmarkId::new("fast", "sparse"), |b| {
        bench_robot_updates(b, FastAgent::new(sparse).unwrap(), &data)
    });
    group.bench_function(BenchmarkId::new("reference", "dense-threshold"), |b| {
        bench_robot_updates(b, Agent::new(sparse).unwrap(), &data)
    });
    group.bench_function(BenchmarkId::new("cycle", "sparse"), |b| {
        let mut env = Robot::<f32>::new(RobotConfig::new(10, Contact::Ground)).unwrap();
        let tiles = tile_coder(&env);
        let mut agent = FastAgent::new(sparse).unwrap();
        let mut x = tiles.active(env.observation());
        let mut x_next = Vec::with_capacity(51);
        let mut t = 0u32;
        b.iter(|| {
            let z = gaussian::<f32>(DrawKey::new(1, 0, t, Stream::Action));
            let a = agent.policy(&x).sample(z);
            let ctx = acrl_envs::StepContext {
                seed: 1,
                run: 0,
                step: t,
            };
            t = t.wrapping_add(1);
            let o = env.step(a, ctx);
            if !o.terminal {
                tiles.active_into(env.observation(), &mut x_next);
            }
            black_box(agent.update(&Transition {
                x: &x,
                a,
                r: o.reward,
                x_next: (!o.terminal).then_some(x_next.as_slice()),
            }));
            if o.terminal || o.truncated {
                env.reset();
                agent.begin_episode();
                tiles.active_into(env.observation(), &mut x);
            } else {
                std::mem::swap(&mut x, &mut x_next);
            }
        })
    });
    group.finish();
}

fn whole_run(c: &mut Criterion) {
    let mut group = c.benchmark_group("pendulum_run_10k_steps");
    group.sample_size(10);
    let spec = RunSpec {
        task: Task::Pendulum,
        agent: pendulum_config::<f32>(Algorithm::ACS, false),
        seed: 1,
        run: 0,
        length: Length::Steps(10_000),
        recording: Recording::default(),
    };
    group.bench_function("AC-S_f32", |b| b.iter(|| black_box(run(&spec).unwrap())));
    group.finish();
}

fn config() -> Criterion {
    // No plots: criterion's plotters backend needs a system font, which a
    // fresh machine may lack (it panics); the numbers are in the output.
    Criterion::default()
        .without_plots()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = agent_step;
    config = config();
    targets = pendulum_steps::<f32>, pendulum_steps::<f64>, feature_scaling, robot_step, robot_real_step, whole_run
}
criterion_main!(agent_step);
