//! A user of `sdf-dsl` alone (and this macro crate), for CPU use: the expansion names
//! `::sdf_dsl` and needs nothing of the runtime.

#[test]
fn the_macro_works_with_sdf_dsl_alone() {
    let embedded = sdf_macros::sdf! {
        let r = param(0.5);
        sphere(r).translate(vec3(0.0, 1.0, 0.0))
    };
    let d = embedded.distance(glam::Vec3::new(0.0, 1.0, -2.0));
    assert!((d - 1.5).abs() < 1e-6, "{d}");
    assert!(embedded.wgsl.contains("fn sdf(p: vec3<f32>) -> f32"));
    let program = embedded.program();
    let interpreted = sdf_dsl::eval::Tape::distance(&program)
        .evaluator::<f32>()
        .distance(glam::Vec3::new(0.0, 1.0, -2.0));
    assert_eq!(d, interpreted);
}
