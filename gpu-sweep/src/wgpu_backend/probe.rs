//! Single library functions on the device (probe.wgsl), for bit-exact checks
//! against the Rust reference: detmath, Threefry, the Gaussian, the tile
//! coder, the environments. The backend's self-check runs a sample of them.

use wgpu::util::DeviceExt;

use super::context::GpuContext;
use super::kernel::{Pipeline, build_pipeline, with_library};
use super::layout::TaskConsts;

/// What a probe computes (probe.wgsl `op`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Probe {
    /// detmath exp: 1 word in, 1 out.
    Exp = 0,
    /// detmath ln.
    Ln = 1,
    /// detmath sin.
    Sin = 2,
    /// detmath cos.
    Cos = 3,
    /// threefry2x32: (ctr0, ctr1, key0, key1) in, 2 words out.
    Threefry = 4,
    /// gaussian: (seed, run, step, stream) in, 1 word out.
    Gaussian = 5,
    /// Tile coder: (task, o0, o1) in, 11 features out.
    Tiles = 6,
    /// Environment step: (task, s0, s1, a, counter) in, 4 words out.
    EnvStep = 7,
    /// Arithmetic: (a, b, c) in; a·b, a·b − c, a / b, sqrt(|a|), (a + b) − a
    /// out.
    Arith = 8,
}

impl Probe {
    /// Input words per item.
    pub fn in_words(self) -> usize {
        match self {
            Self::Exp | Self::Ln | Self::Sin | Self::Cos => 1,
            Self::Threefry | Self::Gaussian => 4,
            Self::Tiles | Self::Arith => 3,
            Self::EnvStep => 5,
        }
    }
    /// Output words per item.
    pub fn out_words(self) -> usize {
        match self {
            Self::Exp | Self::Ln | Self::Sin | Self::Cos | Self::Gaussian => 1,
            Self::Threefry => 2,
            Self::Tiles => 11,
            Self::EnvStep => 4,
            Self::Arith => 5,
        }
    }
}

/// The probe pipeline on one device.
pub struct Prober {
    pipeline: Pipeline,
    tasks: wgpu::Buffer,
}

/// Items per dispatch (the workgroup count stays under 65,535).
const CHUNK: usize = 64 * 65_535;

impl Prober {
    /// Compiles probe.wgsl for `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self, String> {
        use wgpu::BufferBindingType as T;
        let types = [
            // 0: probe (op, n)
            T::Uniform,
            // 1: input
            T::Storage { read_only: true },
            // 2: output
            T::Storage { read_only: false },
            // 3: probe_tasks
            T::Storage { read_only: true },
        ];
        let pipeline = build_pipeline(
            ctx,
            "acrl probe kernel",
            &with_library(include_str!("probe.wgsl")),
            64,
            &types,
        )
        .map_err(|e| e.to_string())?;
        let tasks = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("acrl probe tasks (binding 3)"),
                contents: bytemuck::cast_slice(&TaskConsts::both()),
                usage: wgpu::BufferUsages::STORAGE,
            });
        Ok(Self { pipeline, tasks })
    }

    /// Runs `probe` on `input` (`in_words` words per item) and returns the
    /// output words.
    pub fn run(&self, ctx: &GpuContext, probe: Probe, input: &[u32]) -> Result<Vec<u32>, String> {
        let items = input.len() / probe.in_words();
        let mut out = Vec::with_capacity(items * probe.out_words());
        for start in (0..items).step_by(CHUNK) {
            let n = CHUNK.min(items - start);
            let chunk = &input[start * probe.in_words()..(start + n) * probe.in_words()];
            out.extend(self.run_chunk(ctx, probe, chunk, n)?);
        }
        Ok(out)
    }

    fn run_chunk(
        &self,
        ctx: &GpuContext,
        probe: Probe,
        input: &[u32],
        n: usize,
    ) -> Result<Vec<u32>, String> {
        let dev = &ctx.device;
        let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("acrl probe params (binding 0)"),
            contents: bytemuck::cast_slice(&[probe as u32, n as u32, 0, 0]),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        // A storage binding may not be empty.
        let padded: Vec<u32> = if input.is_empty() {
            vec![0]
        } else {
            input.to_vec()
        };
        let input_buf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("acrl probe input (binding 1)"),
            contents: bytemuck::cast_slice(&padded),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let out_bytes = (4 * (n * probe.out_words()).max(1)) as u64;
        let output = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("acrl probe output (binding 2)"),
            size: out_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let back = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("acrl probe readback"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("acrl probe bind group"),
            layout: &self.pipeline.layout,
            entries: &[
                (0, &params),
                (1, &input_buf),
                (2, &output),
                (3, &self.tasks),
            ]
            .map(|(binding, b)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            }),
        });
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("acrl probe submit"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("acrl probe pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(n.div_ceil(64) as u32, 1, 1);
        }
        enc.copy_buffer_to_buffer(&output, 0, &back, 0, out_bytes);
        ctx.queue.submit([enc.finish()]);
        back.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        ctx.wait()?;
        let view = back
            .slice(..)
            .get_mapped_range()
            .map_err(|e| e.to_string())?;
        let mut words: Vec<u32> = bytemuck::cast_slice(&view).to_vec();
        drop(view);
        back.unmap();
        words.truncate(n * probe.out_words());
        Ok(words)
    }
}

