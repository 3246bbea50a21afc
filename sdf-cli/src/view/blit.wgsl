// Draws the kernel's picture, packed RGBA8 in a storage buffer (picture.wgsl), onto the
// window's surface: one full-screen triangle, each fragment reading its own pixel.
struct Blit {
    // The picture's size in pixels.
    size: vec2<u32>,
    // 1 when the surface is sRGB: the picture's bytes are already sRGB-encoded, so they are
    // decoded here and the surface encodes them again.
    srgb: u32,
    pad: u32,
}

@group(0) @binding(0) var<uniform> blit: Blit;
@group(0) @binding(1) var<storage, read> picture: array<u32>;

@vertex
fn vertex(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

@fragment
fn fragment(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<u32>(at.xy);
    if px.x >= blit.size.x || px.y >= blit.size.y {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let c = unpack4x8unorm(picture[px.y * blit.size.x + px.x]);
    if blit.srgb == 1u {
        return vec4<f32>(srgb_to_linear(c.rgb), 1.0);
    }
    return vec4<f32>(c.rgb, 1.0);
}
