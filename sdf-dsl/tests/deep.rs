//! Shapes built with the builder API 100,000 levels deep lower, print, evaluate and drop
//! without a stack overflow, on a thread with a deliberately small stack.

use glam::Vec3;
use sdf_dsl::eval::Tape;
use sdf_dsl::prelude::*;

const DEPTH: usize = 100_000;

/// Runs `f` on a thread with a 256 KiB stack: far too small for any recursion over the depth.
fn on_small_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(256 << 10)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("no stack overflow");
}

fn check(shape: Shape, at: Vec3, expected: f32) {
    let program = lower(&shape).expect("lowers");
    let text = program.to_string();
    assert!(text.lines().count() > 10);
    let d = Tape::distance(&program).evaluator::<f32>().distance(at);
    assert!(
        (d - expected).abs() < 1e-3,
        "distance {d}, expected {expected}"
    );
    drop(shape);
    drop(program);
}

#[test]
fn a_nested_union_chain() {
    on_small_stack(|| {
        let mut s = sphere(0.5);
        for i in 1..DEPTH {
            // `union([..])` makes a new node each time: a chain, not one flat node.
            s = union([s, sphere(0.5).translate(vec3(i as f32, 0.0, 0.0))]);
        }
        check(s, Vec3::new(0.0, 2.0, 0.0), 1.5);
    });
}

#[test]
fn a_chain_of_transforms() {
    on_small_stack(|| {
        let mut s = sphere(1.0);
        for _ in 0..DEPTH {
            s = s.translate(vec3(0.001, 0.0, 0.0));
        }
        // The sphere moved to x = 100.
        check(s, Vec3::new(100.0, 0.0, -3.0), 2.0);
    });
}

#[test]
fn a_chain_of_subtractions_and_roundings() {
    on_small_stack(|| {
        let mut s = box3(vec3(1.0, 1.0, 1.0));
        for i in 0..DEPTH {
            s = if i % 2 == 0 {
                s - sphere(0.1).translate(vec3(5.0, 5.0, 5.0))
            } else {
                s.round(0.0)
            };
        }
        check(s, Vec3::new(0.0, 0.0, -3.0), 2.0);
    });
}

#[test]
fn deep_parameter_arithmetic() {
    on_small_stack(|| {
        let mut r = param("r", 0.5);
        for _ in 0..DEPTH {
            r = r + 0.000_005;
        }
        check(sphere(r), Vec3::new(0.0, 0.0, -3.0), 2.0);
    });
}

#[test]
fn dropping_an_unlowered_deep_tree() {
    on_small_stack(|| {
        let mut s = sphere(1.0);
        for _ in 0..DEPTH {
            s = s.color(vec3(0.5, 0.5, 0.5));
        }
        let shared = s.clone();
        drop(s);
        assert_eq!(shared.node_count(), DEPTH + 1);
    });
}

#[test]
fn smooth_union_all_is_a_left_fold() {
    let (a, b, c) = (
        sphere(0.5),
        sphere(0.4).translate(vec3(0.6, 0.0, 0.0)),
        sphere(0.3).translate(vec3(0.0, 0.7, 0.0)),
    );
    let folded = lower(&smooth_union_all(0.3, [a.clone(), b.clone(), c.clone()])).expect("lowers");
    let nested = lower(&smooth_union(
        0.3,
        smooth_union(0.3, a.clone(), b.clone()),
        c.clone(),
    ))
    .expect("lowers");
    let other_order =
        lower(&smooth_union(0.3, a.clone(), smooth_union(0.3, b, c))).expect("lowers");
    assert_eq!(folded.to_string(), nested.to_string());
    assert_ne!(folded.to_string(), other_order.to_string());
    assert_eq!(
        lower(&smooth_union_all(0.3, [a.clone()]))
            .expect("lowers")
            .to_string(),
        lower(&a).expect("lowers").to_string()
    );
    assert_eq!(
        smooth_union_all(0.3, std::iter::empty()).op().name(),
        "empty"
    );
    assert_eq!(union_all(std::iter::empty()).op().name(), "empty");
}

#[test]
fn big_scenes_from_iterators() {
    on_small_stack(|| {
        let spheres = |n: usize| (0..n).map(|i| sphere(0.4).translate(vec3(i as f32, 0.0, 0.0)));
        let flat = union_all(spheres(DEPTH));
        assert_eq!(flat.children().len(), DEPTH, "one flat node");
        check(flat, Vec3::new(7.0, 1.0, 0.0), 0.6);
        let blended = smooth_union_all(0.2, spheres(10_000));
        check(blended, Vec3::new(3.0, 1.0, 0.0), 0.6);
    });
}
