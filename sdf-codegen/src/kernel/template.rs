//! The kernel's text: a header, the scene's functions, a `const` prelude printed from
//! `sdf_march::constants`, and the static parts, the `.wgsl` files beside this one,
//! chosen by option.
//!
//! The files are WGSL with two kinds of notes for this composer: lines starting `//!` are
//! about the file and are not printed; a line ending in `//#if tags`, or the lines between
//! `//#if tags` and `//#endif`, are printed only where every tag holds (`!tag`: where it does
//! not). The tags are the stage (`compute`, `picture`, `trace`, `fragment`; `batch` for the
//! first two, which dispatch over a whole image), the method (`sphere`, `relaxed`,
//! `adaptive`; `refines` for the last two, which have the cone pre-pass), the shading
//! (`basic`, `shaded`), `shadows` (hard or soft), `soft` and `occlusion`; `counts` where the
//! kernel counts its costs; `color_varies` where the colour depends on the point; `near`
//! where a union keeps near sets; and `unrolled` where the scene is small enough that the
//! normal calls it from each sample (`UNROLLED_UP_TO`). The prelude declares only the
//! constants the composed kernel names.

use std::fmt::Write;
use std::mem::{offset_of, size_of};

use rustc_hash::FxHashSet;
use sdf_dsl::program::TINY;
use sdf_march::constants::*;
use sdf_march::{Method, NormalMethod, Outcome, Picture, Shading, Shadows};

use super::layout::{Frame, PIXEL_SIZE, TraceHeader, TraceRayUniform};
use super::{KernelOptions, Pass, SAMPLE_ROW, SAMPLE_WORKGROUP, Stage, WORKGROUP};
use crate::wgsl::{SceneWgsl, literal};

const FRAME: &str = include_str!("frame.wgsl");
const MARCH_SPHERE: &str = include_str!("march_sphere.wgsl");
const MARCH_RELAXED: &str = include_str!("march_relaxed.wgsl");
const NORMAL_CENTRAL: &str = include_str!("normal_central.wgsl");
const NORMAL_TETRAHEDRON: &str = include_str!("normal_tetrahedron.wgsl");
const NORMAL_GRADIENT: &str = include_str!("normal_gradient.wgsl");
const SHADOW: &str = include_str!("shadow.wgsl");
const OCCLUSION: &str = include_str!("occlusion.wgsl");
const PIXEL: &str = include_str!("pixel.wgsl");
const PREPASS: &str = include_str!("prepass.wgsl");
const COMPUTE: &str = include_str!("compute.wgsl");
const PICTURE: &str = include_str!("picture.wgsl");
const FRAGMENT: &str = include_str!("fragment.wgsl");
const TRACE: &str = include_str!("trace.wgsl");
const SAMPLER: &str = include_str!("sampler.wgsl");

/// A constant of the prelude.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    F32(f32),
    U32(u32),
}

