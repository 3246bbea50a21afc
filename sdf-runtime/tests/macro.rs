//! `sdf!{}`: the embedded scene and its WGSL are what the runtime path gives for the same text;
//! parameter values are held to their ranges; the native functions do not allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use sdf_runtime::codegen::{WgslOptions, emit_scene};
use sdf_runtime::dsl::{lower, parse_scene};
use sdf_runtime::glam::{DVec3, Vec3};
use sdf_runtime::prelude::ParamError;

/// Counts the allocations of each thread, so that a test can count its own.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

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
        .distance(Vec3::new(0.0, 0.5, -3.0));
    assert!((d - 2.0).abs() < 1e-6);
}

#[test]
fn the_scene_is_built_as_the_parser_built_it() {
    // Built by the expansion's generated calls, not parsed at run time: the same Program, to
    // the instruction, as the text gives, with the camera and the light.
    let embedded = sdf_runtime::sdf! {
        let r = param(0.8);
        let k = param(0.3);
        camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
        light(vec3(-0.5, 0.8, -0.6));
        let body = smooth_union(k, sphere(r * 0.5 + 0.2), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)));
        (body | body.translate(vec3(2.0, 0.0, 0.0)).mirror_x()).color(vec3(0.9, 0.4, 0.2))
            | plane(vec3(0.0, 1.0, 0.0), 1.0)
    };
    let from_text = parse_scene(
        "let r = param(0.8);
        let k = param(0.3);
        camera(vec3(1.0, 2.0, -4.0), vec3(0.5, 0.0, 0.0), 1.2);
        light(vec3(-0.5, 0.8, -0.6));
        let body = smooth_union(k, sphere(r * 0.5 + 0.2), box3(vec3(0.5, 0.5, 0.5)).rotate_y(deg(30.0)));
        (body | body.translate(vec3(2.0, 0.0, 0.0)).mirror_x()).color(vec3(0.9, 0.4, 0.2))
            | plane(vec3(0.0, 1.0, 0.0), 1.0)",
    )
    .expect("parses");
    let program = lower(&from_text.shape).expect("lowers");
    assert_eq!(embedded.program().to_string(), program.to_string());
    assert_eq!(embedded.program().params(), program.params());
    assert_eq!(embedded.scene.camera, from_text.camera);
    assert_eq!(embedded.scene.light, from_text.light);
    assert_eq!(
        embedded.scene.shape.node_count(),
        from_text.shape.node_count()
    );
    // The spans are where the shapes were written, in this file.
    let span = embedded.scene.shape.span();
    assert!(span.to_string().starts_with(file!()), "{span}");
}

#[test]
fn setters_refuse_values_outside_the_range() {
    let mut embedded = sdf_runtime::sdf! {
        let r = param(0.8);
        sphere(r)
    };
    // `param(0.8)` ranges over half to twice its default.
    let range = embedded.program().params()[0].range;
    assert_eq!((range.min, range.max), (0.4, 1.6));
    embedded.params.set_r(1.6).expect("the end of the range");
    assert_eq!(embedded.params.r(), 1.6);
    let refused = embedded.params.set_r(1.7).expect_err("outside the range");
    assert_eq!(refused.name, "r");
    assert_eq!(refused.value, 1.7);
    assert_eq!(refused.range, range);
    assert!(embedded.params.set_r(f32::NAN).is_err());
    assert!(embedded.params.set_r(-0.8).is_err());
    // A refused value changes nothing.
    assert_eq!(embedded.param_values(), vec![1.6]);
    assert_eq!(embedded.uniform_bytes()[..4], 1.6f32.to_le_bytes());
}

struct Ring {
    radius: f32,
}

fn ring(radius: f32) -> Result<f32, ParamError> {
    let ring = Ring { radius };
    let embedded = sdf_runtime::sdf! {
        let radius = { ring.radius };
        torus(radius, 0.1)
    }?;
    Ok(embedded.param_values()[0])
}

#[test]
fn a_rust_expression_is_checked_against_its_range_when_the_scene_is_built() {
    // The compiler analysed the scene at a placeholder and proved what it proved over the
    // parameter's range: the value Rust computes must lie in it.
    assert_eq!(ring(0.9), Ok(0.9));
    let refused = ring(1000.0).expect_err("outside the range");
    assert_eq!(refused.name, "radius");
    assert_eq!(refused.value, 1000.0);
    assert!(!refused.range.contains(1000.0));
    assert!(ring(f32::NAN).is_err());
    // A declared range: `param({ .. }, lo..hi)`.
    let wide = |radius: f32| -> Result<Vec<f32>, ParamError> {
        let embedded = sdf_runtime::sdf! {
            let radius = param({ radius }, 0.5..5.0);
            torus(radius, 0.1)
        }?;
        assert_eq!(embedded.program().params()[0].range, (0.5..=5.0).into());
        Ok(embedded.param_values())
    };
    assert_eq!(wide(3.0), Ok(vec![3.0]));
    let refused = wide(6.0).expect_err("outside the declared range");
    assert_eq!((refused.range.min, refused.range.max), (0.5, 5.0));
    // A block without a `let`, given as an f64.
    let far: Result<_, ParamError> = sdf_runtime::sdf! { sphere({ 1e9f64 }) };
    assert_eq!(far.expect_err("refused").name, "block_0");
}

#[test]
fn native_calls_do_not_allocate() {
    let radius = 0.9f32;
    let mut embedded = sdf_runtime::sdf! {
        let k = param(0.3);
        let r = { radius };
        smooth_union(k, sphere(r), box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.0, 0.0, 0.0)))
    }
    .expect("in range");
    embedded.params.set_k(0.4).expect("in range");
    let before = allocations();
    drop(std::hint::black_box(vec![0u8; 1]));
    assert_eq!(allocations(), before + 1, "the counter counts");
    let before = allocations();
    let mut sum = 0.0;
    for i in 0..1000 {
        let x = i as f32 * 0.01;
        sum += embedded.distance(Vec3::new(x, 0.2, -1.0)) as f64;
        sum += embedded.distance_f64(DVec3::new(x as f64, 0.2, -1.0));
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 2000 native calls"
    );
    assert!(sum.is_finite());
}
