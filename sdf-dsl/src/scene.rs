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

impl Camera {
    /// A camera looking straight up or down (parallel to world up), or placed at its look-at
    /// point, has no defined orientation; a zoom must be positive and finite.
    pub fn validate(&self) -> Result<(), String> {
        let forward = self.look_at - self.position;
        if !forward.is_finite() || !self.zoom.is_finite() {
            return Err("the camera must be finite".into());
        }
        if forward.length() == 0.0 {
            return Err("the camera is placed at its look-at point".into());
        }
        if forward.normalize().cross(Vec3::Y).length() < 1e-6 {
            return Err("the camera looks straight up or down (parallel to world up)".into());
        }
        if self.zoom <= 0.0 {
            return Err(format!(
                "the camera zoom must be positive, got {}",
                self.zoom
            ));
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
/// WGSL uniform holds, in its order, padded to 16 bytes, so its bytes are the uniform buffer
/// (`bytemuck::bytes_of`). A scene without uniform parameters has `P = ()`.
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
/// order, for the evaluators and the runtime.
pub trait ParamValues {
    fn values(&self) -> Vec<f32>;
}

impl ParamValues for () {
    fn values(&self) -> Vec<f32> {
        Vec::new()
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
    pub fn distance(&self, p: glam::Vec3) -> f32 {
        (self.native)(&self.params, p.to_array())
    }

    /// The distance in f64, by the native function's f64 twin.
    pub fn distance_f64(&self, p: glam::DVec3) -> f64 {
        (self.native_f64)(&self.params, p.to_array())
    }

    /// The parameter values in `Program::params` order (a `View`'s `params`).
    pub fn param_values(&self) -> Vec<f32> {
        self.params.values()
    }

    /// The scene's Program (lowered again from the scene; the macro checked that it lowers).
    pub fn program(&self) -> crate::Program {
        crate::lower(&self.scene.shape).expect("the scene was lowered when it was compiled")
    }
}

/// What the expansion of `sdf!{}` refers to.
#[doc(hidden)]
pub mod __private {
    pub use bytemuck;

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
}
