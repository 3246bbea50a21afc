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
    // (Scene text with a constant negative radius fails to parse: the builder API's does not.)
    let shape = sdf_dsl::shape::sphere(-1.0);
    assert_eq!(lower(&shape).unwrap_err().kind, LowerErrorKind::OutOfRange);
    let scene = parse_scene("let r = param(-1.0);\nsphere(r)").expect("parses");
    assert_eq!(
        lower(&scene.shape).unwrap_err().kind,
        LowerErrorKind::OutOfRange
    );
}

/// Every error of a scene, as (line, column, message).
fn all_errors(source: &str) -> Vec<(u32, u32, String)> {
    match parse_text(source) {
        Err(errors) => errors
            .into_iter()
            .map(|e| (e.span.line, e.span.column, e.message))
            .collect(),
        Ok(_) => panic!("expected errors for {source:?}"),
    }
}

#[test]
fn the_end_of_the_input_is_reported_just_past_the_last_token() {
    expect(
        "sphere(1.0) |",
        1,
        14,
        "expected an expression, found the end of the input",
    );
    expect(
        "let a = sphere(1.0);\nsphere(1.0) &  ",
        2,
        14,
        "found the end of the input",
    );
    expect("let r = 1.0", 1, 12, "expected `;` after `let`");
    expect("sphere(1.0).", 1, 13, "identifier");
    expect("let", 1, 4, "identifier");
    expect("let r", 1, 6, "expected `=`");
    expect("-", 1, 2, "found the end of the input");
    // Inside parentheses the closing one is the end.
    expect("sphere(1.0 |)", 1, 13, "found the end of the input");
    // The caret lands just past the `|`.
    let source = "sphere(1.0) |";
    let e = parse_scene(source).unwrap_err();
    let rendered = sdf_dsl::syntax::render_error("a.sdf", source, e.span, &e.message);
    assert!(
        rendered.contains("1 | sphere(1.0) |\n  |              ^\n"),
        "{rendered}"
    );
}

#[test]
fn a_failed_let_reports_nothing_more_where_its_name_is_used() {
    let errors = all_errors(
        "let a = sphre(1.0);\nlet b = a | sphere(-1.0);\nlet c = vec3(a, 1.0, 2.0);\nb.translate(c).rotate_x(a) | union(a, b)",
    );
    let wanted = [
        (1, 9, "unknown function `sphre`; did you mean `sphere`?"),
        (2, 20, "the radius of `sphere` must be positive, got -1"),
    ];
    assert_eq!(errors.len(), wanted.len(), "{errors:?}");
    for ((l, c, m), (wl, wc, wm)) in errors.iter().zip(wanted) {
        assert_eq!((*l, *c, m.as_str()), (wl, wc, wm), "{errors:?}");
    }
    // A `let` of a statement, and a `let` without its `;`, too.
    let errors = all_errors("let a = camera(vec3(0.0, 0.0, -3.0), vec3(0.0, 0.0, 0.0), 1.0);\na");
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].2.contains("no value to bind"), "{errors:?}");
    // A method of a failed value is still checked itself.
    let errors = all_errors("let a = sphre(1.0);\na.rotat_x(1.0)");
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(
        errors[1].2.contains("unknown method `rotat_x`"),
        "{errors:?}"
    );
}

#[test]
fn constant_arguments_are_checked_while_parsing_with_the_other_faults() {
    let errors = all_errors(
        "let a = sphere(-1.0);\nlet b = sphre(1.0);\nbox3(vec3(0.5, -1.0, 0.5)) | plane(vec3(0.0, 0.0, 0.0), 1.0) | a.onion(0.0)",
    );
    let wanted = [
        (1, 16, "the radius of `sphere` must be positive, got -1"),
        (2, 9, "unknown function `sphre`"),
        (
            3,
            16,
            "the half-extents of `box3` must be zero or positive, got -1",
        ),
        (3, 41, "the normal of `plane` is zero"),
        (3, 72, "the thickness of `onion` must be positive, got 0"),
    ];
    assert_eq!(errors.len(), wanted.len(), "{errors:?}");
    for ((l, c, m), (wl, wc, wm)) in errors.iter().zip(wanted) {
        assert_eq!((*l, *c), (wl, wc), "{m}");
        assert!(m.contains(wm), "{m:?} should contain {wm:?}");
    }
    // Non-finite constants, with lowering's words.
    expect(
        "sphere(1.0).scale(1e30 * 1e30)",
        1,
        19,
        "this number is not finite (inf)",
    );
    // Parameters are left to lowering, which knows their ranges.
    assert!(parse_scene("let r = param(-1.0);\nsphere(r)").is_ok());
    // A rotation's fixed axis and a mirror's axis are not the user's to get wrong.
    assert!(parse_scene("sphere(1.0).rotate_x(0.0).mirror_y()").is_ok());
}

