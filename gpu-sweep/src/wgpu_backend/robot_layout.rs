//! The robot kernel's buffers (robot_kernel.wgsl): Rust mirrors of its
//! structs, byte for byte (4-byte fields only), filled from a [`RunSpec`] on
//! [`Task::Robot`] with the constants `acrl_envs::robot::Robot` itself uses.

use acrl_envs::robot::{self, Contact, Stepper};
use bytemuck::{Pod, Zeroable};

use super::layout::{LoopState, Partition};
use crate::experiment::{RobotTask, RunSpec, Task};

/// Features of the robot's tile coder.
pub const N_FEATURES: usize = robot::features::N_FEATURES;
/// Active features per state.
pub const N_ACTIVE: usize = robot::features::N_ACTIVE;
/// Invocations per workgroup (robot_kernel.wgsl `WG`).
pub const WG: u32 = 64;
/// vec4 entries per vector (robot_kernel.wgsl `NQR`): 4·12,501 ≥ 50,001.
pub const NQR: usize = N_FEATURES.div_ceil(4);
/// Padded vector length, floats.
pub const NP: usize = 4 * NQR;
/// Bytes of one instance's eight vectors.
pub const VEC_BYTES: u64 = (super::layout::NVEC * NP * 4) as u64;
/// Bytes of one instance's tags.
pub const TAG_BYTES: u64 = (NP * 4) as u64;

/// `Stepper`: one contact mode's fine-step coefficients.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct StepperConsts {
    /// dt/L.
    pub dt_over_l: f32,
    /// 1 + dt·R/L.
    pub denominator: f32,
    /// k_e·G.
    pub emf: f32,
    /// G·k_t.
    pub torque: f32,
    /// dt/J.
    pub dt_over_j: f32,
    /// b.
    pub viscous: f32,
    /// (dt/J)·c.
    pub friction_impulse: f32,
    /// Padding.
    pub pad: f32,
}

impl From<Stepper<f32>> for StepperConsts {
    fn from(s: Stepper<f32>) -> Self {
        Self {
            dt_over_l: s.dt_over_l,
            denominator: s.denominator,
            emf: s.emf,
            torque: s.torque,
            dt_over_j: s.dt_over_j,
            viscous: s.viscous,
            friction_impulse: s.friction_impulse,
            pad: 0.0,
        }
    }
}

/// `RobotConsts.ground_after` when the robot never switches.
pub const NEVER: u32 = u32::MAX;

/// Binding 1 (storage, read): `RobotConsts`, one per instance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct RobotConsts {
    /// `parts[3·k + d]`: tiling k of input d ∈ (ẋ, i, a), every group alike.
    pub parts: [Partition; 30],
    /// The fine step suspended.
    pub suspended: StepperConsts,
    /// The fine step on the ground.
    pub ground: StepperConsts,
    /// V_s/100.
    pub volts_per_unit: f32,
    /// Encoder edges per radian times the fine step.
    pub edges_per_rad_dt: f32,
    /// Speed per counted edge.
    pub speed_per_edge: f32,
    /// ẋ*.
    pub target: f32,
    /// 0.5.
    pub half_step: f32,
    /// The ADC step.
    pub current_step: f32,
    /// The current noise's s.d.
    pub current_noise: f32,
    /// The current sensor's range.
    pub current_range: f32,
    /// The command bound.
    pub command_max: f32,
    /// Fine steps per cycle.
    pub substeps: u32,
    /// The episode cut.
    pub max_episode_steps: u32,
    /// Episodes before the switch to the ground, or [`NEVER`].
    pub ground_after: u32,
    /// 0 suspended, 1 ground.
    pub start_contact: u32,
    /// The start state's active features.
    pub start_x: [u32; N_ACTIVE],
    /// Padding.
    pub pad: [u32; 2],
}

fn contact_code(c: Contact) -> u32 {
    match c {
        Contact::Suspended => 0,
        Contact::Ground => 1,
    }
}

