//! Speed against accuracy: every marching method measured against ground truth that trusts
//! neither the marcher nor the Lipschitz analysis ([`reference`]), on a standard set of
//! scenes swept over epsilon and step budget ([`sweep`]) and on the hard cases ([`stress`]).

pub mod metrics;
pub mod reference;
pub mod stress;

use sdf_dsl::program::Exactness;
use sdf_dsl::{Program, Scene};
use sdf_march::{self as march, MarchSettings, Method, Picture, Render, View};
use serde::Serialize;

use crate::gpu::{Gpu, GpuError, Output};
pub use metrics::{Accuracy, Spread, accuracy, references};

/// One stress case run with one method.
#[derive(Clone, Debug, Serialize)]
pub struct StressRow {
    pub case: String,
    pub method: &'static str,
    /// Whether the scene is made only of exact operations (false hits are then faults).
    pub exact: bool,
    #[serde(flatten)]
    pub accuracy: Accuracy,
    /// No ray ran out of steps.
    pub terminated: bool,
    /// Why rays of this case may run out of steps, if they may.
    pub limit_expected: Option<&'static str>,
    /// Why this case may have false hits, if it may.
    pub false_hits_expected: Option<&'static str>,
}

fn lower(source: &str) -> Result<(Scene, Program), String> {
    let scene = sdf_dsl::parse_scene(source).map_err(|e| e.to_string())?;
    let program = sdf_dsl::lower(&scene.shape).map_err(|e| e.to_string())?;
    Ok((scene, program))
}

/// Runs the stress suite with `methods` on the CPU mirror (f32), each case against its
/// interval reference; `progress` is called after each case.
pub fn run_stress(methods: &[Method], progress: &dyn Fn(&str)) -> Result<Vec<StressRow>, String> {
    let mut rows = Vec::new();
    for case in stress::cases() {
        let (_, program) = lower(&case.source).map_err(|e| format!("{}: {e}", case.name))?;
        let mut view = View {
            camera: case.camera,
            ..View::sized(case.size.0, case.size.1)
        };
        view.settings.max_dist = case.max_dist;
        let truths = references(&program, &view).map_err(|e| e.to_string())?;
        for &method in methods {
            view.settings.method = method;
            let render = march::render::<f32>(&program, &view).map_err(|e| e.to_string())?;
            let accuracy = accuracy(&program, &view, &render, &truths);
            rows.push(StressRow {
                case: case.name.to_string(),
                method: method.name(),
                exact: program.info().exactness == Exactness::Exact,
                terminated: accuracy.limit_rate == 0.0,
                accuracy,
                limit_expected: case.limit_expected,
                false_hits_expected: case.false_hits_expected,
            });
        }
        progress(case.name);
    }
    Ok(rows)
}

/// One goal of the stress suite as it applies to a row: a short tag for tables, and why the
/// row falls short of it, if it does.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    pub tag: &'static str,
    pub fault: Option<String>,
}

/// The goals of a row of the stress suite: no non-finite value (`finite`); no false hit on an
/// exact scene, but on the case that shows f32 failing (`no-f.hit`); no ray out of steps, but
/// where the case expects it (`ends`); a depth error p95 no worse than the chapter's loop on
/// the pixels both hit (`p95<=sphere`, where `rows` hold the chapter's row of the case).
pub fn row_goals(rows: &[StressRow], r: &StressRow) -> Vec<Goal> {
    let a = &r.accuracy;
    let goal = |tag, fault: Option<String>| Goal { tag, fault };
    let mut goals = vec![goal(
        "finite",
        (a.non_finite > 0).then(|| format!("{} non-finite values", a.non_finite)),
    )];
    if r.exact && r.false_hits_expected.is_none() {
        goals.push(goal(
            "no-f.hit",
            (a.false_hits > 0).then(|| format!("{} false hits on an exact scene", a.false_hits)),
        ));
    }
    if r.limit_expected.is_none() {
        goals.push(goal(
            "ends",
            (!r.terminated)
                .then(|| format!("{:.1}% of rays ran out of steps", 100.0 * a.limit_rate)),
        ));
    }
    let chapter = rows
        .iter()
        .find(|c| c.case == r.case && c.method == Method::Sphere.name() && c.method != r.method);
    if let Some(chapter) = chapter {
        let (mine, theirs) = common_depth_p95(a, &chapter.accuracy);
        goals.push(goal(
            "p95<=sphere",
            (mine > theirs * 1.0001 + 1e-7).then(|| {
                format!(
                    "depth error p95 {mine:.2e} where the chapter's loop has {theirs:.2e}, on the pixels both hit"
                )
            }),
        ));
    }
    goals
}

