//! CPU f32 evaluation throughput (points per second) for a 20-node scene, on one thread and
//! on all threads.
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
