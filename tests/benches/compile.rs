//! Parse + lower + print WGSL + naga validation, for scenes of 10 to 10,000 nodes.
//!
//! `cargo bench -p sdf-tests --bench compile`

use sdf_codegen::{WgslOptions, emit_scene};

fn main() {
    divan::main();
}

#[divan::bench(args = [10, 100, 1000, 10000], sample_count = 20)]
fn parse_lower_print_validate(bencher: divan::Bencher, nodes: usize) {
    let text = sdf_tests::scenes::generated(nodes);
    bencher.bench(|| {
        let scene = sdf_dsl::parse_scene(divan::black_box(&text)).expect("parses");
        let program = sdf_dsl::lower(&scene.shape).expect("lowers");
        emit_scene(&program, &WgslOptions::default()).expect("emits")
    });
}

/// The same pipeline without naga, to show where the time goes.
#[divan::bench(args = [1000, 10000], sample_count = 20)]
fn parse_and_lower(bencher: divan::Bencher, nodes: usize) {
    let text = sdf_tests::scenes::generated(nodes);
    bencher.bench(|| {
        let scene = sdf_dsl::parse_scene(divan::black_box(&text)).expect("parses");
        sdf_dsl::lower(&scene.shape).expect("lowers")
    });
}

/// The expansion of `sdf!{}` (parse the tokens, lower, print and validate the WGSL, generate
/// the native functions and the parameter struct) for a 200-node scene: the time the macro
/// adds to a build.
#[divan::bench(sample_count = 20)]
fn macro_expansion_200_nodes(bencher: divan::Bencher) {
    let tokens: proc_macro2::TokenStream =
        sdf_tests::scenes::generated(200).parse().expect("tokens");
    bencher.bench_local(|| {
        sdf_codegen::embed::expand(divan::black_box(tokens.clone())).expect("expands")
    });
}
