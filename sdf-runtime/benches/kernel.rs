//! The frame path against hand-written kernels, and every method on the standard set: GPU
//! ms per frame (one pair of timestamps around the frame's pass) and wall-clock ms per frame,
//! and the CPU mirror's rays per second.
//!
//! `cargo bench -p sdf-runtime --bench kernel -- [--rounds N] [--block M] [--size WxH]
//! [--only frame-path|methods] [--json OUT.json] [--no-cpu]`
//!
//! Every figure is the median over `rounds` blocks of `block` frames, each block submitted
//! back to back after as many frames of warm-up, the blocks of the kernels compared
//! alternated (`benches/shared/timing.rs`). The baseline of record is the hand-written
//! kernel of `../shared/anchors/handwritten`, run by its own program in the same call
//! (`scripts/device-bench`); the record-writing kernel of `benches/handwritten/` is a second
//! baseline that goes through this renderer.

use std::time::Instant;

use sdf_runtime::dsl::{Camera, Program, Scene};
use sdf_runtime::gpu::{Gpu, Output};
use sdf_runtime::march::{self, Lighting, Method, Picture, View};

#[path = "shared/timing.rs"]
mod timing;
use timing::{Run, interleaved};

const HANDWRITTEN_KERNEL: &str = include_str!("handwritten/kernel.wgsl");
const HANDWRITTEN_SPHERE: &str = include_str!("handwritten/sphere.wgsl");
const HANDWRITTEN_GRID64: &str = include_str!("handwritten/grid64.wgsl");
const GRID64: &str = include_str!("grid64.sdf");

fn lower(source: &str) -> (Scene, Program) {
    let scene = sdf_runtime::dsl::parse_scene(source).expect("the bench scene parses");
    let program = sdf_runtime::dsl::lower(&scene.shape).expect("the bench scene lowers");
    (scene, program)
}

struct Args {
    rounds: usize,
    block: usize,
    size: (u32, u32),
    json: Option<String>,
    cpu: bool,
    /// Only this part of the GPU benchmarks.
    only: Option<String>,
}

fn args() -> Args {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let size = value("--size")
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or((1920, 1080));
    Args {
        rounds: value("--rounds").and_then(|f| f.parse().ok()).unwrap_or(5),
        block: value("--block").and_then(|f| f.parse().ok()).unwrap_or(10),
        size,
        json: value("--json"),
        cpu: !args.iter().any(|a| a == "--no-cpu"),
        only: value("--only"),
    }
}

/// The picture path, the record path and the frozen record-writing kernel, with the chapter's
/// loop, on the anchor's two scenes.
fn frame_path(gpu: &Gpu, a: &Args) -> Vec<serde_json::Value> {
    let (w, h) = a.size;
    println!("the frame path, the chapter's loop, {w} x {h}:");
    println!(
        "{:<8} {:<26} {:>9} {:>9} {:>12}",
        "scene", "kernel", "GPU ms", "wall ms", "evals/pixel"
    );
    let (grid_scene, grid) = lower(GRID64);
    let scenes = [
        (
            "sphere",
            lower("sphere(1.0)").1,
            Camera::default(),
            HANDWRITTEN_SPHERE,
        ),
        (
            "grid64",
            grid,
            grid_scene.camera.expect("grid64 has a camera"),
            HANDWRITTEN_GRID64,
        ),
    ];
    let mut rows = Vec::new();
    for (name, program, camera, handwritten) in &scenes {
        let mut view = View {
            camera: *camera,
            ..View::sized(w, h)
        };
        view.settings.method = Method::Sphere;
        // Pruned where this adapter prunes, as `sdf render` and the window draw it.
        let program = gpu.kernel_program(program, true);
        let renderer = || {
            gpu.renderer(&program, &Lighting::default(), Method::Sphere)
                .expect("the kernel compiles")
        };
        let hand = gpu
            .renderer_from_wgsl(&format!("{handwritten}\n{HANDWRITTEN_KERNEL}"), None)
            .expect("the hand-written kernel compiles");
        let labels = ["picture path", "record path", "hand-written, records"];
        let mut runs = [
            Run {
                renderer: renderer(),
                view: view.clone(),
                output: Output::Picture(Picture::Color),
            },
            Run {
                renderer: renderer(),
                view: view.clone(),
                output: Output::Records,
            },
            Run {
                renderer: hand,
                view: view.clone(),
                output: Output::Records,
            },
        ];
        let timed = interleaved(&mut runs, a.rounds, a.block);
        for (label, t) in labels.iter().zip(&timed) {
            println!(
                "{name:<8} {label:<26} {:>9.4} {:>9.3} {:>12.2}",
                t.median_ms, t.wall_ms, t.evaluations_per_pixel
            );
            rows.push(serde_json::json!({
                "scene": name, "kernel": label, "gpu_ms": t.median_ms, "wall_ms": t.wall_ms,
                "evaluations_per_pixel": t.evaluations_per_pixel,
            }));
        }
    }
    rows
}

