//! The scene language of signed distance functions and its compiler core.
//!
//! ```
//! use sdf_dsl::prelude::*;
//!
//! let scene = sphere(1.0) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.2, 0.0, 0.0));
//! let program = lower(&scene).unwrap();
//! let tape = Tape::distance(&program);
//! let d = tape.evaluator::<f32>().distance(glam::Vec3::new(0.0, 0.0, -3.0));
//! assert!((d - 2.0).abs() < 1e-6);
//! ```
//!
//! Data flow: scene text ([`syntax`]) or the builder API ([`shape`]) give a [`Shape`]; [`lower`]
//! turns it into a [`Program`], which the evaluators in [`eval`] run and the WGSL backend (in
//! `sdf-codegen`) prints.

pub mod eval;
pub mod num;
pub mod program;
pub mod scene;
pub mod shape;
pub mod span;
pub mod syntax;

pub use num::{Num, ParamError, ParamRange, V2, V3, param, param_in, vec2, vec3};
pub use program::{Program, lower};
pub use scene::{__private, Camera, EmbeddedScene, ParamValues, Scene};
pub use shape::Shape;
pub use span::Span;
pub use syntax::{ParseError, parse_embedded, parse_scene};

/// Everything needed to write scenes with the builder API and evaluate them.
pub mod prelude {
    pub use crate::eval::{Dual, Interval, Tape};
    pub use crate::num::{Num, ParamRange, V2, V3, param, param_in, vec2, vec3};
    pub use crate::program::{Program, lower};
    pub use crate::scene::{Camera, Scene};
    pub use crate::shape::*;
}
