//! The frame path: a compiled kernel with resources that persist from frame to frame.
//!
//! A [`Renderer`] compiles each stage it is asked for once (the picture stage for pictures,
//! the compute stage for full records) and keeps, per image size, its uniforms, buffers,
//! bind groups and timestamp queries. A frame is one compute pass: the cone pre-pass where
//! the method has it, every pixel in one dispatch, and for the depth picture the pass that
//! maps depths to greys, between one pair of timestamps. Pictures stay on the GPU until read;
//! a sequence of frames is submitted without waiting for the one before ([`Renderer::sequence`],
//! [`Renderer::time`]).
//!
//! Full records of an image larger than one storage binding go in bands of rows, one pass
//! and one readback each; so does a picture larger than one binding (its depth view twice,
//! since its greys need the whole frame's depth range first).

use std::time::Instant;

use sdf_codegen::UniformLayout;
use sdf_codegen::kernel::{self, KernelOptions, PIXEL_SIZE, Stage, TileStart, WORKGROUP};
use sdf_dsl::Program;
use sdf_march::{Lighting, Marching, Method, Picture, Render, View};

use super::frame::{
    Prepared, StageKernel, TimerUse, costs_of, encode_pass, write_params, write_slots,
};
use super::{Gpu, GpuError, naga_source};

/// Where a GPU time comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    /// A pair of timestamp queries around the frame's pass: the kernel's own time.
    Timestamps,
    /// The wall clock around submit and wait (the adapter has no timestamp queries).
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

/// How long a frame took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// On the GPU, from `source`.
    pub ms: f64,
    pub source: TimingSource,
    /// On the wall clock, from the submission to the end of the readback, if any.
    pub wall_ms: f64,
}

/// A GPU render's full records, with the adapter that made it and its time.
#[derive(Clone, Debug)]
pub struct GpuRender {
    pub render: Render<f32>,
    pub adapter: String,
    pub timing: Timing,
}

/// A GPU picture as 8-bit RGB, rows from the top (the kernel writes RGBA with alpha 1; the
/// alpha is dropped as the picture is read back).
#[derive(Clone, Debug)]
pub struct GpuPicture {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    pub timing: Timing,
    /// What the frame cost, where it was counted ([`Renderer::counted_picture`]).
    pub costs: Option<FrameCosts>,
}

/// What one frame cost, summed on the GPU: every evaluation of the scene, and every
/// primitive formula and bound test they ran, the cone pre-pass's included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameCosts {
    pub pixels: u64,
    pub evaluations: u64,
    pub primitive_evaluations: u64,
    /// Pixels whose loops the driver ended early ([`sdf_march::Render::loops_cut`]).
    pub loops_cut: u64,
}

impl FrameCosts {
    pub fn evaluations_per_pixel(&self) -> f64 {
        self.evaluations as f64 / self.pixels.max(1) as f64
    }

    pub fn primitive_evaluations_per_pixel(&self) -> f64 {
        self.primitive_evaluations as f64 / self.pixels.max(1) as f64
    }
}

/// What a frame writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// The 8-bit picture.
    Picture(Picture),
    /// Every pixel's full record (colour, depth, normal, outcome, steps, evaluations).
    Records,
}

/// Frames timed back to back ([`Renderer::time`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameTimes {
    /// Each frame's GPU ms, in order, from `source`.
    pub gpu_ms: Vec<f64>,
    pub source: TimingSource,
    /// The wall clock over all the frames, from the first submission to the last frame's end,
    /// divided by their number.
    pub wall_ms: f64,
}

impl FrameTimes {
    /// The median GPU ms.
    pub fn median_ms(&self) -> f64 {
        let mut ms = self.gpu_ms.clone();
        ms.sort_by(f64::total_cmp);
        ms.get(ms.len() / 2).copied().unwrap_or(f64::NAN)
    }
}

/// Frames of a sequence in flight at once: while one is read back, the next is drawn.
const IN_FLIGHT: usize = 3;
/// A single picture comes back through a readback buffer of this many bytes.
const READ_PIECE: u64 = 1 << 20;
/// The most output bytes one band of records writes.
const BAND_BYTES: u64 = 256 << 20;

