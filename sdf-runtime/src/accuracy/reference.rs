//! Ground truth for one ray, which trusts neither the marcher nor the Lipschitz analysis:
//! the interval evaluator in f64 encloses the field over each segment of the ray, and
//! bisection keeps only the segments whose enclosure may reach zero.
//!
//! A segment whose enclosure is positive holds no surface, and its lower end bounds how close
//! the ray comes there (the *clearance*); the first segment, at the finest resolution, whose
//! enclosure reaches zero holds the nearest root if the field changes sign across it
//! (*certified*, and narrowed by bisection on point values), or a graze it cannot resolve:
//! the hit, unless the field changes sign just behind it (within `GRAZE_WINDOW`
//! resolutions), where a ray met the surface at a shallow angle.

use glam::DVec3;
use sdf_dsl::eval::{Evaluator, Interval};

/// What the reference knows about a ray up to its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// The nearest root, within the resolution.
    pub hit: Option<f64>,
    /// Whether the field changes sign at `hit` (false: a tangent graze or an unresolved
    /// near miss within the resolution).
    pub certified: bool,
    /// A lower bound of the distance the field reads along the ray before `hit` (or to the
    /// end): the ray never comes closer to a surface there.
    pub clearance: f64,
    /// The search ran out of its budget of enclosures: nothing is known past `clearance`.
    pub exhausted: bool,
}

/// The most enclosures one ray may take.
const BUDGET: usize = 200_000;

/// A graze (the field within the resolution of zero, no sign change) is the hit unless the
/// field changes sign within this many resolutions behind it: a ray that meets a surface at
/// a cosine of incidence down to 1 / `GRAZE_WINDOW` is then certified at its root.
const GRAZE_WINDOW: f64 = 100.0;

/// Point bisection narrows a certified bracket to this resolution relative to 1 + t: far
/// below f32's, so that a method's depth error is its own and not the bracket's.
const ROOT_RESOLUTION: f64 = 1e-13;

/// The root in `[a, b]`, where the field reads positive at `a` and not at `b`: the near end
/// of a bracket [`ROOT_RESOLUTION`] wide.
fn bisect(point: &mut Evaluator<'_, f64>, ro: DVec3, rd: DVec3, mut a: f64, mut b: f64) -> f64 {
    while b - a > ROOT_RESOLUTION * (1.0 + a) {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if point.distance(ro + rd * mid) > 0.0 {
            a = mid;
        } else {
            b = mid;
        }
    }
    a
}

/// The truth about the ray `ro + t rd` for t in [0, end], to a resolution of `tol (1 + t)`.
pub fn truth(
    eval: &mut Evaluator<'_, Interval>,
    point: &mut Evaluator<'_, f64>,
    ro: DVec3,
    rd: DVec3,
    end: f64,
    tol: f64,
) -> Truth {
    let enclose = |eval: &mut Evaluator<'_, Interval>, a: f64, b: f64| {
        let (p, q) = (ro + rd * a, ro + rd * b);
        let axis = |i: usize| Interval::new(p[i].min(q[i]), p[i].max(q[i]));
        eval.interval(axis(0), axis(1), axis(2))
    };
    let mut clearance = f64::INFINITY;
    let mut stack = vec![(0.0, end)];
    let mut spent = 0;
    // The first place the field came within the resolution of zero without changing sign.
    let mut graze: Option<f64> = None;
    while let Some((a, b)) = stack.pop() {
        if graze.is_some_and(|g| a > g + GRAZE_WINDOW * tol * (1.0 + g)) {
            break;
        }
        spent += 1;
        if spent > BUDGET {
            return Truth {
                hit: None,
                certified: false,
                clearance,
                exhausted: true,
            };
        }
        let f = enclose(eval, a, b);
        if f.lo > 0.0 {
            clearance = clearance.min(f.lo);
            continue;
        }
        if f.hi < 0.0 || b - a <= tol * (1.0 + a) {
            // The first segment that may hold the surface (segments are visited in order).
            let (fa, fb) = (point.distance(ro + rd * a), point.distance(ro + rd * b));
            if fa <= 0.0 || fb <= 0.0 {
                // Past a graze the field was positive at its start, so the root lies after.
                let hit = match (fa <= 0.0, graze) {
                    (false, _) => bisect(point, ro, rd, a, b),
                    (true, Some(g)) => bisect(point, ro, rd, g, a),
                    (true, None) => a,
                };
                return Truth {
                    hit: Some(hit),
                    certified: true,
                    clearance,
                    exhausted: false,
                };
            }
            // No sign change: the ray grazes within the resolution here; it comes no nearer
            // than the enclosure allows, and the search goes on behind it.
            clearance = clearance.min(f.lo.max(0.0));
            if graze.is_none() && fa.min(fb) <= tol * (1.0 + a) {
                graze = Some(a);
            }
            continue;
        }
        let mid = 0.5 * (a + b);
        stack.push((mid, b));
        stack.push((a, mid));
    }
    Truth {
        hit: graze,
        certified: false,
        clearance,
        exhausted: false,
    }
}
