//! The fragment stage: a full-screen triangle, the shaded colour of each fragment.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// WebGPU's fragment position counts from the top-left with pixel centres at .5: the same
// pixel (x, y) as the compute kernel's.
@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let p = render_pixel(vec2<u32>(position.xy));
    return vec4<f32>(clamp(p.color, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
