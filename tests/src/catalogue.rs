//! Scenes covering every primitive and operation of the language, as scene text (so that the
//! parser is part of every test that uses them).

use sdf_dsl::Program;

/// One scene of the catalogue.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    pub name: &'static str,
    pub source: &'static str,
    /// For primitives, the exactness that `docs/LANGUAGE.md` states (its table's label).
    pub stated: Option<Stated>,
    /// The entry of the language's table (`sdf_dsl::shape::table::ENTRIES`) the scene shows;
    /// `None` for a scene of a feature that is no entry (parameters, arithmetic).
    pub entry: Option<&'static str>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stated {
    Exact,
    Bound,
}

impl Case {
    pub fn program(&self) -> Program {
        let scene =
            sdf_dsl::parse_scene(self.source).unwrap_or_else(|e| panic!("{}: {e}", self.name));
        sdf_dsl::lower(&scene.shape).unwrap_or_else(|e| panic!("{}: {e}", self.name))
    }
}

const fn prim(name: &'static str, source: &'static str, stated: Stated) -> Case {
    Case {
        name,
        source,
        stated: Some(stated),
        entry: Some(name),
    }
}
const fn op(name: &'static str, source: &'static str) -> Case {
    shows(name, name, source)
}
/// A scene named apart from the entry it shows (a second scene of it, or another form).
const fn shows(name: &'static str, entry: &'static str, source: &'static str) -> Case {
    Case {
        name,
        source,
        stated: None,
        entry: Some(entry),
    }
}
/// A scene of a language feature that is no entry of the table.
const fn feature(name: &'static str, source: &'static str) -> Case {
    Case {
        name,
        source,
        stated: None,
        entry: None,
    }
}

use Stated::{Bound, Exact};

pub const PRIMITIVES: &[Case] = &[
    prim("sphere", "sphere(1.0)", Exact),
    prim("box3", "box3(vec3(1.0, 0.5, 0.75))", Exact),
    prim("round_box", "round_box(vec3(1.0, 0.5, 0.75), 0.2)", Exact),
    prim("box_frame", "box_frame(vec3(1.0, 0.8, 0.6), 0.1)", Exact),
    prim("torus", "torus(1.0, 0.3)", Exact),
    prim("capped_torus", "capped_torus(2.0, 1.0, 0.25)", Exact),
    prim("link", "link(0.5, 0.6, 0.2)", Exact),
    prim("cylinder", "cylinder(0.7, 1.0)", Exact),
    prim("infinite_cylinder", "infinite_cylinder(0.5)", Exact),
    prim("cone", "cone(0.5, 1.5)", Exact),
    prim("capped_cone", "capped_cone(0.8, 0.9, 0.3)", Exact),
    prim("round_cone", "round_cone(0.5, 0.2, 1.2)", Exact),
    prim("plane", "plane(vec3(0.3, 1.0, -0.2), 0.4)", Exact),
    prim("hex_prism", "hex_prism(vec2(0.8, 0.5))", Exact),
    prim("tri_prism", "tri_prism(vec2(0.9, 0.4))", Bound),
    prim(
        "capsule",
        "capsule(vec3(-0.5, -0.3, 0.1), vec3(0.6, 0.4, -0.2), 0.3)",
        Exact,
    ),
    prim("ellipsoid", "ellipsoid(vec3(1.0, 0.5, 0.3))", Bound),
    prim("octahedron", "octahedron(1.0)", Exact),
    prim("pyramid", "pyramid(1.3)", Exact),
];

