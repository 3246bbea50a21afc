//! Prints the Program of a scene file: `cargo run -p sdf-dsl --example dump -- scene.sdf`.
fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: dump SCENE.sdf");
        std::process::exit(2);
    };
    let source = match std::fs::read_to_string(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read {path}: {e}");
            std::process::exit(2);
        }
    };
    let scene = match sdf_dsl::parse_scene(&source) {
        Ok(s) => s,
        Err(e) => {
            eprint!(
                "{}",
                sdf_dsl::syntax::render_error(&path, &source, e.span, &e.message)
            );
            std::process::exit(2);
        }
    };
    match sdf_dsl::lower(&scene.shape) {
        Ok(p) => print!("{p}"),
        Err(e) => {
            eprint!(
                "{}",
                sdf_dsl::syntax::render_error(&path, &source, e.span, &e.message)
            );
            std::process::exit(2);
        }
    }
}
