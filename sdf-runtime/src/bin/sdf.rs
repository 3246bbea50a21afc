//! The `sdf` command-line tool: render a scene on the CPU, or emit its WGSL.
//!
//! Exit codes: 0 success, 2 bad input (scene errors, bad options), 3 a runtime failure.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use glam::Vec3;
use sdf_dsl::march::{self, Lighting, MarchSettings, Picture, Shading, View};
use sdf_dsl::syntax::render_error;
use sdf_dsl::{Camera, Program, Scene};

/// Largest image side accepted.
const MAX_SIDE: u32 = 16384;

#[derive(Parser)]
#[command(
    name = "sdf",
    version,
    about = "Compile signed distance function scenes to WGSL and render them"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (on the CPU).
    Render {
        /// A `.sdf` scene file; without one, the chapter's unit sphere.
        scene: Option<PathBuf>,
        #[arg(short, long, default_value = "out.png")]
        output: PathBuf,
        #[arg(long, value_enum, default_value_t = ViewKind::Shaded)]
        view: ViewKind,
        #[command(flatten)]
        common: Common,
    },
    /// Print the scene's WGSL functions (validated by naga).
    Emit {
        scene: Option<PathBuf>,
        /// Write to this file instead of standard output.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Put in front of every generated name.
        #[arg(long, default_value = "")]
        prefix: String,
        /// Also emit the forward-mode gradient function.
        #[arg(long)]
        gradient: bool,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ViewKind {
    Shaded,
    Basic,
    Depth,
    Normal,
    Steps,
    Outcome,
}

impl ViewKind {
    fn picture(self) -> Picture {
        match self {
            ViewKind::Shaded | ViewKind::Basic => Picture::Color,
            ViewKind::Depth => Picture::Depth,
            ViewKind::Normal => Picture::Normal,
            ViewKind::Steps => Picture::Steps,
            ViewKind::Outcome => Picture::Outcome,
        }
    }
}

#[derive(clap::Args)]
struct Common {
    #[arg(long, default_value_t = 800)]
    width: u32,
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Camera position X,Y,Z (default: the scene's camera, else 0,0,-3).
    #[arg(long, value_parser = parse_vec3)]
    camera: Option<Vec3>,
    #[arg(long, value_parser = parse_vec3)]
    look_at: Option<Vec3>,
    #[arg(long)]
    zoom: Option<f32>,
    /// Direction towards the light X,Y,Z.
    #[arg(long, value_parser = parse_vec3)]
    light: Option<Vec3>,
    #[arg(long, default_value_t = 100)]
    max_steps: u32,
    #[arg(long, default_value_t = 0.001)]
    eps: f32,
    #[arg(long, default_value_t = 100.0)]
    max_dist: f32,
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    let values: Result<Vec<f32>, _> = parts.iter().map(|p| p.trim().parse::<f32>()).collect();
    match values {
        Ok(v) if v.len() == 3 && v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(v[0], v[1], v[2])),
        _ => Err(format!("expected three finite numbers X,Y,Z, got `{s}`")),
    }
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

fn bad_input(message: impl Into<String>) -> Failure {
    Failure {
        code: 2,
        message: message.into(),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.message.trim_end());
            ExitCode::from(f.code)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Render {
            scene,
            output,
            view,
            common,
        } => {
            let (scene, program) = load(scene.as_deref())?;
            let picture = view.picture();
            let view = view_of(&scene, view, &common)?;
            let image = march::render::<f32>(&program, &view)
                .map_err(|e| bad_input(format!("error: {e}")))?;
            let rgb = image.rgb8(picture, view.settings.max_steps);
            let png =
                image::RgbImage::from_raw(image.width, image.height, rgb).ok_or_else(|| {
                    Failure {
                        code: 3,
                        message: "the rendered image has the wrong size".into(),
                    }
                })?;
            let mut bytes = Vec::new();
            png.write_to(
                &mut std::io::Cursor::new(&mut bytes),
                image::ImageFormat::Png,
            )
            .map_err(|e| Failure {
                code: 3,
                message: format!("cannot encode the PNG: {e}"),
            })?;
            write_atomically(&output, &bytes)?;
            eprintln!(
                "wrote {} ({}x{}, CPU)",
                output.display(),
                view.width,
                view.height
            );
            Ok(())
        }
        Command::Emit {
            scene,
            output,
            prefix,
            gradient,
        } => {
            let (_, program) = load(scene.as_deref())?;
            let options = sdf_codegen::WgslOptions {
                prefix,
                gradient,
                ..Default::default()
            };
            let wgsl = sdf_codegen::emit_scene(&program, &options).map_err(|e| match e {
                sdf_codegen::CodegenError::BadPrefix(_) => bad_input(format!("error: {e}")),
                other => Failure {
                    code: 3,
                    message: format!("error: {other}"),
                },
            })?;
            match output {
                Some(path) => write_atomically(&path, wgsl.source.as_bytes()),
                None => {
                    print!("{}", wgsl.source);
                    Ok(())
                }
            }
        }
    }
}

/// Reads, parses and lowers a scene; errors show the line and a caret.
fn load(path: Option<&Path>) -> Result<(Scene, Program), Failure> {
    let (name, source) = match path {
        None => (
            "<default scene>".to_string(),
            sdf_runtime::DEFAULT_SCENE.to_string(),
        ),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| bad_input(format!("error: cannot read {}: {e}", p.display())))?;
            (p.display().to_string(), text)
        }
    };
    let scene = sdf_dsl::parse_scene(&source)
        .map_err(|e| bad_input(render_error(&name, &source, e.span, &e.message)))?;
    let program = sdf_dsl::lower(&scene.shape)
        .map_err(|e| bad_input(render_error(&name, &source, e.span, &e.message)))?;
    Ok((scene, program))
}

fn view_of(scene: &Scene, kind: ViewKind, c: &Common) -> Result<View, Failure> {
    for (what, side) in [("width", c.width), ("height", c.height)] {
        if side == 0 || side > MAX_SIDE {
            return Err(bad_input(format!(
                "error: --{what} must be between 1 and {MAX_SIDE}, got {side}"
            )));
        }
    }
    if !(c.eps > 0.0 && c.eps.is_finite() && c.max_dist > 0.0 && c.max_dist.is_finite()) {
        return Err(bad_input(
            "error: --eps and --max-dist must be positive and finite",
        ));
    }
    let base = scene.camera.unwrap_or_default();
    let camera = Camera {
        position: c.camera.unwrap_or(base.position),
        look_at: c.look_at.unwrap_or(base.look_at),
        zoom: c.zoom.unwrap_or(base.zoom),
    };
    camera
        .validate()
        .map_err(|why| bad_input(format!("error: {why}")))?;
    let light = c.light.or(scene.light).unwrap_or_else(march::default_light);
    if light.length() == 0.0 {
        return Err(bad_input("error: --light must not be zero"));
    }
    Ok(View {
        camera,
        light,
        settings: MarchSettings {
            max_steps: c.max_steps,
            epsilon: c.eps,
            max_dist: c.max_dist,
        },
        lighting: Lighting {
            shading: match kind {
                ViewKind::Basic => Shading::Basic,
                _ => Shading::Shaded,
            },
            ..Lighting::default()
        },
        width: c.width,
        height: c.height,
        params: Vec::new(),
    })
}

/// Writes a file through a temporary file and a rename, so no half-written output remains.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| bad_input(format!("error: {} is not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let fail = |e: std::io::Error| Failure {
        code: 3,
        message: format!("error: cannot write {}: {e}", path.display()),
    };
    std::fs::write(&tmp, bytes).map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e)
    })
}
