//! The frame path on a real adapter (lavapipe here and in CI): the picture stage against the
//! records of the same kernel source and against the CPU mirror, every picture kind, a
//! sequence of frames in flight, bands of records, and back-to-back timing.

use sdf_dsl::prelude::*;
use sdf_march::{self as march, Method, Picture, Render, View};
use sdf_runtime::gpu::{Gpu, Output};
use sdf_tests::conformance::gpu;

fn scene(source: &str) -> (Scene, Program) {
    let scene = sdf_dsl::parse_scene(source).expect("parses");
    let program = lower(&scene.shape).expect("lowers");
    (scene, program)
}

/// The channels of `a` and `b` (RGB) more than `levels` apart.
fn differing(a: &[u8], b: &[u8], levels: u8) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.abs_diff(**y) > levels)
        .count()
}

fn records(gpu: &Gpu, program: &Program, view: &View) -> Render {
    gpu.render(program, view).expect("renders").render
}

#[test]
fn every_picture_is_what_the_records_of_the_same_frame_show() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/csg.sdf"));
    // A size that is no multiple of the workgroup or the pre-pass's tile.
    for method in [Method::Sphere, Method::Adaptive] {
        let mut view = View::of_scene(&s, 101, 67);
        view.settings.method = method;
        let full = records(gpu, &program, &view);
        let mut renderer = gpu
            .renderer(&program, &view.lighting, method)
            .expect("compiles");
        for picture in Picture::ALL {
            let drawn = renderer.picture(&view, picture).expect("draws");
            assert_eq!((drawn.width, drawn.height), (101, 67));
            let want = full.rgb8(picture, view.settings.max_steps);
            // The GPU rounds in f32 what the host rounds in f64: one level at most.
            let off = differing(&drawn.rgb, &want, 1);
            assert_eq!(off, 0, "{picture:?} with {}", method.name());
            assert!(drawn.timing.ms > 0.0 && drawn.timing.wall_ms > 0.0);
        }
    }
}

#[test]
fn a_sequence_in_flight_draws_each_frame_as_the_cpu_does() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/blend.sdf"));
    let base = View::of_scene(&s, 96, 72);
    // The camera orbits: every frame differs from the one before.
    let views: Vec<View> = (0..5)
        .map(|i| {
            let a = i as f32 * 0.4;
            let mut v = base.clone();
            let r = (v.camera.position - v.camera.look_at).length();
            v.camera.position = v.camera.look_at + glam::Vec3::new(a.sin(), 0.3, -a.cos()) * r;
            v
        })
        .collect();
    let mut renderer = gpu
        .renderer(&program, &base.lighting, base.settings.method)
        .expect("compiles");
    let mut seen = Vec::new();
    renderer
        .sequence(&views, Picture::Color, |i, frame| seen.push((i, frame)))
        .expect("draws the sequence");
    assert_eq!(
        seen.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
        [0, 1, 2, 3, 4]
    );
    let mut previous: Option<Vec<u8>> = None;
    for ((i, frame), view) in seen.iter().zip(&views) {
        let cpu = march::render::<f32>(&program, view).expect("renders");
        let got = frame.rgb.clone();
        let off = differing(&got, &cpu.rgb8(Picture::Color, 100), 2);
        assert!(
            off * 100 <= got.len(),
            "frame {i}: {off} channels off the CPU's by more than 2 levels"
        );
        // Each frame has its own time, from its slot's queries.
        assert!(
            frame.timing.ms > 0.0 && frame.timing.ms.is_finite(),
            "frame {i}"
        );
        if let Some(p) = &previous {
            assert!(differing(p, &got, 8) > 100, "frame {i} is the frame before");
        }
        previous = Some(got);
    }
}

#[test]
fn records_in_bands_are_the_records_of_one_dispatch() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/twisted.sdf"));
    let view = View::of_scene(&s, 72, 50);
    let whole = records(gpu, &program, &view);
    // 16 rows of 48-byte records a band: four bands, the last of two rows.
    let mut banded = gpu
        .renderer(&program, &view.lighting, view.settings.method)
        .expect("compiles")
        .with_band_bytes(72 * 16 * 48);
    let bands = banded.render(&view).expect("renders").render;
    assert_eq!(bands.pixels, whole.pixels);
    assert_eq!(bands.prepass_evaluations, whole.prepass_evaluations);
    assert!(whole.prepass_evaluations > 0);
    // The picture of a banded renderer is unaffected.
    let drawn = banded.picture(&view, Picture::Steps).expect("draws");
    assert_eq!(
        differing(&drawn.rgb, &whole.rgb8(Picture::Steps, 100), 1),
        0
    );
}

