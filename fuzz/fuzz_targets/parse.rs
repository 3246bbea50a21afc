//! Scene text in, never a panic out: parse, lower and (when it lowers) print and validate.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(scene) = sdf_dsl::parse_scene(text) else { return };
    let Ok(program) = sdf_dsl::lower(&scene.shape) else { return };
    // Whatever lowers must print WGSL that naga accepts.
    sdf_codegen::emit_scene(&program, &Default::default()).expect("lowered scenes emit valid WGSL");
});
