//! The conformance suite: one set of checks over the whole catalogue, run against every
//! evaluator backend through [`conformance_suite!`](crate::conformance_suite).
//!
//! - f32 against f64, within the error bound propagated through the Program (`Bounded`);
//! - f64 against the same propagation run in f64 (the two are the same computation);
//! - gradients against central finite differences, skipping points whose stencil crosses a
//!   branch (min/max choice, abs, select, rounding), detected by [`traced`](crate::traced);
//! - intervals: containment of every sampled value, and tightness: on a cube of side h the
//!   width stays within [`INTERVAL_TIGHTNESS`] x L x (the cube's diameter).

use glam::{DVec3, Vec3};
use sdf_dsl::Program;
use sdf_dsl::eval::{Bounded, CpuF32, Dual, Interval, Tape, WgslF32};
use sdf_runtime::gpu::Gpu;

use crate::catalogue::Case;
use crate::rng::Rng;
use crate::traced::{Traced, trace, trace_rounds};

/// How much wider than the true range of the field (at most L times the cube's diameter)
/// an interval may be. Interval arithmetic loses to the dependency problem (every `p.x` in a
/// formula is treated as independent); the worst scene of the catalogue is the hexagonal prism,
/// at about 4.7 (run with `SDF_REPORT_TIGHTNESS=1 cargo test --test conformance -- --nocapture`
/// to see each scene's). Boxes across which a `round` changes value (the cell boundaries of a
/// repetition) are exempt: there the field is continuous only by symmetry, which intervals
/// cannot see.
pub const INTERVAL_TIGHTNESS: f64 = 8.0;

/// `error <= tolerance`, false for NaN: a comparison that a NaN cannot pass.
fn within(error: f64, tolerance: f64) -> bool {
    error <= tolerance
}

/// A backend under test.
pub trait Backend {
    const NAME: &'static str;
    /// Checks one scene at the given points, returning a description of each failure.
    fn check(case: &Case, program: &Program, points: &[DVec3]) -> Vec<String>;
}

/// Runs a backend over cases, panicking with the failures found.
pub fn run<B: Backend>(cases: &[Case]) {
    let mut failures = Vec::new();
    for case in cases {
        let program = case.program();
        let points = points_for(&program, 0x5EED ^ case.name.len() as u64);
        for f in B::check(case, &program, &points) {
            failures.push(format!("{} / {}: {f}", B::NAME, case.name));
        }
    }
    if !failures.is_empty() {
        let shown: Vec<&str> = failures.iter().take(20).map(String::as_str).collect();
        panic!(
            "{} failures, first ones:\n{}",
            failures.len(),
            shown.join("\n")
        );
    }
}

/// Instantiates the suite for a backend: `conformance_suite!(MyBackend);` in a test module.
#[macro_export]
macro_rules! conformance_suite {
    ($backend:ty) => {
        #[test]
        fn primitives() {
            $crate::conformance::run::<$backend>($crate::catalogue::PRIMITIVES);
        }
        #[test]
        fn operations() {
            $crate::conformance::run::<$backend>($crate::catalogue::OPERATIONS);
        }
    };
}

/// Where the tests sample a scene: around its bounding box, half of the points pulled close
/// to the surface (where cancellation makes f32 hardest).
pub fn points_for(program: &Program, seed: u64) -> Vec<DVec3> {
    let (lo, hi) = region(program);
    let mut rng = Rng::new(seed);
    let tape = Tape::distance(program);
    let mut grad = tape.evaluator::<Dual<f64>>();
    let mut points = Vec::new();
    for i in 0..400 {
        let mut p = rng.in_box(lo, hi);
        if i % 2 == 1 {
            // A few Newton steps towards the zero set, then a small random offset.
            for _ in 0..8 {
                let (d, g) = grad.gradient(p.to_array());
                let g = DVec3::from_array(g);
                if g.length_squared() < 1e-12 || !d.is_finite() {
                    break;
                }
                p -= g * (d / g.length_squared());
            }
            let scale = [1e-5, 1e-3, 1e-1][i % 3];
            p += rng.direction() * scale * rng.unit();
        }
        if p.is_finite() && p.cmpge(lo - 1.0).all() && p.cmple(hi + 1.0).all() {
            points.push(p);
        }
    }
    points
}

/// The sampling region of a scene: its box grown by a margin, or a default cube.
pub fn region(program: &Program) -> (DVec3, DVec3) {
    match program.info().aabb {
        Some(b) if !b.is_empty() => {
            let lo = (b.min - 0.5).max(DVec3::splat(-3.0));
            let hi = (b.max + 0.5).min(DVec3::splat(3.0));
            (lo, hi)
        }
        _ => (DVec3::splat(-2.0), DVec3::splat(2.0)),
    }
}

