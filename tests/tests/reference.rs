//! The accuracy reference (`sdf_runtime::accuracy::references`, interval bisection in f64)
//! against exact ray intersections: every method is measured against it, so it must find the
//! nearest root where there is one, to far below f32's precision, and certify none where
//! there is none.

use glam::DVec3;
use sdf_dsl::prelude::*;
use sdf_march::{self as march, View};
use sdf_runtime::accuracy::references;
use sdf_tests::exact::{Exact, cube, floor, nearest, sphere};

/// Checks every pixel of `view` of `source` against the exact intersections; returns how
/// many pixels were compared as hits.
fn agrees(source: &str, parts: &[Exact], view: &View) -> usize {
    let scene = sdf_dsl::parse_scene(source).expect("parses");
    let program = lower(&scene.shape).expect("lowers");
    let truths = references(&program, view).expect("the view is valid");
    let ro = view.camera.position.as_dvec3();
    let mut hits = 0;
    for (i, truth) in truths.iter().enumerate() {
        let (x, y) = (i as u32 % view.width, i as u32 / view.width);
        let rd = march::ray_dir(
            march::pixel_uv::<f64>(x, y, view.width, view.height),
            &view.camera,
        );
        assert!(!truth.exhausted, "{source} ({x}, {y}): budget exhausted");
        match nearest(parts, ro, rd).map(|(t, n)| (t, n.dot(-rd))) {
            Some((t, cos)) if t < view.settings.max_dist as f64 && cos > 0.02 => {
                let found = truth.hit.filter(|_| truth.certified);
                let found = found.unwrap_or_else(|| {
                    panic!("{source} ({x}, {y}): no certified root, exact {t}: {truth:?}")
                });
                assert!(
                    (found - t).abs() <= 1e-10 * (1.0 + t),
                    "{source} ({x}, {y}): {found} against the exact {t}"
                );
                hits += 1;
            }
            Some(_) => {} // tangent within the reference's resolution, or past the end
            None => assert!(
                !truth.certified,
                "{source} ({x}, {y}): a certified root at {:?} where there is none",
                truth.hit
            ),
        }
    }
    hits
}

#[test]
fn the_reference_finds_the_exact_root_of_a_sphere_ten_thousand_away() {
    // One f32 step of t is 0.001 there; the reference must be far finer than that.
    let mut view = View::sized(160, 120);
    view.settings.max_dist = 20000.0;
    let parts = [sphere(DVec3::new(0.0, 0.0, 10000.0), 1000.0)];
    let hits = agrees(
        "sphere(1000.0).translate(vec3(0.0, 0.0, 10000.0))",
        &parts,
        &view,
    );
    assert!(hits > 400, "{hits} hits compared");
}

#[test]
fn the_reference_finds_the_nearest_root_of_a_union() {
    let view = View {
        camera: Camera {
            position: glam::Vec3::new(2.0, 1.5, -3.5),
            look_at: glam::Vec3::ZERO,
            zoom: 1.2,
        },
        ..View::sized(96, 72)
    };
    let parts = [
        sphere(DVec3::ZERO, 1.0),
        cube(DVec3::new(1.5, 0.0, 0.0), 0.5),
        floor(-1.0),
    ];
    let hits = agrees(
        "sphere(1.0) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.5, 0.0, 0.0)) | plane(vec3(0.0, 1.0, 0.0), 1.0)",
        &parts,
        &view,
    );
    assert!(hits > 3000, "{hits} hits compared");
}
