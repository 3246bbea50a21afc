//! Parses and lowers a generated scene, for profiling: `parse_only 10000`.
fn main() {
    let nodes: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let text = sdf_tests::scenes::generated(nodes);
    let t = std::time::Instant::now();
    let scene = sdf_dsl::parse_scene(&text).expect("parses");
    let parse = t.elapsed();
    let program = sdf_dsl::lower(&scene.shape).expect("lowers");
    println!(
        "{nodes}: parse {parse:?}, lower {:?}, {} instructions",
        t.elapsed() - parse,
        program.len()
    );
}
