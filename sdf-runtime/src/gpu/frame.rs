//! The resources of one stage and image size, and the encoding of one frame: the uniform
//! slots (the pre-pass, the depth pass, then one per band), the output, the tile starts, the
//! frame's sums (the depth range and the costs), a bind group per slot, and the compute pass
//! that dispatches them.

use sdf_codegen::kernel::{FRAME_SIZE, Frame, Pass, TILE_START_SIZE, Tile, WORKGROUP};
use sdf_codegen::{SceneTable, UniformLayout};
use sdf_march::{Marching, Picture, View, prepass};

use super::pipelines::Passes;
use super::renderer::Output;
use super::scene::{SceneBindings, SceneGroup};
use super::{Gpu, GpuError, Timer};

/// Uniform slots are this far apart (wgpu's largest uniform offset alignment).
const SLOT: u64 = 256;

/// One stage's pipelines (its pixels' and its pre-pass's), the layout it shares with every
/// kernel, and its resources for the last image size.
pub(super) struct StageKernel {
    pub(super) passes: Passes,
    pub(super) frame_layout: wgpu::BindGroupLayout,
    /// The scene's bind group: its parameters and its table.
    pub(super) scene: Option<SceneGroup>,
    pub(super) uniforms: Option<UniformLayout>,
    pub(super) target: Option<Target>,
}

/// The resources of one image size: uniform slots (the pre-pass, the depth pass, then one
/// per band), the output, the tile starts, the frame's sums, and a bind group per slot.
pub(super) struct Target {
    pub(super) size: (u32, u32),
    pub(super) bands: Vec<Tile>,
    pub(super) slots: wgpu::Buffer,
    pub(super) output: wgpu::Buffer,
    pub(super) starts: wgpu::Buffer,
    /// The picture stage's `sums`: the depth range, then the evaluations and primitive
    /// evaluations as 64-bit sums (`picture.wgsl`).
    pub(super) sums: wgpu::Buffer,
    pub(super) groups: Vec<wgpu::BindGroup>,
    /// Readback buffers for the output, made when first needed.
    pub(super) staging: Vec<wgpu::Buffer>,
    /// The readback buffers of the tile starts and of the sums, made when first needed.
    starts_readback: Option<wgpu::Buffer>,
    sums_readback: Option<wgpu::Buffer>,
    /// Timestamp queries by use, made when first needed.
    timers: Vec<(TimerUse, Timer)>,
}

/// What a set of timestamp queries times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TimerUse {
    /// A picture frame in readback slot `n`.
    Slot(usize),
    /// A frame drawn in bands (records, or a picture larger than a binding), a pair of
    /// queries per band.
    Bands,
    /// A frame that `Renderer::draw` drew, in ring slot `n`.
    Draw(usize),
    /// A block of frames timed back to back.
    Block,
}

const PREPASS_SLOT: usize = 0;

/// The uniform slot of band `b`'s pixels.
fn pixels_slot(b: usize) -> usize {
    1 + 2 * b
}

/// The uniform slot of band `b`'s depth greys (the depth picture's second pass).
fn depth_slot(b: usize) -> usize {
    2 + 2 * b
}

impl StageKernel {
    /// The kernel whose text is `text` (`source` as wgpu takes it), with its pipeline made
    /// or kept by the device ([`Gpu::kernel_pipeline`]), and whether it was made now.
    pub(super) fn new(
        gpu: &Gpu,
        text: &str,
        source: wgpu::ShaderSource<'_>,
        uniforms: Option<UniformLayout>,
        table: Option<&SceneTable>,
    ) -> Result<(StageKernel, bool), GpuError> {
        let scene = SceneBindings {
            uniforms: uniforms.as_ref(),
            table,
        };
        let (kernel, made) = gpu.kernel_pipeline(text, source, scene)?;
        let scene = match &kernel.scene_layout {
            Some((_, layout)) => gpu.scene_group(layout, scene, &[])?,
            None => None,
        };
        let stage = StageKernel {
            passes: kernel.passes,
            frame_layout: kernel.frame_layout,
            scene,
            uniforms,
            target: None,
        };
        Ok((stage, made))
    }

    /// The pipeline, the scene's group and the resources for a `width` x `height` image
    /// writing `bytes_per_pixel` per pixel, kept while the size stays.
    #[allow(clippy::type_complexity)]
    pub(super) fn target(
        &mut self,
        gpu: &Gpu,
        width: u32,
        height: u32,
        bytes_per_pixel: u64,
        band_bytes: u64,
    ) -> Result<(&Passes, Option<&SceneGroup>, &mut Target), GpuError> {
        if self.target.as_ref().map(|t| t.size) != Some((width, height)) {
            self.target = None;
            self.target = Some(Target::new(
                gpu,
                &self.frame_layout,
                (width, height),
                bytes_per_pixel,
                band_bytes,
            )?);
        }
        let target = self.target.as_mut().expect("made above");
        Ok((&self.passes, self.scene.as_ref(), target))
    }
}

