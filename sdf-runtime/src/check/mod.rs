//! The GPU/CPU cross-check: a render compared, pixel by pixel, with the CPU mirror in f64.
//!
//! For every pixel the f64 reference marches the same ray (same camera, loop and settings)
//! and the candidate (a GPU render, or the CPU in f32) must agree with it:
//!
//! - **Outcome** (hit, miss, limit) must be the same, unless the reference explains why two
//!   nearly equal rays may end differently: the ray *grazes* a surface (the smallest
//!   distance it read before ending, its clearance, lies within [ε/2, 2ε], ε the method's
//!   hit threshold where it read it, so a rounding can decide between stopping and passing;
//!   for the methods that refine, a distance read below the threshold counts against ε
//!   itself, since a refinement that ends near ε decides between a hit and a graze), or it
//!   runs out of steps (the reference's step count is within 2 of the budget), or an
//!   over-relaxed step's two safe spheres overlap, or fail to, by less than [`OVERLAP_TIE`]
//!   of the step (a rounding then decides between going on and stepping back), or a secant
//!   step of a refinement is so ill-conditioned that the f32 errors of its two readings move
//!   it by more than [`REFINE_TIE`] of the refinement's tolerance (a rounding then decides
//!   where the refinement stops), or the pixel's tile's cone pre-pass stopped, or went on,
//!   within [`PREPASS_TIE`] of its stop test (a rounding then decides where the tile's rays
//!   start). The
//!   reference sees only samples, so it tests every forward step longer than the last safe
//!   radius, a few more than the loop tests (secant and graze steps too).
//! - **Depth** of a hit must be within the pixel's bound, explained only where the
//!   candidate hit at one of the reference's grazes (within a footprint of a sample in the
//!   graze band) and the reference passed it to hit a surface behind: the outcome of the
//!   graze was then decided by a rounding, as above; or where the reference found one of the
//!   ties above, so that a rounding chose the march's way, and the candidate's hit is on a
//!   surface in f64 too (the field reads there within the stopping threshold and the
//!   reading's error of zero): an uncertified step, such as a refinement's secant step over
//!   a sliver, may then land beyond a surface in one march and not in the other. Both
//!   marches stop where the field reads below ε, after reading at least ε one step before
//!   (the chapter's loop) or on either side of the surface (a refinement, which ends below
//!   ε in absolute value); along the ray the field falls at the slope `s = |∇f · rd|`, so
//!   the two stopping points are at most `(ε + 2δ) / s` apart (`(2ε + 2δ) / s` after a
//!   refinement), where δ bounds the candidate's error in reading the field there: the
//!   error of evaluating the Program in f32 under the WGSL accuracy rules (propagated
//!   instruction by instruction by [`Bounded<WgslF32>`](sdf_dsl::eval::Bounded), fused
//!   multiply-adds and flushed subnormals included), plus the field's change over the
//!   rounding of the point (`|∇f|` times a few ULPs of `|p|`, and of `t` for the ray
//!   direction's own rounding). The sum of the steps' roundings, `steps · ulp(t)`, is added
//!   to the bound.
//! - **Steps** may differ by one (the last comparison with ε may fall either way); more is
//!   explained only as above.
//! - **Normals** of shaded hits are compared with the same formula evaluated in f64 at the
//!   candidate's own hit point; a difference quotient amplifies the field's error by `1 / h`,
//!   so the bound is `√3 · k (δ + position rounding) / |g|` for `k` = 2 (central) or 4
//!   (tetrahedron) evaluations per component, `g` the unnormalised f64 estimate. Forward-mode
//!   gradients have no propagated bound: they are held to 2^-10 radians.
//! - **Cost**: with shadows off, the evaluations spent after marching (normals, colour,
//!   occlusion) must be exactly the reference's.
//! - **Non-finite** values anywhere in the candidate are unexplained.
//! - **Loops the driver cut.** A GPU kernel notes in each record whether its driver ended the
//!   pixel's loops early ([`Render::loops_cut`]: llvmpipe stops every loop of a SIMD vector of
//!   invocations after 65,535 iterations in all, which long walks of big groups reach). Any
//!   disagreement there is put down to that ([`Category::LoopLimit`]), and the summary warns
//!   that the picture is wrong there.
//!
//! Explained pixels are expected to stay under 1% of an image ([`Report::explained_fraction`]).