/// A compiled raymarch kernel, ready to render any view with its lighting and method.
pub struct Renderer<'g> {
    gpu: &'g Gpu,
    /// Whether the stages are generated from `compiled` when first asked for; false for a
    /// records kernel from WGSL, compiled when the renderer was made.
    generated: bool,
    /// What the kernel was compiled for, and the scene (for the method's step scale); none
    /// for WGSL from elsewhere, which gets the chapter's plain settings.
    compiled: Option<(Lighting, Method, Program)>,
    records: Option<StageKernel>,
    /// The picture stage without its cost counters, for frames that are not counted (a
    /// window's, a render's), and with them.
    picture: Option<StageKernel>,
    counted_picture: Option<StageKernel>,
    /// The most output bytes one band of records writes.
    band_bytes: u64,
    /// The most output bytes one band of a picture writes (by default, one binding's).
    picture_band_bytes: u64,
    /// The threads of one workgroup, as the kernel declares them.
    workgroup: [u32; 2],
    /// The pipelines this renderer has created (not those the device kept from before).
    pipelines: usize,
    /// The timestamps of the last frames [`Renderer::draw`] drew, being read back.
    draw_times: [Option<super::Mapping>; IN_FLIGHT],
    draws: usize,
    /// The GPU ms of the latest drawn frame whose timestamps have come back.
    last_draw_ms: Option<f64>,
    /// What the picture stage's output holds: the view and picture it last drew.
    holds: Option<(View, Picture)>,
}

/// The kernels a renderer compiles, each when first asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum KernelUse {
    /// The compute stage: full records, costs included.
    Records,
    /// The picture stage without its cost counters: what every frame that is not counted
    /// draws with, since the counters cost on a pruned scene (each bound test adds to one).
    Picture,
    /// The picture stage summing the frame's costs.
    CountedPicture,
}

impl KernelUse {
    fn of(output: Output, count: bool) -> KernelUse {
        match (output, count) {
            (Output::Records, _) => KernelUse::Records,
            (Output::Picture(_), false) => KernelUse::Picture,
            (Output::Picture(_), true) => KernelUse::CountedPicture,
        }
    }

    fn stage(self) -> Stage {
        match self {
            KernelUse::Records => Stage::Compute,
            KernelUse::Picture | KernelUse::CountedPicture => Stage::Picture,
        }
    }
}

/// A frame that [`Renderer::draw`] submitted.
#[derive(Clone, Debug)]
pub struct Drawn {
    /// The submission that draws it, to wait for.
    pub submission: wgpu::SubmissionIndex,
    /// The GPU ms of the latest earlier frame whose timestamps have come back, if any.
    pub gpu_ms: Option<f64>,
}

impl Gpu {
    /// Renders `view` of `program` on this GPU: every pixel's full record.
    pub fn render(&self, program: &Program, view: &View) -> Result<GpuRender, GpuError> {
        self.renderer_for(program, view)?.render(view)
    }

    /// The 8-bit `picture` of `view` of `program`, drawn on this GPU.
    pub fn picture(
        &self,
        program: &Program,
        view: &View,
        picture: Picture,
    ) -> Result<GpuPicture, GpuError> {
        self.renderer_for(program, view)?.picture(view, picture)
    }

    /// A renderer of `program` for views like `view`: its lighting and method, pruned as its
    /// settings say where pruning gains on this GPU ([`Gpu::kernel_program`]).
    pub fn renderer_for(&self, program: &Program, view: &View) -> Result<Renderer<'_>, GpuError> {
        view.validate_for(program)?;
        let program = self.kernel_program(program, view.settings.prune);
        self.renderer(&program, &view.lighting, view.settings.method)
    }

    /// A renderer of `program` with `lighting` and `method`, to render many views; each
    /// stage is compiled when first used. It prunes every group of `program` (which
    /// [`Gpu::kernel_program`] chooses for [`Gpu::renderer_for`]).
    pub fn renderer(
        &self,
        program: &Program,
        lighting: &Lighting,
        method: Method,
    ) -> Result<Renderer<'_>, GpuError> {
        Ok(Renderer {
            gpu: self,
            generated: true,
            compiled: None,
            records: None,
            picture: None,
            counted_picture: None,
            band_bytes: BAND_BYTES,
            picture_band_bytes: u64::MAX,
            workgroup: WORKGROUP,
            pipelines: 0,
            draw_times: Default::default(),
            draws: 0,
            last_draw_ms: None,
            holds: None,
        }
        .compiled_for(program, lighting, method))
    }

    /// A renderer from any WGSL with the generated compute stage's interface (entry point
    /// `main`, `Frame` at group 0 binding 0, `Pixel` records of the band at binding 1,
    /// parameters as `uniforms` say): for hand-written baselines, and for tests that inject a
    /// faulty kernel. It renders records only.
    pub fn renderer_from_wgsl(
        &self,
        source: &str,
        uniforms: Option<UniformLayout>,
    ) -> Result<Renderer<'_>, GpuError> {
        let wgsl = wgpu::ShaderSource::Wgsl(source.into());
        let (kernel, made) = StageKernel::new(self, source, wgsl, uniforms, None)?;
        Ok(Renderer {
            gpu: self,
            generated: false,
            compiled: None,
            records: Some(kernel),
            picture: None,
            counted_picture: None,
            band_bytes: BAND_BYTES,
            picture_band_bytes: u64::MAX,
            workgroup: WORKGROUP,
            pipelines: made as usize,
            draw_times: Default::default(),
            draws: 0,
            last_draw_ms: None,
            holds: None,
        })
    }
}

