//! The GPU through wgpu: a headless device, the renderer, the tracer and the point sampler.
//!
//! Every wgpu call that can fail runs under an error scope, so failures come back as
//! [`GpuError`] values, never as panics; a lost device is recorded by its callback and
//! reported by the next call. The adapter is chosen by [`AdapterChoice`] (by default from
//! `WGPU_ADAPTER_NAME` and `WGPU_BACKEND`), and named in [`Gpu::adapter`].

mod frame;
mod pipelines;
mod renderer;
mod sampler;
mod scene;
mod trace;

use std::borrow::Cow;
use std::sync::{Arc, Mutex, mpsc};

use sdf_codegen::UniformLayout;
use sdf_dsl::Program;
use wgpu::util::DeviceExt;

/// The fewest members of a union that a CPU adapter's kernels prune, and of a smooth union
/// whose walk restarts: about where pruning's frame time meets the unpruned kernel's on
/// lavapipe ([`Gpu::kernel_program`]).
pub const CPU_ADAPTER_PRUNE_FROM: PruneFrom = PruneFrom {
    union: 4096,
    smooth_union: 512,
};
/// The fewest members of a group that a GPU's kernels prune: where the frames cross on an
/// H100 (1920 x 1080, the default method, warm picture-pass timestamps, pruned against
/// unpruned, docs/BENCHMARKS.md). With the walk of 2026-12-21 (`f4ca202`), grids
/// (`scripts/grid N`) of 100, 128, 160, 200 and 300 took 1.57, 1.99, 2.10, 2.25 and 2.53 ms
/// pruned against 1.01, 1.44, 2.05, 2.85 and 5.11 ms unpruned; molecules (`scripts/molecule
/// N 3`) of 30, 100, 300 and 600 atoms (the walk before) 3.29, 10.5, 14.6 and 20.7 ms
/// against 0.23, 1.17, 10.9 and 35.6 ms (and 0.7 s against 14.7 s to create the pipeline).
pub const GPU_PRUNE_FROM: PruneFrom = PruneFrom {
    union: 192,
    smooth_union: 512,
};

/// Why a driver cuts a kernel's loops, for the warnings that name it (`Render::loops_cut`).
pub const LOOP_LIMIT: &str =
    "llvmpipe stops every loop of 8 invocations after 65,535 iterations in all";

/// The fewest members of a group, by how it combines them, that a device's kernels prune.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PruneFrom {
    /// Unions, and smooth unions whose walk cannot restart (a member not exact): these walk
    /// by the skipping rule alone. (On lavapipe, long walks reach llvmpipe's limit of 65,535
    /// loop iterations a SIMD vector of 8 invocations, after which it ends every loop: pruned,
    /// a smooth union of 1,000 ellipsoids at 160 x 120 has 312 pixels cut so, which the
    /// kernel's records and `sdf check` name (`Render::loops_cut`). Another reason to leave
    /// them unpruned there.)
    pub union: usize,
    /// Smooth unions whose walk restarts (the shell walk: every member exact).
    pub smooth_union: usize,
}

impl PruneFrom {
    /// The same threshold for every kind of group.
    pub fn all(members: usize) -> PruneFrom {
        PruneFrom {
            union: members,
            smooth_union: members,
        }
    }

    /// Whether a kernel prunes `group`.
    pub fn prunes(&self, group: &sdf_dsl::program::group::Group) -> bool {
        let from = match group.restarts() {
            Some(_) => self.smooth_union,
            None => self.union,
        };
        group.members.len() >= from
    }
}

