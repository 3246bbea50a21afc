//! Numbers and vectors of a scene: constants, runtime parameters and arithmetic on them.
//!
//! A [`Num`] is a small expression tree. Arithmetic on constants folds as it is built, so a
//! constant-only tree is one leaf; only expressions that involve a [`param`] keep their shape
//! until lowering, where they become instructions of the Program.

use std::ops::{Add, Div, Mul, Neg, Sub};
use std::sync::Arc;

use crate::eval::{Interval, Lane};
use crate::span::Span;

/// A scalar of a scene: a constant, a runtime parameter, or arithmetic on them.
#[derive(Clone)]
pub struct Num(pub(crate) Arc<NumNode>);

/// One node of a [`Num`] tree.
pub struct NumNode {
    pub op: NumOp,
    /// Operands, in order (empty for constants and parameters).
    pub args: Vec<Num>,
    /// Where the number was written.
    pub span: Span,
}

/// The operation of a [`NumNode`].
#[derive(Clone, Debug, PartialEq)]
pub enum NumOp {
    Const(f32),
    /// A runtime parameter: a uniform of the generated shader, settable without recompiling
    /// to any value in `range` (the analyses hold over the whole range).
    Param {
        name: Arc<str>,
        default: f32,
        range: ParamRange,
    },
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Sqrt,
    Sin,
    Cos,
    Abs,
    Min,
    Max,
}

impl NumOp {
    pub fn arity(&self) -> usize {
        match self {
            NumOp::Const(_) | NumOp::Param { .. } => 0,
            NumOp::Neg | NumOp::Sqrt | NumOp::Sin | NumOp::Cos | NumOp::Abs => 1,
            NumOp::Add | NumOp::Sub | NumOp::Mul | NumOp::Div | NumOp::Min | NumOp::Max => 2,
        }
    }

    /// Applies the operation to operand values with the evaluators' own semantics (it runs
    /// `eval::apply` on the matching instruction), so folding `sin(2.0)` here and evaluating
    /// `sin(param(2.0))` in a Program take the same arithmetic: f32 rounding, the guarded
    /// square root, range-reduced sine and cosine. Over [`Interval`]s it bounds the value for
    /// every operand value. A non-finite f32 result is kept (and reported with its span when
    /// the scene is lowered).
    pub fn apply<T: Lane>(&self, args: &[T]) -> T {
        use crate::program::{Binary, Id, Inst, Unary};
        let (a, b) = (Id(0), Id(1));
        let inst = match self {
            NumOp::Const(c) => return T::from_f32(*c),
            NumOp::Param { default, .. } => return T::from_f32(*default),
            NumOp::Neg => Inst::Unary(Unary::Neg, a),
            NumOp::Sqrt => Inst::Unary(Unary::Sqrt, a),
            NumOp::Sin => Inst::Unary(Unary::Sin, a),
            NumOp::Cos => Inst::Unary(Unary::Cos, a),
            NumOp::Abs => Inst::Unary(Unary::Abs, a),
            NumOp::Add => Inst::Binary(Binary::Add, a, b),
            NumOp::Sub => Inst::Binary(Binary::Sub, a, b),
            NumOp::Mul => Inst::Binary(Binary::Mul, a, b),
            NumOp::Div => Inst::Binary(Binary::Div, a, b),
            NumOp::Min => Inst::Binary(Binary::Min, a, b),
            NumOp::Max => Inst::Binary(Binary::Max, a, b),
        };
        let operand = |id: Id| [args[id.index()]; 3];
        let origin = [T::from_f32(0.0); 3];
        match crate::eval::apply(inst, 1, 1, operand, |_| T::truth(false), &origin, &[]) {
            crate::eval::Value::Num(lanes) => lanes[0],
            crate::eval::Value::Bool(_) => unreachable!("no NumOp is a comparison"),
        }
    }
}