/// Where `default` falls short of the goals on the stress suite ([`row_goals`] of each of its
/// rows), each fault prefixed with its case.
pub fn stress_goals(rows: &[StressRow], default: Method) -> Vec<String> {
    rows.iter()
        .filter(|r| r.method == default.name())
        .flat_map(|r| {
            row_goals(rows, r)
                .into_iter()
                .filter_map(move |g| g.fault.map(|f| format!("{}: {f}", r.case)))
        })
        .collect()
}

/// The depth error p95 of two renders of the same view on the pixels both hit (a method
/// that hits more of the hard pixels is not charged for them).
pub fn common_depth_p95(a: &Accuracy, b: &Accuracy) -> (f64, f64) {
    let both: Vec<(f64, f64)> = a
        .depth_errors
        .iter()
        .zip(&b.depth_errors)
        .filter(|(x, y)| !x.is_nan() && !y.is_nan())
        .map(|(x, y)| (*x, *y))
        .collect();
    (
        Spread::of(both.iter().map(|p| p.0).collect()).p95,
        Spread::of(both.iter().map(|p| p.1).collect()).p95,
    )
}

/// Frames a GPU point is timed over, per scene (after as many to warm up).
const TIMED_FRAMES: usize = 9;

/// The epsilons and step budgets the bench sweeps.
pub const EPSILONS: [f32; 4] = [0.01, 0.003, 0.001, 0.0003];
pub const BUDGETS: [u32; 3] = [50, 100, 200];

/// One configuration of the sweep, over the whole scene set.
#[derive(Clone, Debug, Serialize)]
pub struct BenchPoint {
    pub method: &'static str,
    pub epsilon: f32,
    pub max_steps: u32,
    /// Evaluations per pixel over every pixel of every scene.
    pub evaluations_mean: f64,
    /// Pixels over all scenes.
    pub pixels: u64,
    /// The worst scene's depth error p95.
    pub depth_error_p95: f64,
    pub false_hits: u64,
    pub false_misses: u64,
    pub non_finite: u64,
    /// GPU milliseconds per frame of the picture, summed over the scenes: each scene's median
    /// over a block of frames drawn back to back (timestamps, or the wall clock).
    pub gpu_ms: Option<f64>,
    /// Whether no other point of the same method is at least as good in both cost and error.
    pub pareto: bool,
}

impl BenchPoint {
    /// What the point costs: GPU ms where it was timed on a GPU, else evaluations per pixel.
    pub fn cost(&self) -> f64 {
        self.gpu_ms.unwrap_or(self.evaluations_mean)
    }
}

/// Scenes to measure, each with its name (for errors), its view (camera and light from the
/// scene) and the reference truth of every pixel, computed once for any number of
/// configurations.
pub struct BenchSet {
    scenes: Vec<(String, Program, View, Vec<reference::Truth>)>,
}

impl BenchSet {
    pub fn new(scenes: &[(String, Scene, Program)], size: (u32, u32)) -> Result<BenchSet, String> {
        let scenes = scenes
            .iter()
            .map(|(name, scene, program)| {
                let view = View::of_scene(scene, size.0, size.1);
                let truths = references(program, &view).map_err(|e| format!("{name}: {e}"))?;
                Ok((name.clone(), program.clone(), view, truths))
            })
            .collect::<Result<_, String>>()?;
        Ok(BenchSet { scenes })
    }

