//! The WGSL backend: snapshots of every primitive and operation, naga validation of every
//! module (including random and 100,000-deep scenes), names, prefixes and uniforms.

use sdf_codegen::{CodegenError, WgslOptions, emit_scene, validate_wgsl};
use sdf_dsl::eval::{Bounded, CpuF32, Tape};
use sdf_dsl::prelude::*;
use sdf_tests::catalogue;

/// Every function, the gradient included.
fn wgsl(program: &Program) -> sdf_codegen::SceneWgsl {
    let options = WgslOptions {
        gradient: true,
        ..WgslOptions::default()
    };
    emit_scene(program, &options).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn snapshots_of_every_primitive_and_operation() {
    for case in catalogue::all() {
        let source = wgsl(&case.program()).source;
        insta::with_settings!({ snapshot_suffix => case.name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("scene", source);
        });
    }
}

#[test]
fn the_generated_module_is_what_naga_accepts_and_nests_shallowly() {
    for case in catalogue::all() {
        let source = wgsl(&case.program()).source;
        validate_wgsl(&source).expect("validates");
        // Straight-line code: no line nests parentheses deeply.
        let deepest = source
            .lines()
            .map(|l| {
                let mut depth: i32 = 0;
                let mut max = 0;
                for c in l.chars() {
                    depth += (c == '(') as i32 - (c == ')') as i32;
                    max = max.max(depth);
                }
                max
            })
            .max()
            .unwrap_or(0);
        // Single-use values are written in place at most 4 levels deep (a parenthesis and a
        // call each): far below naga's limit of 200.
        assert!(deepest <= 10, "{}: nesting {deepest}", case.name);
    }
}

fn turned_boxes(n: usize) -> Shape {
    union((1..=n).map(|i| {
        box3(vec3(0.2, 0.3, 0.1 + i as f32 * 0.01))
            .rotate_y(i as f32)
            .translate(vec3(i as f32, 0.0, 0.0))
    }))
}

#[test]
fn repeated_shapes_become_one_helper_called_per_instance() {
    // Three members are no group: the shapes are outlined.
    let out = wgsl(&lower(&turned_boxes(3)).expect("lowers"));
    assert_eq!(out.source.matches("fn sdf_h0(").count(), 1);
    assert!(!out.source.contains("fn sdf_h1("), "{}", out.source);
    assert_eq!(
        out.source.matches("sdf_h0(p, ").count(),
        3,
        "{}",
        out.source
    );
}

#[test]
fn the_members_of_a_group_share_one_form_and_live_in_the_table() {
    let program = lower(&turned_boxes(10)).expect("lowers");
    assert_eq!(program.groups().len(), 1);
    let out = wgsl(&program);
    assert_eq!(
        out.source.matches("fn sdf_f0(").count(),
        1,
        "{}",
        out.source
    );
    assert!(!out.source.contains("fn sdf_f1("), "{}", out.source);
    let table = out.table.expect("a table");
    assert!(table.binding.is_none(), "constants by default");
    // Each member's constants are in the table: its offsets, size and turn among them.
    for i in 1..=10 {
        assert!(table.data.contains(&(i as f32)), "member {i}'s offset");
    }
}

#[test]
fn only_used_parameters_become_uniform_fields() {
    let none = emit_scene(
        &lower(&sphere(1.0)).expect("lowers"),
        &WgslOptions::default(),
    )
    .expect("emits");
    assert!(none.sdf_grad.is_none() && !none.source.contains("sdf_grad"));
    assert!(none.uniforms.is_none());
    assert!(!none.source.contains("var<uniform>"));
    assert!(!none.source.contains("struct Params"));

    let r = param("r", 1.0);
    let g = param("g", 0.5);
    let shape = sphere(r.clone()).color(vec3(1.0, g, 0.0)) | box3(vec3(r.clone(), 0.2, 0.2));
    let out = wgsl(&lower(&shape).expect("lowers"));
    let u = out.uniforms.expect("uniform");
    let names: Vec<&str> = u.fields.iter().map(|f| f.wgsl_name.as_str()).collect();
    assert_eq!(names, ["r", "g"]);
    assert_eq!(u.fields[1].offset, 4);
    assert_eq!(u.size, 16);
}

#[test]
fn scene_names_cannot_inject_wgsl() {
    // Names must be identifiers; anything else is a lowering error, never text in the shader.
    let bad = lower(&sphere(param("r; } fn evil() {", 1.0)));
    assert!(bad.is_err());
    // Identifiers that WGSL reserves are renamed, and the module still validates.
    let shape =
        sphere(param("loop", 1.0)) | sphere(param("f32", 1.0)) | sphere(param("p_loop", 1.0));
    let out = wgsl(&lower(&shape).expect("lowers"));
    let names: Vec<String> = out
        .uniforms
        .expect("uniform")
        .fields
        .into_iter()
        .map(|f| f.wgsl_name)
        .collect();
    assert_eq!(names, ["p_loop", "p_f32", "p_loop_2"]);
}

#[test]
fn a_prefix_renames_every_generated_name() {
    let program = lower(&sphere(param("r", 1.0))).expect("lowers");
    let options = WgslOptions {
        prefix: "scene_".into(),
        gradient: true,
        ..WgslOptions::default()
    };
    let out = emit_scene(&program, &options).expect("emits");
    for name in [
        "fn scene_sdf(",
        "fn scene_sdf_color(",
        "fn scene_sdf_grad(",
        "struct scene_Params",
        "scene_params: scene_Params",
        "struct scene_Sample",
    ] {
        assert!(out.source.contains(name), "missing {name}");
    }
    // Two scenes with different prefixes can live in one module.
    let other = emit_scene(
        &lower(&box3(vec3(1.0, 1.0, 1.0))).expect("lowers"),
        &WgslOptions {
            prefix: "b_".into(),
            group: 2,
            ..WgslOptions::default()
        },
    )
    .expect("emits");
    validate_wgsl(&format!("{}\n{}", out.source, other.source)).expect("both fit in one module");
    assert!(matches!(
        emit_scene(
            &program,
            &WgslOptions {
                prefix: "__".into(),
                ..WgslOptions::default()
            }
        ),
        Err(CodegenError::BadPrefix(_))
    ));
    assert!(matches!(
        emit_scene(
            &program,
            &WgslOptions {
                prefix: "a b".into(),
                ..WgslOptions::default()
            }
        ),
        Err(CodegenError::BadPrefix(_))
    ));
}

#[test]
fn naga_failures_are_typed_errors_with_naga_messages() {
    match validate_wgsl("fn f() -> f32 { return 1.0 + ; }") {
        Err(CodegenError::Parse(message)) => assert!(message.contains("expected"), "{message}"),
        other => panic!("expected a parse error, got {other:?}"),
    }
    match validate_wgsl("fn f() -> f32 { return vec3<f32>(1.0); }") {
        Err(CodegenError::Invalid(message)) => assert!(message.contains("f"), "{message}"),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn shapes_100_000_deep_print_valid_wgsl_on_a_small_stack() {
    // 1 MiB: naga and the printer recurse only on expression nesting, which stays shallow.
    std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(|| {
            let mut s = sphere(0.5);
            for i in 1..100_000 {
                s = union([
                    s,
                    sphere(0.5).translate(vec3((i % 977) as f32, (i / 977) as f32, 0.0)),
                ]);
            }
            let out = wgsl(&lower(&s).expect("lowers"));
            assert!(out.source.len() > 100_000);
            let mut t = box3(vec3(1.0, 1.0, 1.0));
            for i in 0..100_000 {
                t = t.translate(vec3(0.001, (i % 3) as f32 * 0.001, 0.0));
            }
            wgsl(&lower(&t).expect("lowers"));
        })
        .expect("spawn")
        .join()
        .expect("no stack overflow");
}

mod random_scenes {
    use super::*;
    use proptest::prelude::*;

    fn num(lo: f32, hi: f32) -> impl Strategy<Value = String> {
        (lo..hi).prop_map(|v| format!("{v:?}"))
    }

    fn vec3s(lo: f32, hi: f32) -> impl Strategy<Value = String> {
        (num(lo, hi), num(lo, hi), num(lo, hi)).prop_map(|(x, y, z)| format!("vec3({x}, {y}, {z})"))
    }

    fn shape() -> impl Strategy<Value = String> {
        let leaf = prop_oneof![
            num(0.2, 1.5).prop_map(|r| format!("sphere({r})")),
            vec3s(0.1, 1.0).prop_map(|h| format!("box3({h})")),
            (num(0.5, 1.0), num(0.1, 0.4)).prop_map(|(a, b)| format!("torus({a}, {b})")),
            (num(0.2, 1.0), num(0.2, 1.0)).prop_map(|(r, h)| format!("cylinder({r}, {h})")),
            (vec3s(-1.0, 1.0), vec3s(-1.0, 1.0), num(0.1, 0.5))
                .prop_map(|(a, b, r)| format!("capsule({a}, {b}, {r})")),
            num(0.3, 1.2).prop_map(|s| format!("octahedron({s})")),
            vec3s(0.2, 1.0).prop_map(|r| format!("ellipsoid({r})")),
            (num(0.3, 1.2), num(0.3, 1.0)).prop_map(|(a, b)| format!("hex_prism(vec2({a}, {b}))")),
            num(0.5, 2.0).prop_map(|h| format!("pyramid({h})")),
        ];
        leaf.prop_recursive(4, 24, 2, |inner| {
            prop_oneof![
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} | {b})")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} & {b})")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} - {b})")),
                (num(0.05, 0.5), inner.clone(), inner.clone())
                    .prop_map(|(k, a, b)| format!("smooth_union({k}, {a}, {b})")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("xor({a}, {b})")),
                (inner.clone(), vec3s(-1.0, 1.0)).prop_map(|(a, v)| format!("{a}.translate({v})")),
                (inner.clone(), num(-3.0, 3.0)).prop_map(|(a, t)| format!("{a}.rotate_y({t})")),
                (inner.clone(), vec3s(-1.0, 1.0), num(-3.0, 3.0))
                    .prop_map(|(a, v, t)| format!("{a}.rotate({v}, {t})")),
                (inner.clone(), num(0.3, 2.0)).prop_map(|(a, s)| format!("{a}.scale({s})")),
                (inner.clone(), vec3s(0.3, 2.0)).prop_map(|(a, v)| format!("{a}.scale3({v})")),
                (inner.clone(), num(0.0, 0.3)).prop_map(|(a, r)| format!("{a}.round({r})")),
                (inner.clone(), num(0.01, 0.2)).prop_map(|(a, t)| format!("{a}.onion({t})")),
                (inner.clone(), num(-2.0, 2.0)).prop_map(|(a, k)| format!("{a}.twist({k})")),
                (inner.clone(), num(-1.0, 1.0)).prop_map(|(a, k)| format!("{a}.bend({k})")),
                (inner.clone(), vec3s(2.0, 4.0)).prop_map(|(a, c)| format!("{a}.repeat({c})")),
                (inner.clone(), vec3s(0.0, 0.5)).prop_map(|(a, h)| format!("{a}.elongate({h})")),
                inner.clone().prop_map(|a| format!("{a}.mirror_x()")),
                (inner.clone(), num(0.0, 0.1), num(1.0, 8.0))
                    .prop_map(|(a, amp, f)| format!("{a}.displace({amp}, {f})")),
                (inner, vec3s(0.0, 1.0)).prop_map(|(a, c)| format!("{a}.color({c})")),
            ]
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

        #[test]
        fn random_scenes_validate_and_f32_agrees_with_f64(source in shape(), seed in 0u64..1000) {
            let scene = sdf_dsl::parse_scene(&source).expect("generated scenes parse");
            let program = match lower(&scene.shape) {
                Ok(p) => p,
                // Legitimate refusals of generated arguments (a round_box radius, say).
                Err(_) => { prop_assume!(false); unreachable!() }
            };
            let out = emit_scene(&program, &WgslOptions::default());
            prop_assert!(out.is_ok(), "{source}: {}", out.unwrap_err());
            let tape = Tape::distance(&program);
            let mut f = tape.evaluator::<f32>();
            let mut b = tape.evaluator::<Bounded<CpuF32>>();
            let mut rng = sdf_tests::rng::Rng::new(seed);
            for _ in 0..50 {
                let p = rng.in_box(glam::DVec3::splat(-2.0), glam::DVec3::splat(2.0)).as_vec3();
                let d = f.distance(p) as f64;
                let (v, e) = b.bounded(p);
                prop_assert!((d - v).abs() <= e + 1e-9 * (1.0 + v.abs()), "{source} at {p}: {d} vs {v} (bound {e})");
            }
        }
    }
}
