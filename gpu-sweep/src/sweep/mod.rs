//! Batch parameter sweeps: spec files, backends, results that survive.
//!
//! - [`spec`] reads and checks a TOML spec ([`spec_toml`] is its shape,
//!   [`location`] turns offsets into `file:line` and dotted keys);
//! - [`configs`] enumerates its configurations in canonical order;
//! - [`cpu_backend`] runs instances on CPU threads; [`make_backend`] picks a
//!   backend from `--backend`;
//! - [`limits`] refuses specs too big to hold;
//! - [`fingerprint`] names a spec by its parsed values;
//! - [`journal`] and [`record`] keep finished instances across a kill,
//!   [`admit`] checks each against the sweep; [`sweep_dir`] ties a results
//!   directory to one spec and [`dir_lock`] to one process;
//! - [`results`] writes the final files; [`shard`] and [`merge`] split and
//!   join sweeps; [`command`] is `acrl sweep`; [`progress`] its bar;
//! - [`plan`] is `--plan`: counts and a timed pilot, nothing written;
//! - [`gap`] measures a backend without the bit-exact promise against the CPU.

pub mod admit;
pub mod args;
pub mod best;
pub mod checksum;
pub mod command;
pub mod configs;
pub mod cpu_backend;
pub mod derived;
pub mod dir_lock;
pub mod fingerprint;
pub mod gap;
pub mod journal;
pub mod limits;
pub mod location;
pub mod merge;
pub mod plan;
pub mod progress;
pub mod record;
pub mod results;
pub mod shard;
pub mod spec;
pub mod spec_toml;
pub mod status;
pub mod sweep_dir;

use crate::backend::{Backend, BackendError, Instance, InstanceF64};
use crate::cli_error::CliError;
use crate::experiment::{RunResult, RunSpec};
use crate::run_args::Precision;
pub use args::BackendChoice;
use configs::SweepConfig;
pub use cpu_backend::CpuBackend;
use spec::SweepSpec;

/// The built-in spec (`gpu-sweep/specs/default.toml`, linked from
/// `specs/default.toml`), run by `acrl sweep` without SPEC. Inside the crate,
/// so that a source package (the Python sdist) builds from itself alone.
pub const DEFAULT_SPEC: &str = include_str!("../../specs/default.toml");

/// The name the built-in spec goes by in messages.
pub const DEFAULT_SPEC_NAME: &str = "default.toml";

/// Opens the wgpu backend on `adapter` (`None`: the default adapter;
/// `Some("fallback")`: wgpu's software fallback adapter; `name:TEXT`: the
/// first adapter whose name contains TEXT, see `acrl devices`).
#[cfg(feature = "wgpu")]
pub fn open_wgpu(adapter: Option<&str>) -> Result<Box<dyn Backend>, BackendError> {
    use crate::wgpu_backend::{AdapterChoice, WgpuBackend};
    let choice = match adapter {
        None => AdapterChoice::Default,
        Some(text) => AdapterChoice::parse(text).map_err(|reason| BackendError::Failed {
            backend: "wgpu".into(),
            reason,
        })?,
    };
    Ok(Box::new(WgpuBackend::new(&choice)?))
}

/// Without the `wgpu` feature there is no wgpu backend: refused, saying how
/// to get one.
#[cfg(not(feature = "wgpu"))]
pub fn open_wgpu(adapter: Option<&str>) -> Result<Box<dyn Backend>, BackendError> {
    let _ = adapter;
    Err(BackendError::Failed {
        backend: "wgpu".into(),
        reason: NO_WGPU.into(),
    })
}

/// Why `--backend wgpu` is refused by a build without the `wgpu` feature.
#[cfg(not(feature = "wgpu"))]
const NO_WGPU: &str = "this acrl was built without it (cargo feature \"wgpu\" of \
     acrl-gpu-sweep, on by default); use --backend cpu, or rebuild with default features";

/// The flag a wgpu error is about: `--adapter` when one was named.
fn wgpu_flag(adapter: Option<&str>) -> &'static str {
    if adapter.is_some() {
        "--adapter"
    } else {
        "--backend"
    }
}

/// Whether wgpu's default adapter is a hardware one (not a CPU-type adapter
/// such as lavapipe, which runs sweeps slower than the CPU backend does).
#[cfg(feature = "wgpu")]
fn hardware_adapter() -> bool {
    use crate::wgpu_backend::{AdapterChoice, context};
    context::pick_adapter(&AdapterChoice::Default)
        .is_some_and(|a| a.get_info().device_type != wgpu::DeviceType::Cpu)
}

/// Without the `wgpu` feature there is no adapter to use.
#[cfg(not(feature = "wgpu"))]
fn hardware_adapter() -> bool {
    false
}

