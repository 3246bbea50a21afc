//! The raymarch kernel: a WGSL compute shader into which a scene's functions are spliced.
//!
//! It mirrors `sdf_march` line for line (camera, loop, normals, shading, constants), so
//! that the CPU can recompute any pixel. Camera, light, resolution, the tile and the marching
//! settings arrive in the [`Frame`] uniform, never in the scene's code, so changing them
//! needs no new shader. What the lighting does not ask for (normals for `basic`, shadows,
//! occlusion, the gradient) is not printed at all.
//!
//! Every division and square root is guarded (`safe_normalize`, `max(t, epsilon)`): WGSL lets
//! implementations assume that no value is NaN or infinite, so non-finite values are found on
//! the CPU after readback, never tested for in the shader.
//!
//! The kernel's static parts are the `.wgsl` files of this module, composed by option in
//! `template.rs` after a `const` prelude printed from `sdf_march::constants`; the byte
//! layouts it shares with the host are the `Pod` structs of `layout.rs`. The point sampler
//! ([`emit_sampler`]) is here too. Every kernel comes with the `naga::Module` that validated
//! it, which the host hands to wgpu as it is.

mod layout;
mod template;

pub use layout::{
    BadOutcome, FRAME_SIZE, Frame, PIXEL_SIZE, Pixel, TILE_START_SIZE, TRACE_HEADER_SIZE, Tile,
    TileStart, TraceHeader, TraceRay, TraceRayUniform, TraceSample, decode_trace, frame_bytes,
    trace_ray_bytes,
};

use sdf_dsl::Program;
use sdf_march::{Lighting, Method};

use crate::wgsl::{SceneWgsl, TableBinding, WgslOptions, emit_scene};
use crate::{CodegenError, validate_wgsl};

/// The threads of one workgroup, as (x, y): one thread per pixel.
pub const WORKGROUP: [u32; 2] = [8, 8];

/// The point sampler's threads per workgroup, one per point.
pub const SAMPLE_WORKGROUP: u32 = 64;
/// The point sampler's workgroups per row of its two-dimensional dispatch (the limit per
/// dimension is 65,535): point `i` is thread `i % (SAMPLE_ROW * SAMPLE_WORKGROUP)` of row
/// `i / (SAMPLE_ROW * SAMPLE_WORKGROUP)`.
pub const SAMPLE_ROW: u32 = 1024;

/// Which shader to print around the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Stage {
    /// A compute kernel rendering a band of pixels into full `Pixel` records.
    #[default]
    Compute,
    /// The same kernel writing the 8-bit picture of each pixel instead (`sdf_march::Picture`).
    Picture,
    /// The trace variant: one ray, every sample recorded.
    Trace,
    /// A vertex and fragment pair drawing a full-screen triangle: the shaded colour of each
    /// fragment, for any WebGPU or wgpu render pass.
    Fragment,
}

/// What one dispatch of the compute and picture stages does (`frame.pass`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Pass {
    /// Every pixel of the band.
    Pixels = 0,
    /// The cone pre-pass (its own entry point, `prepass`): one thread per tile of the image.
    Prepass = 1,
    /// The depth picture's second pass: depths to greys.
    Depth = 2,
}

/// Which kernel to print (by default the compute stage of the default lighting and method,
/// counting its costs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct KernelOptions {
    pub lighting: Lighting,
    pub method: Method,
    pub stage: Stage,
    /// Count every evaluation and primitive evaluation (the records' costs, and the picture
    /// stage's sums where `frame.count` asks). A kernel without the counters reports 0 for
    /// both and runs faster: on a pruned scene every bound test would add to a counter, and
    /// a counted evaluation is never dead code, so that the colour's walk ran even where its
    /// distance was not used. The renderer draws uncounted pictures with one.
    pub counts: bool,
}

impl Default for KernelOptions {
    fn default() -> KernelOptions {
        KernelOptions {
            lighting: Lighting::default(),
            method: Method::default(),
            stage: Stage::default(),
            counts: true,
        }
    }
}

/// A validated kernel and what its host needs to know.
#[derive(Clone)]
pub struct Kernel {
    pub source: String,
    /// The entry point (`main` for compute stages; `vs_main` for the fragment stage's vertex
    /// shader, whose fragment shader is `fs_main`).
    pub entry: &'static str,
    /// The scene's functions inside it (with their parameter uniform, if any).
    pub scene: SceneWgsl,
    /// `source` as naga parsed and validated it: what wgpu compiles
    /// (`wgpu::ShaderSource::Naga`), so that the text is not parsed again.
    pub module: naga::Module,
}

impl std::fmt::Debug for Kernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Kernel")
            .field("source", &self.source)
            .field("entry", &self.entry)
            .field("scene", &self.scene)
            .finish_non_exhaustive()
    }
}

/// Kernels are equal when their text is (the module is parsed from it).
impl PartialEq for Kernel {
    fn eq(&self, other: &Kernel) -> bool {
        (&self.source, self.entry, &self.scene) == (&other.source, other.entry, &other.scene)
    }
}

/// Where the compute, picture and trace kernels and the sampler read the scene's table: a
/// storage buffer beside the parameters (the fragment stage does not prune).
pub const SCENE_TABLE: TableBinding = TableBinding::Storage {
    group: 1,
    binding: 1,
};

/// Prints the raymarch kernel of `program` and validates it with naga.
pub fn emit_kernel(program: &Program, options: &KernelOptions) -> Result<Kernel, CodegenError> {
    // The fragment stage (the page, which binds the frame and the parameters only)
    // evaluates the whole Program, unpruned: its table would be constants, and lavapipe took
    // minutes and gigabytes to compile their dynamic indexing. The compute, picture and trace
    // stages and the sampler prune, and cross-check.
    let unpruned;
    let program = match options.stage {
        Stage::Fragment => {
            unpruned = program.without_groups();
            &unpruned
        }
        Stage::Compute | Stage::Picture | Stage::Trace => program,
    };
    let scene = emit_scene(
        program,
        &WgslOptions {
            prefix: "scene_".into(),
            gradient: options.lighting.normals == sdf_march::NormalMethod::Gradient,
            table: SCENE_TABLE,
            count: options.counts,
            near: true,
            ..WgslOptions::default()
        },
    )?;
    // By the unpruned count, so that a scene's pruned and unpruned kernels compute the normal
    // alike: drivers may round the two forms differently (fused multiply-adds).
    let unrolled = program.primitives() <= template::UNROLLED_UP_TO;
    let source = template::kernel(&scene, options, unrolled);
    let module = validate_wgsl(&source)?;
    Ok(Kernel {
        source,
        entry: match options.stage {
            Stage::Fragment => "vs_main",
            Stage::Compute | Stage::Picture | Stage::Trace => "main",
        },
        scene,
        module,
    })
}

/// Prints the point sampler of `program` and validates it with naga: a compute kernel (entry
/// point `main`, [`SAMPLE_WORKGROUP`] threads a workgroup, rows of [`SAMPLE_ROW`]
/// workgroups) writing `distances[i] = sdf(points[i].xyz)`, with `points: array<vec4<f32>>`
/// at group 0, binding 0 and `distances: array<f32>` at binding 1.
pub fn emit_sampler(program: &Program) -> Result<Kernel, CodegenError> {
    let scene = emit_scene(
        program,
        &WgslOptions {
            prefix: "scene_".into(),
            table: SCENE_TABLE,
            ..WgslOptions::default()
        },
    )?;
    let source = template::sampler(&scene);
    let module = validate_wgsl(&source)?;
    Ok(Kernel {
        source,
        entry: "main",
        scene,
        module,
    })
}
