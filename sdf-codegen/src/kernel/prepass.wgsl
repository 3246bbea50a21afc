//! The cone pre-pass: `sdf_march::prepass`, the bound stated there. The compute and picture
//! stages run it as their own entry point (one thread per tile, into `starts`); the trace stage
//! marches its pixel's tile's cone inline; the fragment stage runs without it.
struct TileStart {
    t: f32,
    evaluations: u32,
    primitive_evaluations: u32,
}

// Marches the cone of `tile`: its axis the normalised sum of the corner rays, its spread
// their largest distance from the axis, widened.
fn tile_start(tile: vec2<u32>) -> TileStart {
    let first = tile * PREPASS_TILE;
    let last = min(first + vec2<u32>(PREPASS_TILE - 1u), frame.resolution - vec2<u32>(1u));
    let c00 = pixel_ray(first);
    let c10 = pixel_ray(vec2<u32>(last.x, first.y));
    let c01 = pixel_ray(vec2<u32>(first.x, last.y));
    let c11 = pixel_ray(last);
    let axis = safe_normalize(c00 + c10 + c01 + c11);
    let l00 = sqrt(dot(c00 - axis, c00 - axis));
    let l10 = sqrt(dot(c10 - axis, c10 - axis));
    let l01 = sqrt(dot(c01 - axis, c01 - axis));
    let l11 = sqrt(dot(c11 - axis, c11 - axis));
    let spread = max(max(l00, l10), max(l01, l11)) * PREPASS_WIDEN + PREPASS_SLACK;
    let fall = 1.0 + spread;
    scene_primitive_evaluations = 0u; //#if counts
    var t = 0.0;
    var spent = 0u;
    while spent < frame.max_steps {
        let d = scene_sdf(frame.camera + axis * t) * frame.step_scale;
        spent += 1u;
        let g = d - spread * t;
        if g < PREPASS_STOP * d || t > frame.max_dist {
            break;
        }
        t += g / fall;
    }
    return TileStart(t, spent, scene_primitive_count(spent)); //#if counts
    return TileStart(t, 0u, 0u); //#if !counts
}

//#if batch
// Where each tile's rays start, tiles row by row.
@group(0) @binding(2) var<storage, read_write> starts: array<TileStart>;

fn tiles_across() -> u32 {
    return (frame.resolution.x + PREPASS_TILE - 1u) / PREPASS_TILE;
}

// The pre-pass, an entry point of its own (so that its registers are not the pixels'):
// thread (x, y) marches the cone of tile (x, y).
@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y)
fn prepass(@builtin(global_invocation_id) id: vec3<u32>) {
    let tile = id.xy;
    let down = (frame.resolution.y + PREPASS_TILE - 1u) / PREPASS_TILE;
    if tile.x < tiles_across() && tile.y < down {
        var start = tile_start(tile);
        // A cone whose loops the driver cut (`loops_cut`) may have stepped past a surface:
        // its rays start at the camera instead, and `tile_cut` tells them why.
        if loops_cut() != 0u {
            start.t = -1.0;
        }
        starts[tile.y * tiles_across() + tile.x] = start;
        add_costs(start.evaluations, start.primitive_evaluations); //#if picture
    }
}

//#endif
// Where the ray of pixel `px` starts.
fn ray_start(px: vec2<u32>) -> f32 {
    if frame.prepass == 0u {
        return 0.0;
    }
    let tile = px / PREPASS_TILE;
    return max(starts[tile.y * tiles_across() + tile.x].t, 0.0); //#if batch
    return tile_start(tile).t; //#if !batch
}
//#if batch

// 1 where the driver cut the loops of the cone of pixel `px`'s tile, else 0 (only where
// `loops_cut` watches: a GPU reads nothing more).
fn tile_cut(px: vec2<u32>) -> u32 {
    if frame.probe_loops == 0u || frame.prepass == 0u {
        return 0u;
    }
    let tile = px / PREPASS_TILE;
    return select(0u, 1u, starts[tile.y * tiles_across() + tile.x].t < 0.0);
}
//#endif
