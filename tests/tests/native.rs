//! `sdf!{}`'s native functions against the f32 interpreter and the GPU point sampler, and its
//! parameter struct against the WGSL uniform layout.

use glam::{DVec3, Vec3};
use sdf_runtime::codegen::{WgslOptions, emit_scene};
use sdf_runtime::dsl::eval::{Bounded, Tape, WgslF32};
use sdf_runtime::dsl::{EmbeddedScene, ParamError, ParamValues};
use sdf_tests::conformance::gpu;
use sdf_tests::rng::Rng;

fn points(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            Vec3::new(
                rng.range(-3.0, 3.0) as f32,
                rng.range(-3.0, 3.0) as f32,
                rng.range(-3.0, 3.0) as f32,
            )
        })
        .collect()
}

/// The native function gives what the interpreter gives, bit for bit (both run the same Lane
/// operations in the same order), in f32 and f64; and the GPU agrees within the WGSL bound.
fn agrees<P: ParamValues>(name: &str, embedded: &EmbeddedScene<P>) {
    let program = embedded.program();
    let tape = Tape::distance(&program);
    let values = embedded.param_values();
    let mut f32_eval = tape.evaluator_with::<f32>(&values);
    let mut f64_eval = tape.evaluator_with::<f64>(&values);
    let pts = points(2000, 7);
    for &p in &pts {
        let (native, interpreted) = (embedded.distance(p), f32_eval.distance(p));
        assert_eq!(
            native.to_bits(),
            interpreted.to_bits(),
            "{name} at {p}: {native} vs {interpreted}"
        );
        let q = p.as_dvec3();
        assert_eq!(
            embedded.distance_f64(q),
            f64_eval.distance(q),
            "{name} at {q} (f64)"
        );
    }
    let Some(gpu) = gpu() else { return };
    if !values.is_empty() {
        return; // the point sampler runs the parameters' defaults
    }
    let sampled = gpu.sample(&program, &pts).expect("samples");
    let mut bound = tape.evaluator::<Bounded<WgslF32>>();
    for (&p, &g) in pts.iter().zip(&sampled) {
        let (v, e) = bound.bounded(p);
        let (native, gpu) = (embedded.distance(p) as f64, g as f64);
        assert!(
            (native - v).abs() <= e + 1e-9 && (gpu - v).abs() <= e + 1e-9,
            "{name} at {p}: native {native}, gpu {gpu}, f64 {v} ± {e}"
        );
    }
}

