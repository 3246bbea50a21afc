//! The byte layouts the kernel shares with its host, as `#[repr(C)]` [`Pod`] structs: the
//! [`Frame`] uniform going in, the [`Pixel`] records and the trace record ([`TraceHeader`],
//! then [`TraceSample`]s) coming out, and the trace stage's [`TraceRayUniform`].
//!
//! WGSL aligns `vec3<f32>` to 16 bytes and rounds a struct up to its alignment; the structs
//! here spell that padding out as private fields, so that they have no implicit padding
//! (which `Pod` forbids) and their size is the WGSL struct's. The tests below compare every
//! member's offset and size, and every struct's size, with naga's layout of the validated
//! kernel. The bytes are the host's (little-endian on every GPU host wgpu runs on).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sdf_march::{self as march, Marching, Outcome, Ray, Sample, Trace, View};

/// `size_of::<Frame>()`: 128 bytes.
pub const FRAME_SIZE: usize = size_of::<Frame>();
/// `size_of::<Pixel>()`: 48 bytes.
pub const PIXEL_SIZE: usize = size_of::<Pixel>();
/// `size_of::<TileStart>()`: 12 bytes.
pub const TILE_START_SIZE: usize = size_of::<TileStart>();
/// `size_of::<TraceHeader>()`: where the trace record's samples start (48 bytes).
pub const TRACE_HEADER_SIZE: usize = size_of::<TraceHeader>();

/// WGSL `struct Frame`, at group 0, binding 0 of every stage: the camera, the light, the
/// resolution, the tile and the marching settings.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Frame {
    pub camera: [f32; 3],
    pub zoom: f32,
    /// The camera's basis ([`march::camera_basis`]), the same for every ray of the frame,
    /// so that no pixel computes it again.
    pub forward: [f32; 3],
    pub epsilon: f32,
    pub right: [f32; 3],
    pub max_dist: f32,
    pub up: [f32; 3],
    /// [`Marching::step_scale`].
    pub step_scale: f32,
    /// Towards the light, unit length.
    pub light: [f32; 3],
    /// [`Marching::threshold_slope`].
    pub threshold_slope: f32,
    pub resolution: [u32; 2],
    pub tile_origin: [u32; 2],
    pub tile_size: [u32; 2],
    pub max_steps: u32,
    /// [`sdf_march::Picture::code`] of the picture stage's output.
    pub picture: u32,
    /// 1 where rays start where their tile's cone reached ([`Marching::prepass`]).
    pub prepass: u32,
    /// [`Pass`](super::Pass) of this dispatch.
    pub pass_kind: u32,
    /// 1 where the picture stage sums the frame's costs (its binding 3 after the depth range).
    pub count: u32,
    /// 1 where the kernel watches for loops its driver cut (`loops_cut`): on CPU adapters,
    /// whose llvmpipe has a loop limit; a GPU skips the probe.
    pub probe_loops: u32,
}

impl Frame {
    /// The frame for one tile of `view`, marched as `marching` says.
    pub fn new(view: &View, marching: &Marching, tile: Tile) -> Frame {
        let s = &view.settings;
        let [right, up, forward] = march::camera_basis::<f32>(&view.camera);
        Frame {
            camera: view.camera.position.to_array(),
            zoom: view.camera.zoom,
            forward: forward.to_array(),
            epsilon: s.epsilon,
            right: right.to_array(),
            max_dist: s.max_dist,
            up: up.to_array(),
            step_scale: marching.step_scale,
            light: view.light_dir().to_array(),
            threshold_slope: marching.threshold_slope,
            resolution: [view.width, view.height],
            tile_origin: tile.origin,
            tile_size: tile.size,
            max_steps: s.max_steps,
            picture: 0,
            prepass: marching.prepass as u32,
            pass_kind: 0,
            count: 0,
            probe_loops: 0,
        }
    }
}

