//! The table of the language: every primitive and operation, declared once.
//!
//! One `shape_table!` invocation at the end of this file declares each [`ShapeOp`] variant
//! with its fields (each with its kind, its check [`Rule`] and the word errors use for it),
//! its exactness [`Label`], and the calls that build it ([`Entry`]: `sphere(r)`,
//! `.rotate_x(angle)`, `smooth_union(k, a, b)`, `union(a, b, ...)`), each with its summary,
//! formula and an example scene. From it come:
//!
//! - the enum [`ShapeOp`], [`ShapeOp::name`], [`ShapeOp::args`] (each argument's value with
//!   its rule, for the checks of lowering and of the parser) and [`ShapeOp::fields`];
//! - the builder API: a `#[track_caller]` function per primitive and combination (in
//!   [`builders`], re-exported by [`crate::shape`]) and a method of [`Shape`] per transform;
//! - [`ENTRIES`] and [`find`], the parser's lookup of names, signatures and constructors;
//! - the per-entry part of `docs/LANGUAGE.md` ([`reference()`]).
//!
//! Adding a primitive is one entry here plus its formula in `program/lower.rs`, whose
//! exhaustive matches on [`ShapeOp`] refuse to compile without it.

use crate::num::{Num, V2, V3};
use crate::span::Span;

use super::{Axis, Shape};

mod reference;

pub use reference::{PICTURE_SIZE, REFERENCE_BEGIN, REFERENCE_END, picture_path, reference};

/// What kind of value an argument is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArgKind {
    Num,
    V2,
    V3,
    /// Not written by the user: chosen by the name of the call (`mirror_x`).
    Axis,
}

impl ArgKind {
    /// "a number", "a vec2", ... as error messages say it.
    pub fn article(self) -> &'static str {
        match self {
            ArgKind::Num => "a number",
            ArgKind::V2 => "a vec2",
            ArgKind::V3 => "a vec3",
            ArgKind::Axis => "an axis",
        }
    }
    /// "number", "vec2", ... as the reference writes it.
    pub fn name(self) -> &'static str {
        match self {
            ArgKind::Num => "number",
            ArgKind::V2 => "vec2",
            ArgKind::V3 => "vec3",
            ArgKind::Axis => "axis",
        }
    }
}

/// The check an argument's value must pass.
///
/// Scalar rules ([`Rule::Positive`], [`Rule::NonNegative`]) apply to a number and to every
/// component of a vector; [`Rule::NonZero`] applies to the value as a whole (a vector must not
/// be the zero vector; its components may be anything). NaN passes only [`Rule::Any`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rule {
    Any,
    Positive,
    NonNegative,
    NonZero,
}

impl Rule {
    /// What the value must be, in the words of error messages: "positive", "zero or
    /// positive", "non-zero"; `None` for [`Rule::Any`].
    pub fn requirement(self) -> Option<&'static str> {
        match self {
            Rule::Any => None,
            Rule::Positive => Some("positive"),
            Rule::NonNegative => Some("zero or positive"),
            Rule::NonZero => Some("non-zero"),
        }
    }

    /// Whether a scalar rule admits every value in `[lo, hi]` (a point where `lo == hi`).
    /// [`Rule::NonZero`] is not a scalar rule: it admits every scalar here; see
    /// [`Rule::admits_vector`].
    pub fn admits(self, lo: f64, hi: f64) -> bool {
        match self {
            Rule::Any | Rule::NonZero => true,
            Rule::Positive => !lo.is_nan() && !hi.is_nan() && lo > 0.0,
            Rule::NonNegative => !lo.is_nan() && !hi.is_nan() && lo >= 0.0,
        }
    }

    /// Whether the rule admits every vector in the box `[lo, hi]` (per component): for
    /// [`Rule::NonZero`], that the box does not hold the zero vector; for the scalar rules,
    /// that every component passes.
    pub fn admits_vector(self, lo: &[f64], hi: &[f64]) -> bool {
        match self {
            Rule::NonZero => lo.iter().zip(hi).any(|(l, h)| *l > 0.0 || *h < 0.0),
            _ => lo.iter().zip(hi).all(|(l, h)| self.admits(*l, *h)),
        }
    }

    /// The message for a value that breaks the rule, before what it got: "the radius of
    /// `sphere` must be positive"; for [`Rule::NonZero`] the whole message, "the normal of
    /// `plane` is zero". Lowering and the parser both say it this way.
    pub fn message(self, what: &str, op: &str) -> String {
        match self {
            Rule::NonZero => format!("the {what} of `{op}` is zero"),
            _ => format!(
                "the {what} of `{op}` must be {}",
                self.requirement().unwrap_or("any value")
            ),
        }
    }
}

/// A field of a [`ShapeOp`] variant: an argument of the calls that build it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// The field's name, as the variant and the signatures spell it (`r`, `half_h`).
    pub name: &'static str,
    pub kind: ArgKind,
    pub rule: Rule,
    /// The word error messages use for it: "radius", "half-extents".
    pub what: &'static str,
}

