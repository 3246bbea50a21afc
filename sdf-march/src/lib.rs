//! The CPU raymarcher: the chapter's camera, loop and shading on the Program, in f32 and f64.
//!
//! This is the mirror of the GPU kernel (`sdf_codegen::kernel`): the same camera, loop,
//! normals, shading and constants ([`constants`]), so that every GPU pixel can be compared
//! with a CPU one.
//!
//! - Camera: `getRayDir(uv, camPos, lookAt, zoom)` with world up (0, 1, 0); pixel (x, y)
//!   counts from the top-left, and `uv = (fragCoord - 0.5 resolution) / resolution.y` with
//!   GLSL's bottom-left `fragCoord = (x + 0.5, height - y - 0.5)`, so +y in uv is up.
//! - Loop ([`Method::Sphere`]): `t = 0`; up to `max_steps` times: `d = sdf(ro + rd t)`; hit
//!   if `d < epsilon`, miss if `t > max_dist`, else `t += d`. Running out of steps is the
//!   third outcome. The over-relaxed methods ([`Method::Relaxed`], [`Method::Adaptive`], the
//!   default) keep the three outcomes and refine their hits, and test the maximum distance
//!   before the hit (an over-relaxed step may land well past it); see [`Method`].
//! - Shading: see [`Shading`] and [`shade`].

mod float;
mod picture;
mod render;
pub mod shade;

pub use float::{Float, TINY};
pub use picture::Picture;
pub use render::{Field, Tapes, pixel, render, render_with_progress, trace, trace_pixel};
pub use shade::{Lighting, NormalMethod, Shading, Shadows};

use glam::Vec3;

use sdf_dsl::scene::Camera;

/// The constants the shading pins; the GPU kernel prints these same values.
pub mod constants {
    /// Step of the central-difference and tetrahedron normals.
    pub const NORMAL_STEP: f32 = 0.001;
    pub const AMBIENT: f32 = 0.1;
    pub const DIFFUSE: f32 = 0.8;
    pub const SPECULAR: f32 = 0.5;
    /// Shadow rays start this many epsilons off the surface, along the normal.
    pub const SHADOW_OFFSET: f32 = 10.0;
    /// Penumbra sharpness of soft shadows (Quilez's `k`).
    pub const SOFT_SHADOW_K: f32 = 8.0;
    /// Ambient occlusion: samples along the normal at `AO_START + AO_SPAN i / (AO_SAMPLES-1)`.
    pub const AO_SAMPLES: u32 = 5;
    pub const AO_START: f32 = 0.01;
    pub const AO_SPAN: f32 = 0.12;
    /// Each further sample weighs this much less.
    pub const AO_FALLOFF: f32 = 0.95;
    pub const AO_STRENGTH: f32 = 3.0;
    /// The basic shading's grey: `1 - BASIC_FADE t`.
    pub const BASIC_FADE: f32 = 0.1;
    /// The over-relaxation factor of the `relaxed` method (Keinert et al. 2014 use 1.2 to 1.6).
    pub const OMEGA: f32 = 1.6;
    /// The most secant steps a refinement takes (it decides between a hit and a graze after).
    pub const REFINE_STEPS: u32 = 4;
    /// A refinement step moves at most this many times the distance read.
    pub const REFINE_REACH: f32 = 32.0;
    /// Refinement stops once the distance read is below this fraction of ε.
    pub const REFINE_TOLERANCE: f32 = 0.125;
    /// The adaptive method's factor: this share of the largest safe one, at most `OMEGA_MAX`.
    pub const ADAPTIVE_SAFETY: f32 = 0.95;
    pub const OMEGA_MAX: f32 = 2.5;
    /// The pixel footprint, where the over-relaxed methods start refining, is
    /// `max(ε, min(CONE · θ · t, CONE_CAP ε))`, θ the angle one pixel spans: two pixels, but
    /// never more than 100 ε, so that far surfaces are still refined from near them. (Half a
    /// pixel, as first chosen, starts the refinement so late in large images that the saving
    /// over the chapter's loop fell from 35% at 96 x 72 to 25% at 960 x 720; two pixels keep
    /// it above 30%, with no false hits; docs/ACCURACY.md.)
    pub const CONE: f32 = 2.0;
    pub const CONE_CAP: f32 = 100.0;
    /// A graze is crossed in steps of at least this share of the footprint: half a pixel.
    /// (A whole footprint steps over sub-pixel corners of distorted solids that the
    /// reference sees the ray clip.)
    pub const GRAZE_STEP: f32 = 0.25;
}

