//! Where the picture path's GPU time goes: the generated picture kernel, counting its costs,
//! with one thing changed at a time, on the standard set at 1920 x 1080, each variant's
//! median GPU ms, its evaluations per pixel (counted by the variant itself) and how many
//! pixels of its picture differ from the generated kernel's of the same method.
//!
//! The variants of the chapter's loop ask what the picture path costs beyond the loop: the
//! cost counters (the renderer's uncounted kernel, and the counted one with its evaluation
//! counter alone taken out), the normal the other way (six calls where the kernel has the
//! loop, the loop where it has six calls; the anchor writes six), the loop's bounds read from
//! the uniform. The variants of the default ask what its pre-pass and its loop cost: the
//! pre-pass run but its starts ignored; the loop without over-relaxation (ω = 1, so the
//! overlap test folds away), the refinement kept: a correct marcher; and the cone marched by
//! each workgroup's first thread, in the pixels' dispatch (the workgroup is the pre-pass's
//! tile). Two floors say what a frame costs that marches nothing: every pixel written with a
//! constant, alone and after the pre-pass.
//!
//! `cargo run --release -p sdf-runtime --example frame_costs [SCENE|all [WIDTHxHEIGHT]]` (on a
//! real GPU; `scripts/device-bench` runs it).

use sdf_runtime::codegen::kernel::{KernelOptions, Stage, emit_kernel};
use sdf_runtime::gpu::{Gpu, Output};
use sdf_runtime::march::{Lighting, Method, Picture, View};

// (Its records-based evaluations are the generated kernel's; the variants count their own.)
#[allow(dead_code)]
#[path = "../benches/shared/timing.rs"]
mod timing;
use timing::{Run, interleaved};

#[path = "../benches/shared/variants.rs"]
mod variants;
use variants::edited;

/// Rounds of blocks of frames per variant.
const ROUNDS: usize = 7;
const BLOCK: usize = 20;

