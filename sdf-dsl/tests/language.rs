//! `docs/LANGUAGE.md` and its pictures against the language's table
//! (`sdf_dsl::shape::table`): the per-entry part of the document is generated from the table
//! and must match it (`UPDATE_LANGUAGE=1 cargo test -p sdf-dsl --test language` rewrites it);
//! every entry has its picture; every example shows its entry with the stated exactness.
//!
//! The pictures are written by the ignored test `write_the_pictures`:
//! `cargo test -p sdf-dsl --release --test language -- --ignored`.

use std::path::{Path, PathBuf};

use sdf_dsl::program::Exactness;
use sdf_dsl::shape::table::{
    ENTRIES, Entry, Form, Label, PICTURE_SIZE, REFERENCE_BEGIN, REFERENCE_END, find, picture_path,
    reference,
};
use sdf_dsl::syntax::{CONSTANTS, MAX_NESTING, builtin_signatures};
use sdf_dsl::{Camera, Program, lower, parse_scene};
use sdf_march::{self as march, Lighting, Picture, View};

fn docs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs")
}

fn language() -> String {
    let path = docs().join("LANGUAGE.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The document with its generated part made afresh from the table.
fn regenerated(text: &str) -> String {
    let (head, rest) = text
        .split_once(REFERENCE_BEGIN)
        .expect("docs/LANGUAGE.md has the line that begins the generated part");
    let (_, tail) = rest
        .split_once(REFERENCE_END)
        .expect("docs/LANGUAGE.md has the line that ends the generated part");
    format!(
        "{head}{REFERENCE_BEGIN}\n\n{}{REFERENCE_END}{tail}",
        reference()
    )
}

#[test]
fn the_reference_is_the_tables() {
    let text = language();
    let fresh = regenerated(&text);
    if std::env::var_os("UPDATE_LANGUAGE").is_some_and(|v| v == "1") {
        std::fs::write(docs().join("LANGUAGE.md"), &fresh).expect("writes docs/LANGUAGE.md");
        return;
    }
    if fresh != text {
        let line = fresh
            .lines()
            .zip(text.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| fresh.lines().count().min(text.lines().count()));
        panic!(
            "docs/LANGUAGE.md differs from the table from line {}: run \
             UPDATE_LANGUAGE=1 cargo test -p sdf-dsl --test language\n  table: {:?}\n  file:  {:?}",
            line + 1,
            fresh.lines().nth(line),
            text.lines().nth(line)
        );
    }
}

#[test]
fn the_written_part_describes_every_builtin_constant_and_limit() {
    let text = language();
    for signature in builtin_signatures() {
        assert!(
            text.contains(&format!("`{signature}`")),
            "docs/LANGUAGE.md does not describe `{signature}`"
        );
    }
    for (name, _) in CONSTANTS {
        assert!(text.contains(&format!("`{name}`")), "{name}");
    }
    assert!(text.contains(&format!("{MAX_NESTING} levels")));
    // Each entry once, as a section of the generated part.
    for entry in ENTRIES {
        let heading = format!("\n### {}\n", entry.name);
        assert_eq!(text.matches(&heading).count(), 1, "{}", entry.name);
    }
}

/// The width and height of a PNG file.
fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
    if bytes.len() < 24 || &bytes[..8] != b"\x89PNG\r\n\x1a\n" || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    Some((be(&bytes[16..20]), be(&bytes[20..24])))
}

#[test]
fn every_entry_has_its_picture_and_every_picture_its_entry() {
    for entry in ENTRIES {
        let path = docs().join(picture_path(entry));
        let bytes = std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; run cargo test -p sdf-dsl --release --test language -- --ignored",
                path.display()
            )
        });
        assert_eq!(png_size(&bytes), Some(PICTURE_SIZE), "{}", path.display());
    }
    let dir = docs().join("images/language");
    for file in std::fs::read_dir(&dir).expect("the pictures' folder") {
        let name = file.expect("an entry").file_name();
        let name = name.to_string_lossy();
        let stem = name.strip_suffix(".png").unwrap_or(&name);
        assert!(find(stem).is_some(), "{name} is no entry's picture");
    }
}

fn program(entry: &Entry) -> Program {
    let scene = parse_scene(entry.example).unwrap_or_else(|e| panic!("{}: {e}", entry.name));
    lower(&scene.shape).unwrap_or_else(|e| panic!("{}: {e}", entry.name))
}

#[test]
fn every_example_shows_its_entry_with_the_stated_exactness() {
    for entry in ENTRIES {
        let scene = parse_scene(entry.example).unwrap_or_else(|e| panic!("{}: {e}", entry.name));
        let op = scene.shape.op();
        assert_eq!(op.name(), entry.op, "the example of {}", entry.name);
        assert_eq!(op.fields(), entry.fields, "{}", entry.name);
        assert_eq!(op.label(), entry.label, "{}", entry.name);
        let stated = match entry.label {
            Label::Exact => Exactness::Exact,
            Label::Bound => Exactness::Bound,
            Label::NotBound => Exactness::NotBound,
        };
        assert_eq!(
            program(entry).info().exactness,
            stated,
            "the analysis of {}'s example against its label",
            entry.name
        );
    }
}

