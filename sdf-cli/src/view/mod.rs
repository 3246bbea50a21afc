//! `sdf view`: a live window on a scene. The kernel's picture stays on the GPU and is
//! blitted onto the window ([`frame`]); the file is watched and recompiled off the window's
//! thread ([`reload`]); the mouse orbits the camera ([`camera`]); the panel ([`panel`]) has
//! the views, the methods, a slider for every parameter, the figures and a traced ray.
//! `--offscreen-frames N` runs the same frame loop into a texture, for timing without a
//! display ([`offscreen`]).

mod camera;
mod frame;
mod offscreen;
mod panel;
mod reload;
mod session;
mod window;

use std::path::PathBuf;

use sdf_runtime::gpu::{AdapterChoice, Gpu};

use crate::Failure;
use crate::options::{BackendKind, Common, load};
use crate::render::ViewKind;

pub use session::Session;

#[derive(clap::Args)]
pub struct Args {
    /// A `.sdf` scene file, watched and reloaded on every save; without one, the chapter's
    /// live raymarcher (a unit sphere).
    scene: Option<PathBuf>,
    /// The view to start with (keys 1 to 6 switch).
    #[arg(long, value_enum, default_value_t = ViewKind::Shaded)]
    view: ViewKind,
    /// Draw the first complete frame, write its picture as a PNG and exit.
    #[arg(long, value_name = "PATH")]
    screenshot: Option<PathBuf>,
    /// Without a window: draw N frames of the window's frame loop (picture, blit and panel)
    /// into a texture of --width x --height, and print frames per second and GPU ms.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    offscreen_frames: Option<u32>,
    /// `--width` and `--height` are the window's inner size.
    #[command(flatten)]
    common: Common,
}

/// What wakes the window's event loop from other threads.
pub enum Wake {
    Reload(reload::Event),
    /// Evaluations per pixel, sampled on the CPU mirror for the view of generation `.1`.
    Sampled(f64, u64),
}

pub fn run(args: Args) -> Result<(), Failure> {
    if args.common.backend == Some(BackendKind::Cpu) {
        return Err(Failure::bad_input(
            "sdf view draws with the GPU; for the CPU mirror use `sdf render --backend cpu`",
        ));
    }
    let (name, scene, program) = load(args.scene.as_deref())?;
    let session = Session::new(
        name,
        args.scene.clone(),
        scene,
        program,
        &args.common,
        args.view,
    )?;
    if let Some(frames) = args.offscreen_frames {
        let gpu = args
            .common
            .configured(Gpu::open(&AdapterChoice::default())?);
        let gpu: &'static Gpu = Box::leak(Box::new(gpu));
        return offscreen::run(gpu, session, frames);
    }
    window::run(session, args.screenshot)
}
