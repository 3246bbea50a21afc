//! The picture stage: the 8-bit picture of every pixel of the band, `sdf_march::Picture`
//! on the GPU (`Render::rgb8`), packed RGBA8 with alpha 1, the band's rows from the start
//! of `picture`. The depth picture (of one band, the whole frame) takes two passes: the
//! first stores each hit's depth as ordered bits and the frame's nearest and farthest hit,
//! the second turns them into greys. Where `frame.count` is 1 it also sums
//! the frame's evaluations and primitive evaluations, so that the costs need no records, and
//! counts the pixels whose loops the driver cut (`loops_cut`).
@group(0) @binding(1) var<storage, read_write> picture: array<u32>;
// The nearest and farthest hit's depth, as ordered bits (0xffffffff and 0 before the frame),
// then the frame's evaluations and primitive evaluations, each a 64-bit sum, low word first,
// then the pixels whose loops the driver cut (0 before a counted frame).
@group(0) @binding(3) var<storage, read_write> sums: array<atomic<u32>, 7>;
const SUM_EVALUATIONS = 2u;
const SUM_PRIMITIVE_EVALUATIONS = 4u;
const SUM_LOOPS_CUT = 6u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= frame.tile_size.x || id.y >= frame.tile_size.y {
        return;
    }
    let px = frame.tile_origin + id.xy;
    let i = id.y * frame.tile_size.x + id.x;
    if frame.pass_kind == PASS_DEPTH {
        picture[i] = depth_grey(picture[i]);
        return;
    }
    let pixel = render_pixel(px);
    add_costs(pixel.evaluations, pixel.primitive_evaluations);
    if frame.count != 0u && pixel.loops_cut != 0u {
        atomicAdd(&sums[SUM_LOOPS_CUT], 1u);
    }
    picture[i] = texel(pixel);
}

// Adds one pixel's (or one cone's) costs to the frame's sums where the frame counts.
fn add_costs(evaluations: u32, primitive_evaluations: u32) {
    if frame.count != 0u {
        add_sum(SUM_EVALUATIONS, evaluations);
        add_sum(SUM_PRIMITIVE_EVALUATIONS, primitive_evaluations);
    }
}

// Adds `n` to the 64-bit sum at `at`: the high word takes the carry out of the low one.
fn add_sum(at: u32, n: u32) {
    let old = atomicAdd(&sums[at], n);
    if old > 0xffffffffu - n {
        atomicAdd(&sums[at + 1u], 1u);
    }
}

// Bits of `t` whose order as u32 is the order of the floats.
fn ordered(t: f32) -> u32 {
    let bits = bitcast<u32>(t);
    return select(bits | 0x80000000u, ~bits, (bits & 0x80000000u) != 0u);
}

fn unordered(bits: u32) -> f32 {
    return bitcast<f32>(select(~bits, bits & 0x7fffffffu, (bits & 0x80000000u) != 0u));
}

fn texel(p: Pixel) -> u32 {
    let hit = p.outcome == HIT;
    var rgb = vec3<f32>(0.0);
    switch frame.picture {
        case PICTURE_DEPTH: {
            // Misses are 0, which no hit's ordered depth is.
            if !hit {
                return 0u;
            }
            let bits = ordered(p.t);
            atomicMin(&sums[0], bits);
            atomicMax(&sums[1], bits);
            return bits;
        }
        case PICTURE_NORMAL: {
            rgb = select(vec3<f32>(0.0), 0.5 + 0.5 * p.normal, hit);
        }
        case PICTURE_STEPS: {
            // (A refinement may end a few steps past the budget.)
            let f = min(f32(p.steps) / f32(max(frame.max_steps, 1u)), 1.0);
            rgb = vec3<f32>(f, 1.0 - f, 0.0);
        }
        case PICTURE_OUTCOME: {
            rgb = select(vec3<f32>(0.0), vec3<f32>(0.9, 0.1, 0.1), p.outcome == LIMIT);
            rgb = select(rgb, vec3<f32>(0.2, 0.8, 0.2), hit);
        }
        default: {
            rgb = p.color;
        }
    }
    return pack4x8unorm(vec4<f32>(rgb, 1.0));
}

// The depth picture's grey: white at the nearest hit to dark grey at the farthest.
fn depth_grey(bits: u32) -> u32 {
    if bits == 0u {
        return pack4x8unorm(vec4<f32>(0.0, 0.0, 0.0, 1.0));
    }
    let near = unordered(atomicLoad(&sums[0]));
    let far = unordered(atomicLoad(&sums[1]));
    let span = max(far - near, 1e-9);
    return pack4x8unorm(vec4<f32>(vec3<f32>(1.0 - 0.75 * (unordered(bits) - near) / span), 1.0));
}
