//! The accuracy and cost of a render against the reference, pixel by pixel.

use glam::DVec3;
use rayon::prelude::*;
use sdf_dsl::Program;
use sdf_dsl::eval::{Dual, Interval, Tape};
use sdf_march::{Outcome, Render, View, ViewError, pixel_uv, ray_dir};
use serde::Serialize;

use super::reference::{Truth, truth};

/// The reference resolution along the ray, relative to 1 + t.
const RESOLUTION: f64 = 1e-8;

/// The reference truth for every pixel of `view`.
pub fn references(program: &Program, view: &View) -> Result<Vec<Truth>, ViewError> {
    view.validate_for(program)?;
    let tape = Tape::distance(program);
    let (w, h) = (view.width, view.height);
    let end = view.settings.max_dist as f64;
    let ro = view.camera.position.as_dvec3();
    Ok((0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let mut intervals = tape.evaluator_with::<Interval>(&view.params);
            let mut points = tape.evaluator_with::<f64>(&view.params);
            (0..w)
                .map(|x| {
                    let rd = ray_dir(pixel_uv::<f64>(x, y, w, h), &view.camera);
                    truth(&mut intervals, &mut points, ro, rd, end, RESOLUTION)
                })
                .collect::<Vec<_>>()
        })
        .collect())
}

/// Mean, 95th percentile and maximum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(mut v: Vec<f64>) -> Spread {
        if v.is_empty() {
            return Spread::default();
        }
        v.sort_by(f64::total_cmp);
        Spread {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p95: v[((v.len() - 1) as f64 * 0.95).round() as usize],
            max: v[v.len() - 1],
        }
    }
}

/// How a render compares with the reference.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Accuracy {
    pub pixels: u64,
    /// Hits where the reference ray never comes within ε of a surface (every method's hit
    /// condition).
    pub false_hits: u64,
    /// Misses (or iteration limits) where the reference certifies a surface on the ray.
    pub false_misses: u64,
    /// |t - t_ref| / t_ref of pixels where both hit.
    pub depth_error: Spread,
    /// Radians between the shading normal and the reference's gradient, where both hit.
    pub normal_error: Spread,
    pub non_finite: u64,
    /// The share of rays that ran out of steps.
    pub limit_rate: f64,
    /// SDF evaluations per pixel: marching, refinement, normals, colour, shadows, occlusion,
    /// and a share of the cone pre-pass's.
    pub evaluations: Spread,
    /// Rays the reference could not settle within its budget (left out of the counts).
    pub unresolved: u64,
    /// Each pixel's depth error where it and the reference hit (NaN elsewhere), to compare
    /// methods on the pixels both hit.
    #[serde(skip)]
    pub depth_errors: Vec<f64>,
}

/// Compares `render` (of `view` of `program`) with `truths` (from [`references`]).
pub fn accuracy(
    program: &Program,
    view: &View,
    render: &Render<f32>,
    truths: &[Truth],
) -> Accuracy {
    // Every method hits only where it read a distance below ε (the over-relaxed ones start
    // refining at the pixel footprint, but confirm below ε): a hit on a ray that never comes
    // within ε of a surface is false.
    let epsilon = view.settings.epsilon as f64;
    let tape = Tape::distance(program);
    let mut gradient = tape.evaluator_with::<Dual<f64>>(&view.params);
    let ro = view.camera.position.as_dvec3();
    let mut a = Accuracy {
        pixels: render.pixels.len() as u64,
        ..Accuracy::default()
    };
    let (mut depth, mut normal, mut cost) = (Vec::new(), Vec::new(), Vec::new());
    a.depth_errors = vec![f64::NAN; render.pixels.len()];
    let mut limits = 0;
    // The cone pre-pass's evaluations, shared out over the pixels they serve.
    let share = render.prepass_evaluations as f64 / render.pixels.len().max(1) as f64;
    for (i, (px, truth)) in render.pixels.iter().zip(truths).enumerate() {
        cost.push(px.evaluations as f64 + share);
        if !(px.ray.t.is_finite() && px.color.is_finite() && px.normal.is_finite()) {
            a.non_finite += 1;
            continue;
        }
        if px.ray.outcome == Outcome::Limit {
            limits += 1;
        }
        if truth.exhausted {
            a.unresolved += 1;
            continue;
        }
        let hit = px.ray.outcome == Outcome::Hit;
        let t = px.ray.t as f64;
        match truth.hit {
            None if hit && truth.clearance >= epsilon => a.false_hits += 1,
            Some(_) if hit => {
                let t_ref = truth.hit.expect("a hit");
                let error = (t - t_ref).abs() / t_ref.max(1e-9);
                depth.push(error);
                a.depth_errors[i] = error;
                if px.normal != glam::Vec3::ZERO {
                    let (x, y) = (i as u32 % view.width, i as u32 / view.width);
                    let rd = ray_dir(pixel_uv::<f64>(x, y, view.width, view.height), &view.camera);
                    let p = ro + rd * t_ref;
                    let g =
                        DVec3::from_array(gradient.gradient(p.to_array()).1).normalize_or_zero();
                    let n = px.normal.as_dvec3().normalize_or_zero();
                    normal.push(n.cross(g).length().atan2(n.dot(g)));
                }
            }
            Some(_) if truth.certified => a.false_misses += 1,
            _ => {}
        }
    }
    a.depth_error = Spread::of(depth);
    a.normal_error = Spread::of(normal);
    a.evaluations = Spread::of(cost);
    a.limit_rate = limits as f64 / a.pixels.max(1) as f64;
    a
}
