//! `sdf trace`: one ray's march, step by step, as the chapter prints it.

use std::path::PathBuf;

use glam::Vec3;
use sdf_runtime::codegen::kernel::TraceRay;
use sdf_runtime::march::{self, Trace};
use serde::Serialize;

use crate::files::write_atomically;
use crate::options::{Common, load, parse_vec3};
use crate::{Failure, svg};

#[derive(clap::Args)]
pub struct Args {
    scene: Option<PathBuf>,
    /// The ray of pixel X,Y (from the top-left) of the view.
    #[arg(long, value_parser = parse_pixel, conflicts_with_all = ["origin", "dir"],
          allow_hyphen_values = true)]
    pixel: Option<(u32, u32)>,
    /// The ray's origin X,Y,Z (with --dir).
    #[arg(long, value_parser = parse_vec3, requires = "dir", allow_hyphen_values = true)]
    origin: Option<Vec3>,
    /// The ray's direction X,Y,Z (normalised).
    #[arg(long, value_parser = parse_vec3, requires = "origin", allow_hyphen_values = true)]
    dir: Option<Vec3>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Draw the chapter's "Raymarching Concept" figure for this ray.
    #[arg(long)]
    svg: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts[..] {
        [x, y] => match (x.trim().parse::<i64>(), y.trim().parse::<i64>()) {
            (Ok(x), Ok(y)) => match (u32::try_from(x), u32::try_from(y)) {
                (Ok(x), Ok(y)) => Ok((x, y)),
                _ => Err(format!(
                    "pixel ({x}, {y}) is outside the image: pixels count from 0, 0 at the top-left"
                )),
            },
            _ => Err(format!("expected a pixel X,Y of whole numbers, got `{s}`")),
        },
        _ => Err(format!("expected a pixel X,Y, got `{s}`")),
    }
}

#[derive(Serialize)]
struct SampleJson {
    t: f32,
    d: f32,
}

#[derive(Serialize)]
struct TraceJson<'a> {
    outcome: &'static str,
    t: f32,
    steps: u32,
    /// Where the march started: 0, or where the cone pre-pass of the pixel's tile reached.
    start: f32,
    samples: Vec<SampleJson>,
    origin: [f32; 3],
    dir: [f32; 3],
    backend: &'static str,
    adapter: &'a str,
}

pub fn run(args: Args) -> Result<(), Failure> {
    let (_, scene, program) = load(args.scene.as_deref())?;
    let view = args.common.view(&scene, &program)?;
    let ray = match (args.pixel, args.origin, args.dir) {
        (Some((x, y)), _, _) => {
            if x >= view.width || y >= view.height {
                return Err(Failure::bad_input(format!(
                    "pixel ({x}, {y}) is outside the {} x {} image",
                    view.width, view.height
                )));
            }
            TraceRay::Pixel(x, y)
        }
        (None, Some(origin), Some(dir)) => {
            let dir = dir
                .try_normalize()
                .ok_or_else(|| Failure::bad_input("--dir must not be zero"))?;
            TraceRay::Ray { origin, dir }
        }
        _ => {
            return Err(Failure::bad_input(
                "give --pixel X,Y, or --origin X,Y,Z with --dir X,Y,Z",
            ));
        }
    };
    let gpu = args.common.gpu()?;
    let (trace, backend, adapter): (Trace, _, String) = match &gpu {
        Some(gpu) => (
            gpu.trace(
                &gpu.kernel_program(&program, view.settings.prune),
                &view,
                ray,
            )?,
            "gpu",
            gpu.adapter().to_string(),
        ),
        None => {
            let trace = match ray {
                TraceRay::Pixel(x, y) => march::trace_pixel::<f32>(&program, &view, x, y)?,
                TraceRay::Ray { origin, dir } => march::trace::<f32>(&program, origin, dir, &view),
            };
            (trace, "cpu", "CPU".to_string())
        }
    };
    if let Some(path) = &args.svg {
        write_atomically(path, svg::concept(&program, &view, &trace).as_bytes())?;
    }
    let n = trace.samples.len();
    if args.json {
        let json = TraceJson {
            outcome: trace.ray.outcome.name(),
            t: trace.ray.t,
            steps: trace.ray.steps,
            start: trace.start,
            samples: trace
                .samples
                .iter()
                .map(|s| SampleJson { t: s.t, d: s.d })
                .collect(),
            origin: trace.origin.to_array(),
            dir: trace.dir.to_array(),
            backend,
            adapter: &adapter,
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("serialises")
        );
    } else {
        if trace.start > 0.0 {
            println!(
                "Pre-pass | the cone of the pixel's {tile} x {tile} tile reached t: {:.3}",
                trace.start,
                tile = march::constants::PREPASS_TILE
            );
        }
        for (i, s) in trace.samples.iter().enumerate() {
            println!(
                "Step {} of {n} | Distance: {:.3} | t: {:.3}",
                i + 1,
                s.d,
                s.t
            );
        }
        println!(
            "{} at t = {:.6} after {} steps ({adapter})",
            trace.ray.outcome.name(),
            trace.ray.t,
            trace.ray.steps
        );
    }
    Ok(())
}
