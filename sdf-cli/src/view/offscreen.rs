//! `sdf view --offscreen-frames N`: the window's frame loop without a window, into a texture
//! of the window's size, for timing where there is no display (the GPU machine): the
//! picture, the blit and the panel, as many frames in flight as a window's swap chain keeps.

use std::collections::VecDeque;
use std::time::Instant;

use sdf_runtime::gpu::Gpu;

use super::frame::{FrameLoop, PanelPaint};
use super::panel::{self, Figures};
use super::session::Session;
use crate::Failure;

/// Frames in flight at once, as with a swap chain of three images.
const IN_FLIGHT: usize = 3;

pub fn run(gpu: &'static Gpu, mut session: Session, frames: u32) -> Result<(), Failure> {
    let (w, h) = (session.view.width, session.view.height);
    let format = wgpu::TextureFormat::Bgra8Unorm;
    let texture = gpu.device().create_texture(&wgpu::TextureDescriptor {
        label: Some("offscreen window"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let target = texture.create_view(&Default::default());
    session.compile(gpu)?;
    let mut frame_loop = FrameLoop::new(gpu, format);
    gpu.alive()?;
    let ctx = egui::Context::default();
    ctx.set_fonts(panel::fonts());
    let mut figures = Figures {
        gpu_ms: None,
        fps: None,
        adapter: gpu.adapter().to_string(),
        continuous: true,
    };
    let mut in_flight = VecDeque::new();
    let mut gpu_ms = Vec::new();
    let mut frame = |session: &mut Session, figures: &mut Figures| -> Result<_, Failure> {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(w as f32, h as f32),
            )),
            ..Default::default()
        };
        let output = ctx.run_ui(input, |ui| {
            panel::show(ui.ctx(), session, figures, true);
        });
        let paint = PanelPaint {
            jobs: ctx.tessellate(output.shapes, output.pixels_per_point),
            textures: output.textures_delta,
            pixels_per_point: output.pixels_per_point,
        };
        let (view, picture) = (session.drawn_view(), session.picture());
        let renderer = session.renderer.as_mut().expect("compiled above");
        Ok(frame_loop.draw(renderer, (&view, picture, false), &target, paint)?)
    };
    // A warm-up as long as the run, so that the card's clocks are up.
    for pass in 0..2 {
        let start = Instant::now();
        for _ in 0..frames {
            if in_flight.len() == IN_FLIGHT {
                gpu.wait_for(in_flight.pop_front().expect("in flight"))?;
            }
            let drawn = frame(&mut session, &mut figures)?;
            figures.gpu_ms = drawn.gpu_ms;
            if pass == 1 {
                gpu_ms.extend(drawn.gpu_ms);
            }
            in_flight.push_back(drawn.submission);
        }
        while let Some(s) = in_flight.pop_front() {
            gpu.wait_for(s)?;
        }
        let seconds = start.elapsed().as_secs_f64();
        figures.fps = Some(frames as f64 / seconds);
        if pass == 1 {
            session.log_new_pipelines();
            gpu_ms.sort_by(f64::total_cmp);
            let median = gpu_ms.get(gpu_ms.len() / 2).copied();
            println!(
                "{frames} frames of {w} x {h} ({}, {} method, panel drawn) in {seconds:.3} s: {:.0} frames a second, wall clock; GPU {} ms a frame (median of the picture pass's timestamps); {}",
                session.kind.name(),
                session.method().name(),
                frames as f64 / seconds,
                median.map_or("–".into(), |ms| format!("{ms:.4}")),
                gpu.adapter()
            );
        }
    }
    Ok(())
}
