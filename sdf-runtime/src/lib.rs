//! Runs SDF scenes. One dependency for users: the scene language ([`dsl`], with its prelude
//! re-exported here), the WGSL backend ([`codegen`]) and the [`sdf!`] macro.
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
//! let embedded = sdf_runtime::sdf! {
//!     let r = param(0.8);
//!     sphere(r) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.2, 0.0, 0.0))
//! };
//! assert!(embedded.wgsl.contains("fn sdf(p: vec3<f32>) -> f32"));
//! let program = sdf_runtime::dsl::lower(&embedded.scene.shape).unwrap();
//! assert_eq!(program.params()[0].name, "r");
//! ```
//!
//! Rendering on the GPU ([`gpu::Gpu`]), the CPU mirror ([`dsl::march`]) and the cross-check
//! of one against the other ([`check`]):
//!
//! ```no_run
//! use sdf_runtime::prelude::*;
//! use sdf_runtime::{check, gpu::Gpu};
//! use sdf_runtime::dsl::march::{self, View};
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

pub use sdf_codegen as codegen;
pub use sdf_dsl as dsl;

/// The builder API and the evaluators.
pub mod prelude {
    pub use sdf_dsl::prelude::*;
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

/// The README's Rust examples, compiled and run as doctests so that they stay true.
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// Embeds a scene written in the scene language: parsed, lowered and printed to WGSL (which
/// naga validates) while rustc compiles, with every fault a compile error at its tokens.
/// Gives a [`dsl::EmbeddedScene`].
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
