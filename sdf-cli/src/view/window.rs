//! The window: winit's event loop, the surface, input, and the frame on each redraw.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use sdf_runtime::gpu::{AdapterChoice, Gpu};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use super::Wake;
use super::camera::Orbit;
use super::frame::{FrameLoop, PanelPaint};
use super::panel::{self, Action, Figures};
use super::reload::{self, Job};
use super::session::{Session, sampled_evaluations};
use crate::files::{png, write_atomically};
use crate::render::ViewKind;
use crate::{Failure, exit};

/// A press that moves less than this many pixels before its release is a click.
const CLICK_SLOP: f64 = 3.0;
/// Frames whose intervals give the frames-a-second figure.
const FPS_WINDOW: usize = 60;

pub fn run(session: Session, screenshot: Option<PathBuf>) -> Result<(), Failure> {
    let no_display = std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty());
    if no_display {
        return Err(no_display_failure("DISPLAY is not set"));
    }
    let event_loop = EventLoop::<Wake>::with_user_event()
        .build()
        .map_err(|e| no_display_failure(&e.to_string()))?;
    let mut app = App {
        session,
        screenshot,
        proxy: event_loop.create_proxy(),
        live: None,
        failure: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| Failure::runtime(format!("the window's event loop failed: {e}")))?;
    match app.failure {
        Some(f) => Err(f),
        None => Ok(()),
    }
}

fn no_display_failure(why: &str) -> Failure {
    Failure {
        code: exit::RUNTIME,
        message: format!(
            "error: sdf view needs a display and there is none ({why}); without one, `sdf render` writes a picture and `sdf emit --html` a page"
        ),
    }
}

struct App {
    session: Session,
    screenshot: Option<PathBuf>,
    proxy: EventLoopProxy<Wake>,
    live: Option<Live>,
    failure: Option<Failure>,
}

/// Everything that exists once the window is open.
struct Live {
    window: Arc<Window>,
    gpu: &'static Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    frames: FrameLoop,
    egui: egui_winit::State,
    jobs: std::sync::mpsc::Sender<Job>,
    /// Kept alive to keep watching.
    _watcher: Option<notify::RecommendedWatcher>,
    figures: Figures,
    presented: VecDeque<Instant>,
    panel_visible: bool,
    mouse: Mouse,
    /// A sampling of the figures is running.
    sampling: bool,
    saved: u32,
    /// When the window was asked for, until its first frame is drawn.
    opened: Option<Instant>,
}

#[derive(Default)]
struct Mouse {
    at: (f64, f64),
    /// The button held, where it was pressed, and whether it moved since.
    held: Option<(MouseButton, (f64, f64), bool)>,
}

