//! Running one batch of instances on the learner kernel: buffers, the
//! dispatch loop, draining the records, reading back the weights.
//!
//! Every dispatch runs at most [`budget`] ≤ [`super::kernel::steps_per_dispatch`]
//! steps per instance (llvmpipe's loop limit); all state lives in storage buffers
//! between dispatches, so a run of any length is a sequence of dispatches.
//! A submit holds [`DISPATCHES_PER_SUBMIT`] dispatches; after each, the host
//! reads the instances' states and records and clears the record counts.

use acrl_reference::agent::{DivergenceCause, Weights};
use wgpu::util::DeviceExt;

use super::context::GpuContext;
use super::kernel::{Pipeline, robot_steps_per_dispatch, steps_per_dispatch};
use super::layout::{
    DispatchParams, InstParams, InstState, LoopState, N_FEATURES, NP, NVEC, REC_BIN, REC_EPISODE,
    RECORD_BYTES, STATUS_DIVERGED, STATUS_RUNNING, TaskConsts, VEC_BYTES,
};
use super::robot_layout::{self, RobotConsts, RobotState};
use crate::backend::Instance;
use crate::experiment::{Divergence, Episode, RunResult, Task};

/// Dispatches per queue submission (between two reads of the records).
pub const DISPATCHES_PER_SUBMIT: u32 = 1;
/// Records each instance may hold between two reads (a step writes ≤ 2; an
/// instance that fills up waits for the next submit).
pub const RECORD_CAP: u32 = 1024;
/// Instance-steps a dispatch aims at, so that the host reads the records and
/// reports progress every few seconds whatever the batch size.
pub const STEPS_PER_DISPATCH_TARGET: u64 = 1 << 21;

/// The step budget of one dispatch for a batch of `n` instances:
/// [`STEPS_PER_DISPATCH_TARGET`] / n, within 256 and the loop limit's
/// [`steps_per_dispatch`].
pub fn budget(n: usize) -> u32 {
    let per = STEPS_PER_DISPATCH_TARGET / n.max(1) as u64;
    per.clamp(256, u64::from(steps_per_dispatch())) as u32
}

/// The largest batch the device's limits allow.
pub fn max_batch(limits: &wgpu::Limits) -> usize {
    max_batch_of(
        limits,
        VEC_BYTES,
        std::mem::size_of::<InstState>() as u64,
        0,
    )
}

/// The largest robot batch the device's limits allow.
pub fn max_robot_batch(limits: &wgpu::Limits) -> usize {
    max_batch_of(
        limits,
        robot_layout::VEC_BYTES,
        std::mem::size_of::<RobotState>() as u64,
        robot_layout::TAG_BYTES,
    )
}

fn max_batch_of(limits: &wgpu::Limits, vec_bytes: u64, state_bytes: u64, tag_bytes: u64) -> usize {
    let binding = limits.max_storage_buffer_binding_size;
    let buffer = limits.max_buffer_size;
    let per = |bytes: u64| (binding.min(buffer) / bytes.max(1)) as usize;
    per(vec_bytes)
        .min(per(RECORD_CAP as u64 * RECORD_BYTES))
        .min(per(state_bytes))
        .min(per(tag_bytes))
        .min(limits.max_compute_workgroups_per_dimension as usize)
        .max(1)
}

fn cause_of(code: u32) -> DivergenceCause {
    match code {
        1 => DivergenceCause::Delta,
        2 => DivergenceCause::Value,
        3 => DivergenceCause::Mean,
        4 => DivergenceCause::LogSigma,
        5 => DivergenceCause::Compatible,
        _ => DivergenceCause::NaturalGradient,
    }
}

fn storage(
    ctx: &GpuContext,
    label: &str,
    contents: &[u8],
    extra: wgpu::BufferUsages,
) -> wgpu::Buffer {
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::STORAGE | extra,
        })
}

