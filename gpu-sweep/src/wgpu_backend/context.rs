//! Adapter selection and device creation.
//!
//! Only Vulkan is enabled (the kernels' bit-exactness rests on SPIR-V
//! passthrough). `--adapter fallback` asks wgpu for its fallback adapter,
//! which on a machine with Mesa is lavapipe ("llvmpipe (LLVM …)", device type
//! Cpu); the default asks for a high-performance adapter.

use super::spirv::Loading;

/// Which adapter to run on.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum AdapterChoice {
    /// wgpu's choice for `PowerPreference::HighPerformance`.
    #[default]
    Default,
    /// wgpu's fallback (software) adapter: lavapipe.
    Fallback,
    /// The first adapter whose name contains this text (case-insensitive).
    Named(String),
}

impl AdapterChoice {
    /// Parses the `--adapter` spelling: `default`, `fallback`, or `name:TEXT`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "default" => Ok(Self::Default),
            "fallback" => Ok(Self::Fallback),
            _ => match s.strip_prefix("name:") {
                Some(text) if !text.is_empty() => Ok(Self::Named(text.to_string())),
                _ => Err(format!(
                    "unknown adapter `{s}`: expected `default`, `fallback` or `name:TEXT`"
                )),
            },
        }
    }
}

/// The message for "no adapter": what to install.
pub const NO_ADAPTER_HINT: &str = "no Vulkan adapter found: install lavapipe \
     (`apt-get install mesa-vulkan-drivers libvulkan1`) or a GPU driver";

/// A device ready for the kernels.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter says about itself.
    pub info: wgpu::AdapterInfo,
    /// The device's limits (the adapter's, all requested).
    pub limits: wgpu::Limits,
    /// How shader modules are loaded on this device.
    pub loading: Loading,
}

fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::VULKAN;
    wgpu::Instance::new(desc)
}

/// Every Vulkan adapter wgpu can see, in its order.
pub fn adapters() -> Vec<wgpu::Adapter> {
    pollster::block_on(instance().enumerate_adapters(wgpu::Backends::VULKAN))
}

/// The adapter `choice` names, if there is one.
pub fn pick_adapter(choice: &AdapterChoice) -> Option<wgpu::Adapter> {
    let inst = instance();
    match choice {
        AdapterChoice::Default | AdapterChoice::Fallback => {
            let options = wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: *choice == AdapterChoice::Fallback,
                compatible_surface: None,
                ..Default::default()
            };
            pollster::block_on(inst.request_adapter(&options)).ok()
        }
        AdapterChoice::Named(text) => {
            let text = text.to_lowercase();
            pollster::block_on(inst.enumerate_adapters(wgpu::Backends::VULKAN))
                .into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&text))
        }
    }
}

/// Whether `adapter` can load SPIR-V through passthrough.
pub fn has_passthrough(adapter: &wgpu::Adapter) -> bool {
    adapter
        .features()
        .contains(wgpu::Features::PASSTHROUGH_SHADERS)
}

impl GpuContext {
    /// A device on the adapter `choice` names, with passthrough when the
    /// adapter offers it and the adapter's own limits.
    pub fn new(choice: &AdapterChoice) -> Result<Self, String> {
        let adapter = pick_adapter(choice).ok_or_else(|| match choice {
            AdapterChoice::Named(t) => format!("no Vulkan adapter named like `{t}`"),
            _ => NO_ADAPTER_HINT.to_string(),
        })?;
        Self::on(&adapter)
    }

    /// A device on `adapter`.
    ///
    /// `ACRL_WGPU_NO_PASSTHROUGH=1` in the environment loads WGSL through
    /// the driver's own compiler even where passthrough exists: the
    /// [`crate::backend::Guarantee::Measured`] path, on any adapter.
    pub fn on(adapter: &wgpu::Adapter) -> Result<Self, String> {
        let forbid = std::env::var("ACRL_WGPU_NO_PASSTHROUGH").as_deref() == Ok("1");
        let passthrough = has_passthrough(adapter) && !forbid;
        let limits = adapter.limits();
        let mut features = adapter.features() & wgpu::Features::SUBGROUP;
        if passthrough {
            features |= wgpu::Features::PASSTHROUGH_SHADERS;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("acrl wgpu backend"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| format!("requesting a device: {e}"))?;
        Ok(Self {
            device,
            queue,
            info: adapter.get_info(),
            limits,
            loading: if passthrough {
                Loading::Passthrough
            } else {
                Loading::Wgsl
            },
        })
    }

    /// Blocks until the queue's work is done.
    pub fn wait(&self) -> Result<(), String> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| format!("waiting for the device: {e}"))
    }
}
