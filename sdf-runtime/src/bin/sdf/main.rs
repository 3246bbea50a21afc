//! The `sdf` command-line tool: render, emit standalone shaders, trace a ray, cross-check.
//!
//! Exit codes: 0 success, 1 a failed check, 2 bad input (scene errors, bad options, a
//! degenerate camera), 3 a GPU or runtime failure; each failure prints a one-line cause.

mod bench;
mod check;
mod emit;
mod files;
mod html;
mod options;
mod render;
mod stress;
mod svg;
mod trace;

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
}

/// A failure with its exit code.
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    pub fn bad_input(message: impl std::fmt::Display) -> Failure {
        Failure {
            code: 2,
            message: format!("error: {message}"),
        }
    }
    pub fn runtime(message: impl std::fmt::Display) -> Failure {
        Failure {
            code: 3,
            message: format!("error: {message}"),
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

impl From<sdf_runtime::dsl::march::ViewError> for Failure {
    fn from(e: sdf_runtime::dsl::march::ViewError) -> Failure {
        Failure::bad_input(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render::run(args),
        Command::Emit(args) => emit::run(args),
        Command::Trace(args) => trace::run(args),
        Command::Check(args) => check::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Stress(args) => stress::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.message.trim_end());
            ExitCode::from(f.code)
        }
    }
}
