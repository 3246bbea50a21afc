//! One pixel: `sdf_march::pixel` and `sdf_march::shade::shade`. Tags: `basic` or
//! `shaded` (the shading), `shadows` (hard or soft), `occlusion`, `color_varies` (the
//! colour evaluates the scene, and counts); `!` negates, and a line with several tags needs
//! all of them.
struct Pixel {
    color: vec3<f32>,
    t: f32,
    normal: vec3<f32>,
    outcome: u32,
    steps: u32,
    evaluations: u32,
    // Primitive formulas and bound tests (the scene's functions count them).
    primitive_evaluations: u32,
    // 1 where the driver cut the loops of this pixel, or of its tile's cone (`loops_cut`).
    loops_cut: u32,
}

fn render_pixel(px: vec2<u32>) -> Pixel {
    evaluations = 0u; //#if counts
    scene_primitive_evaluations = 0u; //#if counts
    let ro = frame.camera;
    let rd = pixel_ray(px);
    let m = march(ro, rd); //#if sphere
    let m = march(ro, rd, ray_start(px)); //#if refines !fragment
    let m = march(ro, rd, 0.0); //#if refines fragment
    var color = vec3<f32>(0.0);
    var n = vec3<f32>(0.0);
    if m.outcome == HIT {
        color = vec3<f32>(1.0 - BASIC_FADE * m.t); //#if basic
        //#if shaded
        let p = ro + rd * m.t;
        n = normal(p);
        let l = frame.light;
        let half = safe_normalize(l - rd);
        let diffuse = max(dot(n, l), 0.0);
        var specular = max(dot(n, half), 0.0);
        for (var k = 0; k < 5; k++) {
            specular *= specular;
        }
        let shadow = shadow(p, n, l); //#if shadows
        let ao = occlusion(p, n); //#if occlusion
        let lit = AMBIENT + (DIFFUSE * diffuse + SPECULAR * specular); //#if !shadows !occlusion
        let lit = AMBIENT * ao + (DIFFUSE * diffuse + SPECULAR * specular); //#if !shadows occlusion
        let lit = AMBIENT + shadow * (DIFFUSE * diffuse + SPECULAR * specular); //#if shadows !occlusion
        let lit = AMBIENT * ao + shadow * (DIFFUSE * diffuse + SPECULAR * specular); //#if shadows occlusion
        evaluations += 1u; //#if color_varies counts
        color = scene_color(p) * lit;
        //#endif
    }
    // (The stages that read no records, the fragment's, leave it 0.)
    let cut = loops_cut() | tile_cut(px); //#if refines batch
    let cut = loops_cut(); //#if !refines batch
    let cut = 0u; //#if !batch
    return Pixel(color, m.t, n, m.outcome, m.steps, evaluations, scene_primitive_count(evaluations), cut); //#if counts
    return Pixel(color, m.t, n, m.outcome, m.steps, 0u, 0u, cut); //#if !counts
}
