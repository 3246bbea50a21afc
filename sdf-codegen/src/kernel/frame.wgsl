//! The frame uniform, the evaluation counter (tag `counts`), the guarded normalisation and
//! the chapter's camera: `sdf_march::{View, Marching, ray_dir, pixel_uv}` and
//! `Float::normalize`.
//! (Lines starting `//!` are notes for this file; the kernel does not print them.)
struct Frame {
    camera: vec3<f32>,
    zoom: f32,
    // The camera's basis, the same for every ray (`sdf_march::camera_basis`).
    forward: vec3<f32>,
    epsilon: f32,
    right: vec3<f32>,
    max_dist: f32,
    up: vec3<f32>,
    // Distances are multiplied by this before stepping (1 / Lipschitz bound, or 1).
    step_scale: f32,
    light: vec3<f32>,
    // The pixel footprint, where the over-relaxed methods start refining:
    // max(epsilon, min(threshold_slope * t, CONE_CAP epsilon)); 0 for the chapter's loop.
    threshold_slope: f32,
    resolution: vec2<u32>,
    tile_origin: vec2<u32>,
    tile_size: vec2<u32>,
    max_steps: u32,
    // Which picture the picture stage writes (PICTURE_*).
    picture: u32,
    // 1 where rays start where their tile's cone pre-pass reached, else 0.
    prepass: u32,
    // What this dispatch of the compute stages does (PASS_*).
    pass_kind: u32,
    // 1 where the picture stage sums the frame's evaluations and primitive evaluations.
    count: u32,
    // 1 where `loops_cut` watches for loops the driver cut (CPU adapters), else 0.
    probe_loops: u32,
}

@group(0) @binding(0) var<uniform> frame: Frame;

//#if counts
// Every evaluation of the scene, for the cost outputs (`KernelOptions::counts`).
var<private> evaluations: u32;
//#endif

//#if batch
// 1 where the driver ended this invocation's loops early, else 0: llvmpipe stops every loop
// of a SIMD vector of invocations once their loops have iterated 65,535 times in all (its
// LP_MAX_TGSI_LOOP_ITERATIONS), which a long walk of a big group can reach. A loop whose trip
// count the compiler cannot know (`min(max_steps, 2)`, 2 but for a budget of 1 step) then
// runs short. Called last, it sees whether any loop before it was cut. Only where
// `frame.probe_loops` asks: a GPU has no such limit and skips it.
fn loops_cut() -> u32 {
    if frame.probe_loops == 0u {
        return 0u;
    }
    let want = min(frame.max_steps, 2u);
    var ran = 0u;
    for (var i = 0u; i < want; i++) {
        ran += 1u;
    }
    return select(0u, 1u, ran < want);
}

//#endif
fn field(p: vec3<f32>) -> f32 {
    evaluations += 1u; //#if counts
    return scene_sdf(p);
}
//#if near

// A normal's samples lie within `NEAR_RADIUS` of its point: the unions that keep near sets
// walk once there and, at the samples, evaluate only the members near it (the mirror's
// `Field::near`, bit for bit the walks' distances). That walk is no evaluation of its own;
// its costs are counted. `scene_near_mode = 0u` ends it.
fn near_begin(p: vec3<f32>) {
    scene_near_mode = 1u;
    _ = scene_sdf(p);
    scene_near_mode = 2u;
}
//#endif

fn safe_normalize(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    return select(vec3<f32>(0.0), v * inverseSqrt(max(l2, TINY)), l2 > TINY);
}

// The chapter's getRayDir(uv, camPos, lookAt, zoom), world up (0, 1, 0), its basis computed
// once a frame by the host.
fn get_ray_dir(uv: vec2<f32>) -> vec3<f32> {
    return safe_normalize(frame.right * uv.x + frame.up * uv.y + frame.forward * frame.zoom);
}

// Pixel (x, y) from the top-left; uv as the chapter computes it from GLSL's bottom-left
// fragCoord, so +y is up.
fn pixel_ray(px: vec2<u32>) -> vec3<f32> {
    let res = vec2<f32>(frame.resolution);
    let frag = vec2<f32>(f32(px.x) + 0.5, res.y - f32(px.y) - 0.5);
    return get_ray_dir((frag - 0.5 * res) / res.y);
}

struct Marched {
    t: f32,
    outcome: u32,
    steps: u32,
}
