//! Rendering and tracing on the CPU, rows in parallel.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::shade::shade;
use super::{
    Float, Marching, Pixel, Render, Sample, Trace, View, ViewError, march, pixel_uv, prepass,
    ray_dir,
};
use sdf_dsl::eval::{Dual, Evaluator, Near, Tape, Wanted};
use sdf_dsl::program::Program;

/// The tapes a render evaluates: the distance alone (marching, normals, shadows, and in
/// dual numbers the gradient: pruned as the kernel's `sdf_grad` is, each group's walk of
/// gradients deciding as its walk of distances does, so that the mirror evaluates and counts
/// what the GPU does) and the colour (once per hit: with the distance where the colour
/// depends on the point, else alone, evaluating no shape, as the kernel's `scene_color`).
pub struct Tapes {
    distance: Tape,
    colored: Tape,
    color_varies: bool,
}

impl Tapes {
    /// The tapes of `program`, pruned if `prune` says so and it has groups.
    pub fn new(program: &Program, prune: bool) -> Tapes {
        let tape = if prune { Tape::new } else { Tape::unpruned };
        let color_varies = program.color_varies();
        let color = match color_varies {
            true => Wanted::DistanceAndColor,
            false => Wanted::Color,
        };
        Tapes {
            distance: tape(program, Wanted::Distance),
            colored: tape(program, color),
            color_varies,
        }
    }

    /// Whether the tapes prune.
    pub fn is_pruned(&self) -> bool {
        self.distance.is_pruned()
    }

    pub fn field<F: Float>(&self, params: &[f32]) -> Field<'_, F> {
        Field {
            distance: self.distance.evaluator_with(params),
            colored: self.colored.evaluator_with(params),
            gradient: self.distance.evaluator_with(params),
            color_varies: self.color_varies,
            evaluations: 0,
        }
    }
}

/// The scene's field in one precision, counting every evaluation.
pub struct Field<'t, F: Float> {
    distance: Evaluator<'t, F>,
    colored: Evaluator<'t, F>,
    gradient: Evaluator<'t, Dual<F>>,
    color_varies: bool,
    /// Evaluations so far (of the distance, the colour or the gradient: one each).
    pub evaluations: u32,
}

impl<F: Float> Field<'_, F> {
    pub fn distance(&mut self, p: F::V3) -> F {
        self.evaluations += 1;
        self.distance.eval_distance(F::array(p))
    }

    /// Runs `samples` (a normal's evaluations of the distance at points within
    /// `NEAR_RADIUS` of `p`) from near sets collected at `p` by one walk, where the scene's
    /// unions keep them (`sdf_dsl::program::group`: the distances are the walks' bit for bit).
    /// The walk at `p` is not an evaluation of its own; its costs are counted.
    pub fn near<R>(&mut self, p: F::V3, samples: impl FnOnce(&mut Self) -> R) -> R {
        if !self.distance.keeps_near_sets() {
            return samples(self);
        }
        self.distance.set_near(Near::Collect);
        self.distance.eval_distance(F::array(p));
        self.distance.set_near(Near::Use);
        let out = samples(self);
        self.distance.set_near(Near::Off);
        out
    }

    /// The surface colour at `p`: an evaluation where it depends on the point.
    pub fn color(&mut self, p: F::V3) -> F::V3 {
        self.evaluations += self.color_varies as u32;
        let mut out = self
            .colored
            .eval(F::array(p))
            .skip(self.color_varies as usize);
        out.next()
            .map_or(F::splat(F::ONE), |[r, g, b]| F::vec(r, g, b))
    }

    /// Primitive evaluations so far: every primitive formula and every bound test that ran,
    /// in all three evaluators (a colour that does not depend on the point runs none).
    pub fn primitive_evaluations(&self) -> u64 {
        self.distance.primitive_evaluations
            + self.colored.primitive_evaluations
            + self.gradient.primitive_evaluations
    }

    /// The gradient at `p`, by forward-mode differentiation.
    pub fn gradient(&mut self, p: F::V3) -> F::V3 {
        self.evaluations += 1;
        let [x, y, z] = self.gradient.gradient(F::array(p)).1;
        F::vec(x, y, z)
    }
}

/// Renders `view` on the CPU in precision `F`.
pub fn render<F: Float>(program: &Program, view: &View) -> Result<Render<F>, ViewError> {
    render_with_progress(program, view, &|| {})
}

/// [`render`], calling `row_done` after each row (from any thread), for progress bars.
pub fn render_with_progress<F: Float>(
    program: &Program,
    view: &View,
    row_done: &(dyn Fn() + Sync),
) -> Result<Render<F>, ViewError> {
    view.validate_for(program)?;
    let tapes = Tapes::new(program, view.settings.prune);
    let marching = Marching::new(program, view);
    let (w, h) = (view.width, view.height);
    let starts = tile_starts::<F>(&tapes, view, &marching);
    let [across, _] = prepass::tiles(w, h);
    let primitive_evaluations = AtomicU64::new(starts.primitive_evaluations);
    let pixels = (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let mut field = tapes.field::<F>(&view.params);
            let row: Vec<_> = (0..w)
                .map(|x| {
                    let [tx, ty] = prepass::tile_of(x, y);
                    let start = starts.tiles.get((ty * across + tx) as usize).map(|s| s.0);
                    pixel_from(&mut field, view, &marching, x, y, start.unwrap_or(F::ZERO))
                })
                .collect();
            primitive_evaluations.fetch_add(field.primitive_evaluations(), Ordering::Relaxed);
            row_done();
            row
        })
        .collect();
    Ok(Render {
        width: w,
        height: h,
        pixels,
        prepass_evaluations: starts.tiles.iter().map(|s| s.1 as u64).sum(),
        primitive_evaluations: Some(primitive_evaluations.into_inner()),
        pruned: tapes.is_pruned(),
        loops_cut: Vec::new(),
    })
}

