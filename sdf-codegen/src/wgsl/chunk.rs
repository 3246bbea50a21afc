//! Splits long straight-line functions into parts of bounded size.
//!
//! naga's WGSL front end takes time quadratic in the number of expressions of one function
//! (its typifier re-walks the expression arena), and drivers compile huge functions slowly
//! too. So a function longer than [`PART`] statements (or [`PART_BYTES`] of text) becomes a
//! chain of part functions: each takes the point and the earlier values it reads, and returns
//! the values that later parts (or the result) read: the value itself if there is one, a
//! struct otherwise. Values keep their names across parts, so statement text moves unchanged.
//! If the calls are still too many, they are split the same way, level by level.

use std::collections::HashMap;
use std::fmt::Write;

/// A part function ends after this many statements...
pub(crate) const PART: usize = 32;
/// ...or once its statements' text reaches this many bytes (a proxy for naga's expression
/// count, which is what its cost grows with).
pub(crate) const PART_BYTES: usize = 1200;

/// One `let` of a straight-line function body.
pub(crate) struct Stmt {
    pub(crate) name: String,
    /// The WGSL type of the value.
    pub(crate) ty: String,
    pub(crate) text: String,
}

/// The statements as `let` lines of a function body.
pub(crate) fn lets(stmts: &[Stmt]) -> String {
    let mut text = String::new();
    for s in stmts {
        writeln!(text, "    let {} = {};", s.name, s.text).unwrap();
    }
    text
}

/// The identifiers an expression reads (not field or swizzle names after a `.`).
fn identifiers(text: &str) -> impl Iterator<Item = &str> {
    let bytes = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < bytes.len() {
            let start = i;
            if bytes[i].is_ascii_alphabetic() || bytes[i] == b'_' {
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                if start == 0 || bytes[start - 1] != b'.' {
                    return Some(&text[start..i]);
                }
            } else if bytes[i].is_ascii_digit() {
                // A number (possibly with an exponent): not an identifier.
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'.') {
                    i += 1;
                }
            } else {
                i += 1;
            }
        }
        None
    })
}

/// Writes `fn {name}(p: vec3<f32>) -> {ret_ty}` running the lines of `prologue`, then
/// computing `stmts` and returning `ret`.
///
/// Long bodies become part functions; if the calls of the parts are themselves too many, they
/// are split again, level by level, so that no function grows with the scene.
pub(crate) fn function(
    out: &mut String,
    name: &str,
    ret_ty: &str,
    prologue: &str,
    stmts: Vec<Stmt>,
    ret: &str,
) {
    let mut parts = String::new();
    let mut body = stmts;
    let mut level = 0;
    loop {
        let mut written = String::new();
        let Some(calls) = split(&mut written, &format!("{name}_part{level}_"), &body, ret) else {
            break;
        };
        // Keep a level only if it shrinks the body (not so if every value crosses every part).
        if calls.len() >= body.len() {
            break;
        }
        parts.push_str(&written);
        body = calls;
        level += 1;
    }
    out.push_str(&parts);
    writeln!(out, "fn {name}(p: vec3<f32>) -> {ret_ty} {{").unwrap();
    out.push_str(prologue);
    out.push_str(&lets(&body));
    writeln!(out, "    return {ret};\n}}\n").unwrap();
}