/// Every constant a kernel file may name, in the prelude's order: the pinned ones of
/// `sdf_march::constants`, then `TINY`, the outcome codes and the workgroup sizes.
fn constants() -> Vec<(&'static str, Value)> {
    macro_rules! list {
        ($($kind:ident $name:ident = $value:expr),* $(,)?) => {
            vec![$((stringify!($name), Value::$kind($value))),*]
        };
    }
    list![
        F32 NORMAL_STEP = NORMAL_STEP,
        F32 AMBIENT = AMBIENT,
        F32 DIFFUSE = DIFFUSE,
        F32 SPECULAR = SPECULAR,
        F32 SHADOW_OFFSET = SHADOW_OFFSET,
        F32 SOFT_SHADOW_K = SOFT_SHADOW_K,
        U32 AO_SAMPLES = AO_SAMPLES,
        F32 AO_START = AO_START,
        F32 AO_SPAN = AO_SPAN,
        F32 AO_FALLOFF = AO_FALLOFF,
        F32 AO_STRENGTH = AO_STRENGTH,
        F32 BASIC_FADE = BASIC_FADE,
        F32 OMEGA = OMEGA,
        U32 REFINE_STEPS = REFINE_STEPS,
        F32 REFINE_REACH = REFINE_REACH,
        F32 REFINE_TOLERANCE = REFINE_TOLERANCE,
        F32 ADAPTIVE_SAFETY = ADAPTIVE_SAFETY,
        F32 OMEGA_MAX = OMEGA_MAX,
        F32 CONE = CONE,
        F32 CONE_CAP = CONE_CAP,
        F32 GRAZE_STEP = GRAZE_STEP,
        U32 PREPASS_TILE = PREPASS_TILE,
        F32 PREPASS_STOP = PREPASS_STOP,
        F32 PREPASS_WIDEN = PREPASS_WIDEN,
        F32 PREPASS_SLACK = PREPASS_SLACK,
        F32 TINY = TINY,
        U32 HIT = Outcome::Hit.code(),
        U32 MISS = Outcome::Miss.code(),
        U32 LIMIT = Outcome::Limit.code(),
        U32 PICTURE_DEPTH = Picture::Depth.code(),
        U32 PICTURE_NORMAL = Picture::Normal.code(),
        U32 PICTURE_STEPS = Picture::Steps.code(),
        U32 PICTURE_OUTCOME = Picture::Outcome.code(),
        U32 PASS_DEPTH = Pass::Depth as u32,
        U32 WORKGROUP_X = WORKGROUP[0],
        U32 WORKGROUP_Y = WORKGROUP[1],
        U32 SAMPLE_WORKGROUP = SAMPLE_WORKGROUP,
        U32 SAMPLE_ROW = SAMPLE_ROW,
    ]
}

/// The `const` declarations of the constants that `body` names (outside comments).
fn prelude(body: &str) -> String {
    let named: FxHashSet<&str> = body
        .lines()
        .flat_map(|line| {
            let code = line.split_once("//").map_or(line, |(code, _)| code);
            code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        })
        .collect();
    let mut out = String::from(
        "\n// sdf_march::constants, sdf_dsl::program::TINY, the outcome codes and the workgroup\n\
         // size (those this kernel names).\n",
    );
    for (name, value) in constants() {
        if named.contains(name) {
            match value {
                Value::F32(v) => writeln!(out, "const {name}: f32 = {};", literal(v)),
                Value::U32(v) => writeln!(out, "const {name}: u32 = {v}u;"),
            }
            .expect("writing to a String");
        }
    }
    out
}

/// The primitives (unpruned) up to which the normal calls the field from each of its
/// samples rather than from one loop (`normal_central.wgsl` says why): every example. On an
/// H100 six calls made the standard set's frames 2-11% faster, and the frame of a grid of
/// 100 (which is small as text, its members outlined) 45% slower, as was every scene that
/// walks a big group. A group of at most this many members is pruned only where asked.
pub(super) const UNROLLED_UP_TO: u64 = 16;

/// The options, and the scene's size, as the tags of the `.wgsl` files.
struct Tags<'a> {
    options: &'a KernelOptions,
    /// The normal's samples each call the field ([`UNROLLED_UP_TO`]).
    unrolled: bool,
    /// Some union of the scene keeps near sets for the normal (`SceneWgsl::near`).
    near: bool,
    /// The colour depends on the point (`SceneWgsl::color_varies`).
    color_varies: bool,
}

