//! The analyses' claims hold for every parameter value in its declared range, tested against
//! independent truth at sampled values: every corner of the parameters' box of ranges (both
//! ends of each) and random interior points.
//!
//! - Lipschitz bounds: |f(a) - f(b)| <= L |a - b| on random pairs and on short steps along
//!   the gradient, for the scene and for every subtree that reads a parameter (each lowered
//!   on its own, so its facts are checked in its own coordinates); for twist and bend inside
//!   the bounding cylinder, where the analysis states them.
//! - Bounding boxes: outside the box (far from it, and just past each face) the field is
//!   positive.
//! - `Exact` and `Bound`: against a sampling of the field's zero set, at the all-low and
//!   all-high corners and one interior point.
//!
//! And the suite can fail: claims derived with a parameter pinned at its default (declared
//! with the one-point range `d..=d`) are violated at the end of the real range.
//!
//! Run with `-- --nocapture` for the worst ratios and margins observed. Two ignored tests at
//! the end reproduce violations these checks found (`-- --ignored`).

use glam::DVec3;
use sdf_dsl::eval::{Dual, Tape};
use sdf_dsl::prelude::*;
use sdf_dsl::program::{Aabb, Exactness, ShapeInfo};
use sdf_tests::conformance::region;
use sdf_tests::rng::Rng;
use sdf_tests::surface::Surface;

/// How a scene declares its parameters: over their ranges, or pinned at their defaults.
#[derive(Clone, Copy, PartialEq)]
enum Declare {
    OverRange,
    AtDefault,
}

impl Declare {
    /// A parameter over `lo..=hi`, or pinned at `default`.
    fn range(self, name: &str, default: f32, lo: f32, hi: f32) -> Num {
        match self {
            Declare::OverRange => param_in(name, default, lo..=hi),
            Declare::AtDefault => param_in(name, default, default..=default),
        }
    }
    /// A parameter declared as `param(name, default)` would be: half to twice the default.
    fn around(self, name: &str, default: f32) -> Num {
        let r = ParamRange::around(default);
        self.range(name, default, r.min, r.max)
    }
}

struct Scene {
    name: &'static str,
    build: fn(Declare) -> Shape,
}

