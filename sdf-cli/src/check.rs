//! `sdf check`: each scene rendered on the GPU (or the CPU in f32) and compared with the
//! CPU mirror in f64, pixel by pixel; exit code 1 when anything is unexplained.

use std::path::{Path, PathBuf};

use sdf_runtime::check::{Report, cross_check};
use sdf_runtime::march;

use crate::Failure;
use crate::files::{expect_extension, png, progress, write_atomically};
use crate::memory::{GPU_BAND, ensure_fits, per_pixel};
use crate::options::{BackendKind, Common, load, scene_name};

#[derive(clap::Args)]
pub struct Args {
    /// Scene files (default: the chapter's scene).
    scenes: Vec<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Write the difference image (with several scenes, one per scene: OUT-<scene>.png).
    #[arg(long)]
    diff: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

fn diff_path(base: &Path, scene: &str, several: bool) -> PathBuf {
    if !several {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map_or("diff".into(), |s| s.to_string_lossy().into_owned());
    base.with_file_name(format!("{stem}-{scene}.png"))
}

pub fn run(args: Args) -> Result<(), Failure> {
    if let Some(diff) = &args.diff {
        expect_extension("--diff", diff, "png")?;
    }
    let gpu = match args.common.backend {
        Some(BackendKind::Cpu) => None,
        // A check compares the GPU with the CPU: without a GPU there is nothing to check.
        _ => Some(args.common.configured(sdf_runtime::gpu::Gpu::new()?)),
    };
    let files: Vec<Option<&PathBuf>> = if args.scenes.is_empty() {
        vec![None]
    } else {
        args.scenes.iter().map(Some).collect()
    };
    let several = files.len() > 1;
    let bar = progress(files.len() as u64, "checking");
    let mut reports: Vec<(String, Report)> = Vec::new();
    for file in &files {
        let (_, scene, program) = load(file.map(|p| p.as_path()))?;
        let view = args.common.view(&scene, &program)?;
        // The GPU's records (or a first CPU render) and the CPU's render to compare them with.
        let band = if gpu.is_some() { GPU_BAND } else { 0 };
        let pixels = view.width as u64 * view.height as u64;
        let what = format!("a check of {} x {}", view.width, view.height);
        ensure_fits(&what, pixels * 2 * per_pixel::RECORDS + band)?;
        let (render, adapter) = match &gpu {
            Some(gpu) => (
                gpu.render(&program, &view)?.render,
                gpu.adapter().to_string(),
            ),
            None => (
                march::render::<f32>(&program, &view)?,
                "CPU f32".to_string(),
            ),
        };
        let report = cross_check(&program, &view, &render, &adapter)?;
        let name = scene_name(*file);
        if let Some(base) = &args.diff {
            let path = diff_path(base, &name, several);
            write_atomically(
                &path,
                &png(view.width, view.height, report.diff_image(&render))?,
            )?;
        }
        reports.push((name, report));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let sum = |f: fn(&Report) -> u64| reports.iter().map(|(_, r)| f(r)).sum::<u64>();
    let unexplained = sum(|r| r.unexplained);
    if args.json {
        let scenes: Vec<serde_json::Value> = reports
            .iter()
            .map(|(name, r)| {
                let mut v = serde_json::to_value(r).expect("a report serialises");
                v["scene"] = name.clone().into();
                v
            })
            .collect();
        let json = serde_json::json!({
            "pixels": sum(|r| r.pixels),
            "agree": sum(|r| r.agree),
            "explained": sum(|r| r.explained),
            "unexplained": unexplained,
            "non_finite": sum(|r| r.non_finite),
            "max_depth_rel_err": reports.iter().map(|(_, r)| r.max_depth_rel_err).fold(0.0, f64::max),
            "adapter": reports.first().map(|(_, r)| r.adapter.clone()),
            "scenes": scenes,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("serialises")
        );
    } else {
        for (name, r) in &reports {
            print!("{name} on {}: {}", r.adapter, r.summary());
        }
    }
    if unexplained > 0 {
        return Err(Failure::failed_check(format!(
            "check failed: {unexplained} unexplained pixels"
        )));
    }
    Ok(())
}
