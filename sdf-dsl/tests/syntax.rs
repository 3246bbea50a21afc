//! The text form: every fault of the language's "Errors" section gives one clear error at the
//! right line and column; nesting is limited; long flat chains work; no input panics.

use sdf_dsl::program::LowerErrorKind;
use sdf_dsl::syntax::{MAX_NESTING, parse_scene, parse_text};
use sdf_dsl::{Span, lower};

/// The first error of a scene, from parsing or lowering, as (line, column, message).
fn first_error(source: &str) -> (u32, u32, String) {
    let error = |span: Span, message: String| (span.line, span.column, message);
    match parse_scene(source) {
        Err(e) => error(e.span, e.message),
        Ok(scene) => match lower(&scene.shape) {
            Err(e) => error(e.span, e.message),
            Ok(_) => panic!("expected an error for {source:?}"),
        },
    }
}

fn expect(source: &str, line: u32, column: u32, needle: &str) {
    let (l, c, message) = first_error(source);
    assert_eq!(
        (l, c),
        (line, column),
        "wrong place for {source:?}: {message}"
    );
    assert!(
        message.contains(needle),
        "message for {source:?} is {message:?}, wanted {needle:?}"
    );
}

#[test]
fn unknown_names_point_at_the_name() {
    expect("sphere(r)", 1, 8, "unknown name `r`");
    expect(
        "let a = sphere(1.0);\nsphre(2.0) | a",
        2,
        1,
        "unknown function `sphre`; did you mean `sphere`?",
    );
    expect(
        "sphere(1.0).rotat_y(1.0)",
        1,
        13,
        "unknown method `rotat_y`; did you mean `rotate_y`?",
    );
    expect("translate(sphere(1.0))", 1, 1, "is a method");
}

#[test]
fn wrong_argument_counts_and_types() {
    expect(
        "sphere(1.0, 2.0)",
        1,
        1,
        "`sphere` takes 1 argument (r), got 2",
    );
    expect("box3(vec3(1.0, 2.0))", 1, 6, "`vec3` takes 3 arguments");
    expect(
        "box3(1.0)",
        1,
        6,
        "argument 1 of `box3` (half) must be a vec3, got a number",
    );
    expect(
        "sphere(vec3(1.0, 1.0, 1.0))",
        1,
        8,
        "must be a number, got a vec3",
    );
    expect(
        "let s = sphere(1.0);\nsphere(s)",
        2,
        8,
        "must be a number, got a shape",
    );
    expect(
        "sphere(1.0) | 2.0",
        1,
        13,
        "cannot apply `|` to a shape and a number",
    );
    expect("sphere(1.0).translate(1.0)", 1, 23, "must be a vec3");
}

#[test]
fn degenerate_numbers_are_errors_at_their_text() {
    expect(
        "sphere(-1.0)",
        1,
        8,
        "radius of `sphere` must be positive, got -1",
    );
    expect("sphere(0.0)", 1, 8, "must be positive, got 0");
    expect(
        "torus(1.0, 0.3).onion(0.0)",
        1,
        23,
        "thickness of `onion` must be positive",
    );
    expect("sphere(0.0 / 0.0)", 1, 8, "not finite");
    expect("sphere(1.0).scale(1e30 * 1e30)", 1, 19, "not finite");
    expect("sphere(1e39)", 1, 8, "out of the range of f32");
    // The square root is the evaluators' guarded one, as on the GPU: sqrt(max(x, 0)).
    expect("sphere(sqrt(-1.0))", 1, 8, "must be positive, got 0");
    expect("let r = param(0.0 / 0.0);\nsphere(1.0)", 1, 9, "not finite");
    expect(
        "let r = param(-2.0);\nsphere(r)",
        2,
        8,
        "must be positive for every value of its parameters, but reaches -4 (`r` in -4..-1)",
    );
    expect(
        "plane(vec3(0.0, 0.0, 0.0), 1.0)",
        1,
        12,
        "normal of `plane` is zero",
    );
    expect("cone(2.0, 1.0)", 1, 6, "below pi/2");
    expect(
        "infinite_cylinder(0.5).twist(1.0)",
        1,
        1,
        "needs a bounded shape",
    );
}

#[test]
fn statements_and_structure() {
    expect("let a = 1.0;", 1, 1, "a scene must end with a shape");
    expect("sphere(1.0);", 1, 1, "drops it");
    expect(
        "1.0",
        1,
        1,
        "last expression of a scene must be a shape, got a number",
    );
    expect("sphere(1.0) sphere(2.0)", 1, 13, "expected `;`");
    expect(
        "param(1.0); sphere(1.0)",
        1,
        1,
        "must be the value of a `let`",
    );
    expect(
        "camera(vec3(0.0, 0.0, -3.0), vec3(0.0, 0.0, -3.0), 1.0);\nsphere(1.0)",
        1,
        1,
        "placed at its look-at point",
    );
    expect(
        "camera(vec3(0.0, 3.0, 0.0), vec3(0.0, 0.0, 0.0), 1.0);\nsphere(1.0)",
        1,
        1,
        "straight up or down",
    );
    expect(
        "sphere(1.0) || sphere(2.0)",
        1,
        13,
        "`||` and `&&` are not scene operators",
    );
    expect("sphere({ 1.0 })", 1, 8, "only allowed inside `sdf!{}`");
    expect("sphere(\"1\")", 1, 8, "is not a number");
}