/// Scenes whose parameters feed every operation and primitive size the analyses reason about.
fn scenes() -> Vec<Scene> {
    vec![
        Scene {
            name: "translate",
            build: |p| {
                box3(vec3(0.5, 0.3, 0.4)).translate(vec3(
                    p.around("tx", 0.4),
                    p.range("ty", 0.0, -0.5, 0.5),
                    0.1,
                ))
            },
        },
        Scene {
            name: "rotate_angle",
            build: |p| box3(vec3(0.9, 0.3, 0.5)).rotate_z(p.range("a", 0.5, -1.5, 1.5)),
        },
        Scene {
            name: "rotate_axis",
            build: |p| {
                box3(vec3(0.9, 0.3, 0.5)).rotate(
                    vec3(
                        1.0,
                        p.range("ay", 0.5, -1.0, 2.0),
                        p.range("az", 0.3, 0.2, 1.0),
                    ),
                    p.around("b", 0.8),
                )
            },
        },
        Scene {
            name: "scale",
            build: |p| box3(vec3(0.5, p.range("h", 0.3, 0.1, 0.5), 0.4)).scale(p.around("s", 1.2)),
        },
        Scene {
            name: "scale3",
            build: |p| {
                sphere(0.5).scale3(vec3(p.around("sx", 1.5), 1.0, p.range("sz", 0.7, 0.4, 1.0)))
            },
        },
        Scene {
            name: "round",
            build: |p| box3(vec3(0.6, 0.4, 0.5)).round(p.range("r", 0.1, 0.0, 0.3)),
        },
        Scene {
            name: "onion",
            build: |p| sphere(p.range("R", 0.8, 0.5, 1.2)).onion(p.range("t", 0.1, 0.06, 0.2)),
        },
        Scene {
            name: "twist",
            build: |p| {
                box3(vec3(0.5, p.range("h", 0.8, 0.5, 1.2), 0.3))
                    .twist(p.range("k", 1.0, -2.0, 2.0))
            },
        },
        Scene {
            name: "bend",
            build: |p| {
                box3(vec3(p.range("w", 1.0, 0.6, 1.2), 0.2, 0.3))
                    .bend(p.range("kb", 0.5, -1.0, 1.0))
            },
        },
        Scene {
            name: "displace",
            build: |p| {
                sphere(1.0).displace(
                    p.range("amp", 0.05, 0.0, 0.1),
                    p.range("freq", 5.0, 2.0, 8.0),
                )
            },
        },
        Scene {
            name: "smooth_union",
            build: |p| {
                smooth_union(
                    p.range("k", 0.3, 0.05, 0.6),
                    sphere(0.5).translate(vec3(0.45, 0.0, 0.0)),
                    box3(vec3(0.3, 0.4, 0.3)).translate(vec3(-0.4, 0.0, 0.0)),
                )
            },
        },
        Scene {
            name: "repeat_limited",
            build: |p| {
                sphere(p.range("rr", 0.3, 0.2, 0.35)).repeat_limited(
                    vec3(p.range("c", 1.0, 0.8, 1.5), 0.0, 0.0),
                    vec3(1.0, 0.0, 0.0),
                )
            },
        },
        Scene {
            name: "repeat",
            build: |p| sphere(0.4).repeat(vec3(p.range("pc", 1.2, 0.8, 2.0), 0.0, 1.5)),
        },
        Scene {
            name: "mirror",
            build: |p| {
                sphere(0.4)
                    .translate(vec3(p.range("mx", 0.7, 0.4, 1.0), 0.2, 0.0))
                    .mirror_x()
            },
        },
        Scene {
            name: "elongate",
            build: |p| {
                sphere(0.5).elongate(vec3(
                    p.range("ex", 0.6, 0.0, 1.0),
                    0.0,
                    p.range("ez", 0.3, 0.1, 0.5),
                ))
            },
        },
        Scene {
            name: "box3",
            build: |p| box3(vec3(p.around("bx", 0.5), p.range("by", 0.3, 0.1, 0.6), 0.4)),
        },
        Scene {
            name: "torus",
            build: |p| torus(p.range("R", 0.8, 0.5, 1.2), p.range("r", 0.2, 0.1, 0.3)),
        },
        Scene {
            name: "capsule",
            build: |p| {
                capsule(
                    vec3(p.range("ax", -0.5, -1.0, 0.0), -0.3, 0.1),
                    vec3(0.6, p.around("by", 0.4), -0.2),
                    p.range("cr", 0.3, 0.1, 0.5),
                )
            },
        },
        Scene {
            name: "cone",
            build: |p| cone(p.range("ca", 0.5, 0.2, 1.0), p.range("ch", 1.0, 0.6, 1.5)),
        },
        Scene {
            name: "union_of_transforms",
            build: |p| {
                let r = p.around("r", 0.4);
                sphere(r.clone()).translate(vec3(p.range("ux", 0.6, 0.2, 1.0), 0.0, 0.0))
                    | box3(vec3(r.clone(), 0.3, r)).rotate_y(p.range("uy", 0.3, 0.0, 1.5))
            },
        },
    ]
}

