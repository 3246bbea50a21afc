//! Stability where marching methods fail: the stress suite and the standard scene set, held
//! as regressions in deterministic quantities (evaluation counts and pixel classifications,
//! never times), against references that trust neither the marcher nor the Lipschitz bound.

use sdf_runtime::accuracy::{BenchSet, StressRow, run_stress, stress_goals};
use sdf_runtime::march::{MarchSettings, Method};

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
fn the_default_method_meets_the_stress_goals() {
    let faults = stress_goals(stress(), Method::default());
    assert!(faults.is_empty(), "{faults:#?}");
}

#[test]
fn no_method_produces_non_finite_values_anywhere() {
    for r in stress() {
        assert_eq!(r.accuracy.non_finite, 0, "{} / {}", r.case, r.method);
    }
}

#[test]
fn the_chapter_loop_fails_where_the_suite_says_it_does() {
    // Holes: a twisted box is not a distance bound, and the chapter's loop steps through it
    // (5 pixels). The Lipschitz-scaled methods miss only where a ray clips a corner over a
    // tenth of a pixel, between two samples of a graze (1 or 2 pixels).
    let holes = row("twist", Method::Sphere).accuracy.false_misses;
    assert!(holes > 0);
    for method in [Method::Relaxed, Method::Adaptive] {
        assert!(row("twist", method).accuracy.false_misses < holes);
    }
    // f32 at 10^6: false hits, until the camera and scene are rebased in f64.
    assert!(row("offset 10^6", Method::Sphere).accuracy.false_hits > 0);
    for method in Method::ALL {
        let rebased = row("offset 10^6, rebased", method);
        assert_eq!(rebased.accuracy.false_hits, 0, "{}", rebased.method);
    }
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
    for method in Method::ALL {
        assert_eq!(row("empty", method).accuracy.evaluations.max, 2.0);
    }
}

#[test]
fn on_the_standard_set_the_default_method_needs_30_percent_fewer_evaluations_at_better_accuracy() {
    let scenes: Vec<_> = sdf_runtime::STANDARD_SET
        .iter()
        .map(|(name, source)| {
            let scene = sdf_runtime::dsl::parse_scene(source).expect("parses");
            let program = sdf_runtime::dsl::lower(&scene.shape).expect("lowers");
            (name.to_string(), scene, program)
        })
        .collect();
    let set = BenchSet::new(&scenes, (96, 72)).expect("references");
    let measure = |method| {
        let settings = MarchSettings {
            method,
            ..MarchSettings::default()
        };
        set.measure(settings, None).expect("renders")
    };
    let (chapter, default) = (measure(Method::Sphere), measure(Method::default()));
    // Measured at the chapter's settings (ε = 0.001, 100 steps): 19.76 evaluations a pixel
    // against 31.12 (36.5% fewer), worst-scene depth error p95 7.9e-5 against 1.5e-3, no
    // false hits for either, no false misses against 1,412.
    let (cost, ratio) = (
        default.evaluations_mean,
        default.evaluations_mean / chapter.evaluations_mean,
    );
    assert!(
        ratio <= 0.70,
        "{cost} evaluations a pixel, {ratio} of the chapter's loop"
    );
    assert!(
        default.depth_error_p95 <= chapter.depth_error_p95,
        "{default:?}"
    );
    assert!(default.false_hits <= chapter.false_hits, "{default:?}");
    assert!(default.false_misses <= chapter.false_misses, "{default:?}");
    assert_eq!(default.non_finite + chapter.non_finite, 0);
}