/// A picture larger than one binding is drawn in bands of rows (the depth view's twice, the
/// first time for the frame's depth range): every picture kind is the one band's picture bit
/// for bit, and so are its costs, counted over the bands, and a sequence of such frames.
#[test]
fn pictures_in_bands_are_the_picture_of_one_band() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/twisted.sdf"));
    let view = View::of_scene(&s, 72, 50);
    let renderer = || {
        gpu.renderer(&program, &view.lighting, view.settings.method)
            .expect("compiles")
    };
    let mut whole = renderer();
    // 16 rows of a picture a band: four bands, the last of two rows.
    let mut banded = renderer().with_picture_band_bytes(72 * 16 * 4);
    for picture in Picture::ALL {
        let one = whole.counted_picture(&view, picture).expect("draws");
        let bands = banded.counted_picture(&view, picture).expect("draws");
        assert_eq!(bands.rgb, one.rgb, "{picture:?}");
        assert_eq!(bands.costs, one.costs, "{picture:?}");
        assert!(one.costs.is_some_and(|c| c.primitive_evaluations > 0));
    }
    let shaded = whole.picture(&view, Picture::Color).expect("draws").rgb;
    let mut frames = Vec::new();
    banded
        .sequence(&[view.clone(), view.clone()], Picture::Color, |i, p| {
            frames.push((i, p.rgb))
        })
        .expect("draws");
    assert_eq!(frames, vec![(0, shaded.clone()), (1, shaded)]);
}

#[test]
fn the_pre_pass_on_the_gpu_spends_what_the_cpu_mirror_spends() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/chapter-live.sdf"));
    let mut view = View::of_scene(&s, 64, 48);
    let with = records(gpu, &program, &view);
    let cpu = march::render::<f32>(&program, &view).expect("renders");
    // The same cones, to within an evaluation a tile (f32 on two machines).
    let tiles = (8 * 6) as u64;
    assert!(
        with.prepass_evaluations.abs_diff(cpu.prepass_evaluations) <= tiles,
        "{} on the GPU, {} on the CPU",
        with.prepass_evaluations,
        cpu.prepass_evaluations
    );
    view.settings.prepass = false;
    let without = records(gpu, &program, &view);
    assert_eq!(without.prepass_evaluations, 0);
    assert!(with.evaluations_per_pixel() < 0.8 * without.evaluations_per_pixel());
}

#[test]
fn frames_timed_back_to_back_each_have_a_time() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene("sphere(1.0)");
    let view = View::of_scene(&s, 64, 48);
    let mut renderer = gpu
        .renderer(&program, &view.lighting, view.settings.method)
        .expect("compiles");
    // Twice each: the second block reuses the first one's queries.
    for output in [Output::Picture(Picture::Depth), Output::Records].repeat(2) {
        let times = renderer.time(&view, output, 4).expect("times");
        assert_eq!(times.gpu_ms.len(), 4);
        assert!(times.gpu_ms.iter().all(|ms| ms.is_finite() && *ms > 0.0));
        assert!(times.wall_ms > 0.0 && times.median_ms() > 0.0);
    }
    // A view the kernel was not compiled for is refused, not drawn.
    let mut other = view.clone();
    other.settings.method = Method::Sphere;
    assert!(renderer.picture(&other, Picture::Color).is_err());
}

