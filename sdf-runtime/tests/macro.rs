//! `sdf!{}`: the embedded scene and its WGSL are what the runtime path gives for the same text.

use sdf_runtime::codegen::{WgslOptions, emit_scene};
use sdf_runtime::dsl::{lower, parse_scene};

const TEXT: &str = "let r = param(0.8);
    camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
    smooth_union(0.3, sphere(r), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)).translate(vec3(1.0, 0.0, 0.0)))
        .color(vec3(0.9, 0.4, 0.2)) | plane(vec3(0.0, 1.0, 0.0), 1.0)";

#[test]
fn the_macro_wgsl_equals_the_runtime_path_byte_for_byte() {
    let embedded = sdf_runtime::sdf! {
        let r = param(0.8);
        camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
        smooth_union(0.3, sphere(r), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)).translate(vec3(1.0, 0.0, 0.0)))
            .color(vec3(0.9, 0.4, 0.2)) | plane(vec3(0.0, 1.0, 0.0), 1.0)
    };
    let from_text = parse_scene(TEXT).expect("parses");
    let wgsl = emit_scene(
        &lower(&from_text.shape).expect("lowers"),
        &WgslOptions::default(),
    )
    .expect("emits");
    assert_eq!(embedded.wgsl, wgsl.source);
    assert_eq!(embedded.scene.camera, from_text.camera);
    let again = emit_scene(
        &lower(&embedded.scene.shape).expect("lowers"),
        &WgslOptions::default(),
    )
    .expect("emits");
    assert_eq!(embedded.wgsl, again.source);
}

#[test]
fn the_embedded_scene_evaluates_like_the_text() {
    let embedded = sdf_runtime::sdf! { sphere(1.0).translate(vec3(0.0, 0.5, 0.0)) };
    let program = lower(&embedded.scene.shape).expect("lowers");
    let d = sdf_runtime::dsl::eval::Tape::distance(&program)
        .evaluator::<f32>()
        .distance(glam::Vec3::new(0.0, 0.5, -3.0));
    assert!((d - 2.0).abs() < 1e-6);
}

#[test]
fn the_macro_wgsl_is_what_sdf_emit_prints_for_the_same_text() {
    let embedded = sdf_runtime::sdf! {
        let r = param(0.8);
        camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
        smooth_union(0.3, sphere(r), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)).translate(vec3(1.0, 0.0, 0.0)))
            .color(vec3(0.9, 0.4, 0.2)) | plane(vec3(0.0, 1.0, 0.0), 1.0)
    };
    let file = std::env::temp_dir().join(format!("sdf-macro-{}.sdf", std::process::id()));
    std::fs::write(&file, TEXT).expect("writes");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_sdf"))
        .args(["emit", "--stage", "sdf"])
        .arg(&file)
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(embedded.wgsl, String::from_utf8(run.stdout).expect("utf-8"));
}