/// Splits `stmts` into part functions named `{prefix}{n}` (written to `parts`) and returns
/// the statements that call them; `None` if the statements fit in one function.
fn split(parts: &mut String, prefix: &str, stmts: &[Stmt], ret: &str) -> Option<Vec<Stmt>> {
    // Assign statements to parts.
    let mut part_of = Vec::with_capacity(stmts.len());
    let (mut part, mut count, mut bytes) = (0usize, 0usize, 0usize);
    for s in stmts {
        if count == PART || bytes >= PART_BYTES {
            (part, count, bytes) = (part + 1, 0, 0);
        }
        part_of.push(part);
        count += 1;
        bytes += s.text.len();
    }
    if part == 0 {
        return None;
    }
    let index: HashMap<&str, usize> = stmts
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.as_str(), i))
        .collect();
    let reads = |text: &str| -> Vec<usize> {
        let mut r: Vec<usize> = identifiers(text)
            .filter_map(|id| index.get(id).copied())
            .collect();
        r.sort_unstable();
        r.dedup();
        r
    };
    let deps: Vec<Vec<usize>> = stmts.iter().map(|s| reads(&s.text)).collect();
    let mut exported = vec![false; stmts.len()];
    for (j, d) in deps.iter().enumerate() {
        for &i in d {
            exported[i] |= part_of[i] != part_of[j];
        }
    }
    for i in reads(ret) {
        exported[i] = true;
    }
    let mut calls = Vec::new();
    let mut start = 0;
    for c in 0..=part {
        let end = start + part_of[start..].iter().take_while(|&&p| p == c).count();
        let range = start..end;
        start = end;
        let mut imports: Vec<usize> = range
            .clone()
            .flat_map(|j| deps[j].iter().copied())
            .filter(|&i| part_of[i] < c)
            .collect();
        imports.sort_unstable();
        imports.dedup();
        let exports: Vec<usize> = range.clone().filter(|&i| exported[i]).collect();
        if exports.is_empty() {
            continue;
        }
        let part_fn = format!("{prefix}{c}");
        let params: Vec<String> = std::iter::once("p: vec3<f32>".to_string())
            .chain(
                imports
                    .iter()
                    .map(|&i| format!("{}: {}", stmts[i].name, stmts[i].ty)),
            )
            .collect();
        let args: Vec<&str> = std::iter::once("p")
            .chain(imports.iter().map(|&i| stmts[i].name.as_str()))
            .collect();
        let call = format!("{part_fn}({})", args.join(", "));
        if let [only] = exports[..] {
            // One value leaves the part: return it as it is.
            let (name, ty) = (&stmts[only].name, &stmts[only].ty);
            writeln!(parts, "fn {part_fn}({}) -> {ty} {{", params.join(", ")).unwrap();
            parts.push_str(&lets(&stmts[range]));
            writeln!(parts, "    return {name};\n}}\n").unwrap();
            calls.push(Stmt {
                name: name.clone(),
                ty: ty.clone(),
                text: call,
            });
            continue;
        }
        let part_ty = format!("{part_fn}_out");
        writeln!(parts, "struct {part_ty} {{").unwrap();
        for &i in &exports {
            writeln!(parts, "    {}: {},", stmts[i].name, stmts[i].ty).unwrap();
        }
        writeln!(parts, "}}\n").unwrap();
        writeln!(parts, "fn {part_fn}({}) -> {part_ty} {{", params.join(", ")).unwrap();
        parts.push_str(&lets(&stmts[range]));
        let fields: Vec<&str> = exports.iter().map(|&i| stmts[i].name.as_str()).collect();
        writeln!(parts, "    return {part_ty}({});\n}}\n", fields.join(", ")).unwrap();
        // The part's result is named after its function (unique, and never a value name).
        let result = format!("{part_fn}_r");
        calls.push(Stmt {
            name: result.clone(),
            ty: part_ty,
            text: call,
        });
        for &i in &exports {
            let f = &stmts[i].name;
            calls.push(Stmt {
                name: f.clone(),
                ty: stmts[i].ty.clone(),
                text: format!("{result}.{f}"),
            });
        }
    }
    Some(calls)
}

#[cfg(test)]
mod tests {
    use super::identifiers;

    #[test]
    fn identifiers_skip_fields_and_numbers() {
        let ids: Vec<&str> =
            identifiers("max(v12.x, params.v3) * 1e-30 + g4[0] - vec3<f32>(0.5)").collect();
        assert_eq!(ids, ["max", "v12", "params", "g4", "vec3", "f32"]);
    }
}
