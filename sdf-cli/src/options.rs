//! The options every command shares, and what they turn into: the scene, its Program, the
//! View and the backend.

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use glam::Vec3;
use sdf_runtime::dsl::syntax::render_error;
use sdf_runtime::dsl::{Camera, Program, Scene};
use sdf_runtime::gpu::{Gpu, GpuError, PruneFrom};
use sdf_runtime::march::{self, Lighting, MarchSettings, Method, NormalMethod, Shadows, View};

use crate::{Failure, exit};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendKind {
    Gpu,
    Cpu,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Normals {
    Central,
    Tetrahedron,
    Gradient,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShadowKind {
    Off,
    Hard,
    Soft,
}

/// COMMON: one options struct for every command, so that any rendered pixel can be re-traced
/// and re-checked with the same settings.
///
/// Every numeric option accepts a leading minus sign (`allow_negative_numbers`), so that
/// `--width -5` or `--eps -1` reaches the check of its value instead of being taken for a flag.
#[derive(clap::Args, Clone, Debug)]
pub struct Common {
    /// Image width in pixels (1 to 16384).
    #[arg(long, default_value_t = 800, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(march::MAX_SIDE)))]
    pub width: u32,
    /// Image height in pixels (1 to 16384).
    #[arg(long, default_value_t = 600, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(march::MAX_SIDE)))]
    pub height: u32,
    /// Where to run: the GPU, or the CPU mirror. Without it, the GPU when there is one, else
    /// the CPU (with a note).
    #[arg(long, value_enum)]
    pub backend: Option<BackendKind>,
    /// Camera position X,Y,Z (default: the scene's camera, else 0,0,-3).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera: Option<Vec3>,
    /// The point the camera looks at, X,Y,Z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub look_at: Option<Vec3>,
    /// The chapter's zoom (higher is narrower).
    #[arg(long, allow_negative_numbers = true)]
    pub zoom: Option<f32>,
    /// Direction towards the light X,Y,Z (default: the scene's, else 1,1,-1).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light: Option<Vec3>,
    /// The marching method: `adaptive` (over-relaxed by a factor chosen per step),
    /// `relaxed` (by a constant 1.6) or `sphere` (the chapter's loop). The first two scale
    /// steps by the Lipschitz bound where needed, stop at the pixel footprint and refine.
    #[arg(long, default_value = "adaptive")]
    pub method: String,
    /// Start every ray at the camera, without the cone pre-pass of `adaptive` and `relaxed`
    /// (one cone per 8 x 8 pixels, marched first; the chapter's loop never has it).
    #[arg(long)]
    pub no_prepass: bool,
    /// Evaluate every primitive at every step: no pruning of unions by their members'
    /// bounds (the pictures are the same bit for bit; for comparisons).
    #[arg(long)]
    pub no_prune: bool,
    /// On the GPU and in `emit`, prune every group of at least N members (default: the
    /// adapter's: on a GPU 192 members of a union and 512 of a smooth union; on a CPU adapter
    /// such as lavapipe 4,096, and 512 for smooth unions of exact members); the CPU mirror
    /// prunes every group. For comparisons: the pictures are the same bit for bit.
    #[arg(long, value_name = "N", conflicts_with = "no_prune",
          value_parser = clap::value_parser!(u32).range(1..))]
    pub prune_from: Option<u32>,
    /// The step budget of a ray (1 to 1000000).
    #[arg(long, default_value_t = 100, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(march::MAX_STEPS)))]
    pub max_steps: u32,
    /// Hit when the distance falls below this.
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    pub eps: f32,
    /// Miss when t exceeds this.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub max_dist: f32,
    /// Set a scene parameter: NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub params: Vec<String>,
    /// How shading normals are computed.
    #[arg(long, value_enum, default_value_t = Normals::Central)]
    pub normals: Normals,
    #[arg(long, value_enum, default_value_t = ShadowKind::Off)]
    pub shadows: ShadowKind,
    /// Ambient occlusion.
    #[arg(long)]
    pub ao: bool,
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let values: Result<Vec<f32>, _> = s.split(',').map(|p| p.trim().parse::<f32>()).collect();
    match values {
        Ok(v) if v.len() == 3 && v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(v[0], v[1], v[2])),
        _ => Err(format!("expected three finite numbers X,Y,Z, got `{s}`")),
    }
}

/// The scene file (or the default scene), parsed and lowered; errors with file, line, column
/// and a caret, every fault the parser found.
pub fn load(path: Option<&Path>) -> Result<(String, Scene, Program), Failure> {
    let (name, source) = match path {
        None => (
            "<default scene>".to_string(),
            sdf_runtime::DEFAULT_SCENE.to_string(),
        ),
        Some(p) => (p.display().to_string(), read_scene(p)?),
    };
    let (scene, program) = parse(&name, &source)?;
    Ok((name, scene, program))
}

/// The text of a scene file.
pub fn read_scene(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path)
        .map_err(|e| Failure::bad_input(format!("cannot read {}: {e}", path.display())))
}