impl Target {
    fn new(
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        (width, height): (u32, u32),
        bytes_per_pixel: u64,
        band_bytes: u64,
    ) -> Result<Target, GpuError> {
        let row = width as u64 * bytes_per_pixel;
        let fit = gpu.binding_limit().min(band_bytes) / row;
        let rows = if fit >= height as u64 {
            height
        } else {
            (fit as u32 / WORKGROUP[1] * WORKGROUP[1]).max(1)
        };
        let bands: Vec<Tile> = (0..height)
            .step_by(rows as usize)
            .map(|y| Tile {
                origin: [0, y],
                size: [width, rows.min(height - y)],
            })
            .collect();
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let slots = gpu.buffer(
            "frames",
            SLOT * (1 + 2 * bands.len()) as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        )?;
        let output = gpu.buffer("output", rows as u64 * row, storage)?;
        let [across, down] = prepass::tiles(width, height);
        let starts = gpu.buffer(
            "tile starts",
            (across * down) as u64 * TILE_START_SIZE as u64,
            storage,
        )?;
        let sums = gpu.buffer(
            "frame sums",
            SUMS as u64 * 4,
            storage | wgpu::BufferUsages::COPY_DST,
        )?;
        let groups = (0..1 + 2 * bands.len())
            .map(|slot| {
                gpu.checked(GpuError::Runtime, || {
                    let entries = [
                        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &slots,
                            offset: slot as u64 * SLOT,
                            size: wgpu::BufferSize::new(FRAME_SIZE as u64),
                        }),
                        output.as_entire_binding(),
                        starts.as_entire_binding(),
                        sums.as_entire_binding(),
                    ];
                    let entries: Vec<_> = entries
                        .into_iter()
                        .enumerate()
                        .map(|(i, resource)| wgpu::BindGroupEntry {
                            binding: i as u32,
                            resource,
                        })
                        .collect();
                    gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("frame"),
                        layout,
                        entries: &entries,
                    })
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Target {
            size: (width, height),
            bands,
            slots,
            output,
            starts,
            sums,
            groups,
            staging: Vec::new(),
            starts_readback: None,
            sums_readback: None,
            timers: Vec::new(),
        })
    }

    /// Timestamp queries for `pairs` passes, kept for `use_` while the size stays; none where
    /// the adapter has no timestamp queries.
    pub(super) fn timer(
        &mut self,
        gpu: &Gpu,
        use_: TimerUse,
        pairs: usize,
    ) -> Result<Option<Timer>, GpuError> {
        if let Some((_, t)) = self
            .timers
            .iter()
            .find(|(u, t)| *u == use_ && t.pairs() == pairs)
        {
            return Ok(Some(t.clone()));
        }
        let Some(timer) = gpu.timer(pairs)? else {
            return Ok(None);
        };
        self.timers.retain(|(u, _)| *u != use_);
        self.timers.push((use_, timer.clone()));
        Ok(Some(timer))
    }

    /// The readback buffer of the tile starts.
    pub(super) fn starts_readback(&mut self, gpu: &Gpu) -> Result<wgpu::Buffer, GpuError> {
        readback(
            gpu,
            &mut self.starts_readback,
            "tile starts readback",
            &self.starts,
        )
    }

    /// The readback buffer of the sums.
    pub(super) fn sums_readback(&mut self, gpu: &Gpu) -> Result<wgpu::Buffer, GpuError> {
        readback(
            gpu,
            &mut self.sums_readback,
            "frame sums readback",
            &self.sums,
        )
    }

    /// Readback buffer `i` of the size of the output.
    pub(super) fn staging(&mut self, gpu: &Gpu, i: usize) -> Result<wgpu::Buffer, GpuError> {
        while self.staging.len() <= i {
            let buffer = gpu.buffer(
                "readback",
                self.output.size(),
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            )?;
            self.staging.push(buffer);
        }
        Ok(self.staging[i].clone())
    }
}

/// `slot`, or a new readback buffer of the size of `of` kept there.
fn readback(
    gpu: &Gpu,
    slot: &mut Option<wgpu::Buffer>,
    label: &str,
    of: &wgpu::Buffer,
) -> Result<wgpu::Buffer, GpuError> {
    if slot.is_none() {
        *slot = Some(gpu.buffer(
            label,
            of.size(),
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        )?);
    }
    Ok(slot.clone().expect("made above"))
}

/// The words of the picture stage's `sums`: the depth range, two 64-bit sums, a count.
const SUMS: usize = 7;

/// The frame's evaluations, primitive evaluations and pixels whose loops the driver cut,
/// from the bytes of its sums.
pub(super) fn costs_of(bytes: &[u8]) -> (u64, u64, u64) {
    let words: Vec<u32> = bytemuck::pod_collect_to_vec(bytes);
    let sum = |at: usize| words[at] as u64 | (words[at + 1] as u64) << 32;
    (sum(2), sum(4), words[6] as u64)
}

