//! `sdf view` in a real window: an X server (Xvfb) with lavapipe, keys and clicks sent with
//! xdotool, and the window captured from the X server with xwd, never from the window's own
//! copy.
//!
//! Needs Xvfb, xdotool and xwd, which the README's test command installs; without them these
//! tests fail with the cause, unless `SDF_SKIP_WINDOW=1` is set on purpose.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const W: u32 = 240;
const H: u32 = 180;
/// How long anything the window does may take on lavapipe before the test gives up.
const PATIENCE: Duration = Duration::from_secs(60);

fn skipped() -> bool {
    let skip = std::env::var("SDF_SKIP_WINDOW").is_ok_and(|v| v == "1");
    if skip {
        eprintln!("window tests skipped: SDF_SKIP_WINDOW=1");
        return true;
    }
    for tool in ["Xvfb", "xdotool", "xwd"] {
        let found = Command::new("sh")
            .args(["-c", &format!("command -v {tool}")])
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(
            found,
            "the window tests need {tool} (packages xvfb, xdotool, x11-apps): run ./scripts/test, which installs them"
        );
    }
    false
}

/// Runs `command`, which must succeed; its standard output.
fn succeeded(command: &mut Command) -> Vec<u8> {
    let out = command.output().expect("runs");
    assert!(
        out.status.success(),
        "{command:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdf-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// An X server of its own, on a display number it chose.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "640x480x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().expect("piped"))
            .read_line(&mut line)
            .expect("Xvfb names its display");
        Xvfb {
            child,
            display: format!(":{}", line.trim()),
        }
    }

    fn tool(&self, program: &str, args: &[&str]) -> Vec<u8> {
        succeeded(
            Command::new(program)
                .args(args)
                .env("DISPLAY", &self.display),
        )
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `sdf view` running on an X server, its output collected as it comes.
struct Viewer<'x> {
    x: &'x Xvfb,
    child: Child,
    stderr: Arc<Mutex<String>>,
    stdout: Arc<Mutex<String>>,
    window: String,
}

fn collect(from: impl Read + Send + 'static) -> Arc<Mutex<String>> {
    let text = Arc::new(Mutex::new(String::new()));
    let sink = Arc::clone(&text);
    std::thread::spawn(move || {
        for line in BufReader::new(from).lines().map_while(Result::ok) {
            let mut t = sink.lock().unwrap();
            t.push_str(&line);
            t.push('\n');
        }
    });
    text
}