/// Every method (and the default without its pre-pass) on the standard set, pictures.
fn methods(gpu: &Gpu, a: &Args) -> Vec<serde_json::Value> {
    let (w, h) = a.size;
    println!("the methods on the standard set, pictures at {w} x {h}:");
    println!(
        "{:<13} {:<21} {:>9} {:>9} {:>12} {:>13}",
        "scene", "method", "GPU ms", "wall ms", "evals/pixel", "vs sphere ms"
    );
    let variants = [
        ("sphere", Method::Sphere, false),
        ("relaxed", Method::Relaxed, true),
        ("adaptive, no pre-pass", Method::Adaptive, false),
        ("adaptive (default)", Method::Adaptive, true),
    ];
    let mut rows = Vec::new();
    for (name, source) in sdf_runtime::STANDARD_SET {
        let (scene, lowered) = lower(source);
        let program = gpu.kernel_program(&lowered, true);
        let mut runs: Vec<Run> = variants
            .iter()
            .map(|&(_, method, prepass)| {
                let mut view = View::of_scene(&scene, w, h);
                view.settings.method = method;
                view.settings.prepass = prepass;
                Run {
                    renderer: gpu
                        .renderer(&program, &view.lighting, method)
                        .expect("the kernel compiles"),
                    view,
                    output: Output::Picture(Picture::Color),
                }
            })
            .collect();
        let timed = interleaved(&mut runs, a.rounds, a.block);
        let baseline = timed[0].median_ms;
        for ((label, ..), t) in variants.iter().zip(&timed) {
            let ratio = t.median_ms / baseline;
            println!(
                "{name:<13} {label:<21} {:>9.4} {:>9.3} {:>12.2} {ratio:>13.3}",
                t.median_ms, t.wall_ms, t.evaluations_per_pixel
            );
            rows.push(serde_json::json!({
                "scene": name, "method": label, "gpu_ms": t.median_ms, "wall_ms": t.wall_ms,
                "evaluations_per_pixel": t.evaluations_per_pixel, "ms_vs_sphere": ratio,
            }));
        }
    }
    rows
}

fn cpu_rates() -> Vec<serde_json::Value> {
    let threads = rayon::current_num_threads();
    println!("CPU mirror ({threads} threads), 480 x 270:");
    let (grid_scene, grid) = lower(GRID64);
    let scenes = [
        ("sphere", lower("sphere(1.0)").1, Camera::default()),
        ("grid64", grid, grid_scene.camera.expect("a camera")),
    ];
    let mut rows = Vec::new();
    for (name, program, camera) in &scenes {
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
        println!("  {name:<8} f32 {f32_rate:>10.0} rays/s   f64 {f64_rate:>10.0} rays/s");
        rows.push(serde_json::json!({
            "scene": name, "f32_rays_per_s": f32_rate, "f64_rays_per_s": f64_rate,
        }));
    }
    rows
}

fn main() {
    let a = args();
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
                "GPU: {} (GPU times from {source}), medians over {} blocks of {} frames",
                gpu.adapter(),
                a.rounds,
                a.block
            );
            out.insert("adapter".into(), gpu.adapter().into());
            out.insert("timing".into(), source.into());
            let wanted = |part: &str| a.only.as_deref().is_none_or(|o| o == part);
            if wanted("frame-path") {
                out.insert("frame_path".into(), frame_path(&gpu, &a).into());
            }
            if wanted("methods") {
                out.insert("methods".into(), methods(&gpu, &a).into());
            }
        }
    }
    if a.cpu {
        out.insert("cpu_threads".into(), rayon::current_num_threads().into());
        out.insert("cpu".into(), cpu_rates().into());
    }
    if let Some(path) = &a.json {
        std::fs::write(
            path,
            serde_json::to_string_pretty(&out).expect("serialises"),
        )
        .expect("writes the JSON");
    }
}