impl Renderer<'_> {
    /// Declares what the kernel was compiled for, so that frames carry the scene's step scale
    /// and footprint slope and views are checked against it: for WGSL that `sdf emit` wrote.
    pub fn compiled_for(mut self, program: &Program, lighting: &Lighting, method: Method) -> Self {
        self.compiled = Some((*lighting, method, program.clone()));
        self
    }

    /// Limits a band of records to `bytes` (at least a row of eight pixels' records each), so
    /// that tests can take the path of images larger than a binding.
    #[doc(hidden)]
    pub fn with_band_bytes(mut self, bytes: u64) -> Self {
        self.band_bytes = bytes;
        self
    }

    /// Limits a band of a picture to `bytes` (at least a row of eight pixels), so that tests
    /// can take the path of pictures larger than a binding.
    #[doc(hidden)]
    pub fn with_picture_band_bytes(mut self, bytes: u64) -> Self {
        self.picture_band_bytes = bytes;
        self
    }

    /// Draws pictures with `source` instead of the generated picture stage: WGSL with that
    /// stage's interface, for the kernel the renderer was compiled for (its parameters and
    /// table are that kernel's), validated by naga here and compiled as the generated kernel
    /// is. For benchmarks that time edited kernels (`examples/frame_costs.rs`); counted
    /// frames draw with it too, and count what its text counts.
    #[doc(hidden)]
    pub fn with_picture_wgsl(mut self, source: &str) -> Result<Self, GpuError> {
        self.picture = Some(self.build_stage(KernelUse::Picture, Some(source))?);
        self.counted_picture = Some(self.build_stage(KernelUse::CountedPicture, Some(source))?);
        Ok(self)
    }

    /// Dispatches workgroups of `threads` (x, y), for a kernel from WGSL that declares that
    /// `@workgroup_size` instead of the generated kernel's 8 x 8 (`examples/loop_costs.rs`
    /// measures shapes so).
    #[doc(hidden)]
    pub fn with_workgroup(mut self, threads: [u32; 2]) -> Self {
        self.workgroup = threads;
        self
    }

    /// Every pixel's full record of `view` (its lighting and method must be the ones this
    /// kernel was compiled with), read back and decoded.
    pub fn render(&mut self, view: &View) -> Result<GpuRender, GpuError> {
        let gpu = self.gpu;
        let (w, h) = (view.width, view.height);
        let frame = self.prepare(view, Output::Records, true)?;
        let staging = frame.target.staging(gpu, 0)?;
        let mut pixels = Vec::with_capacity(w as usize * h as usize);
        let (mut ms, mut wall_ms) = (0.0, 0.0);
        let mut primitive_evaluations = 0;
        let mut loops_cut = Vec::new();
        let bands = frame.target.bands.len();
        let timer = frame.target.timer(gpu, TimerUse::Bands, bands)?;
        let starts = match frame.marching.prepass {
            true => Some(frame.target.starts_readback(gpu)?),
            false => None,
        };
        for b in 0..frame.target.bands.len() {
            let start = Instant::now();
            let band = frame.target.bands[b];
            let bytes = band.size[0] as u64 * band.size[1] as u64 * PIXEL_SIZE as u64;
            let first = b == 0;
            gpu.checked(GpuError::Runtime, || {
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                write_slots(gpu, &frame, view);
                encode_pass(
                    &mut encoder,
                    &frame,
                    b,
                    first,
                    timer.as_ref().map(|t| (&t.queries, b as u32)),
                );
                let output = &frame.target.output;
                encoder.copy_buffer_to_buffer(output, 0, &staging, 0, bytes);
                if let Some(starts) = starts.as_ref().filter(|_| first) {
                    let from = &frame.target.starts;
                    encoder.copy_buffer_to_buffer(from, 0, starts, 0, starts.size());
                }
                gpu.queue.submit([encoder.finish()]);
            })?;
            let records = gpu.map(&staging, bytes)?;
            wall_ms += start.elapsed().as_secs_f64() * 1e3;
            for bytes in records.chunks_exact(PIXEL_SIZE) {
                let record: kernel::Pixel = bytemuck::pod_read_unaligned(bytes);
                primitive_evaluations += record.primitive_evaluations as u64;
                if record.loops_cut != 0 {
                    loops_cut.push(pixels.len() as u32);
                }
                pixels.push(
                    record
                        .decode()
                        .map_err(|e| GpuError::Runtime(e.to_string()))?,
                );
            }
            if timer.is_none() {
                ms = wall_ms;
            }
        }
        if let Some(timer) = &timer {
            ms = timer.read(gpu)?.iter().sum();
        }
        let mut prepass_evaluations = 0;
        if let Some(buffer) = starts {
            let bytes = gpu.map(&buffer, buffer.size())?;
            for s in bytemuck::pod_collect_to_vec::<u8, TileStart>(&bytes) {
                prepass_evaluations += s.evaluations as u64;
                primitive_evaluations += s.primitive_evaluations as u64;
            }
        }
        let pruned = self.prunes();
        Ok(GpuRender {
            render: Render {
                width: w,
                height: h,
                pixels,
                prepass_evaluations,
                // (A kernel from elsewhere counts none.)
                primitive_evaluations: self.generated.then_some(primitive_evaluations),
                pruned,
                loops_cut,
            },
            adapter: gpu.adapter.clone(),
            timing: Timing {
                ms,
                source: gpu.timing_source(),
                wall_ms,
            },
        })
    }

    /// The 8-bit `picture` of `view`, drawn on the GPU and read back.
    /// (The picture comes back through a small readback buffer, a piece at a time: a frame
    /// costs the host no more than the picture itself and one piece.)
    pub fn picture(&mut self, view: &View, picture: Picture) -> Result<GpuPicture, GpuError> {
        if !self.picture_fits(view) {
            return self.picture_in_bands(view, picture, false);
        }
        self.submit_picture(view, picture, None, 0, false)?
            .finish(self.gpu)
    }

    /// [`Renderer::picture`] with the frame's costs, summed on the GPU (the picture stage adds
    /// each pixel's to the frame's sums; no records come back).
    pub fn counted_picture(
        &mut self,
        view: &View,
        picture: Picture,
    ) -> Result<GpuPicture, GpuError> {
        if !self.picture_fits(view) {
            return self.picture_in_bands(view, picture, true);
        }
        self.submit_picture(view, picture, None, 0, true)?
            .finish(self.gpu)
    }

    /// A picture larger than one binding, drawn in bands of rows, each read back before the
    /// next is drawn (its costs summed over the bands where `count`). The depth picture's
    /// greys need the whole frame's depth range first: its bands are drawn twice, the first
    /// time for the range (and the costs) alone, and timed both times.
    fn picture_in_bands(
        &mut self,
        view: &View,
        picture: Picture,
        count: bool,
    ) -> Result<GpuPicture, GpuError> {
        let gpu = self.gpu;
        self.holds = None;
        let frame = self.prepare(view, Output::Picture(picture), count)?;
        let bands = frame.target.bands.clone();
        let sweeps = if frame.depth() { 2 } else { 1 };
        let timer = frame
            .target
            .timer(gpu, TimerUse::Bands, sweeps * bands.len())?;
        let sums = match count {
            true => Some(frame.target.sums_readback(gpu)?),
            false => None,
        };
        let mut rgb = Vec::with_capacity(3 * view.width as usize * view.height as usize);
        let start = Instant::now();
        write_slots(gpu, &frame, view);
        for sweep in 0..sweeps {
            let read = sweep + 1 == sweeps;
            for (b, band) in bands.iter().enumerate() {
                // The costs of the first sweep, before a second adds them again.
                let costs_done = sweep == 0 && b + 1 == bands.len();
                gpu.checked(GpuError::Runtime, || {
                    let mut encoder = gpu.device.create_command_encoder(&Default::default());
                    let pair = (sweep * bands.len() + b) as u32;
                    let query = timer.as_ref().map(|t| (&t.queries, pair));
                    encode_pass(&mut encoder, &frame, b, b == 0, query);
                    if let Some(sums) = sums.as_ref().filter(|_| costs_done) {
                        let from = &frame.target.sums;
                        encoder.copy_buffer_to_buffer(from, 0, sums, 0, sums.size());
                    }
                    gpu.queue.submit([encoder.finish()]);
                })?;
                if read {
                    let bytes = 4 * band.size[0] as u64 * band.size[1] as u64;
                    gpu.read_in_pieces(&frame.target.output, bytes, READ_PIECE, |rgba| {
                        push_rgb(rgba, &mut rgb)
                    })?;
                }
            }
        }
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let ms = match &timer {
            Some(t) => t.read(gpu)?.iter().sum(),
            None => wall_ms,
        };
        let sums = sums.map(|s| gpu.map(&s, s.size())).transpose()?;
        let size = (view.width, view.height);
        Ok(GpuPicture::read_back(gpu, size, rgb, (ms, wall_ms), sums))
    }

    /// Draws `picture` of each of `views` in turn and hands each to `each` with its index,
    /// in order. Up to three frames are in flight: frame k + 1 is submitted before frame k is
    /// read back.
    pub fn sequence(
        &mut self,
        views: &[View],
        picture: Picture,
        mut each: impl FnMut(usize, GpuPicture),
    ) -> Result<(), GpuError> {
        if views.iter().any(|v| !self.picture_fits(v)) {
            for (i, view) in views.iter().enumerate() {
                each(i, self.picture(view, picture)?);
            }
            return Ok(());
        }
        let gpu = self.gpu;
        let mut pending: std::collections::VecDeque<InFlight> = Default::default();
        for (i, view) in views.iter().enumerate() {
            if pending.len() == IN_FLIGHT {
                let done = pending.pop_front().expect("a frame in flight");
                each(done.index, done.finish(gpu)?);
            }
            let slot = i % IN_FLIGHT;
            let frame = self.submit_picture(view, picture, Some(slot), i, false)?;
            pending.push_back(frame);
        }
        while let Some(done) = pending.pop_front() {
            each(done.index, done.finish(gpu)?);
        }
        Ok(())
    }

    /// Draws `output` of `view` `frames` times back to back (after as many unread frames to
    /// warm the card), nothing read back but the timestamps.
    pub fn time(
        &mut self,
        view: &View,
        output: Output,
        frames: usize,
    ) -> Result<FrameTimes, GpuError> {
        let gpu = self.gpu;
        let frames = frames.max(1);
        if let Output::Picture(_) = output
            && !self.picture_fits(view)
        {
            return Err(GpuError::Runtime(format!(
                "a {} x {} picture is larger than this GPU's largest storage binding",
                view.width, view.height
            )));
        }
        self.holds = None;
        let frame = self.prepare(view, output, false)?;
        let bands = frame.target.bands.len();
        let timer = frame.target.timer(gpu, TimerUse::Block, frames * bands)?;
        let mut start = Instant::now();
        for k in 0..2 * frames {
            if k == frames {
                gpu.wait()?;
                start = Instant::now();
            }
            gpu.checked(GpuError::Runtime, || {
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                write_slots(gpu, &frame, view);
                for b in 0..bands {
                    let query = (k >= frames)
                        .then_some(())
                        .and(timer.as_ref())
                        .map(|t| (&t.queries, ((k - frames) * bands + b) as u32));
                    encode_pass(&mut encoder, &frame, b, b == 0, query);
                }
                gpu.queue.submit([encoder.finish()]);
            })?;
        }
        gpu.wait()?;
        let wall_ms = start.elapsed().as_secs_f64() * 1e3 / frames as f64;
        let gpu_ms = match &timer {
            Some(timer) => timer
                .read(gpu)?
                .chunks(bands)
                .map(|band| band.iter().sum())
                .collect(),
            None => vec![wall_ms; frames],
        };
        Ok(FrameTimes {
            gpu_ms,
            source: gpu.timing_source(),
            wall_ms,
        })
    }

    /// Compiles the stage `output` needs now, if it is not compiled yet (a window compiles off
    /// its drawing thread so).
    pub fn compile(&mut self, output: Output) -> Result<(), GpuError> {
        self.kernel(KernelUse::of(output, false)).map(|_| ())
    }

    /// Whether the kernel prunes: the Program it was compiled for keeps groups.
    pub fn prunes(&self) -> bool {
        self.compiled
            .as_ref()
            .is_some_and(|c| !c.2.groups().is_empty())
    }

    /// How many pipelines this renderer has created so far (a kernel whose text the device
    /// compiled before creates none): a window logs each one, so that a parameter change can
    /// be seen to create none.
    pub fn pipelines_created(&self) -> usize {
        self.pipelines
    }

    /// Draws `picture` of `view` and keeps it on the GPU: the frame's pass goes into a new
    /// command encoder, then `also` adds its own work to the same encoder with the picture's
    /// buffer (packed RGBA8, `width` pixels a row from the top, as `picture.wgsl` writes it)
    /// and returns command buffers to submit before it (none, or a UI's uploads); then one
    /// submission. Nothing waits: the frame's GPU time comes back with a later frame
    /// ([`Drawn::gpu_ms`]).
    pub fn draw(
        &mut self,
        view: &View,
        picture: Picture,
        also: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::Buffer) -> Vec<wgpu::CommandBuffer>,
    ) -> Result<Drawn, GpuError> {
        let gpu = self.gpu;
        if !self.picture_fits(view) {
            return Err(GpuError::Runtime(format!(
                "a {} x {} picture is larger than this GPU's largest storage binding",
                view.width, view.height
            )));
        }
        let ring = self.draws % IN_FLIGHT;
        self.draws += 1;
        // The timestamps of the frame drawn IN_FLIGHT frames ago, if they are back; a slot
        // still being read back times nothing this frame.
        let free = match self.draw_times[ring].take() {
            Some(mapping) => match mapping.try_finish(gpu)? {
                Ok(bytes) => {
                    self.last_draw_ms = Some(gpu.pair_ms(&bytes).iter().sum());
                    true
                }
                Err(pending) => {
                    self.draw_times[ring] = Some(pending);
                    false
                }
            },
            None => true,
        };
        let frame = self.prepare(view, Output::Picture(picture), false)?;
        let timer = match free {
            true => frame.target.timer(gpu, TimerUse::Draw(ring), 1)?,
            false => None,
        };
        let submission = gpu.checked(GpuError::Runtime, || {
            let mut encoder = picture_encoder(gpu, &frame, view, timer.as_ref());
            let mut buffers = also(&mut encoder, &frame.target.output);
            buffers.push(encoder.finish());
            gpu.queue.submit(buffers)
        })?;
        self.holds = Some((view.clone(), picture));
        if let Some(t) = timer {
            self.draw_times[ring] = Some(super::Mapping::start(t.readback));
        }
        Ok(Drawn {
            submission,
            gpu_ms: self.last_draw_ms,
        })
    }

    /// Whether the picture buffer still holds `picture` of `view`, as the last frame of the
    /// picture stage drew it (so that a window whose panel alone changed can show it again
    /// with [`Renderer::draw_again`]).
    pub fn holds(&self, view: &View, picture: Picture) -> bool {
        matches!(&self.holds, Some((v, p)) if v == view && *p == picture)
    }

    /// [`Renderer::draw`] without the picture's pass: `also` gets the picture buffer as the
    /// last frame left it, which must be `view`'s ([`Renderer::holds`]). No GPU time is
    /// taken: [`Drawn::gpu_ms`] is the latest drawn frame's.
    pub fn draw_again(
        &mut self,
        view: &View,
        also: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::Buffer) -> Vec<wgpu::CommandBuffer>,
    ) -> Result<Drawn, GpuError> {
        let gpu = self.gpu;
        let Some(picture) = self.holds.as_ref().filter(|(v, _)| v == view).map(|h| h.1) else {
            return Err(GpuError::Runtime(
                "the picture buffer does not hold this view: draw it first".into(),
            ));
        };
        let frame = self.prepare(view, Output::Picture(picture), false)?;
        let submission = gpu.checked(GpuError::Runtime, || {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            let mut buffers = also(&mut encoder, &frame.target.output);
            buffers.push(encoder.finish());
            gpu.queue.submit(buffers)
        })?;
        Ok(Drawn {
            submission,
            gpu_ms: self.last_draw_ms,
        })
    }

    /// Whether `view`'s picture fits in one band: one storage binding, or what the tests
    /// allow a band.
    fn picture_fits(&self, view: &View) -> bool {
        let limit = self.gpu.binding_limit().min(self.picture_band_bytes);
        view.width as u64 * view.height as u64 * 4 <= limit
    }

    /// Encodes and submits one picture frame, copied into readback slot `slot` if given
    /// (else read from the output in pieces when it is finished), its costs summed and read
    /// back if `count`.
    fn submit_picture(
        &mut self,
        view: &View,
        picture: Picture,
        slot: Option<usize>,
        index: usize,
        count: bool,
    ) -> Result<InFlight, GpuError> {
        let gpu = self.gpu;
        // (A counted frame draws into the counted kernel's buffer, not the one held.)
        if !count {
            self.holds = None;
        }
        let frame = self.prepare(view, Output::Picture(picture), count)?;
        let staging = match slot {
            Some(slot) => Some(frame.target.staging(gpu, slot)?),
            None => None,
        };
        let sums = match count {
            true => Some(frame.target.sums_readback(gpu)?),
            false => None,
        };
        let timer = frame
            .target
            .timer(gpu, TimerUse::Slot(slot.unwrap_or(0)), 1)?;
        let start = Instant::now();
        gpu.checked(GpuError::Runtime, || {
            let mut encoder = picture_encoder(gpu, &frame, view, timer.as_ref());
            if let Some(staging) = &staging {
                let output = &frame.target.output;
                encoder.copy_buffer_to_buffer(output, 0, staging, 0, staging.size());
            }
            if let Some(sums) = &sums {
                encoder.copy_buffer_to_buffer(&frame.target.sums, 0, sums, 0, sums.size());
            }
            gpu.queue.submit([encoder.finish()]);
        })?;
        let in_flight = InFlight {
            index,
            width: view.width,
            height: view.height,
            costs: sums.map(super::Mapping::start),
            picture: match staging {
                Some(staging) => Readback::Slot(super::Mapping::start(staging)),
                None => Readback::Pieces(frame.target.output.clone()),
            },
            times: timer.map(|t| super::Mapping::start(t.readback)),
            start,
        };
        if !count {
            self.holds = Some((view.clone(), picture));
        }
        Ok(in_flight)
    }

    /// Checks `view`, compiles the kernel `output` needs (counted or not, as `count` asks of a
    /// picture; records are always counted) if it is the first frame of it, keeps the
    /// resources of the view's size, and writes the view's parameters.
    fn prepare(
        &mut self,
        view: &View,
        output: Output,
        count: bool,
    ) -> Result<Prepared<'_>, GpuError> {
        let marching = self.marching(view)?;
        let (gpu, workgroup) = (self.gpu, self.workgroup);
        let (bytes_per_pixel, band_bytes) = match output {
            Output::Records => (PIXEL_SIZE as u64, self.band_bytes),
            Output::Picture(_) => (4, self.picture_band_bytes),
        };
        let kernel = self.kernel(KernelUse::of(output, count))?;
        write_params(gpu, kernel, view);
        let (passes, scene, target) =
            kernel.target(gpu, view.width, view.height, bytes_per_pixel, band_bytes)?;
        if marching.prepass && passes.prepass.is_none() {
            return Err(GpuError::Runtime(
                "the view asks for the cone pre-pass, and the kernel has no `prepass` entry point"
                    .into(),
            ));
        }
        Ok(Prepared {
            passes,
            scene,
            target,
            marching,
            output,
            workgroup,
            count: count && matches!(output, Output::Picture(_)),
        })
    }

    /// The view's marching, once the view is checked against what the kernel was compiled
    /// for.
    fn marching(&self, view: &View) -> Result<Marching, GpuError> {
        view.validate()?;
        match &self.compiled {
            Some((lighting, method, program)) => {
                view.validate_for(program)?;
                if *lighting != view.lighting || *method != view.settings.method {
                    return Err(GpuError::CompiledFor {
                        compiled: (*lighting, *method),
                        asked: (view.lighting, view.settings.method),
                    });
                }
                Ok(Marching::new(program, view))
            }
            None => Ok(Marching::plain(view.settings)),
        }
    }

    /// The kernel of `use_`, compiled the first time it is asked for.
    fn kernel(&mut self, use_: KernelUse) -> Result<&mut StageKernel, GpuError> {
        if self.slot(use_).is_none() {
            if !self.generated {
                return Err(GpuError::Runtime(
                    "a renderer from WGSL renders full records only".into(),
                ));
            }
            let kernel = self.build_stage(use_, None)?;
            *self.slot(use_) = Some(kernel);
        }
        Ok(self.slot(use_).as_mut().expect("compiled above"))
    }

    fn slot(&mut self, use_: KernelUse) -> &mut Option<StageKernel> {
        match use_ {
            KernelUse::Records => &mut self.records,
            KernelUse::Picture => &mut self.picture,
            KernelUse::CountedPicture => &mut self.counted_picture,
        }
    }

    /// The generated kernel of `use_` for the Program this renderer was compiled for, or
    /// `text` in its place (WGSL with its interface, binding what it binds), counting the
    /// pipeline if made.
    fn build_stage(
        &mut self,
        use_: KernelUse,
        text: Option<&str>,
    ) -> Result<StageKernel, GpuError> {
        let Some((lighting, method, program)) = self.compiled.as_ref() else {
            return Err(GpuError::Runtime(
                "a generated kernel needs the renderer's Program".into(),
            ));
        };
        let kernel = kernel::emit_kernel(
            program,
            &KernelOptions {
                lighting: *lighting,
                method: *method,
                stage: use_.stage(),
                counts: use_ != KernelUse::Picture,
            },
        )?;
        // A variant's text is validated here, so that it compiles as the generated kernel
        // does (`generated_checks`), and timings compare like with like.
        let (source, module) = match text {
            Some(text) => (text, sdf_codegen::validate_wgsl(text)?),
            None => (kernel.source.as_str(), kernel.module),
        };
        let wgsl = naga_source(module);
        let (stage_kernel, made) = StageKernel::new(
            self.gpu,
            source,
            wgsl,
            kernel.scene.uniforms,
            kernel.scene.table.as_ref(),
        )?;
        self.pipelines += made as usize;
        Ok(stage_kernel)
    }
}