impl<'x> Viewer<'x> {
    fn open(x: &'x Xvfb, args: &[&str]) -> Viewer<'x> {
        let mut child = Command::new(env!("CARGO_BIN_EXE_sdf"))
            .arg("view")
            .args(args)
            .args(["--width", &W.to_string(), "--height", &H.to_string()])
            .env("DISPLAY", &x.display)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("sdf view starts");
        let stderr = collect(child.stderr.take().expect("piped"));
        let stdout = collect(child.stdout.take().expect("piped"));
        let mut viewer = Viewer {
            x,
            child,
            stderr,
            stdout,
            window: String::new(),
        };
        viewer.wait_for_log("first frame");
        let ids = x.tool("xdotool", &["search", "--name", "^sdf view"]);
        viewer.window = String::from_utf8_lossy(&ids)
            .lines()
            .next()
            .expect("the window is on the X server")
            .to_string();
        // Keys go to the window with the focus (there is no window manager to give it).
        let start = Instant::now();
        loop {
            x.tool("xdotool", &["windowfocus", &viewer.window]);
            let focus = x.tool("xdotool", &["getwindowfocus"]);
            if String::from_utf8_lossy(&focus).trim() == viewer.window {
                break;
            }
            assert!(
                start.elapsed() < PATIENCE,
                "the window never took the focus"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        x.tool(
            "xdotool",
            &["mousemove", "--window", &viewer.window, "200", "150"],
        );
        viewer
    }

    fn log(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    fn wait_for_log(&mut self, text: &str) {
        let start = Instant::now();
        while !self.log().contains(text) {
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!(
                    "sdf view exited ({status}) before `{text}`:\n{}",
                    self.log()
                );
            }
            assert!(
                start.elapsed() < PATIENCE,
                "no `{text}` in:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn key(&self, key: &str) {
        self.x.tool("xdotool", &["key", key]);
    }

    /// The window's pixels as the X server has them, RGB rows from the top.
    fn capture(&self) -> Vec<u8> {
        let xwd = self.x.tool("xwd", &["-id", &self.window, "-silent"]);
        let (w, h, rgb) = xwd_rgb(&xwd);
        assert_eq!(
            (w, h),
            (W, H),
            "the window's inner size is --width x --height"
        );
        rgb
    }

    /// Captures until `done` holds of the capture, or fails after `PATIENCE`.
    fn capture_until(&self, what: &str, done: impl Fn(&[u8]) -> bool) -> Vec<u8> {
        let start = Instant::now();
        loop {
            let rgb = self.capture();
            if done(&rgb) {
                return rgb;
            }
            assert!(
                start.elapsed() < PATIENCE,
                "the window never showed {what}:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Waits until `text` is in the log `n` times.
    fn wait_for_count(&mut self, text: &str, n: usize) {
        let start = Instant::now();
        while self.log().matches(text).count() < n {
            assert!(
                start.elapsed() < PATIENCE,
                "`{text}` not {n} times in:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn pipelines_created(&self) -> usize {
        self.log().matches("created a pipeline").count()
    }

    /// Asks the window to close with `ask`, again each second (see the window manager's
    /// close below), until the process exits; it must exit 0.
    fn closes(mut self, ask: impl Fn(&Viewer)) {
        let start = Instant::now();
        let mut asked = start - Duration::from_secs(1);
        loop {
            if asked.elapsed() >= Duration::from_secs(1) {
                ask(&self);
                asked = Instant::now();
            }
            if let Some(status) = self.child.try_wait().expect("waits") {
                assert!(
                    status.success(),
                    "closing exits 0, got {status}:\n{}",
                    self.log()
                );
                return;
            }
            assert!(
                start.elapsed() < PATIENCE,
                "the window did not close:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Viewer<'_> {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Asks the window to close, as a window manager's close button does: a `WM_DELETE_WINDOW`
/// client message (Xvfb runs no window manager).
fn close_as_a_window_manager_does(display: &str, window: u32) {
    use x11rb::connection::Connection;
    use x11rb::protocol::xproto::{ClientMessageEvent, ConnectionExt, EventMask};
    let (conn, _) = x11rb::connect(Some(display)).expect("connects to the X server");
    let atom = |name: &[u8]| conn.intern_atom(false, name).unwrap().reply().unwrap().atom;
    let (protocols, delete) = (atom(b"WM_PROTOCOLS"), atom(b"WM_DELETE_WINDOW"));
    let event = ClientMessageEvent::new(
        32,
        window,
        protocols,
        [delete, x11rb::CURRENT_TIME, 0, 0, 0],
    );
    conn.send_event(false, window, EventMask::NO_EVENT, event)
        .unwrap();
    conn.flush().unwrap();
}

/// An XWD file (ZPixmap, 24 or 32 bits a pixel, as xwd writes a TrueColor window): its size
/// and RGB pixels.
fn xwd_rgb(xwd: &[u8]) -> (u32, u32, Vec<u8>) {
    let field = |i: usize| u32::from_be_bytes(xwd[4 * i..4 * i + 4].try_into().unwrap());
    let (header, width, height) = (field(0) as usize, field(4), field(5));
    let (lsb_first, bits, stride) = (field(7) == 0, field(11), field(12) as usize);
    let masks = [field(14), field(15), field(16)];
    let colours = field(19) as usize;
    assert_eq!(bits, 32, "a 32-bit visual");
    let pixels = &xwd[header + 12 * colours..];
    let mut rgb = Vec::with_capacity(3 * (width * height) as usize);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let b: [u8; 4] = pixels[y * stride + 4 * x..][..4].try_into().unwrap();
            let p = if lsb_first {
                u32::from_le_bytes(b)
            } else {
                u32::from_be_bytes(b)
            };
            for m in masks {
                rgb.push(((p & m) >> m.trailing_zeros()) as u8);
            }
        }
    }
    (width, height, rgb)
}

/// The share of pixels whose channels all lie within `tolerance` of `b`'s.
fn share_within(a: &[u8], b: &[u8], tolerance: u8) -> f64 {
    assert_eq!(a.len(), b.len());
    let close = a
        .chunks_exact(3)
        .zip(b.chunks_exact(3))
        .filter(|(p, q)| {
            p.iter()
                .zip(q.iter())
                .all(|(x, y)| x.abs_diff(*y) <= tolerance)
        })
        .count();
    close as f64 / (a.len() / 3) as f64
}

fn matches(a: &[u8], b: &[u8]) -> bool {
    share_within(a, b, 2) >= 0.99
}

fn render(scene: &Path, extra: &[&str]) -> Vec<u8> {
    // Named by scene and options, as the tests run at once.
    let stem = scene.file_stem().unwrap().to_string_lossy();
    let out = temp(&format!(
        "render-{stem}-{}.png",
        extra.join("_").replace(['/', '='], "-")
    ));
    succeeded(
        Command::new(env!("CARGO_BIN_EXE_sdf"))
            .arg("render")
            .arg(scene)
            .args(["--width", &W.to_string(), "--height", &H.to_string(), "-o"])
            .arg(&out)
            .args(extra),
    );
    read_png(&out)
}

fn read_png(path: &Path) -> Vec<u8> {
    let image = image::open(path).expect("a PNG").to_rgb8();
    assert_eq!(image.dimensions(), (W, H));
    image.into_raw()
}

/// Writes `text` to `path` as editors save: a new file renamed over the old.
fn save(path: &Path, text: &str) {
    let new = path.with_extension("sdf.new");
    std::fs::write(&new, text).expect("writes");
    std::fs::rename(&new, path).expect("renames");
}

fn blend_copy(name: &str) -> (PathBuf, String) {
    let source = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/blend.sdf"),
    )
    .expect("the example");
    let path = temp(name);
    std::fs::write(&path, &source).expect("writes");
    (path, source)
}

#[test]
fn the_window_shows_what_render_draws_and_so_does_screenshot() {
    if skipped() {
        return;
    }
    let x = Xvfb::start();
    let (scene, _) = blend_copy("shown.sdf");
    let expected = render(&scene, &[]);
    let viewer = Viewer::open(&x, &[scene.to_str().unwrap()]);
    // The panel covers part of the picture; Tab hides it.
    viewer.capture_until("the panel over the picture", |rgb| !matches(rgb, &expected));
    viewer.key("Tab");
    viewer.capture_until("the picture `sdf render` draws", |rgb| {
        matches(rgb, &expected)
    });
    // Key 3 is the depth view.
    let depth = render(&scene, &["--view", "depth"]);
    viewer.key("3");
    viewer.capture_until("the depth view", |rgb| matches(rgb, &depth));
    // `p` prints the command line of the view.
    viewer.key("p");
    let start = Instant::now();
    while !viewer.stdout.lock().unwrap().contains("--view depth") {
        assert!(start.elapsed() < PATIENCE, "no command line printed");
        std::thread::sleep(Duration::from_millis(50));
    }
    viewer.closes(|v| v.key("Escape"));

    let shot = temp("shot.png");
    succeeded(
        Command::new(env!("CARGO_BIN_EXE_sdf"))
            .arg("view")
            .arg(&scene)
            .args(["--width", &W.to_string(), "--height", &H.to_string()])
            .arg("--screenshot")
            .arg(&shot)
            .env("DISPLAY", &x.display),
    );
    assert!(matches(&read_png(&shot), &expected));
}

#[test]
fn saves_reload_errors_keep_the_picture_and_parameters_compile_nothing() {
    if skipped() {
        return;
    }
    let x = Xvfb::start();
    let (scene, source) = blend_copy("edited.sdf");
    let mut viewer = Viewer::open(&x, &[scene.to_str().unwrap()]);
    viewer.key("Tab");
    let first = viewer.capture_until("the scene", |rgb| matches(rgb, &render(&scene, &[])));

    // An edit, saved by rename: a blue body instead of an orange one.
    let edited = source.replace("vec3(0.9, 0.4, 0.2)", "vec3(0.2, 0.4, 0.9)");
    assert_ne!(edited, source);
    save(&scene, &edited);
    viewer.wait_for_log("reloaded");
    let expected = render(&scene, &[]);
    let second = viewer.capture_until("the edited scene", |rgb| matches(rgb, &expected));
    assert!(!matches(&first, &second));

    // A save that changes a comment alone: the same kernel, whose pipeline the device kept.
    let before = viewer.pipelines_created();
    save(&scene, &format!("{edited}// a comment\n"));
    viewer.wait_for_log("kept a pipeline");
    assert_eq!(viewer.pipelines_created(), before, "{}", viewer.log());

    // A syntax error: the old picture stays, the error shows with its line and caret.
    save(&scene, &edited.replace("sphere(r)", "sphere(r"));
    viewer.wait_for_log("edited.sdf:");
    let log = viewer.log();
    assert!(log.contains('^'), "a caret under the fault:\n{log}");
    // The panel opens to show it; hidden again, the picture is the last good one.
    let with_error = viewer.capture_until("the error in the panel", |rgb| !matches(rgb, &second));
    assert!(!matches(&with_error, &second));
    viewer.key("Tab");
    viewer.capture_until("the last good picture", |rgb| matches(rgb, &second));

    // A parameter from the keys: a new picture, no pipeline.
    save(&scene, &edited);
    viewer.wait_for_count("reloaded: from the save", 3);
    let before = viewer.pipelines_created();
    viewer.key("equal");
    viewer.key("equal");
    let expected = render(&scene, &["--param", "r=0.92"]);
    viewer.capture_until("the larger radius", |rgb| matches(rgb, &expected));
    assert_eq!(viewer.pipelines_created(), before, "{}", viewer.log());

    // The window closed as a window manager closes it: exit 0. (About one request in ten
    // under Xvfb and lavapipe stays unread until the next X event, which a desktop always
    // brings soon; here the request is sent again each second.)
    let display = x.display.clone();
    viewer.closes(|v| {
        close_as_a_window_manager_does(&display, v.window.parse().expect("a window id"))
    });
}

#[test]
fn without_a_display_it_says_so_in_one_line() {
    let run = Command::new(env!("CARGO_BIN_EXE_sdf"))
        .arg("view")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("runs");
    assert_eq!(run.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("display") && stderr.contains("sdf render"),
        "{stderr}"
    );
}

#[test]
fn without_an_adapter_it_names_the_package_in_one_line() {
    if skipped() {
        return;
    }
    let x = Xvfb::start();
    let run = Command::new(env!("CARGO_BIN_EXE_sdf"))
        .arg("view")
        .env("DISPLAY", &x.display)
        .env("WGPU_ADAPTER_NAME", "no such card")
        .output()
        .expect("runs");
    assert_eq!(run.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("mesa-vulkan-drivers"), "{stderr}");
}
