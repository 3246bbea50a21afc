//! The user-facing tree of a scene: primitives, combinations, transforms and colour.
//!
//! A [`Shape`] is cheap to clone (an `Arc`). Every constructor is `#[track_caller]`, so an error
//! found later (a negative radius, a twist of an unbounded shape) points at the call that wrote
//! it. Trees may be arbitrarily deep; dropping one never recurses.

use std::ops::{BitAnd, BitOr, Sub};
use std::sync::Arc;

use crate::num::{Num, V2, V3, vec3};
use crate::span::Span;

/// A shape of the scene language.
#[derive(Clone)]
pub struct Shape(pub(crate) Arc<ShapeNode>);

/// One node of a [`Shape`] tree.
pub struct ShapeNode {
    pub op: ShapeOp,
    /// The shapes this node combines or transforms, in order.
    pub children: Vec<Shape>,
    pub span: Span,
}

/// An axis of space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        self as usize
    }
}

/// What a [`ShapeNode`] does. Field names follow `shared/scene-language.md`.
#[derive(Clone, Debug)]
pub enum ShapeOp {
    // Primitives (no children).
    Empty,
    Sphere {
        r: Num,
    },
    Box3 {
        half: V3,
    },
    RoundBox {
        half: V3,
        r: Num,
    },
    BoxFrame {
        half: V3,
        e: Num,
    },
    Torus {
        major: Num,
        minor: Num,
    },
    CappedTorus {
        angle: Num,
        major: Num,
        minor: Num,
    },
    Link {
        half_len: Num,
        major: Num,
        minor: Num,
    },
    Cylinder {
        r: Num,
        half_h: Num,
    },
    InfiniteCylinder {
        r: Num,
    },
    Cone {
        angle: Num,
        h: Num,
    },
    CappedCone {
        half_h: Num,
        r_bottom: Num,
        r_top: Num,
    },
    RoundCone {
        r_bottom: Num,
        r_top: Num,
        h: Num,
    },
    Plane {
        normal: V3,
        offset: Num,
    },
    HexPrism {
        size: V2,
    },
    TriPrism {
        size: V2,
    },
    Capsule {
        a: V3,
        b: V3,
        r: Num,
    },
    Ellipsoid {
        radii: V3,
    },
    Octahedron {
        s: Num,
    },
    Pyramid {
        h: Num,
    },
    // Combinations (two or more children).
    Union,
    Intersect,
    Subtract,
    Xor,
    SmoothUnion {
        k: Num,
    },
    SmoothIntersect {
        k: Num,
    },
    SmoothSubtract {
        k: Num,
    },
    // Transforms and domain operations (one child).
    Translate {
        v: V3,
    },
    Rotate {
        axis: V3,
        angle: Num,
    },
    Scale {
        s: Num,
    },
    Scale3 {
        v: V3,
    },
    Mirror {
        axis: Axis,
    },
    Repeat {
        period: V3,
    },
    RepeatLimited {
        period: V3,
        count: V3,
    },
    Elongate {
        v: V3,
    },
    Round {
        r: Num,
    },
    Onion {
        t: Num,
    },
    Twist {
        k: Num,
    },
    Bend {
        k: Num,
    },
    Displace {
        amp: Num,
        freq: Num,
    },
    Color {
        rgb: V3,
    },
}

