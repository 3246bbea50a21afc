//! A scene: the shape plus the optional camera and light it was written with.

use glam::Vec3;

use crate::shape::Shape;

/// The chapter's camera: `getRayDir(uv, position, look_at, zoom)` with world up (0, 1, 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub look_at: Vec3,
    pub zoom: f32,
}

/// Why a camera has no defined view.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("the camera must be finite")]
    NotFinite,
    #[error("the camera is placed at its look-at point")]
    AtLookAt,
    #[error("the camera looks straight up or down (parallel to world up)")]
    Vertical,
    #[error("the camera zoom must be positive, got {0}")]
    Zoom(f32),
}

impl Camera {
    /// A camera looking straight up or down (parallel to world up), or placed at its look-at
    /// point, has no defined orientation; a zoom must be positive and finite.
    pub fn validate(&self) -> Result<(), CameraError> {
        let forward = self.look_at - self.position;
        if !forward.is_finite() || !self.zoom.is_finite() {
            return Err(CameraError::NotFinite);
        }
        if forward.length() == 0.0 {
            return Err(CameraError::AtLookAt);
        }
        if forward.normalize().cross(Vec3::Y).length() < 1e-6 {
            return Err(CameraError::Vertical);
        }
        if self.zoom <= 0.0 {
            return Err(CameraError::Zoom(self.zoom));
        }
        Ok(())
    }
}

impl Default for Camera {
    /// The chapter's camera: at (0, 0, -3), looking at the origin, zoom 1.
    fn default() -> Camera {
        Camera {
            position: Vec3::new(0.0, 0.0, -3.0),
            look_at: Vec3::ZERO,
            zoom: 1.0,
        }
    }
}

/// A parsed or built scene.
///
/// The camera and the light are not part of the scene's code: they are inputs of the kernel,
/// so changing them never regenerates a shader.
#[derive(Clone, Debug)]
pub struct Scene {
    pub shape: Shape,
    pub camera: Option<Camera>,
    /// Direction towards the light.
    pub light: Option<Vec3>,
}

impl Scene {
    pub fn new(shape: Shape) -> Scene {
        Scene {
            shape,
            camera: None,
            light: None,
        }
    }

    pub fn with_camera(mut self, position: Vec3, look_at: Vec3, zoom: f32) -> Scene {
        self.camera = Some(Camera {
            position,
            look_at,
            zoom,
        });
        self
    }

    pub fn with_light(mut self, direction: Vec3) -> Scene {
        self.light = Some(direction);
        self
    }
}

impl From<Shape> for Scene {
    fn from(shape: Shape) -> Scene {
        Scene::new(shape)
    }
}

/// What `sdf!{}` gives: the scene, its WGSL as the macro printed and naga validated it when
/// the code was compiled, its parameters, and native functions that rustc compiled from the
/// same Program (straight-line code with the evaluators' own operations, no interpreter).
///
/// `P` is the generated parameter struct: `#[repr(C)]`, one `f32` field per parameter the
/// WGSL uniform holds, in its order, padded to 16 bytes, so its bytes
/// ([`uniform_bytes`](EmbeddedScene::uniform_bytes)) are the uniform buffer. A scene without
/// uniform parameters has `P = ()`.
///
/// Every parameter has a range (declared, `param(0.8, 0.2..2.0)`; or half to twice its
/// default, [`ParamRange::around`](crate::ParamRange::around); a Rust expression's is declared
/// with `param({ .. }, lo..hi)` or is around the placeholder value the analyses saw), and
/// every proof the compiler made about the scene holds only within the ranges, so a value
/// outside its range never enters:
///
/// - the struct's setters (`set_NAME`) return `Result<(), ParamError>` and refuse such a value
///   (its fields are private to the module that wrote `sdf!{}`);
/// - a braced Rust expression (`{ ring.radius }`) is a parameter whose value is known only
///   when the scene is built, at run time: an `sdf!{}` with Rust expressions therefore gives
///   `Result<EmbeddedScene<P>, ParamError>`, an error when a value is outside its
///   parameter's range (one without them gives `EmbeddedScene<P>`);
/// - renders, traces and checks validate a `View` (`sdf_march::View`)'s values against the
///   Program again.
///
/// The scene is built directly by the expansion (no text is parsed at run time), once per
/// `sdf!{}`, and shared: a Rust expression's parameter keeps the placeholder default the
/// compile-time analysis used, its value lives in `params` ([`param_values`] gives both
/// kinds in [`Program::params`](crate::Program::params) order).
///
/// [`param_values`]: EmbeddedScene::param_values
#[derive(Clone, Debug)]
pub struct EmbeddedScene<P: 'static = ()> {
    pub scene: Scene,
    /// The scene's functions (`sdf`, `sdf_color`), byte for byte what `sdf emit --stage sdf`
    /// prints for the same text.
    pub wgsl: &'static str,
    pub params: P,
    native: fn(&P, [f32; 3]) -> f32,
    native_f64: fn(&P, [f64; 3]) -> f64,
}

