//! A scene of 10,000 primitives built with the builder API from iterators: a grid of spheres
//! and boxes on a floor, as `scripts/grid 10000` writes it as a file. Lowers it, prints its
//! naga-validated WGSL's size, and renders a small picture of it on the CPU mirror.
//!
//! `cargo run --release --example big_scene [N] [OUT.png]`

use std::time::Instant;

use sdf_runtime::march::{self, Picture};
use sdf_runtime::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(Ok(10_000), |a| a.parse())?;
    let out = args.next().unwrap_or_else(|| "big_scene.png".into());
    let side = (n as f32).sqrt().ceil() as usize;
    let half = (side - 1) as f32 / 2.0;
    let cell = |i: usize| {
        let (x, z) = ((i % side) as f32 - half, (i / side) as f32 - half);
        let shape = if i.is_multiple_of(2) {
            sphere(0.35)
        } else {
            box3(vec3(0.3, 0.3, 0.3))
        };
        shape.translate(vec3(x, 0.0, z))
    };
    let grid = union_all((0..n).map(cell)) | plane(vec3(0.0, 1.0, 0.0), 0.35);

    let start = Instant::now();
    let program = lower(&grid)?;
    let lowered = start.elapsed();
    let wgsl = sdf_runtime::codegen::emit_scene(&program, &Default::default())?;
    let emitted = start.elapsed() - lowered;
    println!(
        "{n} primitives: {} instructions (lowered in {:.0?}), {} KB of validated WGSL ({:.0?})",
        program.len(),
        lowered,
        wgsl.source.len() / 1024,
        emitted
    );

    let mut view = View::sized(64, 48);
    view.camera.position = glam::Vec3::new(0.0, half * 1.2 + 2.0, -(half * 1.6 + 3.0));
    view.camera.zoom = 1.2;
    let render = march::render::<f32>(&program, &view)?;
    let rgb = render.rgb8(Picture::Color, view.settings.max_steps);
    image::RgbImage::from_raw(view.width, view.height, rgb)
        .ok_or("the image has the wrong size")?
        .save(&out)?;
    println!("wrote {out} ({} x {}, CPU mirror)", view.width, view.height);
    Ok(())
}
