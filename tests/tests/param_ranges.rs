//! Parameters cannot void a proof: the analyses hold over each parameter's declared range,
//! and a value outside it is refused wherever it enters.
//!
//! The truth is the interval-certified reference of `sdf_runtime::accuracy`, which trusts
//! neither the marcher nor the Lipschitz analysis.

use glam::Vec3;
use sdf_dsl::eval::Tape;
use sdf_dsl::prelude::*;
use sdf_march::{self as march, Marching, Outcome, View, ViewError};
use sdf_runtime::accuracy::metrics::references;

/// A thin plate twisted around Y at rate `k` (a parameter), seen side on: the twist makes
/// the field far from a distance (its Lipschitz bound grows with |k|), and the plate is thin
/// enough that a step that is too long passes through it.
fn twisted_plate(k: Num) -> Program {
    let plate = box3(vec3(0.7, 1.2, 0.04)).twist(k);
    lower(&plate).expect("the plate lowers")
}

fn view(k: f32) -> View {
    let mut view = View::sized(48, 36);
    view.camera.position = Vec3::new(0.3, 0.4, -3.0);
    view.params = vec![k];
    view
}

/// Pixels where the reference certifies a surface and the march does not reach it (a miss,
/// or a hit behind the certified root: it stepped through), marching with `marching`.
fn holes(program: &Program, view: &View, marching: &Marching) -> usize {
    let truths = references(program, view).expect("the reference runs");
    let tape = Tape::distance(program);
    let mut field = tape.evaluator_with::<f32>(&view.params);
    let mut holes = 0;
    for y in 0..view.height {
        for x in 0..view.width {
            let truth = &truths[(y * view.width + x) as usize];
            let Some(root) = truth.hit.filter(|_| truth.certified) else {
                continue;
            };
            let uv = march::pixel_uv::<f32>(x, y, view.width, view.height);
            let dir = march::ray_dir::<f32>(uv, &view.camera);
            let (start, _) =
                march::prepass::pixel_start(|p| field.distance(p), view, marching, x, y);
            let ray = march::march::<f32>(
                |p| field.distance(p),
                view.camera.position,
                dir,
                marching,
                start,
                |_| {},
            );
            let through = ray.outcome != Outcome::Hit || ray.t as f64 > root + 0.01;
            holes += through as usize;
        }
    }
    holes
}

#[test]
fn a_value_outside_the_range_is_refused() {
    let program = twisted_plate(param_in("k", 1.0, 0.5..=4.0));
    let err = march::render::<f32>(&program, &view(4.5)).expect_err("4.5 is outside 0.5..4");
    match err {
        ViewError::Param(e) => {
            assert_eq!(e.name, "k");
            assert_eq!(e.value, 4.5);
            assert!(e.to_string().contains("0.5..4"), "{e}");
        }
        other => panic!("wanted a parameter error, got {other}"),
    }
    assert!(march::render::<f32>(&program, &view(f32::NAN)).is_err());
    assert!(program.check_param_values(&[4.0]).is_ok());
    let mut extra = view(4.0);
    extra.params.push(1.0);
    assert_eq!(
        march::render::<f32>(&program, &extra).map(|_| ()),
        Err(ViewError::ParamCount {
            given: 2,
            declared: 1
        })
    );
}

#[test]
fn the_step_scale_holds_over_the_whole_range() {
    let ranged = twisted_plate(param_in("k", 1.0, 0.5..=4.0));
    let at_default = twisted_plate(param_in("k", 1.0, 1.0..=1.0));
    let view = view(4.0);
    let proven = Marching::new(&ranged, &view);
    let from_default = Marching::new(&at_default, &view);
    assert!(
        proven.step_scale < from_default.step_scale,
        "the range's step scale {} is no smaller than the default's {}",
        proven.step_scale,
        from_default.step_scale
    );
    // The scale derived at the default oversteps the plate at the range's end...
    let overstepped = holes(&ranged, &view, &from_default);
    // ...and the scale derived over the range does not.
    let proven_holes = holes(&ranged, &view, &proven);
    println!("holes: {overstepped} with the default's step scale, {proven_holes} with the range's");
    assert!(
        overstepped > 0,
        "the default's step scale made no hole: the test shows nothing"
    );
    assert_eq!(proven_holes, 0);
}
