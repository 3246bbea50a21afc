//! The per-entry part of `docs/LANGUAGE.md`, generated from the table.
//!
//! `sdf-dsl/tests/language.rs` regenerates it and compares it with the file
//! (`UPDATE_LANGUAGE=1` rewrites the file), so the reference cannot fall behind the table.

use super::{ENTRIES, Entry, Field, Form, Rule};

/// The line before the generated part of `docs/LANGUAGE.md`.
pub const REFERENCE_BEGIN: &str = "<!-- BEGIN GENERATED: the table of sdf-dsl/src/shape/table.rs; edit it there, then run UPDATE_LANGUAGE=1 cargo test -p sdf-dsl --test language -->";
/// The line after it.
pub const REFERENCE_END: &str = "<!-- END GENERATED -->";

/// The size of each entry's picture, in pixels.
pub const PICTURE_SIZE: (u32, u32) = (128, 96);

/// The picture of an entry, relative to `docs/`.
pub fn picture_path(entry: &Entry) -> String {
    format!("images/language/{}.png", entry.name)
}

/// The generated reference: every entry of [`ENTRIES`] by form, with its signature,
/// arguments and their rules, exactness, formula, conditions, example and picture.
pub fn reference() -> String {
    let mut out = String::new();
    let sections: [(&str, &str, &[Form]); 3] = [
        (
            "Primitives",
            "All centred at the origin, with the conventions of Inigo Quilez's distance-function \
             catalogue (iquilezles.org/articles/distfunctions), whose function names (`sdBoxFrame`) \
             the formulas cite.",
            &[Form::Primitive],
        ),
        (
            "Combinations",
            "Functions of two or more shapes, `a` and `b` the operands' distances.",
            &[Form::Nary, Form::Binary],
        ),
        (
            "Transforms and domain operations",
            "Methods of a shape: `d` is the shape's distance, `p` the point where the result \
             is evaluated. For an operation, `exact` means it keeps the exactness of its shape.",
            &[Form::Method],
        ),
    ];
    for (title, intro, forms) in sections {
        out.push_str(&format!("## {title}\n\n{intro}\n\n"));
        for entry in ENTRIES.iter().filter(|e| forms.contains(&e.form)) {
            entry_section(&mut out, entry);
        }
    }
    out
}

fn entry_section(out: &mut String, entry: &Entry) {
    let (w, h) = PICTURE_SIZE;
    out.push_str(&format!("### {}\n\n", entry.name));
    out.push_str(&format!(
        "<img src=\"{}\" width=\"{w}\" height=\"{h}\" alt=\"{}\">\n\n",
        picture_path(entry),
        entry.example.replace('"', "&quot;")
    ));
    let doc: Vec<&str> = entry.doc.iter().map(|l| l.trim()).collect();
    out.push_str(&format!("`{}`: {}\n\n", entry.signature(), doc.join(" ")));
    let mut args: Vec<String> = entry.params.iter().map(argument).collect();
    match entry.form {
        Form::Binary => args.push("`a`, `b`: shapes".into()),
        Form::Nary => args.push("`a`, `b`, ...: one or more shapes".into()),
        Form::Primitive | Form::Method => {}
    }
    if args.is_empty() {
        args.push("none".into());
    }
    out.push_str(&format!("- arguments: {}\n", args.join("; ")));
    if let Some(op) = entry.operator {
        out.push_str(&format!("- also written: `a {op} b`\n"));
    }
    out.push_str(&format!("- distance: `{}`\n", entry.formula));
    let note = if entry.note.is_empty() {
        String::new()
    } else {
        format!(" ({})", entry.note)
    };
    out.push_str(&format!("- exactness: **{}**{note}\n", entry.label.text()));
    if !entry.constraint.is_empty() {
        out.push_str(&format!("- also checked: {}\n", entry.constraint));
    }
    out.push_str(&format!("- example: `{}`\n\n", entry.example));
}

/// "`r` (radius): number, positive".
fn argument(f: &Field) -> String {
    let scalar = matches!(f.kind, super::ArgKind::Num);
    let rule = match (f.rule, scalar) {
        (Rule::Any, _) => "any value".to_string(),
        (Rule::NonZero, _) => "not zero".to_string(),
        (rule, true) => rule.requirement().unwrap_or("any value").to_string(),
        (rule, false) => format!(
            "each component {}",
            rule.requirement().unwrap_or("any value")
        ),
    };
    format!("`{}` ({}): {}, {rule}", f.name, f.what, f.kind.name())
}
