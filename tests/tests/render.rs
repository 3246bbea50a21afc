//! The raymarch kernel on a real GPU adapter (lavapipe here and in CI) against the CPU
//! mirror: renders, traces, the cross-check (which must catch a wrong primitive), tiling and
//! the failure paths.

use glam::DVec3;
use sdf_codegen::kernel::{KernelOptions, TraceRay, emit_kernel};
use sdf_dsl::prelude::*;
use sdf_march::{
    self as march, Lighting, Method, NormalMethod, Outcome, Shading, Shadows, View, ViewError,
};
use sdf_runtime::check::cross_check;
use sdf_runtime::gpu::{AdapterChoice, Gpu, GpuError};
use sdf_tests::catalogue;
use sdf_tests::conformance::gpu;
use sdf_tests::exact;

fn program(source: &str) -> Program {
    let scene = sdf_dsl::parse_scene(source).expect("parses");
    lower(&scene.shape).expect("lowers")
}

fn oblique(width: u32, height: u32) -> View {
    View {
        camera: Camera {
            position: glam::Vec3::new(2.0, 1.5, -3.5),
            look_at: glam::Vec3::ZERO,
            zoom: 1.2,
        },
        ..View::sized(width, height)
    }
}

#[test]
fn the_default_scene_on_the_gpu_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let p = program("sphere(1.0)");
    let view = View::sized(80, 60);
    let frame = gpu.render(&p, &view).expect("renders");
    let cpu = march::render::<f32>(&p, &view).expect("renders");
    let centre = frame.render.pixel(40, 30);
    assert_eq!(centre.ray.outcome, Outcome::Hit);
    assert!((centre.ray.t - 2.0).abs() < 1e-3, "t = {}", centre.ray.t);
    // The same image to within a couple of 8-bit levels.
    let (g, c) = (
        frame.render.rgb8(Default::default(), 100),
        cpu.rgb8(Default::default(), 100),
    );
    let off = g
        .iter()
        .zip(&c)
        .filter(|(a, b)| a.abs_diff(**b) > 2)
        .count();
    assert_eq!(off, 0);
    let report = cross_check(&p, &view, &frame.render, gpu.adapter()).expect("checks");
    assert!(report.passed(), "{}", report.summary());
    assert_eq!(report.pixels, 80 * 60);
    assert!(frame.timing.ms > 0.0);
}