/// A parameter struct: every parameter's value in [`Program::params`](crate::Program::params)
/// order, for the evaluators and the runtime, and the bytes of the WGSL uniform.
pub trait ParamValues {
    fn values(&self) -> Vec<f32>;
    /// The struct's bytes: the scene's WGSL uniform buffer (`var<uniform> params: Params`).
    fn uniform_bytes(&self) -> &[u8];
}

impl ParamValues for () {
    fn values(&self) -> Vec<f32> {
        Vec::new()
    }
    fn uniform_bytes(&self) -> &[u8] {
        &[]
    }
}

impl<P: ParamValues> EmbeddedScene<P> {
    /// Used by the expansion of `sdf!{}`.
    #[doc(hidden)]
    pub fn __new(
        scene: Scene,
        wgsl: &'static str,
        params: P,
        native: fn(&P, [f32; 3]) -> f32,
        native_f64: fn(&P, [f64; 3]) -> f64,
    ) -> Self {
        EmbeddedScene {
            scene,
            wgsl,
            params,
            native,
            native_f64,
        }
    }

    /// The signed distance at `p`, by the native function, with the current parameters.
    /// It does not allocate.
    pub fn distance(&self, p: glam::Vec3) -> f32 {
        (self.native)(&self.params, p.to_array())
    }

    /// The distance in f64, by the native function's f64 twin. It does not allocate.
    pub fn distance_f64(&self, p: glam::DVec3) -> f64 {
        (self.native_f64)(&self.params, p.to_array())
    }

    /// The parameter values in `Program::params` order (a `View`'s `params`).
    pub fn param_values(&self) -> Vec<f32> {
        self.params.values()
    }

    /// The parameter struct's bytes: the WGSL uniform buffer that [`wgsl`](Self::wgsl)
    /// declares (empty when the scene has no uniform).
    pub fn uniform_bytes(&self) -> &[u8] {
        self.params.uniform_bytes()
    }

    /// The scene's Program (lowered again from the scene; the macro checked that it lowers).
    pub fn program(&self) -> crate::Program {
        crate::lower(&self.scene.shape).expect("the scene was lowered when it was compiled")
    }
}

/// What the expansion of `sdf!{}` refers to.
#[doc(hidden)]
pub mod __private {
    use std::sync::Arc;

    pub use bytemuck;

    use super::{Camera, Scene};
    use crate::num::{Num, NumNode, NumOp, ParamError, ParamRange};
    use crate::shape::{Shape, ShapeOp};
    use crate::span::{Origin, Span};

    /// The value of a braced Rust expression standing for a number.
    pub trait IntoParam {
        fn into_param(self) -> f32;
    }
    impl IntoParam for f32 {
        fn into_param(self) -> f32 {
            self
        }
    }
    impl IntoParam for f64 {
        fn into_param(self) -> f32 {
            self as f32
        }
    }
    pub fn param_value(v: impl IntoParam) -> f32 {
        v.into_param()
    }

