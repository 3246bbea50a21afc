//! The `sdf` command-line tool: render, emit standalone shaders, trace a ray, cross-check.
//!
//! Exit codes ([`exit`]): 0 success, 1 a failed check, 2 bad input (scene errors, bad
//! options, a degenerate camera), 3 a GPU or runtime failure; each failure prints a one-line
//! cause.

mod bench;
mod chart;
mod check;
mod emit;
mod files;
mod html;
mod memory;
mod options;
mod render;
mod stats;
mod stress;
mod svg;
mod trace;
mod view;
mod xdg;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "sdf",
    version,
    about = "Compile signed distance function scenes to WGSL, render, trace and cross-check them"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (on the GPU, or the CPU mirror).
    Render(render::Args),
    /// Write the scene as a validated shader: a compute kernel, a fragment shader, or only its
    /// functions, in WGSL or (through naga) GLSL, SPIR-V, MSL or HLSL; or a WebGPU page.
    Emit(emit::Args),
    /// March one ray and print every step, as the chapter shows it.
    Trace(trace::Args),
    /// Render on the GPU and on the CPU and compare them pixel by pixel.
    Check(check::Args),
    /// Sweep every marching method over epsilon and step budget: error against cost.
    Bench(bench::Args),
    /// Run the hard cases with each method against ground truth.
    Stress(stress::Args),
    /// Open a live window on a scene: hot reload, orbit, parameter sliders, every view.
    View(view::Args),
}

/// The exit codes, the only place they are written.
pub mod exit {
    /// Everything asked for was done (and every check passed).
    pub const SUCCESS: u8 = 0;
    /// A check ran and failed: `sdf check` found unexplained pixels, or `sdf stress` found the
    /// default method short of a goal.
    pub const FAILED_CHECK: u8 = 1;
    /// Bad input: a scene error, a bad option or value, a degenerate camera.
    pub const BAD_INPUT: u8 = 2;
    /// A GPU or runtime failure: no adapter where one was demanded, a lost device, a file
    /// that cannot be written.
    pub const RUNTIME: u8 = 3;
}

/// A failure with its exit code.
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    pub fn bad_input(message: impl std::fmt::Display) -> Failure {
        Failure {
            code: exit::BAD_INPUT,
            message: format!("error: {message}"),
        }
    }
    pub fn runtime(message: impl std::fmt::Display) -> Failure {
        Failure {
            code: exit::RUNTIME,
            message: format!("error: {message}"),
        }
    }
    pub fn failed_check(message: impl std::fmt::Display) -> Failure {
        Failure {
            code: exit::FAILED_CHECK,
            message: message.to_string(),
        }
    }
}

impl From<sdf_runtime::gpu::GpuError> for Failure {
    fn from(e: sdf_runtime::gpu::GpuError) -> Failure {
        match e {
            sdf_runtime::gpu::GpuError::View(v) => Failure::bad_input(v),
            other => Failure::runtime(other),
        }
    }
}

impl From<sdf_runtime::march::ViewError> for Failure {
    fn from(e: sdf_runtime::march::ViewError) -> Failure {
        Failure::bad_input(e)
    }
}

fn main() -> ExitCode {
    // First, while this is the only thread and before any wgpu instance exists.
    xdg::ensure_runtime_dir();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and --version go to standard output and succeed; usage errors are bad
            // input.
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                exit::BAD_INPUT
            } else {
                exit::SUCCESS
            });
        }
    };
    let result = match cli.command {
        Command::Render(args) => render::run(args),
        Command::Emit(args) => emit::run(args),
        Command::Trace(args) => trace::run(args),
        Command::Check(args) => check::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Stress(args) => stress::run(args),
        Command::View(args) => view::run(args),
    };
    match result {
        Ok(()) => ExitCode::from(exit::SUCCESS),
        Err(f) => {
            eprintln!("{}", f.message.trim_end());
            ExitCode::from(f.code)
        }
    }
}
