//! Quilez's tetrahedron: `sdf_march::shade::gradient_estimate`,
//! `NormalMethod::Tetrahedron`.
fn normal(p: vec3<f32>) -> vec3<f32> {
    let h = NORMAL_STEP;
    let a = vec3<f32>(1.0, -1.0, -1.0);
    let b = vec3<f32>(-1.0, -1.0, 1.0);
    let c = vec3<f32>(-1.0, 1.0, -1.0);
    let e = vec3<f32>(1.0, 1.0, 1.0);
    let g = vec3<f32>(0.0) + a * field(p + a * h) + b * field(p + b * h) + c * field(p + c * h)
        + e * field(p + e * h);
    return safe_normalize(g);
}