impl Num {
    pub fn new(op: NumOp, args: Vec<Num>, span: Span) -> Num {
        // Fold constants eagerly: only parameter expressions keep a tree.
        if !args.is_empty() && args.len() <= 2 && args.iter().all(|a| a.as_const().is_some()) {
            let mut values = [0.0f32; 2];
            for (v, a) in values.iter_mut().zip(&args) {
                *v = a.as_const().unwrap_or(0.0);
            }
            return Num::constant_at(op.apply::<f32>(&values[..args.len()]), span);
        }
        Num(Arc::new(NumNode { op, args, span }))
    }

    pub fn constant_at(value: f32, span: Span) -> Num {
        Num(Arc::new(NumNode {
            op: NumOp::Const(value),
            args: Vec::new(),
            span,
        }))
    }

    /// A parameter leaf written at `span` (the parser's constructor; see [`param_in`]).
    pub fn param_at(name: &str, default: f32, range: ParamRange, span: Span) -> Num {
        Num(Arc::new(NumNode {
            op: NumOp::Param {
                name: name.into(),
                default,
                range,
            },
            args: Vec::new(),
            span,
        }))
    }

    #[track_caller]
    pub fn constant(value: f32) -> Num {
        Num::constant_at(value, Span::caller())
    }

    pub fn node(&self) -> &NumNode {
        &self.0
    }

    pub fn span(&self) -> Span {
        self.0.span
    }

    /// The value, if this number is a constant.
    pub fn as_const(&self) -> Option<f32> {
        match self.0.op {
            NumOp::Const(c) => Some(c),
            _ => None,
        }
    }

    /// Whether the number depends on a runtime parameter.
    pub fn is_const(&self) -> bool {
        self.as_const().is_some()
    }

    /// An interval holding the value for every choice of parameter values in their ranges:
    /// what the analyses of a scene (argument checks, Lipschitz bounds, boxes) reason with.
    /// A constant's interval is the one point. Evaluated iteratively (parameter arithmetic
    /// built in a loop can be deep), each shared subtree once.
    pub fn range(&self) -> Interval {
        if let Some(c) = self.as_const() {
            return Interval::point(c as f64);
        }
        let mut values: rustc_hash::FxHashMap<usize, Interval> = Default::default();
        let mut stack = vec![(self, false)];
        while let Some((m, ready)) = stack.pop() {
            if values.contains_key(&m.key()) {
                continue;
            }
            let node = m.node();
            if !ready && !node.args.is_empty() {
                stack.push((m, true));
                stack.extend(node.args.iter().rev().map(|a| (a, false)));
                continue;
            }
            let value = match &node.op {
                NumOp::Param { range, .. } => Interval::new(range.min as f64, range.max as f64),
                op => {
                    let args: Vec<Interval> = node.args.iter().map(|a| values[&a.key()]).collect();
                    op.apply(&args)
                }
            };
            values.insert(m.key(), value);
        }
        values[&self.key()]
    }

    /// The same number, reported at another place (used by the parser, which knows better).
    pub fn with_span(self, span: Span) -> Num {
        match Arc::try_unwrap(self.0) {
            Ok(mut node) => {
                node.span = span;
                let args = std::mem::take(&mut node.args);
                Num(Arc::new(NumNode {
                    op: node.op.clone(),
                    args,
                    span,
                }))
            }
            Err(shared) => Num(Arc::new(NumNode {
                op: shared.op.clone(),
                args: shared.args.clone(),
                span,
            })),
        }
    }

    /// Pointer identity, used to share common subtrees while lowering.
    pub(crate) fn key(&self) -> usize {
        Arc::as_ptr(&self.0) as usize
    }

    #[track_caller]
    pub fn sqrt(self) -> Num {
        Num::new(NumOp::Sqrt, vec![self], Span::caller())
    }
    #[track_caller]
    pub fn sin(self) -> Num {
        Num::new(NumOp::Sin, vec![self], Span::caller())
    }
    #[track_caller]
    pub fn cos(self) -> Num {
        Num::new(NumOp::Cos, vec![self], Span::caller())
    }
    #[track_caller]
    pub fn abs(self) -> Num {
        Num::new(NumOp::Abs, vec![self], Span::caller())
    }
    #[track_caller]
    pub fn min(self, other: impl Into<Num>) -> Num {
        Num::new(NumOp::Min, vec![self, other.into()], Span::caller())
    }
    #[track_caller]
    pub fn max(self, other: impl Into<Num>) -> Num {
        Num::new(NumOp::Max, vec![self, other.into()], Span::caller())
    }
}