impl ShapeOp {
    /// The scene-language name of the operation.
    pub fn name(&self) -> &'static str {
        use ShapeOp::*;
        match self {
            Empty => "empty",
            Sphere { .. } => "sphere",
            Box3 { .. } => "box3",
            RoundBox { .. } => "round_box",
            BoxFrame { .. } => "box_frame",
            Torus { .. } => "torus",
            CappedTorus { .. } => "capped_torus",
            Link { .. } => "link",
            Cylinder { .. } => "cylinder",
            InfiniteCylinder { .. } => "infinite_cylinder",
            Cone { .. } => "cone",
            CappedCone { .. } => "capped_cone",
            RoundCone { .. } => "round_cone",
            Plane { .. } => "plane",
            HexPrism { .. } => "hex_prism",
            TriPrism { .. } => "tri_prism",
            Capsule { .. } => "capsule",
            Ellipsoid { .. } => "ellipsoid",
            Octahedron { .. } => "octahedron",
            Pyramid { .. } => "pyramid",
            Union => "union",
            Intersect => "intersect",
            Subtract => "subtract",
            Xor => "xor",
            SmoothUnion { .. } => "smooth_union",
            SmoothIntersect { .. } => "smooth_intersect",
            SmoothSubtract { .. } => "smooth_subtract",
            Translate { .. } => "translate",
            Rotate { .. } => "rotate",
            Scale { .. } => "scale",
            Scale3 { .. } => "scale3",
            Mirror { .. } => "mirror",
            Repeat { .. } => "repeat",
            RepeatLimited { .. } => "repeat_limited",
            Elongate { .. } => "elongate",
            Round { .. } => "round",
            Onion { .. } => "onion",
            Twist { .. } => "twist",
            Bend { .. } => "bend",
            Displace { .. } => "displace",
            Color { .. } => "color",
        }
    }
}

impl Shape {
    pub fn new(op: ShapeOp, children: Vec<Shape>, span: Span) -> Shape {
        Shape(Arc::new(ShapeNode { op, children, span }))
    }

    pub fn node(&self) -> &ShapeNode {
        &self.0
    }
    pub fn op(&self) -> &ShapeOp {
        &self.0.op
    }
    pub fn children(&self) -> &[Shape] {
        &self.0.children
    }
    pub fn span(&self) -> Span {
        self.0.span
    }

    /// Pointer identity, used to lower a shared subtree once.
    pub(crate) fn key(&self) -> usize {
        Arc::as_ptr(&self.0) as usize
    }

    /// Whether more than one handle points at this node (so it may be met twice).
    pub(crate) fn is_shared(&self) -> bool {
        Arc::strong_count(&self.0) > 1
    }

    /// Number of nodes of the tree (shared subtrees counted each time they appear).
    pub fn node_count(&self) -> usize {
        let mut count = 0;
        let mut stack = vec![self];
        while let Some(s) = stack.pop() {
            count += 1;
            stack.extend(s.children());
        }
        count
    }

    #[track_caller]
    fn wrap(self, op: ShapeOp) -> Shape {
        Shape::new(op, vec![self], Span::caller())
    }

    /// Appends to an n-ary combination in place when this handle owns it, so that chains
    /// like `a | b | c | ...` stay flat and cost O(1) a term.
    pub(crate) fn combine(self, other: Shape, op: ShapeOp, span: Span) -> Shape {
        let mut this = self;
        if std::mem::discriminant(this.op()) == std::mem::discriminant(&op)
            && let Some(node) = Arc::get_mut(&mut this.0)
        {
            node.children.push(other);
            return this;
        }
        Shape::new(op, vec![this, other], span)
    }

