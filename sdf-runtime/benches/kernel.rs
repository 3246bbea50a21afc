//! The generated raymarch kernel against a hand-written one (benches/handwritten/), GPU
//! milliseconds per frame at 1920 x 1080, and the CPU mirror's rays per second.
//!
//! `cargo bench -p sdf-runtime --bench kernel -- [--frames N] [--json OUT.json] [--no-cpu]`
//!
//! Both kernels run through the same tiled renderer (same dispatches, outputs and workgroup
//! size), alternating frame by frame so that clock and thermal drift fall on both; the
//! figure is the median over the frames of the summed per-tile GPU times (timestamp
//! queries where the adapter has them, else the wall clock, as printed).

use std::time::Instant;

use sdf_runtime::dsl::{Camera, Program};
use sdf_runtime::gpu::{Gpu, Renderer};
use sdf_runtime::march::{self, Lighting, Method, View};

#[path = "shared/timing.rs"]
mod timing;
use timing::{Timed, interleaved};

const HANDWRITTEN_KERNEL: &str = include_str!("handwritten/kernel.wgsl");
const HANDWRITTEN_SPHERE: &str = include_str!("handwritten/sphere.wgsl");
const HANDWRITTEN_FIFTY: &str = include_str!("handwritten/fifty.wgsl");

/// A 10 x 5 grid alternating spheres and boxes: 50 primitives.
fn fifty_scene() -> String {
    let mut terms = Vec::new();
    for j in 0..5 {
        for i in 0..10 {
            let (x, y) = (-2.25 + 0.5 * i as f32, -1.0 + 0.5 * j as f32);
            terms.push(if (i + j) % 2 == 0 {
                format!("sphere(0.2).translate(vec3({x:?}, {y:?}, 0.0))")
            } else {
                format!("box3(vec3(0.18, 0.18, 0.18)).translate(vec3({x:?}, {y:?}, 0.0))")
            });
        }
    }
    terms.join(" | ")
}

fn program(source: &str) -> Program {
    let scene = sdf_runtime::dsl::parse_scene(source).expect("the bench scene parses");
    sdf_runtime::dsl::lower(&scene.shape).expect("the bench scene lowers")
}

struct Row {
    scene: &'static str,
    generated_ms: f64,
    handwritten_ms: f64,
    agree: f64,
}

fn time_pair(
    generated: &Renderer,
    handwritten: &Renderer,
    view: &View,
    frames: usize,
) -> (f64, f64, f64) {
    let [a, b]: [Timed; 2] = interleaved(&[(generated, view), (handwritten, view)], frames)
        .try_into()
        .unwrap_or_else(|_| unreachable!("two runs, two timings"));
    // The same work: the share of pixels with the same outcome and step count.
    let (x, y) = (&a.last.render.pixels, &b.last.render.pixels);
    let same = x
        .iter()
        .zip(y)
        .filter(|(x, y)| x.ray.outcome == y.ray.outcome && x.ray.steps == y.ray.steps)
        .count();
    (a.median_ms, b.median_ms, same as f64 / x.len() as f64)
}

