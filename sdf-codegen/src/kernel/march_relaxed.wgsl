//! The over-relaxed loops, `relaxed` and `adaptive`: `sdf_march::{adaptive_omega,
//! relaxed, refine}`. Lines and `//#if` ... `//#endif` blocks tagged `relaxed`, `adaptive`
//! or `trace` are printed only for that method or stage.
//#if adaptive
// The factor after which two safe spheres still overlap if the field falls on at the rate it
// fell from the last sample (a plane ahead), 2 / (1 + k), times ADAPTIVE_SAFETY, within
// [1, OMEGA_MAX].
fn adaptive_omega(accepted: bool, t_a: f32, d_a: f32, t: f32, d: f32) -> f32 {
    if !accepted {
        return 1.0;
    }
    let fall = (d_a - d) * frame.step_scale / max(t - t_a, TINY);
    let k = min(max(fall, -0.5), 1.0);
    return min(max(2.0 * ADAPTIVE_SAFETY / (1.0 + k), 1.0), OMEGA_MAX);
}

//#endif
// Over-relaxed sphere tracing with overshoot detection (Keinert et al. 2014). //#if relaxed
// Adaptively over-relaxed sphere tracing (Balint and Valasek 2018). //#if adaptive
// Hit below the pixel footprint max(epsilon, min(threshold_slope t, CONE_CAP epsilon)),
// confirmed by a refinement that reaches |d| < epsilon. Where it does not (a graze), the
// threshold is epsilon and steps are at least half a pixel until the field is above the
// footprint again. The march starts at `start`: 0, or where the pixel's tile's cone reached.
fn march(ro: vec3<f32>, rd: vec3<f32>, start: f32) -> Marched {
    var omega = OMEGA; //#if relaxed
    var omega = 1.0; //#if adaptive
    var t = start;
    var grazing = false;
    // The last sample the loop went on from (not one it stepped back from).
    var accepted = false;
    var t_a = 0.0;
    var d_a = 0.0;
    var steps = 0u;
    while steps < frame.max_steps {
        let d = field(ro + rd * t);
        traced.samples[steps] = vec2<f32>(t, d); //#if trace
        steps += 1u;
        let radius = abs(d) * frame.step_scale;
        let footprint = max(frame.epsilon, min(frame.threshold_slope * t, CONE_CAP * frame.epsilon));
        grazing = grazing && d < footprint;
        if accepted && !grazing && omega > 1.0 && radius + d_a * frame.step_scale < t - t_a {
            // The safe spheres stopped overlapping: back to the plain step from t_a.
            t = t_a + d_a * frame.step_scale;
            omega = 1.0;
            continue;
        }
        // Past the maximum distance nothing is hit (an over-relaxed step or the refinement
        // may land well past it).
        if t > frame.max_dist {
            return Marched(t, MISS, steps);
        }
        if d < select(footprint, frame.epsilon, grazing) {
            if !accepted {
                // A ray that starts inside a solid hits at t = 0, unrefined; one that the
                // pre-pass brought this near a surface takes a plain step first, so that the
                // refinement starts from two samples.
                if start <= 0.0 {
                    return Marched(t, HIT, steps);
                }
            } else {
                let best = refine(ro, rd, t_a, d_a, t, d, steps);
                steps += best.spent;
                if abs(best.d) < frame.epsilon || d < 0.0 {
                    return Marched(best.t, select(HIT, MISS, best.t > frame.max_dist), steps);
                }
                grazing = true;
            }
        }
        omega = adaptive_omega(accepted, t_a, d_a, t, d); //#if adaptive
        accepted = true;
        t_a = t;
        d_a = d;
        let step = radius * omega;
        t += select(step, max(step, footprint * GRAZE_STEP), grazing);
    }
    return Marched(t, LIMIT, steps);
}

struct Refined {
    t: f32,
    d: f32,
    spent: u32,
}

// Secant steps from the last two samples towards the surface: the secant's root where the
// field falls between them, else a plain step; never more than REFINE_REACH times the
// distance; done once |d| < REFINE_TOLERANCE epsilon. Returns the sample nearest the surface.
fn refine(ro: vec3<f32>, rd: vec3<f32>, t0: f32, d0: f32, t1: f32, d1: f32, steps: u32) -> Refined {
    var t_a = t0;
    var d_a = d0;
    var t_b = t1;
    var d_b = d1;
    var best = Refined(t1, d1, 0u);
    let done = REFINE_TOLERANCE * frame.epsilon;
    while best.spent < REFINE_STEPS && abs(best.d) >= done {
        let dt = t_b - t_a;
        let dd = d_b - d_a;
        var step = d_b * frame.step_scale;
        if dt > TINY && dd < -TINY {
            step = -d_b * dt / dd;
        }
        let reach = abs(d_b) * REFINE_REACH;
        let t = t_b + min(max(step, -reach), reach);
        let d = field(ro + rd * t);
        traced.samples[steps + best.spent] = vec2<f32>(t, d); //#if trace
        best.spent += 1u;
        t_a = t_b;
        d_a = d_b;
        t_b = t;
        d_b = d;
        if abs(d) < abs(best.d) {
            best.t = t;
            best.d = d;
        }
    }
    return best;
}
