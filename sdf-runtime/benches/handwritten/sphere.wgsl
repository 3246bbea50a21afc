// The chapter's scene, by hand: a unit sphere at the origin.

fn scene_sdf(p: vec3f) -> f32 {
    return length(p) - 1.0;
}

fn scene_color(p: vec3f) -> vec3f {
    return vec3f(1.0);
}