impl<'a> Tags<'a> {
    /// The tags of `options` for a scene too large to unroll the normal.
    fn of(options: &'a KernelOptions) -> Tags<'a> {
        Tags {
            options,
            unrolled: false,
            near: false,
            color_varies: false,
        }
    }

    fn holds(&self, tag: &str) -> bool {
        let KernelOptions {
            lighting,
            method,
            stage,
            counts,
        } = self.options;
        match tag {
            "unrolled" => self.unrolled,
            "near" => self.near,
            "color_varies" => self.color_varies,
            "counts" => *counts,
            "compute" => *stage == Stage::Compute,
            "picture" => *stage == Stage::Picture,
            "trace" => *stage == Stage::Trace,
            "fragment" => *stage == Stage::Fragment,
            "batch" => matches!(stage, Stage::Compute | Stage::Picture),
            "sphere" => *method == Method::Sphere,
            "refines" => method.refines(),
            "relaxed" => *method == Method::Relaxed,
            "adaptive" => *method == Method::Adaptive,
            "basic" => lighting.shading == Shading::Basic,
            "shaded" => lighting.shading == Shading::Shaded,
            "shadows" => lighting.shadows != Shadows::Off,
            "soft" => lighting.shadows == Shadows::Soft,
            "occlusion" => lighting.occlusion,
            _ => panic!("a kernel file names the unknown tag `{tag}`"),
        }
    }

    /// Whether every tag of `tags` holds (`!tag`: does not hold).
    fn all(&self, tags: &str) -> bool {
        tags.split_whitespace().all(|t| match t.strip_prefix('!') {
            Some(t) => !self.holds(t),
            None => self.holds(t),
        })
    }
}

/// `file` for these tags: its `//!` notes dropped, its `//#if` lines and blocks kept where
/// their tags hold (the tags removed), after a blank line.
fn select(file: &str, tags: &Tags) -> String {
    let mut out = String::with_capacity(file.len() + 1);
    out.push('\n');
    // Whether each open block is printed.
    let mut blocks: Vec<bool> = Vec::new();
    for line in file.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("//!") {
            continue;
        }
        if let Some(condition) = trimmed.strip_prefix("//#if ") {
            blocks.push(tags.all(condition));
            continue;
        }
        if trimmed == "//#endif" {
            blocks.pop().expect("an `//#endif` closes an `//#if`");
            continue;
        }
        let (code, printed) = match line.split_once(" //#if ") {
            Some((code, condition)) => (code.trim_end(), tags.all(condition)),
            None => (line, true),
        };
        if printed && blocks.iter().all(|&b| b) {
            out.push_str(code);
            out.push('\n');
        }
    }
    assert!(blocks.is_empty(), "an `//#if` block without `//#endif`");
    out
}

/// The whole kernel: header, scene, prelude, the shared declarations, the functions the
/// lighting needs, and the entry point (a tile of pixels, a fragment, or one recorded ray).
pub(super) fn kernel(scene: &SceneWgsl, options: &KernelOptions, unrolled: bool) -> String {
    debug_assert_eq!(
        (scene.sdf.as_str(), scene.color.as_str()),
        ("scene_sdf", "scene_color"),
        "the kernel files call the scene's functions by these names"
    );
    let tags = Tags {
        options,
        unrolled,
        near: scene.near,
        color_varies: scene.color_varies,
    };
    let lighting = &options.lighting;
    let mut files = vec![FRAME];
    files.push(match options.method {
        Method::Sphere => MARCH_SPHERE,
        Method::Relaxed | Method::Adaptive => MARCH_RELAXED,
    });
    // The fragment stage runs without the pre-pass: each fragment would march its tile's
    // whole cone, which costs more than the cone saves it (docs/ACCURACY.md).
    if options.method.refines() && options.stage != Stage::Fragment {
        files.push(PREPASS);
    }
    if lighting.shading == Shading::Shaded {
        files.push(match lighting.normals {
            NormalMethod::Central => NORMAL_CENTRAL,
            NormalMethod::Tetrahedron => NORMAL_TETRAHEDRON,
            NormalMethod::Gradient => {
                debug_assert_eq!(scene.sdf_grad.as_deref(), Some("scene_sdf_grad"));
                NORMAL_GRADIENT
            }
        });
        if lighting.shadows != Shadows::Off {
            files.push(SHADOW);
        }
        if lighting.occlusion {
            files.push(OCCLUSION);
        }
    }
    match options.stage {
        Stage::Compute => files.extend([PIXEL, COMPUTE]),
        Stage::Picture => files.extend([PIXEL, PICTURE]),
        Stage::Fragment => files.extend([PIXEL, FRAGMENT]),
        Stage::Trace => files.push(TRACE),
    }
    let body: String = files.iter().map(|f| select(f, &tags)).collect();
    let mut k = header(scene, options);
    k.push_str(&scene.source);
    k.push_str(&prelude(&body));
    k.push_str(&body);
    k
}

