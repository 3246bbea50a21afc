//! The analyses' claims, tested against independent truth.
//!
//! - Exactness: where the Program says `Exact`, the distance equals the distance to a dense
//!   sampling of the field's zero set (within the sampling's covering radius); where it says
//!   `Bound`, |distance| never exceeds it. The ellipsoid, only a bound, must fail exactness.
//! - Lipschitz bounds hold on random pairs of points and on pairs along the gradient, and are
//!   within 2x of the worst ratio observed.
//! - Bounding boxes: outside the box, the field is positive.

use glam::DVec3;
use sdf_dsl::eval::{Dual, Tape};
use sdf_dsl::program::{Exactness, Program};
use sdf_tests::catalogue::{self, Case, Stated};
use sdf_tests::conformance::region;
use sdf_tests::rng::Rng;
use sdf_tests::surface::Surface;

/// Grid spacing of the surface sampling.
const SPACING: f64 = 0.03;

struct Sampled {
    surface: Surface,
    tests: Vec<DVec3>,
}

/// Samples the surface, and picks test points well inside the sampled region (so that the
/// nearest surface point of each was sampled): half random, half near the surface.
fn sample(program: &Program, seed: u64) -> Sampled {
    let tape = Tape::distance(program);
    let (lo, hi) = region(program);
    let f = |p: DVec3| tape.evaluator::<f64>().distance(p);
    let surface = Surface::sample(f, lo, hi, SPACING);
    let mut rng = Rng::new(seed);
    let mut eval = tape.evaluator::<f64>();
    let (inner_lo, inner_hi) = (lo + 0.45, hi - 0.45);
    let mut tests = Vec::new();
    while tests.len() < 300 {
        let p = if tests.len() % 2 == 0 || surface.points.is_empty() {
            rng.in_box(inner_lo, inner_hi)
        } else {
            let s = surface.points[(rng.next_u64() % surface.points.len() as u64) as usize];
            s + rng.direction() * rng.range(0.0, 0.3)
        };
        // Keep only points whose nearest surface point cannot lie outside the sampled box.
        let d = eval.distance(p).abs();
        let margin = (p - lo).min_element().min((hi - p).min_element());
        if p.cmpge(lo).all() && p.cmple(hi).all() && d + 0.05 < margin {
            tests.push(p);
        }
    }
    Sampled { surface, tests }
}

/// Worst violations of exactness and of boundedness over the test points.
fn exactness_errors(program: &Program, sampled: &Sampled) -> (f64, f64) {
    let tape = Tape::distance(program);
    let mut eval = tape.evaluator::<f64>();
    let tol = sampled.surface.covering_radius() + 1e-6;
    let (mut exact_err, mut bound_err) = (0.0f64, 0.0f64);
    for &p in &sampled.tests {
        let d = eval.distance(p).abs();
        let s = sampled.surface.distance(p);
        // The true distance D satisfies s - tol <= D <= s.
        exact_err = exact_err.max((d - s).max(s - tol - d).max(0.0));
        bound_err = bound_err.max(d - s);
    }
    (exact_err, bound_err)
}

fn claimed(case: &Case) -> Exactness {
    case.program().info().exactness
}

#[test]
fn primitives_are_classified_as_the_language_states() {
    for case in catalogue::PRIMITIVES {
        let expected = match case.stated.expect("primitives state their exactness") {
            Stated::Exact => Exactness::Exact,
            Stated::Bound => Exactness::Bound,
        };
        assert_eq!(claimed(case), expected, "{}", case.name);
    }
}