/// Every method on the standard scene set at 1920 x 1080, frames interleaved across the
/// methods: median GPU ms per frame and mean evaluations per pixel.
fn time_methods(gpu: &Gpu, frames: usize) -> Vec<serde_json::Value> {
    println!("the methods on the standard set, 1920 x 1080, median of {frames} frames:");
    println!(
        "{:<13} {:>9} {:>9} {:>12} {:>13}",
        "scene", "method", "ms", "evals/pixel", "vs sphere ms"
    );
    let mut rows = Vec::new();
    for (name, source) in sdf_runtime::STANDARD_SET {
        let scene = sdf_runtime::dsl::parse_scene(source).expect("the standard set parses");
        let program = sdf_runtime::dsl::lower(&scene.shape).expect("the standard set lowers");
        let views: Vec<View> = Method::ALL
            .iter()
            .map(|&method| {
                let mut view = View::of_scene(&scene, 1920, 1080);
                view.settings.method = method;
                view
            })
            .collect();
        let renderers: Vec<Renderer> = views
            .iter()
            .map(|v| {
                gpu.renderer(&program, &v.lighting, v.settings.method)
                    .expect("the kernel compiles")
            })
            .collect();
        let runs: Vec<(&Renderer, &View)> = renderers.iter().zip(&views).collect();
        let timed = interleaved(&runs, frames);
        let sphere = Method::ALL.iter().position(|&m| m == Method::Sphere);
        let baseline = timed[sphere.expect("the chapter's loop is a method")].median_ms;
        for (t, view) in timed.iter().zip(&views) {
            let method = view.settings.method.name();
            let (ms, evaluations) = (t.median_ms, t.evaluations_per_pixel());
            let ratio = ms / baseline;
            println!("{name:<13} {method:>9} {ms:>9.3} {evaluations:>12.2} {ratio:>13.3}");
            rows.push(serde_json::json!({
                "scene": name, "method": method, "ms": ms,
                "evaluations_per_pixel": evaluations, "ms_vs_sphere": ratio,
            }));
        }
    }
    rows
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let frames: usize = value("--frames").and_then(|f| f.parse().ok()).unwrap_or(30);
    let json = value("--json");
    let cpu = !args.iter().any(|a| a == "--no-cpu");

    let fifty = fifty_scene();
    let scenes: [(&'static str, Program, &str, Camera); 2] = [
        (
            "sphere",
            program("sphere(1.0)"),
            HANDWRITTEN_SPHERE,
            Camera::default(),
        ),
        (
            "fifty",
            program(&fifty),
            HANDWRITTEN_FIFTY,
            Camera {
                position: glam::Vec3::new(0.0, 0.0, -5.0),
                ..Camera::default()
            },
        ),
    ];
    let mut out = serde_json::Map::new();
    match Gpu::new() {
        Err(e) => println!("no GPU: {e}"),
        Ok(gpu) => {
            let source = if gpu.has_timestamps() {
                "timestamps"
            } else {
                "wall clock"
            };
            println!(
                "GPU: {} (times from {source}), 1920 x 1080, median of {frames} frames",
                gpu.adapter()
            );
            let mut rows = Vec::new();
            for (name, program, handwritten, camera) in &scenes {
                // The hand-written kernel is the chapter's loop.
                let mut view = View {
                    camera: *camera,
                    ..View::sized(1920, 1080)
                };
                view.settings.method = Method::Sphere;
                let generated = gpu
                    .renderer(program, &Lighting::default(), Method::Sphere)
                    .expect("generated kernel compiles");
                let hand = gpu
                    .renderer_from_wgsl(&format!("{handwritten}\n{HANDWRITTEN_KERNEL}"), None)
                    .expect("hand-written kernel compiles");
                let (g, h, agree) = time_pair(&generated, &hand, &view, frames);
                rows.push(Row {
                    scene: name,
                    generated_ms: g,
                    handwritten_ms: h,
                    agree,
                });
            }
            println!(
                "{:<8} {:>14} {:>16} {:>7} {:>12}",
                "scene", "generated ms", "hand-written ms", "ratio", "same march"
            );
            let mut gpu_rows = Vec::new();
            for r in &rows {
                let ratio = r.generated_ms / r.handwritten_ms;
                println!(
                    "{:<8} {:>14.3} {:>16.3} {:>7.3} {:>11.2}%",
                    r.scene,
                    r.generated_ms,
                    r.handwritten_ms,
                    ratio,
                    100.0 * r.agree
                );
                gpu_rows.push(serde_json::json!({
                    "scene": r.scene, "generated_ms": r.generated_ms, "handwritten_ms": r.handwritten_ms,
                    "ratio": ratio, "same_march": r.agree,
                }));
            }
            out.insert("methods".into(), time_methods(&gpu, frames).into());
            out.insert("adapter".into(), gpu.adapter().into());
            out.insert("timing".into(), source.into());
            out.insert("gpu".into(), gpu_rows.into());
        }
    }
    if cpu {
        let threads = rayon::current_num_threads();
        println!("CPU mirror ({threads} threads), 480 x 270:");
        let mut cpu_rows = Vec::new();
        for (name, program, _, camera) in &scenes {
            let view = View {
                camera: *camera,
                ..View::sized(480, 270)
            };
            let rays = (view.width * view.height) as f64;
            let start = Instant::now();
            march::render::<f32>(program, &view).expect("renders");
            let f32_rate = rays / start.elapsed().as_secs_f64();
            let start = Instant::now();
            march::render::<f64>(program, &view).expect("renders");
            let f64_rate = rays / start.elapsed().as_secs_f64();
            println!(
                "  {name:<8} f32 {:>10.0} rays/s   f64 {:>10.0} rays/s",
                f32_rate, f64_rate
            );
            cpu_rows.push(serde_json::json!({"scene": name, "f32_rays_per_s": f32_rate, "f64_rays_per_s": f64_rate}));
        }
        out.insert("cpu_threads".into(), threads.into());
        out.insert("cpu".into(), cpu_rows.into());
    }
    if let Some(path) = json {
        std::fs::write(
            &path,
            serde_json::to_string_pretty(&out).expect("serialises"),
        )
        .expect("writes the JSON");
    }
}