/// The largest image side: past it an image is bad input, not an allocation attempt.
pub const MAX_SIDE: u32 = 16384;
/// The largest step budget: a GPU loop much longer would trip drivers' watchdogs.
pub const MAX_STEPS: u32 = 1_000_000;

/// How rays are marched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// The chapter's loop, unchanged: step d, hit when d < ε (the baseline).
    Sphere,
    /// Over-relaxed sphere tracing (Keinert et al. 2014, "Enhanced Sphere Tracing"): step
    /// ω d, and where the safe spheres of consecutive samples stop overlapping, step back and
    /// go on with ω = 1; steps divided by the scene's Lipschitz bound where it has operations
    /// that are not distance bounds; below the pixel footprint (or ε), up to
    /// [`constants::REFINE_STEPS`] secant steps on the last two samples, a hit where they
    /// read below ε and else a graze the ray crosses in steps of at least half a pixel.
    Relaxed,
    /// Relaxed, with the factor chosen before every step from the last two samples
    /// (Bálint and Valasek 2018, "Accelerating Sphere Tracing"). The default: on the
    /// standard scene set it needs about a third fewer evaluations than the chapter's loop
    /// with a smaller depth error and fewer misclassified pixels (docs/ACCURACY.md).
    #[default]
    Adaptive,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::Sphere, Method::Relaxed, Method::Adaptive];
    pub fn name(self) -> &'static str {
        match self {
            Method::Sphere => "sphere",
            Method::Relaxed => "relaxed",
            Method::Adaptive => "adaptive",
        }
    }
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
    /// Whether the method refines its hits, ending where the field reads below ε on either
    /// side of the surface (the chapter's loop stops on the near side), and takes the pixel
    /// footprint and the Lipschitz scale from the scene and view.
    pub fn refines(self) -> bool {
        self != Method::Sphere
    }
}

/// The marching loop's knobs; the defaults are the chapter's, with the default method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchSettings {
    pub max_steps: u32,
    pub epsilon: f32,
    pub max_dist: f32,
    pub method: Method,
}

impl Default for MarchSettings {
    fn default() -> MarchSettings {
        MarchSettings {
            max_steps: 100,
            epsilon: 0.001,
            max_dist: 100.0,
            method: Method::default(),
        }
    }
}

/// The settings with what the method derives from the scene and the view, computed once so
/// that the CPU and the kernel (which receives the same numbers in its `Frame`) agree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marching {
    pub settings: MarchSettings,
    /// What distances are multiplied by before stepping: 1 / L for a scene whose field is not
    /// a distance bound (L its static Lipschitz bound), else 1.
    pub step_scale: f32,
    /// The pixel footprint's growth with t (`CONE · θ`), where the over-relaxed methods start
    /// refining; 0 for the chapter's loop.
    pub threshold_slope: f32,
}

impl Marching {
    /// The chapter's loop exactly as `settings` say, whatever the scene.
    pub fn plain(settings: MarchSettings) -> Marching {
        Marching {
            settings,
            step_scale: 1.0,
            threshold_slope: 0.0,
        }
    }

    pub fn new(program: &sdf_dsl::Program, view: &View) -> Marching {
        let s = view.settings;
        if !s.method.refines() {
            return Marching::plain(s);
        }
        let info = program.info();
        let scale = match info.exactness {
            sdf_dsl::program::Exactness::NotBound
                if info.lipschitz.is_finite() && info.lipschitz > 1.0 =>
            {
                (1.0 / info.lipschitz) as f32
            }
            _ => 1.0,
        };
        // One pixel spans 1 / height in uv, and uv / zoom in angle near the centre.
        let theta = 1.0 / (view.height as f32 * view.camera.zoom);
        Marching {
            settings: s,
            step_scale: scale,
            threshold_slope: constants::CONE * theta,
        }
    }

    /// The threshold at t: ε for the chapter's loop, the pixel footprint (at least ε) where
    /// the over-relaxed methods start refining.
    pub fn threshold<F: Float>(&self, t: F) -> F {
        let eps = F::of(self.settings.epsilon);
        let cap = F::of(constants::CONE_CAP) * eps;
        eps.max((F::of(self.threshold_slope) * t).min(cap))
    }
}

/// How a ray ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    Hit,
    Miss,
    /// The step budget ran out first.
    Limit,
}

impl Outcome {
    /// The code the GPU kernel writes.
    pub fn code(self) -> u32 {
        match self {
            Outcome::Hit => 0,
            Outcome::Miss => 1,
            Outcome::Limit => 2,
        }
    }
    pub fn from_code(code: u32) -> Option<Outcome> {
        [Outcome::Hit, Outcome::Miss, Outcome::Limit]
            .get(code as usize)
            .copied()
    }
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Hit => "hit",
            Outcome::Miss => "miss",
            Outcome::Limit => "limit",
        }
    }
}