#[test]
fn exact_and_bound_claims_hold_against_surface_sampling() {
    let mut failures = Vec::new();
    let mut exact_checked = 0;
    for (i, case) in catalogue::all().enumerate() {
        let program = case.program();
        let claim = program.info().exactness;
        if claim == Exactness::NotBound || case.name == "empty" {
            continue;
        }
        let sampled = sample(&program, 100 + i as u64);
        assert!(
            sampled.surface.points.len() > 100,
            "{}: too few surface samples",
            case.name
        );
        let (exact_err, bound_err) = exactness_errors(&program, &sampled);
        if bound_err > 1e-6 {
            failures.push(format!(
                "{} claims {claim:?} but exceeds the distance by {bound_err}",
                case.name
            ));
        }
        if claim == Exactness::Exact {
            exact_checked += 1;
            if exact_err > 0.0 {
                failures.push(format!(
                    "{} claims Exact but is off by {exact_err} beyond the sampling tolerance",
                    case.name
                ));
            }
        }
    }
    assert!(
        exact_checked >= 15,
        "only {exact_checked} exact scenes were checked"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_ellipsoid_bound_fails_the_exactness_test() {
    let case = catalogue::PRIMITIVES
        .iter()
        .find(|c| c.name == "ellipsoid")
        .expect("in the catalogue");
    let program = case.program();
    let sampled = sample(&program, 7);
    let (exact_err, bound_err) = exactness_errors(&program, &sampled);
    assert!(
        exact_err > 0.02,
        "the ellipsoid looks exact (error {exact_err}): the test cannot fail"
    );
    assert!(
        bound_err <= 1e-6,
        "the ellipsoid bound exceeds the distance by {bound_err}"
    );
}

#[test]
fn lipschitz_bounds_hold_and_are_tight_within_2x() {
    let mut failures = Vec::new();
    for (i, case) in catalogue::all().enumerate() {
        let program = case.program();
        let info = program.info();
        let bound = info.lipschitz;
        if !bound.is_finite() {
            continue;
        }
        let tape = Tape::distance(&program);
        let mut f = tape.evaluator::<f64>();
        let mut g = tape.evaluator::<Dual<f64>>();
        let (mut lo, mut hi) = region(&program);
        // Twist and bend state their bound inside the bounding cylinder: sample inside the box.
        if matches!(case.name, "twist" | "bend") {
            let b = info.aabb.expect("bounded");
            (lo, hi) = (b.min, b.max);
        }
        let mut rng = Rng::new(900 + i as u64);
        let mut worst: f64 = 0.0;
        // Twist and bend: only inside the bounding cylinder (around Y, around Z).
        let cylinder = match case.name {
            "twist" => Some((1, info.aabb.expect("bounded").max.x)),
            "bend" => Some((2, info.aabb.expect("bounded").max.x)),
            _ => None,
        };
        let inside = |p: DVec3| {
            cylinder.is_none_or(|(axis, r): (usize, f64)| {
                let mut q = p;
                q[axis] = 0.0;
                q.length() <= r
            })
        };
        for k in 0..4000 {
            let a = rng.in_box(lo, hi);
            let b = if k % 2 == 0 {
                rng.in_box(lo, hi)
            } else {
                let (_, grad) = g.gradient(a.to_array());
                let dir = DVec3::from_array(grad).try_normalize().unwrap_or(DVec3::X);
                (a + dir * [1e-4, 1e-3, 1e-2, 0.1][k % 4]).clamp(lo, hi)
            };
            let dist = a.distance(b);
            if dist < 1e-9 || !inside(a) || !inside(b) {
                continue;
            }
            let ratio = (f.distance(a) - f.distance(b)).abs() / dist;
            worst = worst.max(ratio);
        }
        if worst > bound * (1.0 + 1e-6) + 1e-6 {
            failures.push(format!(
                "{}: observed ratio {worst} exceeds the Lipschitz bound {bound}",
                case.name
            ));
        }
        if bound > 0.0 && bound > 2.0 * worst {
            failures.push(format!(
                "{}: the Lipschitz bound {bound} is more than twice the worst observed {worst}",
                case.name
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fields_are_positive_outside_their_bounding_boxes() {
    let mut failures = Vec::new();
    for (i, case) in catalogue::all().enumerate() {
        let program = case.program();
        let Some(b) = program.info().aabb else {
            continue;
        };
        let tape = Tape::distance(&program);
        let mut f = tape.evaluator::<f64>();
        let mut rng = Rng::new(77 + i as u64);
        let (lo, hi) = if b.is_empty() {
            (DVec3::splat(-2.0), DVec3::splat(2.0))
        } else {
            (b.min - 1.0, b.max + 1.0)
        };
        for _ in 0..3000 {
            let p = rng.in_box(lo, hi);
            if b.expand(1e-9).contains(p) {
                continue;
            }
            let d = f.distance(p);
            if d <= 0.0 {
                failures.push(format!(
                    "{}: distance {d} at {p}, outside its box {b:?}",
                    case.name
                ));
                break;
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
