//! The forward-mode gradient the scene prints: `sdf_march::shade::gradient_estimate`,
//! `NormalMethod::Gradient` (one evaluation).
fn normal(p: vec3<f32>) -> vec3<f32> {
    evaluations += 1u; //#if counts
    let g = scene_sdf_grad(p).xyz;
    return safe_normalize(g);
}
