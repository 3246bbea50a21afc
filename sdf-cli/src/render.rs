//! `sdf render`: a PNG of one view, optionally supersampled, with the AOVs in OpenEXR.

use std::path::PathBuf;
use std::time::Instant;

use clap::ValueEnum;
use sdf_runtime::codegen::kernel::{KernelOptions, Stage, emit_kernel};
use sdf_runtime::dsl::Program;
use sdf_runtime::gpu::Gpu;
use sdf_runtime::march::{self, Lighting, MAX_SIDE, Picture, Render, Shading, View};

use crate::Failure;
use crate::files::{expect_extension, png, progress, write_atomically};
use crate::memory::{GPU_BAND, ensure_fits, per_pixel};
use crate::options::{Common, load};
use crate::stats::Stats;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ViewKind {
    /// The chapter's live raymarcher: ambient, diffuse and specular.
    Shaded,
    /// The chapter's complete example: grey 1 - 0.1 t on hits.
    Basic,
    /// Depth of hits, near white to far dark.
    Depth,
    /// Normals as colours.
    Normal,
    /// The chapter's step-count picture, green (few) to red (many).
    Steps,
    /// Hits green, misses black, iteration limits red.
    Outcome,
}

impl ViewKind {
    pub const ALL: [ViewKind; 6] = [
        ViewKind::Shaded,
        ViewKind::Basic,
        ViewKind::Depth,
        ViewKind::Normal,
        ViewKind::Steps,
        ViewKind::Outcome,
    ];