#[test]
fn native_functions_match_the_interpreter_and_the_gpu() {
    agrees("sphere", &sdf_runtime::sdf! { sphere(1.0) });
    agrees(
        "twenty nodes",
        &sdf_runtime::sdf! {
            let a = smooth_union(0.3, sphere(0.8), box3(vec3(0.5, 0.4, 0.6)).rotate_y(0.4).translate(vec3(1.0, 0.0, 0.0)));
            let b = torus(0.7, 0.2).rotate_x(1.1).translate(vec3(-1.2, 0.3, 0.0)) | capsule(vec3(0.0, -1.0, 0.0), vec3(0.5, 1.0, 0.2), 0.2);
            let c = subtract(round_box(vec3(0.6, 0.6, 0.6), 0.1), sphere(0.75)).translate(vec3(0.0, 1.5, 0.5));
            let d = cylinder(0.3, 0.8).twist(0.8).translate(vec3(0.0, -1.5, 0.0)) & sphere(1.2).translate(vec3(0.0, -1.5, 0.0));
            (a | b | c | d | octahedron(0.5).translate(vec3(2.0, 1.0, 1.0))).color(vec3(0.9, 0.5, 0.3)) | plane(vec3(0.0, 1.0, 0.0), 2.0)
        },
    );
    agrees(
        "repetition and displacement",
        &sdf_runtime::sdf! { sphere(0.3).repeat(vec3(1.0, 0.0, 1.0)).displace(0.05, 6.0) | hex_prism(vec2(0.4, 0.5)).bend(0.3) },
    );
    // More terms than the Program's order keeps in its slots: scheduled depth-first.
    agrees(
        "a 72-term union",
        &sdf_runtime::sdf! {
            sphere(0.2).translate(vec3(-2.4, 0.0, -2.4)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-1.8, 0.1, -2.4)) |
            torus(0.2, 0.05).translate(vec3(-1.2, 0.2, -2.4)) | octahedron(0.2).translate(vec3(-0.6, 0.0, -2.4)) |
            sphere(0.2).translate(vec3(0.0, 0.1, -2.4)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(0.6, 0.2, -2.4)) |
            torus(0.2, 0.05).translate(vec3(1.2, 0.0, -2.4)) | octahedron(0.2).translate(vec3(1.8, 0.1, -2.4)) |
            sphere(0.2).translate(vec3(2.4, 0.2, -2.4)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-2.4, 0.0, -1.8)) |
            torus(0.2, 0.05).translate(vec3(-1.8, 0.1, -1.8)) | octahedron(0.2).translate(vec3(-1.2, 0.2, -1.8)) |
            sphere(0.2).translate(vec3(-0.6, 0.0, -1.8)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(0.0, 0.1, -1.8)) |
            torus(0.2, 0.05).translate(vec3(0.6, 0.2, -1.8)) | octahedron(0.2).translate(vec3(1.2, 0.0, -1.8)) |
            sphere(0.2).translate(vec3(1.8, 0.1, -1.8)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(2.4, 0.2, -1.8)) |
            torus(0.2, 0.05).translate(vec3(-2.4, 0.0, -1.2)) | octahedron(0.2).translate(vec3(-1.8, 0.1, -1.2)) |
            sphere(0.2).translate(vec3(-1.2, 0.2, -1.2)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-0.6, 0.0, -1.2)) |
            torus(0.2, 0.05).translate(vec3(0.0, 0.1, -1.2)) | octahedron(0.2).translate(vec3(0.6, 0.2, -1.2)) |
            sphere(0.2).translate(vec3(1.2, 0.0, -1.2)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(1.8, 0.1, -1.2)) |
            torus(0.2, 0.05).translate(vec3(2.4, 0.2, -1.2)) | octahedron(0.2).translate(vec3(-2.4, 0.0, -0.6)) |
            sphere(0.2).translate(vec3(-1.8, 0.1, -0.6)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-1.2, 0.2, -0.6)) |
            torus(0.2, 0.05).translate(vec3(-0.6, 0.0, -0.6)) | octahedron(0.2).translate(vec3(0.0, 0.1, -0.6)) |
            sphere(0.2).translate(vec3(0.6, 0.2, -0.6)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(1.2, 0.0, -0.6)) |
            torus(0.2, 0.05).translate(vec3(1.8, 0.1, -0.6)) | octahedron(0.2).translate(vec3(2.4, 0.2, -0.6)) |
            sphere(0.2).translate(vec3(-2.4, 0.0, 0.0)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-1.8, 0.1, 0.0)) |
            torus(0.2, 0.05).translate(vec3(-1.2, 0.2, 0.0)) | octahedron(0.2).translate(vec3(-0.6, 0.0, 0.0)) |
            sphere(0.2).translate(vec3(0.0, 0.1, 0.0)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(0.6, 0.2, 0.0)) |
            torus(0.2, 0.05).translate(vec3(1.2, 0.0, 0.0)) | octahedron(0.2).translate(vec3(1.8, 0.1, 0.0)) |
            sphere(0.2).translate(vec3(2.4, 0.2, 0.0)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-2.4, 0.0, 0.6)) |
            torus(0.2, 0.05).translate(vec3(-1.8, 0.1, 0.6)) | octahedron(0.2).translate(vec3(-1.2, 0.2, 0.6)) |
            sphere(0.2).translate(vec3(-0.6, 0.0, 0.6)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(0.0, 0.1, 0.6)) |
            torus(0.2, 0.05).translate(vec3(0.6, 0.2, 0.6)) | octahedron(0.2).translate(vec3(1.2, 0.0, 0.6)) |
            sphere(0.2).translate(vec3(1.8, 0.1, 0.6)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(2.4, 0.2, 0.6)) |
            torus(0.2, 0.05).translate(vec3(-2.4, 0.0, 1.2)) | octahedron(0.2).translate(vec3(-1.8, 0.1, 1.2)) |
            sphere(0.2).translate(vec3(-1.2, 0.2, 1.2)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-0.6, 0.0, 1.2)) |
            torus(0.2, 0.05).translate(vec3(0.0, 0.1, 1.2)) | octahedron(0.2).translate(vec3(0.6, 0.2, 1.2)) |
            sphere(0.2).translate(vec3(1.2, 0.0, 1.2)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(1.8, 0.1, 1.2)) |
            torus(0.2, 0.05).translate(vec3(2.4, 0.2, 1.2)) | octahedron(0.2).translate(vec3(-2.4, 0.0, 1.8)) |
            sphere(0.2).translate(vec3(-1.8, 0.1, 1.8)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(-1.2, 0.2, 1.8)) |
            torus(0.2, 0.05).translate(vec3(-0.6, 0.0, 1.8)) | octahedron(0.2).translate(vec3(0.0, 0.1, 1.8)) |
            sphere(0.2).translate(vec3(0.6, 0.2, 1.8)) | box3(vec3(0.1, 0.2, 0.15)).translate(vec3(1.2, 0.0, 1.8)) |
            torus(0.2, 0.05).translate(vec3(1.8, 0.1, 1.8)) | octahedron(0.2).translate(vec3(2.4, 0.2, 1.8))
        },
    );
    let mut with_params = sdf_runtime::sdf! {
        let r = param(0.8);
        let k = param(0.25);
        smooth_union(k, sphere(r), box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.0, 0.0, 0.0)))
    };
    agrees("parameters at their defaults", &with_params);
    with_params.params.set_r(1.3).expect("in range");
    with_params.params.set_k(0.4).expect("in range");
    agrees("parameters set", &with_params);
    assert_eq!(with_params.param_values(), vec![1.3, 0.4]);
}

