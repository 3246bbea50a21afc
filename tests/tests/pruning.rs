//! Pruning changes no bit: pruned and unpruned renders of the CPU mirror (f32 and f64) are
//! identical in t, steps, outcome, normal, colour and evaluations, over scenes that put every
//! primitive and operation inside the members of unions, smooth-union chains and chains of
//! subtractions, for every method and lighting; and pruning evaluates far fewer primitives
//! where it should.

use sdf_dsl::eval::{Lane, Near, Wanted};
use sdf_dsl::prelude::*;
use sdf_march::{
    self as march, Float, Lighting, Method, NormalMethod, Render, Shading, Shadows, View,
};
use sdf_tests::{catalogue, scenes};

fn lightings() -> [Lighting; 4] {
    let shaded = Lighting::default();
    [
        shaded,
        Lighting {
            normals: NormalMethod::Tetrahedron,
            shadows: Shadows::Soft,
            occlusion: true,
            ..shaded
        },
        Lighting {
            normals: NormalMethod::Gradient,
            shadows: Shadows::Hard,
            ..shaded
        },
        Lighting {
            shading: Shading::Basic,
            ..shaded
        },
    ]
}

fn view(scene: &Scene, width: u32, height: u32, method: Method, lighting: Lighting) -> View {
    let mut view = View::of_scene(scene, width, height);
    view.settings.method = method;
    view.lighting = lighting;
    view
}

/// Renders `view` of `program` pruned and unpruned and requires every pixel to match bit for
/// bit; returns the pruned render.
fn same_bits<F: Float>(name: &str, program: &Program, view: &View) -> Render<F> {
    let pruned = march::render::<F>(program, view).expect("renders");
    let mut plain = view.clone();
    plain.settings.prune = false;
    let unpruned = march::render::<F>(program, &plain).expect("renders");
    assert!(
        pruned.pruned && !unpruned.pruned,
        "{name}: pruned {}",
        pruned.pruned
    );
    let bits = |v: F::V3| F::array(v).map(|c| c.to_f64().to_bits());
    for (i, (a, b)) in pruned.pixels.iter().zip(&unpruned.pixels).enumerate() {
        let at = (i as u32 % view.width, i as u32 / view.width);
        let what = format!(
            "{name}, {:?}, {:?}, pixel {at:?}",
            view.settings.method, view.lighting
        );
        assert_eq!(a.ray.outcome, b.ray.outcome, "{what}: outcome");
        assert_eq!(a.ray.steps, b.ray.steps, "{what}: steps");
        assert_eq!(
            a.ray.t.to_f64().to_bits(),
            b.ray.t.to_f64().to_bits(),
            "{what}: t"
        );
        assert_eq!(bits(a.normal), bits(b.normal), "{what}: normal");
        assert_eq!(bits(a.color), bits(b.color), "{what}: colour");
        assert_eq!(a.evaluations, b.evaluations, "{what}: evaluations");
    }
    assert_eq!(pruned.prepass_evaluations, unpruned.prepass_evaluations);
    pruned
}

/// Four copies of `shape` (moved, turned, scaled) and the shape itself.
fn copies(shape: &Shape) -> Vec<Shape> {
    vec![
        shape.clone().translate(vec3(-2.5, 0.0, 0.0)),
        shape.clone().rotate_y(0.5).translate(vec3(2.5, 0.0, 0.0)),
        shape.clone().scale(0.5).translate(vec3(0.0, 0.0, 2.5)),
        shape.clone().translate(vec3(0.0, 2.0, 0.5)),
        shape.clone(),
    ]
}

fn far_camera() -> Option<Camera> {
    Some(Camera {
        position: glam::Vec3::new(3.0, 4.0, -9.0),
        look_at: glam::Vec3::ZERO,
        zoom: 1.0,
    })
}

#[test]
fn every_primitive_and_operation_in_groups_renders_the_same_bits() {
    let mut grouped = 0;
    for (i, case) in catalogue::all().enumerate() {
        let scene = sdf_dsl::parse_scene(case.source).expect("parses");
        let members = copies(&scene.shape);
        let slab = box3(vec3(4.0, 0.5, 4.0)).color(vec3(0.3, 0.6, 0.9));
        let drilled = members.iter().fold(slab, |acc, m| acc - m.clone());
        for (kind, shape) in [
            ("union", union_all(members.clone())),
            ("smooth union", smooth_union_all(0.4, members)),
            ("subtraction chain", drilled),
        ] {
            // Every other case under a transform, so that the group's point is computed.
            let shape = match i % 2 {
                0 => shape,
                _ => shape.rotate_y(0.3).translate(vec3(0.2, 0.1, -0.3)),
            };
            let scene = Scene {
                shape,
                camera: far_camera(),
                light: scene.light,
            };
            let program = lower(&scene.shape).expect("lowers");
            if program.groups().is_empty() {
                eprintln!("no group: {} ({kind})", case.name);
                continue;
            }
            grouped += 1;
            let name = format!("{} ({kind})", case.name);
            let lighting = lightings()[i % 4];
            for method in Method::ALL {
                same_bits::<f32>(&name, &program, &view(&scene, 12, 9, method, lighting));
            }
        }
    }
    // Every case forms the three groups, except those whose copies fold into one another.
    let cases = catalogue::all().count();
    assert!(
        grouped >= 3 * cases - 6,
        "{grouped} groups of {cases} cases"
    );
}

