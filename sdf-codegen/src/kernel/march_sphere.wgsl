//! The chapter's loop: `sdf_march::sphere`. A line ending in `//#if trace` is printed
//! only in the trace stage (without the tag).
fn march(ro: vec3<f32>, rd: vec3<f32>) -> Marched {
    var t = 0.0;
    for (var i = 0u; i < frame.max_steps; i++) {
        let d = field(ro + rd * t);
        traced.samples[i] = vec2<f32>(t, d); //#if trace
        if d < frame.epsilon {
            return Marched(t, HIT, i + 1u);
        }
        if t > frame.max_dist {
            return Marched(t, MISS, i + 1u);
        }
        t += d;
    }
    return Marched(t, LIMIT, frame.max_steps);
}