/// A caller's own failing call on the device (outside the renderer's error scopes) is
/// reported by the next call as an error, not a panic, and the renderer goes on.
#[test]
fn an_error_of_the_callers_own_wgpu_call_comes_back_as_an_error() {
    // A device of its own: the error must not reach the other tests' shared one.
    if gpu().is_none() {
        return;
    }
    let gpu = &Gpu::new().expect("the adapter the other tests use");
    let (s, program) = scene(include_str!("../../examples/blend.sdf"));
    let view = View::of_scene(&s, 16, 16);
    let mut renderer = gpu
        .renderer(&program, &view.lighting, view.settings.method)
        .expect("compiles");
    // MAP_READ may go only with COPY_DST: a validation error.
    use sdf_runtime::wgpu;
    let _ = gpu.device().create_buffer(&wgpu::BufferDescriptor {
        label: Some("invalid"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let error = renderer
        .picture(&view, Picture::Color)
        .expect_err("reported");
    assert!(error.to_string().contains("usage"), "{error}");
    assert!(gpu.alive().is_ok(), "reported once");
    renderer
        .picture(&view, Picture::Color)
        .expect("draws again");
}

/// A window whose panel alone changed shows the picture on the GPU again without drawing it:
/// the renderer knows which view its picture buffer holds, and `draw_again` hands that
/// buffer over as the last frame left it (the same bytes as a fresh picture of the view), and
/// refuses a view it does not hold.
#[test]
fn a_picture_is_shown_again_only_for_the_view_it_holds() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/csg.sdf"));
    let view = View::of_scene(&s, 40, 30);
    let mut moved = view.clone();
    moved.camera.position.x += 0.5;
    let mut renderer = gpu
        .renderer(&program, &view.lighting, view.settings.method)
        .expect("compiles");
    assert!(!renderer.holds(&view, Picture::Color));
    let drawn = renderer
        .draw(&view, Picture::Color, |_, _| Vec::new())
        .expect("draws");
    gpu.wait_for(drawn.submission).expect("finishes");
    assert!(renderer.holds(&view, Picture::Color));
    assert!(!renderer.holds(&moved, Picture::Color));
    assert!(!renderer.holds(&view, Picture::Depth));
    let size = 40 * 30 * 4;
    use sdf_runtime::wgpu;
    let readback = gpu.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let again = renderer
        .draw_again(&view, |encoder, buffer| {
            encoder.copy_buffer_to_buffer(buffer, 0, &readback, 0, size);
            Vec::new()
        })
        .expect("shows it again");
    gpu.wait_for(again.submission.clone()).expect("finishes");
    readback
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("maps"));
    // (Waiting again polls the device, which finishes the mapping.)
    gpu.wait_for(again.submission).expect("maps");
    let rgba = readback
        .slice(..)
        .get_mapped_range()
        .expect("mapped")
        .to_vec();
    let rgb: Vec<u8> = rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let fresh = renderer.picture(&view, Picture::Color).expect("draws");
    assert_eq!(rgb, fresh.rgb);
    assert!(renderer.draw_again(&moved, |_, _| Vec::new()).is_err());
}

#[test]
fn a_kernel_compiled_before_keeps_its_pipeline() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene(include_str!("../../examples/blend.sdf"));
    let view = View::of_scene(&s, 48, 36);
    let made = |program: &Program, method: Method| {
        let mut renderer = gpu
            .renderer(program, &view.lighting, method)
            .expect("compiles");
        let mut view = view.clone();
        view.settings.method = method;
        let picture = renderer.picture(&view, Picture::Color).expect("draws");
        (picture.rgb, renderer.pipelines_created())
    };
    // A scene and method that no other test of this binary draws (they share one device),
    // so that the first renderer compiles anew.
    let (first, made_first) = made(&program, Method::Relaxed);
    assert_eq!(made_first, 1);
    // The same scene and method again: the device has the pipeline, and it draws the same.
    let (again, made_again) = made(&program, Method::Relaxed);
    assert_eq!(made_again, 0);
    assert_eq!(first, again);
    // Another default of the parameter changes only the kernel's comments (the value is the
    // uniform's): the pipeline is kept, and the picture is the new scene's.
    let source = include_str!("../../examples/blend.sdf");
    let wider = source.replace("param(0.8)", "param(0.9)");
    assert_ne!(wider, source);
    let (_, wider) = scene(&wider);
    let (bigger, made_bigger) = made(&wider, Method::Relaxed);
    assert_eq!(made_bigger, 0);
    assert!(
        differing(&first, &bigger, 8) > 20,
        "the larger sphere shows"
    );
    // Another kernel text (another scene) makes a pipeline of its own.
    let (_, other) = scene(include_str!("../../examples/csg.sdf"));
    assert_eq!(made(&other, Method::Relaxed).1, 1);
}

/// The cone pre-pass is an entry point of its own; a kernel from WGSL that lacks it cannot
/// draw a view that asks for the pre-pass, and says so rather than marching from the camera.
#[test]
fn a_view_with_the_pre_pass_needs_the_kernels_prepass_entry_point() {
    let Some(gpu) = gpu() else { return };
    let (s, program) = scene("sphere(1.0)");
    let view = View::of_scene(&s, 24, 16);
    assert!(view.settings.prepass && view.settings.method.refines());
    let options = sdf_codegen::kernel::KernelOptions {
        lighting: view.lighting,
        method: view.settings.method,
        stage: sdf_codegen::kernel::Stage::Compute,
        counts: true,
    };
    let wgsl = sdf_codegen::kernel::emit_kernel(&program, &options)
        .expect("emits")
        .source;
    let mut with = gpu
        .renderer_from_wgsl(&wgsl, None)
        .expect("compiles")
        .compiled_for(&program, &view.lighting, view.settings.method);
    let steps = view.settings.max_steps;
    let color = |r: &Render| r.rgb8(Picture::Color, steps);
    let drawn = with.render(&view).expect("renders").render;
    assert_eq!(color(&drawn), color(&records(gpu, &program, &view)));
    let without = wgsl.replace("fn prepass(", "fn no_prepass(");
    let error = gpu
        .renderer_from_wgsl(&without, None)
        .expect("compiles")
        .compiled_for(&program, &view.lighting, view.settings.method)
        .render(&view)
        .expect_err("no pre-pass to run");
    assert!(
        error.to_string().contains("`prepass` entry point"),
        "{error}"
    );
}
