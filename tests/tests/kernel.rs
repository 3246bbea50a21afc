//! The raymarch kernel template: every combination of its options, on every scene of the
//! catalogue, is WGSL that naga validates, and prints only what the lighting asks for; a few
//! variants and the point sampler are snapshots (`snapshots/kernel@*.snap`), so that a change
//! in the printed kernel shows in review.

use sdf_codegen::kernel::{KernelOptions, Stage, emit_kernel, emit_sampler};
use sdf_march::{Lighting, Method, NormalMethod, Shading, Shadows};
use sdf_tests::catalogue;

fn all_options() -> Vec<KernelOptions> {
    let mut out = Vec::new();
    for shading in [Shading::Basic, Shading::Shaded] {
        for normals in [
            NormalMethod::Central,
            NormalMethod::Tetrahedron,
            NormalMethod::Gradient,
        ] {
            for shadows in [Shadows::Off, Shadows::Hard, Shadows::Soft] {
                for occlusion in [false, true] {
                    let stages = [
                        (Stage::Compute, true),
                        (Stage::Trace, true),
                        (Stage::Fragment, false),
                        (Stage::Picture, true),
                        (Stage::Picture, false),
                    ];
                    for ((stage, counts), method) in
                        stages.into_iter().flat_map(|s| Method::ALL.map(|m| (s, m)))
                    {
                        out.push(KernelOptions {
                            method,
                            lighting: Lighting {
                                shading,
                                normals,
                                shadows,
                                occlusion,
                            },
                            stage,
                            counts,
                        });
                    }
                }
            }
        }
    }
    out
}

#[test]
fn every_option_combination_validates() {
    let sphere = catalogue::all()
        .into_iter()
        .find(|c| c.name == "sphere")
        .expect("the catalogue has a sphere")
        .program();
    for options in all_options() {
        emit_kernel(&sphere, &options).unwrap_or_else(|e| panic!("{options:?}: {e}"));
    }
}

#[test]
fn every_scene_of_the_catalogue_gives_a_valid_kernel() {
    let options = KernelOptions {
        lighting: Lighting {
            normals: NormalMethod::Gradient,
            shadows: Shadows::Soft,
            occlusion: true,
            ..Lighting::default()
        },
        method: Method::Relaxed,
        stage: Stage::Compute,
        counts: true,
    };
    for case in catalogue::all() {
        let program = case.program();
        emit_kernel(&program, &options).unwrap_or_else(|e| panic!("{}: {e}", case.name));
        emit_sampler(&program).unwrap_or_else(|e| panic!("{} (sampler): {e}", case.name));
    }
}

fn case(name: &str) -> sdf_dsl::Program {
    catalogue::all()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("the catalogue has {name}"))
        .program()
}

#[test]
fn snapshots_of_kernel_variants() {
    let shaded = |normals, shadows, occlusion| Lighting {
        shading: Shading::Shaded,
        normals,
        shadows,
        occlusion,
    };
    let basic = Lighting {
        shading: Shading::Basic,
        ..Lighting::default()
    };
    let variants = [
        ("compute_default", "sphere", KernelOptions::default()),
        (
            "compute_basic_sphere",
            "sphere",
            KernelOptions {
                lighting: basic,
                method: Method::Sphere,
                stage: Stage::Compute,
                counts: true,
            },
        ),
        (
            "trace_relaxed_tetrahedron_hard",
            "sphere",
            KernelOptions {
                lighting: shaded(NormalMethod::Tetrahedron, Shadows::Hard, false),
                method: Method::Relaxed,
                stage: Stage::Trace,
                counts: true,
            },
        ),
        (
            "fragment_gradient_soft_occlusion",
            "param",
            KernelOptions {
                lighting: shaded(NormalMethod::Gradient, Shadows::Soft, true),
                method: Method::Adaptive,
                stage: Stage::Fragment,
                counts: false,
            },
        ),
        (
            "picture_uncounted",
            "sphere",
            KernelOptions {
                stage: Stage::Picture,
                counts: false,
                ..KernelOptions::default()
            },
        ),
    ];
    for (variant, scene, options) in variants {
        let source = emit_kernel(&case(scene), &options)
            .unwrap_or_else(|e| panic!("{variant}: {e}"))
            .source;
        insta::with_settings!({ snapshot_suffix => variant, prepend_module_to_snapshot => false, description => format!("{scene}: {options:?}") }, {
            insta::assert_snapshot!("kernel", source);
        });
    }
    let sampler = emit_sampler(&case("param")).expect("emits").source;
    insta::with_settings!({ snapshot_suffix => "sampler", prepend_module_to_snapshot => false, description => "param" }, {
        insta::assert_snapshot!("kernel", sampler);
    });
}