impl Drop for NumNode {
    // Parameter arithmetic built in a loop can be arbitrarily deep: drop it without recursion.
    fn drop(&mut self) {
        let mut stack: Vec<Num> = std::mem::take(&mut self.args);
        while let Some(num) = stack.pop() {
            if let Some(mut node) = Arc::into_inner(num.0) {
                stack.append(&mut node.args);
            }
        }
    }
}

impl std::fmt::Debug for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0.op {
            NumOp::Const(c) => write!(f, "{c:?}"),
            NumOp::Param { name, .. } => write!(f, "param({name})"),
            op => write!(f, "{op:?}(..)"),
        }
    }
}

/// The values a runtime parameter may take, both ends included.
///
/// Every proof the compiler makes about a scene (exactness, Lipschitz bounds, bounding boxes,
/// argument checks such as "the radius is positive") holds for every value in the ranges of
/// the parameters it reads, so a value outside its range is refused wherever it enters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamRange {
    pub min: f32,
    pub max: f32,
}

impl ParamRange {
    pub fn new(min: f32, max: f32) -> ParamRange {
        ParamRange { min, max }
    }

    /// The range of a parameter declared without one: from half to twice its default
    /// (`param(0.8)` ranges over 0.4..1.6, `param(-2.0)` over -4..-1), and -1..1 for a
    /// default of zero. It keeps the default's sign, so a positive default stays a valid
    /// radius over the whole range.
    pub fn around(default: f32) -> ParamRange {
        if default == 0.0 {
            return ParamRange::new(-1.0, 1.0);
        }
        let (a, b) = (default * 0.5, default * 2.0);
        ParamRange::new(a.min(b), a.max(b))
    }

    pub fn contains(&self, value: f32) -> bool {
        self.min <= value && value <= self.max
    }

    /// Whether the range is well formed: finite ends, `min <= max`.
    pub fn is_valid(&self) -> bool {
        self.min.is_finite() && self.max.is_finite() && self.min <= self.max
    }
}

/// A parameter value outside its declared range (or not finite).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("parameter `{name}` must be within {range}, got {value}")]
pub struct ParamError {
    pub name: String,
    pub value: f32,
    pub range: ParamRange,
}

impl std::fmt::Display for ParamRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.min, self.max)
    }
}

impl From<std::ops::RangeInclusive<f32>> for ParamRange {
    fn from(r: std::ops::RangeInclusive<f32>) -> ParamRange {
        ParamRange::new(*r.start(), *r.end())
    }
}

/// Declares a runtime parameter with a default value; it may take any value in
/// [`ParamRange::around`] the default.
#[track_caller]
pub fn param(name: &str, default: f32) -> Num {
    param_in(name, default, ParamRange::around(default))
}

/// Declares a runtime parameter with a default value and the range of values it may take
/// (`param_in("r", 0.8, 0.1..=2.0)`).
#[track_caller]
pub fn param_in(name: &str, default: f32, range: impl Into<ParamRange>) -> Num {
    Num::param_at(name, default, range.into(), Span::caller())
}

impl From<f32> for Num {
    #[track_caller]
    fn from(v: f32) -> Num {
        Num::constant(v)
    }
}
impl From<f64> for Num {
    #[track_caller]
    fn from(v: f64) -> Num {
        Num::constant(v as f32)
    }
}
impl From<i32> for Num {
    #[track_caller]
    fn from(v: i32) -> Num {
        Num::constant(v as f32)
    }
}
impl From<&Num> for Num {
    fn from(v: &Num) -> Num {
        v.clone()
    }
}