pub use renderer::{
    Drawn, FrameCosts, FrameTimes, GpuPicture, GpuRender, Output, Renderer, Timing, TimingSource,
};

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
    wgpu_adapter: wgpu::Adapter,
    timestamps: bool,
    /// The fewest members of a group its kernels prune ([`Gpu::kernel_program`]).
    prune_from: PruneFrom,
    /// Whether its kernels watch for loops the driver cut (a CPU adapter: llvmpipe's limit).
    probe_loops: bool,
    /// The largest storage binding (and buffer) the device allows.
    binding_limit: u64,
    lost: Arc<Mutex<Option<String>>>,
    /// The first error of a call outside the error scopes (the caller's own use of
    /// [`Gpu::device`], e.g. a window's passes), reported by the next call.
    uncaptured: Arc<Mutex<Option<String>>>,
    /// The latest raymarch pipelines, by their kernel's text.
    pipelines: Mutex<pipelines::Pipelines>,
}

impl Gpu {
    /// Opens the adapter chosen by the environment, or the default one.
    pub fn new() -> Result<Gpu, GpuError> {
        Gpu::open(&AdapterChoice::default())
    }

    /// Opens the adapter `choice` names.
    pub fn open(choice: &AdapterChoice) -> Result<Gpu, GpuError> {
        let (instance, backends, name) = instance(choice)?;
        let adapter = pick_adapter(&instance, backends, name.as_deref(), None)?;
        Gpu::from_adapter(adapter)
    }