#[test]
fn every_primitive_and_operation_cross_checks_with_nothing_unexplained() {
    let Some(gpu) = gpu() else { return };
    let mut view = oblique(48, 36);
    let mut explained = 0;
    let mut pixels = 0;
    let mut failures = Vec::new();
    for method in Method::ALL {
        view.settings.method = method;
        for case in catalogue::all() {
            let p = case.program();
            let frame = gpu.render(&p, &view).expect("renders");
            let report = cross_check(&p, &view, &frame.render, gpu.adapter()).expect("checks");
            explained += report.explained;
            pixels += report.pixels;
            if !report.passed() {
                failures.push(format!(
                    "{} ({}): {}",
                    case.name,
                    method.name(),
                    report.summary()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Explained pixels stay rare over the whole catalogue.
    assert!(
        explained * 100 <= pixels,
        "{explained} of {pixels} explained"
    );
}

#[test]
fn every_lighting_option_cross_checks() {
    let Some(gpu) = gpu() else { return };
    let p = program(
        "smooth_union(0.2, sphere(0.6).translate(vec3(0.0, 0.6, 0.0)), plane(vec3(0.0, 1.0, 0.0), 0.0))",
    );
    let mut view = oblique(40, 30);
    for shading in [Shading::Basic, Shading::Shaded] {
        for normals in [
            NormalMethod::Central,
            NormalMethod::Tetrahedron,
            NormalMethod::Gradient,
        ] {
            for (shadows, occlusion) in [
                (Shadows::Off, false),
                (Shadows::Hard, true),
                (Shadows::Soft, false),
            ] {
                view.lighting = Lighting {
                    shading,
                    normals,
                    shadows,
                    occlusion,
                };
                let frame = gpu.render(&p, &view).expect("renders");
                let report = cross_check(&p, &view, &frame.render, gpu.adapter()).expect("checks");
                assert!(report.passed(), "{:?}: {}", view.lighting, report.summary());
                // The costs are the CPU's, pixel for pixel, where the marches agree.
                let cpu = march::render::<f32>(&p, &view).expect("renders");
                let same = frame
                    .render
                    .pixels
                    .iter()
                    .zip(&cpu.pixels)
                    .filter(|(g, c)| g.ray.steps == c.ray.steps);
                for (g, c) in same {
                    if shadows == Shadows::Off {
                        assert_eq!(g.evaluations, c.evaluations, "{:?}", view.lighting);
                    }
                }
            }
        }
    }
}

#[test]
fn a_sphere_one_percent_too_large_on_the_gpu_is_caught() {
    let Some(gpu) = gpu() else { return };
    let truth = program("sphere(1.0)");
    let wrong = program("sphere(1.01)");
    let view = View::sized(64, 48);
    let kernel = emit_kernel(&wrong, &KernelOptions::default()).expect("emits");
    let mut renderer = gpu
        .renderer_from_wgsl(&kernel.source, kernel.scene.uniforms)
        .expect("compiles")
        .compiled_for(&wrong, &view.lighting, view.settings.method);
    let frame = renderer.render(&view).expect("renders");
    let report = cross_check(&truth, &view, &frame.render, gpu.adapter()).expect("checks");
    assert!(!report.passed());
    // Every hit is too near by about 0.01: a depth fault, not something grazing explains.
    assert!(report.unexplained > 100, "{}", report.summary());
    assert!(report.faults.depth > 100, "{}", report.summary());
}

#[test]
fn large_images_are_tiled_and_every_tile_lands_in_place() {
    let Some(gpu) = gpu() else { return };
    let p = program(
        "sphere(0.5).translate(vec3(0.8, 0.3, 0.0)) | box3(vec3(0.3, 0.3, 0.3)).translate(vec3(-0.7, -0.2, 0.0))",
    );
    // 600 x 280: three tile columns (the last one partial) and two rows.
    let view = View {
        lighting: Lighting {
            shading: Shading::Basic,
            ..Lighting::default()
        },
        ..View::sized(600, 280)
    };
    let frame = gpu.render(&p, &view).expect("renders");
    let cpu = march::render::<f32>(&p, &view).expect("renders");
    let outcomes_differ = frame
        .render
        .pixels
        .iter()
        .zip(&cpu.pixels)
        .filter(|(g, c)| g.ray.outcome != c.ray.outcome)
        .count();
    assert!(outcomes_differ <= 600 * 280 / 1000, "{outcomes_differ}");
}

#[test]
fn a_traced_ray_on_the_gpu_is_the_cpu_trace() {
    let Some(gpu) = gpu() else { return };
    let p = program("sphere(1.0)");
    let mut view = View::sized(80, 60);
    let rays = [
        TraceRay::Pixel(40, 30),
        TraceRay::Pixel(3, 5),
        TraceRay::Ray {
            origin: glam::Vec3::new(0.0, 0.0, -4.0),
            dir: glam::Vec3::Z,
        },
    ];
    for (method, ray) in Method::ALL.into_iter().flat_map(|m| rays.map(|r| (m, r))) {
        view.settings.method = method;
        let got = gpu.trace(&p, &view, ray).expect("traces");
        let want = match ray {
            TraceRay::Pixel(x, y) => march::trace_pixel::<f64>(&p, &view, x, y).expect("traces"),
            TraceRay::Ray { origin, dir } => {
                march::trace::<f64>(&p, origin.as_dvec3(), dir.as_dvec3(), &view)
            }
        };
        assert_eq!(got.ray.outcome, want.ray.outcome, "{method:?} {ray:?}");
        assert_eq!(got.samples.len(), want.samples.len(), "{method:?} {ray:?}");
        for (g, w) in got.samples.iter().zip(&want.samples) {
            let close = |a: f32, b: f64| (a as f64 - b).abs() < 1e-5 * (1.0 + b.abs());
            assert!(
                close(g.t, w.t) && close(g.d, w.d),
                "{method:?} {ray:?}: {g:?} vs {w:?}"
            );
        }
        assert!((got.dir.as_dvec3() - want.dir).length() < 1e-6);
    }
    // The chapter's "Step 1 of 2 | Distance: 3.000", with the chapter's loop.
    view.settings.method = Method::Sphere;
    let got = gpu
        .trace(
            &p,
            &view,
            TraceRay::Ray {
                origin: glam::Vec3::new(0.0, 0.0, -4.0),
                dir: glam::Vec3::Z,
            },
        )
        .expect("traces");
    assert_eq!((got.samples[0].d, got.ray.steps), (3.0, 2));
}

#[test]
fn failures_are_errors_not_panics() {
    let Some(gpu) = gpu() else { return };
    let p = program("sphere(1.0)");
    // Sizes are checked before anything is allocated.
    assert!(matches!(
        gpu.render(&p, &View::sized(0, 10)),
        Err(GpuError::View(ViewError::Empty(0, 10)))
    ));
    assert!(matches!(
        gpu.render(&p, &View::sized(100_000, 100_000)),
        Err(GpuError::View(ViewError::TooLarge(..)))
    ));
    // An invalid kernel is the GPU's rejection, as a value.
    let broken = gpu.renderer_from_wgsl(
        "@compute @workgroup_size(1) fn main() { let x: f32 = 1u; }",
        None,
    );
    assert!(
        matches!(broken, Err(GpuError::Kernel(_))),
        "{:?}",
        broken.err()
    );
    assert!(
        gpu.trace(&p, &View::sized(10, 10), TraceRay::Pixel(10, 0))
            .is_err()
    );
    // No such adapter: named in the error, with the ones there are.
    let none = Gpu::open(&AdapterChoice {
        name: Some("no-such-adapter".into()),
        backend: None,
    });
    match none {
        Err(GpuError::NoAdapter(why)) => assert!(why.contains("no-such-adapter"), "{why}"),
        other => panic!("expected no adapter, got {:?}", other.err()),
    }
}

/// GPU depths against exact intersections: hits stop short of the surface by at most
/// epsilon over the cosine of incidence (plus f32 rounding), and never pass it.
#[test]
fn gpu_depths_match_analytic_intersections() {
    let Some(gpu) = gpu() else { return };
    let view = oblique(96, 72);
    for (source, exact) in [
        ("sphere(1.0)", exact::sphere(DVec3::ZERO, 1.0)),
        ("box3(vec3(0.8, 0.8, 0.8))", exact::cube(DVec3::ZERO, 0.8)),
        ("plane(vec3(0.0, 1.0, 0.0), 0.5)", exact::floor(-0.5)),
    ] {
        let p = program(source);
        let frame = gpu.render(&p, &view).expect("renders");
        let ro = view.camera.position.as_dvec3();
        let mut hits = 0;
        for y in 0..view.height {
            for x in 0..view.width {
                let rd = march::ray_dir(
                    march::pixel_uv::<f64>(x, y, view.width, view.height),
                    &view.camera,
                );
                let Some((t, n)) = exact(ro, rd) else {
                    continue;
                };
                let cos = n.dot(-rd);
                if cos < 0.2 {
                    continue; // grazing, or past what 100 steps reach
                }
                let px = frame.render.pixel(x, y);
                assert_eq!(px.ray.outcome, Outcome::Hit, "{source} ({x}, {y})");
                let short = t - px.ray.t as f64;
                let eps = view.settings.epsilon as f64;
                assert!(
                    short > -1e-5 && short < eps / cos + 1e-5,
                    "{source} ({x}, {y}): {} vs {t}",
                    px.ray.t
                );
                hits += 1;
            }
        }
        assert!(hits > 500, "{source}: {hits} hits");
    }
}

#[test]
fn the_cpu_mirror_in_f32_passes_the_same_cross_check() {
    let p = program(
        "smooth_union(0.3, sphere(0.7), box3(vec3(0.5, 0.5, 0.5)).translate(vec3(0.6, 0.0, 0.0)))",
    );
    let view = oblique(64, 48);
    let cpu = march::render::<f32>(&p, &view).expect("renders");
    let report = cross_check(&p, &view, &cpu, "cpu f32").expect("checks");
    assert!(report.passed(), "{}", report.summary());
    assert!(report.agree > 0 && report.explained_fraction() <= 0.01);
}

#[test]
fn a_hit_at_a_graze_the_reference_passed_is_explained_and_one_elsewhere_is_not() {
    // The central ray of a 3 x 3 view runs along z and passes 1.2 ε above a unit sphere at
    // z = 0 (t = 3), then hits a wall at z = 4 (t = 7). The H100 once hit such a graze in
    // `mirrors.sdf` where the f64 reference passed it: a rounding decides the graze.
    let p = program(
        "sphere(1.0).translate(vec3(0.0, -1.0012, 0.0)) | plane(vec3(0.0, 0.0, -1.0), 4.0)",
    );
    let view = View {
        camera: Camera {
            position: glam::Vec3::new(0.0, 0.0, -3.0),
            look_at: glam::Vec3::new(0.0, 0.0, 1.0),
            zoom: 1.0,
        },
        ..View::sized(3, 3)
    };
    let reference = march::render::<f64>(&p, &view).expect("renders");
    let centre = reference.pixel(1, 1).ray;
    assert_eq!(centre.outcome, Outcome::Hit);
    assert!(
        (centre.t - 7.0).abs() < 0.01,
        "the reference passes: {centre:?}"
    );
    let report_with_centre_at = |t: f32| {
        let mut candidate = march::render::<f32>(&p, &view).expect("renders");
        candidate.pixels[4].ray.t = t;
        cross_check(&p, &view, &candidate, "cpu f32, edited").expect("checks")
    };
    let at_graze = report_with_centre_at(3.0);
    assert!(at_graze.passed(), "{}", at_graze.summary());
    assert_eq!(at_graze.grazing, 1, "{}", at_graze.summary());
    let elsewhere = report_with_centre_at(5.0);
    assert_eq!(elsewhere.unexplained, 1, "{}", elsewhere.summary());
}

#[test]
fn an_overlap_test_decided_by_rounding_is_explained_and_nothing_else_is() {
    // Measured: at two pixels of `examples/parametric.sdf` at 800 x 600 the f32 and f64
    // marches of the default method reach an over-relaxed step whose safe spheres miss
    // overlapping by less than 1e-3 of the step, and only one of them steps back. (On the
    // H100 the kernel did what the f32 mirror does, at such a pixel of `shells.sdf` under
    // the method's earlier constants.) The rays start at the camera, as they did when this
    // was measured: the cone pre-pass moves their samples.
    let source = include_str!("../../examples/parametric.sdf");
    let scene = sdf_dsl::parse_scene(source).expect("parses");
    let p = sdf_dsl::lower(&scene.shape).expect("lowers");
    let mut view = View::of_scene(&scene, 800, 600);
    view.settings.prepass = false;
    let cpu = march::render::<f32>(&p, &view).expect("renders");
    let report = cross_check(&p, &view, &cpu, "cpu f32").expect("checks");
    assert!(report.passed(), "{}", report.summary());
    assert!(report.overlap_tie >= 1, "{}", report.summary());
    assert!(report.explained_fraction() <= 0.01, "{}", report.summary());
}

/// Where a rounding decided a tie, the two marches may end on different surfaces, and the
/// candidate's hit is explained only where the f64 field reads a surface there. Measured: at
/// pixel (35, 30) of the 10,000-primitive grid at 64 x 48 (the default method), the f64
/// reference's refinement takes a secant step of 0.678 from a sample reading 0.128 over a
/// sliver of a box (the field changes sign at 89.875 and 90.303) and lands at 90.376 with
/// |d| under ε; the f32 march's landing reads just over ε, so it goes on as a graze and hits
/// the sliver's front at 89.874, the first root.
#[test]
fn a_march_that_a_rounding_sent_to_another_surface_is_explained_only_on_a_surface() {
    use sdf_runtime::check::{Category, check_pixel};
    let scene = sdf_tests::scenes::grid(10_000);
    let program = sdf_dsl::lower(&scene.shape).expect("lowers");
    let view = View::of_scene(&scene, 64, 48);
    let mut candidate = march::render::<f32>(&program, &view).expect("renders");
    let (x, y) = (35, 30);
    let at = (y * view.width + x) as usize;
    assert!(
        (candidate.pixels[at].ray.t - 89.874).abs() < 1e-3,
        "the f32 march now hits at {}",
        candidate.pixels[at].ray.t
    );
    // (One pixel: the check of the whole image takes 40 s in a debug build, 7 s in release,
    // and passes.)
    let (category, mismatch) = check_pixel(&program, &view, &candidate, x, y).expect("checks");
    assert!(category.explained(), "{category:?}: {mismatch:?}");
    // The same ray ending inside the sliver, off its surface, is not explained.
    candidate.pixels[at].ray.t = 90.0;
    let (category, _) = check_pixel(&program, &view, &candidate, x, y).expect("checks");
    assert_eq!(category, Category::Unexplained);
}

#[test]
fn an_ill_conditioned_refinement_is_explained_and_nothing_else_is() {
    // Measured: at pixel (360, 199) of `examples/prisms.sdf` at 400 x 300 the relaxed
    // method's refinement takes a secant step between two samples that read 5.54e-3 and
    // 5.31e-3; the f32 mirror lands at a point reading -1.06e-4 and refines twice more, the
    // f64 reference at one reading -4.3e-5, under the tolerance (7 steps against 5).
    let source = include_str!("../../examples/prisms.sdf");
    let scene = sdf_dsl::parse_scene(source).expect("parses");
    let p = sdf_dsl::lower(&scene.shape).expect("lowers");
    let mut view = View::of_scene(&scene, 400, 300);
    view.settings.method = Method::Relaxed;
    let cpu = march::render::<f32>(&p, &view).expect("renders");
    let report = cross_check(&p, &view, &cpu, "cpu f32").expect("checks");
    assert!(report.passed(), "{}", report.summary());
    assert_eq!(
        report.category(360, 199),
        sdf_runtime::check::Category::RefinementTie,
        "{}",
        report.summary()
    );
    assert!(report.explained_fraction() <= 0.01, "{}", report.summary());
    // The explanation is specific: with two steps more at every hit, it covers only a few
    // percent of them (measured: 3% of the hits at 200 x 150).
    let view = View {
        width: 200,
        height: 150,
        ..view
    };
    let mut edited = march::render::<f32>(&p, &view).expect("renders");
    let mut hits = 0;
    for px in edited
        .pixels
        .iter_mut()
        .filter(|px| px.ray.outcome == Outcome::Hit)
    {
        px.ray.steps += 2;
        px.evaluations += 2;
        hits += 1;
    }
    let report = cross_check(&p, &view, &edited, "cpu f32, edited").expect("checks");
    let ties = (0..view.height)
        .flat_map(|y| (0..view.width).map(move |x| (x, y)))
        .filter(|&(x, y)| report.category(x, y) == sdf_runtime::check::Category::RefinementTie)
        .count();
    assert!(
        ties * 20 <= hits,
        "{ties} of {hits} hits explained as refinement ties"
    );
    assert!(report.unexplained > 0, "{}", report.summary());
}

/// llvmpipe ends every loop of a SIMD vector of invocations once they have iterated 65,535
/// times in all. A ray that steps 0.5 at a time along a plane, 200,001 times before it passes
/// the maximum distance, is cut there: its record and the counted picture say so, and the
/// cross-check puts the disagreement down to the driver and warns. 20,001 steps are not cut.
/// (On an adapter without the limit every ray agrees and nothing is cut.)
#[test]
fn a_pixel_whose_loops_the_driver_cut_says_so_and_the_check_names_it() {
    use sdf_march::{MAX_STEPS, Picture};
    use sdf_runtime::check::Category;
    let Some(gpu) = gpu() else { return };
    let limited = gpu.adapter().contains("llvmpipe");
    let p = program("plane(vec3(0.0, 1.0, 0.0), 0.0)");
    for (max_dist, steps, cut) in [(100_000.0, 200_002, limited), (10_000.0, 20_002, false)] {
        let mut view = View {
            camera: Camera {
                position: glam::Vec3::new(0.0, 0.5, 0.0),
                look_at: glam::Vec3::new(0.0, 0.5, 1.0),
                zoom: 1.0,
            },
            ..View::sized(1, 1)
        };
        view.settings.method = Method::Sphere;
        view.settings.max_steps = MAX_STEPS;
        view.settings.max_dist = max_dist;
        let cpu = march::render::<f32>(&p, &view).expect("renders");
        assert_eq!(cpu.pixel(0, 0).ray.outcome, Outcome::Miss);
        assert_eq!(cpu.pixel(0, 0).ray.steps, steps);
        let frame = gpu.render(&p, &view).expect("renders").render;
        let report = cross_check(&p, &view, &frame, gpu.adapter()).expect("checks");
        let summary = report.summary();
        assert!(report.passed(), "{summary}");
        let warned = summary.contains("warning: the driver ended the loops of 1 ");
        if cut {
            assert_eq!(frame.loops_cut, vec![0], "{max_dist}");
            assert_ne!(frame.pixel(0, 0).ray.steps, steps);
            assert_eq!(report.category(0, 0), Category::LoopLimit, "{summary}");
            assert_eq!(report.loop_limit, 1);
        } else {
            assert!(
                frame.loops_cut.is_empty(),
                "{max_dist}: {:?}",
                frame.loops_cut
            );
            assert_eq!(frame.pixel(0, 0).ray.steps, steps);
            assert_eq!(report.category(0, 0), Category::Agree, "{summary}");
        }
        assert_eq!(warned, cut, "{summary}");
        let mut renderer = gpu.renderer_for(&p, &view).expect("compiles");
        let picture = renderer
            .counted_picture(&view, Picture::Color)
            .expect("draws");
        let costs = picture.costs.expect("counted");
        assert_eq!(costs.loops_cut, cut as u64, "{max_dist}");
    }
}
