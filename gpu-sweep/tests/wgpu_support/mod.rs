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
