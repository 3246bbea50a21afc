//! The GPU through wgpu: a headless device, the renderer, the tracer and the point sampler.
//!
//! Every wgpu call that can fail runs under an error scope, so failures come back as
//! [`GpuError`] values, never as panics; a lost device is recorded by its callback and
//! reported by the next call. The adapter is chosen by [`AdapterChoice`] (by default from
//! `WGPU_ADAPTER_NAME` and `WGPU_BACKEND`), and named in [`Gpu::adapter`].

mod render;
mod sampler;

use std::sync::{Arc, Mutex, mpsc};

pub use render::{GpuRender, Renderer, TILE, Timing, TimingSource};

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
    #[error("the GPU device was lost: {0}")]
    DeviceLost(String),
    #[error("bad input: {0}")]
    View(#[from] sdf_march::ViewError),
    /// A renderer compiled for one lighting and method was asked for another.
    #[error(
        "this renderer was compiled for {:?} and the {} method, the view asks for {:?} and {}",
        compiled.0, compiled.1.name(), asked.0, asked.1.name()
    )]
    CompiledFor {
        compiled: (sdf_march::Lighting, sdf_march::Method),
        asked: (sdf_march::Lighting, sdf_march::Method),
    },
    #[error(transparent)]
    Codegen(#[from] sdf_codegen::CodegenError),
}

/// Which adapter to open. Unset fields fall back to `WGPU_ADAPTER_NAME` and `WGPU_BACKEND`,
/// then to wgpu's default adapter.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AdapterChoice {
    /// A case-insensitive part of the adapter's name (e.g. `llvmpipe`, `h100`).
    pub name: Option<String>,
    /// Comma-separated backends (`vulkan`, `metal`, `dx12`, `gl`).
    pub backend: Option<String>,
}

/// A headless wgpu device.
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    timestamps: bool,
    lost: Arc<Mutex<Option<String>>>,
}

impl Gpu {
    /// Opens the adapter chosen by the environment, or the default one.
    pub fn new() -> Result<Gpu, GpuError> {
        Gpu::open(&AdapterChoice::default())
    }

    /// Opens the adapter `choice` names.
    pub fn open(choice: &AdapterChoice) -> Result<Gpu, GpuError> {
        let env = |key: &str| std::env::var(key).ok().filter(|v| !v.is_empty());
        let name = choice.name.clone().or_else(|| env("WGPU_ADAPTER_NAME"));
        let backends = match choice.backend.clone().or_else(|| env("WGPU_BACKEND")) {
            Some(list) => {
                let backends = wgpu::Backends::from_comma_list(&list);
                if backends.is_empty() {
                    return Err(GpuError::NoAdapter(format!(
                        "`{list}` names no backend (vulkan, metal, dx12, gl)"
                    )));
                }
                backends
            }
            None => wgpu::Backends::all(),
        };
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        descriptor.backends = backends;
        let instance = wgpu::Instance::new(descriptor);
        let adapter = match &name {
            Some(name) => {
                let wanted = name.to_lowercase();
                let adapters = pollster::block_on(instance.enumerate_adapters(backends));
                let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
                    .ok_or_else(|| {
                        GpuError::NoAdapter(format!(
                            "no adapter is named like `{name}` (there are: {})",
                            if names.is_empty() {
                                "none".into()
                            } else {
                                names.join(", ")
                            }
                        ))
                    })?
            }
            None => pollster::block_on(instance.request_adapter(&Default::default()))
                .map_err(|e| GpuError::NoAdapter(e.to_string()))?,
        };
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("sdf"),
            required_features: if timestamps {
                wgpu::Features::TIMESTAMP_QUERY
            } else {
                wgpu::Features::empty()
            },
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let lost = Arc::new(Mutex::new(None));
        let record = Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut lost) = record.lock() {
                *lost = Some(format!("{reason:?}: {message}"));
            }
        });
        Ok(Gpu {
            device,
            queue,
            adapter: format!("{} ({:?})", info.name, info.backend),
            timestamps,
            lost,
        })
    }

    /// The adapter's name and backend, to report with every result.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Whether GPU times come from timestamp queries (otherwise from the wall clock).
    pub fn has_timestamps(&self) -> bool {
        self.timestamps
    }

    fn alive(&self) -> Result<(), GpuError> {
        match self.lost.lock().ok().and_then(|l| l.clone()) {
            Some(why) => Err(GpuError::DeviceLost(why)),
            None => Ok(()),
        }
    }

    /// Runs `work` under validation and out-of-memory error scopes.
    fn checked<T>(
        &self,
        what: fn(String) -> GpuError,
        work: impl FnOnce() -> T,
    ) -> Result<T, GpuError> {
        self.alive()?;
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = work();
        let invalid = pollster::block_on(validation.pop());
        let oom = pollster::block_on(memory.pop());
        match invalid.or(oom) {
            Some(e) => Err(what(e.to_string())),
            None => self.alive().map(|()| value),
        }
    }

    /// Waits for the queue to finish.
    fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        self.alive()
    }

    /// A buffer of `size` bytes, created under the error scopes.
    fn buffer(
        &self,
        label: &str,
        size: u64,
        usage: wgpu::BufferUsages,
    ) -> Result<wgpu::Buffer, GpuError> {
        self.checked(GpuError::Runtime, || {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        })
    }

    /// One compute pass of `pipeline` with its bind groups, submitted.
    fn dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        groups: &[(u32, wgpu::BindGroup)],
        workgroups: [u32; 2],
    ) -> Result<(), GpuError> {
        self.checked(GpuError::Runtime, || {
            let mut encoder = self.device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(pipeline);
                for (index, group) in groups {
                    pass.set_bind_group(*index, group, &[]);
                }
                pass.dispatch_workgroups(workgroups[0], workgroups[1], 1);
            }
            self.queue.submit([encoder.finish()]);
        })
    }

    /// Copies a buffer back to the CPU (the buffer must allow `COPY_SRC`).
    fn read(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let staging = self.buffer(
            "readback",
            size,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        )?;
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = sender.send(r);
        });
        self.wait()?;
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