/// Parameter values to test: every corner of the box of ranges (for up to 3 parameters, else
/// the two extreme corners and random ones), then `interior` random points inside. Each must
/// be accepted, and a value just past either end of a range refused.
fn settings(program: &Program, rng: &mut Rng, interior: usize) -> Vec<Vec<f32>> {
    let params = program.params();
    let n = params.len();
    let corner = |mask: u32| -> Vec<f32> {
        params
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if mask >> i & 1 == 0 {
                    p.range.min
                } else {
                    p.range.max
                }
            })
            .collect()
    };
    let mut out: Vec<Vec<f32>> = if n <= 3 {
        (0..1u32 << n).map(corner).collect()
    } else {
        let mut c = vec![corner(0), corner(u32::MAX)];
        c.extend((0..6).map(|_| corner(rng.next_u64() as u32)));
        c
    };
    for _ in 0..interior {
        out.push(
            params
                .iter()
                .map(|p| {
                    let (lo, hi) = (p.range.min as f64, p.range.max as f64);
                    (rng.range(lo, hi) as f32).clamp(p.range.min, p.range.max)
                })
                .collect(),
        );
    }
    for values in &out {
        program
            .check_param_values(values)
            .unwrap_or_else(|e| panic!("a value in range is refused: {e}"));
    }
    for (i, p) in params.iter().enumerate() {
        let step = 1e-3 * (1.0 + p.range.max.abs().max(p.range.min.abs()));
        for bad in [p.range.min - step, p.range.max + step] {
            let mut values: Vec<f32> = params.iter().map(|q| q.default).collect();
            values[i] = bad;
            assert!(
                program.check_param_values(&values).is_err(),
                "`{}` = {bad} is outside {} but accepted",
                p.name,
                p.range
            );
        }
    }
    out
}

/// Where the Lipschitz bound of a twist or bend holds: (axis, radius) of its cylinder.
fn cylinder(shape: &Shape, info: &ShapeInfo) -> Option<(usize, f64)> {
    let axis = match shape.op().name() {
        "twist" => 1,
        "bend" => 2,
        _ => return None,
    };
    Some((axis, info.aabb.expect("twist and bend are bounded").max.x))
}

/// Whether a twist or bend sits below the root (then the bound holds only in a region that
/// these tests do not describe).
fn bends_below(shape: &Shape) -> bool {
    let mut stack: Vec<&Shape> = shape.children().iter().collect();
    while let Some(s) = stack.pop() {
        if matches!(s.op().name(), "twist" | "bend") {
            return true;
        }
        stack.extend(s.children());
    }
    false
}

/// The largest |f(a) - f(b)| / |a - b| found in [lo, hi] (and inside `cylinder`), on random
/// pairs and on short steps along the gradient.
fn worst_ratio(
    tape: &Tape,
    values: &[f32],
    (lo, hi): (DVec3, DVec3),
    cylinder: Option<(usize, f64)>,
    rng: &mut Rng,
    pairs: usize,
) -> f64 {
    let mut f = tape.evaluator_with::<f64>(values);
    let mut g = tape.evaluator_with::<Dual<f64>>(values);
    let inside = |p: DVec3| {
        cylinder.is_none_or(|(axis, r)| {
            let mut q = p;
            q[axis] = 0.0;
            q.length() <= r
        })
    };
    let mut worst: f64 = 0.0;
    for k in 0..pairs {
        let a = rng.in_box(lo, hi);
        if !inside(a) {
            continue;
        }
        let b = if k % 2 == 0 {
            rng.in_box(lo, hi)
        } else {
            let (_, grad) = g.gradient(a.to_array());
            let dir = DVec3::from_array(grad)
                .try_normalize()
                .unwrap_or_else(|| rng.direction());
            (a + dir * [1e-4, 1e-3, 1e-2, 0.1][k / 2 % 4]).clamp(lo, hi)
        };
        let dist = a.distance(b);
        if dist < 1e-9 || !inside(b) {
            continue;
        }
        worst = worst.max((f.distance(a) - f.distance(b)).abs() / dist);
    }
    worst
}

/// The smallest field value found outside `b`: at random points around it and just past its
/// faces. Positive when the box claim holds.
fn least_outside(tape: &Tape, values: &[f32], b: Aabb, rng: &mut Rng, points: usize) -> f64 {
    let mut f = tape.evaluator_with::<f64>(values);
    let mut least = f64::INFINITY;
    for k in 0..points {
        let p = if k % 2 == 0 {
            rng.in_box(b.min - 1.0, b.max + 1.0)
        } else {
            let mut p = rng.in_box(b.min, b.max);
            let axis = (rng.next_u64() % 3) as usize;
            let gap = 10f64.powf(rng.range(-4.0, -0.5));
            p[axis] = if rng.unit() < 0.5 {
                b.max[axis] + gap
            } else {
                b.min[axis] - gap
            };
            p
        };
        if b.expand(1e-9).contains(p) {
            continue;
        }
        least = least.min(f.distance(p));
    }
    least
}

