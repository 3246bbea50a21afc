//! Backends of the SDF Program: WGSL text validated by naga.
//!
//! ```
//! use sdf_dsl::prelude::*;
//!
//! let program = lower(&sphere(1.0)).unwrap();
//! let wgsl = sdf_codegen::emit_scene(&program, &Default::default()).unwrap();
//! assert!(wgsl.source.contains("fn sdf(p: vec3<f32>) -> f32"));
//! ```

pub mod embed;
mod error;
pub mod kernel;
pub mod rust;
pub mod translate;
mod validate;
pub mod wgsl;

pub use error::CodegenError;
pub use kernel::{Kernel, KernelOptions, emit_kernel};
pub use validate::validate_wgsl;
pub use wgsl::{
    SceneTable, SceneWgsl, TableBinding, UniformField, UniformLayout, WgslOptions, emit_scene,
};
