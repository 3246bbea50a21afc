//! Stability where marching methods fail: the stress suite and the standard scene set, held
//! as regressions in deterministic quantities (evaluation counts and pixel classifications,
//! never times), against references that trust neither the marcher nor the Lipschitz bound.

use sdf_runtime::accuracy::{self, StressRow, run_stress, stress_goals};
use sdf_runtime::dsl::march::{self, Method, View};

fn stress() -> &'static [StressRow] {
    static ROWS: std::sync::OnceLock<Vec<StressRow>> = std::sync::OnceLock::new();
    ROWS.get_or_init(|| run_stress(&Method::ALL, &|_| {}).expect("the stress suite runs"))
}

fn row(case: &str, method: Method) -> &'static StressRow {
    stress()
        .iter()
        .find(|r| r.case == case && r.method == method.name())
        .unwrap_or_else(|| panic!("no row for {case} / {}", method.name()))
}

#[test]
fn the_relaxed_method_meets_the_stress_goals_but_one_listed_case() {
    let faults = stress_goals(stress(), Method::Relaxed);
    // Measured and documented in docs/ACCURACY.md: on the sphere 10^4 away the relaxed
    // method's depth error p95 is 1.1e-6 (about ten f32 ULPs of t there), the chapter's
    // loop's 5.3e-7.
    assert!(
        faults
            .iter()
            .all(|f| f.starts_with("far object: depth error")),
        "{faults:#?}"
    );
}

#[test]
fn no_method_produces_non_finite_values_anywhere() {
    for r in stress() {
        assert_eq!(r.accuracy.non_finite, 0, "{} / {}", r.case, r.method);
    }
}

#[test]
fn the_chapter_loop_fails_where_the_suite_says_it_does() {
    // Holes: a twisted box is not a distance bound, and the chapter's loop steps through it.
    assert!(row("twist", Method::Sphere).accuracy.false_misses > 0);
    assert_eq!(row("twist", Method::Relaxed).accuracy.false_misses, 0);
    // f32 at 10^6: false hits, until the camera and scene are rebased in f64.
    assert!(row("offset 10^6", Method::Sphere).accuracy.false_hits > 0);
    assert_eq!(
        row("offset 10^6, rebased", Method::Sphere)
            .accuracy
            .false_hits,
        0
    );
    // Inside a solid: every ray hits at t = 0 after one evaluation, as the chapter's loop gives.
    for method in Method::ALL {
        let r = row("inside a solid", method);
        assert_eq!(r.accuracy.depth_error.max, 0.0, "{}", r.method);
        assert_eq!(
            r.accuracy.evaluations.max, 8.0,
            "{}: one step, six for the normal, one for the colour",
            r.method
        );
    }
    // empty(): two evaluations a ray (t = 0, then t past the maximum distance).
    assert_eq!(row("empty", Method::Relaxed).accuracy.evaluations.max, 2.0);
}

#[test]
fn on_the_standard_set_the_relaxed_method_is_cheaper_and_misclassifies_fewer_pixels() {
    let (mut evaluations, mut misclassified) = ([0.0; 2], [0u64; 2]);
    for (_, source) in sdf_runtime::STANDARD_SET {
        let scene = sdf_runtime::dsl::parse_scene(source).expect("parses");
        let program = sdf_runtime::dsl::lower(&scene.shape).expect("lowers");
        let mut view = View {
            camera: scene.camera.unwrap_or_default(),
            ..View::sized(96, 72)
        };
        let truths = accuracy::references(&program, &view).expect("references");
        for (i, method) in Method::ALL.into_iter().enumerate() {
            view.settings.method = method;
            let render = march::render::<f32>(&program, &view).expect("renders");
            let a = accuracy::accuracy(&program, &view, &render, &truths);
            evaluations[i] += a.evaluations.mean;
            misclassified[i] += a.false_hits + a.false_misses;
        }
    }
    // Measured: 17.5% fewer evaluations (25.7 against 31.1 a pixel) and 229 misclassified
    // pixels against 1,411. The goal of 30% fewer is not met yet (docs/ACCURACY.md).
    assert!(evaluations[1] < 0.85 * evaluations[0], "{evaluations:?}");
    assert!(misclassified[1] * 4 < misclassified[0], "{misclassified:?}");
}
