//! The wgpu backend: many learning runs per dispatch on a Vulkan adapter,
//! bit for bit equal to [`crate::experiment::run`] on lavapipe.
//!
//! - [`context`]: adapter choice (`--adapter fallback` is lavapipe) and device;
//! - [`spirv`]: WGSL → SPIR-V with `NoContraction` on every float
//!   instruction, loaded through passthrough (the project's only `unsafe`);
//! - [`layout`]: the buffers and their Rust mirrors; batch sizes;
//! - [`robot_layout`]: the robot learner's;
//! - [`kernel`]: the learners (kernel.wgsl for the Section V tasks,
//!   robot_kernel.wgsl for the robot, on real.wgsl, detmath.wgsl, rng.wgsl,
//!   tiles.wgsl, envs.wgsl, agent.wgsl) and their loop budgets;
//! - [`batch`]: one batch, from buffers to [`RunResult`]s;
//! - [`probe`]: single library functions on the device, for tests and the
//!   self-check that decides the [`Guarantee`];
//! - [`devices`]: `acrl devices`;
//! - [`runtime_dir`]: a private `XDG_RUNTIME_DIR`, so that Mesa's layers
//!   stay quiet.
//!
//! The guarantee: [`Guarantee::BitExact`] when the adapter loads the kernels
//! through passthrough and the self-check (detmath and the Gaussian on
//! samples, against the reference) agrees; otherwise
//! [`Guarantee::Measured`], and the sweep reports [`max_ulp`] against the
//! CPU backend on a sample.

pub mod batch;
pub mod context;
pub mod devices;
pub mod kernel;
pub mod layout;
pub mod learner_layout;
pub mod probe;
pub mod robot_layout;
pub mod runtime_dir;
pub mod spirv;

pub use context::{AdapterChoice, GpuContext};

use crate::backend::{Backend, BackendError, Guarantee, Instance};
use crate::experiment::{RunResult, Task};

/// The wgpu backend on one device.
pub struct WgpuBackend {
    ctx: GpuContext,
    /// The Section V learners, one per [`kernel::LearnerVariant`], each
    /// compiled on the first batch that needs it (a robot sweep needs none).
    learners: [std::cell::OnceCell<kernel::Pipeline>; 3],
    /// The robot learner, compiled on the first robot batch.
    robot_learner: std::cell::OnceCell<kernel::Pipeline>,
    guarantee: Guarantee,
    why_measured: Option<String>,
    max_batch: usize,
}

fn failed(reason: impl std::fmt::Display) -> BackendError {
    BackendError::Failed {
        backend: "wgpu".into(),
        reason: reason.to_string(),
    }
}

impl WgpuBackend {
    /// The backend on the adapter `choice` names: runs the self-check (the
    /// learners compile on their first batch).
    pub fn new(choice: &AdapterChoice) -> Result<Self, BackendError> {
        Self::on(GpuContext::new(choice).map_err(failed)?)
    }

    /// The backend on an existing device.
    pub fn on(ctx: GpuContext) -> Result<Self, BackendError> {
        let checks = probe::self_check_report(&ctx).map_err(failed)?;
        let guarantee = guarantee_from(&ctx, &checks);
        let why_measured = why_measured(&ctx, &checks);
        let max_batch = batch::max_batch(&ctx.limits);
        Ok(Self {
            ctx,
            learners: Default::default(),
            robot_learner: std::cell::OnceCell::new(),
            guarantee,
            why_measured,
            max_batch,
        })
    }