fn f32_point(p: DVec3) -> Vec3 {
    p.as_vec3()
}

/// The plain f32 evaluator.
pub struct F32;
impl Backend for F32 {
    const NAME: &'static str = "f32";
    fn check(_: &Case, program: &Program, points: &[DVec3]) -> Vec<String> {
        let tape = Tape::distance(program);
        let mut f = tape.evaluator::<f32>();
        let mut b = tape.evaluator::<Bounded<CpuF32>>();
        let mut out = Vec::new();
        for &p in points {
            let q = f32_point(p);
            let d = f.distance(q) as f64;
            let (v, e) = b.bounded(q);
            if !within((d - v).abs(), e + 1e-9 * (1.0 + v.abs())) {
                out.push(format!("at {q}: f32 {d} vs f64 {v}, bound {e:e}"));
            }
        }
        out
    }
}

/// The f64 evaluator.
pub struct F64;
impl Backend for F64 {
    const NAME: &'static str = "f64";
    fn check(_: &Case, program: &Program, points: &[DVec3]) -> Vec<String> {
        let tape = Tape::distance(program);
        let mut f = tape.evaluator::<f64>();
        let mut b = tape.evaluator::<Bounded<CpuF32>>();
        let mut out = Vec::new();
        for &p in points {
            let q = f32_point(p);
            let d = f.distance(q.as_dvec3());
            let (v, e) = b.bounded(q);
            // The same computation in f64: it differs only by f64 rounding, which is the f32
            // bound scaled by 2^-29 (the ratio of the unit roundoffs).
            if !within((d - v).abs(), e * 2f64.powi(-29) + 1e-12 * (1.0 + v.abs())) {
                out.push(format!("at {q}: f64 {d} vs reference {v}"));
            }
        }
        out
    }
}

/// Forward-mode gradients (f64 and f32 duals).
pub struct Gradient;
impl Backend for Gradient {
    const NAME: &'static str = "gradient";
    fn check(_: &Case, program: &Program, points: &[DVec3]) -> Vec<String> {
        let tape = Tape::distance(program);
        let mut g64 = tape.evaluator::<Dual<f64>>();
        let mut g32 = tape.evaluator::<Dual<f32>>();
        let mut f32e = tape.evaluator::<f32>();
        let mut traced = tape.evaluator::<Traced>();
        let mut branch = |p: DVec3| trace(|| traced.eval_distance(p.to_array().map(Traced))).1;
        let mut f64e = tape.evaluator::<f64>();
        let h = 1e-6;
        let mut out = Vec::new();
        let mut checked = 0;
        for &p in points {
            let signature = branch(p);
            let stencil: Vec<DVec3> = [DVec3::X, DVec3::Y, DVec3::Z]
                .iter()
                .flat_map(|&e| [p + e * h, p - e * h])
                .collect();
            if stencil.iter().any(|&s| branch(s) != signature) {
                continue;
            }
            let mut fd_at = |h: f64| {
                let mut d = |e: DVec3| f64e.distance(p + e * h) - f64e.distance(p - e * h);
                DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z)) / (2.0 * h)
            };
            let (fd, coarse) = (fd_at(h), fd_at(4.0 * h));
            // Where the field curves on the scale of the stencil (next to an edge of a box,
            // say), finite differences themselves are wrong: skip where two step sizes
            // disagree.
            if (fd - coarse).length() > 2e-5 * (1.0 + fd.length()) {
                continue;
            }
            checked += 1;
            let (_, g) = g64.gradient(p.to_array());
            let g = DVec3::from_array(g);
            if !within((g - fd).length(), 1e-4 * (1.0 + g.length())) {
                out.push(format!("at {p}: gradient {g} vs finite differences {fd}"));
            }
            let q = p.as_vec3();
            let (v32, g32v) = g32.gradient(q.to_array());
            if v32 != f32e.distance(q) {
                out.push(format!(
                    "at {q}: f32 dual value {v32} differs from the f32 evaluator"
                ));
            }
            let g32v = Vec3::from_array(g32v).as_dvec3();
            let (_, gq) = g64.gradient(q.as_dvec3().to_array());
            let gq = DVec3::from_array(gq);
            if !within((g32v - gq).length(), 1e-3 * (1.0 + gq.length())) {
                out.push(format!("at {q}: f32 gradient {g32v} vs f64 gradient {gq}"));
            }
        }
        if checked < points.len() / 4 {
            out.push(format!(
                "only {checked} of {} points were away from branches",
                points.len()
            ));
        }
        out
    }
}