/// The Rust reference's answer to `probe` on `input`, for comparison.
pub fn reference(probe: Probe, input: &[u32]) -> Vec<u32> {
    use crate::experiment::Task;
    use acrl_envs::{Environment, MountainCar, Pendulum, StepContext};
    use acrl_reference::detmath;
    use acrl_reference::rng::{DrawKey, gaussian, threefry2x32};
    let f = f32::from_bits;
    let mut out = Vec::new();
    for item in input.chunks_exact(probe.in_words()) {
        match probe {
            Probe::Exp => out.push(detmath::exp(f(item[0])).to_bits()),
            Probe::Ln => out.push(detmath::ln(f(item[0])).to_bits()),
            Probe::Sin => out.push(detmath::sin(f(item[0])).to_bits()),
            Probe::Cos => out.push(detmath::cos(f(item[0])).to_bits()),
            Probe::Threefry => out.extend(threefry2x32([item[0], item[1]], [item[2], item[3]])),
            Probe::Gaussian => {
                let key = DrawKey {
                    seed: item[0],
                    run: item[1],
                    step: item[2],
                    stream: item[3],
                };
                out.push(gaussian::<f32>(key).to_bits());
            }
            Probe::Tiles => {
                let task = if item[0] == 0 {
                    Task::MountainCar
                } else {
                    Task::Pendulum
                };
                out.extend(task.tile_coder::<f32>().active(&[f(item[1]), f(item[2])]));
            }
            Probe::Arith => {
                let (a, b, c) = (f(item[0]), f(item[1]), f(item[2]));
                out.extend(
                    [a * b, (a * b) - c, a / b, a.abs().sqrt(), (a + b) - a].map(f32::to_bits),
                );
            }
            Probe::EnvStep => {
                let ctx = StepContext {
                    seed: 0,
                    run: 0,
                    step: 0,
                };
                let (obs, o, counter) = if item[0] == 0 {
                    let mut env = MountainCar::<f32>::paper();
                    // Replay `counter` steps of the episode so far: the
                    // time limit depends on it.
                    let mut c = 0;
                    while c < item[4] {
                        env.set_observation(&[0.0, 0.0]).expect("two entries");
                        env.step(0.0, ctx);
                        c += 1;
                    }
                    env.set_observation(&[f(item[1]), f(item[2])])
                        .expect("two entries");
                    let o = env.step(f(item[3]), ctx);
                    (env.observation().to_vec(), o, item[4] + 1)
                } else {
                    let mut env = Pendulum::<f32>::paper();
                    let reinit = item[4] % 1000 == 0;
                    let state = if reinit {
                        Pendulum::<f32>::start()
                    } else {
                        Pendulum::dynamics([f(item[1]), f(item[2])], f(item[3]))
                    };
                    env.set_observation(&state).expect("two entries");
                    let reward = acrl_reference::Real::cos(state[0]);
                    let o = acrl_envs::StepOutcome {
                        reward,
                        terminal: false,
                        truncated: false,
                    };
                    (state.to_vec(), o, item[4] + 1)
                };
                out.extend([
                    obs[0].to_bits(),
                    obs[1].to_bits(),
                    o.reward.to_bits(),
                    o.terminal as u32 | (o.truncated as u32) << 1 | counter << 2,
                ]);
            }
        }
    }
    out
}

