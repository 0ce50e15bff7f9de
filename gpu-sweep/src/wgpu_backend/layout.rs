//! The kernel's buffers: Rust mirrors of kernel.wgsl's structs (byte for
//! byte, 4-byte fields only), filled from a [`RunSpec`], and the sizes that
//! decide how many instances fit in one batch.

use acrl_reference::Real;
use acrl_reference::algorithm::Setting;
use acrl_reference::policy::SigmaScaling;
use bytemuck::{Pod, Zeroable};

use crate::experiment::{Length, RunSpec, Task};

/// Features of the paper's tile coder.
pub const N_FEATURES: usize = 1001;
/// Active features per state.
pub const N_ACTIVE: usize = 11;
/// Invocations per workgroup of lavapipe's layout (kernel.wgsl `WG` at 8);
/// other widths (learner_layout.rs) keep the same vectors, [`NP`] long.
pub const WG: u32 = 8;
/// Features each invocation owns: 32 slots of a vec4 (kernel.wgsl).
pub const FEATURES_PER_INVOCATION: u32 = 128;
/// Padded vector length (kernel.wgsl `4·NQ` = WG·128 = 1024).
pub const NP: usize = (WG * FEATURES_PER_INVOCATION) as usize;
/// Vectors per instance in `vecs` (five weights, three traces).
pub const NVEC: usize = 8;
/// Bytes of one instance's vectors.
pub const VEC_BYTES: u64 = (NVEC * NP * 4) as u64;
/// Bytes of one record.
pub const RECORD_BYTES: u64 = 16;

/// Binding 0 (uniform): `DispatchParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DispatchParams {
    /// Steps per instance in this dispatch.
    pub budget: u32,
    /// Records per instance before the host drains them.
    pub record_cap: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}

/// One tiling's partition of one input (tiles.wgsl `Partition`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Partition {
    /// Lower bound of the tiling.
    pub min: f32,
    /// Upper bound.
    pub max: f32,
    /// Tile width.
    pub width: f32,
    /// The clamp margin.
    pub margin: f32,
}

impl From<[f32; 4]> for Partition {
    /// From [`acrl_reference::TileCoder::partition`]'s `[min, max, width, margin]`.
    fn from([min, max, width, margin]: [f32; 4]) -> Self {
        Self {
            min,
            max,
            width,
            margin,
        }
    }
}

/// Binding 1 (storage, read): `TaskConsts`, one per task.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct TaskConsts {
    /// `parts[2·k + d]`: tiling k, input d.
    pub parts: [Partition; 20],
    /// Start state, first entry.
    pub start0: f32,
    /// Start state, second entry.
    pub start1: f32,
    /// The start state's active features.
    pub start_x: [u32; N_ACTIVE],
    /// Padding.
    pub pad: u32,
}

impl TaskConsts {
    /// The constants of `task`: `TileCoder::paper_2d`'s partitions and the
    /// start state.
    pub fn of(task: Task) -> Self {
        let tiles = task.tile_coder::<f32>();
        let mut parts = [Partition::zeroed(); 20];
        for k in 0..10 {
            for d in 0..2 {
                parts[2 * k + d] = Partition::from(tiles.partition(0, k, d));
            }
        }
        let mut env = task.environment::<f32>();
        env.reset();
        let obs = env.observation().to_vec();
        let x = tiles.active(&obs);
        let mut start_x = [0u32; N_ACTIVE];
        start_x.copy_from_slice(&x);
        Self {
            parts,
            start0: obs[0],
            start1: obs[1],
            start_x,
            pad: 0,
        }
    }

    /// Both tasks, in kernel.wgsl's order (mountain car 0, pendulum 1).
    pub fn both() -> [Self; 2] {
        [Self::of(Task::MountainCar), Self::of(Task::Pendulum)]
    }
}

/// `InstParams.flags`: the agent has a critic.
pub const FLAG_CRITIC: u32 = 1;
/// `InstParams.flags`: INAC.
pub const FLAG_NATURAL: u32 = 2;
/// `InstParams.flags`: starting-state setting (traces cleared per episode).
pub const FLAG_STARTING_STATE: u32 = 4;
/// `InstParams.flags`: the length counts episodes.
pub const FLAG_LENGTH_EPISODES: u32 = 8;

/// Binding 2 (storage, read): `InstParams`, one per instance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct InstParams {
    /// 0 mountain car, 1 pendulum, 2 the robot (robot_kernel.wgsl).
    pub task: u32,
    /// `FLAG_*` bits.
    pub flags: u32,
    /// 0 none, 1 both, 2 mean only.
    pub scaling: u32,
    /// Steps or episodes.
    pub length: u32,
    /// Steps per reward bin.
    pub bin_steps: u32,
    /// Seed.
    pub seed: u32,
    /// Run number.
    pub run: u32,
    /// `bin_steps` as f32 (`R::from_f64(bin as f64)`).
    pub bin_f: f32,
    /// γ.
    pub gamma: f32,
    /// λ.
    pub lambda: f32,
    /// α_v.
    pub alpha_v: f32,
    /// α_u.
    pub alpha_u: f32,
    /// α_r.
    pub alpha_r: f32,
    /// α_w.
    pub alpha_w: f32,
    /// μ0.
    pub mean_offset: f32,
    /// σ0.
    pub sigma_scale: f32,
    /// ε.
    pub sigma_epsilon: f32,
    /// σ_min.
    pub sigma_min: f32,
    /// Trace threshold θ.
    pub threshold: f32,
    /// The divergence rule's bound.
    pub max_abs: f32,
    /// Padding.
    pub pad: [u32; 4],
}

