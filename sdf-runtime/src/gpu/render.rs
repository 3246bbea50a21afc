//! Rendering and tracing with the raymarch kernel.
//!
//! An image is cut into tiles of at most [`TILE`] x [`TILE`] pixels, one dispatch each (32 x 32
//! workgroups, far below the 65,535 per dimension, and short enough for any driver's
//! watchdog). Tiles are grouped into batches whose output stays under [`BATCH_BYTES`], well
//! inside wgpu's default 128 MiB storage binding; each batch is one submission, read back
//! before the next.

use std::borrow::Cow;
use std::time::Instant;

use sdf_codegen::UniformLayout;
use sdf_codegen::kernel::{
    self, FRAME_SIZE, Frame, KernelOptions, PIXEL_SIZE, TRACE_HEADER_SIZE, Tile, TraceRay,
    TraceSample, WORKGROUP,
};
use sdf_dsl::Program;
use sdf_march::constants::REFINE_STEPS;
use sdf_march::{Lighting, Marching, Method, Pixel, Render, Trace, View};
use wgpu::util::DeviceExt;

use super::{Gpu, GpuError};

/// The side of a tile, in pixels.
pub const TILE: u32 = 256;
/// The most output bytes one submission writes.
const BATCH_BYTES: u64 = 48 << 20;

/// Where a GPU time comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    /// Timestamp queries around each dispatch: the kernel's own time.
    Timestamps,
    /// The wall clock around submit and wait (the adapter has no timestamp queries), which
    /// includes the submission and the copy for readback.
    WallClock,
}

impl TimingSource {
    pub fn name(self) -> &'static str {
        match self {
            TimingSource::Timestamps => "timestamps",
            TimingSource::WallClock => "wall clock",
        }
    }
}

/// How long a frame took on the GPU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    pub ms: f64,
    pub source: TimingSource,
}

/// A GPU render, with the adapter that made it and its time.
#[derive(Clone, Debug)]
pub struct GpuRender {
    pub render: Render<f32>,
    pub adapter: String,
    pub timing: Timing,
}

/// A compiled raymarch kernel, ready to render any view with its lighting and method.
pub struct Renderer<'g> {
    gpu: &'g Gpu,
    pipeline: wgpu::ComputePipeline,
    uniforms: Option<UniformLayout>,
    /// What the kernel was compiled for, and the scene (for the method's step scale); none
    /// for WGSL from elsewhere, which gets the chapter's plain settings.
    compiled: Option<(Lighting, Method, Program)>,
}

impl Gpu {
    /// Renders `view` of `program` on this GPU.
    pub fn render(&self, program: &Program, view: &View) -> Result<GpuRender, GpuError> {
        view.validate_for(program)?;
        self.renderer(program, &view.lighting, view.settings.method)?
            .render(view)
    }

