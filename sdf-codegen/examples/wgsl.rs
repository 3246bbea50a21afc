//! Prints the WGSL of a scene file: `cargo run -p sdf-codegen --example wgsl -- scene.sdf`.
fn main() {
    let path = std::env::args().nth(1).unwrap_or_default();
    let source = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        eprintln!("error: cannot read {path}: {e}");
        std::process::exit(2)
    });
    let fail = |span, message: &str| -> ! {
        eprint!(
            "{}",
            sdf_dsl::syntax::render_error(&path, &source, span, message)
        );
        std::process::exit(2)
    };
    let scene = sdf_dsl::parse_scene(&source).unwrap_or_else(|e| fail(e.span, &e.message));
    let program = sdf_dsl::lower(&scene.shape).unwrap_or_else(|e| fail(e.span, &e.message));
    match sdf_codegen::emit_scene(&program, &Default::default()) {
        Ok(w) => print!("{}", w.source),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1)
        }
    }
}