mod report;

pub use report::{Category, Fault, Faults, Mismatch, Report};

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use sdf_dsl::eval::{Bounded, Tape, Wanted, WgslF32};
use sdf_dsl::program::Program;
use sdf_march::shade::{self, gradient_estimate};
use sdf_march::{
    Marching, NormalMethod, Outcome, Pixel, Render, Sample, Shading, Shadows, TINY, View,
    ViewError, constants, constants::NORMAL_STEP, march, pixel_uv, prepass, ray_dir,
};

const ULP: f64 = 1.0 / 8_388_608.0; // 2^-23, relative
/// How far the GPU's ray direction may be from the exact one: a few roundings in
/// `getRayDir` (normalisations through `inverseSqrt` at 2 ULP, a cross product, a sum).
const RAY_DIR_ERROR: f64 = 16.0 * ULP;
/// How near a tie an over-relaxed step's overlap test must be, relative to the step, for a
/// rounding to be able to decide it: the f32 and f64 marches reach it by slightly different
/// points (their ω are ratios of differences of distances).
pub const OVERLAP_TIE: f64 = 1e-3;
/// How far, in refinement tolerances (`REFINE_TOLERANCE ε`), the f32 reading errors of a
/// secant step's two samples may move the step before a rounding can decide where the
/// refinement stops: the step is `-d_b Δt / Δd`, and an error `e` in each reading moves it by
/// up to `|step| (e_a + e_b) / |Δd|`.
pub const REFINE_TIE: f64 = 0.25;
/// How near a tie the cone pre-pass's stop test (`g < PREPASS_STOP f`) must be, relative to
/// `f`, for a rounding to be able to decide it: then the tile's rays may start a cone step
/// earlier or later (a fused multiply-add on the card suffices), and march a different number
/// of steps to the same surface.
pub const PREPASS_TIE: f64 = 1e-3;
/// The clearances, in hit thresholds, at which a rounding can decide between stopping and
/// passing.
const GRAZE_BAND: std::ops::RangeInclusive<f64> = 0.5..=2.0;
/// Angle tolerance of forward-mode gradient normals, which have no propagated bound.
const GRADIENT_NORMAL_TOLERANCE: f64 = 1.0 / 1024.0;

/// What the reference finds for one pixel.
struct Reference {
    outcome: Outcome,
    t: f64,
    steps: u32,
    /// The smallest distance read before the march ended, over the hit threshold where it was
    /// read (infinite when it ended at once).
    clearance: f64,
    /// Where the march read a distance in the graze band ([`GRAZE_BAND`] thresholds): a
    /// rounding may have stopped a nearly equal ray there.
    grazes: Vec<f64>,
    /// Evaluations after marching (normals, colour, shadows, occlusion).
    shading_cost: u32,
    /// Some over-relaxed step was within [`OVERLAP_TIE`] of failing or passing its overlap
    /// test.
    overlap_tie: bool,
    /// Some secant step of a refinement was ill-conditioned ([`REFINE_TIE`]).
    refinement_tie: bool,
    /// The pixel's tile's cone stopped, or went on, within [`PREPASS_TIE`] of its stop test.
    prepass_tie: bool,
}

/// Compares `candidate` (a render of `view` of `program` by any backend) with the f64 CPU
/// mirror, pixel by pixel.
pub fn cross_check(
    program: &Program,
    view: &View,
    candidate: &Render<f32>,
    adapter: &str,
) -> Result<Report, ViewError> {
    let tapes = Tapes::checked(program, view, candidate)?;
    let (w, h) = (view.width, view.height);
    let verdicts: Vec<(Category, Option<Mismatch>, f64)> = (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let mut check = tapes.pixel_check();
            (0..w)
                .map(|x| check.verdict(x, y, candidate))
                .collect::<Vec<_>>()
        })
        .collect();
    Ok(Report::new(view, adapter, verdicts))
}