#[test]
fn the_parameter_struct_is_the_wgsl_uniform() {
    let mut embedded = sdf_runtime::sdf! {
        let unused = param(9.0);
        let r = param(0.8);
        let shift = param(-0.5);
        let k = param(0.2);
        let lift = param(0.1);
        smooth_union(k, sphere(r).translate(vec3(shift, lift, 0.0)), box3(vec3(0.5, 0.5, 0.5)))
    };
    let program = embedded.program();
    let layout = emit_scene(&program, &WgslOptions::default())
        .expect("emits")
        .uniforms
        .expect("a uniform");
    // Four fields need 16 bytes, padded; the parameter no function reads has no field.
    let bytes = embedded.uniform_bytes().to_vec();
    assert_eq!(bytes.len(), layout.size as usize);
    assert!(layout.fields.iter().all(|f| f.param != "unused"));
    for (i, f) in layout.fields.iter().enumerate() {
        // A value within each range (half to twice the default), different for each field.
        let param = &program.params()[f.index as usize];
        let value = param.default * (1.1 + 0.1 * i as f32);
        match f.param.as_str() {
            "r" => embedded.params.set_r(value),
            "shift" => embedded.params.set_shift(value),
            "k" => embedded.params.set_k(value),
            "lift" => embedded.params.set_lift(value),
            other => panic!("unexpected field {other}"),
        }
        .expect("in range");
        let bytes = embedded.uniform_bytes();
        let at = f32::from_le_bytes(bytes[f.offset as usize..][..4].try_into().unwrap());
        assert_eq!(at, value, "{} at offset {}", f.param, f.offset);
    }
    // Every parameter's value in Program::params order; the unused one is not a parameter.
    let names: Vec<&str> = program.params().iter().map(|p| p.name.as_str()).collect();
    assert!(!names.contains(&"unused"));
    assert_eq!(embedded.param_values().len(), names.len());
    // A scene without parameters has no struct at all.
    let plain: EmbeddedScene<()> = sdf_runtime::sdf! { sphere(1.0) };
    assert!(!plain.wgsl.contains("struct Params"));
}

struct Gear {
    radius: f32,
    depth: f64,
}

impl Gear {
    fn scene(&self) -> Result<EmbeddedScene<impl ParamValues + Copy + use<>>, ParamError> {
        sdf_runtime::sdf! {
            let radius = { self.radius };
            cylinder(radius, { self.depth }).rotate_x(deg(90.0))
        }
    }
}

#[test]
fn rust_expressions_become_named_parameters() {
    let gear = Gear {
        radius: 0.7,
        depth: 0.75,
    };
    let embedded = gear.scene().expect("in range");
    let program = embedded.program();
    let names: Vec<&str> = program.params().iter().map(|p| p.name.as_str()).collect();
    // A block without a `let` is named by its position among all blocks.
    assert_eq!(names, ["radius", "block_1"]);
    assert_eq!(embedded.param_values(), vec![0.7, 0.75]);
    // The distance uses the values Rust computed: on the cylinder's side, 0.7 from its axis.
    let d = embedded.distance(Vec3::new(1.0, 0.0, 0.0));
    assert!((d - 0.3).abs() < 1e-6, "{d}");
    let interpreted = Tape::distance(&program)
        .evaluator_with::<f64>(&embedded.param_values())
        .distance(DVec3::new(0.0, 0.0, 1.0));
    assert!((interpreted - 0.25).abs() < 1e-6, "{interpreted}");
}