/// Grid spacing of the surface sampling (every scene's thinnest part is thicker than a cell).
const SPACING: f64 = 0.04;

/// The worst excess of |f| over the distance to the sampled zero set (a `Bound` violation),
/// and the worst departure from that distance beyond the sampling's tolerance (an `Exact`
/// violation), over test points whose nearest surface point lies in the sampled region.
fn exactness_errors(tape: &Tape, values: &[f32], rng: &mut Rng) -> (f64, f64) {
    let (lo, hi) = region(tape.program());
    let surface = Surface::sample(
        |p| tape.evaluator_with::<f64>(values).distance(p),
        lo,
        hi,
        SPACING,
    );
    assert!(surface.points.len() > 100, "too few surface samples");
    let mut f = tape.evaluator_with::<f64>(values);
    let tol = surface.covering_radius() + 1e-6;
    let (mut bound_err, mut exact_err) = (0.0f64, 0.0f64);
    let mut tested = 0;
    while tested < 200 {
        let p = if tested % 2 == 0 {
            rng.in_box(lo + 0.3, hi - 0.3)
        } else {
            let s = surface.points[(rng.next_u64() % surface.points.len() as u64) as usize];
            s + rng.direction() * rng.range(0.0, 0.3)
        };
        let d = f.distance(p).abs();
        let margin = (p - lo).min_element().min((hi - p).min_element());
        if !(p.cmpge(lo).all() && p.cmple(hi).all() && d + 0.05 < margin) {
            continue;
        }
        tested += 1;
        let s = surface.distance(p);
        bound_err = bound_err.max(d - s);
        exact_err = exact_err.max((d - s).max(s - tol - d).max(0.0));
    }
    (bound_err, exact_err)
}

/// Every subtree of `root`, the root first.
fn subtrees(root: &Shape) -> Vec<Shape> {
    let mut out = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(s) = stack.pop() {
        stack.extend(s.children().iter().cloned());
        out.push(s);
    }
    out
}

