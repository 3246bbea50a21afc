//! What the window shows, apart from the window: the scene, its compiled renderer, the view
//! (camera, parameters, method, lighting), the picture kind, a traced ray; and what turns it
//! into an `sdf render` command line.

use std::path::PathBuf;
use std::time::Instant;

use sdf_runtime::dsl::{Camera, Program, Scene};
use sdf_runtime::gpu::{Gpu, GpuError, Renderer};
use sdf_runtime::march::{self, Lighting, Method, Picture, Trace, View};

use super::reload::{Built, Job, Source, window_renderer};
use crate::Failure;
use crate::options::Common;
use crate::render::ViewKind;
use crate::svg::{CrossSection, cross_section};

/// A ray traced by a click, with its figure.
pub struct Traced {
    pub pixel: (u32, u32),
    pub trace: Trace,
    pub figure: CrossSection,
}

pub struct Session {
    /// The scene's name for messages (its path, or `<default scene>`).
    pub name: String,
    /// The file watched, if any.
    pub path: Option<PathBuf>,
    pub scene: Scene,
    pub program: Program,
    /// The compiled kernel, once the GPU is open.
    pub renderer: Option<Renderer<'static>>,
    /// The lighting and method `renderer` was compiled for: what is drawn until a build for
    /// the view's own arrives.
    compiled: (Lighting, Method),
    /// The pipelines `renderer` had created when last logged.
    pub pipelines_logged: usize,
    pub view: View,
    pub kind: ViewKind,
    /// The options, for the GPU the window opens (`Common::configured`).
    pub common: Common,

    /// The camera the window started with (key `r` returns to it).
    pub home: Camera,
    /// The parameter the keys `-` and `=` change.
    pub selected: usize,
    pub traced: Option<Traced>,
    /// The last error of a reload or rebuild, shown until the next good one.
    pub error: Option<String>,
    /// Whether a build is on its way (its picture not drawn yet).
    pub building: bool,
    /// A reload's save time, until its first picture is drawn.
    pub reload_since: Option<Instant>,
    /// Bumped on every change of the picture, for the sampled figures.
    pub generation: u64,
    pub sampled_evaluations: Option<f64>,
}

impl Session {
    pub fn new(
        name: String,
        path: Option<PathBuf>,
        scene: Scene,
        program: Program,
        common: &Common,
        kind: ViewKind,
    ) -> Result<Session, Failure> {
        let mut view = common.view(&scene, &program)?;
        view.lighting.shading = kind.shading();
        Ok(Session {
            name,
            path,
            scene,
            program,
            renderer: None,
            compiled: (view.lighting, view.settings.method),
            home: view.camera,
            pipelines_logged: 0,
            view,
            kind,
            common: common.clone(),
            selected: 0,
            traced: None,
            error: None,
            building: false,
            reload_since: None,
            generation: 0,
            sampled_evaluations: None,
        })
    }

    /// The view as drawn: the wanted one, with the lighting and method of the kernel there is.
    pub fn drawn_view(&self) -> View {
        let mut view = self.view.clone();
        (view.lighting, view.settings.method) = self.compiled;
        view
    }

    pub fn picture(&self) -> Picture {
        self.kind.picture()
    }

    pub fn method(&self) -> Method {
        self.view.settings.method
    }

    /// Compiles the first renderer, here and now (the window waits for its first picture).
    pub fn compile(&mut self, gpu: &'static Gpu) -> Result<(), GpuError> {
        let start = Instant::now();
        let compiled = (self.view.lighting, self.method());
        let renderer = window_renderer(
            gpu,
            &self.program,
            self.view.settings.prune,
            compiled,
            self.picture(),
        )?;
        self.log_compiled(&renderer, compiled, start.elapsed().as_secs_f64() * 1e3);
        self.renderer = Some(renderer);
        self.compiled = compiled;
        Ok(())
    }

    fn log_compiled(
        &mut self,
        renderer: &Renderer,
        (lighting, method): (Lighting, Method),
        ms: f64,
    ) {
        self.pipelines_logged = renderer.pipelines_created();
        let kernel = format!(
            "the picture kernel, {} method, {:?} shading ({ms:.0} ms)",
            method.name(),
            lighting.shading,
        );
        match renderer.pipelines_created() {
            0 => eprintln!("sdf view: kept a pipeline: {kernel}"),
            _ => eprintln!("sdf view: created a pipeline: {kernel}"),
        }
    }

    /// Logs any pipeline the renderer created while drawing (none should be).
    pub fn log_new_pipelines(&mut self) {
        if let Some(r) = &self.renderer
            && r.pipelines_created() > self.pipelines_logged
        {
            eprintln!(
                "sdf view: created {} pipeline(s) while drawing",
                r.pipelines_created() - self.pipelines_logged
            );
            self.pipelines_logged = r.pipelines_created();
        }
    }

    /// The camera, parameters or picture changed: the figures are stale.
    pub fn changed(&mut self) {
        self.generation += 1;
        self.sampled_evaluations = None;
    }