/// The learning loop's state, the first eleven words of both learners'
/// per-instance states (kernel.wgsl `InstState`, learner.wgsl `LoopState`),
/// which the host reads after every dispatch.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct LoopState {
    /// Steps taken.
    pub t: u32,
    /// Completed episodes.
    pub episodes: u32,
    /// Steps of the current episode.
    pub episode_steps: u32,
    /// Reward of the current episode.
    pub episode_reward: f32,
    /// Steps in the current bin.
    pub bin_count: u32,
    /// Reward of the current bin.
    pub bin_reward: f32,
    /// The environment's step counter (Section V tasks; unused by the robot).
    pub env_counter: u32,
    /// 0 running, 1 finished, 2 diverged.
    pub status: u32,
    /// The refused step.
    pub diverged_step: u32,
    /// 1 δ, 2 value, 3 mean, 4 log σ, 5 compatible features, 6 ψᵀw.
    pub diverged_cause: u32,
    /// r̄.
    pub r_bar: f32,
}

/// Binding 3 (storage, read_write): `InstState`, one per instance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct InstState {
    /// The loop's state.
    pub lp: LoopState,
    /// Environment state, first entry.
    pub env0: f32,
    /// Environment state, second entry.
    pub env1: f32,
    /// Active features of the current state.
    pub x: [u32; N_ACTIVE],
    /// Padding to 128 bytes.
    pub pad: [u32; 8],
}

/// `LoopState.status`.
pub const STATUS_RUNNING: u32 = 0;
/// `LoopState.status`.
pub const STATUS_FINISHED: u32 = 1;
/// `LoopState.status`.
pub const STATUS_DIVERGED: u32 = 2;
/// Record kind: a reward bin.
pub const REC_BIN: u32 = 1;
/// Record kind: an episode.
pub const REC_EPISODE: u32 = 2;

/// Why a spec cannot run on this kernel.
pub fn unsupported(spec: &RunSpec<f32>) -> Option<String> {
    if spec.agent.n_features != N_FEATURES {
        return Some(format!(
            "the wgpu kernel implements the paper's {N_FEATURES}-feature tile coder, got {}",
            spec.agent.n_features
        ));
    }
    counters_unsupported(spec)
}

/// Why `spec`'s length or bins cannot run on a kernel's 32-bit counters, or
/// its agent at all (both learners).
pub fn counters_unsupported(spec: &RunSpec<f32>) -> Option<String> {
    let n = match spec.length {
        Length::Steps(n) | Length::Episodes(n) => n,
    };
    if n >= u32::MAX as u64 {
        return Some(format!(
            "length {n} does not fit the kernel's 32-bit counters"
        ));
    }
    if spec.recording.bin_steps > u32::MAX as u64 {
        return Some("bin_steps does not fit in 32 bits".into());
    }
    spec.agent.validate().err().map(|e| e.to_string())
}

impl InstParams {
    /// The kernel's parameters of `spec` (check [`unsupported`] first).
    pub fn of(spec: &RunSpec<f32>) -> Self {
        let a = &spec.agent;
        let mut flags = 0;
        if a.algorithm.has_critic() {
            flags |= FLAG_CRITIC;
        }
        if a.algorithm.is_natural() {
            flags |= FLAG_NATURAL;
        }
        if a.setting == Setting::StartingState {
            flags |= FLAG_STARTING_STATE;
        }
        let length = match spec.length {
            Length::Steps(n) => n as u32,
            Length::Episodes(n) => {
                flags |= FLAG_LENGTH_EPISODES;
                n as u32
            }
        };
        let bin = spec.recording.bin_steps.max(1);
        Self {
            task: match spec.task {
                Task::MountainCar => 0,
                Task::Pendulum => 1,
                Task::Robot(_) => 2,
            },
            flags,
            scaling: match a.sigma_scaling {
                SigmaScaling::None => 0,
                SigmaScaling::Both => 1,
                SigmaScaling::MeanOnly => 2,
            },
            length,
            bin_steps: bin as u32,
            seed: spec.seed,
            run: spec.run,
            bin_f: f32::from_f64(bin as f64),
            gamma: a.gamma,
            lambda: a.lambda,
            alpha_v: a.alpha_v,
            alpha_u: a.alpha_u,
            alpha_r: a.alpha_r,
            alpha_w: a.alpha_w,
            mean_offset: a.policy.mean_offset,
            sigma_scale: a.policy.sigma_scale,
            sigma_epsilon: a.policy.sigma_epsilon,
            sigma_min: a.policy.sigma_min,
            threshold: a.trace_threshold,
            max_abs: a.divergence.max_abs,
            pad: [0; 4],
        }
    }
}

impl LoopState {
    /// Before the first step of `spec`: every counter 0, running, r̄ = r̄0.
    pub fn start(spec: &RunSpec<f32>) -> Self {
        Self {
            r_bar: spec.agent.r_bar0,
            ..Self::zeroed()
        }
    }
}

impl InstState {
    /// The state before the first step of `spec`: the environment reset,
    /// r̄ = r̄0, the start state's features.
    pub fn start(spec: &RunSpec<f32>, task: &TaskConsts) -> Self {
        Self {
            lp: LoopState::start(spec),
            env0: task.start0,
            env1: task.start1,
            x: task.start_x,
            ..Self::zeroed()
        }
    }
}