    /// One configuration over every scene, rendered on `gpu` if given (for timings; accuracy
    /// is the same algorithm's) or the CPU.
    pub fn measure(
        &self,
        settings: MarchSettings,
        gpu: Option<&Gpu>,
    ) -> Result<BenchPoint, String> {
        let (mut evaluations, mut pixels, mut worst) = (0.0, 0u64, 0.0f64);
        let (mut false_hits, mut false_misses, mut non_finite) = (0, 0, 0);
        let mut gpu_ms = gpu.map(|_| 0.0);
        for (name, program, view, truths) in &self.scenes {
            let view = View {
                settings,
                ..view.clone()
            };
            let render: Render = match gpu {
                Some(gpu) => {
                    let fault = |e: GpuError| format!("{name}: {e}");
                    let mut renderer = gpu
                        .renderer(program, &view.lighting, settings.method)
                        .map_err(fault)?;
                    let times = renderer
                        .time(&view, Output::Picture(Picture::Color), TIMED_FRAMES)
                        .map_err(fault)?;
                    if let Some(ms) = gpu_ms.as_mut() {
                        *ms += times.median_ms();
                    }
                    renderer.render(&view).map_err(fault)?.render
                }
                None => march::render::<f32>(program, &view).map_err(|e| format!("{name}: {e}"))?,
            };
            let a = accuracy(program, &view, &render, truths);
            evaluations += a.evaluations.mean * a.pixels as f64;
            pixels += a.pixels;
            worst = worst.max(a.depth_error.p95);
            false_hits += a.false_hits;
            false_misses += a.false_misses;
            non_finite += a.non_finite;
        }
        Ok(BenchPoint {
            method: settings.method.name(),
            epsilon: settings.epsilon,
            max_steps: settings.max_steps,
            evaluations_mean: evaluations / pixels.max(1) as f64,
            pixels,
            depth_error_p95: worst,
            false_hits,
            false_misses,
            non_finite,
            gpu_ms,
            pareto: false,
        })
    }
}

/// The bench: each method over [`EPSILONS`] x [`BUDGETS`] on `scenes`, rendered on `gpu` if
/// given or the CPU, with each method's Pareto front marked.
pub fn sweep(
    scenes: &[(String, Scene, Program)],
    size: (u32, u32),
    gpu: Option<&Gpu>,
    progress: &dyn Fn(),
) -> Result<Vec<BenchPoint>, String> {
    let set = BenchSet::new(scenes, size)?;
    let mut points = Vec::new();
    for method in Method::ALL {
        for epsilon in EPSILONS {
            for max_steps in BUDGETS {
                let settings = MarchSettings {
                    max_steps,
                    epsilon,
                    method,
                    ..MarchSettings::default()
                };
                points.push(set.measure(settings, gpu)?);
                progress();
            }
        }
    }
    mark_pareto(&mut points);
    Ok(points)
}

/// The error a point is charted with: the share of pixels misclassified (false hits and
/// misses) plus the depth error p95 of the others, both relative.
pub fn chart_error(p: &BenchPoint) -> f64 {
    let misclassified = (p.false_hits + p.false_misses) as f64 / p.pixels.max(1) as f64;
    (misclassified + p.depth_error_p95).max(1e-9)
}

fn mark_pareto(points: &mut [BenchPoint]) {
    let snapshot = points.to_vec();
    for p in points.iter_mut() {
        let (cost, err) = (p.cost(), chart_error(p));
        p.pareto = !snapshot.iter().any(|q| {
            q.method == p.method
                && q.cost() <= cost
                && chart_error(q) <= err
                && (q.cost() < cost || chart_error(q) < err)
        });
    }
}
