//! Stability where marching methods fail: the stress suite and the standard scene set, held
//! as regressions in deterministic quantities (evaluation counts and pixel classifications,
//! never times), against references that trust neither the marcher nor the Lipschitz bound.

use sdf_runtime::accuracy::{
    StressRow, accuracy, common_depth_p95, references, run_stress, stress, stress_goals,
};
use sdf_runtime::march::{self as march, Method, View};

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
            7.0 + per_tile("inside a solid", method, 1.0),
            "{}: one step, six for the normal, and a share of the cones (the scene has one colour)",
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
        let base = View::of_scene(&scene, size.0, size.1);
        let truths = references(&program, &base).expect("references");
        let measure = |method, prepass| {
            let mut view = base.clone();
            view.settings.method = method;
            view.settings.prepass = prepass;
            let render = march::render::<f32>(&program, &view).expect("renders");
            (
                render.evaluations_per_pixel(),
                accuracy(&program, &view, &render, &truths),
            )
        };
        let (chapter_cost, chapter) = measure(Method::Sphere, false);
        let (_, without) = measure(Method::default(), false);
        let (cost, default) = measure(Method::default(), true);
        // Depth errors compared on the pixels both hit: a method that hits more of the hard
        // pixels is not charged for them.
        let (mine, theirs) = common_depth_p95(&default, &without);
        let (mine_c, chapters) = common_depth_p95(&default, &chapter);
        eprintln!(
            "{name} at {size:?}: {cost:.2} evaluations a pixel against the chapter's {chapter_cost:.2}; depth p95 {mine:.2e} against {theirs:.2e} without the pre-pass, {mine_c:.2e} against the chapter's {chapters:.2e}; false hits {}, false misses {} (without the pre-pass {}, the chapter's {})",
            default.false_hits, default.false_misses, without.false_misses, chapter.false_misses,
        );
        let ratio = cost / chapter_cost;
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
        // The pre-pass costs little accuracy: within 15% of the same loop without it (at
        // 480 x 360 it is 9% over on csg and 14% on twisted, below elsewhere; at 96 x 72 within
        // 5%). Against the earlier default (refinement to ε / 8, no pre-pass) it is about
        // half on every scene (docs/ACCURACY.md).
        fault(
            mine <= theirs * 1.15 + 1e-9,
            format!("depth error p95 {mine:.3e}, without the pre-pass {theirs:.3e}"),
        );
        fault(
            mine_c <= chapters,
            format!("depth error p95 {mine_c:.3e} over the chapter's {chapters:.3e}"),
        );
        fault(
            default.false_hits == 0,
            format!("{} false hits", default.false_hits),
        );
        fault(
            default.false_misses <= without.false_misses.min(chapter.false_misses),
            format!("{} false misses", default.false_misses),
        );
        fault(
            default.non_finite == 0,
            format!("{} non-finite", default.non_finite),
        );
    }
    assert!(faults.is_empty(), "{faults:#?}");
}