/// WGSL `struct Pixel`: one pixel of the compute stage's output, row by row over the tile.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Pixel {
    pub color: [f32; 3],
    pub t: f32,
    pub normal: [f32; 3],
    /// [`Outcome::code`].
    pub outcome: u32,
    /// Marching steps.
    pub steps: u32,
    /// Every evaluation of the scene.
    pub evaluations: u32,
    /// Every primitive formula and bound test the evaluations ran.
    pub primitive_evaluations: u32,
    /// 1 where the driver ended the loops of this pixel, or of its tile's cone, early
    /// (llvmpipe's limit of 65,535 loop iterations a SIMD vector of invocations, the kernel's
    /// `loops_cut`): the record is then not what the kernel computes.
    pub loops_cut: u32,
}

impl Pixel {
    /// The record as the CPU mirror's pixel.
    pub fn decode(&self) -> Result<march::Pixel<f32>, BadOutcome> {
        Ok(march::Pixel {
            color: Vec3::from_array(self.color),
            ray: Ray {
                outcome: outcome(self.outcome)?,
                t: self.t,
                steps: self.steps,
            },
            normal: Vec3::from_array(self.normal),
            evaluations: self.evaluations,
        })
    }
}

/// WGSL `struct TileStart`: where the rays of one tile start, from the cone pre-pass, and
/// the evaluations its cone spent.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TileStart {
    pub t: f32,
    pub evaluations: u32,
    pub primitive_evaluations: u32,
}

/// WGSL `struct TraceOut` before its `samples` array: how the traced ray ended, and the ray.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TraceHeader {
    /// [`Outcome::code`].
    pub outcome: u32,
    pub steps: u32,
    pub t: f32,
    /// Where the march started (the cone pre-pass's reach, or 0).
    pub start: f32,
    pub origin: [f32; 3],
    _pad1: u32,
    pub dir: [f32; 3],
    _pad2: u32,
}

/// One element of `TraceOut.samples`, a `vec2<f32>`: where the ray was and what it read.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TraceSample {
    pub t: f32,
    pub d: f32,
}

/// WGSL `struct TraceRay`, the trace stage's uniform at group 0, binding 2: an explicit ray,
/// or (`from_pixel` 1) the ray of pixel `frame.tile_origin`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TraceRayUniform {
    pub origin: [f32; 3],
    pub from_pixel: u32,
    pub dir: [f32; 3],
    _pad: u32,
}

impl TraceRayUniform {
    pub fn new(ray: TraceRay) -> TraceRayUniform {
        let (origin, dir, from_pixel) = match ray {
            TraceRay::Pixel(..) => (Vec3::ZERO, Vec3::ZERO, 1),
            TraceRay::Ray { origin, dir } => (origin, dir, 0),
        };
        TraceRayUniform {
            origin: origin.to_array(),
            from_pixel,
            dir: dir.to_array(),
            _pad: 0,
        }
    }
}

/// The pixels one dispatch covers: `size` pixels from `origin` (the top-left one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub origin: [u32; 2],
    pub size: [u32; 2],
}

/// The ray of the trace kernel: one pixel of the view, or an explicit origin and direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TraceRay {
    Pixel(u32, u32),
    Ray { origin: Vec3, dir: Vec3 },
}

/// The bytes of [`Frame::new`].
pub fn frame_bytes(view: &View, marching: &Marching, tile: Tile) -> Vec<u8> {
    bytemuck::bytes_of(&Frame::new(view, marching, tile)).to_vec()
}

/// The bytes of [`TraceRayUniform::new`]. For [`TraceRay::Pixel`] the pixel is the frame's
/// tile origin.
pub fn trace_ray_bytes(ray: TraceRay) -> Vec<u8> {
    bytemuck::bytes_of(&TraceRayUniform::new(ray)).to_vec()
}

