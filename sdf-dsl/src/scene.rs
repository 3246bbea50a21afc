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

/// What `sdf!{}` gives: the scene, and its WGSL as the macro printed and naga validated it
/// when the code was compiled.
#[derive(Clone, Debug)]
pub struct EmbeddedScene {
    pub scene: Scene,
    /// The scene's functions (`sdf`, `sdf_color`), as `sdf_codegen::emit_scene` prints them
    /// with default options.
    pub wgsl: &'static str,
}