impl App {
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Live, Failure> {
        let opened = Instant::now();
        let (w, h) = (self.session.view.width, self.session.view.height);
        let attributes = Window::default_attributes()
            .with_title(format!("sdf view: {}", self.session.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| no_display_failure(&e.to_string()))?,
        );
        let (gpu, surface) = Gpu::open_for_window(&AdapterChoice::default(), window.clone())?;
        let gpu: &'static Gpu = Box::leak(Box::new(self.session.common.configured(gpu)));
        let caps = surface.get_capabilities(gpu.wgpu_adapter());
        // A plain (not sRGB) format: the picture's bytes go to the screen as they are.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or(caps.formats.first().copied())
            .ok_or_else(|| Failure::runtime("the window's surface offers no format"))?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
        };
        surface.configure(gpu.device(), &config);
        self.session.view.width = config.width;
        self.session.view.height = config.height;
        eprintln!(
            "sdf view: {} x {} on {}",
            config.width,
            config.height,
            gpu.adapter()
        );
        self.session.compile(gpu)?;
        let frames = FrameLoop::new(gpu, format);
        gpu.alive()?;
        let ctx = egui::Context::default();
        ctx.set_fonts(panel::fonts());
        let egui = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device().limits().max_texture_dimension_2d as usize),
        );
        let proxy = self.proxy.clone();
        let prune = self.session.view.settings.prune;
        let jobs = reload::builder(gpu, self.session.wanted(), prune, move |e| {
            let _ = proxy.send_event(Wake::Reload(e));
        });
        let watcher = match &self.session.path {
            Some(path) => {
                let proxy = self.proxy.clone();
                match reload::watch(path, jobs.clone(), move |e| {
                    let _ = proxy.send_event(Wake::Reload(e));
                }) {
                    Ok(w) => Some(w),
                    Err(e) => {
                        eprintln!(
                            "warning: cannot watch {}: {e}; no hot reload",
                            path.display()
                        );
                        None
                    }
                }
            }
            None => None,
        };
        Ok(Live {
            window,
            gpu,
            surface,
            config,
            frames,
            egui,
            jobs,
            _watcher: watcher,
            figures: Figures {
                gpu_ms: None,
                fps: None,
                adapter: gpu.adapter().to_string(),
                continuous: false,
            },
            presented: VecDeque::new(),
            panel_visible: true,
            mouse: Mouse::default(),
            sampling: false,
            saved: 0,
            opened: Some(opened),
        })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, failure: Failure) {
        self.failure = Some(failure);
        event_loop.exit();
    }

    fn send(&mut self, job: Option<Job>) {
        if let (Some(job), Some(live)) = (job, &self.live) {
            let _ = live.jobs.send(job);
        }
    }

    fn apply(&mut self, action: Action) {
        let job = match action {
            Action::Kind(kind) => self.session.set_kind(kind),
            Action::Method(method) => Some(self.session.set_method(method)),
            Action::Param(i, value) => {
                self.session.set_param(i, value);
                None
            }
        };
        self.send(job);
    }

    /// Draws one frame; exits after it with `--screenshot`.
    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Failure> {
        let Some(live) = self.live.as_mut() else {
            return Ok(());
        };
        let input = live.egui.take_egui_input(&live.window);
        let ctx = live.egui.egui_ctx().clone();
        let mut actions = Vec::new();
        let output = ctx.run_ui(input, |ui| {
            actions = panel::show(
                ui.ctx(),
                &self.session,
                &mut live.figures,
                live.panel_visible,
            );
        });
        live.egui
            .handle_platform_output(&live.window, output.platform_output);
        let paint = PanelPaint {
            jobs: ctx.tessellate(output.shapes, output.pixels_per_point),
            textures: output.textures_delta,
            pixels_per_point: output.pixels_per_point,
        };
        let texture = match live.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                live.surface.configure(live.gpu.device(), &live.config);
                live.window.request_redraw();
                return Ok(());
            }
            // Hidden, or not ready yet: this frame is skipped.
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(());
            }
            other => {
                return Err(Failure::runtime(format!(
                    "the window's surface gave no picture: {other:?}"
                )));
            }
        };
        let target = texture.texture.create_view(&Default::default());
        let (view, picture) = (self.session.drawn_view(), self.session.picture());
        let renderer = self
            .session
            .renderer
            .as_mut()
            .expect("compiled when opened");
        // Where only the panel changed, the picture on the GPU is shown again, not drawn anew
        // (unless drawing continuously, to count frames).
        let again = !live.figures.continuous && renderer.holds(&view, picture);
        let drawn = live
            .frames
            .draw(renderer, (&view, picture, again), &target, paint)?;
        live.window.pre_present_notify();
        live.gpu.queue().present(texture);
        // The blit's and the panel's own errors (the renderer's come back from `draw`).
        live.gpu.alive()?;
        self.session.log_new_pipelines();
        live.figures.gpu_ms = drawn.gpu_ms.or(live.figures.gpu_ms);
        let now = Instant::now();
        live.presented.push_back(now);
        while live.presented.len() > FPS_WINDOW {
            live.presented.pop_front();
        }
        if let (Some(first), n) = (live.presented.front(), live.presented.len())
            && n > 1
        {
            live.figures.fps = Some((n - 1) as f64 / now.duration_since(*first).as_secs_f64());
        }
        // The first frame and a reload's are timed to their end on the GPU.
        let (opened, saved) = (live.opened.take(), self.session.reload_since.take());
        if opened.is_some() || saved.is_some() {
            live.gpu.wait_for(drawn.submission.clone())?;
        }
        let ms = |since: Instant| since.elapsed().as_secs_f64() * 1e3;
        if let Some(opened) = opened {
            let ms = ms(opened);
            eprintln!("sdf view: first frame drawn, {ms:.0} ms after the window was asked for");
        }
        if let Some(saved) = saved {
            let ms = ms(saved);
            eprintln!("sdf view: reloaded: from the save to the new picture {ms:.0} ms");
        }
        if !live.sampling && self.session.sampled_evaluations.is_none() {
            live.sampling = true;
            let (program, view) = (self.session.program.clone(), self.session.drawn_view());
            let (proxy, generation) = (self.proxy.clone(), self.session.generation);
            std::thread::spawn(move || {
                let e = sampled_evaluations(&program, &view);
                let _ = proxy.send_event(Wake::Sampled(e, generation));
            });
        }
        if let Some(path) = self.screenshot.take() {
            live.gpu.wait_for(drawn.submission)?;
            self.save(&path)?;
            event_loop.exit();
            return Ok(());
        }
        for action in actions {
            self.apply(action);
            self.request_redraw();
        }
        let live = self.live.as_ref().expect("open");
        let repaint = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        if repaint || live.figures.continuous {
            live.window.request_redraw();
        }
        Ok(())
    }

    /// Writes the picture of the current view (without the panel) as a PNG.
    fn save(&mut self, path: &std::path::Path) -> Result<(), Failure> {
        let (view, kind) = (self.session.drawn_view(), self.session.picture());
        let renderer = self
            .session
            .renderer
            .as_mut()
            .expect("compiled when opened");
        let picture = renderer.picture(&view, kind)?;
        write_atomically(path, &png(picture.width, picture.height, picture.rgb)?)?;
        eprintln!("sdf view: wrote {}", path.display());
        Ok(())
    }

    fn request_redraw(&self) {
        if let Some(live) = &self.live {
            live.window.request_redraw();
        }
    }

    /// A key the panel did not take.
    fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) -> Result<(), Failure> {
        let job = match key.as_ref() {
            Key::Named(NamedKey::Escape) | Key::Character("q") => {
                event_loop.exit();
                return Ok(());
            }
            Key::Named(NamedKey::Tab) => {
                if let Some(live) = self.live.as_mut() {
                    live.panel_visible = !live.panel_visible;
                }
                None
            }
            Key::Character(c @ ("1" | "2" | "3" | "4" | "5" | "6")) => {
                let i: usize = c.parse().expect("a digit");
                self.session.set_kind(ViewKind::ALL[i - 1])
            }
            Key::Character("m") => {
                let next = self.session.next_method();
                Some(self.session.set_method(next))
            }
            Key::Character("[") | Key::Character("]") => {
                let n = self.session.program.params().len();
                if n > 0 {
                    let step = if key.as_ref() == Key::Character("]") {
                        1
                    } else {
                        n - 1
                    };
                    self.session.selected = (self.session.selected + step) % n;
                }
                None
            }
            Key::Character("-") => {
                self.session.nudge_param(-1.0);
                None
            }
            Key::Character("=" | "+") => {
                self.session.nudge_param(1.0);
                None
            }
            Key::Character("c") => {
                if let Some(live) = self.live.as_mut() {
                    live.figures.continuous = !live.figures.continuous;
                }
                None
            }
            Key::Character("r") => {
                self.session.view.camera = self.session.home;
                self.session.changed();
                None
            }
            Key::Character("s") => {
                let live = self.live.as_mut().expect("open");
                live.saved += 1;
                let stem = crate::options::scene_name(self.session.path.as_ref());
                let path = PathBuf::from(format!(
                    "{stem}-{}-{}.png",
                    self.session.kind.name(),
                    live.saved
                ));
                self.save(&path)?;
                None
            }
            Key::Character("p") => {
                println!("{}", self.session.command_line());
                None
            }
            _ => return Ok(()),
        };
        self.send(job);
        self.request_redraw();
        Ok(())
    }

    fn mouse(&mut self, event: &WindowEvent) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        let session = &mut self.session;
        match *event {
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x, position.y);
                let (dx, dy) = (x - live.mouse.at.0, y - live.mouse.at.1);
                live.mouse.at = (x, y);
                if let Some((button, from, moved)) = live.mouse.held.as_mut() {
                    if (x - from.0).hypot(y - from.1) > CLICK_SLOP {
                        *moved = true;
                    }
                    if *moved {
                        match button {
                            MouseButton::Left => session.view.camera.orbit(dx as f32, dy as f32),
                            _ => {
                                let height = session.view.height;
                                session.view.camera.pan(dx as f32, dy as f32, height)
                            }
                        }
                        session.changed();
                        live.window.request_redraw();
                    }
                }
            }
            WindowEvent::MouseInput { state, button, .. } => match state {
                ElementState::Pressed => live.mouse.held = Some((button, live.mouse.at, false)),
                ElementState::Released => {
                    if let Some((MouseButton::Left, _, false)) = live.mouse.held {
                        let (x, y) = live.mouse.at;
                        if x >= 0.0 && y >= 0.0 {
                            let (x, y) = (x as u32, y as u32);
                            if x < session.view.width && y < session.view.height {
                                session.trace(x, y);
                                live.window.request_redraw();
                            }
                        }
                    }
                    live.mouse.held = None;
                }
            },
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                session.view.camera.zoom(lines);
                session.changed();
                live.window.request_redraw();
            }
            _ => {}
        }
    }
}