/// A new encoder with one picture frame's pass, timed by `timer` (resolved at its end) if
/// given; the frame's uniforms written.
fn picture_encoder(
    gpu: &Gpu,
    frame: &Prepared,
    view: &View,
    timer: Option<&super::Timer>,
) -> wgpu::CommandEncoder {
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    write_slots(gpu, frame, view);
    encode_pass(&mut encoder, frame, 0, true, timer.map(|t| (&t.queries, 0)));
    if let Some(t) = timer {
        t.resolve(&mut encoder);
    }
    encoder
}

/// Appends the RGB of RGBA pixels to `rgb`.
fn push_rgb(rgba: &[u8], rgb: &mut Vec<u8>) {
    rgb.extend(rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]));
}

/// A picture frame submitted and not yet read back.
struct InFlight {
    index: usize,
    width: u32,
    height: u32,
    /// The frame's sums being read back, where it is counted.
    costs: Option<super::Mapping>,
    picture: Readback,
    times: Option<super::Mapping>,
    start: Instant,
}

/// How a frame's picture comes back.
enum Readback {
    /// Copied whole into a readback buffer of its own, being mapped.
    Slot(super::Mapping),
    /// Read from the output buffer a piece at a time, once the frame is done.
    Pieces(wgpu::Buffer),
}

