//! `sdf_march::shade::shadow`; the line tagged `soft` only for soft shadows.
// How much light reaches p: 0 when the shadow ray hits anything.
fn shadow(p: vec3<f32>, n: vec3<f32>, l: vec3<f32>) -> f32 {
    let origin = p + n * (SHADOW_OFFSET * frame.epsilon);
    var lit = 1.0;
    var t = 0.0;
    for (var i = 0u; i < frame.max_steps; i++) {
        let d = field(origin + l * t);
        if d < frame.epsilon {
            return 0.0;
        }
        if t > frame.max_dist {
            break;
        }
        lit = min(lit, SOFT_SHADOW_K * d / max(t, frame.epsilon)); //#if soft
        t += d;
    }
    return clamp(lit, 0.0, 1.0);
}