/// One named check of the self-check and what it found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CheckResult {
    /// What it checks, as `acrl devices` prints it.
    pub name: &'static str,
    /// `None` when every output equals the reference; else the first
    /// differing item: its input words and both outputs, in hex.
    pub difference: Option<String>,
}

/// The probes that find the driver's own changes to the arithmetic, each
/// on inputs that show exactly one (the `Arith` probe's output word).
fn named_arith(next: &mut dyn FnMut() -> u32) -> Vec<(&'static str, usize, Vec<u32>)> {
    let unit = |next: &mut dyn FnMut() -> u32| (next() >> 8) as f32 / 16_777_216.0;
    let mut subnormal = Vec::new();
    let mut contraction = Vec::new();
    let mut division = Vec::new();
    for _ in 0..1024 {
        // Two normals in [2⁻⁷⁰, 2⁻⁶⁹) × [2⁻⁶⁰, 2⁻⁵⁹): a product in the
        // subnormal range, [2⁻¹³⁰, 2⁻¹²⁸).
        let a = (1.0 + unit(next)) * 2f32.powi(-70);
        let b = (1.0 + unit(next)) * 2f32.powi(-60);
        subnormal.extend([a.to_bits(), b.to_bits(), 0]);
        // a·b − fl(a·b): 0 unfused; the product's rounding error (non-zero
        // for almost every pair of 24-bit mantissas) when fused.
        let a = 1.0 + unit(next);
        let b = 1.0 + unit(next);
        contraction.extend([a.to_bits(), b.to_bits(), (a * b).to_bits()]);
        // Division and sqrt on operands spread over many binades.
        let a = (1.0 + unit(next)) * 2f32.powi((next() % 64) as i32 - 32);
        let b = (1.0 + unit(next)) * 2f32.powi((next() % 64) as i32 - 32);
        division.extend([a.to_bits(), b.to_bits(), 0]);
    }
    vec![
        (
            "f32 subnormals kept (a·b into the subnormal range; denormPreserve)",
            0,
            subnormal,
        ),
        (
            "no contraction (a·b − fl(a·b) = 0; NoContraction honoured)",
            1,
            contraction.clone(),
        ),
        ("division correctly rounded (a / b)", 2, division.clone()),
        ("sqrt correctly rounded", 3, division.clone()),
        ("no reassociation ((a + b) − a as written)", 4, division),
    ]
}

