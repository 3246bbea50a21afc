//! The CPU raymarcher: the chapter's camera, loop and shading on the Program, in f32 and f64.
//!
//! This is the mirror of the GPU kernel (`sdf_codegen::kernel`): the same camera, loop,
//! normals, shading and constants ([`constants`]), so that every GPU pixel can be compared
//! with a CPU one.
//!
//! - Camera: `getRayDir(uv, camPos, lookAt, zoom)` with world up (0, 1, 0); pixel (x, y)
//!   counts from the top-left, and `uv = (fragCoord - 0.5 resolution) / resolution.y` with
//!   GLSL's bottom-left `fragCoord = (x + 0.5, height - y - 0.5)`, so +y in uv is up.
//! - Loop ([`Method::Sphere`]): `t = 0`; up to `max_steps` times: `d = sdf(ro + rd t)`; hit
//!   if `d < epsilon`, miss if `t > max_dist`, else `t += d`. Running out of steps is the
//!   third outcome. The over-relaxed methods ([`Method::Relaxed`], [`Method::Adaptive`], the
//!   default) keep the three outcomes and refine their hits, and test the maximum distance
//!   before the hit (an over-relaxed step may land well past it); see [`Method`].
//! - Shading: see [`Shading`] and [`shade`].

mod float;
mod loops;
mod picture;
pub mod prepass;
mod render;
mod settings;
pub mod shade;
mod view;

pub use float::{Float, TINY};
pub use loops::march;
pub use picture::Picture;
pub use render::{Field, Tapes, pixel, render, render_with_progress, trace, trace_pixel};
pub use settings::{MAX_SIDE, MAX_STEPS, MarchSettings, Marching, Method};
pub use shade::{Lighting, NormalMethod, Shading, Shadows};
pub use view::{View, ViewError, camera_basis, default_light, pixel_uv, ray_dir};

/// The constants the shading pins; the GPU kernel prints these same values.
pub mod constants {
    /// Step of the central-difference and tetrahedron normals.
    pub const NORMAL_STEP: f32 = 0.001;
    pub const AMBIENT: f32 = 0.1;
    pub const DIFFUSE: f32 = 0.8;
    pub const SPECULAR: f32 = 0.5;
    /// Shadow rays start this many epsilons off the surface, along the normal.
    pub const SHADOW_OFFSET: f32 = 10.0;
    /// Penumbra sharpness of soft shadows (Quilez's `k`).
    pub const SOFT_SHADOW_K: f32 = 8.0;
    /// Ambient occlusion: samples along the normal at `AO_START + AO_SPAN i / (AO_SAMPLES-1)`.
    pub const AO_SAMPLES: u32 = 5;
    pub const AO_START: f32 = 0.01;
    pub const AO_SPAN: f32 = 0.12;
    /// Each further sample weighs this much less.
    pub const AO_FALLOFF: f32 = 0.95;
    pub const AO_STRENGTH: f32 = 3.0;
    /// The basic shading's grey: `1 - BASIC_FADE t`.
    pub const BASIC_FADE: f32 = 0.1;
    /// The over-relaxation factor of the `relaxed` method (Keinert et al. 2014 use 1.2 to 1.6).
    pub const OMEGA: f32 = 1.6;
    /// The most secant steps a refinement takes (it decides between a hit and a graze after).
    pub const REFINE_STEPS: u32 = 4;
    /// A refinement step moves at most this many times the distance read.
    pub const REFINE_REACH: f32 = 32.0;
    /// Refinement stops once the distance read is below this fraction of ε.
    pub const REFINE_TOLERANCE: f32 = 0.0625;
    /// The adaptive method's factor: this share of the largest safe one, at most `OMEGA_MAX`.
    pub const ADAPTIVE_SAFETY: f32 = 0.95;
    pub const OMEGA_MAX: f32 = 2.5;
    /// The pixel footprint, where the over-relaxed methods start refining, is
    /// `max(ε, min(CONE · θ · t, CONE_CAP ε))`, θ the angle one pixel spans: two pixels, but
    /// never more than 100 ε, so that far surfaces are still refined from near them. (Half a
    /// pixel, as first chosen, starts the refinement so late in large images that the saving
    /// over the chapter's loop fell from 35% at 96 x 72 to 25% at 960 x 720; two pixels keep
    /// it above 30%, with no false hits; docs/ACCURACY.md.)
    pub const CONE: f32 = 2.0;
    pub const CONE_CAP: f32 = 100.0;
    /// A graze is crossed in steps of at least this share of the footprint: half a pixel.
    /// (A whole footprint steps over sub-pixel corners of distorted solids that the
    /// reference sees the ray clip.)
    pub const GRAZE_STEP: f32 = 0.25;
    /// The cone pre-pass marches one cone per tile of `PREPASS_TILE` x `PREPASS_TILE`
    /// pixels (the kernel's workgroup).
    pub const PREPASS_TILE: u32 = 8;
    /// The cone stops where its width takes more than this share of the distance read on its
    /// axis: its steps would then be barely longer than the rays' own.
    pub const PREPASS_STOP: f32 = 0.5;
    /// The cone's spread is multiplied by this, and `PREPASS_SLACK` added, to cover the
    /// rounding of the rays' directions (a few ulps each).
    pub const PREPASS_WIDEN: f32 = 1.001;
    pub const PREPASS_SLACK: f32 = 1e-6;
}