/// The verdict on pixel (x, y) of `candidate` alone, and a mismatch's detail: what
/// [`cross_check`] finds there, without marching the rest of the image.
pub fn check_pixel(
    program: &Program,
    view: &View,
    candidate: &Render<f32>,
    x: u32,
    y: u32,
) -> Result<(Category, Option<Mismatch>), ViewError> {
    let tapes = Tapes::checked(program, view, candidate)?;
    if x >= view.width || y >= view.height {
        let (width, height) = (view.width, view.height);
        return Err(ViewError::PixelOutside {
            x,
            y,
            width,
            height,
        });
    }
    let (category, mismatch, _) = tapes.pixel_check().verdict(x, y, candidate);
    Ok((category, mismatch))
}

/// What the checks of one view evaluate: the f64 field as the candidate's, and the bound on
/// an f32 reading's error, both pruned where the view prunes (a pruned bound still covers the
/// unpruned f32 reading: sdf-dsl's `eval/pruned.rs` says why).
struct Tapes<'v> {
    field: sdf_march::Tapes,
    bounded: Tape,
    view: &'v View,
    marching: Marching,
}

impl<'v> Tapes<'v> {
    fn checked(
        program: &Program,
        view: &'v View,
        candidate: &Render<f32>,
    ) -> Result<Tapes<'v>, ViewError> {
        view.validate_for(program)?;
        if (candidate.width, candidate.height) != (view.width, view.height) {
            let (w, h) = (candidate.width, candidate.height);
            return Err(ViewError::RenderSize(w, h, view.width, view.height));
        }
        Ok(Tapes {
            field: sdf_march::Tapes::new(program, view.settings.prune),
            bounded: if view.settings.prune {
                Tape::distance(program)
            } else {
                Tape::unpruned(program, Wanted::Distance)
            },
            view,
            marching: Marching::new(program, view),
        })
    }

    /// A checker of pixels, with evaluators of its own (one per thread).
    fn pixel_check(&self) -> PixelCheck<'v, '_> {
        PixelCheck {
            field: self.field.field::<f64>(&self.view.params),
            error: self.bounded.evaluator_with(&self.view.params),
            view: self.view,
            marching: self.marching,
        }
    }
}

struct PixelCheck<'a, 't> {
    field: sdf_march::Field<'t, f64>,
    error: sdf_dsl::eval::Evaluator<'t, Bounded<WgslF32>>,
    view: &'a View,
    marching: Marching,
}

impl PixelCheck<'_, '_> {
    /// The verdict for pixel (x, y) of `candidate`: a disagreement where the driver cut the
    /// pixel's loops is [`Category::LoopLimit`], whatever else the reference finds.
    fn verdict(
        &mut self,
        x: u32,
        y: u32,
        candidate: &Render<f32>,
    ) -> (Category, Option<Mismatch>, f64) {
        let (category, mismatch, depth_err) = self.run(x, y, candidate.pixel(x, y));
        match mismatch {
            Some(m) if candidate.loops_cut(x, y) => {
                let what = format!("{}; the driver cut this pixel's loops", m.what);
                let m = Mismatch {
                    category: Category::LoopLimit,
                    what,
                    ..m
                };
                (Category::LoopLimit, Some(m), depth_err)
            }
            _ => (category, mismatch, depth_err),
        }
    }

