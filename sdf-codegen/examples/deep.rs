use sdf_dsl::prelude::*;
fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let mut s = sphere(0.5);
    for i in 1..n {
        s = union([
            s,
            sphere(0.5).translate(vec3((i % 977) as f32, (i / 977) as f32, 0.0)),
        ]);
    }
    let t = std::time::Instant::now();
    let p = lower(&s).unwrap();
    eprintln!("lower {:?}", t.elapsed());
    let t = std::time::Instant::now();
    let w = sdf_codegen::emit_scene(&p, &Default::default());
    eprintln!("emit+validate {:?} {}", t.elapsed(), w.is_ok());
    let src = w.unwrap().source;
    let t = std::time::Instant::now();
    let m = naga::front::wgsl::parse_str(&src).unwrap();
    eprintln!("naga parse {:?}", t.elapsed());
    let t = std::time::Instant::now();
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), Default::default())
        .validate(&m)
        .unwrap();
    eprintln!("naga validate {:?}", t.elapsed());
}
