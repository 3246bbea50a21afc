//! Timing several kernels fairly (shared by `benches/kernel.rs` and `examples/loop_costs.rs`,
//! as a module of each): blocks of frames submitted back to back, so that the card stays at
//! its clock, the blocks alternated across the kernels, so that clock and thermal drift fall
//! on all alike, and the timestamps read after each block.

use sdf_runtime::gpu::{Output, Renderer};
use sdf_runtime::march::View;

/// One kernel to time: the renderer, its view and what its frames write.
pub struct Run<'g> {
    pub renderer: Renderer<'g>,
    pub view: View,
    pub output: Output,
}

/// One kernel's timing.
pub struct Timed {
    /// The median GPU ms over every timed frame.
    pub median_ms: f64,
    /// The mean wall-clock ms per frame over the blocks.
    pub wall_ms: f64,
    /// Mean evaluations per pixel (the pre-pass's shared out), from one frame of records.
    pub evaluations_per_pixel: f64,
}

/// Times each run in `rounds` rounds of one block of `block` frames each (every block after
/// a warm-up as long, inside [`Renderer::time`]).
pub fn interleaved(runs: &mut [Run], rounds: usize, block: usize) -> Vec<Timed> {
    let mut ms = vec![Vec::new(); runs.len()];
    let mut wall = vec![0.0; runs.len()];
    for _ in 0..rounds.max(1) {
        for (k, run) in runs.iter_mut().enumerate() {
            let times = run
                .renderer
                .time(&run.view, run.output, block)
                .expect("the kernel renders");
            ms[k].extend(times.gpu_ms);
            wall[k] += times.wall_ms / rounds.max(1) as f64;
        }
    }
    runs.iter_mut()
        .zip(ms)
        .zip(wall)
        .map(|((run, mut ms), wall_ms)| {
            ms.sort_by(f64::total_cmp);
            let records = run.renderer.render(&run.view).expect("the kernel renders");
            Timed {
                median_ms: ms[ms.len() / 2],
                wall_ms,
                evaluations_per_pixel: records.render.evaluations_per_pixel(),
            }
        })
        .collect()
}