macro_rules! num_binop {
    ($trait:ident, $method:ident, $op:ident) => {
        impl<T: Into<Num>> $trait<T> for Num {
            type Output = Num;
            #[track_caller]
            fn $method(self, rhs: T) -> Num {
                Num::new(NumOp::$op, vec![self, rhs.into()], Span::caller())
            }
        }
        impl $trait<Num> for f32 {
            type Output = Num;
            #[track_caller]
            fn $method(self, rhs: Num) -> Num {
                Num::new(NumOp::$op, vec![Num::constant(self), rhs], Span::caller())
            }
        }
    };
}
num_binop!(Add, add, Add);
num_binop!(Sub, sub, Sub);
num_binop!(Mul, mul, Mul);
num_binop!(Div, div, Div);

impl Neg for Num {
    type Output = Num;
    #[track_caller]
    fn neg(self) -> Num {
        Num::new(NumOp::Neg, vec![self], Span::caller())
    }
}

/// A two-component vector of [`Num`]s.
#[derive(Clone, Debug)]
pub struct V2 {
    pub x: Num,
    pub y: Num,
}

/// A three-component vector of [`Num`]s.
#[derive(Clone, Debug)]
pub struct V3 {
    pub x: Num,
    pub y: Num,
    pub z: Num,
}

/// Builds a [`V2`].
#[track_caller]
pub fn vec2(x: impl Into<Num>, y: impl Into<Num>) -> V2 {
    V2 {
        x: x.into(),
        y: y.into(),
    }
}

/// Builds a [`V3`].
#[track_caller]
pub fn vec3(x: impl Into<Num>, y: impl Into<Num>, z: impl Into<Num>) -> V3 {
    V3 {
        x: x.into(),
        y: y.into(),
        z: z.into(),
    }
}

impl V2 {
    pub fn components(&self) -> [&Num; 2] {
        [&self.x, &self.y]
    }
    pub fn as_const(&self) -> Option<glam::Vec2> {
        Some(glam::vec2(self.x.as_const()?, self.y.as_const()?))
    }
    fn map(self, mut f: impl FnMut(Num) -> Num) -> V2 {
        V2 {
            x: f(self.x),
            y: f(self.y),
        }
    }
    fn zip(self, o: V2, mut f: impl FnMut(Num, Num) -> Num) -> V2 {
        V2 {
            x: f(self.x, o.x),
            y: f(self.y, o.y),
        }
    }
}

impl V3 {
    pub fn components(&self) -> [&Num; 3] {
        [&self.x, &self.y, &self.z]
    }
    pub fn as_const(&self) -> Option<glam::Vec3> {
        Some(glam::vec3(
            self.x.as_const()?,
            self.y.as_const()?,
            self.z.as_const()?,
        ))
    }
    pub fn span(&self) -> Span {
        self.x.span().join(self.z.span())
    }
    fn map(self, mut f: impl FnMut(Num) -> Num) -> V3 {
        V3 {
            x: f(self.x),
            y: f(self.y),
            z: f(self.z),
        }
    }
    fn zip(self, o: V3, mut f: impl FnMut(Num, Num) -> Num) -> V3 {
        V3 {
            x: f(self.x, o.x),
            y: f(self.y, o.y),
            z: f(self.z, o.z),
        }
    }
}

impl From<glam::Vec3> for V3 {
    #[track_caller]
    fn from(v: glam::Vec3) -> V3 {
        vec3(v.x, v.y, v.z)
    }
}
impl From<[f32; 3]> for V3 {
    #[track_caller]
    fn from(v: [f32; 3]) -> V3 {
        vec3(v[0], v[1], v[2])
    }
}
impl From<glam::Vec2> for V2 {
    #[track_caller]
    fn from(v: glam::Vec2) -> V2 {
        vec2(v.x, v.y)
    }
}
impl From<[f32; 2]> for V2 {
    #[track_caller]
    fn from(v: [f32; 2]) -> V2 {
        vec2(v[0], v[1])
    }
}