    /// A job that rebuilds the current scene with the view's lighting and method.
    pub fn rebuild(&mut self) -> Job {
        self.building = true;
        Job {
            scene: Source::Same(Box::new((self.scene.clone(), self.program.clone()))),
            settings: Some(self.wanted()),
            since: Instant::now(),
        }
    }

    /// The lighting and method the view asks for.
    pub fn wanted(&self) -> (Lighting, Method) {
        (self.view.lighting, self.method())
    }

    /// Switches to `kind`; a job if its shading needs another kernel.
    pub fn set_kind(&mut self, kind: ViewKind) -> Option<Job> {
        self.kind = kind;
        self.changed();
        if kind.shading() == self.view.lighting.shading {
            return None;
        }
        self.view.lighting.shading = kind.shading();
        Some(self.rebuild())
    }

    pub fn set_method(&mut self, method: Method) -> Job {
        self.view.settings.method = method;
        self.changed();
        self.rebuild()
    }

    /// The next method in `Method::ALL`.
    pub fn next_method(&self) -> Method {
        let i = Method::ALL.iter().position(|m| *m == self.method());
        Method::ALL[i.map_or(0, |i| (i + 1) % Method::ALL.len())]
    }

    /// Sets parameter `index`, clamped to its range: a uniform written, no kernel compiled.
    pub fn set_param(&mut self, index: usize, value: f32) {
        let Some(p) = self.program.params().get(index) else {
            return;
        };
        let value = value.clamp(p.range.min, p.range.max);
        if self.view.params.len() < self.program.params().len() {
            self.view.params = self.program.params().iter().map(|p| p.default).collect();
        }
        self.view.params[index] = value;
        self.changed();
    }

    /// Moves the selected parameter by `steps` twentieths of its range.
    pub fn nudge_param(&mut self, steps: f32) {
        let Some(p) = self.program.params().get(self.selected) else {
            return;
        };
        let value = self.param_value(self.selected) + steps * (p.range.max - p.range.min) / 20.0;
        self.set_param(self.selected, value);
    }

    pub fn param_value(&self, index: usize) -> f32 {
        self.view
            .params
            .get(index)
            .copied()
            .unwrap_or_else(|| self.program.params()[index].default)
    }

    /// Takes a finished build: its renderer draws from the next frame on. A reload keeps the
    /// camera and the values of parameters that kept their name and whose range holds them.
    pub fn adopt(&mut self, built: Built) {
        self.log_compiled(
            &built.renderer,
            (built.lighting, built.method),
            built.build_ms,
        );
        if built.reloaded {
            let old: Vec<(String, f32)> = self
                .program
                .params()
                .iter()
                .enumerate()
                .map(|(i, p)| (p.name.clone(), self.param_value(i)))
                .collect();
            self.view.params = built
                .program
                .params()
                .iter()
                .map(|p| {
                    old.iter()
                        .find(|(name, v)| *name == p.name && p.check(*v).is_ok())
                        .map_or(p.default, |(_, v)| *v)
                })
                .collect();
            self.selected = self
                .selected
                .min(built.program.params().len().saturating_sub(1));
            self.reload_since = Some(built.since);
            self.traced = None;
        }
        self.scene = built.scene;
        self.program = built.program;
        self.renderer = Some(built.renderer);
        self.compiled = (built.lighting, built.method);
        self.error = None;
        self.building = false;
        self.changed();
    }

    /// A build failed: the last good picture stays, with the error.
    pub fn failed(&mut self, message: String) {
        eprintln!("{}", message.trim_end());
        self.error = Some(message);
        self.building = false;
    }

    /// Traces pixel (x, y) on the CPU mirror, with the figure of its cross-section.
    pub fn trace(&mut self, x: u32, y: u32) {
        let view = self.drawn_view();
        let Ok(trace) = march::trace_pixel::<f32>(&self.program, &view, x, y) else {
            return;
        };
        let figure = cross_section(&self.program, &view, &trace);
        self.traced = Some(Traced {
            pixel: (x, y),
            trace,
            figure,
        });
    }

