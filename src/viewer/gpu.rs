//! Finding a wgpu adapter and device, with errors a user can act on.
//!
//! On a machine without a GPU, wgpu still finds Mesa's software rasterisers:
//! llvmpipe through GL (EGL) or lavapipe through Vulkan (`mesa-vulkan-drivers`).

/// Why no device could be opened.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter matched (no GPU and no software rasteriser installed).
    #[error(
        "no graphics adapter found ({0}); install Mesa (llvmpipe/lavapipe) or use a machine with a GPU"
    )]
    NoAdapter(String),
    /// The adapter refused to open a device.
    #[error("could not open the graphics device: {0}")]
    Device(String),
    /// A window surface could not be created.
    #[error("could not create a window surface: {0}")]
    Surface(String),
    /// Reading a rendered frame back failed.
    #[error("could not read the rendered frame back: {0}")]
    Readback(String),
}

/// An open device and its queue.
pub struct Gpu {
    /// The adapter the device came from.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its command queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// Opens a device compatible with `surface` (or any device if `None`),
    /// honouring `WGPU_BACKEND` and friends from the environment.
    pub fn open(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, GpuError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("clipgraph"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu {
            adapter,
            device,
            queue,
        })
    }

    /// Opens a device for offscreen rendering, with no window.
    pub fn headless() -> Result<Gpu, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Gpu::open(&instance, None)
    }

    /// The MSAA sample count to draw with by default: 4, or 1 on a CPU
    /// rasteriser (llvmpipe/lavapipe), where 4× multisampling costs up to 8×
    /// the frame time.
    #[must_use]
    pub fn default_samples(&self) -> u32 {
        if self.adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            1
        } else {
            4
        }
    }

    /// A one-line description of the adapter, e.g. `llvmpipe (LLVM 15) via Gl`.
    #[must_use]
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} via {:?}", info.name, info.backend)
    }
}