/// Why the kernel's output could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the kernel wrote an outcome code {0}, which is none of hit (0), miss (1), limit (2)")]
pub struct BadOutcome(pub u32);

fn outcome(code: u32) -> Result<Outcome, BadOutcome> {
    Outcome::from_code(code).ok_or(BadOutcome(code))
}

/// The trace record: the ray, how it ended and its samples (the bytes need not be aligned;
/// there must be at least [`TRACE_HEADER_SIZE`] of them).
pub fn decode_trace(bytes: &[u8]) -> Result<Trace<f32>, BadOutcome> {
    let (header, samples) = bytes.split_at(TRACE_HEADER_SIZE);
    let header: TraceHeader = bytemuck::pod_read_unaligned(header);
    let ray = Ray {
        outcome: outcome(header.outcome)?,
        steps: header.steps,
        t: header.t,
    };
    let samples = samples
        .chunks_exact(size_of::<TraceSample>())
        .take(ray.steps as usize)
        .map(|b| {
            let s: TraceSample = bytemuck::pod_read_unaligned(b);
            Sample { t: s.t, d: s.d }
        })
        .collect();
    Ok(Trace {
        origin: Vec3::from_array(header.origin),
        dir: Vec3::from_array(header.dir),
        start: header.start,
        ray,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use std::mem::{offset_of, size_of_val};

    use naga::proc::Layouter;
    use naga::{ArraySize, Module, TypeInner};
    use sdf_march::Lighting;

    use super::*;
    use crate::kernel::{KernelOptions, Stage, emit_kernel};

    /// (name, offset, size) of each member.
    type Members = Vec<(String, u32, u32)>;

    /// The members of `$ty` named (its padding left out), and its size.
    macro_rules! rust_layout {
        ($ty:ty { $($field:ident),* $(,)? }) => {{
            let zero = <$ty as Zeroable>::zeroed();
            let members: Members = vec![$((
                stringify!($field).to_string(),
                offset_of!($ty, $field) as u32,
                size_of_val(&zero.$field) as u32,
            )),*];
            (members, size_of::<$ty>() as u32)
        }};
    }

    /// The members of WGSL struct `name` in `module` as naga lays them out, and its size.
    fn wgsl_layout(module: &Module, name: &str) -> (Members, u32) {
        let mut layouter = Layouter::default();
        layouter
            .update(module.to_ctx())
            .expect("the kernel lays out");
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("the kernel declares struct {name}"));
        let TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is a struct");
        };
        assert_eq!(layouter[handle].size, *span, "{name}");
        let members = members
            .iter()
            .map(|m| {
                let name = m.name.clone().expect("members are named");
                (name, m.offset, layouter[m.ty].size)
            })
            .collect();
        (members, *span)
    }

    fn module(stage: Stage) -> Module {
        let program = sdf_dsl::lower(&sdf_dsl::prelude::sphere(1.0)).expect("lowers");
        let options = KernelOptions {
            stage,
            lighting: Lighting::default(),
            ..KernelOptions::default()
        };
        emit_kernel(&program, &options).expect("emits").module
    }

    /// The Rust layout of `Frame`, member by member, which every stage's `Frame` must match.
    fn frame_layout() -> (Members, u32) {
        rust_layout!(Frame {
            camera,
            zoom,
            forward,
            epsilon,
            right,
            max_dist,
            up,
            step_scale,
            light,
            threshold_slope,
            resolution,
            tile_origin,
            tile_size,
            max_steps,
            picture,
            prepass,
            pass_kind,
            count,
            probe_loops,
        })
    }

    #[test]
    fn frame_and_pixel_are_laid_out_as_in_the_kernel() {
        for stage in [Stage::Compute, Stage::Picture, Stage::Fragment] {
            let m = module(stage);
            let frame = frame_layout();
            assert_eq!(frame, wgsl_layout(&m, "Frame"), "{stage:?}");
            assert_eq!(frame.1 as usize, FRAME_SIZE);
            let pixel = rust_layout!(Pixel {
                color,
                t,
                normal,
                outcome,
                steps,
                evaluations,
                primitive_evaluations,
                loops_cut,
            });
            assert_eq!(pixel, wgsl_layout(&m, "Pixel"), "{stage:?}");
            assert_eq!(pixel.1 as usize, PIXEL_SIZE);
            if stage != Stage::Fragment {
                let start = rust_layout!(TileStart {
                    t,
                    evaluations,
                    primitive_evaluations
                });
                assert_eq!(start, wgsl_layout(&m, "TileStart"), "{stage:?}");
            }
        }
    }

    #[test]
    fn the_trace_records_are_laid_out_as_in_the_kernel() {
        let m = module(Stage::Trace);
        let frame = frame_layout();
        assert_eq!(frame, wgsl_layout(&m, "Frame"));
        let ray = rust_layout!(TraceRayUniform {
            origin,
            from_pixel,
            dir
        });
        assert_eq!(ray, wgsl_layout(&m, "TraceRay"));
        // TraceOut is the header, then the samples from the header's size on.
        let (mut out, _) = wgsl_layout(&m, "TraceOut");
        let (name, samples_at, _) = out.pop().expect("TraceOut has members");
        assert_eq!(name, "samples");
        let (header, size) = rust_layout!(TraceHeader {
            outcome,
            steps,
            t,
            start,
            origin,
            dir
        });
        assert_eq!(header, out);
        assert_eq!(samples_at, size);
        assert_eq!(size as usize, TRACE_HEADER_SIZE);
        let samples = m
            .types
            .iter()
            .find_map(|(_, t)| match t.inner {
                TypeInner::Array {
                    size: ArraySize::Dynamic,
                    stride,
                    ..
                } => Some(stride),
                _ => None,
            })
            .expect("the samples are a runtime-sized array");
        assert_eq!(samples as usize, size_of::<TraceSample>());
        assert_eq!(
            rust_layout!(TraceSample { t, d }).0,
            [("t".to_string(), 0, 4), ("d".to_string(), 4, 4)]
        );
    }

    #[test]
    fn records_round_trip() {
        let view = View::sized(8, 6);
        let marching = Marching::new(
            &sdf_dsl::lower(&sdf_dsl::prelude::sphere(1.0)).expect("lowers"),
            &view,
        );
        let tile = Tile {
            origin: [2, 3],
            size: [4, 1],
        };
        let bytes = frame_bytes(&view, &marching, tile);
        assert_eq!(bytes.len(), FRAME_SIZE);
        let frame: Frame = bytemuck::pod_read_unaligned(&bytes);
        assert_eq!(frame.resolution, [8, 6]);
        assert_eq!(frame.tile_origin, [2, 3]);
        assert_eq!(frame.max_steps, view.settings.max_steps);
        // Unaligned input decodes, and an unknown outcome is an error.
        let record = Pixel {
            color: [0.5, 0.25, 1.0],
            t: 2.0,
            normal: [0.0, 1.0, 0.0],
            outcome: Outcome::Limit.code(),
            steps: 7,
            evaluations: 9,
            primitive_evaluations: 90,
            loops_cut: 0,
        };
        let mut bytes = vec![0u8];
        bytes.extend_from_slice(bytemuck::bytes_of(&record));
        // (Records are read from unaligned bytes, as the renderer reads them.)
        let read: Pixel = bytemuck::pod_read_unaligned(&bytes[1..]);
        let pixel = read.decode().expect("decodes");
        assert_eq!(pixel.ray.outcome, Outcome::Limit);
        assert_eq!(
            (pixel.ray.t, pixel.ray.steps, pixel.evaluations),
            (2.0, 7, 9)
        );
        let bad = Pixel {
            outcome: 5,
            ..record
        };
        assert_eq!(bad.decode(), Err(BadOutcome(5)));
    }
}