    /// The `sdf render` command line that draws this view: the camera, the parameters, the
    /// view, the method, and every setting that is not the default. Numbers are written so
    /// that they read back as the same f32.
    pub fn command_line(&self) -> String {
        let v = &self.drawn_view();
        let c = &v.camera;
        let vec3 = |p: glam::Vec3| format!("{},{},{}", p.x, p.y, p.z);
        let mut words = vec!["sdf".to_string(), "render".to_string()];
        if let Some(path) = &self.path {
            words.push(shell_word(&path.display().to_string()));
        }
        words.extend([
            format!("--view {}", self.kind.name()),
            format!("--method {}", v.settings.method.name()),
            format!("--width {} --height {}", v.width, v.height),
            format!("--camera {}", vec3(c.position)),
            format!("--look-at {}", vec3(c.look_at)),
            format!("--zoom {}", c.zoom),
            format!("--light {}", vec3(v.light)),
        ]);
        for (i, p) in self.program.params().iter().enumerate() {
            words.push(format!("--param {}={}", p.name, self.param_value(i)));
        }
        let defaults = View::default();
        let (s, d) = (&v.settings, &defaults.settings);
        if !s.prepass {
            words.push("--no-prepass".into());
        }
        if !s.prune {
            words.push("--no-prune".into());
        }
        if let Some(n) = self.common.prune_from {
            words.push(format!("--prune-from {n}"));
        }
        if s.max_steps != d.max_steps {
            words.push(format!("--max-steps {}", s.max_steps));
        }
        if s.epsilon != d.epsilon {
            words.push(format!("--eps {}", s.epsilon));
        }
        if s.max_dist != d.max_dist {
            words.push(format!("--max-dist {}", s.max_dist));
        }
        let (l, dl) = (&v.lighting, &defaults.lighting);
        if l.normals != dl.normals {
            words.push(format!(
                "--normals {}",
                format!("{:?}", l.normals).to_lowercase()
            ));
        }
        if l.shadows != dl.shadows {
            words.push(format!(
                "--shadows {}",
                format!("{:?}", l.shadows).to_lowercase()
            ));
        }
        if l.occlusion {
            words.push("--ao".into());
        }
        words.join(" ")
    }
}

/// `word` quoted for a POSIX shell where it needs to be.
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./,=:+@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// Evaluations per pixel of `view`, sampled on the CPU mirror at 16 x 12 of its pixels: each
/// pixel's own, and its share of its tile's cone.
pub fn sampled_evaluations(program: &Program, view: &View) -> f64 {
    use march::{Marching, Tapes, constants::PREPASS_TILE, prepass};
    let tapes = Tapes::new(program, view.settings.prune);
    let marching = Marching::new(program, view);
    let mut field = tapes.field::<f32>(&view.params);
    let (nx, ny) = (16u32, 12u32);
    let mut total = 0.0;
    for j in 0..ny {
        for i in 0..nx {
            let x = ((i as f64 + 0.5) * view.width as f64 / nx as f64) as u32;
            let y = ((j as f64 + 0.5) * view.height as f64 / ny as f64) as u32;
            let (_, cone) =
                prepass::pixel_start::<f32>(|p| field.distance(p), view, &marching, x, y);
            let pixel = march::pixel(&mut field, view, &marching, x, y);
            total += pixel.evaluations as f64 + cone as f64 / (PREPASS_TILE * PREPASS_TILE) as f64;
        }
    }
    total / (nx * ny) as f64
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use clap::Parser;
    use sdf_runtime::march::{NormalMethod, Shadows};

    use super::*;
    use crate::options::load;
    use crate::view::camera::Orbit;

    /// What `sdf render` reads of the command line: the scene, the view and the options.
    #[derive(Parser)]
    struct RenderLine {
        scene: Option<PathBuf>,
        #[arg(long, value_enum)]
        view: ViewKind,
        #[command(flatten)]
        common: Common,
    }

    fn session(path: &str) -> Session {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path);
        let (name, scene, program) = load(Some(&path)).expect("the example loads");
        let common =
            RenderLine::parse_from(["render", "--view", "shaded", "--prune-from", "8"]).common;
        Session::new(name, Some(path), scene, program, &common, ViewKind::Shaded).expect("a view")
    }

    #[test]
    fn the_printed_command_line_draws_the_view_that_is_shown() {
        let mut s = session("../examples/blend.sdf");
        let height = s.view.height;
        s.view.camera.orbit(37.0, -11.0);
        s.view.camera.pan(5.0, 3.0, height);
        s.view.camera.zoom(0.7);
        s.changed();
        s.nudge_param(3.0);
        s.kind = ViewKind::Steps;
        s.view.lighting.normals = NormalMethod::Tetrahedron;
        s.view.lighting.shadows = Shadows::Soft;
        s.view.lighting.occlusion = true;
        s.view.settings.prepass = false;
        s.view.settings.epsilon = 0.0005;
        s.compiled = s.wanted();
        let line = s.command_line();
        let words: Vec<&str> = line.split_whitespace().skip(1).collect();
        assert_eq!(words[0], "render", "{line}");
        let parsed = RenderLine::try_parse_from(&words).unwrap_or_else(|e| panic!("{line}: {e}"));
        assert_eq!(parsed.view, ViewKind::Steps);
        let mut view = parsed.common.view(&s.scene, &s.program).expect("a view");
        view.lighting.shading = parsed.view.shading();
        assert_eq!(view, s.drawn_view(), "{line}");
        assert_eq!(parsed.common.prune_from, Some(8), "{line}");
        assert_ne!(view.camera, s.home, "the camera moved");
        assert_ne!(
            view.params[0],
            s.program.params()[0].default,
            "the parameter moved"
        );
    }

    #[test]
    fn parameters_from_the_keys_stay_in_their_range() {
        let mut s = session("../examples/blend.sdf");
        let range = s.program.params()[0].range;
        s.nudge_param(1e6);
        assert_eq!(s.param_value(0), range.max);
        s.nudge_param(-1e6);
        assert_eq!(s.param_value(0), range.min);
    }
}
