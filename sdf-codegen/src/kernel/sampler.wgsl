//! The point sampler: the scene's distance at given points, for the conformance suite on
//! the GPU (`sdf_runtime::gpu::Gpu::sample`).
@group(0) @binding(0) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> distances: array<f32>;

@compute @workgroup_size(SAMPLE_WORKGROUP)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.y * (SAMPLE_ROW * SAMPLE_WORKGROUP) + id.x;
    if i >= arrayLength(&distances) {
        return;
    }
    distances[i] = scene_sdf(points[i].xyz);
}