fn lowered(name: &str, shape: &Shape) -> Program {
    lower(shape).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The sampling box for a Lipschitz check: the region around the box, or for a twist or bend
/// the box of its cylinder.
fn lipschitz_region(program: &Program, cylinder: Option<(usize, f64)>) -> (DVec3, DVec3) {
    match (cylinder, program.info().aabb) {
        (Some(_), Some(b)) => (b.min, b.max),
        _ => region(program),
    }
}

#[test]
fn lipschitz_bounds_hold_over_the_ranges() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for (i, scene) in scenes().iter().enumerate() {
        let root = (scene.build)(Declare::OverRange);
        let (mut worst_root, mut bound_root) = (0.0f64, 0.0);
        for (j, shape) in subtrees(&root).iter().enumerate() {
            let program = lowered(scene.name, shape);
            let info = program.info().clone();
            if program.params().is_empty() || !info.lipschitz.is_finite() || bends_below(shape) {
                continue;
            }
            let cyl = cylinder(shape, &info);
            let area = lipschitz_region(&program, cyl);
            let tape = Tape::distance(&program);
            let mut rng = Rng::new(1000 + 37 * i as u64 + j as u64);
            let mut worst: f64 = 0.0;
            for values in settings(&program, &mut rng, 4) {
                let pairs = if j == 0 { 1600 } else { 600 };
                let w = worst_ratio(&tape, &values, area, cyl, &mut rng, pairs);
                checked += 1;
                if w > info.lipschitz * (1.0 + 1e-6) + 1e-6 {
                    failures.push(format!(
                        "{} / `{}` at {values:?}: observed ratio {w} exceeds the Lipschitz bound {}",
                        scene.name,
                        shape.op().name(),
                        info.lipschitz
                    ));
                }
                worst = worst.max(w);
            }
            if j == 0 {
                (worst_root, bound_root) = (worst, info.lipschitz);
            }
        }
        println!(
            "lipschitz {:>20}: bound {bound_root:.4}, worst observed {worst_root:.4} (ratio {:.3})",
            scene.name,
            worst_root / bound_root.max(1e-300)
        );
    }
    assert!(checked >= 100, "only {checked} settings were checked");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fields_are_positive_outside_their_boxes_over_the_ranges() {
    let mut failures = Vec::new();
    for (i, scene) in scenes().iter().enumerate() {
        let root = (scene.build)(Declare::OverRange);
        let mut least_root = f64::INFINITY;
        for (j, shape) in subtrees(&root).iter().enumerate() {
            let program = lowered(scene.name, shape);
            let Some(b) = program.info().aabb.filter(|b| !b.is_empty()) else {
                continue;
            };
            if program.params().is_empty() {
                continue;
            }
            let tape = Tape::distance(&program);
            let mut rng = Rng::new(5000 + 37 * i as u64 + j as u64);
            for values in settings(&program, &mut rng, 4) {
                let least = least_outside(&tape, &values, b, &mut rng, 800);
                if least <= 0.0 {
                    failures.push(format!(
                        "{} / `{}` at {values:?}: distance {least} outside its box {b:?}",
                        scene.name,
                        shape.op().name()
                    ));
                }
                if j == 0 {
                    least_root = least_root.min(least);
                }
            }
        }
        println!(
            "box {:>20}: least distance found outside the box {least_root:.2e}",
            scene.name
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn exact_and_bound_claims_hold_over_the_ranges() {
    let mut failures = Vec::new();
    let mut exact_checked = 0;
    for (i, scene) in scenes().iter().enumerate() {
        let program = lowered(scene.name, &(scene.build)(Declare::OverRange));
        let claim = program.info().exactness;
        if claim == Exactness::NotBound {
            println!("exactness {:>20}: NotBound, not checked", scene.name);
            continue;
        }
        let tape = Tape::distance(&program);
        let mut rng = Rng::new(9000 + i as u64);
        let n = program.params().len() as u32;
        let all = settings(&program, &mut rng, 1);
        // The all-low corner, the all-high corner and the interior point.
        let high = if n <= 3 { (1usize << n) - 1 } else { 1 };
        let chosen = [0, high, all.len() - 1];
        let (mut worst_bound, mut worst_exact) = (0.0f64, 0.0f64);
        for &k in &chosen {
            let values = &all[k];
            let (bound_err, exact_err) = exactness_errors(&tape, values, &mut rng);
            if bound_err > 1e-6 {
                failures.push(format!(
                    "{} claims {claim:?} but exceeds the distance by {bound_err} at {values:?}",
                    scene.name
                ));
            }
            if claim == Exactness::Exact && exact_err > 0.0 {
                failures.push(format!(
                    "{} claims Exact but is off by {exact_err} beyond the sampling tolerance at {values:?}",
                    scene.name
                ));
            }
            worst_bound = worst_bound.max(bound_err);
            worst_exact = worst_exact.max(exact_err);
        }
        exact_checked += (claim == Exactness::Exact) as usize;
        println!(
            "exactness {:>20}: {claim:?}, worst excess over the distance {worst_bound:.2e}, worst exactness error {worst_exact:.2e}",
            scene.name
        );
    }
    assert!(
        exact_checked >= 8,
        "only {exact_checked} exact scenes checked"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The value of the parameter `name` set to `value`, the others at their defaults.
fn with(program: &Program, name: &str, value: f32) -> Vec<f32> {
    program
        .params()
        .iter()
        .map(|p| if p.name == name { value } else { p.default })
        .collect()
}

#[test]
fn claims_derived_at_the_default_fail_at_the_end_of_the_range() {
    // Lipschitz: a twist's bound at the default rate is exceeded at the largest rate.
    let twist = |p: Declare| box3(vec3(0.5, 1.0, 0.3)).twist(p.range("k", 1.0, 0.5, 3.0));
    let pinned = lowered("twist", &twist(Declare::AtDefault));
    let ranged = lowered("twist", &twist(Declare::OverRange));
    let (l_default, l_range) = (pinned.info().lipschitz, ranged.info().lipschitz);
    let tape = Tape::distance(&ranged);
    let shape = twist(Declare::OverRange);
    let cyl = cylinder(&shape, ranged.info());
    let area = lipschitz_region(&ranged, cyl);
    let mut rng = Rng::new(31);
    let at_max = worst_ratio(&tape, &with(&ranged, "k", 3.0), area, cyl, &mut rng, 4000);
    println!(
        "twist: bound at the default {l_default:.4}, over the range {l_range:.4}, observed at k = 3 {at_max:.4}"
    );
    assert!(
        at_max > l_default * 1.2,
        "the at-default bound {l_default} holds at k = 3 (observed {at_max}): the test cannot fail"
    );
    assert!(
        at_max <= l_range * (1.0 + 1e-6),
        "observed {at_max} exceeds the bound over the range {l_range}"
    );

    // Box: a sphere's box at the default radius is too small at the largest radius.
    let ball = |p: Declare| sphere(p.around("r", 0.8));
    let pinned = lowered("sphere", &ball(Declare::AtDefault));
    let ranged = lowered("sphere", &ball(Declare::OverRange));
    let tape = Tape::distance(&ranged);
    let values = with(&ranged, "r", 1.6);
    let small = pinned.info().aabb.expect("bounded");
    let least = least_outside(&tape, &values, small, &mut rng, 800);
    println!("sphere: least distance outside the at-default box at r = 1.6: {least:.3}");
    assert!(
        least < 0.0,
        "the at-default box holds at r = 1.6: the test cannot fail"
    );
    let full = ranged.info().aabb.expect("bounded");
    assert!(least_outside(&tape, &values, full, &mut rng, 800) > 0.0);

    // Exactness: a displacement of amplitude 0 is exact at the default, not at amplitude 0.1.
    let bumps = |p: Declare| sphere(1.0).displace(p.range("a", 0.0, 0.0, 0.1), 6.0);
    let pinned = lowered("displace", &bumps(Declare::AtDefault));
    let ranged = lowered("displace", &bumps(Declare::OverRange));
    assert_eq!(pinned.info().exactness, Exactness::Exact);
    assert_eq!(pinned.info().lipschitz, 1.0);
    assert_eq!(ranged.info().exactness, Exactness::NotBound);
    let tape = Tape::distance(&ranged);
    let values = with(&ranged, "a", 0.1);
    let (bound_err, _) = exactness_errors(&tape, &values, &mut rng);
    let cyl = None;
    let ratio = worst_ratio(&tape, &values, region(&ranged), cyl, &mut rng, 2000);
    println!(
        "displace: at a = 0.1, excess over the distance {bound_err:.3}, Lipschitz ratio {ratio:.3} (at-default claim: Exact, L = 1)"
    );
    assert!(
        bound_err > 0.01 && ratio > 1.2,
        "the at-default Exact claim holds at a = 0.1: the test cannot fail"
    );
}

/// `repeat_limited` once clamped the cell index to ±count without rounding the count, so a
/// count between integers put the outermost copy off the lattice and made the field jump where
/// the index switched (at x = 1.5 for count 1.5, period 1): not continuous, yet claimed
/// `Exact` with L = 1. A parameter count is now rounded (and a constant one must be whole);
/// this holds the claims at counts between whole numbers.
#[test]
fn repeat_limited_claims_hold_for_counts_between_integers() {
    let shape = sphere(0.3).repeat_limited(
        vec3(1.0, 0.0, 0.0),
        vec3(param_in("n", 1.0, 0.0..=2.0), 0.0, 0.0),
    );
    let program = lowered("repeat_limited", &shape);
    let info = program.info().clone();
    let tape = Tape::distance(&program);
    let mut rng = Rng::new(3);
    let mut failures = Vec::new();
    for n in [0.0f32, 0.5, 1.0, 1.5, 2.0] {
        let values = [n];
        let ratio = worst_ratio(&tape, &values, region(&program), None, &mut rng, 4000);
        let (bound_err, _) = exactness_errors(&tape, &values, &mut rng);
        let mut f = tape.evaluator_with::<f64>(&values);
        let jump = f.distance(DVec3::new(n as f64 - 1e-4, 0.0, 0.0))
            - f.distance(DVec3::new(n as f64 + 1e-4, 0.0, 0.0));
        println!(
            "count {n}: Lipschitz ratio {ratio:.3}, jump at x = {n} {jump:.3}, excess over the distance {bound_err:.3}"
        );
        if ratio > info.lipschitz * (1.0 + 1e-6) + 1e-6 || bound_err > 1e-6 {
            failures.push(format!(
                "count {n}: claimed {:?} with L = {}, observed ratio {ratio}, |f| exceeds the distance by {bound_err}",
                info.exactness, info.lipschitz
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `round`, `onion`, `displace` and `smooth_union` once grew their child's box by r, t, |amp|
/// and k / 4, which holds when the child's field is at least the distance to its box outside
/// it (an `Exact` child), not for a `Bound` child: `scale3(2, 0.2, 0.2)` of a sphere grows
/// only 0.1 per unit along X, so `round(0.2)` of it was negative at x = 1.201, outside its box
/// |x| <= 1.2. Boxes now grow by the offset over the child's growth (`ShapeInfo::growth`);
/// this holds them around slow-growing bounds: a stretched sphere, an ellipsoid, a triangular
/// prism, an intersection, an elongated box away from the origin.
#[test]
fn boxes_grown_around_a_bound_child_hold() {
    let needle = || sphere(0.5).scale3(vec3(2.0, 0.2, 0.2));
    let cases: Vec<(&str, Shape)> = vec![
        ("round", needle().round(param_in("r", 0.1, 0.02..=0.3))),
        ("round(0.2)", needle().round(0.2)),
        ("onion", needle().onion(param_in("t", 0.1, 0.02..=0.3))),
        (
            "displace",
            needle().displace(param_in("a", 0.1, 0.02..=0.3), 7.0),
        ),
        (
            "smooth_union",
            smooth_union(
                param_in("k", 0.3, 0.05..=0.6),
                needle(),
                needle().translate(vec3(0.0, 0.05, 0.0)),
            ),
        ),
        (
            "ellipsoid",
            ellipsoid(vec3(1.5, param_in("ry", 0.2, 0.1..=0.4), 0.3)).round(0.25),
        ),
        ("tri_prism", tri_prism(vec2(0.6, 0.3)).onion(0.15)),
        (
            "intersection",
            (box3(vec3(0.5, 0.5, 0.5)) & sphere(0.6).translate(vec3(0.4, 0.4, 0.4))).round(0.2),
        ),
        (
            "elongated",
            box3(vec3(0.1, 0.1, 0.1))
                .translate(vec3(0.6, 0.6, 0.6))
                .elongate(vec3(0.2, 0.3, 0.25)),
        ),
    ];
    let mut failures = Vec::new();
    for (name, shape) in cases {
        let program = lowered(name, &shape);
        let b = program.info().aabb.expect("bounded");
        let tape = Tape::distance(&program);
        let mut rng = Rng::new(11);
        for values in settings(&program, &mut rng, 2) {
            let least = least_outside(&tape, &values, b, &mut rng, 4000);
            println!("{name} at {values:?}: least distance outside {b:?}: {least:.4}");
            if least <= 0.0 {
                failures.push(format!(
                    "{name} at {values:?}: distance {least} outside its box {b:?}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_constant_count_between_whole_numbers_is_an_error() {
    let shape = sphere(0.3).repeat_limited(vec3(1.0, 0.0, 0.0), vec3(1.5, 0.0, 0.0));
    let err = lower(&shape).expect_err("a count of 1.5 copies is refused");
    assert!(
        err.message.contains("whole numbers, got [1.5, 0, 0]"),
        "{}",
        err.message
    );
}