    /// Compiles the kernel of `program` with `lighting` and `method`, to render many views.
    pub fn renderer(
        &self,
        program: &Program,
        lighting: &Lighting,
        method: Method,
    ) -> Result<Renderer<'_>, GpuError> {
        let kernel = kernel::emit_kernel(
            program,
            &KernelOptions {
                lighting: *lighting,
                method,
                stage: kernel::Stage::Compute,
            },
        )?;
        Ok(Renderer {
            gpu: self,
            pipeline: self.pipeline("raymarch", naga_source(kernel.module))?,
            uniforms: kernel.scene.uniforms,
            compiled: None,
        }
        .compiled_for(program, lighting, method))
    }

    /// A renderer from any WGSL with the generated kernel's interface (entry point `main`,
    /// `Frame` at group 0 binding 0, `Pixel` records at binding 1, parameters as `uniforms`
    /// say): for hand-written baselines, and for tests that inject a faulty kernel.
    pub fn renderer_from_wgsl(
        &self,
        source: &str,
        uniforms: Option<UniformLayout>,
    ) -> Result<Renderer<'_>, GpuError> {
        Ok(Renderer {
            gpu: self,
            pipeline: self.pipeline("raymarch", wgpu::ShaderSource::Wgsl(source.into()))?,
            uniforms,
            compiled: None,
        })
    }

    /// One ray's march on this GPU, every sample recorded: pixel (x, y) of `view`, or an
    /// explicit ray, with the view's settings.
    pub fn trace(
        &self,
        program: &Program,
        view: &View,
        ray: TraceRay,
    ) -> Result<Trace<f32>, GpuError> {
        view.validate_for(program)?;
        let origin = match ray {
            TraceRay::Pixel(x, y) => {
                view.check_pixel(x, y)?;
                [x, y]
            }
            TraceRay::Ray { .. } => [0, 0],
        };
        let kernel = kernel::emit_kernel(
            program,
            &KernelOptions {
                lighting: view.lighting,
                method: view.settings.method,
                stage: kernel::Stage::Trace,
            },
        )?;
        let pipeline = self.pipeline("trace", naga_source(kernel.module))?;
        let samples = view.settings.max_steps + REFINE_STEPS;
        let size = (TRACE_HEADER_SIZE + size_of::<TraceSample>() * samples as usize) as u64;
        let tile = Tile {
            origin,
            size: [1, 1],
        };
        let output = self.buffer(
            "trace",
            size,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        )?;
        let marching = Marching::new(program, view);
        let frame = Frame::new(view, &marching, tile);
        let frame = self.uniform("frame", bytemuck::bytes_of(&frame))?;
        let ray = kernel::TraceRayUniform::new(ray);
        let ray_buffer = self.uniform("ray", bytemuck::bytes_of(&ray))?;
        let groups = self.bind_groups(
            &pipeline,
            &[
                frame.as_entire_binding(),
                output.as_entire_binding(),
                ray_buffer.as_entire_binding(),
            ],
            self.params(kernel.scene.uniforms.as_ref(), &view.params)?
                .as_ref(),
        )?;
        self.dispatch(&pipeline, &groups, [1, 1])?;
        let bytes = self.read(&output, size)?;
        kernel::decode_trace(&bytes).map_err(|e| GpuError::Runtime(e.to_string()))
    }

    /// A compute pipeline, entry point `main`: from a module that naga validated, or from
    /// WGSL that wgpu parses.
    pub(super) fn pipeline(
        &self,
        label: &str,
        source: wgpu::ShaderSource<'_>,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        self.checked(GpuError::Kernel, || {
            let module = self
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source,
                });
            self.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: None,
                    module: &module,
                    entry_point: Some("main"),
                    compilation_options: Default::default(),
                    cache: None,
                })
        })
    }

    pub(super) fn uniform(&self, label: &str, bytes: &[u8]) -> Result<wgpu::Buffer, GpuError> {
        self.checked(GpuError::Runtime, || {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: bytes,
                    usage: wgpu::BufferUsages::UNIFORM,
                })
        })
    }

    /// The scene's parameter uniform: `values` in `Program::params` order, defaults for the
    /// rest; `None` when the scene has no parameters.
    pub(super) fn params(
        &self,
        layout: Option<&UniformLayout>,
        values: &[f32],
    ) -> Result<Option<(u32, wgpu::Buffer)>, GpuError> {
        let Some(u) = layout else {
            return Ok(None);
        };
        let mut bytes = vec![0u8; u.size as usize];
        for f in &u.fields {
            let value = values.get(f.index as usize).copied().unwrap_or(f.default);
            bytes[f.offset as usize..f.offset as usize + 4].copy_from_slice(&value.to_le_bytes());
        }
        Ok(Some((u.group, self.uniform("parameters", &bytes)?)))
    }

    /// Bind group 0 with `entries` at bindings 0, 1, ..., and the parameter group if any.
    pub(super) fn bind_groups(
        &self,
        pipeline: &wgpu::ComputePipeline,
        entries: &[wgpu::BindingResource<'_>],
        params: Option<&(u32, wgpu::Buffer)>,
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
            if let Some((group, buffer)) = params {
                groups.push((
                    *group,
                    self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("parameters"),
                        layout: &pipeline.get_bind_group_layout(*group),
                        entries: &[wgpu::BindGroupEntry {
                            binding: 0,
                            resource: buffer.as_entire_binding(),
                        }],
                    }),
                ));
            }
            groups
        })
    }
}

