//! `sdf emit`: the scene as a validated shader, in WGSL or another language, or a page.

use std::path::PathBuf;

use clap::ValueEnum;
use sdf_runtime::codegen::kernel::{KernelOptions, Stage, emit_kernel};
use sdf_runtime::codegen::translate::{EntryStage, Lang, translate};
use sdf_runtime::codegen::{CodegenError, WgslOptions, emit_scene};
use sdf_runtime::gpu::PruneFrom;

use crate::files::write_atomically;
use crate::options::{Common, load};
use crate::{Failure, html};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StageKind {
    /// A complete raymarch compute kernel writing every pixel's full record.
    Compute,
    /// The same kernel writing the 8-bit RGBA picture (`--view`'s kinds by a uniform).
    Picture,
    /// A vertex + fragment pair drawing a full-screen triangle.
    Fragment,
    /// Only the scene's functions, to include in one's own shader.
    Sdf,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LangKind {
    Wgsl,
    Glsl,
    Spv,
    Msl,
    Hlsl,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EntryKind {
    Main,
    Prepass,
}

#[derive(clap::Args)]
pub struct Args {
    scene: Option<PathBuf>,
    /// Write here instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = StageKind::Sdf)]
    stage: StageKind,
    /// The language, translated from the validated WGSL by naga (GLSL writes the compute or
    /// the fragment shader; the vertex shader is the three-line full-screen triangle).
    #[arg(long, value_enum, default_value_t = LangKind::Wgsl)]
    lang: LangKind,
    /// The entry point that GLSL writes of a compute or picture kernel (GLSL holds one):
    /// `main`, the pixels, or `prepass`, the cone pre-pass of the methods that have it,
    /// dispatched first. The other languages write both.
    #[arg(long, value_enum, default_value_t = EntryKind::Main)]
    entry: EntryKind,
    /// Put in front of every generated name (`--stage sdf` only).
    #[arg(long, default_value = "")]
    prefix: String,
    /// Also emit the forward-mode gradient function (`--stage sdf` only).
    #[arg(long)]
    gradient: bool,
    /// Leave out the cost counters (`--stage compute` or `picture`): the kernel's evaluations
    /// and primitive evaluations read 0, and it runs faster where the scene prunes, as the
    /// runtime's kernel does for every frame that it does not count.
    #[arg(long)]
    no_counters: bool,
    /// Write a self-contained WebGPU page running the fragment shader, with orbit controls.
    #[arg(long)]
    html: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

fn codegen_failure(e: CodegenError) -> Failure {
    match e {
        CodegenError::BadPrefix(_) => Failure::bad_input(e),
        other => Failure::runtime(other),
    }
}

pub fn run(args: Args) -> Result<(), Failure> {
    let (name, scene, program) = load(args.scene.as_deref())?;
    let view = args.common.view(&scene, &program)?;
    // The shaders carry every group pruned, unless the options say otherwise.
    let program = match args.common.prune_from {
        _ if !view.settings.prune => program.without_groups(),
        Some(n) => program.with_groups_where(|g| PruneFrom::all(n as usize).prunes(g)),
        None => program,
    };
    if args.stage != StageKind::Sdf && (!args.prefix.is_empty() || args.gradient) {
        return Err(Failure::bad_input(
            "--prefix and --gradient apply to --stage sdf (the kernels name the scene's functions scene_*)",
        ));
    }
    if args.no_counters && !matches!(args.stage, StageKind::Compute | StageKind::Picture) {
        return Err(Failure::bad_input(
            "--no-counters applies to --stage compute and picture (the fragment stage and the scene's functions count nothing)",
        ));
    }
    let kernel = |stage| {
        emit_kernel(
            &program,
            &KernelOptions {
                lighting: view.lighting,
                method: view.settings.method,
                stage,
                // The runtime's compute, picture and trace kernels count their costs (their
                // records and the picture's sums say so) but where asked not to; the fragment
                // stage has no records.
                counts: stage != Stage::Fragment && !args.no_counters,
            },
        )
        .map(|k| k.source)
        .map_err(codegen_failure)
    };
    let wgsl = match args.stage {
        StageKind::Compute => kernel(Stage::Compute)?,
        StageKind::Picture => kernel(Stage::Picture)?,
        StageKind::Fragment => kernel(Stage::Fragment)?,
        StageKind::Sdf => {
            let options = WgslOptions {
                prefix: args.prefix.clone(),
                gradient: args.gradient,
                ..WgslOptions::default()
            };
            emit_scene(&program, &options)
                .map_err(codegen_failure)?
                .source
        }
    };
    let lang = match args.lang {
        LangKind::Wgsl => Lang::Wgsl,
        LangKind::Glsl => Lang::Glsl,
        LangKind::Spv => Lang::Spv,
        LangKind::Msl => Lang::Msl,
        LangKind::Hlsl => Lang::Hlsl,
    };
    if args.entry == EntryKind::Prepass {
        if lang != Lang::Glsl || !matches!(args.stage, StageKind::Compute | StageKind::Picture) {
            return Err(Failure::bad_input(
                "--entry applies to --lang glsl with --stage compute or picture (the other languages write every entry point)",
            ));
        }
        if !view.settings.method.refines() {
            return Err(Failure::bad_input(format!(
                "--entry prepass: --method {} has no cone pre-pass",
                view.settings.method.name()
            )));
        }
    }
    let entry = match args.stage {
        StageKind::Compute | StageKind::Picture => Some((
            match args.entry {
                EntryKind::Main => "main",
                EntryKind::Prepass => "prepass",
            },
            EntryStage::Compute,
        )),
        StageKind::Fragment => Some(("fs_main", EntryStage::Fragment)),
        StageKind::Sdf if lang != Lang::Wgsl => {
            return Err(Failure::bad_input(
                "--lang other than wgsl needs --stage compute, picture or fragment (a module of functions has no entry point to translate)",
            ));
        }
        StageKind::Sdf => None,
    };
    let bytes = translate(&wgsl, lang, entry).map_err(codegen_failure)?;
    if let Some(page) = &args.html {
        let fragment = emit_kernel(
            &program,
            &KernelOptions {
                lighting: view.lighting,
                method: view.settings.method,
                stage: Stage::Fragment,
                counts: false,
            },
        )
        .map_err(codegen_failure)?;
        // (The fragment stage starts every ray at the camera: no cone pre-pass.)
        let marching = sdf_runtime::march::Marching {
            prepass: false,
            ..sdf_runtime::march::Marching::new(&program, &view)
        };
        write_atomically(
            page,
            html::page(&name, &fragment, &view, &marching).as_bytes(),
        )?;
    }
    match &args.output {
        Some(path) => write_atomically(path, &bytes),
        None if args.html.is_some() => Ok(()),
        None => {
            use std::io::Write;
            std::io::stdout()
                .write_all(&bytes)
                .map_err(|e| Failure::runtime(format!("cannot write to standard output: {e}")))
        }
    }
}
