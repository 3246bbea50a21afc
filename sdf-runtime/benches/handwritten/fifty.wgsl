// Fifty primitives by hand: a 10 x 5 grid alternating spheres and boxes (the scene of
// `fifty_scene()` in kernel.rs).

fn sdSphere(p: vec3f, r: f32) -> f32 {
    return length(p) - r;
}

fn sdBox(p: vec3f, b: vec3f) -> f32 {
    let q = abs(p) - b;
    return length(max(q, vec3f(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
}

fn scene_sdf(p: vec3f) -> f32 {
    var d = sdSphere(p - vec3f(-2.25, -1.0, 0.0), 0.2);
    d = min(d, sdBox(p - vec3f(-1.75, -1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-1.25, -1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-0.75, -1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-0.25, -1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(0.25, -1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(0.75, -1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(1.25, -1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(1.75, -1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(2.25, -1.0, 0.0), vec3f(0.18)));
    d = min(d, sdBox(p - vec3f(-2.25, -0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-1.75, -0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-1.25, -0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-0.75, -0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-0.25, -0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(0.25, -0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(0.75, -0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(1.25, -0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(1.75, -0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(2.25, -0.5, 0.0), 0.2));
    d = min(d, sdSphere(p - vec3f(-2.25, 0.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-1.75, 0.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-1.25, 0.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-0.75, 0.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-0.25, 0.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(0.25, 0.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(0.75, 0.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(1.25, 0.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(1.75, 0.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(2.25, 0.0, 0.0), vec3f(0.18)));
    d = min(d, sdBox(p - vec3f(-2.25, 0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-1.75, 0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-1.25, 0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-0.75, 0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-0.25, 0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(0.25, 0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(0.75, 0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(1.25, 0.5, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(1.75, 0.5, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(2.25, 0.5, 0.0), 0.2));
    d = min(d, sdSphere(p - vec3f(-2.25, 1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-1.75, 1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-1.25, 1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(-0.75, 1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(-0.25, 1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(0.25, 1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(0.75, 1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(1.25, 1.0, 0.0), vec3f(0.18)));
    d = min(d, sdSphere(p - vec3f(1.75, 1.0, 0.0), 0.2));
    d = min(d, sdBox(p - vec3f(2.25, 1.0, 0.0), vec3f(0.18)));
    return d;
}

fn scene_color(p: vec3f) -> vec3f {
    return vec3f(1.0);
}