/// A kernel's validated module as wgpu's shader source: wgpu validates it again, but does
/// not parse the text again.
pub(super) fn naga_source(module: wgpu::naga::Module) -> wgpu::ShaderSource<'static> {
    wgpu::ShaderSource::Naga(Cow::Owned(module))
}

/// The tiles covering a `width` x `height` image, row by row.
pub fn tiles(width: u32, height: u32) -> Vec<Tile> {
    let mut out = Vec::new();
    for y in (0..height).step_by(TILE as usize) {
        for x in (0..width).step_by(TILE as usize) {
            out.push(Tile {
                origin: [x, y],
                size: [TILE.min(width - x), TILE.min(height - y)],
            });
        }
    }
    out
}

/// Where each tile's records start in a batch buffer: storage bindings must start at a
/// multiple of 256 bytes.
fn offsets(batch: &[Tile]) -> (Vec<u64>, u64) {
    let mut offsets = Vec::with_capacity(batch.len());
    let mut end = 0u64;
    for t in batch {
        offsets.push(end);
        end += (t.size[0] as u64 * t.size[1] as u64 * PIXEL_SIZE as u64).next_multiple_of(256);
    }
    (offsets, end)
}

impl Renderer<'_> {
    /// Declares what the kernel was compiled for, so that frames carry the scene's step scale
    /// and footprint slope and views are checked against it: for WGSL that `sdf emit` wrote.
    pub fn compiled_for(mut self, program: &Program, lighting: &Lighting, method: Method) -> Self {
        self.compiled = Some((*lighting, method, program.clone()));
        self
    }

    /// Renders `view` (its lighting and method must be the ones this kernel was compiled
    /// with).
    pub fn render(&self, view: &View) -> Result<GpuRender, GpuError> {
        view.validate()?;
        let marching = match &self.compiled {
            Some((lighting, method, program)) => {
                view.validate_for(program)?;
                if *lighting != view.lighting || *method != view.settings.method {
                    return Err(GpuError::CompiledFor {
                        compiled: (*lighting, *method),
                        asked: (view.lighting, view.settings.method),
                    });
                }
                Marching::new(program, view)
            }
            None => Marching::plain(view.settings),
        };
        let gpu = self.gpu;
        let params = gpu.params(self.uniforms.as_ref(), &view.params)?;
        let (w, h) = (view.width, view.height);
        let blank = Pixel {
            color: glam::Vec3::ZERO,
            ray: sdf_march::Ray {
                outcome: sdf_march::Outcome::Miss,
                t: 0.0,
                steps: 0,
            },
            normal: glam::Vec3::ZERO,
            evaluations: 0,
        };
        let mut pixels = vec![blank; w as usize * h as usize];
        let all = tiles(w, h);
        let per_batch = (BATCH_BYTES / (TILE as u64 * TILE as u64 * PIXEL_SIZE as u64)) as usize;
        let mut ms = 0.0;
        for batch in all.chunks(per_batch.max(1)) {
            let (bytes, offsets, batch_ms) =
                self.run_batch(batch, view, &marching, params.as_ref())?;
            ms += batch_ms;
            for (tile, offset) in batch.iter().zip(offsets) {
                let n = (tile.size[0] * tile.size[1]) as usize;
                let records = &bytes[offset as usize..offset as usize + n * PIXEL_SIZE];
                let decoded =
                    kernel::decode_pixels(records).map_err(|e| GpuError::Runtime(e.to_string()))?;
                for (i, p) in decoded.into_iter().enumerate() {
                    let (x, y) = (i as u32 % tile.size[0], i as u32 / tile.size[0]);
                    let (x, y) = (tile.origin[0] + x, tile.origin[1] + y);
                    pixels[(y * w + x) as usize] = p;
                }
            }
        }
        Ok(GpuRender {
            render: Render {
                width: w,
                height: h,
                pixels,
            },
            adapter: gpu.adapter.clone(),
            timing: Timing {
                ms,
                source: if gpu.timestamps {
                    TimingSource::Timestamps
                } else {
                    TimingSource::WallClock
                },
            },
        })
    }

    /// One submission: every tile of `batch` dispatched into one buffer, then read back.
    fn run_batch(
        &self,
        batch: &[Tile],
        view: &View,
        marching: &Marching,
        params: Option<&(u32, wgpu::Buffer)>,
    ) -> Result<(Vec<u8>, Vec<u64>, f64), GpuError> {
        let gpu = self.gpu;
        let (offsets, total) = offsets(batch);
        let output = gpu.buffer(
            "pixels",
            total,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        )?;
        let mut groups = Vec::with_capacity(batch.len());
        for (tile, &offset) in batch.iter().zip(&offsets) {
            let frame = Frame::new(view, marching, *tile);
            let frame = gpu.uniform("frame", bytemuck::bytes_of(&frame))?;
            debug_assert_eq!(frame.size() as usize, FRAME_SIZE);
            let size = tile.size[0] as u64 * tile.size[1] as u64 * PIXEL_SIZE as u64;
            let pixels = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &output,
                offset,
                size: wgpu::BufferSize::new(size),
            });
            groups.push(gpu.bind_groups(
                &self.pipeline,
                &[frame.as_entire_binding(), pixels],
                params,
            )?);
        }
        let queries = gpu.timestamps.then(|| 2 * batch.len() as u32);
        let query_set = match queries {
            Some(count) => Some(gpu.checked(GpuError::Runtime, || {
                gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("tile times"),
                    ty: wgpu::QueryType::Timestamp,
                    count,
                })
            })?),
            None => None,
        };
        let resolved = match queries {
            Some(count) => Some(gpu.buffer(
                "timestamps",
                8 * count as u64,
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            )?),
            None => None,
        };
        let start = Instant::now();
        gpu.checked(GpuError::Runtime, || {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            for (i, (tile, groups)) in batch.iter().zip(&groups).enumerate() {
                let timestamp_writes =
                    query_set
                        .as_ref()
                        .map(|q| wgpu::ComputePassTimestampWrites {
                            query_set: q,
                            beginning_of_pass_write_index: Some(2 * i as u32),
                            end_of_pass_write_index: Some(2 * i as u32 + 1),
                        });
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("tile"),
                    timestamp_writes,
                });
                pass.set_pipeline(&self.pipeline);
                for (index, group) in groups {
                    pass.set_bind_group(*index, group, &[]);
                }
                pass.dispatch_workgroups(
                    tile.size[0].div_ceil(WORKGROUP[0]),
                    tile.size[1].div_ceil(WORKGROUP[1]),
                    1,
                );
            }
            if let (Some(q), Some(r), Some(count)) = (&query_set, &resolved, queries) {
                encoder.resolve_query_set(q, 0..count, r, 0);
            }
            gpu.queue.submit([encoder.finish()]);
        })?;
        gpu.wait()?;
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let ms = match &resolved {
            Some(r) => {
                let bytes = gpu.read(r, r.size())?;
                let ticks: Vec<u64> = bytes
                    .chunks_exact(8)
                    .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
                    .collect();
                let period = gpu.queue.get_timestamp_period() as f64;
                ticks
                    .chunks_exact(2)
                    .map(|p| p[1].saturating_sub(p[0]) as f64 * period * 1e-6)
                    .sum()
            }
            None => wall_ms,
        };
        let bytes = gpu.read(&output, total)?;
        Ok((bytes, offsets, ms))
    }
}
