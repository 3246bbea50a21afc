//! A scene embedded in Rust with `sdf!{}`: rendered on the GPU, cross-checked against the CPU
//! mirror, and evaluated by its native function.
//!
//! `cargo run --release --example embed` (writes embed.png)

use sdf_runtime::check::cross_check;
use sdf_runtime::march::Picture;
use sdf_runtime::prelude::{Gpu, View};

struct Ring {
    radius: f32,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ring = Ring { radius: 0.9 };
    // Checked while rustc compiles: a typo here is a compile error at the typo. The radius is
    // known only now, and checked now against the range the compiler proved the scene for.
    let mut embedded = sdf_runtime::sdf! {
        let thickness = param(0.2);
        let radius = { ring.radius };
        camera(vec3(0.0, 1.5, -3.5), vec3(0.0, 0.0, 0.0), 1.2);
        torus(radius, thickness).rotate_x(deg(60.0)).color(vec3(0.9, 0.6, 0.2)) | plane(vec3(0.0, 1.0, 0.0), 1.0)
    }?;
    embedded.params.set_thickness(0.25)?;

    // Native evaluation: straight-line code that rustc compiled from the scene's Program.
    let d = embedded.distance(sdf_runtime::glam::Vec3::new(0.0, 0.0, -3.0));
    println!("distance from (0, 0, -3): {d:.6}");

    // The same scene on the GPU, with the parameters as they are now.
    let program = embedded.program();
    let view = View {
        camera: embedded.scene.camera.unwrap_or_default(),
        params: embedded.param_values(),
        ..View::sized(640, 480)
    };
    let gpu = Gpu::new()?;
    let frame = gpu.render(&program, &view)?;
    println!(
        "rendered {} x {} on {} in {:.3} ms ({})",
        view.width,
        view.height,
        frame.adapter,
        frame.timing.ms,
        frame.timing.source.name()
    );

    // Every pixel against the CPU mirror in f64.
    let report = cross_check(&program, &view, &frame.render, gpu.adapter())?;
    print!("{}", report.summary());

    let rgb = frame.render.rgb8(Picture::Color, view.settings.max_steps);
    image::RgbImage::from_raw(view.width, view.height, rgb)
        .ok_or("the image has the wrong size")?
        .save("embed.png")?;
    println!("wrote embed.png");
    if !report.passed() {
        return Err("the cross-check found unexplained pixels".into());
    }
    Ok(())
}