#[test]
fn the_table_is_consistent() {
    let mut names: Vec<&str> = ENTRIES.iter().map(|e| e.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), ENTRIES.len(), "two entries share a name");
    for entry in ENTRIES {
        assert!(std::ptr::eq(find(entry.name).expect("found"), entry));
        assert!(!entry.summary().is_empty(), "{} has no summary", entry.name);
        for text in [entry.formula, entry.example] {
            assert!(
                !text.contains('`'),
                "{}: {text:?} is written in backticks",
                entry.name
            );
        }
        // Every parameter is a field; every other field is set by the entry's name.
        for p in entry.params {
            assert!(entry.fields.contains(p), "{}: {}", entry.name, p.name);
        }
        assert_eq!(
            entry.operator.is_some(),
            matches!(entry.name, "union" | "intersect" | "subtract"),
            "{}",
            entry.name
        );
        // The arguments ShapeOp::args gives are the fields the user writes.
        let scene = parse_scene(entry.example).expect("parses");
        let args: Vec<&str> = scene.shape.op().args().map(|a| a.field.name).collect();
        let written: Vec<&str> = entry
            .fields
            .iter()
            .filter(|f| f.kind != sdf_dsl::shape::table::ArgKind::Axis)
            .map(|f| f.name)
            .collect();
        assert_eq!(args, written, "{}", entry.name);
        match entry.form {
            Form::Primitive => assert!(scene.shape.children().is_empty()),
            Form::Binary => assert_eq!(scene.shape.children().len(), 2),
            Form::Nary => assert!(!scene.shape.children().is_empty()),
            Form::Method => assert_eq!(scene.shape.children().len(), 1),
        }
    }
}

#[test]
fn args_give_each_value_with_its_rule() {
    use sdf_dsl::shape::table::{ArgRef, Rule};
    use sdf_dsl::shape::*;
    let s = sphere(2.0);
    let args: Vec<_> = s.op().args().collect();
    assert_eq!(args.len(), 1);
    assert_eq!((args[0].rule(), args[0].what()), (Rule::Positive, "radius"));
    assert!(matches!(args[0].value, ArgRef::Num(n) if n.as_const() == Some(2.0)));
    let p = plane(sdf_dsl::vec3(0.0, 1.0, 0.0), 1.0);
    let rules: Vec<_> = p.op().args().map(|a| (a.rule(), a.what())).collect();
    assert_eq!(rules, [(Rule::NonZero, "normal"), (Rule::Any, "offset")]);
    // rotate_x fills the axis itself; mirror_y's axis is no argument.
    let r = sphere(1.0).rotate_x(0.5);
    let ShapeOp::Rotate { axis, angle } = r.op() else {
        panic!("a rotation")
    };
    assert_eq!(axis.as_const(), Some(glam::Vec3::X));
    assert_eq!(angle.as_const(), Some(0.5));
    let m = sphere(1.0).mirror_y();
    assert!(matches!(m.op(), ShapeOp::Mirror { axis: Axis::Y }));
    assert_eq!(m.op().args().count(), 0);
    // Constant checks, as the parser reports them.
    let bad = sphere(-1.0);
    let faults: Vec<String> = bad
        .op()
        .args()
        .flat_map(|a| a.check_constants(bad.op().name()))
        .map(|f| f.message)
        .collect();
    assert_eq!(faults, ["the radius of `sphere` must be positive, got -1"]);
    assert!(Rule::Positive.admits(0.1, 2.0) && !Rule::Positive.admits(0.0, 2.0));
    assert!(Rule::NonNegative.admits(0.0, 0.0) && !Rule::NonNegative.admits(f64::NAN, 1.0));
    assert!(Rule::NonZero.admits_vector(&[-1.0, 0.0, 0.0], &[-0.5, 0.0, 0.0]));
    assert!(!Rule::NonZero.admits_vector(&[-1.0, 0.0, 0.0], &[1.0, 0.0, 0.0]));
    // The builder API's n-ary functions of nothing are empty.
    assert_eq!(union(Vec::new()).op().name(), "empty");
}

/// The example's arguments as the table's constructors take them, with `field` replaced by
/// `value`.
fn args_with(
    op: &sdf_dsl::shape::ShapeOp,
    entry: &Entry,
    field: &str,
    value: f32,
) -> Vec<sdf_dsl::shape::table::ArgValue> {
    use sdf_dsl::shape::table::{ArgRef, ArgValue};
    use sdf_dsl::{Num, V2, V3};
    let c = |v: f32| Num::constant(v);
    entry
        .params
        .iter()
        .map(|p| {
            let arg = op
                .args()
                .find(|a| a.field.name == p.name)
                .expect("an argument");
            match (arg.value, p.name == field) {
                (ArgRef::Num(_), true) => ArgValue::Num(c(value)),
                (ArgRef::V2(_), true) => ArgValue::V2(V2 {
                    x: c(value),
                    y: c(value),
                }),
                (ArgRef::V3(_), true) => ArgValue::V3(V3 {
                    x: c(value),
                    y: c(value),
                    z: c(value),
                }),
                (ArgRef::Num(n), false) => ArgValue::Num(n.clone()),
                (ArgRef::V2(v), false) => ArgValue::V2(v.clone()),
                (ArgRef::V3(v), false) => ArgValue::V3(v.clone()),
            }
        })
        .collect()
}

