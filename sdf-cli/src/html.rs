//! `sdf emit --html`: one self-contained page that runs the fragment shader with WebGPU.
//!
//! The page draws into its canvas and, once, into an `rgba8unorm` texture that it reads back
//! into `window.pixels` (RGBA rows from the top) before setting `window.done`, so that a
//! headless browser can compare it with the tool's own render; Tint's compilation messages
//! land in `window.compilation`. Dragging orbits the camera around its look-at point and the
//! wheel moves it nearer or farther.

use sdf_runtime::codegen::kernel::{Kernel, Tile, frame_bytes};
use sdf_runtime::march::{Marching, View};

/// The page for `fragment` (the fragment stage of the scene) showing `view`.
pub fn page(name: &str, fragment: &Kernel, view: &View, marching: &Marching) -> String {
    let bytes = |b: &[u8]| {
        b.iter()
            .map(|b| b.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let whole = Tile {
        origin: [0, 0],
        size: [view.width, view.height],
    };
    let frame = bytes(&frame_bytes(view, marching, whole));
    let params = match &fragment.scene.uniforms {
        Some(u) => {
            let mut values = vec![0u8; u.size as usize];
            for f in &u.fields {
                let value = view
                    .params
                    .get(f.index as usize)
                    .copied()
                    .unwrap_or(f.default);
                values[f.offset as usize..f.offset as usize + 4]
                    .copy_from_slice(&value.to_le_bytes());
            }
            format!("{{ group: {}, bytes: [{}] }}", u.group, bytes(&values))
        }
        None => "null".into(),
    };
    let fragment_wgsl = &fragment.source;
    let title = name.replace('&', "&amp;").replace('<', "&lt;");
    let wgsl = serde_json::to_string(fragment_wgsl).expect("a string serialises");
    TEMPLATE
        .replace("{title}", &title)
        .replace("{width}", &view.width.to_string())
        .replace("{height}", &view.height.to_string())
        .replace("{frame}", &frame)
        .replace(
            "{look_at}",
            &view
                .camera
                .look_at
                .to_array()
                .map(|v| format!("{v:?}"))
                .join(", "),
        )
        .replace("{params}", &params)
        .replace("{wgsl}", &wgsl.replace("</", "<\\/"))
}

const TEMPLATE: &str = include_str!("page.html");