    /// Whether `value` lies in `min..=max`, the range of parameter `name` (what a setter and
    /// a Rust expression's value are checked against).
    pub fn check_param(name: &str, value: f32, min: f32, max: f32) -> Result<(), ParamError> {
        let range = ParamRange::new(min, max);
        if range.contains(value) {
            Ok(())
        } else {
            Err(ParamError {
                name: name.to_string(),
                value,
                range,
            })
        }
    }

    /// Checks the values of an `sdf!{}`'s Rust expressions: `(parameter, min, max, index of
    /// the value)` for each.
    pub fn check_blocks(
        ranges: &[(&str, f32, f32, usize)],
        values: &[f32],
    ) -> Result<(), ParamError> {
        ranges
            .iter()
            .try_for_each(|&(name, min, max, i)| check_param(name, values[i], min, max))
    }

    /// Builds the scene of an `sdf!{}` from the instructions the expansion generated: one
    /// call per number and per shape node, children before parents (so nothing recurses),
    /// each naming the nodes it uses by their position. Spans are `[line, column, end line,
    /// end column]` in the file that wrote `sdf!{}` (line 0: unknown).
    pub struct SceneBuilder {
        file: &'static str,
        spans: &'static [[u32; 4]],
        nums: Vec<Num>,
        shapes: Vec<Shape>,
    }

    impl SceneBuilder {
        pub fn new(file: &'static str, spans: &'static [[u32; 4]]) -> SceneBuilder {
            SceneBuilder {
                file,
                spans,
                nums: Vec::new(),
                shapes: Vec::new(),
            }
        }

        fn span(&self, index: u32) -> Span {
            let [line, column, end_line, end_column] = self.spans[index as usize];
            Span {
                line,
                column,
                end_line,
                end_column,
                origin: if line == 0 {
                    Origin::Unknown
                } else {
                    Origin::Rust { file: self.file }
                },
            }
        }

        fn push_num(&mut self, op: NumOp, args: Vec<Num>, span: u32) {
            let span = self.span(span);
            self.nums.push(Num(Arc::new(NumNode { op, args, span })));
        }

        pub fn constant(&mut self, value: f32, span: u32) {
            self.push_num(NumOp::Const(value), Vec::new(), span);
        }

        pub fn param(&mut self, name: &str, default: f32, min: f32, max: f32, span: u32) {
            let op = NumOp::Param {
                name: name.into(),
                default,
                range: ParamRange::new(min, max),
            };
            self.push_num(op, Vec::new(), span);
        }

        /// An operation on numbers built before (the tree as the parser built it: no folding).
        pub fn op(&mut self, op: NumOp, args: &[u32], span: u32) {
            let args = args.iter().map(|&a| self.num(a)).collect();
            self.push_num(op, args, span);
        }

        /// The number built by the `index`th call of `constant`, `param` or `op`.
        pub fn num(&self, index: u32) -> Num {
            self.nums[index as usize].clone()
        }

        pub fn shape(&mut self, op: ShapeOp, children: &[u32], span: u32) {
            let children = children
                .iter()
                .map(|&c| self.shapes[c as usize].clone())
                .collect();
            let span = self.span(span);
            self.shapes.push(Shape::new(op, children, span));
        }

        /// The scene: the last shape built, with the camera (position, look-at point, zoom)
        /// and the light direction.
        pub fn finish(mut self, camera: Option<[f32; 7]>, light: Option<[f32; 3]>) -> Scene {
            let shape = self.shapes.pop().expect("a scene has a shape");
            Scene {
                shape,
                camera: camera.map(|c| Camera {
                    position: glam::Vec3::new(c[0], c[1], c[2]),
                    look_at: glam::Vec3::new(c[3], c[4], c[5]),
                    zoom: c[6],
                }),
                light: light.map(glam::Vec3::from_array),
            }
        }
    }
}
