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

#[test]
fn rust_expressions_give_a_result_with_sdf_dsl_alone() {
    let r = 0.9f32;
    let embedded: Result<_, sdf_dsl::ParamError> = sdf_macros::sdf! { sphere({ r }) };
    let mut embedded = embedded.expect("in range");
    assert_eq!(embedded.param_values(), vec![0.9]);
    assert!(embedded.params.set_block_0(1e6).is_err());
    assert_eq!(embedded.uniform_bytes().len(), 16);
}
