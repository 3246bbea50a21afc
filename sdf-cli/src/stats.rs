//! `sdf render --stats` and `--stats-json`: what one render cost, on stderr or as JSON.

use std::path::Path;

use sdf_runtime::dsl::Program;
use sdf_runtime::gpu::GpuPicture;
use sdf_runtime::march::{Render, View};
use serde::Serialize;

use crate::Failure;
use crate::files::write_atomically;

/// The figures of one render. Times are wall-clock milliseconds from the moment the command
/// began reading the scene; `gpu_ms` is the whole frame between the kernel's timestamps.
#[derive(Debug, Serialize)]
pub struct Stats {
    pub adapter: String,
    pub width: u32,
    pub height: u32,
    pub method: &'static str,
    /// The frame on the GPU, drawn without the cost counters as every uncounted frame is
    /// (null on the CPU).
    pub gpu_ms: Option<f64>,
    /// Scene text to the picture kernel's validated WGSL (parse, lower, print, naga).
    pub wgsl_ms: f64,
    /// Scene text to the first finished frame, pipeline creation included.
    pub first_frame_ms: f64,
    /// Field evaluations a pixel, the cone pre-pass's shared out.
    pub evaluations_per_pixel: f64,
    /// Primitive formulas and bound tests a pixel, the pre-pass's shared out (null where not
    /// counted).
    pub primitive_evaluations_per_pixel: Option<f64>,
    /// The scene's primitives.
    pub primitives: u64,
    /// Whether the field was evaluated pruned.
    pub pruned: bool,
    /// Pixels whose loops the GPU's driver ended early, so that they are wrong (llvmpipe's
    /// limit of 65,535 loop iterations a SIMD vector of invocations; 0 on the CPU).
    pub loops_cut: u64,
}

impl Stats {
    /// The figures of a CPU `render` (full records: the counts need them) of `view` of
    /// `program`; no times yet.
    pub fn of_render(program: &Program, view: &View, render: &Render, adapter: &str) -> Stats {
        Stats {
            evaluations_per_pixel: render.evaluations_per_pixel(),
            primitive_evaluations_per_pixel: render.primitive_evaluations_per_pixel(),
            pruned: render.pruned,
            loops_cut: render.loops_cut.len() as u64,
            ..Stats::empty(program, view, adapter)
        }
    }

    /// The figures of a counted GPU `picture` of `view` of `program`, by a kernel that
    /// `pruned` or not; no times but its GPU ms (which its counters are part of).
    pub fn of_picture(
        program: &Program,
        view: &View,
        picture: &GpuPicture,
        pruned: bool,
        adapter: &str,
    ) -> Stats {
        let costs = picture.costs;
        Stats {
            gpu_ms: Some(picture.timing.ms),
            evaluations_per_pixel: costs.map_or(f64::NAN, |c| c.evaluations_per_pixel()),
            primitive_evaluations_per_pixel: costs.map(|c| c.primitive_evaluations_per_pixel()),
            pruned,
            loops_cut: costs.map_or(0, |c| c.loops_cut),
            ..Stats::empty(program, view, adapter)
        }
    }

    fn empty(program: &Program, view: &View, adapter: &str) -> Stats {
        Stats {
            adapter: adapter.to_string(),
            width: view.width,
            height: view.height,
            method: view.settings.method.name(),
            gpu_ms: None,
            wgsl_ms: 0.0,
            first_frame_ms: 0.0,
            evaluations_per_pixel: 0.0,
            primitive_evaluations_per_pixel: None,
            primitives: program.primitives(),
            pruned: false,
            loops_cut: 0,
        }
    }

    /// Prints the figures on stderr, one a line; writes them to `json` if given.
    pub fn report(&self, json: Option<&Path>) -> Result<(), Failure> {
        let gpu = self
            .gpu_ms
            .map_or("none (CPU)".to_string(), |ms| format!("{ms:.3} ms"));
        eprintln!(
            "stats: {} x {} on {}, method {}\n\
             stats:   GPU frame {gpu}; scene to validated WGSL {:.1} ms; scene to first frame {:.1} ms\n\
             stats:   {:.2} evaluations a pixel; {} primitive evaluations a pixel of {} primitives ({})",
            self.width,
            self.height,
            self.adapter,
            self.method,
            self.wgsl_ms,
            self.first_frame_ms,
            self.evaluations_per_pixel,
            self.primitive_evaluations_per_pixel
                .map_or("uncounted".to_string(), |n| format!("{n:.1}")),
            self.primitives,
            if self.pruned { "pruned" } else { "not pruned" },
        );
        if self.loops_cut > 0 {
            eprintln!(
                "stats:   warning: the driver ended the loops of {} pixels early, so they are wrong \
                 ({}, which long walks of big pruned groups or a large step budget reach)",
                self.loops_cut,
                sdf_runtime::gpu::LOOP_LIMIT
            );
        }
        if let Some(path) = json {
            let mut text = serde_json::to_string_pretty(self)
                .map_err(|e| Failure::runtime(format!("cannot write the stats: {e}")))?;
            text.push('\n');
            write_atomically(path, text.as_bytes())?;
        }
        Ok(())
    }
}
