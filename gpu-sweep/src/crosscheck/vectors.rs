//! The golden vector set (`acrl vectors DIR`; the repository ships
//! `vectors/` at the repository top).
//!
//! - `agent-{task}-{algorithm}-{precision}.jsonl`: A, AC, AC-S, INAC, INAC-S on
//!   the pendulum (average reward, re-initialised every 12 steps) and mountain
//!   car (starting state, episodes cut after 12 steps: truncations and episode
//!   starts), in f32 and f64; plus variants: RLPark's constants
//!   (ε = 1e-7, threshold 1e-8), a time limit treated as terminal (`x_next`
//!   null), mean-only σ² scaling with μ0, σ0, σ_min and γ < 1, and each task
//!   in the other setting (a discounted pendulum, mountain car learning r̄).
//! - `env-{task}-{precision}.jsonl`: dynamics from the start and from edge
//!   states (velocity bound, angle wrap, the goal, the left wall), actions
//!   beyond the bounds included.
//! - `tiles-{task}-{precision}.jsonl`, `tiles-3d-f64.jsonl`: bounds, tile
//!   edges exactly and one ulp either side, points outside the ranges.
//! - `MANIFEST.tsv`: file, lines, bytes, FNV-1a-64 of the bytes; `README.md`.
//!
//! Everything is written into a temporary directory beside DIR, then moved
//! into place, so DIR never holds a partial set.

use std::io::Write;
use std::path::{Path, PathBuf};

use acrl_envs::TimeLimit;
use acrl_reference::Real;
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::{PolicyParams, SigmaScaling};

use super::args::VectorsArgs;
use super::recorder::{self, AgentRun, RunEnv, Segment};
use crate::cli_error::CliError;
use crate::experiment::Task;

/// Steps of each agent trace, by default.
pub const DEFAULT_AGENT_STEPS: u64 = 30;

/// The manifest's name.
pub const MANIFEST: &str = "MANIFEST.tsv";

/// The command that re-mints the repository's set.
pub const REMINT: &str = "cargo run --release -p acrl-gpu-sweep --bin acrl -- vectors vectors";

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Step-size factors (divided by the 11 active features) and λ of the set.
fn config<R: Real>(algorithm: Algorithm, task: Task) -> AgentConfig<R> {
    let m = 11.0;
    let r = R::from_f64;
    let (alpha_r, lambda) = match task {
        Task::Pendulum => (0.01, 0.75),
        Task::MountainCar => (0.0, 0.9),
        Task::Robot(_) => unreachable!("the vector set covers the Section V tasks"),
    };
    let alpha_u = if algorithm.is_natural() { 0.01 } else { 0.1 };
    let mut c = AgentConfig::new(
        algorithm,
        task.setting(),
        1001,
        r(lambda),
        r(0.2 / m),
        r(alpha_u / m),
        r(alpha_r),
    );
    if algorithm == Algorithm::A {
        c.alpha_v = R::ZERO;
        c.alpha_w = R::ZERO;
    }
    c
}

fn run_env(task: Task, time_limit: TimeLimit) -> RunEnv {
    match task {
        Task::Pendulum => RunEnv::Pendulum { reset_period: 12 },
        Task::MountainCar => RunEnv::MountainCar {
            max_steps: 12,
            time_limit,
        },
        Task::Robot(_) => unreachable!("the vector set covers the Section V tasks"),
    }
}

/// One file of the set: its name and how to write it.
type Job = (String, Box<dyn Fn(&mut dyn Write) -> Result<(), String>>);

fn agent_job<R: Real>(name: String, env: RunEnv, cfg: AgentConfig<R>, run: u32, steps: u64) -> Job {
    (
        name,
        Box::new(move |out| {
            recorder::agent_trace(
                &AgentRun {
                    env,
                    cfg,
                    seed: 2012,
                    run,
                    steps,
                },
                out,
            )
        }),
    )
}

