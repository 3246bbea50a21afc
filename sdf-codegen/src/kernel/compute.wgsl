//! The compute stage: the full record of every pixel of the band (`sdf_march::render`).
@group(0) @binding(1) var<storage, read_write> pixels: array<Pixel>;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= frame.tile_size.x || id.y >= frame.tile_size.y {
        return;
    }
    pixels[id.y * frame.tile_size.x + id.x] = render_pixel(frame.tile_origin + id.xy);
}