    #[track_caller]
    pub fn translate(self, v: impl Into<V3>) -> Shape {
        self.wrap(ShapeOp::Translate { v: v.into() })
    }
    /// Rotates by `angle` radians around `axis`, right-handed.
    #[track_caller]
    pub fn rotate(self, axis: impl Into<V3>, angle: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Rotate {
            axis: axis.into(),
            angle: angle.into(),
        })
    }
    #[track_caller]
    pub fn rotate_x(self, angle: impl Into<Num>) -> Shape {
        self.rotate(vec3(1.0, 0.0, 0.0), angle)
    }
    /// As glam's `Quat::from_rotation_y`: +X turns towards -Z.
    #[track_caller]
    pub fn rotate_y(self, angle: impl Into<Num>) -> Shape {
        self.rotate(vec3(0.0, 1.0, 0.0), angle)
    }
    #[track_caller]
    pub fn rotate_z(self, angle: impl Into<Num>) -> Shape {
        self.rotate(vec3(0.0, 0.0, 1.0), angle)
    }
    #[track_caller]
    pub fn scale(self, s: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Scale { s: s.into() })
    }
    #[track_caller]
    pub fn scale3(self, v: impl Into<V3>) -> Shape {
        self.wrap(ShapeOp::Scale3 { v: v.into() })
    }
    #[track_caller]
    pub fn mirror_x(self) -> Shape {
        self.wrap(ShapeOp::Mirror { axis: Axis::X })
    }
    #[track_caller]
    pub fn mirror_y(self) -> Shape {
        self.wrap(ShapeOp::Mirror { axis: Axis::Y })
    }
    #[track_caller]
    pub fn mirror_z(self) -> Shape {
        self.wrap(ShapeOp::Mirror { axis: Axis::Z })
    }
    #[track_caller]
    pub fn repeat(self, period: impl Into<V3>) -> Shape {
        self.wrap(ShapeOp::Repeat {
            period: period.into(),
        })
    }
    #[track_caller]
    pub fn repeat_limited(self, period: impl Into<V3>, count: impl Into<V3>) -> Shape {
        self.wrap(ShapeOp::RepeatLimited {
            period: period.into(),
            count: count.into(),
        })
    }
    #[track_caller]
    pub fn elongate(self, v: impl Into<V3>) -> Shape {
        self.wrap(ShapeOp::Elongate { v: v.into() })
    }
    #[track_caller]
    pub fn round(self, r: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Round { r: r.into() })
    }
    #[track_caller]
    pub fn onion(self, t: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Onion { t: t.into() })
    }
    #[track_caller]
    pub fn twist(self, k: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Twist { k: k.into() })
    }
    #[track_caller]
    pub fn bend(self, k: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Bend { k: k.into() })
    }
    #[track_caller]
    pub fn displace(self, amp: impl Into<Num>, freq: impl Into<Num>) -> Shape {
        self.wrap(ShapeOp::Displace {
            amp: amp.into(),
            freq: freq.into(),
        })
    }
    #[track_caller]
    pub fn color(self, rgb: impl Into<V3>) -> Shape {
        self.wrap(ShapeOp::Color { rgb: rgb.into() })
    }
}

impl Drop for ShapeNode {
    // A union chain or a chain of transforms can be 100,000 levels deep: drop it without
    // recursion by moving the children of every uniquely owned node onto a heap stack.
    fn drop(&mut self) {
        let mut stack: Vec<Shape> = std::mem::take(&mut self.children);
        while let Some(shape) = stack.pop() {
            if let Some(mut node) = Arc::into_inner(shape.0) {
                stack.append(&mut node.children);
            }
        }
    }
}

impl std::fmt::Debug for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Shape({}, {} children)",
            self.op().name(),
            self.children().len()
        )
    }
}

impl BitOr for Shape {
    type Output = Shape;
    #[track_caller]
    fn bitor(self, rhs: Shape) -> Shape {
        self.combine(rhs, ShapeOp::Union, Span::caller())
    }
}

impl BitAnd for Shape {
    type Output = Shape;
    #[track_caller]
    fn bitand(self, rhs: Shape) -> Shape {
        self.combine(rhs, ShapeOp::Intersect, Span::caller())
    }
}

impl Sub for Shape {
    type Output = Shape;
    #[track_caller]
    fn sub(self, rhs: Shape) -> Shape {
        subtract(self, rhs)
    }
}