#[test]
fn the_tables_rules_are_the_rules_lowering_enforces() {
    use sdf_dsl::shape::table::Rule;
    use sdf_dsl::{Shape, Span};
    let mut checked = 0;
    for entry in ENTRIES {
        let scene = parse_scene(entry.example).expect("parses");
        let op = scene.shape.op();
        for param in entry.params {
            // A value that breaks the rule (none breaks `Any`).
            let bad = match param.rule {
                Rule::Any => continue,
                Rule::Positive | Rule::NonZero => 0.0,
                Rule::NonNegative => -1.0,
            };
            let args = args_with(op, entry, param.name, bad);
            let bad_op = entry.build(args, Span::default()).expect("builds");
            let said: Vec<String> = bad_op
                .args()
                .flat_map(|a| a.check_constants(bad_op.name()))
                .map(|f| f.message)
                .collect();
            assert!(
                !said.is_empty(),
                "{} ({}): the table finds nothing",
                entry.name,
                param.name
            );
            let shape = Shape::new(bad_op, scene.shape.children().to_vec(), Span::default());
            let lowered = lower(&shape).map(|_| ()).map_err(|e| e.message);
            assert_eq!(
                lowered,
                Err(said[0].clone()),
                "{} ({} = {bad}): lowering and the table disagree",
                entry.name,
                param.name
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "only {checked} rules were checked");
}

/// A view that frames the example: around its bounding box, or from afar where it has none.
fn view_of(program: &Program, width: u32, height: u32) -> View {
    let camera = match program.info().aabb {
        Some(b) if !b.is_empty() && b.min.is_finite() && b.max.is_finite() => {
            let look_at = ((b.min + b.max) * 0.5).as_vec3();
            let radius = ((b.max - b.min) * 0.5).length().max(0.3) as f32;
            let direction = glam::Vec3::new(0.9, 0.75, -1.6).normalize();
            Camera {
                position: look_at + direction * 2.9 * radius,
                look_at,
                zoom: 1.0,
            }
        }
        // Unbounded (a plane, a repetition): from low down, towards the horizon.
        _ => Camera {
            position: glam::Vec3::new(2.5, 1.2, -5.0),
            look_at: glam::Vec3::new(0.0, 0.6, 0.0),
            zoom: 1.0,
        },
    };
    View {
        camera,
        lighting: Lighting {
            occlusion: true,
            ..Lighting::default()
        },
        ..View::sized(width, height)
    }
}

/// The picture of an entry's example: rendered by the CPU mirror at twice the size and
/// averaged down (four samples a pixel).
fn picture(entry: &Entry) -> Vec<u8> {
    let (w, h) = PICTURE_SIZE;
    let program = program(entry);
    let view = view_of(&program, 2 * w, 2 * h);
    let render = march::render::<f32>(&program, &view).unwrap_or_else(|e| panic!("{e}"));
    let big = render.rgb8(Picture::Color, view.settings.max_steps);
    let mut out = Vec::with_capacity((w * h * 3) as usize);
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let at = |dx: u32, dy: u32| {
                    big[(((2 * y + dy) * 2 * w + 2 * x + dx) * 3 + c) as usize] as u32
                };
                out.push(((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4) as u8);
            }
        }
    }
    out
}

#[test]
#[ignore = "writes docs/images/language/*.png; run after changing the table (in release: it renders)"]
fn write_the_pictures() {
    let dir = docs().join("images/language");
    std::fs::create_dir_all(&dir).expect("the pictures' folder");
    let (w, h) = PICTURE_SIZE;
    // With LANGUAGE_SHEET=FILE.png, every picture on one sheet too, eight to a row.
    let columns = 8;
    let rows = ENTRIES.len().div_ceil(columns) as u32;
    let mut sheet = image::RgbImage::new(w * columns as u32, h * rows);
    for (i, entry) in ENTRIES.iter().enumerate() {
        let image = image::RgbImage::from_raw(w, h, picture(entry)).expect("the size");
        let path = docs().join(picture_path(entry));
        image
            .save_with_format(&path, image::ImageFormat::Png)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (x, y) = ((i % columns) as u32 * w, (i / columns) as u32 * h);
        image::imageops::replace(&mut sheet, &image, x as i64, y as i64);
    }
    if let Some(path) = std::env::var_os("LANGUAGE_SHEET") {
        sheet.save(&path).expect("writes the sheet");
    }
}