    /// Opens the adapter `choice` names, one that can present to `window`, and the window's
    /// surface (for a window that draws with this device: `sdf view`).
    pub fn open_for_window<'w>(
        choice: &AdapterChoice,
        window: impl Into<wgpu::SurfaceTarget<'w>>,
    ) -> Result<(Gpu, wgpu::Surface<'w>), GpuError> {
        let (instance, backends, name) = instance(choice)?;
        let surface = instance
            .create_surface(window)
            .map_err(|e| GpuError::NoAdapter(format!("the window has no GPU surface: {e}")))?;
        let adapter = pick_adapter(&instance, backends, name.as_deref(), Some(&surface))?;
        Ok((Gpu::from_adapter(adapter)?, surface))
    }

    fn from_adapter(adapter: wgpu::Adapter) -> Result<Gpu, GpuError> {
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        // The adapter's own buffer limits, so that a 4K picture or record fits one binding
        // where the card allows it (the defaults stop at 128 MiB).
        let limits = adapter.limits();
        let required_limits = wgpu::Limits {
            max_buffer_size: limits.max_buffer_size,
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            ..wgpu::Limits::default()
        };
        let binding_limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("sdf"),
            required_features: if timestamps {
                wgpu::Features::TIMESTAMP_QUERY
            } else {
                wgpu::Features::empty()
            },
            required_limits,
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
        // wgpu panics on an error outside every error scope unless a handler takes it.
        let uncaptured = Arc::new(Mutex::new(None));
        let record = Arc::clone(&uncaptured);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut first) = record.lock() {
                first.get_or_insert_with(|| e.to_string());
            }
        }));
        Ok(Gpu {
            device,
            queue,
            adapter: format!("{} ({:?})", info.name, info.backend),
            wgpu_adapter: adapter,
            timestamps,
            prune_from: match info.device_type {
                wgpu::DeviceType::Cpu => CPU_ADAPTER_PRUNE_FROM,
                _ => GPU_PRUNE_FROM,
            },
            probe_loops: info.device_type == wgpu::DeviceType::Cpu,
            binding_limit,
            lost,
            uncaptured,
            pipelines: Default::default(),
        })
    }

    /// `program` as this GPU's kernels evaluate it: without groups where `prune` is off, and
    /// otherwise with the groups large enough to gain from pruning here. A kernel walks a
    /// group's tree and reads its members from a table, which costs far more per member
    /// than the unpruned kernel's straight-line code on a CPU adapter: measured on lavapipe
    /// (two cores, 160 x 120), grids of 100, 1,000 and 10,000 primitives took 281, 568 and
    /// 767 ms a frame pruned against 18, 122 and 1,038 ms unpruned (the unpruned pipelines
    /// took 0.2, 2.1 and 56 s to create, the pruned ones 0.1 to 0.2 s); a smooth union's
    /// shell walk skips more, and molecules (`scripts/molecule N 3`) of 300, 600 and 1,000
    /// atoms took 408–517, 667–743 and 567–582 ms pruned against 260–276, 960–1,242 and
    /// 2,236–2,312 ms unpruned.
    pub fn kernel_program<'p>(&self, program: &'p Program, prune: bool) -> Cow<'p, Program> {
        let groups = program.groups();
        match prune {
            _ if groups.is_empty() => Cow::Borrowed(program),
            false => Cow::Owned(program.without_groups()),
            true if groups.iter().all(|g| self.prune_from.prunes(g)) => Cow::Borrowed(program),
            true => Cow::Owned(program.with_groups_where(|g| self.prune_from.prunes(g))),
        }
    }

    /// Prunes groups from `prune_from` members on, instead of the adapter's default
    /// ([`GPU_PRUNE_FROM`] or [`CPU_ADAPTER_PRUNE_FROM`]): for comparisons, since pruned and
    /// unpruned pictures are the same.
    pub fn set_prune_from(&mut self, prune_from: PruneFrom) {
        self.prune_from = prune_from;
    }

    /// The wgpu device, to draw around the renderer's frames (a window's own passes).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The device's queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The wgpu adapter the device was opened on (to configure a surface for it).
    pub fn wgpu_adapter(&self) -> &wgpu::Adapter {
        &self.wgpu_adapter
    }

    /// The adapter's name and backend, to report with every result.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Whether GPU times come from timestamp queries (otherwise from the wall clock).
    pub fn has_timestamps(&self) -> bool {
        self.timestamps
    }

    /// An error if the device was lost, or if a call outside the error scopes failed.
    pub fn alive(&self) -> Result<(), GpuError> {
        if let Some(why) = self.lost.lock().ok().and_then(|l| l.clone()) {
            return Err(GpuError::DeviceLost(why));
        }
        match self.uncaptured.lock().ok().and_then(|mut u| u.take()) {
            Some(why) => Err(GpuError::Runtime(why)),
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
        self.poll_until(None)
    }

    /// Waits for `submission` to finish (a frame that [`Renderer::draw`] submitted).
    pub fn wait_for(&self, submission: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        self.poll_until(Some(submission))
    }

    fn poll_until(&self, submission: Option<wgpu::SubmissionIndex>) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: submission,
                timeout: None,
            })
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

    /// The largest storage binding (and buffer) this device allows, in bytes.
    fn binding_limit(&self) -> u64 {
        self.binding_limit
    }

    fn timing_source(&self) -> TimingSource {
        if self.timestamps {
            TimingSource::Timestamps
        } else {
            TimingSource::WallClock
        }
    }

    /// A compute pipeline, entry point `main`, from a module that naga validated or from WGSL
    /// that wgpu parses; with the bind group layouts `layouts` (`None`: derived from the
    /// shader).
    fn pipeline(
        &self,
        label: &str,
        source: wgpu::ShaderSource<'_>,
        layouts: Option<&[Option<&wgpu::BindGroupLayout>]>,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let mut made = self.pipelines_of(label, source, layouts, &["main"])?;
        Ok(made.remove(0))
    }

    /// [`Gpu::pipeline`] for each of the module's `entry_points`, in their order.
    fn pipelines_of(
        &self,
        label: &str,
        source: wgpu::ShaderSource<'_>,
        layouts: Option<&[Option<&wgpu::BindGroupLayout>]>,
        entry_points: &[&str],
    ) -> Result<Vec<wgpu::ComputePipeline>, GpuError> {
        self.checked(GpuError::Kernel, || {
            let checks = match &source {
                wgpu::ShaderSource::Naga(_) => generated_checks(),
                _ => wgpu::ShaderRuntimeChecks::checked(),
            };
            // SAFETY: `generated_checks` drops only the loop bounding, for modules this crate
            // generated and naga validated, whose every loop ends (`generated_checks` says
            // why); text from elsewhere keeps every check.
            let module = unsafe {
                self.device.create_shader_module_trusted(
                    wgpu::ShaderModuleDescriptor {
                        label: Some(label),
                        source,
                    },
                    checks,
                )
            };
            let layout = layouts.map(|layouts| {
                self.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some(label),
                        bind_group_layouts: layouts,
                        immediate_size: 0,
                    })
            });
            entry_points
                .iter()
                .map(|&entry_point| {
                    self.device
                        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                            label: Some(label),
                            layout: layout.as_ref(),
                            module: &module,
                            entry_point: Some(entry_point),
                            compilation_options: Default::default(),
                            cache: None,
                        })
                })
                .collect()
        })
    }

    /// Group 0 of the compute and picture stages: the frame uniform at binding 0, and three
    /// storage buffers (the output, the tile starts, the depth range) that a kernel may leave
    /// unused.
    fn frame_layout(&self) -> Result<wgpu::BindGroupLayout, GpuError> {
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        };
        let storage = wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        self.checked(GpuError::Runtime, || {
            self.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("frame"),
                    entries: &[
                        entry(0, UNIFORM),
                        entry(1, storage),
                        entry(2, storage),
                        entry(3, storage),
                    ],
                })
        })
    }

    fn uniform(&self, label: &str, bytes: &[u8]) -> Result<wgpu::Buffer, GpuError> {
        self.checked(GpuError::Runtime, || {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: bytes,
                    usage: wgpu::BufferUsages::UNIFORM,
                })
        })
    }

    /// The scene's group of `kernel` for a pipeline whose layout came from its shader.
    fn scene_group_of(
        &self,
        pipeline: &wgpu::ComputePipeline,
        scene: &sdf_codegen::SceneWgsl,
        values: &[f32],
    ) -> Result<Option<scene::SceneGroup>, GpuError> {
        let bindings = scene::SceneBindings {
            uniforms: scene.uniforms.as_ref(),
            table: scene.table.as_ref(),
        };
        let Some(group) = bindings.group() else {
            return Ok(None);
        };
        let layout = pipeline.get_bind_group_layout(group);
        self.scene_group(&layout, bindings, values)
    }

    /// Bind group 0 with `entries` at bindings 0, 1, ..., and the parameter group if any,
    /// for a pipeline whose layout came from its shader.
    fn bind_groups(
        &self,
        pipeline: &wgpu::ComputePipeline,
        entries: &[wgpu::BindingResource<'_>],
        scene: Option<&scene::SceneGroup>,
    ) -> Result<Vec<(u32, wgpu::BindGroup)>, GpuError> {
        self.checked(GpuError::Runtime, || {
            let entries: Vec<_> = entries
                .iter()
                .enumerate()
                .map(|(i, resource)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: resource.clone(),
                })
                .collect();
            let mut groups = vec![(
                0,
                self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: None,
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &entries,
                }),
            )];
            if let Some(scene) = scene {
                groups.push((scene.group, scene.bind.clone()));
            }
            groups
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
        self.map(&staging, size)
    }

    /// The first `size` bytes of `buffer` (which must allow `COPY_SRC`) read back through one
    /// readback buffer of at most `piece` bytes (a multiple of 4), handed to `each` a piece
    /// at a time in order.
    fn read_in_pieces(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
        piece: u64,
        mut each: impl FnMut(&[u8]),
    ) -> Result<(), GpuError> {
        let staging = self.buffer(
            "readback",
            piece.min(size),
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        )?;
        let mut offset = 0;
        while offset < size {
            let len = piece.min(size - offset);
            let mut encoder = self.device.create_command_encoder(&Default::default());
            encoder.copy_buffer_to_buffer(buffer, offset, &staging, 0, len);
            self.queue.submit([encoder.finish()]);
            Mapping::start(staging.clone())
                .finish_with(self, |bytes| each(&bytes[..len as usize]))?;
            offset += len;
        }
        Ok(())
    }

    /// The first `size` bytes of a `MAP_READ` buffer, once the queue has written them.
    fn map(&self, staging: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let mut bytes = Mapping::start(staging.clone()).finish(self)?;
        bytes.truncate(size as usize);
        Ok(bytes)
    }

    /// Timestamp queries for `pairs` passes, where the adapter has them.
    fn timer(&self, pairs: usize) -> Result<Option<Timer>, GpuError> {
        if !self.timestamps {
            return Ok(None);
        }
        let count = 2 * pairs as u32;
        let queries = self.checked(GpuError::Runtime, || {
            self.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame times"),
                ty: wgpu::QueryType::Timestamp,
                count,
            })
        })?;
        let size = 8 * count as u64;
        Ok(Some(Timer {
            queries,
            count,
            resolved: self.buffer(
                "timestamps",
                size,
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            )?,
            readback: self.buffer(
                "timestamps readback",
                size,
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            )?,
        }))
    }

    /// Milliseconds between each pair of resolved timestamps.
    fn pair_ms(&self, bytes: &[u8]) -> Vec<f64> {
        let period = self.queue.get_timestamp_period() as f64;
        bytes
            .chunks_exact(16)
            .map(|pair| {
                let begin = u64::from_le_bytes(pair[..8].try_into().expect("8 bytes"));
                let end = u64::from_le_bytes(pair[8..].try_into().expect("8 bytes"));
                end.saturating_sub(begin) as f64 * period * 1e-6
            })
            .collect()
    }
}