#[test]
fn methods_and_functions_are_told_apart() {
    expect("sphere(1.0).sphere(2.0)", 1, 13, "`sphere` is a function");
    expect("translate(sphere(1.0))", 1, 1, "is a method");
    expect("sphere(1.0) | mirror_x", 1, 15, "`mirror_x` is a method");
    expect("sphere(1.0) | box3", 1, 15, "`box3` is a function");
}

fn param_of(source: &str) -> sdf_dsl::program::Param {
    let scene = parse_scene(source).unwrap_or_else(|e| panic!("{source}: {e}"));
    let program = lower(&scene.shape).unwrap_or_else(|e| panic!("{source}: {e}"));
    program.params()[0].clone()
}

#[test]
fn parameters_take_ranges() {
    use sdf_dsl::ParamRange;
    let p = param_of("let r = param(0.8, 0.1..2.0);\nsphere(r)");
    assert_eq!((p.name.as_str(), p.default), ("r", 0.8));
    assert_eq!(p.range, ParamRange::new(0.1, 2.0));
    let p = param_of("let r = param(0.8, 0.1..=2.0);\nsphere(r)");
    assert_eq!(p.range, ParamRange::new(0.1, 2.0));
    let p = param_of("let a = param(0.0, -PI..PI);\nsphere(1.0).rotate_y(a)");
    assert_eq!(
        p.range,
        ParamRange::new(-std::f32::consts::PI, std::f32::consts::PI)
    );
    let p = param_of("let a = param(deg(30.0), deg(10.0)..deg(80.0));\nsphere(1.0).rotate_y(a)");
    assert_eq!(
        p.range,
        ParamRange::new(10f32.to_radians(), 80f32.to_radians())
    );
    let p = param_of("let r = param(1, 1..2);\nsphere(r)");
    assert_eq!(p.range, ParamRange::new(1.0, 2.0));
    // Both ends included; one point is a range.
    let p = param_of("let r = param(2.0, 2.0..2.0);\nsphere(r)");
    assert_eq!(p.range, ParamRange::new(2.0, 2.0));
    // Without one: half to twice the default.
    let p = param_of("let r = param(0.8);\nsphere(r)");
    assert_eq!(p.range, ParamRange::around(0.8));
}