fn main() {
    let gpu = Gpu::new().expect("a GPU adapter");
    let (only, (w, h)) = variants::args();
    println!(
        "{}, {w} x {h}, pictures, median of {ROUNDS} blocks of {BLOCK} frames",
        gpu.adapter()
    );
    println!(
        "{:<13} {:<40} {:>9} {:>9} {:>12} {:>9}",
        "scene", "variant", "GPU ms", "wall ms", "evals/pixel", "differ"
    );
    // (The second is the colour's, in a kernel whose colour depends on the point.)
    let counters = [
        (
            "    evaluations += 1u;\n    return scene_sdf(p);",
            "    return scene_sdf(p);",
        ),
        ("        evaluations += 1u;\n        color", "        color"),
    ];
    // The normal from one call in a loop, and from six (the kernel has one or the other, as
    // the scene is large or small).
    let (in_a_loop, in_six_calls) = (
        "    var ahead = vec3<f32>(0.0);\n    var g = vec3<f32>(0.0);\n    for (var i = 0u; i < 6u; i++) {\n        let axis = i / 2u;\n        var e = vec3<f32>(0.0);\n        e[axis] = h;\n        if (i & 1u) == 0u {\n            ahead[axis] = field(p + e);\n        } else {\n            g[axis] = ahead[axis] - field(p - e);\n        }\n    }\n    return safe_normalize(g);",
        "    let gx = field(p + vec3<f32>(h, 0.0, 0.0)) - field(p - vec3<f32>(h, 0.0, 0.0));\n    let gy = field(p + vec3<f32>(0.0, h, 0.0)) - field(p - vec3<f32>(0.0, h, 0.0));\n    let gz = field(p + vec3<f32>(0.0, 0.0, h)) - field(p - vec3<f32>(0.0, 0.0, h));\n    return safe_normalize(vec3<f32>(gx, gy, gz));",
    );
    let unrelaxed = (
        "omega = adaptive_omega(accepted, t_a, d_a, t, d);",
        "omega = 1.0;",
    );
    // The frame path's fixed cost: every pixel written, nothing marched.
    let floor = (
        "    let pixel = render_pixel(px);\n    add_costs(pixel.evaluations, pixel.primitive_evaluations);\n    if frame.count != 0u && pixel.loops_cut != 0u {\n        atomicAdd(&sums[SUM_LOOPS_CUT], 1u);\n    }\n    picture[i] = texel(pixel);",
        "    picture[i] = 0xff000000u;",
    );
    // The anchor's loop bounds as constants, not read from the frame uniform.
    let constant_bounds = [
        ("i < frame.max_steps", "i < 100u"),
        ("d < frame.epsilon", "d < 0.001"),
        ("t > frame.max_dist", "t > 100.0"),
    ];
    // The cone marched by the first thread of each 8 x 8 workgroup (one pre-pass tile), the
    // start shared through workgroup memory: one dispatch, no buffer of starts. (Run without
    // the pre-pass's own dispatch.)
    let cone_in_workgroup = [
        (
            "@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y)\nfn main(@builtin(global_invocation_id) id: vec3<u32>) {\n",
            "var<workgroup> tile_t: f32;\n\n@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y)\nfn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) lane: u32) {\n    if lane == 0u {\n        let start = tile_start((frame.tile_origin + id.xy) / PREPASS_TILE);\n        tile_t = start.t;\n        add_costs(start.evaluations, start.primitive_evaluations);\n    }\n    workgroupBarrier();\n",
        ),
        (
            "    if frame.prepass == 0u {\n        return 0.0;\n    }\n    let tile = px / PREPASS_TILE;\n    return max(starts[tile.y * tiles_across() + tile.x].t, 0.0);",
            "    return tile_t;",
        ),
    ];
    let starts_ignored = (
        "return max(starts[tile.y * tiles_across() + tile.x].t, 0.0);",
        "return min(max(starts[tile.y * tiles_across() + tile.x].t, 0.0), 0.0);",
    );
    for (name, source) in sdf_runtime::STANDARD_SET {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let scene = sdf_runtime::dsl::parse_scene(source).expect("parses");
        // Pruned where this adapter prunes, as `sdf render` and the window draw it.
        let lowered = sdf_runtime::dsl::lower(&scene.shape).expect("lowers");
        let program = gpu.kernel_program(&lowered, true);
        let lighting = Lighting::default();
        // Counted, so that each variant counts its own evaluations (the renderer draws
        // uncounted frames with the kernel of `counts: false`, a variant of its own).
        let emit_with = |method, counts| {
            let options = KernelOptions {
                lighting,
                method,
                stage: Stage::Picture,
                counts,
            };
            emit_kernel(&program, &options).expect("emits").source
        };
        let emit = |method| emit_with(method, true);
        let view = View::of_scene(&scene, w, h);
        let sphere = emit(Method::Sphere);
        let adaptive = emit(Method::Adaptive);
        let (s, a) = (sphere.as_str(), adaptive.as_str());
        let no_counters: Vec<(&str, &str)> = counters
            .into_iter()
            .filter(|(from, _)| s.contains(from))
            .collect();
        // The normal the other way.
        let (other_normal, other_label) = if s.contains(in_a_loop) {
            ((in_a_loop, in_six_calls), "sphere, normal in six calls")
        } else {
            ((in_six_calls, in_a_loop), "sphere, normal in a loop")
        };
        let mut both = vec![other_normal];
        both.extend(&no_counters);
        let mut lean = vec![unrelaxed];
        lean.extend(&no_counters);
        // (label, kernel, method, pre-pass)
        let variants: Vec<(&str, String, Method, bool)> = vec![
            ("sphere", s.into(), Method::Sphere, false),
            (
                "sphere, uncounted (the renderer's)",
                emit_with(Method::Sphere, false),
                Method::Sphere,
                false,
            ),
            (
                "sphere, no counters",
                edited(s, &no_counters),
                Method::Sphere,
                false,
            ),
            (
                other_label,
                edited(s, &[other_normal]),
                Method::Sphere,
                false,
            ),
            (
                "sphere, loop bounds as constants",
                edited(s, &constant_bounds),
                Method::Sphere,
                false,
            ),
            (
                "floor: a constant written, no march",
                edited(s, &[floor]),
                Method::Sphere,
                false,
            ),
            (
                "sphere, the other normal, no counters",
                edited(s, &both),
                Method::Sphere,
                false,
            ),
            ("adaptive (default)", a.into(), Method::Adaptive, true),
            (
                "adaptive, uncounted (the renderer's)",
                emit_with(Method::Adaptive, false),
                Method::Adaptive,
                true,
            ),
            ("adaptive, no pre-pass", a.into(), Method::Adaptive, false),
            (
                "floor with the pre-pass run",
                edited(a, &[floor]),
                Method::Adaptive,
                true,
            ),
            (
                "adaptive, cone in the pixels' workgroup",
                edited(a, &cone_in_workgroup),
                Method::Adaptive,
                false,
            ),
            (
                "adaptive, pre-pass run, starts ignored",
                edited(a, &[starts_ignored]),
                Method::Adaptive,
                true,
            ),
            (
                "unrelaxed (omega 1), pre-pass",
                edited(a, &[unrelaxed]),
                Method::Adaptive,
                true,
            ),
            (
                "unrelaxed, no counters",
                edited(a, &lean),
                Method::Adaptive,
                true,
            ),
        ];
        let mut runs: Vec<Run> = variants
            .iter()
            .map(|(_, wgsl, method, prepass)| {
                let renderer = gpu
                    .renderer(&program, &lighting, *method)
                    .expect("compiles")
                    .with_picture_wgsl(wgsl)
                    .expect("the variant compiles");
                let mut view = view.clone();
                view.settings.method = *method;
                view.settings.prepass = *prepass;
                Run {
                    renderer,
                    view,
                    output: Output::Picture(Picture::Color),
                }
            })
            .collect();
        let timed = interleaved(&mut runs, ROUNDS, BLOCK);
        let mut generated: Vec<(Method, Vec<u8>)> = Vec::new();
        for (run, (t, (label, ..))) in runs.iter_mut().zip(timed.iter().zip(&variants)) {
            let picture = run
                .renderer
                .counted_picture(&run.view, Picture::Color)
                .expect("draws");
            let method = run.view.settings.method;
            // The first variant of each method is its generated kernel.
            let differ = match generated.iter().find(|(m, _)| *m == method) {
                Some((_, rgb)) => picture
                    .rgb
                    .chunks(3)
                    .zip(rgb.chunks(3))
                    .filter(|(a, b)| a != b)
                    .count(),
                None => {
                    generated.push((method, picture.rgb.clone()));
                    0
                }
            };
            let evaluations = picture
                .costs
                .filter(|_| !label.contains("no counters") && !label.contains("uncounted"))
                .map_or("-".to_string(), |c| {
                    format!("{:.2}", c.evaluations_per_pixel())
                });
            println!(
                "{name:<13} {label:<40} {:>9.4} {:>9.3} {evaluations:>12} {differ:>9}",
                t.median_ms, t.wall_ms
            );
        }
    }
}