fn readback(ctx: &GpuContext, label: &str, size: u64) -> wgpu::Buffer {
    ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Maps `buffers` for reading, waits, and passes their bytes to `f`.
fn read<T>(
    ctx: &GpuContext,
    buffers: &[&wgpu::Buffer],
    f: impl FnOnce(&[&[u8]]) -> T,
) -> Result<T, String> {
    let whole: Vec<(&wgpu::Buffer, u64)> = buffers.iter().map(|b| (*b, b.size())).collect();
    read_prefixes(ctx, &whole, f)
}

/// [`read`] of the first `bytes` of each buffer.
fn read_prefixes<T>(
    ctx: &GpuContext,
    buffers: &[(&wgpu::Buffer, u64)],
    f: impl FnOnce(&[&[u8]]) -> T,
) -> Result<T, String> {
    for (b, bytes) in buffers {
        b.slice(..*bytes).map_async(wgpu::MapMode::Read, |r| {
            if let Err(e) = r {
                eprintln!("acrl wgpu: mapping a readback buffer failed: {e}");
            }
        });
    }
    ctx.wait()?;
    let views = buffers
        .iter()
        .map(|(b, bytes)| {
            b.slice(..*bytes)
                .get_mapped_range()
                .map_err(|e| e.to_string())
        })
        .collect::<Result<Vec<_>, _>>()?;
    let slices: Vec<&[u8]> = views.iter().map(|v| &v[..]).collect();
    let out = f(&slices);
    drop(views);
    for (b, _) in buffers {
        b.unmap();
    }
    Ok(out)
}

/// Runs `batch` (at most [`max_batch`] instances, every spec supported) to
/// the end and returns each instance's result, in batch order.
pub fn run_batch(
    ctx: &GpuContext,
    learner: &Pipeline,
    batch: &[Instance],
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<RunResult>, String> {
    Ok(run_batch_with_weights(ctx, learner, batch, progress)?
        .into_iter()
        .map(|(r, _)| r)
        .collect())
}

/// [`run_batch`], also returning each instance's final weights.
pub fn run_batch_with_weights(
    ctx: &GpuContext,
    learner: &Pipeline,
    batch: &[Instance],
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<(RunResult, Weights<f32>)>, String> {
    let tasks = TaskConsts::both();
    let params: Vec<InstParams> = batch.iter().map(|i| InstParams::of(&i.spec)).collect();
    let states: Vec<InstState> = batch
        .iter()
        .zip(&params)
        .map(|(i, p)| InstState::start(&i.spec, &tasks[p.task as usize]))
        .collect();
    let plan = Plan {
        consts: bytemuck::cast_slice(&tasks),
        params: bytemuck::cast_slice(&params),
        states: bytemuck::cast_slice(&states),
        state_size: std::mem::size_of::<InstState>(),
        np: NP,
        n_features: N_FEATURES,
        tag_bytes: None,
        budget: budget(batch.len()),
    };
    run_plan(ctx, learner, batch, &plan, progress)
}

/// Instance-steps a robot dispatch aims at: a robot step updates 50,001
/// features, 50 times the work of a Section V step.
pub const ROBOT_STEPS_PER_DISPATCH_TARGET: u64 = STEPS_PER_DISPATCH_TARGET / 64;

/// [`run_batch_with_weights`] for robot runs, on the robot learner.
pub fn run_robot_batch_with_weights(
    ctx: &GpuContext,
    learner: &Pipeline,
    batch: &[Instance],
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<(RunResult, Weights<f32>)>, String> {
    let mut robots = Vec::with_capacity(batch.len());
    for inst in batch {
        let Task::Robot(task) = inst.spec.task else {
            return Err(format!("instance {}: not a robot run", inst.index));
        };
        robots.push(RobotConsts::of(task));
    }
    let params: Vec<InstParams> = batch.iter().map(|i| InstParams::of(&i.spec)).collect();
    let states: Vec<RobotState> = batch
        .iter()
        .zip(&robots)
        .map(|(i, r)| RobotState::start(&i.spec, r))
        .collect();
    let iterations = robots
        .iter()
        .map(robot_layout::iterations_per_step)
        .max()
        .unwrap_or(1);
    let per = ROBOT_STEPS_PER_DISPATCH_TARGET / batch.len().max(1) as u64;
    let most = u64::from(robot_steps_per_dispatch(iterations));
    let plan = Plan {
        consts: bytemuck::cast_slice(&robots),
        params: bytemuck::cast_slice(&params),
        states: bytemuck::cast_slice(&states),
        state_size: std::mem::size_of::<RobotState>(),
        np: robot_layout::NP,
        n_features: robot_layout::N_FEATURES,
        tag_bytes: Some(robot_layout::TAG_BYTES),
        budget: per.clamp(1, most) as u32,
    };
    run_plan(ctx, learner, batch, &plan, progress)
}

/// What differs between the two learners' batches.
struct Plan<'a> {
    /// Binding 1: the task constants (one per task, or one robot per instance).
    consts: &'a [u8],
    /// Binding 2: one `InstParams` per instance.
    params: &'a [u8],
    /// Binding 3: the states before the first step.
    states: &'a [u8],
    /// Bytes of one state; it starts with a [`LoopState`].
    state_size: usize,
    /// Padded vector length, floats.
    np: usize,
    /// Features.
    n_features: usize,
    /// Binding 7 (the robot's tags): bytes per instance.
    tag_bytes: Option<u64>,
    /// Steps per instance per dispatch.
    budget: u32,
}

/// The loop part of each state in `bytes` (states of `state_size` bytes).
fn loop_states(bytes: &[u8], state_size: usize) -> Vec<LoopState> {
    bytes
        .chunks_exact(state_size)
        .map(|s| bytemuck::pod_read_unaligned(&s[..std::mem::size_of::<LoopState>()]))
        .collect()
}

fn run_plan(
    ctx: &GpuContext,
    learner: &Pipeline,
    batch: &[Instance],
    plan: &Plan,
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<(RunResult, Weights<f32>)>, String> {
    let n = batch.len();
    let state_bytes = (n * plan.state_size) as u64;
    let vec_bytes = (n * NVEC * plan.np * 4) as u64;
    let record_bytes = n as u64 * RECORD_CAP as u64 * RECORD_BYTES;
    let count_bytes = 4 * n as u64;
    let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;

    let dparams = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("acrl dparams (binding 0)"),
            contents: bytemuck::bytes_of(&DispatchParams {
                budget: plan.budget,
                record_cap: RECORD_CAP,
                pad: [0; 2],
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
    let tasks_buf = storage(
        ctx,
        "acrl task constants (binding 1)",
        plan.consts,
        wgpu::BufferUsages::empty(),
    );
    let params_buf = storage(
        ctx,
        "acrl params (binding 2)",
        plan.params,
        wgpu::BufferUsages::empty(),
    );
    let states_buf = storage(ctx, "acrl states (binding 3)", plan.states, copy);
    // Zero-initialised by wgpu: every weight and trace starts at +0.
    let make = |label: &str, size: u64| {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::STORAGE | copy,
            mapped_at_creation: false,
        })
    };
    let vecs_buf = make("acrl vecs (binding 4)", vec_bytes);
    let records_buf = make("acrl records (binding 5)", record_bytes);
    let counts_buf = make("acrl record_counts (binding 6)", count_bytes);
    let tags_buf = plan
        .tag_bytes
        .map(|b| make("acrl tags (binding 7)", n as u64 * b));
    let mut buffers = vec![
        &dparams,
        &tasks_buf,
        &params_buf,
        &states_buf,
        &vecs_buf,
        &records_buf,
        &counts_buf,
    ];
    buffers.extend(tags_buf.as_ref());
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(binding, b)| wgpu::BindGroupEntry {
            binding: binding as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("acrl learner bind group"),
        layout: &learner.layout,
        entries: &entries,
    });
    let states_back = readback(ctx, "acrl states readback", state_bytes);
    let records_back = readback(ctx, "acrl records readback", record_bytes);
    let counts_back = readback(ctx, "acrl record_counts readback", count_bytes);

    let mut results: Vec<RunResult> = (0..n)
        .map(|_| RunResult {
            episodes: Vec::new(),
            reward_bins: Vec::new(),
            steps: 0,
            diverged: None,
            fingerprint: 0,
            weight_sums: [0.0; 6],
        })
        .collect();
    let mut steps_seen = vec![0u32; n];
    let mut last = loop_states(plan.states, plan.state_size);
    while last.iter().any(|s| s.status == STATUS_RUNNING) {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("acrl learner submit"),
            });
        enc.clear_buffer(&counts_buf, 0, None);
        for _ in 0..DISPATCHES_PER_SUBMIT {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("acrl learner pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&learner.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(n as u32, 1, 1);
        }
        enc.copy_buffer_to_buffer(&states_buf, 0, &states_back, 0, state_bytes);
        enc.copy_buffer_to_buffer(&counts_buf, 0, &counts_back, 0, count_bytes);
        ctx.queue.submit([enc.finish()]);
        let (states, counts) = read(ctx, &[&states_back, &counts_back], |b| {
            (
                loop_states(b[0], plan.state_size),
                bytemuck::cast_slice::<u8, u32>(b[1]).to_vec(),
            )
        })?;
        // Records are record-major (row j holds every instance's j-th
        // record): only the rows some instance filled come back, not the
        // whole n × RECORD_CAP buffer (docs/gpu.md, "Host side").
        let rows = u64::from(counts.iter().copied().max().unwrap_or(0).min(RECORD_CAP));
        let records: Vec<[u32; 4]> = if rows == 0 {
            Vec::new()
        } else {
            let bytes = rows * n as u64 * RECORD_BYTES;
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("acrl records readback"),
                });
            enc.copy_buffer_to_buffer(&records_buf, 0, &records_back, 0, bytes);
            ctx.queue.submit([enc.finish()]);
            read_prefixes(ctx, &[(&records_back, bytes)], |b| {
                bytemuck::cast_slice::<u8, [u32; 4]>(b[0]).to_vec()
            })?
        };
        let mut advanced = 0u64;
        for i in 0..n {
            let held = counts[i] as usize;
            if held > RECORD_CAP as usize {
                return Err(format!(
                    "instance {}: record count {held} over capacity",
                    batch[i].index
                ));
            }
            for r in (0..held).map(|j| &records[j * n + i]) {
                match r[0] {
                    REC_BIN => results[i].reward_bins.push(f32::from_bits(r[1]) as f64),
                    REC_EPISODE => results[i].episodes.push(Episode {
                        total_reward: f32::from_bits(r[1]) as f64,
                        steps: r[2] as u64,
                        reached_terminal: r[3] != 0,
                    }),
                    k => {
                        return Err(format!(
                            "instance {}: unknown record kind {k}",
                            batch[i].index
                        ));
                    }
                }
            }
            advanced += (states[i].t - steps_seen[i]) as u64;
            steps_seen[i] = states[i].t;
        }
        progress(advanced);
        last = states;
    }

    // The final weights.
    let vecs_back = readback(ctx, "acrl vecs readback", vec_bytes);
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("acrl weights readback"),
        });
    enc.copy_buffer_to_buffer(&vecs_buf, 0, &vecs_back, 0, vec_bytes);
    ctx.queue.submit([enc.finish()]);
    let vecs: Vec<f32> = read(ctx, &[&vecs_back], |b| {
        bytemuck::cast_slice::<u8, f32>(b[0]).to_vec()
    })?;
    let mut out_all = Vec::with_capacity(n);
    for (i, (mut out, s)) in results.into_iter().zip(&last).enumerate() {
        let v = |q: usize| vecs[(i * NVEC + q) * plan.np..][..plan.n_features].to_vec();
        let w = Weights {
            v: v(0),
            u_mu: v(1),
            u_sigma: v(2),
            w_mu: v(3),
            w_sigma: v(4),
            r_bar: s.r_bar,
        };
        out.steps = s.t as u64;
        if s.status == STATUS_DIVERGED {
            out.diverged = Some(Divergence {
                step: s.diverged_step as u64,
                cause: cause_of(s.diverged_cause),
            });
        }
        out.fingerprint = w.fingerprint();
        let sums = w.sums();
        out.weight_sums = [
            sums[0] as f64,
            sums[1] as f64,
            sums[2] as f64,
            sums[3] as f64,
            sums[4] as f64,
            w.r_bar as f64,
        ];
        out_all.push((out, w));
    }
    Ok(out_all)
}
