//! Central differences: `sdf_march::shade::gradient_estimate`, `NormalMethod::Central`.
fn normal(p: vec3<f32>) -> vec3<f32> {
    let h = NORMAL_STEP;
    let g = vec3<f32>(
        field(p + vec3<f32>(h, 0.0, 0.0)) - field(p - vec3<f32>(h, 0.0, 0.0)),
        field(p + vec3<f32>(0.0, h, 0.0)) - field(p - vec3<f32>(0.0, h, 0.0)),
        field(p + vec3<f32>(0.0, 0.0, h)) - field(p - vec3<f32>(0.0, 0.0, h)),
    );
    return safe_normalize(g);
}
