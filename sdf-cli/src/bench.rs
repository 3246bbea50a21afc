//! `sdf bench`: every method over epsilon and step budget, error against cost, with a chart.

use std::path::PathBuf;

use sdf_runtime::accuracy;

use crate::chart;

use crate::Failure;
use crate::files::{progress, write_atomically, write_json};
use crate::options::{BackendKind, load, scene_name};

#[derive(clap::Args)]
pub struct Args {
    /// Scene files (default: the standard set, built in).
    scenes: Vec<PathBuf>,
    /// Write the numbers as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the chart: SVG or PNG, by the file's extension (repeatable).
    #[arg(long)]
    chart: Vec<PathBuf>,
    /// Render on the GPU (with timings) or the CPU mirror; default: the GPU when there is one.
    #[arg(long, value_enum)]
    backend: Option<BackendKind>,
    /// Image width in pixels (1 to 4096).
    #[arg(long, default_value_t = 96, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    width: u32,
    /// Image height in pixels (1 to 4096).
    #[arg(long, default_value_t = 72, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    height: u32,
}

/// The chart formats, by extension.
#[derive(Clone, Copy)]
enum ChartFormat {
    Svg,
    Png,
}

fn chart_format(path: &std::path::Path) -> Result<ChartFormat, Failure> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("svg") => Ok(ChartFormat::Svg),
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(ChartFormat::Png),
        _ => Err(Failure::bad_input(format!(
            "--chart {}: the chart is written as .svg or .png",
            path.display()
        ))),
    }
}

pub fn run(args: Args) -> Result<(), Failure> {
    // Checked before the sweep, which takes a while.
    let charts: Vec<(&PathBuf, ChartFormat)> = args
        .chart
        .iter()
        .map(|p| Ok((p, chart_format(p)?)))
        .collect::<Result<_, Failure>>()?;
    let mut scenes = Vec::new();
    if args.scenes.is_empty() {
        for (name, source) in sdf_runtime::STANDARD_SET {
            let scene = sdf_runtime::dsl::parse_scene(source).map_err(Failure::runtime)?;
            let program = sdf_runtime::dsl::lower(&scene.shape).map_err(Failure::runtime)?;
            scenes.push((name.to_string(), scene, program));
        }
    } else {
        for path in &args.scenes {
            let (_, scene, program) = load(Some(path))?;
            scenes.push((scene_name(Some(path)), scene, program));
        }
    }
    let common = crate::options::Common::backend_only(args.backend);
    let gpu = common.gpu()?;
    let total = (sdf_runtime::march::Method::ALL.len()
        * accuracy::EPSILONS.len()
        * accuracy::BUDGETS.len()) as u64;
    let bar = progress(total, "sweeping");
    let points = accuracy::sweep(&scenes, (args.width, args.height), gpu.as_ref(), &|| {
        bar.inc(1)
    })
    .map_err(Failure::runtime)?;
    bar.finish_and_clear();
    let names: Vec<&str> = scenes.iter().map(|(n, ..)| n.as_str()).collect();
    let backend = gpu
        .as_ref()
        .map_or("CPU".to_string(), |g| g.adapter().to_string());
    println!(
        "{} scenes ({}) at {} x {}, on {backend}",
        scenes.len(),
        names.join(", "),
        args.width,
        args.height
    );
    println!(
        "{:<8} {:>8} {:>6} {:>12} {:>12} {:>6} {:>6} {:>9} {:>7}",
        "method",
        "epsilon",
        "steps",
        "evals/pixel",
        "depth p95",
        "f.hit",
        "f.miss",
        "GPU ms",
        "pareto"
    );
    for p in &points {
        println!(
            "{:<8} {:>8} {:>6} {:>12.2} {:>12.3e} {:>6} {:>6} {:>9} {:>7}",
            p.method,
            p.epsilon,
            p.max_steps,
            p.evaluations_mean,
            p.depth_error_p95,
            p.false_hits,
            p.false_misses,
            p.gpu_ms.map_or("-".into(), |ms| format!("{ms:.3}")),
            if p.pareto { "*" } else { "" }
        );
    }
    if let Some(path) = &args.json {
        let json = serde_json::json!({
            "scenes": names, "width": args.width, "height": args.height, "backend": backend, "points": points,
        });
        write_json(path, &json)?;
    }
    let title = format!(
        "error against cost: {} scenes, {} x {}, {backend}",
        scenes.len(),
        args.width,
        args.height
    );
    for (path, format) in charts {
        let bytes = match format {
            ChartFormat::Svg => chart::svg(&points, &title).map(String::into_bytes),
            ChartFormat::Png => chart::png(&points, &title),
        }
        .map_err(Failure::runtime)?;
        write_atomically(path, &bytes)?;
    }
    Ok(())
}
