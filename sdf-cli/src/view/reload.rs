//! Hot reload and recompiling, off the window's thread: a watcher of the scene file's folder
//! (editors save by writing a new file and renaming it over the old), and a builder thread
//! that parses, lowers and compiles a scene into a ready renderer while the window keeps
//! drawing the old one.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Instant;

use notify::Watcher;
use sdf_runtime::dsl::{Program, Scene};
use sdf_runtime::gpu::{Gpu, GpuError, Output, Renderer};
use sdf_runtime::march::{Lighting, Method, Picture};

use crate::options::{parse, read_scene};

/// The window's renderer of `program`, its picture stage compiled for `picture`.
pub fn window_renderer(
    gpu: &'static Gpu,
    program: &Program,
    prune: bool,
    (lighting, method): (Lighting, Method),
    picture: Picture,
) -> Result<Renderer<'static>, GpuError> {
    let mut renderer = gpu.renderer(&gpu.kernel_program(program, prune), &lighting, method)?;
    renderer.compile(Output::Picture(picture))?;
    Ok(renderer)
}

/// What the builder is asked to build.
pub struct Job {
    /// A new scene from the file, or the current one again (for another lighting or method).
    pub scene: Source,
    /// The lighting and method to compile for; `None` (a save, from the watcher) for those
    /// of the builder's last job.
    pub settings: Option<(Lighting, Method)>,
    /// When the change that asked for it happened (a save, a key).
    pub since: Instant,
}

pub enum Source {
    File(PathBuf),
    Same(Box<(Scene, Program)>),
}

/// A renderer compiled and ready to draw, with its scene.
pub struct Built {
    pub scene: Scene,
    pub program: Program,
    pub renderer: Renderer<'static>,
    pub lighting: Lighting,
    pub method: Method,
    /// Whether the scene came from the file (a reload), not a change of lighting or method.
    pub reloaded: bool,
    pub since: Instant,
    /// How long parsing, lowering and compiling took.
    pub build_ms: f64,
}

/// What the builder and the watcher tell the window.
pub enum Event {
    /// The scene file changed.
    FileChanged,
    Built(Box<Built>),
    /// The file's text is the text last built (a save that changed nothing, or one save
    /// seen twice): nothing was compiled.
    Unchanged,
    /// The scene or its kernel failed: the message, with line, column and caret.
    Failed(String),
}

/// Starts the builder thread, compiling for `settings` until a job says otherwise; each
/// result goes to `tell`.
pub fn builder(
    gpu: &'static Gpu,
    mut settings: (Lighting, Method),
    prune: bool,
    tell: impl Fn(Event) + Send + 'static,
) -> mpsc::Sender<Job> {
    let (jobs, inbox) = mpsc::channel::<Job>();
    std::thread::spawn(move || {
        // The text of the file as last read, to build a save only once.
        let mut last_text: Option<String> = None;
        while let Ok(mut job) = inbox.recv() {
            // Only the newest job is built, with the newest settings; a save among the jobs
            // it replaces is read, not the scene a later job carried.
            let mut saved = None;
            loop {
                settings = job.settings.unwrap_or(settings);
                if let Source::File(path) = &job.scene {
                    saved = Some(path.clone());
                }
                match inbox.try_recv() {
                    Ok(newer) => job = newer,
                    Err(_) => break,
                }
            }
            if let Some(path) = saved {
                job.scene = Source::File(path);
            }
            tell(match build(gpu, job, settings, prune, &mut last_text) {
                Ok(Some(built)) => Event::Built(Box::new(built)),
                Ok(None) => Event::Unchanged,
                Err(message) => Event::Failed(message),
            });
        }
    });
    jobs
}

/// Builds `job` for `(lighting, method)`; `None` for a file whose text is `last_text`.
fn build(
    gpu: &'static Gpu,
    job: Job,
    (lighting, method): (Lighting, Method),
    prune: bool,
    last_text: &mut Option<String>,
) -> Result<Option<Built>, String> {
    let start = Instant::now();
    let reloaded = matches!(job.scene, Source::File(_));
    let (scene, program) = match job.scene {
        Source::File(path) => {
            let text = read_scene(&path).map_err(|f| f.message)?;
            if last_text.as_ref() == Some(&text) {
                return Ok(None);
            }
            *last_text = Some(text.clone());
            parse(&path.display().to_string(), &text).map_err(|f| f.message)?
        }
        Source::Same(pair) => *pair,
    };
    let renderer = window_renderer(gpu, &program, prune, (lighting, method), Picture::Color)
        .map_err(|e| format!("error: {e}"))?;
    Ok(Some(Built {
        scene,
        program,
        renderer,
        lighting,
        method,
        reloaded,
        since: job.since,
        build_ms: start.elapsed().as_secs_f64() * 1e3,
    }))
}

/// Watches the folder of `file`: every change to `file` itself (written in place, created,
/// or renamed onto it) goes straight to the builder as a job, and is told. The watcher stops
/// when the returned value is dropped.
pub fn watch(
    file: &Path,
    jobs: mpsc::Sender<Job>,
    tell: impl Fn(Event) + Send + 'static,
) -> notify::Result<notify::RecommendedWatcher> {
    let file = std::path::absolute(file)?;
    let folder = file.parent().map(Path::to_path_buf).unwrap_or_default();
    let name = file.file_name().map(|n| n.to_os_string());
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        let Ok(event) = event else { return };
        let ours = event
            .paths
            .iter()
            .any(|p| p.file_name().map(|n| n.to_os_string()) == name);
        let writes = matches!(
            event.kind,
            notify::EventKind::Create(_) | notify::EventKind::Modify(_)
        );
        if ours && writes {
            let since = Instant::now();
            let job = Job {
                scene: Source::File(file.clone()),
                settings: None,
                since,
            };
            if jobs.send(job).is_ok() {
                tell(Event::FileChanged);
            }
        }
    })?;
    watcher.watch(&folder, notify::RecursiveMode::NonRecursive)?;
    Ok(watcher)
}