/// One sample of a ray's march: where it was and the distance it read there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<F = f32> {
    pub t: F,
    pub d: F,
}

/// The end of a march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray<F = f32> {
    pub outcome: Outcome,
    pub t: F,
    /// Marching steps (SDF evaluations of the loop).
    pub steps: u32,
}

/// One ray's whole march.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace<F: Float = f32> {
    pub origin: F::V3,
    pub dir: F::V3,
    pub ray: Ray<F>,
    pub samples: Vec<Sample<F>>,
}

/// What one pixel of a render holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel<F: Float = f32> {
    /// Unclamped; [`Render::rgb8`] clamps.
    pub color: F::V3,
    pub ray: Ray<F>,
    /// The shading normal (zero on misses and with [`Shading::Basic`]).
    pub normal: F::V3,
    /// Every SDF evaluation for this pixel: marching, normals, colour, shadows, occlusion.
    pub evaluations: u32,
}

/// A rendered image, rows from the top.
#[derive(Clone, Debug)]
pub struct Render<F: Float = f32> {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Pixel<F>>,
}

impl<F: Float> Render<F> {
    pub fn pixel(&self, x: u32, y: u32) -> &Pixel<F> {
        &self.pixels[(y * self.width + x) as usize]
    }
}

/// Why a view cannot be rendered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ViewError {
    #[error("the image size must be at least 1 x 1, got {0} x {1}")]
    Empty(u32, u32),
    #[error("the image size {0} x {1} is too large: at most {MAX_SIDE} on a side")]
    TooLarge(u32, u32),
    #[error("{0}")]
    Camera(String),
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
        self.camera.validate().map_err(ViewError::Camera)?;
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
    let position = F::from_vec3(camera.position);
    let forward = F::normalize(F::from_vec3(camera.look_at) - position);
    let up_world = F::vec(F::ZERO, F::ONE, F::ZERO);
    let right = F::normalize(F::cross(up_world, forward));
    let up = F::cross(forward, right);
    F::normalize(right * uv[0] + up * uv[1] + forward * F::of(camera.zoom))
}

/// Marches one ray, calling `visit` with every sample (refinement steps included).
pub fn march<F: Float>(
    mut sdf: impl FnMut(F::V3) -> F,
    ro: F::V3,
    rd: F::V3,
    m: &Marching,
    mut visit: impl FnMut(Sample<F>),
) -> Ray<F> {
    match m.settings.method {
        Method::Sphere => sphere(sdf, ro, rd, &m.settings, visit),
        Method::Relaxed | Method::Adaptive => relaxed(&mut sdf, ro, rd, m, &mut visit),
    }
}

/// Secant steps from the last two samples `a` and `b` towards the surface: the secant's root
/// where the field falls from `a` to `b`, else a plain step; never more than
/// `REFINE_REACH |d|`; done early once `|d| < REFINE_TOLERANCE ε`. Returns the sample nearest
/// the surface (`b` included) and the evaluations spent. The kernel's `refine`.
fn refine<F: Float>(
    sdf: &mut impl FnMut(F::V3) -> F,
    ro: F::V3,
    rd: F::V3,
    m: &Marching,
    mut a: Sample<F>,
    mut b: Sample<F>,
    visit: &mut impl FnMut(Sample<F>),
) -> (Sample<F>, u32) {
    let (scale, tiny) = (F::of(m.step_scale), F::of(TINY));
    let done = F::of(constants::REFINE_TOLERANCE * m.settings.epsilon);
    let mut best = b;
    let mut spent = 0;
    while spent < constants::REFINE_STEPS && best.d.abs() >= done {
        let (dt, dd) = (b.t - a.t, b.d - a.d);
        let step = if dt > tiny && dd < -tiny {
            -b.d * dt / dd
        } else {
            b.d * scale
        };
        let reach = b.d.abs() * F::of(constants::REFINE_REACH);
        let t = b.t + step.max(-reach).min(reach);
        let d = sdf(ro + rd * t);
        visit(Sample { t, d });
        spent += 1;
        (a, b) = (b, Sample { t, d });
        if d.abs() < best.d.abs() {
            best = b;
        }
    }
    (best, spent)
}

