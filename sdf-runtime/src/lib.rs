//! Runs SDF scenes. One dependency for users: the scene language ([`dsl`], with its prelude
//! re-exported here) and the WGSL backend ([`codegen`]).
//!
//! ```
//! use sdf_runtime::prelude::*;
//!
//! let program = lower(&(sphere(1.0) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.2, 0.0, 0.0)))).unwrap();
//! let wgsl = sdf_runtime::codegen::emit_scene(&program, &Default::default()).unwrap();
//! assert!(wgsl.source.contains("fn sdf("));
//! ```
//!
//! The GPU runtime (wgpu) is not built yet; the CPU raymarcher is [`dsl::march`].

pub use sdf_codegen as codegen;
pub use sdf_dsl as dsl;

/// The builder API and the evaluators.
pub mod prelude {
    pub use sdf_dsl::prelude::*;
}

/// The scene `sdf` renders when given none: the chapter's live raymarcher, a unit sphere at
/// the origin seen from (0, 0, -3).
pub const DEFAULT_SCENE: &str = include_str!("default.sdf");

/// The README's Rust examples, compiled and run as doctests so that they stay true.
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