    /// The verdict for pixel (x, y), a mismatch's detail, and the relative depth error.
    fn run(&mut self, x: u32, y: u32, got: &Pixel<f32>) -> (Category, Option<Mismatch>, f64) {
        let view = self.view;
        let s = &view.settings;
        let eps = s.epsilon as f64;
        let mismatch = |category, fault, what: String| {
            Some(Mismatch {
                x,
                y,
                category,
                fault,
                what,
            })
        };
        if !(got.ray.t.is_finite() && got.color.is_finite() && got.normal.is_finite()) {
            let what = format!(
                "non-finite output: t {}, colour {}, normal {}",
                got.ray.t, got.color, got.normal
            );
            return (
                Category::NonFinite,
                mismatch(Category::NonFinite, Fault::NonFinite, what),
                0.0,
            );
        }
        let ro = view.camera.position.as_dvec3();
        let rd = ray_dir(pixel_uv::<f64>(x, y, view.width, view.height), &view.camera);
        let reference = self.reference(x, y, ro, rd);
        let grazing = GRAZE_BAND.contains(&reference.clearance);
        let budget = reference.steps + 2 >= s.max_steps;
        let explained = if grazing {
            Some(Category::Grazing)
        } else if budget {
            Some(Category::StepBudget)
        } else if reference.overlap_tie {
            Some(Category::OverlapTie)
        } else if reference.refinement_tie {
            Some(Category::RefinementTie)
        } else if reference.prepass_tie {
            Some(Category::PrepassTie)
        } else {
            None
        };
        if got.ray.outcome != reference.outcome {
            let what = format!(
                "outcome {} where the reference has {} (t {:.6} vs {:.6}, clearance {:.3} thresholds)",
                got.ray.outcome.name(),
                reference.outcome.name(),
                got.ray.t,
                reference.t,
                reference.clearance
            );
            let category = explained.unwrap_or(Category::Unexplained);
            return (category, mismatch(category, Fault::Outcome, what), 0.0);
        }
        let mut depth_err = 0.0;
        if reference.outcome == Outcome::Hit {
            let (bound, slope) = self.depth_bound(ro, rd, &reference);
            let diff = (got.ray.t as f64 - reference.t).abs();
            depth_err = diff / reference.t.max(eps);
            if diff > bound {
                // A hit where the reference grazed (within a footprint of one of its graze
                // samples) and went on to a surface behind: a rounding decided the graze.
                let t = got.ray.t as f64;
                let at_graze = reference
                    .grazes
                    .iter()
                    .any(|&g| (t - g).abs() <= self.marching.threshold(g));
                // Or, after a tie that a rounding decided, the two marches went different
                // ways and ended on different surfaces: explained only where the
                // candidate's hit is on a surface in f64 too.
                let (category, why) = if at_graze {
                    (Category::Grazing, ", at a graze")
                } else {
                    match explained.filter(|_| self.on_a_surface(ro, rd, t)) {
                        Some(tie) => (tie, ", on a surface in f64 too, after a tie"),
                        None => (Category::Unexplained, ""),
                    }
                };
                let what = format!(
                    "depth {:.7} where the reference has {:.7}: off by {diff:.3e}, bound {bound:.3e} (slope {slope:.3}){why}",
                    got.ray.t, reference.t,
                );
                return (category, mismatch(category, Fault::Depth, what), depth_err);
            }
        }
        if got.ray.steps.abs_diff(reference.steps) > 1 {
            let what = format!(
                "{} steps where the reference takes {}",
                got.ray.steps, reference.steps
            );
            let category = explained.unwrap_or(Category::Unexplained);
            return (category, mismatch(category, Fault::Steps, what), depth_err);
        }
        if reference.outcome == Outcome::Hit && view.lighting.shading == Shading::Shaded {
            if let Some(what) = self.normal_mismatch(ro, rd, got) {
                let m = mismatch(Category::Unexplained, Fault::Normal, what);
                return (Category::Unexplained, m, depth_err);
            }
            let cost = got.evaluations.saturating_sub(got.ray.steps);
            if view.lighting.shadows == Shadows::Off && cost != reference.shading_cost {
                let what = format!(
                    "{cost} evaluations after marching where the reference spends {}",
                    reference.shading_cost
                );
                let m = mismatch(Category::Unexplained, Fault::Cost, what);
                return (Category::Unexplained, m, depth_err);
            }
        }
        (Category::Agree, None, depth_err)
    }

