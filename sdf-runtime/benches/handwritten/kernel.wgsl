// The chapter's raymarcher written by hand, frozen as the baseline of the kernel benchmark
// (sdf-runtime/benches/kernel.rs). It has the generated kernel's interface (bindings,
// Frame, Pixel, workgroup size) and algorithm (camera, loop, central-difference normals,
// the pinned shading), so the two are timed on the same work. The scene (scene_sdf and
// scene_color) is prepended from sphere.wgsl or fifty.wgsl.

// The generated kernel's Frame up to the members read here (it carries the camera's basis;
// this kernel computes it per pixel from the camera and a look-at point along `forward`).
struct Frame {
    camera: vec3f,
    zoom: f32,
    forward: vec3f,
    epsilon: f32,
    right: vec3f,
    max_dist: f32,
    up: vec3f,
    step_scale: f32,
    light: vec3f,
    threshold_slope: f32,
    resolution: vec2u,
    tile_origin: vec2u,
    tile_size: vec2u,
    max_steps: u32,
}

struct Pixel {
    color: vec3f,
    t: f32,
    normal: vec3f,
    outcome: u32,
    steps: u32,
    evaluations: u32,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read_write> pixels: array<Pixel>;

var<private> evaluations: u32;

fn map(p: vec3f) -> f32 {
    evaluations++;
    return scene_sdf(p);
}

fn getRayDir(uv: vec2f, camPos: vec3f, lookAt: vec3f, zoom: f32) -> vec3f {
    let forward = normalize(lookAt - camPos);
    let right = normalize(cross(vec3f(0.0, 1.0, 0.0), forward));
    let up = cross(forward, right);
    return normalize(uv.x * right + uv.y * up + zoom * forward);
}

fn calcNormal(p: vec3f) -> vec3f {
    let e = vec2f(0.001, 0.0);
    let n = vec3f(
        map(p + e.xyy) - map(p - e.xyy),
        map(p + e.yxy) - map(p - e.yxy),
        map(p + e.yyx) - map(p - e.yyx),
    );
    let l2 = dot(n, n);
    return select(vec3f(0.0), n * inverseSqrt(max(l2, 1e-30)), l2 > 1e-30);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= frame.tile_size.x || id.y >= frame.tile_size.y {
        return;
    }
    let px = frame.tile_origin + id.xy;
    let res = vec2f(frame.resolution);
    let fragCoord = vec2f(f32(px.x) + 0.5, res.y - f32(px.y) - 0.5);
    let uv = (fragCoord - 0.5 * res) / res.y;
    let ro = frame.camera;
    let rd = getRayDir(uv, ro, ro + frame.forward, frame.zoom);

    evaluations = 0u;
    var t = 0.0;
    var outcome = 2u;
    var steps = frame.max_steps;
    for (var i = 0u; i < frame.max_steps; i++) {
        let d = map(ro + rd * t);
        if d < frame.epsilon {
            outcome = 0u;
            steps = i + 1u;
            break;
        }
        if t > frame.max_dist {
            outcome = 1u;
            steps = i + 1u;
            break;
        }
        t += d;
    }

    var color = vec3f(0.0);
    var n = vec3f(0.0);
    if outcome == 0u {
        let p = ro + rd * t;
        n = calcNormal(p);
        let l = frame.light;
        let h = normalize(l - rd);
        let diffuse = max(dot(n, l), 0.0);
        var specular = max(dot(n, h), 0.0);
        specular *= specular; // ^2
        specular *= specular; // ^4
        specular *= specular; // ^8
        specular *= specular; // ^16
        specular *= specular; // ^32
        evaluations++;
        color = scene_color(p) * (0.1 + 0.8 * diffuse + 0.5 * specular);
    }
    pixels[id.y * frame.tile_size.x + id.x] = Pixel(color, t, n, outcome, steps, evaluations);
}