/// Where each tile's rays start and what its cone spent, tiles row by row, and the primitive
/// evaluations of all the cones.
struct TileStarts<F> {
    tiles: Vec<(F, u32)>,
    primitive_evaluations: u64,
}

/// The cone pre-pass: where each tile's rays start and what its cone spent, tiles row by row
/// (none where `marching` has no pre-pass).
fn tile_starts<F: Float>(tapes: &Tapes, view: &View, marching: &Marching) -> TileStarts<F> {
    if !marching.prepass {
        return TileStarts {
            tiles: Vec::new(),
            primitive_evaluations: 0,
        };
    }
    let [across, down] = prepass::tiles(view.width, view.height);
    let origin = F::from_vec3(view.camera.position);
    let primitive_evaluations = AtomicU64::new(0);
    let tiles = (0..down)
        .into_par_iter()
        .flat_map_iter(|ty| {
            let mut field = tapes.field::<F>(&view.params);
            let row = (0..across)
                .map(|tx| {
                    let (axis, spread) = prepass::cone::<F>(view, [tx, ty]);
                    prepass::start(|p| field.distance(p), origin, axis, spread, marching)
                })
                .collect::<Vec<_>>();
            primitive_evaluations.fetch_add(field.primitive_evaluations(), Ordering::Relaxed);
            row
        })
        .collect();
    TileStarts {
        tiles,
        primitive_evaluations: primitive_evaluations.into_inner(),
    }
}

/// One pixel, as the kernel computes it: its tile's cone first, if `marching` has the
/// pre-pass (whose evaluations are not in the pixel's count).
pub fn pixel<F: Float>(
    field: &mut Field<F>,
    view: &View,
    marching: &Marching,
    x: u32,
    y: u32,
) -> Pixel<F> {
    let (start, _) = prepass::pixel_start(|p| field.distance(p), view, marching, x, y);
    pixel_from(field, view, marching, x, y, start)
}

/// One pixel whose ray starts at `start`.
fn pixel_from<F: Float>(
    field: &mut Field<F>,
    view: &View,
    marching: &Marching,
    x: u32,
    y: u32,
    start: F,
) -> Pixel<F> {
    field.evaluations = 0;
    let ro = F::from_vec3(view.camera.position);
    let rd = ray_dir(pixel_uv::<F>(x, y, view.width, view.height), &view.camera);
    let ray = march(|p| field.distance(p), ro, rd, marching, start, |_| {});
    let steps = field.evaluations;
    debug_assert_eq!(steps, ray.steps);
    let light = F::from_vec3(view.light_dir());
    let (color, normal) = shade(field, &ray, ro, rd, light, &view.lighting, &view.settings);
    Pixel {
        color,
        ray,
        normal,
        evaluations: field.evaluations,
    }
}

/// The whole march of pixel (x, y) of `view`.
pub fn trace_pixel<F: Float>(
    program: &Program,
    view: &View,
    x: u32,
    y: u32,
) -> Result<Trace<F>, ViewError> {
    view.validate_for(program)?;
    view.check_pixel(x, y)?;
    let rd = ray_dir(pixel_uv::<F>(x, y, view.width, view.height), &view.camera);
    let origin = F::from_vec3(view.camera.position);
    let tapes = Tapes::new(program, view.settings.prune);
    let marching = Marching::new(program, view);
    let mut field = tapes.field::<F>(&view.params);
    let (start, _) = prepass::pixel_start(|p| field.distance(p), view, &marching, x, y);
    Ok(trace_from(&mut field, origin, rd, &marching, start))
}

/// The whole march of the ray from `origin` along `dir` (normalised by the caller), with the
/// settings and parameters of `view`, from t = 0 (a ray of no tile has no pre-pass).
pub fn trace<F: Float>(program: &Program, origin: F::V3, dir: F::V3, view: &View) -> Trace<F> {
    let tapes = Tapes::new(program, view.settings.prune);
    let mut field = tapes.field::<F>(&view.params);
    trace_from(
        &mut field,
        origin,
        dir,
        &Marching::new(program, view),
        F::ZERO,
    )
}

fn trace_from<F: Float>(
    field: &mut Field<F>,
    origin: F::V3,
    dir: F::V3,
    marching: &Marching,
    start: F,
) -> Trace<F> {
    let mut samples = Vec::new();
    let ray = march(
        |p| field.distance(p),
        origin,
        dir,
        marching,
        start,
        |s: Sample<F>| samples.push(s),
    );
    Trace {
        origin,
        dir,
        start,
        ray,
        samples,
    }
}
