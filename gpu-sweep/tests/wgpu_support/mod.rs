// Shared by the wgpu_* tests (`mod wgpu_support;`): the test adapter's
// device, or a failure that says what to install, or a skip under
// ACRL_ALLOW_NO_GPU=1.

#![allow(dead_code)]

use acrl_gpu_sweep::wgpu_backend::{AdapterChoice, GpuContext};

/// The environment variable that picks the tests' adapter.
pub const TEST_ADAPTER_VAR: &str = "ACRL_TEST_ADAPTER";

/// The tests' adapter as `--adapter` spells it: `ACRL_TEST_ADAPTER`
/// (`fallback`, `default` or `name:TEXT`), else `fallback` (lavapipe).
/// Returns the spelling and whether it was set. Panics, naming the
/// variable, on a value `--adapter` would refuse.
pub fn test_adapter() -> (String, bool) {
    match std::env::var(TEST_ADAPTER_VAR) {
        Ok(v) => {
            if let Err(e) = AdapterChoice::parse(&v) {
                panic!("{TEST_ADAPTER_VAR}={v:?}: {e}");
            }
            (v, true)
        }
        Err(std::env::VarError::NotPresent) => ("fallback".to_string(), false),
        Err(e) => panic!("{TEST_ADAPTER_VAR}: {e}"),
    }
}

/// The device of the tests' adapter ([`test_adapter`]; lavapipe unless
/// `ACRL_TEST_ADAPTER` names another). Panics with the install hint when
/// there is none, unless `ACRL_ALLOW_NO_GPU=1` and the variable is unset
/// (then `None`): an adapter asked for by name is never skipped.
pub fn test_device() -> Option<GpuContext> {
    let (spelling, named) = test_adapter();
    let choice = AdapterChoice::parse(&spelling).expect("checked by test_adapter");
    match GpuContext::new(&choice) {
        Ok(ctx) => {
            if named {
                println!("{TEST_ADAPTER_VAR}={spelling}: {}", ctx.info.name);
            }
            Some(ctx)
        }
        Err(e) if named => panic!("{TEST_ADAPTER_VAR}={spelling}: {e}"),
        Err(e) => {
            if std::env::var("ACRL_ALLOW_NO_GPU").as_deref() == Ok("1") {
                println!("SKIPPED: no fallback Vulkan adapter ({e}); ACRL_ALLOW_NO_GPU=1");
                None
            } else {
                panic!(
                    "no fallback Vulkan adapter: {e}. Install lavapipe: \
                     `apt-get install -y mesa-vulkan-drivers libvulkan1` \
                     (or set ACRL_ALLOW_NO_GPU=1 to skip the wgpu tests)"
                );
            }
        }
    }
}

/// Runs `batch` (instance indices 0..n) on `backend`; returns every result,
/// at its index, and the wall time the backend took.
pub fn run_indexed(
    backend: &mut acrl_gpu_sweep::wgpu_backend::WgpuBackend,
    batch: &[acrl_gpu_sweep::backend::Instance],
) -> (
    Vec<acrl_gpu_sweep::experiment::RunResult>,
    std::time::Duration,
) {
    use acrl_gpu_sweep::backend::Backend;
    let mut gpu = vec![None; batch.len()];
    let start = std::time::Instant::now();
    backend
        .run(
            batch,
            &mut |inst, r| gpu[inst.index as usize] = Some(r),
            &mut |_| {},
        )
        .expect("wgpu run");
    let elapsed = start.elapsed();
    let results = gpu
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.unwrap_or_else(|| panic!("instance {i} was not reported")))
        .collect();
    (results, elapsed)
}