/// Scene text named `name` (for its errors), parsed and lowered.
pub fn parse(name: &str, source: &str) -> Result<(Scene, Program), Failure> {
    let scene = sdf_runtime::dsl::syntax::parse_text(source).map_err(|errors| Failure {
        code: exit::BAD_INPUT,
        message: errors
            .iter()
            .map(|e| render_error(name, source, e.span, &e.message))
            .collect::<Vec<_>>()
            .join("\n"),
    })?;
    let program = sdf_runtime::dsl::lower(&scene.shape).map_err(|e| Failure {
        code: exit::BAD_INPUT,
        message: render_error(name, source, e.span, &e.message),
    })?;
    Ok((scene, program))
}

/// A short name of a scene for reports.
pub fn scene_name(path: Option<&PathBuf>) -> String {
    path.and_then(|p| p.file_stem())
        .map_or("default".into(), |s| s.to_string_lossy().into_owned())
}

impl Common {
    /// The defaults, with only a backend choice (for commands without the other options).
    pub fn backend_only(backend: Option<BackendKind>) -> Common {
        use clap::Parser;
        #[derive(Parser)]
        struct Defaults {
            #[command(flatten)]
            common: Common,
        }
        let mut common = Defaults::parse_from(["sdf"]).common;
        common.backend = backend;
        common
    }

    /// The View these options describe for `scene`, checked.
    pub fn view(&self, scene: &Scene, program: &Program) -> Result<View, Failure> {
        let method = parse_method(&self.method)?;
        let base = scene.camera.unwrap_or_default();
        let camera = Camera {
            position: self.camera.unwrap_or(base.position),
            look_at: self.look_at.unwrap_or(base.look_at),
            zoom: self.zoom.unwrap_or(base.zoom),
        };
        let view = View {
            camera,
            light: self
                .light
                .or(scene.light)
                .unwrap_or_else(march::default_light),
            settings: MarchSettings {
                max_steps: self.max_steps,
                epsilon: self.eps,
                max_dist: self.max_dist,
                method,
                prepass: !self.no_prepass,
                prune: !self.no_prune,
            },
            lighting: Lighting {
                normals: match self.normals {
                    Normals::Central => NormalMethod::Central,
                    Normals::Tetrahedron => NormalMethod::Tetrahedron,
                    Normals::Gradient => NormalMethod::Gradient,
                },
                shadows: match self.shadows {
                    ShadowKind::Off => Shadows::Off,
                    ShadowKind::Hard => Shadows::Hard,
                    ShadowKind::Soft => Shadows::Soft,
                },
                occlusion: self.ao,
                ..Lighting::default()
            },
            width: self.width,
            height: self.height,
            params: param_values(program, &self.params)?,
        };
        view.validate_for(program)?;
        Ok(view)
    }

    /// The GPU, if this command should use one: `--backend gpu` insists (no adapter is exit
    /// 3), no `--backend` falls back to the CPU with a note on standard error.
    pub fn gpu(&self) -> Result<Option<Gpu>, Failure> {
        match self.backend {
            Some(BackendKind::Cpu) => Ok(None),
            Some(BackendKind::Gpu) => Ok(Some(self.configured(Gpu::new()?))),
            None => match Gpu::new() {
                Ok(gpu) => Ok(Some(self.configured(gpu))),
                Err(e @ (GpuError::NoAdapter(_) | GpuError::Device(_))) => {
                    eprintln!("note: {e}; using the CPU");
                    Ok(None)
                }
                Err(e) => Err(e.into()),
            },
        }
    }

    /// `gpu` with the options' pruning threshold (`--prune-from`), if given.
    pub fn configured(&self, mut gpu: Gpu) -> Gpu {
        if let Some(n) = self.prune_from {
            gpu.set_prune_from(PruneFrom::all(n as usize));
        }
        gpu
    }
}

/// A `--method` name, or a bad-input error listing the methods.
pub fn parse_method(name: &str) -> Result<Method, Failure> {
    Method::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        Failure::bad_input(format!(
            "unknown --method `{name}`; the methods are: {}",
            names.join(", ")
        ))
    })
}

/// `--param NAME=VALUE` values in `Program::params` order (defaults elsewhere); each must be
/// a finite number within its parameter's range, where the compiler's proofs hold.
pub fn param_values(program: &Program, given: &[String]) -> Result<Vec<f32>, Failure> {
    let params = program.params();
    let mut values: Vec<f32> = params.iter().map(|p| p.default).collect();
    for item in given {
        let Some((name, value)) = item.split_once('=') else {
            return Err(Failure::bad_input(format!(
                "--param expects NAME=VALUE, got `{item}`"
            )));
        };
        let index = params
            .iter()
            .position(|p| p.name == name.trim())
            .ok_or_else(|| {
                let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
                Failure::bad_input(format!(
                    "the scene has no parameter `{}` (its parameters: {})",
                    name.trim(),
                    if names.is_empty() {
                        "none".into()
                    } else {
                        names.join(", ")
                    }
                ))
            })?;
        let param = &params[index];
        let value = match value.trim().parse::<f32>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(Failure::bad_input(format!(
                    "--param {}: `{}` is not a finite number",
                    param.name,
                    value.trim()
                )));
            }
        };
        if param.check(value).is_err() {
            return Err(Failure::bad_input(format!(
                "--param {0}: {value} is outside the range of `{0}`, {1}",
                param.name, param.range
            )));
        }
        values[index] = value;
    }
    Ok(values)
}