    /// The name `--view` takes.
    pub fn name(self) -> &'static str {
        match self {
            ViewKind::Shaded => "shaded",
            ViewKind::Basic => "basic",
            ViewKind::Depth => "depth",
            ViewKind::Normal => "normal",
            ViewKind::Steps => "steps",
            ViewKind::Outcome => "outcome",
        }
    }

    /// The picture the kernel draws for this view.
    pub fn picture(self) -> Picture {
        match self {
            ViewKind::Shaded | ViewKind::Basic => Picture::Color,
            ViewKind::Depth => Picture::Depth,
            ViewKind::Normal => Picture::Normal,
            ViewKind::Steps => Picture::Steps,
            ViewKind::Outcome => Picture::Outcome,
        }
    }

    /// The shading the kernel is compiled with for this view.
    pub fn shading(self) -> Shading {
        match self {
            ViewKind::Basic => Shading::Basic,
            _ => Lighting::default().shading,
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// A `.sdf` scene file; without one, the chapter's live raymarcher (a unit sphere).
    scene: Option<PathBuf>,
    #[arg(short, long, default_value = "out.png")]
    output: PathBuf,
    #[arg(long, value_enum, default_value_t = ViewKind::Shaded)]
    view: ViewKind,
    /// N x N samples a pixel (1 to 8), averaged.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=8))]
    aa: u32,
    /// Also write depth, normal, steps, evaluations and outcome as float channels of an
    /// OpenEXR file (one sample a pixel, at the output size).
    #[arg(long)]
    aov: Option<PathBuf>,
    /// Print what the render cost on stderr: GPU ms, scene to WGSL and to first frame,
    /// evaluations and primitive evaluations a pixel, primitives, whether pruned.
    #[arg(long)]
    stats: bool,
    /// Write those figures to PATH as one JSON object (implies --stats).
    #[arg(long, value_name = "PATH")]
    stats_json: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

/// Renders on the GPU when there is one, else on the CPU (with a progress bar on a terminal);
/// returns the render and the name of what made it.
pub fn render_on(
    gpu: Option<&Gpu>,
    program: &Program,
    view: &View,
) -> Result<(Render, String), Failure> {
    match gpu {
        Some(gpu) => {
            let frame = gpu.render(program, view)?;
            Ok((frame.render, gpu.adapter().to_string()))
        }
        None => {
            let bar = progress(view.height as u64, "rendering on the CPU");
            let render = march::render_with_progress::<f32>(program, view, &|| bar.inc(1))?;
            bar.finish_and_clear();
            Ok((render, "CPU".into()))
        }
    }
}

pub fn run(args: Args) -> Result<(), Failure> {
    let began = Instant::now();
    expect_extension("--output", &args.output, "png")?;
    if let Some(aov) = &args.aov {
        expect_extension("--aov", aov, "exr")?;
    }
    let (_, scene, program) = load(args.scene.as_deref())?;
    let stats = args.stats || args.stats_json.is_some();
    let mut view = args.common.view(&scene, &program)?;
    view.lighting.shading = args.view.shading();
    // The kernel the render compiles, printed and validated once more for the figure.
    let wgsl_ms = match stats {
        true => {
            let options = KernelOptions {
                lighting: view.lighting,
                method: view.settings.method,
                stage: Stage::Picture,
                // The kernel of the picture written, which counts nothing.
                counts: false,
            };
            emit_kernel(&program, &options)
                .map_err(|e| Failure::runtime(format!("cannot print the scene's WGSL: {e}")))?;
            ms_since(began)
        }
        false => 0.0,
    };
    let picture = args.view.picture();
    let n = args.aa;
    if view.width * n > MAX_SIDE || view.height * n > MAX_SIDE {
        return Err(Failure::bad_input(format!(
            "--aa {n} at {} x {} needs {} x {} samples, over the limit of {MAX_SIDE} a side",
            view.width,
            view.height,
            view.width * n,
            view.height * n
        )));
    }
    let gpu = args.common.gpu()?;
    ensure_render_fits(&args, &view, gpu.as_ref(), stats)?;
    let sampled = View {
        width: view.width * n,
        height: view.height * n,
        ..view.clone()
    };
    // On the GPU only the 8-bit picture comes back; the records, for the AOVs.
    let mut renderer = match gpu.as_ref() {
        Some(gpu) => Some(gpu.renderer_for(&program, &sampled)?),
        None => None,
    };
    let (rgb, backend, records) = match (renderer.as_mut(), gpu.as_ref()) {
        (Some(renderer), Some(gpu)) => (
            renderer.picture(&sampled, picture)?.rgb,
            gpu.adapter().to_string(),
            None,
        ),
        _ => {
            let (render, backend) = render_on(None, &program, &sampled)?;
            let rgb = render.rgb8(picture, view.settings.max_steps);
            (rgb, backend, Some(render))
        }
    };
    let first_frame_ms = ms_since(began);
    let rgb = downsample(rgb, sampled.width, n);
    write_atomically(&args.output, &png(view.width, view.height, rgb)?)?;
    // The AOVs need one sample a pixel's full records, and so do the figures on the CPU; on
    // the GPU the figures come from one more picture, one sample a pixel, summed there.
    let single = match (args.aov.is_some() || (stats && renderer.is_none()), records) {
        (false, _) => None,
        (true, Some(render)) if n == 1 => Some(render),
        (true, _) => Some(match renderer.as_mut() {
            Some(renderer) => renderer.render(&view)?.render,
            None => render_on(None, &program, &view)?.0,
        }),
    };
    if let (Some(path), Some(render)) = (&args.aov, &single) {
        write_atomically(path, &aov_exr(render)?)?;
    }
    if stats {
        let figures = match (renderer.as_mut(), &single) {
            (Some(renderer), _) => {
                // The costs from a frame that counts them; the frame's time from one more that
                // does not, as every other frame is drawn (the counters cost on a pruned scene).
                let counted = renderer.counted_picture(&view, picture)?;
                let timed = renderer.picture(&view, picture)?;
                Stats {
                    gpu_ms: Some(timed.timing.ms),
                    ..Stats::of_picture(&program, &view, &counted, renderer.prunes(), &backend)
                }
            }
            (_, Some(render)) => Stats::of_render(&program, &view, render, &backend),
            _ => return Err(Failure::runtime("the figures need the render's records")),
        };
        let stats = Stats {
            wgsl_ms,
            first_frame_ms,
            ..figures
        };
        stats.report(args.stats_json.as_deref())?;
    }
    eprintln!(
        "wrote {} ({} x {}, {n} x {n} samples a pixel, {backend})",
        args.output.display(),
        view.width,
        view.height
    );
    Ok(())
}

/// Refuses a render whose pictures and records would not fit in memory: the picture at
/// n x n samples a pixel (on the CPU, through the records), then the records of one sample a
/// pixel where the AOVs or the CPU's figures ask for them and the picture's render does not
/// hold them.
fn ensure_render_fits(
    args: &Args,
    view: &View,
    gpu: Option<&Gpu>,
    stats: bool,
) -> Result<(), Failure> {
    let pixels = view.width as u64 * view.height as u64;
    let samples = pixels * (args.aa * args.aa) as u64;
    let aov = args.aov.is_some();
    let mut need = samples * per_pixel::PICTURE;
    match gpu {
        // The picture alone comes back; the AOVs' records from one more render.
        Some(_) if aov => need += pixels * per_pixel::RECORDS + GPU_BAND,
        Some(_) => {}
        None => {
            need += samples * per_pixel::RECORDS;
            if (aov || stats) && args.aa > 1 {
                need += pixels * per_pixel::RECORDS;
            }
        }
    }
    if aov {
        need += pixels * per_pixel::AOV;
    }
    let n = args.aa;
    let what = format!(
        "a render of {} x {}{}{}",
        view.width,
        view.height,
        if n > 1 {
            format!(" at {n} x {n} samples a pixel")
        } else {
            String::new()
        },
        if aov { " with --aov" } else { "" }
    );
    ensure_fits(&what, need)
}

fn ms_since(began: Instant) -> f64 {
    began.elapsed().as_secs_f64() * 1e3
}

/// The mean of each n x n block of an RGB image `width` samples wide.
fn downsample(rgb: Vec<u8>, width: u32, n: u32) -> Vec<u8> {
    if n == 1 {
        return rgb;
    }
    let (w, n) = (width as usize, n as usize);
    let h = rgb.len() / 3 / w;
    let mut out = Vec::with_capacity(rgb.len() / (n * n));
    for by in 0..h / n {
        for bx in 0..w / n {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..n {
                    for dx in 0..n {
                        sum += rgb[((by * n + dy) * w + bx * n + dx) * 3 + c] as u32;
                    }
                }
                out.push(((sum as f64) / (n * n) as f64).round() as u8);
            }
        }
    }
    out
}

/// The arbitrary output values as an OpenEXR image of f32 channels.
fn aov_exr(render: &Render) -> Result<Vec<u8>, Failure> {
    use exr::prelude::*;
    let px = &render.pixels;
    let channel = |name: &str, f: &dyn Fn(&march::Pixel) -> f32| {
        AnyChannel::new(name, FlatSamples::F32(px.iter().map(f).collect()))
    };
    let channels = AnyChannels::sort(SmallVec::from_vec(vec![
        channel("depth", &|p| p.ray.t),
        channel("normal.X", &|p| p.normal.x),
        channel("normal.Y", &|p| p.normal.y),
        channel("normal.Z", &|p| p.normal.z),
        channel("steps", &|p| p.ray.steps as f32),
        channel("evaluations", &|p| p.evaluations as f32),
        channel("outcome", &|p| p.ray.outcome.code() as f32),
    ]));
    let layer = Layer::new(
        (render.width as usize, render.height as usize),
        LayerAttributes::named("aov"),
        Encoding::FAST_LOSSLESS,
        channels,
    );
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| Failure::runtime(format!("cannot encode the EXR: {e}")))?;
    Ok(bytes.into_inner())
}
