//! Where the adaptive loop's GPU time goes: the generated kernel with one part of its loop
//! taken out at a time, on the standard set at 1920 x 1080, each variant's median GPU ms and
//! its ms per evaluation per pixel. One variant computes ω with one division instead of two
//! and marches the same; one computes ω from the two samples before the last, off the
//! loop's critical path (a correct marcher, if a less adaptive one); the others change what
//! the loop does (they are not correct marchers), so only their cost per evaluation compares.
//!
//! Each variant goes through the record path (a kernel from WGSL renders records only),
//! with the cone pre-pass but for the one named so; three change only the workgroup's shape
//! (the pre-pass's tiles stay 8 x 8).
//!
//! `cargo run --release -p sdf-runtime --example loop_costs [SCENE [WIDTHxHEIGHT]]` (on a
//! real GPU; see docs/ACCURACY.md, "On the GPU", for an H100's numbers).

use sdf_runtime::codegen::kernel::{KernelOptions, Stage, emit_kernel};
use sdf_runtime::gpu::{Gpu, Output};
use sdf_runtime::march::{Lighting, Method, View};

#[path = "../benches/shared/timing.rs"]
mod timing;
use timing::{Run, interleaved};

#[path = "../benches/shared/variants.rs"]
mod variants;
use variants::edited;

/// Rounds of blocks of frames per variant.
const ROUNDS: usize = 4;
const BLOCK: usize = 4;

fn main() {
    let gpu = Gpu::new().expect("a GPU adapter");
    let (only, (w, h)) = variants::args();
    println!(
        "{}, {w} x {h}, median of {ROUNDS} blocks of {BLOCK} frames",
        gpu.adapter()
    );
    let choose_omega = "omega = adaptive_omega(accepted, t_a, d_a, t, d);";
    let omega = (choose_omega, "omega = 1.6;");
    let overlap = ("if accepted && !grazing && omega > 1.0 &&", "if false &&");
    let refine = (
        "let best = refine(ro, rd, t_a, d_a, t, d, steps);",
        "let best = Refined(t, d, 0u);",
    );
    for (name, source) in sdf_runtime::STANDARD_SET {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let scene = sdf_runtime::dsl::parse_scene(source).expect("parses");
        let program = sdf_runtime::dsl::lower(&scene.shape).expect("lowers");
        let lighting = Lighting::default();
        let emit = |method| {
            let options = KernelOptions {
                lighting,
                method,
                stage: Stage::Compute,
                counts: true,
            };
            emit_kernel(&program, &options).expect("emits")
        };
        let adaptive = emit(Method::Adaptive);
        let a = adaptive.source.as_str();
        let shape = |x: u32, y: u32| {
            edited(
                a,
                &[(
                    "const WORKGROUP_X: u32 = 8u;\nconst WORKGROUP_Y: u32 = 8u;",
                    &format!("const WORKGROUP_X: u32 = {x}u;\nconst WORKGROUP_Y: u32 = {y}u;"),
                )],
            )
        };
        let variants = [
            ("sphere", emit(Method::Sphere).source, Method::Sphere),
            ("adaptive", a.to_string(), Method::Adaptive),
            ("adaptive, no pre-pass", a.to_string(), Method::Adaptive),
            ("workgroups 16 x 8", shape(16, 8), Method::Adaptive),
            ("workgroups 8 x 4", shape(8, 4), Method::Adaptive),
            ("workgroups 16 x 16", shape(16, 16), Method::Adaptive),
            ("constant omega", edited(a, &[omega]), Method::Adaptive),
            ("no overlap test", edited(a, &[overlap]), Method::Adaptive),
            ("no refinement", edited(a, &[refine]), Method::Adaptive),
            (
                "one division",
                edited(
                    a,
                    &[(
                        "let fall = (d_a - d) * frame.step_scale / max(t - t_a, TINY);\n    let k = min(max(fall, -0.5), 1.0);\n    return min(max(2.0 * ADAPTIVE_SAFETY / (1.0 + k), 1.0), OMEGA_MAX);",
                        "let dt = max(t - t_a, TINY);\n    let fall = min(max((d_a - d) * frame.step_scale, -0.5 * dt), dt);\n    return min(max(2.0 * ADAPTIVE_SAFETY * dt / (dt + fall), 1.0), OMEGA_MAX);",
                    )],
                ),
                Method::Adaptive,
            ),
            (
                "omega one step late",
                edited(
                    a,
                    &[
                        (
                            "    var accepted = false;",
                            "    var accepted = false;\n    var accepted_before = false;\n    var t_b = 0.0;\n    var d_b = 0.0;",
                        ),
                        (
                            "    while steps < frame.max_steps {\n        let d = field(ro + rd * t);",
                            "    while steps < frame.max_steps {\n        let lagged = adaptive_omega(accepted_before, t_b, d_b, t_a, d_a);\n        let d = field(ro + rd * t);",
                        ),
                        (
                            choose_omega,
                            "omega = lagged;\n        accepted_before = accepted;\n        t_b = t_a;\n        d_b = d_a;",
                        ),
                    ],
                ),
                Method::Adaptive,
            ),
            (
                "none of the three",
                edited(a, &[(choose_omega, "omega = 1.0;"), overlap, refine]),
                Method::Adaptive,
            ),
        ];
        let mut runs: Vec<Run> = variants
            .iter()
            .map(|(label, wgsl, method)| {
                let workgroup = match label.strip_prefix("workgroups ") {
                    Some(shape) => {
                        let (x, y) = shape.split_once(" x ").expect("a shape");
                        [x.parse().expect("x"), y.parse().expect("y")]
                    }
                    None => [8, 8],
                };
                let renderer = gpu
                    .renderer_from_wgsl(wgsl, adaptive.scene.uniforms.clone())
                    .expect("compiles")
                    .compiled_for(&program, &lighting, *method)
                    .with_workgroup(workgroup);
                let mut view = View::of_scene(&scene, w, h);
                view.settings.method = *method;
                view.settings.prepass = !label.ends_with("no pre-pass");
                Run {
                    renderer,
                    view,
                    output: Output::Records,
                }
            })
            .collect();
        let timed = interleaved(&mut runs, ROUNDS, BLOCK);
        for (t, (label, _, _)) in timed.iter().zip(&variants) {
            let (median, evaluations) = (t.median_ms, t.evaluations_per_pixel);
            println!(
                "{name:12} {label:21} {median:8.3} ms (wall {:8.3}) {evaluations:6.2} evaluations/pixel {:7.4} ms per evaluation/pixel",
                t.wall_ms,
                median / evaluations
            );
        }
    }
}