/// The adaptive method's over-relaxation factor for the step after `b`, `a` the sample the
/// loop went on from before it: the largest factor after which the two safe spheres still
/// overlap if the field falls on at the rate `k` it fell from `a` to `b` (a plane ahead),
/// `2 / (1 + k)`, times [`constants::ADAPTIVE_SAFETY`], within [1, [`constants::OMEGA_MAX`]].
fn adaptive_omega<F: Float>(m: &Marching, a: Option<Sample<F>>, b: Sample<F>) -> F {
    let Some(a) = a else {
        return F::ONE;
    };
    let fall = (a.d - b.d) * F::of(m.step_scale) / (b.t - a.t).max(F::of(TINY));
    let k = fall.max(F::of(-0.5)).min(F::ONE);
    (F::of(2.0 * constants::ADAPTIVE_SAFETY) / (F::ONE + k))
        .max(F::ONE)
        .min(F::of(constants::OMEGA_MAX))
}

/// The relaxed and adaptive loops, refinement included (the kernel's `march` for them).
fn relaxed<F: Float>(
    sdf: &mut impl FnMut(F::V3) -> F,
    ro: F::V3,
    rd: F::V3,
    m: &Marching,
    visit: &mut impl FnMut(Sample<F>),
) -> Ray<F> {
    let s = &m.settings;
    let (epsilon, max_dist, scale) = (F::of(s.epsilon), F::of(s.max_dist), F::of(m.step_scale));
    let keinert = s.method == Method::Relaxed;
    // Keinert's factor holds until the first overshoot, the adaptive one is chosen per step.
    let mut omega = F::of(if keinert { constants::OMEGA } else { 1.0 });
    let mut t = F::ZERO;
    // Set where a refinement found no surface (the ray passes within a footprint of one
    // without reaching it) and until the field is above the footprint again: meanwhile the
    // threshold is ε, and steps are at least half a pixel, uncertified, so that the ray
    // crosses the graze in a few steps; one that lands inside a solid is refined from there.
    let mut grazing = false;
    // The last sample the loop went on from (not one it stepped back from).
    let mut accepted: Option<Sample<F>> = None;
    let mut steps = 0;
    // (A refinement may take the count a few past the budget.)
    while steps < s.max_steps {
        let d = sdf(ro + rd * t);
        visit(Sample { t, d });
        steps += 1;
        let radius = d.abs() * scale;
        let footprint = m.threshold(t);
        grazing = grazing && d < footprint;
        if let Some(a) = accepted
            && !grazing
            && omega > F::ONE
            && radius + a.d * scale < t - a.t
        {
            // The safe spheres stopped overlapping: the last step may have passed a surface.
            // Go back to the plain step from the accepted sample.
            t = a.t + a.d * scale;
            omega = F::ONE;
            continue;
        }
        // Past the maximum distance nothing is hit, however near a surface the sample (an
        // over-relaxed step may land well past it, and so may the refinement below).
        if t > max_dist {
            return Ray {
                outcome: Outcome::Miss,
                t,
                steps,
            };
        }
        if d < if grazing { epsilon } else { footprint } {
            // A ray that starts inside a solid hits at t = 0, unrefined, as the chapter's.
            let Some(a) = accepted else {
                return Ray {
                    outcome: Outcome::Hit,
                    t,
                    steps,
                };
            };
            let (best, spent) = refine(sdf, ro, rd, m, a, Sample { t, d }, visit);
            steps += spent;
            // (A sample inside the solid is a hit too: the field is then not a bound.) One
            // that the secant found past the maximum distance is a miss.
            if best.d.abs() < epsilon || d < F::ZERO {
                return Ray {
                    outcome: if best.t > max_dist {
                        Outcome::Miss
                    } else {
                        Outcome::Hit
                    },
                    t: best.t,
                    steps,
                };
            }
            grazing = true;
        }
        let b = Sample { t, d };
        if !keinert {
            omega = adaptive_omega(m, accepted, b);
        }
        accepted = Some(b);
        let step = radius * omega;
        t = t + if grazing {
            step.max(footprint * F::of(constants::GRAZE_STEP))
        } else {
            step
        };
    }
    Ray {
        outcome: Outcome::Limit,
        t,
        steps,
    }
}

/// The chapter's loop.
fn sphere<F: Float>(
    mut sdf: impl FnMut(F::V3) -> F,
    ro: F::V3,
    rd: F::V3,
    s: &MarchSettings,
    mut visit: impl FnMut(Sample<F>),
) -> Ray<F> {
    let (epsilon, max_dist) = (F::of(s.epsilon), F::of(s.max_dist));
    let mut t = F::ZERO;
    for i in 0..s.max_steps {
        let d = sdf(ro + rd * t);
        visit(Sample { t, d });
        let outcome = if d < epsilon {
            Outcome::Hit
        } else if t > max_dist {
            Outcome::Miss
        } else {
            t = t + d;
            continue;
        };
        return Ray {
            outcome,
            t,
            steps: i + 1,
        };
    }
    Ray {
        outcome: Outcome::Limit,
        t,
        steps: s.max_steps,
    }
}
