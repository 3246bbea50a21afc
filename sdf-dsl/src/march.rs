//! The CPU raymarcher: the chapter's camera, loop and shading, on the Program.
//!
//! - Camera: `getRayDir(uv, camPos, lookAt, zoom)` with world up (0, 1, 0); pixel (x, y)
//!   counts from the top-left, and `uv = (fragCoord - 0.5 resolution) / resolution.y` with
//!   GLSL's bottom-left `fragCoord = (x + 0.5, height - y - 0.5)`, so +y in uv is up.
//! - Loop: `t = 0`; up to `max_steps` times: `d = sdf(ro + rd t)`; hit if `d < epsilon`,
//!   miss if `t > max_dist`, else `t += d`. Running out of steps is the third outcome.
//! - Shading `shaded`: ambient 0.1 + diffuse 0.8 max(n.l, 0) + specular 0.5 max(n.h, 0)^32,
//!   times the surface colour, black background; `basic`: grey 1 - 0.1 t on hits.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::eval::{Tape, Wanted};
use crate::program::Program;
use crate::scene::Camera;

/// The marching loop's knobs; the defaults are the chapter's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchSettings {
    pub max_steps: u32,
    pub epsilon: f32,
    pub max_dist: f32,
}

impl Default for MarchSettings {
    fn default() -> MarchSettings {
        MarchSettings {
            max_steps: 100,
            epsilon: 0.001,
            max_dist: 100.0,
        }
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

/// One sample of a ray's march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f32,
    pub d: f32,
}

/// The end of a march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub outcome: Outcome,
    pub t: f32,
    /// Marching steps (SDF evaluations of the loop).
    pub steps: u32,
}

/// The default light direction (towards the light).
pub fn default_light() -> Vec3 {
    Vec3::new(1.0, 1.0, -1.0).normalize()
}

/// The uv of pixel (x, y) of a `width` x `height` image, as the chapter computes it.
pub fn pixel_uv(x: u32, y: u32, width: u32, height: u32) -> Vec2 {
    let frag = Vec2::new(x as f32 + 0.5, height as f32 - y as f32 - 0.5);
    let res = Vec2::new(width as f32, height as f32);
    (frag - 0.5 * res) / res.y
}

/// The chapter's `getRayDir`.
pub fn ray_dir(uv: Vec2, camera: &Camera) -> Vec3 {
    let forward = (camera.look_at - camera.position).normalize();
    let right = Vec3::Y.cross(forward).normalize();
    let up = forward.cross(right);
    (uv.x * right + uv.y * up + camera.zoom * forward).normalize()
}

/// Marches one ray, calling `visit` with every sample.
pub fn march(
    mut sdf: impl FnMut(Vec3) -> f32,
    ro: Vec3,
    rd: Vec3,
    s: &MarchSettings,
    mut visit: impl FnMut(Sample),
) -> Ray {
    let mut t = 0.0f32;
    for i in 0..s.max_steps {
        let d = sdf(ro + rd * t);
        visit(Sample { t, d });
        if d < s.epsilon {
            return Ray {
                outcome: Outcome::Hit,
                t,
                steps: i + 1,
            };
        }
        if t > s.max_dist {
            return Ray {
                outcome: Outcome::Miss,
                t,
                steps: i + 1,
            };
        }
        t += d;
    }
    Ray {
        outcome: Outcome::Limit,
        t,
        steps: s.max_steps,
    }
}

/// Central-difference normal with step 0.001 (six evaluations).
pub fn normal(mut sdf: impl FnMut(Vec3) -> f32, p: Vec3) -> Vec3 {
    let e = 0.001;
    let g = Vec3::new(
        sdf(p + Vec3::X * e) - sdf(p - Vec3::X * e),
        sdf(p + Vec3::Y * e) - sdf(p - Vec3::Y * e),
        sdf(p + Vec3::Z * e) - sdf(p - Vec3::Z * e),
    );
    g.try_normalize().unwrap_or(Vec3::ZERO)
}

/// The pinned shading models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shading {
    /// The chapter's complete example: grey 1 - 0.1 t on hits, black on misses.
    Basic,
    /// The live raymarcher: ambient + diffuse + specular, times the surface colour.
    Shaded,
    /// Steps per pixel, green (few) to red (many).
    Steps,
}

/// What one pixel of a render holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel {
    pub color: Vec3,
    pub ray: Ray,
    pub normal: Vec3,
    /// Every SDF evaluation for this pixel: marching and normals.
    pub evaluations: u32,
}

/// A rendered image, rows from the top.
pub struct Render {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Pixel>,
}

impl Render {
    /// 8-bit RGB, without gamma.
    pub fn rgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| {
                p.color
                    .to_array()
                    .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
            })
            .collect()
    }
}

/// What to render and how.
pub struct View {
    pub camera: Camera,
    pub light: Vec3,
    pub settings: MarchSettings,
    pub shading: Shading,
    pub width: u32,
    pub height: u32,
}

/// Renders on the CPU in f32, rows in parallel.
pub fn render(program: &Program, view: &View) -> Render {
    // Marching and normals need the distance only; the colour is evaluated once per hit.
    let distance = Tape::new(program, Wanted::Distance);
    let colored = Tape::new(program, Wanted::DistanceAndColor);
    let light = view.light.normalize();
    let (w, h) = (view.width, view.height);
    let pixels = (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let mut eval = distance.evaluator::<f32>();
            let mut color = colored.evaluator::<f32>();
            (0..w)
                .map(move |x| {
                    let rd = ray_dir(pixel_uv(x, y, w, h), &view.camera);
                    let ro = view.camera.position;
                    let mut evaluations = 0;
                    let mut sdf = |p: Vec3| {
                        evaluations += 1;
                        eval.distance(p)
                    };
                    let ray = march(&mut sdf, ro, rd, &view.settings, |_| {});
                    let mut surface = |p: Vec3| color.distance_color(p).1;
                    let (color, normal) = shade(&mut sdf, &mut surface, &ray, ro, rd, light, view);
                    Pixel {
                        color,
                        ray,
                        normal,
                        evaluations,
                    }
                })
                .collect::<Vec<_>>()
        })
        .collect();
    Render {
        width: w,
        height: h,
        pixels,
    }
}

fn shade(
    sdf: &mut impl FnMut(Vec3) -> f32,
    surface: &mut impl FnMut(Vec3) -> Vec3,
    ray: &Ray,
    ro: Vec3,
    rd: Vec3,
    light: Vec3,
    view: &View,
) -> (Vec3, Vec3) {
    let hit = ray.outcome == Outcome::Hit;
    match view.shading {
        Shading::Steps => {
            let f = ray.steps as f32 / view.settings.max_steps as f32;
            (Vec3::new(f, 1.0 - f, 0.0), Vec3::ZERO)
        }
        Shading::Basic if hit => (Vec3::splat(1.0 - 0.1 * ray.t), Vec3::ZERO),
        Shading::Shaded if hit => {
            let p = ro + rd * ray.t;
            let n = normal(&mut *sdf, p);
            let half = (light - rd).normalize();
            let lit = 0.1 + 0.8 * n.dot(light).max(0.0) + 0.5 * n.dot(half).max(0.0).powi(32);
            (surface(p) * lit, n)
        }
        _ => (Vec3::ZERO, Vec3::ZERO),
    }
}