macro_rules! primitive {
    ($(#[$doc:meta])* $name:ident ( $($arg:ident : $ty:ty),* ) => $variant:ident) => {
        $(#[$doc])*
        #[track_caller]
        pub fn $name($($arg: impl Into<$ty>),*) -> Shape {
            Shape::new(ShapeOp::$variant { $($arg: $arg.into()),* }, Vec::new(), Span::caller())
        }
    };
}

primitive!(/// Sphere of radius `r`.
    sphere(r: Num) => Sphere);
primitive!(/// Box with half-extents `half`.
    box3(half: V3) => Box3);
primitive!(/// Box with outer half-extents `half`, its edges rounded by `r`.
    round_box(half: V3, r: Num) => RoundBox);
primitive!(/// The edges of a box, of thickness `e`.
    box_frame(half: V3, e: Num) => BoxFrame);
primitive!(/// Ring in the XZ plane.
    torus(major: Num, minor: Num) => Torus);
primitive!(/// Torus arc of half-angle `angle`, symmetric about +Y.
    capped_torus(angle: Num, major: Num, minor: Num) => CappedTorus);
primitive!(/// Chain link along Y.
    link(half_len: Num, major: Num, minor: Num) => Link);
primitive!(/// Capped cylinder along Y.
    cylinder(r: Num, half_h: Num) => Cylinder);
primitive!(/// Cylinder along Y, unbounded.
    infinite_cylinder(r: Num) => InfiniteCylinder);
primitive!(/// Capped cone, apex at the origin, opening downward along -Y with half-angle `angle`.
    cone(angle: Num, h: Num) => Cone);
primitive!(/// Cone frustum along Y from y = -half_h (radius r_bottom) to y = half_h (radius r_top).
    capped_cone(half_h: Num, r_bottom: Num, r_top: Num) => CappedCone);
primitive!(/// Cone with rounded ends: sphere r_bottom at the origin, sphere r_top at y = h.
    round_cone(r_bottom: Num, r_top: Num, h: Num) => RoundCone);
primitive!(/// The half-space `dot(p, normalize(normal)) + offset < 0`.
    plane(normal: V3, offset: Num) => Plane);
primitive!(/// Hexagonal prism along Z, `size = (radius, half_len)`.
    hex_prism(size: V2) => HexPrism);
primitive!(/// Triangular prism along Z, `size = (radius, half_len)`.
    tri_prism(size: V2) => TriPrism);
primitive!(/// Segment a–b swept by a sphere of radius `r`.
    capsule(a: V3, b: V3, r: Num) => Capsule);
primitive!(/// Ellipsoid with semi-axes `radii`.
    ellipsoid(radii: V3) => Ellipsoid);
primitive!(/// Regular octahedron with vertices at distance `s` along each axis.
    octahedron(s: Num) => Octahedron);
primitive!(/// Pyramid of height `h` over the unit square base at y = 0.
    pyramid(h: Num) => Pyramid);

/// The shape with no surface.
#[track_caller]
pub fn empty() -> Shape {
    Shape::new(ShapeOp::Empty, Vec::new(), Span::caller())
}

#[track_caller]
fn nary(op: ShapeOp, shapes: impl IntoIterator<Item = Shape>) -> Shape {
    let children: Vec<Shape> = shapes.into_iter().collect();
    match children.len() {
        0 => empty(),
        _ => Shape::new(op, children, Span::caller()),
    }
}

/// The union (min) of any number of shapes; of none, [`empty`].
#[track_caller]
pub fn union(shapes: impl IntoIterator<Item = Shape>) -> Shape {
    nary(ShapeOp::Union, shapes)
}

/// The intersection (max) of any number of shapes; of none, [`empty`].
#[track_caller]
pub fn intersect(shapes: impl IntoIterator<Item = Shape>) -> Shape {
    nary(ShapeOp::Intersect, shapes)
}

/// `a` with `b` removed: max(a, -b).
#[track_caller]
pub fn subtract(a: Shape, b: Shape) -> Shape {
    Shape::new(ShapeOp::Subtract, vec![a, b], Span::caller())
}

/// max(min(a, b), -max(a, b)).
#[track_caller]
pub fn xor(a: Shape, b: Shape) -> Shape {
    Shape::new(ShapeOp::Xor, vec![a, b], Span::caller())
}

/// Quadratic polynomial smooth minimum; the blend reaches k/4 into each shape.
#[track_caller]
pub fn smooth_union(k: impl Into<Num>, a: Shape, b: Shape) -> Shape {
    Shape::new(
        ShapeOp::SmoothUnion { k: k.into() },
        vec![a, b],
        Span::caller(),
    )
}

/// `-smooth_union(k, -a, -b)`.
#[track_caller]
pub fn smooth_intersect(k: impl Into<Num>, a: Shape, b: Shape) -> Shape {
    Shape::new(
        ShapeOp::SmoothIntersect { k: k.into() },
        vec![a, b],
        Span::caller(),
    )
}

/// `smooth_intersect(k, a, -b)`.
#[track_caller]
pub fn smooth_subtract(k: impl Into<Num>, a: Shape, b: Shape) -> Shape {
    Shape::new(
        ShapeOp::SmoothSubtract { k: k.into() },
        vec![a, b],
        Span::caller(),
    )
}
