//! What to render: the view (camera, light, settings, lighting, size, parameter values), its
//! validation, and the chapter's camera rays.

use glam::Vec3;
use sdf_dsl::scene::{Camera, CameraError};

use crate::float::{Float, TINY};
use crate::settings::{MAX_SIDE, MAX_STEPS, MarchSettings};
use crate::shade::Lighting;

/// Why a view cannot be rendered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ViewError {
    #[error("the image size must be at least 1 x 1, got {0} x {1}")]
    Empty(u32, u32),
    #[error("the image size {0} x {1} is too large: at most {MAX_SIDE} on a side")]
    TooLarge(u32, u32),
    #[error(transparent)]
    Camera(#[from] CameraError),
    #[error("epsilon must be positive and finite, got {0}")]
    Epsilon(f32),
    #[error("the maximum distance must be positive and finite, got {0}")]
    MaxDist(f32),
    #[error("the step budget must be between 1 and {MAX_STEPS}, got {0}")]
    MaxSteps(u32),
    #[error("the light direction must be finite and non-zero, got {0}")]
    Light(Vec3),
    #[error("pixel ({x}, {y}) is outside the {width} x {height} image")]
    PixelOutside {
        x: u32,
        y: u32,
        width: u32,
        height: u32,
    },
    #[error("the render is {0} x {1}, the view {2} x {3}")]
    RenderSize(u32, u32, u32, u32),
    #[error(transparent)]
    Param(#[from] sdf_dsl::num::ParamError),
    #[error("the view gives {given} parameter values, the scene has {declared} parameters")]
    ParamCount { given: usize, declared: usize },
}

/// What to render and how.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    pub camera: Camera,
    /// Direction towards the light (normalised where it is used).
    pub light: Vec3,
    pub settings: MarchSettings,
    pub lighting: Lighting,
    pub width: u32,
    pub height: u32,
    /// Parameter values in [`Program::params`](sdf_dsl::Program::params) order; missing ones
    /// take their defaults.
    pub params: Vec<f32>,
}

impl Default for View {
    /// The chapter's live raymarcher at 800 x 600.
    fn default() -> View {
        View {
            camera: Camera::default(),
            light: default_light(),
            settings: MarchSettings::default(),
            lighting: Lighting::default(),
            width: 800,
            height: 600,
            params: Vec::new(),
        }
    }
}

impl View {
    pub fn sized(width: u32, height: u32) -> View {
        View {
            width,
            height,
            ..View::default()
        }
    }

    /// A `width` x `height` view of `scene` from its camera and light (or the defaults).
    pub fn of_scene(scene: &sdf_dsl::scene::Scene, width: u32, height: u32) -> View {
        View {
            camera: scene.camera.unwrap_or_default(),
            light: scene.light.unwrap_or_else(default_light),
            ..View::sized(width, height)
        }
    }

    /// Checks everything before any work or allocation.
    pub fn validate(&self) -> Result<(), ViewError> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 {
            return Err(ViewError::Empty(w, h));
        }
        if w > MAX_SIDE || h > MAX_SIDE {
            return Err(ViewError::TooLarge(w, h));
        }
        self.camera.validate()?;
        let s = &self.settings;
        if !(s.epsilon > 0.0 && s.epsilon.is_finite()) {
            return Err(ViewError::Epsilon(s.epsilon));
        }
        if !(s.max_dist > 0.0 && s.max_dist.is_finite()) {
            return Err(ViewError::MaxDist(s.max_dist));
        }
        if s.max_steps == 0 || s.max_steps > MAX_STEPS {
            return Err(ViewError::MaxSteps(s.max_steps));
        }
        if !self.light.is_finite() || self.light.length_squared() <= TINY {
            return Err(ViewError::Light(self.light));
        }
        Ok(())
    }

    /// [`View::validate`], and the parameter values against `program`'s ranges (outside
    /// them the step scale and the bounds the marcher relies on are not proven).
    pub fn validate_for(&self, program: &sdf_dsl::Program) -> Result<(), ViewError> {
        self.validate()?;
        let (given, declared) = (self.params.len(), program.params().len());
        if given > declared {
            return Err(ViewError::ParamCount { given, declared });
        }
        program.check_param_values(&self.params)?;
        Ok(())
    }

    /// Pixel (x, y), if it lies in the image.
    pub fn check_pixel(&self, x: u32, y: u32) -> Result<(), ViewError> {
        if x >= self.width || y >= self.height {
            let (width, height) = (self.width, self.height);
            return Err(ViewError::PixelOutside {
                x,
                y,
                width,
                height,
            });
        }
        Ok(())
    }

    /// The light direction as the kernel receives it.
    pub fn light_dir(&self) -> Vec3 {
        self.light.normalize()
    }
}

/// The default light direction (towards the light).
pub fn default_light() -> Vec3 {
    Vec3::new(1.0, 1.0, -1.0).normalize()
}

/// The uv of pixel (x, y) of a `width` x `height` image, as the chapter computes it.
pub fn pixel_uv<F: Float>(x: u32, y: u32, width: u32, height: u32) -> [F; 2] {
    let half = F::of(0.5);
    let frag = [
        F::of(x as f32) + half,
        F::of(height as f32) - F::of(y as f32) - half,
    ];
    let res = [F::of(width as f32), F::of(height as f32)];
    [
        (frag[0] - half * res[0]) / res[1],
        (frag[1] - half * res[1]) / res[1],
    ]
}

/// The chapter's `getRayDir`.
pub fn ray_dir<F: Float>(uv: [F; 2], camera: &Camera) -> F::V3 {
    let [right, up, forward] = camera_basis::<F>(camera);
    F::normalize(right * uv[0] + up * uv[1] + forward * F::of(camera.zoom))
}

/// The camera's right, up and forward directions, as `getRayDir` computes them for every
/// ray: the same for all of a frame's rays, so the GPU kernels read them (computed here in
/// f32) from their frame uniform.
pub fn camera_basis<F: Float>(camera: &Camera) -> [F::V3; 3] {
    let position = F::from_vec3(camera.position);
    let forward = F::normalize(F::from_vec3(camera.look_at) - position);
    let up_world = F::vec(F::ZERO, F::ONE, F::ZERO);
    let right = F::normalize(F::cross(up_world, forward));
    let up = F::cross(forward, right);
    [right, up, forward]
}
