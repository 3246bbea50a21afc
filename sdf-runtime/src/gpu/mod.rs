//! The GPU through wgpu: a headless device and the point sampler.
//!
//! Every wgpu call that can fail runs under an error scope, so failures come back as
//! [`GpuError`] values, never as panics. The adapter is chosen from `WGPU_ADAPTER_NAME` and
//! `WGPU_BACKEND` where set, and named in [`Gpu::adapter`].

mod sampler;

use std::sync::mpsc;

/// Why the GPU could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter: {0} (on Debian without a GPU, install Mesa's software Vulkan: apt-get install mesa-vulkan-drivers)"
    )]
    NoAdapter(String),
    #[error("the GPU device could not be created: {0}")]
    Device(String),
    #[error("the GPU rejected the kernel: {0}")]
    Kernel(String),
    #[error("GPU failure: {0}")]
    Runtime(String),
    #[error(transparent)]
    Codegen(#[from] sdf_codegen::CodegenError),
}

/// A headless wgpu device.
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
}

impl Gpu {
    /// Opens the adapter chosen by the environment, or the default one.
    pub fn new() -> Result<Gpu, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            &instance, None,
        ))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("sdf"),
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu {
            device,
            queue,
            adapter: format!("{} ({:?})", info.name, info.backend),
        })
    }

    /// The adapter's name and backend, to report with every result.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Runs `work` under validation and out-of-memory error scopes.
    fn checked<T>(
        &self,
        what: fn(String) -> GpuError,
        work: impl FnOnce() -> T,
    ) -> Result<T, GpuError> {
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = work();
        let invalid = pollster::block_on(validation.pop());
        let oom = pollster::block_on(memory.pop());
        match invalid.or(oom) {
            Some(e) => Err(what(e.to_string())),
            None => Ok(value),
        }
    }

    /// Copies a buffer back to the CPU (the buffer must allow `COPY_SRC`).
    fn read(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let staging = self.checked(GpuError::Runtime, || {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = sender.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| GpuError::Runtime(e.to_string()))?
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        let bytes = staging
            .get_mapped_range(..)
            .map_err(|e| GpuError::Runtime(e.to_string()))?
            .to_vec();
        staging.unmap();
        Ok(bytes)
    }
}