#[test]
fn several_faults_are_reported_together() {
    let errors = match parse_text("let a = sphre(1.0);\nlet b = box3(1.0);\nsphere(1.0)") {
        Err(errors) => errors,
        Ok(_) => panic!("expected errors"),
    };
    let lines: Vec<u32> = errors.iter().map(|e| e.span.line).collect();
    assert_eq!(lines, [1, 2], "{errors:?}");
}

#[test]
fn a_scene_with_everything_parses() {
    let source = r#"
        // a `.sdf` file
        /// doc comments are comments too
        let r = param(1.0);
        let body = sphere(r) | box3(vec3(0.5, 0.5, 0.5)).translate(vec3(1.2, 0.0, 0.0));
        camera(vec3(0.0, 0.0, -3.0), vec3(0.0, 0.0, 0.0), 1.0);
        light(vec3(-0.5, 0.8, -0.6));
        smooth_union(0.25, body, plane(vec3(0.0, 1.0, 0.0), 1.0)).color(vec3(0.9, 0.4, 0.2))
    "#;
    let scene = parse_scene(source).expect("parses");
    assert_eq!(
        scene.camera.expect("camera").position,
        glam::Vec3::new(0.0, 0.0, -3.0)
    );
    assert_eq!(scene.light, Some(glam::Vec3::new(-0.5, 0.8, -0.6)));
    let program = lower(&scene.shape).expect("lowers");
    assert_eq!(program.params().len(), 1);
    assert_eq!(program.params()[0].name, "r");
}

fn nested(depth: usize) -> String {
    format!("sphere({}1.0{})", "(".repeat(depth), ")".repeat(depth))
}

#[test]
fn nesting_is_limited_and_reported_where_the_limit_is_crossed() {
    // `sphere(` is one level; MAX_NESTING - 1 more parentheses still parse.
    let ok = nested(MAX_NESTING - 1);
    assert!(parse_scene(&ok).is_ok());
    let deep = nested(100_000);
    let (line, column, message) = first_error(&deep);
    assert_eq!(line, 1);
    // The group that opens at level MAX_NESTING + 1: after "sphere(" and MAX_NESTING - 1 more.
    assert_eq!(column as usize, "sphere(".len() + MAX_NESTING);
    assert!(message.contains("nesting deeper than 256"), "{message}");
}

#[test]
fn the_parser_stays_within_a_small_stack_at_the_nesting_limit() {
    let source = nested(MAX_NESTING - 1);
    let worker = std::thread::Builder::new().stack_size(2 << 20);
    let handle = worker
        .spawn(move || parse_scene(&source).is_ok())
        .expect("spawn");
    assert!(handle.join().expect("no stack overflow"));
}

#[test]
fn flat_chains_of_100_000_terms_parse_lower_and_drop() {
    let n = 100_000;
    let terms: Vec<String> = (0..n)
        .map(|i| format!("sphere(0.5).translate(vec3({}.0, 0.0, 0.0))", i % 1000))
        .collect();
    let union = terms.join(" | ");
    let subtract = terms.join(" - ");
    let negations = format!("sphere({}1.0)", "- ".repeat(n));
    let sum = format!("sphere({})", vec!["0.00001"; n].join(" + "));
    let worker = std::thread::Builder::new().stack_size(1 << 20);
    worker
        .spawn(move || {
            for source in [union, subtract, negations, sum] {
                let scene = parse_scene(&source).expect("parses");
                lower(&scene.shape).expect("lowers");
            }
        })
        .expect("spawn")
        .join()
        .expect("no stack overflow");
}

#[test]
fn the_union_of_a_flat_chain_is_one_node() {
    let source = vec!["sphere(1.0)"; 1000].join(" | ");
    let scene = parse_scene(&source).expect("parses");
    assert_eq!(scene.shape.children().len(), 1000);
}

#[test]
fn lowering_errors_have_kinds() {
    let scene = parse_scene("sphere(-1.0)").expect("parses");
    assert_eq!(
        lower(&scene.shape).unwrap_err().kind,
        LowerErrorKind::OutOfRange
    );
}

mod no_panics {
    use proptest::prelude::*;

    const PIECES: &[&str] = &[
        "sphere",
        "box3",
        "vec3",
        "vec2",
        "(",
        ")",
        ",",
        "1.0",
        "-",
        "|",
        "&",
        "+",
        "*",
        "/",
        ".",
        "translate",
        "let",
        "=",
        ";",
        "x",
        "param",
        "twist",
        "{",
        "}",
        "[",
        "]",
        "1e40",
        "0",
        "union",
        "smooth_union",
        "camera",
        "\"",
        "'",
        "#",
        "//",
        "/*",
        "*/",
        "\n",
        " ",
        "é",
        "\0",
        "repeat",
        "round",
        "mirror_x",
        "empty",
        "PI",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, .. ProptestConfig::default() })]

        #[test]
        fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
            if let Ok(scene) = sdf_dsl::parse_scene(&text) {
                let _ = sdf_dsl::lower(&scene.shape);
            }
        }

        #[test]
        fn token_soup_never_panics(pieces in proptest::collection::vec(0..PIECES.len(), 0..60)) {
            let text: String = pieces.iter().map(|&i| PIECES[i]).collect::<Vec<_>>().join(" ");
            if let Ok(scene) = sdf_dsl::parse_scene(&text) {
                let _ = sdf_dsl::lower(&scene.shape);
            }
        }
    }
}