/// A frame ready to encode: the kernel's pipeline and scene group, the resources of
/// the view's size, and what the pass dispatches: the pre-pass where `marching` has it, the
/// pixels, and the depth picture's second pass, in workgroups of `workgroup`; whether the
/// picture stage sums the frame's costs.
pub(super) struct Prepared<'k> {
    pub(super) passes: &'k Passes,
    pub(super) scene: Option<&'k SceneGroup>,
    pub(super) target: &'k mut Target,
    pub(super) marching: Marching,
    pub(super) output: Output,
    pub(super) workgroup: [u32; 2],
    pub(super) count: bool,
}

impl Prepared<'_> {
    pub(super) fn depth(&self) -> bool {
        self.output == Output::Picture(Picture::Depth)
    }
}

pub(super) fn write_params(gpu: &Gpu, kernel: &StageKernel, view: &View) {
    if let (
        Some(u),
        Some(SceneGroup {
            params: Some(buffer),
            ..
        }),
    ) = (&kernel.uniforms, &kernel.scene)
    {
        gpu.queue
            .write_buffer(buffer, 0, &super::param_bytes(u, &view.params));
    }
}

/// Fills the uniform slots for a frame of `view`, and resets the sums for a depth picture or
/// a counted frame.
pub(super) fn write_slots(gpu: &Gpu, frame: &Prepared, view: &View) {
    let target = &frame.target;
    let (w, h) = target.size;
    let picture = match frame.output {
        Output::Picture(p) => p.code(),
        Output::Records => 0,
    };
    let whole = Tile {
        origin: [0, 0],
        size: [w, h],
    };
    let slot = |tile, pass: Pass| {
        let mut f = Frame::new(view, &frame.marching, tile);
        (f.picture, f.pass_kind, f.count) = (picture, pass as u32, frame.count as u32);
        f.probe_loops = gpu.probe_loops as u32;
        f
    };
    let mut bytes = vec![0u8; target.slots.size() as usize];
    let mut put = |at: usize, f: Frame| {
        let at = at * SLOT as usize;
        bytes[at..at + FRAME_SIZE].copy_from_slice(bytemuck::bytes_of(&f));
    };
    put(PREPASS_SLOT, slot(whole, Pass::Prepass));
    for (b, band) in target.bands.iter().enumerate() {
        put(pixels_slot(b), slot(*band, Pass::Pixels));
        put(depth_slot(b), slot(*band, Pass::Depth));
    }
    gpu.queue.write_buffer(&target.slots, 0, &bytes);
    if frame.depth() || frame.count {
        let zero: [u32; SUMS] = [u32::MAX, 0, 0, 0, 0, 0, 0];
        gpu.queue
            .write_buffer(&target.sums, 0, bytemuck::cast_slice(&zero));
    }
}

/// One compute pass of a frame: the pre-pass (with `first`), the pixels of band `band` (of
/// the only band, where the frame fits one), and for the depth picture the band's greys,
/// between the timestamp pair `query` if given.
pub(super) fn encode_pass(
    encoder: &mut wgpu::CommandEncoder,
    frame: &Prepared,
    band: usize,
    first: bool,
    query: Option<(&wgpu::QuerySet, u32)>,
) {
    let target = &frame.target;
    let timestamp_writes = query.map(|(set, pair)| wgpu::ComputePassTimestampWrites {
        query_set: set,
        beginning_of_pass_write_index: Some(2 * pair),
        end_of_pass_write_index: Some(2 * pair + 1),
    });
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some("frame"),
        timestamp_writes,
    });
    if let Some(scene) = frame.scene {
        pass.set_bind_group(scene.group, &scene.bind, &[]);
    }
    let (w, h) = target.size;
    let groups = |size: [u32; 2]| {
        [
            size[0].div_ceil(frame.workgroup[0]),
            size[1].div_ceil(frame.workgroup[1]),
        ]
    };
    if let Some(prepass) = frame
        .passes
        .prepass
        .as_ref()
        .filter(|_| frame.marching.prepass && first)
    {
        pass.set_pipeline(prepass);
        pass.set_bind_group(0, &target.groups[PREPASS_SLOT], &[]);
        let [x, y] = groups(prepass::tiles(w, h));
        pass.dispatch_workgroups(x, y, 1);
    }
    let [x, y] = groups(target.bands[band].size);
    pass.set_pipeline(&frame.passes.main);
    pass.set_bind_group(0, &target.groups[pixels_slot(band)], &[]);
    pass.dispatch_workgroups(x, y, 1);
    if frame.depth() {
        pass.set_bind_group(0, &target.groups[depth_slot(band)], &[]);
        pass.dispatch_workgroups(x, y, 1);
    }
}