/// The backend `--backend choice` asks for. `auto` takes wgpu when it opens
/// on a hardware adapter (or the one `--adapter` names) and `precision` is
/// f32, else the CPU, saying so on stderr.
pub fn make_backend(
    choice: BackendChoice,
    adapter: Option<&str>,
    threads: Option<usize>,
    precision: Precision,
) -> Result<Box<dyn Backend>, CliError> {
    let cpu = || -> Result<Box<dyn Backend>, CliError> {
        let backend = match threads {
            Some(0) => return Err(CliError::flag("--threads", "must be at least 1, got 0")),
            Some(n) if n > limits::max_threads() => {
                return Err(CliError::flag(
                    "--threads",
                    format!(
                        "at most {} (four per core this process may use; each instance is \
                         compute-bound, so more threads only slow the sweep), got {n}",
                        limits::max_threads()
                    ),
                ));
            }
            Some(n) => CpuBackend::with_threads(n),
            None => CpuBackend::all_cores(),
        };
        backend
            .map(|b| Box::new(b) as Box<dyn Backend>)
            .map_err(|e| CliError::Io(e.to_string()))
    };
    match choice {
        BackendChoice::Cpu => {
            if adapter.is_some() {
                return Err(CliError::flag(
                    "--adapter",
                    "applies to the wgpu backend only",
                ));
            }
            cpu()
        }
        BackendChoice::Wgpu => {
            if precision == Precision::F64 {
                return Err(CliError::flag(
                    "--backend",
                    "wgpu runs f32 only (the spec says precision = \"f64\"); use --backend cpu",
                ));
            }
            if threads.is_some() {
                return Err(CliError::flag(
                    "--threads",
                    "applies to the CPU backend only",
                ));
            }
            open_wgpu(adapter).map_err(|e| CliError::flag(wgpu_flag(adapter), e))
        }
        BackendChoice::Auto => {
            if cfg!(not(feature = "wgpu")) {
                if adapter.is_some() {
                    return Err(CliError::flag(
                        "--adapter",
                        "this acrl was built without the wgpu backend (cargo feature \"wgpu\")",
                    ));
                }
                crate::note!(
                    "note: this acrl was built without the wgpu backend: using the CPU backend"
                );
                return cpu();
            }
            if precision == Precision::F64 {
                if adapter.is_some() {
                    return Err(CliError::flag(
                        "--adapter",
                        "names a wgpu adapter, but the spec says precision = \"f64\", which \
                         only the CPU backend runs",
                    ));
                }
                crate::note!("note: precision f64 runs on the CPU backend only");
                return cpu();
            }
            if adapter.is_none() && !hardware_adapter() {
                crate::note!(
                    "note: no hardware Vulkan adapter (a software one such as lavapipe is slower than the CPU backend; `--backend wgpu --adapter fallback` uses it anyway): using the CPU backend"
                );
                return cpu();
            }
            match open_wgpu(adapter) {
                Ok(b) => Ok(b),
                // An adapter asked for by name is never swapped for the CPU.
                Err(e) if adapter.is_some() => Err(CliError::flag(wgpu_flag(adapter), e)),
                Err(e) => {
                    crate::note!("note: no usable Vulkan adapter ({e}): using the CPU backend");
                    cpu()
                }
            }
        }
    }
}

/// Runs instances of `spec` on `backend` in the spec's precision: each
/// `(index, config, run)` of `todo` is `configs[config]`'s run `run`, and
/// `done(index, result)` is called as each finishes, `progress(steps)` as
/// [`Backend::run`] reports (`acrl sweep`, its `--plan` pilot and `acrl
/// report --confirm` all run their instances through this).
pub fn run_instances(
    backend: &mut dyn Backend,
    spec: &SweepSpec,
    configs: &[SweepConfig],
    todo: &[(u64, usize, u32)],
    done: &mut dyn FnMut(u64, RunResult),
    progress: &mut dyn FnMut(u64),
) -> Result<(), BackendError> {
    fn batch<R: acrl_reference::Real, I>(
        spec: &SweepSpec,
        configs: &[SweepConfig],
        todo: &[(u64, usize, u32)],
        make: fn(u64, RunSpec<R>) -> I,
    ) -> Vec<I> {
        todo.iter()
            .map(|&(index, config, run)| make(index, configs[config].run_spec(spec, run)))
            .collect()
    }
    match spec.precision {
        Precision::F32 => backend.run(
            &batch(spec, configs, todo, |index, spec| Instance { index, spec }),
            &mut |i, r| done(i.index, r),
            progress,
        ),
        Precision::F64 => backend.run_f64(
            &batch(spec, configs, todo, |index, spec| InstanceF64 {
                index,
                spec,
            }),
            &mut |i, r| done(i.index, r),
            progress,
        ),
    }
}
