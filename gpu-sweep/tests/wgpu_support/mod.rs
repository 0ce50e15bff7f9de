// Shared by the wgpu_* tests (`mod wgpu_support;`): the fallback device,
// or a failure that says what to install, or a skip under ACRL_ALLOW_NO_GPU=1.

#![allow(dead_code)]

use acrl_gpu_sweep::wgpu_backend::{AdapterChoice, GpuContext};

/// The fallback adapter's device (lavapipe). Panics with the install hint
/// when there is none, unless `ACRL_ALLOW_NO_GPU=1` (then `None`).
pub fn fallback_device() -> Option<GpuContext> {
    match GpuContext::new(&AdapterChoice::Fallback) {
        Ok(ctx) => Some(ctx),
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