const UNIFORM: wgpu::BindingType = wgpu::BindingType::Buffer {
    ty: wgpu::BufferBindingType::Uniform,
    has_dynamic_offset: false,
    min_binding_size: None,
};

/// Timestamp queries with the buffers that bring them back.
#[derive(Clone)]
struct Timer {
    queries: wgpu::QuerySet,
    count: u32,
    resolved: wgpu::Buffer,
    readback: wgpu::Buffer,
}

impl Timer {
    /// The passes timed: a pair of queries each.
    fn pairs(&self) -> usize {
        self.count as usize / 2
    }

    /// Resolves the queries into the readback buffer, at the end of `encoder`.
    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..self.count, &self.resolved, 0);
        encoder.copy_buffer_to_buffer(&self.resolved, 0, &self.readback, 0, self.readback.size());
    }

    /// Each pass's milliseconds, once the passes are submitted.
    fn read(&self, gpu: &Gpu) -> Result<Vec<f64>, GpuError> {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.resolve(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        let bytes = gpu.map(&self.readback, self.readback.size())?;
        Ok(gpu.pair_ms(&bytes))
    }
}

/// A `MAP_READ` buffer being mapped: its bytes come with [`Mapping::finish`].
struct Mapping {
    buffer: wgpu::Buffer,
    done: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

impl Mapping {
    /// Asks for the buffer's bytes once the work submitted so far has written them.
    fn start(buffer: wgpu::Buffer) -> Mapping {
        let (sender, done) = mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = sender.send(r);
        });
        Mapping { buffer, done }
    }

    /// The bytes if the mapping is done (without waiting for the queue), else the mapping
    /// back.
    fn try_finish(self, gpu: &Gpu) -> Result<Result<Vec<u8>, Mapping>, GpuError> {
        gpu.device
            .poll(wgpu::PollType::Poll)
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        match self.done.try_recv() {
            Ok(result) => {
                result.map_err(|e| GpuError::Runtime(e.to_string()))?;
                let bytes = self
                    .buffer
                    .get_mapped_range(..)
                    .map_err(|e| GpuError::Runtime(e.to_string()))?
                    .to_vec();
                self.buffer.unmap();
                Ok(Ok(bytes))
            }
            Err(mpsc::TryRecvError::Empty) => Ok(Err(self)),
            Err(mpsc::TryRecvError::Disconnected) => {
                Err(GpuError::Runtime("the buffer mapping was dropped".into()))
            }
        }
    }

    /// Waits for the bytes, copies them out and unmaps the buffer.
    fn finish(self, gpu: &Gpu) -> Result<Vec<u8>, GpuError> {
        self.finish_with(gpu, <[u8]>::to_vec)
    }

    /// Waits for the bytes, hands them to `read` and unmaps the buffer.
    fn finish_with<T>(self, gpu: &Gpu, read: impl FnOnce(&[u8]) -> T) -> Result<T, GpuError> {
        loop {
            match self.done.try_recv() {
                Ok(result) => {
                    result.map_err(|e| GpuError::Runtime(e.to_string()))?;
                    break;
                }
                Err(mpsc::TryRecvError::Empty) => gpu.wait()?,
                Err(mpsc::TryRecvError::Disconnected) => {
                    return Err(GpuError::Runtime("the buffer mapping was dropped".into()));
                }
            }
        }
        let value = read(
            &self
                .buffer
                .get_mapped_range(..)
                .map_err(|e| GpuError::Runtime(e.to_string()))?,
        );
        self.buffer.unmap();
        Ok(value)
    }
}