impl ApplicationHandler<Wake> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(live) => {
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(f) => self.fail(event_loop, f),
        }
    }

    fn user_event(&mut self, _: &ActiveEventLoop, wake: Wake) {
        match wake {
            // The watcher gave the builder the job; the panel says it is compiling.
            Wake::Reload(reload::Event::FileChanged) => self.session.building = true,
            Wake::Reload(reload::Event::Built(built)) => self.session.adopt(*built),
            Wake::Reload(reload::Event::Unchanged) => self.session.building = false,
            Wake::Reload(reload::Event::Failed(message)) => {
                self.session.failed(message);
                // The error is shown in the panel.
                if let Some(live) = self.live.as_mut() {
                    live.panel_visible = true;
                }
            }
            Wake::Sampled(evaluations, generation) => {
                if let Some(live) = self.live.as_mut() {
                    live.sampling = false;
                }
                if generation == self.session.generation {
                    self.session.sampled_evaluations = Some(evaluations);
                }
            }
        }
        self.request_redraw();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        let response = live.egui.on_window_event(&live.window, &event);
        if response.repaint {
            live.window.request_redraw();
        }
        let result = match &event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => {
                live.config.width = size.width.max(1);
                live.config.height = size.height.max(1);
                live.surface.configure(live.gpu.device(), &live.config);
                self.session.view.width = live.config.width;
                self.session.view.height = live.config.height;
                self.session.traced = None;
                self.session.changed();
                live.window.request_redraw();
                Ok(())
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            // The window's keys, unless the panel is taking text (a number typed into a
            // slider); egui's own use of Tab, to move its focus, gives way to the panel's
            // toggle.
            // (Not the presses winit makes up for keys held as the window takes the focus.)
            WindowEvent::KeyboardInput {
                event: key,
                is_synthetic: false,
                ..
            } if key.state == ElementState::Pressed
                && !live.egui.egui_ctx().egui_wants_keyboard_input() =>
            {
                let key = key.logical_key.clone();
                self.key(event_loop, &key)
            }
            WindowEvent::CursorMoved { .. }
            | WindowEvent::MouseInput { .. }
            | WindowEvent::MouseWheel { .. } => {
                // The panel takes presses and the wheel where it is; moves and releases
                // always come here, so a drag that began on the picture goes on over it.
                let over_panel = live.egui.egui_ctx().is_pointer_over_egui();
                let forward = match event {
                    WindowEvent::CursorMoved { .. } => true,
                    WindowEvent::MouseInput {
                        state: ElementState::Released,
                        ..
                    } => true,
                    _ => !(response.consumed || over_panel),
                };
                if forward {
                    self.mouse(&event);
                }
                Ok(())
            }
            _ => Ok(()),
        };
        if let Err(f) = result {
            self.fail(event_loop, f);
        }
    }
}
