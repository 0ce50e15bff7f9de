//! The learner kernel (kernel.wgsl): its source, pipeline and loop budget.

use super::context::GpuContext;
use super::learner_layout::LearnerLayout;
use super::spirv::{ShaderError, create_module};

/// The WGSL of the shared functions, in dependency order: comparisons,
/// detmath, Threefry and Box–Muller, the tile coder, the environments, the
/// agent's arithmetic.
pub const LIBRARY_WGSL: [&str; 6] = [
    include_str!("real.wgsl"),
    include_str!("detmath.wgsl"),
    include_str!("rng.wgsl"),
    include_str!("tiles.wgsl"),
    include_str!("envs.wgsl"),
    include_str!("agent.wgsl"),
];

/// What the robot learner shares with kernel.wgsl's loop (learner.wgsl).
/// kernel.wgsl keeps its own copy: built on learner.wgsl it ran 17% slower
/// on lavapipe (sweep_throughput: 250k against 205k instance-steps/s, four
/// alternating runs each), for the same bits.
pub const LEARNER_WGSL: &str = include_str!("learner.wgsl");

/// The learner's entry point.
pub const KERNEL_WGSL: &str = include_str!("kernel.wgsl");

/// The robot learner's entry point.
pub const ROBOT_KERNEL_WGSL: &str = include_str!("robot_kernel.wgsl");

/// The library and learner.wgsl followed by `entry_source`: a learner's module.
pub fn learner_module(entry_source: &str) -> String {
    with_library(&format!("{LEARNER_WGSL}\n{entry_source}"))
}

/// The library followed by `entry_source`: one WGSL module.
pub fn with_library(entry_source: &str) -> String {
    let mut s = LIBRARY_WGSL.join("\n");
    s.push('\n');
    s.push_str(entry_source);
    s
}

/// llvmpipe's limit: loop iterations per invocation, summed over every loop
/// of a shader, after which loops silently stop.
pub const LOOP_LIMIT: u32 = 65_535;
/// Iterations kept in reserve below [`LOOP_LIMIT`].
pub const LOOP_MARGIN: u32 = 64;
/// Loop iterations per dispatch outside the step loop: none (the loads and
/// stores of the slots are written out).
pub const FIXED_ITERATIONS: u32 = 0;
/// Loop iterations per step: the step loop itself; the dot products over the
/// 11 active features, the 10 tilings and the dense update of the slots are
/// written out. A step that ends an episode in the starting-state setting
/// also takes a trip of the loop around the step loop (the traces are
/// cleared there): kernel.wgsl counts such a step two against the budget.
pub const ITERATIONS_PER_STEP: u32 = 1;

/// The most steps one dispatch may run without reaching the loop limit:
/// ⌊(65,535 − 64 − 0) / 1⌋ = 65,471.
pub const fn steps_per_dispatch() -> u32 {
    (LOOP_LIMIT - LOOP_MARGIN - FIXED_ITERATIONS) / ITERATIONS_PER_STEP
}

/// Binding types of the learner, binding i at index i (kernel.wgsl names).
const BINDINGS: [(&str, wgpu::BufferBindingType); 7] = [
    // 0: dparams, this dispatch's budget and record capacity.
    ("dparams", wgpu::BufferBindingType::Uniform),
    // 1: tasks, the two tasks' constants.
    (
        "tasks",
        wgpu::BufferBindingType::Storage { read_only: true },
    ),
    // 2: params, one per instance.
    (
        "params",
        wgpu::BufferBindingType::Storage { read_only: true },
    ),
    // 3: states, one per instance.
    (
        "states",
        wgpu::BufferBindingType::Storage { read_only: false },
    ),
    // 4: vecs, eight vectors per instance.
    (
        "vecs",
        wgpu::BufferBindingType::Storage { read_only: false },
    ),
    // 5: records, record_cap per instance.
    (
        "records",
        wgpu::BufferBindingType::Storage { read_only: false },
    ),
    // 6: record_counts, one per instance.
    (
        "record_counts",
        wgpu::BufferBindingType::Storage { read_only: false },
    ),
];

/// The most steps one robot dispatch may run when a step takes
/// `iterations_per_step` loop iterations ([`super::robot_layout::iterations_per_step`]).
pub const fn robot_steps_per_dispatch(iterations_per_step: u32) -> u32 {
    let n = (LOOP_LIMIT - LOOP_MARGIN) / iterations_per_step;
    if n == 0 { 1 } else { n }
}

/// The robot learner's binding types: the learner's, binding 1 holding one
/// robot per instance, and binding 7 the tags of the active features.
const ROBOT_BINDINGS: [(&str, wgpu::BufferBindingType); 8] = [
    BINDINGS[0],
    (
        "robots",
        wgpu::BufferBindingType::Storage { read_only: true },
    ),
    BINDINGS[2],
    BINDINGS[3],
    BINDINGS[4],
    BINDINGS[5],
    BINDINGS[6],
    (
        "tags",
        wgpu::BufferBindingType::Storage { read_only: false },
    ),
];

/// A compiled compute pipeline with its bind group layout.
pub struct Pipeline {
    /// The pipeline.
    pub pipeline: wgpu::ComputePipeline,
    /// Its only bind group's layout.
    pub layout: wgpu::BindGroupLayout,
}

