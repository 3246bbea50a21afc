//! Scenes covering every primitive and operation of the language, as scene text (so that the
//! parser is part of every test that uses them).

use sdf_dsl::Program;

/// One scene of the catalogue.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    pub name: &'static str,
    pub source: &'static str,
    /// For primitives, the exactness that `shared/scene-language.md` states.
    pub stated: Option<Stated>,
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
    }
}
const fn op(name: &'static str, source: &'static str) -> Case {
    Case {
        name,
        source,
        stated: None,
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
    op(
        "union_n",
        "union(sphere(0.4), torus(0.8, 0.2), cylinder(0.2, 1.2))",
    ),
    op("intersect", "sphere(1.0) & box3(vec3(0.8, 0.8, 0.8))"),
    op(
        "intersect_n",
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
    op(
        "rotate_axis",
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
    op(
        "repeat_unfit",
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
    op(
        "param",
        "let r = param(0.8);\nlet w = param(0.3);\nsphere(r) | box3(vec3(r, w, w)).translate(vec3(1.0, 0.0, 0.0))",
    ),
    op(
        "arith",
        "let k = 2.0 * PI / 8.0;\nsphere(sqrt(0.25) + abs(-0.1)).translate(vec3(cos(k), sin(k), min(0.1, max(-0.2, 0.0))))",
    ),
];

/// Every case.
pub fn all() -> impl Iterator<Item = &'static Case> {
    PRIMITIVES.iter().chain(OPERATIONS)
}
