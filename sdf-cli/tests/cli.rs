//! The `sdf` binary, run as a user runs it.

use std::process::Command;

fn sdf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sdf"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Whether the GPU tests are skipped on purpose (`SDF_SKIP_GPU=1`). Without it they run, and
/// fail with the cause where there is no adapter (install mesa-vulkan-drivers for lavapipe).
fn gpu_skipped() -> bool {
    let skip = std::env::var("SDF_SKIP_GPU").is_ok_and(|v| v == "1");
    if skip {
        eprintln!("GPU tests skipped: SDF_SKIP_GPU=1");
    }
    skip
}

/// The backends to run on: both, or only the CPU under `SDF_SKIP_GPU=1`.
fn backends() -> &'static [&'static str] {
    if gpu_skipped() {
        &["cpu"]
    } else {
        &["cpu", "gpu"]
    }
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
fn every_fault_of_a_scene_is_reported_at_once() {
    let scene = temp("faults.sdf");
    std::fs::write(
        &scene,
        "let a = sphre(1.0);\nlet b = sphere(-1.0);\na | b\n",
    )
    .expect("write");
    let run = sdf(&["emit", scene.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("faults.sdf:1:9"), "{stderr}");
    assert!(stderr.contains("faults.sdf:2:16"), "{stderr}");
    assert!(
        stderr.contains("radius of `sphere` must be positive, got -1"),
        "{stderr}"
    );
    // The failed `let a` adds nothing where `a` is used.
    assert_eq!(stderr.matches("error:").count(), 2, "{stderr}");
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
    sdf_runtime::codegen::validate_wgsl(&wgsl).expect("valid");
    let bad = sdf(&["emit", "--prefix", "__"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn emit_leaves_the_cost_counters_out_where_asked() {
    let kernel = |extra: &[&str]| {
        let run = ok(&[&["emit", "--stage", "picture"][..], extra].concat());
        let wgsl = String::from_utf8(run.stdout).expect("utf-8");
        sdf_runtime::codegen::validate_wgsl(&wgsl).expect("valid");
        wgsl
    };
    assert!(kernel(&[]).contains("evaluations += 1u;"));
    let lean = kernel(&["--no-counters"]);
    assert!(!lean.contains("evaluations +="), "{lean}");
    assert!(lean.contains("counts no costs"), "its header says so");
    let bad = sdf(&["emit", "--no-counters"]);
    assert_eq!(bad.status.code(), Some(2));
    let message = String::from_utf8_lossy(&bad.stderr);
    assert!(message.contains("--no-counters applies to"), "{message}");
}

fn examples() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("examples/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "sdf"))
        .map(|p| p.to_str().expect("utf-8").to_string())
        .collect();
    files.sort();
    files
}

fn ok(args: &[&str]) -> std::process::Output {
    let run = sdf(args);
    assert!(
        run.status.success(),
        "sdf {args:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

#[test]
fn every_example_renders_on_both_backends_and_cross_checks() {
    let files = examples();
    assert!(files.len() >= 12, "{files:?}");
    for file in &files {
        for &backend in backends() {
            let out = temp(&format!("example-{backend}.png"));
            ok(&[
                "render",
                file,
                "--backend",
                backend,
                "-o",
                out.to_str().unwrap(),
                "--width",
                "64",
                "--height",
                "48",
            ]);
            assert_eq!(image::open(&out).expect("a PNG").width(), 64);
        }
    }
    let mut args = vec!["check", "--json", "--width", "96", "--height", "72"];
    if gpu_skipped() {
        args.extend(["--backend", "cpu"]);
    }
    args.extend(files.iter().map(String::as_str));
    let run = ok(&args);
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).expect("JSON");
    assert_eq!(report["unexplained"], 0, "{report:#}");
    let (explained, pixels) = (
        report["explained"].as_u64().unwrap(),
        report["pixels"].as_u64().unwrap(),
    );
    assert!(
        explained * 100 <= pixels,
        "{explained} of {pixels} explained"
    );
    assert_eq!(report["scenes"].as_array().unwrap().len(), files.len());
    assert!(report["adapter"].as_str().is_some_and(|a| !a.is_empty()));
}

#[test]
fn trace_of_the_central_pixel_hits_at_t_2() {
    for &backend in backends() {
        let run = ok(&[
            "trace",
            "--pixel",
            "400,300",
            "--json",
            "--backend",
            backend,
        ]);
        let trace: serde_json::Value = serde_json::from_slice(&run.stdout).expect("JSON");
        assert_eq!(trace["outcome"], "hit");
        assert!(
            (trace["t"].as_f64().unwrap() - 2.0).abs() < 0.001,
            "{trace}"
        );
        assert_eq!(
            trace["samples"].as_array().unwrap().len() as u64,
            trace["steps"].as_u64().unwrap()
        );
        assert_eq!(trace["backend"], backend);
    }
    // The chapter's text, as the README quotes it.
    let run = ok(&[
        "trace",
        "--pixel",
        "400,300",
        "--method",
        "sphere",
        "--backend",
        "cpu",
    ]);
    let text = String::from_utf8(run.stdout).expect("utf-8");
    let first = text.lines().next().expect("a line");
    assert_eq!(first, "Step 1 of 2 | Distance: 2.000 | t: 0.000", "{text}");
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    assert!(
        readme.contains(&format!(
            "`sdf trace --pixel 400,300 --method sphere` prints the chapter's \"{first}\""
        )),
        "the README quotes what `sdf trace --pixel 400,300 --method sphere` prints: {first}"
    );
    // The default method starts where the cone pre-pass reached, and says so first.
    let run = ok(&["trace", "--pixel", "400,300", "--backend", "cpu"]);
    let text = String::from_utf8(run.stdout).expect("utf-8");
    let mut lines = text.lines();
    let prepass = lines.next().expect("a line");
    let start: f32 = prepass
        .strip_prefix("Pre-pass | the cone of the pixel's 8 x 8 tile reached t: ")
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{text}"));
    assert!(start > 1.5 && start < 2.0, "{text}");
    let step = lines.next().expect("a step");
    assert!(step.starts_with("Step 1 of "), "{text}");
    assert!(
        readme.contains(&format!("\"{prepass}\"")),
        "the README quotes the pre-pass line: {prepass}"
    );
    // The concept figure.
    let svg = temp("ray.svg");
    let run = ok(&[
        "trace",
        "--origin",
        "0,0,-4",
        "--dir",
        "0,0,1",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let text = String::from_utf8(run.stdout).expect("utf-8");
    assert!(text.starts_with("Step 1 of 2 | Distance: 3.000"), "{text}");
    let figure = std::fs::read_to_string(&svg).expect("an SVG");
    assert!(
        figure.starts_with("<svg") && figure.matches("<circle").count() >= 4,
        "{figure}"
    );
}

#[test]
fn every_emit_stage_validates_and_the_compute_kernel_runs() {
    let scene = &examples()
        .into_iter()
        .find(|f| f.ends_with("csg.sdf"))
        .expect("csg.sdf");
    for stage in ["compute", "picture", "fragment", "sdf"] {
        let wgsl = String::from_utf8(ok(&["emit", scene, "--stage", stage]).stdout).expect("utf-8");
        sdf_runtime::codegen::validate_wgsl(&wgsl).unwrap_or_else(|e| panic!("{stage}: {e}"));
        assert!(
            wgsl.starts_with("//"),
            "{stage}: a header comment documents the bindings"
        );
    }
    // The emitted compute kernel (the default method), run as it is, renders what the CPU
    // renders.
    if gpu_skipped() {
        return;
    }
    let wgsl = String::from_utf8(ok(&["emit", scene, "--stage", "compute"]).stdout).expect("utf-8");
    let gpu = sdf_runtime::gpu::Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers)");
    let source = std::fs::read_to_string(scene).expect("reads");
    let parsed = sdf_runtime::dsl::parse_scene(&source).expect("parses");
    let program = sdf_runtime::dsl::lower(&parsed.shape).expect("lowers");
    let view = sdf_runtime::march::View {
        camera: parsed.camera.expect("the example has a camera"),
        ..sdf_runtime::march::View::sized(64, 48)
    };
    let frame = gpu
        .renderer_from_wgsl(&wgsl, None)
        .expect("compiles")
        .compiled_for(&program, &view.lighting, view.settings.method)
        .render(&view)
        .expect("renders");
    let report = sdf_runtime::check::cross_check(&program, &view, &frame.render, gpu.adapter())
        .expect("checks");
    assert!(report.passed() && report.agree > 0, "{}", report.summary());
}

#[test]
fn other_languages_pass_their_own_validators() {
    let dir = temp("langs");
    std::fs::create_dir_all(&dir).expect("dir");
    // The default method's compute kernel has two entry points; GLSL writes one of them.
    for (stage, glsl_stage, entry) in [
        ("compute", "comp", "main"),
        ("compute", "comp", "prepass"),
        ("fragment", "frag", "main"),
    ] {
        let glsl = dir.join(format!("scene-{entry}.{glsl_stage}"));
        let mut args = vec!["emit", "--stage", stage, "--lang", "glsl"];
        if entry != "main" {
            args.extend(["--entry", entry]);
        }
        ok(&[&args[..], &["-o", glsl.to_str().unwrap()]].concat());
        let check = Command::new("glslangValidator")
            .arg(&glsl)
            .output()
            .expect("glslangValidator (apt-get install glslang-tools)");
        assert!(
            check.status.success(),
            "{stage} {entry}: {}",
            String::from_utf8_lossy(&check.stdout)
        );
        if stage != "compute" {
            continue;
        }
        // The pre-pass's `main` marches the tiles' cones, the pixels' renders pixels.
        let text = std::fs::read_to_string(&glsl).expect("reads the GLSL");
        let (_, body) = text.split_once("void main() {").expect("a main");
        let called = if entry == "prepass" {
            "tile_start("
        } else {
            "render_pixel("
        };
        assert!(body.contains(called), "{entry}: {body}");
        let spv = dir.join(format!("{stage}.spv"));
        ok(&[
            "emit",
            "--stage",
            stage,
            "--lang",
            "spv",
            "-o",
            spv.to_str().unwrap(),
        ]);
        let check = Command::new("spirv-val")
            .arg(&spv)
            .output()
            .expect("spirv-val (apt-get install spirv-tools)");
        assert!(
            check.status.success(),
            "{stage}: {}",
            String::from_utf8_lossy(&check.stderr)
        );
        // No Metal or DirectX compiler here: the translations are at least written whole.
        for (lang, needle) in [("msl", "kernel void"), ("hlsl", "[numthreads(8, 8, 1)]")] {
            let text = String::from_utf8(ok(&["emit", "--stage", stage, "--lang", lang]).stdout)
                .expect("utf-8");
            if stage == "compute" {
                assert!(text.contains(needle), "{lang}: {text}");
            }
        }
    }
    let bad = sdf(&["emit", "--stage", "sdf", "--lang", "glsl"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn views_supersampling_and_aovs() {
    for view in ["shaded", "basic", "depth", "normal", "steps", "outcome"] {
        let out = temp(&format!("view-{view}.png"));
        ok(&[
            "render",
            "--view",
            view,
            "--backend",
            "cpu",
            "-o",
            out.to_str().unwrap(),
            "--width",
            "40",
            "--height",
            "30",
        ]);
        let png = image::open(&out).expect("a PNG").to_rgb8();
        assert_ne!(
            png.get_pixel(20, 15).0,
            [0, 0, 0],
            "{view}: the sphere shows"
        );
    }
    let out = temp("aa.png");
    let aov = temp("aov.exr");
    ok(&[
        "render",
        "--aa",
        "3",
        "-o",
        out.to_str().unwrap(),
        "--aov",
        aov.to_str().unwrap(),
        "--width",
        "40",
        "--height",
        "30",
    ]);
    assert_eq!(image::open(&out).expect("a PNG").width(), 40);
    let exr = exr::prelude::read_all_flat_layers_from_file(&aov).expect("an EXR");
    let layer = &exr.layer_data[0];
    assert_eq!((layer.size.0, layer.size.1), (40, 30));
    let names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for want in ["depth", "normal.X", "steps", "evaluations", "outcome"] {
        assert!(names.iter().any(|n| n == want), "{names:?}");
    }
    let depth = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "depth")
        .unwrap();
    let centre = match &depth.sample_data {
        exr::prelude::FlatSamples::F32(v) => v[15 * 40 + 20],
        _ => panic!("depth is f32"),
    };
    assert!((centre - 2.0).abs() < 0.01, "{centre}");
    assert_eq!(sdf(&["render", "--aa", "9"]).status.code(), Some(2));
}

#[test]
fn more_bad_input_exits_2_without_a_panic() {
    for args in [
        &["trace"][..],
        &["trace", "--pixel", "900,10"],
        &["trace", "--pixel", "1"],
        &["render", "--param", "nope=1"],
        &["render", "--method", "warp"],
        &["render", "--eps", "-1"],
        &["emit", "--stage", "compute", "--prefix", "x_"],
        &["emit", "--stage", "compute", "--entry", "prepass"],
        &[
            "emit", "--stage", "compute", "--lang", "glsl", "--entry", "prepass", "--method",
            "sphere",
        ],
        &["check", "--max-steps", "0"],
    ] {
        let run = sdf(args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// A PNG goes only into a file named `.png` (or one without an extension), the AOVs only
/// into `.exr`: anything else is refused before the render, and nothing is written.
#[test]
fn outputs_named_for_another_format_are_refused() {
    let small = ["--backend", "cpu", "--width", "8", "--height", "6"];
    let (jpg, exr, diff) = (temp("out.jpg"), temp("aov.png"), temp("diff.exr"));
    let cases: [(&str, Vec<&str>, &std::path::Path); 3] = [
        (
            "--output",
            vec!["render", "-o", jpg.to_str().unwrap()],
            &jpg,
        ),
        (
            "--aov",
            vec!["render", "--aov", exr.to_str().unwrap()],
            &exr,
        ),
        (
            "--diff",
            vec!["check", "--diff", diff.to_str().unwrap()],
            &diff,
        ),
    ];
    for (flag, mut args, path) in cases {
        args.extend(small);
        let _ = std::fs::remove_file(path);
        let run = sdf(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(flag) && stderr.contains("must end in"),
            "{stderr}"
        );
        assert!(!path.exists(), "{args:?} wrote {}", path.display());
    }
    // Upper case is the same extension, and a name without one is taken as it is.
    for name in ["OUT.PNG", "out-without-extension"] {
        let path = temp(name);
        let mut args = vec!["render", "-o", path.to_str().unwrap()];
        args.extend(small);
        ok(&args);
        assert!(
            std::fs::read(&path)
                .expect("written")
                .starts_with(b"\x89PNG")
        );
    }
}

/// A render whose records cannot fit in the memory there is, is refused before it starts,
/// with both figures, and writes nothing (at 16384 x 16384 with `--aov`, tens of GB).
#[test]
fn work_too_big_for_memory_is_refused_before_it_starts() {
    let available_gb = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|info| {
            let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map(|kb| kb * 1024.0 / 1e9);
    // 268 M pixels of a picture, records and AOVs on the CPU: about 30 GB by the estimate
    // (`memory::per_pixel`); with more available than that, the render would run.
    match available_gb {
        Some(gb) if gb < 28.0 => {}
        other => {
            eprintln!("skipped: {other:?} GB available, enough to try");
            return;
        }
    }
    let (png, exr) = (temp("huge.png"), temp("huge.exr"));
    let run = sdf(&[
        "render",
        "--backend",
        "cpu",
        "--width",
        "16384",
        "--height",
        "16384",
        "-o",
        png.to_str().unwrap(),
        "--aov",
        exr.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("16384 x 16384 with --aov needs about") && stderr.contains("available"),
        "{stderr}"
    );
    assert!(!png.exists() && !exr.exists());
}

#[test]
fn bench_and_stress_write_their_tables_and_chart() {
    let (json, chart, picture) = (temp("bench.json"), temp("bench.svg"), temp("bench.png"));
    let run = ok(&[
        "bench",
        "--backend",
        "cpu",
        "--width",
        "24",
        "--height",
        "18",
        "--json",
        json.to_str().unwrap(),
        "--chart",
        chart.to_str().unwrap(),
        "--chart",
        picture.to_str().unwrap(),
    ]);
    let table = String::from_utf8(run.stdout).expect("utf-8");
    assert!(
        ["sphere", "relaxed", "adaptive"]
            .iter()
            .all(|m| table.contains(m)),
        "{table}"
    );
    let numbers: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).expect("JSON")).expect("JSON");
    // Every method over four epsilons and three budgets, each with its Pareto mark.
    let methods = sdf_runtime::march::Method::ALL.len();
    assert_eq!(numbers["points"].as_array().unwrap().len(), methods * 4 * 3);
    assert!(
        numbers["points"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["pareto"] == true)
    );
    let svg = std::fs::read_to_string(&chart).expect("an SVG");
    assert!(
        svg.starts_with("<svg") && svg.contains("relaxed"),
        "{}",
        &svg[..200]
    );
    // The PNG has the three methods' colours, and the title drawn with the built-in font
    // (dark pixels in the band above the plot).
    let png = image::open(&picture).expect("a PNG").to_rgb8();
    assert_eq!(png.dimensions(), (900, 560));
    let title_ink = (200..700)
        .flat_map(|x| (12..36).map(move |y| (x, y)))
        .filter(|&(x, y)| png.get_pixel(x, y).0[0] < 100)
        .count();
    assert!(title_ink > 200, "{title_ink} dark pixels in the title band");
    let colours: std::collections::HashSet<[u8; 3]> = png.pixels().map(|p| p.0).collect();
    for method in [[200, 60, 40], [40, 110, 200], [40, 160, 80]] {
        assert!(colours.contains(&method), "{method:?}");
    }
    // An unknown chart format is bad input, found before the sweep.
    let bad = sdf(&["bench", "--chart", "chart.jpg"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains(".svg or .png"));

    assert_eq!(sdf(&["stress", "--method", "warp"]).status.code(), Some(2));
}

#[test]
fn stress_shows_each_case_goal_and_whether_it_is_met() {
    // The default method, and the chapter's loop that its depth goal compares with.
    let json = temp("stress.json");
    let run = ok(&[
        "stress",
        "--method",
        "adaptive",
        "--method",
        "sphere",
        "--json",
        json.to_str().unwrap(),
    ]);
    let table = String::from_utf8(run.stdout).expect("utf-8");
    assert!(table.contains("offset 10^6, rebased"), "{table}");
    let mut lines = table.lines();
    let header = lines.next().expect("a header");
    assert!(header.trim_end().ends_with("goal"), "{header}");
    let cases = sdf_runtime::accuracy::stress::cases();
    let rows: Vec<&str> = lines.by_ref().take_while(|l| !l.is_empty()).collect();
    assert_eq!(rows.len(), cases.len() * 2, "{table}");
    let rest: Vec<&str> = lines.collect();
    for row in &rows {
        let case = cases
            .iter()
            .find(|c| row[..26].trim_end() == c.name)
            .unwrap_or_else(|| panic!("a case's row: {row}"));
        let method = row[26..].split_whitespace().next().unwrap();
        let goal = &row[row.find("  met  ").or(row.find("  MISSED ")).expect(row)..];
        let tags: Vec<&str> = goal.split_whitespace().skip(1).collect();
        // Which goals apply follows the case.
        assert_eq!(tags.first(), Some(&"finite"), "{row}");
        assert_eq!(
            tags.contains(&"ends"),
            case.limit_expected.is_none(),
            "{row}"
        );
        assert_eq!(tags.contains(&"p95<=sphere"), method == "adaptive", "{row}");
        if case.false_hits_expected.is_some() {
            assert!(!tags.contains(&"no-f.hit"), "{row}");
        }
        // A missed goal is listed with its cause, and only then.
        let listed = rest
            .iter()
            .any(|l| l.starts_with(&format!("  {method} on {}: ", case.name)));
        assert_eq!(goal.trim_start().starts_with("MISSED"), listed, "{table}");
        if method == "adaptive" {
            assert!(goal.trim_start().starts_with("met"), "{row}");
        }
    }
    assert!(
        rest.iter().any(|l| l.starts_with(&format!(
            "adaptive (the default method) meets every goal on all {} cases.",
            cases.len()
        ))),
        "{table}"
    );
    let rows: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).expect("JSON")).expect("JSON");
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), cases.len() * 2);
    for r in rows {
        assert_eq!(r["non_finite"], 0, "{r}");
        assert_eq!(r["goals"][0], "finite", "{r}");
        assert_eq!(
            r["goals_met"],
            r["goal_faults"].as_array().unwrap().is_empty(),
            "{r}"
        );
        if r["method"] == "adaptive" {
            assert_eq!(r["goals_met"], true, "{r}");
        }
    }
}

#[test]
fn negative_numbers_reach_the_checks_of_their_values() {
    for (args, says) in [
        (
            &["render", "--width", "-5"][..],
            "'-5' for '--width <WIDTH>': -5 is not in 1..=16384",
        ),
        (&["render", "--height", "-1"], "-1 is not in 1..=16384"),
        (&["render", "--aa", "-2"], "-2 is not in 1..=8"),
        (&["render", "--max-steps", "-3"], "-3 is not in 1..=1000000"),
        (
            &["render", "--eps", "-1"],
            "epsilon must be positive and finite, got -1",
        ),
        (
            &["render", "--max-dist", "-5"],
            "maximum distance must be positive and finite, got -5",
        ),
        (
            &["render", "--zoom", "-0.5"],
            "zoom must be positive, got -0.5",
        ),
        (&["bench", "--width", "-1"], "-1 is not in 1..=4096"),
        (
            &["trace", "--pixel", "-1,5"],
            "pixel (-1, 5) is outside the image",
        ),
        (&["check", "--height", "-7"], "-7 is not in 1..=16384"),
    ] {
        let run = sdf(args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!stderr.contains("-- -"), "{args:?}: {stderr}");
    }
}

#[test]
fn exit_codes_name_the_kind_of_failure() {
    // 0: success, help and version included.
    for args in [&["--help"][..], &["--version"], &["render", "--help"]] {
        let run = sdf(args);
        assert_eq!(run.status.code(), Some(0), "{args:?}");
        assert!(
            !run.stdout.is_empty(),
            "{args:?}: help goes to standard output"
        );
    }
    // 2: bad input, the parser's usage errors included.
    for args in [
        &[][..],
        &["paint"],
        &["render", "--width"],
        &["render", "--shadows", "blue"],
    ] {
        let run = sdf(args);
        assert_eq!(
            run.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    // 3: a runtime failure, such as an output that cannot be written.
    let missing = temp("no-such-dir").join("out.png");
    let run = sdf(&[
        "render",
        "--backend",
        "cpu",
        "--width",
        "8",
        "--height",
        "6",
        "-o",
        missing.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("cannot write"), "{stderr}");
}

#[test]
fn param_values_outside_their_range_are_refused() {
    let blend = examples()
        .into_iter()
        .find(|f| f.ends_with("blend.sdf"))
        .expect("blend.sdf");
    // `let r = param(0.8);`: the range is half to twice the default.
    for value in ["5", "0.3", "-0.8", "1.7"] {
        let param = format!("r={value}");
        let run = sdf(&["render", &blend, "--backend", "cpu", "--param", &param]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{param}: {stderr}");
        assert!(
            stderr.contains(&format!(
                "--param r: {value} is outside the range of `r`, 0.4..1.6"
            )),
            "{param}: {stderr}"
        );
    }
    let bad = sdf(&["render", &blend, "--param", "r=wide"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("--param r: `wide` is not a finite number")
    );
    // The ends of the range are in it.
    for value in ["0.4", "1.6"] {
        let out = temp(&format!("blend-{value}.png"));
        ok(&[
            "render",
            &blend,
            "--backend",
            "cpu",
            "--param",
            &format!("r={value}"),
            "--width",
            "16",
            "--height",
            "12",
            "-o",
            out.to_str().unwrap(),
        ]);
    }
}

#[test]
fn the_check_report_names_the_adapter_once() {
    let run = ok(&[
        "check",
        "--backend",
        "cpu",
        "--width",
        "32",
        "--height",
        "24",
    ]);
    let text = String::from_utf8(run.stdout).expect("utf-8");
    assert!(
        text.starts_with("default on CPU f32: 768 pixels: 768 agree"),
        "{text}"
    );
    assert_eq!(text.matches("CPU").count(), 1, "{text}");
}

/// The user's id, as the owner of a file this process makes.
fn my_uid() -> u32 {
    use std::os::unix::fs::MetadataExt;
    let probe = temp("uid-probe");
    std::fs::write(&probe, b"").expect("write");
    std::fs::metadata(&probe).expect("metadata").uid()
}

#[test]
fn without_a_usable_xdg_runtime_dir_the_tool_makes_a_private_one() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let tmp = temp("xdg-tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).expect("dir");
    let made = tmp.join(format!("sdf-runtime-{}", my_uid()));
    let shared = tmp.join("shared");
    std::fs::create_dir_all(&shared).expect("dir");
    std::fs::set_permissions(&shared, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    // Unset, relative, missing, or open to others: each is replaced by a 0700 directory.
    for value in [
        None,
        Some("relative/dir"),
        Some("/no/such/dir"),
        shared.to_str(),
    ] {
        let _ = std::fs::remove_dir(&made);
        let mut command = Command::new(env!("CARGO_BIN_EXE_sdf"));
        command.args(["emit"]).env("TMPDIR", &tmp);
        match value {
            None => command.env_remove("XDG_RUNTIME_DIR"),
            Some(v) => command.env("XDG_RUNTIME_DIR", v),
        };
        let run = command.output().expect("runs");
        assert!(run.status.success(), "{value:?}");
        let m = std::fs::symlink_metadata(&made).unwrap_or_else(|e| panic!("{value:?}: {e}"));
        assert!(m.is_dir(), "{value:?}");
        assert_eq!(m.mode() & 0o777, 0o700, "{value:?}");
        assert_eq!(m.uid(), my_uid());
    }
    // Left open to others, it is made private again when reused.
    std::fs::set_permissions(&made, std::fs::Permissions::from_mode(0o777)).expect("chmod");
    let run = Command::new(env!("CARGO_BIN_EXE_sdf"))
        .arg("emit")
        .env("TMPDIR", &tmp)
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("runs");
    assert!(run.status.success());
    let mode = std::fs::metadata(&made).expect("still there").mode();
    assert_eq!(mode & 0o777, 0o700);
    // A usable one is left alone: no directory of the tool's appears.
    std::fs::remove_dir(&made).expect("empty");
    let own = tmp.join("own");
    std::fs::create_dir_all(&own).expect("dir");
    std::fs::set_permissions(&own, std::fs::Permissions::from_mode(0o700)).expect("chmod");
    let run = Command::new(env!("CARGO_BIN_EXE_sdf"))
        .arg("emit")
        .env("TMPDIR", &tmp)
        .env("XDG_RUNTIME_DIR", &own)
        .output()
        .expect("runs");
    assert!(run.status.success());
    assert!(!made.exists());
}

#[test]
fn gpu_commands_do_not_warn_about_xdg_runtime_dir() {
    if gpu_skipped() {
        return;
    }
    // Mesa's Vulkan drivers (lavapipe here) print "XDG_RUNTIME_DIR is invalid or not set"
    // when it is unset or relative.
    for value in [None, Some("relative")] {
        let out = temp("xdg.png");
        let mut command = Command::new(env!("CARGO_BIN_EXE_sdf"));
        command.args([
            "render",
            "--backend",
            "gpu",
            "--width",
            "16",
            "--height",
            "12",
            "-o",
            out.to_str().unwrap(),
        ]);
        match value {
            None => command.env_remove("XDG_RUNTIME_DIR"),
            Some(v) => command.env("XDG_RUNTIME_DIR", v),
        };
        let run = command.output().expect("runs");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{value:?}: {stderr}");
        assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{value:?}: {stderr}");
    }
}

/// The scene text of the macro below, as a file.
const MACRO_TEXT: &str = "let r = param(0.8);
    camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
    smooth_union(0.3, sphere(r), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)).translate(vec3(1.0, 0.0, 0.0)))
        .color(vec3(0.9, 0.4, 0.2)) | plane(vec3(0.0, 1.0, 0.0), 1.0)";

#[test]
fn the_macro_wgsl_is_what_sdf_emit_prints_for_the_same_text() {
    let embedded = sdf_runtime::sdf! {
        let r = param(0.8);
        camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
        smooth_union(0.3, sphere(r), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)).translate(vec3(1.0, 0.0, 0.0)))
            .color(vec3(0.9, 0.4, 0.2)) | plane(vec3(0.0, 1.0, 0.0), 1.0)
    };
    let file = std::env::temp_dir().join(format!("sdf-macro-{}.sdf", std::process::id()));
    std::fs::write(&file, MACRO_TEXT).expect("writes");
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

/// An output path that is not a file (a pipe here; `/dev/null` or `/dev/stdout` alike) is
/// written through and stays what it was: a rename would put a file in its place, and
/// `-o /dev/null` once replaced the system's `/dev/null` with a PNG so.
#[test]
fn a_render_to_a_pipe_writes_through_it() {
    use std::os::unix::fs::FileTypeExt;
    let pipe = temp("picture.pipe");
    let _ = std::fs::remove_file(&pipe);
    let made = Command::new("mkfifo")
        .arg(&pipe)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let (send, receive) = std::sync::mpsc::channel();
    let reader = pipe.clone();
    std::thread::spawn(move || send.send(std::fs::read(reader)));
    let out = pipe.to_str().unwrap();
    ok(&["render", "-o", out, "--width", "16", "--height", "12"]);
    let bytes = receive
        .recv_timeout(std::time::Duration::from_secs(30))
        .expect("the render wrote into the pipe")
        .expect("the pipe reads");
    assert!(
        bytes.starts_with(b"\x89PNG"),
        "{} bytes, not a PNG",
        bytes.len()
    );
    let kind = std::fs::metadata(&pipe).unwrap().file_type();
    assert!(kind.is_fifo(), "the pipe was replaced: {kind:?}");
}

/// A grid of `n` spheres on a floor, as scene text.
fn grid_scene(n: usize) -> String {
    let mut text = String::from("camera(vec3(0.0, 4.0, -8.0), vec3(0.0, 0.0, 0.0), 1.2);\n");
    for i in 0..n {
        let (x, z) = ((i % 8) as f32 - 3.5, (i / 8) as f32 - 3.5);
        text += &format!("sphere(0.35).translate(vec3({x:?}, 0.0, {z:?})) |\n");
    }
    text + "plane(vec3(0.0, 1.0, 0.0), 0.35)\n"
}

fn stats_of(scene: &str, backend: &str, extra: &[&str]) -> serde_json::Value {
    let (file, json) = (temp(&format!("stats-{backend}.sdf")), temp("stats.json"));
    let png = temp(&format!("stats-{backend}.png"));
    std::fs::write(&file, scene).unwrap();
    let mut args = vec![
        "render",
        file.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "40",
        "--height",
        "30",
        "--backend",
        backend,
        "--stats-json",
        json.to_str().unwrap(),
    ];
    args.extend(extra);
    let run = ok(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("primitive evaluations a pixel"), "{stderr}");
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).expect("JSON")
}

/// `--prune-from N` sets the GPU's pruning threshold: a 65-member grid, below lavapipe's
/// default of 4,096, prunes from 16 and not from 100, and evaluates fewer primitives pruned.
/// A threshold of 0, or one beside `--no-prune`, is refused.
#[test]
fn prune_from_sets_the_gpus_threshold() {
    if gpu_skipped() {
        return;
    }
    let at = |n: &str| stats_of(&grid_scene(64), "gpu", &["--prune-from", n]);
    let (below, above) = (at("16"), at("100"));
    assert_eq!(below["pruned"], true, "{below}");
    assert_eq!(above["pruned"], false, "{above}");
    let primitives = |s: &serde_json::Value| s["primitive_evaluations_per_pixel"].as_f64().unwrap();
    assert!(primitives(&below) < primitives(&above), "{below} {above}");
    let default = stats_of(&grid_scene(64), "gpu", &[]);
    if default["adapter"].as_str().unwrap().contains("llvmpipe") {
        assert_eq!(default["pruned"], false, "{default}");
    }
    // `sdf emit` prunes every group, unless told a threshold or not to prune.
    let file = temp("prune-from.sdf");
    std::fs::write(&file, grid_scene(64)).unwrap();
    let walks = |extra: &[&str]| {
        let mut args = vec!["emit", file.to_str().unwrap()];
        args.extend(extra);
        String::from_utf8(ok(&args).stdout)
            .unwrap()
            .contains("fn sdf_g0(")
    };
    assert!(walks(&[]) && walks(&["--prune-from", "16"]));
    assert!(!walks(&["--prune-from", "100"]) && !walks(&["--no-prune"]));
    for args in [
        &["render", "--prune-from", "0"][..],
        &["render", "--prune-from", "16", "--no-prune"],
        &["check", "--prune-from", "x"],
    ] {
        let run = sdf(args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("--prune-from"), "{args:?}: {stderr}");
    }
}

#[test]
fn stats_report_the_costs_and_whether_the_scene_was_pruned() {
    for &backend in backends() {
        let pruned = stats_of(&grid_scene(64), backend, &[]);
        for field in [
            "adapter",
            "width",
            "height",
            "method",
            "gpu_ms",
            "wgsl_ms",
            "first_frame_ms",
            "evaluations_per_pixel",
            "primitive_evaluations_per_pixel",
            "primitives",
            "pruned",
        ] {
            assert!(
                pruned.get(field).is_some(),
                "{backend}: no {field}: {pruned}"
            );
        }
        assert_eq!(pruned["primitives"], 65);
        assert_eq!(pruned["gpu_ms"].is_null(), backend == "cpu", "{pruned}");
        let (wgsl, first) = (
            pruned["wgsl_ms"].as_f64(),
            pruned["first_frame_ms"].as_f64(),
        );
        assert!(
            wgsl.unwrap() > 0.0 && first.unwrap() >= wgsl.unwrap(),
            "{pruned}"
        );
        // Unpruned, every evaluation runs all 65 primitives.
        let unpruned = stats_of(&grid_scene(64), backend, &["--no-prune"]);
        assert_eq!(unpruned["pruned"], false);
        let per_pixel = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
        let all = per_pixel(&unpruned, "evaluations_per_pixel") * 65.0;
        let counted = per_pixel(&unpruned, "primitive_evaluations_per_pixel");
        assert!(
            (counted - all).abs() < 1e-6 * all,
            "{counted} against {all}"
        );
        // Pruned, the same evaluations run far fewer (the GPU sums its counts on the card).
        // A CPU adapter's kernels prune only groups of thousands of members: lavapipe runs
        // this one unpruned, and says so.
        let cpu_adapter = pruned["adapter"]
            .as_str()
            .is_some_and(|a| a.contains("llvmpipe"));
        assert_eq!(pruned["pruned"], !cpu_adapter, "{backend}: {pruned}");
        assert_eq!(
            pruned["evaluations_per_pixel"],
            unpruned["evaluations_per_pixel"]
        );
        if !cpu_adapter {
            assert!(per_pixel(&pruned, "primitive_evaluations_per_pixel") < counted / 3.0);
        }
        // A union of two shapes is no group: not pruned, and it says so.
        let small = stats_of(
            "sphere(1.0) | plane(vec3(0.0, 1.0, 0.0), 1.0)",
            backend,
            &[],
        );
        assert_eq!(small["pruned"], false, "{small}");
    }
}