/// Interval arithmetic.
pub struct Intervals;
impl Backend for Intervals {
    const NAME: &'static str = "interval";
    fn check(case: &Case, program: &Program, points: &[DVec3]) -> Vec<String> {
        let tape = Tape::distance(program);
        let mut iv = tape.evaluator::<Interval>();
        let mut traced = tape.evaluator::<Traced>();
        let mut rounds =
            |p: DVec3| trace_rounds(|| traced.eval_distance(p.to_array().map(Traced))).2;
        let mut f = tape.evaluator::<f64>();
        let info = program.info();
        let mut rng = Rng::new(7 + case.name.len() as u64);
        let mut out = Vec::new();
        let mut worst: f64 = 0.0;
        for &p in points {
            for h in [0.2, 0.02, 0.002] {
                let (lo, hi) = (p - h / 2.0, p + h / 2.0);
                let r = iv.interval(
                    Interval::new(lo.x, hi.x),
                    Interval::new(lo.y, hi.y),
                    Interval::new(lo.z, hi.z),
                );
                let corners = sdf_dsl::program::Aabb::new(lo, hi).corners();
                let jumps = corners.iter().any(|&c| rounds(c) != rounds(corners[0]));
                let mut samples = vec![p];
                samples.extend(corners);
                samples.extend((0..4).map(|_| rng.in_box(lo, hi)));
                for s in samples {
                    let v = f.distance(s);
                    let slack = 1e-9 * (1.0 + v.abs());
                    if !(r.lo - slack <= v && v <= r.hi + slack) {
                        out.push(format!(
                            "at {s}: value {v} outside [{}, {}] of the box of side {h} around {p}",
                            r.lo, r.hi
                        ));
                    }
                }
                // Tightness, where a Lipschitz bound holds (twist and bend: inside the box).
                let inside = info.aabb.is_none_or(|b| b.contains(lo) && b.contains(hi));
                let bounded_region = !matches!(case.name, "twist" | "bend") || inside;
                if info.lipschitz.is_finite() && bounded_region && !jumps {
                    let allowed = info.lipschitz * h * 3f64.sqrt();
                    let ratio = r.width() / allowed.max(1e-300);
                    if info.lipschitz > 0.0 {
                        worst = worst.max(ratio);
                    }
                    if !within(r.width(), INTERVAL_TIGHTNESS * allowed + 1e-9) {
                        out.push(format!("at {p}: width {} on a cube of side {h} exceeds {INTERVAL_TIGHTNESS} x L x diameter = {}", r.width(), INTERVAL_TIGHTNESS * allowed));
                    }
                }
            }
        }
        if std::env::var_os("SDF_REPORT_TIGHTNESS").is_some() {
            eprintln!("interval tightness {}: worst ratio {worst:.2}", case.name);
        }
        out
    }
}

/// The GPU, opened once per test process. GPU tests never skip silently: without an adapter
/// they fail with the cause (which names the package to install), unless `SDF_SKIP_GPU=1`.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: std::sync::OnceLock<Result<Gpu, String>> = std::sync::OnceLock::new();
    if std::env::var("SDF_SKIP_GPU").is_ok_and(|v| v == "1") {
        eprintln!("GPU tests skipped: SDF_SKIP_GPU=1");
        return None;
    }
    match GPU.get_or_init(|| Gpu::new().map_err(|e| e.to_string())) {
        Ok(gpu) => Some(gpu),
        Err(e) => panic!("{e}"),
    }
}

/// The scene's WGSL on the GPU (the point sampler), within the error bound that the WGSL
/// specification's accuracy rules give for the same instruction sequence.
pub struct GpuPoints;
impl Backend for GpuPoints {
    const NAME: &'static str = "gpu";
    fn check(_: &Case, program: &Program, points: &[DVec3]) -> Vec<String> {
        let Some(gpu) = gpu() else { return Vec::new() };
        let q: Vec<Vec3> = points.iter().map(|p| f32_point(*p)).collect();
        let distances = match gpu.sample(program, &q) {
            Ok(d) => d,
            Err(e) => return vec![format!("{e} (adapter {})", gpu.adapter())],
        };
        let tape = Tape::distance(program);
        let mut b = tape.evaluator::<Bounded<WgslF32>>();
        let mut out = Vec::new();
        for (&p, &d) in q.iter().zip(&distances) {
            let (v, e) = b.bounded(p);
            let d = d as f64;
            if !within((d - v).abs(), e + 1e-9 * (1.0 + v.abs())) {
                out.push(format!(
                    "at {p}: GPU {d} vs f64 {v}, bound {e:e} (adapter {})",
                    gpu.adapter()
                ));
            }
        }
        out
    }
}
