//! The cone pre-pass (`sdf_march::prepass`), against truth from outside it: no tile's cone
//! reaches past the first surface that the interval-certified reference finds on any ray of
//! the tile, and with it the default method spends at most half the chapter's evaluations.

use sdf_dsl::{Program, Scene};
use sdf_march::{self as march, Marching, Method, View, prepass};
use sdf_runtime::accuracy::{references, stress};

fn lower(source: &str) -> (Scene, Program) {
    let scene = sdf_dsl::parse_scene(source).expect("parses");
    let program = sdf_dsl::lower(&scene.shape).expect("lowers");
    (scene, program)
}

/// Checks every tile of `view`: its start against the reference's first root on each of its
/// rays. Returns the mean start over the mean first root, over the pixels that hit.
fn check_starts(name: &str, program: &Program, view: &View) -> f64 {
    let truths = references(program, view).expect("the reference runs");
    let marching = Marching::new(program, view);
    assert!(
        marching.prepass,
        "{name}: the default method has the pre-pass"
    );
    let tape = sdf_dsl::eval::Tape::distance(program);
    let mut field = tape.evaluator_with::<f32>(&view.params);
    let [across, down] = prepass::tiles(view.width, view.height);
    let origin = view.camera.position;
    let (mut starts, mut roots, mut spent) = (0.0, 0.0, 0);
    for ty in 0..down {
        for tx in 0..across {
            let (axis, spread) = prepass::cone::<f32>(view, [tx, ty]);
            let (start, evaluations) = prepass::start(
                |p| field.eval_distance(p.to_array()),
                origin,
                axis,
                spread,
                &marching,
            );
            spent += evaluations;
            for y in ty * 8..((ty + 1) * 8).min(view.height) {
                for x in tx * 8..((tx + 1) * 8).min(view.width) {
                    let truth = &truths[(y * view.width + x) as usize];
                    let Some(root) = truth.hit else { continue };
                    // The reference resolves a root to within 1e-4 of its t.
                    assert!(
                        start as f64 <= root + 1e-4 * root.max(1.0),
                        "{name}: tile ({tx}, {ty}) starts at {start}, past the surface at {root} of pixel ({x}, {y})"
                    );
                    starts += start as f64;
                    roots += root;
                }
            }
        }
    }
    eprintln!(
        "{name}: {:.2} evaluations a cone",
        spent as f64 / (across * down) as f64
    );
    starts / roots.max(1e-9)
}

#[test]
fn no_cone_passes_a_rays_first_surface() {
    for (name, source) in sdf_runtime::STANDARD_SET {
        let (scene, program) = lower(source);
        let reach = check_starts(name, &program, &View::of_scene(&scene, 120, 90));
        // The cone does real work: rays that hit start most of the way there.
        eprintln!("{name}: the cones reach {reach:.2} of the way");
        assert!(reach > 0.4, "{name}: the cones reach {reach:.2} of the way");
    }
    for case in stress::cases() {
        let (_, program) = lower(&case.source);
        let mut view = View {
            camera: case.camera,
            ..View::sized(case.size.0, case.size.1)
        };
        view.settings.max_dist = case.max_dist;
        check_starts(case.name, &program, &view);
    }
}

#[test]
fn the_default_method_spends_at_most_half_the_chapters_evaluations() {
    for (name, source) in sdf_runtime::STANDARD_SET {
        let (scene, program) = lower(source);
        let mut view = View::of_scene(&scene, 480, 360);
        let mut cost = |method| {
            view.settings.method = method;
            march::render::<f32>(&program, &view)
                .expect("renders")
                .evaluations_per_pixel()
        };
        let (chapter, default) = (cost(Method::Sphere), cost(Method::default()));
        eprintln!("{name}: {default:.2} evaluations per pixel, the chapter's {chapter:.2}");
        assert!(
            default <= 0.5 * chapter,
            "{name}: {default:.2} evaluations per pixel where the chapter's loop spends {chapter:.2}"
        );
    }
}

/// A tile whose cone stops within a rounding of its stop test is a tie the cross-check names
/// (`Category::PrepassTie`). On an H100, five rays of `mirrors` at 800 x 600, all of tile
/// (57, 58), marched two steps more or fewer than the f64 reference: that tile's ninth cone
/// sample reads `g` within 6e-7 of `PREPASS_STOP f`, so the card's roundings stopped the
/// cone a step apart from the reference's. Here a CPU render with one such ray's steps
/// edited stands in for the card.
#[test]
fn a_cone_stopped_by_a_rounding_is_an_explained_tie() {
    use sdf_runtime::check::{Category, cross_check};
    let scene = sdf_dsl::parse_scene(include_str!("../../examples/mirrors.sdf")).expect("parses");
    let program = sdf_dsl::lower(&scene.shape).expect("lowers");
    let view = View::of_scene(&scene, 800, 600);
    let mut candidate = march::render::<f32>(&program, &view).expect("renders");
    // A ray of the tile at the tie, and one of a tile whose cone is far from it.
    let (tie, far) = ((460, 464), (300, 300));
    for (x, y) in [tie, far] {
        candidate.pixels[(y * view.width + x) as usize].ray.steps += 2;
    }
    let report = cross_check(&program, &view, &candidate, "CPU").expect("checks");
    assert_eq!(report.category(tie.0, tie.1), Category::PrepassTie);
    assert_ne!(report.category(far.0, far.1), Category::PrepassTie);
    assert_eq!(report.prepass_tie, 1);
}
