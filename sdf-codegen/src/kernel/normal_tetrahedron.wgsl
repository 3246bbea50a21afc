//! Quilez's tetrahedron: `sdf_march::shade::gradient_estimate`,
//! `NormalMethod::Tetrahedron`. The field is called from one place in a loop (see
//! `normal_central.wgsl`), summing in the CPU's order.
fn normal(p: vec3<f32>) -> vec3<f32> {
    let h = NORMAL_STEP;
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
    return safe_normalize(g);
}