macro_rules! vec_ops {
    ($ty:ident) => {
        impl Add for $ty {
            type Output = $ty;
            #[track_caller]
            fn add(self, o: $ty) -> $ty {
                self.zip(o, |a, b| a + b)
            }
        }
        impl Sub for $ty {
            type Output = $ty;
            #[track_caller]
            fn sub(self, o: $ty) -> $ty {
                self.zip(o, |a, b| a - b)
            }
        }
        impl Mul for $ty {
            type Output = $ty;
            #[track_caller]
            fn mul(self, o: $ty) -> $ty {
                self.zip(o, |a, b| a * b)
            }
        }
        impl Div for $ty {
            type Output = $ty;
            #[track_caller]
            fn div(self, o: $ty) -> $ty {
                self.zip(o, |a, b| a / b)
            }
        }
        impl Mul<Num> for $ty {
            type Output = $ty;
            #[track_caller]
            fn mul(self, s: Num) -> $ty {
                self.map(|a| a * s.clone())
            }
        }
        impl Mul<$ty> for Num {
            type Output = $ty;
            #[track_caller]
            fn mul(self, v: $ty) -> $ty {
                v.map(|a| self.clone() * a)
            }
        }
        impl Div<Num> for $ty {
            type Output = $ty;
            #[track_caller]
            fn div(self, s: Num) -> $ty {
                self.map(|a| a / s.clone())
            }
        }
        impl Neg for $ty {
            type Output = $ty;
            #[track_caller]
            fn neg(self) -> $ty {
                self.map(|a| -a)
            }
        }
    };
}
vec_ops!(V2);
vec_ops!(V3);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::Tape;
    use crate::shape::plane;

    /// The distance of `plane(+Y, h)` at the origin is `h` exactly (0 * n + h).
    fn offset_of_plane(h: Num, params: &[f32]) -> f32 {
        let program = crate::lower(&plane(vec3(0.0, 1.0, 0.0), h)).expect("lowers");
        Tape::distance(&program)
            .evaluator_with::<f32>(params)
            .distance(glam::Vec3::ZERO)
    }

    #[test]
    fn folding_takes_the_arithmetic_of_evaluation() {
        let values = [
            -1e6f32, -12345.678, -3.0, -0.5, 0.0, 1e-3, 0.7, 2.0, 3.5, 1e4, 1e6,
        ];
        type Op = fn(Num) -> Num;
        let ops: [(&str, Op); 4] = [
            ("sin", Num::sin),
            ("cos", Num::cos),
            ("sqrt", Num::sqrt),
            ("abs", Num::abs),
        ];
        for x in values {
            for (name, op) in ops {
                let folded = op(Num::constant(x)).as_const().expect("a constant folds");
                let x_param = param_in("x", x, x..=x);
                let evaluated = offset_of_plane(op(x_param), &[x]);
                assert_eq!(
                    folded.to_bits(),
                    evaluated.to_bits(),
                    "{name}({x}): folded {folded}, evaluated {evaluated}"
                );
            }
        }
    }

    #[test]
    fn a_range_bounds_every_value_of_its_parameters() {
        let r = param_in("r", 1.0, 0.5..=2.0);
        let v = (r.clone() * 2.0 - 0.5).range();
        assert!(v.lo <= 0.5 && v.hi >= 3.5, "{v:?}");
        assert!(v.lo > 0.49 && v.hi < 3.51, "{v:?}");
        assert_eq!(Num::constant(3.0).range(), Interval::point(3.0));
    }

    #[test]
    fn the_default_range_keeps_the_sign_of_the_default() {
        assert_eq!(ParamRange::around(0.8), ParamRange::new(0.4, 1.6));
        assert_eq!(ParamRange::around(-2.0), ParamRange::new(-4.0, -1.0));
        assert_eq!(ParamRange::around(0.0), ParamRange::new(-1.0, 1.0));
        assert!(!ParamRange::new(1.0, 0.0).is_valid());
    }
}