#[test]
fn the_kernel_holds_only_what_the_lighting_needs() {
    let program = sdf_dsl::lower(&sdf_dsl::prelude::sphere(1.0)).expect("lowers");
    let basic = emit_kernel(
        &program,
        &KernelOptions {
            lighting: Lighting {
                shading: Shading::Basic,
                ..Lighting::default()
            },
            method: Method::Sphere,
            stage: Stage::Compute,
            counts: true,
        },
    )
    .expect("emits");
    for absent in ["fn normal", "fn shadow", "fn occlusion", "scene_sdf_grad"] {
        assert!(!basic.source.contains(absent), "basic holds {absent}");
    }
    let shaded = emit_kernel(&program, &KernelOptions::default()).expect("emits");
    assert!(shaded.source.contains("fn normal"));
    assert!(!shaded.source.contains("fn shadow") && !shaded.source.contains("fn occlusion"));
    // Marching settings, camera and light are inputs, never constants of the scene's code.
    for input in [
        "frame.epsilon",
        "frame.max_steps",
        "frame.max_dist",
        "frame.camera",
    ] {
        assert!(shaded.source.contains(input), "{input}");
    }
    // The basic kernel has no normal step, so 0.001 could only be a baked-in epsilon.
    assert!(!basic.source.contains("0.001"), "epsilon is not baked in");
    // The prelude declares the constants the kernel names, and no others.
    assert!(shaded.source.contains("const NORMAL_STEP: f32 = 0.001;"));
    for absent in ["NORMAL_STEP", "SOFT_SHADOW_K", "AO_SAMPLES", "OMEGA:"] {
        assert!(!basic.source.contains(absent), "basic holds {absent}");
    }
}

#[test]
fn a_kernel_counts_only_where_asked_and_colours_without_evaluating_where_it_can() {
    use sdf_dsl::prelude::*;
    // A union of a hundred spheres, pruned, of one colour; and the same with two colours.
    let spheres = |colored: bool| {
        union_all((0..100).map(|i| {
            let s = sphere(0.3).translate(vec3(i as f32, 0.0, 0.0));
            match colored && i % 2 == 0 {
                true => s.color(vec3(1.0, 0.0, 0.0)),
                false => s,
            }
        }))
    };
    let code = |shape: &Shape, counts: bool| {
        let program = sdf_dsl::lower(shape).expect("lowers");
        assert!(!program.groups().is_empty(), "the union is a group");
        let options = KernelOptions {
            stage: Stage::Picture,
            counts,
            ..KernelOptions::default()
        };
        let source = emit_kernel(&program, &options).expect("emits").source;
        // The code, without the comments.
        source
            .lines()
            .map(|l| l.split_once("//").map_or(l, |(code, _)| code))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let one_colour = spheres(false);
    let counted = code(&one_colour, true);
    assert!(counted.contains("evaluations += 1u;"));
    assert!(counted.contains("scene_primitive_evaluations += 1u;"));
    let uncounted = code(&one_colour, false);
    for counter in [
        "evaluations +=",
        "scene_primitive_evaluations",
        "scene_primitive_count",
    ] {
        assert!(!uncounted.contains(counter), "{counter}");
    }
    // One colour: the shading takes it without walking the union; two: from the walk.
    for kernel in [&counted, &uncounted] {
        assert!(kernel.contains("color = scene_color(p) * lit;"));
        let colour = kernel.split("fn scene_color(").nth(1).expect("scene_color");
        let body = &colour[..colour.find("\n}").expect("its end")];
        assert!(!body.contains("scene_sdf"), "{body}");
    }
    let two = code(&spheres(true), false);
    let colour = two.split("fn scene_color(").nth(1).expect("scene_color");
    assert!(colour[..colour.find("\n}").expect("its end")].contains("scene_sdf_color(p)"));
}
