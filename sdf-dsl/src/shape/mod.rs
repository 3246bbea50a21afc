//! The user-facing tree of a scene: primitives, combinations, transforms and colour.
//!
//! A [`Shape`] is cheap to clone (an `Arc`). Every constructor is `#[track_caller]`, so an error
//! found later (a negative radius, a twist of an unbounded shape) points at the call that wrote
//! it. Trees may be arbitrarily deep; dropping one never recurses.
//!
//! Every primitive and operation is declared once, in [`table`]: the [`ShapeOp`] variant, its
//! arguments with their checks, the builder function or method, the parser's signature, the
//! exactness and the reference text of `docs/LANGUAGE.md` all come from that declaration.

use std::ops::{BitAnd, BitOr, Sub};
use std::sync::Arc;

use crate::num::Num;
use crate::span::Span;

pub mod table;

pub use table::ShapeOp;
pub use table::builders::*;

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
    /// [`union`]: `a | b | c` is one flat union.
    #[track_caller]
    fn bitor(self, rhs: Shape) -> Shape {
        self.combine(rhs, ShapeOp::Union, Span::caller())
    }
}

impl BitAnd for Shape {
    type Output = Shape;
    /// [`intersect`]: `a & b & c` is one flat intersection.
    #[track_caller]
    fn bitand(self, rhs: Shape) -> Shape {
        self.combine(rhs, ShapeOp::Intersect, Span::caller())
    }
}

impl Sub for Shape {
    type Output = Shape;
    /// [`subtract`].
    #[track_caller]
    fn sub(self, rhs: Shape) -> Shape {
        subtract(self, rhs)
    }
}

/// The union of every shape `shapes` yields, as one flat n-ary node (the same as [`union`], by
/// the name big scenes built from iterators look for); of none, [`empty`].
#[track_caller]
pub fn union_all(shapes: impl IntoIterator<Item = Shape>) -> Shape {
    nary(ShapeOp::Union, shapes)
}

/// The smooth union of every shape `shapes` yields, as a left fold:
/// `smooth_union(k, smooth_union(k, a, b), c)` and so on. The smooth minimum is not
/// associative, so the order is part of the meaning (and nothing may re-associate it). Of one
/// shape, that shape; of none, [`empty`]. The chain is as deep as it is long; lowering,
/// printing and dropping it never recurse.
#[track_caller]
pub fn smooth_union_all(k: impl Into<Num>, shapes: impl IntoIterator<Item = Shape>) -> Shape {
    let (k, span) = (k.into(), Span::caller());
    let mut shapes = shapes.into_iter();
    let Some(first) = shapes.next() else {
        return empty();
    };
    shapes.fold(first, |acc, s| {
        Shape::new(ShapeOp::SmoothUnion { k: k.clone() }, vec![acc, s], span)
    })
}

/// An n-ary combination of `shapes`; of none, [`empty`].
#[track_caller]
fn nary(op: ShapeOp, shapes: impl IntoIterator<Item = Shape>) -> Shape {
    let children: Vec<Shape> = shapes.into_iter().collect();
    match children.len() {
        0 => empty(),
        _ => Shape::new(op, children, Span::caller()),
    }
}