/// A reference to an argument's value.
#[derive(Clone, Copy, Debug)]
pub enum ArgRef<'a> {
    Num(&'a Num),
    V2(&'a V2),
    V3(&'a V3),
}

impl<'a> ArgRef<'a> {
    /// The numbers of the value: one, two or three.
    pub fn components(&self) -> impl Iterator<Item = &'a Num> + use<'a> {
        let c: [Option<&'a Num>; 3] = match *self {
            ArgRef::Num(n) => [Some(n), None, None],
            ArgRef::V2(v) => [Some(&v.x), Some(&v.y), None],
            ArgRef::V3(v) => [Some(&v.x), Some(&v.y), Some(&v.z)],
        };
        c.into_iter().flatten()
    }

    /// Where the value was written: the number, or the first to the last component.
    pub fn span(&self) -> Span {
        match *self {
            ArgRef::Num(n) => n.span(),
            ArgRef::V2(v) => v.x.span().join(v.y.span()),
            ArgRef::V3(v) => v.span(),
        }
    }
}

/// One argument of a [`ShapeOp`]: its value, with the field it fills (rule, "what" word).
#[derive(Clone, Copy, Debug)]
pub struct Arg<'a> {
    pub value: ArgRef<'a>,
    pub field: &'static Field,
}

/// A fault of a constant argument, found without lowering.
#[derive(Clone, Debug, PartialEq)]
pub struct ArgFault {
    pub span: Span,
    pub message: String,
}

impl Arg<'_> {
    /// The rule this argument must pass.
    pub fn rule(&self) -> Rule {
        self.field.rule
    }
    /// The word errors use for it.
    pub fn what(&self) -> &'static str {
        self.field.what
    }

    /// Checks the constant parts of the value against the rule, as lowering does for them
    /// (parameters are left to lowering, which knows their ranges): a non-finite constant
    /// ("this number is not finite"), a constant that breaks a scalar rule (at the
    /// component), a constant zero vector under [`Rule::NonZero`] (at the vector).
    pub fn check_constants(&self, op: &str) -> Vec<ArgFault> {
        let mut faults = Vec::new();
        for n in self.value.components() {
            let Some(c) = n.as_const() else { continue };
            if !c.is_finite() {
                faults.push(ArgFault {
                    span: n.span(),
                    message: format!("this number is not finite ({c})"),
                });
            } else if !self.rule().admits(c as f64, c as f64) {
                faults.push(ArgFault {
                    span: n.span(),
                    message: format!("{}, got {c}", self.rule().message(self.what(), op)),
                });
            }
        }
        if self.rule() == Rule::NonZero && faults.is_empty() {
            let values: Option<Vec<f64>> = self
                .value
                .components()
                .map(|n| n.as_const().map(f64::from))
                .collect();
            if let Some(v) = values
                && !self.rule().admits_vector(&v, &v)
            {
                faults.push(ArgFault {
                    span: self.value.span(),
                    message: self.rule().message(self.what(), op),
                });
            }
        }
        faults
    }
}

/// The arguments of one [`ShapeOp`], in field order (at most [`MAX_ARGS`]).
#[derive(Clone, Debug)]
pub struct ArgList<'a> {
    items: [Option<Arg<'a>>; MAX_ARGS],
    next: usize,
}

/// The most arguments a [`ShapeOp`] has.
pub const MAX_ARGS: usize = 3;

impl<'a> ArgList<'a> {
    fn new() -> Self {
        ArgList {
            items: [None; MAX_ARGS],
            next: 0,
        }
    }
    fn push(&mut self, field: &'static Field, value: Option<ArgRef<'a>>) {
        let Some(value) = value else { return };
        let slot = self
            .items
            .iter_mut()
            .find(|s| s.is_none())
            .expect("a variant has at most MAX_ARGS fields (checked when the table compiles)");
        *slot = Some(Arg { value, field });
    }
}

impl<'a> Iterator for ArgList<'a> {
    type Item = Arg<'a>;
    fn next(&mut self) -> Option<Arg<'a>> {
        let item = self.items.get_mut(self.next)?.take();
        self.next += 1;
        item
    }
}

/// How a call of an [`Entry`] is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Form {
    /// `name(args)`: a primitive.
    Primitive,
    /// `name(args, a, b)`: a combination of two shapes after its arguments.
    Binary,
    /// `name(a, b, ...)`: a combination of one or more shapes (the builder takes any
    /// iterator, and of no shapes gives `empty()`).
    Nary,
    /// `shape.name(args)`: a transform or domain operation of one shape.
    Method,
}

/// How a distance relates to the true Euclidean distance, as the language states it.
///
/// For a primitive it describes the shape's distance; for an operation, what the operation
/// does to its operands' distances: [`Label::Exact`] keeps them as exact as they are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Label {
    /// The true distance (for an operation: keeps the operands' exactness).
    Exact,
    /// A lower bound of the distance: safe for sphere tracing, but not exact.
    Bound,
    /// Not a bound: the marcher must scale its steps by a Lipschitz bound.
    NotBound,
}

impl Label {
    pub fn text(self) -> &'static str {
        match self {
            Label::Exact => "exact",
            Label::Bound => "bound",
            Label::NotBound => "not a bound",
        }
    }
}

/// An owned argument value, as the parser hands it to an entry's constructor.
#[derive(Clone, Debug)]
pub enum ArgValue {
    Num(Num),
    V2(V2),
    V3(V3),
}

