//! Stability where marching methods fail: the stress suite and the standard scene set, held
//! as regressions in deterministic quantities (evaluation counts and pixel classifications,
//! never times), against references that trust neither the marcher nor the Lipschitz bound.

use sdf_runtime::accuracy::{BenchSet, StressRow, run_stress, stress, stress_goals};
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
    // Inside a solid: every ray hits at t = 0 after one evaluation, as the chapter's loop
    // gives; each tile's cone of the pre-pass stops after one too.
    let per_tile = |case: &str, method: Method, cone: f64| {
        let c = stress::cases()
            .into_iter()
            .find(|c| c.name == case)
            .expect("a case");
        let (w, h) = c.size;
        let tiles = (w.div_ceil(8) * h.div_ceil(8)) as f64;
        if method.refines() {
            cone * tiles / (w * h) as f64
        } else {
            0.0
        }
    };
    for method in Method::ALL {
        let r = row("inside a solid", method);
        assert_eq!(r.accuracy.depth_error.max, 0.0, "{}", r.method);
        assert_eq!(
            r.accuracy.evaluations.max,
            8.0 + per_tile("inside a solid", method, 1.0),
            "{}: one step, six for the normal, one for the colour, and a share of the cones",
            r.method
        );
    }
    // empty(): two evaluations a ray (t = 0, then t past the maximum distance); with the
    // pre-pass, the cones take those two, and each ray one, past the maximum distance.
    for method in Method::ALL {
        let own = if method.refines() { 1.0 } else { 2.0 };
        assert_eq!(
            row("empty", method).accuracy.evaluations.max,
            own + per_tile("empty", method, 2.0),
            "{}",
            method.name()
        );
    }
}

/// The image size of the standard-set goals: 96 x 72 here, any other as `SDF_GOAL_SIZE=WxH`
/// (480 x 360 for the figures of docs/ACCURACY.md).
fn goal_size() -> (u32, u32) {
    std::env::var("SDF_GOAL_SIZE")
        .ok()
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or((96, 72))
}

#[test]
fn on_every_standard_scene_the_default_method_needs_half_the_evaluations_at_better_accuracy() {
    let size = goal_size();
    let mut faults = Vec::new();
    for (name, source) in sdf_runtime::STANDARD_SET {
        let scene = sdf_runtime::dsl::parse_scene(source).expect("parses");
        let program = sdf_runtime::dsl::lower(&scene.shape).expect("lowers");
        let set = BenchSet::new(&[(name.to_string(), scene, program)], size).expect("references");
        let measure = |method, prepass| {
            let settings = MarchSettings {
                method,
                prepass,
                ..MarchSettings::default()
            };
            set.measure(settings, None).expect("renders")
        };
        let chapter = measure(Method::Sphere, false);
        let without = measure(Method::default(), false);
        let default = measure(Method::default(), true);
        eprintln!(
            "{name} at {size:?}: evaluations {:.2} / {:.2} / {:.2}, depth p95 {:.2e} / {:.2e} / {:.2e}, false hits {} / {} / {}, false misses {} / {} / {} (chapter / no pre-pass / default)",
            chapter.evaluations_mean,
            without.evaluations_mean,
            default.evaluations_mean,
            chapter.depth_error_p95,
            without.depth_error_p95,
            default.depth_error_p95,
            chapter.false_hits,
            without.false_hits,
            default.false_hits,
            chapter.false_misses,
            without.false_misses,
            default.false_misses,
        );
        let ratio = default.evaluations_mean / chapter.evaluations_mean;
        // The goal is half at 480 x 360. At 96 x 72 a tile spans a ninth of the image's
        // height, the cones stop early, and the default spends 47 to 59% of the chapter's.
        let goal = if size.1 >= 360 { 0.5 } else { 0.6 };
        let mut fault = |holds: bool, what: String| {
            if !holds {
                faults.push(format!("{name}: {what}"));
            }
        };
        fault(
            ratio <= goal,
            format!("{ratio:.3} of the chapter's evaluations"),
        );
        // The pre-pass costs no accuracy to speak of: the depth error p95 is within 5% of the
        // same loop's without it (docs/ACCURACY.md compares both with the earlier default).
        let (mine, theirs) = (default.depth_error_p95, without.depth_error_p95);
        fault(
            mine <= theirs * 1.05 + 1e-9,
            format!("depth error p95 {mine:.3e}, without the pre-pass {theirs:.3e}"),
        );
        fault(
            mine <= chapter.depth_error_p95,
            format!("depth error p95 {mine:.3e} over the chapter's"),
        );
        fault(
            default.false_hits == 0,
            format!("{} false hits", default.false_hits),
        );
        fault(
            default.false_misses <= chapter.false_misses,
            format!("{} false misses", default.false_misses),
        );
        fault(
            default.non_finite == 0,
            format!("{} non-finite", default.non_finite),
        );
    }
    assert!(faults.is_empty(), "{faults:#?}");
}
