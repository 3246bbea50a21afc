//! Timing several kernels fairly: frames interleaved across them, so that clock and thermal
//! drift fall on all alike (shared by `benches/kernel.rs` and `examples/loop_costs.rs`, as a
//! module of each).

use sdf_runtime::gpu::{GpuRender, Renderer};
use sdf_runtime::march::View;

/// Frames rendered before timing starts.
const WARM_UP: usize = 2;

/// One kernel's timing: the median GPU ms of its frames, and its last frame.
pub struct Timed {
    pub median_ms: f64,
    pub last: GpuRender,
}

impl Timed {
    /// Mean evaluations per pixel of the last frame.
    pub fn evaluations_per_pixel(&self) -> f64 {
        let pixels = &self.last.render.pixels;
        pixels.iter().map(|p| p.evaluations as f64).sum::<f64>() / pixels.len() as f64
    }
}

/// Renders each `(renderer, view)` in turn, `frames` rounds after the warm-up.
pub fn interleaved(runs: &[(&Renderer, &View)], frames: usize) -> Vec<Timed> {
    let mut ms = vec![Vec::new(); runs.len()];
    let mut last = Vec::new();
    for round in 0..WARM_UP + frames.max(1) {
        last.clear();
        for (k, (renderer, view)) in runs.iter().enumerate() {
            let frame = renderer.render(view).expect("the kernel renders");
            if round >= WARM_UP {
                ms[k].push(frame.timing.ms);
            }
            last.push(frame);
        }
    }
    ms.into_iter()
        .zip(last)
        .map(|(mut ms, last)| {
            ms.sort_by(f64::total_cmp);
            Timed {
                median_ms: ms[ms.len() / 2],
                last,
            }
        })
        .collect()
}