/// A type a [`ShapeOp`] field may have.
pub trait ArgType: Sized {
    const KIND: ArgKind;
    /// The value as an argument; `None` for what the user does not write ([`Axis`]).
    fn arg_ref(&self) -> Option<ArgRef<'_>>;
    /// The field from a parsed argument of the right kind.
    fn from_value(value: ArgValue) -> Option<Self>;
}

impl ArgType for Num {
    const KIND: ArgKind = ArgKind::Num;
    fn arg_ref(&self) -> Option<ArgRef<'_>> {
        Some(ArgRef::Num(self))
    }
    fn from_value(value: ArgValue) -> Option<Self> {
        match value {
            ArgValue::Num(n) => Some(n),
            _ => None,
        }
    }
}

impl ArgType for V2 {
    const KIND: ArgKind = ArgKind::V2;
    fn arg_ref(&self) -> Option<ArgRef<'_>> {
        Some(ArgRef::V2(self))
    }
    fn from_value(value: ArgValue) -> Option<Self> {
        match value {
            ArgValue::V2(v) => Some(v),
            _ => None,
        }
    }
}

impl ArgType for V3 {
    const KIND: ArgKind = ArgKind::V3;
    fn arg_ref(&self) -> Option<ArgRef<'_>> {
        Some(ArgRef::V3(self))
    }
    fn from_value(value: ArgValue) -> Option<Self> {
        match value {
            ArgValue::V3(v) => Some(v),
            _ => None,
        }
    }
}

impl ArgType for Axis {
    const KIND: ArgKind = ArgKind::Axis;
    fn arg_ref(&self) -> Option<ArgRef<'_>> {
        None
    }
    fn from_value(_: ArgValue) -> Option<Self> {
        None
    }
}

/// A call of the language that builds a [`ShapeOp`]: `sphere(r)`, `.rotate_x(angle)`.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// The name written in scenes and in the builder API.
    pub name: &'static str,
    pub form: Form,
    /// The operator that also writes it (`|` for `union`), if any.
    pub operator: Option<&'static str>,
    /// The arguments the user writes, in order (shapes excluded).
    pub params: &'static [Field],
    /// Every field of the variant it builds (including those the name sets, like the axis of
    /// `rotate_x`).
    pub fields: &'static [Field],
    /// [`ShapeOp::name`] of what it builds (`rotate` for `rotate_x`).
    pub op: &'static str,
    pub label: Label,
    /// When the label holds, where it needs saying ("exact outside the shapes").
    pub note: &'static str,
    /// Conditions lowering checks beyond each argument's rule (`r ≤ min(half)`).
    pub constraint: &'static str,
    /// The documentation: a one-line summary, then any more lines.
    pub doc: &'static [&'static str],
    /// The distance, as a formula or a reference.
    pub formula: &'static str,
    /// A scene that shows it (its picture in `docs/images/language/`).
    pub example: &'static str,
    build: fn(&mut std::vec::IntoIter<ArgValue>, Span) -> Option<ShapeOp>,
}

impl Entry {
    /// The first line of the documentation.
    pub fn summary(&self) -> &'static str {
        self.doc.first().map(|l| l.trim()).unwrap_or("")
    }

    /// How a call is written: `sphere(r)`, `shape.rotate_x(angle)`, `smooth_union(k, a, b)`,
    /// `union(a, b, ...)`.
    pub fn signature(&self) -> String {
        let mut names: Vec<&str> = self.params.iter().map(|f| f.name).collect();
        match self.form {
            Form::Binary => names.extend(["a", "b"]),
            Form::Nary => names.extend(["a", "b", "..."]),
            Form::Primitive | Form::Method => {}
        }
        let args = names.join(", ");
        match self.form {
            Form::Method => format!("shape.{}({args})", self.name),
            _ => format!("{}({args})", self.name),
        }
    }

    /// Builds the variant from the user's arguments (one per [`Entry::params`], of its kind;
    /// `None` if they are not), with `span` for the values the name sets.
    pub fn build(&self, args: Vec<ArgValue>, span: Span) -> Option<ShapeOp> {
        if args.len() != self.params.len() {
            return None;
        }
        (self.build)(&mut args.into_iter(), span)
    }
}

/// The entry of a function or method of the language, by name.
pub fn find(name: &str) -> Option<&'static Entry> {
    index(name).map(|i| &ENTRIES[i as usize])
}

/// The unit vector along `axis`, written at `span`.
fn unit(axis: Axis, span: Span) -> V3 {
    let c = |i: usize| Num::constant_at(if axis.index() == i { 1.0 } else { 0.0 }, span);
    V3 {
        x: c(0),
        y: c(1),
        z: c(2),
    }
}

fn next<T: ArgType>(args: &mut std::vec::IntoIter<ArgValue>) -> Option<T> {
    T::from_value(args.next()?)
}