#[test]
fn bad_parameter_ranges_are_errors_at_their_tokens() {
    expect(
        "let r = param(0.8, 2.0..0.1);\nsphere(r)",
        1,
        20,
        "the range of parameter `r` is reversed (2 > 0.1): write the smaller end first",
    );
    expect(
        "let r = param(3.0, 0.1..2.0);\nsphere(r)",
        1,
        15,
        "the default of parameter `r` (3) is outside its range 0.1..2",
    );
    expect(
        "let a = param(0.5);\nlet r = param(0.8, a..2.0);\nsphere(r)",
        2,
        20,
        "the lower end of the range of parameter `r` must be a constant",
    );
    expect(
        "let r = param(0.8, 0.1..1e30 * 1e30);\nsphere(r)",
        1,
        25,
        "the upper end of the range of parameter `r` is not finite (inf)",
    );
    expect(
        "let r = param(0.8, 0.1..);\nsphere(r)",
        1,
        23,
        "needs its upper end",
    );
    expect(
        "let r = param(0.8, ..2.0);\nsphere(r)",
        1,
        20,
        "needs its lower end",
    );
    expect(
        "let r = param(0.8, 0.1...2.0);\nsphere(r)",
        1,
        23,
        "not `lo...hi`",
    );
    expect(
        "let r = param(0.8, vec2(0.1, 0.2)..2.0);\nsphere(r)",
        1,
        20,
        "the ends of a range must be numbers, got a vec2",
    );
    expect(
        "let r = param(0.8, 1.0);\nsphere(r)",
        1,
        20,
        "argument 2 of `param` (range) must be a range `lo..hi`, got a number",
    );
    expect(
        "let r = param(0.8, 0.1..2.0, 3.0);\nsphere(r)",
        1,
        9,
        "`param` takes 1 or 2 arguments (default, range), got 3",
    );
    expect(
        "sphere(0.1..2.0)",
        1,
        8,
        "argument 1 of `sphere` (r) must be a number, got a range",
    );
    expect(
        "let r = 0.1..2.0;\nsphere(r)",
        1,
        12,
        "only allowed as the range of a parameter",
    );
    expect(
        "sphere((0.1..2.0))",
        1,
        12,
        "only allowed as the range of a parameter",
    );
    expect(
        "let a = param(0.5);\nlet r = param(a, 0.1..2.0);\nsphere(r)",
        2,
        15,
        "the default of `param(..)` must be a constant",
    );
}

#[test]
fn rust_blocks_take_ranges_too() {
    use sdf_dsl::ParamRange;
    use sdf_dsl::syntax::{RUST_BLOCK_DEFAULT, parse_tokens};
    let parsed = |source: &str| {
        let tokens: proc_macro2::TokenStream = source.parse().expect("tokens");
        parse_tokens(tokens, true).unwrap_or_else(|f| panic!("{source}: {:?}", f.errors))
    };
    // A bare block is a parameter named after its `let`, around RUST_BLOCK_DEFAULT.
    let p = parsed("let radius = { ring.radius };\nsphere(radius)");
    assert_eq!(p.rust_blocks.len(), 1);
    let block = &p.rust_blocks[0];
    assert_eq!(block.param, "radius");
    assert_eq!(block.range, ParamRange::around(RUST_BLOCK_DEFAULT));
    assert_eq!(block.default, RUST_BLOCK_DEFAULT);
    // `param({ .. }, lo..hi)` gives it a range, which the Program's parameter has too.
    let p = parsed("let radius = param({ ring.radius }, 0.1..5.0);\nsphere(radius)");
    assert_eq!(p.rust_blocks.len(), 1);
    let block = &p.rust_blocks[0];
    assert_eq!(block.param, "radius");
    assert_eq!(block.range, ParamRange::new(0.1, 5.0));
    assert_eq!(block.default, RUST_BLOCK_DEFAULT);
    assert_eq!(block.tokens.to_string(), "ring . radius");
    let program = lower(&p.scene.shape).expect("lowers");
    assert_eq!(program.params().len(), 1);
    assert_eq!(program.params()[0].name, "radius");
    assert_eq!(program.params()[0].range, ParamRange::new(0.1, 5.0));
    // A range that leaves out RUST_BLOCK_DEFAULT moves the compile-time value into it.
    let p = parsed("let r = param({ 3.0 }, 2.0..5.0);\nsphere(r)");
    assert_eq!(p.rust_blocks[0].default, 2.0);
    assert_eq!(
        lower(&p.scene.shape).expect("lowers").params()[0].default,
        2.0
    );
    // Blocks without a `let` are numbered.
    let p = parsed("sphere({ a }) | sphere({ b })");
    let names: Vec<&str> = p.rust_blocks.iter().map(|b| b.param.as_str()).collect();
    assert_eq!(names, ["block_0", "block_1"]);
    // Only the block itself may be the default: not arithmetic on it.
    let tokens: proc_macro2::TokenStream = "let r = param({ a } * 2.0, 0.1..5.0);\nsphere(r)"
        .parse()
        .expect("tokens");
    let failed = parse_tokens(tokens, true).err().expect("fails");
    assert!(
        failed.errors[0]
            .message
            .contains("a constant or a braced Rust expression"),
        "{:?}",
        failed.errors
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