/// Builds a compute pipeline for `source` whose bindings 0.. have `types`
/// (explicit layout: passthrough modules carry no reflection).
pub fn build_pipeline(
    ctx: &GpuContext,
    label: &str,
    source: &str,
    workgroup_size: u32,
    types: &[wgpu::BufferBindingType],
) -> Result<Pipeline, ShaderError> {
    let module = create_module(
        &ctx.device,
        label,
        source,
        "main",
        (workgroup_size, 1, 1),
        ctx.loading,
    )?;
    let entries: Vec<wgpu::BindGroupLayoutEntry> = types
        .iter()
        .enumerate()
        .map(|(i, &ty)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    let layout = ctx
        .device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        });
    let pipeline_layout = ctx
        .device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
    let pipeline = ctx
        .device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
    Ok(Pipeline { pipeline, layout })
}

/// The learner's layout on `ctx`'s device ([`LearnerLayout::for_adapter`]),
/// or why the learner cannot run there.
pub fn learner_layout(ctx: &GpuContext) -> Result<LearnerLayout, String> {
    LearnerLayout::for_adapter(
        &ctx.info,
        ctx.device.features().contains(wgpu::Features::SUBGROUP),
    )
}

/// The algorithms' families, one learner pipeline each: kernel.wgsl's
/// `CRITIC` and `NATURAL` are constants of the module, so the dense update
/// carries no branch it does not take (llvmpipe runs both sides of every
/// branch under a mask: a learner with them as run-time flags measured
/// 0.73 M against 0.87–0.92 M instance-steps/s for AC-S, sweep_throughput).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LearnerVariant {
    /// A: no critic, no natural gradient.
    Actor,
    /// AC and AC-S.
    ActorCritic,
    /// INAC and INAC-S.
    Natural,
}

impl LearnerVariant {
    /// Every variant, in [`LearnerVariant::index`] order.
    pub const ALL: [Self; 3] = [Self::Actor, Self::ActorCritic, Self::Natural];

    /// The variant that runs `algorithm`.
    pub fn of(algorithm: acrl_reference::algorithm::Algorithm) -> Self {
        match (algorithm.has_critic(), algorithm.is_natural()) {
            (false, _) => Self::Actor,
            (true, false) => Self::ActorCritic,
            (true, true) => Self::Natural,
        }
    }

    /// Its position in [`LearnerVariant::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The learner's module: the library, the variant's constants, kernel.wgsl
    /// written for `layout`.
    pub fn module(self, layout: LearnerLayout) -> String {
        let (critic, natural) = match self {
            Self::Actor => (false, false),
            Self::ActorCritic => (true, false),
            Self::Natural => (true, true),
        };
        with_library(&format!(
            "const CRITIC: bool = {critic};\nconst NATURAL: bool = {natural};\n{}",
            layout.kernel_source()
        ))
    }
}

/// The learner pipeline of `variant`.
pub fn learner(ctx: &GpuContext, variant: LearnerVariant) -> Result<Pipeline, ShaderError> {
    let label = "acrl learner kernel";
    let layout = learner_layout(ctx).map_err(|message| ShaderError::Adapter {
        label: label.into(),
        adapter: ctx.info.name.clone(),
        message,
    })?;
    let types = BINDINGS.map(|(_, t)| t);
    build_pipeline(ctx, label, &variant.module(layout), layout.wg, &types)
}

/// The robot learner pipeline.
pub fn robot_learner(ctx: &GpuContext) -> Result<Pipeline, ShaderError> {
    let types = ROBOT_BINDINGS.map(|(_, t)| t);
    build_pipeline(
        ctx,
        "acrl robot learner kernel",
        &learner_module(ROBOT_KERNEL_WGSL),
        super::robot_layout::WG,
        &types,
    )
}

/// The names of the learner's bindings, binding i at index i.
pub fn binding_names() -> [&'static str; 7] {
    BINDINGS.map(|(n, _)| n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_learner_variant_compiles_to_spirv() {
        for v in LearnerVariant::ALL {
            super::super::spirv::wgsl_to_spirv(
                "learner",
                &v.module(LearnerLayout::LAVAPIPE),
                "main",
            )
            .unwrap();
        }
    }

    #[test]
    fn each_algorithm_runs_on_the_variant_of_its_family() {
        use acrl_reference::algorithm::Algorithm;
        for a in Algorithm::ALL {
            let v = LearnerVariant::of(a);
            assert_eq!(LearnerVariant::ALL[v.index()], v);
            assert_eq!(v == LearnerVariant::Actor, !a.has_critic());
            assert_eq!(v == LearnerVariant::Natural, a.is_natural());
        }
    }

    #[test]
    fn the_robot_learner_compiles_to_spirv() {
        super::super::spirv::wgsl_to_spirv("robot", &learner_module(ROBOT_KERNEL_WGSL), "main")
            .unwrap();
    }

    #[test]
    fn the_documented_budget_is_the_computed_one() {
        assert_eq!(steps_per_dispatch(), 65_471);
        assert!(KERNEL_WGSL.contains("65,471 steps per dispatch"));
        // The step loop and the loop around it (the traces' restart between
        // episodes) are the kernel's only loops.
        assert_eq!(KERNEL_WGSL.matches("for (").count(), 1);
        assert_eq!(KERNEL_WGSL.matches("loop {").count(), 1);
        assert!(!KERNEL_WGSL.contains("while ("));
    }
}
