// The anchor's grid64 by hand (../shared/anchors/handwritten/src/grid64.body): a floor at
// y = -0.4 and 64 spheres and boxes on a grid; the same scene as benches/grid64.sdf.

fn sd_box(p: vec3f, b: vec3f) -> f32 {
    let q = abs(p) - b;
    return length(max(q, vec3f(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
}

fn scene_sdf(p: vec3f) -> f32 {
    var d = p.y + 0.4;
    d = min(d, length(p - vec3<f32>(-3.15, 0.0, 0.85)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-2.25, 0.0, 0.85), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-1.35, 0.0, 0.85)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-0.45, 0.0, 0.85), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(0.45, 0.0, 0.85)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(1.35, 0.0, 0.85), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(2.25, 0.0, 0.85)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(3.15, 0.0, 0.85), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, sd_box(p - vec3<f32>(-3.15, 0.0, 1.75), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-2.25, 0.0, 1.75)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-1.35, 0.0, 1.75), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-0.45, 0.0, 1.75)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(0.45, 0.0, 1.75), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(1.35, 0.0, 1.75)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(2.25, 0.0, 1.75), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(3.15, 0.0, 1.75)) - 0.35);
    d = min(d, length(p - vec3<f32>(-3.15, 0.0, 2.65)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-2.25, 0.0, 2.65), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-1.35, 0.0, 2.65)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-0.45, 0.0, 2.65), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(0.45, 0.0, 2.65)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(1.35, 0.0, 2.65), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(2.25, 0.0, 2.65)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(3.15, 0.0, 2.65), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, sd_box(p - vec3<f32>(-3.15, 0.0, 3.55), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-2.25, 0.0, 3.55)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-1.35, 0.0, 3.55), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-0.45, 0.0, 3.55)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(0.45, 0.0, 3.55), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(1.35, 0.0, 3.55)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(2.25, 0.0, 3.55), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(3.15, 0.0, 3.55)) - 0.35);
    d = min(d, length(p - vec3<f32>(-3.15, 0.0, 4.45)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-2.25, 0.0, 4.45), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-1.35, 0.0, 4.45)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-0.45, 0.0, 4.45), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(0.45, 0.0, 4.45)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(1.35, 0.0, 4.45), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(2.25, 0.0, 4.45)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(3.15, 0.0, 4.45), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, sd_box(p - vec3<f32>(-3.15, 0.0, 5.35), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-2.25, 0.0, 5.35)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-1.35, 0.0, 5.35), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-0.45, 0.0, 5.35)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(0.45, 0.0, 5.35), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(1.35, 0.0, 5.35)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(2.25, 0.0, 5.35), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(3.15, 0.0, 5.35)) - 0.35);
    d = min(d, length(p - vec3<f32>(-3.15, 0.0, 6.25)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-2.25, 0.0, 6.25), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-1.35, 0.0, 6.25)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-0.45, 0.0, 6.25), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(0.45, 0.0, 6.25)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(1.35, 0.0, 6.25), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(2.25, 0.0, 6.25)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(3.15, 0.0, 6.25), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, sd_box(p - vec3<f32>(-3.15, 0.0, 7.15), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-2.25, 0.0, 7.15)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(-1.35, 0.0, 7.15), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(-0.45, 0.0, 7.15)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(0.45, 0.0, 7.15), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(1.35, 0.0, 7.15)) - 0.35);
    d = min(d, sd_box(p - vec3<f32>(2.25, 0.0, 7.15), vec3<f32>(0.3, 0.3, 0.3)));
    d = min(d, length(p - vec3<f32>(3.15, 0.0, 7.15)) - 0.35);
    return d;
}

fn scene_color(p: vec3f) -> vec3f {
    return vec3f(1.0);
}
