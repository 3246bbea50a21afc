//! The marching loops: the chapter's sphere tracing, and the over-relaxed `relaxed` and
//! `adaptive` loops with their secant refinement and graze handling.

use crate::constants;
use crate::float::{Float, TINY};
use crate::settings::{MarchSettings, Marching, Method};
use crate::{Outcome, Ray, Sample};

/// Marches one ray from `start` (0, or where its tile's cone pre-pass reached; the chapter's
/// loop always starts at 0), calling `visit` with every sample (refinement steps included).
pub fn march<F: Float>(
    mut sdf: impl FnMut(F::V3) -> F,
    ro: F::V3,
    rd: F::V3,
    m: &Marching,
    start: F,
    mut visit: impl FnMut(Sample<F>),
) -> Ray<F> {
    match m.settings.method {
        Method::Sphere => sphere(sdf, ro, rd, &m.settings, visit),
        Method::Relaxed | Method::Adaptive => relaxed(&mut sdf, ro, rd, m, start, &mut visit),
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
    start: F,
    visit: &mut impl FnMut(Sample<F>),
) -> Ray<F> {
    let s = &m.settings;
    let (epsilon, max_dist, scale) = (F::of(s.epsilon), F::of(s.max_dist), F::of(m.step_scale));
    let keinert = s.method == Method::Relaxed;
    // Keinert's factor holds until the first overshoot, the adaptive one is chosen per step.
    let mut omega = F::of(if keinert { constants::OMEGA } else { 1.0 });
    let mut t = start;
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
            match accepted {
                // A ray that starts inside a solid hits at t = 0, unrefined, as the chapter's.
                None if start <= F::ZERO => {
                    return Ray {
                        outcome: Outcome::Hit,
                        t,
                        steps,
                    };
                }
                // One that the pre-pass brought this near a surface takes a plain step
                // first, so that the refinement starts from two samples.
                None => {}
                Some(a) => {
                    let (best, spent) = refine(sdf, ro, rd, m, a, Sample { t, d }, visit);
                    steps += spent;
                    // (A sample inside the solid is a hit too: the field is then not a
                    // bound.) One that the secant found past the maximum distance is a miss.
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
            }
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
