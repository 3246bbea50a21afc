//! The raymarch kernel: a WGSL compute shader into which a scene's functions are spliced.
//!
//! It mirrors `sdf_dsl::march` line for line (camera, loop, normals, shading, constants), so
//! that the CPU can recompute any pixel. Camera, light, resolution, the tile and the marching
//! settings arrive in the [`Frame`] uniform, never in the scene's code, so changing them
//! needs no new shader. What the lighting does not ask for (normals for `basic`, shadows,
//! occlusion, the gradient) is not printed at all.
//!
//! Every division and square root is guarded (`safe_normalize`, `max(t, epsilon)`): WGSL lets
//! implementations assume that no value is NaN or infinite, so non-finite values are found on
//! the CPU after readback, never tested for in the shader.

mod layout;
mod template;

pub use layout::{
    BadOutcome, FRAME_SIZE, PIXEL_SIZE, TRACE_HEADER_SIZE, Tile, TraceRay, decode_pixels,
    decode_trace, frame_bytes, trace_ray_bytes,
};

use sdf_dsl::Program;
use sdf_dsl::march::{Lighting, Method};

use crate::wgsl::{SceneWgsl, WgslOptions, emit_scene};
use crate::{CodegenError, validate_wgsl};

/// The threads of one workgroup, as (x, y): one thread per pixel.
pub const WORKGROUP: [u32; 2] = [8, 8];

/// Which shader to print around the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Stage {
    /// A compute kernel rendering a tile of pixels into `Pixel` records.
    #[default]
    Compute,
    /// The trace variant: one ray, every sample recorded.
    Trace,
    /// A vertex and fragment pair drawing a full-screen triangle: the shaded colour of each
    /// fragment, for any WebGPU or wgpu render pass.
    Fragment,
}

/// Which kernel to print.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct KernelOptions {
    pub lighting: Lighting,
    pub method: Method,
    pub stage: Stage,
}

/// A validated kernel and what its host needs to know.
#[derive(Clone, Debug, PartialEq)]
pub struct Kernel {
    pub source: String,
    /// The entry point (`main` for compute stages; `vs_main` for the fragment stage's vertex
    /// shader, whose fragment shader is `fs_main`).
    pub entry: &'static str,
    /// The scene's functions inside it (with their parameter uniform, if any).
    pub scene: SceneWgsl,
}

/// Prints the raymarch kernel of `program` and validates it with naga.
pub fn emit_kernel(program: &Program, options: &KernelOptions) -> Result<Kernel, CodegenError> {
    let scene = emit_scene(
        program,
        &WgslOptions {
            prefix: "scene_".into(),
            gradient: options.lighting.normals == sdf_dsl::march::NormalMethod::Gradient,
            ..WgslOptions::default()
        },
    )?;
    let source = template::kernel(&scene, options);
    validate_wgsl(&source)?;
    Ok(Kernel {
        source,
        entry: match options.stage {
            Stage::Fragment => "vs_main",
            Stage::Compute | Stage::Trace => "main",
        },
        scene,
    })
}
