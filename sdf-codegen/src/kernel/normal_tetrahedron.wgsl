//! Quilez's tetrahedron: `sdf_march::shade::gradient_estimate`,
//! `NormalMethod::Tetrahedron`. The field is called from four places for a small scene
//! (`unrolled`) and from one in a loop for a large one (see `normal_central.wgsl`), summing
//! in the CPU's order.
fn normal(p: vec3<f32>) -> vec3<f32> {
    let h = NORMAL_STEP;
    near_begin(p); //#if near
    //#if unrolled
    let k0 = vec3<f32>(1.0, -1.0, -1.0);
    let k1 = vec3<f32>(-1.0, -1.0, 1.0);
    let k2 = vec3<f32>(-1.0, 1.0, -1.0);
    let k3 = vec3<f32>(1.0, 1.0, 1.0);
    var g = vec3<f32>(0.0);
    g += k0 * field(p + k0 * h);
    g += k1 * field(p + k1 * h);
    g += k2 * field(p + k2 * h);
    g += k3 * field(p + k3 * h);
    //#endif
    //#if !unrolled
    var corners = array<vec3<f32>, 4>(
        vec3<f32>(1.0, -1.0, -1.0),
        vec3<f32>(-1.0, -1.0, 1.0),
        vec3<f32>(-1.0, 1.0, -1.0),
        vec3<f32>(1.0, 1.0, 1.0),
    );
    var g = vec3<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        let k = corners[i];
        g += k * field(p + k * h);
    }
    //#endif
    scene_near_mode = 0u; //#if near
    return safe_normalize(g);
}