    fn reference(&mut self, x: u32, y: u32, ro: DVec3, rd: DVec3) -> Reference {
        let view = self.view;
        let marching = self.marching;
        let field = &mut self.field;
        let mut prepass_tie = false;
        let start = match marching.prepass {
            true => {
                let (axis, spread) = prepass::cone::<f64>(view, prepass::tile_of(x, y));
                let stop = constants::PREPASS_STOP as f64;
                let margin = |f: f64, g: f64| ((g - stop * f) / f.abs().max(TINY as f64)).abs();
                let visit = |f, g| prepass_tie |= margin(f, g) < PREPASS_TIE;
                let sdf = |p| field.distance(p);
                prepass::start_visiting(sdf, ro, axis, spread, &marching, visit).0
            }
            false => 0.0,
        };
        let mut clearance = f64::INFINITY;
        let mut grazes = Vec::new();
        let refines = marching.settings.method.refines();
        let epsilon = marching.settings.epsilon as f64;
        let scale = marching.step_scale as f64;
        let (mut previous, mut overlap_tie) = (None::<Sample<f64>>, false);
        let (mut before, mut refinement_tie) = (None::<Sample<f64>>, false);
        let tolerance = constants::REFINE_TOLERANCE as f64 * epsilon;
        let error = &mut self.error;
        // The f32 reading error at t along the ray, and the field's change over the point's
        // rounding (the field's slope taken as 1).
        let mut reading = |t: f64| {
            let p = ro + rd * t;
            error.bounded(p.as_vec3()).1 + 2.0 * ULP * p.abs().max_element()
        };
        self.field.evaluations = 0;
        let field = &mut self.field;
        let ray = march::<f64>(
            |p| field.distance(p),
            ro,
            rd,
            &marching,
            start,
            |sample: Sample<f64>| {
                let threshold = marching.threshold(sample.t);
                let ratio = if sample.d >= threshold {
                    sample.d / threshold
                } else if refines && sample.d.abs() >= epsilon {
                    sample.d.abs() / epsilon
                } else {
                    f64::INFINITY
                };
                clearance = clearance.min(ratio);
                if GRAZE_BAND.contains(&ratio) {
                    grazes.push(sample.t);
                }
                if let Some(p) = previous.filter(|_| refines) {
                    let (step, radius) = (sample.t - p.t, p.d.abs() * scale);
                    if step > radius * (1.0 + OVERLAP_TIE) {
                        let overlap = (radius + sample.d.abs() * scale - step) / step;
                        overlap_tie |= overlap.abs() < OVERLAP_TIE;
                    }
                }
                // Was this sample the secant step from the two before it, and ill-conditioned?
                if let (Some(a), Some(b)) = (before.filter(|_| refines), previous) {
                    let (dt, dd) = (b.t - a.t, b.d - a.d);
                    if dt > TINY as f64 && dd < -(TINY as f64) {
                        let step = -b.d * dt / dd;
                        if (sample.t - (b.t + step)).abs() <= 1e-9 * (1.0 + sample.t.abs()) {
                            let wobble = step.abs() * (reading(a.t) + reading(b.t)) / -dd;
                            refinement_tie |= wobble > REFINE_TIE * tolerance;
                        }
                    }
                }
                before = previous;
                previous = Some(sample);
            },
        );
        let marched = self.field.evaluations;
        let light = view.light_dir().as_dvec3();
        shade::shade(
            &mut self.field,
            &ray,
            ro,
            rd,
            light,
            &view.lighting,
            &view.settings,
        );
        Reference {
            outcome: ray.outcome,
            t: ray.t,
            steps: ray.steps,
            clearance,
            grazes,
            shading_cost: self.field.evaluations - marched,
            overlap_tie,
            refinement_tie,
            prepass_tie,
        }
    }

    /// The error of the candidate's field reading at `p` (an f32 point), and the field's
    /// change over the rounding of the point: `|∇f|` times `ulps` ULPs of `|p|`.
    fn reading_error(&mut self, p: DVec3, gradient: f64, ulps: f64) -> f64 {
        let (_, e) = self.error.bounded(p.as_vec3());
        e + gradient * ulps * ULP * p.abs().max_element()
    }