pub const OPERATIONS: &[Case] = &[
    op("empty", "empty()"),
    op(
        "union",
        "sphere(0.7).translate(vec3(0.5, 0.0, 0.0)) | box3(vec3(0.4, 0.6, 0.5)).translate(vec3(-0.6, 0.2, 0.0))",
    ),
    shows(
        "union_n",
        "union",
        "union(sphere(0.4), torus(0.8, 0.2), cylinder(0.2, 1.2))",
    ),
    op("intersect", "sphere(1.0) & box3(vec3(0.8, 0.8, 0.8))"),
    shows(
        "intersect_n",
        "intersect",
        "intersect(sphere(1.2), box3(vec3(0.9, 0.9, 0.9)), cylinder(0.8, 2.0))",
    ),
    op("subtract", "box3(vec3(0.8, 0.8, 0.8)) - sphere(1.0)"),
    op("xor", "xor(sphere(0.9), box3(vec3(0.7, 0.7, 0.7)))"),
    op(
        "smooth_union",
        "smooth_union(0.4, sphere(0.6).translate(vec3(0.5, 0.0, 0.0)), sphere(0.6).translate(vec3(-0.5, 0.0, 0.0)))",
    ),
    op(
        "smooth_intersect",
        "smooth_intersect(0.3, sphere(1.0), box3(vec3(0.8, 0.8, 0.8)))",
    ),
    op(
        "smooth_subtract",
        "smooth_subtract(0.3, box3(vec3(0.8, 0.8, 0.8)), sphere(1.0))",
    ),
    op(
        "translate",
        "box3(vec3(0.5, 0.3, 0.4)).translate(vec3(0.3, -0.2, 0.1))",
    ),
    op("rotate_x", "box3(vec3(0.9, 0.3, 0.5)).rotate_x(0.7)"),
    op("rotate_y", "box3(vec3(0.9, 0.3, 0.5)).rotate_y(deg(30.0))"),
    op("rotate_z", "box3(vec3(0.9, 0.3, 0.5)).rotate_z(-1.2)"),
    shows(
        "rotate_axis",
        "rotate",
        "box3(vec3(0.9, 0.3, 0.5)).rotate(vec3(1.0, 1.0, 0.5), 0.9)",
    ),
    op("scale", "box3(vec3(0.5, 0.3, 0.4)).scale(1.7)"),
    op("scale3", "sphere(0.5).scale3(vec3(2.0, 1.0, 0.5))"),
    op(
        "mirror_x",
        "sphere(0.5).translate(vec3(0.7, 0.2, 0.0)).mirror_x()",
    ),
    op(
        "mirror_y",
        "box3(vec3(0.3, 0.3, 0.3)).translate(vec3(0.0, 0.6, 0.1)).mirror_y()",
    ),
    op(
        "mirror_z",
        "torus(0.5, 0.2).translate(vec3(0.1, 0.0, 0.6)).mirror_z()",
    ),
    op("repeat", "sphere(0.4).repeat(vec3(1.5, 0.0, 1.5))"),
    shows(
        "repeat_unfit",
        "repeat",
        "sphere(0.4).translate(vec3(0.5, 0.0, 0.0)).repeat(vec3(1.5, 0.0, 0.0))",
    ),
    op(
        "repeat_limited",
        "box3(vec3(0.3, 0.3, 0.3)).repeat_limited(vec3(1.0, 0.0, 0.0), vec3(1.0, 0.0, 0.0))",
    ),
    op("elongate", "sphere(0.5).elongate(vec3(0.6, 0.0, 0.3))"),
    op("round", "box3(vec3(0.6, 0.4, 0.5)).round(0.15)"),
    op("onion", "sphere(0.9).onion(0.08)"),
    op("twist", "box3(vec3(0.5, 1.0, 0.3)).twist(1.5)"),
    op("bend", "box3(vec3(1.0, 0.2, 0.3)).bend(0.8)"),
    op("displace", "sphere(1.0).displace(0.05, 6.0)"),
    op(
        "color",
        "(sphere(0.6).color(vec3(1.0, 0.0, 0.0)) | box3(vec3(0.4, 0.4, 0.4)).translate(vec3(0.8, 0.0, 0.0)).color(vec3(0.0, 0.0, 1.0)))",
    ),
    feature(
        "param",
        "let r = param(0.8);\nlet w = param(0.3);\nsphere(r) | box3(vec3(r, w, w)).translate(vec3(1.0, 0.0, 0.0))",
    ),
    feature(
        "arith",
        "let k = 2.0 * PI / 8.0;\nsphere(sqrt(0.25) + abs(-0.1)).translate(vec3(cos(k), sin(k), min(0.1, max(-0.2, 0.0))))",
    ),
];

/// Every case.
pub fn all() -> impl Iterator<Item = &'static Case> {
    PRIMITIVES.iter().chain(OPERATIONS)
}

#[cfg(test)]
mod tests {
    use super::{Case, OPERATIONS, PRIMITIVES, Stated, all};
    use sdf_dsl::shape::table::{ENTRIES, Entry, Form, Label, find};

    /// Whether a scene's text calls the entry (or uses its operator).
    fn calls(case: &Case, entry: &Entry) -> bool {
        let call = match entry.form {
            Form::Method => format!(".{}(", entry.name),
            _ => format!("{}(", entry.name),
        };
        let written = |pattern: &str| {
            case.source.match_indices(pattern).any(|(i, _)| {
                // `union(` inside `smooth_union(` is not a call of `union`.
                entry.form == Form::Method
                    || !case.source[..i]
                        .chars()
                        .next_back()
                        .is_some_and(|c| c.is_alphanumeric() || c == '_')
            })
        };
        written(&call) || entry.operator.is_some_and(|op| written(&format!(" {op} ")))
    }

    #[test]
    fn every_entry_of_the_table_has_a_scene_that_calls_it() {
        for entry in ENTRIES {
            let cases: Vec<&Case> = all().filter(|c| c.entry == Some(entry.name)).collect();
            assert!(
                !cases.is_empty(),
                "no catalogue scene shows `{}`: add one",
                entry.name
            );
            for case in cases {
                assert!(
                    calls(case, entry),
                    "{} is said to show `{}` but does not call it",
                    case.name,
                    entry.name
                );
            }
        }
    }

    #[test]
    fn every_scene_shows_an_entry_of_the_table_or_a_feature() {
        const FEATURES: &[&str] = &["param", "arith"];
        for case in all() {
            match case.entry {
                Some(name) => assert!(
                    find(name).is_some(),
                    "{} shows `{name}`, which the table does not have",
                    case.name
                ),
                None => assert!(
                    FEATURES.contains(&case.name),
                    "{} shows no entry and is no known feature",
                    case.name
                ),
            }
        }
        let mut names: Vec<&str> = all().map(|c| c.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), all().count(), "two scenes share a name");
    }

    #[test]
    fn primitives_state_the_tables_exactness() {
        for case in PRIMITIVES {
            let entry =
                find(case.entry.expect("a primitive shows its entry")).expect("in the table");
            assert_eq!(entry.form, Form::Primitive, "{}", case.name);
            let stated = match entry.label {
                Label::Exact => Stated::Exact,
                Label::Bound => Stated::Bound,
                Label::NotBound => panic!("{}: no primitive is unbounded", case.name),
            };
            assert_eq!(case.stated, Some(stated), "{}", case.name);
        }
        // Every primitive of the table but `empty` (which has no surface to compare) is in
        // PRIMITIVES.
        for entry in ENTRIES.iter().filter(|e| e.form == Form::Primitive) {
            let listed = PRIMITIVES.iter().any(|c| c.entry == Some(entry.name));
            assert_eq!(listed, entry.name != "empty", "{}", entry.name);
        }
        assert!(OPERATIONS.iter().all(|c| c.stated.is_none()));
    }

    #[test]
    fn every_scene_parses_and_lowers() {
        for case in all() {
            case.program();
        }
    }
}
