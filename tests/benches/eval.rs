//! CPU f32 evaluation throughput (points per second) for a 20-node scene: the interpreter on
//! one thread and on all threads, and the native function `sdf!{}` generates for the same
//! scene on one thread.
//!
//! `cargo bench -p sdf-tests --bench eval`

use divan::counter::ItemsCount;
use glam::Vec3;
use sdf_dsl::eval::Tape;

fn main() {
    divan::main();
}

const POINTS: usize = 1 << 16;

fn setup() -> (Tape, Vec<Vec3>) {
    let scene = sdf_dsl::parse_scene(&sdf_tests::scenes::generated(20)).expect("parses");
    assert!((20..=25).contains(&scene.shape.node_count()));
    let program = sdf_dsl::lower(&scene.shape).expect("lowers");
    let mut rng = sdf_tests::rng::Rng::new(1);
    let points = (0..POINTS)
        .map(|_| {
            rng.in_box(glam::DVec3::splat(-1.0), glam::DVec3::splat(10.0))
                .as_vec3()
        })
        .collect();
    (Tape::distance(&program), points)
}

#[divan::bench(sample_count = 30)]
fn f32_one_thread(bencher: divan::Bencher) {
    let (tape, points) = setup();
    let mut out = vec![0.0; points.len()];
    bencher.counter(ItemsCount::new(POINTS)).bench_local(|| {
        tape.evaluator::<f32>().distances(&points, &mut out);
        divan::black_box(&out);
    });
}

#[divan::bench(sample_count = 30)]
fn f32_all_threads(bencher: divan::Bencher) {
    let (tape, points) = setup();
    bencher
        .counter(ItemsCount::new(POINTS))
        .bench_local(|| tape.par_distances(&points, &[]));
}

/// The same scene as `setup`'s (`sdf_tests::scenes::generated(20)`), embedded.
fn embedded() -> sdf_runtime::dsl::EmbeddedScene {
    sdf_runtime::sdf! {
        sphere(0.3).translate(vec3(0.0, 0.0, 0.0)) |
        box3(vec3(0.35000002, 0.4, 0.3)).rotate_y(0.1).translate(vec3(1.5, 0.0, 0.0)) |
        torus(0.4, 0.1).translate(vec3(3.0, 0.0, 0.0)) |
        smooth_union(0.2, sphere(0.45000002).translate(vec3(4.5, 0.0, 0.0)), box3(vec3(0.3, 0.3, 0.3)).translate(vec3(4.5, 0.4, 0.0))) |
        capsule(vec3(6.0, 0.0, 0.0), vec3(6.5, 0.3, 0.0), 0.1) |
        cylinder(0.55, 0.5).rotate_x(0.7).translate(vec3(7.5, 0.0, 0.0)) |
        sphere(0.6).translate(vec3(9.0, 0.0, 0.0)) |
        box3(vec3(0.3, 0.4, 0.3)).rotate_y(0.7).translate(vec3(10.5, 0.0, 0.0))
    }
}

#[divan::bench(sample_count = 30)]
fn native_one_thread(bencher: divan::Bencher) {
    let (tape, points) = setup();
    let embedded = embedded();
    // The very same field as the interpreter's.
    assert_eq!(
        embedded.distance(points[0]),
        tape.evaluator::<f32>().distance(points[0])
    );
    let mut out = vec![0.0; points.len()];
    bencher.counter(ItemsCount::new(POINTS)).bench_local(|| {
        for (o, p) in out.iter_mut().zip(&points) {
            *o = embedded.distance(*p);
        }
        divan::black_box(&out);
    });
}