/// A grid, a molecule and a generated scene of every operation, each one big group.
fn big_scenes() -> [(&'static str, Scene); 3] {
    [
        ("grid", scenes::grid(150)),
        ("molecule", scenes::molecule(120, 7)),
        (
            "generated",
            sdf_dsl::parse_scene(&scenes::generated(300)).expect("parses"),
        ),
    ]
}

#[test]
fn big_scenes_render_the_same_bits_in_f32_and_f64() {
    for (name, mut scene) in big_scenes() {
        scene.camera = scene.camera.or(Some(Camera {
            position: glam::Vec3::new(7.0, 9.0, -12.0),
            look_at: glam::Vec3::new(7.0, 4.0, 3.0),
            zoom: 1.0,
        }));
        let program = lower(&scene.shape).expect("lowers");
        assert_eq!(program.groups().len(), 1, "{name}: one group");
        for method in Method::ALL {
            for lighting in lightings() {
                same_bits::<f32>(name, &program, &view(&scene, 24, 18, method, lighting));
            }
            same_bits::<f64>(
                name,
                &program,
                &view(&scene, 16, 12, method, lighting_of(0)),
            );
        }
    }
}

fn lighting_of(i: usize) -> Lighting {
    lightings()[i]
}

/// An unpruned evaluation runs every primitive's formula: the unpruned count is the
/// evaluations times the primitives.
#[test]
fn unpruned_renders_count_every_primitive_at_every_evaluation() {
    let scene = scenes::grid(40);
    let program = lower(&scene.shape).expect("lowers");
    assert_eq!(program.primitives(), 41);
    let mut view = view(&scene, 16, 12, Method::default(), Lighting::default());
    view.settings.prune = false;
    let render = march::render::<f32>(&program, &view).expect("renders");
    assert_eq!(
        render.primitive_evaluations,
        Some(render.evaluations() * 41)
    );
}

/// At least 30 times fewer primitive evaluations than unpruned on the 10,000-primitive grid
/// at 64 x 48 (it measured 292x), and 8 times on a molecule of 1,000 atoms blended by a chain
/// of smooth unions (it measured 8.7x with the shell walk's restarts, its descent's bounds
/// reused and its runs split by area; 6.9x before those two, 4.1x without restarts). The
/// goal of 10x is for `sdf render` at 1920 x 1080, where it reads more (docs/BENCHMARKS.md).
/// The grid's normals by the gradient prune
/// as well.
#[test]
fn pruning_evaluates_thirty_times_fewer_primitives_on_a_big_grid() {
    let gradient = Lighting {
        normals: NormalMethod::Gradient,
        ..Lighting::default()
    };
    for (name, scene, factor, lightings) in [
        (
            "grid",
            scenes::grid(10_000),
            30.0,
            &[Lighting::default(), gradient][..],
        ),
        (
            "molecule",
            scenes::molecule(1_000, 3),
            8.0,
            &[Lighting::default()][..],
        ),
    ] {
        let program = lower(&scene.shape).expect("lowers");
        for &lighting in lightings {
            let view = view(&scene, 64, 48, Method::default(), lighting);
            let render = march::render::<f32>(&program, &view).expect("renders");
            let unpruned = render.evaluations() * program.primitives();
            let counted = render.primitive_evaluations.expect("the CPU counts");
            let ratio = unpruned as f64 / counted as f64;
            let name = format!("{name}, {:?} normals", lighting.normals);
            eprintln!(
                "{name}: {:.1} primitive evaluations a pixel pruned, {:.0} unpruned: {ratio:.1}x",
                counted as f64 / render.pixels.len() as f64,
                unpruned as f64 / render.pixels.len() as f64
            );
            assert!(ratio >= factor, "{name}: only {ratio:.1}x fewer");
        }
    }
}

/// A chain of subtractions (a slab drilled with holes, `slab - h1 - h2 ...`)
/// is lowered as the subtraction of one union, which prunes: its distance and colour are the
/// chain's bit for bit (folded here from each operand's own Program), pruned and unpruned
/// renders are the same, and far fewer primitives are evaluated.
#[test]
fn a_chain_of_subtractions_prunes_and_is_the_chain_bit_for_bit() {
    use sdf_dsl::eval::{Tape, Wanted};
    let n = 64;
    let scene = scenes::perforated(n);
    let program = lower(&scene.shape).expect("lowers");
    assert_eq!(program.groups().len(), 1, "the holes are one group");
    // The holes and the slab, negated (a member without a bound).
    assert_eq!(program.groups()[0].members.len(), n + 1);

    // The chain's operands, each lowered on its own.
    let mut holes = Vec::new();
    let mut link = &scene.shape;
    while let ShapeOp::Subtract = link.op() {
        holes.push(&link.children()[1]);
        link = &link.children()[0];
    }
    holes.reverse();
    assert_eq!(holes.len(), n);
    let tape = |shape: &Shape| Tape::new(&lower(shape).expect("lowers"), Wanted::DistanceAndColor);
    let (slab, holes): (Tape, Vec<Tape>) = (tape(link), holes.into_iter().map(tape).collect());
    let whole = Tape::new(&program, Wanted::DistanceAndColor);
    let unpruned = Tape::unpruned(&program, Wanted::DistanceAndColor);
    let mut rng = sdf_tests::rng::Rng::new(5);
    let reach = glam::DVec3::new(5.5, 1.0, 5.5);
    for _ in 0..2_000 {
        let p = rng.in_box(-reach, reach).as_vec3();
        let (mut d, mut c) = slab.evaluator::<f32>().distance_color(p);
        for hole in &holes {
            let (h, hc) = hole.evaluator::<f32>().distance_color(p);
            if d < -h {
                c = hc;
            }
            d = d.max(-h);
        }
        let bits = |(d, c): (f32, glam::Vec3)| (d.to_bits(), c.to_array().map(f32::to_bits));
        for (name, tape) in [("pruned", &whole), ("unpruned", &unpruned)] {
            let got = tape.evaluator::<f32>().distance_color(p);
            assert_eq!(
                bits(got),
                bits((d, c)),
                "{name} at {p}: {got:?} against {d} {c}"
            );
        }
    }

    for method in [Method::Sphere, Method::default()] {
        same_bits::<f32>(
            "perforated",
            &program,
            &view(&scene, 24, 18, method, lighting_of(0)),
        );
    }
    let render = march::render::<f32>(
        &program,
        &view(&scene, 48, 36, Method::default(), lighting_of(0)),
    )
    .expect("renders");
    let unpruned = render.evaluations() * program.primitives();
    let counted = render.primitive_evaluations.expect("the CPU counts");
    let ratio = unpruned as f64 / counted as f64;
    // It measured 7.5x here, and 68.5x with 1,024 holes.
    eprintln!("perforated slab of {n} holes: {ratio:.1}x fewer primitive evaluations");
    assert!(ratio >= 6.0, "only {ratio:.1}x fewer");
}

/// A union of white members moved by (1, 1, 1): its colour folds to the white constant, which
/// the translation made before the group's point; the group must still run after its point.
#[test]
fn a_group_whose_colour_folds_to_an_earlier_value_runs_after_its_point() {
    let members = (0..6).map(|i| sphere(0.4).translate(vec3(i as f32 - 2.5, 0.0, 0.0)));
    let shape = union_all(members).translate(vec3(1.0, 1.0, 1.0));
    let scene = Scene {
        shape,
        camera: far_camera(),
        light: None,
    };
    let program = lower(&scene.shape).expect("lowers");
    let group = &program.groups()[0];
    assert!(
        group.color.is_some_and(|c| c < group.point),
        "the case in question"
    );
    for method in Method::ALL {
        let view = view(&scene, 24, 18, method, Lighting::default());
        same_bits::<f32>("moved white union", &program, &view);
    }
}

/// The GPU runs the same pruning: its renders of big scenes (a 1,000-primitive grid, a
/// 150-atom molecule, a slab drilled by a chain of 100 subtractions) and of every eighth case
/// inside a group, normals by the pruned gradient among them, cross-check against the f64
/// mirror with nothing unexplained, and say they were pruned. (The kernels prune every
/// group here, though lavapipe's own choice would prune none this small:
/// `Gpu::kernel_program`.)
#[test]
fn pruned_kernels_cross_check_with_nothing_unexplained() {
    let Some(gpu) = sdf_tests::conformance::gpu() else {
        return;
    };
    // Every method on the big scenes, and the default with normals by the gradient
    // (lighting 2); one method and lighting each on every eighth case (each kernel is a
    // pipeline for lavapipe to compile).
    let big: Vec<(Method, usize)> = Method::ALL
        .into_iter()
        .map(|m| (m, 0))
        .chain([(Method::default(), 2)])
        .collect();
    let mut scenes = vec![
        ("grid".to_string(), scenes::grid(1_000), big.clone()),
        ("molecule".to_string(), scenes::molecule(150, 11), big),
        (
            "perforated".to_string(),
            scenes::perforated(100),
            vec![(Method::default(), 0), (Method::default(), 2)],
        ),
    ];
    for (i, case) in catalogue::all().enumerate().filter(|(i, _)| i % 8 == 0) {
        let scene = sdf_dsl::parse_scene(case.source).expect("parses");
        let members = copies(&scene.shape);
        let shape = match i % 2 {
            0 => union_all(members),
            _ => smooth_union_all(0.4, members).rotate_y(0.3),
        };
        let scene = Scene {
            shape,
            camera: far_camera(),
            light: scene.light,
        };
        let method = Method::ALL[i / 8 % Method::ALL.len()];
        scenes.push((case.name.to_string(), scene, vec![(method, i / 8 % 2 * 2)]));
    }
    let mut failures = Vec::new();
    for (name, scene, cases) in &scenes {
        let program = lower(&scene.shape).expect("lowers");
        assert!(!program.groups().is_empty(), "{name}: a group");
        for &(method, lighting) in cases {
            let view = view(scene, 32, 24, method, lighting_of(lighting));
            let frame = gpu
                .renderer(&program, &view.lighting, method)
                .and_then(|mut r| r.render(&view))
                .expect("renders");
            assert!(frame.render.pruned, "{name}: pruned on the GPU");
            let report =
                sdf_runtime::check::cross_check(&program, &view, &frame.render, gpu.adapter())
                    .expect("checks");
            if !report.passed() {
                let normals = view.lighting.normals;
                let what = format!("{name} ({}, {normals:?} normals)", method.name());
                failures.push(format!("{what}: {}", report.summary()));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The GPU counts what its kernel runs: its primitive evaluations are the CPU mirror's,
/// unpruned to the unit, pruned within a ten-thousandth (its bound tests run in f32 where the
/// mirror's run in f64, so a bound within rounding of the running value can tip a test: 5 of
/// 148,748 on the 100-primitive grid), normals by the gradient included; its evaluations are
/// the mirror's to the unit; and a counted picture, which reads back no records and sums on
/// the card, sums the records' evaluations and primitive evaluations to the unit, while an
/// uncounted one, drawn without the counters, draws the same picture. (A group's colour and
/// distance come from one call: the count found it called twice.)
#[test]
fn the_gpu_counts_primitive_evaluations_as_the_mirror_does() {
    let Some(gpu) = sdf_tests::conformance::gpu() else {
        return;
    };
    // Normals by the gradient too, pruned (lavapipe's compile of an unpruned gradient of
    // 1,000 primitives takes minutes): the kernel's `sdf_grad` walks each group as its
    // distance does, and so does the mirror's gradient.
    for (name, scene, lightings) in [
        ("grid", scenes::grid(1_000), &[0, 2][..]),
        ("small grid", scenes::grid(100), &[0, 2][..]),
        ("molecule", scenes::molecule(150, 11), &[0, 2][..]),
    ] {
        let program = lower(&scene.shape).expect("lowers");
        let cases = lightings.iter().flat_map(|&l| {
            [true, false]
                .into_iter()
                .filter(move |&prune| prune || l != 2)
                .map(move |prune| (l, prune))
        });
        for (l, prune) in cases {
            let lighting = match l {
                0 => Lighting::default(),
                _ => Lighting {
                    normals: NormalMethod::Gradient,
                    ..Lighting::default()
                },
            };
            let mut view = view(&scene, 32, 24, Method::default(), lighting);
            view.settings.prune = prune;
            let what = format!("{name}, {:?} normals, pruned {prune}", lighting.normals);
            let cpu = march::render::<f32>(&program, &view).expect("renders");
            let kernel = match prune {
                true => program.clone(),
                false => program.without_groups(),
            };
            let mut renderer = gpu
                .renderer(&kernel, &view.lighting, view.settings.method)
                .expect("compiles");
            let records = renderer.render(&view).expect("renders").render;
            let (want, got) = (
                cpu.primitive_evaluations.expect("the CPU counts"),
                records.primitive_evaluations.expect("the GPU counts"),
            );
            // The mirror tests bounds in f64, the kernel in f32: where a bound lies within
            // rounding of the running value the two may decide a test differently, which
            // changes a count but never a result (5 of 148,748 on the 100-primitive grid).
            // Unpruned, nothing is tested, and the counts are equal.
            let slack = if prune { want / 10_000 } else { 0 };
            assert!(
                got.abs_diff(want) <= slack,
                "{what}: primitive evaluations {got} on the GPU, {want} on the CPU"
            );
            assert_eq!(
                records.evaluations(),
                cpu.evaluations(),
                "{what}: evaluations"
            );
            let counted = renderer
                .counted_picture(&view, sdf_march::Picture::Color)
                .expect("draws");
            let costs = counted.costs.expect("counted");
            assert_eq!(
                (costs.evaluations, costs.primitive_evaluations),
                (records.evaluations(), got),
                "{what}: the picture's sums"
            );
            // Frames that are not counted draw with the kernel without counters: the same
            // picture.
            let plain = renderer
                .picture(&view, sdf_march::Picture::Color)
                .expect("draws");
            assert_eq!(plain.rgb, counted.rgb, "{what}: the uncounted picture");
            assert!(plain.costs.is_none(), "{what}");
        }
    }
}

/// The picture's sums are 64-bit: a frame of more than 2^32 primitive evaluations (a
/// 1,000-primitive grid unpruned at 640 x 480) sums on the card to what its records add up
/// to, the carry out of the low word included.
#[test]
fn a_counted_picture_sums_past_two_to_the_thirty_two() {
    let Some(gpu) = sdf_tests::conformance::gpu() else {
        return;
    };
    let scene = scenes::grid(1_000);
    let program = lower(&scene.shape).expect("lowers").without_groups();
    let view = view(&scene, 640, 480, Method::default(), lighting_of(0));
    let mut renderer = gpu
        .renderer(&program, &view.lighting, view.settings.method)
        .expect("compiles");
    let records = renderer.render(&view).expect("renders").render;
    let want = records.primitive_evaluations.expect("counted");
    assert!(want > 1 << 32, "the case in question: {want}");
    let counted = renderer
        .counted_picture(&view, sdf_march::Picture::Color)
        .expect("draws");
    assert_eq!(counted.costs.map(|c| c.primitive_evaluations), Some(want));
}

/// A CPU adapter's kernels prune only unions of thousands of members and smooth unions of
/// hundreds whose walk restarts, where pruning's frame catches up with straight-line code
/// there (`Gpu::kernel_program` has the measurements); `--no-prune` prunes none.
#[test]
fn lavapipe_prunes_only_big_groups() {
    let Some(gpu) = sdf_tests::conformance::gpu() else {
        return;
    };
    if !gpu.adapter().contains("llvmpipe") {
        return;
    }
    let groups = |scene: Scene, prune: bool| {
        let program = lower(&scene.shape).expect("lowers");
        gpu.kernel_program(&program, prune).groups().len()
    };
    assert_eq!(groups(scenes::grid(1_000), true), 0);
    assert_eq!(groups(scenes::grid(5_000), true), 1);
    assert_eq!(groups(scenes::grid(5_000), false), 0);
    assert_eq!(groups(scenes::molecule(300, 3), true), 0);
    assert_eq!(groups(scenes::molecule(600, 3), true), 1);
    assert_eq!(groups(scenes::molecule(600, 3), false), 0);
    // A smooth union that cannot restart (ellipsoids are not exact) walks by the rule alone.
    let ellipsoids =
        (0..600).map(|i| ellipsoid(vec3(0.4, 0.3, 0.3)).translate(vec3(i as f32 * 0.5, 0.0, 0.0)));
    let scene = Scene {
        shape: smooth_union_all(0.3, ellipsoids),
        camera: None,
        light: None,
    };
    assert_eq!(groups(scene, true), 0);
}

/// The kernel carries each form of member once and the members as data: ten times the
/// primitives, about the same kernel.
#[test]
fn the_kernel_does_not_grow_with_the_primitives() {
    use sdf_codegen::kernel::{KernelOptions, emit_kernel};
    let size = |n: usize| {
        let program = lower(&scenes::grid(n).shape).expect("lowers");
        let kernel = emit_kernel(&program, &KernelOptions::default()).expect("emits");
        let table = kernel.scene.table.as_ref().map_or(0, |t| t.data.len());
        (kernel.source.len(), table)
    };
    let (small, small_table) = size(100);
    let (big, big_table) = size(1_000);
    assert!(
        big < small + small / 10,
        "{small} bytes for 100, {big} for 1,000"
    );
    assert!(
        big_table > 8 * small_table,
        "{small_table} against {big_table} numbers"
    );
}

/// The trace stage prunes a group as the CPU mirror does and marches as it does. (On lavapipe
/// its workgroup of one invocation read every table as if empty: the kernel runs eight.)
#[test]
fn a_traced_ray_through_a_group_matches_the_mirror() {
    let Some(gpu) = sdf_tests::conformance::gpu() else {
        return;
    };
    let members = (0..6).map(|i| sphere(0.4).translate(vec3(i as f32 - 2.5, 0.0, 0.0)));
    let scene = Scene {
        shape: union_all(members),
        camera: far_camera(),
        light: None,
    };
    let program = lower(&scene.shape).expect("lowers");
    assert_eq!(program.groups().len(), 1);
    let view = view(&scene, 32, 24, Method::default(), Lighting::default());
    let options = sdf_codegen::kernel::KernelOptions {
        stage: sdf_codegen::kernel::Stage::Trace,
        ..Default::default()
    };
    let kernel = sdf_codegen::kernel::emit_kernel(&program, &options).expect("emits");
    assert!(kernel.scene.table.is_some(), "the trace stage prunes");
    for (x, y) in [(16, 12), (10, 12), (3, 3)] {
        let cpu = march::trace_pixel::<f32>(&program, &view, x, y).expect("traces");
        let ray = sdf_codegen::kernel::TraceRay::Pixel(x, y);
        let gpu_trace = gpu.trace(&program, &view, ray).expect("traces");
        assert_eq!(gpu_trace.ray.outcome, cpu.ray.outcome, "pixel ({x}, {y})");
        assert_eq!(
            gpu_trace.samples.len(),
            cpu.samples.len(),
            "pixel ({x}, {y})"
        );
        for (g, c) in gpu_trace.samples.iter().zip(&cpu.samples) {
            let near = |a: f32, b: f32| (a - b).abs() <= 1e-4 * (1.0 + b.abs());
            assert!(
                near(g.t, c.t) && near(g.d, c.d),
                "pixel ({x}, {y}): {g:?} on the GPU, {c:?} on the CPU"
            );
        }
    }
}

/// Error bounds prune too (`Bounded`, which `check` uses for every reading's error): at
/// points in and around big scenes the pruned bound has the unpruned value bit for bit, is no
/// wider than the unpruned bound, and still covers the f32 evaluation, while evaluating fewer
/// primitives than unpruned and about as few as pruned f32. The f32 value comes from the
/// unpruned tape, so the pruning under test does not produce its own reference.
#[test]
fn pruned_error_bounds_cover_f32_and_are_no_wider_than_unpruned() {
    use sdf_dsl::eval::{Bounded, CpuF32, Wanted, WgslF32};
    for (name, scene) in big_scenes() {
        let program = lower(&scene.shape).expect("lowers");
        let group = &program.groups()[0];
        let aabb = group.nodes[0].bound.aabb().expect("a bounded group");
        let pruned = Tape::distance(&program);
        let unpruned = Tape::unpruned(&program, Wanted::Distance);
        let mut f32_eval = unpruned.evaluator::<f32>();
        let mut f32_pruned = pruned.evaluator::<f32>();
        let mut bounded = pruned.evaluator::<Bounded<CpuF32>>();
        let mut full = unpruned.evaluator::<Bounded<CpuF32>>();
        let mut gpu_bounded = pruned.evaluator::<Bounded<WgslF32>>();
        let mut gpu_full = unpruned.evaluator::<Bounded<WgslF32>>();
        let mut rng = sdf_tests::rng::Rng::new(5);
        let (mut near, mut narrower) = (0, 0);
        let pad = glam::DVec3::splat(1.0);
        for _ in 0..3_000 {
            let p = rng.in_box(aabb.min - pad, aabb.max + pad).as_vec3();
            let (v, e) = bounded.bounded(p);
            let (full_v, full_e) = full.bounded(p);
            assert_eq!(v.to_bits(), full_v.to_bits(), "{name} at {p}: the value");
            assert!(
                e <= full_e,
                "{name} at {p}: pruned bound {e:e} > {full_e:e}"
            );
            let d = f32_eval.distance(p) as f64;
            f32_pruned.distance(p);
            assert!(
                (d - v).abs() <= e,
                "{name} at {p}: f32 {d} is {:e} from {v}, bound {e:e}",
                (d - v).abs()
            );
            let (gv, ge) = gpu_bounded.bounded(p);
            let (_, gpu_full_e) = gpu_full.bounded(p);
            assert_eq!(
                gv.to_bits(),
                v.to_bits(),
                "{name} at {p}: the WGSL profile's value"
            );
            assert!(
                ge <= gpu_full_e,
                "{name} at {p}: WGSL bound {ge:e} > {gpu_full_e:e}"
            );
            near += usize::from(v.abs() < 0.5);
            narrower += usize::from(e < full_e);
        }
        assert!(near > 100, "{name}: {near} points near a surface");
        assert!(narrower > 0, "{name}: no bound got narrower");
        let (counted, all) = (bounded.primitive_evaluations, full.primitive_evaluations);
        let f32_counted = f32_pruned.primitive_evaluations;
        eprintln!(
            "{name}: primitives evaluated: bounds {counted}, f32 {f32_counted}, unpruned {all}"
        );
        assert!(
            counted < all && counted as f64 <= 1.05 * f32_counted as f64,
            "{name}: pruned bounds evaluated {counted} primitives, pruned f32 {f32_counted}, \
             unpruned {all}"
        );
    }
}

/// The premise of pruning on the GPU: a member's bound stays below what any f32 evaluation
/// WGSL allows can read (`Bounded<WgslF32>`: the value less its worst-case error). The
/// members are every primitive and operation, copied near the origin and 60 units out, so
/// that `sin` and `cos` (twist, bend, rotations by parameters, displacement) meet the point
/// magnitudes where their 2^-11 of allowed error outgrows the rounding margin alone.
#[test]
fn member_bounds_hold_under_the_error_wgsl_allows() {
    use sdf_dsl::eval::{Bounded, WgslF32};
    let mut rng = sdf_tests::rng::Rng::new(11);
    let (mut tested, mut trig_tested) = (0, 0);
    for case in catalogue::all() {
        let scene = sdf_dsl::parse_scene(case.source).expect("parses");
        let far = scene.shape.clone().translate(vec3(60.0, 5.0, -40.0));
        let mut members = copies(&scene.shape);
        members.extend(copies(&far));
        let program = lower(&union_all(members)).expect("lowers");
        let Some(group) = program.groups().first() else {
            continue;
        };
        for member in &group.members {
            let Some(aabb) = member.bound.aabb() else {
                continue;
            };
            let tape = sdf_dsl::eval::Tape::distance(&member.program);
            let mut wgsl = tape.evaluator::<Bounded<WgslF32>>();
            let centre = (aabb.min + aabb.max) * 0.5;
            for _ in 0..40 {
                let reach = rng.range(1.0, 80.0);
                let q = (centre + rng.direction() * reach).as_vec3();
                let lower = member.bound.lower(q.as_dvec3());
                let (v, e) = wgsl.bounded(q);
                if !e.is_finite() {
                    continue;
                }
                assert!(
                    lower <= v - e,
                    "{}: at {q} the bound {lower} is above the lowest WGSL reading {} ({v} less \
                     {e:e})",
                    case.name,
                    v - e
                );
                tested += 1;
                if member.bound.margin() > sdf_dsl::program::group::MARGIN {
                    trig_tested += 1;
                }
            }
        }
    }
    assert!(tested > 5_000, "{tested} readings tested");
    assert!(
        trig_tested > 500,
        "{trig_tested} readings of members with sin or cos"
    );
}

/// An f32 chain of smooth unions lies within half of `Bound::chain_drift` of the f64 fold of
/// its members' own f32 values (the other half is for a shell walk's own f32 bound), on two
/// 1,000-atom molecules and a chain of 1,000 near-coincident spheres, where every link
/// blends, at points near them and up to 40 units out.
#[test]
fn an_f32_chain_of_smooth_unions_drifts_less_than_its_allowance() {
    use sdf_dsl::eval::Wanted;
    use sdf_dsl::program::group::Combine;
    let coincident = smooth_union_all(
        0.3,
        (0..1_000).map(|i| sphere(0.4).translate(vec3(0.0, 0.0, i as f32 * 1e-3))),
    );
    let shapes = [
        ("molecule 3", scenes::molecule(1_000, 3).shape),
        ("molecule 5", scenes::molecule(1_000, 5).shape),
        ("coincident", coincident),
    ];
    let mut rng = sdf_tests::rng::Rng::new(17);
    for (name, shape) in shapes {
        let program = lower(&shape).expect("lowers");
        let group = &program.groups()[0];
        let Combine::SmoothUnion { k, .. } = group.combine else {
            panic!("{name}: a smooth union");
        };
        let k = k as f64;
        let chain = Tape::unpruned(&program, Wanted::Distance);
        let members: Vec<Tape> = group
            .members
            .iter()
            .map(|m| Tape::unpruned(&m.program, Wanted::Distance))
            .collect();
        let root = group.nodes[0].bound;
        let centre = root.aabb().map(|b| (b.min + b.max) * 0.5).expect("a box");
        let mut worst = 0.0f64;
        for i in 0..60 {
            let q = (centre + rng.direction() * (i as f64 * 40.0 / 60.0)).as_vec3();
            let f32_chain = chain.evaluator::<f32>().distance(q) as f64;
            let fold = members
                .iter()
                .map(|t| t.evaluator::<f32>().distance(q) as f64)
                .reduce(|a, b| {
                    let h = (k - (a - b).abs()).max(0.0) / k;
                    a.min(b) - h * h * k * 0.25
                })
                .expect("members");
            let allowed = root.chain_drift(q.as_dvec3(), group.members.len(), k) / 2.0;
            worst = worst.max((f32_chain - fold).abs() / allowed);
        }
        eprintln!("{name}: the drift reaches {worst:.4} of its allowance");
        assert!(
            worst <= 1.0,
            "{name}: the drift is {worst} of its allowance"
        );
    }
}

/// A normal's samples evaluated from the near sets collected at its point read the walks'
/// distances bit for bit, in f32 and f64, at points near the surfaces and away from them, and
/// beyond `NEAR_RADIUS` (where the union walks again); and on a grid of 1,000 they cost a
/// small part of six walks (the set's members each, no tests).
#[test]
fn near_sets_give_the_walks_distances_at_a_normals_samples() {
    fn check<T: Lane>(tape: &Tape, points: &[[f64; 3]]) -> (u64, u64) {
        let (mut walk, mut near) = (tape.evaluator::<T>(), tape.evaluator::<T>());
        assert!(near.keeps_near_sets() && walk.keeps_near_sets());
        let lanes = |p: [f64; 3]| p.map(|c| T::from_f32(c as f32));
        // The normal's step.
        let h = sdf_dsl::program::group::NEAR_RADIUS / 2.0;
        let (mut walked, mut from_sets) = (0, 0);
        for &p in points {
            near.set_near(Near::Collect);
            near.eval_distance(lanes(p));
            near.set_near(Near::Use);
            // The six samples of central differences, the tetrahedron's four, and a point
            // beyond the radius.
            let mut samples: Vec<[f64; 3]> = (0..6)
                .map(|i| {
                    let mut s = p;
                    s[i / 2] += if i % 2 == 0 { h } else { -h };
                    s
                })
                .collect();
            for k in [
                [1.0, -1.0, -1.0],
                [-1.0, -1.0, 1.0],
                [-1.0, 1.0, -1.0],
                [1.0, 1.0, 1.0],
            ] {
                samples.push([0, 1, 2].map(|i| p[i] + k[i] * h));
            }
            samples.push([p[0] + 3.0 * h, p[1], p[2]]);
            for s in samples {
                let (before_walk, before_set) =
                    (walk.primitive_evaluations, near.primitive_evaluations);
                let (want, got) = (walk.eval_distance(lanes(s)), near.eval_distance(lanes(s)));
                assert_eq!(
                    got.value().to_bits(),
                    want.value().to_bits(),
                    "{s:?}: {} from the set, {} walked",
                    got.value(),
                    want.value()
                );
                walked += walk.primitive_evaluations - before_walk;
                from_sets += near.primitive_evaluations - before_set;
            }
            near.set_near(Near::Off);
        }
        (walked, from_sets)
    }
    let scene = scenes::grid(1_000);
    let program = lower(&scene.shape).expect("lowers");
    let tape = Tape::new(&program, Wanted::Distance);
    // Points over the grid's box, and each moved to the surface nearest it along the
    // field's gradient (where a normal is taken).
    let mut field = tape.evaluator::<f64>();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let bounds = program.groups()[0].nodes[0].bound.aabb().expect("a box");
    let mut points = Vec::new();
    for _ in 0..300 {
        let p = [0, 1, 2].map(|i| bounds.min[i] + (bounds.max[i] - bounds.min[i]) * uniform());
        let d = field.distance(glam::DVec3::from(p));
        let e = 1e-4;
        let grad = [0, 1, 2].map(|i| {
            let (mut a, mut b) = (p, p);
            a[i] += e;
            b[i] -= e;
            (field.distance(glam::DVec3::from(a)) - field.distance(glam::DVec3::from(b)))
                / (2.0 * e)
        });
        let length = grad.iter().map(|g| g * g).sum::<f64>().sqrt().max(1e-12);
        points.push(p);
        points.push([0, 1, 2].map(|i| p[i] - d * grad[i] / length));
    }
    let (walked, from_sets) = check::<f32>(&tape, &points);
    check::<f64>(&tape, &points);
    eprintln!("the samples: {walked} primitive evaluations walked, {from_sets} from near sets");
    assert!(
        from_sets * 3 < walked,
        "{from_sets} from near sets against {walked} walked"
    );
    // Where the nearest member changes between samples: a row of spheres, each point a
    // hair from the plane halfway between two of them.
    let row = union_all((0..64).map(|i| sphere(0.5).translate(vec3(i as f32 * 1.002, 0.0, 0.0))));
    let row = Tape::new(&lower(&row).expect("lowers"), Wanted::Distance);
    let ties: Vec<[f64; 3]> = (0..400)
        .map(|i| {
            let x = ((i % 63) as f64 + 0.5) * 1.002 + (uniform() - 0.5) * 2e-3;
            [x, (uniform() - 0.5) * 0.2, (uniform() - 0.5) * 0.2]
        })
        .collect();
    check::<f32>(&row, &ties);
    check::<f64>(&row, &ties);
}