    /// The pipeline in `cell`, built by `build` the first time.
    fn compiled<'a>(
        &self,
        cell: &'a std::cell::OnceCell<kernel::Pipeline>,
        build: impl FnOnce(&GpuContext) -> Result<kernel::Pipeline, spirv::ShaderError>,
    ) -> Result<&'a kernel::Pipeline, BackendError> {
        if let Some(p) = cell.get() {
            return Ok(p);
        }
        let p = build(&self.ctx).map_err(failed)?;
        Ok(cell.get_or_init(|| p))
    }

    /// Runs `batch` (supported instances of one kind: all robot runs, or
    /// Section V runs of one [`kernel::LearnerVariant`]) in chunks of the
    /// most a batch holds, calling `done` per result.
    fn run_kind(
        &self,
        batch: &[Instance],
        done: &mut dyn FnMut(Instance, RunResult, acrl_reference::agent::Weights<f32>),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        let Some(first) = batch.first() else {
            return Ok(());
        };
        let robot = matches!(first.spec.task, Task::Robot(_));
        let variant = kernel::LearnerVariant::of(first.spec.agent.algorithm);
        let limit = if robot {
            self.max_batch.min(batch::max_robot_batch(&self.ctx.limits))
        } else {
            self.max_batch
        };
        for chunk in batch.chunks(limit) {
            let results = if robot {
                batch::run_robot_batch_with_weights(
                    &self.ctx,
                    self.compiled(&self.robot_learner, kernel::robot_learner)?,
                    chunk,
                    progress,
                )
            } else {
                batch::run_batch_with_weights(
                    &self.ctx,
                    self.compiled(&self.learners[variant.index()], |ctx| {
                        kernel::learner(ctx, variant)
                    })?,
                    chunk,
                    progress,
                )
            }
            .map_err(failed)?;
            for (inst, (result, weights)) in chunk.iter().zip(results) {
                done(*inst, result, weights);
            }
        }
        Ok(())
    }

    /// Runs `batch` (robot runs and others, in any order), calling `done`
    /// per result.
    fn run_all(
        &self,
        batch: &[Instance],
        done: &mut dyn FnMut(Instance, RunResult, acrl_reference::agent::Weights<f32>),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        for inst in batch {
            let reason = match inst.spec.task {
                Task::Robot(_) => robot_layout::unsupported(&inst.spec),
                _ => layout::unsupported(&inst.spec),
            };
            if let Some(reason) = reason {
                return Err(BackendError::Instance {
                    index: inst.index,
                    reason,
                });
            }
        }
        // One group per Section V learner variant, then the robot runs.
        const ROBOT: usize = kernel::LearnerVariant::ALL.len();
        let mut kinds: [Vec<Instance>; ROBOT + 1] = Default::default();
        for inst in batch {
            let kind = match inst.spec.task {
                Task::Robot(_) => ROBOT,
                _ => kernel::LearnerVariant::of(inst.spec.agent.algorithm).index(),
            };
            kinds[kind].push(*inst);
        }
        for kind in &kinds {
            self.run_kind(kind, done, progress)?;
        }
        Ok(())
    }

    /// The device.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Runs `batch` (at most [`WgpuBackend::max_batch`] supported instances)
    /// and returns each result with the final weights, in batch order.
    pub fn run_with_weights(
        &self,
        batch: &[Instance],
    ) -> Result<Vec<(RunResult, acrl_reference::agent::Weights<f32>)>, BackendError> {
        let mut out: Vec<Option<(RunResult, acrl_reference::agent::Weights<f32>)>> =
            (0..batch.len()).map(|_| None).collect();
        let position: std::collections::HashMap<u64, usize> = batch
            .iter()
            .enumerate()
            .map(|(k, i)| (i.index, k))
            .collect();
        self.run_all(
            batch,
            &mut |inst, r, w| out[position[&inst.index]] = Some((r, w)),
            &mut |_| {},
        )?;
        Ok(out.into_iter().flatten().collect())
    }

    /// The most instances one batch holds on this device.
    pub fn max_batch(&self) -> usize {
        self.max_batch
    }

    /// Caps the batch size (tests, memory).
    pub fn set_max_batch(&mut self, n: usize) {
        self.max_batch = n.clamp(1, batch::max_batch(&self.ctx.limits));
    }
}

/// The guarantee on `ctx` given its self-check `checks`
/// ([`probe::self_check_report`]): [`Guarantee::BitExact`] with passthrough
/// and every check equal.
pub fn guarantee_from(ctx: &GpuContext, checks: &[probe::CheckResult]) -> Guarantee {
    if ctx.loading == spirv::Loading::Passthrough && checks.iter().all(|c| c.difference.is_none()) {
        Guarantee::BitExact
    } else {
        Guarantee::Measured
    }
}

/// Why `ctx` with self-check `checks` gets no bit-exact promise, if it does
/// not: passthrough missing or forbidden, and each self-check that differs
/// from the reference, by name.
pub fn why_measured(ctx: &GpuContext, checks: &[probe::CheckResult]) -> Option<String> {
    let mut why = Vec::new();
    if ctx.loading != spirv::Loading::Passthrough {
        why.push(
            if std::env::var("ACRL_WGPU_NO_PASSTHROUGH").as_deref() == Ok("1") {
                "SPIR-V passthrough forbidden (ACRL_WGPU_NO_PASSTHROUGH=1)"
            } else {
                "the adapter offers no SPIR-V passthrough"
            }
            .to_string()
                + ": the driver compiles the kernels itself, without NoContraction",
        );
    }
    let differ: Vec<String> = checks
        .iter()
        .filter_map(|c| Some(format!("`{}` ({})", c.name, c.difference.as_ref()?)))
        .collect();
    if !differ.is_empty() {
        why.push(format!(
            "the self-check differs from the reference: {}",
            differ.join("; ")
        ));
    }
    (!why.is_empty()).then(|| why.join("; "))
}

impl Backend for WgpuBackend {
    fn name(&self) -> String {
        format!("wgpu: {}", self.ctx.info.name)
    }

    fn guarantee(&self) -> Guarantee {
        self.guarantee
    }

    fn why_measured(&self) -> Option<String> {
        self.why_measured.clone()
    }

    fn run(
        &mut self,
        batch: &[Instance],
        done: &mut dyn FnMut(Instance, RunResult),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        self.run_all(batch, &mut |inst, r, _| done(inst, r), progress)
    }
}

pub use crate::sweep::gap::{max_ulp, ulp_f32};