/// Declares the table; see the module documentation for what it generates.
///
/// ```text
/// /// variant documentation
/// Variant "name" { field: Type = Rule "what", ... }   // or no braces: a unit variant
///     label Exact|Bound|NotBound "note" [constraint "text"]
/// {
///     /// entry documentation: the summary line first
///     fn|binary|nary|method entry(param: Type, ...) [{ field: |span| value, ... }]
///         [operator "|"] formula "..." example "...";
/// }
/// ```
macro_rules! shape_table {
    (
        $(
            $(#[$vmeta:meta])*
            $Variant:ident $vname:literal
            $({ $($field:ident : $fty:ident = $rule:ident $what:literal),* $(,)? })?
            label $label:ident $note:literal $(constraint $constraint:literal)?
            {
                $(
                    $(#[doc = $doc:literal])*
                    $form:ident $entry:ident ( $($param:ident : $pty:ident),* )
                    $({ $($fixed:ident : $fexpr:expr),* $(,)? })?
                    $(operator $operator:literal)?
                    formula $formula:literal
                    example $example:literal;
                )*
            }
        )*
    ) => {
        /// What a [`ShapeNode`](super::ShapeNode) does: one variant per primitive and
        /// operation, with the fields its calls fill (see [`ENTRIES`]).
        #[derive(Clone, Debug)]
        pub enum ShapeOp {
            $(
                $(#[$vmeta])*
                $Variant $({ $($field: $fty),* })?,
            )*
        }

        /// The fields of each variant, with their rules.
        #[allow(non_snake_case, non_upper_case_globals)]
        mod fields {
            $(
                pub mod $Variant {
                    #[allow(unused_imports)]
                    use super::super::*;
                    $($(
                        pub const $field: Field = Field {
                            name: stringify!($field),
                            kind: <$fty as ArgType>::KIND,
                            rule: Rule::$rule,
                            what: $what,
                        };
                    )*)?
                    pub const ALL: &[Field] = &[$($($field),*)?];
                    pub const CONSTRAINT: &str = shape_table!(@str $($constraint)?);
                    const _: () = assert!(ALL.len() <= MAX_ARGS, "raise MAX_ARGS");
                }
            )*
        }

        impl ShapeOp {
            /// The scene-language name of the operation (`rotate` for every rotation).
            pub fn name(&self) -> &'static str {
                match self {
                    $( ShapeOp::$Variant { .. } => $vname, )*
                }
            }

            /// Every field of the variant, with its kind, rule and "what" word.
            pub fn fields(&self) -> &'static [Field] {
                match self {
                    $( ShapeOp::$Variant { .. } => fields::$Variant::ALL, )*
                }
            }

            /// The arguments, in field order, each with its value, rule and "what" word
            /// (fields the user does not write, like a mirror's axis, are left out). Lowering
            /// and the parser take their argument checks from it.
            pub fn args(&self) -> ArgList<'_> {
                #[allow(unused_mut)]
                let mut list = ArgList::new();
                match self {
                    $(
                        #[allow(unused_variables)]
                        ShapeOp::$Variant $({ $($field),* })? => {
                            $($( list.push(&fields::$Variant::$field, ArgType::arg_ref($field)); )*)?
                        }
                    )*
                }
                list
            }

            /// The exactness label the language states for it.
            pub fn label(&self) -> Label {
                match self {
                    $( ShapeOp::$Variant { .. } => Label::$label, )*
                }
            }
        }

        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy)]
        enum Index {
            $($( $entry, )*)*
        }

        fn index(name: &str) -> Option<Index> {
            Some(match name {
                $($( stringify!($entry) => Index::$entry, )*)*
                _ => return None,
            })
        }

        /// Every call of the language that builds a shape, in the order of the reference.
        pub static ENTRIES: &[Entry] = &[
            $($(
                Entry {
                    name: stringify!($entry),
                    form: shape_table!(@form $form),
                    operator: shape_table!(@option $($operator)?),
                    params: &[$( fields::$Variant::$param ),*],
                    fields: fields::$Variant::ALL,
                    op: $vname,
                    label: Label::$label,
                    note: $note,
                    constraint: fields::$Variant::CONSTRAINT,
                    doc: &[$($doc),*],
                    formula: $formula,
                    example: $example,
                    build: |_args, _span| {
                        Some(ShapeOp::$Variant {
                            $( $param: next::<$pty>(_args)?, )*
                            $($( $fixed: ($fexpr)(_span), )*)?
                        })
                    },
                },
            )*)*
        ];

        /// The builder functions of the primitives and combinations.
        pub mod builders {
            #[allow(unused_imports)]
            use super::*;
            $($(
                shape_table!(@free $form $entry [$(#[doc = $doc])*]
                    ($($param: $pty),*) $Variant {$($($fixed: $fexpr),*)?}
                    $formula $label);
            )*)*
        }

        impl Shape {
            $($(
                shape_table!(@method $form $entry [$(#[doc = $doc])*]
                    ($($param: $pty),*) $Variant {$($($fixed: $fexpr),*)?}
                    $formula $label);
            )*)*
        }
    };

    (@form fn) => { Form::Primitive };
    (@form binary) => { Form::Binary };
    (@form nary) => { Form::Nary };
    (@form method) => { Form::Method };
    (@option) => { None };
    (@option $x:literal) => { Some($x) };
    (@str) => { "" };
    (@str $x:literal) => { $x };

    (@free fn $entry:ident [$($doc:tt)*] ($($p:ident : $t:ident),*)
        $V:ident {$($f:ident : $fe:expr),*} $formula:literal $label:ident) => {
        $($doc)*
        #[doc = ""]
        #[doc = concat!("Distance: `", $formula, "` (", stringify!($label), ").")]
        #[track_caller]
        pub fn $entry($($p: impl Into<$t>),*) -> Shape {
            Shape::new(
                ShapeOp::$V { $($p: $p.into(),)* $($f: ($fe)(Span::caller()),)* },
                Vec::new(),
                Span::caller(),
            )
        }
    };
    (@free binary $entry:ident [$($doc:tt)*] ($($p:ident : $t:ident),*)
        $V:ident {$($f:ident : $fe:expr),*} $formula:literal $label:ident) => {
        $($doc)*
        #[doc = ""]
        #[doc = concat!("Distance: `", $formula, "` (", stringify!($label), ").")]
        #[track_caller]
        pub fn $entry($($p: impl Into<$t>,)* a: Shape, b: Shape) -> Shape {
            Shape::new(
                ShapeOp::$V { $($p: $p.into(),)* $($f: ($fe)(Span::caller()),)* },
                vec![a, b],
                Span::caller(),
            )
        }
    };
    (@free nary $entry:ident [$($doc:tt)*] ()
        $V:ident {} $formula:literal $label:ident) => {
        $($doc)*
        #[doc = ""]
        #[doc = concat!("Distance: `", $formula, "` (", stringify!($label), "). ")]
        #[doc = "Of any number of shapes; of none, [`empty`]."]
        #[track_caller]
        pub fn $entry(shapes: impl IntoIterator<Item = Shape>) -> Shape {
            super::super::nary(ShapeOp::$V, shapes)
        }
    };
    (@free method $($rest:tt)*) => {};

    (@method method $entry:ident [$($doc:tt)*] ($($p:ident : $t:ident),*)
        $V:ident {$($f:ident : $fe:expr),*} $formula:literal $label:ident) => {
        $($doc)*
        #[doc = ""]
        #[doc = concat!("Distance: `", $formula, "` (", stringify!($label), ").")]
        #[track_caller]
        pub fn $entry(self, $($p: impl Into<$t>),*) -> Shape {
            self.wrap(ShapeOp::$V { $($p: $p.into(),)* $($f: ($fe)(Span::caller()),)* })
        }
    };
    (@method $form:ident $($rest:tt)*) => {};
}

shape_table! {
    // ---- Primitives (no children) ----

    /// The shape with no surface.
    Empty "empty"
        label Bound "no surface: a large finite distance, 10^10, everywhere (WGSL has no infinity)"
    {
        /// The shape with no surface.
        fn empty() formula "1e10" example "empty()";
    }

    Sphere "sphere" { r: Num = Positive "radius" }
        label Exact ""
    {
        /// Sphere of radius `r`.
        fn sphere(r: Num) formula "length(p) - r" example "sphere(1.0)";
    }

    Box3 "box3" { half: V3 = NonNegative "half-extents" }
        label Exact ""
    {
        /// Box with half-extents `half`.
        fn box3(half: V3)
            formula "q = abs(p) - half; length(max(q, 0)) + min(max(q.x, q.y, q.z), 0)"
            example "box3(vec3(1.0, 0.5, 0.75))";
    }

    RoundBox "round_box" { half: V3 = NonNegative "half-extents", r: Num = NonNegative "radius" }
        label Exact "" constraint "r at most the smallest half-extent"
    {
        /// Box with outer half-extents `half`, its edges rounded by `r`.
        fn round_box(half: V3, r: Num)
            formula "q = abs(p) - half + r; length(max(q, 0)) + min(max(q.x, q.y, q.z), 0) - r"
            example "round_box(vec3(1.0, 0.5, 0.75), 0.2)";
    }

    BoxFrame "box_frame" { half: V3 = NonNegative "half-extents", e: Num = Positive "edge thickness" }
        label Exact ""
    {
        /// The edges of a box with half-extents `half`, of thickness `e`.
        fn box_frame(half: V3, e: Num)
            formula "IQ's sdBoxFrame: p = abs(p) - half, q = abs(p + e) - e; the nearest of the three edge boxes"
            example "box_frame(vec3(1.0, 0.8, 0.6), 0.1)";
    }

    Torus "torus" { major: Num = NonNegative "major radius", minor: Num = Positive "minor radius" }
        label Exact ""
    {
        /// Ring in the XZ plane: a circle of radius `major` swept by one of radius `minor`.
        fn torus(major: Num, minor: Num)
            formula "length(vec2(length(p.xz) - major, p.y)) - minor"
            example "torus(1.0, 0.3)";
    }

    CappedTorus "capped_torus" {
        angle: Num = Positive "angle",
        major: Num = NonNegative "major radius",
        minor: Num = Positive "minor radius",
    }
        label Exact ""
    {
        /// Torus arc in the XY plane of half-angle `angle` (radians), symmetric about +Y.
        fn capped_torus(angle: Num, major: Num, minor: Num)
            formula "IQ's sdCappedTorus with sc = (sin(angle), cos(angle))"
            example "capped_torus(2.0, 1.0, 0.25)";
    }

    Link "link" {
        half_len: Num = NonNegative "half-length",
        major: Num = NonNegative "major radius",
        minor: Num = Positive "minor radius",
    }
        label Exact ""
    {
        /// Chain link along Y: a torus in the XY plane pulled apart by `2 half_len`.
        fn link(half_len: Num, major: Num, minor: Num)
            formula "q = (p.x, max(abs(p.y) - half_len, 0), p.z); length(vec2(length(q.xy) - major, q.z)) - minor"
            example "link(0.5, 0.6, 0.2)";
    }

    Cylinder "cylinder" { r: Num = Positive "radius", half_h: Num = Positive "half-height" }
        label Exact ""
    {
        /// Capped cylinder along Y of radius `r`, from y = -half_h to y = half_h.
        fn cylinder(r: Num, half_h: Num)
            formula "d = abs(vec2(length(p.xz), p.y)) - vec2(r, half_h); min(max(d.x, d.y), 0) + length(max(d, 0))"
            example "cylinder(0.7, 1.0)";
    }

    InfiniteCylinder "infinite_cylinder" { r: Num = Positive "radius" }
        label Exact ""
    {
        /// Cylinder along Y of radius `r`, unbounded.
        fn infinite_cylinder(r: Num) formula "length(p.xz) - r" example "infinite_cylinder(0.5)";
    }

    Cone "cone" { angle: Num = Positive "angle", h: Num = Positive "height" }
        label Exact "" constraint "angle below π/2"
    {
        /// Capped cone, apex at the origin, opening downward along -Y with half-angle `angle`,
        /// of height `h`.
        fn cone(angle: Num, h: Num)
            formula "IQ's exact sdCone with q = h · (tan(angle), -1)"
            example "cone(0.5, 1.5)";
    }

    CappedCone "capped_cone" {
        half_h: Num = Positive "half-height",
        r_bottom: Num = NonNegative "bottom radius",
        r_top: Num = NonNegative "top radius",
    }
        label Exact ""
    {
        /// Cone frustum along Y from y = -half_h (radius `r_bottom`) to y = half_h (radius
        /// `r_top`).
        fn capped_cone(half_h: Num, r_bottom: Num, r_top: Num)
            formula "IQ's sdCappedCone"
            example "capped_cone(0.8, 0.9, 0.3)";
    }

    RoundCone "round_cone" {
        r_bottom: Num = NonNegative "bottom radius",
        r_top: Num = NonNegative "top radius",
        h: Num = Positive "height",
    }
        label Exact "" constraint "|r_bottom - r_top| below h"
    {
        /// Cone with rounded ends: a sphere of radius `r_bottom` at the origin, one of radius
        /// `r_top` at y = h, and the cone tangent to both.
        fn round_cone(r_bottom: Num, r_top: Num, h: Num)
            formula "IQ's sdRoundCone"
            example "round_cone(0.5, 0.2, 1.2)";
    }

    Plane "plane" { normal: V3 = NonZero "normal", offset: Num = Any "offset" }
        label Exact ""
    {
        /// The half-space `dot(p, normalize(normal)) + offset < 0`.
        fn plane(normal: V3, offset: Num)
            formula "dot(p, normalize(normal)) + offset"
            example "plane(vec3(0.3, 1.0, -0.2), 0.4)";
    }

    HexPrism "hex_prism" { size: V2 = Positive "size" }
        label Exact ""
    {
        /// Hexagonal prism along Z, `size = vec2(radius, half_len)`: the flat sides lie at
        /// distance `radius` from the axis, the ends at z = ±half_len.
        fn hex_prism(size: V2) formula "IQ's sdHexPrism" example "hex_prism(vec2(0.8, 0.5))";
    }

    TriPrism "tri_prism" { size: V2 = Positive "size" }
        label Bound ""
    {
        /// Triangular prism along Z, `size = vec2(radius, half_len)`.
        fn tri_prism(size: V2)
            formula "q = abs(p); max(q.z - half_len, max(q.x · √3/2 + p.y / 2, -p.y) - radius / 2)"
            example "tri_prism(vec2(0.9, 0.4))";
    }

    Capsule "capsule" { a: V3 = Any "end a", b: V3 = Any "end b", r: Num = Positive "radius" }
        label Exact ""
    {
        /// The segment from `a` to `b` swept by a sphere of radius `r`.
        fn capsule(a: V3, b: V3, r: Num)
            formula "pa = p - a, ba = b - a, h = clamp(dot(pa, ba) / dot(ba, ba), 0, 1); length(pa - ba · h) - r"
            example "capsule(vec3(-0.5, -0.3, 0.1), vec3(0.6, 0.4, -0.2), 0.3)";
    }

    Ellipsoid "ellipsoid" { radii: V3 = Positive "radii" }
        label Bound ""
    {
        /// Ellipsoid with semi-axes `radii`.
        fn ellipsoid(radii: V3)
            formula "(length(p / radii) - 1) · min(radii.x, radii.y, radii.z)"
            example "ellipsoid(vec3(1.0, 0.5, 0.3))";
    }

    Octahedron "octahedron" { s: Num = Positive "size" }
        label Exact ""
    {
        /// Regular octahedron with vertices at distance `s` along each axis.
        fn octahedron(s: Num) formula "IQ's exact sdOctahedron" example "octahedron(1.0)";
    }

    Pyramid "pyramid" { h: Num = Positive "height" }
        label Exact ""
    {
        /// Pyramid of height `h` over the unit square base at y = 0 (x and z in -0.5..0.5).
        fn pyramid(h: Num)
            formula "IQ's sdPyramid, with the distance to the base square below y = 0"
            example "pyramid(1.3)";
    }

    // ---- Combinations (two or more children) ----

    Union "union"
        label Bound "exact outside the shapes, a bound inside"
    {
        /// The union of one or more shapes; the nearest gives its colour.
        nary union() operator "|"
            formula "min(a, b, ...)"
            example "sphere(0.7).translate(vec3(0.5, 0.0, 0.0)) | box3(vec3(0.4, 0.6, 0.5)).translate(vec3(-0.6, 0.2, 0.0))";
    }

    Intersect "intersect"
        label Bound ""
    {
        /// The intersection of one or more shapes; the farthest gives its colour.
        nary intersect() operator "&"
            formula "max(a, b, ...)"
            example "sphere(1.0) & box3(vec3(0.8, 0.8, 0.8))";
    }

    Subtract "subtract"
        label Bound ""
    {
        /// `a` with `b` removed.
        binary subtract() operator "-"
            formula "max(a, -b)"
            example "box3(vec3(0.8, 0.8, 0.8)) - sphere(1.0)";
    }

    Xor "xor"
        label Bound ""
    {
        /// What lies inside exactly one of `a` and `b`.
        binary xor()
            formula "max(min(a, b), -max(a, b))"
            example "xor(sphere(0.9), box3(vec3(0.7, 0.7, 0.7)))";
    }

    SmoothUnion "smooth_union" { k: Num = Positive "blend radius" }
        label Bound ""
    {
        /// Union blended by the quadratic polynomial smooth minimum: `k` is in scene units,
        /// and the blend reaches k/4 into each shape; colours blend too.
        binary smooth_union(k: Num)
            formula "h = max(k - abs(a - b), 0) / k; min(a, b) - h · h · k / 4"
            example "smooth_union(0.4, sphere(0.6).translate(vec3(0.5, 0.0, 0.0)), sphere(0.6).translate(vec3(-0.5, 0.0, 0.0)))";
    }

    SmoothIntersect "smooth_intersect" { k: Num = Positive "blend radius" }
        label Bound ""
    {
        /// Intersection with the edges blended over `k`.
        binary smooth_intersect(k: Num)
            formula "-smooth_union(k, -a, -b)"
            example "smooth_intersect(0.3, sphere(1.0), box3(vec3(0.8, 0.8, 0.8)))";
    }

    SmoothSubtract "smooth_subtract" { k: Num = Positive "blend radius" }
        label Bound ""
    {
        /// `a` with `b` removed, smoothly.
        binary smooth_subtract(k: Num)
            formula "smooth_intersect(k, a, -b)"
            example "smooth_subtract(0.3, box3(vec3(0.8, 0.8, 0.8)), sphere(1.0))";
    }

    // ---- Transforms and domain operations (one child) ----

    Translate "translate" { v: V3 = Any "offset" }
        label Exact ""
    {
        /// Moves the shape by `v`.
        method translate(v: V3)
            formula "d(p - v)"
            example "box3(vec3(0.5, 0.3, 0.4)).translate(vec3(0.3, -0.2, 0.1))";
    }

    Rotate "rotate" { axis: V3 = NonZero "axis", angle: Num = Any "angle" }
        label Exact ""
    {
        /// Rotates by `angle` radians around `axis`, right-handed.
        method rotate(axis: V3, angle: Num)
            formula "d(R(axis, -angle) p), R by Rodrigues' formula"
            example "box3(vec3(0.9, 0.3, 0.5)).rotate(vec3(1.0, 1.0, 0.5), 0.9)";
        /// Rotates by `angle` radians around X, right-handed: +Y turns towards +Z.
        method rotate_x(angle: Num) { axis: |s| unit(Axis::X, s) }
            formula "c = cos(angle), s = sin(angle); d(vec3(p.x, c·p.y + s·p.z, c·p.z - s·p.y))"
            example "box3(vec3(0.9, 0.3, 0.5)).rotate_x(0.7)";
        /// Rotates by `angle` radians around Y, right-handed, as glam's
        /// `Quat::from_rotation_y`: +X turns towards -Z.
        method rotate_y(angle: Num) { axis: |s| unit(Axis::Y, s) }
            formula "c = cos(angle), s = sin(angle); d(vec3(c·p.x - s·p.z, p.y, c·p.z + s·p.x))"
            example "box3(vec3(0.9, 0.3, 0.5)).rotate_y(deg(30.0))";
        /// Rotates by `angle` radians around Z, right-handed: +X turns towards +Y.
        method rotate_z(angle: Num) { axis: |s| unit(Axis::Z, s) }
            formula "c = cos(angle), s = sin(angle); d(vec3(c·p.x + s·p.y, c·p.y - s·p.x, p.z))"
            example "box3(vec3(0.9, 0.3, 0.5)).rotate_z(-1.2)";
    }

    Scale "scale" { s: Num = Positive "factor" }
        label Exact ""
    {
        /// Scales the shape uniformly by `s`.
        method scale(s: Num)
            formula "d(p / s) · s"
            example "box3(vec3(0.5, 0.3, 0.4)).scale(1.7)";
    }

    Scale3 "scale3" { v: V3 = Positive "factors" }
        label Bound "`d(p / v)` alone is NOT a bound; multiplied by min(v) it is"
    {
        /// Scales the shape by `v.x`, `v.y`, `v.z` along the axes: the surface is
        /// {p : d(p / v) = 0}.
        method scale3(v: V3)
            formula "d(p / v) · min(v.x, v.y, v.z)"
            example "sphere(0.5).scale3(vec3(2.0, 1.0, 0.5))";
    }

    Mirror "mirror" { axis: Axis = Any "axis" }
        label Exact "where the shape lies on the positive side; a bound otherwise"
    {
        /// Keeps the part of the shape at x ≥ 0 and reflects it onto x < 0 (a shape lying
        /// wholly at x < 0 vanishes).
        method mirror_x() { axis: |_| Axis::X }
            formula "d(vec3(abs(p.x), p.y, p.z))"
            example "sphere(0.5).translate(vec3(0.7, 0.2, 0.0)).mirror_x()";
        /// Keeps the part of the shape at y ≥ 0 and reflects it onto y < 0.
        method mirror_y() { axis: |_| Axis::Y }
            formula "d(vec3(p.x, abs(p.y), p.z))"
            example "box3(vec3(0.3, 0.3, 0.3)).translate(vec3(0.0, 0.6, 0.1)).mirror_y()";
        /// Keeps the part of the shape at z ≥ 0 and reflects it onto z < 0.
        method mirror_z() { axis: |_| Axis::Z }
            formula "d(vec3(p.x, p.y, abs(p.z)))"
            example "torus(0.5, 0.2).translate(vec3(0.1, 0.0, 0.8)).mirror_z()";
    }

    Repeat "repeat" { period: V3 = NonNegative "period" }
        label Exact "if the shape is centred and symmetric on each repeated axis and fits its cell; otherwise not a bound (unless neighbouring cells are also evaluated)"
    {
        /// Repeats the shape without end, `period` apart on each axis (0: no repetition on
        /// that axis).
        method repeat(period: V3)
            formula "d(p - period · round(p / period)), on each axis whose period is not 0"
            example "sphere(0.4).repeat(vec3(1.5, 0.0, 1.5))";
    }

    RepeatLimited "repeat_limited" { period: V3 = NonNegative "period", count: V3 = NonNegative "count" }
        label Exact "as for `repeat`"
    {
        /// Repeats the shape `count` times on each side of the origin, `period` apart, on each
        /// axis.
        method repeat_limited(period: V3, count: V3)
            formula "d(p - period · clamp(round(p / period), -count, count)), on each axis whose period is not 0"
            example "box3(vec3(0.3, 0.3, 0.3)).repeat_limited(vec3(1.0, 0.0, 0.0), vec3(1.0, 0.0, 0.0))";
    }

    Elongate "elongate" { v: V3 = NonNegative "extent" }
        label Exact "where the shape is symmetric on each elongated axis; a bound otherwise"
    {
        /// Stretches the middle of the shape: its two halves move `v` apart from the centre
        /// planes.
        method elongate(v: V3)
            formula "q = abs(p) - v; d(sign(p) · max(q, 0)) + min(max(q.x, q.y, q.z), 0)"
            example "sphere(0.5).elongate(vec3(0.6, 0.0, 0.3))";
    }

    Round "round" { r: Num = NonNegative "radius" }
        label Exact ""
    {
        /// Offsets the surface outward by `r`, rounding edges.
        method round(r: Num)
            formula "d(p) - r"
            example "box3(vec3(0.6, 0.4, 0.5)).round(0.15)";
    }

    Onion "onion" { t: Num = Positive "thickness" }
        label Exact ""
    {
        /// A hollow shell around the surface; the wall is `2 t` thick.
        method onion(t: Num)
            formula "abs(d(p)) - t"
            example "sphere(0.9).onion(0.08)";
    }

    Twist "twist" { k: Num = Any "rate" }
        label NotBound "a shear of size s = k·r at radius r: Lipschitz (s + sqrt(s² + 4)) / 2, finite only for shapes bounded in radius"
        constraint "the shape must be bounded"
    {
        /// Twists the shape around Y by `k` radians per unit of height.
        method twist(k: Num)
            formula "c = cos(k·p.y), s = sin(k·p.y); d(vec3(c·p.x - s·p.z, p.y, s·p.x + c·p.z))"
            example "box3(vec3(0.5, 1.0, 0.3)).twist(1.5)";
    }

    Bend "bend" { k: Num = Any "rate" }
        label NotBound "finite Lipschitz only for bounded shapes"
        constraint "the shape must be bounded"
    {
        /// Bends the shape in the XY plane by `k` radians per unit of x.
        method bend(k: Num)
            formula "c = cos(k·p.x), s = sin(k·p.x); d(vec3(c·p.x - s·p.y, s·p.x + c·p.y, p.z))"
            example "box3(vec3(1.0, 0.2, 0.3)).bend(0.8)";
    }

    Displace "displace" { amp: Num = Any "amplitude", freq: Num = Any "frequency" }
        label NotBound "the Lipschitz bound grows by |amp · freq|"
    {
        /// Adds a sinusoidal relief of amplitude `amp` and frequency `freq` to the surface.
        method displace(amp: Num, freq: Num)
            formula "d(p) + amp · sin(freq · p.x) · sin(freq · p.y) · sin(freq · p.z)"
            example "sphere(1.0).displace(0.05, 6.0)";
    }

    Color "color" { rgb: V3 = NonNegative "colour" }
        label Exact "the distance is unchanged" constraint "each component at most 1"
    {
        /// Colours the surface: `rgb` with components in 0..1.
        method color(rgb: V3)
            formula "d(p)"
            example "sphere(0.8).color(vec3(0.9, 0.4, 0.2))";
    }
}
