//! The `sdf` binary, run as a user runs it.

use std::process::Command;

fn sdf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sdf"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sdf-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn the_default_render_writes_a_png_of_the_unit_sphere() {
    let out = temp("default.png");
    let run = sdf(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--width",
        "160",
        "--height",
        "120",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let png = image::open(&out).expect("a PNG").to_rgb8();
    assert_eq!(png.dimensions(), (160, 120));
    // The sphere is lit in the middle, the background is black.
    assert!(png.get_pixel(80, 60)[0] > 50);
    assert_eq!(png.get_pixel(0, 0).0, [0, 0, 0]);
}

#[test]
fn scene_errors_exit_2_with_line_column_and_caret() {
    let scene = temp("bad.sdf");
    std::fs::write(&scene, "let r = 1.0;\nsphere(r) | box3(vec3(1.0, 2.0))\n").expect("write");
    let out = temp("never.png");
    let run = sdf(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("bad.sdf:2:18"), "{stderr}");
    assert!(stderr.contains("^^^^"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "no output file on failure");
}

#[test]
fn bad_options_exit_2() {
    for args in [
        &["render", "--width", "0"][..],
        &["render", "--height", "20000"],
        &["render", "--camera", "0,0"],
        &["render", "--camera", "0,3,0", "--look-at", "0,0,0"],
    ] {
        let run = sdf(args);
        assert_eq!(
            run.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
}

#[test]
fn emit_prints_validated_wgsl() {
    let run = sdf(&["emit", "--prefix", "my_", "--gradient"]);
    assert!(run.status.success());
    let wgsl = String::from_utf8(run.stdout).expect("utf-8");
    assert!(wgsl.contains("fn my_sdf(p: vec3<f32>) -> f32"));
    sdf_codegen::validate_wgsl(&wgsl).expect("valid");
    let bad = sdf(&["emit", "--prefix", "__"]);
    assert_eq!(bad.status.code(), Some(2));
}
