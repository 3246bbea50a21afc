//! The README's Rust snippets, compiled and run as a new user's crate would: each ```` ```rust ````
//! block of README.md (not `rust,ignore`) becomes `src/bin/snippet_N.rs` (N counting from 1) of
//! `tests/readme/`, a crate outside the workspace that depends on `sdf-runtime` alone, and
//! runs with `cargo run --offline --bin snippet_N`.
//!
//! The crate builds in this test's own target folder and profile, with the workspace's
//! Cargo.lock and profiles (checked here to match), so it reuses the registry crates the
//! workspace built; the workspace's own crates build once more, as dependencies of an
//! outside crate. With `SDF_SKIP_GPU=1` the snippets that call `Gpu::new` are built but not
//! run; without it they run, on lavapipe where there is no GPU.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fenced Rust block: the README line its code starts on, and the code.
struct Snippet {
    line: usize,
    code: String,
}

/// The ```` ```rust ```` blocks (`rust` alone or with attributes other than `ignore`).
fn snippets(readme: &str) -> Vec<Snippet> {
    let mut found = Vec::new();
    let mut open: Option<Snippet> = None;
    for (i, line) in readme.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut open, fence) {
            (None, Some(info)) => {
                let mut attrs = info.split(',').map(str::trim);
                if attrs.next() == Some("rust") && !attrs.any(|a| a == "ignore") {
                    open = Some(Snippet {
                        line: i + 2,
                        code: String::new(),
                    });
                } else {
                    // Another language's block: skip to its end.
                    open = Some(Snippet {
                        line: 0,
                        code: String::new(),
                    });
                }
            }
            (Some(_), Some(_)) => {
                let done = open.take().expect("open");
                if done.line > 0 {
                    found.push(done);
                }
            }
            (Some(s), None) => {
                s.code.push_str(line);
                s.code.push('\n');
            }
            (None, None) => {}
        }
    }
    found
}

/// The `[profile.*]` sections of a manifest, without comments and blank lines.
fn profiles(manifest: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line.starts_with("[profile");
        }
        if inside && !line.is_empty() && !line.starts_with('#') {
            out.push(line.to_string());
        }
    }
    out
}

/// The target folder and profile this test was built in (`target/debug/deps/readme-…`).
fn target_and_profile() -> (PathBuf, String) {
    let exe = std::env::current_exe().expect("the test's path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/PROFILE/deps");
    let profile = match profile_dir.file_name().and_then(|n| n.to_str()) {
        Some("debug") => "dev".to_string(),
        Some(other) => other.to_string(),
        None => "dev".to_string(),
    };
    let target = profile_dir.parent().expect("the target folder");
    (target.to_path_buf(), profile)
}

fn run(command: &mut Command, what: &str) -> String {
    let out = command.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{what} failed:\n{text}");
    text
}

/// The workspace's root folder.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
}

/// Makes `tests/readme/` hold exactly `bins` (name, code) as its binaries, with the
/// workspace's Cargo.lock, and gives a `cargo` command for it, in this test's target folder
/// and profile.
fn new_crate(bins: &[(String, String)]) -> impl Fn(&[&str]) -> Command + use<> {
    let root = root();
    let krate = root.join("tests/readme");
    let manifest = std::fs::read_to_string(krate.join("Cargo.toml")).expect("its manifest");
    let workspace = std::fs::read_to_string(root.join("Cargo.toml")).expect("the workspace's");
    assert_eq!(
        profiles(&manifest),
        profiles(&workspace),
        "tests/readme/Cargo.toml must repeat the workspace's [profile] sections"
    );
    let bin = krate.join("src/bin");
    let _ = std::fs::remove_dir_all(&bin);
    std::fs::create_dir_all(&bin).expect("src/bin");
    for (name, code) in bins {
        std::fs::write(bin.join(format!("{name}.rs")), code).expect("writes");
    }
    std::fs::copy(root.join("Cargo.lock"), krate.join("Cargo.lock")).expect("Cargo.lock");

    let (target, profile) = target_and_profile();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    move |args: &[&str]| {
        let mut c = Command::new(&cargo);
        c.current_dir(&krate)
            .env("CARGO_TARGET_DIR", &target)
            .args(args)
            .args(["--offline", "--profile", &profile]);
        c
    }
}

/// Both tests write `tests/readme/src/bin/`: one at a time.
static CRATE: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn the_readme_snippets_compile_and_run_in_a_new_crate() {
    let _one = CRATE.lock().unwrap_or_else(|e| e.into_inner());
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let snippets = snippets(&readme);
    assert!(
        snippets.len() >= 3,
        "found {} Rust snippets",
        snippets.len()
    );
    let bins: Vec<(String, String)> = snippets
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let code = format!(
                "// Generated by sdf-runtime/tests/readme.rs from README.md, line {}.\n{}",
                s.line, s.code
            );
            (format!("snippet_{}", i + 1), code)
        })
        .collect();
    let cargo = new_crate(&bins);
    // All at once (in parallel), then each one.
    run(&mut cargo(&["build", "--bins"]), "building the snippets");
    let skip_gpu = std::env::var("SDF_SKIP_GPU").is_ok_and(|v| v == "1");
    for (i, s) in snippets.iter().enumerate() {
        let name = format!("snippet_{}", i + 1);
        if skip_gpu && s.code.contains("Gpu::new") {
            eprintln!(
                "{name} (README.md line {}) built, not run: SDF_SKIP_GPU=1",
                s.line
            );
            continue;
        }
        let what = format!("{name} (README.md line {})", s.line);
        let out = run(&mut cargo(&["run", "--quiet", "--bin", &name]), &what);
        eprintln!("{what}:\n{out}");
    }
}

/// A 10,000-term union in `sdf!{}` compiles (in two to three minutes on two cores, in the
/// debug profile) and runs on a small stack: the expansion's nesting, its `let`s and its
/// functions' lengths do not grow with the scene. Not run by default: `cargo test -p sdf-runtime --test readme -- --ignored`.
#[test]
#[ignore = "compiles a 10,000-term scene: minutes"]
fn a_ten_thousand_term_union_compiles_in_a_new_crate() {
    let _one = CRATE.lock().unwrap_or_else(|e| e.into_inner());
    let terms: Vec<String> = (0..10_000)
        .map(|i| format!("sphere(0.5).translate(vec3({i}.0, 0.0, 0.0))"))
        .collect();
    let code = format!(
        "fn main() {{
    std::thread::Builder::new()
        .stack_size(256 << 10)
        .spawn(|| {{
            let scene = sdf_runtime::sdf! {{ {} }};
            let d = scene.distance(sdf_runtime::glam::Vec3::new(0.0, 2.0, 0.0));
            assert_eq!(d, 1.5);
            let d = scene.distance_f64(sdf_runtime::glam::DVec3::new(5000.0, 0.0, -1.0));
            assert!((d - 0.5).abs() < 1e-12, \"{{d}}\");
            assert_eq!(scene.scene.shape.children().len(), 10_000);
        }})
        .expect(\"spawns\")
        .join()
        .expect(\"no stack overflow\");
}}
",
        terms.join(" | ")
    );
    let cargo = new_crate(&[("union_10000".to_string(), code)]);
    run(
        &mut cargo(&["run", "--quiet", "--bin", "union_10000"]),
        "the 10,000-term union",
    );
}
