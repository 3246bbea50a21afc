//! Runs the compile pipeline once on a generated scene, printing timings and sizes:
//! `cargo run --release -p sdf-tests --example pipeline -- 1000`.
fn main() {
    let nodes: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let text = sdf_tests::scenes::generated(nodes);
    let t = std::time::Instant::now();
    let scene = sdf_dsl::parse_scene(&text).expect("parses");
    let t_parse = t.elapsed();
    let program = sdf_dsl::lower(&scene.shape).expect("lowers");
    let t_lower = t.elapsed();
    let wgsl = sdf_codegen::emit_scene(&program, &Default::default()).expect("emits");
    let t_emit = t.elapsed();
    if std::env::var_os("SHOW").is_some() {
        println!("{}", wgsl.source);
    }
    println!(
        "{nodes} nodes: {} instructions, {} bytes of WGSL, {} lines; parse {t_parse:?}, +lower {t_lower:?}, +emit+validate {t_emit:?}",
        program.len(),
        wgsl.source.len(),
        wgsl.source.lines().count()
    );
}
