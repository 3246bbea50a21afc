//! Runs SDF scenes. One dependency for users: the scene language ([`dsl`], with its prelude
//! re-exported here), the WGSL backend ([`codegen`]), the [`sdf!`] macro, and [`glam`], whose
//! vectors the evaluators take.
//!
//! ```
//! use sdf_runtime::prelude::*;
//!
//! let program = lower(&(sphere(1.0) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.2, 0.0, 0.0)))).unwrap();
//! let wgsl = sdf_runtime::codegen::emit_scene(&program, &Default::default()).unwrap();
//! assert!(wgsl.source.contains("fn sdf("));
//! ```
//!
//! Scenes can also be embedded with [`sdf!`], checked while rustc compiles:
//!
//! ```
//! use sdf_runtime::prelude::*;
//!
//! let embedded: EmbeddedScene<_> = sdf_runtime::sdf! {
//!     let r = param(0.8);
//!     sphere(r) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.2, 0.0, 0.0))
//! };
//! assert!(embedded.wgsl.contains("fn sdf(p: vec3<f32>) -> f32"));
//! assert_eq!(embedded.program().params()[0].name, "r");
//! let d = embedded.distance(sdf_runtime::glam::Vec3::new(0.0, 0.0, -3.0));
//! assert!((d - 2.2).abs() < 1e-6);
//! ```
//!
//! Rendering on the GPU ([`Gpu`](gpu::Gpu)), the CPU mirror ([`march`]) and the
//! cross-check of one against the other ([`check`]):
//!
//! ```no_run
//! use sdf_runtime::prelude::*;
//! use sdf_runtime::{check, march};
//!
//! let program = lower(&sphere(1.0)).unwrap();
//! let view = View::sized(320, 240);
//! let gpu = Gpu::new()?;
//! let frame = gpu.render(&program, &view)?;
//! let cpu = march::render::<f32>(&program, &view)?;
//! let report = check::cross_check(&program, &view, &frame.render, gpu.adapter())?;
//! assert!(report.passed(), "{}", report.summary());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod accuracy;
pub mod check;
pub mod gpu;

pub use glam;
pub use sdf_codegen as codegen;
pub use sdf_dsl as dsl;
pub use sdf_march as march;
/// The wgpu of [`gpu::Gpu::device`], for a caller that draws around the renderer.
pub use wgpu;

/// The builder API and the evaluators; what `sdf!{}` gives ([`EmbeddedScene`]) and the
/// parameters' ranges and errors; the GPU ([`Gpu`]) and what a render takes ([`View`], with
/// its [`Lighting`] and marching [`Method`]).
///
/// [`EmbeddedScene`]: sdf_dsl::EmbeddedScene
/// [`Gpu`]: crate::gpu::Gpu
/// [`View`]: sdf_march::View
/// [`Lighting`]: sdf_march::Lighting
/// [`Method`]: sdf_march::Method
pub mod prelude {
    pub use crate::gpu::Gpu;
    pub use sdf_dsl::prelude::*;
    pub use sdf_dsl::{EmbeddedScene, ParamError, ParamRange, param, param_in};
    pub use sdf_march::{Lighting, Method, View};
}

/// The scene `sdf` renders when given none: the chapter's live raymarcher, a unit sphere at
/// the origin seen from (0, 0, -3).
pub const DEFAULT_SCENE: &str = include_str!("default.sdf");

/// The scenes `sdf bench` sweeps by default (from `examples/`, built in): the chapter's
/// sphere, constructive solid geometry, smooth blends, many primitives, and distortions that
/// are not distance bounds.
pub const STANDARD_SET: [(&str, &str); 5] = [
    (
        "chapter-live",
        include_str!("../../examples/chapter-live.sdf"),
    ),
    ("csg", include_str!("../../examples/csg.sdf")),
    ("blobs", include_str!("../../examples/blobs.sdf")),
    ("primitives", include_str!("../../examples/primitives.sdf")),
    ("twisted", include_str!("../../examples/twisted.sdf")),
];

/// Embeds a scene written in the scene language: parsed, lowered and printed to WGSL (which
/// naga validates) while rustc compiles, with every fault a compile error at its tokens.
///
/// Gives a [`dsl::EmbeddedScene`]; a scene with braced Rust expressions (`{ ring.radius }`,
/// parameters whose values are known only at run time) gives
/// `Result<EmbeddedScene<_>, ParamError>`, an error where a value is outside its parameter's
/// range (over which every compile-time proof holds). See [`dsl::EmbeddedScene`] and
/// `sdf_codegen::embed` for the expansion.
#[macro_export]
macro_rules! sdf {
    ($($scene:tt)*) => {
        $crate::__private::sdf_macro! { @ $crate::dsl ; $($scene)* }
    };
}

#[doc(hidden)]
pub mod __private {
    pub use sdf_macros::sdf as sdf_macro;
}
