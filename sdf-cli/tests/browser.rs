//! The WebGPU page and every emitted stage in a real browser: headless Chromium on its
//! software adapter, with Tint as a second WGSL compiler next to naga.
//!
//! Needs Chromium and playwright-core, which the README's test command installs; without
//! them these tests fail with the cause, unless `SDF_SKIP_BROWSER=1` is set on purpose.

use std::path::PathBuf;
use std::process::Command;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The playwright-core folder, or None when browser tests are skipped on purpose.
fn playwright() -> Option<PathBuf> {
    if std::env::var("SDF_SKIP_BROWSER").is_ok_and(|v| v == "1") {
        eprintln!("browser tests skipped: SDF_SKIP_BROWSER=1");
        return None;
    }
    let dir = std::env::var("SDF_PLAYWRIGHT")
        .map(PathBuf::from)
        .unwrap_or_else(|_| workspace().join("target/browser/node_modules/playwright-core"));
    assert!(
        dir.is_dir() && std::path::Path::new("/usr/bin/chromium").exists(),
        "the browser tests need Chromium and playwright-core ({}): run ./scripts/test, which installs them",
        dir.display()
    );
    Some(dir)
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdf-browser-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn sdf(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_sdf"))
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "sdf {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// What a page left when it was done.
fn open(playwright: &std::path::Path, page: &std::path::Path) -> serde_json::Value {
    let driver = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/browser/drive.js");
    let out = Command::new("node")
        .arg(driver)
        .arg(page)
        .env("PLAYWRIGHT", playwright)
        .output()
        .expect("node runs");
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "the driver printed no JSON ({e}): {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

#[test]
fn the_page_draws_what_the_tool_renders() {
    let Some(pw) = playwright() else { return };
    let scene = workspace().join("examples/blend.sdf");
    let scene = scene.to_str().expect("utf-8 path");
    let (page, png) = (temp("blend.html"), temp("blend.png"));
    let size = ["--width", "160", "--height", "120"];
    sdf(&[
        &[
            "emit",
            scene,
            "--stage",
            "fragment",
            "--html",
            page.to_str().unwrap(),
        ],
        &size[..],
    ]
    .concat());
    sdf(&[
        &[
            "render",
            scene,
            "--backend",
            "cpu",
            // The fragment stage starts every ray at the camera.
            "--no-prepass",
            "-o",
            png.to_str().unwrap(),
        ],
        &size[..],
    ]
    .concat());
    let result = open(&pw, &page);
    assert!(result["error"].is_null(), "{result:#}");
    let pixels: Vec<u8> = result["pixels"]
        .as_array()
        .expect("pixels")
        .iter()
        .map(|v| v.as_u64().expect("a byte") as u8)
        .collect();
    let want = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(pixels.len(), 160 * 120 * 4);
    let close = want
        .pixels()
        .zip(pixels.chunks_exact(4))
        .filter(|(w, g)| (0..3).all(|c| w[c].abs_diff(g[c]) <= 2))
        .count();
    assert!(
        close * 100 >= 99 * 160 * 120,
        "{close} of {} pixels within 2/255",
        160 * 120
    );
    // Something was drawn: the blend is lit orange in the middle.
    assert!(want.pixels().filter(|p| p[0] > 100).count() > 1000);
}

/// What Tint says about `wgsl`: its error messages.
fn tint_errors(pw: &std::path::Path, wgsl: &str, name: &str) -> Vec<serde_json::Value> {
    let page = temp(&format!("compile-{name}.html"));
    let html = format!(
        "<script type=module>\n\
         try {{\n\
           const adapter = await navigator.gpu.requestAdapter();\n\
           const device = await adapter.requestDevice();\n\
           const module = device.createShaderModule({{ code: {} }});\n\
           const info = await module.getCompilationInfo();\n\
           window.compilation = info.messages.map(m => ({{ type: m.type, line: m.lineNum, text: m.message }}));\n\
         }} catch (e) {{ window.error = String(e); }}\n\
         window.done = true;\n</script>\n",
        serde_json::to_string(wgsl).expect("a string")
    );
    std::fs::write(&page, html).expect("writes");
    let result = open(pw, &page);
    assert!(result["error"].is_null(), "{name}: {result:#}");
    result["compilation"]
        .as_array()
        .expect("messages")
        .iter()
        .filter(|m| m["type"] == "error")
        .cloned()
        .collect()
}

#[test]
fn every_emitted_stage_compiles_in_tint() {
    let Some(pw) = playwright() else { return };
    for scene in [
        "examples/blend.sdf",
        "examples/primitives.sdf",
        "examples/parametric.sdf",
    ] {
        let path = workspace().join(scene);
        for stage in ["compute", "picture", "fragment", "sdf"] {
            let wgsl =
                String::from_utf8(sdf(&["emit", path.to_str().unwrap(), "--stage", stage]).stdout)
                    .expect("utf-8");
            let errors = tint_errors(&pw, &wgsl, stage);
            assert!(
                errors.is_empty(),
                "{scene} --stage {stage}: Tint says {errors:#?}"
            );
        }
    }
}

/// The standalone functions of a 10,000-primitive grid, pruned with their table as `const`
/// data, compile in Chromium's WebGPU.
#[test]
fn the_functions_of_ten_thousand_primitives_compile_in_tint() {
    let Some(pw) = playwright() else { return };
    let grid = Command::new("bash")
        .arg(workspace().join("scripts/grid"))
        .arg("10000")
        .output()
        .expect("the grid script runs");
    let scene = temp("grid10k.sdf");
    std::fs::write(&scene, &grid.stdout).expect("writes");
    let wgsl = String::from_utf8(sdf(&["emit", scene.to_str().unwrap(), "--stage", "sdf"]).stdout)
        .expect("utf-8");
    assert!(
        wgsl.contains("const table = array<array<f32,"),
        "a table of constants"
    );
    let errors = tint_errors(&pw, &wgsl, "grid10k");
    assert!(errors.is_empty(), "Tint says {errors:#?}");
}