impl InFlight {
    fn finish(self, gpu: &Gpu) -> Result<GpuPicture, GpuError> {
        let mut rgb = Vec::with_capacity(3 * self.width as usize * self.height as usize);
        match self.picture {
            Readback::Slot(mapping) => mapping.finish_with(gpu, |rgba| push_rgb(rgba, &mut rgb))?,
            Readback::Pieces(output) => {
                gpu.read_in_pieces(&output, output.size(), READ_PIECE, |rgba| {
                    push_rgb(rgba, &mut rgb)
                })?
            }
        }
        let wall_ms = self.start.elapsed().as_secs_f64() * 1e3;
        let ms = match self.times {
            Some(t) => gpu.pair_ms(&t.finish(gpu)?).iter().sum(),
            None => wall_ms,
        };
        let sums = self.costs.map(|s| s.finish(gpu)).transpose()?;
        let size = (self.width, self.height);
        Ok(GpuPicture::read_back(gpu, size, rgb, (ms, wall_ms), sums))
    }
}

impl GpuPicture {
    /// A picture of `width` x `height` read back as `rgb`, its GPU and wall-clock ms, and
    /// its costs from the bytes of the frame's sums where it was counted.
    fn read_back(
        gpu: &Gpu,
        (width, height): (u32, u32),
        rgb: Vec<u8>,
        (ms, wall_ms): (f64, f64),
        sums: Option<Vec<u8>>,
    ) -> GpuPicture {
        let costs = sums.map(|bytes| {
            let (evaluations, primitive_evaluations, loops_cut) = costs_of(&bytes);
            FrameCosts {
                pixels: width as u64 * height as u64,
                evaluations,
                primitive_evaluations,
                loops_cut,
            }
        });
        GpuPicture {
            width,
            height,
            rgb,
            timing: Timing {
                ms,
                source: gpu.timing_source(),
                wall_ms,
            },
            costs,
        }
    }
}