/// How a ray ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    Hit,
    Miss,
    /// The step budget ran out first.
    Limit,
}

impl Outcome {
    /// The code the GPU kernel writes.
    pub fn code(self) -> u32 {
        match self {
            Outcome::Hit => 0,
            Outcome::Miss => 1,
            Outcome::Limit => 2,
        }
    }
    pub fn from_code(code: u32) -> Option<Outcome> {
        [Outcome::Hit, Outcome::Miss, Outcome::Limit]
            .get(code as usize)
            .copied()
    }
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Hit => "hit",
            Outcome::Miss => "miss",
            Outcome::Limit => "limit",
        }
    }
}

/// One sample of a ray's march: where it was and the distance it read there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<F = f32> {
    pub t: F,
    pub d: F,
}

/// The end of a march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray<F = f32> {
    pub outcome: Outcome,
    pub t: F,
    /// Marching steps (SDF evaluations of the loop).
    pub steps: u32,
}

/// One ray's whole march.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace<F: Float = f32> {
    pub origin: F::V3,
    pub dir: F::V3,
    /// Where the march started: 0, or where the pixel's tile's cone pre-pass reached.
    pub start: F,
    pub ray: Ray<F>,
    pub samples: Vec<Sample<F>>,
}

/// What one pixel of a render holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel<F: Float = f32> {
    /// Unclamped; [`Render::rgb8`] clamps.
    pub color: F::V3,
    pub ray: Ray<F>,
    /// The shading normal (zero on misses and with [`Shading::Basic`]).
    pub normal: F::V3,
    /// Every SDF evaluation for this pixel: marching, normals, colour, shadows, occlusion.
    pub evaluations: u32,
}

/// A rendered image, rows from the top.
#[derive(Clone, Debug)]
pub struct Render<F: Float = f32> {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Pixel<F>>,
    /// The evaluations of the cone pre-pass, which the pixels share (not in their own
    /// counts).
    pub prepass_evaluations: u64,
    /// Primitive evaluations of the whole render, the pre-pass's included: every primitive
    /// formula and every bound test that ran (`None` where they were not counted: a GPU
    /// kernel from WGSL written elsewhere counts none).
    pub primitive_evaluations: Option<u64>,
    /// Whether the field was evaluated pruned (the scene has groups and the settings allow).
    pub pruned: bool,
    /// The pixels, row by row from the top left, whose loops the GPU's driver ended early, in
    /// increasing order: llvmpipe ends every loop of a SIMD vector of invocations once they
    /// have iterated 65,535 times in all, which long walks of big groups reach. Their records
    /// are not what the kernel computes. Empty on the CPU.
    pub loops_cut: Vec<u32>,
}

impl<F: Float> Render<F> {
    pub fn pixel(&self, x: u32, y: u32) -> &Pixel<F> {
        &self.pixels[(y * self.width + x) as usize]
    }

    /// Whether the driver ended the loops of pixel (x, y) early ([`Render::loops_cut`]).
    pub fn loops_cut(&self, x: u32, y: u32) -> bool {
        self.loops_cut.binary_search(&(y * self.width + x)).is_ok()
    }

    /// Mean primitive evaluations per pixel, the pre-pass's shared out, where counted.
    pub fn primitive_evaluations_per_pixel(&self) -> Option<f64> {
        self.primitive_evaluations
            .map(|n| n as f64 / self.pixels.len().max(1) as f64)
    }

    /// Every evaluation of the frame: the pixels' and the pre-pass's.
    pub fn evaluations(&self) -> u64 {
        let own: u64 = self.pixels.iter().map(|p| p.evaluations as u64).sum();
        own + self.prepass_evaluations
    }

    /// Mean evaluations per pixel, the pre-pass's shared out.
    pub fn evaluations_per_pixel(&self) -> f64 {
        self.evaluations() as f64 / self.pixels.len().max(1) as f64
    }
}