/// The wgpu instance of the backends `choice` names, with the adapter name it asks for.
fn instance(
    choice: &AdapterChoice,
) -> Result<(wgpu::Instance, wgpu::Backends, Option<String>), GpuError> {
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
    Ok((wgpu::Instance::new(descriptor), backends, name))
}

/// The adapter named like `name` (any part of its name, in any case), else wgpu's default;
/// one that can present to `surface` if given.
fn pick_adapter(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
    name: Option<&str>,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, GpuError> {
    let Some(name) = name else {
        let options = wgpu::RequestAdapterOptions {
            compatible_surface: surface,
            ..Default::default()
        };
        return pollster::block_on(instance.request_adapter(&options))
            .map_err(|e| GpuError::NoAdapter(e.to_string()));
    };
    let wanted = name.to_lowercase();
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
    adapters
        .into_iter()
        .find(|a| {
            a.get_info().name.to_lowercase().contains(&wanted)
                && surface.is_none_or(|s| a.is_surface_supported(s))
        })
        .ok_or_else(|| {
            GpuError::NoAdapter(format!(
                "no adapter is named like `{name}`{} (there are: {})",
                if surface.is_some() {
                    " that can draw to the window"
                } else {
                    ""
                },
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                }
            ))
        })
}

/// The bytes of the scene's parameter uniform: `values` in `Program::params` order, defaults
/// for the rest.
fn param_bytes(u: &UniformLayout, values: &[f32]) -> Vec<u8> {
    let mut bytes = vec![0u8; u.size as usize];
    for f in &u.fields {
        let value = values.get(f.index as usize).copied().unwrap_or(f.default);
        bytes[f.offset as usize..f.offset as usize + 4].copy_from_slice(&value.to_le_bytes());
    }
    bytes
}

/// naga's run-time checks for a kernel this crate generated (a naga module, validated): its
/// bounds checks, but not the counter that naga adds to every loop so that a driver may not
/// assume an endless loop away. Every loop of the generated kernels ends by construction: it
/// runs to the step budget, to a fixed count, or over a walk's stack of a finite tree's
/// nodes, each pushed once. On an H100 the counters cost 2% (the 100-grid) to 18% (the
/// chapter's sphere with its loop) of a frame, 12% of the 10,000 grid's; the bounds checks
/// about 1% on an H200 (docs/BENCHMARKS.md).
fn generated_checks() -> wgpu::ShaderRuntimeChecks {
    let mut checks = wgpu::ShaderRuntimeChecks::checked();
    checks.force_loop_bounding = false;
    checks
}

/// A kernel's validated module as wgpu's shader source: wgpu validates it again, but does
/// not parse the text again.
fn naga_source(module: wgpu::naga::Module) -> wgpu::ShaderSource<'static> {
    wgpu::ShaderSource::Naga(Cow::Owned(module))
}
