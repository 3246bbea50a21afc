//! Splits long straight-line functions into parts of bounded size.
//!
//! naga's WGSL front end takes time quadratic in the number of expressions of one function
//! (its typifier re-walks the expression arena), and drivers compile huge functions slowly
//! too. So a function longer than [`PART`] statements becomes a chain of part functions: each
//! takes the point and the earlier values it reads, and returns the values that later parts
//! (or the result) read, in a struct. Values keep their names across parts, so statement text
//! moves unchanged.

use std::collections::HashMap;
use std::fmt::Write;

/// Statements per part function.
pub(crate) const PART: usize = 32;

/// One `let` of a straight-line function body.
pub(crate) struct Stmt {
    pub(crate) name: String,
    /// The WGSL type of the value.
    pub(crate) ty: String,
    pub(crate) text: String,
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

/// Writes `fn {name}(p: vec3<f32>) -> {ret_ty}` computing `stmts` and returning `ret`.
pub(crate) fn function(out: &mut String, name: &str, ret_ty: &str, stmts: &[Stmt], ret: &str) {
    writeln!(out, "fn {name}(p: vec3<f32>) -> {ret_ty} {{").unwrap();
    if stmts.len() <= PART {
        for s in stmts {
            writeln!(out, "    let {} = {};", s.name, s.text).unwrap();
        }
        writeln!(out, "    return {ret};\n}}\n").unwrap();
        return;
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
    let part = |i: usize| i / PART;
    let mut exported = vec![false; stmts.len()];
    for (j, d) in deps.iter().enumerate() {
        for &i in d {
            exported[i] |= part(i) != part(j);
        }
    }
    for i in reads(ret) {
        exported[i] = true;
    }
    let mut parts = String::new();
    let mut calls = String::new();
    for c in 0..stmts.len().div_ceil(PART) {
        let range = c * PART..((c + 1) * PART).min(stmts.len());
        let mut imports: Vec<usize> = range
            .clone()
            .flat_map(|j| deps[j].iter().copied())
            .filter(|&i| part(i) < c)
            .collect();
        imports.sort_unstable();
        imports.dedup();
        let exports: Vec<usize> = range.clone().filter(|&i| exported[i]).collect();
        if exports.is_empty() {
            continue;
        }
        let (part_fn, part_ty) = (format!("{name}_part{c}"), format!("{name}_Part{c}"));
        writeln!(parts, "struct {part_ty} {{").unwrap();
        for &i in &exports {
            writeln!(parts, "    {}: {},", stmts[i].name, stmts[i].ty).unwrap();
        }
        writeln!(parts, "}}\n").unwrap();
        let params: Vec<String> = std::iter::once("p: vec3<f32>".to_string())
            .chain(
                imports
                    .iter()
                    .map(|&i| format!("{}: {}", stmts[i].name, stmts[i].ty)),
            )
            .collect();
        writeln!(parts, "fn {part_fn}({}) -> {part_ty} {{", params.join(", ")).unwrap();
        for s in &stmts[range] {
            writeln!(parts, "    let {} = {};", s.name, s.text).unwrap();
        }
        let fields: Vec<&str> = exports.iter().map(|&i| stmts[i].name.as_str()).collect();
        writeln!(parts, "    return {part_ty}({});\n}}\n", fields.join(", ")).unwrap();
        let args: Vec<&str> = std::iter::once("p")
            .chain(imports.iter().map(|&i| stmts[i].name.as_str()))
            .collect();
        writeln!(calls, "    let part{c} = {part_fn}({});", args.join(", ")).unwrap();
        for f in fields {
            writeln!(calls, "    let {f} = part{c}.{f};").unwrap();
        }
    }
    // The parts go before the function that calls them.
    let header_at = out.rfind(&format!("fn {name}(")).expect("just written");
    out.insert_str(header_at, &parts);
    out.push_str(&calls);
    writeln!(out, "    return {ret};\n}}\n").unwrap();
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
