//! The byte layouts the kernel shares with its host: the `Frame` uniform going in, the
//! `Pixel` records and the trace record coming out. WGSL aligns `vec3<f32>` to 16 bytes;
//! every struct here is laid out so that a `vec3` is followed by one 4-byte scalar.

use glam::Vec3;
use sdf_dsl::march::{Marching, Outcome, Pixel, Ray, Sample, Trace, View};

/// `struct Frame` (see the kernel's header comment for the fields).
pub const FRAME_SIZE: usize = 96;
/// `struct Pixel`: colour, t, normal, outcome, steps, evaluations, padding to 16 bytes.
pub const PIXEL_SIZE: usize = 48;
/// `struct TraceOut` before its `samples` array of `vec2<f32>` (t, d).
pub const TRACE_HEADER_SIZE: usize = 48;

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

struct Writer(Vec<u8>);

impl Writer {
    fn f32(&mut self, v: f32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn vec3(&mut self, v: Vec3) -> &mut Self {
        self.f32(v.x).f32(v.y).f32(v.z)
    }
}

/// The `Frame` uniform for one tile of `view`, marched as `marching` says.
pub fn frame_bytes(view: &View, marching: &Marching, tile: Tile) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(FRAME_SIZE));
    let s = &view.settings;
    w.vec3(view.camera.position)
        .f32(view.camera.zoom)
        .vec3(view.camera.look_at)
        .f32(s.epsilon)
        .vec3(view.light_dir())
        .f32(s.max_dist)
        .u32(view.width)
        .u32(view.height)
        .u32(tile.origin[0])
        .u32(tile.origin[1])
        .u32(tile.size[0])
        .u32(tile.size[1])
        .u32(s.max_steps)
        .f32(marching.step_scale)
        .f32(marching.threshold_slope)
        .u32(0)
        .u32(0)
        .u32(0);
    debug_assert_eq!(w.0.len(), FRAME_SIZE);
    w.0
}

/// The trace kernel's `TraceRay` uniform (32 bytes). For [`TraceRay::Pixel`] the pixel is the
/// frame's tile origin.
pub fn trace_ray_bytes(ray: TraceRay) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(32));
    match ray {
        TraceRay::Pixel(..) => w.vec3(Vec3::ZERO).u32(1).vec3(Vec3::ZERO).u32(0),
        TraceRay::Ray { origin, dir } => w.vec3(origin).u32(0).vec3(dir).u32(0),
    };
    w.0
}

fn f32_at(b: &[u8], offset: usize) -> f32 {
    f32::from_le_bytes(b[offset..offset + 4].try_into().expect("4 bytes"))
}
fn u32_at(b: &[u8], offset: usize) -> u32 {
    u32::from_le_bytes(b[offset..offset + 4].try_into().expect("4 bytes"))
}
fn vec3_at(b: &[u8], offset: usize) -> Vec3 {
    Vec3::new(
        f32_at(b, offset),
        f32_at(b, offset + 4),
        f32_at(b, offset + 8),
    )
}

/// Why the kernel's output could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the kernel wrote an outcome code {0}, which is none of hit (0), miss (1), limit (2)")]
pub struct BadOutcome(pub u32);

/// The `Pixel` records of a tile, in order.
pub fn decode_pixels(bytes: &[u8]) -> Result<Vec<Pixel<f32>>, BadOutcome> {
    bytes
        .chunks_exact(PIXEL_SIZE)
        .map(|b| {
            let code = u32_at(b, 28);
            Ok(Pixel {
                color: vec3_at(b, 0),
                ray: Ray {
                    outcome: Outcome::from_code(code).ok_or(BadOutcome(code))?,
                    t: f32_at(b, 12),
                    steps: u32_at(b, 32),
                },
                normal: vec3_at(b, 16),
                evaluations: u32_at(b, 36),
            })
        })
        .collect()
}

/// The trace record: the ray, how it ended and its samples.
pub fn decode_trace(bytes: &[u8]) -> Result<Trace<f32>, BadOutcome> {
    let code = u32_at(bytes, 0);
    let ray = Ray {
        outcome: Outcome::from_code(code).ok_or(BadOutcome(code))?,
        steps: u32_at(bytes, 4),
        t: f32_at(bytes, 8),
    };
    let samples = bytes[TRACE_HEADER_SIZE..]
        .chunks_exact(8)
        .take(ray.steps as usize)
        .map(|b| Sample {
            t: f32_at(b, 0),
            d: f32_at(b, 4),
        })
        .collect();
    Ok(Trace {
        origin: vec3_at(bytes, 16),
        dir: vec3_at(bytes, 32),
        ray,
        samples,
    })
}