fn precision_jobs<R: recorder::Ulp>(steps: u64, jobs: &mut Vec<Job>) {
    let p = R::NAME;
    for task in [Task::Pendulum, Task::MountainCar] {
        for (k, alg) in Algorithm::ALL.into_iter().enumerate() {
            let name = format!("agent-{}-{}-{p}.jsonl", task.name(), alg.name());
            jobs.push(agent_job(
                name,
                run_env(task, TimeLimit::Truncate),
                config::<R>(alg, task),
                k as u32,
                steps,
            ));
        }
        let segments: Vec<Segment> = match task {
            Task::Pendulum => vec![
                Segment {
                    start: [std::f64::consts::FRAC_PI_2, 0.0],
                    steps: 40,
                    action_scale: 1.5,
                },
                Segment {
                    start: [0.0, 77.0],
                    steps: 4,
                    action_scale: 3.0,
                },
                Segment {
                    start: [3.1, 70.0],
                    steps: 4,
                    action_scale: 1.0,
                },
                Segment {
                    start: [-3.1, -78.0],
                    steps: 4,
                    action_scale: 3.0,
                },
                Segment {
                    start: [0.0, 0.0],
                    steps: 4,
                    action_scale: 0.5,
                },
                Segment {
                    start: [std::f64::consts::PI, 0.0],
                    steps: 2,
                    action_scale: 1.0,
                },
            ],
            Task::MountainCar => vec![
                Segment {
                    start: [-0.5, 0.0],
                    steps: 40,
                    action_scale: 1.5,
                },
                Segment {
                    start: [0.55, 0.07],
                    steps: 4,
                    action_scale: 1.0,
                },
                Segment {
                    start: [0.5999, 0.0699],
                    steps: 2,
                    action_scale: 2.0,
                },
                Segment {
                    start: [-1.19, -0.07],
                    steps: 4,
                    action_scale: 2.0,
                },
                Segment {
                    start: [-1.2, 0.0],
                    steps: 2,
                    action_scale: 2.0,
                },
            ],
            Task::Robot(_) => unreachable!("the vector set covers the Section V tasks"),
        };
        jobs.push((
            format!("env-{}-{p}.jsonl", task.name()),
            Box::new(move |out| recorder::env_trace::<R>(task, &segments, 7, out)),
        ));
        let ranges: Vec<(f64, f64)> = task.environment::<f64>().observation_ranges();
        jobs.push((
            format!("tiles-{}-{p}.jsonl", task.name()),
            Box::new(move |out| recorder::tiles_trace::<R>(&ranges, 10, 10, true, 20, 11, out)),
        ));
    }
}

/// Every file of the set, in manifest order.
fn jobs(steps: u64) -> Vec<Job> {
    let mut jobs = Vec::new();
    precision_jobs::<f32>(steps, &mut jobs);
    precision_jobs::<f64>(steps, &mut jobs);
    let mut rlpark = config::<f64>(Algorithm::AC, Task::Pendulum);
    rlpark.policy = PolicyParams::rlpark();
    rlpark.trace_threshold = 1e-8;
    jobs.push(agent_job(
        "agent-pendulum-AC-rlpark-f64.jsonl".into(),
        run_env(Task::Pendulum, TimeLimit::Truncate),
        rlpark,
        5,
        steps,
    ));
    jobs.push(agent_job(
        "agent-mountain-car-INAC-S-terminate-f64.jsonl".into(),
        run_env(Task::MountainCar, TimeLimit::Terminate),
        config::<f64>(Algorithm::INACS, Task::MountainCar),
        6,
        steps,
    ));
    let mut mean = config::<f64>(Algorithm::AC, Task::MountainCar);
    mean.sigma_scaling = SigmaScaling::MeanOnly;
    mean.gamma = 0.99;
    mean.policy = PolicyParams {
        mean_offset: 0.1,
        sigma_scale: 0.5,
        sigma_epsilon: 1e-3,
        sigma_min: 0.45,
    };
    mean.setting = Setting::StartingState;
    jobs.push(agent_job(
        "agent-mountain-car-AC-mean-f64.jsonl".into(),
        run_env(Task::MountainCar, TimeLimit::Truncate),
        mean,
        7,
        steps,
    ));
    // The two tasks in the other setting: the pendulum as one discounted
    // episode (γ = 0.95, α_r = 0), mountain car learning r̄ (α_r = 0.01, γ = 1;
    // its cuts do not clear the traces).
    let mut discounted = config::<f64>(Algorithm::ACS, Task::Pendulum);
    discounted.setting = Setting::StartingState;
    discounted.gamma = 0.95;
    discounted.alpha_r = 0.0;
    jobs.push(agent_job(
        "agent-pendulum-AC-S-starting-state-f64.jsonl".into(),
        run_env(Task::Pendulum, TimeLimit::Truncate),
        discounted,
        8,
        steps,
    ));
    let mut average = config::<f64>(Algorithm::INAC, Task::MountainCar);
    average.setting = Setting::AverageReward;
    average.alpha_r = 0.01;
    jobs.push(agent_job(
        "agent-mountain-car-INAC-average-reward-f64.jsonl".into(),
        run_env(Task::MountainCar, TimeLimit::Truncate),
        average,
        9,
        steps,
    ));
    jobs.push((
        "tiles-3d-f64.jsonl".into(),
        Box::new(|out| {
            recorder::tiles_trace::<f64>(
                &[(0.0, 1.0), (-2.0, 2.0), (-10.0, 30.0)],
                5,
                3,
                false,
                10,
                13,
                out,
            )
        }),
    ));
    jobs
}

