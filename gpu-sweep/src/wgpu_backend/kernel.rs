//! The learner kernel (kernel.wgsl): its source, pipeline and loop budget.

use super::context::GpuContext;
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
/// written out.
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

/// The subgroup size the learner needs at least: its workgroup of
/// [`super::layout::WG`] invocations exchanges the active features' weights
/// with `subgroupShuffle`, so it must lie in one subgroup.
pub const LEARNER_MIN_SUBGROUP: u32 = super::layout::WG;

/// Why the learner cannot run on a device with subgroup operations or not
/// (`subgroups`) whose subgroups have at least `min_size` invocations, if it
/// cannot.
pub fn subgroup_shortfall(subgroups: bool, min_size: u32) -> Option<String> {
    if !subgroups {
        return Some("the adapter offers no subgroup operations (use --backend cpu)".into());
    }
    (min_size < LEARNER_MIN_SUBGROUP).then(|| {
        format!(
            "its subgroups may have {min_size} invocations; the learner needs at least {LEARNER_MIN_SUBGROUP} (use --backend cpu)"
        )
    })
}

/// Why the learner cannot run on `ctx`'s device, if it cannot.
pub fn learner_unsupported(ctx: &GpuContext) -> Option<String> {
    subgroup_shortfall(
        ctx.device.features().contains(wgpu::Features::SUBGROUP),
        ctx.info.subgroup_min_size,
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

    /// The learner's module: the library, the variant's constants, kernel.wgsl.
    pub fn module(self) -> String {
        let (critic, natural) = match self {
            Self::Actor => (false, false),
            Self::ActorCritic => (true, false),
            Self::Natural => (true, true),
        };
        with_library(&format!(
            "const CRITIC: bool = {critic};\nconst NATURAL: bool = {natural};\n{KERNEL_WGSL}"
        ))
    }
}

/// The learner pipeline of `variant`.
pub fn learner(ctx: &GpuContext, variant: LearnerVariant) -> Result<Pipeline, ShaderError> {
    let label = "acrl learner kernel";
    if let Some(message) = learner_unsupported(ctx) {
        return Err(ShaderError::Adapter {
            label: label.into(),
            adapter: ctx.info.name.clone(),
            message,
        });
    }
    let types = BINDINGS.map(|(_, t)| t);
    build_pipeline(ctx, label, &variant.module(), super::layout::WG, &types)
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
            super::super::spirv::wgsl_to_spirv("learner", &v.module(), "main").unwrap();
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

    /// kernel.wgsl writes out where each tiling's features lie and which
    /// tilings each slot overlaps; both must follow from the layout (slot s
    /// holds features 32s..32s+31) and the tile coder (tiling k: features
    /// 100k..100k+99, the constant feature 1000).
    #[test]
    fn the_written_out_slot_ranges_follow_from_the_layout() {
        use acrl_reference::tiles::TileCoder;
        let per_slot = 4 * super::super::layout::WG as usize;
        let slots = super::super::layout::NP / per_slot;
        let (tilings, tiles) = (10, 100);
        let bias = tilings * tiles;
        // The reference's coder puts tiling k's active feature in
        // 100k..100k+99 and the constant feature last, at 1000.
        let coder = TileCoder::<f64>::paper_2d([(0.0, 1.0), (-1.0, 1.0)]);
        assert_eq!(coder.n_features(), bias + 1);
        for i in 0..=40 {
            let obs = [i as f64 / 40.0, (i as f64 / 20.0) - 1.0];
            let x = coder.active(&obs);
            for (k, &f) in x[..tilings].iter().enumerate() {
                assert!((k * tiles..(k + 1) * tiles).contains(&(f as usize)));
            }
            assert_eq!(x[tilings] as usize, bias);
        }
        for k in 0..=tilings {
            let (first, last) = if k < tilings {
                (k * tiles, k * tiles + tiles - 1)
            } else {
                (bias, bias)
            };
            // Four candidate slots from `base`, the last one ending the vectors.
            let base = (first / per_slot).min(slots - 4);
            assert!(
                last / per_slot <= base + 3,
                "tiling {k} spans more than four slots"
            );
            let five = format!(
                "pick5(x[{k}], {base}u, s{base}, s{}, s{}, s{})",
                base + 1,
                base + 2,
                base + 3
            );
            let v = format!(
                "pickv(x[{k}], {base}u, s{base}.v, s{}.v, s{}.v, s{}.v)",
                base + 1,
                base + 2,
                base + 3
            );
            assert!(KERNEL_WGSL.contains(&five), "kernel.wgsl lacks `{five}`");
            assert!(KERNEL_WGSL.contains(&v), "kernel.wgsl lacks `{v}`");
        }
        let tiling_of = |f: usize| if f >= bias { tilings } else { f / tiles };
        for s in 0..slots {
            let lo = tiling_of(s * per_slot);
            let hi = tiling_of((s * per_slot + per_slot - 1).min(bias));
            assert!(hi <= lo + 1, "slot {s} overlaps more than two tilings");
            let call = if lo == hi {
                format!("s{s} = dense_step1({s}u, s{s}, c, x_cur[{lo}]);")
            } else {
                format!("s{s} = dense_step({s}u, s{s}, c, x_cur[{lo}], x_cur[{hi}]);")
            };
            assert!(KERNEL_WGSL.contains(&call), "kernel.wgsl lacks `{call}`");
        }
    }

    #[test]
    fn the_learner_needs_subgroups_of_eight() {
        assert_eq!(subgroup_shortfall(true, 8), None);
        assert_eq!(subgroup_shortfall(true, 32), None);
        let small = subgroup_shortfall(true, 4).unwrap();
        assert!(small.contains("may have 4 invocations") && small.contains("at least 8"));
        assert!(
            subgroup_shortfall(false, 32)
                .unwrap()
                .contains("no subgroup operations")
        );
    }

    #[test]
    fn the_documented_budget_is_the_computed_one() {
        assert_eq!(steps_per_dispatch(), 65_471);
        assert!(KERNEL_WGSL.contains("65,471 steps per dispatch"));
        // The step loop is the kernel's only loop.
        assert_eq!(KERNEL_WGSL.matches("for (").count(), 1);
        assert!(!KERNEL_WGSL.contains("loop {") && !KERNEL_WGSL.contains("while ("));
    }
}
