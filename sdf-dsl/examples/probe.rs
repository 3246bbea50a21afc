fn main() {
    let src = std::fs::read_to_string(std::env::args().nth(1).unwrap()).unwrap();
    let scene = sdf_dsl::parse_scene(&src).unwrap();
    let p = sdf_dsl::lower(&scene.shape).unwrap();
    let tape = sdf_dsl::eval::Tape::distance(&p);
    let mut e = tape.evaluator::<f64>();
    for q in [
        [0.0, -1.0, 0.0],
        [0.0, 2.3, 0.0],
        [2.0, 0.1, 0.0],
        [0.0, 0.5, 0.0],
        [0.1, 0.2, 0.3],
        [-0.3, 0.4, 0.1],
        [0.2, 0.0, 1.5],
    ] {
        println!("{q:?} -> {}", e.distance(glam::DVec3::from_array(q)));
    }
}