impl RobotConsts {
    /// The constants of `task`, from the robot and tile coder themselves.
    ///
    /// # Panics
    /// When the tile coder's groups do not share their partitions (they
    /// tile the same three ranges) — a change the kernel would need to follow.
    pub fn of(task: RobotTask) -> Self {
        let mut env = task.robot::<f32>();
        let tiles = robot::tile_coder(&env);
        let mut parts = [Partition::zeroed(); 30];
        for k in 0..10 {
            for d in 0..3 {
                let p = tiles.partition(0, k, d);
                for g in 1..robot::HISTORY {
                    assert_eq!(
                        tiles.partition(g, k, d).map(f32::to_bits),
                        p.map(f32::to_bits),
                        "group {g} tiles other ranges than group 0"
                    );
                }
                parts[3 * k + d] = Partition::from(p);
            }
        }
        let c = env.cycle_constants();
        acrl_envs::Environment::reset(&mut env);
        let x = tiles.active(acrl_envs::Environment::observation(&env));
        let mut start_x = [0u32; N_ACTIVE];
        start_x.copy_from_slice(&x);
        Self {
            parts,
            suspended: env.stepper_for(Contact::Suspended).into(),
            ground: env.stepper_for(Contact::Ground).into(),
            volts_per_unit: c.volts_per_unit,
            edges_per_rad_dt: c.edges_per_rad_dt,
            speed_per_edge: c.speed_per_edge,
            target: c.target,
            half_step: c.half_step,
            current_step: c.current_step,
            current_noise: c.current_noise,
            current_range: c.current_range,
            command_max: c.command_max,
            substeps: c.substeps,
            max_episode_steps: u32::try_from(c.max_episode_steps).unwrap_or(u32::MAX),
            ground_after: task
                .ground_after
                .map_or(NEVER, |n| u32::try_from(n).unwrap_or(NEVER)),
            start_contact: contact_code(task.contact),
            start_x,
            pad: [0; 2],
        }
    }
}

/// Binding 3 (storage, read_write): `RobotState`, one per instance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct RobotState {
    /// The loop's state.
    pub lp: LoopState,
    /// 0 suspended, 1 ground.
    pub contact: u32,
    /// The true current, A.
    pub current: f32,
    /// The true wheel speed, rad/s.
    pub speed: f32,
    /// The encoder phase, edges.
    pub phase: f32,
    /// The observation (history, newest first).
    pub obs: [f32; robot::OBSERVATION_LEN],
    /// The active features of the current state.
    pub x: [u32; N_ACTIVE],
    /// Padding.
    pub pad: [u32; 3],
}

impl RobotState {
    /// The state before the first step: the robot at rest in its starting
    /// mode, r̄ = r̄0, the start state's features.
    pub fn start(spec: &RunSpec<f32>, consts: &RobotConsts) -> Self {
        Self {
            lp: LoopState::start(spec),
            contact: consts.start_contact,
            x: consts.start_x,
            ..Self::zeroed()
        }
    }
}

/// Why a robot spec cannot run on the robot kernel.
pub fn unsupported(spec: &RunSpec<f32>) -> Option<String> {
    let Task::Robot(task) = spec.task else {
        return Some("not a robot run".into());
    };
    if spec.agent.n_features != N_FEATURES {
        return Some(format!(
            "the robot kernel implements the robot's {N_FEATURES}-feature tile coder, got {}",
            spec.agent.n_features
        ));
    }
    if let Some(n) = task.ground_after
        && n >= u64::from(NEVER)
    {
        return Some(format!(
            "ground_after {n} does not fit the kernel's 32-bit counter"
        ));
    }
    super::layout::counters_unsupported(spec)
}

/// Loop iterations per step of invocation 0 (robot_kernel.wgsl's header):
/// 405 + the fine steps of a cycle, counted as 448 + the fine steps.
pub fn iterations_per_step(consts: &RobotConsts) -> u32 {
    448 + consts.substeps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_matches_the_kernel_sizes() {
        assert_eq!(std::mem::size_of::<RobotState>(), 84 * 4);
        assert_eq!(NQR, 12_501);
        let src = include_str!("robot_kernel.wgsl");
        assert!(src.contains("const NQR: u32 = 12501u;"));
        assert!(src.contains("const WG: u32 = 64u;"));
        assert!(src.contains("@workgroup_size(64, 1, 1)"));
        assert!(src.contains("counts 448 + substeps"));
        // 196 dense iterations + the step loop + dots, tiles, v(s′), copy.
        assert!(NQR.div_ceil(WG as usize) + 1 + 51 + 55 + 51 + 51 <= 448);
        assert_eq!(src.matches("for (").count(), 8, "a new loop needs counting");
    }
}
