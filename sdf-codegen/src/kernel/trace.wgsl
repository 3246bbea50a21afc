//! The trace stage: one ray, every sample recorded (`sdf_march::trace`, `trace_pixel`).
struct TraceRay {
    origin: vec3<f32>,
    from_pixel: u32,
    dir: vec3<f32>,
}

struct TraceOut {
    outcome: u32,
    steps: u32,
    t: f32,
    start: f32,
    origin: vec3<f32>,
    dir: vec3<f32>,
    samples: array<vec2<f32>>,
}

@group(0) @binding(1) var<storage, read_write> traced: TraceOut;
@group(0) @binding(2) var<uniform> ray: TraceRay;

// Eight invocations, of which the first traces: lavapipe runs a workgroup of one invocation
// wrongly (a group's walk read as if no member were evaluated), and a workgroup of eight
// costs nothing for one ray.
@compute @workgroup_size(8)
fn main(@builtin(local_invocation_index) lane: u32) {
    if lane != 0u {
        return;
    }
    var ro = ray.origin;
    var rd = ray.dir;
    var start = 0.0;
    if ray.from_pixel == 1u {
        ro = frame.camera;
        rd = pixel_ray(frame.tile_origin);
        start = ray_start(frame.tile_origin); //#if refines
    }
    traced.origin = ro;
    traced.dir = rd;
    traced.start = start;
    let m = march(ro, rd); //#if sphere
    let m = march(ro, rd, start); //#if refines
    traced.outcome = m.outcome;
    traced.steps = m.steps;
    traced.t = m.t;
}