/// The files of the set in memory: (name, bytes), manifest and README last.
pub fn generate(agent_steps: u64) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut files = Vec::new();
    let mut manifest = format!(
        "# acrl golden vectors (acrl-trace v1), {agent_steps} steps per agent trace. Re-mint: {REMINT}\nfile\tlines\tbytes\tfnv1a64\n"
    );
    for (name, job) in jobs(agent_steps) {
        let mut bytes = Vec::new();
        job(&mut bytes).map_err(|e| format!("{name}: {e}"))?;
        let lines = bytes.iter().filter(|&&b| b == b'\n').count();
        manifest.push_str(&format!(
            "{name}\t{lines}\t{}\t{:016x}\n",
            bytes.len(),
            fnv1a64(&bytes)
        ));
        files.push((name, bytes));
    }
    files.push(("README.md".into(), README.as_bytes().to_vec()));
    files.push((MANIFEST.into(), manifest.into_bytes()));
    Ok(files)
}

const README: &str = "# Golden acrl-trace vectors\n\n\
Written by the reference (`acrl vectors`); do not edit: re-mint with\n\
`cargo run --release -p acrl-gpu-sweep --bin acrl -- vectors vectors`.\n\
`MANIFEST.tsv` lists every file with its line count, size and FNV-1a-64 digest.\n\n\
Each file replays through `acrl crosscheck FILE` with zero error. To test an implementation,\n\
feed it the recorded inputs (agent: `x`, `a`, `r`, `x_next`, `episode_start`; env: `obs`, `a`;\n\
tiles: `obs`) and compare what it computes with the recorded values, or write your own trace\n\
and run `acrl crosscheck` on it. See the repository README, \"Cross-checking your implementation\".\n\n\
Agent runs: seed 2012, actions a = μ + σ·z from the reference's counter-based generator; the\n\
pendulum is re-initialised every 12 steps (step field `reset`), mountain car episodes are cut\n\
after 12 steps (`truncated`; in `*-terminate-*` the cut is terminal: `x_next` null).\n\
`sum_w` is the plain sum of INAC's w = (w_μ, w_σ); `sum_w_mu`, `sum_w_sigma` its parts.\n";

/// Writes the set into `dir`, replacing a set written there before.
pub fn write(dir: &Path, agent_steps: u64) -> Result<(), CliError> {
    if dir.exists() {
        let is_set = dir.join(MANIFEST).is_file();
        let empty = std::fs::read_dir(dir)
            .map_err(|e| CliError::io("cannot read", dir, e))?
            .next()
            .is_none();
        if !is_set && !empty {
            return Err(CliError::Usage(format!(
                "`{}` exists and is not a vector directory (no {MANIFEST}): give a new or empty directory",
                dir.display()
            )));
        }
    }
    let files = generate(agent_steps).map_err(|e| CliError::Io(format!("vectors: {e}")))?;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| CliError::io("cannot create", &parent, e))?;
    let base = dir
        .file_name()
        .map_or("vectors".into(), |n| n.to_string_lossy().into_owned());
    let tmp = parent.join(format!(".{base}.tmp-{}", std::process::id()));
    let old = parent.join(format!(".{base}.old-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).map_err(|e| CliError::io("cannot create", &tmp, e))?;
    for (name, bytes) in &files {
        let path = tmp.join(name);
        let mut f =
            std::fs::File::create(&path).map_err(|e| CliError::io("cannot create", &path, e))?;
        f.write_all(bytes)
            .and_then(|()| f.sync_all())
            .map_err(|e| CliError::io("cannot write", &path, e))?;
    }
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| CliError::io("cannot move aside", dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| CliError::io("cannot move into place", dir, e))?;
    let _ = std::fs::remove_dir_all(&old);
    let total: usize = files.iter().map(|(_, b)| b.len()).sum();
    println!(
        "wrote {} files ({} KB) to {}",
        files.len(),
        total.div_ceil(1024),
        dir.display()
    );
    Ok(())
}

/// `acrl vectors DIR`.
pub fn main(args: &VectorsArgs) -> Result<(), CliError> {
    if args.agent_steps == 0 || args.agent_steps > 1_000_000 {
        return Err(CliError::flag(
            "--agent-steps",
            format!("must be in 1..=1000000, got {}", args.agent_steps),
        ));
    }
    write(&args.dir, args.agent_steps)
}