    /// Whether the field in f64 reads within the candidate's stopping threshold (and its
    /// reading error) of zero at depth `t` of the ray: a surface is there.
    fn on_a_surface(&mut self, ro: DVec3, rd: DVec3, t: f64) -> bool {
        let p = ro + rd * t;
        let grad = self.field.gradient(p).length().max(1.0);
        let delta = self.reading_error(p, grad, 2.0) + grad * RAY_DIR_ERROR * t;
        self.field.distance(p).abs() <= self.stopping_threshold() + delta
    }

    /// How far from zero the field may read where a march stops: ε for the chapter's loop
    /// (from above), 2ε after a refinement (on either side).
    fn stopping_threshold(&self) -> f64 {
        let epsilon = self.marching.settings.epsilon as f64;
        if self.marching.settings.method.refines() {
            2.0 * epsilon
        } else {
            epsilon
        }
    }

    fn depth_bound(&mut self, ro: DVec3, rd: DVec3, r: &Reference) -> (f64, f64) {
        // Both marches end where the field reads below ε: the chapter's loop from above, a
        // refinement on either side.
        let threshold = self.stopping_threshold();
        let p = ro + rd * r.t;
        let g = self.field.gradient(p);
        let slope = g.dot(rd).abs();
        let grad = g.length().max(1.0);
        // The point ro + rd t is rounded twice (product and sum, or once fused) and the
        // direction carries its own error, which moves the point by t times it.
        let delta = self.reading_error(p, grad, 2.0) + grad * RAY_DIR_ERROR * r.t;
        let accumulation = r.steps as f64 * ULP * r.t.abs();
        (
            (threshold + 2.0 * delta) / slope.max(1e-9) + accumulation,
            slope,
        )
    }

    fn normal_mismatch(&mut self, ro: DVec3, rd: DVec3, got: &Pixel<f32>) -> Option<String> {
        let method = self.view.lighting.normals;
        let t = got.ray.t as f64;
        let p = ro + rd * t;
        let g = gradient_estimate(&mut self.field, p, method);
        let n = g.normalize_or_zero();
        let reading = match method {
            NormalMethod::Gradient => GRADIENT_NORMAL_TOLERANCE,
            NormalMethod::Central | NormalMethod::Tetrahedron => {
                let k = if method == NormalMethod::Central {
                    2.0
                } else {
                    4.0
                };
                let h = NORMAL_STEP as f64;
                let grad = self.field.gradient(p).length().max(1.0);
                let reading = self.reading_error(p, grad, 3.0) + grad * ULP * h;
                3f64.sqrt() * k * reading / g.length().max(1e-300)
            }
        };
        if reading > 0.25 {
            return None; // the estimate is mostly rounding: no direction to compare
        }
        // Normalising in f32 adds a few ULPs of angle.
        let bound = reading + 8.0 * ULP;
        let angle = angle_between(n, got.normal.as_dvec3());
        if angle <= bound {
            return None;
        }
        // The candidate's hit point is its own rounding of ro + rd t, with its own ray
        // direction: within `radius` of p. Where the estimate turns fast with the point
        // (a difference quotient straddling a crease), that moves the normal too: add the
        // largest turn over the six points at that distance along the axes.
        let radius = 4.0 * ULP * p.abs().max_element() + RAY_DIR_ERROR * t;
        let spread = [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            -DVec3::X,
            -DVec3::Y,
            -DVec3::Z,
        ]
        .into_iter()
        .map(|axis| {
            angle_between(
                n,
                gradient_estimate(&mut self.field, p + axis * radius, method),
            )
        })
        .fold(0.0, f64::max);
        let bound = bound + spread;
        (angle > bound || got.normal == Vec3::ZERO).then(|| {
            format!(
                "normal {} where the reference has {} ({angle:.3e} rad, bound {bound:.3e})",
                got.normal,
                Vec3::new(n.x as f32, n.y as f32, n.z as f32)
            )
        })
    }
}

/// The angle between two directions, by atan2 of the cross and dot products of the unit
/// vectors: acos of a dot product near 1 would turn an f32 normal's length error (1e-7)
/// into an angle of 5e-4.
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    let (a, b) = (a.normalize_or_zero(), b.normalize_or_zero());
    a.cross(b).length().atan2(a.dot(b))
}