/// The point sampler: `distances[i] = scene_sdf(points[i].xyz)`.
pub(super) fn sampler(scene: &SceneWgsl) -> String {
    debug_assert_eq!(scene.sdf, "scene_sdf");
    let body = select(SAMPLER, &Tags::of(&KernelOptions::default()));
    let mut k = format!(
        "// Point sampler generated by sdf-codegen: distances[i] = scene_sdf(points[i].xyz).\n\
         // Dispatch: n = ceil(points / {SAMPLE_WORKGROUP}) workgroups as (min(n, {SAMPLE_ROW}), \
         ceil(n / {SAMPLE_ROW})).\n\
         //\n"
    );
    k.push_str(&scene.source);
    k.push_str(&prelude(&body));
    k.push_str(&body);
    k
}

fn header(scene: &SceneWgsl, options: &KernelOptions) -> String {
    let mut h = format!(
        "// Raymarch kernel generated by sdf-codegen (sphere tracing; the method is named at `march`).\n\
         //\n\
         // @group(0) @binding(0) var<uniform> frame: Frame:\n\
         //   offset {:>3}: camera: vec3<f32>        offset {:>3}: zoom: f32\n\
         //   offset {:>3}: forward: vec3<f32>       offset {:>3}: epsilon: f32\n\
         //   offset {:>3}: right: vec3<f32>         offset {:>3}: max_dist: f32\n\
         //   offset {:>3}: up: vec3<f32>            offset {:>3}: step_scale: f32\n\
         //     (the camera's basis, sdf_march::camera_basis)\n\
         //   offset {:>3}: light: vec3<f32> (unit)  offset {:>3}: threshold_slope: f32\n\
         //   offset {:>3}: resolution: vec2<u32>    offset {:>3}: tile_origin: vec2<u32>\n\
         //   offset {:>3}: tile_size: vec2<u32>     offset {:>3}: max_steps: u32\n\
         //   offset {:>3}: picture: u32             offset {:>3}: prepass: u32\n\
         //   offset {:>3}: pass_kind: u32           offset {:>3}: count: u32\n\
         //   offset {:>3}: probe_loops: u32 ({} bytes)\n",
        offset_of!(Frame, camera),
        offset_of!(Frame, zoom),
        offset_of!(Frame, forward),
        offset_of!(Frame, epsilon),
        offset_of!(Frame, right),
        offset_of!(Frame, max_dist),
        offset_of!(Frame, up),
        offset_of!(Frame, step_scale),
        offset_of!(Frame, light),
        offset_of!(Frame, threshold_slope),
        offset_of!(Frame, resolution),
        offset_of!(Frame, tile_origin),
        offset_of!(Frame, tile_size),
        offset_of!(Frame, max_steps),
        offset_of!(Frame, picture),
        offset_of!(Frame, prepass),
        offset_of!(Frame, pass_kind),
        offset_of!(Frame, count),
        offset_of!(Frame, probe_loops),
        size_of::<Frame>(),
    );
    match options.stage {
        Stage::Trace => write!(
            h,
            "// @group(0) @binding(1) var<storage, read_write> traced: TraceOut: outcome u32 (0 hit,\n\
             //   1 miss, 2 limit), steps u32, t f32, origin vec3<f32> (offset {}), dir vec3<f32>\n\
             //   (offset {}), then from offset {} max_steps + {REFINE_STEPS} samples vec2<f32>(t, d)\n\
             // @group(0) @binding(2) var<uniform> ray: TraceRay ({} bytes): origin vec3<f32>,\n\
             //   from_pixel u32 (1: the ray of pixel frame.tile_origin), dir vec3<f32>\n",
            offset_of!(TraceHeader, origin),
            offset_of!(TraceHeader, dir),
            size_of::<TraceHeader>(),
            size_of::<TraceRayUniform>(),
        ),
        Stage::Fragment => write!(
            h,
            "// Entry points: vs_main (vertex: a full-screen triangle from vertex_index 0..3, no\n\
             //   vertex buffers) and fs_main (fragment: the shaded colour, alpha 1, clamped to\n\
             //   [0, 1] without gamma; render to an rgba8unorm target). Set frame.resolution to the\n\
             //   target's size; tile_origin, tile_size and prepass are unused (every ray starts at\n\
             //   the camera: no cone pre-pass in one pass).\n",
        ),
        Stage::Compute => write!(
            h,
            "// @group(0) @binding(1) var<storage, read_write> pixels: array<Pixel>, one per pixel of\n\
             //   the band (tile_origin, tile_size: the image, or rows of it), row by row ({PIXEL_SIZE} bytes each): color vec3<f32>, t f32, normal vec3<f32>,\n\
             //   outcome u32 (0 hit, 1 miss, 2 limit), steps u32 (marching), evaluations u32 (all),\n\
             //   primitive_evaluations u32 (primitive formulas and bound tests)\n\
             // Dispatch: ceil(tile_size / ({}, {})) workgroups.\n",
            WORKGROUP[0], WORKGROUP[1]
        ),
        Stage::Picture => write!(
            h,
            "// @group(0) @binding(1) var<storage, read_write> picture: array<u32>, one per pixel of\n\
             //   the image, row by row: RGBA8 packed with red in the low byte (frame.picture: {} colour,\n\
             //   {} depth, {} normal, {} steps, {} outcome); @binding(3) sums: six atomic<u32>,\n\
             //   the depth range (0xffffffff and 0 before a depth picture, whose second pass, pass {},\n\
             //   maps depths to greys), then where frame.count is 1 the frame's evaluations and primitive\n\
             //   evaluations as 64-bit sums, low word first (0 before the frame).\n\
             //   Dispatch: ceil(tile_size / ({}, {})) workgroups.\n",
            Picture::Color.code(),
            Picture::Depth.code(),
            Picture::Normal.code(),
            Picture::Steps.code(),
            Picture::Outcome.code(),
            Pass::Depth as u32,
            WORKGROUP[0], WORKGROUP[1]
        ),
    }
    .expect("writing to a String");
    if options.method.refines() && matches!(options.stage, Stage::Compute | Stage::Picture) {
        write!(
            h,
            "// @group(0) @binding(2) var<storage, read_write> starts: array<TileStart>: where the rays\n\
             //   of each {PREPASS_TILE} x {PREPASS_TILE} tile start (t f32, evaluations u32,\n\
             //   primitive_evaluations u32), tiles row by row; first dispatch the entry point\n\
             //   `prepass` (the cone pre-pass) over ceil(tiles / ({}, {})) workgroups, then `main`.\n",
            WORKGROUP[0],
            WORKGROUP[1],
        )
        .expect("writing to a String");
    }
    match &scene.uniforms {
        Some(u) => writeln!(
            h,
            "// @group({}) @binding({}): the scene's parameters (see below).",
            u.group, u.binding
        )
        .expect("writing to a String"),
        None => h.push_str("// The scene has no parameters.\n"),
    }
    if let Some((group, binding)) = scene.table.as_ref().and_then(|t| t.binding) {
        writeln!(
            h,
            "// @group({group}) @binding({binding}) var<storage, read> scene_table: array<vec4<f32>>: the\n\
             //   scene's table ({} numbers: its groups' members and bounds, as the runtime fills it).",
            scene.table.as_ref().map_or(0, |t| t.data.len())
        )
        .expect("writing to a String");
    }
    if !options.counts {
        h.push_str(
            "// This kernel counts no costs: its evaluations and primitive evaluations read 0.\n",
        );
    }
    h.push_str(
        "// The static parts of this kernel are sdf-codegen/src/kernel/*.wgsl; it mirrors\n\
         // sdf_march line for line.\n//\n",
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_select_lines_and_blocks() {
        let options = KernelOptions {
            stage: Stage::Trace,
            method: Method::Relaxed,
            ..KernelOptions::default()
        };
        let file = "//! a note\na\nb //#if trace\nc //#if !trace\n  //#if adaptive\nd\n  //#endif\n//#if relaxed trace\ne\n//#endif\n";
        assert_eq!(select(file, &Tags::of(&options)), "\na\nb\ne\n");
    }

    #[test]
    fn the_prelude_declares_only_what_is_named() {
        let p = prelude("x = OMEGA * TINY_ish + HIT; // CONE_CAP\n");
        assert!(p.contains("const OMEGA: f32 = 1.6;") && p.contains("const HIT: u32 = 0u;"));
        assert!(!p.contains("const TINY") && !p.contains("const CONE_CAP"));
    }

    #[test]
    #[should_panic(expected = "unknown tag")]
    fn an_unknown_tag_is_a_bug() {
        select("a //#if nosuch\n", &Tags::of(&KernelOptions::default()));
    }
}