/// The self-check, check by check: the library functions (detmath, the
/// Gaussian, the tile coder, one step of each environment) and the named
/// arithmetic probes, each compared with the reference bit for bit.
pub fn self_check_report(ctx: &GpuContext) -> Result<Vec<CheckResult>, String> {
    use crate::experiment::Task;
    let prober = Prober::new(ctx)?;
    let mut lcg = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        lcg = lcg
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (lcg >> 32) as u32
    };
    let floats = |lo: f32, hi: f32, n: usize, next: &mut dyn FnMut() -> u32| -> Vec<u32> {
        (0..n)
            .map(|_| (lo + (hi - lo) * (next() as f32 / 4_294_967_296.0)).to_bits())
            .collect()
    };
    let mut out = Vec::new();
    let mut compare = |name: &'static str,
                       probe: Probe,
                       word: Option<usize>,
                       input: &[u32]|
     -> Result<(), String> {
        let got = prober.run(ctx, probe, input)?;
        let want = reference(probe, input);
        let (iw, ow) = (probe.in_words(), probe.out_words());
        let differs = |i: usize| match word {
            Some(w) => got[i * ow + w] != want[i * ow + w],
            None => got[i * ow..(i + 1) * ow] != want[i * ow..(i + 1) * ow],
        };
        let hex = |w: &[u32]| {
            w.iter()
                .map(|x| format!("{x:#010x}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let difference = (0..input.len() / iw).find(|&i| differs(i)).map(|i| {
            let (g, r) = match word {
                Some(w) => (&got[i * ow + w..][..1], &want[i * ow + w..][..1]),
                None => (&got[i * ow..][..ow], &want[i * ow..][..ow]),
            };
            format!(
                "input {}: device {}, reference {}",
                hex(&input[i * iw..][..iw]),
                hex(g),
                hex(r)
            )
        });
        out.push(CheckResult { name, difference });
        Ok(())
    };
    compare(
        "detmath exp",
        Probe::Exp,
        None,
        &floats(-104.0, 89.0, 4096, &mut next),
    )?;
    compare(
        "detmath ln",
        Probe::Ln,
        None,
        &(0..4096)
            .map(|_| 1 + next() % 0x7f7f_ffff)
            .collect::<Vec<_>>(),
    )?;
    compare(
        "detmath sin",
        Probe::Sin,
        None,
        &floats(-100.0, 100.0, 4096, &mut next),
    )?;
    compare(
        "detmath cos",
        Probe::Cos,
        None,
        &floats(-100.0, 100.0, 4096, &mut next),
    )?;
    compare(
        "Gaussian draws",
        Probe::Gaussian,
        None,
        &(0..4 * 2048).map(|_| next()).collect::<Vec<_>>(),
    )?;
    // The tile coder (a division by the tile width, then truncation) on
    // both tasks' observations over their ranges and 10 % beyond.
    let mut tiles = Vec::new();
    for (task_word, task) in [(0u32, Task::MountainCar), (1, Task::Pendulum)] {
        let r = task.environment::<f32>().observation_ranges();
        for _ in 0..2048 {
            let a = floats(r[0].0 * 1.1, r[0].1 * 1.1, 1, &mut next)[0];
            let b = floats(r[1].0 * 1.1, r[1].1 * 1.1, 1, &mut next)[0];
            tiles.extend([task_word, a, b]);
        }
    }
    compare("tile coder (both tasks)", Probe::Tiles, None, &tiles)?;
    // One step of each task's dynamics: the pendulum's sin and clipping,
    // mountain car's cos, bounds and goal (at episode step 0 or 1, so the
    // reference replays at most one step).
    let mut steps = Vec::new();
    for i in 0..2048u32 {
        let (task, s0, s1, counter) = if i % 2 == 0 {
            (
                0,
                floats(-1.3, 0.7, 1, &mut next)[0],
                floats(-0.08, 0.08, 1, &mut next)[0],
                i % 4 / 2,
            )
        } else {
            (
                1,
                floats(-3.2, 3.2, 1, &mut next)[0],
                floats(-90.0, 90.0, 1, &mut next)[0],
                1 + next() % 999,
            )
        };
        steps.extend([task, s0, s1, floats(-5.0, 5.0, 1, &mut next)[0], counter]);
    }
    compare(
        "environment steps (both tasks)",
        Probe::EnvStep,
        None,
        &steps,
    )?;
    for (name, word, input) in named_arith(&mut next) {
        compare(name, Probe::Arith, Some(word), &input)?;
    }
    Ok(out)
}

/// The backend's self-check ([`self_check_report`]): the names of the
/// checks that disagree with the reference (empty: all equal).
pub fn self_check(ctx: &GpuContext) -> Result<Vec<&'static str>, String> {
    Ok(self_check_report(ctx)?
        .into_iter()
        .filter(|c| c.difference.is_some())
        .map(|c| c.name)
        .collect())
}
